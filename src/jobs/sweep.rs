//! The panel-method database (`fmfray sweep`, `fmfray.sweep`): aerodynamic coefficients over an
//! α/β grid, optionally over hinge angles and altitudes, by the f64 reference path or the WGSL
//! kernels (docs/physics.md §3–§6).

use super::atmosphere::Atmosphere;
use super::backend::{accel, Backend, BackendChoice};
use super::grid::{for_each_block, DatabaseInputs, DatabaseSetup, Shard};
use super::record::{inputs_json, Echo};
use super::setup::{FlowInputs, HingeInput, LoadedMesh, MeshInput, ReferenceInputs};
use super::Progress;
use crate::database::{AngleGrid, Row};
use crate::error::{Error, Result};
use crate::shadow::{ShadowKind, ShadowOptions};
use std::time::{Duration, Instant};

/// The angles of attack a sweep takes when none are given \[deg\] (the command line's and
/// Python's default; `start:end:step`).
pub const DEFAULT_ALPHA: &str = "-30:30:5";

/// What a sweep is asked to do: every input, typed. [`SweepJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// The mesh.
    pub mesh: MeshInput,
    /// The gas and the surfaces.
    pub flow: FlowInputs,
    /// The reference quantities.
    pub reference: ReferenceInputs,
    /// The atmosphere (none by default: the flow's own free stream).
    pub atmosphere: Atmosphere,
    /// The α/β grid \[deg\].
    pub grid: AngleGrid,
    /// Hinged parts as database dimensions.
    pub hinges: Vec<HingeInput>,
    /// The shadow method.
    pub shadow: ShadowKind,
    /// Its rays per panel and shadow-map resolution (defaults by mesh size).
    pub shadow_options: ShadowOptions,
    /// Where it computes.
    pub backend: BackendChoice,
    /// One part of the grid only (joined by `merge`).
    pub shard: Option<Shard>,
    /// The case file it came from, recorded in the output.
    pub case_file: Option<std::path::PathBuf>,
}

impl SweepSpec {
    /// A sweep of `mesh` over `grid` with every other input at its default (Sentman, `s = 8`,
    /// `T∞ = 1000 K`, `T_w = 300 K`, full accommodation, no shadows, backend auto).
    pub fn new(mesh: MeshInput, grid: AngleGrid) -> Self {
        Self {
            mesh,
            flow: FlowInputs::default(),
            reference: ReferenceInputs::default(),
            atmosphere: Atmosphere::default(),
            grid,
            hinges: Vec::new(),
            shadow: ShadowKind::None,
            shadow_options: ShadowOptions::default(),
            backend: BackendChoice::Auto,
            shard: None,
            case_file: None,
        }
    }
}

/// A checked sweep, ready to run: the mesh loaded, the hinges resolved, the flows and the
/// atmosphere at every altitude computed, the reference chosen and the backend opened. A
/// `SweepJob` that exists is valid, whoever built it.
pub struct SweepJob<'m> {
    spec: SweepSpec,
    setup: DatabaseSetup<'m>,
    /// The set-up's time, from the start of [`SweepJob::new`].
    setup_time: Duration,
}

impl<'m> SweepJob<'m> {
    /// Checks `spec` and sets it up ([`DatabaseSetup::new`]); `lent` is a mesh already loaded
    /// (then `spec.mesh.path` is only recorded).
    pub fn new(spec: SweepSpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        let t0 = Instant::now();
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
        Ok(Self {
            spec,
            setup,
            setup_time: t0.elapsed(),
        })
    }

    /// The inputs as given.
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// The checked set-up (mesh, hinges, flows per altitude, reference, backend).
    pub fn setup(&self) -> &DatabaseSetup<'m> {
        &self.setup
    }

    /// The number of attitudes the run evaluates (all blocks, all species).
    pub fn units(&self) -> usize {
        let s = &self.setup;
        s.pieces.attitudes()
            * s.heights[0].0.len()
            * s.heights.len()
            * s.hinges.combinations().len()
    }

    /// What the record holds and the CLI echoes.
    pub fn echo(&self) -> Echo<'_> {
        let s = &self.spec;
        self.setup
            .echo("sweep", &s.mesh.path, &s.grid, s.shadow.name())
    }

    /// Evaluates every attitude of every block; writes and prints nothing. `progress` hears of
    /// every finished attitude.
    pub fn run(&self, progress: &dyn Progress) -> Result<SweepOutput> {
        let setup = &self.setup;
        let loaded = &*setup.loaded;
        let reference = setup.choice.reference;
        let n = setup.pieces.attitudes();
        progress.start(self.units(), "attitudes");
        // upload, shadow, dispatch (CPU: shadow and sums together), readback
        let mut stages = [Duration::ZERO; 4];
        #[cfg_attr(
            not(feature = "gpu"),
            expect(unused_mut, reason = "only the GPU backend renames it")
        )]
        let mut backend_name = "cpu-f64".to_string();
        let mut done = 0;
        let mut rows = Vec::new();
        let shadow_opts = self.spec.shadow_options.for_mesh(&loaded.options);
        let kind = self.spec.shadow;
        let runs = for_each_block(
            &setup.hinges,
            &loaded.panels,
            &setup.heights,
            |panels| kind.build(panels, &shadow_opts, accel(&setup.backend, kind)?),
            |panels, shadow, (flows, _)| {
                let mut weighted: Vec<(f64, Vec<Row>)> = Vec::new();
                for (w, f) in flows.iter() {
                    let case = crate::database::Case {
                        panels,
                        laws: f.laws.clone(),
                        shadow: shadow.as_ref(),
                        reference,
                    };
                    let mut part_rows = Vec::with_capacity(n);
                    for (_, piece) in &setup.pieces.pieces {
                        let base = done + part_rows.len();
                        let mut part = match &setup.backend {
                            #[cfg(feature = "gpu")]
                            Backend::Gpu(ctx) => {
                                let (rows, t) = crate::gpu::sweep_with_progress(
                                    ctx,
                                    &case,
                                    piece,
                                    None,
                                    &|d| progress.tick(base + d),
                                )?;
                                stages[0] += t.upload;
                                stages[1] += t.shadow;
                                stages[2] += t.dispatch;
                                stages[3] += t.readback;
                                backend_name = format!("gpu: {}", ctx.info.name);
                                rows
                            }
                            Backend::Cpu => {
                                let t = Instant::now();
                                let rows = case.sweep(piece, &|d| progress.tick(base + d))?;
                                stages[2] += t.elapsed();
                                rows
                            }
                        };
                        part_rows.append(&mut part);
                    }
                    done += part_rows.len();
                    weighted.push((*w, part_rows));
                }
                let block = crate::database::combine(&weighted);
                crate::database::check_finite(&block)?;
                rows.extend(block);
                Ok(())
            },
        )?;
        progress.finish();
        let blocks = setup.blocks(runs);
        let mut extra = serde_json::json!({ "backend": backend_name });
        if let Some(s) = &setup.pieces.record {
            extra["shard"] = s.clone();
        }
        if setup.heights.len() > 1 {
            let envs: Vec<_> = setup
                .heights
                .iter()
                .filter_map(|(_, e)| e.as_ref())
                .collect();
            extra["altitudes"] =
                serde_json::to_value(envs).map_err(|e| Error::Output(e.to_string()))?;
        }
        if !setup.hinges.is_empty() {
            extra["hinges"] = setup.hinges.record();
        }
        let inputs = inputs_json(&self.echo(), self.spec.case_file.as_deref(), extra);
        let (t_load, t_setup) = (setup.load_time, self.setup_time);
        Ok(SweepOutput {
            rows,
            blocks,
            reference,
            q: setup.q(),
            inputs,
            mesh_report: loaded.report.clone(),
            title: format!(
                "{} — {}; shadows: {}",
                self.spec.mesh.label(),
                setup.flow_caption(),
                self.spec.shadow.name()
            ),
            timing: SweepTiming {
                stages: [t_load, t_setup, stages[0], stages[1], stages[2], stages[3]],
                backend: backend_name,
                panels: loaded.panels.panels.len(),
            },
        })
    }
}

/// Where a sweep's time went.
#[derive(Clone, Debug, Default)]
pub struct SweepTiming {
    /// Load and set-up (both from the start of [`SweepJob::new`]), then upload, shadow,
    /// dispatch and readback summed over the run.
    pub stages: [Duration; 6],
    /// `cpu-f64` or `gpu: ADAPTER`.
    pub backend: String,
    /// Panels of the mesh.
    pub panels: usize,
}

/// A finished sweep, before anything is written: what the command line prints and the Python
/// package returns (the same code for both).
pub struct SweepOutput {
    /// The rows, β-major (species-weighted when the atmosphere's species are taken apart).
    pub rows: Vec<Row>,
    /// Reference area \[m²\] and length \[m\] of the rows.
    pub reference: crate::aero::Reference,
    /// The outer dimensions (hinge angles, then several altitudes): the rows are one block of
    /// the grid per combination. `None` for a plain grid.
    pub blocks: Option<crate::output::Blocks>,
    /// Dynamic pressure \[Pa\] with an atmosphere (the first altitude's with several).
    pub q: Option<f64>,
    /// The JSON record of the inputs (`inputs` of `--format json`).
    pub inputs: serde_json::Value,
    /// The mesh report.
    pub mesh_report: crate::mesh::MeshReport,
    /// The plot title.
    pub title: String,
    /// Where the time went.
    pub timing: SweepTiming,
}

impl SweepOutput {
    /// The database as CSV: with outer dimensions each row starts with its hinge angles
    /// (`NAME_deg`) and `altitude_km`, and with several altitudes carries its environment
    /// (`rho_kg_m3`, `t_inf_k`, `s`, `q_pa`) and its dimensional loads at that `q`.
    pub fn csv(&self) -> String {
        crate::output::to_csv_with(
            &self.rows,
            self.reference.area,
            self.reference.length,
            self.q,
            self.blocks.as_ref(),
            &[],
            &[],
        )
    }

    /// The database as ADBSat's AEDB in a MAT file (`format` mat, [`crate::output::mat`]).
    pub fn mat(&self) -> Result<Vec<u8>> {
        crate::output::mat::aedb_of_csv("sweep", &self.csv(), None, &self.inputs)
    }

    /// The database as JSON (`blocks`: the outer dimensions' columns and values, when there
    /// are any).
    pub fn json(&self) -> Result<String> {
        let (a, l) = (self.reference.area, self.reference.length);
        let dimensional =
            crate::output::dimensional_of(&self.rows, a, l, self.q, self.blocks.as_ref());
        let mut doc = serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "command": "sweep",
            "inputs": self.inputs,
            "mesh": self.mesh_report,
            "rows": self.rows,
            "dimensional": dimensional,
        });
        if let Some(b) = &self.blocks {
            doc["blocks"] = b.record(self.rows.len());
        }
        Ok(serde_json::to_string_pretty(&doc).map_err(|e| Error::Output(e.to_string()))? + "\n")
    }
}
