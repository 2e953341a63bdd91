//! The built Typst plugin: its imports, native-vs-wasm parity, and errors (never traps) on bad input.
//!
//! The plugin is `typst/maquette.wasm` (or `$MAQUETTE_WASM`), which
//! `bash scripts/build.sh wasm` rebuilds from this source; `scripts/test.sh`
//! does so before `cargo test`. It runs in wasmi, the engine Typst uses,
//! through `maquette::wasm_runner` (a host of the same protocol).
#![cfg(feature = "cli")]

use std::path::PathBuf;

use maquette::wasm_runner::{self, Call, CallError, WasmPlugin};
use maquette::{ModelFormat, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn wasm_path() -> PathBuf {
    std::env::var_os("MAQUETTE_WASM")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("typst/maquette.wasm"))
}

fn wasm_bytes() -> Vec<u8> {
    let path = wasm_path();
    std::fs::read(&path).unwrap_or_else(|err| {
        panic!(
            "cannot read the plugin {} ({err}): build it with `bash scripts/build.sh wasm`",
            path.display()
        )
    })
}

fn plugin() -> WasmPlugin {
    WasmPlugin::load(&wasm_bytes()).expect("the plugin loads in wasmi")
}

fn model(name: &str) -> Vec<u8> {
    let path = repo().join("../shared/models").join(name);
    std::fs::read(&path).unwrap_or_else(|err| panic!("cannot read {}: {err}", path.display()))
}

fn format_of(name: &str) -> ModelFormat {
    ModelFormat::from_path(name).expect("a model name with a known extension")
}

/// Call `render` as the Typst wrapper does (the model given as bytes).
fn wasm_render(plugin: &mut WasmPlugin, format: &str, model: &[u8], config: &str) -> Call {
    plugin
        .call(
            "render",
            &[format.as_bytes(), model, config.as_bytes(), b"bytes"],
        )
        .expect("render is callable")
}

/// Split the plugin's raster answer into (width, height, pixels), as
/// `typst/maquette.typ` reads it: the pixels, width, height (u32 LE), `RGBA`.
fn decode_raster(answer: &[u8]) -> (u32, u32, &[u8]) {
    let n = answer.len();
    assert!(n >= 12, "answer of {n} bytes is shorter than its trailer");
    assert_eq!(
        &answer[n - 4..],
        b"RGBA",
        "a raster answer ends with the RGBA tag"
    );
    let u32_at = |at: usize| {
        u32::from_le_bytes([answer[at], answer[at + 1], answer[at + 2], answer[at + 3]])
    };
    let (w, h) = (u32_at(n - 12), u32_at(n - 8));
    let pixels = &answer[..n - 12];
    assert_eq!(
        pixels.len(),
        w as usize * h as usize * 4,
        "{w}×{h} RGBA8 pixels before the trailer"
    );
    (w, h, pixels)
}

/// Expect an error message, not a trap.
fn expect_error(call: Call, what: &str) -> String {
    match call.output {
        Err(CallError::Errored(message)) => {
            assert!(
                !message.trim().is_empty(),
                "{what}: the error message is empty"
            );
            message
        }
        Err(other) => panic!("{what}: expected an error message, got {other}"),
        Ok(bytes) => panic!("{what}: expected an error, got {} bytes", bytes.len()),
    }
}

#[test]
fn imports_only_typst_env() {
    let imports = wasm_runner::imports(&wasm_bytes()).expect("the plugin is a wasm module");
    let foreign: Vec<_> = imports
        .iter()
        .filter(|(module, _)| module != "typst_env")
        .collect();
    assert!(
        foreign.is_empty(),
        "Typst provides only typst_env, but the plugin also imports {foreign:?}"
    );
    let names: Vec<_> = imports.iter().map(|(_, name)| name.as_str()).collect();
    for needed in [
        "wasm_minimal_protocol_write_args_to_buffer",
        "wasm_minimal_protocol_send_result_to_host",
    ] {
        assert!(
            names.contains(&needed),
            "the plugin does not import {needed}: {names:?}"
        );
    }
}

#[test]
fn exports_the_wrapper_functions() {
    let functions = plugin().functions();
    for needed in ["render", "info"] {
        assert!(
            functions.iter().any(|f| f == needed),
            "no export {needed:?} in {functions:?}"
        );
    }
}

/// The wasm render is byte for byte the native one.
fn assert_parity(name: &str, config: &str) {
    assert_parity_of(name, format_of(name), &model(name), config);
}

/// [`assert_parity`] of the model `bytes` (called `name` in messages).
fn assert_parity_of(name: &str, format: ModelFormat, bytes: &[u8], config: &str) {
    let native = maquette::render_model(format, bytes, config)
        .unwrap_or_else(|err| panic!("native render of {name} with {config}: {err}"));
    let Output::Raster(native) = native else {
        panic!("{name} with {config}: expected a raster image")
    };

    let mut plugin = plugin();
    let call = wasm_render(
        &mut plugin,
        &format.name().to_ascii_lowercase(),
        bytes,
        config,
    );
    let (fuel, wall, memory) = (call.fuel, call.wall, call.memory_bytes);
    let answer = call
        .into_result()
        .unwrap_or_else(|err| panic!("wasm render of {name} with {config}: {err}"));
    let (w, h, pixels) = decode_raster(&answer);
    eprintln!(
        "{name} {config}: {w}×{h}, {:.1} M fuel, {:.0} ms in wasmi, {:.1} MiB of linear memory",
        fuel as f64 / 1e6,
        wall.as_secs_f64() * 1e3,
        memory as f64 / (1 << 20) as f64
    );
    assert_eq!(
        (w, h),
        (native.width, native.height),
        "{name} with {config}: sizes differ"
    );
    if pixels != native.rgba.as_slice() {
        let differing = pixels
            .chunks(4)
            .zip(native.rgba.chunks(4))
            .filter(|(a, b)| a != b)
            .count();
        panic!(
            "{name} with {config}: {differing} of {} pixels differ between wasm and native \
             (is {} built from this source? `bash scripts/build.sh wasm` rebuilds it)",
            w * h,
            wasm_path().display()
        );
    }
}

/// A binary STL of a smooth closed surface, a sphere of `around` ×
/// `across` quads, two triangles each.
fn sphere_stl(around: u32, across: u32) -> Vec<u8> {
    let point = |i: u32, j: u32| {
        let u = std::f32::consts::TAU * i as f32 / around as f32;
        let v = std::f32::consts::PI * j as f32 / across as f32;
        [v.sin() * u.cos(), v.sin() * u.sin(), v.cos()]
    };
    let mut tris = Vec::new();
    for j in 0..across {
        for i in 0..around {
            let [a, b, c, d] = [
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            ];
            tris.extend([[a, c, b], [a, d, c]]);
        }
    }
    let mut stl = vec![0u8; 80];
    stl.extend((tris.len() as u32).to_le_bytes());
    for t in &tris {
        stl.extend([0u8; 12]);
        for c in t.iter().flatten() {
            stl.extend(c.to_le_bytes());
        }
        stl.extend([0u8; 2]);
    }
    stl
}

/// A mesh large enough for the native shading to load its triangles ahead
/// (`passes::shade`, from 65,536 triangles): the same bytes as the plugin,
/// which does not.
#[test]
fn parity_of_a_large_mesh() {
    let stl = sphere_stl(256, 130);
    assert!(
        stl.len() > 84 + 50 * 65_536,
        "more triangles than the threshold"
    );
    assert_parity_of(
        "a 66,560-triangle sphere",
        ModelFormat::Stl,
        &stl,
        r#"{"width": 160, "height": 120}"#,
    );
}

#[test]
fn parity_cube_stl_default() {
    assert_parity("cube.stl", "{}");
}

#[test]
fn parity_bunny_antialias_off() {
    assert_parity("bunny.obj", r#"{"up": [0, 1, 0], "antialias": 0}"#);
}

#[test]
fn parity_bunny_fxaa() {
    assert_parity("bunny.obj", r#"{"up": [0, 1, 0], "antialias": 1}"#);
}

#[test]
fn parity_bunny_supersampled() {
    assert_parity("bunny.obj", r#"{"up": [0, 1, 0], "antialias": 2}"#);
}

#[test]
fn parity_rubi_blender_ply() {
    assert_parity(
        "rubi_blender.ply",
        r#"{"azimuth": 45, "elevation": 25, "distance": 8.7}"#,
    );
}

/// Cel, Gooch, normal shading and `sss` on the lanes path: the bands'
/// rounding up (`F4::ceil`: wasm's `f32x4.ceil` against `libm::ceilf`), the
/// file's colours added in Gooch, a positional light, the normal's colour
/// decoded by table at 4 × 4 samples, the reference's `sss` example (its
/// power 3.5 as x³·√x).
#[test]
fn parity_of_the_other_models_in_lanes() {
    assert_parity(
        "bunny.obj",
        r#"{"up": [0, 1, 0], "shading": "cel", "cel_bands": 3, "specular": 0.6,
            "lights": [{"type": "positional", "vector": [-0.1, 0.14, -0.04], "intensity": 2}]}"#,
    );
    assert_parity(
        "rubi_blender.ply",
        r#"{"azimuth": 45, "elevation": 25, "shading": "gooch", "projection": "orthographic"}"#,
    );
    assert_parity(
        "teapot.obj",
        r#"{"up": [0, 1, 0], "shading": "normal", "antialias": 4, "width": 160, "height": 120}"#,
    );
    assert_parity(
        "bunny.obj",
        r##"{"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "sss": {"intensity": 4, "power": 3.5, "distortion": 0.2},
            "lights": [{"type": "positional", "vector": [-0.1, 0.14, -0.04], "color": "#ff0000", "intensity": 3}]}"##,
    );
}

/// The passes after shading that work in lanes (stroke, transparency with
/// its fragments lit a span at a time, the premultiplied resolve at 4 × 4
/// samples): the reference's per-group crankshaft, smaller, one of its
/// translucent pistons stroked too.
#[test]
fn parity_crankshaft_strokes_and_translucent_groups() {
    assert_parity(
        "crankshaft.obj",
        r##"{"camera": [-100, -100, 500], "up": [0, -1, 0], "zoom": 1.25, "width": 203, "height": 150,
            "color": "#777777", "antialias": 4, "highlight": {
            "Model__Crankshaft": {"color": "#cc0000", "stroke": "#ffffff", "stroke_width": 0.5},
            "Model__Piston_A": {"color": "#88ccff", "opacity": 0.3, "stroke": "#000000", "stroke_width": 1.5},
            "Model__Piston_C": {"color": "#88ccff", "opacity": 0.3}}}"##,
    );
}

/// The wireframe pass's lines over the solid, four samples at a time (an
/// odd width: a tile's last samples one at a time).
#[test]
fn parity_teapot_solid_and_wireframe() {
    assert_parity(
        "teapot.obj",
        r#"{"up": [0, 1, 0], "mode": "solid+wireframe", "wireframe": {"width": 0.3},
            "antialias": 2, "width": 201, "height": 157}"#,
    );
}

/// X-ray: translucent front faces over opaque back faces, at one sample a pixel.
#[test]
fn parity_bunny_xray() {
    assert_parity(
        "bunny.obj",
        r#"{"up": [0, 1, 0], "mode": "x-ray", "width": 240, "height": 200}"#,
    );
}

#[test]
fn info_parity_with_native() {
    for name in ["cube.stl", "bunny.obj", "rubi_blender.ply"] {
        let format = format_of(name);
        let bytes = model(name);
        let native = maquette::info::info_json(format, &bytes, "{}")
            .unwrap_or_else(|err| panic!("native info of {name}: {err}"));
        let mut plugin = plugin();
        let answer = plugin
            .call(
                "info",
                &[
                    format.name().to_ascii_lowercase().as_bytes(),
                    &bytes,
                    b"{}",
                    b"bytes",
                ],
            )
            .expect("info is callable")
            .into_result()
            .unwrap_or_else(|err| panic!("wasm info of {name}: {err}"));
        assert_eq!(
            String::from_utf8(answer).expect("info is UTF-8 JSON"),
            native,
            "{name}: info differs"
        );
    }
}

#[test]
fn one_instance_renders_each_model_as_a_fresh_one() {
    // Typst keeps one plugin instance for a whole document, so whatever the
    // plugin keeps between calls must not leak into the next render.
    let (cube, bunny) = (model("cube.stl"), model("bunny.obj"));
    let config = r#"{"width": 64, "height": 48}"#;
    let mut plugin = plugin();
    let first = wasm_render(&mut plugin, "stl", &cube, config)
        .into_result()
        .expect("cube renders");
    let other = wasm_render(&mut plugin, "obj", &bunny, config)
        .into_result()
        .expect("bunny renders");
    let again = wasm_render(&mut plugin, "stl", &cube, config)
        .into_result()
        .expect("cube renders again");
    assert_eq!(
        first, again,
        "the same call gives the same bytes in one instance"
    );
    assert_ne!(first, other, "different models give different images");
    assert_eq!(decode_raster(&first).0, 64);
    assert_eq!(decode_raster(&first).1, 48);
}

#[test]
fn a_second_render_of_a_model_skips_the_parse() {
    let bunny = model("bunny.obj");
    let config = r#"{"width": 64, "height": 64, "antialias": 0}"#;
    let mut plugin = plugin();
    let first = wasm_render(&mut plugin, "obj", &bunny, config);
    let second = wasm_render(&mut plugin, "obj", &bunny, config);
    let (fuel1, fuel2) = (first.fuel, second.fuel);
    assert_eq!(
        first.into_result().expect("renders"),
        second.into_result().expect("renders again")
    );
    let info = plugin
        .call("info", &[b"obj", &bunny, b"{}", b"bytes"])
        .expect("callable");
    eprintln!(
        "bunny 64²: {:.1} M fuel parsed, {:.1} M cached; info when cached {:.1} M",
        fuel1 as f64 / 1e6,
        fuel2 as f64 / 1e6,
        info.fuel as f64 / 1e6
    );
    assert!(
        fuel2 * 2 < fuel1,
        "the second render ({fuel2} fuel) parsed again (first: {fuel1})"
    );
}

#[test]
fn the_cache_compares_the_whole_model() {
    // Same length, same format, one coordinate apart: not the same model.
    let a = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let b = b"v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n";
    let mut plugin = plugin();
    let mut info = |m: &[u8]| {
        plugin
            .call("info", &[b"obj", m, b"{}", b"bytes"])
            .expect("callable")
            .into_result()
            .expect("info")
    };
    let (ia, ib, ia2) = (info(a), info(b), info(a));
    assert_ne!(ia, ib);
    assert_eq!(ia, ia2);
}

#[test]
fn garbage_models_are_errors_not_traps() {
    let mut plugin = plugin();
    let garbage: Vec<u8> = (0..4096u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    let cases: [(&str, &[u8]); 9] = [
        ("stl", b""),
        ("obj", b""),
        ("ply", b""),
        ("stl", &garbage),
        ("obj", &garbage),
        ("ply", &garbage),
        // A binary STL header announcing a billion triangles it does not have.
        ("stl", &[&[0u8; 80][..], &1_000_000_000u32.to_le_bytes()].concat()),
        ("ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nend_header\n"),
        ("obj", b"v 0 0 0\nf 1 2 99999999999\n"),
    ];
    for (format, bytes) in cases {
        let what = format!("{format} model of {} bytes", bytes.len());
        expect_error(wasm_render(&mut plugin, format, bytes, "{}"), &what);
        // Info may describe an empty model (OBJ skips lines it does not
        // know), but never traps.
        let info = plugin
            .call("info", &[format.as_bytes(), bytes, b"{}", b"bytes"])
            .expect("info is callable");
        if let Err(err @ (CallError::Trapped(_) | CallError::Protocol(_))) = &info.output {
            panic!("info of {what}: {err}");
        }
    }
}

#[test]
fn bad_options_are_errors_with_the_library_message() {
    let cube = model("cube.stl");
    let mut plugin = plugin();
    for config in [
        "{",
        "[1, 2]",
        r#"{"antialias": "lots"}"#,
        r#"{"no_such_option": 1}"#,
        r#"{"width": -3}"#,
    ] {
        let message = expect_error(wasm_render(&mut plugin, "stl", &cube, config), config);
        let native = maquette::render_model(ModelFormat::Stl, &cube, config)
            .expect_err("the native render rejects the same options");
        assert_eq!(
            message,
            native.to_string(),
            "the plugin passes the library's message on unchanged"
        );
    }
}

#[test]
fn bad_protocol_arguments_are_errors() {
    let cube = model("cube.stl");
    let mut plugin = plugin();
    let message = expect_error(
        plugin
            .call("render", &[b"step", &cube, b"{}", b"bytes"])
            .expect("callable"),
        "unknown format",
    );
    assert!(message.contains("\"stl\", \"obj\" or \"ply\""), "{message}");
    let message = expect_error(
        plugin
            .call("render", &[b"stl", &cube, &[0xff, 0xfe], b"bytes"])
            .expect("callable"),
        "options that are not UTF-8",
    );
    assert!(message.contains("UTF-8"), "{message}");
}

#[test]
fn a_binary_model_read_as_text_says_to_use_encoding_none() {
    let mut plugin = plugin();
    let not_stl = b"solid but not really\nthis is no facet\n";
    for source in [&b"str"[..], b"bytes"] {
        let call = plugin
            .call("render", &[b"stl", not_stl, b"{}", source])
            .expect("callable");
        let message = expect_error(call, "broken STL");
        assert_eq!(
            message.contains("encoding: none"),
            source == b"str",
            "the hint is given exactly when the model came as a string: {message}"
        );
    }
}

#[test]
fn the_corpus_never_traps() {
    // Every real-world file, broken ones included, gives info and a render,
    // or an error message, in wasm (where an allocation sized from a lying
    // count would trap). The render is tiny and reuses the parse of `info`.
    let corpus = repo().join("../shared/corpus");
    let mut plugin = plugin();
    let mut files = 0;
    for dir in ["stl", "obj", "ply"] {
        let entries =
            std::fs::read_dir(corpus.join(dir)).expect("the corpus is at ../shared/corpus");
        let mut paths: Vec<_> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for path in paths {
            let name = path.to_string_lossy().into_owned();
            let Some(format) = ModelFormat::from_path(&name) else {
                continue;
            };
            let bytes = std::fs::read(&path).expect("readable corpus file");
            let format = format.name().to_ascii_lowercase();
            let tiny = br#"{"width": 32, "height": 32, "antialias": 0}"#;
            for (function, config) in [("info", &b"{}"[..]), ("render", tiny)] {
                let call = plugin
                    .call(function, &[format.as_bytes(), &bytes, config, b"bytes"])
                    .expect("callable");
                if let Err(err @ (CallError::Trapped(_) | CallError::Protocol(_))) = &call.output {
                    panic!("{function} of {name}: {err}");
                }
            }
            files += 1;
        }
    }
    assert!(files >= 100, "only {files} corpus files found");
}

/// A module that brackets a loop with probe spans, as a `fuel-probe` build of
/// the plugin brackets its passes: the host books the loop's fuel and time to
/// the span.
#[test]
fn probe_spans_book_the_fuel_and_time_spent_inside_them() {
    let wat = r#"
        (module
          (import "typst_env" "wasm_minimal_protocol_write_args_to_buffer" (func $args (param i32)))
          (import "typst_env" "wasm_minimal_protocol_send_result_to_host" (func $send (param i32 i32)))
          (import "maquette_probe" "span" (func $span (param i32 i32 i32)))
          (memory (export "memory") 1)
          (data (i32.const 0) "shade")
          (func (export "render") (result i32) (local $i i32)
            (call $span (i32.const 0) (i32.const 5) (i32.const 1))
            (loop $l
              (local.set $i (i32.add (local.get $i) (i32.const 1)))
              (br_if $l (i32.lt_u (local.get $i) (i32.const 1000))))
            (call $span (i32.const 0) (i32.const 5) (i32.const 0))
            (call $send (i32.const 0) (i32.const 0))
            (i32.const 0)))
    "#;
    let wasm = wat::parse_str(wat).expect("valid wat");
    let mut plugin = WasmPlugin::load(&wasm).expect("loads");
    let call = plugin.call("render", &[]).expect("calls");
    assert_eq!(call.spans.len(), 1);
    let span = &call.spans[0];
    assert_eq!(span.name, "shade");
    // About 4 instructions an iteration; the span holds nearly all of the call.
    assert!(
        span.fuel >= 1000 && span.fuel < call.fuel,
        "{} of {}",
        span.fuel,
        call.fuel
    );
    // And its time: some, within the call's.
    assert!(
        span.wall > std::time::Duration::ZERO && span.wall <= call.wall,
        "{:?} of {:?}",
        span.wall,
        call.wall
    );
}

#[test]
fn the_interpreter_floor_loop_charges_ten_fuel_an_iteration() {
    // The bench divides the loop's time by its fuel: the fuel must be the
    // loop's, 10 units an iteration (load, add, xor, store, counter, branch
    // and their address arithmetic, as wasmi fuses them), plus a constant.
    let (small, _) = wasm_runner::interpreter_floor(1_000, 1).unwrap();
    let (large, wall) = wasm_runner::interpreter_floor(3_000, 2).unwrap();
    assert_eq!(large - small, 20_000, "fuel {small} and {large}");
    assert!(wall.as_nanos() > 0);
}

#[test]
fn a_plugin_loaded_as_typst_runs_it_gives_the_same_answer_without_fuel() {
    // The bench times first calls without metering, as Typst runs plugins:
    // the answer must be the metered one's, byte for byte, and no fuel is
    // counted.
    let wasm = wasm_bytes();
    let bunny = model("bunny.obj");
    let config = r#"{"width":64,"height":48}"#;
    let metered = wasm_render(&mut plugin(), "obj", &bunny, config);
    let mut typst = WasmPlugin::load_as_typst(&wasm).expect("loads without metering");
    let unmetered = wasm_render(&mut typst, "obj", &bunny, config);
    assert!(metered.fuel > 1_000_000, "fuel {}", metered.fuel);
    assert_eq!(unmetered.fuel, 0);
    assert!(unmetered.wall > std::time::Duration::ZERO);
    let (a, b) = (
        metered.into_result().unwrap(),
        unmetered.into_result().unwrap(),
    );
    assert_eq!(decode_raster(&a).0, 64);
    assert!(a == b, "the unmetered render differs");
    // And an error is still an error, with its message.
    let bad = wasm_render(&mut typst, "obj", &bunny, r#"{"widht":64}"#);
    match bad.output {
        Err(CallError::Errored(msg)) => assert!(msg.contains("widht"), "{msg}"),
        other => panic!("expected the config error, got {other:?}"),
    }
}
