//! The render entry points shared by the plugin, the CLI and the tests.
use crate::config::{Config, OutputFormat};
use crate::geometry::Mesh;
use crate::graph::{Buffer, Observer};
use crate::io::ModelFormat;
use crate::{frame, Result};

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

impl Output {
    pub fn into_image(self) -> Option<Image> {
        match self {
            Output::Raster(img) => Some(img),
            Output::Svg(_) => None,
        }
    }

    /// The Typst plugin's answer (see `src/plugin.rs`): the RGBA8 pixels,
    /// then width and height (u32 LE) and `RGBA`; or the SVG text, then
    /// `SVG `. The tag and sizes go after the pixels, so the image is the
    /// answer grown by 12 bytes, not copied behind a header (bunny render of
    /// a cached model 500² 12.012 → 11.997 M wasm fuel, 2000² 94.53 →
    /// 94.28 M).
    pub fn into_answer(self) -> Vec<u8> {
        match self {
            Output::Raster(image) => {
                let mut out = image.rgba;
                out.reserve_exact(12);
                out.extend_from_slice(&image.width.to_le_bytes());
                out.extend_from_slice(&image.height.to_le_bytes());
                out.extend_from_slice(ANSWER_RGBA);
                out
            }
            Output::Svg(svg) => {
                let mut out = svg.into_bytes();
                out.extend_from_slice(ANSWER_SVG);
                out
            }
        }
    }
}

/// The tag ending a raster answer of the plugin ([`Output::into_answer`]).
pub const ANSWER_RGBA: &[u8; 4] = b"RGBA";
/// The tag ending a vector answer of the plugin.
pub const ANSWER_SVG: &[u8; 4] = b"SVG ";

/// A plugin answer read back ([`read_answer`]).
#[derive(Debug, PartialEq)]
pub enum Answer<'a> {
    Raster {
        width: u32,
        height: u32,
        rgba: &'a [u8],
    },
    Svg(&'a [u8]),
}

/// Split a plugin answer by its tag; `None` if it has none or its sizes do
/// not match its pixels.
pub fn read_answer(answer: &[u8]) -> Option<Answer<'_>> {
    let (body, tag) = answer.split_last_chunk::<4>()?;
    if tag == ANSWER_SVG {
        return Some(Answer::Svg(body));
    }
    if tag != ANSWER_RGBA {
        return None;
    }
    let (rgba, size) = body.split_last_chunk::<8>()?;
    let width = u32::from_le_bytes([size[0], size[1], size[2], size[3]]);
    let height = u32::from_le_bytes([size[4], size[5], size[6], size[7]]);
    (rgba.len() as u64 == width as u64 * height as u64 * 4).then_some(Answer::Raster {
        width,
        height,
        rgba,
    })
}

/// Render a parsed mesh with a validated config.
pub fn render(mesh: &Mesh, config: &Config) -> Result<Output> {
    render_with(mesh, config, None)
}

/// Render, showing every intermediate plane to `observer` (runs serially).
pub fn render_observed(mesh: &Mesh, config: &Config, observer: &mut Observer) -> Result<Output> {
    render_with(mesh, config, Some(observer))
}

fn render_with(mesh: &Mesh, config: &Config, observer: Option<&mut Observer>) -> Result<Output> {
    if config.format == OutputFormat::Svg {
        // Vector output has no pass graph and no pixel planes (an observer
        // has nothing to see).
        return crate::probe::within("svg", || crate::svg::render(mesh, config)).map(Output::Svg);
    }
    let (size, plan) = crate::probe::within("build", || {
        let f = frame::build(mesh, config)?;
        Ok::<_, crate::Error>((f.graph.frame, f.graph.compile()?))
    })?;
    let mut out = match observer {
        Some(obs) => plan.execute_observed(obs)?,
        None => plan.execute()?,
    };
    match out.pop() {
        Some(Buffer::Rgba8(rgba)) => Ok(Output::Raster(Image {
            width: size.width,
            height: size.height,
            rgba,
        })),
        _ => crate::bail!("render: the presented plane is not an RGBA8 image"),
    }
}

/// Parse the model and the JSON config, then render.
pub fn render_model(format: ModelFormat, bytes: &[u8], config_json: &str) -> Result<Output> {
    let config = Config::from_json(config_json)?;
    let mesh = crate::io::load(format, bytes)?;
    render(&mesh, &config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_read_back_as_laid_out() {
        let rgba: Vec<u8> = (0..2 * 3 * 4).map(|i| i as u8).collect();
        let image = Image {
            width: 2,
            height: 3,
            rgba: rgba.clone(),
        };
        let answer = Output::Raster(image).into_answer();
        assert_eq!(answer.len(), rgba.len() + 12);
        assert_eq!(&answer[answer.len() - 4..], b"RGBA");
        assert_eq!(
            read_answer(&answer),
            Some(Answer::Raster {
                width: 2,
                height: 3,
                rgba: &rgba
            })
        );
        let svg = Output::Svg("<svg/>".into()).into_answer();
        assert_eq!(svg, b"<svg/>SVG ");
        assert_eq!(read_answer(&svg), Some(Answer::Svg(b"<svg/>")));
        // Sizes that do not match the pixels, no tag, too short: none.
        let mut wrong = answer.clone();
        wrong.remove(0);
        assert_eq!(read_answer(&wrong), None);
        assert_eq!(read_answer(&rgba), None);
        assert_eq!(read_answer(b"RGBA"), None);
        assert_eq!(read_answer(b"GBA"), None);
    }
}
