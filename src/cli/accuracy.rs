//! `maquette bench --accuracy`: run time against error — each scene of a suite at every `antialias` setting, measured against the reference ray caster (`maquette::reference`).
//!
//! Per scene and projection the reference is built once: one supersampled
//! image per shading (the rays are shared) and its exact coverage at the
//! sample positions of each supersampling factor. Each setting is then
//! rendered natively (ms, and the planes: our coverage is `raster.tri`) and
//! by the plugin in wasmi (fuel, on an instance that has the model cached),
//! and compared: coverage mismatches outside the edge band, PSNR, errors on
//! fully covered and on edge pixels. Writes a Markdown table and a CSV that
//! `bench/plot_accuracy.py` draws.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;
use serde_json::{json, Map, Value};

use maquette::config::Config;
use maquette::geometry::Mesh;
use maquette::graph::{Buffer, PlaneView};
use maquette::reference::{Footprint, Reference};
use maquette::shading::Lighting;
use maquette::wasm_runner::WasmPlugin;
use maquette::{Error, ModelFormat, Output, Result};

use super::args::BenchArgs;
use super::bench::{mfuel, models_dir, pass_fuel, repo_root, time_ms, TORUS};
use super::meshes;

/// A pixel centre (or sample) whose coverage differs from the reference's
/// is forgiven only when an edge of the reference passes this close, in pixels.
pub const BAND: f64 = 1.0 / 256.0;

/// Sides of the sliver cylinder: 40,000 triangles about 0.1 px wide at 500².
const SLIVER_SEGMENTS: u32 = 10_000;

#[derive(Clone, Copy)]
enum Model {
    File(&'static str),
    SliverCylinder,
    Torus,
}

struct Scene {
    name: &'static str,
    model: Model,
    options: Map<String, Value>,
    /// Rendered at half the suite's size: the reference's million-triangle
    /// ray casting at 500² × 256 samples takes about 5 minutes per projection here.
    half_size: bool,
    /// Also measured in `mode: "x-ray"`.
    xray: bool,
}

fn scenes() -> Vec<Scene> {
    let y_up = || {
        let mut o = Map::new();
        o.insert("up".into(), json!([0, 1, 0]));
        o
    };
    vec![
        Scene {
            name: "bunny",
            model: Model::File("bunny.obj"),
            options: y_up(),
            half_size: false,
            xray: true,
        },
        Scene {
            name: "teapot",
            model: Model::File("teapot.obj"),
            options: y_up(),
            half_size: false,
            xray: false,
        },
        Scene {
            name: "brain_skull",
            model: Model::File("brain_skull.obj"),
            options: Map::new(),
            half_size: false,
            xray: true,
        },
        Scene {
            name: "cube",
            model: Model::File("cube.stl"),
            options: Map::new(),
            half_size: false,
            xray: false,
        },
        Scene {
            name: "slivers",
            model: Model::SliverCylinder,
            options: Map::new(),
            half_size: false,
            xray: false,
        },
        Scene {
            name: "torus 1M 250²",
            model: Model::Torus,
            options: Map::new(),
            half_size: true,
            xray: false,
        },
    ]
}

const PROJECTIONS: [&str; 2] = ["perspective", "orthographic"];

/// The shadings compared: the defaults, a strong narrow highlight, and
/// (`xray`) `mode: "x-ray"` with `xray_opacity: 0.3`.
fn shadings(xray: bool) -> Vec<(&'static str, Map<String, Value>)> {
    let mut spec = Map::new();
    spec.insert("specular".into(), json!(0.8));
    spec.insert("shininess".into(), json!(64));
    let mut out = vec![("default", Map::new()), ("specular", spec)];
    if xray {
        let mut x = Map::new();
        x.insert("mode".into(), json!("x-ray"));
        x.insert("xray_opacity".into(), json!(0.3));
        out.push(("x-ray", x));
    }
    out
}

fn is_xray(shading: &Map<String, Value>) -> bool {
    shading.get("mode").and_then(Value::as_str) == Some("x-ray")
}

/// One scene × projection × shading × antialias measurement.
struct Row {
    scene: String,
    projection: &'static str,
    shading: &'static str,
    antialias: u32,
    size: u32,
    /// Wasm render fuel, the model already parsed (cached by the plugin).
    fuel: Option<u64>,
    native_ms: f64,
    /// Samples compared (pixels × factor²), differing, differing outside the band.
    samples: usize,
    differ: usize,
    outside: usize,
    /// The largest distance to a reference edge among the differing samples (px).
    worst: f64,
    psnr: f64,
    full_mean: f64,
    full_max: u8,
    edge_mean: f64,
    full_px: usize,
    edge_px: usize,
}

/// Our render: the image and the coverage of each sample (`raster.tri`).
fn ours(mesh: &Mesh, config: &Config) -> Result<(Vec<u8>, Vec<bool>)> {
    let mut coverage = Vec::new();
    let mut observe = |view: &PlaneView| {
        if view.desc.name == "raster.tri" {
            if let Some(Buffer::U32(ids)) = view.channels.first() {
                coverage = ids.iter().map(|&id| id != u32::MAX).collect();
            }
        }
    };
    let out = maquette::render::render_observed(mesh, config, &mut observe)?;
    let Output::Raster(image) = out else {
        maquette::bail!("the accuracy bench renders raster images");
    };
    if coverage.is_empty() {
        maquette::bail!("the render showed no raster.tri plane");
    }
    Ok((image.rgba, coverage))
}

/// Image errors against the reference, in 8-bit codes over RGB.
struct ImageError {
    psnr: f64,
    full_mean: f64,
    full_max: u8,
    edge_mean: f64,
    full_px: usize,
    edge_px: usize,
}

fn image_error(ours: &[u8], reference: &[u8], footprint: &[Footprint]) -> ImageError {
    let (mut sq, mut full_sum, mut edge_sum) = (0f64, 0f64, 0f64);
    let (mut full_max, mut full_px, mut edge_px) = (0u8, 0usize, 0usize);
    for (i, fp) in footprint.iter().enumerate() {
        let mut px_sum = 0f64;
        for ch in 0..3 {
            let d = ours[i * 4 + ch].abs_diff(reference[i * 4 + ch]);
            sq += (d as f64).powi(2);
            px_sum += d as f64;
            if *fp == Footprint::Full {
                full_max = full_max.max(d);
            }
        }
        match fp {
            Footprint::Full => {
                full_sum += px_sum / 3.0;
                full_px += 1;
            }
            Footprint::Edge => {
                edge_sum += px_sum / 3.0;
                edge_px += 1;
            }
            Footprint::Empty => {}
        }
    }
    let mse = sq / (3 * footprint.len()) as f64;
    ImageError {
        psnr: 10.0 * (255.0f64 * 255.0 / mse).log10(),
        full_mean: full_sum / full_px.max(1) as f64,
        full_max,
        edge_mean: edge_sum / edge_px.max(1) as f64,
        full_px,
        edge_px,
    }
}

/// Coverage mismatches at the `factor`² samples per pixel: (differing,
/// differing farther than [`BAND`] from every reference edge, the largest such distance).
fn coverage_error(
    reference: &Reference,
    ref_cov: &[bool],
    ours: &[bool],
    factor: u32,
) -> (usize, usize, f64) {
    let sw = (reference.width * factor) as usize;
    let differ: Vec<usize> = (0..ref_cov.len())
        .filter(|&i| ref_cov[i] != ours.get(i).copied().unwrap_or(false))
        .collect();
    let f = factor as f64;
    let far: Vec<f64> = differ
        .par_iter()
        .map(|&i| {
            let (x, y) = ((i % sw) as f64 + 0.5, (i / sw) as f64 + 0.5);
            reference.edge_distance(x / f, y / f, 4.0)
        })
        .filter(|&d| d >= BAND)
        .collect();
    let worst = far.iter().copied().fold(0.0, f64::max);
    (differ.len(), far.len(), worst)
}

fn load(model: Model, dir: &std::path::Path) -> Result<(ModelFormat, Vec<u8>)> {
    match model {
        Model::File(name) => {
            let path = dir.join(name);
            let format = ModelFormat::from_path(name)
                .ok_or_else(|| Error::new(format!("{name}: unknown model format")))?;
            let bytes = std::fs::read(&path)
                .map_err(|err| Error::new(format!("cannot read {}: {err}", path.display())))?;
            Ok((format, bytes))
        }
        Model::SliverCylinder => Ok((
            ModelFormat::Stl,
            meshes::sliver_cylinder_stl(SLIVER_SEGMENTS),
        )),
        Model::Torus => Ok((ModelFormat::Stl, meshes::torus_stl(TORUS.0, TORUS.1))),
    }
}

fn merged(parts: &[&Map<String, Value>]) -> Map<String, Value> {
    let mut out = Map::new();
    for p in parts {
        out.extend(p.iter().map(|(k, v)| (k.clone(), v.clone())));
    }
    out
}

/// Run the suite, write the table (Markdown) and the CSV, return the table.
pub fn run(args: &BenchArgs) -> Result<String> {
    let root = repo_root();
    let dir = models_dir(&root)?;
    let (size, side) = if args.quick {
        (160u32, 8u32)
    } else {
        (500, 16)
    };
    let runs = args.runs.unwrap_or(if args.quick { 1 } else { 3 });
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
                "note: no plugin at {}: fuel left empty (build it with `bash scripts/build.sh wasm`)",
                wasm_path.display()
            );
            None
        }
    };
    let probe = match &args.passes {
        Some(path) => Some(
            std::fs::read(path)
                .map_err(|err| Error::new(format!("cannot read the probe plugin {path}: {err}")))?,
        ),
        None => None,
    };
    let started = Instant::now();
    let mut rows = Vec::new();
    let mut per_pass = Vec::new();
    let mut reference_secs = Vec::new();
    for scene in scenes() {
        // `--only TEXT`: the shadings whose "scene shading" label contains it.
        let shadings: Vec<(&'static str, Map<String, Value>)> = shadings(scene.xray)
            .into_iter()
            .filter(|(shading, _)| {
                args.only
                    .as_ref()
                    .is_none_or(|only| format!("{} {shading}", scene.name).contains(only.as_str()))
            })
            .collect();
        if shadings.is_empty() {
            continue;
        }
        let (format, bytes) = load(scene.model, &dir)?;
        let label = |err: Error| err.context(scene.name);
        let mesh = maquette::io::load(format, &bytes).map_err(label)?;
        let size = if scene.half_size { size / 2 } else { size };
        for projection in PROJECTIONS {
            let mut base = scene.options.clone();
            base.insert("projection".into(), json!(projection));
            base.insert("width".into(), json!(size));
            base.insert("height".into(), json!(size));
            let format_name = format.name().to_ascii_lowercase();
            let mut plugin = match &wasm {
                Some(w) => {
                    let mut p = WasmPlugin::load(w).map_err(label)?;
                    // The first call parses (and caches) the model and pays wasmi's lazy translation.
                    let opts = Value::Object(base.clone()).to_string();
                    let args: [&[u8]; 4] =
                        [format_name.as_bytes(), &bytes, opts.as_bytes(), b"bytes"];
                    p.call("render", &args)?.into_result().map_err(label)?;
                    Some(p)
                }
                None => None,
            };
            // One reference per render mode (x-ray composites other
            // layers and culls nothing); its rays serve every shading of the mode.
            for xray in [false, true] {
                let members: Vec<&(&'static str, Map<String, Value>)> = shadings
                    .iter()
                    .filter(|(_, o)| is_xray(o) == xray)
                    .collect();
                if members.is_empty() {
                    continue;
                }
                let configs: Vec<Config> = members
                    .iter()
                    .map(|(_, s)| Config::from_value(&Value::Object(merged(&[&base, s]))))
                    .collect::<Result<_>>()
                    .map_err(label)?;
                let t0 = Instant::now();
                let reference = Reference::new(&mesh, &configs[0]).map_err(label)?;
                let lightings: Vec<Lighting> = configs
                    .iter()
                    .map(|c| Lighting::new(c, &reference.camera, &mesh))
                    .collect();
                let refs: Vec<&Lighting> = lightings.iter().collect();
                let sup = reference.render(&refs, side);
                let secs = t0.elapsed().as_secs_f64();
                let mode = if xray { " x-ray" } else { "" };
                eprintln!(
                    "accuracy: {} {projection}{mode}: reference {size}² × {} samples in {secs:.1} s",
                    scene.name, sup.samples
                );
                reference_secs.push((format!("{} {projection}{mode}", scene.name), secs));
                let mut ref_cov: BTreeMap<u32, Vec<bool>> = BTreeMap::new();
                for (si, (shading, shading_opts)) in members.iter().enumerate() {
                    let shading: &'static str = shading;
                    for aa in 0..=4u32 {
                        let mut opts = merged(&[&base, shading_opts]);
                        opts.insert("antialias".into(), json!(aa));
                        let config =
                            Config::from_value(&Value::Object(opts.clone())).map_err(label)?;
                        let (image, coverage) = ours(&mesh, &config).map_err(label)?;
                        let (native_ms, _) = time_ms(runs, || maquette::render(&mesh, &config))?;
                        let json = Value::Object(opts).to_string();
                        let call_args: [&[u8]; 4] =
                            [format_name.as_bytes(), &bytes, json.as_bytes(), b"bytes"];
                        let fuel = match plugin.as_mut() {
                            Some(p) => {
                                let call = p.call("render", &call_args)?;
                                let fuel = call.fuel;
                                call.into_result().map_err(label)?;
                                Some(fuel)
                            }
                            None => None,
                        };
                        if aa == 1 && shading == "default" {
                            if let Some(probe) = &probe {
                                per_pass.push((
                                    format!("{} {projection}", scene.name),
                                    pass_fuel(probe, format, &bytes, &json).map_err(label)?,
                                ));
                            }
                        }
                        let factor = config.antialias.factor();
                        let rc = ref_cov
                            .entry(factor)
                            .or_insert_with(|| reference.coverage(factor));
                        let (differ, outside, worst) =
                            coverage_error(&reference, rc, &coverage, factor);
                        let e = image_error(&image, &sup.images[si], &sup.footprint);
                        eprintln!(
                            "  {shading} aa {aa}: PSNR {:.2} dB, full {:.3}/255, coverage {outside} of {differ} outside the band",
                            e.psnr, e.full_mean
                        );
                        rows.push(Row {
                            scene: scene.name.to_string(),
                            projection,
                            shading,
                            antialias: aa,
                            size,
                            fuel,
                            native_ms,
                            samples: rc.len(),
                            differ,
                            outside,
                            worst,
                            psnr: e.psnr,
                            full_mean: e.full_mean,
                            full_max: e.full_max,
                            edge_mean: e.edge_mean,
                            full_px: e.full_px,
                            edge_px: e.edge_px,
                        });
                    }
                }
            }
        }
    }
    let total = started.elapsed().as_secs_f64();
    let mut report = table(&rows, size, side, total, &reference_secs);
    if probe.is_some() {
        report.push_str(&super::bench::pass_table(
            "\n## Fuel per pass at the default setting\n\nDefault shading, `antialias: 1` (FXAA), from \
             `--passes` (a `fuel-probe` build of the plugin), in Mfuel: *parse* from a first render, \
             the rest from a second render of the cached model.\n\n",
            "scene",
            &per_pass,
            |f| mfuel(*f),
        ));
    }
    let out = args
        .out
        .as_ref()
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("bench/accuracy.md"));
    write(&out, &report)?;
    write(&out.with_extension("csv"), &csv(&rows))?;
    eprintln!(
        "wrote {} and {} in {total:.0} s; draw the plot with `python3 bench/plot_accuracy.py`",
        out.display(),
        out.with_extension("csv").display()
    );
    Ok(report)
}

fn write(path: &std::path::Path, text: &str) -> Result<()> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|err| Error::new(format!("cannot create {}: {err}", parent.display())))?;
    }
    std::fs::write(path, text)
        .map_err(|err| Error::new(format!("cannot write {}: {err}", path.display())))
}

fn psnr_text(p: f64) -> String {
    if p.is_finite() {
        format!("{p:.2}")
    } else {
        "∞".into()
    }
}

fn fuel_text(f: Option<u64>) -> String {
    f.map(mfuel).unwrap_or_default()
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scene,projection,shading,antialias,size,render_mfuel,native_ms,samples,coverage_differ,coverage_outside_band,worst_px,psnr_db,full_mean,full_max,edge_mean,full_px,edge_px\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{:.2},{},{},{},{:.4},{:.3},{:.4},{},{:.4},{},{}\n",
            r.scene,
            r.projection,
            r.shading,
            r.antialias,
            r.size,
            r.fuel
                .map(|f| format!("{:.3}", f as f64 / 1e6))
                .unwrap_or_default(),
            r.native_ms,
            r.samples,
            r.differ,
            r.outside,
            r.worst,
            if r.psnr.is_finite() { r.psnr } else { 99.0 },
            r.full_mean,
            r.full_max,
            r.edge_mean,
            r.full_px,
            r.edge_px
        ));
    }
    s
}

/// The cost a setting is ranked by: fuel when measured, else native ms.
fn cost(r: &Row) -> f64 {
    r.fuel.map_or(r.native_ms, |f| f as f64)
}

fn table(rows: &[Row], size: u32, side: u32, total: f64, reference: &[(String, f64)]) -> String {
    let half = size / 2;
    let mut s = String::from("# maquette bench --accuracy\n\n");
    let ref_total: f64 = reference.iter().map(|(_, t)| t).sum();
    s.push_str(&format!(
        "Every scene at {size}×{size} px (the 1M-triangle torus at {half}×{half}: the reference's \
         ray casting over a million triangles is the slow part) against the reference ray caster (`src/reference/`: f64, \
         a BVH, the watertight ray–triangle test; {side}×{side} stratified jittered samples a pixel, \
         averaged in linear space and encoded as the resolve pass does). *Mfuel*: the plugin's \
         render in wasmi 0.51 with the model already parsed (cached); *ms*: native, all threads, \
         median. *coverage*: samples (pixel centres at aa 0/1, the 2×2 or 4×4 sample grid at aa 2 \
         and 3/4) whose hit/miss differs from the reference's farther than 1/256 px from every \
         reference edge, out of those that differ at all. *PSNR* over RGB of the whole image; \
         *full*: mean and max absolute error (in 8-bit codes) on pixels the reference sees fully \
         covered by one continuous surface; *edge*: mean absolute error on the other covered \
         pixels (silhouettes, occlusions, creases). The run took {total:.0} s, {ref_total:.0} s of \
         it in the reference.\n\n"
    ));
    s.push_str("| scene | projection | shading | aa | Mfuel | ms | coverage (outside band / differ) | PSNR dB | full mean | full max | edge mean |\n");
    s.push_str("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.1} | {} / {} | {} | {:.3} | {} | {:.2} |\n",
            r.scene,
            r.projection,
            r.shading,
            r.antialias,
            fuel_text(r.fuel),
            r.native_ms,
            r.outside,
            r.differ,
            psnr_text(r.psnr),
            r.full_mean,
            r.full_max,
            r.edge_mean
        ));
    }

    // The Pareto table: per scene configuration, the cheapest setting reaching 40 dB.
    s.push_str(
        "\n## Cheapest setting reaching 40 dB\n\nPer scene, projection and shading: the \
         cheapest `antialias` (by fuel) whose PSNR is at least 40 dB, and the settings on the \
         fuel–PSNR Pareto front (no other setting is both cheaper and better).\n\n\
         | scene | projection | shading | cheapest ≥ 40 dB | Mfuel | PSNR dB | Pareto front (aa: dB) |\n|---|---|---|---|---:|---:|---|\n",
    );
    let mut groups: Vec<(&str, &str, &str)> = Vec::new();
    for r in rows {
        let key = (r.scene.as_str(), r.projection, r.shading);
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    for (scene, projection, shading) in &groups {
        let mut g: Vec<&Row> = rows
            .iter()
            .filter(|r| r.scene == *scene && r.projection == *projection && r.shading == *shading)
            .collect();
        g.sort_by(|a, b| cost(a).total_cmp(&cost(b)));
        let best = g.iter().find(|r| r.psnr >= 40.0);
        let mut front = Vec::new();
        let mut top = f64::NEG_INFINITY;
        for r in &g {
            if r.psnr > top {
                top = r.psnr;
                front.push(format!("{}: {}", r.antialias, psnr_text(r.psnr)));
            }
        }
        match best {
            Some(b) => s.push_str(&format!(
                "| {scene} | {projection} | {shading} | aa {} | {} | {} | {} |\n",
                b.antialias,
                fuel_text(b.fuel),
                psnr_text(b.psnr),
                front.join(", ")
            )),
            None => s.push_str(&format!(
                "| {scene} | {projection} | {shading} | none | | | {} |\n",
                front.join(", ")
            )),
        }
    }

    // The targets.
    s.push_str("\n## Targets\n\n| target | measured | met |\n|---|---|---|\n");
    let outside: usize = rows.iter().map(|r| r.outside).sum();
    let bad: Vec<String> = rows
        .iter()
        .filter(|r| r.outside > 0)
        .map(|r| {
            format!(
                "{} {} {} aa {}: {} (up to {:.3} px from an edge)",
                r.scene, r.projection, r.shading, r.antialias, r.outside, r.worst
            )
        })
        .collect();
    s.push_str(&format!(
        "| coverage: zero mismatches outside the 1/256 px band, every scene and setting | {} | {} |\n",
        if bad.is_empty() {
            "0".to_string()
        } else {
            format!("{outside}: {}", bad.join("; "))
        },
        if bad.is_empty() { "yes" } else { "no" }
    ));
    for r in rows
        .iter()
        .filter(|r| r.scene == "bunny" && r.antialias == 4)
    {
        s.push_str(&format!(
            "| bunny {} {} aa 4: PSNR ≥ 45 dB | {} | {} |\n",
            r.projection,
            r.shading,
            psnr_text(r.psnr),
            if r.psnr >= 45.0 { "yes" } else { "no" }
        ));
        s.push_str(&format!(
            "| bunny {} {} aa 4: mean error on fully covered pixels ≤ 0.5/255 | {:.3} | {} |\n",
            r.projection,
            r.shading,
            r.full_mean,
            if r.full_mean <= 0.5 { "yes" } else { "no" }
        ));
    }
    s
}
