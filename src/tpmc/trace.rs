//! TPMC tracing on the CPU: parry3d's BVH of the panels, one molecule's flight and its
//! re-emissions by the material kernels, and the batches of one attitude (docs/physics.md §10.1).

use super::inject::{ray_meets_box, van_der_corput};
use super::*;

impl Tpmc<'_> {
    /// parry3d's BVH of the panels (built on first call).
    pub(super) fn parry(&self) -> Result<&BodyBvh> {
        self.bvh
            .get_or_init(|| BodyBvh::build(self.panels, &self.co).map_err(|e| e.to_string()))
            .as_ref()
            .map_err(|e| Error::Output(e.clone()))
    }

    /// Traces particles `range` of attitude `att` (gas direction `u`); with `record`, pushes
    /// `(panel, Δv)` of every hit.
    #[expect(clippy::too_many_arguments, reason = "one batch of one attitude")]
    pub(super) fn trace(
        &self,
        u: DVec3,
        inflow: &Inflow,
        att: u64,
        range: std::ops::Range<usize>,
        opts: &TpmcOptions,
        ref_point: DVec3,
        mut record: Option<&mut Vec<(u32, DVec3)>>,
    ) -> Acc {
        let faces = &inflow.faces;
        let inv_s = 1.0 / self.s;
        let mut acc = Acc::default();
        // Built once by whichever batch gets here first; a failure was reported by `run`.
        let Ok(tree) = self.parry() else {
            return acc;
        };
        let shape = CompositeShapeRef(&tree.mesh);
        let stratified = opts.injection == Injection::Tight;
        let (first, count) = (range.start, range.len().max(1) as f64);
        // The batch's random shift of the second face axis (Cranley–Patterson rotation of a
        // van der Corput sequence), from a stream of its own keyed by the batch's first index.
        let shift = Rng::new(opts.seed ^ 0x5bd1_e995_0000_0001, att, first as u64).uniform();
        for i in range {
            let mut rng = Rng::new(opts.seed, att, i as u64);
            acc.stats.particles += 1;
            // Face by flux. With `Tight` the draw is stratified over the batch: particle j of the
            // batch's M draws in [j/M, (j+1)/M), so each batch spreads its molecules over the
            // faces and along each face's first axis in proportion to the inflow, and the second
            // axis takes the j-th van der Corput point shifted by the batch's uniform (randomised
            // quasi-Monte Carlo: every particle's entry point is still uniform on its face, so
            // the estimate is unbiased, and batches stay independent, so the batch-means error
            // stays valid).
            let mut pick = if stratified {
                ((i - first) as f64 + rng.uniform()) / count * inflow.total
            } else {
                rng.uniform() * inflow.total
            };
            // Rounding can leave `pick` past the last weight: fall back to the last face (every
            // face kept has inflow, so its velocity distribution is never empty).
            let Some(mut f) = faces.last().copied() else {
                continue;
            };
            for face in faces {
                if pick < face.3 {
                    f = *face;
                    break;
                }
                pick -= face.3;
            }
            let (b, k, at_hi, w) = f;
            let (lo, hi) = inflow.boxes[b];
            let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
            let n_in = if at_hi { -1.0 } else { 1.0 };
            let mut pos = DVec3::ZERO;
            pos[k] = if at_hi { hi[k] } else { lo[k] };
            let along = if stratified {
                (pick / w).clamp(0.0, 1.0)
            } else {
                rng.uniform()
            };
            pos[k1] = lo[k1] + along * (hi[k1] - lo[k1]);
            let across = if stratified {
                (van_der_corput((i - first) as u64) + shift).fract()
            } else {
                rng.uniform()
            };
            pos[k2] = lo[k2] + across * (hi[k2] - lo[k2]);
            let z = sample::inflow_normal(self.s * u[k] * n_in, &mut rng);
            let (g1, g2) = rng.gauss_half_pair();
            let mut v = DVec3::ZERO;
            v[k] = n_in * z * inv_s;
            v[k1] = u[k1] + g1 * inv_s;
            v[k2] = u[k2] + g2 * inv_s;
            // A molecule whose straight past crosses another box entered the union of boxes
            // there first: it is that box's sample, so it counts here as a particle that
            // brings nothing (the estimate stays exact; with one box this never happens).
            if inflow.boxes.len() > 1 {
                let inv = DVec3::ONE / -v;
                if inflow
                    .boxes
                    .iter()
                    .enumerate()
                    .any(|(c, &(l, h))| c != b && ray_meets_box(pos, inv, l, h))
                {
                    continue;
                }
            }
            let mut hits = 0u32;
            loop {
                let speed = v.length();
                let dir = v / speed;
                let ray = tree.ray(pos, dir);
                acc.stats.rays += 1;
                let Some((tri, toi)) = shape.cast_local_ray(&ray, self.max_toi, false) else {
                    break;
                };
                let p = pos + dir * toi as f64;
                // A stack of copies is one triangle: the hit goes to its first panel.
                let mut id = self.co.unique[tri as usize] as usize;
                let mut n = self.panels.panels[id].normal;
                if v.dot(n) > 0.0 {
                    let t = self.co.twin[id];
                    if t != u32::MAX {
                        id = t as usize;
                        n = self.panels.panels[id].normal;
                    } else {
                        n = -n;
                        acc.stats.backside_hits += 1;
                    }
                }
                let kernel = &self.kernels[self.panels.panels[id].material as usize];
                let out = kernel.reflect(v, n, hits == 0, &mut rng);
                let dv = v - out;
                acc.force += dv;
                acc.moment += (p - ref_point).cross(dv);
                if let Some(r) = record.as_deref_mut() {
                    r.push((id as u32, dv));
                }
                hits += 1;
                acc.stats.hits += 1;
                if hits >= opts.max_bounces {
                    acc.stats.truncated += 1;
                    break;
                }
                v = out;
                pos = p + n * self.eps;
            }
            if hits > 0 {
                acc.stats.hit_particles += 1;
            }
            if hits > 1 {
                acc.stats.multi_hit_particles += 1;
            }
        }
        acc
    }

    /// Traces batches `batches` of every attitude: the sums, each attitude's inflow weight and,
    /// with `record_first` (and every batch), the first attitude's per-panel loads.
    pub(super) fn trace_inner(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        batches: std::ops::Range<usize>,
        progress: &(dyn Fn(usize) + Sync),
        record_first: bool,
    ) -> Result<(Vec<Acc>, Vec<f64>, Option<PanelLoads>)> {
        Self::check(opts)?;
        self.parry()?;
        let attitudes = grid.attitudes();
        let b = opts.batches;
        let n = opts.particles;
        let ref_point = DVec3::from_array(reference.point_body);
        let done = AtomicUsize::new(0);
        let tasks: Vec<(usize, usize)> = (0..attitudes.len())
            .flat_map(|a| batches.clone().map(move |j| (a, j)))
            .collect();
        let inflows: Vec<Inflow> = attitudes
            .par_iter()
            .map(|&(al, be)| {
                self.inflow(
                    FlowAngles::from_degrees(al, be).flow_dir_body(),
                    opts.injection,
                )
            })
            .collect();
        let traced: Vec<(Acc, Vec<(u32, DVec3)>)> = tasks
            .par_iter()
            .map(|&(a, j)| {
                crate::interrupt::check()?;
                let (al, be) = attitudes[a];
                let u = FlowAngles::from_degrees(al, be).flow_dir_body();
                let range = (j * n / b)..((j + 1) * n / b);
                let mut hits = Vec::new();
                let record = (record_first && a == 0).then_some(&mut hits);
                let key = (opts.first_attitude + a) as u64;
                let acc = self.trace(u, &inflows[a], key, range, opts, ref_point, record);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                Ok((acc, hits))
            })
            .collect::<Result<_>>()?;
        // Loads of the first attitude, summed in batch order (thread-count independent).
        let loads = record_first.then(|| {
            let scale = inflows[0].total / n as f64;
            let np = self.panels.panels.len();
            let mut out = PanelLoads {
                force_over_q: vec![DVec3::ZERO; np],
                hits: vec![0; np],
            };
            for (id, dv) in traced[..b].iter().flat_map(|t| &t.1) {
                out.force_over_q[*id as usize] += *dv * scale;
                out.hits[*id as usize] += 1;
            }
            out
        });
        let accs: Vec<Acc> = traced.into_iter().map(|t| t.0).collect();
        let weights = inflows.iter().map(|f| f.total).collect();
        Ok((accs, weights, loads))
    }
}
