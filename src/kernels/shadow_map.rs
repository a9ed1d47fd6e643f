//! Twin of `shaders/shadow_map.wgsl`: an orthographic rasteriser along the flow.
//!
//! * **Coverage rule**: a pixel belongs to a triangle when its centre `(ix + ½, iy + ½)` is
//!   inside; centres exactly on an edge belong to the triangle for which that edge is a top or
//!   left edge (triangles are counter-clockwise in pixel space), so a shared edge is counted once.
//!   Edge functions are evaluated with the endpoints in canonical order (`Edge`, the shader's `edge_canonical`) so
//!   both triangles of a shared edge see exactly opposite values.
//! * **Depth**: per-pixel depth `d ∈ \[0, 1\]` (0 = furthest upstream) interpolated in f32 and
//!   quantised to 31 bits; the key is `(q(d) << 1) | back`, so at equal depth a front-facing
//!   triangle wins (the coincident faces of a two-sided plate). Pass 0 keeps the minimum key,
//!   pass 1 the lowest triangle index among those with that key, pass 2 counts pixels.
//!
//! The GPU evaluates the same f32 expressions; a compiler may fuse them differently, so pixel
//! centres within rounding of an edge may flip (tests bound the difference).

use crate::layout::{MapCounts, MapTri};

/// Quantisation of depth: 31 bits.
pub const DEPTH_SCALE: f32 = 2_147_483_520.0;

/// Edge function `(b − a) × (p − a)`.
#[inline]
pub fn edge(a: [f32; 2], b: [f32; 2], p: [f32; 2]) -> f32 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// Top-left rule for a counter-clockwise triangle (y up): a left edge goes down, a top edge
/// is horizontal and goes left.
#[inline]
pub fn top_left(a: [f32; 2], b: [f32; 2]) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    dy < 0.0 || (dy == 0.0 && dx < 0.0)
}

#[inline]
fn covers(w: f32, tl: bool) -> bool {
    w > 0.0 || (w == 0.0 && tl)
}

/// One edge in canonical order: `w(p) = sign · ((b − a) × (p − a))` with `a < b`
/// lexicographically; the same operations as the shader's `edge_canonical`, with `b − a` hoisted.
#[derive(Clone, Copy)]
struct Edge {
    a: [f32; 2],
    d: [f32; 2],
    sign: f32,
    top_left: bool,
}

impl Edge {
    #[inline]
    fn new(a: [f32; 2], b: [f32; 2]) -> Self {
        let tl = top_left(a, b);
        let (lo, hi, sign) = if a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]) {
            (a, b, 1.0)
        } else {
            (b, a, -1.0)
        };
        Self {
            a: lo,
            d: [hi[0] - lo[0], hi[1] - lo[1]],
            sign,
            top_left: tl,
        }
    }
    #[inline]
    fn eval(&self, p: [f32; 2]) -> f32 {
        self.sign * (self.d[0] * (p[1] - self.a[1]) - self.d[1] * (p[0] - self.a[0]))
    }
}

/// Calls `f(pixel_index, ix, iy, depth_key)` for every pixel the triangle covers.
#[inline]
pub fn raster(t: &MapTri, res: [u32; 2], mut f: impl FnMut(usize, u32, u32, u32)) {
    let area = edge(t.p0, t.p1, t.p2);
    if area <= 0.0 {
        return;
    }
    let xmin = t.p0[0].min(t.p1[0]).min(t.p2[0]).floor().max(0.0) as u32;
    let ymin = t.p0[1].min(t.p1[1]).min(t.p2[1]).floor().max(0.0) as u32;
    let xmax = (t.p0[0].max(t.p1[0]).max(t.p2[0]).ceil().max(0.0) as u32).min(res[0]);
    let ymax = (t.p0[1].max(t.p1[1]).max(t.p2[1]).ceil().max(0.0) as u32).min(res[1]);
    let (e0, e1, e2) = (
        Edge::new(t.p1, t.p2),
        Edge::new(t.p2, t.p0),
        Edge::new(t.p0, t.p1),
    );
    for iy in ymin..ymax {
        for ix in xmin..xmax {
            let p = [ix as f32 + 0.5, iy as f32 + 0.5];
            let w0 = e0.eval(p);
            let w1 = e1.eval(p);
            let w2 = e2.eval(p);
            if covers(w0, e0.top_left) && covers(w1, e1.top_left) && covers(w2, e2.top_left) {
                let d =
                    ((w0 * t.depth[0] + w1 * t.depth[1] + w2 * t.depth[2]) / area).clamp(0.0, 1.0);
                let key = ((d * DEPTH_SCALE) as u32) << 1 | (1 - t.front);
                f((iy * res[0] + ix) as usize, ix, iy, key);
            }
        }
    }
}

/// Depth tolerance of the sub-pixel rule (in units of the depth range), on top of one pixel
/// diagonal of depth change.
pub const SUBPIXEL_DEPTH_TOL: f32 = 1e-5;

/// Depth gradient `(∂d/∂x, ∂d/∂y)` \[1/px\] of a triangle's plane, or `None` when it is edge-on.
#[inline]
pub fn depth_gradient(t: &MapTri) -> Option<[f32; 2]> {
    let (e1, e2) = (
        [t.p1[0] - t.p0[0], t.p1[1] - t.p0[1]],
        [t.p2[0] - t.p0[0], t.p2[1] - t.p0[1]],
    );
    let det = e1[0] * e2[1] - e1[1] * e2[0];
    if det == 0.0 {
        return None;
    }
    let (d1, d2) = (t.depth[1] - t.depth[0], t.depth[2] - t.depth[0]);
    Some([
        (d1 * e2[1] - d2 * e1[1]) / det,
        (d2 * e1[0] - d1 * e2[0]) / det,
    ])
}

/// Pixel of a sub-pixel triangle's centroid and its centroid depth.
#[inline]
pub fn subpixel_probe(t: &MapTri, res: [u32; 2]) -> (u32, u32, f32) {
    let q = [
        (t.p0[0] + t.p1[0] + t.p2[0]) / 3.0,
        (t.p0[1] + t.p1[1] + t.p2[1]) / 3.0,
    ];
    let ix = (q[0].max(0.0) as u32).min(res[0] - 1);
    let iy = (q[1].max(0.0) as u32).min(res[1] - 1);
    (ix, iy, (t.depth[0] + t.depth[1] + t.depth[2]) / 3.0)
}

/// Sub-pixel rule: a triangle `t` that covers no pixel centre is lit when its centroid depth `d`
/// is not behind the plane of the pixel's winner `w`, evaluated at the centroid, by more than
/// what both planes change over one pixel diagonal (a resolution-limited test; edge-on
/// triangles are lit).
#[inline]
pub fn subpixel_lit(t: &MapTri, w: &MapTri, d: f32) -> bool {
    let (Some(gt), Some(gw)) = (depth_gradient(t), depth_gradient(w)) else {
        return true;
    };
    let q = [
        (t.p0[0] + t.p1[0] + t.p2[0]) / 3.0,
        (t.p0[1] + t.p1[1] + t.p2[1]) / 3.0,
    ];
    let dw = w.depth[0] + gw[0] * (q[0] - w.p0[0]) + gw[1] * (q[1] - w.p0[1]);
    let tol = ((gt[0] * gt[0] + gt[1] * gt[1]).sqrt() + (gw[0] * gw[0] + gw[1] * gw[1]).sqrt())
        * 1.415
        + SUBPIXEL_DEPTH_TOL;
    d <= dw + tol
}

/// Twin of the three passes: fills `depth_inv` (`!` min key per pixel), `id_inv` (`!` lowest
/// winning triangle per pixel) and `counts` (per triangle). `depth_inv` and `id_inv` start at 0.
/// A forward-facing triangle that covers no pixel centre gets `total = 1` and `visible` 1 or 0
/// by [`subpixel_lit`] against the winner of the pixel its centroid falls in.
pub fn shadow_map(
    tris: &[MapTri],
    res: [u32; 2],
    depth_inv: &mut [u32],
    id_inv: &mut [u32],
    counts: &mut [MapCounts],
) {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    // Atomics as in the shader: max is order-independent, so the result is deterministic.
    let depth: &[AtomicU32] = atomic_view(depth_inv);
    tris.par_iter().for_each(|t| {
        raster(t, res, |px, _, _, key| {
            depth[px].fetch_max(!key, Relaxed);
        })
    });
    let ids: &[AtomicU32] = atomic_view(id_inv);
    // Passes 1 and 2 only need forward-facing triangles: a back face can only occlude, and a
    // front face behind it cannot match the minimum key.
    tris.par_iter()
        .enumerate()
        .filter(|(_, t)| t.front == 1)
        .for_each(|(k, t)| {
            raster(t, res, |px, _, _, key| {
                if !key == depth[px].load(Relaxed) {
                    ids[px].fetch_max(!(k as u32), Relaxed);
                }
            })
        });
    counts
        .par_iter_mut()
        .zip(tris.par_iter())
        .enumerate()
        .for_each(|(k, (out, t))| {
            let mut c = MapCounts::default();
            if t.front == 1 {
                raster(t, res, |px, ix, iy, _| {
                    c.total += 1;
                    if !ids[px].load(Relaxed) == k as u32 {
                        c.visible += 1;
                        add64(&mut c.sum_x, ix);
                        add64(&mut c.sum_y, iy);
                    }
                });
                if c.total == 0 {
                    let (ix, iy, d) = subpixel_probe(t, res);
                    let w = !ids[(iy * res[0] + ix) as usize].load(Relaxed);
                    c.total = 1;
                    c.visible = u32::from(w == u32::MAX || subpixel_lit(t, &tris[w as usize], d));
                }
            }
            *out = c;
        });
}

/// Views a `u32` slice as atomics (same size and alignment).
fn atomic_view(v: &mut [u32]) -> &[std::sync::atomic::AtomicU32] {
    // SAFETY: AtomicU32 has the same size and alignment as u32, and the exclusive borrow
    // guarantees no other access for the lifetime of the view.
    unsafe { std::slice::from_raw_parts(v.as_mut_ptr().cast(), v.len()) }
}

/// Adds to a (low, high) 32-bit pair with carry, as the shader does with two atomics.
pub fn add64(v: &mut [u32; 2], x: u32) {
    let (lo, carry) = v[0].overflowing_add(x);
    v[0] = lo;
    v[1] += u32::from(carry);
}
