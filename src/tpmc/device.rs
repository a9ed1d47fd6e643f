//! TPMC on the WGSL ray engine: the materials' scatter parameters and one attitude's set-up in
//! the kernel's layout, the f32 BVH, dispatches of at most `DISPATCH_PARTICLES`, and each batch's
//! f32 partial sums added in f64 (the CPU twin reads the same bytes).

use super::*;

impl Tpmc<'_> {
    /// The scattering kernels as the ray kernels read them (one per material).
    pub fn gpu_scatter(&self) -> Vec<crate::layout::GpuScatter> {
        use crate::layout::*;
        self.kernels
            .iter()
            .map(|k| {
                let f = |x: f64| x as f32;
                let (kind, p) = match *k {
                    Kernel::Maxwell { diffuse, c_wall } => {
                        (SCATTER_MAXWELL, [f(diffuse), f(c_wall), 0.0, 0.0, 0.0])
                    }
                    Kernel::DiffuseTr {
                        alpha,
                        tau_w,
                        s,
                        energy_factor,
                        c_first,
                    } => (
                        SCATTER_DIFFUSE_TR,
                        [f(alpha), f(tau_w), f(s), f(energy_factor), f(c_first)],
                    ),
                    Kernel::Cll {
                        alpha_n,
                        sigma_t,
                        c_wall,
                    } => (SCATTER_CLL, [f(alpha_n), f(sigma_t), f(c_wall), 0.0, 0.0]),
                };
                GpuScatter {
                    kind,
                    p0: p[0],
                    p1: p[1],
                    p2: p[2],
                    p3: p[3],
                    p4: p[4],
                    _pad: [0.0; 2],
                }
            })
            .collect()
    }

    /// The injection surface `inflow` of gas direction `u` ([`Tpmc::inflow`] with `injection`)
    /// as the `tpmc` kernel reads it, in the BVH frame (`origin` subtracted): f64 here, rounded
    /// once.
    pub fn gpu_attitude(
        &self,
        u: DVec3,
        stream: u32,
        inflow: &Inflow,
        injection: Injection,
        origin: DVec3,
    ) -> crate::layout::TpmcAttitude {
        let mut a = crate::layout::TpmcAttitude {
            flow_dir: u.as_vec3().to_array(),
            stream,
            n_boxes: inflow.boxes.len() as u32,
            n_faces: inflow.faces.len() as u32,
            stratified: u32::from(injection == Injection::Tight),
            ..Default::default()
        };
        for (b, &(lo, hi)) in inflow.boxes.iter().enumerate() {
            let (l, h) = ((lo - origin).as_vec3(), (hi - origin).as_vec3());
            a.box_lo[b] = [l.x, l.y, l.z, 0.0];
            a.box_hi[b] = [h.x, h.y, h.z, 0.0];
        }
        let mut cum = 0.0;
        let last = inflow.faces.len().saturating_sub(1);
        for (f, &(b, k, at_hi, w)) in inflow.faces.iter().enumerate() {
            cum += w;
            let x = self.s * u[k] * if at_hi { -1.0 } else { 1.0 };
            let e = (-x * x).exp();
            a.face_a[f] = [
                if f == last {
                    1.0
                } else {
                    (cum / inflow.total) as f32
                },
                x as f32,
                (x * 0.5 * crate::gsi::flux::SQRT_PI * libm::erfc(-x)) as f32,
                (1.0 - 0.5 * e) as f32,
            ];
            a.face_b[f] = [e as f32, b as f32, k as f32, if at_hi { 1.0 } else { 0.0 }];
        }
        a
    }

    /// The GPU BVH of the same panels and twins, for [`Tpmc::run_on`].
    pub fn bvh(&self) -> Result<crate::bvh::Bvh> {
        crate::bvh::Bvh::build(self.panels, &self.co)
    }

    /// Particles per invocation of the `tpmc` kernel.
    pub const DEVICE_CHUNK: u32 = 32;

    /// [`Tpmc::run`] on the ray engine: the `tpmc` kernel of `shaders/raytrace.wgsl` (GPU or its
    /// twin) on `bvh` (built from the same panels). Its generator is Philox4x32 keyed by
    /// (seed, attitude, particle), so results differ from the CPU path's SplitMix64 streams
    /// within their errors, and repeat bit for bit on the same device.
    pub fn run_on(
        &self,
        bvh: &crate::bvh::Bvh,
        device: &dyn crate::rays::RayDevice,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<TpmcRow>> {
        Ok(self
            .run_on_inner(
                bvh,
                device,
                grid,
                reference,
                opts,
                progress,
                false,
                DISPATCH_PARTICLES,
            )?
            .0)
    }

    /// [`Tpmc::run_on_with_loads`] with at most about `particles_per_dispatch` particles per
    /// device dispatch (default [`DISPATCH_PARTICLES`]); the results do not depend on it (for
    /// tests and tuning).
    #[expect(
        clippy::too_many_arguments,
        reason = "run_on's inputs and the dispatch size"
    )]
    pub fn run_on_dispatching(
        &self,
        bvh: &crate::bvh::Bvh,
        device: &dyn crate::rays::RayDevice,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        progress: &(dyn Fn(usize) + Sync),
        particles_per_dispatch: usize,
    ) -> Result<(Vec<TpmcRow>, PanelLoads)> {
        let (rows, loads) = self.run_on_inner(
            bvh,
            device,
            grid,
            reference,
            opts,
            progress,
            true,
            particles_per_dispatch,
        )?;
        Ok((rows, loads.expect("recorded")))
    }

    /// [`Tpmc::run_on`], also returning the per-panel loads of the grid's first attitude, summed
    /// on the device in 64-bit fixed point (quantum `1/scale` of `V` per hit, `scale` =
    /// 2²⁴/(1 + 10/s): far below the statistical error) from the same particles.
    pub fn run_on_with_loads(
        &self,
        bvh: &crate::bvh::Bvh,
        device: &dyn crate::rays::RayDevice,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<(Vec<TpmcRow>, PanelLoads)> {
        self.run_on_dispatching(
            bvh,
            device,
            grid,
            reference,
            opts,
            progress,
            DISPATCH_PARTICLES,
        )
    }

    #[expect(
        clippy::too_many_arguments,
        reason = "run_on's inputs and the loads switch"
    )]
    pub(super) fn run_on_inner(
        &self,
        bvh: &crate::bvh::Bvh,
        device: &dyn crate::rays::RayDevice,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        progress: &(dyn Fn(usize) + Sync),
        record_first: bool,
        particles_per_dispatch: usize,
    ) -> Result<(Vec<TpmcRow>, Option<PanelLoads>)> {
        Self::check(opts)?;
        if opts.particles > u32::MAX as usize / 2 {
            return Err(Error::parameter(
                "particles",
                opts.particles,
                "at most 2147483647 per attitude on the ray engine",
            ));
        }
        let attitudes = grid.attitudes();
        let (b, n) = (opts.batches, opts.particles);
        let starts: Vec<u32> = (0..=b).map(|j| (j * n / b) as u32).collect();
        let longest = starts.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0);
        let chunk = Self::DEVICE_CHUNK;
        let per_batch = longest.div_ceil(chunk).max(1);
        let f3 = |v: DVec3| (v - bvh.origin).as_vec3().to_array();
        let params = crate::layout::TpmcParams {
            lo: f3(self.lo),
            n_particles: n as u32,
            hi: f3(self.hi),
            n_batches: b as u32,
            ref_point: f3(DVec3::from_array(reference.point_body)),
            chunk,
            seed: [opts.seed as u32, (opts.seed >> 32) as u32],
            max_bounces: opts.max_bounces,
            per_batch,
            inv_s: (1.0 / self.s) as f32,
            eps: self.eps as f32,
            max_t: self.max_toi,
            n_attitudes: 0,
            loads_scale: if record_first {
                (16_777_216.0 / (1.0 + 10.0 / self.s)) as f32
            } else {
                0.0
            },
            batch_first: 0,
            batch_end: b as u32,
            _pad: 0,
        };
        let scatter = self.gpu_scatter();
        let dirs: Vec<DVec3> = attitudes
            .iter()
            .map(|&(al, be)| FlowAngles::from_degrees(al, be).flow_dir_body())
            .collect();
        let inflows: Vec<Inflow> = dirs
            .par_iter()
            .map(|&u| self.inflow(u, opts.injection))
            .collect();
        let gpu_atts: Vec<crate::layout::TpmcAttitude> = dirs
            .iter()
            .zip(&inflows)
            .enumerate()
            .map(|(a, (&u, f))| {
                let key = (opts.first_attitude + a) as u32;
                self.gpu_attitude(u, key, f, opts.injection, bvh.origin)
            })
            .collect();
        // Enough attitudes per submission to fill a large GPU, few enough to show progress.
        // Dispatches of at most ~4M particles: up to 64 whole attitudes when they are small,
        // groups of one attitude's batches when it is large; progress after each dispatch (a
        // desktop GPU's watchdog never sees a long one).
        let budget = particles_per_dispatch.max(1);
        let batches_per = (budget / (longest as usize).max(1)).clamp(1, b);
        let per_sub = if batches_per < b {
            1
        } else {
            (budget / n.max(1)).clamp(1, 64)
        };
        let mut accs = Vec::with_capacity(attitudes.len() * b);
        let np = self.panels.panels.len();
        let mut words: Option<Vec<[u64; 7]>> = None;
        let mut done = 0;
        for (c, slots) in gpu_atts.chunks(per_sub).enumerate() {
            let mut by_slot: Vec<Vec<Acc>> =
                (0..slots.len()).map(|_| Vec::with_capacity(b)).collect();
            let mut j0 = 0;
            while j0 < b {
                crate::interrupt::check()?;
                let j1 = (j0 + batches_per).min(b);
                let p = crate::layout::TpmcParams {
                    loads_scale: if c == 0 { params.loads_scale } else { 0.0 },
                    batch_first: j0 as u32,
                    batch_end: j1 as u32,
                    ..params
                };
                let (sums, w) = device.tpmc(&p, slots, &starts, &scatter, np)?;
                if let Some(w) = w {
                    // Integer sums: adding the groups' words is exact.
                    match &mut words {
                        Some(total) => total
                            .iter_mut()
                            .zip(&w)
                            .for_each(|(t, x)| t.iter_mut().zip(x).for_each(|(a, b)| *a += b)),
                        None => words = Some(w),
                    }
                }
                let per_att = per_batch as usize * (j1 - j0);
                for (k, att) in sums.chunks(per_att).enumerate() {
                    by_slot[k].extend(att.chunks(per_batch as usize).map(batch_acc));
                }
                done += slots.len() * (j1 - j0);
                progress(done);
                j0 = j1;
            }
            accs.extend(by_slot.into_iter().flatten());
        }
        let weights: Vec<f64> = inflows.iter().map(|f| f.total).collect();
        // Per-panel loads: (positive − negative) fixed-point sums, scaled by the flux per particle.
        let loads = words.map(|w| {
            let per = weights[0] / n as f64 / f64::from(params.loads_scale);
            PanelLoads {
                force_over_q: w
                    .iter()
                    .map(|x| {
                        let c = |k: usize| (x[2 * k] as f64 - x[2 * k + 1] as f64) * per;
                        DVec3::new(c(0), c(1), c(2))
                    })
                    .collect(),
                hits: w.iter().map(|x| x[6]).collect(),
            }
        });
        Ok((
            self.rows(&attitudes, &weights, &accs, opts, reference),
            loads,
        ))
    }
}

/// One batch's sums from its invocations' f32 partials, added in f64.
pub(super) fn batch_acc(batch: &[crate::layout::TpmcSums]) -> Acc {
    let mut acc = Acc::default();
    for s in batch {
        acc.force += DVec3::from_array(s.force.map(f64::from));
        acc.moment += DVec3::from_array(s.moment.map(f64::from));
        acc.stats += TpmcStats {
            particles: s.particles.into(),
            rays: s.rays.into(),
            hits: s.hits.into(),
            hit_particles: s.hit_particles.into(),
            multi_hit_particles: s.multi_hit_particles.into(),
            truncated: s.truncated.into(),
            backside_hits: s.backside_hits.into(),
        };
    }
    acc
}
