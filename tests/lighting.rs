//! The lighting model against closed forms: a finely tessellated sphere
//! rendered orthographically without antialiasing, each sampled pixel
//! compared with Blinn-Phong evaluated at the pixel ray's hit on the ideal
//! sphere; and what each light, model and tone mapper does to real models.

use glam::DVec3;
use maquette::camera;
use maquette::color::{linear_to_srgb, srgb_to_linear};
use maquette::config::Config;
use maquette::geometry::{Mesh, MeshBuilder};
use maquette::io::{load, ModelFormat};
use maquette::{render, Image};
use serde_json::json;

#[path = "support/images.rs"]
mod images;
use images::px;

/// A UV sphere of radius 1 at the origin: `rings` latitude bands of
/// `segments` quads, wound counter-clockwise from outside.
fn sphere(segments: u32, rings: u32) -> Mesh {
    let mut b = MeshBuilder::default();
    for i in 0..=rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..segments {
            let phi = std::f64::consts::TAU * j as f64 / segments as f64;
            b.positions.push([
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ]);
        }
    }
    let at = |i: u32, j: u32| i * segments + j % segments;
    for i in 0..rings {
        for j in 0..segments {
            let (a, b1, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            // Degenerate triangles at the poles are harmless (zero area).
            b.indices.push([a, b1, c]);
            b.indices.push([a, c, d]);
        }
    }
    b.finish()
}

fn config(options: serde_json::Value) -> Config {
    Config::from_value(&options).unwrap_or_else(|e| panic!("{options}: {e}"))
}

fn image(mesh: &Mesh, config: &Config) -> Image {
    render(mesh, config)
        .expect("renders")
        .into_image()
        .expect("raster")
}

/// The ideal sphere's hit of the ray through the centre of pixel (x, y),
/// in the mesh's local frame, and the unit direction towards the viewer.
fn hit(cam: &camera::Camera, mesh: &Mesh, size: u32, x: u32, y: u32) -> Option<(DVec3, DVec3)> {
    let inv = cam.view_proj.inverse();
    let ndc_x = 2.0 * (x as f64 + 0.5) / size as f64 - 1.0;
    let ndc_y = 1.0 - 2.0 * (y as f64 + 0.5) / size as f64;
    let near = inv.project_point3(DVec3::new(ndc_x, ndc_y, 0.0));
    let far = inv.project_point3(DVec3::new(ndc_x, ndc_y, 1.0));
    let d = (far - near).normalize();
    // The sphere's centre in the local frame.
    let c = -DVec3::from_array(mesh.origin);
    let oc = near - c;
    let b = oc.dot(d);
    let disc = b * b - (oc.length_squared() - 1.0);
    if disc < 0.0 {
        return None;
    }
    let p = near + d * (-b - disc.sqrt());
    Some((p - c, -d))
}

/// Compare the render with `shade(normal, view, position)` (linear RGB) on
/// the pixels whose normal faces the viewer by more than `min_facing`;
/// returns the worst difference in 8-bit codes and the number of pixels.
fn compare(
    mesh: &Mesh,
    options: serde_json::Value,
    min_facing: f64,
    shade: impl Fn(DVec3, DVec3, DVec3) -> [f64; 3],
) -> (i32, usize) {
    let size = 160;
    let mut o = options;
    o["width"] = json!(size);
    o["height"] = json!(size);
    let config = config(o);
    let img = image(mesh, &config);
    let cam = camera::resolve(&config, mesh, 1.0).expect("camera");
    let (mut worst, mut n) = (0, 0);
    for y in (0..size).step_by(2) {
        for x in (0..size).step_by(2) {
            let Some((p, v)) = hit(&cam, mesh, size, x, y) else {
                continue;
            };
            let normal = p.normalize();
            if normal.dot(v) < min_facing {
                continue;
            }
            let want = shade(normal, v, p)
                .map(|c| (linear_to_srgb(c.clamp(0.0, 1.0) as f32) * 255.0).round() as i32);
            let got = px(&img, x, y);
            for k in 0..3 {
                worst = worst.max((got[k] as i32 - want[k]).abs());
            }
            n += 1;
        }
    }
    (worst, n)
}

fn base() -> [f64; 3] {
    // #4488cc, the default colour, in linear light.
    [0x44, 0x88, 0xcc].map(|c| srgb_to_linear(c as f32 / 255.0) as f64)
}

#[test]
fn a_sphere_under_one_directional_light_is_closed_form_blinn_phong() {
    let mesh = sphere(384, 192);
    let l = DVec3::new(1.0, 2.0, 3.0).normalize();
    let (ambient, specular, shininess) = (0.15, 0.5, 32.0);
    let options = json!({
        "camera": [0.3, -0.4, 5], "up": [0, 1, 0], "projection": "orthographic",
        "antialias": 0, "fresnel": 0, "specular": specular, "shininess": shininess,
    });
    let (worst, n) = compare(&mesh, options, 0.25, |normal, v, _| {
        let ndl = normal.dot(l);
        let spec = if ndl > 0.0 {
            specular * normal.dot((l + v).normalize()).max(0.0).powf(shininess)
        } else {
            0.0
        };
        base().map(|b| b * (ambient + (1.0 - ambient) * ndl.max(0.0)) + spec)
    });
    assert!(n > 800, "only {n} pixels compared");
    assert!(worst <= 1, "worst difference {worst}/255 over {n} pixels");
}

#[test]
fn a_sphere_under_a_coloured_positional_light_is_closed_form() {
    // A red light at (0, 3, 2) (world = local: the sphere is centred);
    // the falloff is 2·d0² / (d0² + d²), d0 the light's distance to the centre.
    let mesh = sphere(384, 192);
    let light = DVec3::new(0.0, 3.0, 2.0);
    let options = json!({
        "camera": [0, 0, 5], "up": [0, 1, 0], "projection": "orthographic",
        "antialias": 0, "fresnel": 0, "specular": 0.3, "ambient": 0.1,
        "lights": [{"type": "positional", "vector": [0, 3, 2], "color": "#ff8040", "intensity": 1.5}],
    });
    let color = [0xff, 0x80, 0x40].map(|c| 1.5 * srgb_to_linear(c as f32 / 255.0) as f64);
    let (worst, n) = compare(&mesh, options, 0.25, |normal, v, p| {
        let to = light - p;
        let l = to.normalize();
        let d0 = light.length_squared();
        let atten = 2.0 * d0 / (d0 + to.length_squared());
        let ndl = normal.dot(l);
        let spec = if ndl > 0.0 {
            0.3 * normal.dot((l + v).normalize()).max(0.0).powf(32.0)
        } else {
            0.0
        };
        let b = base();
        [0, 1, 2]
            .map(|k| b[k] * (0.1 + 0.9 * ndl.max(0.0) * color[k] * atten) + spec * color[k] * atten)
    });
    assert!(n > 800, "only {n} pixels compared");
    assert!(worst <= 1, "worst difference {worst}/255 over {n} pixels");
}

fn model(name: &str) -> Mesh {
    let path = format!("{}/../shared/models/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    load(ModelFormat::from_path(name).expect("extension"), &bytes).expect("loads")
}

/// The bunny in the reference's shading view at 120 px, with `extra` options.
fn bunny(mesh: &Mesh, extra: serde_json::Value) -> Image {
    let mut o =
        json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25, "width": 120, "height": 120});
    for (k, v) in extra.as_object().expect("object") {
        o[k] = v.clone();
    }
    image(mesh, &config(o))
}

/// Mean RGB of the pixels that are not the default background.
fn mean_model_rgb(img: &Image) -> [f64; 3] {
    let (mut sum, mut n) = ([0.0; 3], 0.0);
    for p in img.rgba.chunks(4) {
        if p[..3] != [0xf0, 0xf0, 0xf0] {
            for k in 0..3 {
                sum[k] += p[k] as f64;
            }
            n += 1.0;
        }
    }
    sum.map(|s| s / n)
}

#[test]
fn the_reference_multi_light_example_tints_the_bunny() {
    let mesh = model("bunny.obj");
    let grey = json!({"ambient": 0.05, "specular": 0.5, "color": "#cccccc", "distance": 0.19});
    let mut lit = grey.clone();
    lit["lights"] = json!([
        {"type": "positional", "vector": [3, 3, 0], "color": "#ff4444", "intensity": 1.2},
        {"type": "positional", "vector": [-3, 2, 2], "color": "#44ff44", "intensity": 1.0},
        {"type": "directional", "vector": [0, 1, 0], "color": "#4444ff", "intensity": 0.5},
    ]);
    let img = bunny(&mesh, lit);
    // Some pixels lit mostly red, some mostly green: the lights come from both sides.
    let reddish = img
        .rgba
        .chunks(4)
        .filter(|p| p[0] as i32 > p[1] as i32 + 60 && p[0] > 120)
        .count();
    let greenish = img
        .rgba
        .chunks(4)
        .filter(|p| p[1] as i32 > p[0] as i32 + 60 && p[1] > 120)
        .count();
    assert!(
        reddish > 200 && greenish > 200,
        "red {reddish}, green {greenish}"
    );
    // One red positional light only: red dominates.
    let mut red = grey;
    red["lights"] =
        json!([{"type": "positional", "vector": [3, 3, 0], "color": "#ff4444", "intensity": 1.2}]);
    let m = mean_model_rgb(&bunny(&mesh, red));
    assert!(m[0] > m[1] + 30.0 && m[0] > m[2] + 30.0, "{m:?}");
}

#[test]
fn lights_replace_light_dir() {
    let mesh = model("bunny.obj");
    let a = bunny(&mesh, json!({"light_dir": [-1, 0, 0]}));
    let b = bunny(
        &mesh,
        json!({"light_dir": [-1, 0, 0], "lights": [{"vector": [1, 2, 3]}]}),
    );
    let c = bunny(&mesh, json!({}));
    assert_ne!(a.rgba, c.rgba);
    assert_eq!(
        b.rgba, c.rgba,
        "one white directional light along light_dir's default is the default"
    );
}

#[test]
fn a_back_light_glows_through_with_sss() {
    // The reference's sss example: a red light just behind the bunny.
    let mesh = model("bunny.obj");
    let light = json!([{"type": "positional", "vector": [-0.1, 0.14, -0.04], "color": "#ff0000", "intensity": 3.0}]);
    let without = mean_model_rgb(&bunny(&mesh, json!({"lights": light})));
    let with = mean_model_rgb(&bunny(
        &mesh,
        json!({"lights": light, "sss": {"intensity": 4, "power": 3.5, "distortion": 0.2}}),
    ));
    assert!(with[0] > without[0] + 10.0, "{without:?} → {with:?}");
    // The glow is the light's colour through the base: red, not white.
    assert!((with[2] - without[2]).abs() < 3.0, "{without:?} → {with:?}");
}

#[test]
fn area_lights_soften_the_highlight() {
    let mesh = sphere(96, 48);
    let shot = |size: f64| {
        let mut l = json!({"type": "area", "vector": [4, 7, 5], "color": "#fff", "intensity": 1.0});
        l["size"] = json!(size);
        image(
            &mesh,
            // A black sphere: only the highlight shows.
            &config(
                json!({"camera": [4, 7, 5], "width": 96, "height": 96, "antialias": 0,
                "color": "#000000", "background": "#000000",
                "specular": 1.0, "shininess": 64, "fresnel": 0, "lights": [l]}),
            ),
        )
    };
    let (point, soft) = (shot(0.0), shot(4.0));
    let max = |img: &Image| img.rgba.chunks(4).map(|p| p[0]).max().unwrap_or(0);
    let bright = |img: &Image, t: u8| img.rgba.chunks(4).filter(|p| p[0] >= t).count();
    // A dimmer peak over a larger area (pixels above half the peak's code).
    assert!(
        max(&soft) + 20 < max(&point),
        "{} vs {}",
        max(&soft),
        max(&point)
    );
    let spread = |img: &Image| bright(img, max(img) / 2);
    assert!(
        spread(&soft) > 2 * spread(&point),
        "{} vs {}",
        spread(&soft),
        spread(&point)
    );
}

#[test]
fn shading_models_look_as_described() {
    let mesh = model("bunny.obj");
    let blinn = bunny(&mesh, json!({}));
    // Normal: pixels are (n + 1) / 2; seen from azimuth 180 the bunny faces -x… every colour varies.
    let normal = bunny(&mesh, json!({"shading": "normal"}));
    let hues = normal
        .rgba
        .chunks(4)
        .filter(|p| p[..3] != [0xf0, 0xf0, 0xf0])
        .map(|p| (p[0] / 32, p[1] / 32, p[2] / 32))
        .collect::<std::collections::BTreeSet<_>>();
    assert!(hues.len() > 30, "{} colours", hues.len());
    // Gooch: warm where the light faces the surface, cool where it does not.
    let lit = mean_model_rgb(&bunny(&mesh, json!({"shading": "gooch"})));
    // Lit from behind the bunny, as the camera sees it.
    let view = json!({"up": [0, 1, 0], "azimuth": 180, "distance": 0.25});
    let cam = camera::resolve(&config(view), &mesh, 1.0).expect("camera");
    let behind = (cam.target - cam.eye).to_array();
    let unlit = mean_model_rgb(&bunny(
        &mesh,
        json!({"shading": "gooch", "light_dir": behind}),
    ));
    assert!(lit[0] > lit[2] + 30.0, "lit {lit:?}");
    assert!(unlit[2] > unlit[0] + 30.0, "unlit {unlit:?}");
    // Cel: few distinct colours (bands × highlight).
    let cel = bunny(
        &mesh,
        json!({"shading": "cel", "cel_bands": 3, "antialias": 0, "fresnel": 0}),
    );
    let colours = cel
        .rgba
        .chunks(4)
        .map(|p| [p[0], p[1], p[2]])
        .collect::<std::collections::BTreeSet<_>>();
    assert!(colours.len() <= 3 * 2 + 2, "{} colours", colours.len());
    // Flat: face normals, not smooth, unless smooth is set.
    let flat = bunny(&mesh, json!({"shading": "flat"}));
    let unsmooth = bunny(&mesh, json!({"smooth": false}));
    assert_eq!(flat.rgba, unsmooth.rgba);
    let flat_smooth = bunny(&mesh, json!({"shading": "flat", "smooth": true}));
    assert_eq!(flat_smooth.rgba, blinn.rgba);
}

#[test]
fn tone_mapping_compresses_highlights() {
    // A sphere under a light three times too bright, along the view.
    let mesh = sphere(96, 48);
    let shot = |tone: serde_json::Value| {
        let mut o = json!({"camera": [0, 0, 5], "width": 96, "height": 96, "antialias": 0,
            "lights": [{"vector": [0.2, 0.3, 1], "intensity": 3.0}]});
        o["tone_mapping"] = tone;
        image(&mesh, &config(o))
    };
    let clipped = shot(json!(""));
    let reinhard = shot(json!("reinhard"));
    let aces = shot(json!({"method": "aces", "exposure": 1.5}));
    let saturated = |img: &Image| img.rgba.chunks(4).filter(|p| p[2] == 255).count();
    assert!(saturated(&clipped) > 1000, "{}", saturated(&clipped));
    // Reinhard never reaches 1; ACES keeps far fewer clipped pixels.
    assert_eq!(saturated(&reinhard), 0);
    assert!(
        saturated(&aces) < saturated(&clipped) / 2,
        "{}",
        saturated(&aces)
    );
    assert_ne!(aces.rgba, reinhard.rgba);
    // Mapping is monotonic: the order of brightness is kept.
    let b = |img: &Image, x: u32| px(img, x, 48)[2];
    for x in 30..60 {
        if b(&reinhard, x) < b(&reinhard, x + 1) {
            assert!(b(&aces, x) <= b(&aces, x + 1), "{x}");
        }
    }
}

#[test]
fn highlight_groups_get_their_own_specular() {
    // Two groups of one OBJ: a shiny one and the rest.
    let mut obj = String::new();
    let s = sphere(48, 24);
    for p in &s.positions {
        obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for (i, t) in s.indices.iter().enumerate() {
        if i == 0 {
            obj += "g left\n";
        }
        if i == s.indices.len() / 2 {
            obj += "g right\n";
        }
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let mesh = load(ModelFormat::Obj, obj.as_bytes()).expect("obj");
    let shot = |highlight: serde_json::Value| {
        image(
            &mesh,
            &Config::parse_value(&json!({"camera": [0, 0, 5], "width": 64, "height": 64, "antialias": 0, "highlight": highlight}))
                .expect("valid options"),
        )
    };
    let plain = shot(json!({}));
    // A group the model does not have is a typo: an error naming it.
    let typo = Config::parse_value(&json!({"highlight": {"nowhere": {"specular": 1.0}}}))
        .expect("valid options");
    let err = render(&mesh, &typo).expect_err("unknown group");
    assert!(err.0.contains("highlight.nowhere"), "{}", err.0);
    let shiny = shot(json!({"left": {"specular": 1.0, "shininess": 8}}));
    let dull = shot(json!({"left": {"ambient": 0.6}}));
    assert_ne!(plain.rgba, shiny.rgba);
    assert_ne!(plain.rgba, dull.rgba);
    let brightest = |img: &Image| img.rgba.chunks(4).map(|p| p[2]).max().unwrap_or(0);
    assert!(brightest(&shiny) > brightest(&plain));
}

#[test]
fn only_tone_mapping_adds_the_tonemap_pass() {
    let mesh = sphere(24, 12);
    let plan = |options: serde_json::Value| {
        maquette::frame::build(&mesh, &config(options))
            .and_then(|f| f.graph.compile())
            .expect("plan")
            .to_string()
    };
    // Lights, models and sss are shade's business: no pass of their own.
    for options in [
        json!({}),
        json!({"lights": [{"type": "positional", "vector": [1, 2, 3]}, {"vector": [0, 1, 0]}]}),
        json!({"shading": "gooch", "sss": true}),
        json!({"tone_mapping": ""}),
    ] {
        let p = plan(options.clone());
        assert!(!p.contains("tonemap"), "{options}: {p}");
        assert_eq!(p, plan(json!({})), "{options}");
    }
    for tone in [
        json!("aces"),
        json!("reinhard"),
        json!({"method": "aces", "exposure": 2}),
    ] {
        let p = plan(json!({"tone_mapping": tone}));
        assert!(
            p.contains("pass tonemap") && p.contains("reads  tonemap.color"),
            "{p}"
        );
    }
}
