//! Twin of `shaders/panel_forces.wgsl`: per-panel GSI law, traction, force/moment sums, and the
//! workgroup tree reductions, in f32 and in the shader's order of operations.

use crate::layout::*;

/// `Z = 1 + erf(x)` in f32 from `E = exp(−x²)`, by Abramowitz & Stegun 7.1.26:
/// `erfc(|x|) = (a₁t + a₂t² + a₃t³ + a₄t⁴ + a₅t⁵) E`, `t = 1/(1 + p|x|)`, absolute error
/// ≤ 1.5e-7. Sharing `E` with the flux terms saves one `exp` per panel. Same constants as the
/// shader.
#[inline]
pub fn one_plus_erf_f32(x: f32, e: f32) -> f32 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let tail = t
        * (0.254_829_6
            + t * (-0.284_496_74 + t * (1.421_413_8 + t * (-1.453_152 + t * 1.061_405_4))))
        * e;
    if x >= 0.0 {
        2.0 - tail
    } else {
        tail
    }
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn axpy(k: f32, a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [k * a[0] + b[0], k * a[1] + b[1], k * a[2] + b[2]]
}
fn scale(k: f32, a: [f32; 3]) -> [f32; 3] {
    [k * a[0], k * a[1], k * a[2]]
}

/// The panel law and traction of one panel (the shader's `panel_load`).
#[inline]
pub fn panel_load(normal: [f32; 3], u: [f32; 3], m: &GpuMaterial) -> GpuPanelOut {
    let g = (-dot(u, normal)).clamp(-1.0, 1.0);
    // t_raw = u − (u·n) n has length sin δ: c_τ t = (c_τ / sin δ) t_raw, no division needed.
    let t_raw = axpy(g, normal, u);
    let sd = dot(t_raw, t_raw).sqrt();
    let (cp, shear_per_sd) = if m.kind == KIND_THERMAL {
        let x = m.s * g;
        let e = (-x * x).exp();
        let z = one_plus_erf_f32(x, e);
        let e_over = e * m.inv_sqrt_pi_s;
        let h = g * z + e_over;
        let p_i = g * e_over + (g * g + m.half_inv_s2) * z;
        (m.a * p_i + m.b * h, m.c * h)
    } else if g > 0.0 {
        (m.a * g * g + m.b * g, m.c * g)
    } else {
        (0.0, 0.0)
    };
    let traction = axpy(shear_per_sd, t_raw, scale(-cp, normal));
    GpuPanelOut {
        traction,
        cp,
        ctau: shear_per_sd * sd,
        gamma: g,
        _pad: [0.0; 2],
    }
}

/// Twin of entry point `panel_forces`: one workgroup per `(wg_x, tile)` of
/// `n_workgroups × ⌈n_attitudes / ATT_TILE⌉`; each invocation `lid` visits panels
/// `wg_x·256 + lid + k·256·n_workgroups`, evaluating the tile's attitudes for each and summing
/// per attitude sequentially; then the workgroup reduces each attitude by halving strides.
/// Writes `partials[attitude · n_workgroups + wg_x]` and, with `FLAG_PANEL_OUT`, `panel_out`.
pub fn panel_forces(
    params: &ParamsUniform,
    panels: &[GpuPanel],
    materials: &[GpuMaterial],
    attitudes: &[GpuAttitude],
    lit: &[GpuLit],
    partials: &mut [GpuSums],
    panel_out: &mut [GpuPanelOut],
) {
    let wg = WORKGROUP_SIZE as usize;
    let tile = ATT_TILE as usize;
    let n_wg = params.n_workgroups as usize;
    let n = params.n_panels as usize;
    let n_att = params.n_attitudes as usize;
    let mut shared = vec![GpuSums::default(); wg];
    for att0 in (0..n_att).step_by(tile) {
        let n_here = tile.min(n_att - att0);
        for wg_x in 0..n_wg {
            let mut acc = vec![[GpuSums::default(); ATT_TILE as usize]; wg];
            for lid in 0..wg {
                let mut i = wg_x * wg + lid;
                while i < n {
                    let p = &panels[i];
                    let mat = &materials[p.material as usize];
                    for k in 0..n_here {
                        let att = att0 + k;
                        let (frac, arm) = if params.flags & FLAG_LIT != 0 {
                            let l = &lit[att * n + i];
                            (l.fraction, l.centroid)
                        } else {
                            (1.0, p.centroid)
                        };
                        let out = panel_load(p.normal, attitudes[att].flow_dir, mat);
                        if params.flags & FLAG_PANEL_OUT != 0 {
                            panel_out[att * n + i] = out;
                        }
                        let w = frac * p.area;
                        let f = scale(w, out.traction);
                        let m = cross(arm, f);
                        acc[lid][k] = acc[lid][k].add(&GpuSums {
                            force: f,
                            projected_area: w * out.gamma.max(0.0),
                            moment: m,
                            _pad: 0.0,
                        });
                    }
                    i += wg * n_wg;
                }
            }
            for k in 0..n_here {
                for lid in 0..wg {
                    shared[lid] = acc[lid][k];
                }
                tree(&mut shared);
                partials[(att0 + k) * n_wg + wg_x] = shared[0];
            }
        }
    }
}

/// Twin of entry point `reduce_sums`: one workgroup per attitude; invocation `lid` sums partials
/// `lid, lid + 256, …` sequentially, then the workgroup tree. Writes `totals[attitude]`.
pub fn reduce_sums(params: &ParamsUniform, partials: &[GpuSums], totals: &mut [GpuSums]) {
    let wg = WORKGROUP_SIZE as usize;
    let n_wg = params.n_workgroups as usize;
    let mut shared = vec![GpuSums::default(); wg];
    for att in 0..params.n_attitudes as usize {
        for lid in 0..wg {
            let mut acc = GpuSums::default();
            let mut k = lid;
            while k < n_wg {
                acc = acc.add(&partials[att * n_wg + k]);
                k += wg;
            }
            shared[lid] = acc;
        }
        tree(&mut shared);
        totals[att] = shared[0];
    }
}

/// The shader's workgroup reduction: `stride = 128, 64, …, 1`, `s[i] += s[i + stride]`.
fn tree(shared: &mut [GpuSums]) {
    let mut stride = shared.len() / 2;
    while stride > 0 {
        for i in 0..stride {
            shared[i] = shared[i].add(&shared[i + stride]);
        }
        stride /= 2;
    }
}

/// Workgroups along x for `n_panels` panels: about [`PANELS_PER_INVOCATION`] panels per
/// invocation, at most [`MAX_WORKGROUPS_PER_ATTITUDE`].
pub fn workgroups_for(n_panels: u32) -> u32 {
    n_panels
        .div_ceil(WORKGROUP_SIZE * PANELS_PER_INVOCATION)
        .clamp(1, MAX_WORKGROUPS_PER_ATTITUDE)
}
