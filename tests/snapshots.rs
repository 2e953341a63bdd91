//! Snapshots per pass: the plan of each reference config, a digest of every
//! intermediate plane, and a small PNG per config for review.
//!
//! Digests are exact (renders are deterministic); the review PNGs under
//! `tests/snapshots/review/` are compared with a tolerance of 2/255 so that
//! a reviewed picture stays the reference. Set `MAQUETTE_UPDATE_REVIEW=1` to
//! rewrite them (then look at them before committing).

use maquette::config::Config;
use maquette::graph::{Buffer, PlaneView};
use maquette::io::{load, ModelFormat};
use maquette::render::render_observed;
use serde_json::json;

/// The reference's examples covered by the engine, shrunk to 96 px.
fn cases() -> Vec<(&'static str, &'static str, serde_json::Value)> {
    let proj = |p: &str| json!({"camera": [3, 2, 2], "stroke": {"color": "#111111", "width": 1.0}, "projection": p});
    vec![
        ("quickstart", "cube.stl", json!({})),
        ("color", "cube.stl", json!({"color": "#c0ffee"})),
        (
            "background",
            "cube.stl",
            json!({"center": [0.5, 0.5, 0.5], "background": "#1a1a2e"}),
        ),
        ("transparent", "cube.stl", json!({"background": null})),
        (
            "camera",
            "teapot.obj",
            json!({"camera": [0, 0, 10], "up": [0, 1, 0]}),
        ),
        (
            "spherical",
            "teapot.obj",
            json!({"up": [0, 1, 0], "azimuth": 30, "elevation": -10, "distance": 10}),
        ),
        ("fov20", "teapot.obj", json!({"up": [0, 1, 0], "fov": 20})),
        (
            "fov10_raw",
            "teapot.obj",
            json!({"up": [0, 1, 0], "azimuth": 45, "distance": 30, "auto_fit": false, "fov": 10}),
        ),
        (
            "zoom_pan",
            "teapot.obj",
            json!({"up": [0, 1, 0], "zoom": 1.45, "pan": [-0.12, 0]}),
        ),
        ("perspective", "cube.stl", proj("perspective")),
        ("orthographic", "cube.stl", proj("orthographic")),
        ("isometric", "cube.stl", proj("isometric")),
        ("dimetric", "cube.stl", proj("dimetric")),
        ("trimetric", "cube.stl", proj("trimetric")),
        ("military", "cube.stl", proj("military")),
        ("cabinet", "cube.stl", proj("cabinet")),
        ("cavalier", "cube.stl", proj("cavalier")),
        (
            "hemisphere",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "specular": 0.3,
            "ambient": {"intensity": 0.4, "sky": "#8899cc", "ground": "#443322"}}),
        ),
        (
            "flat",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "smooth": false}),
        ),
        (
            "specular",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "specular": 0.6, "shininess": 32}),
        ),
        (
            "no_gamma",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "gamma_correction": false}),
        ),
        (
            "ssaa2",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "antialias": 2}),
        ),
        (
            "no_aa",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "antialias": 0}),
        ),
        // Shading & Lighting: each shading model and light type.
        (
            "blinn_phong",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "specular": 0.4, "shading": "blinn-phong"}),
        ),
        (
            "shading_flat",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "shading": "flat"}),
        ),
        (
            "shading_normal",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "shading": "normal"}),
        ),
        (
            "shading_cel",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "shading": "cel", "cel_bands": 3}),
        ),
        (
            "shading_gooch",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "shading": "gooch", "light_dir": [-1, 2, 1]}),
        ),
        (
            "multi_light",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.19, "ambient": 0.05, "specular": 0.5,
            "color": "#cccccc", "lights": [
                {"type": "positional", "vector": [3, 3, 0], "color": "#ff4444", "intensity": 1.2},
                {"type": "positional", "vector": [-3, 2, 2], "color": "#44ff44", "intensity": 1.0},
                {"type": "directional", "vector": [0, 1, 0], "color": "#4444ff", "intensity": 0.5}]}),
        ),
        (
            "area_light",
            "teapot.obj",
            json!({"up": [0, 1, 0], "specular": 0.8, "shininess": 64,
            "lights": [{"type": "area", "vector": [4, 7, 5], "size": 1.5, "color": "#fff", "intensity": 2.4}]}),
        ),
        (
            "sss",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25,
            "lights": [{"type": "positional", "vector": [-0.1, 0.14, -0.04], "color": "#ff0000", "intensity": 3.0}],
            "sss": {"intensity": 4, "power": 3.5, "distortion": 0.2}}),
        ),
        (
            "tone_reinhard",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "specular": 0.8, "tone_mapping": "reinhard",
            "lights": [{"vector": [1, 2, 3], "intensity": 2.5}]}),
        ),
        (
            "tone_aces",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "specular": 0.8,
            "tone_mapping": {"method": "aces", "exposure": 1.5}, "lights": [{"vector": [1, 2, 3], "intensity": 2.5}]}),
        ),
        (
            "colored_stl",
            "colored_cube.stl",
            json!({"projection": "isometric"}),
        ),
        (
            "rubi_ply",
            "rubi_blender.ply",
            json!({"azimuth": 45, "elevation": 25, "distance": 8.7}),
        ),
        // Colour maps, materials and groups (the reference's examples).
        (
            "curvature",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "ambient": 0.3,
                   "specular": 0.5, "vertex_smoothing": 4, "color_map": "curvature"}),
        ),
        (
            "curvature_raw",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "ambient": 0.3,
                   "specular": 0.5, "vertex_smoothing": 0, "color_map": "curvature"}),
        ),
        (
            "overhang",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "ambient": 0.3,
                   "specular": 0.5, "color_map": "overhang", "overhang_angle": 45}),
        ),
        (
            "scalar_smoothstep",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "ambient": 0.3,
                   "specular": 0.5, "color_map": "scalar", "scalar_function": "smoothstep(-0.1, 0.1, x)"}),
        ),
        (
            "scalar_gyroid",
            "bunny.obj",
            json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "ambient": 0.3,
                   "specular": 0.5, "color_map": "scalar",
                   "scalar_function": "sin(x*60)*cos(y*60) + sin(y*60)*cos(z*60) + sin(z*60)*cos(x*60)",
                   "color_map_palette": ["#1a0533", "#6b2fa0", "#e85d75", "#ffcc33"]}),
        ),
        (
            "materials",
            "cube.obj",
            json!({"camera": [3, 3, 3],
                   "materials": {"face4": "#2ecc71", "face5": "#222222", "face6": "#ff2222"}}),
        ),
        (
            "highlight",
            "crankshaft.obj",
            json!({"camera": [-100, -100, 500], "up": [0, -1, 0], "zoom": 1.25, "pan": [0, 0.08],
                   "color": "#777777",
                   "highlight": {"Model__Camshaft": "#ff0000", "Model__Crankshaft": "#00ff00",
                                 "Model__Piston_B": {"color": "#0000ff"}}}),
        ),
        (
            "xray",
            "brain_skull.obj",
            json!({"azimuth": 270, "up": [0, 1, 0], "distance": 200, "xray_opacity": 0.3, "mode": "x-ray"}),
        ),
        (
            "wireframe",
            "teapot.obj",
            json!({"up": [0, 1, 0], "distance": 8, "auto_fit": false, "background": "#ffffff",
            "wireframe": {"color": "#cc3333", "width": 0.5}, "mode": "wireframe", "antialias": 2}),
        ),
        (
            "solid_wireframe",
            "teapot.obj",
            json!({"up": [0, 1, 0], "distance": 8, "antialias": 4, "mode": "solid+wireframe",
            "wireframe": {"width": 0.3}, "zoom": 1.2}),
        ),
    ]
}

fn model(name: &str) -> maquette::geometry::Mesh {
    let path = format!("{}/../shared/models/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    load(ModelFormat::from_path(name).expect("extension"), &bytes)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn config(options: &serde_json::Value) -> Config {
    let mut o = options.clone();
    o["width"] = json!(96);
    o["height"] = json!(96);
    Config::from_value(&o).unwrap_or_else(|e| panic!("{options}: {e}"))
}

/// Tile planes that hold a value only where `raster.tri` covers a sample:
/// elsewhere they keep whatever the tile's scratch held (undefined, and it
/// moves with the tile size and the order of stores), so their digests
/// leave those samples out, counted as empty.
const COVERED_ONLY: [&str; 4] = [
    "raster.depth",
    "shade.color",
    "tonemap.color",
    "stroke.color",
];

/// FNV-1a over the plane's quantised samples (f32 to 1/1024, so digests
/// read as values, not bit patterns); `covered`, `raster.tri`'s samples,
/// masks the [`COVERED_ONLY`] planes.
fn digest(view: &PlaneView, covered: Option<&[u32]>) -> String {
    let mut out = format!("{} {}x{}", view.desc.name, view.width, view.height);
    let mask = covered.filter(|_| COVERED_ONLY.contains(&view.desc.name.as_str()));
    let skip = |i: usize| mask.is_some_and(|ids| ids.get(i) == Some(&u32::MAX));
    for (c, buf) in view.channels.iter().enumerate() {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
            }
        };
        let (mut lo, mut hi, mut sum, mut n, mut nonfinite) =
            (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize, 0usize);
        let mut stat = |x: f64| {
            if x.is_finite() {
                lo = lo.min(x);
                hi = hi.max(x);
                sum += x;
                n += 1;
            } else {
                nonfinite += 1;
            }
        };
        match buf {
            Buffer::F32(v) => v.iter().enumerate().for_each(|(i, &x)| {
                if skip(i) {
                    stat(f64::NAN);
                    return;
                }
                stat(x as f64);
                eat(if x.is_finite() {
                    (x as f64 * 1024.0).round() as i64 as u64
                } else {
                    u64::MAX
                });
            }),
            Buffer::U32(v) => v.iter().for_each(|&x| {
                // u32::MAX is "no triangle": counted as empty.
                stat(if x != u32::MAX { x as f64 } else { f64::NAN });
                eat(x as u64);
            }),
            Buffer::Rgba8(v) => v.iter().for_each(|&x| {
                stat(x as f64);
                eat(x as u64);
            }),
        }
        let mean = if n > 0 { sum / n as f64 } else { 0.0 };
        let (lo, hi) = if n > 0 { (lo, hi) } else { (0.0, 0.0) };
        out += &format!(
            "\n  ch{c}: min {lo:.4} max {hi:.4} mean {mean:.4} empty {nonfinite} hash {h:016x}"
        );
    }
    out
}

fn review(name: &str, img: &maquette::Image) {
    let dir = format!("{}/tests/snapshots/review", env!("CARGO_MANIFEST_DIR"));
    let path = format!("{dir}/{name}.png");
    let update = std::env::var("MAQUETTE_UPDATE_REVIEW").is_ok();
    if update || !std::path::Path::new(&path).exists() {
        std::fs::create_dir_all(&dir).expect("review dir");
        image::save_buffer(
            &path,
            &img.rgba,
            img.width,
            img.height,
            image::ColorType::Rgba8,
        )
        .expect("write review png");
        assert!(
            update || std::env::var("CI").is_err(),
            "{path} is missing: run the tests locally and review it"
        );
        return;
    }
    let want = image::open(&path).expect("read review png").to_rgba8();
    assert_eq!(
        (want.width(), want.height()),
        (img.width, img.height),
        "{name}: size changed"
    );
    let worst = want
        .as_raw()
        .iter()
        .zip(&img.rgba)
        .map(|(a, b)| (*a as i32 - *b as i32).abs())
        .max()
        .unwrap_or(0);
    assert!(
        worst <= 2,
        "{name}: differs from the reviewed picture by {worst}/255 ({path})"
    );
}

#[test]
fn plans_and_plane_digests_of_the_reference_configs() {
    let mut meshes = std::collections::BTreeMap::new();
    for (name, file, options) in cases() {
        let mesh = meshes.entry(file).or_insert_with(|| model(file));
        let config = config(&options);
        let plan = maquette::frame::build(mesh, &config)
            .and_then(|f| f.graph.compile())
            .expect("plan");
        insta::assert_snapshot!(format!("plan_{name}"), plan.to_string());
        let mut digests = Vec::new();
        let mut covered: Option<Vec<u32>> = None;
        let out = render_observed(mesh, &config, &mut |v: &PlaneView| {
            digests.push(digest(v, covered.as_deref()));
            if let ("raster.tri", [Buffer::U32(ids)]) = (v.desc.name.as_str(), v.channels) {
                covered = Some(ids.clone());
            }
        })
        .expect("render");
        insta::assert_snapshot!(format!("planes_{name}"), digests.join("\n"));
        review(name, &out.into_image().expect("raster"));
    }
}
