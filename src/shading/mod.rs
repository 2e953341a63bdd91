//! Shading: the surface a render lights and the lighting model, resolved
//! from the mesh, the config and the camera. Every output uses these: the
//! PNG `shade` pass per sample, the SVG writer per face.

pub mod colors;
pub mod groups;
pub mod lighting;
pub mod surface;

pub use groups::GroupStyles;
pub use lighting::{Exponent, Lighting, Material};
pub use surface::Surface;
