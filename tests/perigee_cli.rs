//! `fmfray perigee` end to end: a database swept by the binary, the pass solved and reported,
//! the case file, and bad input refused with the flag named (docs/physics.md §9.2).

use std::path::PathBuf;
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fmfray(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fmfray"))
        .args(args)
        .current_dir(root())
        .env("NODEVICE_SELECT", "1")
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A small database: the box-wing ×3, centre of mass off centre, α ±30°, β ±20°.
fn database(dir: &std::path::Path, hinge: bool) -> PathBuf {
    let out = dir.join(if hinge { "db_hinge.csv" } else { "db.csv" });
    let mut args = vec![
        "-q",
        "sweep",
        "meshes/box_wing.obj",
        "--scale",
        "3",
        "--ref-point",
        "0.3,0.15,-0.3",
        "--altitude-km",
        "250",
        "--alpha=-30:30:10",
        "--beta=-20:20:10",
        "--backend",
        "cpu",
        "--out",
        out.to_str().unwrap(),
    ];
    if hinge {
        args.extend([
            "--hinge",
            "wing=array:axis=0,1,0:point=0,0,0",
            "--hinge-angles",
            "wing=-60:60:30",
        ]);
    }
    let o = fmfray(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

const COMMON: [&str; 10] = [
    "--inertia",
    "9000,4000,9500",
    "--wheel-momentum",
    "50",
    "--wheel-torque",
    "0.25",
    "--intervals",
    "30",
    "--nodes",
    "6",
];

/// The pass solved on a coarse mesh: accepted, nominal pointing at both ends, the CSV's rows
/// one per state point with the documented columns, the JSON summary's numbers consistent with
/// the CSV (exit momentum) and with each other (dumped = entry − exit), the plot written.
#[test]
fn perigee_solves_and_reports() {
    let d = tempfile::tempdir().unwrap();
    let db = database(d.path(), false);
    let (csv, sum, png) = (
        d.path().join("p.csv"),
        d.path().join("p.json"),
        d.path().join("p.png"),
    );
    let mut args = vec!["perigee", db.to_str().unwrap(), "--wheel-h0", "10,-15,20"];
    args.extend(COMMON);
    args.extend([
        "--out",
        csv.to_str().unwrap(),
        "--summary",
        sum.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    let o = fmfray(&args);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("nlp    0") && e.contains("nominal attitude:") && !e.contains("NOT ACCEPTED"),
        "{e}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(&head[..4], &["t_s", "altitude_km", "q_pa", "q0"]);
    for c in [
        "h1_nms",
        "h3_nms",
        "tau2_nm",
        "array_deg",
        "alpha_deg",
        "beta_deg",
        "gg_z_nm",
        "roll_deg",
    ] {
        assert!(head.contains(&c), "{c}");
    }
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 30 * 7 + 1);
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (roll, yaw) = (col("roll_deg"), col("yaw_deg"));
    for r in [&rows[0], rows.last().unwrap()] {
        assert!(
            r[roll].abs() < 1e-6 && r[yaw].abs() < 1e-6,
            "nominal pointing at the ends: {r:?}"
        );
    }
    assert!((rows[0][col("h2_nms")] + 15.0).abs() < 1e-12);
    // Time increases; the altitude's minimum is the perigee, 250 km, near t = 0.
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]));
    let low = rows.iter().map(|r| r[1]).fold(f64::INFINITY, f64::min);
    assert!((low - 250.0).abs() < 1.0, "{low}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(s["accepted"], true);
    let exit: Vec<f64> =
        serde_json::from_value(s["optimal"]["wheel_momentum_exit_nms"].clone()).unwrap();
    let last = rows.last().unwrap();
    for k in 0..3 {
        assert!((exit[k] - last[col(&format!("h{}_nms", k + 1))]).abs() < 1e-8);
        let dumped = s["optimal"]["dumped_body_nms"][k].as_f64().unwrap();
        let entry = [10.0, -15.0, 20.0][k];
        assert!((dumped - (entry - exit[k])).abs() < 1e-9);
    }
    let norm = |v: &serde_json::Value| v.as_f64().unwrap();
    assert!(norm(&s["optimal"]["exit_norm_nms"]) < norm(&s["nominal"]["exit_norm_nms"]));
    assert!(norm(&s["optimal"]["peak_wheel_nms"]) <= 50.0 + 1e-6);
    assert!(s["kkt"]["stationarity"].as_f64().unwrap() < 1e-6);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}

/// The array angle free: accepted, its history within the given range, and it dumps at least
/// as much as the fixed arrays.
#[test]
fn perigee_with_a_free_array() {
    let d = tempfile::tempdir().unwrap();
    let db = database(d.path(), true);
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "-q",
            "perigee",
            db.to_str().unwrap(),
            "--wheel-h0",
            "10,-15,20",
            "--format",
            "json",
        ];
        args.extend(COMMON);
        args.extend(extra);
        let o = fmfray(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let fixed = run(&[]);
    let free = run(&[
        "--array",
        "free",
        "--array-axis",
        "0,1,0",
        "--sun-face",
        "0,0,1",
        "--sun-max-deg",
        "45",
        "--array-rate",
        "0.5",
        "--array-range",
        "-40:40",
    ]);
    for doc in [&fixed, &free] {
        assert_eq!(doc["summary"]["accepted"], true, "{}", doc["summary"]);
    }
    let exit = |d: &serde_json::Value| d["summary"]["optimal"]["exit_norm_nms"].as_f64().unwrap();
    assert!(
        exit(&free) <= exit(&fixed) + 1e-6,
        "free {} fixed {}",
        exit(&free),
        exit(&fixed)
    );
    // The angle stays in its range at every state point (a state bound); the rate bound holds
    // at the Gauss points, where the re-flight (accepted above) confirms the collocation.
    // The Sun's incidence on the cells stays within 45° while sunlit (a path constraint at the
    // Gauss points; the interval starts between them are allowed 0.5° more).
    let mut lit = 0;
    for r in free["rows"].as_array().unwrap() {
        let a = r["array_deg"].as_f64().unwrap();
        assert!((-40.0 - 1e-9..=40.0 + 1e-9).contains(&a), "{a}");
        if r["sunlit"] == true {
            lit += 1;
            let i = r["sun_incidence_deg"].as_f64().unwrap();
            assert!(i <= 45.5, "incidence {i}° at {}", r["t_s"]);
        }
    }
    assert!(lit > 100, "the pass is sunlit ({lit} points)");
    let moved = free["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["array_deg"].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    assert!(moved > 1.0, "the free array moves ({moved}°)");
}

#[test]
fn perigee_refuses_bad_input() {
    let d = tempfile::tempdir().unwrap();
    let db = database(d.path(), false);
    let dbs = db.to_str().unwrap();
    let check = |extra: &[&str], needles: &[&str]| {
        let mut args = vec!["perigee", dbs];
        args.extend(COMMON);
        args.extend(extra);
        let o = fmfray(&args);
        let e = stderr(&o);
        assert!(!o.status.success(), "{extra:?} should fail");
        assert!(!e.contains("panicked"), "{e}");
        for n in needles {
            assert!(e.contains(n), "{extra:?}: '{n}' not in {e}");
        }
        assert!(o.stdout.is_empty());
    };
    check(&["--array", "free"], &["--array", "hinge axis"]);
    check(&["--wheel-h0", "1,2"], &["--wheel-h0", "3 values"]);
    check(&["--wheel-h0", "60,0,0"], &["--wheel-h0", "limit"]);
    check(&["--cost", "fuel"], &["--cost", "final"]);
    check(&["--ceiling-km", "200"], &["--ceiling-km", "perigee"]);
    check(&["--wheels", "five"], &["--wheels", "pyramid"]);
    check(&["--rate-max", "0"], &["--rate-max"]);
    check(&["--array-angle", "80"], &["--array-angle"]);
    // An inertia that breaks the triangle inequality, and a malformed one.
    let o = fmfray(&["perigee", dbs, "--inertia", "100,100,500"]);
    assert!(
        !o.status.success() && stderr(&o).contains("--inertia"),
        "{}",
        stderr(&o)
    );
    let o = fmfray(&["perigee", dbs, "--inertia", "1,2"]);
    assert!(
        !o.status.success() && stderr(&o).contains("IXX,IYY,IZZ"),
        "{}",
        stderr(&o)
    );
    let o = fmfray(&["perigee", "no_such.csv", "--inertia", "1,1,1"]);
    assert!(
        !o.status.success() && stderr(&o).contains("no_such.csv"),
        "{}",
        stderr(&o)
    );
}

/// The shipped GEO case: `[perigee]` reads the database its `[sweep]` writes into the output
/// folder.
#[test]
fn the_geo_case_expands_in_order() {
    let o = fmfray(&[
        "run",
        "cases/box_wing_geo.toml",
        "--dry-run",
        "--out-dir",
        "/tmp/x",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let sections: Vec<&str> = text.split("\n\n").collect();
    assert!(
        sections[0].starts_with("[sweep]\n") && sections[0].contains("angles = \"-90:90:15\""),
        "{}",
        sections[0]
    );
    let p = sections
        .iter()
        .find(|l| l.starts_with("[perigee]\n"))
        .expect("a [perigee] section");
    assert!(
        p.contains("database = \"/tmp/x/box_wing_geo_db.csv\"")
            && p.contains("inertia = [9000, 4000, 9500]"),
        "{p}"
    );
    assert!(
        !p.contains("scale") && !p.contains("shadow"),
        "shared mesh keys stay out: {p}"
    );
}
