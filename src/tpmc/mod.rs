//! Test-particle Monte Carlo (TPMC): the reference for multiple reflections, on the same mesh,
//! parameters and coefficients as the panel method.
//!
//! Molecules of the free stream, a Maxwellian drifting with the gas velocity `V u` at speed
//! ratio `s` (thermal motion included), enter an axis-aligned control box around the body
//! (body frame) through all six faces, each face chosen with probability proportional to its
//! inward number flux `A_f h(u·n_f)` (docs/physics.md §2; `n_f` the inward normal) and each velocity
//! drawn from the flux-weighted distribution of that face ([`sample::inflow_normal`]). Molecules
//! fly straight (free-molecular flow) and are traced with the parry3d BVH shared with
//! `--shadow raycast`; at each hit the material's [`Kernel`] re-emits them, until they leave the
//! box or reach `max_bounces`. Box faces exist only for injection: a molecule that crosses one
//! outwards never returns (the box is convex and nothing outside it scatters).
//!
//! The momentum `m (v_in − v_out)` given at each hit is the force. With velocities in units of
//! `V` and `N` particles, each carries `W/N` of the flux, `W = Σ_f A_f h_f`, so
//! `F/q = (W/N) Σ Δv` \[m²\] and `M/q = (W/N) Σ (r − r_ref) × Δv` \[m³\]: the [`PanelSums`] of the
//! panel method, resolved into coefficients by the same code.
//!
//! Statistics: particles are split into `batches` fixed index ranges; the 1-σ error of each
//! coefficient is the standard error of the batch means. Every particle's random stream is keyed
//! by `(seed, attitude, particle index)` and each batch is summed in index order, batches in
//! batch order, so results are identical for any thread count.

pub mod job;
pub mod kernel;
pub mod sample;

pub use kernel::Kernel;

use crate::aero::{Coefficients, PanelSums, Reference};
use crate::database::{AngleGrid, Row};
use crate::error::{Error, Result};
use crate::frames::FlowAngles;
use crate::gsi::flux::FaceFlux;
use crate::gsi::PanelLaw;
use crate::mesh::Panels;
use glam::DVec3;
use parry3d::query::Ray;
use parry3d::shape::{CompositeShapeRef, TriMesh};
use rayon::prelude::*;
use sample::Rng;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Run options.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct TpmcOptions {
    /// Test particles per attitude.
    pub particles: usize,
    /// Random seed.
    pub seed: u64,
    /// Hits after which a molecule is dropped (counted as truncated).
    pub max_bounces: u32,
    /// Batches for the batch-means error (fixed, so results do not depend on threads).
    pub batches: usize,
    /// Where molecules enter.
    pub injection: Injection,
    /// Index in the whole grid of the run's first attitude, for a part of a grid
    /// (`--shard`): random streams are keyed by the attitude's index in the *whole* grid, so a
    /// part's rows equal the whole run's, bit for bit. 0 for a whole run (not recorded).
    #[serde(skip)]
    pub first_attitude: usize,
}

/// The injection surface of TPMC.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Injection {
    /// The control box: the mesh's bounding box, 1e-3 of its diagonal larger.
    Box,
    /// Up to [`MAX_INJECTION_BOXES`] tight boxes (each as much larger), a cut of the
    /// injection tree chosen per attitude to minimise the inflow, so molecules enter only where
    /// the body is; entry points stratified over each batch.
    #[default]
    Tight,
}

impl std::str::FromStr for Injection {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "box" => Ok(Injection::Box),
            "tight" => Ok(Injection::Tight),
            _ => Err(Error::parameter("injection", s, "box or tight")),
        }
    }
}

/// Particles per device dispatch of [`Tpmc::run_on`] (about; whole batches).
pub const DISPATCH_PARTICLES: usize = 1 << 22;

/// Most injection boxes of [`Injection::Tight`].
pub const MAX_INJECTION_BOXES: usize = crate::layout::TPMC_MAX_BOXES;

/// The injection surface of one attitude: boxes (body frame \[m\]) and their faces with the
/// inward number flux of each, `A_f h(u·n_f)` \[m²\] in units of `n V`.
#[derive(Clone, Debug)]
pub struct Inflow {
    /// `(lo, hi)` of each box.
    pub boxes: Vec<(DVec3, DVec3)>,
    /// `(box, axis, at_hi, flux weight)` of every face with inflow.
    faces: Vec<(usize, usize, bool, f64)>,
    /// `W = Σ` of the weights: the flux that the particles stand for.
    pub total: f64,
}

impl Default for TpmcOptions {
    fn default() -> Self {
        Self {
            particles: DEFAULT_PARTICLES,
            seed: 1,
            max_bounces: 100,
            batches: 64,
            injection: Injection::default(),
            first_attitude: 0,
        }
    }
}

/// Default test particles per attitude: enough for σ(C_D) ≤ 0.3 % on the convex reference
/// bodies (tests/tpmc.rs measures it).
pub const DEFAULT_PARTICLES: usize = 400_000;

/// The most particles one attitude takes: 10⁹ is minutes on a GPU and hours on a CPU, and its
/// 1-σ error (≈ 1e-5 of C_D) is below any surface model's uncertainty.
pub const MAX_PARTICLES: usize = 1_000_000_000;

/// Particles traced by [`Tpmc::estimate_seconds`] before a run (over its three attitudes).
pub const PILOT_PARTICLES: usize = 3000;

/// Counts of one attitude.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TpmcStats {
    /// Test particles injected.
    pub particles: u64,
    /// Ray casts (one per flight segment).
    pub rays: u64,
    /// Wall hits.
    pub hits: u64,
    /// Particles that hit the body at least once.
    pub hit_particles: u64,
    /// Particles that hit it more than once.
    pub multi_hit_particles: u64,
    /// Particles dropped at `max_bounces`.
    pub truncated: u64,
    /// Hits on the back side of a panel with no coincident twin (open or leaky meshes).
    pub backside_hits: u64,
}

impl std::ops::AddAssign for TpmcStats {
    fn add_assign(&mut self, o: Self) {
        self.particles += o.particles;
        self.rays += o.rays;
        self.hits += o.hits;
        self.hit_particles += o.hit_particles;
        self.multi_hit_particles += o.multi_hit_particles;
        self.truncated += o.truncated;
        self.backside_hits += o.backside_hits;
    }
}

/// The result of one attitude.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct TpmcRow {
    /// The mean coefficients (`aproj_m2` is 0: TPMC does not measure it).
    pub row: Row,
    /// 1-σ statistical error of each coefficient (batch means).
    pub error: Coefficients,
    /// Counts.
    pub stats: TpmcStats,
}

/// Per-panel loads of one attitude.
#[derive(Clone, Debug)]
pub struct PanelLoads {
    /// Force over `q` on each panel \[m²\], body frame.
    pub force_over_q: Vec<DVec3>,
    /// Hits on each panel.
    pub hits: Vec<u64>,
}

/// A body ready for TPMC: BVH, kernels, control box.
pub struct Tpmc<'a> {
    panels: &'a Panels,
    /// parry3d's BVH, built on first use by the CPU engine (the ray engine has its own).
    bvh: std::sync::OnceLock<std::result::Result<TriMesh, String>>,
    /// Coincident panels: reversed twins, and stacks of copies (one triangle in the BVHs).
    co: crate::bvh::Coincident,
    kernels: Vec<Kernel>,
    s: f64,
    lo: DVec3,
    hi: DVec3,
    eps: f64,
    max_toi: f32,
    /// The injection tree of [`Injection::Tight`] ([`injection_tree`]).
    nodes: Vec<InjectionNode>,
}

/// One batch's raw sums (one attitude, one contiguous range of particles): what
/// [`Tpmc::trace_batches`] returns and [`Tpmc::rows_from_batches`] turns into rows, so batches
/// traced apart (on several machines) give the rows of one run bit for bit.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BatchSums {
    /// Σ of the momentum change per molecule over the batch, body frame (before the flux
    /// weight of the attitude and the division by its particles).
    pub force: [f64; 3],
    /// Σ of the moment of that change about the reference point, body frame.
    pub moment: [f64; 3],
    /// The batch's counts.
    pub stats: TpmcStats,
}

impl BatchSums {
    /// Joins the sums of batch ranges traced apart (each part: its range of batches and its
    /// sums, attitude-major as [`Tpmc::trace_batches`] gives them) into the attitude-major
    /// sums of all `batches` of `attitudes` attitudes that [`Tpmc::rows_from_batches`] takes.
    /// The parts may come in any order; together they must cover `0..batches` once.
    pub fn interleave(
        mut parts: Vec<(std::ops::Range<usize>, Vec<BatchSums>)>,
        attitudes: usize,
        batches: usize,
    ) -> Result<Vec<BatchSums>> {
        parts.sort_by_key(|p| p.0.start);
        let mut next = 0;
        for (r, sums) in &parts {
            if r.start != next || r.end <= r.start {
                return Err(Error::Input(format!(
                    "batch ranges: expected one starting at batch {next}, found {}..{}; the parts must cover 0..{batches} once",
                    r.start, r.end
                )));
            }
            if sums.len() != attitudes * r.len() {
                return Err(Error::Input(format!(
                    "batches {}..{}: {} sums for {attitudes} attitudes × {} batches",
                    r.start,
                    r.end,
                    sums.len(),
                    r.len()
                )));
            }
            next = r.end;
        }
        if next != batches {
            return Err(Error::Input(format!(
                "batch ranges end at {next} of {batches}; the parts must cover 0..{batches} once"
            )));
        }
        let mut out = Vec::with_capacity(attitudes * batches);
        for a in 0..attitudes {
            for (r, sums) in &parts {
                out.extend_from_slice(&sums[a * r.len()..(a + 1) * r.len()]);
            }
        }
        Ok(out)
    }
}

#[derive(Default)]
struct Acc {
    force: DVec3,
    moment: DVec3,
    stats: TpmcStats,
}

impl From<&Acc> for BatchSums {
    fn from(a: &Acc) -> Self {
        Self {
            force: a.force.to_array(),
            moment: a.moment.to_array(),
            stats: a.stats,
        }
    }
}

impl From<&BatchSums> for Acc {
    fn from(b: &BatchSums) -> Self {
        Self {
            force: DVec3::from_array(b.force),
            moment: DVec3::from_array(b.moment),
            stats: b.stats,
        }
    }
}

impl<'a> Tpmc<'a> {
    /// Builds the BVH and binds a kernel to each material (`laws[m]`, all at one speed ratio).
    pub fn new(panels: &'a Panels, laws: &[PanelLaw]) -> Result<Self> {
        if panels.panels.is_empty() {
            return Err(Error::parameter("mesh", "empty", "at least one triangle"));
        }
        let kernels = laws
            .iter()
            .map(Kernel::from_law)
            .collect::<Result<Vec<_>>>()?;
        let s = laws[0].s;
        let (mut lo, mut hi) = panels.bounds();
        let diag = (hi - lo).length();
        let margin = 1e-3 * diag.max(1e-9);
        lo -= DVec3::splat(margin);
        hi += DVec3::splat(margin);
        let co = crate::bvh::Coincident::of(panels);
        let nodes = injection_tree(panels, margin);
        Ok(Self {
            panels,
            bvh: std::sync::OnceLock::new(),
            co,
            kernels,
            s,
            lo,
            hi,
            eps: 1e-5 * diag.max(1e-9),
            max_toi: (2.0 * (hi - lo).length()) as f32,
            nodes,
        })
    }

    /// parry3d's BVH of the panels (built on first call).
    fn parry(&self) -> Result<&TriMesh> {
        self.bvh
            .get_or_init(|| {
                crate::shadow::raycast::body_bvh(self.panels, &self.co)
                    .map(|b| b.0)
                    .map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(|e| Error::Output(e.clone()))
    }

    /// The control box `(lo, hi)` \[m\], body frame.
    pub fn control_box(&self) -> (DVec3, DVec3) {
        (self.lo, self.hi)
    }

    /// The injection surface of gas direction `u`. [`Injection::Tight`] takes the cut of the
    /// upper BVH (a set of at most [`MAX_INJECTION_BOXES`] nodes that covers every triangle)
    /// with the least total inflow, exactly, by dynamic programming over the tree.
    pub fn inflow(&self, u: DVec3, injection: Injection) -> Inflow {
        let flux = |lo, hi| {
            box_faces(lo, hi, u, self.s)
                .iter()
                .map(|f| f.3)
                .sum::<f64>()
        };
        let chosen: Vec<(DVec3, DVec3)> = match injection {
            Injection::Box => vec![(self.lo, self.hi)],
            Injection::Tight => {
                const K: usize = MAX_INJECTION_BOXES;
                // best[i][k]: least inflow covering node i's triangles with ≤ k + 1 boxes, and
                // how many of them go to the left child (0: node i itself).
                let n = self.nodes.len();
                let mut best = vec![[(f64::INFINITY, 0usize); K]; n];
                for i in (0..n).rev() {
                    let (lo, hi, children) = self.nodes[i];
                    best[i][0] = (flux(lo, hi), 0);
                    if let Some((l, r)) = children {
                        for k in 1..K {
                            for kl in 1..=k {
                                let w = best[l][kl - 1].0 + best[r][k - kl].0;
                                if w < best[i][k].0 {
                                    best[i][k] = (w, kl);
                                }
                            }
                        }
                    }
                    // "At most k + 1 boxes": never worse than with fewer.
                    for k in 1..K {
                        if best[i][k - 1].0 <= best[i][k].0 {
                            best[i][k] = best[i][k - 1];
                        }
                    }
                }
                // Fewest boxes within 0.1 % of the least inflow, then unfold the choices.
                let least = best[0][K - 1].0;
                let k0 = (0..K)
                    .find(|&k| best[0][k].0 <= least * 1.001)
                    .unwrap_or(K - 1);
                let mut out = Vec::new();
                let mut stack = vec![(0usize, k0)];
                while let Some((i, k)) = stack.pop() {
                    let (w, kl) = best[i][k];
                    let (lo, hi, children) = self.nodes[i];
                    match children {
                        Some((l, r)) if kl > 0 && w < best[i][0].0 => {
                            stack.push((l, kl - 1));
                            stack.push((r, k - kl));
                        }
                        _ => out.push((lo, hi)),
                    }
                }
                out
            }
        };
        let mut faces = Vec::with_capacity(6 * chosen.len());
        for (b, &(lo, hi)) in chosen.iter().enumerate() {
            for (k, at_hi, _, w) in box_faces(lo, hi, u, self.s) {
                faces.push((b, k, at_hi, w));
            }
        }
        let total = faces.iter().map(|f| f.3).sum();
        faces.retain(|f| f.3 > 0.0);
        Inflow {
            boxes: chosen,
            faces,
            total,
        }
    }

    /// Traces particles `range` of attitude `att` (gas direction `u`); with `record`, pushes
    /// `(panel, Δv)` of every hit.
    #[expect(clippy::too_many_arguments, reason = "one batch of one attitude")]
    fn trace(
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
        let shape = CompositeShapeRef(tree);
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
                let ray = Ray::new(pos.as_vec3(), dir.as_vec3());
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

    /// Checks the options: at least 2 batches of 10 particles, at most [`MAX_PARTICLES`], at
    /// least one bounce.
    fn check(opts: &TpmcOptions) -> Result<()> {
        if opts.batches < 2 {
            return Err(Error::parameter(
                "batches",
                opts.batches,
                "at least 2 batches",
            ));
        }
        if opts.particles < 10 * opts.batches {
            return Err(Error::parameter(
                "particles",
                opts.particles,
                &format!(
                    "at least {} (10 per batch, {} batches)",
                    10 * opts.batches,
                    opts.batches
                ),
            ));
        }
        if opts.max_bounces == 0 {
            return Err(Error::parameter("max_bounces", 0, "at least 1"));
        }
        if opts.particles > MAX_PARTICLES {
            return Err(Error::parameter(
                "particles",
                opts.particles,
                &format!(
                    "at most {MAX_PARTICLES:e} per attitude (hours per attitude on a CPU; the error falls only as 1/√N — split the run over seeds instead)"
                ),
            ));
        }
        Ok(())
    }

    /// An estimate of [`Tpmc::run`]'s wall time on the current rayon pool \[s\], made before it
    /// starts: [`PILOT_PARTICLES`] particles (at most one batch's worth) are traced on one thread
    /// at the grid's first, middle and last attitudes (results discarded; a few milliseconds
    /// on small meshes), and their mean cost is scaled to every particle of every attitude
    /// over the pool's threads. It assumes the threads scale perfectly (SMT siblings do not) and
    /// that the three attitudes stand for the others, so it is a guide, not a bound. Also
    /// returns the pilot's particle count.
    pub fn estimate_seconds(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
    ) -> Result<(f64, usize)> {
        Self::check(opts)?;
        self.parry()?;
        let attitudes = grid.attitudes();
        let Some(last) = attitudes.len().checked_sub(1) else {
            return Ok((0.0, 0));
        };
        let mut picks = vec![0, last / 2, last];
        picks.dedup();
        let m = (opts.particles / opts.batches).clamp(1, PILOT_PARTICLES / picks.len());
        let ref_point = DVec3::from_array(reference.point_body);
        let t = std::time::Instant::now();
        for &a in &picks {
            let (al, be) = attitudes[a];
            let u = FlowAngles::from_degrees(al, be).flow_dir_body();
            let inflow = self.inflow(u, opts.injection);
            let key = (opts.first_attitude + a) as u64;
            self.trace(u, &inflow, key, 0..m, opts, ref_point, None);
        }
        let traced = m * picks.len();
        let per_particle = t.elapsed().as_secs_f64() / traced as f64;
        let all = opts.particles as f64 * attitudes.len() as f64;
        Ok((
            per_particle * all / rayon::current_num_threads() as f64,
            traced,
        ))
    }

    /// Runs every attitude of `grid` (β-major, as `sweep`); `progress` gets the number of
    /// batches done out of `attitudes × batches`.
    pub fn run(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<TpmcRow>> {
        Ok(self.run_inner(grid, reference, opts, progress, false)?.0)
    }

    /// [`Tpmc::run`], also returning the per-panel loads of the grid's first attitude, from the
    /// same particles (each hit is recorded as it is traced).
    pub fn run_with_loads(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<(Vec<TpmcRow>, PanelLoads)> {
        let (rows, loads) = self.run_inner(grid, reference, opts, progress, true)?;
        Ok((rows, loads.expect("recorded")))
    }

    fn run_inner(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        progress: &(dyn Fn(usize) + Sync),
        record_first: bool,
    ) -> Result<(Vec<TpmcRow>, Option<PanelLoads>)> {
        let (accs, weights, loads) = self.trace_inner(
            grid,
            reference,
            opts,
            0..opts.batches,
            progress,
            record_first,
        )?;
        let rows = self.rows(&grid.attitudes(), &weights, &accs, opts, reference);
        Ok((rows, loads))
    }

    /// Traces batches `batches` (of `opts.batches`) of every attitude of `grid` on the CPU
    /// engine, as [`Tpmc::run`] does: the sums of attitude `a`'s batch `j` are element
    /// `a · batches.len() + (j − batches.start)`. [`Tpmc::rows_from_batches`] joins them.
    pub fn trace_batches(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        batches: std::ops::Range<usize>,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<BatchSums>> {
        if batches.start >= batches.end || batches.end > opts.batches {
            return Err(Error::parameter(
                "batches",
                format!("{}..{}", batches.start, batches.end),
                &format!(
                    "a non-empty range within the run's 0..{} batches",
                    opts.batches
                ),
            ));
        }
        let (accs, _, _) = self.trace_inner(grid, reference, opts, batches, progress, false)?;
        Ok(accs.iter().map(BatchSums::from).collect())
    }

    /// The rows of [`Tpmc::run`] from the sums of all its batches (attitude-major, as
    /// [`Tpmc::trace_batches`] gives them for `0..opts.batches`, or its parts over batch
    /// ranges re-interleaved per attitude): bit for bit the same.
    pub fn rows_from_batches(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        sums: &[BatchSums],
    ) -> Result<Vec<TpmcRow>> {
        Self::check(opts)?;
        let want = grid.attitudes().len() * opts.batches;
        if sums.len() != want {
            return Err(Error::Input(format!(
                "{} batch sums for {} attitudes × {} batches; give every batch of every attitude once",
                sums.len(),
                grid.attitudes().len(),
                opts.batches
            )));
        }
        let accs: Vec<Acc> = sums.iter().map(Acc::from).collect();
        let attitudes = grid.attitudes();
        // Each attitude's inflow weight, as the tracing run computed it.
        let weights: Vec<f64> = attitudes
            .par_iter()
            .map(|&(al, be)| {
                self.inflow(
                    FlowAngles::from_degrees(al, be).flow_dir_body(),
                    opts.injection,
                )
                .total
            })
            .collect();
        Ok(self.rows(&attitudes, &weights, &accs, opts, reference))
    }

    /// Traces batches `batches` of every attitude: the sums, each attitude's inflow weight and,
    /// with `record_first` (and every batch), the first attitude's per-panel loads.
    fn trace_inner(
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
    fn run_on_inner(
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

    /// Mean coefficients and batch-means errors of every attitude from its per-batch sums
    /// (`accs[a · batches + j]`), shared by the CPU and device paths.
    fn rows(
        &self,
        attitudes: &[(f64, f64)],
        weights: &[f64],
        accs: &[Acc],
        opts: &TpmcOptions,
        reference: &Reference,
    ) -> Vec<TpmcRow> {
        let (b, n) = (opts.batches, opts.particles);
        attitudes
            .iter()
            .enumerate()
            .map(|(a, &(al, be))| {
                let angles = FlowAngles::from_degrees(al, be);
                let w = weights[a];
                let batch = &accs[a * b..(a + 1) * b];
                let mut stats = TpmcStats::default();
                let mut total = Acc::default();
                let per_batch: Vec<[f64; 9]> = batch
                    .iter()
                    .map(|acc| {
                        stats += acc.stats;
                        total.force += acc.force;
                        total.moment += acc.moment;
                        let scale = w / acc.stats.particles as f64;
                        to_array(
                            &PanelSums {
                                force: acc.force * scale,
                                moment: acc.moment * scale,
                                projected_area: 0.0,
                            }
                            .coefficients(&angles, reference),
                        )
                    })
                    .collect();
                let scale = w / n as f64;
                let mean = PanelSums {
                    force: total.force * scale,
                    moment: total.moment * scale,
                    projected_area: 0.0,
                }
                .coefficients(&angles, reference);
                let m = to_array(&mean);
                let mut err = [0.0; 9];
                for (k, e) in err.iter_mut().enumerate() {
                    let ss: f64 = per_batch.iter().map(|c| (c[k] - m[k]).powi(2)).sum();
                    *e = (ss / (b * (b - 1)) as f64).sqrt();
                }
                TpmcRow {
                    row: Row {
                        alpha_deg: al,
                        beta_deg: be,
                        coefficients: mean,
                    },
                    error: from_array(err),
                    stats,
                }
            })
            .collect()
    }
}

/// One batch's sums from its invocations' f32 partials, added in f64.
fn batch_acc(batch: &[crate::layout::TpmcSums]) -> Acc {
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

/// The six faces of box `[lo, hi]` (body frame) for gas direction `u` at speed ratio `s`:
/// `(axis, at_hi, area, inward flux A h(u·n_in))` (docs/physics.md §2).
fn box_faces(lo: DVec3, hi: DVec3, u: DVec3, s: f64) -> [(usize, bool, f64, f64); 6] {
    let ext = hi - lo;
    let mut out = [(0, false, 0.0, 0.0); 6];
    for k in 0..3 {
        let area = ext[(k + 1) % 3] * ext[(k + 2) % 3];
        for (j, at_hi) in [false, true].into_iter().enumerate() {
            // Inward normal: +e_k on the low face, −e_k on the high face.
            let gamma = if at_hi { -u[k] } else { u[k] };
            out[2 * k + j] = (k, at_hi, area, area * FaceFlux::new(gamma, s).h);
        }
    }
    out
}

/// The base-2 radical inverse of `j` in \[0, 1): 0, ½, ¼, ¾, ⅛, …
#[inline]
fn van_der_corput(j: u64) -> f64 {
    (j.reverse_bits() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Whether the half-line `p + t d`, `t ≥ 0`, meets the box `[lo, hi]`, given `inv = 1/d`
/// (a zero component gives ±∞ there; the NaN of `0·∞` is ignored by `min`/`max`).
#[inline]
fn ray_meets_box(p: DVec3, inv: DVec3, lo: DVec3, hi: DVec3) -> bool {
    let a = (lo - p) * inv;
    let b = (hi - p) * inv;
    let t0 = a.min(b).max_element().max(0.0);
    let t1 = a.max(b).min_element();
    t0 <= t1
}

/// One node of the injection tree: box (body frame \[m\]) and children.
type InjectionNode = (DVec3, DVec3, Option<(usize, usize)>);

/// The tree whose cuts [`Tpmc::inflow`] chooses from: top-down over triangle centroids, each node
/// split (16 bins on each axis) where the two children's boxes have the least total surface
/// area — tight boxes, whatever the triangle counts (a BVH's SAH weighs by count and lumps small
/// parts with large ones) — to depth 8; boxes widened by `margin` \[m\].
fn injection_tree(panels: &Panels, margin: f64) -> Vec<InjectionNode> {
    fn bounds(corners: &[[DVec3; 3]], ids: &[u32]) -> (DVec3, DVec3) {
        ids.iter().flat_map(|&i| corners[i as usize]).fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), v| (lo.min(v), hi.max(v)),
        )
    }
    fn half_area(lo: DVec3, hi: DVec3) -> f64 {
        let e = (hi - lo).max(DVec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
    fn node(
        corners: &[[DVec3; 3]],
        cent: &[DVec3],
        ids: &mut [u32],
        depth: usize,
        margin: f64,
        out: &mut Vec<InjectionNode>,
    ) -> usize {
        let (lo, hi) = bounds(corners, ids);
        let me = out.len();
        out.push((lo - DVec3::splat(margin), hi + DVec3::splat(margin), None));
        if depth >= 8 || ids.len() < 2 {
            return me;
        }
        let (clo, chi) = ids.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(a, b), &i| (a.min(cent[i as usize]), b.max(cent[i as usize])),
        );
        const BINS: usize = 16;
        let mut best = (half_area(lo, hi), 0usize, 0usize);
        for axis in 0..3 {
            let w = chi[axis] - clo[axis];
            if w <= 0.0 {
                continue;
            }
            let bin = |i: u32| {
                (((cent[i as usize][axis] - clo[axis]) / w * BINS as f64) as usize).min(BINS - 1)
            };
            let mut boxes = [(
                DVec3::splat(f64::INFINITY),
                DVec3::splat(f64::NEG_INFINITY),
                0usize,
            ); BINS];
            for &i in ids.iter() {
                let b = &mut boxes[bin(i)];
                for v in corners[i as usize] {
                    b.0 = b.0.min(v);
                    b.1 = b.1.max(v);
                }
                b.2 += 1;
            }
            for cut in 1..BINS {
                let join = |r: &[(DVec3, DVec3, usize)]| {
                    r.iter().fold(
                        (
                            DVec3::splat(f64::INFINITY),
                            DVec3::splat(f64::NEG_INFINITY),
                            0,
                        ),
                        |(a, b, n), x| (a.min(x.0), b.max(x.1), n + x.2),
                    )
                };
                let (l, r) = (join(&boxes[..cut]), join(&boxes[cut..]));
                if l.2 == 0 || r.2 == 0 {
                    continue;
                }
                let cost = half_area(l.0, l.1) + half_area(r.0, r.1);
                if cost < best.0 {
                    best = (cost, axis, cut);
                }
            }
        }
        if best.2 == 0 {
            return me;
        }
        let (axis, cut) = (best.1, best.2);
        let w = chi[axis] - clo[axis];
        let left_of = |i: u32| {
            ((((cent[i as usize][axis] - clo[axis]) / w * BINS as f64) as usize).min(BINS - 1))
                < cut
        };
        let mut mid = 0;
        for j in 0..ids.len() {
            if left_of(ids[j]) {
                ids.swap(j, mid);
                mid += 1;
            }
        }
        let (l, r) = ids.split_at_mut(mid);
        let li = node(corners, cent, l, depth + 1, margin, out);
        let ri = node(corners, cent, r, depth + 1, margin, out);
        out[me].2 = Some((li, ri));
        me
    }
    let cent: Vec<DVec3> = panels
        .corners
        .iter()
        .map(|c| (c[0] + c[1] + c[2]) / 3.0)
        .collect();
    let mut ids: Vec<u32> = (0..panels.corners.len() as u32).collect();
    let mut out = Vec::new();
    node(&panels.corners, &cent, &mut ids, 0, margin, &mut out);
    out
}

/// Coefficients as `[cd, cs, cl, cx, cy, cz, cmx, cmy, cmz]`.
pub fn to_array(c: &Coefficients) -> [f64; 9] {
    [c.cd, c.cs, c.cl, c.cx, c.cy, c.cz, c.cmx, c.cmy, c.cmz]
}

fn from_array(a: [f64; 9]) -> Coefficients {
    Coefficients {
        cd: a[0],
        cs: a[1],
        cl: a[2],
        cx: a[3],
        cy: a[4],
        cz: a[5],
        cmx: a[6],
        cmy: a[7],
        cmz: a[8],
        aproj_m2: 0.0,
    }
}
