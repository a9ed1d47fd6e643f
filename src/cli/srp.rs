//! `fmfray srp`: solar radiation pressure coefficients with the panel method's sums, shadows,
//! reference conventions and columns (docs/physics.md §11).

use super::args::SrpArgs;
use super::config::LoadedMesh;
use super::visual;
use crate::database::AngleGrid;
use crate::error::{Error, Result};
use crate::jobs::srp::{OpticalEdit, SrpJob, SrpSpec};
use crate::output::vtk::{panel_vtk, VtkFormat};

pub use crate::jobs::srp::SrpOutput;

/// The typed SRP database these flags give: `--sun-alpha`/`--sun-beta` and each
/// `--material NAME:specular=…,diffuse=…` parsed; the job checks the rest.
pub fn srp_spec(a: &SrpArgs) -> Result<SrpSpec> {
    let mut materials = Vec::with_capacity(a.material.len());
    for spec in &a.material {
        let bad = |why: &str| {
            Error::parameter(
                "--material",
                spec,
                &format!("NAME:specular=…,diffuse=… ({why})"),
            )
        };
        let (name, props) = spec.split_once(':').ok_or_else(|| bad("no ':'"))?;
        let mut edit = OpticalEdit {
            material: name.trim().to_string(),
            ..Default::default()
        };
        for kv in props.split(',') {
            let (key, value) = kv.split_once('=').ok_or_else(|| bad("KEY=VALUE pairs"))?;
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| bad("numbers for the values"))?;
            match key.trim() {
                "specular" => edit.specular = Some(v),
                "diffuse" => edit.diffuse = Some(v),
                other => return Err(bad(&format!("keys specular and diffuse, not '{other}'"))),
            }
        }
        materials.push(edit);
    }
    Ok(SrpSpec {
        mesh: a.mesh.input(),
        reference: a.reference.inputs()?,
        grid: AngleGrid::parse(&a.sun_alpha, &a.sun_beta).map_err(crate::jobs::srp::sun_names)?,
        specular: a.specular,
        diffuse: a.diffuse,
        materials,
        shadow: a.shadows.shadow.parse()?,
        shadow_options: a.shadows.options(),
        solar_flux: a.solar_flux,
        distance_au: a.distance_au,
        // Set by the run from its outputs (`--panel-out`).
        panel_fields: false,
    })
}

/// Sets up and runs `srp` ([`crate::jobs::srp::SrpJob`]) on `loaded` without writing anything.
/// Errors in the command line's words.
pub fn srp_output(spec: SrpSpec, o: &super::Outputs, loaded: &LoadedMesh) -> Result<SrpOutput> {
    let run = || -> Result<SrpOutput> {
        let (path, flux, au) = (spec.mesh.path.clone(), spec.solar_flux, spec.distance_au);
        let job = SrpJob::new(spec, Some(loaded))?;
        if !o.quiet {
            let (loaded, choice, laws) = (job.mesh(), job.reference(), job.laws());
            eprintln!(
                "srp {}: {} triangles; P = Φ/c = {:.5e} Pa ({} W/m² at {} AU); shadow {}; A_ref = {} m² ({}), L_ref = {} m ({})",
                path.display(),
                loaded.mesh.triangles.len(),
                job.pressure(),
                flux,
                au,
                job.spec().shadow.name(),
                choice.reference.area,
                choice.area_note,
                choice.reference.length,
                choice.length_note
            );
            for (n, l) in loaded.mesh.material_names.iter().zip(laws) {
                eprintln!(
                    "  {n}: specular {}, diffuse {}, absorbed {}",
                    l.specular,
                    l.diffuse,
                    l.absorbed()
                );
            }
        }
        job.run(&super::progress(o.quiet))
    };
    run().map_err(super::flags::rename)
}

/// The outputs, checked before the mesh loads.
fn checked(o: &super::Outputs, mesh: &std::path::Path) -> Result<()> {
    super::check_database_outputs(o, mesh)?;
    if let Some(p) = &o.panel_out {
        VtkFormat::of(p)?;
    }
    Ok(())
}

/// `fmfray srp`: the database (stdout or `--out`), its plot, and the per-panel fields.
pub(super) fn srp(a: SrpArgs) -> Result<()> {
    let o = super::Outputs {
        format: a.format.clone(),
        out: a.out.clone(),
        plot: a.plot.clone(),
        panel_out: a.panel_out.clone(),
        quiet: a.quiet,
        ..super::Outputs::default()
    };
    let spec = srp_spec(&a).map_err(super::flags::rename)?;
    run_srp(spec, &o)
}

/// Runs an SRP job and writes its database, plot and per-panel fields.
pub(super) fn run_srp(mut spec: SrpSpec, a: &super::Outputs) -> Result<()> {
    checked(a, &spec.mesh.path).map_err(super::flags::rename)?;
    spec.panel_fields = a.panel_out.is_some();
    let loaded = spec.mesh.load()?;
    let mesh_path = spec.mesh.path.clone();
    let out = srp_output(spec, a, &loaded)?;
    let (text, csv) = visual::database_texts(
        &a.format,
        a.plot.is_some(),
        || out.csv(),
        || out.json(),
        || out.mat(),
    )?;
    visual::write_database(
        a.out.as_deref(),
        &text,
        a.plot.as_deref().zip(csv.as_deref()),
        &out.title,
    )?;
    if let (Some(path), Some(fields)) = (&a.panel_out, &out.fields) {
        let r = &out.rows[0];
        let title = format!(
            "fmfray srp {} sun_alpha_deg={} sun_beta_deg={} pressure_pa={}",
            mesh_path.display(),
            r.alpha_deg,
            r.beta_deg,
            out.pressure
        );
        let bytes = panel_vtk(
            &loaded.mesh,
            fields,
            Some(out.pressure),
            &[],
            VtkFormat::of(path)?,
            &title,
        )?;
        crate::output::write_atomic(path, &bytes)?;
    }
    Ok(())
}
