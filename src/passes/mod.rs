//! The render passes, one module per pass; each has an `add` that declares it on the graph.
//!
//! The wiring — which passes run for a config — lives in [`crate::frame`] only.

pub mod fxaa;
pub mod raster;
pub mod resolve;
pub mod shade;
pub mod stroke;
pub mod tonemap;
pub mod transparency;
pub mod wireframe;
