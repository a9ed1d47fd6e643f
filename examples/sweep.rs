//! A panel-method database from Rust: the shipped box-wing at 300 km (NRLMSISE-00's atmosphere
//! for the date), ray-cast shadows, moments about a centre of mass 0.1 m ahead of the bus's
//! centre, over α = −30…30° and β = 0, 15°.
//!
//! `cargo run --release --example sweep` (the database CSV on stdout).

use fmfray::database::AngleGrid;
use fmfray::jobs::atmosphere::Atmosphere;
use fmfray::jobs::backend::BackendChoice;
use fmfray::jobs::setup::{MeshInput, ReferenceInputs};
use fmfray::jobs::sweep::{SweepJob, SweepSpec};
use fmfray::jobs::Quiet;
use fmfray::shadow::ShadowKind;

fn main() -> fmfray::Result<()> {
    let mesh = MeshInput::new(concat!(env!("CARGO_MANIFEST_DIR"), "/meshes/box_wing.obj"));
    let alpha: Vec<f64> = (-6..=6).map(|k| 5.0 * k as f64).collect();
    let mut spec = SweepSpec::new(mesh, AngleGrid::new(alpha, vec![0.0, 15.0])?);
    spec.shadow = ShadowKind::Raycast;
    spec.backend = BackendChoice::Cpu;
    spec.reference = ReferenceInputs {
        point: Some(glam::DVec3::new(0.1, 0.0, 0.0)),
        ..Default::default()
    };
    spec.atmosphere = Atmosphere {
        altitudes_km: vec![300.0],
        date: Some("2024-06-21T12:00:00Z".into()),
        ..Default::default()
    };
    // Every check happens here: the mesh, materials, ranges, the atmosphere, the backend.
    let job = SweepJob::new(spec, None)?;
    let out = job.run(&Quiet)?;
    let head = &out.rows[6];
    eprintln!(
        "α = {}°, β = {}°: C_D = {:.5}, C_m = {:.5} (q = {:.4e} Pa)",
        head.alpha_deg,
        head.beta_deg,
        head.coefficients.cd,
        head.coefficients.cmy,
        out.q.unwrap_or(0.0)
    );
    print!("{}", out.csv());
    Ok(())
}
