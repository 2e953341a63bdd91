//! The render entry points shared by the plugin, the CLI and the tests.
use crate::config::Config;
use crate::geometry::Mesh;
use crate::io::ModelFormat;
use crate::Result;

/// An RGBA8 image, rows top to bottom, not premultiplied.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// What a render produces.
#[derive(Clone, Debug, PartialEq)]
pub enum Output {
    Raster(Image),
    Svg(String),
}

/// Render a parsed mesh with a validated config.
pub fn render(mesh: &Mesh, config: &Config) -> Result<Output> {
    let _ = (mesh, config);
    crate::bail!("render: not implemented yet")
}

/// Parse the model and the JSON config, then render.
pub fn render_model(format: ModelFormat, bytes: &[u8], config_json: &str) -> Result<Output> {
    let config = Config::from_json(config_json)?;
    let mesh = crate::io::load(format, bytes)?;
    render(&mesh, &config)
}
