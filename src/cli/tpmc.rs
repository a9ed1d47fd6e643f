//! `fmfray tpmc`: test-particle Monte Carlo with the sweep's inputs and columns plus 1-σ errors,
//! and the side-by-side comparison with the panel method.

use super::args::TpmcArgs;
use super::{echo_inputs, emit};
use crate::database::AngleGrid;
use crate::error::{Error, Result};
use crate::jobs::tpmc::{TpmcJob, TpmcSpec};
use crate::output::{format_number, write_atomic};
use crate::tpmc::TpmcOptions;
use std::fmt::Write as _;
use std::time::Instant;

pub use crate::jobs::tpmc::TpmcOutput;

/// Every output path and extension, checked before any work (the mesh is not loaded yet).
fn checked(o: &super::Outputs, mesh: &std::path::Path) -> Result<()> {
    super::check_database_outputs(o, mesh)?;
    if let Some(p) = &o.panel_out {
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
    Ok(())
}

/// The typed TPMC run these flags give (texts parsed; the job checks the rest).
pub fn tpmc_spec(a: &TpmcArgs) -> Result<TpmcSpec> {
    Ok(TpmcSpec {
        mesh: a.mesh.input(),
        flow: a.flow.inputs()?,
        reference: a.reference.inputs()?,
        atmosphere: a.env.atmosphere()?,
        grid: AngleGrid::parse(&a.alpha, &a.beta)?,
        hinges: super::config::hinge_inputs(&a.hinges.hinge, &a.hinges.hinge_angles)?,
        options: TpmcOptions {
            particles: a.particles,
            seed: a.seed,
            max_bounces: a.max_bounces,
            batches: a.batches,
            injection: a.injection.parse()?,
            first_attitude: 0,
        },
        backend: a.backend.parse()?,
        shadow: a.shadow.parse()?,
        // Set by the run from its outputs (`--panel-out`).
        panel_loads: false,
        shard: a.shard.as_deref().map(str::parse).transpose()?,
        case_file: None,
        batch_sums: None,
    })
}

/// Sets up and runs `tpmc` on `loaded` ([`crate::jobs::tpmc::TpmcJob`]) without writing
/// anything (its outputs checked by the caller, [`run_tpmc`]); the input echo, the estimate and progress go
/// to stderr unless `o.quiet`. Errors in the command line's words.
pub fn tpmc_output(
    spec: TpmcSpec,
    o: &super::Outputs,
    loaded: &super::config::LoadedMesh,
) -> Result<TpmcOutput> {
    let run = || -> Result<TpmcOutput> {
        if spec.shard.is_some() {
            for (flag, given) in [
                ("--panel-out", o.panel_out.is_some()),
                ("--plot", o.plot.is_some()),
                ("--compare", o.compare),
                ("--format mat", o.format == "mat"),
            ] {
                if given {
                    return Err(super::per_part(flag));
                }
            }
        }
        let job = TpmcJob::new(spec, Some(loaded))?;
        echo_inputs(&job.echo(), o.quiet);
        let (geometries, altitudes) = job.blocks();
        if !o.quiet && geometries * altitudes > 1 {
            eprintln!(
                "  tpmc: {geometries} geometries × {altitudes} altitudes, each with the same random streams (attitude-keyed)",
            );
        }
        super::print_notices(&job.setup().notices, o.quiet);
        job.run(&super::progress(o.quiet))
    };
    run().map_err(super::flags::rename)
}

pub(super) fn tpmc(a: TpmcArgs) -> Result<()> {
    let t0 = Instant::now();
    let o = super::Outputs {
        format: a.format.clone(),
        out: a.out.clone(),
        plot: a.plot.clone(),
        panel_out: a.panel_out.clone(),
        compare: a.compare,
        quiet: a.quiet,
        ..super::Outputs::default()
    };
    let spec = tpmc_spec(&a).map_err(super::flags::rename)?;
    run_tpmc(spec, &o, t0)
}

/// Runs a TPMC job and writes its outputs; `t0` is when the command began.
pub(super) fn run_tpmc(mut spec: TpmcSpec, a: &super::Outputs, t0: Instant) -> Result<()> {
    checked(a, &spec.mesh.path)?;
    spec.panel_loads = a.panel_out.is_some();
    let loaded = spec.mesh.load()?;
    let mesh_path = spec.mesh.path.clone();
    let out = tpmc_output(spec, a, &loaded)?;
    if !a.quiet {
        eprintln!("{}", out.summary());
    }
    for w in out.result.warnings(&out.opts) {
        eprintln!("fmfray: warning: {w}");
    }
    let (data, csv) = super::visual::database_texts(
        &a.format,
        a.plot.is_some(),
        || out.csv(),
        || out.json(),
        || out.mat(),
    )?;
    // The database and the plot are made before either is written, then written together
    // (the per-panel file, checked up front, follows).
    let rows = &out.result.rows;
    super::visual::write_database_and_plot(
        a.out.as_deref(),
        &data,
        a.plot
            .as_deref()
            .zip(csv.as_deref())
            .map(|(p, c)| (p, c, out.title.as_str())),
    )?;
    if a.compare {
        emit(None, &out.comparison())?;
    } else if a.out.is_none() {
        super::emit_bytes(&data)?;
    }
    if let (Some(path), Some((fields, hits))) = (&a.panel_out, &out.result.fields) {
        let (al, be) = (rows[0].row.alpha_deg, rows[0].row.beta_deg);
        let title = format!(
            "fmfray tpmc {} alpha_deg={al} beta_deg={be} particles={}",
            mesh_path.display(),
            out.opts.particles
        );
        write_panel_out(path, &loaded, fields, hits, out.q, &title)?;
    }
    if !a.quiet {
        eprintln!("tpmc: total {:.2} s", t0.elapsed().as_secs_f64());
    }
    Ok(())
}

/// Writes TPMC's per-panel fields and hits: `.csv` (panel, material, area, force per area,
/// `c_p`, `c_τ`, hits) or VTK (the `panels` cell data plus `tpmc_hits`).
fn write_panel_out(
    path: &std::path::Path,
    loaded: &super::config::LoadedMesh,
    fields: &[crate::aero::PanelField],
    hits: &[u64],
    q: Option<f64>,
    title: &str,
) -> Result<()> {
    let hit_counts: Vec<f64> = hits.iter().map(|&h| h as f64).collect();
    let bytes = match path.extension().and_then(|e| e.to_str()) {
        Some("csv") => {
            let mut s =
                String::from("panel,material,area_m2,cfx_area,cfy_area,cfz_area,cp,ctau,hits\n");
            for (i, (p, f)) in loaded.panels.panels.iter().zip(fields).enumerate() {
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
                    hits[i]
                );
            }
            s.into_bytes()
        }
        _ => {
            let format = crate::output::vtk::VtkFormat::of(path)?;
            crate::output::vtk::panel_vtk(
                &loaded.mesh,
                fields,
                q,
                &[("tpmc_hits", hit_counts)],
                format,
                title,
            )?
        }
    };
    write_atomic(path, &bytes)?;
    Ok(())
}
