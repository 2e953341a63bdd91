//! Base colours: precedence, names, and the three colour maps.

use super::*;
use crate::geometry::MeshBuilder;
use serde_json::json;

fn model(name: &str) -> Mesh {
    let path = format!("{}/../shared/models/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let format = crate::io::ModelFormat::from_path(name).expect("known extension");
    crate::io::load(format, &bytes).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The config of `v`, in sRGB (`gamma_correction: false`) unless it says,
/// so colours compare with their hex values.
fn config(mut v: serde_json::Value) -> Config {
    if v.get("gamma_correction").is_none() {
        v["gamma_correction"] = json!(false);
    }
    Config::from_json(&v.to_string()).unwrap_or_else(|e| panic!("{v}: {e}"))
}

/// The colours as a render resolves them; each test's calls also check
/// that the mesh's memo gives what resolving afresh does.
fn resolve(mesh: &Mesh, config: &Config) -> Result<BaseColors> {
    let space = ColorSpace::of(config);
    let kept = super::resolve(mesh, config, space).map(Arc::unwrap_or_clone);
    let fresh =
        super::resolve(&mesh.clone_without_memos(), config, space).map(Arc::unwrap_or_clone);
    match (&kept, &fresh) {
        (Ok(a), Ok(b)) => assert_eq!(a, b, "the memo's colours are the config's"),
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
        _ => panic!("the memo and a fresh resolve disagree: {kept:?} against {fresh:?}"),
    }
    kept
}

#[test]
fn colours_are_kept_for_the_same_options_and_only_those() {
    let m = model("bunny.obj");
    let space = ColorSpace::of(&config(json!({})));
    let curvature = config(json!({"color_map": "curvature"}));
    let first = super::resolve(&m, &curvature, space).expect("resolves");
    // Another camera and light: the same colours, not resolved again.
    let moved = config(json!({"color_map": "curvature", "azimuth": 40, "light_dir": [1, 0, 0]}));
    assert!(Arc::ptr_eq(
        &first,
        &super::resolve(&m, &moved, space).expect("resolves")
    ));
    // Each option the colours depend on resolves them again.
    for changed in [
        json!({"color_map": "curvature", "vertex_smoothing": 3}),
        json!({"color_map": "curvature", "color_map_palette": ["#000000", "#ffffff"]}),
        json!({"color_map": "overhang"}),
        json!({"color_map": "overhang", "overhang_angle": 30}),
        json!({"color_map": "overhang", "up": [0, 1, 0]}),
        json!({"color_map": "scalar", "scalar_function": "x"}),
        json!({"color_map": "scalar", "scalar_function": "y"}),
        json!({"color": "#ff0000", "materials": {}}),
    ] {
        let c = config(changed.clone());
        let again = super::resolve(&m, &c, space).expect("resolves");
        assert!(!Arc::ptr_eq(&first, &again), "{changed}");
        let fresh = super::resolve(&m.clone_without_memos(), &c, space).expect("resolves");
        assert_eq!(*again, *fresh, "{changed}");
    }
    // The colour space too.
    let linear = ColorSpace::of(&config(json!({"gamma_correction": true})));
    let a = super::resolve(&m, &curvature, linear).expect("resolves");
    let b = super::resolve(&m, &curvature, linear).expect("resolves");
    assert!(Arc::ptr_eq(&a, &b));
    assert_ne!(*a, *first);
}

fn hex(s: &str) -> [f32; 3] {
    let v = u32::from_str_radix(s.trim_start_matches('#'), 16).expect("hex");
    [v >> 16, v >> 8 & 0xff, v & 0xff].map(|c| c as f32 / 255.0)
}

fn close(a: [f32; 3], b: [f32; 3]) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() < 1e-5)
}

#[test]
fn no_option_keeps_the_file_colours() {
    for name in ["colored_cube.stl", "rubi_blender.ply", "bunny.obj"] {
        let m = model(name);
        let b = resolve(&m, &config(json!({"color": "#123456"}))).expect("resolves");
        assert_eq!(
            (&b.face, &b.vertex),
            (&m.face_colors, &m.vertex_colors),
            "{name}"
        );
    }
}

#[test]
fn materials_colour_their_faces_and_the_rest_keep_color() {
    let m = model("cube.obj");
    let c =
        config(json!({"color": "#777777", "materials": {"face4": "#2ecc71", "face6": "#ff2222"}}));
    let b = resolve(&m, &c).expect("resolves");
    assert_eq!(b.vertex, None);
    let faces = b.face.expect("face colours");
    let ids = m.face_materials.as_ref().expect("materials");
    for (f, &id) in ids.iter().enumerate() {
        let want = match m.material_names[id as usize].as_str() {
            "face4" => hex("#2ecc71"),
            "face6" => hex("#ff2222"),
            _ => hex("#777777"),
        };
        assert!(close(faces[f], want), "face {f}: {:?}", faces[f]);
    }
    assert_eq!(
        ids.iter()
            .filter(|&&i| m.material_names[i as usize] == "face4")
            .count(),
        2
    );
}

#[test]
fn unknown_names_are_errors_that_list_the_models_names() {
    let m = model("cube.obj");
    let e = resolve(&m, &config(json!({"materials": {"face7": "#fff"}}))).expect_err("typo");
    assert_eq!(
        e.0,
        "materials.face7: the model has no such name; did you mean `face1`? \
         (its materials (OBJ `usemtl`): face1, face2, face3, face4, face5, face6)"
    );
    let e = resolve(&m, &config(json!({"highlight": {"top": "#fff"}}))).expect_err("no groups");
    assert_eq!(e.0, "highlight.top: the model has no groups (OBJ `g`/`o`)");
    let bunny = model("bunny.obj");
    let e = resolve(&bunny, &config(json!({"materials": {"fur": "#fff"}}))).expect_err("none");
    assert_eq!(
        e.0,
        "materials.fur: the model has no materials (OBJ `usemtl`)"
    );
    let crank = model("crankshaft.obj");
    let e = resolve(
        &crank,
        &config(json!({"highlight": {"Model__Pistn_B": "#fff"}})),
    )
    .expect_err("typo");
    assert!(
        e.0.starts_with(
            "highlight.Model__Pistn_B: the model has no such name; did you mean `Model__Piston_B`? \
             (its groups (OBJ `g`/`o`): Model__Piston_F, Model__Head,"
        ),
        "{}",
        e.0
    );
}

#[test]
fn highlight_colours_groups_and_beats_materials() {
    let m = model("brain_skull.obj");
    let c = config(json!({
        "color": "#e8e8e8",
        "materials": {"Brain_pink": "#00ff00"},
        "highlight": {"Brain": {"color": "#ee69b4"}, "Skull": {}},
    }));
    let b = resolve(&m, &c).expect("resolves");
    let faces = b.face.expect("face colours");
    let groups = m.face_groups.as_ref().expect("groups");
    let mats = m.face_materials.as_ref().expect("materials");
    let (mut brain, mut skull_pink) = (0, 0);
    for f in 0..faces.len() {
        let group = m.group_names[groups[f] as usize].as_str();
        let material = m.material_names[mats[f] as usize].as_str();
        let want = match (group, material) {
            ("Brain", _) => hex("#ee69b4"),
            // Skull's entry has no colour: its material's, else `color`.
            (_, "Brain_pink") => hex("#00ff00"),
            _ => hex("#e8e8e8"),
        };
        brain += usize::from(group == "Brain");
        skull_pink += usize::from(group != "Brain" && material == "Brain_pink");
        assert!(
            close(faces[f], want),
            "face {f} ({group}, {material}): {:?}",
            faces[f]
        );
    }
    assert!(brain > 100, "{brain} brain faces");
    let _ = skull_pink; // the file may or may not use the material outside the brain
}

#[test]
fn crankshaft_groups_as_in_the_reference() {
    let m = model("crankshaft.obj");
    let c = config(json!({
        "color": "#777777",
        "highlight": {"Model__Camshaft": "#ff0000", "Model__Crankshaft": "#00ff00",
                      "Model__Piston_B": {"color": "#0000ff"}},
    }));
    let faces = resolve(&m, &c)
        .expect("resolves")
        .face
        .expect("face colours");
    let groups = m.face_groups.as_ref().expect("groups");
    let mut seen = [0usize; 4];
    for (f, &g) in groups.iter().enumerate() {
        let (k, want) = match m.group_names[g as usize].as_str() {
            "Model__Camshaft" => (0, "#ff0000"),
            "Model__Crankshaft" => (1, "#00ff00"),
            "Model__Piston_B" => (2, "#0000ff"),
            _ => (3, "#777777"),
        };
        seen[k] += 1;
        assert!(close(faces[f], hex(want)), "face {f}");
    }
    assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
}

#[test]
fn highlight_over_a_colour_map_masks_the_vertex_colours() {
    let m = model("crankshaft.obj");
    let c = config(json!({"color_map": "curvature", "highlight": {"Model__Camshaft": "#ff0000"}}));
    let b = resolve(&m, &c).expect("resolves");
    let wins = b.face_wins.expect("a mask");
    let groups = m.face_groups.as_ref().expect("groups");
    for (f, &g) in groups.iter().enumerate() {
        let camshaft = m.group_names[g as usize] == "Model__Camshaft";
        assert_eq!(wins[f], camshaft, "face {f}");
        if camshaft {
            assert!(close(b.face.as_ref().expect("faces")[f], hex("#ff0000")));
        }
    }
    assert_eq!(b.vertex.expect("vertex colours").len(), m.vertex_count());
}

#[test]
fn palette_table_matches_the_exact_gradient() {
    for gamma in [false, true] {
        let c = config(json!({"gamma_correction": gamma,
                              "color_map_palette": ["#1a0533", "#6b2fa0", "#e85d75", "#ffcc33"]}));
        let space = ColorSpace::of(&c);
        let stops: Vec<[f32; 3]> = c.color_map_palette.iter().map(|c| c.0).collect();
        let p = Palette::new(&c, space);
        for k in 0..=1000 {
            let t = k as f32 / 1000.0;
            let (got, want) = (p.at(t), space.rgb(palette_color(&stops, t)));
            assert!(
                (0..3).all(|j| (got[j] - want[j]).abs() < 5e-4),
                "t {t}: {got:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn palette_interpolates_between_stops() {
    let p = DEFAULT_PALETTE;
    assert_eq!(palette_color(&p, 0.0), [0.0, 0.0, 1.0]);
    assert_eq!(palette_color(&p, 1.0), [1.0, 0.0, 0.0]);
    assert_eq!(palette_color(&p, 0.5), [0.0, 1.0, 0.0]);
    assert_eq!(palette_color(&p, 0.125), [0.0, 0.5, 1.0]);
    assert_eq!(palette_color(&p, f32::NAN), [0.0, 0.0, 1.0]);
    assert_eq!(palette_color(&p, 7.0), [1.0, 0.0, 0.0]);
    let two = [[0.0; 3], [1.0; 3]];
    assert_eq!(palette_color(&two, 0.25), [0.25; 3]);
}

/// A unit cube far from the origin, so original coordinates matter.
fn far_cube() -> Mesh {
    MeshBuilder::cuboid([100.0, 200.0, 300.0], [101.0, 201.0, 301.0]).finish()
}

#[test]
fn scalar_map_uses_file_coordinates_normalised_min_to_max() {
    let m = far_cube();
    let c = config(json!({"color_map": "scalar", "scalar_function": "x + y / 1000"}));
    let v = resolve(&m, &c)
        .expect("resolves")
        .vertex
        .expect("vertex colours");
    for (i, col) in v.iter().enumerate() {
        let p = m.world_position(i);
        let t = ((p[0] + p[1] / 1000.0) - 100.2) / 1.001;
        assert!(
            close(*col, palette_color(&DEFAULT_PALETTE, t as f32)),
            "vertex {i} at {p:?}: {col:?}"
        );
    }
    let palette = config(json!({"color_map": "scalar", "scalar_function": "z",
                                "color_map_palette": ["#000000", "#ffffff"]}));
    let v = resolve(&m, &palette)
        .expect("resolves")
        .vertex
        .expect("colours");
    for (i, col) in v.iter().enumerate() {
        let want = if m.world_position(i)[2] > 300.5 {
            1.0
        } else {
            0.0
        };
        assert!(close(*col, [want; 3]), "vertex {i}: {col:?}");
    }
}

#[test]
fn scalar_map_non_finite_values_get_documented_colours() {
    let m = far_cube();
    let map = |f: &str| {
        let c = config(json!({"color_map": "scalar", "scalar_function": f}));
        resolve(&m, &c).expect("resolves").vertex.expect("colours")
    };
    let (blue, red) = (DEFAULT_PALETTE[0], DEFAULT_PALETTE[4]);
    // 1/0 = +∞ at x = 100 (last colour); the finite values span the rest.
    for (i, c) in map("1 / (x - 100)").iter().enumerate() {
        let want = if m.world_position(i)[0] == 100.0 {
            red
        } else {
            blue
        };
        assert!(close(*c, want), "vertex {i}: {c:?}");
    }
    // NaN and −∞: the first colour.
    for f in ["sqrt(100.5 - x)", "ln(x - 100)", "0/0", "7"] {
        let colours = map(f);
        assert!(colours.iter().all(|c| c.iter().all(|v| v.is_finite())));
        for (i, c) in colours.iter().enumerate() {
            if m.world_position(i)[0] == 100.0 || f == "0/0" || f == "7" {
                assert!(close(*c, blue), "{f}, vertex {i}: {c:?}");
            }
        }
    }
    let e = resolve(
        &m,
        &config(json!({"color_map": "scalar", "scalar_function": "x"})).clone_with("sn(x)"),
    )
    .expect_err("bad expression");
    assert_eq!(
        e.0,
        "scalar_function: unknown function `sn` at column 1; did you mean `sin`?"
    );
}

trait CloneWith {
    fn clone_with(&self, f: &str) -> Config;
}
impl CloneWith for Config {
    /// The config with `scalar_function` replaced without the parser's check.
    fn clone_with(&self, f: &str) -> Config {
        let mut c = self.clone();
        c.scalar_function = f.to_string();
        c
    }
}

#[test]
fn curvature_map_of_a_box_is_symmetric_and_of_a_plane_is_flat() {
    let m = far_cube();
    let c = config(json!({"color_map": "curvature", "vertex_smoothing": 0}));
    let v = resolve(&m, &c).expect("resolves").vertex.expect("colours");
    // The eight corners are alike up to the triangulation (two corners
    // meet six triangles, the others three or four): the yellow–red end.
    assert!(
        v.iter().all(|c| c[0] == 1.0 && c[1] < 0.3 && c[2] == 0.0),
        "{v:?}"
    );
    assert!(v.iter().any(|c| close(*c, DEFAULT_PALETTE[4])), "{v:?}");
    let mut b = MeshBuilder::default();
    b.positions = vec![
        [0.0, 0.0, 5.0],
        [3.0, 0.0, 5.0],
        [3.0, 2.0, 5.0],
        [0.0, 2.0, 5.0],
        [1.5, 1.0, 5.0],
    ];
    b.indices = vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
    let plane = b.finish();
    for smoothing in [0, 4] {
        let c = config(json!({"color_map": "curvature", "vertex_smoothing": smoothing}));
        let v = resolve(&plane, &c)
            .expect("resolves")
            .vertex
            .expect("colours");
        assert!(v.iter().all(|c| close(*c, DEFAULT_PALETTE[0])), "{v:?}");
    }
}

#[test]
fn curvature_map_of_the_bunny_spans_the_palette_and_smoothing_calms_it() {
    let m = model("bunny.obj");
    let colours = |s: u32| {
        let c = config(json!({"color_map": "curvature", "vertex_smoothing": s}));
        resolve(&m, &c).expect("resolves").vertex.expect("colours")
    };
    let red = |v: &[[f32; 3]]| v.iter().filter(|c| close(**c, DEFAULT_PALETTE[4])).count();
    let (raw, smooth) = (colours(0), colours(4));
    // 5 % (and ties) at the top colour by construction.
    let n = m.vertex_count();
    assert!(
        red(&raw) >= n / 25 && red(&raw) < n / 10,
        "{} of {n}",
        red(&raw)
    );
    // Neighbouring vertices differ less after smoothing.
    let roughness = |v: &[[f32; 3]]| -> f32 {
        m.indices
            .iter()
            .map(|t| {
                (0..3)
                    .map(|k| (v[t[0] as usize][k] - v[t[1] as usize][k]).abs())
                    .sum::<f32>()
            })
            .sum()
    };
    assert!(
        roughness(&smooth) < 0.7 * roughness(&raw),
        "{} vs {}",
        roughness(&smooth),
        roughness(&raw)
    );
}

/// A table top (2 × 2 × 0.2, underside at height 1) on a leg (0.4 × 0.4 × 1
/// from the bed at height 0), `up` along z.
fn table() -> Mesh {
    let top = MeshBuilder::cuboid([-1.0, -1.0, 1.0], [1.0, 1.0, 1.2]);
    let leg = MeshBuilder::cuboid([-0.2, -0.2, 0.0], [0.2, 0.2, 1.0]);
    let mut b = top.clone();
    let base = b.positions.len() as u32;
    b.positions.extend(leg.positions);
    b.indices
        .extend(leg.indices.iter().map(|t| t.map(|i| i + base)));
    b.finish()
}

#[test]
fn overhang_marks_ceilings_not_walls_or_the_bed() {
    let m = table();
    let normals = m.face_normals();
    let faces = |angle: f64, up: [f64; 3]| {
        let c = config(json!({"color_map": "overhang", "overhang_angle": angle, "up": up}));
        resolve(&m, &c)
            .expect("resolves")
            .face
            .expect("face colours")
    };
    let f = faces(45.0, [0.0, 0.0, 1.0]);
    for (k, n) in normals.iter().enumerate() {
        let centre_z: f32 = m.indices[k]
            .iter()
            .map(|&i| m.world_position(i as usize)[2] as f32)
            .sum::<f32>()
            / 3.0;
        // Only the table top's underside (downward, at height 1) needs support;
        // the leg's foot is on the bed, walls are vertical, tops face up.
        let want = if n.z < -0.5 && centre_z > 0.5 {
            OVERHANG_RED
        } else {
            OVERHANG_GREEN
        };
        assert!(close(f[k], want), "face {k} normal {n:?}: {:?}", f[k]);
    }
    assert_eq!(f.iter().filter(|c| close(**c, OVERHANG_RED)).count(), 2);
    // With `up` along x, the −x walls face down: at 0° all four (top's and
    // leg's), and the leg's −x wall is not on the bed (x = −0.2 > −1).
    let f = faces(0.0, [1.0, 0.0, 0.0]);
    assert_eq!(
        f.iter().filter(|c| close(**c, OVERHANG_RED)).count(),
        2,
        "the leg's −x wall"
    );
    // 90°: nothing leans more than 90° from vertical.
    assert!(faces(90.0, [0.0, 0.0, 1.0])
        .iter()
        .all(|c| close(*c, OVERHANG_GREEN)));
}

#[test]
fn overhang_threshold_separates_slopes() {
    // An octahedron standing on its lower tip: lower faces lean 35.3° from
    // vertical (normals 54.7° from straight down).
    let mut b = MeshBuilder::default();
    b.positions = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    for (a, c) in [(0, 2), (2, 1), (1, 3), (3, 0)] {
        b.indices.push([a, c, 4]);
        b.indices.push([c, a, 5]);
    }
    let m = b.finish();
    let count = |angle: f64| {
        let c = config(json!({"color_map": "overhang", "overhang_angle": angle, "up": [0, 0, 1]}));
        let f = resolve(&m, &c).expect("resolves").face.expect("faces");
        f.iter().filter(|c| close(**c, OVERHANG_RED)).count()
    };
    assert_eq!(count(30.0), 4);
    assert_eq!(count(35.0), 4);
    assert_eq!(count(36.0), 0);
    assert_eq!(count(45.0), 0);
}
