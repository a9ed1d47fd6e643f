//! A perigee manoeuvre from Rust, end to end on the library's jobs (docs/physics.md §9.2): the
//! shipped box-wing's database about an off-centre centre of mass (a `SweepJob`, written as the
//! command line writes it), then the optimal attitude through the 250 km perigee of a GEO
//! transfer that dumps the wheels' momentum (a `PerigeeJob`), beside the nominal attitude.
//!
//! `cargo run --release --example perigee` (the summary on stdout; 2.5 s on the project's 2-core
//! machine, most of it the 117-attitude sweep).

use fmfray::database::AngleGrid;
use fmfray::jobs::backend::BackendChoice;
use fmfray::jobs::perigee::{PerigeeJob, PerigeeSpec};
use fmfray::jobs::setup::MeshInput;
use fmfray::jobs::sweep::{SweepJob, SweepSpec};
use fmfray::jobs::Quiet;

fn main() -> fmfray::Result<()> {
    let mesh = MeshInput::new(concat!(env!("CARGO_MANIFEST_DIR"), "/meshes/box_wing.obj"));
    let grid = AngleGrid::new(
        (-6..=6).map(|k| f64::from(k) * 10.0).collect(), // α [deg]
        (-4..=4).map(|k| f64::from(k) * 10.0).collect(), // β [deg]
    )?;
    let mut sweep = SweepSpec::new(mesh, grid);
    sweep.reference.point = Some(glam::DVec3::new(0.1, 0.0, 0.0)); // the centre of mass [m]
    sweep.backend = BackendChoice::Cpu;
    let db = SweepJob::new(sweep, None)?.run(&Quiet)?;
    let path = std::env::temp_dir().join(format!("fmfray_perigee_{}.csv", std::process::id()));
    fmfray::output::write_atomic(&path, db.csv().as_bytes())?;

    // 900, 400, 950 kg·m² about the centre of mass; wheels holding 1, −1, 2 N·m·s at entry.
    let mut spec = PerigeeSpec::new(&path, vec![900.0, 400.0, 950.0]);
    spec.wheel_h0 = Some(vec![1.0, -1.0, 2.0]);
    spec.intervals = 10;
    let run = PerigeeJob::new(spec)?.run(&Quiet);
    let _ = std::fs::remove_file(&path);
    let run = run?;
    let s = run.summary();
    println!(
        "pass {:.0} s … {:+.0} s from perigee, peak q {:.3e} Pa",
        run.span.0, run.span.1, run.q_peak
    );
    for what in ["nominal", "optimal"] {
        println!(
            "{what}: wheel momentum at exit {} N·m·s (|h| {:.4})",
            s[what]["wheel_momentum_exit_nms"], s[what]["exit_norm_nms"]
        );
    }
    println!(
        "accepted (KKT and re-propagation within tolerance): {}",
        s["accepted"]
    );
    Ok(())
}
