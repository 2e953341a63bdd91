//! Skip what a scene doesn't need: for each reference config, the compiled
//! plan holds exactly the passes and planes of the features the config uses.
//!
//! Table-driven: [`FEATURES`] lists every optional feature with the passes
//! and planes it adds and when a config wants it. A feature that lands
//! later (SSAO, shadow maps, tone mapping, SVG output without pixel planes)
//! adds a row there and, if the reference configs below do not use it yet,
//! a config that does. The test then checks both directions: a config that
//! wants the feature has its passes and planes, one that does not has none
//! of them, and no pass or plane appears that no row accounts for.

use std::collections::BTreeSet;

use maquette::config::{Antialias, Config, GroupStyle, RenderMode, ToneMethod};
use maquette::geometry::{Mesh, MeshBuilder};
use maquette::graph::Plan;
use maquette::shading::{Lighting, Surface};
use serde_json::{json, Value};

/// An optional part of the pipeline.
struct Feature {
    name: &'static str,
    /// Passes it adds (names as in the plan).
    passes: &'static [&'static str],
    /// Planes it allocates (`<pass>.<output>`).
    planes: &'static [&'static str],
    /// Whether a config needs it.
    wanted: fn(&Config) -> bool,
}

/// What every PNG render runs: the resolve to RGBA8.
const CORE: Feature = Feature {
    name: "core",
    passes: &["resolve"],
    planes: &["resolve.rgba"],
    wanted: |_| true,
};

/// Whether a config draws the shaded surface (all but `mode: "wireframe"`,
/// which draws lines only).
fn surface(c: &Config) -> bool {
    c.mode != RenderMode::Wireframe
}

/// Whether some `highlight` group of [`cube`] (groups `a` and `b`) has `f`.
fn group(c: &Config, f: fn(&GroupStyle) -> bool) -> bool {
    c.highlight
        .iter()
        .any(|(name, style)| (name == "a" || name == "b") && f(style))
}

const FEATURES: &[Feature] = &[
    Feature {
        name: "surface",
        passes: &["raster", "shade"],
        planes: &["raster.tri", "raster.depth", "shade.color"],
        wanted: surface,
    },
    Feature {
        name: "tonemap",
        passes: &["tonemap"],
        planes: &["tonemap.color"],
        wanted: |c| surface(c) && c.tone_mapping.method != ToneMethod::None,
    },
    Feature {
        name: "stroke",
        passes: &["stroke"],
        planes: &["stroke.color"],
        wanted: |c| {
            surface(c)
                && ((c.stroke.color.is_some() && c.stroke.width > 0.0)
                    || group(c, |g| g.stroke.is_some() && g.stroke_width != Some(0.0)))
        },
    },
    Feature {
        name: "transparency",
        passes: &["transparency"],
        planes: &["transparency.color"],
        wanted: |c| {
            surface(c)
                && (c.mode == RenderMode::XRay || group(c, |g| g.opacity.is_some_and(|a| a < 1.0)))
        },
    },
    Feature {
        name: "wireframe",
        passes: &["wireframe"],
        planes: &["wireframe.color", "wireframe.coverage"],
        wanted: |c| matches!(c.mode, RenderMode::Wireframe | RenderMode::SolidWireframe),
    },
    Feature {
        name: "fxaa",
        // The resolve writes the lumas FXAA reads with the pixels.
        passes: &["fxaa"],
        planes: &["resolve.luma", "fxaa.rgba"],
        wanted: |c| c.antialias == Antialias::Fxaa,
    },
    // Normal planes: the shade pass interpolates normals per sample from
    // the triangle id, so no config stores them today (flat or smooth);
    // flat shading does not even compute corner normals
    // (`flat_shading_computes_no_smooth_normals`). A pass that needs them
    // per sample (SSAO, outlines) names its planes here with the condition
    // that wants them.
    Feature {
        name: "normal planes",
        passes: &[],
        planes: &[],
        wanted: |_| false,
    },
    // Lights, shading models, sss, fresnel, materials and colour maps add
    // no row: they are the shade pass's arithmetic (and the surface's base
    // colours), not passes. The configs below use each of them, so the
    // test checks they add nothing; `one_light_takes_the_key_light_path`
    // checks the single light's fast path.
    // Later rows, e.g.:
    // Feature { name: "ssao", passes: &["ssao", "ssao_blur"], planes: &["ssao.occlusion", ...], wanted: |c| c.ssao.enabled() },
    // Feature { name: "shadow maps", passes: &["shadow"], planes: &["shadow.depth"], wanted: |c| c.shadows.is_some() },
];

/// The reference's examples the engine renders (as in tests/snapshots.rs),
/// and variants that switch each feature of [`FEATURES`] on and off.
fn configs() -> Vec<(&'static str, Value)> {
    let proj = |p: &str| json!({"camera": [3, 2, 2], "stroke": {"color": "#111111", "width": 1.0}, "projection": p});
    let bunny = |extra: Value| {
        let mut o = json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25});
        for (k, v) in extra.as_object().expect("object") {
            o[k] = v.clone();
        }
        o
    };
    let mut v = vec![
        ("quickstart", json!({})),
        ("color", json!({"color": "#c0ffee"})),
        (
            "background",
            json!({"center": [0.5, 0.5, 0.5], "background": "#1a1a2e"}),
        ),
        ("transparent", json!({"background": null})),
        ("camera", json!({"camera": [0, 0, 10], "up": [0, 1, 0]})),
        (
            "spherical",
            json!({"up": [0, 1, 0], "azimuth": 30, "elevation": -10, "distance": 10}),
        ),
        ("fov20", json!({"up": [0, 1, 0], "fov": 20})),
        (
            "zoom_pan",
            json!({"up": [0, 1, 0], "zoom": 1.45, "pan": [-0.12, 0]}),
        ),
        (
            "hemisphere",
            bunny(json!({"specular": 0.3,
            "ambient": {"intensity": 0.4, "sky": "#8899cc", "ground": "#443322"}})),
        ),
        ("flat", bunny(json!({"smooth": false}))),
        ("specular", bunny(json!({"specular": 0.6, "shininess": 32}))),
        ("no_gamma", bunny(json!({"gamma_correction": false}))),
        ("ssaa2", bunny(json!({"antialias": 2}))),
        ("no_aa", bunny(json!({"antialias": 0}))),
        ("opacity", json!({"opacity": 0.5, "background": null})),
        // Variants: every feature on and off.
        (
            "stroke, no colour",
            json!({"stroke": {"color": "none", "width": 2}}),
        ),
        (
            "stroke, zero width",
            json!({"stroke": {"color": "#000000", "width": 0}}),
        ),
        ("stroke, aa 0", json!({"stroke": "#000000", "antialias": 0})),
        (
            "stroke, aa 4",
            json!({"stroke": {"color": "#000000", "width": 1.5}, "antialias": 4}),
        ),
        ("aa 3", json!({"antialias": 3})),
        ("aa 4, flat", json!({"antialias": 4, "smooth": false})),
        // Tone mapping.
        ("reinhard", json!({"tone_mapping": "reinhard"})),
        (
            "aces, exposure",
            json!({"tone_mapping": {"method": "aces", "exposure": 1.5}, "antialias": 0}),
        ),
        (
            "aces, stroke, x-ray",
            json!({"tone_mapping": "aces", "stroke": "#000000", "mode": "x-ray"}),
        ),
        ("tone mapping off", json!({"tone_mapping": ""})),
        // Render modes.
        ("x-ray", json!({"mode": "x-ray", "xray_opacity": 0.3})),
        ("x-ray, aa 2", json!({"mode": "x-ray", "antialias": 2})),
        ("wireframe", json!({"mode": "wireframe"})),
        (
            "wireframe, stroke, tone mapping",
            json!({"mode": "wireframe", "stroke": "#000000", "tone_mapping": "aces", "antialias": 0}),
        ),
        ("solid+wireframe", json!({"mode": "solid+wireframe"})),
        (
            "solid+wireframe, x-ray-free translucent group",
            json!({"mode": "solid+wireframe", "highlight": {"a": {"opacity": 0.5}}}),
        ),
        ("solid", json!({"mode": "solid"})),
        // Highlight groups: colour and material only, translucent, stroked.
        ("highlight colour", json!({"highlight": {"a": "#ff0000"}})),
        (
            "highlight material",
            json!({"highlight": {"a": {"color": "#ff0000", "specular": 0.8, "shininess": 64}}}),
        ),
        (
            "highlight opaque",
            json!({"highlight": {"b": {"opacity": 1.0}}}),
        ),
        (
            "highlight translucent",
            json!({"highlight": {"b": {"opacity": 0.4}}}),
        ),
        (
            "highlight stroke",
            json!({"highlight": {"a": {"stroke": "#00ff00"}}}),
        ),
        (
            "highlight stroke, zero width",
            json!({"highlight": {"a": {"stroke": "#00ff00", "stroke_width": 0}}}),
        ),
        // Lights, shading models and colour maps: no pass of their own.
        (
            "one directional light",
            json!({"lights": [{"type": "directional", "vector": [1, 2, 3]}]}),
        ),
        (
            "three lights",
            json!({"lights": [
                {"type": "directional", "vector": [1, 2, 3]},
                {"type": "positional", "vector": [2, 0, 1], "color": "#ffeecc"},
                {"type": "area", "vector": [0, 3, 0], "size": 0.5, "intensity": 0.5}
            ]}),
        ),
        ("gooch", json!({"shading": "gooch"})),
        ("cel", json!({"shading": "cel", "cel_bands": 3})),
        ("normal", json!({"shading": "normal"})),
        ("flat model", json!({"shading": "flat"})),
        ("sss", json!({"sss": true})),
        (
            "fresnel",
            json!({"fresnel": {"intensity": 0.3, "power": 5}}),
        ),
        ("materials", json!({"materials": {"red": "#ff0000"}})),
        (
            "curvature",
            json!({"color_map": "curvature", "vertex_smoothing": 2}),
        ),
        (
            "overhang",
            json!({"color_map": "overhang", "overhang_angle": 30}),
        ),
        (
            "scalar",
            json!({"color_map": "scalar", "scalar_function": "x + y*z"}),
        ),
    ];
    for p in [
        "perspective",
        "orthographic",
        "isometric",
        "dimetric",
        "trimetric",
        "military",
        "cabinet",
        "cavalier",
    ] {
        v.push((p, proj(p)));
    }
    v
}

fn config(options: &Value) -> Config {
    let mut o = options.clone();
    o["width"] = json!(150);
    o["height"] = json!(100);
    Config::from_value(&o).unwrap_or_else(|e| panic!("{options}: {e}"))
}

/// A unit cube whose first six triangles are OBJ group `a`, the others
/// `b`, with alternating materials `red` and `blue`.
fn cube() -> Mesh {
    let mut b = MeshBuilder::cuboid([0.0; 3], [1.0; 3]);
    b.face_groups = (0..b.indices.len()).map(|i| (i >= 6) as u16).collect();
    b.group_names = vec!["a".into(), "b".into()];
    b.face_materials = (0..b.indices.len()).map(|i| (i % 2) as u16).collect();
    b.material_names = vec!["red".into(), "blue".into()];
    b.finish()
}

fn plan<'a>(mesh: &'a Mesh, config: &Config) -> Plan<'a> {
    maquette::frame::build(mesh, config)
        .and_then(|f| f.graph.compile())
        .expect("plan")
}

fn set(v: &[&str]) -> BTreeSet<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn every_reference_config_runs_only_the_passes_and_planes_it_needs() {
    let mesh = cube();
    let mut wanted_somewhere = BTreeSet::new();
    let mut unwanted_somewhere = BTreeSet::new();
    for (name, options) in configs() {
        let c = config(&options);
        let plan = plan(&mesh, &c);
        let passes = set(&plan.pass_names());
        let planes = set(&plan.plane_names());
        let (mut want_passes, mut want_planes) = (set(CORE.passes), set(CORE.planes));
        for f in FEATURES {
            let on = (f.wanted)(&c);
            if on {
                wanted_somewhere.insert(f.name);
                want_passes.extend(set(f.passes));
                want_planes.extend(set(f.planes));
            } else {
                unwanted_somewhere.insert(f.name);
                for p in f.passes {
                    assert!(
                        !passes.contains(*p),
                        "{name}: {} is off, yet pass {p} runs\n{plan}",
                        f.name
                    );
                }
                for p in f.planes {
                    assert!(
                        !planes.contains(*p),
                        "{name}: {} is off, yet plane {p} is allocated\n{plan}",
                        f.name
                    );
                }
            }
        }
        assert_eq!(passes, want_passes, "{name}: passes\n{plan}");
        assert_eq!(planes, want_planes, "{name}: planes\n{plan}");
        // Nothing was declared only to be culled: frame.rs adds what is needed.
        assert!(plan.culled.is_empty(), "{name}: culled {:?}", plan.culled);
        // No plane stores normals (see the "normal planes" row).
        assert!(
            !planes.iter().any(|p| p.contains("normal")),
            "{name}: a normal plane\n{plan}"
        );
        // Supersampling is the tiles' sample count, not another pass.
        assert_eq!(plan.frame.factor, c.antialias.factor(), "{name}");
        // The printed plan (what `maquette plan` shows) names the same passes.
        let text = plan.to_string();
        for p in &passes {
            assert!(
                text.contains(&format!("  pass {p}\n")),
                "{name}: {p} not printed\n{text}"
            );
        }
    }
    // The table is exercised both ways: each row is on in some config and
    // off in another (except rows no built feature wants yet).
    for f in FEATURES {
        if f.passes.is_empty() && f.planes.is_empty() {
            continue;
        }
        assert!(
            wanted_somewhere.contains(f.name),
            "no config uses {}",
            f.name
        );
        assert!(
            unwanted_somewhere.contains(f.name),
            "every config uses {}",
            f.name
        );
    }
}

#[test]
fn frame_memory_follows_the_features() {
    let mesh = cube();
    let mem = |o: Value| plan(&mesh, &config(&o)).memory();
    let px = 150 * 100;
    // Without FXAA: the one RGBA8 output plane. With it, the resolve's
    // lumas and the FXAA output too (4 bytes each per pixel).
    assert_eq!(mem(json!({"antialias": 0})).0, 4 * px);
    assert_eq!(mem(json!({"antialias": 1})).0, 3 * 4 * px);
    // Supersampling grows the tile scratch, not the frame: 16× the samples
    // a pixel at 4×4, in tiles of a quarter of the pixels (64² against 128²,
    // `FrameSize::tile_edge`).
    let (f0, t0) = mem(json!({"antialias": 0}));
    let (f4, t4) = mem(json!({"antialias": 4}));
    assert_eq!(f4, f0);
    assert_eq!(t4, 4 * t0);
    // A stroke adds one tile plane of f32 ×3 per sample.
    let (_, ts) = mem(json!({"antialias": 0, "stroke": "#000000"}));
    let edge = plan(&mesh, &config(&json!({"antialias": 0})))
        .frame
        .tile_edge() as usize;
    assert_eq!(edge, 128);
    assert_eq!(ts, t0 + edge * edge * 3 * 4);
}

#[test]
fn flat_shading_computes_no_smooth_normals() {
    for flat in [json!({"smooth": false}), json!({"shading": "flat"})] {
        let c = config(&flat);
        let mesh = cube();
        assert!(Surface::new(&mesh, &c).unwrap().smooth.is_none(), "{flat}");
        // A whole render, observed: no corner normals computed, no normal plane.
        let mut planes = Vec::new();
        maquette::render::render_observed(&mesh, &c, &mut |v: &maquette::graph::PlaneView| {
            planes.push(v.desc.name.clone())
        })
        .expect("render");
        assert!(
            !mesh.has_corner_normals(),
            "{flat}: corner normals computed"
        );
        assert!(!planes.is_empty());
        assert!(
            !planes.iter().any(|p| p.contains("normal")),
            "{flat}: {planes:?}"
        );
    }
    // The control: smooth shading does compute them (so the check above can fail).
    let mesh = cube();
    let smooth = config(&json!({"smooth": true}));
    assert!(Surface::new(&mesh, &smooth).unwrap().smooth.is_some());
    assert!(mesh.has_corner_normals());
}

/// "A single light path when there is one light": the default light and
/// `lights` with one directional light take the key-light fast path; what
/// needs the general loop does not.
#[test]
fn one_light_takes_the_key_light_path() {
    let mesh = cube();
    let key = |o: Value| {
        let c = config(&o);
        let frame = maquette::frame::build(&mesh, &c).expect("frame");
        Lighting::new(&c, &frame.camera, &mesh)
            .key_light()
            .is_some()
    };
    for one in [
        json!({}),
        json!({"light_dir": [-1, 2, 0.5]}),
        json!({"lights": [{"type": "directional", "vector": [1, 2, 3]}]}),
        json!({"lights": {"vector": [1, 2, 3], "color": "#ffeecc", "intensity": 0.8}}),
        json!({"specular": 0.6, "fresnel": 0.3, "color_map": "curvature"}),
        json!({"smooth": false, "tone_mapping": "aces"}),
    ] {
        assert!(key(one.clone()), "{one}: not the key-light path");
    }
    for general in [
        json!({"lights": [{"vector": [1, 2, 3]}, {"vector": [-1, 0, 1]}]}),
        json!({"lights": [{"type": "positional", "vector": [2, 0, 1]}]}),
        json!({"lights": [{"type": "area", "vector": [2, 0, 1], "size": 0.5}]}),
        json!({"shading": "gooch"}),
        json!({"shading": "cel"}),
        json!({"sss": true}),
    ] {
        assert!(!key(general.clone()), "{general}: took the key-light path");
    }
}

/// SVG is the vector writer, not the pass graph: no pass runs and no pixel
/// plane is allocated (the observer sees none), and the frame builder
/// refuses it rather than building a graph nobody runs.
#[test]
fn svg_builds_no_pass_graph_and_no_pixel_planes() {
    let mesh = cube();
    for o in [
        json!({"format": "svg"}),
        json!({"format": "svg", "antialias": 4, "stroke": "#000000", "tone_mapping": "aces"}),
        json!({"format": "svg", "mode": "x-ray"}),
        json!({"format": "svg", "mode": "wireframe"}),
    ] {
        let c = config(&o);
        let mut seen = 0;
        let out =
            maquette::render::render_observed(&mesh, &c, &mut |_: &maquette::graph::PlaneView| {
                seen += 1
            })
            .expect("svg");
        assert!(
            matches!(out, maquette::Output::Svg(ref s) if s.contains("<svg")),
            "{o}"
        );
        assert_eq!(seen, 0, "{o}: planes observed");
        let err = maquette::frame::build(&mesh, &c)
            .err()
            .expect("no graph for svg");
        assert!(err.to_string().contains("svg"), "{err}");
    }
    // The control: the same observer sees the planes of a PNG render.
    let mut seen = 0;
    maquette::render::render_observed(
        &mesh,
        &config(&json!({})),
        &mut |_: &maquette::graph::PlaneView| seen += 1,
    )
    .expect("png");
    assert!(seen > 0);
}

/// `maquette plan` prints the plan the library compiles, so the plan a user
/// reads is the one that runs.
#[cfg(feature = "cli")]
#[test]
fn the_cli_prints_the_compiled_plan() {
    for (name, options) in [
        ("no_aa", json!({"antialias": 0})),
        ("stroke", json!({"stroke": "#000000"})),
    ] {
        let c = config(&options);
        let mut args = vec!["plan".to_string()];
        for (k, v) in c_options(&options) {
            args.push("--set".into());
            args.push(format!("{k}={v}"));
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_maquette"))
            .args(&args)
            .output()
            .expect("run maquette");
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let printed = String::from_utf8_lossy(&out.stdout);
        assert_eq!(printed.trim_end(), plan(&cube(), &c).to_string(), "{name}");
    }
}

#[cfg(feature = "cli")]
fn c_options(options: &Value) -> Vec<(String, String)> {
    let mut o = options.clone();
    o["width"] = json!(150);
    o["height"] = json!(100);
    o.as_object()
        .expect("object")
        .iter()
        .map(|(k, v)| (k.clone(), v.to_string()))
        .collect()
}
