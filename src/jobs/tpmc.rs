//! Test-particle Monte Carlo (`fmfray tpmc`, `fmfray.tpmc`): the sweep's inputs and columns plus
//! 1-σ batch-means errors, with multiple reflections, and the panel method at the same attitudes
//! beside it (docs/physics.md §7).

use super::atmosphere::{Atmosphere, SpeciesMode};
use super::backend::BackendChoice;
use super::grid::{for_each_block, DatabaseInputs, DatabaseSetup, Shard};
use super::record::{inputs_json, Echo};
use super::setup::{FlowInputs, HingeInput, LoadedMesh, MeshInput, ReferenceInputs};
use super::Progress;
use crate::database::{AngleGrid, Row};
use crate::error::{Error, Result};
use crate::output::to_csv_with;
use crate::shadow::ShadowKind;
use crate::tpmc::job::{Engine, Job, JobResult};
use crate::tpmc::{to_array, BatchSums, Tpmc, TpmcOptions, TpmcRow};
use std::fmt::Write as _;

/// The error and count columns TPMC adds to the sweep's CSV.
pub const TPMC_COLUMNS: [&str; 12] = [
    "cd_err",
    "cs_err",
    "cl_err",
    "cx_err",
    "cy_err",
    "cz_err",
    "cmx_err",
    "cmy_err",
    "cmz_err",
    "particles",
    "rays",
    "multi_hit_frac",
];

/// What a TPMC run is asked to do: every input, typed. [`TpmcJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct TpmcSpec {
    /// The mesh.
    pub mesh: MeshInput,
    /// The gas (one species: TPMC flies one gas) and the surfaces.
    pub flow: FlowInputs,
    /// The reference quantities.
    pub reference: ReferenceInputs,
    /// The atmosphere (mean gas only).
    pub atmosphere: Atmosphere,
    /// The α/β grid \[deg\].
    pub grid: AngleGrid,
    /// Hinged parts as database dimensions.
    pub hinges: Vec<HingeInput>,
    /// Particles, seed, bounces, batches, injection.
    pub options: TpmcOptions,
    /// Where the particles fly.
    pub backend: BackendChoice,
    /// The panel method's shadow method, for the rows beside TPMC's.
    pub shadow: ShadowKind,
    /// Record per-panel loads (one attitude, one geometry and altitude).
    pub panel_loads: bool,
    /// One part of the grid only (joined by `merge`).
    pub shard: Option<Shard>,
    /// The case file it came from, recorded in the output.
    pub case_file: Option<std::path::PathBuf>,
    /// Batch sums traced elsewhere ([`TpmcJob::trace_batches`] on other machines), joined
    /// here instead of flying particles: the rows are the CPU engine's, bit for bit.
    pub batch_sums: Option<Vec<BatchSums>>,
}

impl TpmcSpec {
    /// TPMC of `mesh` over `grid` with every other input at its default (Sentman-equivalent
    /// diffuse re-emission, `s = 8`, `T∞ = 1000 K`, [`crate::tpmc::DEFAULT_PARTICLES`] particles,
    /// seed 1, raycast shadows for the panel method, backend auto).
    pub fn new(mesh: MeshInput, grid: AngleGrid) -> Self {
        Self {
            mesh,
            flow: FlowInputs::default(),
            reference: ReferenceInputs::default(),
            atmosphere: Atmosphere::default(),
            grid,
            hinges: Vec::new(),
            options: TpmcOptions::default(),
            backend: BackendChoice::Auto,
            shadow: ShadowKind::Raycast,
            panel_loads: false,
            shard: None,
            case_file: None,
            batch_sums: None,
        }
    }
}

/// A checked TPMC run, ready to fly.
pub struct TpmcJob<'m> {
    spec: TpmcSpec,
    setup: DatabaseSetup<'m>,
}

/// The most attitudes one TPMC run (or shard) takes.
pub const MAX_TPMC_ATTITUDES: usize = 100_000;

impl<'m> TpmcJob<'m> {
    /// Checks `spec` and sets it up ([`DatabaseSetup::new`], and TPMC's own checks: one gas,
    /// per-panel loads and batch sums of one geometry and altitude); `lent` is a mesh already
    /// loaded.
    pub fn new(spec: TpmcSpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        let outer = spec.atmosphere.several_altitudes().is_some() || !spec.hinges.is_empty();
        if outer {
            for (field, given) in [
                ("shard", spec.shard.is_some()),
                ("panel_loads", spec.panel_loads),
                ("batch_sums", spec.batch_sums.is_some()),
            ] {
                if given {
                    return Err(Error::parameter(
                        field,
                        "given with hinge angles or several altitudes",
                        "one geometry and altitude (run each hinge angle and altitude on its own)",
                    ));
                }
            }
        }
        // Each attitude holds its inflow and batch sums (about 10 kB) and costs ~0.3 s of tracing
        // at the default particles: a million is days and gigabytes. Bounded up front per run
        // (a shard is its own run).
        let attitudes = spec.grid.alpha_deg.len() * spec.grid.beta_deg.len();
        let per_run = attitudes.div_ceil(spec.shard.map_or(1, |s| s.n.max(1)));
        if per_run > MAX_TPMC_ATTITUDES {
            return Err(Error::parameter(
                "alpha/beta",
                format!(
                    "{} × {} = {attitudes} attitudes{}",
                    spec.grid.alpha_deg.len(),
                    spec.grid.beta_deg.len(),
                    spec.shard.map_or(String::new(), |s| format!(", {per_run} in shard {s}"))
                ),
                &format!(
                    "at most {MAX_TPMC_ATTITUDES} attitudes per TPMC run (about {:.0} h here at the default particles): a coarser grid, or split it with `shard` K/N over {} runs or more",
                    MAX_TPMC_ATTITUDES as f64 * 0.3 / 3600.0,
                    attitudes.div_ceil(MAX_TPMC_ATTITUDES)
                ),
            ));
        }
        if spec.atmosphere.species != SpeciesMode::Mean {
            return Err(Error::parameter(
                "species",
                spec.atmosphere.species.name(),
                "mean for tpmc (one gas per run)",
            ));
        }
        if spec.batch_sums.is_some() {
            Self::cpu_sums_only(&spec)?;
        }
        if spec.panel_loads && spec.shard.is_some() {
            return Err(Error::parameter(
                "panel_loads",
                "given with a shard",
                "no per-part outputs: merge the parts (fmfray merge) first",
            ));
        }
        let setup = DatabaseSetup::new(
            DatabaseInputs {
                mesh: &spec.mesh,
                flow: &spec.flow,
                atmosphere: &spec.atmosphere,
                reference: &spec.reference,
                hinges: &spec.hinges,
                grid: &spec.grid,
                shard: spec.shard,
                backend: spec.backend,
            },
            lent,
        )?;
        Ok(Self { spec, setup })
    }

    /// A job for [`TpmcJob::trace_batches`] only: batch sums are the CPU engine's, so its
    /// backend is checked to be the CPU before anything is set up (no GPU is probed).
    pub fn for_batches(spec: TpmcSpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        Self::cpu_sums_only(&spec)?;
        Self::new(spec, lent)
    }

    /// Batch sums are the CPU engine's (the ray engine's streams differ): backend cpu, and the
    /// whole grid at once.
    fn cpu_sums_only(spec: &TpmcSpec) -> Result<()> {
        if spec.backend != BackendChoice::Cpu {
            return Err(Error::parameter(
                "backend",
                spec.backend.name(),
                "cpu when particles are split into batch ranges (the sums are the CPU engine's)",
            ));
        }
        if let (Some(s), true) = (spec.shard, spec.batch_sums.is_some()) {
            return Err(Error::parameter(
                "shard",
                s,
                "no shard when joining batch sums (they are the whole grid's)",
            ));
        }
        Ok(())
    }

    /// The inputs as given.
    pub fn spec(&self) -> &TpmcSpec {
        &self.spec
    }

    /// The checked set-up (mesh, hinges, gas per altitude, reference, backend).
    pub fn setup(&self) -> &DatabaseSetup<'m> {
        &self.setup
    }

    /// The number of geometries (hinge combinations) and of altitudes.
    pub fn blocks(&self) -> (usize, usize) {
        (
            self.setup.hinges.combinations().len(),
            self.setup.heights.len(),
        )
    }

    /// What the record holds and the CLI echoes.
    pub fn echo(&self) -> Echo<'_> {
        let s = &self.spec;
        self.setup
            .echo("tpmc", &s.mesh.path, &s.grid, s.shadow.name())
    }

    /// Flies every attitude of every block (or joins the batch sums given); writes and prints
    /// nothing. `progress` hears of every finished batch, and its notes of the control box and
    /// of the estimated time (a pilot run, made only when notes are heard).
    ///
    /// ```
    /// use fmfray::database::AngleGrid;
    /// use fmfray::jobs::{setup::MeshInput, tpmc::{TpmcJob, TpmcSpec}, Quiet};
    /// let mesh = MeshInput::new(concat!(env!("CARGO_MANIFEST_DIR"), "/meshes/cube.obj"));
    /// let mut spec = TpmcSpec::new(mesh, AngleGrid::new(vec![0.0], vec![0.0])?);
    /// spec.options.particles = 40_000;
    /// spec.backend = fmfray::jobs::backend::BackendChoice::Cpu;
    /// spec.reference.area = Some(1.0);
    /// let out = TpmcJob::new(spec, None)?.run(&Quiet)?;
    /// let (row, panel) = (&out.result.rows[0], &out.result.panel_rows[0]);
    /// // A convex cube: no second hits, so TPMC's diffuse re-emission (the default flow,
    /// // Sentman's kernel) agrees with the panel method (C_D = 2.419071, docs/physics.md §6.5)
    /// // within 4σ.
    /// let (cd, sigma) = (row.row.coefficients.cd, row.error.cd);
    /// assert!((cd - panel.coefficients.cd).abs() < 4.0 * sigma, "{cd} ± {sigma}");
    /// assert!(sigma < 0.01 * cd);
    /// # Ok::<(), fmfray::Error>(())
    /// ```
    pub fn run(&self, progress: &dyn Progress) -> Result<TpmcOutput> {
        let setup = &self.setup;
        let loaded = &*setup.loaded;
        let opts = self.spec.options;
        let reference = setup.choice.reference;
        let (geometries, altitudes) = self.blocks();
        progress.start(
            setup.pieces.attitudes() * opts.batches * geometries * altitudes,
            "batches",
        );
        let mut parts: Vec<JobResult> = Vec::new();
        let mut done = 0;
        let kind = self.spec.shadow;
        let runs = for_each_block(
            &setup.hinges,
            &loaded.panels,
            &setup.heights,
            |panels| {
                let opts = crate::shadow::ShadowOptions::default().for_mesh(&loaded.options);
                kind.build(panels, &opts, Default::default())
            },
            |panels, shadow, (flows, _)| {
                let laws = &flows[0].1.laws;
                let engine = Tpmc::new(panels, laws)?;
                if progress.wants_notes() && done == 0 {
                    let (lo, hi) = engine.control_box();
                    progress.note(&format!(
                        "  tpmc: {} particles per attitude, seed {}, ≤ {} hits per molecule, {} batches; control box {:?} … {:?} m (body frame)",
                        opts.particles, opts.seed, opts.max_bounces, opts.batches, lo.to_array(), hi.to_array()
                    ));
                }
                #[cfg(feature = "gpu")]
                let device = match &setup.backend {
                    super::backend::Backend::Gpu(ctx) => {
                        let bvh = engine.bvh()?;
                        let dev = crate::gpu::RaysGpu::new(ctx.clone(), &bvh)?;
                        Some((bvh, dev))
                    }
                    super::backend::Backend::Cpu => None,
                };
                #[cfg(not(feature = "gpu"))]
                let _ = &setup.backend;
                for (first, piece) in &setup.pieces.pieces {
                    let job = Job {
                        panels,
                        laws,
                        reference,
                        grid: piece,
                        opts: TpmcOptions {
                            first_attitude: *first,
                            ..opts
                        },
                        shadow: shadow.as_ref(),
                        panel_loads: self.spec.panel_loads,
                    };
                    let base = done * opts.batches;
                    let tick = |d| progress.tick(base + d);
                    let mut which = Engine::Cpu;
                    #[cfg(feature = "gpu")]
                    if let Some((bvh, dev)) = &device {
                        which = Engine::Device { bvh, device: dev };
                    }
                    if let Some(sums) = &self.spec.batch_sums {
                        which = Engine::Sums(sums);
                    }
                    // An estimate up front where the CPU engine flies the particles, for the
                    // whole run.
                    if progress.wants_notes() && done == 0 {
                        if let Some((secs, pilot)) = job.estimate(&engine, &which)? {
                            let runs = (geometries * altitudes) as f64;
                            progress.note(&format!(
                                "  tpmc: about {} on {} CPU threads (estimated from a pilot of {pilot} particles)",
                                crate::output::duration(secs * runs),
                                rayon::current_num_threads()
                            ));
                        }
                    }
                    parts.push(job.run(&engine, which, &tick)?);
                    done += piece.attitudes().len();
                }
                Ok(())
            },
        )?;
        let result = JobResult::join(parts);
        progress.finish();
        let blocks = setup.blocks(runs);
        let mut extra = serde_json::json!({ "tpmc": opts, "backend": result.engine });
        if let Some(s) = &setup.pieces.record {
            extra["shard"] = s.clone();
        }
        if !setup.hinges.is_empty() {
            extra["hinges"] = setup.hinges.record();
        }
        let inputs = inputs_json(&self.echo(), self.spec.case_file.as_deref(), extra);
        Ok(TpmcOutput {
            reference,
            q: setup.q(),
            blocks,
            opts,
            inputs,
            mesh_report: loaded.report.clone(),
            title: format!(
                "{} — TPMC (multiple reflections), ± 1σ; {}",
                self.spec.mesh.label(),
                setup.flow_caption()
            ),
            shadow: self.spec.shadow.name().to_string(),
            result,
        })
    }

    /// Traces batches `batches` (of `options.batches`) of every attitude of the run (or of its
    /// part) on the CPU engine, without the panel method or any output: one task of a run whose
    /// particles are spread over machines. Attitude-major, as [`Tpmc::trace_batches`]; joined
    /// by a job with [`TpmcSpec::batch_sums`] into the rows of the whole run, bit for bit.
    pub fn trace_batches(&self, batches: std::ops::Range<usize>) -> Result<Vec<BatchSums>> {
        Self::cpu_sums_only(&self.spec)?;
        if self.blocks() != (1, 1) {
            return Err(Error::parameter(
                "batches",
                "a range",
                "one geometry and altitude (run each hinge angle and altitude on its own)",
            ));
        }
        let setup = &self.setup;
        let engine = Tpmc::new(&setup.loaded.panels, &setup.heights[0].0[0].1.laws)?;
        let mut out = Vec::new();
        for (first, piece) in &setup.pieces.pieces {
            let o = TpmcOptions {
                first_attitude: *first,
                ..self.spec.options
            };
            out.extend(engine.trace_batches(
                piece,
                &setup.choice.reference,
                &o,
                batches.clone(),
                &|_| {},
            )?);
        }
        Ok(out)
    }
}

/// A finished TPMC run, before anything is written: what the command line prints and the
/// Python package returns (the same code for both).
pub struct TpmcOutput {
    /// Rows, panel-method rows, totals, time, engine and per-panel fields.
    pub result: JobResult,
    /// Reference area \[m²\] and length \[m\] of the rows.
    pub reference: crate::aero::Reference,
    /// Dynamic pressure \[Pa\] with an atmosphere (the first altitude's with several).
    pub q: Option<f64>,
    /// The outer dimensions (hinge angles, several altitudes), as the sweep's.
    pub blocks: Option<crate::output::Blocks>,
    /// The options the particles ran with.
    pub opts: TpmcOptions,
    /// The JSON record of the inputs (`inputs` of `--format json`).
    pub inputs: serde_json::Value,
    /// The mesh report.
    pub mesh_report: crate::mesh::MeshReport,
    /// The plot title.
    pub title: String,
    /// The panel method's shadow method.
    pub shadow: String,
}

impl TpmcOutput {
    /// The database as CSV: the sweep's columns, then [`TPMC_COLUMNS`].
    pub fn csv(&self) -> String {
        let rows = &self.result.rows;
        let plain: Vec<Row> = rows.iter().map(|r| r.row).collect();
        let extra: Vec<Vec<f64>> = rows.iter().map(extra_columns).collect();
        to_csv_with(
            &plain,
            self.reference.area,
            self.reference.length,
            self.q,
            self.blocks.as_ref(),
            &TPMC_COLUMNS,
            &extra,
        )
    }

    /// The database as ADBSat's AEDB in a MAT file (`format` mat, [`crate::output::mat`]), with
    /// the 1 σ errors, counts and panel-method values in `aedb.fmfray`.
    pub fn mat(&self) -> Result<Vec<u8>> {
        crate::output::mat::aedb_of_csv("tpmc", &self.csv(), Some(&self.panel_csv()), &self.inputs)
    }

    /// The panel method's rows at the same attitudes as CSV (the sweep's columns, row for row
    /// with [`TpmcOutput::csv`]'s).
    pub fn panel_csv(&self) -> String {
        to_csv_with(
            &self.result.panel_rows,
            self.reference.area,
            self.reference.length,
            self.q,
            self.blocks.as_ref(),
            &[],
            &[],
        )
    }

    /// The database as JSON.
    pub fn json(&self) -> Result<String> {
        let mut doc = serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "command": "tpmc",
            "inputs": self.inputs,
            "mesh": self.mesh_report,
            "rows": self.result.rows,
            "panel_method": self.result.panel_rows,
            "seconds": self.result.seconds,
        });
        if let Some(b) = &self.blocks {
            doc["blocks"] = b.record(self.result.rows.len());
        }
        Ok(serde_json::to_string_pretty(&doc).map_err(|e| Error::Output(e.to_string()))? + "\n")
    }

    /// The side-by-side table of the panel method and TPMC.
    pub fn comparison(&self) -> String {
        comparison(&self.result.rows, &self.result.panel_rows, &self.shadow)
    }

    /// The run's one-line summary (engine, ray casts per second, hits per particle).
    pub fn summary(&self) -> String {
        let (total, elapsed) = (self.result.total, self.result.seconds);
        let threads = rayon::current_num_threads();
        format!(
            "tpmc ({}): {} attitudes × {} particles: {} ray casts in {elapsed:.2} s = {:.2} M casts/s ({:.2} M/s per CPU thread, {threads} threads); {:.3} hits per particle, {:.2} % of hitting molecules hit more than once",
            self.result.engine,
            self.result.rows.len(),
            self.opts.particles,
            total.rays,
            total.rays as f64 / elapsed / 1e6,
            total.rays as f64 / elapsed / 1e6 / threads as f64,
            total.hits as f64 / total.particles as f64,
            100.0 * total.multi_hit_particles as f64 / total.hit_particles.max(1) as f64,
        )
    }
}

fn extra_columns(r: &TpmcRow) -> Vec<f64> {
    let mut v = to_array(&r.error).to_vec();
    v.push(r.stats.particles as f64);
    v.push(r.stats.rays as f64);
    v.push(r.stats.multi_hit_particles as f64 / r.stats.hit_particles.max(1) as f64);
    v
}

/// The side-by-side table: panel method and TPMC ± 1σ for C_D, C_L, C_S, C_m, C_n, with the
/// difference in units of σ.
pub fn comparison(tpmc: &[TpmcRow], panel: &[Row], shadow: &str) -> String {
    let mut s = format!(
        "Panel method (shadow {shadow}) vs TPMC (± 1σ); Δ/σ = (TPMC − panel)/σ\n\n\
         | α [deg] | β [deg] | C_D panel | C_D TPMC | Δ/σ | C_L panel | C_L TPMC | Δ/σ | C_S panel | C_S TPMC | Δ/σ | C_m panel | C_m TPMC | Δ/σ | C_n panel | C_n TPMC | Δ/σ | multi-hit |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for (t, p) in tpmc.iter().zip(panel) {
        let (tc, te, pc) = (&t.row.coefficients, &t.error, &p.coefficients);
        let _ = write!(s, "| {} | {} ", p.alpha_deg, p.beta_deg);
        for (pv, tv, e) in [
            (pc.cd, tc.cd, te.cd),
            (pc.cl, tc.cl, te.cl),
            (pc.cs, tc.cs, te.cs),
            (pc.cmy, tc.cmy, te.cmy),
            (pc.cmz, tc.cmz, te.cmz),
        ] {
            let z = if e > 0.0 {
                format!("{:+.1}", (tv - pv) / e)
            } else {
                "–".into()
            };
            let _ = write!(s, "| {pv:.5} | {tv:.5} ± {e:.5} | {z} ");
        }
        let _ = writeln!(
            s,
            "| {:.2} % |",
            100.0 * t.stats.multi_hit_particles as f64 / t.stats.hit_particles.max(1) as f64
        );
    }
    s
}
