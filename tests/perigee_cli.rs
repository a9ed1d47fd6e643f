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
    database_over(
        dir,
        if hinge { "db_hinge.csv" } else { "db.csv" },
        "--alpha=-30:30:10",
        hinge,
    )
}

/// [`database`] over the α grid `alpha` (a `--alpha=…` argument), written to `dir/name`.
fn database_over(dir: &std::path::Path, name: &str, alpha: &str, hinge: bool) -> PathBuf {
    let out = dir.join(name);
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
        alpha,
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
        // The multipliers (issue 28, item 5): one entry per Gauss point, sized by the names.
        let m = &doc["multipliers"];
        let points = m["t_s"].as_array().unwrap().len();
        assert_eq!(points, 30 * 6);
        for (key, names) in [
            ("x", "state_names"),
            ("costate", "state_names"),
            ("state_bounds", "state_names"),
            ("u", "control_names"),
            ("control_bounds", "control_names"),
            ("path", "path_names"),
        ] {
            let rows = m[key].as_array().unwrap();
            assert_eq!(rows.len(), points, "{key}");
            assert_eq!(
                rows[0].as_array().unwrap().len(),
                m[names].as_array().unwrap().len(),
                "{key}"
            );
        }
    }
    assert_eq!(
        free["multipliers"]["path_names"],
        serde_json::json!(["alpha", "beta", "sun_incidence"])
    );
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
    // Absurd limits and table values: refused up front (each ran for minutes, issue 28 item 4).
    check(&["--rate-max", "1e6"], &["--rate-max", "up to 360 deg/s"]);
    for (flag, needle) in [
        ("--wheel-torque", "up to 1e3 N·m"),
        ("--wheel-momentum", "up to 1e5 N·m·s"),
    ] {
        let o = fmfray(&["perigee", dbs, "--inertia", "9000,4000,9500", flag, "1e9"]);
        let e = stderr(&o);
        assert!(
            !o.status.success() && e.contains(flag) && e.contains(needle),
            "{e}"
        );
    }
    let text = std::fs::read_to_string(&db).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let col = lines[0].split(',').position(|c| c == "cmy").unwrap();
    let mut cells: Vec<String> = lines[5].split(',').map(String::from).collect();
    cells[col] = "1e12".into();
    lines[5] = cells.join(",");
    let huge = d.path().join("huge.csv");
    std::fs::write(&huge, lines.join("\n") + "\n").unwrap();
    let mut args = vec!["perigee", huge.to_str().unwrap()];
    args.extend(COMMON);
    let o = fmfray(&args);
    let e = stderr(&o);
    assert!(
        !o.status.success()
            && e.contains("huge.csv:6")
            && e.contains("cmy = 1e12")
            && e.contains("beyond any spacecraft's"),
        "{e}"
    );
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

/// Issue 28, defect 1: the acceptance re-flight flies each interval's own control polynomial.
/// A time fraction that rounded just below an interval's start used to pick the previous
/// interval's polynomial, extrapolated, so on this pass (an offset sphere ×4, pyramid wheels,
/// products of inertia, 240 × 20,000 km at 51.6°) the re-flight missed by 6.5e-2 N·m·s at 7
/// intervals and 4.5e-2 at 14, and the optimum was NOT ACCEPTED. Now it is accepted, and the
/// re-flight error is small and falls with the mesh.
#[test]
fn the_reflight_flies_each_intervals_own_control() {
    let d = tempfile::tempdir().unwrap();
    let mesh = d.path().join("ico4.obj");
    let db = d.path().join("ico_db.csv");
    let run = |args: &[&str]| {
        let o = fmfray(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        stderr(&o)
    };
    run(&[
        "-q",
        "mesh",
        "icosphere",
        "--level",
        "4",
        "--out",
        mesh.to_str().unwrap(),
    ]);
    run(&[
        "-q",
        "sweep",
        mesh.to_str().unwrap(),
        "--scale",
        "4",
        "--ref-point",
        "0.3,0.2,-0.4",
        "--altitude-km",
        "240",
        "--alpha=-60:60:5",
        "--beta=-40:40:10",
        "--backend",
        "cpu",
        "--out",
        db.to_str().unwrap(),
    ]);
    let reflight = |intervals: &str| {
        let sum = d.path().join(format!("s{intervals}.json"));
        let e = run(&[
            "perigee",
            db.to_str().unwrap(),
            "--summary",
            sum.to_str().unwrap(),
            "--perigee-km",
            "240",
            "--apogee-km",
            "20000",
            "--inclination",
            "51.6",
            "--raan",
            "40",
            "--arg-perigee",
            "120",
            "--ceiling-km",
            "450",
            "--date",
            "2023-09-15T06:00:00Z",
            "--f107",
            "155",
            "--f107a",
            "150",
            "--ap",
            "9",
            "--inertia",
            "7000,5000,8000,150,-200,100",
            "--wheels",
            "pyramid",
            "--wheel-momentum",
            "30",
            "--wheel-torque",
            "0.15",
            "--wheel-h0",
            "8,-6,10,-4",
            "--rate-max",
            "0.4",
            "--intervals",
            intervals,
            "--nodes",
            "6",
            "--out",
            "/dev/null",
        ]);
        assert!(!e.contains("NOT ACCEPTED"), "{intervals} intervals: {e}");
        let at = e.find("re-propagation |Δh| ").expect("the re-flight line")
            + "re-propagation |Δh| ".len();
        let v: f64 = e[at..].split_whitespace().next().unwrap().parse().unwrap();
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
        (v, s["quaternion_norm_error"].as_f64().unwrap())
    };
    let ((e7, q7), (e14, q14)) = (reflight("7"), reflight("14"));
    assert!(
        e7 < 1e-4 && e14 < e7,
        "re-flight |Δh|: {e7:e} at 7 intervals, {e14:e} at 14"
    );
    // |q| = 1 holds to the collocation's accuracy (docs/physics.md §9.2): 2.8e-6 and 7.9e-7.
    assert!(
        q7 < 1e-5 && q14 < 0.5 * q7,
        "||q| − 1|: {q7:e} at 7, {q14:e} at 14"
    );
}

/// Issue 28, item 3: a pass that is not accepted (here the iteration cap) writes its outputs
/// marked `accepted: false` with the reasons, says why on stderr under `-q` too, and exits
/// with status 3 (it exited 0, and said nothing under `-q`).
#[test]
fn a_pass_not_accepted_exits_3_and_says_why_under_q() {
    let d = tempfile::tempdir().unwrap();
    let db = database(d.path(), false);
    let (csv, sum) = (d.path().join("p.csv"), d.path().join("p.json"));
    let mut args = vec!["-q", "perigee", db.to_str().unwrap(), "--max-iter", "3"];
    args.extend(COMMON);
    args.extend([
        "--out",
        csv.to_str().unwrap(),
        "--summary",
        sum.to_str().unwrap(),
    ]);
    let o = fmfray(&args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(
        e.contains("NOT ACCEPTED") && e.contains("iteration cap") && e.contains("accepted: false"),
        "{e}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(s["accepted"], false);
    let why = s["not_accepted_because"].as_array().unwrap();
    assert!(
        why.iter()
            .any(|w| w.as_str().unwrap().starts_with("iteration cap")),
        "{why:?}"
    );
    assert!(std::fs::read_to_string(&csv).unwrap().lines().count() > 1);
}

/// Issue 28, item 4: a body-rate limit below the rate that holds the nominal attitude at the
/// pass's ends (about the orbit rate at perigee, 0.08 deg/s here) is refused with that rate;
/// it panicked in the initial guess. A slow limit just above it flies.
#[test]
fn a_rate_limit_below_the_orbit_rate_is_refused_with_the_rate() {
    let d = tempfile::tempdir().unwrap();
    let db = database(d.path(), false);
    let mut args = vec!["perigee", db.to_str().unwrap(), "--rate-max", "0.02"];
    args.extend(COMMON);
    let o = fmfray(&args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        !e.contains("panicked") && e.contains("--rate-max") && e.contains("deg/s or more"),
        "{e}"
    );
    let at = e.find("a limit of ").unwrap() + "a limit of ".len();
    let need: f64 = e[at..].split_whitespace().next().unwrap().parse().unwrap();
    assert!((0.05..0.2).contains(&need), "{need}");
    let r = format!("{}", need * 1.5);
    let mut args = vec![
        "-q",
        "perigee",
        db.to_str().unwrap(),
        "--rate-max",
        &r,
        "--out",
        "/dev/null",
    ];
    args.extend(COMMON);
    let o = fmfray(&args);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(3),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("panicked"));
}

/// A table the nominal pass leaves (here α from +10.5° to −10.5° over a table from 5° up) is
/// refused before the solve, naming the time, the angles, the table's range and the range to
/// build (issue 28: it said only "the optimal point cannot be evaluated").
#[test]
fn a_table_the_pass_leaves_is_refused_with_the_range_to_build() {
    let d = tempfile::tempdir().unwrap();
    let db = database_over(d.path(), "narrow.csv", "--alpha=5:30:5", false);
    let mut args = vec!["perigee", db.to_str().unwrap(), "--wheel-h0", "10,-15,20"];
    args.extend(COMMON);
    args.extend(["--out", "/dev/null"]);
    let o = fmfray(&args);
    let e = stderr(&o);
    assert!(!o.status.success() && !e.contains("panicked"), "{e}");
    for needle in [
        "alpha 5.00° … 30.00°",
        "covers the nominal pass",
        "s after entry the nominal attitude flies α",
        "build the database over at least alpha -12:12",
    ] {
        assert!(e.contains(needle), "'{needle}' not in {e}");
    }
}
