// shadow_map.wgsl — orthographic shadow map along the flow, three passes over triangles.
//
// CPU twin: src/kernels/shadow_map.rs (coverage rule, depth quantisation and tie rules are
// documented there). Structs: keep in sync with src/layout.rs (checked in tests/shaders_valid.rs).
//
// Buffers hold inverted values so that they clear to zero: depth_inv[px] = !min key,
// id_inv[px] = !lowest winning triangle index; atomicMax on the inverses.
// Pass 0: depth; pass 1: id among triangles whose key equals the minimum; pass 2: per-triangle
// counts (one invocation per triangle writes its own entry, so no atomics are needed there).

struct MapParamsUniform {
    n_tris: u32,
    res_x: u32,
    res_y: u32,
    pass_index: u32,
}

struct MapTri {
    p0: vec2<f32>,
    p1: vec2<f32>,
    p2: vec2<f32>,
    depth: array<f32, 3>,
    front: u32,
    _pad: array<u32, 2>,
}

struct MapCounts {
    total: u32,
    visible: u32,
    sum_x: array<u32, 2>,
    sum_y: array<u32, 2>,
    _pad: array<u32, 2>,
}

const DEPTH_SCALE: f32 = 2147483520.0;
const SUBPIXEL_DEPTH_TOL: f32 = 1e-5;

@group(0) @binding(0) var<uniform> params: MapParamsUniform;
@group(0) @binding(1) var<storage, read> tris: array<MapTri>;
@group(0) @binding(2) var<storage, read_write> depth_inv: array<atomic<u32>>;
@group(0) @binding(3) var<storage, read_write> id_inv: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> counts: array<MapCounts>;

fn edge(a: vec2<f32>, b: vec2<f32>, p: vec2<f32>) -> f32 {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

// Edge function with endpoints in canonical (lexicographic) order: exactly antisymmetric.
fn edge_canonical(a: vec2<f32>, b: vec2<f32>, p: vec2<f32>) -> f32 {
    if a.x < b.x || (a.x == b.x && a.y < b.y) {
        return edge(a, b, p);
    }
    return -edge(b, a, p);
}

fn top_left(a: vec2<f32>, b: vec2<f32>) -> bool {
    let dx = b.x - a.x;
    let dy = b.y - a.y;
    return dy < 0.0 || (dy == 0.0 && dx < 0.0);
}

fn covers(w: f32, tl: bool) -> bool {
    return w > 0.0 || (w == 0.0 && tl);
}

// Depth gradient (d/dx, d/dy) per pixel of a triangle's plane; w = 0 flags an edge-on triangle.
fn depth_gradient(t: MapTri) -> vec3<f32> {
    let e1 = t.p1 - t.p0;
    let e2 = t.p2 - t.p0;
    let det = e1.x * e2.y - e1.y * e2.x;
    if det == 0.0 {
        return vec3<f32>(0.0);
    }
    let d1 = t.depth[1] - t.depth[0];
    let d2 = t.depth[2] - t.depth[0];
    return vec3<f32>((d1 * e2.y - d2 * e1.y) / det, (d2 * e1.x - d1 * e2.x) / det, 1.0);
}

// Sub-pixel rule (twin: kernels::shadow_map::subpixel_lit): lit when the centroid depth d is not
// behind the winner's plane at the centroid by more than both planes change over a pixel diagonal.
fn subpixel_lit(t: MapTri, w: MapTri, d: f32) -> bool {
    let gt = depth_gradient(t);
    let gw = depth_gradient(w);
    if gt.z == 0.0 || gw.z == 0.0 {
        return true;
    }
    let q = (t.p0 + t.p1 + t.p2) / 3.0;
    let dw = w.depth[0] + gw.x * (q.x - w.p0.x) + gw.y * (q.y - w.p0.y);
    let tol = (sqrt(gt.x * gt.x + gt.y * gt.y) + sqrt(gw.x * gw.x + gw.y * gw.y)) * 1.415 + SUBPIXEL_DEPTH_TOL;
    return d <= dw + tol;
}

fn add64(v: array<u32, 2>, x: u32) -> array<u32, 2> {
    var r = v;
    let lo = v[0] + x;
    r[0] = lo;
    if lo < v[0] {
        r[1] = v[1] + 1u;
    }
    return r;
}

// Dispatch (min(g, 65535), ceil(g / 65535), 1) workgroups of 64, g = ceil(n_tris / 64).
@compute @workgroup_size(64)
fn shadow_map(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let k = (wid.y * nwg.x + wid.x) * 64u + lid;
    if k >= params.n_tris {
        return;
    }
    let t = tris[k];
    var c: MapCounts;
    // Passes 1 and 2 only need forward-facing triangles (a back face can only occlude).
    if params.pass_index != 0u && t.front == 0u {
        if params.pass_index == 2u {
            counts[k] = c;
        }
        return;
    }
    let area = edge(t.p0, t.p1, t.p2);
    if area > 0.0 {
        let xmin = u32(max(floor(min(min(t.p0.x, t.p1.x), t.p2.x)), 0.0));
        let ymin = u32(max(floor(min(min(t.p0.y, t.p1.y), t.p2.y)), 0.0));
        let xmax = min(u32(max(ceil(max(max(t.p0.x, t.p1.x), t.p2.x)), 0.0)), params.res_x);
        let ymax = min(u32(max(ceil(max(max(t.p0.y, t.p1.y), t.p2.y)), 0.0)), params.res_y);
        let tl0 = top_left(t.p1, t.p2);
        let tl1 = top_left(t.p2, t.p0);
        let tl2 = top_left(t.p0, t.p1);
        for (var iy = ymin; iy < ymax; iy = iy + 1u) {
            for (var ix = xmin; ix < xmax; ix = ix + 1u) {
                let p = vec2<f32>(f32(ix) + 0.5, f32(iy) + 0.5);
                let w0 = edge_canonical(t.p1, t.p2, p);
                let w1 = edge_canonical(t.p2, t.p0, p);
                let w2 = edge_canonical(t.p0, t.p1, p);
                if covers(w0, tl0) && covers(w1, tl1) && covers(w2, tl2) {
                    let d = clamp((w0 * t.depth[0] + w1 * t.depth[1] + w2 * t.depth[2]) / area, 0.0, 1.0);
                    let key = (u32(d * DEPTH_SCALE) << 1u) | (1u - t.front);
                    let px = iy * params.res_x + ix;
                    if params.pass_index == 0u {
                        atomicMax(&depth_inv[px], ~key);
                    } else if params.pass_index == 1u {
                        if ~key == atomicLoad(&depth_inv[px]) {
                            atomicMax(&id_inv[px], ~k);
                        }
                    } else {
                        c.total = c.total + 1u;
                        if ~atomicLoad(&id_inv[px]) == k {
                            c.visible = c.visible + 1u;
                            c.sum_x = add64(c.sum_x, ix);
                            c.sum_y = add64(c.sum_y, iy);
                        }
                    }
                }
            }
        }
    }
    if params.pass_index == 2u {
        if c.total == 0u && t.front == 1u {
            // Sub-pixel or edge-on panel: see subpixel_lit.
            let q = (t.p0 + t.p1 + t.p2) / 3.0;
            let ix = min(u32(max(q.x, 0.0)), params.res_x - 1u);
            let iy = min(u32(max(q.y, 0.0)), params.res_y - 1u);
            let d = (t.depth[0] + t.depth[1] + t.depth[2]) / 3.0;
            let w = ~atomicLoad(&id_inv[iy * params.res_x + ix]);
            c.total = 1u;
            var lit = true;
            if w != 0xffffffffu {
                lit = subpixel_lit(t, tris[w], d);
            }
            c.visible = select(0u, 1u, lit);
        }
        counts[k] = c;
    }
}
