//! Model loading: STL, OBJ and PLY bytes to a [`Mesh`](crate::geometry::Mesh).

pub mod obj;
pub mod ply;
pub mod stl;

use crate::geometry::Mesh;
use crate::Result;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelFormat {
    Stl,
    Obj,
    Ply,
}

impl ModelFormat {
    pub fn from_name(name: &str) -> Option<ModelFormat> {
        match name.to_ascii_lowercase().as_str() {
            "stl" => Some(ModelFormat::Stl),
            "obj" => Some(ModelFormat::Obj),
            "ply" => Some(ModelFormat::Ply),
            _ => None,
        }
    }

    /// From a file name's extension (`.stl`, `.STL`, `.le_stlb`, ...).
    pub fn from_path(path: &str) -> Option<ModelFormat> {
        let ext = path.rsplit('.').next()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" | "stla" | "le_stlb" | "be_stlb" => Some(ModelFormat::Stl),
            "obj" => Some(ModelFormat::Obj),
            "ply" => Some(ModelFormat::Ply),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ModelFormat::Stl => "STL",
            ModelFormat::Obj => "OBJ",
            ModelFormat::Ply => "PLY",
        }
    }
}

/// Parse a model file. Errors name the format and the line or byte offset.
pub fn load(format: ModelFormat, bytes: &[u8]) -> Result<Mesh> {
    match format {
        ModelFormat::Stl => stl::parse(bytes),
        ModelFormat::Obj => obj::parse(bytes),
        ModelFormat::Ply => ply::parse(bytes),
    }
}
