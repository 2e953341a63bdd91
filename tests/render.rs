//! End-to-end renders of the shared models: coverage, colours, alpha and determinism.

use maquette::config::{Antialias, Config, Rgb};
use maquette::io::{load, ModelFormat};
use maquette::{render, Image};

#[path = "support/images.rs"]
mod images;
use images::{px, save};

fn model(name: &str) -> maquette::geometry::Mesh {
    let path = format!("{}/../shared/models/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let format = ModelFormat::from_path(name).expect("known extension");
    load(format, &bytes).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn image(mesh: &maquette::geometry::Mesh, config: &Config) -> Image {
    render(mesh, config)
        .expect("renders")
        .into_image()
        .expect("raster")
}

fn coverage(img: &Image, bg: [u8; 4]) -> f64 {
    let n = img.rgba.chunks(4).filter(|p| *p != bg).count();
    n as f64 / (img.width * img.height) as f64
}

#[test]
fn default_bunny_fills_the_frame_and_keeps_the_background() {
    let mut c = Config::default();
    c.up = [0.0, 1.0, 0.0];
    let img = image(&model("bunny.obj"), &c);
    save("bunny_default", &img);
    assert_eq!((img.width, img.height), (500, 500));
    assert_eq!(px(&img, 0, 0), [0xf0, 0xf0, 0xf0, 255]);
    let cov = coverage(&img, [0xf0, 0xf0, 0xf0, 255]);
    assert!(cov > 0.2 && cov < 0.8, "coverage {cov}");
}

#[test]
fn transparent_background_has_real_alpha() {
    let mut c = Config::default();
    c.background = None;
    let img = image(&model("cube.stl"), &c);
    save("cube_transparent", &img);
    assert_eq!(px(&img, 0, 0)[3], 0);
    assert_eq!(px(&img, 250, 250)[3], 255);
}

#[test]
fn the_model_takes_its_colour() {
    let mut c = Config::default();
    c.color = Rgb::from_hex("#c0ffee").expect("hex");
    c.antialias = Antialias::Off;
    let img = image(&model("cube.stl"), &c);
    let p = px(&img, 250, 250);
    // Lit by a white light: the hue stays (green ≥ blue > red).
    assert!(p[1] >= p[2] && p[2] > p[0], "{p:?}");
}

#[test]
fn supersampling_is_deterministic_and_softens_edges() {
    let mesh = model("cube.stl");
    let mut c = Config::default();
    c.antialias = Antialias::Off;
    let hard = image(&mesh, &c);
    c.antialias = Antialias::Supersample(4);
    let soft = image(&mesh, &c);
    assert_eq!(soft, image(&mesh, &c));
    save("cube_ssaa4", &soft);
    let distinct = |img: &Image| {
        let mut v: Vec<[u8; 4]> = img
            .rgba
            .chunks(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect();
        v.sort();
        v.dedup();
        v.len()
    };
    assert!(
        distinct(&soft) > distinct(&hard) * 4,
        "{} vs {}",
        distinct(&soft),
        distinct(&hard)
    );
}

#[test]
fn stroke_draws_the_visible_edges_only() {
    let mesh = model("cube.stl");
    let mut c = Config::default();
    c.cull_backface = false;
    c.antialias = Antialias::Off;
    c.camera = [3.0, 2.0, 2.0];
    let plain = image(&mesh, &c);
    c.stroke.color = Rgb::from_hex("#111111");
    c.stroke.width = 1.0;
    let stroked = image(&mesh, &c);
    save("cube_stroke", &stroked);
    let darker = plain
        .rgba
        .chunks(4)
        .zip(stroked.rgba.chunks(4))
        .filter(|(a, b)| {
            (0..3).all(|k| b[k] as i32 <= a[k] as i32) && (a[2] as i32 - b[2] as i32) > 30
        })
        .count();
    let lighter = plain
        .rgba
        .chunks(4)
        .zip(stroked.rgba.chunks(4))
        .filter(|(a, b)| b[2] > a[2])
        .count();
    // 12 visible edges (9 cube edges + 3 face diagonals), ~150-300 px each, 1 px wide.
    assert!(darker > 1500 && darker < 5000, "{darker} darkened pixels");
    assert_eq!(lighter, 0);
}

#[test]
fn tiny_and_oversized_frames() {
    let mesh = model("cube.stl");
    let mut c = Config::default();
    c.width = 1;
    c.height = 1;
    let img = image(&mesh, &c);
    assert_eq!((img.width, img.height, img.rgba.len()), (1, 1, 4));
    c.width = 16384;
    c.height = 8192;
    let err = render(&mesh, &c).err().expect("too large");
    assert!(
        err.0.contains("16384 × 8192") && err.0.contains("8192 × 8192"),
        "{err}"
    );
}

#[test]
fn point_clouds_and_empty_models_are_clear_errors() {
    let scan = model("rubi_scan.ply");
    let err = render(&scan, &Config::default()).err().expect("point set");
    assert!(
        err.0.contains("point cloud") && err.0.contains("not supported yet"),
        "{err}"
    );
    let empty = maquette::geometry::MeshBuilder::default().finish();
    let err = render(&empty, &Config::default()).err().expect("empty");
    assert!(err.0.contains("no triangles"), "{err}");
}
