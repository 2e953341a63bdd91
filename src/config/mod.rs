//! The render configuration: every option of the reference, typed and validated.
//!
//! [`Config::from_json`] parses the JSON object the Typst wrapper or the CLI
//! passes; `Config::default()` is the reference's defaults. Field names are the
//! reference's keys.

mod parse;

pub use parse::parse_config;

/// An sRGB colour with components in 0..=1 (as written in hex).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb(pub [f32; 3]);

impl Rgb {
    pub const WHITE: Rgb = Rgb([1.0, 1.0, 1.0]);

    /// `#rrggbb` or `#rgb` (the `#` is optional).
    pub fn from_hex(s: &str) -> Option<Rgb> {
        let h = s.strip_prefix('#').unwrap_or(s);
        let digit = |c: u8| (c as char).to_digit(16).map(|d| d as f32);
        let b = h.as_bytes();
        match b.len() {
            6 => {
                let mut out = [0.0; 3];
                for k in 0..3 {
                    out[k] = (digit(b[2 * k])? * 16.0 + digit(b[2 * k + 1])?) / 255.0;
                }
                Some(Rgb(out))
            }
            3 => {
                let mut out = [0.0; 3];
                for k in 0..3 {
                    out[k] = digit(b[k])? * 17.0 / 255.0;
                }
                Some(Rgb(out))
            }
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projection {
    Perspective,
    Orthographic,
    Isometric,
    Dimetric,
    Trimetric,
    Military,
    Cabinet,
    Cavalier,
    Fisheye,
    Stereographic,
    Curvilinear,
    Cylindrical,
    Pannini,
    TinyPlanet,
}

impl Projection {
    pub const ALL: [(&'static str, Projection); 14] = [
        ("perspective", Projection::Perspective),
        ("orthographic", Projection::Orthographic),
        ("isometric", Projection::Isometric),
        ("dimetric", Projection::Dimetric),
        ("trimetric", Projection::Trimetric),
        ("military", Projection::Military),
        ("cabinet", Projection::Cabinet),
        ("cavalier", Projection::Cavalier),
        ("fisheye", Projection::Fisheye),
        ("stereographic", Projection::Stereographic),
        ("curvilinear", Projection::Curvilinear),
        ("cylindrical", Projection::Cylindrical),
        ("pannini", Projection::Pannini),
        ("tiny-planet", Projection::TinyPlanet),
    ];

    pub fn name(self) -> &'static str {
        Projection::ALL
            .iter()
            .find(|(_, p)| *p == self)
            .map(|(n, _)| *n)
            .unwrap_or("perspective")
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    Png,
    Svg,
}

/// `ambient`: a number (flat) or `{intensity, sky, ground}` (hemisphere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ambient {
    pub intensity: f32,
    /// `Some` for hemisphere ambient: (sky, ground) colours.
    pub hemisphere: Option<(Rgb, Rgb)>,
}

/// The antialiasing mode chosen by `antialias`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Antialias {
    /// `0`
    Off,
    /// `1` (default): FXAA on the final image.
    Fxaa,
    /// `2`, `3`, `4`: render at factor×factor the resolution and resolve
    /// (2 → 2×2, 3 and 4 → 4×4).
    Supersample(u32),
}

impl Antialias {
    pub fn factor(self) -> u32 {
        match self {
            Antialias::Supersample(f) => f,
            _ => 1,
        }
    }
}

/// Every option of the reference. Names are the reference's keys.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    // — Camera & viewport —
    pub camera: [f64; 3],
    pub azimuth: Option<f64>,
    pub elevation: Option<f64>,
    pub distance: Option<f64>,
    pub center: [f64; 3],
    pub up: [f64; 3],
    pub fov: f64,
    pub projection: Projection,
    pub auto_center: bool,
    pub auto_fit: bool,
    pub zoom: f64,
    pub pan: [f64; 2],
    pub width: u32,
    pub height: u32,
    /// `None`: transparent.
    pub background: Option<Rgb>,
    pub format: OutputFormat,

    // — Appearance —
    pub color: Rgb,
    pub light_dir: [f64; 3],
    pub ambient: Ambient,
    pub cull_backface: bool,
    pub smooth: bool,
    pub specular: f32,
    pub shininess: f32,
    pub gamma_correction: bool,
    pub opacity: f32,
    pub antialias: Antialias,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            camera: [3.0, 3.0, 3.0],
            azimuth: None,
            elevation: None,
            distance: None,
            center: [0.0; 3],
            up: [0.0, 0.0, 1.0],
            fov: 45.0,
            projection: Projection::Perspective,
            auto_center: true,
            auto_fit: true,
            zoom: 1.0,
            pan: [0.0, 0.0],
            width: 500,
            height: 500,
            background: Rgb::from_hex("#f0f0f0"),
            format: OutputFormat::Png,
            color: Rgb([0x44 as f32 / 255.0, 0x88 as f32 / 255.0, 0xcc as f32 / 255.0]),
            light_dir: [1.0, 2.0, 3.0],
            ambient: Ambient { intensity: 0.15, hemisphere: None },
            cull_backface: true,
            smooth: true,
            specular: 0.2,
            shininess: 32.0,
            gamma_correction: true,
            opacity: 1.0,
            antialias: Antialias::Fxaa,
        }
    }
}

impl Config {
    /// Parse the JSON object of options (see the reference).
    pub fn from_json(text: &str) -> crate::Result<Config> {
        parse_config(text)
    }
}
