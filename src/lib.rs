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

#[cfg(feature = "typst-plugin")]
mod plugin;

#[cfg(feature = "cli")]
pub mod wasm_runner;

pub use error::{Error, Result};
pub use io::ModelFormat;
pub use render::{render, render_model, Image, Output};
