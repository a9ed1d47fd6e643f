//! Test-particle Monte Carlo from Rust beside the panel method: the shipped 90° V-groove seen
//! head-on, where molecules hit both walls and the single-reflection panel method cannot be
//! right (docs/physics.md §7).
//!
//! `cargo run --release --example tpmc` (a line per coefficient on stdout).

use fmfray::database::AngleGrid;
use fmfray::jobs::backend::BackendChoice;
use fmfray::jobs::setup::MeshInput;
use fmfray::jobs::tpmc::{TpmcJob, TpmcSpec};
use fmfray::jobs::Quiet;

fn main() -> fmfray::Result<()> {
    let mesh = MeshInput::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/meshes/v_groove_90.obj"
    ));
    let mut spec = TpmcSpec::new(mesh, AngleGrid::new(vec![0.0], vec![0.0])?);
    spec.options.particles = 200_000;
    spec.backend = BackendChoice::Cpu;
    let out = TpmcJob::new(spec, None)?.run(&Quiet)?;
    let (t, p) = (&out.result.rows[0], &out.result.panel_rows[0]);
    println!(
        "{} particles, {} ray casts",
        t.stats.particles, t.stats.rays
    );
    for (name, tpmc, err, panel) in [
        ("C_D", t.row.coefficients.cd, t.error.cd, p.coefficients.cd),
        ("C_L", t.row.coefficients.cl, t.error.cl, p.coefficients.cl),
    ] {
        println!("{name}: TPMC {tpmc:.5} ± {err:.5} (1σ), panel method {panel:.5}");
    }
    Ok(())
}
