//! CPU twin of `shaders/raytrace.wgsl`: BVH traversal with a watertight ray–triangle test,
//! the ray-cast shadow kernel `ray_shadow` and the TPMC particle kernel `tpmc`, in f32, with
//! the same structs ([`crate::layout`]) and order of operations as the shader.
//!
//! **Watertight test** (Woop, Benthin & Wald 2013, JCGT 2(1)): the triangle is moved to the ray
//! origin and sheared so the ray becomes the +z axis; the 2-D edge functions `U, V, W` of the
//! sheared corners decide the hit. A corner shared by two triangles is sheared by the same
//! operations on the same f32 values, so it lands on the same point, and each edge function is
//! evaluated with its endpoints in a fixed (lexicographic) order and negated as needed, so the
//! two triangles of a shared edge see exactly opposite values even where a compiler fuses a
//! multiply-add. Zero counts as inside, so a ray through an edge or a vertex hits at least one
//! triangle: none passes between them. (The paper's f64 recomputation of zero edge values is
//! not needed for that: an inclusive zero can only add a hit.)
//!
//! **Traversal**: depth-first with a stack of [`BVH_STACK`] entries, nearer child first by the
//! ray's sign on the split axis; slab test on node boxes that the host widened by a few ulps.
//! Direction components below `1e-20` in magnitude are replaced by `±1e-20` before inversion,
//! so no `inf` or NaN enters the slab arithmetic.
//!
//! **RNG**: Philox4x32-10 (Salmon et al. 2011, "Parallel random numbers: as easy as 1, 2, 3"),
//! key = seed, counter = (particle, stream, draw, 0x6d66): a particle's numbers do not depend on
//! which invocation or thread traces it. Uniforms are `(x >> 9 + ½)·2⁻²³`, strictly inside (0, 1).

use crate::layout::*;
use std::f32::consts::PI;

/// The Philox4x32 multipliers and Weyl increments (Salmon et al. 2011).
const PHILOX_M: [u32; 2] = [0xD251_1F53, 0xCD9E_8D57];
const PHILOX_W: [u32; 2] = [0x9E37_79B9, 0xBB67_AE85];

/// High 32 bits of a 32 × 32-bit product, by 16-bit halves (as the shader, which has no
/// 64-bit integers).
#[inline]
pub fn mul_hi(a: u32, b: u32) -> u32 {
    let (al, ah) = (a & 0xffff, a >> 16);
    let (bl, bh) = (b & 0xffff, b >> 16);
    let ll = al * bl;
    let hl = ah * bl;
    let lh = al * bh;
    let hh = ah * bh;
    let cross = (ll >> 16) + (hl & 0xffff) + lh;
    hh + (hl >> 16) + (cross >> 16)
}

/// Philox4x32 with 10 rounds.
pub fn philox(ctr: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    let (mut c, mut k) = (ctr, key);
    for _ in 0..10 {
        let hi0 = mul_hi(PHILOX_M[0], c[0]);
        let lo0 = PHILOX_M[0].wrapping_mul(c[0]);
        let hi1 = mul_hi(PHILOX_M[1], c[2]);
        let lo1 = PHILOX_M[1].wrapping_mul(c[2]);
        c = [hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0];
        k = [
            k[0].wrapping_add(PHILOX_W[0]),
            k[1].wrapping_add(PHILOX_W[1]),
        ];
    }
    c
}

/// A particle's random stream (the shader's `Rng`).
#[derive(Clone, Debug)]
pub struct Rng {
    key: [u32; 2],
    ctr: [u32; 4],
    buf: [u32; 4],
    used: u32,
}

impl Rng {
    /// Stream of `particle` in `stream` for `seed`.
    pub fn new(seed: [u32; 2], stream: u32, particle: u32) -> Self {
        Self {
            key: seed,
            ctr: [particle, stream, 0, 0x6d66],
            buf: [0; 4],
            used: 4,
        }
    }
    /// Next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        if self.used == 4 {
            self.buf = philox(self.ctr, self.key);
            self.ctr[2] = self.ctr[2].wrapping_add(1);
            self.used = 0;
        }
        let x = self.buf[self.used as usize];
        self.used += 1;
        x
    }
    /// Uniform strictly inside (0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f32 {
        ((self.next_u32() >> 9) as f32 + 0.5) * (1.0 / 8_388_608.0)
    }
    /// Two normal deviates of variance ½ (Box–Muller).
    #[inline]
    pub fn gauss_half_pair(&mut self) -> [f32; 2] {
        let r = (-self.uniform().ln()).sqrt();
        let th = 2.0 * PI * self.uniform();
        [r * th.cos(), r * th.sin()]
    }
}

// --- small vector helpers, written out as in WGSL -------------------------------------------

type V3 = [f32; 3];

#[inline]
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
fn scale(a: V3, s: f32) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline]
fn dot(a: V3, b: V3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
fn length(a: V3) -> f32 {
    dot(a, a).sqrt()
}

/// A ray with its shear constants (the shader's `RayPre`).
#[derive(Clone, Copy, Debug)]
pub struct RayPre {
    /// Origin, BVH frame \[m\].
    pub org: V3,
    /// Direction (unit).
    pub dir: V3,
    /// Safe inverse direction for the slab test.
    pub inv: V3,
    /// Axis permutation `kx, ky, kz`.
    pub k: [usize; 3],
    /// Shear `(Sx, Sy, Sz)`.
    pub s: V3,
}

/// Shear constants of a ray.
pub fn ray_pre(org: V3, dir: V3) -> RayPre {
    let ad = [dir[0].abs(), dir[1].abs(), dir[2].abs()];
    let kz = if ad[0] >= ad[1] && ad[0] >= ad[2] {
        0
    } else if ad[1] >= ad[2] {
        1
    } else {
        2
    };
    let mut kx = (kz + 1) % 3;
    let mut ky = (kx + 1) % 3;
    if dir[kz] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    let mut inv = [0.0; 3];
    for i in 0..3 {
        let d = if ad[i] < 1e-20 {
            if dir[i] < 0.0 {
                -1e-20
            } else {
                1e-20
            }
        } else {
            dir[i]
        };
        inv[i] = 1.0 / d;
    }
    RayPre {
        org,
        dir,
        inv,
        k: [kx, ky, kz],
        s: [dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]],
    }
}

/// Lexicographic `a < b`.
#[inline]
fn lex_less(a: V3, b: V3) -> bool {
    a[0] < b[0] || (a[0] == b[0] && (a[1] < b[1] || (a[1] == b[1] && a[2] < b[2])))
}

/// 2-D edge function `p.x q.y − p.y q.x` of sheared corners, endpoints in canonical order of
/// their unsheared positions `pw, qw` (exactly antisymmetric in `(p, q)`).
#[inline]
fn edge_canonical(p: [f32; 2], q: [f32; 2], pw: V3, qw: V3) -> f32 {
    if lex_less(pw, qw) {
        p[0] * q[1] - p[1] * q[0]
    } else {
        -(q[0] * p[1] - q[1] * p[0])
    }
}

/// Watertight ray–triangle test: the distance `t ∈ (0, t_max)` of the hit, if any.
pub fn intersect(r: &RayPre, t: &GpuTri, t_max: f32) -> Option<f32> {
    let [kx, ky, kz] = r.k;
    let a = sub(t.v0, r.org);
    let b = sub(t.v1, r.org);
    let c = sub(t.v2, r.org);
    let a2 = [a[kx] - r.s[0] * a[kz], a[ky] - r.s[1] * a[kz]];
    let b2 = [b[kx] - r.s[0] * b[kz], b[ky] - r.s[1] * b[kz]];
    let c2 = [c[kx] - r.s[0] * c[kz], c[ky] - r.s[1] * c[kz]];
    let u = edge_canonical(c2, b2, t.v2, t.v1);
    let v = edge_canonical(a2, c2, t.v0, t.v2);
    let w = edge_canonical(b2, a2, t.v1, t.v0);
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let mut det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let az = r.s[2] * a[kz];
    let bz = r.s[2] * b[kz];
    let cz = r.s[2] * c[kz];
    let mut tt = u * az + v * bz + w * cz;
    if det < 0.0 {
        tt = -tt;
        det = -det;
    }
    if tt <= 0.0 || tt >= t_max * det {
        return None;
    }
    Some(tt / det)
}

/// Slab test: whether the ray meets the node's box before `t_max`. The far distance is scaled
/// by `1 + 2.4e-6` (Ize 2013's `1 + 2γ₃` bound with a margin for fused multiply-adds), so
/// rounding can only over-report a box: a ray through a box's edge or corner is never lost.
#[inline]
fn hits_box(r: &RayPre, n: &GpuBvhNode, t_max: f32) -> bool {
    let mut t0 = 0.0f32;
    let mut t1 = f32::MAX;
    for i in 0..3 {
        let ta = (n.lo[i] - r.org[i]) * r.inv[i];
        let tb = (n.hi[i] - r.org[i]) * r.inv[i];
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
    }
    t0 <= t1 * SLAB_SLACK && t0 <= t_max
}

/// Relative slack of the slab test's far distance.
pub const SLAB_SLACK: f32 = 1.000_002_4;

/// Closest hit before `t_max`: `(triangle index in BVH order, t)`; with `any`, the first hit
/// found (shadow rays).
pub fn trace(
    nodes: &[GpuBvhNode],
    tris: &[GpuTri],
    r: &RayPre,
    t_max: f32,
    any: bool,
) -> Option<(u32, f32)> {
    let mut stack = [0u32; BVH_STACK];
    let mut sp = 1usize;
    let mut best_t = t_max;
    let mut best = u32::MAX;
    while sp > 0 {
        sp -= 1;
        let ni = stack[sp];
        let node = &nodes[ni as usize];
        if !hits_box(r, node, best_t) {
            continue;
        }
        let count = node.b >> 2;
        if count > 0 {
            for k in node.a..node.a + count {
                if let Some(t) = intersect(r, &tris[k as usize], best_t) {
                    best_t = t;
                    best = k;
                    if any {
                        return Some((best, best_t));
                    }
                }
            }
        } else {
            let left = ni + 1;
            let right = node.a;
            let axis = (node.b & 3) as usize;
            // Push the far child first so the near one is popped next.
            if r.dir[axis] > 0.0 {
                stack[sp] = right;
                stack[sp + 1] = left;
            } else {
                stack[sp] = left;
                stack[sp + 1] = right;
            }
            sp += 2;
        }
    }
    (best != u32::MAX).then_some((best, best_t))
}

/// `cast_rays`, invocation `i`: the closest (or any) hit of ray `i`.
pub fn cast_ray(nodes: &[GpuBvhNode], tris: &[GpuTri], q: &GpuRay) -> GpuHit {
    let r = ray_pre(q.org, q.dir);
    match trace(nodes, tris, &r, q.t_max, q.any != 0) {
        Some((tri, t)) => GpuHit { tri, t },
        None => GpuHit {
            tri: u32::MAX,
            t: q.t_max,
        },
    }
}

/// `ray_shadow` for panel `i` (the body of the shader's grid-stride loop over panels; the
/// loop itself is the dispatch): traces the panel's `m²` stratified samples
/// upstream (`−u`) and returns the lit count and barycentric numerator sums. A panel facing away
/// in f32 (`−u·n ≤ −1e-6`) is marked `u32::MAX` and not traced; the host applies its own f64
/// back-face rule, so the two never disagree on which panels count.
pub fn shadow_panel(
    p: &RayShadowParams,
    flow_dir: [f32; 4],
    nodes: &[GpuBvhNode],
    tris: &[GpuTri],
    panels: &[GpuRayPanel],
    i: u32,
) -> RayShadowOut {
    let u = [flow_dir[0], flow_dir[1], flow_dir[2]];
    let dir = [-u[0], -u[1], -u[2]];
    let m = p.m;
    let inv3m = 1.0 / (3 * m) as f32;
    let pan = &panels[i as usize];
    if dot(dir, pan.normal) <= -1e-6 {
        return RayShadowOut {
            lit: u32::MAX,
            sum1: 0,
            sum2: 0,
            _pad: 0,
        };
    }
    let t = &tris[pan.tri as usize];
    let e1 = sub(t.v1, t.v0);
    let e2 = sub(t.v2, t.v0);
    let off = add(scale(pan.normal, p.offset_normal), scale(u, -p.offset));
    let (mut lit, mut s1, mut s2) = (0u32, 0u32, 0u32);
    for a in 0..m {
        for b in 0..m - a {
            for k in 0..2u32 {
                // The lower (k = 0) and upper (k = 1) triangle of cell (a, b).
                if k == 1 && a + b + 2 > m {
                    continue;
                }
                let n1 = 3 * a + 1 + k;
                let n2 = 3 * b + 1 + k;
                let q = add(
                    t.v0,
                    add(scale(e1, n1 as f32 * inv3m), scale(e2, n2 as f32 * inv3m)),
                );
                let r = ray_pre(add(q, off), dir);
                if trace(nodes, tris, &r, p.max_t, true).is_none() {
                    lit += 1;
                    s1 += n1;
                    s2 += n2;
                }
            }
        }
    }
    RayShadowOut {
        lit,
        sum1: s1,
        sum2: s2,
        _pad: 0,
    }
}

// --- TPMC ------------------------------------------------------------------------------------

/// The base-2 radical inverse of `j` in \[0, 1), to 24 bits.
#[inline]
pub fn van_der_corput(j: u32) -> f32 {
    (j.reverse_bits() >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Whether the half-line from `r.org` along `r.dir` (`t ≥ 0`) meets the box `[lo, hi]`.
#[inline]
fn meets_box(r: &RayPre, lo: [f32; 4], hi: [f32; 4]) -> bool {
    let mut t0 = 0.0f32;
    let mut t1 = f32::MAX;
    for i in 0..3 {
        let ta = (lo[i] - r.org[i]) * r.inv[i];
        let tb = (hi[i] - r.org[i]) * r.inv[i];
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
    }
    t0 <= t1
}

/// `record_load`: adds `Δv` on panel `id` to the fixed-point load words (64-bit halves as the
/// shader's `add64`, here whole `u64`s: the integer sums are the same in any order).
pub fn record_load(loads: &[std::sync::atomic::AtomicU64], scale: f32, id: u32, dv: V3) {
    use std::sync::atomic::Ordering::Relaxed;
    let base = id as usize * 7;
    for c in 0..3 {
        let q = (dv[c].abs() * scale).round() as u32;
        loads[base + 2 * c + usize::from(dv[c] < 0.0)].fetch_add(u64::from(q), Relaxed);
    }
    loads[base + 6].fetch_add(1, Relaxed);
}

/// Flux-weighted inflow normal speed ratio (twin of `tpmc::sample::inflow_normal`, f32, with the
/// face's precomputed mixture weights).
pub fn inflow_normal(x: f32, w1: f32, w2: f32, e: f32, rng: &mut Rng) -> f32 {
    if x < -1.0 {
        loop {
            let z = -(rng.uniform().ln() + rng.uniform().ln()) / (-2.0 * x);
            if rng.uniform() < (-z * z).exp() {
                return z;
            }
        }
    }
    if x < 0.0 {
        loop {
            let z = (-rng.uniform().ln()).sqrt();
            if rng.uniform() < (2.0 * x * z).exp() {
                return z;
            }
        }
    }
    loop {
        let w = if rng.uniform() * (w1 + w2) < w1 {
            loop {
                let g = rng.gauss_half_pair()[0];
                if g > -x {
                    break g;
                }
            }
        } else if rng.uniform() * w2 < 0.5 {
            (-rng.uniform().ln()).sqrt()
        } else {
            -(-(1.0 - rng.uniform() * (1.0 - e)).ln()).sqrt()
        };
        let z = x + w;
        if z > 0.0 && rng.uniform() * (x + w.abs()) < z {
            return z;
        }
    }
}

/// Orthonormal `(t1, t2)` with `(t1, t2, n)` right-handed (Duff et al. 2017).
pub fn tangent_basis(n: V3) -> (V3, V3) {
    let sign = if n[2] >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n[2]);
    let b = n[0] * n[1] * a;
    (
        [1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]],
        [b, sign + n[1] * n[1] * a, -n[1]],
    )
}

fn diffuse(n: V3, c: f32, rng: &mut Rng) -> V3 {
    let vn = (-rng.uniform().ln()).sqrt();
    let g = rng.gauss_half_pair();
    let (t1, t2) = tangent_basis(n);
    scale(add(scale(n, vn), add(scale(t1, g[0]), scale(t2, g[1]))), c)
}

/// The velocity after a hit (twin of [`crate::tpmc::Kernel::reflect`]).
pub fn reflect(k: &GpuScatter, v: V3, n: V3, first: bool, rng: &mut Rng) -> V3 {
    if k.kind == SCATTER_MAXWELL {
        if k.p0 >= 1.0 || (k.p0 > 0.0 && rng.uniform() < k.p0) {
            return diffuse(n, k.p1, rng);
        }
        return sub(v, scale(n, 2.0 * dot(v, n)));
    }
    if k.kind == SCATTER_DIFFUSE_TR {
        let c = if first || k.p0 >= 1.0 {
            k.p4
        } else {
            ((1.0 - k.p0) * k.p3 * k.p2 * k.p2 * dot(v, v) + k.p0 * k.p1).sqrt() / k.p2
        };
        return diffuse(n, c, rng);
    }
    // CLL.
    let (alpha_n, sigma_t, c_wall) = (k.p0, k.p1, k.p2);
    let vn = -dot(v, n);
    let vt = add(v, scale(n, vn));
    let b = length(vt);
    let (t1, t2) = if b > 1e-30 {
        let t1 = scale(vt, 1.0 / b);
        (t1, cross(n, t1))
    } else {
        tangent_basis(n)
    };
    let a = vn / c_wall;
    let r = (-alpha_n * rng.uniform().ln()).sqrt();
    let th = 2.0 * PI * rng.uniform();
    let q = (1.0 - alpha_n).max(0.0).sqrt() * a;
    let vn_out = (r * r + q * q + 2.0 * r * q * th.cos()).sqrt();
    let alpha_t = sigma_t * (2.0 - sigma_t);
    let r = (-alpha_t * rng.uniform().ln()).sqrt();
    let ph = 2.0 * PI * rng.uniform();
    let vt1 = (1.0 - sigma_t) * b / c_wall + r * ph.cos();
    let vt2 = r * ph.sin();
    scale(
        add(scale(n, vn_out), add(scale(t1, vt1), scale(t2, vt2))),
        c_wall,
    )
}

/// `tpmc`, invocation `g` of attitude slot `slot` (with `loads`, slot 0 records per-panel
/// loads as 7 words per panel: ±x, ±y, ±z, hits): traces the particles
/// `batch_start[j] + c·chunk ..` (at most `chunk`, within batch
/// `j = batch_first + g / per_batch < batch_end`, `c = g % per_batch`) and returns their sums.
#[expect(clippy::too_many_arguments, reason = "the shader's bindings")]
pub fn tpmc(
    p: &TpmcParams,
    atts: &[TpmcAttitude],
    batch_start: &[u32],
    nodes: &[GpuBvhNode],
    tris: &[GpuTri],
    panels: &[GpuRayPanel],
    scatter: &[GpuScatter],
    loads: Option<&[std::sync::atomic::AtomicU64]>,
    g: u32,
    slot: u32,
) -> TpmcSums {
    let mut out = TpmcSums::default();
    let j = p.batch_first + g / p.per_batch;
    if j >= p.batch_end {
        return out;
    }
    let c = g % p.per_batch;
    let first = batch_start[j as usize];
    let count = batch_start[j as usize + 1] - first;
    let start = first + c * p.chunk;
    let end = (start + p.chunk).min(batch_start[j as usize + 1]);
    let at = &atts[slot as usize];
    let u = at.flow_dir;
    let stratified = at.stratified != 0;
    // The batch's shift of the second face axis (its own stream, keyed by the batch's start).
    let shift = Rng::new([p.seed[0] ^ 1, p.seed[1] ^ 0x5bd1_e995], at.stream, first).uniform();
    let mut i = start;
    while i < end {
        let mut rng = Rng::new(p.seed, at.stream, i);
        out.particles += 1;
        // Face by flux (stratified over the batch for `Tight`, as on the CPU path).
        let pick = if stratified {
            ((i - first) as f32 + rng.uniform()) / count as f32
        } else {
            rng.uniform()
        };
        let mut f = 0usize;
        while f + 1 < at.n_faces as usize && pick >= at.face_a[f][0] {
            f += 1;
        }
        let below = if f == 0 { 0.0 } else { at.face_a[f - 1][0] };
        let (fa, fb) = (at.face_a[f], at.face_b[f]);
        let b = fb[1] as usize;
        let k = fb[2] as usize;
        let at_hi = fb[3] != 0.0;
        let (lo, hi) = (at.box_lo[b], at.box_hi[b]);
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        let n_in = if at_hi { -1.0 } else { 1.0 };
        let mut pos = [0.0f32; 3];
        pos[k] = if at_hi { hi[k] } else { lo[k] };
        let along = if stratified {
            ((pick - below) / (fa[0] - below)).clamp(0.0, 1.0)
        } else {
            rng.uniform()
        };
        pos[k1] = lo[k1] + along * (hi[k1] - lo[k1]);
        let across = if stratified {
            let x = van_der_corput(i - first) + shift;
            x - x.floor()
        } else {
            rng.uniform()
        };
        pos[k2] = lo[k2] + across * (hi[k2] - lo[k2]);
        let z = inflow_normal(fa[1], fa[2], fa[3], fb[0], &mut rng);
        let g2 = rng.gauss_half_pair();
        let mut v = [0.0f32; 3];
        v[k] = n_in * z * p.inv_s;
        v[k1] = u[k1] + g2[0] * p.inv_s;
        v[k2] = u[k2] + g2[1] * p.inv_s;
        // A molecule whose straight past crosses another box entered there first: it counts as
        // a particle that brings nothing (see `tpmc::Tpmc::inflow`).
        if at.n_boxes > 1 {
            let r = ray_pre(pos, [-v[0], -v[1], -v[2]]);
            let mut earlier = false;
            for cb in 0..at.n_boxes as usize {
                if cb != b && meets_box(&r, at.box_lo[cb], at.box_hi[cb]) {
                    earlier = true;
                    break;
                }
            }
            if earlier {
                i += 1;
                continue;
            }
        }
        let mut hits = 0u32;
        loop {
            let speed = length(v);
            let dir = scale(v, 1.0 / speed);
            out.rays += 1;
            let r = ray_pre(pos, dir);
            let Some((tri, t)) = trace(nodes, tris, &r, p.max_t, false) else {
                break;
            };
            let hp = add(pos, scale(dir, t));
            let mut id = tris[tri as usize].panel;
            let mut n = panels[id as usize].normal;
            if dot(v, n) > 0.0 {
                let tw = panels[id as usize].twin;
                if tw != u32::MAX {
                    id = tw;
                    n = panels[id as usize].normal;
                } else {
                    n = scale(n, -1.0);
                    out.backside_hits += 1;
                }
            }
            let kern = &scatter[panels[id as usize].material as usize];
            let vout = reflect(kern, v, n, hits == 0, &mut rng);
            let dv = sub(v, vout);
            if let (Some(l), 0) = (loads, slot) {
                if p.loads_scale > 0.0 {
                    record_load(l, p.loads_scale, id, dv);
                }
            }
            out.force = add(out.force, dv);
            out.moment = add(out.moment, cross(sub(hp, p.ref_point), dv));
            hits += 1;
            out.hits += 1;
            if hits >= p.max_bounces {
                out.truncated += 1;
                break;
            }
            v = vout;
            pos = add(hp, scale(n, p.eps));
        }
        if hits > 0 {
            out.hit_particles += 1;
        }
        if hits > 1 {
            out.multi_hit_particles += 1;
        }
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Philox4x32-10 known-answer vectors of Random123 (kat_vectors).
    #[test]
    fn philox_known_answers() {
        assert_eq!(
            philox([0; 4], [0; 2]),
            [0x6627_e8d5, 0xe169_c58d, 0xbc57_ac4c, 0x9b00_dbd8]
        );
        assert_eq!(
            philox([u32::MAX; 4], [u32::MAX; 2]),
            [0x408f_276d, 0x41c8_3b0e, 0xa20b_c7c6, 0x6d54_51fd]
        );
        assert_eq!(
            philox(
                [0x243f_6a88, 0x85a3_08d3, 0x1319_8a2e, 0x0370_7344],
                [0xa409_3822, 0x299f_31d0]
            ),
            [0xd16c_fe09, 0x94fd_cceb, 0x5001_e420, 0x2412_6ea1]
        );
    }

    /// `mul_hi` against 64-bit arithmetic, including the extremes.
    #[test]
    fn mul_hi_matches_u64() {
        let mut x = 0x1234_5678u32;
        for _ in 0..100_000 {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let y = x.rotate_left(13) ^ 0x9e37_79b9;
            assert_eq!(mul_hi(x, y), ((x as u64 * y as u64) >> 32) as u32);
        }
        assert_eq!(mul_hi(u32::MAX, u32::MAX), 0xffff_fffe);
    }

    /// Uniforms stay strictly inside (0, 1) at the extreme inputs.
    #[test]
    fn uniform_range() {
        let lo = ((0u32 >> 9) as f32 + 0.5) * (1.0 / 8_388_608.0);
        let hi = ((u32::MAX >> 9) as f32 + 0.5) * (1.0 / 8_388_608.0);
        assert!(lo > 0.0 && hi < 1.0, "{lo} {hi}");
    }
}
