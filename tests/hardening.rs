//! The second hardening round (issue 29), through the command line: no output destroys an
//! input, every option is checked or refused, no panic and no unbounded work, and messages
//! that name the thing and the fix. Each test fails on the code before that round.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A perigee pass whose database does not exist (refusals come before it is read).
const PERIGEE: [&str; 12] = [
    "perigee",
    "nosuch.csv",
    "--perigee-km",
    "240",
    "--apogee-km",
    "20000",
    "--inclination",
    "51.6",
    "--date",
    "2023-09-15T06:00:00Z",
    "--inertia",
    "7000,5000,8000",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the binary in `dir` (the repository root when `None`), the f64 CPU path.
fn run_in(dir: Option<&Path>, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fmfray"))
        .args(args)
        .current_dir(dir.map_or_else(root, Path::to_path_buf))
        .env("NODEVICE_SELECT", "1")
        .env("FMF_BACKEND", "cpu")
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A failing run: a non-zero exit, no panic, every needle in stderr, nothing on stdout.
fn fails_in(dir: Option<&Path>, args: &[&str], needles: &[&str]) {
    let o = run_in(dir, args);
    let e = text(&o.stderr);
    assert!(!o.status.success(), "{args:?} should fail; stderr: {e}");
    assert!(!e.contains("panicked"), "{args:?} panicked: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: '{n}' not in: {e}");
    }
    assert!(o.stdout.is_empty(), "{args:?}: output on stdout");
}

fn fails(args: &[&str], needles: &[&str]) {
    fails_in(None, args, needles)
}

/// A temporary folder holding `db.csv`: the cube swept over α, β = −20…20° by 10°.
fn database_dir() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("db.csv");
    let o = run_in(
        None,
        &[
            "-q",
            "sweep",
            "meshes/cube.obj",
            "--alpha=-20:20:10",
            "--beta=-20:20:10",
            "--out",
            db.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    d
}

/// Items 5, 6, 8: an output that is an input (also through a link) is refused before any
/// work, for the mesh, a table, merge parts and a case file; two outputs of one command on one
/// file (perigee's history and summary too); a database named `.png`; an `--out` naming a
/// folder, existing or not; a folder that is a file.
#[test]
fn outputs_that_are_inputs_or_collide_are_refused_up_front() {
    let d = tempfile::tempdir().unwrap();
    let dir = Some(d.path());
    std::fs::copy(root().join("meshes/cube.obj"), d.path().join("sat.obj")).unwrap();
    std::os::unix::fs::symlink("sat.obj", d.path().join("link.obj")).unwrap();
    let mesh = std::fs::read(d.path().join("sat.obj")).unwrap();
    for cmd in ["sweep", "tpmc", "srp"] {
        for out in ["sat.obj", "link.obj", "./sat.obj"] {
            fails_in(
                dir,
                &["-q", cmd, "sat.obj", "--out", out],
                &["--out", "is the input sat.obj", "name another file"],
            );
        }
    }
    fails_in(
        dir,
        &[
            "-q",
            "stability",
            "sat.obj",
            "--cog",
            "0,0,0",
            "--inertia",
            "1,1,1",
            "--map",
            "sat.obj",
        ],
        &["--map", "is the input"],
    );
    assert_eq!(std::fs::read(d.path().join("sat.obj")).unwrap(), mesh);
    // merge: an output over one of its parts.
    for k in ["1", "2"] {
        let o = run_in(
            dir,
            &[
                "-q",
                "sweep",
                "sat.obj",
                "--format",
                "json",
                "--shard",
                &format!("{k}/2"),
                "--out",
                &format!("p{k}.json"),
            ],
        );
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    let part = std::fs::read(d.path().join("p1.json")).unwrap();
    fails_in(
        dir,
        &[
            "merge", "p1.json", "p2.json", "--format", "json", "--out", "p1.json",
        ],
        &["is the input p1.json"],
    );
    assert_eq!(std::fs::read(d.path().join("p1.json")).unwrap(), part);
    // A case whose output names the case file.
    std::fs::write(
        d.path().join("c.toml"),
        "mesh = \"sat.obj\"\n[sweep]\nout = \"c.toml\"\n",
    )
    .unwrap();
    fails_in(dir, &["-q", "run", "c.toml"], &["is the input", "c.toml"]);
    assert!(std::fs::read_to_string(d.path().join("c.toml"))
        .unwrap()
        .starts_with("mesh"));
    // Collisions, kinds, folders.
    fails_in(
        dir,
        &[&PERIGEE[..], &["--out", "x.csv", "--summary", "x.csv"]].concat(),
        &["--out and --summary both name x.csv"],
    );
    fails_in(
        dir,
        &["-q", "sweep", "sat.obj", "--out", "db.png"],
        &["names a .png file", "name it .csv"],
    );
    fails_in(
        dir,
        &["-q", "sweep", "sat.obj", "--out", "newdir/"],
        &["names a folder"],
    );
    fails_in(
        dir,
        &["-q", "sweep", "sat.obj", "--out", "sat.obj/x.csv"],
        &["sat.obj is a file, not a folder"],
    );
    assert!(!d.path().join("db.png").exists() && !d.path().join("newdir").exists());
}

/// Item 2: NaN, inf and absurd values exit non-zero with the option named; options that shape
/// nothing in the run are refused, not ignored.
#[test]
fn every_option_is_checked_or_refused_where_it_does_not_apply() {
    const ORBIT: [&str; 12] = [
        "orbit",
        "meshes/box_wing.obj",
        "--cog",
        "0,0,0",
        "--altitude-km",
        "300",
        "--inclination",
        "50",
        "--raan",
        "0",
        "--date",
        "2024-01-01T00:00:00Z",
    ];
    let perigee = |extra: &[&'static str]| [&PERIGEE[..], extra].concat();
    let orbit = |extra: &[&'static str]| [&ORBIT[..], extra].concat();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["env", "--altitude-km", "300", "--arg-latitude", "nan"],
            vec!["--arg-latitude"],
        ),
        (
            vec!["response", "--inertia", "3,2,1", "--a-p=-1e9"],
            vec!["--a-p", "grows"],
        ),
        (
            vec!["response", "--inertia", "3,2,1", "--a-y=-1e9"],
            vec!["--a-y", "grows"],
        ),
        (
            vec![
                "response",
                "--inertia",
                "3,2,1",
                "--a-p=-100",
                "--orbits",
                "10",
            ],
            vec!["--orbits", "at most"],
        ),
        (
            vec!["srp", "meshes/cube.obj", "--distance-au", "1e-160"],
            vec!["--distance-au", "0.01 to 100"],
        ),
        (
            vec![
                "srp",
                "meshes/cube.obj",
                "--solar-flux",
                "1e308",
                "--aref",
                "1e9",
            ],
            vec!["--solar-flux"],
        ),
        (
            vec!["env", "--altitude-km", "300", "--surface-mass=-5"],
            vec!["--surface-mass", "> 0"],
        ),
        (
            vec!["env", "--altitude-km", "300", "--surface-mass", "50"],
            vec!["--surface-mass", "--accommodation-model goodman or sesam"],
        ),
        (
            vec!["env", "--altitude-km", "300", "--ks", "3"],
            vec!["--ks", "--accommodation-model"],
        ),
        (
            perigee(&["--array-rate", "nan"]),
            vec!["--array-rate", "--array free"],
        ),
        (
            perigee(&["--sun-max-deg", "45"]),
            vec!["--sun-max-deg", "--array free"],
        ),
        (
            perigee(&["--pyramid-deg", "nan"]),
            vec!["--pyramid-deg", "--wheels pyramid"],
        ),
        (
            perigee(&["--wheels", "pyramid", "--pyramid-deg", "95"]),
            vec!["--pyramid-deg", "0 < deg < 90"],
        ),
        (orbit(&["--t-inf", "nan"]), vec!["--t-inf"]),
        (orbit(&["--t-inf", "500"]), vec!["--t-inf", "NRLMSISE-00"]),
        (
            orbit(&["--velocity", "7000", "--molar-mass", "nan"]),
            vec!["--velocity"],
        ),
        (
            vec![
                "sweep",
                "meshes/cube.obj",
                "--altitude-km",
                "300",
                "--speed-ratio",
                "5",
            ],
            vec!["--speed-ratio", "cannot be used with"],
        ),
        (
            vec![
                "sweep",
                "meshes/cube.obj",
                "--altitude-km",
                "300",
                "--accommodation-model",
                "goodman",
                "--accommodation",
                "0.5",
            ],
            vec!["--accommodation", "sets α_E"],
        ),
        (
            vec!["mesh", "cube", "--length-over-diameter", "nan"],
            vec!["--length-over-diameter", "cylinder only"],
        ),
        (
            vec!["mesh", "cube", "--half-angle", "nan"],
            vec!["--half-angle", "cone only"],
        ),
        (
            vec!["mesh", "icosphere", "--segments", "12"],
            vec!["--segments"],
        ),
        (
            vec!["mesh", "cube", "--dir", "x"],
            vec!["--dir", "for `all`"],
        ),
    ];
    for (args, needles) in &cases {
        fails(args, needles);
    }
    // The library refuses it too, where no parser stands before it (a case file, Python).
    let d = tempfile::tempdir().unwrap();
    let mesh = root().join("meshes/cube.obj");
    std::fs::write(
        d.path().join("c.toml"),
        format!(
            "mesh = {:?}\n[sweep]\naltitude_km = 300\nspeed_ratio = 5\n",
            mesh.to_str().unwrap()
        ),
    )
    .unwrap();
    fails_in(
        Some(d.path()),
        &["-q", "run", "c.toml"],
        &["speed_ratio", "no value with altitude_km"],
    );
}

/// Item 2 (response): a saddle within f64's range still prints finite multipliers and says
/// "growing" (an overflowed monodromy used to print NaN and "bounded").
#[test]
fn an_unstable_response_is_growing_and_finite() {
    let o = run_in(
        None,
        &[
            "response",
            "--inertia",
            "3,2,1",
            "--a-p=-100",
            "--orbits",
            "1",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    let pitch = e.lines().find(|l| l.starts_with("pitch Floquet")).unwrap();
    assert!(
        pitch.contains("growing") && !pitch.contains("NaN"),
        "{pitch}"
    );
    assert!(!text(&o.stdout).to_lowercase().contains("nan"));
}

/// Item 3: `orbit` without `--track` has no `incidence_deg` column (it held NaN in every row)
/// and no such key in its JSON points; with `--track` it has both, finite.
#[test]
fn orbit_without_a_tracked_array_has_no_incidence_column() {
    let base = [
        "-q",
        "orbit",
        "meshes/box_wing.obj",
        "--cog",
        "0,0,0",
        "--altitude-km",
        "300",
        "--inclination",
        "50",
        "--raan",
        "0",
        "--date",
        "2024-01-01T00:00:00Z",
        "--positions",
        "8",
    ];
    let o = run_in(None, &base);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = text(&o.stdout);
    assert!(!csv.contains("incidence_deg") && !csv.to_lowercase().contains("nan"));
    let mut j = base.to_vec();
    j.extend(["--format", "json"]);
    let o = run_in(None, &j);
    assert!(!text(&o.stdout).contains("incidence_deg"));
    let mut t = base.to_vec();
    t.extend([
        "--track",
        "array:axis=0,1,0:point=0,0,0",
        "--sun-face",
        "0,0,1",
    ]);
    let o = run_in(None, &t);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = text(&o.stdout);
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == "incidence_deg").unwrap();
    for row in csv.lines().skip(1) {
        let v: f64 = row.split(',').nth(k).unwrap().parse().unwrap();
        assert!((0.0..=180.0).contains(&v), "{row}");
    }
}

/// Item 9: a colour range narrower than any normal number draws (it panicked in the axes).
#[test]
fn render_with_a_subnormal_range_draws() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("r.png");
    let o = run_in(
        None,
        &[
            "-q",
            "render",
            "meshes/box_wing.obj",
            "--size",
            "64",
            "--out",
            out.to_str().unwrap(),
            "--range",
            "0,1e-310",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(std::fs::read(&out).unwrap().starts_with(b"\x89PNG"));
}

/// Item 10: work that would run for hours or outgrow memory is refused up front with the
/// counts and the bound: TPMC over a million attitudes, a response of a very stiff body, and a
/// range of more than a million values (the altitude's message speaks of values, not angles).
#[test]
fn unbounded_work_is_refused_up_front_with_counts() {
    fails(
        &[
            "tpmc",
            "meshes/cube.obj",
            "--alpha=-90:90:0.18",
            "--beta=-90:90:0.18",
        ],
        &[
            "1001 × 1001 = 1002001 attitudes",
            "at most 100000",
            "--shard K/N over 11 runs",
        ],
    );
    fails(
        &[
            "response",
            "--inertia",
            "3,2,1",
            "--a-p",
            "1e10",
            "--orbits",
            "1",
        ],
        &["1.9e8 integration steps", "bound 2e7"],
    );
    fails(
        &["sweep", "meshes/cube.obj", "--altitude-km", "80:1000:1e-9"],
        &["at most a million values", "9.200e11 asked"],
    );
    let d = database_dir();
    let dir = Some(d.path());
    let o = run_in(dir, &["-q", "table", "build", "db.csv", "--out", "t.json"]);
    assert!(
        o.status.success() && o.stderr.is_empty(),
        "-q: {}",
        text(&o.stderr)
    );
    fails_in(
        dir,
        &[
            "table",
            "eval",
            "t.json",
            "--alpha=-20:20:0.0001",
            "--beta=-20:20:0.0001",
        ],
        &["400001 × 400001", "at most"],
    );
}

/// Item 11: duplicated faces are refused by every command, naming the first pair and the flag;
/// with `--drop-duplicates` the copies go (two copies of every face gave twice the drag).
#[test]
fn duplicated_faces_are_refused_by_every_command() {
    let d = tempfile::tempdir().unwrap();
    let cube = std::fs::read_to_string(root().join("meshes/cube.obj")).unwrap();
    let faces: String = cube
        .lines()
        .filter(|l| l.starts_with("f "))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(d.path().join("twice.obj"), format!("{cube}{faces}")).unwrap();
    let dir = Some(d.path());
    for cmd in [
        vec!["info", "twice.obj"],
        vec!["sweep", "twice.obj"],
        vec!["tpmc", "twice.obj", "--particles", "1000"],
        vec!["srp", "twice.obj"],
        vec![
            "stability",
            "twice.obj",
            "--cog",
            "0,0,0",
            "--inertia",
            "1,1,1",
        ],
    ] {
        fails_in(
            dir,
            &cmd,
            &["twice.obj", "12 duplicated face(s)", "--drop-duplicates"],
        );
    }
    let cd = |file: &str, extra: &[&str]| {
        let mut a = vec!["-q", "sweep", file, "--alpha", "0"];
        a.extend(extra);
        let o = run_in(dir, &a);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let out = text(&o.stdout);
        let row = out.lines().nth(1).unwrap().to_string();
        row.split(',').nth(2).unwrap().parse::<f64>().unwrap()
    };
    std::fs::write(d.path().join("cube.obj"), &cube).unwrap();
    let plain = cd("cube.obj", &[]);
    assert_eq!(cd("twice.obj", &["--drop-duplicates"]), plain);
}

/// Messages: a table's range error shows the angle as given (30°, not 29.999999999999996°),
/// `table build --out t.csv` names the extension it needs (it suggested a `--format` that
/// `table build` does not have).
#[test]
fn table_messages_name_the_value_and_the_fix() {
    let d = database_dir();
    let dir = Some(d.path());
    fails_in(
        dir,
        &["table", "build", "db.csv", "--out", "t.csv"],
        &["--out t.csv names a .csv file", "name it .json"],
    );
    let e = text(&run_in(dir, &["table", "build", "db.csv", "--out", "t.csv"]).stderr);
    assert!(!e.contains("--format"), "{e}");
    let o = run_in(dir, &["-q", "table", "build", "db.csv", "--out", "t.json"]);
    assert!(o.status.success());
    fails_in(
        dir,
        &["table", "eval", "t.json", "--alpha", "0", "--beta", "30"],
        &["beta = 30° is outside the table (-20° … 20°)"],
    );
}
