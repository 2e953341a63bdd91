//! Fuel probes: a debug build of the plugin (feature `fuel-probe`) tells the host where each stage of a render starts and ends.
//!
//! The plugin Typst loads is built without the feature and imports nothing
//! but `typst_env`. With it, the wasm also imports `maquette_probe.span`,
//! which [`crate::wasm_runner`] answers by reading wasmi's fuel counter, so
//! `maquette bench --passes` can say how much fuel each pass costs.
//! Natively (or without the feature) the probes compile to nothing.

#![allow(unsafe_code)]

#[cfg(all(feature = "fuel-probe", target_arch = "wasm32"))]
#[link(wasm_import_module = "maquette_probe")]
extern "C" {
    /// `enter` is 1 when the span named by the UTF-8 bytes at `name` starts, 0 when it ends.
    fn span(name: *const u8, len: usize, enter: u32);
}

/// Mark the start (`enter`) or the end of the span `name`.
#[inline(always)]
pub fn mark(name: &str, enter: bool) {
    #[cfg(all(feature = "fuel-probe", target_arch = "wasm32"))]
    // SAFETY: the host only reads `len` bytes at `name`, which live for the call.
    unsafe {
        span(name.as_ptr(), name.len(), enter as u32)
    }
    #[cfg(not(all(feature = "fuel-probe", target_arch = "wasm32")))]
    let _ = (name, enter);
}

/// Run `f` inside the span `name`.
#[inline(always)]
pub fn within<T>(name: &str, f: impl FnOnce() -> T) -> T {
    mark(name, true);
    let out = f();
    mark(name, false);
    out
}
