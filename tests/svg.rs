//! SVG output: exact visibility against a brute-force depth test, coverage
//! without gaps, the modes, snapshots of small documents and bad input.

use maquette::config::Config;
use maquette::geometry::{Mesh, MeshBuilder};
use maquette::svg::{project, visibility};
use maquette::{render, Output};

fn model(name: &str) -> Mesh {
    let path = format!("{}/../shared/models/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let format = maquette::ModelFormat::from_path(name).expect("known format");
    maquette::io::load(format, &bytes).expect("model parses")
}

fn config(v: serde_json::Value) -> Config {
    let mut v = v;
    v["format"] = "svg".into();
    Config::from_json(&v.to_string()).expect("valid options")
}

fn svg(mesh: &Mesh, c: &Config) -> String {
    match render(mesh, c).expect("renders") {
        Output::Svg(s) => s,
        Output::Raster(_) => panic!("expected an SVG"),
    }
}

fn mesh(positions: Vec<[f64; 3]>, indices: Vec<[u32; 3]>) -> Mesh {
    let b = MeshBuilder {
        positions,
        indices,
        ..MeshBuilder::default()
    };
    b.finish()
}

/// Two triangles crossing each other along a line (an X seen from the side).
fn crossing_triangles() -> Mesh {
    mesh(
        vec![
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, -0.8],
            [1.0, 0.2, -0.8],
            [0.1, 0.0, 0.9],
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    )
}

/// Three strips, each over the next and under the one before: no depth
/// order exists (the classic cyclic overlap).
fn cyclic_strips() -> Mesh {
    let mut p = Vec::new();
    let mut idx = Vec::new();
    for k in 0..3 {
        let a = k as f64 * std::f64::consts::TAU / 3.0;
        let (c, s) = (a.cos(), a.sin());
        // A long thin triangle along direction a, off-centre by 0.4 so
        // the three cross pairwise at different places, rising from z = 0
        // to z = 0.6: by the rotational symmetry each lies over the next
        // where they cross.
        let base = p.len() as u32;
        let (nx, ny) = (-s, c);
        let (ox, oy) = (0.4 * nx, 0.4 * ny);
        p.push([ox - 1.2 * c + 0.3 * nx, oy - 1.2 * s + 0.3 * ny, 0.0]);
        p.push([ox - 1.2 * c - 0.3 * nx, oy - 1.2 * s - 0.3 * ny, 0.0]);
        p.push([ox + 1.2 * c, oy + 1.2 * s, 0.6]);
        idx.push([base, base + 1, base + 2]);
    }
    mesh(p, idx)
}

/// A soup of overlapping, interpenetrating random triangles.
fn soup(n: usize, seed: u64) -> Mesh {
    let mut s = seed;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut p = Vec::new();
    let mut idx = Vec::new();
    for t in 0..n {
        let c = [rnd(), rnd(), rnd()];
        for _ in 0..3 {
            p.push([c[0] + 0.6 * rnd(), c[1] + 0.6 * rnd(), c[2] + 0.6 * rnd()]);
        }
        let b = 3 * t as u32;
        idx.push([b, b + 1, b + 2]);
    }
    mesh(p, idx)
}

/// Signed distance (pixels, positive inside) of `p` to the boundary of a
/// convex positive-area polygon.
fn inside_by(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = poly.len();
    let mut m = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let l = (ex * ex + ey * ey).sqrt();
        m = m.min((ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / l);
    }
    m
}

/// At a grid of sample points: the face whose piece covers the point is the
/// nearest face there by brute force over all faces, and no two pieces
/// overlap. Points within 1e-6 px of a boundary or where the two nearest
/// depths are within 1e-9 are skipped (either answer is right there).
fn check_visible_set(mesh: &Mesh, options: serde_json::Value) -> usize {
    let c = config(options);
    let cam = maquette::camera::resolve(&c, mesh, 1.0).expect("camera");
    let (w, h) = (c.width, c.height);
    let faces = project::project(mesh, cam.view_proj, w, h, mesh.is_inside_out(), |away| {
        !(c.cull_backface && away)
    });
    let pieces = visibility::visible_pieces(&faces, |_| true, |_| true, w, h);
    let mut checked = 0;
    for iy in 0..113 {
        'points: for ix in 0..127 {
            let p = [
                (ix as f64 + 0.37) * w as f64 / 127.0,
                (iy as f64 + 0.61) * h as f64 / 113.0,
            ];
            // Brute force: the nearest face containing p.
            let mut hits: Vec<(f64, usize)> = Vec::new();
            for f in 0..faces.len() {
                let d = inside_by(faces.polygon(f), p);
                if d.abs() < 1e-6 {
                    continue 'points;
                }
                if d > 0.0 {
                    hits.push((faces.depth(f, p), f));
                }
            }
            hits.sort_by(|a, b| a.0.total_cmp(&b.0));
            if hits.len() >= 2 && hits[1].0 - hits[0].0 < 1e-9 {
                continue;
            }
            let mut covering = Vec::new();
            for (f, poly) in &pieces {
                let d = inside_by(poly, p);
                if d.abs() < 1e-6 {
                    continue 'points;
                }
                if d > 0.0 {
                    covering.push(*f);
                }
            }
            assert!(
                covering.len() <= 1,
                "{p:?} covered by pieces of {covering:?}"
            );
            assert_eq!(
                covering.first().copied(),
                hits.first().map(|h| h.1),
                "at {p:?}: visible piece vs nearest face (hits {hits:?})"
            );
            checked += 1;
        }
    }
    checked
}

#[test]
fn interpenetrating_triangles_are_split_along_their_intersection() {
    let m = crossing_triangles();
    let n = check_visible_set(
        &m,
        serde_json::json!({"cull_backface": false, "camera": [0.3, -3, 1.5]}),
    );
    assert!(n > 3000, "{n} points checked");
    // Both triangles are partly visible: each has a piece.
    let c = config(serde_json::json!({"cull_backface": false, "camera": [0.3, -3, 1.5]}));
    let cam = maquette::camera::resolve(&c, &m, 1.0).unwrap();
    let faces = project::project(&m, cam.view_proj, 500, 500, false, |_| true);
    let pieces = visibility::visible_pieces(&faces, |_| true, |_| true, 500, 500);
    assert_eq!(visibility::by_face(&pieces).count(), 2);
}

#[test]
fn cyclic_overlaps_have_no_depth_order_and_are_still_exact() {
    for camera in [[0.0, 0.0, 5.0], [0.4, -0.3, 4.0], [1.0, 1.0, 3.0]] {
        let n = check_visible_set(
            &cyclic_strips(),
            serde_json::json!({"cull_backface": false, "camera": camera}),
        );
        assert!(n > 1000, "{n}");
    }
}

#[test]
fn random_soups_match_the_brute_force_depth_test() {
    for seed in 1..4 {
        let n = check_visible_set(
            &soup(40, seed),
            serde_json::json!({"cull_backface": false, "projection": if seed == 2 { "orthographic" } else { "perspective" }}),
        );
        assert!(n > 5000, "{n}");
    }
}

#[test]
fn the_bunny_visible_set_matches_the_brute_force_depth_test() {
    let n = check_visible_set(&model("bunny.obj"), serde_json::json!({"up": [0, 1, 0]}));
    assert!(n > 3000, "{n}");
}

/// The filled paths of an SVG this renderer wrote: (fill, loops in view-box units).
fn parse_fills(svg: &str) -> Vec<(String, Vec<Vec<[i64; 2]>>)> {
    let mut out = Vec::new();
    for line in svg.lines() {
        let Some(rest) = line.strip_prefix("<path fill=\"#") else {
            continue;
        };
        let fill = rest[..6].to_string();
        let d = &rest[rest.find("d=\"").expect("d") + 3..];
        let d = &d[..d.find('"').expect("end of d")];
        out.push((fill, parse_path(d)));
    }
    out
}

/// M/m/l/z with integers, as `write.rs` emits them.
fn parse_path(d: &str) -> Vec<Vec<[i64; 2]>> {
    let mut loops: Vec<Vec<[i64; 2]>> = Vec::new();
    let mut cur = [0i64; 2];
    let mut start = [0i64; 2];
    let mut cmd = ' ';
    let mut nums: Vec<i64> = Vec::new();
    let b = d.as_bytes();
    let mut i = 0;
    let mut flush = |cmd: char, nums: &mut Vec<i64>, loops: &mut Vec<Vec<[i64; 2]>>| {
        for (k, pair) in nums.chunks(2).enumerate() {
            let v = [pair[0], pair[1]];
            match (cmd, k) {
                ('M', _) => {
                    cur = v;
                    start = v;
                    loops.push(vec![cur]);
                }
                ('m', _) => {
                    cur = [start[0] + v[0], start[1] + v[1]];
                    start = cur;
                    loops.push(vec![cur]);
                }
                ('l', _) => {
                    cur = [cur[0] + v[0], cur[1] + v[1]];
                    loops.last_mut().expect("subpath").push(cur);
                }
                _ => panic!("unexpected command {cmd}"),
            }
        }
        nums.clear();
    };
    while i < b.len() {
        let c = b[i] as char;
        if c.is_ascii_alphabetic() {
            flush(cmd, &mut nums, &mut loops);
            cmd = c;
            i += 1;
        } else if c == '-' || c.is_ascii_digit() {
            let s = i;
            i += 1;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            nums.push(d[s..i].parse().expect("integer"));
        } else {
            i += 1;
        }
    }
    flush(cmd, &mut nums, &mut loops);
    loops
}

/// Winding number of the loops around `p`.
fn winding(loops: &[Vec<[i64; 2]>], p: [f64; 2]) -> i32 {
    let mut wn = 0;
    for lp in loops {
        let n = lp.len();
        for i in 0..n {
            let (a, b) = (lp[i], lp[(i + 1) % n]);
            let (ax, ay, bx, by) = (a[0] as f64, a[1] as f64, b[0] as f64, b[1] as f64);
            let cross = (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax);
            if ay <= p[1] && by > p[1] && cross > 0.0 {
                wn += 1;
            } else if ay > p[1] && by <= p[1] && cross < 0.0 {
                wn -= 1;
            }
        }
    }
    wn
}

#[test]
fn the_fills_cover_the_silhouette_without_gaps_and_nothing_outside() {
    for (name, opts) in [
        ("bunny.obj", serde_json::json!({"up": [0, 1, 0]})),
        (
            "teapot.obj",
            serde_json::json!({"up": [0, 1, 0], "smooth": false}),
        ),
        ("cube.stl", serde_json::json!({})),
    ] {
        let m = model(name);
        let c = config(opts);
        let text = svg(&m, &c);
        let fills = parse_fills(&text);
        assert!(!fills.is_empty());
        let cam = maquette::camera::resolve(&c, &m, 1.0).unwrap();
        let faces = project::project(&m, cam.view_proj, 500, 500, m.is_inside_out(), |a| !a);
        let (mut inside, mut outside) = (0, 0);
        for iy in 0..150 {
            for ix in 0..150 {
                let p = [
                    (ix as f64 + 0.29) * 500.0 / 150.0,
                    (iy as f64 + 0.71) * 500.0 / 150.0,
                ];
                let g = [p[0] * 8.0, p[1] * 8.0];
                let d = (0..faces.len())
                    .map(|f| inside_by(faces.polygon(f), p))
                    .fold(f64::NEG_INFINITY, f64::max);
                let covered = fills.iter().any(|(_, l)| winding(l, g) != 0);
                if d > 0.0 {
                    // Inside the silhouette: some fill covers the point.
                    assert!(covered, "{name}: gap at {p:?}");
                    inside += 1;
                } else if d < -0.25 {
                    // Outside by more than the outset and snapping.
                    assert!(!covered, "{name}: fill outside the model at {p:?}");
                    outside += 1;
                }
            }
        }
        assert!(
            inside > 1000 && outside > 1000,
            "{name}: {inside} {outside}"
        );
    }
}

#[test]
fn every_fill_has_the_png_colour_of_its_face() {
    // The cube's three visible faces: in a parallel view nothing varies
    // across a face, so the SVG colour is exactly the PNG's at the face's
    // centre; in perspective the view direction does, and the SVG lights
    // the centroid: within a few codes.
    for (projection, tolerance) in [("orthographic", 0), ("perspective", 4)] {
        check_face_colours(projection, tolerance);
    }
}

fn check_face_colours(projection: &str, tolerance: i32) {
    let m = model("cube.stl");
    let opts = serde_json::json!({"projection": projection});
    let text = svg(&m, &config(opts.clone()));
    let fills = parse_fills(&text);
    assert_eq!(fills.len(), 3, "{text}");
    let png = match render(&m, &Config::from_json(&opts.to_string()).unwrap()).unwrap() {
        Output::Raster(img) => img,
        _ => unreachable!(),
    };
    for (fill, loops) in &fills {
        assert_eq!(loops.len(), 1, "a face's two triangles merge into one loop");
        let n = loops[0].len() as f64;
        let cx = loops[0].iter().map(|p| p[0] as f64).sum::<f64>() / n / 8.0;
        let cy = loops[0].iter().map(|p| p[1] as f64).sum::<f64>() / n / 8.0;
        let i = ((cy as usize) * 500 + cx as usize) * 4;
        for k in 0..3 {
            let svg_code = i32::from_str_radix(&fill[2 * k..2 * k + 2], 16).unwrap();
            let png_code = png.rgba[i + k] as i32;
            assert!(
                (svg_code - png_code).abs() <= tolerance,
                "{projection}: face at ({cx}, {cy}): #{fill} vs PNG {:?}",
                &png.rgba[i..i + 3]
            );
        }
    }
}

#[test]
fn modes_emit_their_layers() {
    let m = model("cube.stl");
    // Off the diagonal (from (3, 3, 3) the hidden corner is right behind the front one).
    let wire = svg(
        &m,
        &config(
            serde_json::json!({"mode": "wireframe", "camera": [3, 2, 1.5], "wireframe": {"color": "#cc3333", "width": 0.5}}),
        ),
    );
    assert!(!wire.contains("<path fill=\"#"), "wireframe has no fills");
    assert!(
        wire.contains("stroke=\"#cc3333\" stroke-width=\"4\""),
        "{wire}"
    );
    // The wireframe draws all 18 edges of the cube (12 sides and 6
    // diagonals), hidden ones included; solid+wireframe only the visible 9
    // … as segments chained into polylines, so count drawn length instead.
    let len = |s: &str| -> f64 {
        let line = s
            .lines()
            .find(|l| l.contains("fill=\"none\""))
            .expect("a line path");
        let d = &line[line.find("d=\"").unwrap() + 3..];
        parse_path(&d[..d.find('"').unwrap()])
            .iter()
            .flat_map(|l| {
                l.windows(2).map(|w| {
                    (((w[1][0] - w[0][0]).pow(2) + (w[1][1] - w[0][1]).pow(2)) as f64).sqrt()
                })
            })
            .sum()
    };
    let both = svg(
        &m,
        &config(serde_json::json!({"mode": "solid+wireframe", "camera": [3, 2, 1.5]})),
    );
    assert!(both.contains("<path fill=\"#"));
    assert!(
        len(&both) < 0.8 * len(&wire),
        "{} vs {}",
        len(&both),
        len(&wire)
    );
    let xray = svg(
        &m,
        &config(serde_json::json!({"mode": "x-ray", "xray_opacity": 0.3})),
    );
    assert!(xray.contains("fill-opacity=\"0.3\""), "{xray}");
    let outline = svg(
        &m,
        &config(serde_json::json!({"outline": {"color": "#000000", "width": 5}})),
    );
    assert!(
        outline.contains("stroke=\"#000000\" stroke-width=\"40\""),
        "{outline}"
    );
    let stroke = svg(&m, &config(serde_json::json!({"stroke": "#112233"})));
    assert!(stroke.contains("stroke=\"#112233\""));
    let clear = svg(
        &m,
        &config(serde_json::json!({"background": null, "opacity": 0.5})),
    );
    assert!(
        !clear.contains("<rect") && clear.contains("<g opacity=\"0.5\">"),
        "{clear}"
    );
}

#[test]
fn snapshot_cube() {
    insta::assert_snapshot!(svg(
        &model("cube.stl"),
        &config(serde_json::json!({"width": 100, "height": 80}))
    ));
}

#[test]
fn snapshot_crossing_triangles() {
    insta::assert_snapshot!(svg(
        &crossing_triangles(),
        &config(
            serde_json::json!({"cull_backface": false, "camera": [0.3, -3, 1.5], "width": 120, "height": 120, "smooth": false})
        )
    ));
}

#[test]
fn degenerate_and_bad_input_give_documents_or_errors_not_panics() {
    // Every triangle degenerate: an image with the background only.
    let flat = mesh(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        vec![[0, 1, 2]],
    );
    let text = svg(&flat, &config(serde_json::json!({})));
    assert!(
        text.starts_with("<svg") && !text.contains("<path"),
        "{text}"
    );
    // The camera inside the model: clipped at the near plane, no panic.
    let inside = svg(
        &model("cube.stl"),
        &config(serde_json::json!({"camera": [0.1, 0.1, 0.1], "auto_fit": false, "distance": 0.2})),
    );
    assert!(inside.ends_with("</svg>\n"));
    // A point cloud and a mesh without triangles are errors that say so.
    let cloud = mesh(vec![[0.0; 3], [1.0, 0.0, 0.0]], vec![]);
    let err = render(&cloud, &config(serde_json::json!({}))).unwrap_err();
    assert!(err.to_string().contains("point cloud"), "{err}");
    // PNG outline is refused clearly until it is built.
    let err = render(
        &model("cube.stl"),
        &Config::from_json(r#"{"outline": true}"#).unwrap(),
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("not supported yet in PNG"),
        "{err}"
    );
}

/// Two OBJ groups: a large square `back` and, in front of its middle, a
/// smaller square `front`.
fn two_groups() -> Mesh {
    let obj = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
               v -0.4 -0.4 0.5\nv 0.4 -0.4 0.5\nv 0.4 0.4 0.5\nv -0.4 0.4 0.5\n\
               g back\nf 1 2 3\nf 1 3 4\ng front\nf 5 6 7\nf 5 7 8\n";
    maquette::io::load(maquette::ModelFormat::Obj, obj.as_bytes()).expect("obj parses")
}

#[test]
fn a_translucent_stroked_group_is_drawn_over_the_opaque_surface() {
    let m = two_groups();
    let options = serde_json::json!({
        "cull_backface": false,
        "highlight": {"front": {"color": "#0000ff", "opacity": 0.4, "stroke": "#ff0000", "stroke_width": 2}},
        "color": "#00ff00",
        "shading": "flat",
        "width": 200, "height": 200,
    });
    let c = config(options.clone());
    let s = svg(&m, &c);
    // The opaque layer first, then the translucent group at its opacity.
    let open = s
        .find("<g fill-opacity=\"0.4\">")
        .expect("a translucent layer");
    let fills = parse_fills(&s);
    assert!(fills.len() >= 2, "{s}");
    let (before, after): (Vec<_>, Vec<_>) = fills
        .iter()
        .partition(|(fill, _)| s.find(&format!("<path fill=\"#{fill}\"")).unwrap() < open);
    assert!(!before.is_empty() && !after.is_empty(), "{s}");
    // The centre is covered by both: the opaque square is not cut by the
    // translucent one, which lies over it.
    let centre = [100.0 * 8.0, 100.0 * 8.0];
    assert!(before.iter().any(|(_, l)| winding(l, centre) != 0), "{s}");
    assert!(after.iter().any(|(_, l)| winding(l, centre) != 0), "{s}");
    // The group's stroke: red, 2 px (16 grid units), its edges only.
    let line = s
        .lines()
        .find(|l| l.contains("stroke=\"#ff0000\""))
        .expect("the group stroke");
    assert!(line.contains("stroke-width=\"16\""), "{line}");
    // Its ends lie on the front square's outline or its diagonal: inside
    // the translucent fill's box, never out on the back square.
    let d = &line[line.find("d=\"").unwrap() + 3..];
    let (lo, hi) = after.iter().flat_map(|(_, l)| l.iter().flatten()).fold(
        ([i64::MAX; 2], [i64::MIN; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    );
    for lp in parse_path(&d[..d.find('"').unwrap()]) {
        for p in lp {
            assert!(
                (lo[0] - 2..=hi[0] + 2).contains(&p[0]) && (lo[1] - 2..=hi[1] + 2).contains(&p[1]),
                "stroke point {p:?} outside the group {lo:?}..{hi:?}"
            );
        }
    }
    // The same model without the highlight has no translucent layer and
    // no red line; the PNG takes the same styles without error.
    let plain = svg(&m, &config(serde_json::json!({"cull_backface": false})));
    assert!(!plain.contains("fill-opacity") && !plain.contains("#ff0000"));
    let mut png = options;
    png["format"] = "png".into();
    let c = Config::from_json(&png.to_string()).expect("valid options");
    assert!(matches!(
        render(&m, &c).expect("renders"),
        Output::Raster(_)
    ));
}
