//! The CPU reference renderer: the same draws as the GPU's, the vertex and
//! fragment programs run by the IR interpreter in f32 or f64, and a
//! rasteriser that follows Vulkan's rules — clipping to `0 ≤ z ≤ w`, pixel
//! centres at +0.5, the top-left fill rule, perspective-correct
//! interpolation, depth `Less` in f32, fragment colours clamped to [0, 1]
//! before blending, the target 8 bits per channel after every draw.
//!
//! Fragments run in 2×2 quads: with `ddx`/`ddy` every lane runs (helper
//! lanes outside the triangle too) and the derivatives are differences
//! between lanes, as a GPU's fine derivatives. Not modelled: multisampling
//! (one sample per pixel).

use rayon::prelude::*;
use rtsl_compiler::ir::eval::mix;
use rtsl_compiler::ir::numerics::{FragmentInputs, Precision, Sampler, Texture, TextureSource, Value, Vector};
use rtsl_compiler::ir::{Builtin, Level};

use crate::frame::{frame, Draw};
use crate::image::Image;
use crate::scene::{Blend, Scene};
use crate::texgen::pack_depth_texture;

/// A clip-space vertex with its interpolants flattened to numbers.
#[derive(Clone)]
struct ClipVertex {
    clip: [f64; 4],
    values: Vec<f64>,
}

fn lerp(a: &ClipVertex, b: &ClipVertex, t: f64) -> ClipVertex {
    ClipVertex {
        clip: [0, 1, 2, 3].map(|i| a.clip[i] + (b.clip[i] - a.clip[i]) * t),
        values: a.values.iter().zip(&b.values).map(|(x, y)| x + (y - x) * t).collect(),
    }
}

/// Sutherland–Hodgman against `plane(v) ≥ 0`.
fn clip(poly: Vec<ClipVertex>, plane: impl Fn(&[f64; 4]) -> f64) -> Vec<ClipVertex> {
    let mut out = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let (a, b) = (&poly[i], &poly[(i + 1) % poly.len()]);
        let (da, db) = (plane(&a.clip), plane(&b.clip));
        if da >= 0.0 {
            out.push(a.clone());
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(lerp(a, b, da / (da - db)));
        }
    }
    out
}

/// A screen-space vertex: window x, y (y down, pixels), depth, 1/w and the
/// interpolants divided by w.
struct ScreenVertex {
    x: f64,
    y: f64,
    z: f64,
    inv_w: f64,
    values: Vec<f64>,
}

struct Layout {
    /// Per interpolant: node index, component count (0 for a boolean, which
    /// is flat: the first vertex's value).
    slots: Vec<(usize, usize)>,
}

fn flatten(vals: &[Option<Value>], layout: &Layout) -> Vec<f64> {
    let mut out = Vec::new();
    for &(node, n) in &layout.slots {
        if let Some(Value::Float(v)) = vals[node] {
            out.extend_from_slice(&v.as_slice()[..n]);
        }
    }
    out
}

struct Buffers {
    width: u32,
    height: u32,
    color: Vec<[u8; 4]>,
    depth: Vec<f32>,
}

fn to_unorm(x: f64) -> u8 {
    // Vulkan clamps to [0, 1]; a NaN becomes 0 on every driver we know.
    if x.is_nan() {
        0
    } else {
        (x.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

fn blend(mode: Blend, src: [f64; 4], dst: [u8; 4]) -> [u8; 4] {
    // An 8-bit target blends 8-bit operands: the source is converted first.
    let s = src.map(|c| to_unorm(c) as f64 / 255.0);
    let d = dst.map(|c| c as f64 / 255.0);
    let out = match mode {
        Blend::None => s,
        Blend::Alpha => {
            let a = s[3];
            [
                s[0] * a + d[0] * (1.0 - a),
                s[1] * a + d[1] * (1.0 - a),
                s[2] * a + d[2] * (1.0 - a),
                s[3] + d[3] * (1.0 - a),
            ]
        }
        Blend::Premultiplied => [0, 1, 2, 3].map(|i| s[i] + d[i] * (1.0 - s[3])),
        Blend::Add => [0, 1, 2, 3].map(|i| s[i] + d[i]),
    };
    out.map(|c| to_unorm(c as f32 as f64))
}

/// Renders the scene at time `t` on the CPU in `precision`.
pub fn render(scene: &Scene, t: f64, size: [u32; 2], precision: Precision) -> Result<Image, String> {
    run(scene, t, size, precision, precision, None).map(|(image, _)| image)
}

/// [`render`] with the fragment programs (and the interpolants they read)
/// in `fragment` precision: half-precision fragment arithmetic.
pub fn render_fragments_in(
    scene: &Scene,
    t: f64,
    size: [u32; 2],
    precision: Precision,
    fragment: Precision,
) -> Result<Image, String> {
    run(scene, t, size, precision, fragment, None).map(|(image, _)| image)
}

/// One variable of the shader at an inspected pixel.
#[derive(Clone, Debug)]
pub struct Variable {
    /// The source name (a variable assigned several times appears once per
    /// assignment, each with its line).
    pub name: String,
    /// `file:line` of the assignment.
    pub at: String,
    pub stage: Level,
    pub value: Value,
}

/// What the fragment that was last written at a pixel computed.
#[derive(Clone, Debug)]
pub struct Inspection {
    pub object: String,
    pub depth: f32,
    /// The fragment program's colour, before clamping and blending.
    pub color: Value,
    /// The pixel after it was blended.
    pub pixel: [u8; 4],
    /// Every named value of the program, in program order: host values as
    /// the draw computed them, vertex values interpolated to the pixel as
    /// the rasteriser interpolates (perspective-correct), fragment values.
    pub variables: Vec<Variable>,
}

/// The reference's values at pixel `at` (column, row from the top) of the
/// frame at time `t`: `None` when no fragment was written there. Only the
/// 2×2 quad holding the pixel is shaded; every other pixel only gets its
/// depth (which later objects may read as a packed depth).
pub fn inspect(
    scene: &Scene,
    t: f64,
    size: [u32; 2],
    precision: Precision,
    at: [u32; 2],
) -> Result<Option<Inspection>, String> {
    if at[0] >= size[0] || at[1] >= size[1] {
        return Err(format!("pixel {}, {} is outside the {}×{} picture", at[0], at[1], size[0], size[1]));
    }
    run(scene, t, size, precision, precision, Some(at)).map(|(_, found)| found)
}

fn run(
    scene: &Scene,
    t: f64,
    size: [u32; 2],
    precision: Precision,
    fragment: Precision,
    probe: Option<[u32; 2]>,
) -> Result<(Image, Option<Inspection>), String> {
    let draws = frame(scene, t, size, precision)?;
    let bg = scene.background.map(to_unorm);
    let mut buf = Buffers {
        width: size[0],
        height: size[1],
        color: vec![bg; (size[0] * size[1]) as usize],
        depth: vec![1.0; (size[0] * size[1]) as usize],
    };
    let mut packed: Vec<(usize, Texture)> = Vec::new();
    let mut found = None;
    for draw in &draws {
        for &u in &draw.units {
            if let Some(side) = scene.textures[u].packed_depth.filter(|_| !packed.iter().any(|(i, _)| *i == u)) {
                packed.push((u, pack_depth_texture(&buf.depth, size, side)));
            }
        }
        let units: Vec<(Texture, Sampler)> = draw
            .units
            .iter()
            .map(|&u| {
                let st = &scene.textures[u];
                let tex =
                    packed.iter().find(|(i, _)| *i == u).map_or_else(|| (*st.texture).clone(), |(_, t)| t.clone());
                (tex, st.sampler)
            })
            .collect();
        let shot = draw_one(draw, &units, &mut buf, precision, fragment, probe)
            .map_err(|e| format!("object `{}`: {e}", draw.object.name))?;
        if let Some(c) = shot {
            found = Some(inspection(draw, c, precision));
        }
    }
    Ok((Image { width: size[0], height: size[1], pixels: buf.color }, found))
}

/// A fragment written at the inspected pixel: its values, the triangle's
/// vertex values and the pixel's weights of the triangle's corners.
struct Capture {
    vals: Vec<Option<Value>>,
    corners: [Vec<Option<Value>>; 3],
    weights: [f64; 3],
    z: f32,
    color: Value,
    pixel: [u8; 4],
}

fn inspection(draw: &Draw, c: Capture, precision: Precision) -> Inspection {
    let p = &draw.object.program;
    let live = p.live();
    let mut variables = Vec::new();
    for (i, n) in p.nodes.iter().enumerate() {
        let Some(name) = n.name.as_ref().filter(|_| live[i]) else { continue };
        let value = match n.stage {
            Level::Constant | Level::PrimitiveGroup => draw.host[i],
            Level::Vertex => mix(&c.corners, i, c.weights, precision),
            Level::Fragment => c.vals[i],
        };
        let Some(value) = value else { continue };
        let at = draw.object.sources.as_ref().map_or_else(String::new, |s| {
            let (line, _) = s.line_col(n.span);
            format!("{}:{}", s.get(n.span.file).path.display(), line)
        });
        variables.push(Variable { name: name.clone(), at, stage: n.stage, value });
    }
    Inspection { object: draw.object.name.clone(), depth: c.z, color: c.color, pixel: c.pixel, variables }
}

/// Draws one object into `buf`; with a probe, shades only the quad holding
/// that pixel (the rest gets depth only) and returns what was written there.
fn draw_one(
    draw: &Draw,
    units: &(dyn TextureSource + Sync),
    buf: &mut Buffers,
    precision: Precision,
    fragment: Precision,
    probe: Option<[u32; 2]>,
) -> Result<Option<Capture>, String> {
    let p = &draw.object.program;
    let layout = Layout {
        slots: draw
            .stages
            .interpolants
            .iter()
            .map(|h| {
                let n = match p.node(*h).ty {
                    rtsl_compiler::ir::Type::Bool => 0,
                    t => t.float_size().unwrap_or(0) as usize,
                };
                (h.0 as usize, n)
            })
            .collect(),
    };
    // The vertex stage at every vertex.
    let vertices: Vec<(ClipVertex, Vec<Option<Value>>)> = (0..draw.mesh.positions.len())
        .into_par_iter()
        .map(|i| {
            let inputs = draw.vertex_inputs(i);
            let vals = draw.stages.vertex(p, &draw.host, &inputs, precision, units).map_err(|e| e.to_string())?;
            let pos = vals[p.position.0 as usize].as_ref().and_then(|v| v.as_vector()).map(|v| v.as_slice().to_vec());
            let pos = pos.filter(|v| v.len() == 4).ok_or("the clip position is not a float4")?;
            let clip = [pos[0], pos[1], pos[2], pos[3]];
            Ok((ClipVertex { clip, values: flatten(&vals, &layout) }, vals))
        })
        .collect::<Result<_, String>>()?;
    let (w, h) = (buf.width as f64, buf.height as f64);
    let mut triangles: Vec<([ScreenVertex; 3], [u32; 3])> = Vec::new();
    // The corners' weights ride along as three more interpolants, so that a
    // pixel knows how much of each original corner it holds (for the
    // inspector's vertex values), clipped or not.
    let slots = layout.slots.iter().map(|s| s.1).sum::<usize>();
    for tri in &draw.mesh.triangles {
        let poly: Vec<ClipVertex> = tri
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                let mut v = vertices[i as usize].0.clone();
                v.values.extend((0..3).map(|j| f64::from(u8::from(j == k))));
                v
            })
            .collect();
        // Near and far planes (0 ≤ z ≤ w); x and y need no clipping, as
        // interpolated values do not depend on where a triangle is cut.
        let poly = clip(clip(poly, |c| c[2]), |c| c[3] - c[2]);
        let poly = clip(poly, |c| c[3] - 1e-9);
        if poly.len() < 3 {
            continue;
        }
        let screen: Vec<ScreenVertex> = poly
            .iter()
            .map(|v| {
                let inv_w = 1.0 / v.clip[3];
                ScreenVertex {
                    x: (v.clip[0] * inv_w * 0.5 + 0.5) * w,
                    y: (0.5 - v.clip[1] * inv_w * 0.5) * h,
                    z: v.clip[2] * inv_w,
                    inv_w,
                    values: v.values.iter().map(|x| x * inv_w).collect(),
                }
            })
            .collect();
        let mut screen = screen.into_iter();
        let first = screen.next().ok_or("empty polygon")?;
        let rest: Vec<ScreenVertex> = screen.collect();
        for pair in rest.windows(2) {
            let copy =
                |v: &ScreenVertex| ScreenVertex { x: v.x, y: v.y, z: v.z, inv_w: v.inv_w, values: v.values.clone() };
            triangles.push(([copy(&first), copy(&pair[0]), copy(&pair[1])], *tri));
        }
    }
    let base: Vec<Option<Value>> = draw.host.clone();
    let live = p.live();
    // With `ddx`/`ddy` every lane of a 2×2 quad runs (helper lanes too, as
    // on a GPU); without, only the covered ones.
    let derivatives = p
        .nodes
        .iter()
        .zip(&live)
        .any(|(n, &l)| l && matches!(n.op, rtsl_compiler::ir::Op::Call(Builtin::Ddx | Builtin::Ddy, _)));
    let blend_mode = draw.object.blend;
    let depth_write = draw.object.depth_write;
    let width = buf.width as usize;
    let height = buf.height as f64;
    let quad_rows = buf.color.par_chunks_mut(2 * width).zip(buf.depth.par_chunks_mut(2 * width));
    // The probe's quad (its upper-left pixel) and lane.
    let probe = probe.map(|[x, y]| ((x as usize & !1, y as usize & !1), (x as usize & 1) | ((y as usize & 1) << 1)));
    let results: Vec<Result<Option<Capture>, String>> = quad_rows
        .enumerate()
        .map(|(pair, (colors, depths))| {
            let rows = colors.len() / width;
            let mut lanes: [Vec<Option<Value>>; 4] = std::array::from_fn(|_| base.clone());
            let top = 2.0 * pair as f64 + 0.5;
            let mut capture = None;
            for (tri, corners) in &triangles {
                let provoking = &(corners[0] as usize);
                let [a, b, c] = tri;
                let area = edge(a, b, c.x, c.y);
                if area == 0.0 || !area.is_finite() {
                    continue;
                }
                let (ymin, ymax) = (a.y.min(b.y).min(c.y), a.y.max(b.y).max(c.y));
                if top + 1.0 < ymin || top > ymax {
                    continue;
                }
                let xmin = (a.x.min(b.x).min(c.x).floor().max(0.0) as usize) & !1;
                let xmax = (a.x.max(b.x).max(c.x).ceil().min(w) as usize).min(width);
                for qx in (xmin..xmax).step_by(2) {
                    // Per lane: barycentrics, depth, whether it is written.
                    let mut at = [([0.0; 3], 0f32, false); 4];
                    for (l, lane) in at.iter_mut().enumerate() {
                        let (px, row) = (qx + (l & 1), l >> 1);
                        let (x, y) = (px as f64 + 0.5, top + row as f64);
                        let (w0, w1, w2) = (edge(b, c, x, y), edge(c, a, x, y), edge(a, b, x, y));
                        let bary = [w0 / area, w1 / area, w2 / area];
                        let z = (bary[0] * a.z + bary[1] * b.z + bary[2] * c.z) as f32;
                        let inside = px < width
                            && row < rows
                            && covers(w0, b, c, area)
                            && covers(w1, c, a, area)
                            && covers(w2, a, b, area);
                        // `Less`; a NaN depth fails it as on the GPU.
                        let written = inside
                            && z.partial_cmp(&depths[row * width + px]) == Some(std::cmp::Ordering::Less)
                            && (0.0..=1.0).contains(&z);
                        *lane = (bary, z, written);
                    }
                    if !at.iter().any(|l| l.2) {
                        continue;
                    }
                    let probed = probe.filter(|&((px, py), _)| px == qx && py == 2 * pair).map(|(_, lane)| lane);
                    if probe.is_some() && probed.is_none() {
                        // Inspecting elsewhere: depth only.
                        for (l, lane) in at.iter().enumerate() {
                            if lane.2 && depth_write {
                                depths[(l >> 1) * width + qx + (l & 1)] = lane.1;
                            }
                        }
                        continue;
                    }
                    let frags: [FragmentInputs; 4] = std::array::from_fn(|l| FragmentInputs {
                        xyz_screen: [
                            (qx + (l & 1)) as f64 + 0.5,
                            height - (top + (l >> 1) as f64),
                            at[l].1 as f64,
                            1.0,
                        ],
                    });
                    for (l, vals) in lanes.iter_mut().enumerate() {
                        if derivatives || at[l].2 {
                            let [l0, l1, l2] = at[l].0;
                            let inv_w = l0 * a.inv_w + l1 * b.inv_w + l2 * c.inv_w;
                            let mut k = 0;
                            for &(node, n) in &layout.slots {
                                if n == 0 {
                                    vals[node] = vertices[*provoking].1[node];
                                    continue;
                                }
                                let mut comps = [0.0; 4];
                                for (j, out) in comps.iter_mut().enumerate().take(n) {
                                    let i = k + j;
                                    *out = (l0 * a.values[i] + l1 * b.values[i] + l2 * c.values[i]) / inv_w;
                                }
                                k += n;
                                vals[node] = Vector::new(&comps[..n]).map(|v| Value::Float(v.rounded(fragment)));
                            }
                        }
                    }
                    let outs: Result<Vec<(usize, Value)>, _> = if derivatives {
                        draw.stages
                            .fragment_quad(p, &mut lanes, &draw.inputs, fragment, units, &frags)
                            .map(|c| c.into_iter().enumerate().collect())
                    } else {
                        (0..4)
                            .filter(|&l| at[l].2)
                            .map(|l| {
                                draw.stages
                                    .fragment(p, &mut lanes[l], &draw.inputs, fragment, units, &frags[l])
                                    .map(|v| (l, v))
                            })
                            .collect()
                    };
                    let outs = outs.map_err(|e| e.to_string())?;
                    for (l, out) in outs {
                        if !at[l].2 {
                            continue;
                        }
                        let rgba = out
                            .as_vector()
                            .filter(|v| v.len() == 4)
                            .map(|v| v.as_slice().to_vec())
                            .ok_or("the colour is not a float4")?;
                        let i = (l >> 1) * width + qx + (l & 1);
                        colors[i] = blend(blend_mode, [rgba[0], rgba[1], rgba[2], rgba[3]], colors[i]);
                        if depth_write {
                            depths[i] = at[l].1;
                        }
                        if probed == Some(l) {
                            let [l0, l1, l2] = at[l].0;
                            let inv_w = l0 * a.inv_w + l1 * b.inv_w + l2 * c.inv_w;
                            let weight = |j: usize| {
                                let k = slots + j;
                                (l0 * a.values[k] + l1 * b.values[k] + l2 * c.values[k]) / inv_w
                            };
                            capture = Some(Capture {
                                vals: lanes[l].clone(),
                                corners: corners.map(|v| vertices[v as usize].1.clone()),
                                weights: [weight(0), weight(1), weight(2)],
                                z: at[l].1,
                                color: out,
                                pixel: colors[i],
                            });
                        }
                    }
                }
            }
            Ok(capture)
        })
        .collect();
    let mut found = None;
    for r in results {
        if let Some(c) = r? {
            found = Some(c);
        }
    }
    Ok(found)
}

/// Twice the signed area of (a, b, p).
fn edge(a: &ScreenVertex, b: &ScreenVertex, px: f64, py: f64) -> f64 {
    (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x)
}

/// Inside the edge a→b, or on it when it is a top or left edge (so that
/// pixels on an edge shared by two triangles are drawn once).
fn covers(e: f64, a: &ScreenVertex, b: &ScreenVertex, area: f64) -> bool {
    let e = e * area.signum();
    if e > 0.0 {
        return true;
    }
    if e < 0.0 {
        return false;
    }
    // Oriented as if the triangle were clockwise on screen (y down).
    let (dx, dy) = if area > 0.0 { (b.x - a.x, b.y - a.y) } else { (a.x - b.x, a.y - b.y) };
    (dy == 0.0 && dx > 0.0) || dy < 0.0
}
