//! Stopping long work between attitudes (`fmfray::interrupt`, Ctrl-C in Python). A test binary
//! of its own: a request stops every job in the process, so no other test may run beside it.

mod common;

use common::{law, reference};
use fmfray::database::{AngleGrid, Case};
use fmfray::error::Error;
use fmfray::gsi::GsiModel;
use fmfray::mesh::generate;
use fmfray::shadow::BackFaceOnly;
use fmfray::tpmc::{Tpmc, TpmcOptions};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A sweep and a TPMC run stop at their next attitude / batch after a request (returning
/// `Interrupted` and no rows), and run to the end again once it is released.
#[test]
fn a_request_stops_sweeps_and_tpmc_between_units_and_a_release_lets_them_run() {
    let (mesh, _) = generate::icosphere(3, 1.0).unwrap();
    let panels = mesh.panels();
    let l = law(GsiModel::Sentman, 8.0, |_| {});
    let r = reference(std::f64::consts::PI, 2.0);
    let case = Case {
        panels: &panels,
        laws: vec![l],
        shadow: &BackFaceOnly,
        reference: r,
    };
    let grid = AngleGrid {
        alpha_deg: (0..2000).map(|i| i as f64 * 0.09).collect(),
        beta_deg: vec![0.0],
    };
    let n = grid.attitudes().len();

    assert!(fmfray::interrupt::check().is_ok());
    // Requested after the 10th attitude: the rest are not started (rayon's workers each finish
    // the attitude in hand; at most a few dozen more begin before they see the request).
    let done = AtomicUsize::new(0);
    let out = case.sweep(&grid, &|d| {
        done.fetch_max(d, Ordering::Relaxed);
        if d == 10 {
            fmfray::interrupt::request();
        }
    });
    assert!(matches!(out, Err(Error::Interrupted)), "{out:?}");
    let reached = done.load(Ordering::Relaxed);
    assert!(
        reached < n / 4,
        "{reached} of {n} attitudes ran after the request"
    );
    assert_eq!(
        Error::Interrupted.to_string(),
        "interrupted",
        "the message Python shows"
    );

    // While the request stands, nothing starts; TPMC stops between batches as well.
    let t = Tpmc::new(&panels, &[l]).unwrap();
    let opts = TpmcOptions {
        particles: 20_000,
        batches: 10,
        ..TpmcOptions::default()
    };
    let small = AngleGrid {
        alpha_deg: vec![0.0, 10.0],
        beta_deg: vec![0.0],
    };
    assert!(matches!(
        t.run(&small, &r, &opts, &|_| {}),
        Err(Error::Interrupted)
    ));
    assert!(matches!(
        case.sweep(&small, &|_| {}),
        Err(Error::Interrupted)
    ));

    fmfray::interrupt::release();
    assert!(fmfray::interrupt::check().is_ok());
    let rows = case.sweep(&grid, &|_| {}).unwrap();
    assert_eq!(rows.len(), n);
    let batches = AtomicUsize::new(0);
    let tp = t
        .run(&small, &r, &opts, &|d| {
            batches.fetch_max(d, Ordering::Relaxed);
        })
        .unwrap();
    assert_eq!(tp.len(), 2);
    assert_eq!(batches.load(Ordering::Relaxed), 20);
    // An unpaired release leaves no request behind.
    fmfray::interrupt::release();
    assert!(fmfray::interrupt::check().is_ok());
}
