//! PLY parsing.
use crate::geometry::Mesh;
use crate::Result;

pub fn parse(bytes: &[u8]) -> Result<Mesh> {
    let _ = bytes;
    crate::bail!("PLY: not implemented yet")
}
