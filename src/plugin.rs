//! The Typst plugin entry points (wasm-minimal-protocol): `render` and `info`.
//!
//! Both take the same four byte arguments, all from `typst/maquette.typ`:
//! 1. the model format, `stl`, `obj` or `ply`;
//! 2. the model file's bytes;
//! 3. the options as a JSON object (keys as in the reference);
//! 4. how the document passed the model: `bytes` or `str` (a model read
//!    without `encoding: none`), so a parse error can say what to change.
//!
//! `render` answers with a buffer the wrapper turns into an `image`, its
//! last four bytes a tag saying what it is:
//! - width·height·4 bytes of RGBA8, rows top to bottom, not premultiplied
//!   (Typst's `rgba8` encoding; no PNG encoding in the plugin, see
//!   DESIGN.md "Speed rules"), then width and height (u32 LE) and `RGBA`;
//! - the SVG document in UTF-8, then `SVG `.
//!
//! (`Output::into_answer` lays it out, `render::read_answer` reads it back.)
//!
//! `info` answers with the info dictionary as a JSON object.
//!
//! A parsed model stays cached in the instance (bounded, keyed by its bytes),
//! so rendering one file several times in a document parses it once.
//!
//! Every failure is an `Err(String)` with the library's message, which Typst
//! shows as "plugin errored with: …". Nothing here panics: a panic would be a
//! wasm trap, which Typst reports without our message.

// The protocol macros declare the `typst_env` imports in an `extern` block and
// call them: the only unsafe code of the crate, and generated, not written.
#![allow(unsafe_code)]
// Off wasm32 the entry points are plain functions nothing calls.
#![cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]

use std::cell::RefCell;

use crate::config::Config;
use crate::geometry::Mesh;
use crate::{ModelFormat, Output};

#[cfg(target_arch = "wasm32")]
wasm_minimal_protocol::initiate_protocol!();

/// Render the model with the options; see the module doc for the answer's layout.
#[cfg_attr(target_arch = "wasm32", wasm_minimal_protocol::wasm_func)]
fn render(format: &[u8], model: &[u8], config: &[u8], source: &[u8]) -> Result<Vec<u8>, String> {
    let request = Request::parse(format, config, source)?;
    // As `render_model`: the options first, then the model.
    let config = Config::from_json(request.config).map_err(|err| err.to_string())?;
    with_mesh(&request, model, |mesh| crate::render(mesh, &config)).map(Output::into_answer)
}

/// The info dictionary of the model (with the options' resolved camera) as JSON.
#[cfg_attr(target_arch = "wasm32", wasm_minimal_protocol::wasm_func)]
fn info(format: &[u8], model: &[u8], config: &[u8], source: &[u8]) -> Result<Vec<u8>, String> {
    let request = Request::parse(format, config, source)?;
    // As `info::info_json`: info does not render, so options of features not
    // built yet are accepted (tests/wasm.rs checks the two stay equal).
    let config = Config::parse_json(request.config).map_err(|err| err.to_string())?;
    with_mesh(&request, model, |mesh| crate::info::info(mesh, &config))
        .map(|info| serde_json::Value::Object(info).to_string().into_bytes())
}

/// Run `f` on the parsed model, parsing it only if this instance has not
/// already: Typst keeps one plugin instance per compilation, and a document
/// often renders the same file several times. Measured in wasmi: the bunny
/// at 64², 394 M fuel with the parse, 61 M from the cache.
fn with_mesh<T>(
    request: &Request,
    model: &[u8],
    f: impl FnOnce(&Mesh) -> crate::Result<T>,
) -> Result<T, String> {
    let load = || crate::io::load(request.format, model).map_err(|err| request.explain(err));
    MESHES.with(|cache| match cache.try_borrow_mut() {
        Ok(mut cache) => cache.with(request.format, model, load, f),
        // Only a re-entrant call could find the cache borrowed; parse afresh.
        Err(_) => f(&load()?).map_err(|err| err.to_string()),
    })
}

thread_local! {
    /// The models parsed by this instance (wasm32 has one thread: a global).
    static MESHES: RefCell<MeshCache> = const { RefCell::new(MeshCache { entries: Vec::new(), bytes: 0 }) };
}

/// At most this many models are kept...
const CACHE_ENTRIES: usize = 8;
/// ...taking at most this much memory (file bytes plus mesh arrays), so a
/// document with many large models does not grow the wasm heap without end.
/// 192 MiB keeps a 1M-triangle STL (50 MB file, ~70 MB with its mesh):
/// each further render of it then costs ~0.2 G fuel instead of ~3.8 G
/// (parse and normals again), from `maquette bench`'s torus case.
const CACHE_BYTES: usize = 192 << 20;

/// Parsed models keyed by their format and their bytes (compared in full,
/// so a hit is never a collision), most recently used last.
struct MeshCache {
    entries: Vec<CachedMesh>,
    /// The sum of the entries' `bytes`.
    bytes: usize,
}

struct CachedMesh {
    format: ModelFormat,
    model: Vec<u8>,
    mesh: Mesh,
    /// Memory this entry holds.
    bytes: usize,
}

impl MeshCache {
    fn with<T>(
        &mut self,
        format: ModelFormat,
        model: &[u8],
        load: impl FnOnce() -> Result<Mesh, String>,
        f: impl FnOnce(&Mesh) -> crate::Result<T>,
    ) -> Result<T, String> {
        let hit = self
            .entries
            .iter()
            .position(|e| e.format == format && same_bytes(&e.model, model));
        if let Some(i) = hit {
            let entry = self.entries.remove(i);
            self.entries.push(entry);
        } else {
            let mesh = load()?;
            let bytes = model.len() + mesh_bytes(&mesh);
            if bytes > CACHE_BYTES {
                return f(&mesh).map_err(|err| err.to_string());
            }
            while !self.entries.is_empty()
                && (self.entries.len() >= CACHE_ENTRIES || self.bytes + bytes > CACHE_BYTES)
            {
                let evicted = self.entries.remove(0);
                self.bytes -= evicted.bytes;
            }
            self.bytes += bytes;
            self.entries.push(CachedMesh {
                format,
                model: model.to_vec(),
                mesh,
                bytes,
            });
        }
        match self.entries.last() {
            Some(entry) => f(&entry.mesh).map_err(|err| err.to_string()),
            None => Err("maquette: the model cache lost its entry".into()),
        }
    }
}

/// `a == b`, 32 bytes a test: the slice comparison compiles to a
/// byte-wise `memcmp` in wasm, 450 M fuel to recognise a cached 50 MB STL;
/// eight bytes a test, the bunny's 206 KB took 0.21 M fuel a render, four
/// words folded into one test 0.12 M.
fn same_bytes(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    // `chunks_exact(32)` yields 32-byte chunks only, so the conversions hold.
    let word = |c: &[u8], k: usize| {
        <[u8; 8]>::try_from(&c[8 * k..8 * k + 8]).map_or(0, u64::from_ne_bytes)
    };
    let (a32, b32) = (a.chunks_exact(32), b.chunks_exact(32));
    let tails_equal = a32.remainder() == b32.remainder();
    tails_equal
        && a32
            .zip(b32)
            .all(|(x, y)| (0..4).fold(0, |d, k| d | (word(x, k) ^ word(y, k))) == 0)
}

/// The memory of a mesh's arrays.
fn mesh_bytes(mesh: &Mesh) -> usize {
    use std::mem::size_of_val;
    let opt = |v: &Option<Vec<[f32; 3]>>| v.as_deref().map_or(0, size_of_val);
    let ids = |v: &Option<Vec<u16>>| v.as_deref().map_or(0, size_of_val);
    let names = |v: &[String]| v.iter().map(String::len).sum::<usize>();
    size_of_val(mesh.positions.as_slice())
        + size_of_val(mesh.indices.as_slice())
        + opt(&mesh.normals)
        + opt(&mesh.vertex_colors)
        + opt(&mesh.face_colors)
        + ids(&mesh.face_groups)
        + ids(&mesh.face_materials)
        + names(&mesh.group_names)
        + names(&mesh.material_names)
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
        Ok(Request {
            format,
            config,
            from_str,
        })
    }

    /// The loader's message, plus what to change when a binary format was
    /// read as text (Typst's `read` defaults to UTF-8 text).
    fn explain(&self, err: crate::Error) -> String {
        let binary_capable = matches!(self.format, ModelFormat::Stl | ModelFormat::Ply);
        if self.from_str && binary_capable {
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

#[cfg(test)]
mod tests {
    use super::same_bytes;

    #[test]
    fn same_bytes_finds_every_difference() {
        for len in [0usize, 1, 7, 8, 31, 32, 33, 64, 100] {
            let a: Vec<u8> = (0..len).map(|i| (i * 37 % 251) as u8).collect();
            assert!(same_bytes(&a, &a.clone()), "{len} bytes");
            for at in 0..len {
                let mut b = a.clone();
                b[at] ^= 0x10;
                assert!(!same_bytes(&a, &b), "{len} bytes, byte {at} differs");
            }
            assert!(!same_bytes(&a, &a[..len.saturating_sub(1)]) || len == 0);
        }
    }
}
