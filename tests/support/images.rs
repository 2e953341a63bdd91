//! Image helpers for the render tests: included with
//! `#[path = "support/images.rs"] mod images;` (not all of `support`,
//! whose fuzzing helpers those tests do not use).
#![allow(dead_code)] // each test crate uses what it needs

use maquette::Image;

/// Writes `img` as `target/review/<name>.png` for a human to look at.
pub fn save(name: &str, img: &Image) {
    let dir = format!("{}/target/review", env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(&dir).ok();
    image::save_buffer(
        format!("{dir}/{name}.png"),
        &img.rgba,
        img.width,
        img.height,
        image::ColorType::Rgba8,
    )
    .ok();
}

/// The RGBA8 pixel at (x, y).
pub fn px(img: &Image, x: u32, y: u32) -> [u8; 4] {
    let o = ((y * img.width + x) * 4) as usize;
    [
        img.rgba[o],
        img.rgba[o + 1],
        img.rgba[o + 2],
        img.rgba[o + 3],
    ]
}
