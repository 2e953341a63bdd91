//! The Typst plugin entry points (wasm-minimal-protocol).
