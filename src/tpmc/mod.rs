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
//!
//! Files: `inject.rs` the control box and injection surfaces, `trace.rs` the CPU flights,
//! `device.rs` the ray engine's dispatches, `batches.rs` batch sums traced apart and joined,
//! `job.rs` one grid piece on one geometry, `kernel.rs` the re-emission kernels, `sample.rs` the
//! random streams and distributions.

mod batches;
mod device;
mod inject;
pub mod job;
pub mod kernel;
pub mod sample;
mod trace;

use batches::Acc;
pub use batches::BatchSums;
use inject::{injection_tree, InjectionNode};

pub use kernel::Kernel;

use crate::aero::{Coefficients, PanelSums, Reference};
use crate::database::{AngleGrid, Row};
use crate::error::{Error, Result};
use crate::frames::FlowAngles;
use crate::gsi::flux::FaceFlux;
use crate::gsi::PanelLaw;
use crate::mesh::Panels;
use crate::shadow::raycast::BodyBvh;
use glam::DVec3;
use parry3d::shape::CompositeShapeRef;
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
    bvh: std::sync::OnceLock<std::result::Result<BodyBvh, String>>,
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
