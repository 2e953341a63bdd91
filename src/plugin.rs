//! The Typst plugin entry points (wasm-minimal-protocol): `render` and `info`.
//!
//! Both take the same four byte arguments, all from `typst/maquette.typ`:
//! 1. the model format, `stl`, `obj` or `ply`;
//! 2. the model file's bytes;
//! 3. the options as a JSON object (keys as in the reference);
//! 4. how the document passed the model: `bytes` or `str` (a model read
//!    without `encoding: none`), so a parse error can say what to change.
//!
//! `render` answers with a tagged buffer the wrapper turns into an `image`:
//! - `RGBA`, width (u32 LE), height (u32 LE), then width·height·4 bytes of
//!   RGBA8, rows top to bottom, not premultiplied (Typst's `rgba8` encoding;
//!   no PNG encoding in the plugin, see DESIGN.md "Speed rules");
//! - `SVG ` then the SVG document in UTF-8.
//!
//! `info` answers with the info dictionary as a JSON object.
//!
//! Every failure is an `Err(String)` with the library's message, which Typst
//! shows as "plugin errored with: …". Nothing here panics: a panic would be a
//! wasm trap, which Typst reports without our message.

// The protocol macros declare the `typst_env` imports in an `extern` block and
// call them: the only unsafe code of the crate, and generated, not written.
#![allow(unsafe_code)]
// Off wasm32 the entry points are plain functions nothing calls.
#![cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]

use crate::{ModelFormat, Output};

#[cfg(target_arch = "wasm32")]
wasm_minimal_protocol::initiate_protocol!();

/// Tag of a raster answer: followed by width, height (u32 LE) and RGBA8 pixels.
const TAG_RGBA: &[u8; 4] = b"RGBA";
/// Tag of a vector answer: followed by the SVG text.
const TAG_SVG: &[u8; 4] = b"SVG ";

/// Render the model with the options; see the module doc for the answer's layout.
#[cfg_attr(target_arch = "wasm32", wasm_minimal_protocol::wasm_func)]
fn render(format: &[u8], model: &[u8], config: &[u8], source: &[u8]) -> Result<Vec<u8>, String> {
    let request = Request::parse(format, config, source)?;
    let output = crate::render_model(request.format, model, request.config)
        .map_err(|err| request.explain(err, model))?;
    Ok(encode(output))
}

/// The info dictionary of the model (with the options' resolved camera) as JSON.
#[cfg_attr(target_arch = "wasm32", wasm_minimal_protocol::wasm_func)]
fn info(format: &[u8], model: &[u8], config: &[u8], source: &[u8]) -> Result<Vec<u8>, String> {
    let request = Request::parse(format, config, source)?;
    crate::info::info_json(request.format, model, request.config)
        .map(String::into_bytes)
        .map_err(|err| request.explain(err, model))
}

/// The arguments every entry point shares, decoded.
struct Request<'a> {
    format: ModelFormat,
    config: &'a str,
    /// The model came as a Typst string rather than bytes.
    from_str: bool,
}

impl<'a> Request<'a> {
    fn parse(format: &[u8], config: &'a [u8], source: &[u8]) -> Result<Request<'a>, String> {
        let format = std::str::from_utf8(format)
            .ok()
            .and_then(ModelFormat::from_name)
            .ok_or_else(|| {
                format!(
                    "unknown model format {:?}: expected \"stl\", \"obj\" or \"ply\"",
                    String::from_utf8_lossy(format)
                )
            })?;
        let config = std::str::from_utf8(config)
            .map_err(|err| format!("the options are not valid UTF-8 JSON ({err})"))?;
        let from_str = match source {
            b"str" => true,
            b"bytes" => false,
            other => {
                return Err(format!(
                    "unknown model source {:?}: expected \"bytes\" or \"str\"",
                    String::from_utf8_lossy(other)
                ))
            }
        };
        Ok(Request { format, config, from_str })
    }

    /// The library's message, plus what to change when a binary format was
    /// read as text (Typst's `read` defaults to UTF-8 text) and the model is
    /// what failed. Parsing again happens only on this error path.
    fn explain(&self, err: crate::Error, model: &[u8]) -> String {
        let binary_capable = matches!(self.format, ModelFormat::Stl | ModelFormat::Ply);
        if self.from_str && binary_capable && crate::io::load(self.format, model).is_err() {
            format!(
                "{err} (the {name} model was given as a string: read {name} files with \
                 `read(path, encoding: none)` so their bytes reach maquette unchanged)",
                name = self.format.name()
            )
        } else {
            err.to_string()
        }
    }
}

/// Lay the render out as the tagged buffer the wrapper decodes.
fn encode(output: Output) -> Vec<u8> {
    match output {
        Output::Raster(image) => {
            let mut out = Vec::with_capacity(12 + image.rgba.len());
            out.extend_from_slice(TAG_RGBA);
            out.extend_from_slice(&image.width.to_le_bytes());
            out.extend_from_slice(&image.height.to_le_bytes());
            out.extend_from_slice(&image.rgba);
            out
        }
        Output::Svg(svg) => {
            let mut out = Vec::with_capacity(4 + svg.len());
            out.extend_from_slice(TAG_SVG);
            out.extend_from_slice(svg.as_bytes());
            out
        }
    }
}
