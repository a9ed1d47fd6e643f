//! One TPMC job as the command line, case files and (later) the Python package run it: the
//! particles on the CPU engine or on a ray device, the panel method at the same attitudes (for
//! the comparison and the projected area TPMC does not measure), totals, warnings, and per-panel
//! fields of the first attitude when asked.

use super::{PanelLoads, Tpmc, TpmcOptions, TpmcRow, TpmcStats};
use crate::aero::{PanelField, Reference};
use crate::bvh::Bvh;
use crate::database::{AngleGrid, Case, Row};
use crate::error::{Error, Result};
use crate::frames::FlowAngles;
use crate::gsi::PanelLaw;
use crate::mesh::Panels;
use crate::rays::RayDevice;
use crate::shadow::ShadowMethod;
use std::time::Instant;

/// Where the particles fly.
pub enum Engine<'d> {
    /// parry3d on the CPU, f64 positions, SplitMix64 streams (the reference).
    Cpu,
    /// The `tpmc` kernel of `shaders/raytrace.wgsl` on `device` (GPU or twin), built on `bvh`
    /// (from [`Tpmc::bvh`]).
    Device {
        /// The BVH the device holds.
        bvh: &'d Bvh,
        /// The device.
        device: &'d dyn RayDevice,
    },
    /// Nothing flies: every batch's sums were traced already by the CPU engine
    /// ([`Tpmc::trace_batches`], e.g. on the workers of a cluster), attitude-major; the rows are
    /// the CPU engine's, bit for bit.
    Sums(&'d [crate::tpmc::BatchSums]),
}

/// The inputs of one run.
pub struct Job<'a> {
    /// Panels (body frame).
    pub panels: &'a Panels,
    /// One law per material (all at one speed ratio).
    pub laws: &'a [PanelLaw],
    /// Reference area, length and moment point.
    pub reference: Reference,
    /// The attitude grid.
    pub grid: &'a AngleGrid,
    /// Particles, seed, bounces, batches, injection.
    pub opts: TpmcOptions,
    /// The panel method's shadow method (for the comparison rows).
    pub shadow: &'a dyn ShadowMethod,
    /// Also record per-panel loads (one attitude only).
    pub panel_loads: bool,
}

/// What a run gives.
pub struct JobResult {
    /// TPMC rows (with the panel method's `aproj_m2`).
    pub rows: Vec<TpmcRow>,
    /// The panel method at the same attitudes.
    pub panel_rows: Vec<Row>,
    /// Counts over all attitudes.
    pub total: TpmcStats,
    /// Wall time of the particle loop \[s\].
    pub seconds: f64,
    /// Who ran the particles.
    pub engine: String,
    /// Per-panel fields of the single attitude (TPMC's `c_p`, `c_τ`, force per area; lit
    /// fraction and incidence from the panel method) and hits, when asked.
    pub fields: Option<(Vec<PanelField>, Vec<u64>)>,
}

impl JobResult {
    /// Consecutive parts of one grid as one result: rows and panel rows in order, counts and
    /// times summed; per-panel fields only from a single part.
    pub fn join(mut parts: Vec<JobResult>) -> JobResult {
        if parts.len() == 1 {
            return parts.remove(0);
        }
        let mut out = JobResult {
            rows: Vec::new(),
            panel_rows: Vec::new(),
            total: TpmcStats::default(),
            seconds: 0.0,
            engine: parts.first().map(|p| p.engine.clone()).unwrap_or_default(),
            fields: None,
        };
        for p in parts {
            out.rows.extend(p.rows);
            out.panel_rows.extend(p.panel_rows);
            out.total += p.total;
            out.seconds += p.seconds;
        }
        out
    }

    /// Warnings a user must see (truncated molecules, back-side hits), one line each.
    pub fn warnings(&self, opts: &TpmcOptions) -> Vec<String> {
        let mut w = Vec::new();
        if self.total.truncated > 0 {
            w.push(format!(
                "{} molecules reached `max_bounces` {} and were dropped (their later momentum is missing); raise `max_bounces`",
                self.total.truncated, opts.max_bounces
            ));
        }
        if self.total.backside_hits > 0 {
            w.push(format!(
                "{} hits on the back side of panels with no coincident back face: the mesh is open or leaks; those panels were treated as thin sheets",
                self.total.backside_hits
            ));
        }
        w
    }
}

impl Job<'_> {
    /// Runs the job; `progress` gets the batches done out of `attitudes × batches`.
    pub fn run(
        &self,
        tpmc: &Tpmc<'_>,
        engine: Engine<'_>,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<JobResult> {
        let n_att = self.grid.attitudes().len();
        if self.panel_loads && n_att != 1 {
            return Err(Error::parameter(
                "panel_loads",
                format!("{n_att} attitudes"),
                "a single attitude (one `alpha` and one `beta` value)",
            ));
        }
        let (grid, r, o) = (self.grid, &self.reference, &self.opts);
        let t = Instant::now();
        let (name, (mut rows, loads)) = match engine {
            Engine::Cpu => (
                "cpu: parry3d".to_string(),
                if self.panel_loads {
                    let (rows, l) = tpmc.run_with_loads(grid, r, o, progress)?;
                    (rows, Some(l))
                } else {
                    (tpmc.run(grid, r, o, progress)?, None)
                },
            ),
            Engine::Sums(sums) => {
                if self.panel_loads {
                    return Err(Error::parameter(
                        "panel_loads",
                        "given with batch sums traced elsewhere",
                        "a run that traces its particles (per-panel loads are not in the sums)",
                    ));
                }
                (
                    "cpu: parry3d".to_string(),
                    (tpmc.rows_from_batches(grid, r, o, sums)?, None),
                )
            }
            Engine::Device { bvh, device } => (
                device.name(),
                if self.panel_loads {
                    let (rows, l) = tpmc.run_on_with_loads(bvh, device, grid, r, o, progress)?;
                    (rows, Some(l))
                } else {
                    (tpmc.run_on(bvh, device, grid, r, o, progress)?, None)
                },
            ),
        };
        let seconds = t.elapsed().as_secs_f64();
        let case = Case {
            panels: self.panels,
            laws: self.laws.to_vec(),
            shadow: self.shadow,
            reference: self.reference,
        };
        let panel_rows = case.sweep(grid, &|_| {})?;
        for (t, p) in rows.iter_mut().zip(&panel_rows) {
            t.row.coefficients.aproj_m2 = p.coefficients.aproj_m2;
        }
        // No database of NaN or inf leaves the job (docs/physics.md: the inputs are checked on
        // their own; this catches their combination).
        crate::database::check_finite(&rows.iter().map(|r| r.row).collect::<Vec<_>>())?;
        crate::database::check_finite(&panel_rows)?;
        let mut total = TpmcStats::default();
        for row in &rows {
            total += row.stats;
        }
        let fields = match loads {
            Some(l) => Some(self.fields(&l)?),
            None => None,
        };
        Ok(JobResult {
            rows,
            panel_rows,
            total,
            seconds,
            engine: name,
            fields,
        })
    }

    /// The run's wall time estimated before it starts, and the pilot's particles
    /// ([`Tpmc::estimate_seconds`]); `None` on a ray device (its batches are short, and its
    /// progress reports the rest).
    pub fn estimate(&self, tpmc: &Tpmc<'_>, engine: &Engine<'_>) -> Result<Option<(f64, usize)>> {
        match engine {
            Engine::Cpu => Ok(Some(tpmc.estimate_seconds(
                self.grid,
                &self.reference,
                &self.opts,
            )?)),
            Engine::Device { .. } | Engine::Sums(_) => Ok(None),
        }
    }

    /// TPMC's per-panel loads as panel fields at the grid's first attitude.
    fn fields(&self, loads: &PanelLoads) -> Result<(Vec<PanelField>, Vec<u64>)> {
        let (al, be) = self.grid.attitudes()[0];
        let u = FlowAngles::from_degrees(al, be).flow_dir_body();
        let lit = self.shadow.lit(self.panels, u)?;
        let geometry = crate::aero::panel_fields(&self.panels.panels, self.laws, lit.as_deref(), u);
        let fields = self
            .panels
            .panels
            .iter()
            .zip(&geometry)
            .zip(&loads.force_over_q)
            .map(|((p, g), f)| {
                let f = *f / p.area;
                let (cp, ctau) = crate::aero::pressure_and_shear(p.normal, f);
                PanelField {
                    cp,
                    ctau,
                    force_per_area: f,
                    ..*g
                }
            })
            .collect();
        Ok((fields, loads.hits.clone()))
    }
}
