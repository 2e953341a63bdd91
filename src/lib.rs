//! Maquette: renders STL, OBJ and PLY models to images for Typst documents.
//!
//! One library, three faces: the Typst plugin (`plugin`, built for
//! `wasm32-unknown-unknown`), the `maquette` CLI, and this crate's API.
//! The path of a render: bytes → [`io`] → [`geometry::Mesh`] → [`frame`]
//! builds the pass [`graph`] from the [`config::Config`] → compile → execute.

pub mod camera;
pub mod color;
pub mod config;
pub mod error;
pub mod expr;
pub mod frame;
pub mod geometry;
pub mod graph;
pub mod info;
pub mod io;
pub mod passes;
pub mod probe;
#[cfg(feature = "cli")]
pub mod reference;
pub mod render;
pub mod shading;
pub mod simd;
pub mod svg;

// Also in the crate's own tests, so `cargo test` runs the plugin's unit
// tests without a build of its own (off wasm32 it needs nothing the
// `typst-plugin` feature adds).
#[cfg(any(feature = "typst-plugin", test))]
mod plugin;

#[cfg(feature = "cli")]
pub mod wasm_runner;

/// What the unit tests share.
#[cfg(test)]
pub(crate) mod testing {
    /// Marsaglia's xorshift64 from `seed` (not zero): the same stream of
    /// pseudo-random words on every run and target, for generated cases.
    pub fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        }
    }
}

pub use error::{Error, Result};
pub use io::ModelFormat;
pub use render::{render, render_model, Image, Output};
