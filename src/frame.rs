//! The one wiring file: turns a config and a mesh into the pass graph.
//!
//! Nowhere else decides which passes run. Each `passes::<name>::add` declares
//! its planes; what is not needed is never added (or is culled at compile).

use std::sync::Arc;

use crate::camera::{self, Camera};
use crate::config::{Antialias, Config, OutputFormat, RenderMode, Rgb, ToneMethod};
use crate::geometry::Mesh;
use crate::graph::{FrameSize, Graph};
use crate::passes::stroke::{Line, StrokeParams};
use crate::passes::{fxaa, raster, resolve, shade, stroke, tonemap, transparency, wireframe};
use crate::shading::lighting::ColorSpace;
use crate::shading::{GroupStyles, Lighting, Surface};
use crate::{bail, Result};

/// The largest image rendered, in pixels (8192 × 8192): beyond it the frame
/// buffers alone would exceed what a wasm plugin can address comfortably.
pub const MAX_PIXELS: u64 = 8192 * 8192;

/// A graph ready to compile, with what was resolved on the way.
pub struct Frame<'a> {
    pub graph: Graph<'a>,
    pub camera: Camera,
}

/// Build the pass graph that renders `mesh` with `config`.
pub fn build<'a>(mesh: &'a Mesh, config: &Config) -> Result<Frame<'a>> {
    if config.format == OutputFormat::Svg {
        bail!("format \"svg\" has no pass graph: it is rendered by crate::svg");
    }
    if config.outline.is_some() {
        bail!("`outline` is not supported yet in PNG output (it is in SVG: format: \"svg\")");
    }
    if mesh.is_point_set() {
        bail!(
            "the model is a point cloud ({} points, no faces); point clouds are not supported yet",
            mesh.vertex_count()
        );
    }
    if mesh.triangle_count() == 0 && mesh.skipped_faces > 0 {
        bail!(
            "the model has no triangles to render: all {} faces use vertices with NaN or infinite coordinates ({} such vertices)",
            mesh.skipped_faces,
            mesh.invalid_vertices
        );
    }
    if mesh.triangle_count() == 0 {
        bail!("the model has no triangles to render");
    }
    let (w, h) = (config.width, config.height);
    if w == 0 || h == 0 || w as u64 * h as u64 > MAX_PIXELS {
        bail!("width × height: {w} × {h} pixels is outside 1 × 1 ..= 8192 × 8192 pixels");
    }
    let frame = FrameSize {
        width: w,
        height: h,
        factor: config.antialias.factor(),
    };
    let camera = camera::resolve(config, mesh, w as f64 / h as f64)?;

    let space = ColorSpace::of(config);
    let mode = config.mode;
    let xray = mode == RenderMode::XRay;
    let groups = GroupStyles::of(mesh, config);
    let wire = matches!(mode, RenderMode::Wireframe | RenderMode::SolidWireframe).then(|| {
        // The automatic colour: the model's own in wireframe mode, a dark
        // grey that reads on any surface colour over the solid.
        let auto = match mode {
            RenderMode::Wireframe => config.color,
            _ => WIRE_OVER_SOLID,
        };
        Line {
            color: space.color(config.wireframe.color.unwrap_or(auto)),
            width: config.wireframe.width,
        }
    });
    let setup = Arc::new(crate::probe::within("setup", || {
        raster::Setup::layered(
            mesh,
            camera.view_proj_f32(),
            frame,
            raster::RasterParams {
                // X-ray shows back faces (opaque) through the front ones;
                // a wireframe draws every edge.
                cull_backface: config.cull_backface && !xray && mode != RenderMode::Wireframe,
                flip_winding: mesh.is_inside_out(),
            },
            raster::Layers {
                group_alpha: groups
                    .alpha
                    .as_ref()
                    .map(|(faces, alpha)| (&faces[..], &alpha[..])),
                front_alpha: xray.then_some(config.xray_opacity),
                bin_margin: wire.map_or(0.0, |l| wireframe::reach(l.width, frame.factor)),
            },
        )
    }));
    let resolve_params = resolve::ResolveParams {
        background: config.background.map(|c| space.color(c)),
        opacity: config.opacity,
        srgb: config.gamma_correction,
    };

    // FXAA reads the lumas, which the resolve computes with the pixels.
    let fxaa = config.antialias == Antialias::Fxaa;
    let mut graph = Graph::new(frame);
    let resolved = if let (RenderMode::Wireframe, Some(line)) = (mode, wire) {
        // Lines only: no surface is rasterized or shaded.
        let lines = wireframe::add(&mut graph, setup.clone(), None, line);
        resolve::add_premultiplied(&mut graph, lines, None, setup.clone(), resolve_params, fxaa)
    } else {
        let surface = Arc::new(crate::probe::within("surface", || {
            Surface::new(mesh, config)
        })?);
        let params = Lighting::new(config, &camera, mesh);
        let vis = raster::add(&mut graph, setup.clone());
        let mut color = shade::add(
            &mut graph,
            vis.tri,
            setup.clone(),
            surface.clone(),
            params.clone(),
        );
        // Per sample, on the lit colour only (a stroke keeps its colour);
        // translucent fragments get the same operator.
        let tone =
            (config.tone_mapping.method != ToneMethod::None).then(|| tonemap::TonemapParams {
                method: config.tone_mapping.method,
                exposure: config.tone_mapping.exposure,
            });
        if let Some(t) = tone {
            color = tonemap::add(&mut graph, vis.tri, color, setup.clone(), t);
        }
        let strokes = StrokeParams {
            global: config
                .stroke
                .color
                .filter(|_| config.stroke.width > 0.0)
                .map(|c| Line {
                    color: space.color(c),
                    width: config.stroke.width,
                }),
            groups: groups.strokes.map(|(faces, lines)| {
                let lines = lines
                    .into_iter()
                    .map(|l| {
                        l.map(|(c, width)| Line {
                            color: space.color(c),
                            width,
                        })
                    })
                    .collect();
                (faces, lines)
            }),
        };
        if !strokes.is_empty() {
            color = stroke::add(&mut graph, vis.tri, color, setup.clone(), strokes.clone());
        }
        // Premultiplied RGBA once anything is translucent or spills past the
        // surface. The transparency pass writes only the tiles with
        // translucent triangles: its readers take the opaque layer in the
        // others (`opaque`).
        let mut rgba = None;
        let mut opaque = None;
        if !setup.translucent.is_empty() {
            opaque = Some((vis.tri, color));
            rgba = Some(transparency::add(
                &mut graph,
                vis,
                color,
                setup.clone(),
                surface,
                params,
                strokes,
                tone,
            ));
        }
        if let Some(line) = wire {
            let under = wireframe::Under {
                tri: vis.tri,
                depth: vis.depth,
                color: rgba.unwrap_or(color),
                opaque: opaque.map(|(_, color)| color),
            };
            rgba = Some(wireframe::add(&mut graph, setup.clone(), Some(under), line));
            opaque = None;
        }
        match rgba {
            Some(p) => resolve::add_premultiplied(
                &mut graph,
                p,
                opaque,
                setup.clone(),
                resolve_params,
                fxaa,
            ),
            None => resolve::add(
                &mut graph,
                vis.tri,
                color,
                setup.clone(),
                resolve_params,
                fxaa,
            ),
        }
    };
    let out = match (config.antialias, resolved.luma) {
        (Antialias::Fxaa, Some(luma)) => fxaa::add(
            &mut graph,
            resolved.rgba,
            luma,
            resolved.background_luma,
            setup,
        ),
        _ => resolved.rgba,
    };
    graph.present(out);
    Ok(Frame { graph, camera })
}

/// The automatic `wireframe` colour over the solid (`mode: "solid+wireframe"`).
const WIRE_OVER_SOLID: Rgb = Rgb::from_rgb8(0x22, 0x22, 0x22);
