// panel_forces.wgsl — per-panel GSI law, traction, and per-attitude force/moment sums.
//
// CPU twin: src/kernels/panel_forces.rs (same order of operations, f32).
// Structs: keep in sync with src/layout.rs (tests/shaders_valid.rs checks sizes and offsets).
//
// Laws (see src/layout.rs): thermal  c_p = A P_i + B h,  c_tau = C sin(delta) h
//                           hyperthermal (gamma > 0)  c_p = a g^2 + b g,  c_tau = c g sin(delta)
// Frames: everything in the body frame; centroids are relative to the moment reference point.
//
// Precision: the host sizes n_workgroups so that each invocation sums about 32 panels (at most
// 1024 workgroups), sequentially in f32; then two 256-way workgroup trees (here and in
// reduce_sums, which strides over at most 4 partials per invocation); chunks and attitudes are
// finished in f64 on the host. Error bound ~ (32 + 20) eps of the sum of |terms|.

struct ParamsUniform {
    n_panels: u32,
    n_attitudes: u32,
    n_workgroups: u32,
    flags: u32,
}

struct GpuPanel {
    normal: vec3<f32>,
    area: f32,
    centroid: vec3<f32>,
    material: u32,
}

struct GpuMaterial {
    kind: u32,
    s: f32,
    inv_sqrt_pi_s: f32,
    half_inv_s2: f32,
    a: f32,
    b: f32,
    c: f32,
    _pad: f32,
}

struct GpuAttitude {
    flow_dir: vec3<f32>,
    _pad: f32,
}

struct GpuLit {
    centroid: vec3<f32>,
    fraction: f32,
}

struct GpuSums {
    force: vec3<f32>,
    projected_area: f32,
    moment: vec3<f32>,
    _pad: f32,
}

struct GpuPanelOut {
    traction: vec3<f32>,
    cp: f32,
    ctau: f32,
    gamma: f32,
    _pad: vec2<f32>,
}

const WORKGROUP_SIZE: u32 = 256u;
const ATT_TILE: u32 = 8u;
const KIND_THERMAL: u32 = 0u;
const FLAG_LIT: u32 = 1u;
const FLAG_PANEL_OUT: u32 = 2u;

@group(0) @binding(0) var<uniform> params: ParamsUniform;
@group(0) @binding(1) var<storage, read> panels: array<GpuPanel>;
@group(0) @binding(2) var<storage, read> materials: array<GpuMaterial>;
@group(0) @binding(3) var<storage, read> attitudes: array<GpuAttitude>;
@group(0) @binding(4) var<storage, read> lit: array<GpuLit>;
@group(0) @binding(5) var<storage, read_write> partials: array<GpuSums>;
@group(0) @binding(6) var<storage, read_write> panel_out: array<GpuPanelOut>;
@group(0) @binding(7) var<storage, read_write> totals: array<GpuSums>;

var<workgroup> shared_f: array<vec4<f32>, WORKGROUP_SIZE>;
var<workgroup> shared_m: array<vec4<f32>, WORKGROUP_SIZE>;

// Z = 1 + erf(x) from e = exp(-x^2): Abramowitz & Stegun 7.1.26, absolute error <= 1.5e-7.
fn one_plus_erf(x: f32, e: f32) -> f32 {
    let t = 1.0 / (1.0 + 0.3275911 * abs(x));
    let tail = t * (0.2548296 + t * (-0.28449674 + t * (1.4214138 + t * (-1.453152 + t * 1.0614054)))) * e;
    return select(tail, 2.0 - tail, x >= 0.0);
}

fn panel_load(normal: vec3<f32>, u: vec3<f32>, m: GpuMaterial) -> GpuPanelOut {
    let g = clamp(-dot(u, normal), -1.0, 1.0);
    let t_raw = g * normal + u;
    let sd = sqrt(dot(t_raw, t_raw));
    var cp = 0.0;
    var shear_per_sd = 0.0;
    if m.kind == KIND_THERMAL {
        let x = m.s * g;
        let e = exp(-x * x);
        let z = one_plus_erf(x, e);
        let e_over = e * m.inv_sqrt_pi_s;
        let h = g * z + e_over;
        let p_i = g * e_over + (g * g + m.half_inv_s2) * z;
        cp = m.a * p_i + m.b * h;
        shear_per_sd = m.c * h;
    } else if g > 0.0 {
        cp = m.a * g * g + m.b * g;
        shear_per_sd = m.c * g;
    }
    var out: GpuPanelOut;
    out.traction = shear_per_sd * t_raw + (-cp) * normal;
    out.cp = cp;
    out.ctau = shear_per_sd * sd;
    out.gamma = g;
    out._pad = vec2<f32>(0.0);
    return out;
}

fn tree_reduce(lid: u32) {
    for (var stride = WORKGROUP_SIZE / 2u; stride > 0u; stride = stride / 2u) {
        workgroupBarrier();
        if lid < stride {
            shared_f[lid] = shared_f[lid] + shared_f[lid + stride];
            shared_m[lid] = shared_m[lid] + shared_m[lid + stride];
        }
    }
}

// The workgroup's reduced sums (after tree_reduce), as a GpuSums.
fn reduced_sums() -> GpuSums {
    var s: GpuSums;
    s.force = shared_f[0].xyz;
    s.projected_area = shared_f[0].w;
    s.moment = shared_m[0].xyz;
    s._pad = 0.0;
    return s;
}

// Dispatch (n_workgroups, ceil(n_attitudes / ATT_TILE), 1). Each invocation loads a panel and
// its material once and evaluates ATT_TILE attitudes (loads dominate on software rasterisers,
// and the reuse saves bandwidth on real GPUs).
@compute @workgroup_size(256)
fn panel_forces(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let att0 = wid.y * ATT_TILE;
    let n_here = min(ATT_TILE, params.n_attitudes - att0);
    let n = params.n_panels;
    var u: array<vec3<f32>, ATT_TILE>;
    for (var k = 0u; k < ATT_TILE; k = k + 1u) {
        u[k] = attitudes[min(att0 + k, params.n_attitudes - 1u)].flow_dir;
    }
    var acc_f: array<vec4<f32>, ATT_TILE>;
    var acc_m: array<vec4<f32>, ATT_TILE>;
    for (var i = wid.x * WORKGROUP_SIZE + lid; i < n; i = i + WORKGROUP_SIZE * params.n_workgroups) {
        let p = panels[i];
        let mat = materials[p.material];
        for (var k = 0u; k < ATT_TILE; k = k + 1u) {
            if k >= n_here {
                break;
            }
            let att = att0 + k;
            var frac = 1.0;
            var arm = p.centroid;
            if (params.flags & FLAG_LIT) != 0u {
                let l = lit[att * n + i];
                frac = l.fraction;
                arm = l.centroid;
            }
            let out = panel_load(p.normal, u[k], mat);
            if (params.flags & FLAG_PANEL_OUT) != 0u {
                panel_out[att * n + i] = out;
            }
            let w = frac * p.area;
            let f = w * out.traction;
            acc_f[k] = acc_f[k] + vec4<f32>(f, w * max(out.gamma, 0.0));
            acc_m[k] = acc_m[k] + vec4<f32>(cross(arm, f), 0.0);
        }
    }
    for (var k = 0u; k < n_here; k = k + 1u) {
        shared_f[lid] = acc_f[k];
        shared_m[lid] = acc_m[k];
        tree_reduce(lid);
        if lid == 0u {
            partials[(att0 + k) * params.n_workgroups + wid.x] = reduced_sums();
        }
        workgroupBarrier();
    }
}

// Dispatch (n_attitudes, 1, 1): one workgroup per attitude.
@compute @workgroup_size(256)
fn reduce_sums(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let att = wid.x;
    var acc_f = vec4<f32>(0.0);
    var acc_m = vec4<f32>(0.0);
    for (var k = lid; k < params.n_workgroups; k = k + WORKGROUP_SIZE) {
        let p = partials[att * params.n_workgroups + k];
        acc_f = acc_f + vec4<f32>(p.force, p.projected_area);
        acc_m = acc_m + vec4<f32>(p.moment, 0.0);
    }
    shared_f[lid] = acc_f;
    shared_m[lid] = acc_m;
    tree_reduce(lid);
    if lid == 0u {
        totals[att] = reduced_sums();
    }
}
