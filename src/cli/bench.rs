//! `maquette bench`: the fixed suite natively (one thread, all threads) and as the wasm plugin in wasmi (fuel, ms, memory).
//!
//! Native figures are wall-clock medians of a render of the already parsed
//! model (`maquette::render`, which includes building the frame: normals,
//! binning, ...); the parse is timed on its own. Wasm figures come from
//! `typst/maquette.wasm` run by [`maquette::wasm_runner`], as Typst runs it:
//! fuel is wasmi's instruction count (deterministic, the figure to compare),
//! ms is wall time. Each cold call gets a fresh plugin instance, so linear
//! memory after the call is that render's peak.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::{json, Map, Value};

use maquette::config::Config;
use maquette::geometry::Mesh;
use maquette::render::{read_answer, Answer};
use maquette::wasm_runner::{interpreter_floor, WasmPlugin};
use maquette::{Error, ModelFormat, Output, Result};

use super::args::BenchArgs;
use super::meshes;

/// One render of the suite.
struct Case {
    name: String,
    /// File name of the model in `../shared/models`, or the generated torus.
    model: Model,
    options: Map<String, Value>,
    /// Heavy cases run fewer times: natively at most [`HEAVY_RUNS`], in
    /// wasm once (the torus's first call alone is 1.2 G fuel, seconds).
    heavy: bool,
}

#[derive(Clone, Copy)]
enum Model {
    File(&'static str),
    /// The generated 1,000,000-triangle torus (1000 × 500 quads).
    Torus,
}

/// The torus's tessellation: 1000 × 500 quads, 1,000,000 triangles.
pub(super) const TORUS: (u32, u32) = (1000, 500);

fn suite() -> Vec<Case> {
    let y_up = |mut o: Map<String, Value>| {
        o.insert("up".into(), json!([0, 1, 0]));
        o
    };
    let opts = |pairs: &[(&str, Value)]| -> Map<String, Value> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect()
    };
    let case = |name: &str, model, options, heavy| Case {
        name: name.to_string(),
        model,
        options,
        heavy,
    };
    let bunny = Model::File("bunny.obj");
    vec![
        case(
            "bunny 500² (default: FXAA, aa 1)",
            bunny,
            y_up(Map::new()),
            false,
        ),
        case(
            "teapot 500²",
            Model::File("teapot.obj"),
            y_up(Map::new()),
            false,
        ),
        case(
            "brain_skull 500²",
            Model::File("brain_skull.obj"),
            Map::new(),
            false,
        ),
        case("cube.stl 500²", Model::File("cube.stl"), Map::new(), false),
        case(
            "rubi_blender.ply 500²",
            Model::File("rubi_blender.ply"),
            Map::new(),
            false,
        ),
        case(
            "bunny 500² aa 0",
            bunny,
            y_up(opts(&[("antialias", json!(0))])),
            false,
        ),
        case(
            "bunny 500² aa 2",
            bunny,
            y_up(opts(&[("antialias", json!(2))])),
            false,
        ),
        case(
            "bunny 500² aa 4",
            bunny,
            y_up(opts(&[("antialias", json!(4))])),
            false,
        ),
        case(
            "bunny 2000² (FXAA)",
            bunny,
            y_up(opts(&[("width", json!(2000)), ("height", json!(2000))])),
            true,
        ),
        case(
            "bunny 2000² aa 4",
            bunny,
            y_up(opts(&[
                ("width", json!(2000)),
                ("height", json!(2000)),
                ("antialias", json!(4)),
            ])),
            true,
        ),
        case("torus 1M triangles 500²", Model::Torus, Map::new(), true),
        case(
            "bunny svg 500²",
            bunny,
            y_up(opts(&[("format", json!("svg"))])),
            false,
        ),
        // The reference's wireframe SVG example (its `width: 55%` is the
        // Typst display size, not the render's).
        case(
            "teapot wireframe svg",
            Model::File("teapot.obj"),
            y_up(opts(&[
                ("distance", json!(8)),
                ("auto_fit", json!(false)),
                ("background", json!("#ffffff")),
                ("wireframe", json!({"color": "#cc3333", "width": 0.1})),
                ("mode", json!("wireframe")),
                ("format", json!("svg")),
            ])),
            false,
        ),
        // The reference's slowest PNG examples, verbatim but for their
        // Typst display sizes: strokes, group opacity and 4 × 4 samples;
        // lines over the solid at 4 × 4; x-ray (translucent front faces).
        case(
            "crankshaft per-group (reference)",
            Model::File("crankshaft.obj"),
            opts(&[
                ("camera", json!([-100, -100, 500])),
                ("up", json!([0, -1, 0])),
                ("zoom", json!(1.25)),
                ("pan", json!([0, 0.08])),
                ("color", json!("#777777")),
                ("antialias", json!(4)),
                (
                    "highlight",
                    json!({
                        "Model__Crankshaft": {"color": "#cc0000", "stroke": "#ffffff", "stroke_width": 0.5},
                        "Model__Piston_A": {"color": "#88ccff", "opacity": 0.3},
                        "Model__Piston_C": {"color": "#88ccff", "opacity": 0.3},
                        "Model__Piston_D": {"color": "#88ccff", "opacity": 0.3},
                    }),
                ),
            ]),
            false,
        ),
        case(
            "teapot solid+wireframe (reference)",
            Model::File("teapot.obj"),
            y_up(opts(&[
                ("distance", json!(8)),
                ("antialias", json!(4)),
                ("mode", json!("solid+wireframe")),
                ("wireframe", json!({"width": 0.3})),
                ("zoom", json!(1.2)),
            ])),
            false,
        ),
        case(
            "brain_skull x-ray (reference)",
            Model::File("brain_skull.obj"),
            y_up(opts(&[
                ("azimuth", json!(270)),
                ("distance", json!(200)),
                (
                    "highlight",
                    json!({"Skull": {"color": "#e8e8e8"}, "Brain": {"color": "#ee69b4"}}),
                ),
                ("xray_opacity", json!(0.3)),
                ("mode", json!("x-ray")),
            ])),
            false,
        ),
        case(
            "brain_skull x-ray svg",
            Model::File("brain_skull.obj"),
            opts(&[
                ("mode", json!("x-ray")),
                ("xray_opacity", json!(0.3)),
                ("format", json!("svg")),
            ]),
            false,
        ),
    ]
    .into_iter()
    .chain([case(
        "bunny close-up, sss (reference)",
        bunny,
        y_up(opts(&[
            ("azimuth", json!(180)),
            ("distance", json!(0.25)),
            (
                "lights",
                json!([{"type": "positional", "vector": [-0.1, 0.14, -0.04], "color": "#ff0000", "intensity": 3.0}]),
            ),
            ("sss", json!({"intensity": 4, "power": 3.5, "distortion": 0.2})),
        ])),
        false,
    )])
    .chain(["gooch", "cel", "normal"].map(|shading| {
        // The reference's "Shading Models" close-up of the bunny, in the
        // models other than the default's.
        case(
            &format!("bunny close-up, shading {shading}"),
            bunny,
            y_up(opts(&[
                ("azimuth", json!(180)),
                ("distance", json!(0.25)),
                ("shading", json!(shading)),
            ])),
            false,
        )
    }))
    .collect()
}

/// What one case measured.
#[derive(Default)]
struct Row {
    name: String,
    triangles: usize,
    parse_ms: f64,
    one_thread_ms: f64,
    all_threads_ms: f64,
    /// Native one-thread and all-thread renders gave the same bytes.
    threads_agree: bool,
    /// The SVG document's size, for an SVG render.
    svg_bytes: Option<usize>,
    wasm: Option<WasmRow>,
}

struct WasmRow {
    /// The first call on a fresh instance: parse + render + lazy translation.
    first_fuel: u64,
    /// Parse + render (a later call, when the plugin does not cache).
    cold_fuel: u64,
    /// Wall time of the first call on a freshly loaded plugin (median over
    /// fresh loads): parse, render and wasmi's lazy translation of the
    /// functions the call reaches, as in every compile of a document in a
    /// new Typst process.
    first_ms: f64,
    /// The interpreter's floor beside those first calls: ns a unit of fuel
    /// of the cheapest loop there is ([`floor_ns_per_fuel`], median of one
    /// after each first call), so `first_fuel × floor_ns` is the least any
    /// call of that fuel could take on this host in that stretch.
    floor_ns: f64,
    /// Wall time of the later renders on the same instance (median).
    warm_ms: f64,
    /// Render only: fuel and how it was obtained.
    render_fuel: u64,
    render_via: &'static str,
    /// `info`: parse + measurements.
    info_fuel: u64,
    /// Linear memory after all calls: the peak of this model and config.
    memory_bytes: usize,
    /// Pixels where the plugin's image differs from the native render.
    differing: usize,
}

/// The repository root: where this binary was built, else the current directory.
pub(super) fn repo_root() -> PathBuf {
    let built = Path::new(env!("CARGO_MANIFEST_DIR"));
    if built.join("Cargo.toml").is_file() {
        return built.to_path_buf();
    }
    std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."))
}

pub(super) fn models_dir(root: &Path) -> Result<PathBuf> {
    let candidates = [root.join("../shared/models"), root.join("shared/models")];
    candidates
        .iter()
        .find(|dir| dir.join("bunny.obj").is_file())
        .cloned()
        .ok_or_else(|| {
            Error::new(format!(
                "cannot find the benchmark models: looked for bunny.obj in {}",
                candidates
                    .iter()
                    .map(|d| d.display().to_string())
                    .collect::<Vec<_>>()
                    .join(" and ")
            ))
        })
}

/// The model's format and bytes, as the plugin gets them.
fn model_bytes(
    model: Model,
    dir: &Path,
    torus: &mut Option<Vec<u8>>,
) -> Result<(ModelFormat, Vec<u8>)> {
    match model {
        Model::File(name) => {
            let path = dir.join(name);
            let format = ModelFormat::from_path(name)
                .ok_or_else(|| Error::new(format!("{name}: unknown model format")))?;
            let bytes = std::fs::read(&path)
                .map_err(|err| Error::new(format!("cannot read {}: {err}", path.display())))?;
            Ok((format, bytes))
        }
        Model::Torus => {
            let bytes = torus.get_or_insert_with(|| meshes::torus_stl(TORUS.0, TORUS.1));
            Ok((ModelFormat::Stl, bytes.clone()))
        }
    }
}

/// How long [`time_ms`] runs a case untimed before timing it.
const WARM_UP: std::time::Duration = std::time::Duration::from_millis(200);

pub(super) fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    match xs.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => xs[n / 2],
        n => 0.5 * (xs[n / 2 - 1] + xs[n / 2]),
    }
}

/// Median wall time of `runs` calls of `f`, after an untimed warm-up: calls
/// until [`WARM_UP`] has passed, one at least, so that a light case is timed
/// at the machine's steady state (clock ramped up, caches and allocator
/// warm). With a single warm-up call, the bunny's one-thread median moved
/// from 2.5 to 6.3 ms between runs of the suite on this 2-core machine.
pub(super) fn time_ms<T>(runs: usize, mut f: impl FnMut() -> Result<T>) -> Result<(f64, T)> {
    let warm = Instant::now();
    let mut last = f()?;
    while warm.elapsed() < WARM_UP {
        last = f()?;
    }
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        last = f()?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    Ok((median(times), last))
}

fn measure_native(
    case: &Case,
    mesh: &Mesh,
    config: &Config,
    runs: usize,
    pool: &rayon::ThreadPool,
) -> Result<(f64, f64, bool, Vec<u8>)> {
    // Laid out as the plugin's answer, to compare with it.
    let render = || maquette::render(mesh, config).map(Output::into_answer);
    let (one_ms, one_px) = pool.install(|| time_ms(runs, render))?;
    let (all_ms, all_px) = time_ms(runs, render)?;
    let agree = one_px == all_px;
    if !agree {
        eprintln!(
            "warning: {}: one thread and all threads rendered different bytes",
            case.name
        );
    }
    Ok((one_ms, all_ms, agree, all_px))
}

/// The plugin's fuel on a fresh metered instance: a first render (which
/// also pays wasmi's lazy translation of the functions it reaches), a
/// second render on the same instance, then `info` on it. Its times on
/// fresh instances without metering, as Typst runs plugins: the first
/// render of each of `runs` loads, then `runs` renders on the last.
fn measure_wasm(
    wasm: &[u8],
    format: ModelFormat,
    bytes: &[u8],
    options: &str,
    runs: usize,
    native: &[u8],
) -> Result<WasmRow> {
    let format_name = format.name().to_ascii_lowercase();
    let args: [&[u8]; 4] = [format_name.as_bytes(), bytes, options.as_bytes(), b"bytes"];
    let mut plugin = WasmPlugin::load(wasm)?;
    let first = plugin.call("render", &args)?;
    let first_fuel = first.fuel;
    let warm = plugin.call("render", &args)?;
    let warm_fuel = warm.fuel;
    warm.into_result()?;
    let info = plugin.call("info", &args)?;
    let info_fuel = info.fuel;
    let memory_bytes = info.memory_bytes;
    info.into_result()?;

    let mut first_ms = Vec::with_capacity(runs);
    let mut floor_ns = Vec::with_capacity(runs);
    let mut timed = None;
    for _ in 0..runs.max(1) {
        let mut fresh = WasmPlugin::load_as_typst(wasm)?;
        first_ms.push(fresh.call("render", &args)?.wall.as_secs_f64() * 1e3);
        floor_ns.push(floor_ns_per_fuel()?);
        timed = Some(fresh);
    }
    let mut warm_ms = Vec::with_capacity(runs);
    if let Some(mut timed) = timed {
        for _ in 0..runs.max(1) {
            let call = timed.call("render", &args)?;
            warm_ms.push(call.wall.as_secs_f64() * 1e3);
            call.into_result()?;
        }
    }
    let answer = first.into_result()?;
    let differing = match (read_answer(&answer), read_answer(native)) {
        (Some(Answer::Raster { rgba, .. }), Some(Answer::Raster { rgba: want, .. })) => {
            rgba.chunks(4)
                .zip(want.chunks(4))
                .filter(|(a, b)| a != b)
                .count()
                + rgba.len().abs_diff(want.len()) / 4
        }
        // An SVG answer (or a malformed one): the same bytes or not.
        _ => (answer[..] != *native) as usize,
    };

    // A render much cheaper than the first means the plugin cached the parsed model.
    let cached = (warm_fuel as f64) < 0.9 * first_fuel as f64;
    let (cold_fuel, render_fuel, render_via) = if cached {
        (first_fuel, warm_fuel, "cached")
    } else {
        (warm_fuel, warm_fuel.saturating_sub(info_fuel), "minus info")
    };
    Ok(WasmRow {
        first_fuel,
        cold_fuel,
        first_ms: median(first_ms),
        floor_ns: median(floor_ns),
        warm_ms: median(warm_ms),
        render_fuel,
        render_via,
        info_fuel,
        memory_bytes,
        differing,
    })
}

/// ns a unit of fuel of [`interpreter_floor`]'s loop on this host now, the
/// faster of two runs of 1 M iterations (10 M fuel, 30–40 ms).
fn floor_ns_per_fuel() -> Result<f64> {
    let (fuel, wall) = interpreter_floor(1_000_000, 2)?;
    Ok(wall.as_secs_f64() * 1e9 / fuel.max(1) as f64)
}

/// Native runs of a heavy case (2000², 1M triangles) at most. This 2-core
/// host's speed drifts from one stretch of seconds to the next: one
/// binary's torus, median of 30 renders, ranged from 52 to 63 ms over ten
/// runs, and a median of 3 takes whatever stretch it falls in. The heavy
/// cases' 11 runs add about 20 s to the suite.
const HEAVY_RUNS: usize = 11;

/// Renders of the cached model whose per-span times the "time per pass"
/// table takes the median of (the probe, light cases only).
const PASS_TIME_RUNS: usize = 5;

/// Run the suite and print (and write) the table.
pub fn run(args: &BenchArgs) -> Result<String> {
    let root = repo_root();
    let dir = models_dir(&root)?;
    let runs = args.runs.unwrap_or(if args.quick { 3 } else { 21 });
    let heavy_runs = if args.quick { 1 } else { runs.min(HEAVY_RUNS) };
    let wasm_runs = if args.quick { 1 } else { 3 };
    let wasm_path = args
        .wasm
        .as_ref()
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("typst/maquette.wasm"));
    let wasm = match std::fs::read(&wasm_path) {
        Ok(bytes) => Some(bytes),
        Err(err) if args.wasm.is_some() => {
            maquette::bail!("cannot read the plugin {}: {err}", wasm_path.display())
        }
        Err(_) => {
            eprintln!(
                "note: no plugin at {}: wasm columns left empty (build it with `bash scripts/build.sh wasm`)",
                wasm_path.display()
            );
            None
        }
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|err| Error::new(format!("cannot make a one-thread pool: {err}")))?;
    let threads = rayon::current_num_threads();

    // The extra options, applied over each case's own.
    let extra = super::options::options(&super::args::Common {
        sets: args.sets.clone(),
        ..Default::default()
    })
    .map_err(|failure| Error::new(failure.to_string()))?;

    let probe = match &args.passes {
        Some(path) => Some(
            std::fs::read(path)
                .map_err(|err| Error::new(format!("cannot read the probe plugin {path}: {err}")))?,
        ),
        None => None,
    };
    let mut per_pass = Vec::new();
    let mut pass_times = Vec::new();
    let mut first_call = Vec::new();
    let mut torus = None;
    let mut rows = Vec::new();
    for mut case in suite() {
        case.options.extend(extra.clone());
        if let Some(only) = &args.only {
            if !case.name.contains(only.as_str()) {
                continue;
            }
        }
        eprintln!("bench: {}", case.name);
        let n = if case.heavy { heavy_runs } else { runs };
        let (format, bytes) = model_bytes(case.model, &dir, &mut torus)?;
        let label = |err: Error| err.context(&case.name);
        let (parse_ms, mesh) = one
            .install(|| time_ms(n, || maquette::io::load(format, &bytes)))
            .map_err(label)?;
        let options = Value::Object(case.options.clone());
        let config = Config::from_value(&options).map_err(label)?;
        let (one_ms, all_ms, agree, native_px) =
            measure_native(&case, &mesh, &config, n, &one).map_err(label)?;
        let wasm_row = match &wasm {
            Some(wasm) => Some(
                measure_wasm(
                    wasm,
                    format,
                    &bytes,
                    &options.to_string(),
                    if case.heavy { 1 } else { wasm_runs },
                    &native_px,
                )
                .map_err(label)?,
            ),
            None => None,
        };
        if let Some(probe) = &probe {
            let runs = if case.heavy { 1 } else { PASS_TIME_RUNS };
            let (fuel, times) =
                pass_costs(probe, format, &bytes, &options.to_string(), runs).map_err(label)?;
            per_pass.push((case.name.clone(), fuel));
            pass_times.push((case.name.clone(), times));
            first_call.push((
                case.name.clone(),
                first_call_fuel(probe, format, &bytes, &options.to_string()).map_err(label)?,
            ));
        }
        rows.push(Row {
            name: case.name.clone(),
            triangles: mesh.triangle_count(),
            parse_ms,
            one_thread_ms: one_ms,
            all_threads_ms: all_ms,
            threads_agree: agree,
            svg_bytes: match read_answer(&native_px) {
                Some(Answer::Svg(svg)) => Some(svg.len()),
                _ => None,
            },
            wasm: wasm_row,
        });
    }

    let loading = match &wasm {
        Some(bytes) => {
            let runs = if args.quick { 1 } else { LOAD_RUNS };
            Some(PluginLoad {
                path: &wasm_path,
                bytes: bytes.len(),
                ms: load_ms(bytes, runs)?,
                runs,
            })
        }
        None => None,
    };
    let mut report = table(&rows, runs, heavy_runs, threads, loading);
    if probe.is_some() {
        report.push_str(&pass_table(
            "\n## Fuel per pass\n\nFrom `--passes`, a `fuel-probe` build of the plugin, in Mfuel. *parse*: the \
             first render's parse; the other columns: a second render of the cached model, each pass \
             summed over its tiles; *other*: the rest of that call (the protocol, the config, stage setup).\n\n",
            "case",
            &per_pass,
            |f| mfuel(*f),
        ));
        report.push_str(&pass_table(
            &format!(
                "\n## Time per pass in wasmi\n\nThe same renders of the cached model: each span's wall \
                 time in ms (the median of {PASS_TIME_RUNS} renders, one for 2000² and 1M triangles), \
                 and after the slash its ns per unit of fuel (metered: the probe counts fuel). *render*: the whole call. Fuel is one \
                 a wasmi instruction, time is not: a `v128` instruction costs wasmi a helper call, \
                 `i8x16.shuffle` a byte loop (see bench/README.md).\n\n"
            ),
            "case",
            &pass_times,
            PassTime::cell,
        ));
        report.push_str(&pass_table(
            "\n## Fuel of the first call\n\nThe first render on a fresh `fuel-probe` plugin, in Mfuel: \
             each span's execution (`corner normals` and `face normals`, which includes the inside-out test, run inside `build`), \
             *translation*: wasmi translating each function the call runs on its first call \
             (7 fuel per byte of its body), *other*: outside every span, *total*: the call as Typst \
             makes it.\n\n",
            "case",
            &first_call,
            |f| mfuel(*f),
        ));
    }
    if !extra.is_empty() {
        let note = format!(
            "Every case with the extra options {}.\n\n",
            Value::Object(extra)
        );
        report.insert_str(report.find("Native:").unwrap_or(0), &note);
    }
    let out = args
        .out
        .as_ref()
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("bench/results.md"));
    if let Some(parent) = out.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|err| Error::new(format!("cannot create {}: {err}", parent.display())))?;
    }
    std::fs::write(&out, &report)
        .map_err(|err| Error::new(format!("cannot write {}: {err}", out.display())))?;
    eprintln!("wrote {}", out.display());
    Ok(report)
}

/// The plugin's `render` arguments as Typst passes them.
fn render_args<'a>(format_name: &'a str, bytes: &'a [u8], options: &'a str) -> [&'a [u8]; 4] {
    [format_name.as_bytes(), bytes, options.as_bytes(), b"bytes"]
}

/// Fuel per probe span of a `fuel-probe` plugin: `parse` from a first
/// render, everything else from a second one (the parsed model cached).
pub(super) fn pass_fuel(
    probe: &[u8],
    format: ModelFormat,
    bytes: &[u8],
    options: &str,
) -> Result<Vec<(String, u64)>> {
    Ok(pass_costs(probe, format, bytes, options, 1)?.0)
}

/// [`pass_fuel`], and each span's wall time in renders of the cached
/// model (the median of `runs`, with the fuel of that span): wasmi's time
/// per unit of fuel differs from pass to pass (see bench/README.md), so
/// the fuel table alone does not say where a render's time goes. The
/// probe's calls are in the time, two a tile, well under a microsecond.
pub(super) fn pass_costs(
    probe: &[u8],
    format: ModelFormat,
    bytes: &[u8],
    options: &str,
    runs: usize,
) -> Result<(Vec<(String, u64)>, Vec<(String, PassTime)>)> {
    let format_name = format.name().to_ascii_lowercase();
    let args = render_args(&format_name, bytes, options);
    let mut plugin = WasmPlugin::load(probe)?;
    let first = plugin.call("render", &args)?;
    let parse = first
        .spans
        .iter()
        .find(|s| s.name == "parse")
        .map(|s| s.fuel)
        .unwrap_or(0);
    first.into_result()?;
    let second = plugin.call("render", &args)?;
    let mut spans = vec![("parse".to_string(), parse)];
    spans.extend(
        second
            .spans
            .iter()
            .filter(|s| s.name != "parse")
            .map(|s| (s.name.clone(), s.fuel)),
    );
    if let Some(again) = second.spans.iter().find(|s| s.name == "parse") {
        spans.push(("parse again".to_string(), again.fuel));
    }
    // A model too large for the plugin's cache is parsed again: that too is
    // a span, so `other` stays the rest.
    spans.push((
        "other".to_string(),
        second.fuel.saturating_sub(second.spanned),
    ));
    let mut calls = vec![second];
    while calls.len() < runs {
        calls.push(plugin.call("render", &args)?);
    }
    let mut times: Vec<(String, PassTime)> = Vec::new();
    for span in &calls[0].spans {
        let walls = calls.iter().map(|c| {
            c.spans
                .iter()
                .find(|s| s.name == span.name)
                .map_or(0.0, |s| s.wall.as_secs_f64() * 1e3)
        });
        times.push((
            span.name.clone(),
            PassTime {
                ms: median(walls.collect()),
                fuel: span.fuel,
            },
        ));
    }
    let walls = calls.iter().map(|c| c.wall.as_secs_f64() * 1e3).collect();
    times.push((
        "render".to_string(),
        PassTime {
            ms: median(walls),
            fuel: calls[0].fuel,
        },
    ));
    for call in calls {
        call.into_result()?;
    }
    Ok((spans, times))
}

/// A span's wall time in wasmi (median over renders) and its fuel.
#[derive(Clone, Copy, Debug)]
pub(super) struct PassTime {
    ms: f64,
    fuel: u64,
}

impl PassTime {
    /// "ms / ns a fuel unit".
    fn cell(&self) -> String {
        let per_fuel = self.ms * 1e6 / self.fuel.max(1) as f64;
        format!("{:.1} / {per_fuel:.1}", self.ms)
    }
}

/// Fuel per probe span of the first render on a fresh `fuel-probe` plugin,
/// everything translated up front (so the spans are execution only), then
/// `translation`: what wasmi's lazy translation of the functions the call
/// ran adds (a first call on a plugin loaded as Typst does, minus the
/// eager one), and `other`: the rest of the call outside every span.
pub(super) fn first_call_fuel(
    probe: &[u8],
    format: ModelFormat,
    bytes: &[u8],
    options: &str,
) -> Result<Vec<(String, u64)>> {
    let format_name = format.name().to_ascii_lowercase();
    let args = render_args(&format_name, bytes, options);
    let lazy = WasmPlugin::load(probe)?.call("render", &args)?;
    let eager = WasmPlugin::load_eager(probe)?.call("render", &args)?;
    let mut spans: Vec<(String, u64)> = eager
        .spans
        .iter()
        .map(|s| (s.name.clone(), s.fuel))
        .collect();
    spans.push((
        "translation".to_string(),
        lazy.fuel.saturating_sub(eager.fuel),
    ));
    spans.push((
        "other".to_string(),
        eager.fuel.saturating_sub(eager.spanned),
    ));
    spans.push(("total".to_string(), lazy.fuel));
    lazy.into_result()?;
    eager.into_result()?;
    Ok(spans)
}

/// A per-pass table after `intro` (its heading and prose): one row per
/// case, one column per span in order of first appearance, each cell
/// written by `cell` ([`mfuel`] for fuel).
pub(super) fn pass_table<T>(
    intro: &str,
    first_column: &str,
    rows: &[(String, Vec<(String, T)>)],
    cell: impl Fn(&T) -> String,
) -> String {
    let mut names: Vec<&str> = Vec::new();
    for (_, spans) in rows {
        for (n, _) in spans {
            if !names.contains(&n.as_str()) {
                names.push(n);
            }
        }
    }
    let mut s = format!("{intro}| {first_column} |");
    for n in &names {
        s.push_str(&format!(" {n} |"));
    }
    s.push_str("\n|---|");
    s.push_str(&"---:|".repeat(names.len()));
    s.push('\n');
    for (case, spans) in rows {
        s.push_str(&format!("| {case} |"));
        for n in &names {
            match spans.iter().find(|(m, _)| m == n) {
                Some((_, v)) => s.push_str(&format!(" {} |", cell(v))),
                None => s.push_str(" |"),
            }
        }
        s.push('\n');
    }
    s
}

pub(super) fn mfuel(fuel: u64) -> String {
    format!("{:.1}", fuel as f64 / 1e6)
}

/// Loads of the plugin timed for [`PluginLoad::ms`].
const LOAD_RUNS: usize = 11;

/// The plugin the wasm columns ran and what loading it takes.
struct PluginLoad<'a> {
    path: &'a Path,
    bytes: usize,
    /// Median wall time of [`WasmPlugin::load_as_typst`]: wasmi parses the module
    /// and validates every function body (translation waits for each
    /// function's first call), then instantiates it. Typst does the same
    /// once per process, before the first call.
    ms: f64,
    runs: usize,
}

fn load_ms(wasm: &[u8], runs: usize) -> Result<f64> {
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        let plugin = WasmPlugin::load_as_typst(wasm)?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
        drop(plugin);
    }
    Ok(median(times))
}

fn table(
    rows: &[Row],
    runs: usize,
    heavy_runs: usize,
    threads: usize,
    wasm: Option<PluginLoad>,
) -> String {
    let mut s = String::new();
    s.push_str("# maquette bench\n\n");
    s.push_str(&format!(
        "Native: median of {runs} runs ({heavy_runs} for 2000² and 1M triangles) after 200 ms of warm-up; \
         1T = one rayon thread, {threads}T = all threads of this machine; render of the parsed model \
         (frame build included); parse timed separately on one thread.\n"
    ));
    match wasm {
        Some(load) => s.push_str(&format!(
            "Wasm: `{}` ({:.0} KB) in wasmi 0.51, the engine Typst 0.14.2 runs plugins in, one fresh instance \
             per case, with fuel metering on to count fuel and off, as Typst runs plugins, to time. \
             Loading it takes {:.1} ms (median of {} loads: wasmi validates every \
             function body up front, as Typst's configuration does, and translates each on its first \
             call); Typst loads a plugin once per process, before the first call, so a document \
             compiled in a new process waits for that and the *1st call ms* below. Fuel in millions: wasmi 0.51 charges per instruction of its register-based \
             code (several Wasm operators fuse into one) and per 64 bytes moved by bulk memory \
             operations. *1st call*: the first render on the \
             instance, which also pays wasmi's lazy translation of the functions it reaches; \
             *1st call ms*: its wall time without metering (median over fresh loads of the \
             plugin), what a document compiled in a new Typst process waits for; *floor ns*: beside those calls, the ns a unit of fuel of the \
             cheapest loop wasmi runs (a load, an add, a xor, a store, a counter, a branch; timed without metering), \
             below which no call's time per unit can go on this host in that stretch. *parse+render*: the fuel of a call that parses; *render*: a render \
             of the already parsed model, which is the later render itself if the plugin caches \
             parsed models (`cached`) or else, as the plugin has no parse-only entry point, \
             parse+render minus `info` (parse + measurements: `minus info`, an estimate slightly \
             low by the cost of the measurements), and *render ms* its median wall time without metering. *MiB*: linear memory after all calls (the peak). \
             *= native*: pixels that differ from the native render.\n\n",
            load.path.display(),
            load.bytes as f64 / 1000.0,
            load.ms,
            load.runs,
        )),
        None => s.push_str("Wasm: not measured (no plugin built).\n\n"),
    }
    s.push_str(&format!(
        "| case | triangles | SVG KB | parse ms | 1T ms | {threads}T ms | wasm 1st call Mfuel | wasm 1st call ms | floor ns | wasm parse+render Mfuel | wasm render Mfuel | via | wasm render ms | wasm info Mfuel | wasm MiB | = native |\n"
    ));
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---|\n");
    for r in rows {
        let mut line = format!(
            "| {} | {} | {} | {:.1} | {:.1} | {:.1}{} ",
            r.name,
            r.triangles,
            r.svg_bytes
                .map(|b| format!("{:.1}", b as f64 / 1000.0))
                .unwrap_or_default(),
            r.parse_ms,
            r.one_thread_ms,
            r.all_threads_ms,
            if r.threads_agree {
                ""
            } else {
                " (≠ 1T bytes!)"
            }
        );
        match &r.wasm {
            Some(w) => line.push_str(&format!(
                "| {} | {:.0} | {:.2} | {} | {} | {} | {:.0} | {} | {:.1} | {} |",
                mfuel(w.first_fuel),
                w.first_ms,
                w.floor_ns,
                mfuel(w.cold_fuel),
                mfuel(w.render_fuel),
                w.render_via,
                w.warm_ms,
                mfuel(w.info_fuel),
                w.memory_bytes as f64 / (1024.0 * 1024.0),
                if w.differing == 0 {
                    "yes".to_string()
                } else {
                    format!("NO: {} px differ", w.differing)
                }
            )),
            None => line.push_str("| | | | | | | | | | |"),
        }
        s.push_str(&line);
        s.push('\n');
    }
    s.push_str(&targets(rows));
    s
}

/// The targets, checked against the rows that measure them.
fn targets(rows: &[Row]) -> String {
    let find = |prefix: &str| rows.iter().find(|r| r.name.starts_with(prefix));
    let bunny = find("bunny 500² (default");
    let big = find("bunny 2000² (FXAA)");
    let big_aa4 = find("bunny 2000² aa 4");
    let torus = find("torus");
    let mut checks: Vec<(String, Option<(f64, f64)>)> = Vec::new();
    let wasm = |r: Option<&Row>, f: fn(&WasmRow) -> f64| r.and_then(|r| r.wasm.as_ref()).map(f);
    let mut check = |what: &str, got: Option<f64>, limit: f64| {
        checks.push((what.to_string(), got.map(|g| (g, limit))))
    };
    check(
        "wasm bunny 500² parse+render, Mfuel ≤ 25",
        wasm(bunny, |w| w.cold_fuel as f64 / 1e6),
        25.0,
    );
    check(
        "wasm bunny 500² parse+render (1st call), ms ≤ 35",
        wasm(bunny, |w| w.first_ms),
        35.0,
    );
    check(
        "… the least that 1st call's fuel could take here (its fuel × floor ns), ms ≤ 35",
        wasm(bunny, |w| w.first_fuel as f64 * w.floor_ns / 1e6),
        35.0,
    );
    check(
        "wasm bunny 500² render only, Mfuel ≤ 12",
        wasm(bunny, |w| w.render_fuel as f64 / 1e6),
        12.0,
    );
    check(
        "wasm bunny 2000² parse+render, Mfuel ≤ 100",
        wasm(big, |w| w.cold_fuel as f64 / 1e6),
        100.0,
    );
    check(
        "native 1T bunny 500², ms ≤ 5",
        bunny.map(|r| r.one_thread_ms),
        5.0,
    );
    check(
        "native 1T 1M triangles 500², ms ≤ 60",
        torus.map(|r| r.one_thread_ms),
        60.0,
    );
    check(
        "wasm bunny 2000² aa 4 peak memory, MiB < 64",
        wasm(big_aa4, |w| w.memory_bytes as f64 / (1024.0 * 1024.0)),
        64.0,
    );
    let svg_bunny = find("bunny svg");
    let teapot_wire = find("teapot wireframe svg");
    let kb = |r: Option<&Row>| r.and_then(|r| r.svg_bytes).map(|b| b as f64 / 1000.0);
    check("bunny svg 500², KB ≤ 120", kb(svg_bunny), 120.0);
    check("teapot wireframe svg, KB ≤ 400", kb(teapot_wire), 400.0);
    check(
        "wasm bunny svg parse+render (1st call), ms ≤ 30",
        wasm(svg_bunny, |w| w.first_ms),
        30.0,
    );
    check(
        "wasm bunny svg render of the cached model, ms ≤ 30",
        wasm(svg_bunny, |w| w.warm_ms),
        30.0,
    );
    let mut s = String::from("\n| target | measured | met |\n|---|---:|---|\n");
    for (what, got) in checks {
        match got {
            Some((g, limit)) => s.push_str(&format!(
                "| {what} | {g:.1} | {} |\n",
                if g <= limit { "yes" } else { "no" }
            )),
            None => s.push_str(&format!("| {what} | — | not measured |\n")),
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pass_tables_put_each_span_in_its_column_in_order_of_first_appearance() {
        let rows = vec![
            (
                "a".to_string(),
                vec![
                    ("raster".to_string(), 2_000_000u64),
                    ("shade".to_string(), 4_500_000),
                ],
            ),
            (
                "b".to_string(),
                vec![
                    ("shade".to_string(), 1_000_000),
                    ("fxaa".to_string(), 2_250_000),
                ],
            ),
        ];
        let table = pass_table("intro\n", "case", &rows, |f| mfuel(*f));
        assert_eq!(
            table,
            "intro\n| case | raster | shade | fxaa |\n|---|---:|---:|---:|\n\
             | a | 2.0 | 4.5 | |\n| b | | 1.0 | 2.2 |\n"
        );
    }

    #[test]
    fn a_pass_time_reads_as_milliseconds_and_nanoseconds_per_fuel() {
        // 39.2 ms over 4.49 M fuel: 8.73 ns a unit.
        let t = PassTime {
            ms: 39.2,
            fuel: 4_490_000,
        };
        assert_eq!(t.cell(), "39.2 / 8.7");
        // No fuel (a span that did nothing) does not divide by zero.
        assert_eq!(PassTime { ms: 0.0, fuel: 0 }.cell(), "0.0 / 0.0");
    }
}
