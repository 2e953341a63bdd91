//! resolve: samples to pixels — box filter, opacity, background, sRGB encoding to 8 bits.
//!
//! Reads `shade.color` (tile, premultiplied, `factor`² samples per pixel).
//! Writes `resolve.rgba` (frame, RGBA8, straight alpha). Never culled in a
//! PNG render. Averaging happens in the lighting space (linear with
//! `gamma_correction`), so supersampled edges have the right brightness.

use crate::color::{quantize, SrgbEncoder};
use crate::graph::{Format, Graph, PlaneId, Scope};

#[derive(Clone, Debug, PartialEq)]
pub struct ResolveParams {
    /// Background in the lighting space; `None` = transparent.
    pub background: Option<[f32; 3]>,
    /// Global model opacity, 0..=1.
    pub opacity: f32,
    /// Encode with the sRGB curve (the lighting space is linear).
    pub srgb: bool,
}

pub fn add(graph: &mut Graph, color: PlaneId, params: ResolveParams) -> PlaneId {
    let mut pass = graph.pass("resolve");
    pass.read(color);
    let out = pass.write("rgba", Format::Rgba8, 1, Scope::Frame);
    let encoder = SrgbEncoder::new();
    pass.run(move |ctx| {
        let t = ctx.tile;
        let f = t.factor as usize;
        let (sw, _) = t.sample_size();
        let input = &ctx.inputs[0];
        let (r, g, b, a) = (input.f32(0), input.f32(1), input.f32(2), input.f32(3));
        let stride = ctx.outputs[0].stride;
        let y0 = ctx.outputs[0].y0;
        let dst = ctx.outputs[0].rgba8_mut();
        let norm = 1.0 / (f * f) as f32;
        let encode = |x: f32| if params.srgb { encoder.encode(x) } else { quantize(x) };
        for py in 0..t.h as usize {
            for px in 0..t.w as usize {
                let (mut cr, mut cg, mut cb, mut ca) = (0.0, 0.0, 0.0, 0.0);
                for sy in 0..f {
                    let row = (py * f + sy) * sw as usize + px * f;
                    for sx in 0..f {
                        let i = row + sx;
                        // Each sample is clamped before averaging: an HDR
                        // highlight is white, not a blown-out smear.
                        cr += r[i].clamp(0.0, 1.0);
                        cg += g[i].clamp(0.0, 1.0);
                        cb += b[i].clamp(0.0, 1.0);
                        ca += a[i];
                    }
                }
                let k = norm * params.opacity;
                let (cr, cg, cb, ca) = (cr * k, cg * k, cb * k, ca * k);
                let o = ((t.y as usize + py - y0 as usize) * stride + t.x as usize + px) * 4;
                let px_out = match params.background {
                    Some(bg) => {
                        let rest = 1.0 - ca;
                        [encode(cr + bg[0] * rest), encode(cg + bg[1] * rest), encode(cb + bg[2] * rest), 255]
                    }
                    None if ca > 0.0 => {
                        let inv = 1.0 / ca;
                        [encode(cr * inv), encode(cg * inv), encode(cb * inv), quantize(ca)]
                    }
                    None => [0, 0, 0, 0],
                };
                dst[o..o + 4].copy_from_slice(&px_out);
            }
        }
        Ok(())
    });
    out
}
