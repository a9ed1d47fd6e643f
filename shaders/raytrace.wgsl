// raytrace.wgsl — BVH ray tracing: ray-cast shadows (`ray_shadow`) and TPMC (`tpmc`).
//
// CPU twin: src/kernels/raytrace.rs (the watertight test, traversal, RNG and kernels are
// documented there; this file follows it line for line). Structs: keep in sync with
// src/layout.rs (checked in tests/shaders_valid.rs). Host BVH build: src/bvh.rs.

struct GpuBvhNode {
    lo: vec3<f32>,
    a: u32,
    hi: vec3<f32>,
    b: u32,
}

struct GpuTri {
    v0: vec3<f32>,
    panel: u32,
    v1: vec3<f32>,
    _pad1: u32,
    v2: vec3<f32>,
    _pad2: u32,
}

struct GpuRayPanel {
    normal: vec3<f32>,
    material: u32,
    twin: u32,
    tri: u32,
    _pad: vec2<u32>,
}

struct RayShadowParams {
    n_panels: u32,
    m: u32,
    n_attitudes: u32,
    stride: u32,
    offset_normal: f32,
    offset: f32,
    max_t: f32,
    _pad: f32,
}

struct RayShadowOut {
    lit: u32,
    sum1: u32,
    sum2: u32,
    _pad: u32,
}

struct GpuScatter {
    kind: u32,
    p0: f32,
    p1: f32,
    p2: f32,
    p3: f32,
    p4: f32,
    _pad: vec2<f32>,
}

struct TpmcParams {
    lo: vec3<f32>,
    n_particles: u32,
    hi: vec3<f32>,
    n_batches: u32,
    ref_point: vec3<f32>,
    chunk: u32,
    seed: vec2<u32>,
    max_bounces: u32,
    per_batch: u32,
    inv_s: f32,
    eps: f32,
    max_t: f32,
    n_attitudes: u32,
    loads_scale: f32,
    batch_first: u32,
    batch_end: u32,
    _pad0: u32,
}

struct TpmcAttitude {
    flow_dir: vec3<f32>,
    stream: u32,
    n_boxes: u32,
    n_faces: u32,
    stratified: u32,
    _pad: u32,
    box_lo: array<vec4<f32>, 16>,
    box_hi: array<vec4<f32>, 16>,
    face_a: array<vec4<f32>, 96>,
    face_b: array<vec4<f32>, 96>,
}

struct TpmcSums {
    force: vec3<f32>,
    particles: u32,
    moment: vec3<f32>,
    rays: u32,
    hits: u32,
    hit_particles: u32,
    multi_hit_particles: u32,
    truncated: u32,
    backside_hits: u32,
    _pad: array<u32, 3>,
}

struct GpuRay {
    org: vec3<f32>,
    t_max: f32,
    dir: vec3<f32>,
    any: u32,
}

struct GpuHit {
    tri: u32,
    t: f32,
}

const BVH_STACK: u32 = 64u;
const SLAB_SLACK: f32 = 1.0000024;
const PI: f32 = 3.14159265358979;
const SCATTER_MAXWELL: u32 = 0u;
const SCATTER_DIFFUSE_TR: u32 = 1u;
const NO_HIT: u32 = 0xffffffffu;

// The BVH arrays, each in up to two bindings (a mesh larger than one storage binding is split):
// element i is in the first part when i < split (x: nodes, y: triangles, z: panels), else at
// i − split in the second. Read them through node_at, tri_at and panel_at.
@group(0) @binding(0) var<storage, read> nodes: array<GpuBvhNode>;
@group(0) @binding(1) var<storage, read> tris: array<GpuTri>;
@group(0) @binding(2) var<storage, read> panels: array<GpuRayPanel>;
@group(0) @binding(3) var<storage, read> nodes_hi: array<GpuBvhNode>;
@group(0) @binding(4) var<storage, read> tris_hi: array<GpuTri>;
@group(0) @binding(5) var<storage, read> panels_hi: array<GpuRayPanel>;
@group(0) @binding(6) var<uniform> split: vec4<u32>;
// ray_shadow (group 1, bindings 0–2)
@group(1) @binding(0) var<uniform> sp: RayShadowParams;
@group(1) @binding(1) var<storage, read> flow_dirs: array<vec4<f32>>;
@group(1) @binding(2) var<storage, read_write> shadow_out: array<RayShadowOut>;
// tpmc (group 1, bindings 3–7)
@group(1) @binding(3) var<uniform> tp: TpmcParams;
@group(1) @binding(4) var<storage, read> atts: array<TpmcAttitude>;
@group(1) @binding(5) var<storage, read> batch_start: array<u32>;
@group(1) @binding(6) var<storage, read> scatter: array<GpuScatter>;
@group(1) @binding(7) var<storage, read_write> sums: array<TpmcSums>;
@group(1) @binding(11) var<storage, read_write> loads: array<atomic<u32>>;

// cast_rays (group 1, bindings 8–10)
@group(1) @binding(8) var<uniform> n_rays: vec4<u32>;
@group(1) @binding(9) var<storage, read> rays: array<GpuRay>;
@group(1) @binding(10) var<storage, read_write> hits: array<GpuHit>;

fn node_at(i: u32) -> GpuBvhNode {
    if i < split.x {
        return nodes[i];
    }
    return nodes_hi[i - split.x];
}

fn tri_at(i: u32) -> GpuTri {
    if i < split.y {
        return tris[i];
    }
    return tris_hi[i - split.y];
}

fn panel_at(i: u32) -> GpuRayPanel {
    if i < split.z {
        return panels[i];
    }
    return panels_hi[i - split.z];
}

// --- Philox4x32-10 ---------------------------------------------------------------------------

fn mul_hi(a: u32, b: u32) -> u32 {
    let al = a & 0xffffu;
    let ah = a >> 16u;
    let bl = b & 0xffffu;
    let bh = b >> 16u;
    let ll = al * bl;
    let hl = ah * bl;
    let lh = al * bh;
    let hh = ah * bh;
    let cross = (ll >> 16u) + (hl & 0xffffu) + lh;
    return hh + (hl >> 16u) + (cross >> 16u);
}

fn philox(ctr: vec4<u32>, key: vec2<u32>) -> vec4<u32> {
    var c = ctr;
    var k = key;
    for (var r = 0u; r < 10u; r++) {
        let hi0 = mul_hi(0xD2511F53u, c.x);
        let lo0 = 0xD2511F53u * c.x;
        let hi1 = mul_hi(0xCD9E8D57u, c.z);
        let lo1 = 0xCD9E8D57u * c.z;
        c = vec4<u32>(hi1 ^ c.y ^ k.x, lo1, hi0 ^ c.w ^ k.y, lo0);
        k = k + vec2<u32>(0x9E3779B9u, 0xBB67AE85u);
    }
    return c;
}

struct Rng {
    key: vec2<u32>,
    ctr: vec4<u32>,
    buf: vec4<u32>,
    used: u32,
}

fn rng_new(seed: vec2<u32>, stream: u32, particle: u32) -> Rng {
    return Rng(seed, vec4<u32>(particle, stream, 0u, 0x6d66u), vec4<u32>(0u), 4u);
}

fn next_u32(r: ptr<function, Rng>) -> u32 {
    if (*r).used == 4u {
        (*r).buf = philox((*r).ctr, (*r).key);
        (*r).ctr.z = (*r).ctr.z + 1u;
        (*r).used = 0u;
    }
    let x = (*r).buf[(*r).used];
    (*r).used = (*r).used + 1u;
    return x;
}

fn uniform01(r: ptr<function, Rng>) -> f32 {
    return (f32(next_u32(r) >> 9u) + 0.5) * (1.0 / 8388608.0);
}

fn gauss_half_pair(r: ptr<function, Rng>) -> vec2<f32> {
    let rr = sqrt(-log(uniform01(r)));
    let th = 2.0 * PI * uniform01(r);
    return vec2<f32>(rr * cos(th), rr * sin(th));
}

// --- rays ------------------------------------------------------------------------------------

struct RayPre {
    org: vec3<f32>,
    dir: vec3<f32>,
    inv: vec3<f32>,
    k: vec3<u32>,
    s: vec3<f32>,
}

fn safe_inv(d: f32) -> f32 {
    var x = d;
    if abs(d) < 1e-20 {
        x = select(1e-20, -1e-20, d < 0.0);
    }
    return 1.0 / x;
}

fn ray_pre(org: vec3<f32>, dir: vec3<f32>) -> RayPre {
    let ad = abs(dir);
    var kz = 2u;
    if ad.x >= ad.y && ad.x >= ad.z {
        kz = 0u;
    } else if ad.y >= ad.z {
        kz = 1u;
    }
    var kx = (kz + 1u) % 3u;
    var ky = (kx + 1u) % 3u;
    if dir[kz] < 0.0 {
        let t = kx;
        kx = ky;
        ky = t;
    }
    let inv = vec3<f32>(safe_inv(dir.x), safe_inv(dir.y), safe_inv(dir.z));
    return RayPre(org, dir, inv, vec3<u32>(kx, ky, kz),
        vec3<f32>(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]));
}

fn lex_less(a: vec3<f32>, b: vec3<f32>) -> bool {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
}

fn edge_canonical(p: vec2<f32>, q: vec2<f32>, pw: vec3<f32>, qw: vec3<f32>) -> f32 {
    if lex_less(pw, qw) {
        return p.x * q.y - p.y * q.x;
    }
    return -(q.x * p.y - q.y * p.x);
}

// Distance of the hit in (0, t_max), or -1.
fn intersect(r: RayPre, t: GpuTri, t_max: f32) -> f32 {
    let kx = r.k.x;
    let ky = r.k.y;
    let kz = r.k.z;
    let a = t.v0 - r.org;
    let b = t.v1 - r.org;
    let c = t.v2 - r.org;
    let a2 = vec2<f32>(a[kx] - r.s.x * a[kz], a[ky] - r.s.y * a[kz]);
    let b2 = vec2<f32>(b[kx] - r.s.x * b[kz], b[ky] - r.s.y * b[kz]);
    let c2 = vec2<f32>(c[kx] - r.s.x * c[kz], c[ky] - r.s.y * c[kz]);
    let u = edge_canonical(c2, b2, t.v2, t.v1);
    let v = edge_canonical(a2, c2, t.v0, t.v2);
    let w = edge_canonical(b2, a2, t.v1, t.v0);
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return -1.0;
    }
    var det = u + v + w;
    if det == 0.0 {
        return -1.0;
    }
    let az = r.s.z * a[kz];
    let bz = r.s.z * b[kz];
    let cz = r.s.z * c[kz];
    var tt = u * az + v * bz + w * cz;
    if det < 0.0 {
        tt = -tt;
        det = -det;
    }
    if tt <= 0.0 || tt >= t_max * det {
        return -1.0;
    }
    return tt / det;
}

fn hits_box(r: RayPre, n: GpuBvhNode, t_max: f32) -> bool {
    let ta = (n.lo - r.org) * r.inv;
    let tb = (n.hi - r.org) * r.inv;
    let mn = min(ta, tb);
    let mx = max(ta, tb);
    let t0 = max(max(max(0.0, mn.x), mn.y), mn.z);
    let t1 = min(min(mx.x, mx.y), mx.z);
    return t0 <= t1 * SLAB_SLACK && t0 <= t_max;
}

struct Hit {
    tri: u32,
    t: f32,
}

fn trace(r: RayPre, t_max: f32, any_hit: bool) -> Hit {
    var stack: array<u32, BVH_STACK>;
    stack[0] = 0u;
    var sp = 1u;
    var best = Hit(NO_HIT, t_max);
    while sp > 0u {
        sp = sp - 1u;
        let ni = stack[sp];
        let node = node_at(ni);
        if !hits_box(r, node, best.t) {
            continue;
        }
        let count = node.b >> 2u;
        if count > 0u {
            for (var k = node.a; k < node.a + count; k++) {
                let t = intersect(r, tri_at(k), best.t);
                if t > 0.0 {
                    best = Hit(k, t);
                    if any_hit {
                        return best;
                    }
                }
            }
        } else {
            let left = ni + 1u;
            let right = node.a;
            let axis = node.b & 3u;
            if r.dir[axis] > 0.0 {
                stack[sp] = right;
                stack[sp + 1u] = left;
            } else {
                stack[sp] = left;
                stack[sp + 1u] = right;
            }
            sp = sp + 2u;
        }
    }
    return best;
}

// --- raw queries ----------------------------------------------------------------------------

@compute @workgroup_size(64)
fn cast_rays(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * n_rays.y;
    if i >= n_rays.x {
        return;
    }
    let q = rays[i];
    let h = trace(ray_pre(q.org, q.dir), q.t_max, q.any != 0u);
    hits[i] = GpuHit(h.tri, h.t);
}

// --- ray-cast shadows ------------------------------------------------------------------------

@compute @workgroup_size(64)
fn ray_shadow(@builtin(global_invocation_id) gid: vec3<u32>) {
    let att = gid.y;
    if att >= sp.n_attitudes {
        return;
    }
    let u = flow_dirs[att].xyz;
    let dir = -u;
    let m = sp.m;
    let inv3m = 1.0 / f32(3u * m);
    for (var i = gid.x; i < sp.n_panels; i += sp.stride) {
        let pan = panel_at(i);
        let o = att * sp.n_panels + i;
        if dot(dir, pan.normal) <= -1e-6 {
            shadow_out[o] = RayShadowOut(NO_HIT, 0u, 0u, 0u);
            continue;
        }
        let t = tri_at(pan.tri);
        let e1 = t.v1 - t.v0;
        let e2 = t.v2 - t.v0;
        let off = pan.normal * sp.offset_normal + u * (-sp.offset);
        var lit = 0u;
        var s1 = 0u;
        var s2 = 0u;
        for (var a = 0u; a < m; a++) {
            for (var b = 0u; b < m - a; b++) {
                for (var k = 0u; k < 2u; k++) {
                    if k == 1u && a + b + 2u > m {
                        continue;
                    }
                    let n1 = 3u * a + 1u + k;
                    let n2 = 3u * b + 1u + k;
                    let q = t.v0 + (e1 * (f32(n1) * inv3m) + e2 * (f32(n2) * inv3m));
                    let r = ray_pre(q + off, dir);
                    if trace(r, sp.max_t, true).tri == NO_HIT {
                        lit += 1u;
                        s1 += n1;
                        s2 += n2;
                    }
                }
            }
        }
        shadow_out[o] = RayShadowOut(lit, s1, s2, 0u);
    }
}

// --- TPMC ------------------------------------------------------------------------------------

// Adds x to the 64-bit word pair at w (low word first), carrying into the high word.
fn add64(w: u32, x: u32) {
    let old = atomicAdd(&loads[w], x);
    if old + x < old {
        atomicAdd(&loads[w + 1u], 1u);
    }
}

// Records Δv on panel `id` (slot 0 only: --panel-out has one attitude).
fn record_load(id: u32, dv: vec3<f32>) {
    let base = id * 16u;
    for (var c = 0u; c < 3u; c++) {
        let q = u32(round(abs(dv[c]) * tp.loads_scale));
        add64(base + 4u * c + select(0u, 2u, dv[c] < 0.0), q);
    }
    atomicAdd(&loads[base + 12u], 1u);
}

fn meets_box(r: RayPre, lo: vec3<f32>, hi: vec3<f32>) -> bool {
    let ta = (lo - r.org) * r.inv;
    let tb = (hi - r.org) * r.inv;
    let mn = min(ta, tb);
    let mx = max(ta, tb);
    let t0 = max(max(max(0.0, mn.x), mn.y), mn.z);
    let t1 = min(min(mx.x, mx.y), mx.z);
    return t0 <= t1;
}

fn inflow_normal(x: f32, w1: f32, w2: f32, e: f32, r: ptr<function, Rng>) -> f32 {
    if x < -1.0 {
        loop {
            let z = -(log(uniform01(r)) + log(uniform01(r))) / (-2.0 * x);
            if uniform01(r) < exp(-z * z) {
                return z;
            }
        }
    }
    if x < 0.0 {
        loop {
            let z = sqrt(-log(uniform01(r)));
            if uniform01(r) < exp(2.0 * x * z) {
                return z;
            }
        }
    }
    loop {
        var w: f32;
        if uniform01(r) * (w1 + w2) < w1 {
            loop {
                let g = gauss_half_pair(r).x;
                if g > -x {
                    w = g;
                    break;
                }
            }
        } else if uniform01(r) * w2 < 0.5 {
            w = sqrt(-log(uniform01(r)));
        } else {
            w = -sqrt(-log(1.0 - uniform01(r) * (1.0 - e)));
        }
        let z = x + w;
        if z > 0.0 && uniform01(r) * (x + abs(w)) < z {
            return z;
        }
    }
    return 0.0;
}

struct Basis {
    t1: vec3<f32>,
    t2: vec3<f32>,
}

fn tangent_basis(n: vec3<f32>) -> Basis {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return Basis(vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        vec3<f32>(b, sign + n.y * n.y * a, -n.y));
}

fn diffuse(n: vec3<f32>, c: f32, r: ptr<function, Rng>) -> vec3<f32> {
    let vn = sqrt(-log(uniform01(r)));
    let g = gauss_half_pair(r);
    let tb = tangent_basis(n);
    return (n * vn + (tb.t1 * g.x + tb.t2 * g.y)) * c;
}

fn reflect_kernel(k: GpuScatter, v: vec3<f32>, n: vec3<f32>, first: bool,
    r: ptr<function, Rng>) -> vec3<f32> {
    if k.kind == SCATTER_MAXWELL {
        if k.p0 >= 1.0 || (k.p0 > 0.0 && uniform01(r) < k.p0) {
            return diffuse(n, k.p1, r);
        }
        return v - n * (2.0 * dot(v, n));
    }
    if k.kind == SCATTER_DIFFUSE_TR {
        var c = k.p4;
        if !(first || k.p0 >= 1.0) {
            c = sqrt((1.0 - k.p0) * k.p3 * k.p2 * k.p2 * dot(v, v) + k.p0 * k.p1) / k.p2;
        }
        return diffuse(n, c, r);
    }
    let alpha_n = k.p0;
    let sigma_t = k.p1;
    let c_wall = k.p2;
    let vn = -dot(v, n);
    let vt = v + n * vn;
    let b = length(vt);
    var t1: vec3<f32>;
    var t2: vec3<f32>;
    if b > 1e-30 {
        t1 = vt * (1.0 / b);
        t2 = cross(n, t1);
    } else {
        let tb = tangent_basis(n);
        t1 = tb.t1;
        t2 = tb.t2;
    }
    let a = vn / c_wall;
    let rr = sqrt(-alpha_n * log(uniform01(r)));
    let th = 2.0 * PI * uniform01(r);
    let q = sqrt(max(1.0 - alpha_n, 0.0)) * a;
    let vn_out = sqrt(rr * rr + q * q + 2.0 * rr * q * cos(th));
    let alpha_t = sigma_t * (2.0 - sigma_t);
    let r2 = sqrt(-alpha_t * log(uniform01(r)));
    let ph = 2.0 * PI * uniform01(r);
    let vt1 = (1.0 - sigma_t) * b / c_wall + r2 * cos(ph);
    let vt2 = r2 * sin(ph);
    return (n * vn_out + (t1 * vt1 + t2 * vt2)) * c_wall;
}

@compute @workgroup_size(64)
fn tpmc(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = gid.x;
    let slot = gid.y;
    if slot >= tp.n_attitudes {
        return;
    }
    let out_index = slot * (tp.per_batch * (tp.batch_end - tp.batch_first)) + g;
    let j = tp.batch_first + g / tp.per_batch;
    if j >= tp.batch_end {
        return;
    }
    var out = TpmcSums(vec3<f32>(0.0), 0u, vec3<f32>(0.0), 0u, 0u, 0u, 0u, 0u, 0u,
        array<u32, 3>(0u, 0u, 0u));
    let c = g % tp.per_batch;
    let first = batch_start[j];
    let count = batch_start[j + 1u] - first;
    let start = first + c * tp.chunk;
    let end = min(start + tp.chunk, batch_start[j + 1u]);
    let u = atts[slot].flow_dir;
    let stream = atts[slot].stream;
    let n_faces = atts[slot].n_faces;
    let n_boxes = atts[slot].n_boxes;
    let stratified = atts[slot].stratified != 0u;
    var srng = rng_new(vec2<u32>(tp.seed.x ^ 1u, tp.seed.y ^ 0x5bd1e995u), stream, first);
    let shift = uniform01(&srng);
    for (var i = start; i < end; i++) {
        var rng = rng_new(tp.seed, stream, i);
        out.particles += 1u;
        var pick: f32;
        if stratified {
            pick = (f32(i - first) + uniform01(&rng)) / f32(count);
        } else {
            pick = uniform01(&rng);
        }
        var f = 0u;
        while f + 1u < n_faces && pick >= atts[slot].face_a[f].x {
            f += 1u;
        }
        var below = 0.0;
        if f > 0u {
            below = atts[slot].face_a[f - 1u].x;
        }
        let fa = atts[slot].face_a[f];
        let fb = atts[slot].face_b[f];
        let b = u32(fb.y);
        let k = u32(fb.z);
        let at_hi = fb.w != 0.0;
        let lo = atts[slot].box_lo[b].xyz;
        let hi = atts[slot].box_hi[b].xyz;
        let k1 = (k + 1u) % 3u;
        let k2 = (k + 2u) % 3u;
        let n_in = select(1.0, -1.0, at_hi);
        var pos = vec3<f32>(0.0);
        pos[k] = select(lo[k], hi[k], at_hi);
        var along: f32;
        var across: f32;
        if stratified {
            along = clamp((pick - below) / (fa.x - below), 0.0, 1.0);
        } else {
            along = uniform01(&rng);
        }
        pos[k1] = lo[k1] + along * (hi[k1] - lo[k1]);
        if stratified {
            let x = f32(reverseBits(i - first) >> 8u) * (1.0 / 16777216.0) + shift;
            across = x - floor(x);
        } else {
            across = uniform01(&rng);
        }
        pos[k2] = lo[k2] + across * (hi[k2] - lo[k2]);
        let z = inflow_normal(fa.y, fa.z, fa.w, fb.x, &rng);
        let g2 = gauss_half_pair(&rng);
        var v = vec3<f32>(0.0);
        v[k] = n_in * z * tp.inv_s;
        v[k1] = u[k1] + g2.x * tp.inv_s;
        v[k2] = u[k2] + g2.y * tp.inv_s;
        if n_boxes > 1u {
            let r = ray_pre(pos, -v);
            var earlier = false;
            for (var cb = 0u; cb < n_boxes; cb++) {
                if cb != b && meets_box(r, atts[slot].box_lo[cb].xyz, atts[slot].box_hi[cb].xyz) {
                    earlier = true;
                    break;
                }
            }
            if earlier {
                continue;
            }
        }
        var hits = 0u;
        loop {
            let speed = length(v);
            let dir = v * (1.0 / speed);
            out.rays += 1u;
            let h = trace(ray_pre(pos, dir), tp.max_t, false);
            if h.tri == NO_HIT {
                break;
            }
            let hp = pos + dir * h.t;
            var id = tri_at(h.tri).panel;
            var n = panel_at(id).normal;
            if dot(v, n) > 0.0 {
                let tw = panel_at(id).twin;
                if tw != NO_HIT {
                    id = tw;
                    n = panel_at(id).normal;
                } else {
                    n = -n;
                    out.backside_hits += 1u;
                }
            }
            let vout = reflect_kernel(scatter[panel_at(id).material], v, n, hits == 0u, &rng);
            let dv = v - vout;
            if tp.loads_scale > 0.0 && slot == 0u {
                record_load(id, dv);
            }
            out.force = out.force + dv;
            out.moment = out.moment + cross(hp - tp.ref_point, dv);
            hits += 1u;
            out.hits += 1u;
            if hits >= tp.max_bounces {
                out.truncated += 1u;
                break;
            }
            v = vout;
            pos = hp + n * tp.eps;
        }
        if hits > 0u {
            out.hit_particles += 1u;
        }
        if hits > 1u {
            out.multi_hit_particles += 1u;
        }
    }
    sums[out_index] = out;
}
