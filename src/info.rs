//! The `get-*-info` dictionary: model metadata, measurements and the resolved camera.
use crate::io::ModelFormat;
use crate::Result;

/// The info dictionary as a JSON object (keys in the reference's order).
pub fn info_json(format: ModelFormat, bytes: &[u8], config_json: &str) -> Result<String> {
    let _ = (format, bytes, config_json);
    crate::bail!("info: not implemented yet")
}
