//! The typed values of the options that take a keyword, a list or a dictionary, with their defaults.
//!
//! Toggle-or-dictionary options (`ssao: true | {…}`) are `Option<…Params>` on
//! [`Config`](super::Config): `None` is off, `true` is `Some(Default::default())`.

use super::Rgb;

/// `stroke`: triangle edge stroke, `"#hex"` or `{color, width}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrokeParams {
    /// Default `None` ("none"): no stroke.
    pub color: Option<Rgb>,
    /// Default 0 (no stroke); 1.0 when only a colour is given (`"#hex"` or `{color}`). Pixels.
    pub width: f32,
}

impl Default for StrokeParams {
    fn default() -> Self {
        StrokeParams {
            color: None,
            width: 0.0,
        }
    }
}

impl StrokeParams {
    /// Width used when a stroke colour is given without a width.
    pub const WIDTH_WITH_COLOR: f32 = 1.0;
}

/// `mode`: what is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderMode {
    /// `"solid"` (default).
    Solid,
    /// `"wireframe"`: edges only, no fill, no culling.
    Wireframe,
    /// `"solid+wireframe"`: shaded surface with edges on top.
    SolidWireframe,
    /// `"x-ray"`: front faces at `xray_opacity`, back faces opaque.
    XRay,
}

impl RenderMode {
    pub const ALL: [(&'static str, RenderMode); 4] = [
        ("solid", RenderMode::Solid),
        ("wireframe", RenderMode::Wireframe),
        ("solid+wireframe", RenderMode::SolidWireframe),
        ("x-ray", RenderMode::XRay),
    ];
}

/// `wireframe`: edge style for the wireframe modes, `"#hex"` or `{color, width}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WireframeParams {
    /// Default `None` (""): the renderer's automatic edge colour.
    pub color: Option<Rgb>,
    /// Default 1.0. Pixels.
    pub width: f32,
}

impl Default for WireframeParams {
    fn default() -> Self {
        WireframeParams {
            color: None,
            width: 1.0,
        }
    }
}

/// `fresnel`: rim lighting, a number (intensity) or `{intensity, power}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FresnelParams {
    /// Default 0.3 (the reference's default look has a faint rim); 0 turns it off.
    pub intensity: f32,
    /// Default 5; higher gives a thinner rim.
    pub power: f32,
}

impl Default for FresnelParams {
    fn default() -> Self {
        FresnelParams {
            intensity: 0.3,
            power: 5.0,
        }
    }
}

/// `sss`: approximate subsurface scattering (`true` or `{intensity, power, distortion}`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SssParams {
    /// Default 0.5: scale of the transmitted glow.
    pub intensity: f32,
    /// Default 3.0: falloff sharpness (higher shows only the thinnest parts).
    pub power: f32,
    /// Default 0.2: how far transmitted light wraps around the normal.
    pub distortion: f32,
}

impl Default for SssParams {
    fn default() -> Self {
        SssParams {
            intensity: 0.5,
            power: 3.0,
            distortion: 0.2,
        }
    }
}

/// The `type` of an entry of `lights`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightKind {
    /// `"directional"` (default): parallel rays, `vector` is a direction.
    Directional,
    /// `"positional"`: hard point light, `vector` is a world position.
    Positional,
    /// `"area"`: disk light at `vector` with radius `size`.
    Area,
}

impl LightKind {
    pub const ALL: [(&'static str, LightKind); 3] = [
        ("directional", LightKind::Directional),
        ("positional", LightKind::Positional),
        ("area", LightKind::Area),
    ];
}

/// One entry of `lights`: `{type, vector, color, intensity, size, cast_shadow}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Default directional.
    pub kind: LightKind,
    /// Required: a direction (non-zero) for directional lights, a world position otherwise.
    pub vector: [f64; 3],
    /// Default white.
    pub color: Rgb,
    /// Default 1.0.
    pub intensity: f32,
    /// Default 0 (a hard point); disk radius in world units, area lights only.
    pub size: f64,
    /// Default true: this light casts shadows when `shadows` is on.
    pub cast_shadow: bool,
}

/// `tone_mapping`'s operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToneMethod {
    /// `""` (default): colours above 1 are clipped.
    None,
    /// `"reinhard"`: simple, neutral.
    Reinhard,
    /// `"aces"`: filmic, higher contrast.
    Aces,
}

impl ToneMethod {
    pub const ALL: [(&'static str, ToneMethod); 3] = [
        ("", ToneMethod::None),
        ("reinhard", ToneMethod::Reinhard),
        ("aces", ToneMethod::Aces),
    ];
}

/// `tone_mapping`: `"aces"`, `"reinhard"`, `""` or `{method, exposure}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToneMappingParams {
    /// Default none ("").
    pub method: ToneMethod,
    /// Default 1.0: multiplier applied before the operator.
    pub exposure: f32,
}

impl Default for ToneMappingParams {
    fn default() -> Self {
        ToneMappingParams {
            method: ToneMethod::None,
            exposure: 1.0,
        }
    }
}

/// `shading`: the lighting model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shading {
    /// `""` or `"blinn-phong"` (default).
    BlinnPhong,
    /// `"gooch"`: warm-to-cool (`gooch_warm`, `gooch_cool`).
    Gooch,
    /// `"cel"`: toon bands (`cel_bands`).
    Cel,
    /// `"flat"`: face normals; turns `smooth` off unless `smooth` is given.
    Flat,
    /// `"normal"`: normals as RGB.
    Normal,
}

impl Shading {
    pub const ALL: [(&'static str, Shading); 6] = [
        ("", Shading::BlinnPhong),
        ("blinn-phong", Shading::BlinnPhong),
        ("gooch", Shading::Gooch),
        ("cel", Shading::Cel),
        ("flat", Shading::Flat),
        ("normal", Shading::Normal),
    ];
}

/// One entry of `highlight`: `"#hex"` or `{color, specular, shininess, ambient, stroke, stroke_width, opacity}`.
/// `None` means "as the rest of the model".
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GroupStyle {
    /// Default `None`: the global `color`.
    pub color: Option<Rgb>,
    /// Default `None`: the global `specular` (0-1).
    pub specular: Option<f32>,
    /// Default `None`: the global `shininess` (> 0).
    pub shininess: Option<f32>,
    /// Default `None`: the global `ambient` intensity (0-1).
    pub ambient: Option<f32>,
    /// Default `None`: no edge stroke for this group.
    pub stroke: Option<Rgb>,
    /// Default `None`: 1.0 pixel when `stroke` is set.
    pub stroke_width: Option<f32>,
    /// Default `None`: the global `opacity` (0-1).
    pub opacity: Option<f32>,
}

/// `annotations`: `true` or `{groups, color, font_size, offset}`.
#[derive(Clone, Debug, PartialEq)]
pub struct AnnotationParams {
    /// Default empty: label every group.
    pub groups: Vec<String>,
    /// Default #333333: label and leader-line colour.
    pub color: Rgb,
    /// Default 12: label size in pixels.
    pub font_size: f32,
    /// Default 40: leader-line length in pixels.
    pub offset: f32,
}

impl Default for AnnotationParams {
    fn default() -> Self {
        AnnotationParams {
            groups: Vec::new(),
            color: Rgb::from_rgb8(0x33, 0x33, 0x33),
            font_size: 12.0,
            offset: 40.0,
        }
    }
}

/// `color_map`: per-vertex colours derived from the geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorMap {
    /// `""` (default): off.
    Off,
    /// `"overhang"`: faces steeper than `overhang_angle` red, others green.
    Overhang,
    /// `"curvature"`: local curvature through `color_map_palette`.
    Curvature,
    /// `"scalar"`: `scalar_function(x, y, z)` through `color_map_palette`.
    Scalar,
}

impl ColorMap {
    pub const ALL: [(&'static str, ColorMap); 4] = [
        ("", ColorMap::Off),
        ("overhang", ColorMap::Overhang),
        ("curvature", ColorMap::Curvature),
        ("scalar", ColorMap::Scalar),
    ];
}

/// `outline`: silhouette edges, `true` or `{color, width}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutlineParams {
    /// Default #000000.
    pub color: Rgb,
    /// Default 2.0 pixels.
    pub width: f32,
}

impl Default for OutlineParams {
    fn default() -> Self {
        OutlineParams {
            color: Rgb::BLACK,
            width: 2.0,
        }
    }
}

/// `ground_shadow`: a drop shadow on the ground plane, `true` or `{opacity, color}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundShadowParams {
    /// Default 0.3 (0-1).
    pub opacity: f32,
    /// Default #000000.
    pub color: Rgb,
}

impl Default for GroundShadowParams {
    fn default() -> Self {
        GroundShadowParams {
            opacity: 0.3,
            color: Rgb::BLACK,
        }
    }
}

/// `shadows`: cast and self shadows from shadow maps, `true` or a dictionary (the reference's table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowParams {
    /// Default false: sample per fragment instead of per vertex (needed by `light_size`, `color`).
    pub per_pixel: bool,
    /// Default 0: light radius in world units; > 0 gives PCSS soft shadows.
    pub light_size: f64,
    /// Default `None` (""): darken toward neutral instead of tinting.
    pub color: Option<Rgb>,
    /// Default 1.0 (0-1): how much direct light a shadow removes.
    pub strength: f32,
    /// Default 1: PCF radius in texels (0 hard, 1 = 3×3), at most 16.
    pub softness: u32,
    /// Default 512: shadow-map size per light (16..=4096 texels a side).
    pub resolution: u32,
    /// Default false: six cube faces for positional lights.
    pub omni: bool,
    /// Default 0.0008: constant depth bias.
    pub bias: f32,
    /// Default 2.0: offset along the normal, in texels.
    pub normal_bias: f32,
    /// Default 1.0: extra bias at grazing light angles.
    pub slope_bias: f32,
}

impl Default for ShadowParams {
    fn default() -> Self {
        ShadowParams {
            per_pixel: false,
            light_size: 0.0,
            color: None,
            strength: 1.0,
            softness: 1,
            resolution: 512,
            omni: false,
            bias: 0.0008,
            normal_bias: 2.0,
            slope_bias: 1.0,
        }
    }
}

/// A world axis (`"x"`, `"y"`, `"z"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub const ALL: [(&'static str, Axis); 3] = [("x", Axis::X), ("y", Axis::Y), ("z", Axis::Z)];
}

/// Where the cut plane of `clip` comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ClipPlane {
    /// `clip: [a, b, c, d]` or `{plane: [a, b, c, d]}`: keep a·x + b·y + c·z + d ≥ 0 (world space).
    Equation([f64; 4]),
    /// A plane with this normal, placed along the model's extent.
    Placed {
        normal: ClipNormal,
        at: ClipAt,
        keep: ClipKeep,
    },
}

/// The normal of a placed clip plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ClipNormal {
    /// `from: "camera"` (the default): the view direction.
    Camera,
    /// `axis: "x" | "y" | "z"`.
    Axis(Axis),
    /// `normal: [x, y, z]` (non-zero).
    Vector([f64; 3]),
}

/// How far along its normal a placed clip plane sits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ClipAt {
    /// `depth` (default 0.5): fraction of the model's extent, 0 near face … 1 far face.
    Depth(f64),
    /// `distance`: world units from the near face.
    Distance(f64),
}

/// Which half a placed clip plane keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClipKeep {
    /// `"far"` (default).
    Far,
    /// `"near"`.
    Near,
}

impl ClipKeep {
    pub const ALL: [(&'static str, ClipKeep); 2] =
        [("far", ClipKeep::Far), ("near", ClipKeep::Near)];
}

/// `clip`: `[a, b, c, d]` or `{plane | from | axis | normal, depth | distance, keep, cap, hatch}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipParams {
    /// Default: from the camera, at depth 0.5, keeping the far half.
    pub plane: ClipPlane,
    /// Default true: close the cross-section with a flat face.
    pub cap: bool,
    /// Default `None`: no section lines; needs `cap`.
    pub hatch: Option<HatchParams>,
}

impl Default for ClipParams {
    fn default() -> Self {
        ClipParams {
            plane: ClipPlane::Placed {
                normal: ClipNormal::Camera,
                at: ClipAt::Depth(0.5),
                keep: ClipKeep::Far,
            },
            cap: true,
            hatch: None,
        }
    }
}

/// The pattern of `clip.hatch`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HatchStyle {
    /// `"lines"` (default): parallel lines.
    Lines,
    /// `"cross"`: a grid of two perpendicular line families.
    Cross,
    /// `"crosses"`: discrete `+` marks.
    Crosses,
}

impl HatchStyle {
    pub const ALL: [(&'static str, HatchStyle); 3] = [
        ("lines", HatchStyle::Lines),
        ("cross", HatchStyle::Cross),
        ("crosses", HatchStyle::Crosses),
    ];
}

/// `clip.hatch`: `true` or `{style, angle, spacing, width, color}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HatchParams {
    /// Default lines.
    pub style: HatchStyle,
    /// Default 45 degrees (0 = horizontal); the whole pattern rotates.
    pub angle: f64,
    /// Default 6 pixels between lines.
    pub spacing: f32,
    /// Default 0.6 pixels.
    pub width: f32,
    /// Default #333333.
    pub color: Rgb,
}

impl Default for HatchParams {
    fn default() -> Self {
        HatchParams {
            style: HatchStyle::Lines,
            angle: 45.0,
            spacing: 6.0,
            width: 0.6,
            color: Rgb::from_rgb8(0x33, 0x33, 0x33),
        }
    }
}

/// `ssao`: screen-space ambient occlusion, `true` or `{samples, radius, bias, strength}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SsaoParams {
    /// Default 16 samples per pixel.
    pub samples: u32,
    /// Default 0.5: sampling radius.
    pub radius: f32,
    /// Default 0.025: depth bias against self-occlusion.
    pub bias: f32,
    /// Default 1.0: how dark occluded areas get.
    pub strength: f32,
}

impl Default for SsaoParams {
    fn default() -> Self {
        SsaoParams {
            samples: 16,
            radius: 0.5,
            bias: 0.025,
            strength: 1.0,
        }
    }
}

/// `bloom`: bright areas bleed light, `true` or `{threshold, intensity, radius}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BloomParams {
    /// Default 0.8: luminance above which pixels bloom.
    pub threshold: f32,
    /// Default 0.3.
    pub intensity: f32,
    /// Default 10 pixels.
    pub radius: f32,
}

impl Default for BloomParams {
    fn default() -> Self {
        BloomParams {
            threshold: 0.8,
            intensity: 0.3,
            radius: 10.0,
        }
    }
}

/// `glow`: an aura around the silhouette, `true` or `{color, intensity, radius}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlowParams {
    /// Default #ffffff.
    pub color: Rgb,
    /// Default 0.5.
    pub intensity: f32,
    /// Default 15 pixels.
    pub radius: f32,
}

impl Default for GlowParams {
    fn default() -> Self {
        GlowParams {
            color: Rgb::WHITE,
            intensity: 0.5,
            radius: 15.0,
        }
    }
}

/// `sharpen`: 3×3 unsharp mask, `true` or `{strength}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SharpenParams {
    /// Default 0.5.
    pub strength: f32,
}

impl Default for SharpenParams {
    fn default() -> Self {
        SharpenParams { strength: 0.5 }
    }
}

/// A named view of `views`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    Front,
    Back,
    Left,
    Right,
    Top,
    Bottom,
    Isometric,
}

impl View {
    pub const ALL: [(&'static str, View); 7] = [
        ("front", View::Front),
        ("back", View::Back),
        ("left", View::Left),
        ("right", View::Right),
        ("top", View::Top),
        ("bottom", View::Bottom),
        ("isometric", View::Isometric),
    ];
}

/// `turntable`: a number (iterations) or `{iterations, elevation}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurntableParams {
    /// Default 0 (off): number of views evenly spaced in azimuth, at most 360.
    pub iterations: u32,
    /// Default 40 degrees (-90..=90).
    pub elevation: f64,
}

impl Default for TurntableParams {
    fn default() -> Self {
        TurntableParams {
            iterations: 0,
            elevation: 40.0,
        }
    }
}
