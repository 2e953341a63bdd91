//! Render modes end to end: x-ray, wireframe, solid+wireframe and per-group opacity and stroke.

use maquette::config::{Antialias, Config, RenderMode, Rgb};
use maquette::geometry::Mesh;
use maquette::io::{load, ModelFormat};
use maquette::{render, Image};

#[path = "support/images.rs"]
mod images;
use images::{px, save};

fn model(name: &str) -> Mesh {
    let path = format!("{}/../shared/models/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    load(ModelFormat::from_path(name).expect("extension"), &bytes)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn image(mesh: &Mesh, config: &Config) -> Image {
    render(mesh, config)
        .expect("renders")
        .into_image()
        .expect("raster")
}

/// Options parsed without the support check (`highlight` is built by
/// another branch; its opacity and stroke are these passes').
fn options(json: &str) -> Config {
    Config::parse_json(json).unwrap_or_else(|e| panic!("{json}: {e}"))
}

fn decode(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn encode(l: f64) -> f64 {
    let c = if l <= 0.0031308 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    c * 255.0
}

/// `alpha·near + (1 − alpha)·far`, blended in linear light, per channel, in 8-bit sRGB.
fn blend(near: [u8; 4], alpha: f64, far: [u8; 4]) -> [f64; 3] {
    [0, 1, 2].map(|k| encode(alpha * decode(near[k]) + (1.0 - alpha) * decode(far[k])))
}

fn assert_close(got: [u8; 4], want: [f64; 3], tol: f64) {
    for k in 0..3 {
        assert!(
            (got[k] as f64 - want[k]).abs() <= tol,
            "got {got:?}, want {want:?}"
        );
    }
}

fn passes(mesh: &Mesh, config: &Config) -> Vec<String> {
    let plan = maquette::frame::build(mesh, config)
        .and_then(|f| f.graph.compile())
        .expect("plan");
    plan.pass_names().iter().map(|s| s.to_string()).collect()
}

/// Two groups seen along −z: a small tilted `wall` behind a bigger `glass`
/// quad. (The glass is the bigger so that the open model's signed volume is
/// positive: it is not taken for an inside-out one.)
const TWO_GROUPS: &str = "\
v -0.5 -0.5 -0.625
v 0.5 -0.5 -0.375
v 0.5 0.5 -0.375
v -0.5 0.5 -0.625
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1
g wall
f 1 2 3 4
g glass
f 5 6 7 8
";

fn two_groups() -> Mesh {
    load(ModelFormat::Obj, TWO_GROUPS.as_bytes()).expect("obj")
}

fn front_view(highlight: &str) -> Config {
    options(&format!(
        r#"{{"camera": [0, 0, 10], "up": [0, 1, 0], "projection": "orthographic",
            "antialias": 0, "width": 101, "height": 101, "highlight": {highlight}}}"#
    ))
}

#[test]
fn the_plan_has_a_mode_pass_only_when_the_config_asks() {
    let cube = model("cube.stl");
    let mut c = Config::default();
    let solid = passes(&cube, &c);
    assert_eq!(solid, ["raster", "shade", "resolve", "fxaa"]);
    c.mode = RenderMode::XRay;
    let xray = passes(&cube, &c);
    assert!(xray.contains(&"transparency".to_string()), "{xray:?}");
    assert!(!xray.contains(&"wireframe".to_string()));
    c.mode = RenderMode::Wireframe;
    assert_eq!(passes(&cube, &c), ["wireframe", "resolve", "fxaa"]);
    c.mode = RenderMode::SolidWireframe;
    assert_eq!(
        passes(&cube, &c),
        ["raster", "shade", "wireframe", "resolve", "fxaa"]
    );
    // Per-group opacity brings the transparency pass; a group stroke only the stroke.
    let glass = two_groups();
    let t = passes(&glass, &front_view(r#"{"glass": {"opacity": 0.5}}"#));
    assert_eq!(t, ["raster", "shade", "transparency", "resolve"]);
    let s = passes(&glass, &front_view(r##"{"glass": {"stroke": "#ffffff"}}"##));
    assert_eq!(s, ["raster", "shade", "stroke", "resolve"]);
    // Opacity 1 is opaque: no transparency pass.
    let o = passes(&glass, &front_view(r#"{"glass": {"opacity": 1}}"#));
    assert_eq!(o, ["raster", "shade", "resolve"]);
}

#[test]
fn per_group_opacity_blends_the_group_over_what_is_behind() {
    let mesh = two_groups();
    let (cx, cy) = (50, 50);
    let half = image(&mesh, &front_view(r#"{"glass": {"opacity": 0.4}}"#));
    let opaque = image(&mesh, &front_view("{}"));
    let gone = image(&mesh, &front_view(r#"{"glass": {"opacity": 0}}"#));
    save("modes_group_opacity", &half);
    let (g, w) = (px(&opaque, cx, cy), px(&gone, cx, cy));
    assert!(
        (0..3).any(|k| (g[k] as i32 - w[k] as i32).abs() > 20),
        "glass {g:?} and wall {w:?} must differ for the test to mean anything"
    );
    assert_close(px(&half, cx, cy), blend(g, 0.4, w), 1.0);
    // Where only the glass is (hiding it shows the background): over the background.
    let bg = [0xf0, 0xf0, 0xf0, 255];
    let x = (0..cx)
        .find(|&x| px(&gone, x, cy) == bg && px(&opaque, x, cy) != bg)
        .expect("a glass-only pixel");
    assert_close(
        px(&half, x + 2, cy),
        blend(px(&opaque, x + 2, cy), 0.4, bg),
        1.0,
    );
    // With a transparent background the glass alone has alpha 0.4.
    let glass_only = load(
        ModelFormat::Obj,
        TWO_GROUPS.replace("f 1 2 3 4", "").as_bytes(),
    )
    .expect("obj");
    let mut c = front_view(r#"{"glass": {"opacity": 0.4}}"#);
    c.background = None;
    let alone = image(&glass_only, &c);
    assert_eq!(px(&alone, cx, cy)[3], 102, "alpha 0.4 of 255");
    assert_eq!(px(&alone, 0, 0)[3], 0);
}

#[test]
fn group_strokes_draw_only_that_groups_edges() {
    let mesh = two_groups();
    let plain = image(&mesh, &front_view("{}"));
    let gone = image(&mesh, &front_view(r#"{"glass": {"opacity": 0}}"#));
    let stroked = image(
        &mesh,
        &front_view(r##"{"glass": {"stroke": "#ff0000", "stroke_width": 2}}"##),
    );
    save("modes_group_stroke", &stroked);
    let mut changed = 0;
    for i in 0..plain.rgba.len() / 4 {
        let p = &stroked.rgba[i * 4..i * 4 + 4];
        if p != &plain.rgba[i * 4..i * 4 + 4] {
            changed += 1;
            // Only on the glass (where hiding it changes the picture), towards red.
            assert_ne!(&plain.rgba[i * 4..i * 4 + 4], &gone.rgba[i * 4..i * 4 + 4]);
            assert!(p[0] >= plain.rgba[i * 4] && p[1] <= plain.rgba[i * 4 + 1]);
        }
    }
    // Four sides and a diagonal of the glass quad, 1–2 px wide on its side.
    let glass = (0..plain.rgba.len() / 4)
        .filter(|&i| plain.rgba[i * 4..i * 4 + 4] != gone.rgba[i * 4..i * 4 + 4])
        .count();
    let side = (glass as f64).sqrt();
    assert!(
        changed as f64 > 4.0 * side && (changed as f64) < 14.0 * side,
        "{changed} pixels changed, glass {glass} px"
    );
}

#[test]
fn xray_blends_the_front_faces_over_the_back_faces() {
    let cube = model("cube.stl");
    let mut c = Config::default();
    c.mode = RenderMode::XRay;
    c.antialias = Antialias::Off;
    c.xray_opacity = 0.3;
    let xray = image(&cube, &c);
    save("modes_cube_xray", &xray);
    c.xray_opacity = 1.0;
    let front = image(&cube, &c);
    c.xray_opacity = 0.0;
    let back = image(&cube, &c);
    // A convex cube has one front face over one back face at every pixel.
    let bg = [0xf0, 0xf0, 0xf0, 255];
    let (mut checked, mut distinct) = (0, 0);
    for y in 0..c.height {
        for x in 0..c.width {
            let (f, b) = (px(&front, x, y), px(&back, x, y));
            if f == bg || b == bg {
                continue;
            }
            assert_close(px(&xray, x, y), blend(f, 0.3, b), 1.5);
            checked += 1;
            distinct += (f != b) as usize;
        }
    }
    assert!(
        checked > 20_000 && distinct > checked / 2,
        "{checked} {distinct}"
    );
    // Opacity 1 is the solid render.
    let mut solid = Config::default();
    solid.antialias = Antialias::Off;
    assert_eq!(front, image(&cube, &solid));
}

#[test]
fn xray_of_the_skull_shows_the_brain_and_is_deterministic() {
    let skull = model("brain_skull.obj");
    let c = options(
        r#"{"azimuth": 270, "up": [0, 1, 0], "distance": 200, "xray_opacity": 0.3,
            "mode": "x-ray", "width": 300, "height": 300}"#,
    );
    let img = image(&skull, &c);
    save("modes_skull_xray", &img);
    assert_eq!(img, image(&skull, &c));
    let mut solid = c.clone();
    solid.mode = RenderMode::Solid;
    let plain = image(&skull, &solid);
    let differ = img
        .rgba
        .chunks(4)
        .zip(plain.rgba.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(differ > 300 * 300 / 10, "{differ} pixels differ from solid");
}

/// Pixels that are not the background.
fn covered(img: &Image) -> Vec<bool> {
    img.rgba
        .chunks(4)
        .map(|p| p != [0xf0, 0xf0, 0xf0, 255])
        .collect()
}

#[test]
fn wireframe_draws_lines_inside_the_silhouette_only() {
    let teapot = model("teapot.obj");
    let mut c = Config::default();
    c.up = [0.0, 1.0, 0.0];
    c.antialias = Antialias::Off;
    // The teapot is open: its silhouette includes back faces.
    c.cull_backface = false;
    let solid = covered(&image(&teapot, &c));
    c.cull_backface = true;
    c.mode = RenderMode::Wireframe;
    c.wireframe.color = Rgb::from_hex("#cc3333");
    let wire_img = image(&teapot, &c);
    save("modes_teapot_wireframe", &wire_img);
    let wire = covered(&wire_img);
    let (w, h) = (c.width as usize, c.height as usize);
    let n_solid = solid.iter().filter(|&&v| v).count();
    let n_wire = wire.iter().filter(|&&v| v).count();
    assert!(
        n_wire > n_solid / 20 && n_wire < n_solid,
        "{n_wire} vs {n_solid}"
    );
    // Every line pixel is on the solid silhouette or next to it (lines are
    // centred on the edges: half a line spills out).
    for y in 0..h {
        for x in 0..w {
            if wire[y * w + x] {
                let near = (y.saturating_sub(1)..(y + 2).min(h))
                    .any(|j| (x.saturating_sub(1)..(x + 2).min(w)).any(|i| solid[j * w + i]));
                assert!(near, "line pixel ({x}, {y}) off the model");
            }
        }
    }
    // Line pixels are the line colour over the background, nothing else.
    for p in wire_img
        .rgba
        .chunks(4)
        .filter(|p| *p != [0xf0, 0xf0, 0xf0, 255])
    {
        assert!(
            p[0] >= p[1] && p[1] == p[2],
            "{p:?} is not #cc3333 over grey"
        );
    }
    // Hidden edges too: more line pixels than the solid+wireframe's visible ones.
    c.mode = RenderMode::SolidWireframe;
    c.wireframe.color = Rgb::from_hex("#000000");
    let over = image(&teapot, &c);
    let dark = over
        .rgba
        .chunks(4)
        .filter(|p| p[0] < 40 && p[2] < 40)
        .count();
    assert!(dark < n_wire, "{dark} dark vs {n_wire} line pixels");
}

#[test]
fn solid_wireframe_hides_the_hidden_edges() {
    // With back faces rasterized too, their edges are hidden by the depth
    // test: the render is the culled one but for the silhouette.
    let cube = model("cube.stl");
    let mut c = Config::default();
    c.mode = RenderMode::SolidWireframe;
    c.antialias = Antialias::Off;
    c.camera = [3.0, 2.0, 2.0];
    c.wireframe.width = 2.0;
    let culled = image(&cube, &c);
    save("modes_cube_solid_wireframe", &culled);
    c.cull_backface = false;
    let all = image(&cube, &c);
    let differ = culled
        .rgba
        .chunks(4)
        .zip(all.rgba.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(differ < 200, "{differ} pixels differ: hidden edges drawn");
    // The visible edges are drawn: much darker pixels than the solid has.
    c.mode = RenderMode::Solid;
    let plain = image(&cube, &c);
    let darker = plain
        .rgba
        .chunks(4)
        .zip(culled.rgba.chunks(4))
        .filter(|(a, b)| (b[2] as i32) < a[2] as i32 - 60)
        .count();
    assert!(darker > 1500, "{darker} line pixels");
}

#[test]
fn the_reference_mode_examples_render() {
    // Render Modes: x-ray skull-brain, solid+wireframe teapot; OBJ Groups:
    // per-group appearance crankshaft (highlight's colours are the
    // surface's, another pass; opacity and stroke are these).
    let cases = [
        (
            "brain_skull.obj",
            r##"{"azimuth": 270, "up": [0,1,0], "distance": 200, "xray_opacity": 0.3, "mode": "x-ray",
                "highlight": {"Skull": {"color": "#e8e8e8"}, "Brain": {"color": "#ee69b4"}}}"##,
        ),
        (
            "teapot.obj",
            r#"{"up": [0,1,0], "distance": 8, "antialias": 4, "mode": "solid+wireframe",
                "wireframe": {"width": 0.3}, "zoom": 1.2}"#,
        ),
        (
            "crankshaft.obj",
            r##"{"camera": [-100,-100,500], "up": [0,-1,0], "zoom": 1.25, "pan": [0,0.08], "color": "#777777",
                "antialias": 4, "highlight": {
                "Model__Crankshaft": {"color": "#cc0000", "stroke": "#ffffff", "stroke_width": 0.5},
                "Model__Piston_A": {"color": "#88ccff", "opacity": 0.3},
                "Model__Piston_C": {"color": "#88ccff", "opacity": 0.3},
                "Model__Piston_D": {"color": "#88ccff", "opacity": 0.3}}}"##,
        ),
    ];
    for (file, json) in cases {
        let mesh = model(file);
        let img = image(&mesh, &options(json));
        save(&format!("modes_reference_{}", file.replace('.', "_")), &img);
        assert_eq!((img.width, img.height), (500, 500));
        let bg = img
            .rgba
            .chunks(4)
            .filter(|p| *p == [0xf0, 0xf0, 0xf0, 255])
            .count();
        assert!(
            bg > 500 && bg < 500 * 500 - 500,
            "{file}: {bg} background pixels"
        );
    }
}
