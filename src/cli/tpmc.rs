//! `fmfray tpmc`: test-particle Monte Carlo with the sweep's inputs and columns plus 1-σ errors,
//! and the side-by-side comparison with the panel method.

use super::args::TpmcArgs;
use super::{check_database_format, echo_inputs, emit, env, Echo, Progress};
use crate::database::{AngleGrid, Case, Row};
use crate::error::{Error, Result};
use crate::frames::FlowAngles;
use crate::output::{format_number, to_csv_with, write_atomic};
use crate::shadow::ShadowKind;
use crate::tpmc::{to_array, Tpmc, TpmcOptions, TpmcRow, TpmcStats};
use std::fmt::Write as _;
use std::time::Instant;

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

pub(super) fn tpmc(a: TpmcArgs) -> Result<()> {
    let t0 = Instant::now();
    let grid = AngleGrid::parse(&a.alpha, &a.beta)?;
    check_database_format(&a.format)?;
    if a.panel_out.is_some() && grid.attitudes().len() != 1 {
        return Err(Error::parameter(
            "--panel-out",
            format!("{} attitudes", grid.attitudes().len()),
            "a single attitude (one --alpha and one --beta value)",
        ));
    }
    if let Some(p) = &a.panel_out {
        if !matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("csv" | "vtu" | "vtk")
        ) {
            return Err(Error::parameter(
                "--panel-out",
                p.display(),
                "a file ending in .csv, .vtu or .vtk",
            ));
        }
    }
    let opts = TpmcOptions {
        particles: a.particles,
        seed: a.seed,
        max_bounces: a.max_bounces,
        batches: a.batches,
        injection: a.injection.parse()?,
    };
    let shadow_kind: ShadowKind = a.shadow.parse()?;
    let loaded = a.mesh.load()?;
    let (flows, environment, accommodation_note) = env::flows(&a.flow, &a.env, &loaded.mesh)?;
    if flows.len() != 1 {
        return Err(Error::parameter(
            "--species",
            &a.env.species,
            "mean for tpmc (one gas per run)",
        ));
    }
    let flow = &flows[0].1;
    let choice = a.reference.resolve(&loaded)?;
    let reference = choice.reference;
    let engine = Tpmc::new(&loaded.panels, &flow.laws)?;
    let shadow = shadow_kind.build(&loaded.panels, &Default::default(), Default::default())?;
    let echo = Echo {
        command: "tpmc",
        mesh: &a.mesh.mesh,
        loaded: &loaded,
        flows: &flows,
        environment: environment.as_ref(),
        accommodation_note: accommodation_note.as_deref(),
        choice: &choice,
        grid: &grid,
        shadow: shadow.name(),
    };
    echo_inputs(&echo, a.quiet);
    if !a.quiet {
        let (lo, hi) = engine.control_box();
        eprintln!(
            "  tpmc: {} particles per attitude, seed {}, ≤ {} hits per molecule, {} batches; control box {:?} … {:?} m (body frame)",
            opts.particles, opts.seed, opts.max_bounces, opts.batches, lo.to_array(), hi.to_array()
        );
    }
    let backend = super::choose_backend(&a.backend, a.quiet)?;
    let n_att = grid.attitudes().len();
    let progress = Progress::new(n_att * opts.batches, "batches", a.quiet);
    let t_run = Instant::now();
    #[cfg_attr(
        not(feature = "gpu"),
        expect(unused_mut, reason = "only the GPU backend renames it")
    )]
    let mut engine_name = "cpu: parry3d".to_string();
    let (mut rows, loads) = match &backend {
        #[cfg(feature = "gpu")]
        super::Backend::Gpu(ctx) => {
            let bvh = engine.bvh()?;
            let device = crate::gpu::RaysGpu::new(ctx.clone(), &bvh)?;
            engine_name = crate::rays::RayDevice::name(&device);
            let tick = |d| progress.tick(d);
            if a.panel_out.is_some() {
                let (rows, loads) =
                    engine.run_on_with_loads(&bvh, &device, &grid, &reference, &opts, &tick)?;
                (rows, Some(loads))
            } else {
                (
                    engine.run_on(&bvh, &device, &grid, &reference, &opts, &tick)?,
                    None,
                )
            }
        }
        super::Backend::Cpu if a.panel_out.is_some() => {
            let (rows, loads) =
                engine.run_with_loads(&grid, &reference, &opts, &|d| progress.tick(d))?;
            (rows, Some(loads))
        }
        super::Backend::Cpu => (
            engine.run(&grid, &reference, &opts, &|d| progress.tick(d))?,
            None,
        ),
    };
    drop(progress);
    let elapsed = t_run.elapsed().as_secs_f64();
    // The panel method at the same attitudes: the comparison, and the projected lit area that
    // TPMC does not measure.
    let case = Case {
        panels: &loaded.panels,
        laws: flow.laws.clone(),
        shadow: shadow.as_ref(),
        reference,
    };
    let panel_rows = case.sweep(&grid, &|_| {})?;
    for (t, p) in rows.iter_mut().zip(&panel_rows) {
        t.row.coefficients.aproj_m2 = p.coefficients.aproj_m2;
    }
    let mut total = TpmcStats::default();
    for r in &rows {
        total += r.stats;
    }
    if !a.quiet {
        let threads = rayon::current_num_threads();
        eprintln!(
            "tpmc ({engine_name}): {n_att} attitudes × {} particles: {} ray casts in {elapsed:.2} s = {:.2} M casts/s ({:.2} M/s per CPU thread, {threads} threads); {:.3} hits per particle, {:.2} % of hitting molecules hit more than once",
            opts.particles,
            total.rays,
            total.rays as f64 / elapsed / 1e6,
            total.rays as f64 / elapsed / 1e6 / threads as f64,
            total.hits as f64 / total.particles as f64,
            100.0 * total.multi_hit_particles as f64 / total.hit_particles.max(1) as f64,
        );
    }
    if total.truncated > 0 {
        eprintln!(
            "fmfray: warning: {} molecules reached --max-bounces {} and were dropped (their later momentum is missing); raise --max-bounces",
            total.truncated, opts.max_bounces
        );
    }
    if total.backside_hits > 0 {
        eprintln!(
            "fmfray: warning: {} hits on the back side of panels with no coincident back face: the mesh is open or leaks; those panels were treated as thin sheets",
            total.backside_hits
        );
    }
    let q = environment.as_ref().map(|e| e.dynamic_pressure);
    let data = if a.format == "csv" {
        let plain: Vec<Row> = rows.iter().map(|r| r.row).collect();
        let extra: Vec<Vec<f64>> = rows.iter().map(extra_columns).collect();
        to_csv_with(
            &plain,
            reference.area,
            reference.length,
            q,
            &TPMC_COLUMNS,
            &extra,
        )
    } else {
        let doc = serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "command": "tpmc",
            "inputs": super::inputs_json(&echo, a.case_file.as_deref(), serde_json::json!({ "tpmc": opts, "backend": engine_name })),
            "mesh": loaded.report,
            "rows": rows,
            "panel_method": panel_rows,
            "seconds": elapsed,
        });
        serde_json::to_string_pretty(&doc).map_err(|e| Error::Output(e.to_string()))? + "\n"
    };
    if a.compare {
        if let Some(out) = &a.out {
            write_atomic(out, data.as_bytes())?;
        }
        emit(None, &comparison(&rows, &panel_rows, shadow.name()))?;
    } else {
        emit(a.out.as_deref(), &data)?;
    }
    if let Some(plot) = &a.plot {
        let plain: Vec<Row> = rows.iter().map(|r| r.row).collect();
        let errors: Vec<_> = rows.iter().map(|r| r.error).collect();
        let title = format!(
            "{} — TPMC, {} kernel, ± 1σ",
            a.mesh
                .mesh
                .file_name()
                .map_or("mesh".into(), |n| n.to_string_lossy().into_owned()),
            flow.model.name()
        );
        super::visual::write_plot(
            &super::visual::plot_rows(&plain, Some(&errors)),
            &title,
            plot,
            (1200, 900),
        )?;
    }
    if let (Some(path), Some(loads)) = (&a.panel_out, &loads) {
        let (al, be) = grid.attitudes()[0];
        let angles = FlowAngles::from_degrees(al, be);
        // TPMC's loads as panel fields; lit fraction and incidence from the panel method's
        // geometry (--shadow).
        let u = angles.flow_dir_body();
        let lit = shadow.lit(&loaded.panels, u)?;
        let geometry =
            crate::aero::panel_fields(&loaded.panels.panels, &flow.laws, lit.as_deref(), u);
        let fields: Vec<crate::aero::PanelField> = loaded
            .panels
            .panels
            .iter()
            .zip(&geometry)
            .enumerate()
            .map(|(i, (p, g))| {
                let f = loads.force_over_q[i] / p.area;
                let (cp, ctau) = crate::aero::pressure_and_shear(p.normal, f);
                crate::aero::PanelField {
                    cp,
                    ctau,
                    force_per_area: f,
                    ..*g
                }
            })
            .collect();
        let hits: Vec<f64> = loads.hits.iter().map(|&h| h as f64).collect();
        let bytes = match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => {
                let mut s = String::from(
                    "panel,material,area_m2,cfx_area,cfy_area,cfz_area,cp,ctau,hits\n",
                );
                for (i, (p, f)) in loaded.panels.panels.iter().zip(&fields).enumerate() {
                    let v = [
                        p.area,
                        f.force_per_area.x,
                        f.force_per_area.y,
                        f.force_per_area.z,
                        f.cp,
                        f.ctau,
                    ];
                    let _ = writeln!(
                        s,
                        "{i},{},{},{}",
                        loaded.mesh.material_names[p.material as usize],
                        v.map(format_number).join(","),
                        loads.hits[i]
                    );
                }
                s.into_bytes()
            }
            _ => {
                let format = crate::output::vtk::VtkFormat::of(path)?;
                let q = environment.as_ref().map(|e| e.dynamic_pressure);
                crate::output::vtk::panel_vtk(
                    &loaded.mesh,
                    &fields,
                    q,
                    &[("tpmc_hits", hits)],
                    format,
                    &format!(
                        "fmfray tpmc {} alpha_deg={al} beta_deg={be} particles={}",
                        a.mesh.mesh.display(),
                        opts.particles
                    ),
                )?
            }
        };
        write_atomic(path, &bytes)?;
    }
    if !a.quiet {
        eprintln!("tpmc: total {:.2} s", t0.elapsed().as_secs_f64());
    }
    Ok(())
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
