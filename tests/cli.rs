//! End-to-end: the `fmfray` binary on shipped meshes, and bad input turned into clear errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const HEADER: &str = "alpha_deg,beta_deg,cd,cs,cl,cx,cy,cz,cmx,cmy,cmz,aref_m2,lref_m,aproj_m2";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the binary on the f64 CPU path unless the arguments choose a backend (the closed-form
/// checks here need f64).
fn fmfray(args: &[&str]) -> Output {
    let mut a: Vec<&str> = args.to_vec();
    if args.first() == Some(&"sweep") && !args.iter().any(|x| x.starts_with("--backend")) {
        a.extend(["--backend", "cpu"]);
    }
    fmfray_env(&a, &[])
}

fn fmfray_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fmfray"));
    c.args(args).current_dir(root()).env("NODEVICE_SELECT", "1");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}
fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// Parses the CSV into rows of numbers.
fn rows(csv: &str) -> Vec<Vec<f64>> {
    assert_eq!(csv.lines().next(), Some(HEADER));
    numbers(csv)
}

/// The rows of numbers under any header.
fn numbers(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// A failing run: non-zero exit, a message containing every `needles`, and no panic.
fn fails(args: &[&str], needles: &[&str]) {
    let o = fmfray(args);
    let e = stderr(&o);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(!e.contains("panicked"), "{args:?} panicked: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: '{n}' not in: {e}");
    }
    assert!(stdout(&o).is_empty(), "no partial output on stdout");
}

#[test]
fn sweep_shipped_satellites_with_defaults() {
    for mesh in ["meshes/box_wing.obj", "meshes/cubesat_3u_panels.obj"] {
        let o = fmfray(&["sweep", mesh]);
        assert!(o.status.success(), "{}", stderr(&o));
        let r = rows(&stdout(&o));
        assert_eq!(r.len(), 13, "default α grid -30:30:5");
        assert_eq!(r[0][0], -30.0);
        assert_eq!(r[12][0], 30.0);
        for row in &r {
            assert!(row.iter().all(|x| x.is_finite()));
            assert!(row[2] > 1.0 && row[2] < 20.0, "C_D {row:?}");
        }
        let e = stderr(&o);
        for needle in [
            "model sentman",
            "s = 8",
            "T∞ = 1000 K",
            "T_w = 300 K",
            "A_ref =",
            "L_ref =",
            "frontal area",
        ] {
            assert!(e.contains(needle), "echo lacks '{needle}': {e}");
        }
    }
}

#[test]
fn cube_matches_closed_form_through_the_cli() {
    let o = fmfray(&[
        "sweep",
        "meshes/cube.obj",
        "--alpha",
        "0",
        "--beta",
        "0,45",
        "--aref",
        "1",
        "-q",
    ]);
    assert!(o.status.success());
    let r = rows(&stdout(&o));
    assert!(
        (r[0][2] - 2.419071).abs() < 6e-7 && (r[1][2] - 3.112923).abs() < 6e-7,
        "{r:?}"
    );
    // Default A_ref of the cube is its frontal area, 1 m², and L_ref its length, 1 m.
    let o = fmfray(&["sweep", "meshes/cube.obj", "--alpha", "0"]);
    let r = rows(&stdout(&o));
    assert!((r[0][11] - 1.0).abs() < 1e-12 && (r[0][12] - 1.0).abs() < 1e-12);
}

#[test]
fn negative_ranges_parse_as_typed() {
    for args in [["--alpha", "-30:30:5"], ["--alpha=-30:30:5", "-q"]] {
        let mut a = vec!["sweep", "meshes/cube.obj", "--beta", "-10,10"];
        a.extend(args);
        let o = fmfray(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        let r = rows(&stdout(&o));
        assert_eq!(r.len(), 26);
        assert_eq!((r[0][0], r[0][1]), (-30.0, -10.0));
        assert_eq!((r[25][0], r[25][1]), (30.0, 10.0));
    }
}

#[test]
fn velocity_and_molar_mass_set_the_speed_ratio() {
    let o = fmfray(&[
        "sweep",
        "meshes/cube.obj",
        "--alpha",
        "0",
        "--velocity",
        "7800",
        "--molar-mass",
        "16",
        "--t-inf",
        "1000",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("s = 7.6510"), "{}", stderr(&o));
}

#[test]
fn json_carries_inputs_version_and_rows() {
    let o = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--format",
        "json",
        "--alpha",
        "0,10",
        "--material",
        "array:accommodation=0.9",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["fmfray_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["rows"].as_array().unwrap().len(), 2);
    assert_eq!(v["inputs"]["model"], "sentman");
    assert_eq!(v["inputs"]["materials"][1][0], "array");
    assert_eq!(v["inputs"]["materials"][1][1]["accommodation"], 0.9);
    assert_eq!(v["mesh"]["triangles"], 740);
    assert!(v["rows"][1]["cd"].as_f64().unwrap() > 0.0);
}

#[test]
fn per_material_parameters_change_the_answer() {
    let base = rows(&stdout(&fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "20",
        "-q",
    ])));
    let edit = rows(&stdout(&fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "20",
        "-q",
        "--material",
        "array:accommodation=0.5,t-wall=500",
    ])));
    assert!((base[0][2] - edit[0][2]).abs() > 1e-3);
}

#[test]
fn out_file_written_whole() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("db.csv");
    let o = fmfray(&[
        "sweep",
        "meshes/cube.obj",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success());
    assert!(stdout(&o).is_empty());
    assert_eq!(rows(&std::fs::read_to_string(&out).unwrap()).len(), 13);
    // A failing run leaves nothing behind.
    let bad = d.path().join("bad.csv");
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--t-wall",
            "-5",
            "--out",
            bad.to_str().unwrap(),
        ],
        &["--t-wall"],
    );
    assert!(!bad.exists());
    assert_eq!(
        std::fs::read_dir(d.path()).unwrap().count(),
        1,
        "no temporary files left"
    );
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--out",
            "/nonexistent-dir/db.csv",
        ],
        &["/nonexistent-dir/db.csv"],
    );
    // Checked before any work: one file for two outputs, an extension that contradicts --format.
    let x = d.path().join("x.png");
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--out",
            x.to_str().unwrap(),
            "--plot",
            x.to_str().unwrap(),
        ],
        &["--out and --plot both name"],
    );
    let json = d.path().join("db.json");
    fails(
        &["sweep", "meshes/cube.obj", "--out", json.to_str().unwrap()],
        &["--format json"],
    );
    assert!(!x.exists() && !json.exists());
    // A bad or unwritable --plot is found before the sweep, and the database is not written.
    let db = d.path().join("db2.csv");
    for (plot, needle) in [
        ("p.txt", ".png or .svg"),
        ("missing/p.png", "does not exist"),
    ] {
        let plot = d.path().join(plot);
        fails(
            &[
                "sweep",
                "meshes/cube.obj",
                "--out",
                db.to_str().unwrap(),
                "--plot",
                plot.to_str().unwrap(),
            ],
            &["--plot", needle],
        );
        assert!(!db.exists(), "{needle}");
    }
    // `--out /dev/stdout` reaches stdout (a pipe here) instead of being replaced by a file.
    #[cfg(target_os = "linux")]
    {
        let o = fmfray(&[
            "sweep",
            "meshes/cube.obj",
            "--alpha",
            "0",
            "--out",
            "/dev/stdout",
            "-q",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(rows(&stdout(&o)).len(), 1, "{}", stdout(&o));
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn bad_inputs_fail_cleanly() {
    let d = tempfile::tempdir().unwrap();
    let nan = write(
        d.path(),
        "nan.obj",
        "v 0 0 0\nv 1 0 NaN\nv 0 1 0\nf 1 2 3\n",
    );
    fails(&["sweep", &nan], &["nan.obj", "line 2", "non-finite"]);
    let empty = write(d.path(), "empty.obj", "");
    fails(&["sweep", &empty], &["empty.obj", "no triangles"]);
    fails(
        &["sweep", "meshes/does_not_exist.obj"],
        &["does_not_exist.obj"],
    );
    let cube = std::fs::read_to_string(root().join("meshes/cube.obj")).unwrap();
    let inward: String = cube
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(f) => {
                let w: Vec<&str> = f.split_whitespace().collect();
                format!("f {} {} {}\n", w[0], w[2], w[1])
            }
            None => format!("{l}\n"),
        })
        .collect();
    let inward = write(d.path(), "inward.obj", &inward);
    fails(&["sweep", &inward], &["inward.obj", "--flip-normals"]);
    assert!(
        fmfray(&["sweep", &inward, "--flip-normals", "-q", "--alpha", "0"])
            .status
            .success()
    );
    for bad in ["-30:30", "a:b:c", "30:-30:5", "0:10:0", "1,,2", "400"] {
        fails(&["sweep", "meshes/cube.obj", "--alpha", bad], &["--alpha"]);
    }
    fails(
        &["sweep", "meshes/cube.obj", "--t-inf", "-100"],
        &["--t-inf"],
    );
    fails(
        &["sweep", "meshes/cube.obj", "--t-wall", "-5"],
        &["--t-wall"],
    );
    fails(
        &["sweep", "meshes/cube.obj", "--accommodation", "1.5"],
        &["--accommodation"],
    );
    fails(
        &["sweep", "meshes/cube.obj", "--speed-ratio", "0"],
        &["--speed-ratio"],
    );
    fails(
        &["sweep", "meshes/cube.obj", "--model", "magic"],
        &["--model", "sentman"],
    );
    fails(&["sweep", "meshes/cube.obj", "--gas", "Xe"], &["--gas"]);
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--material",
            "gold:accommodation=0.5",
        ],
        &["--material", "default"],
    );
    fails(
        &["sweep", "meshes/cube.obj", "--ref-point", "1,2"],
        &["--ref-point"],
    );
    fails(&["sweep", "meshes/cube.obj", "--aref", "0"], &["--aref"]);
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--model",
            "cll",
            "--alpha-n",
            "0.9",
            "--gas",
            "Ar",
        ],
        &["Ar"],
    );
    fails(
        &["sweep", "meshes/cube.obj", "--shadow", "magic"],
        &["--shadow"],
    );
}

#[test]
fn info_reports_the_mesh() {
    let o = fmfray(&["info", "meshes/box_wing.obj"]);
    assert!(o.status.success());
    let s = stdout(&o);
    for n in [
        "triangles: 740",
        "total area: 14.800000000 m²",
        "closed: yes",
        "bus: 340 triangles",
        "array: 400 triangles",
        "enclosed volume: 1.200000000",
    ] {
        assert!(s.contains(n), "'{n}' not in {s}");
    }
    let o = fmfray(&["info", "meshes/cube.obj", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["triangles"], 12);
}

#[test]
fn mesh_generator_writes_loadable_obj() {
    let d = tempfile::tempdir().unwrap();
    let (out, stl) = (d.path().join("ico.obj"), d.path().join("ico.stl"));
    // OBJ or binary STL by extension.
    for p in [&out, &stl] {
        let o = fmfray(&[
            "mesh",
            "icosphere",
            "--level",
            "2",
            "--out",
            p.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = fmfray(&["info", out.to_str().unwrap()]);
    assert!(stdout(&o).contains("triangles: 320"));
    fails(&["mesh", "teapot"], &["KIND"]);
    // The STL reads back with the OBJ's topology and (f32) area, and `--timing` gives the load's
    // stages on stderr, results unchanged on stdout.
    assert_eq!(std::fs::metadata(&stl).unwrap().len(), 84 + 50 * 320);
    let o = fmfray(&["info", stl.to_str().unwrap(), "--timing"]);
    let (s, e) = (stdout(&o), stderr(&o));
    assert!(
        s.contains("triangles: 320") && s.contains("vertices: 162") && s.contains("closed: yes"),
        "{s}"
    );
    assert!(
        e.contains("timing: load")
            && ["read", "parse", "weld", "checks"]
                .iter()
                .all(|k| e.contains(k)),
        "{e}"
    );
    let area = |s: &str| -> f64 {
        s.lines()
            .find_map(|l| l.strip_prefix("total area: "))
            .unwrap()
            .trim_end_matches(" m²")
            .parse()
            .unwrap()
    };
    let obj_area = area(&stdout(&fmfray(&["info", out.to_str().unwrap()])));
    assert!((area(&s) - obj_area).abs() < 1e-6 * obj_area, "{s}");
    fails(
        &[
            "mesh",
            "cube",
            "--out",
            d.path().join("c.ply").to_str().unwrap(),
        ],
        &["--out", ".stl"],
    );
}

/// No adapter (`VK_ICD_FILENAMES=/nonexistent WGPU_BACKEND=vulkan`): `auto` gives the CPU answer
/// with a one-line notice; `gpu` fails with a clear message.
#[test]
fn backend_fallback_without_adapter() {
    let none = [
        ("VK_ICD_FILENAMES", "/nonexistent"),
        ("WGPU_BACKEND", "vulkan"),
    ];
    let args = ["sweep", "meshes/box_wing.obj", "--alpha", "0,20"];
    let cpu = fmfray_env(&[&args[..], &["--backend", "cpu", "-q"]].concat(), &none);
    let auto = fmfray_env(&[&args[..], &["--backend", "auto"]].concat(), &none);
    // `-q` silences the notice too (issue 13 item 8).
    let quiet = fmfray_env(&[&args[..], &["--backend", "auto", "-q"]].concat(), &none);
    assert!(
        quiet.status.success() && !stderr(&quiet).contains("using the CPU"),
        "{}",
        stderr(&quiet)
    );
    assert!(auto.status.success(), "{}", stderr(&auto));
    assert_eq!(
        stdout(&auto),
        stdout(&cpu),
        "auto must fall back to the f64 CPU answer"
    );
    let auto_err = stderr(&auto);
    let notice: Vec<&str> = auto_err
        .lines()
        .filter(|l| l.contains("using the CPU"))
        .collect();
    assert_eq!(notice.len(), 1, "one-line notice: {auto_err}");
    let why = if cfg!(feature = "gpu") {
        "no usable GPU"
    } else {
        "built without the `gpu` feature"
    };
    assert!(notice[0].contains(why), "{}", notice[0]);
    let gpu = fmfray_env(&[&args[..], &["--backend", "gpu"]].concat(), &none);
    assert!(!gpu.status.success());
    let e = stderr(&gpu);
    let why = if cfg!(feature = "gpu") {
        "no GPU adapter"
    } else {
        "built without the `gpu` feature"
    };
    assert!(
        e.contains(why) && e.contains("--backend cpu") && !e.contains("panicked"),
        "{e}"
    );
    if cfg!(feature = "gpu") {
        let bad = fmfray_env(
            &[&args[..], &["--backend", "gpu"]].concat(),
            &[("WGPU_ADAPTER_NAME", "no-such-adapter-xyz")],
        );
        assert!(!bad.status.success());
        assert!(
            stderr(&bad).contains("matches no adapter") && !stderr(&bad).contains("panicked"),
            "{}",
            stderr(&bad)
        );
    }
    fails(
        &["sweep", "meshes/cube.obj", "--backend", "tpu"],
        &["--backend"],
    );
}

/// With a GPU (lavapipe in CI), `--backend gpu` agrees with the CPU to 1e-5 of C_D and
/// `--timing` names every stage.
#[test]
fn gpu_backend_matches_cpu_through_the_cli() {
    let args = [
        "sweep",
        "meshes/cubesat_3u_panels.obj",
        "--alpha",
        "-20:20:10",
        "--beta",
        "0,15",
        "-q",
        "--model",
        "dria",
        "--accommodation",
        "0.9",
    ];
    let gpu = fmfray_env(
        &[&args[..], &["--backend", "gpu", "--timing"]].concat(),
        &[],
    );
    if !gpu.status.success() {
        assert_ne!(
            std::env::var("FMF_REQUIRE_GPU").as_deref(),
            Ok("1"),
            "FMF_REQUIRE_GPU=1 but: {}",
            stderr(&gpu)
        );
        eprintln!(
            "skipping gpu_backend_matches_cpu_through_the_cli: {}",
            stderr(&gpu)
        );
        return;
    }
    let cpu = fmfray_env(&[&args[..], &["--backend", "cpu"]].concat(), &[]);
    let (g, c) = (rows(&stdout(&gpu)), rows(&stdout(&cpu)));
    assert_eq!(g.len(), 10);
    for (a, b) in g.iter().zip(&c) {
        for k in 2..11 {
            assert!(
                (a[k] - b[k]).abs() <= 1e-5 * b[2].abs(),
                "column {k}: {} vs {}",
                a[k],
                b[k]
            );
        }
    }
    let t = stderr(&gpu);
    for stage in [
        "load",
        "setup",
        "upload",
        "shadow",
        "dispatch",
        "readback",
        "total",
        "backend gpu",
    ] {
        assert!(t.contains(stage), "timing lacks {stage}: {t}");
    }
}

/// Every shadow method runs through the CLI; on the box-wing at α = 20°, β = −30° each one
/// lowers C_D below the back-face rule, and bad shadow options fail cleanly.
#[test]
fn shadow_methods_through_the_cli() {
    let base = [
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "20",
        "--beta",
        "-30",
        "--model",
        "newton",
        "-q",
    ];
    let none = rows(&stdout(&fmfray(&base)))[0][2];
    for method in ["panel", "raycast", "map"] {
        let o = fmfray(&[&base[..], &["--shadow", method]].concat());
        assert!(o.status.success(), "{method}: {}", stderr(&o));
        let cd = rows(&stdout(&o))[0][2];
        assert!(
            cd < none - 0.02,
            "{method}: C_D {cd} vs back-face rule {none}"
        );
    }
    let o = fmfray(
        &[
            &base[..],
            &["--shadow", "raycast", "--shadow-samples", "64"],
        ]
        .concat(),
    );
    assert!(o.status.success());
    fails(
        &[
            &base[..],
            &["--shadow", "raycast", "--shadow-samples", "10"],
        ]
        .concat(),
        &["--shadow-samples", "perfect square"],
    );
    fails(
        &[&base[..], &["--shadow", "map", "--map-res", "100000"]].concat(),
        &["--map-res"],
    );
}

#[test]
fn bench_shadow_prints_a_table() {
    let o = fmfray(&[
        "bench-shadow",
        "meshes/box_wing.obj",
        "--attitudes",
        "2",
        "--backend",
        "cpu",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.starts_with("| mesh | triangles | method | ms/attitude"),
        "{s}"
    );
    for m in ["| none |", "| panel |", "| raycast |", "| map-cpu |"] {
        assert!(s.contains(m), "{m} missing: {s}");
    }
}

#[test]
fn env_command_formats() {
    let o = fmfray(&[
        "env",
        "--altitude-km",
        "400",
        "--f107",
        "150",
        "--f107a",
        "150",
        "--ap",
        "4",
        "--lat",
        "60",
        "--lon",
        "-70",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    for n in [
        "density ρ = 2.40019e-12 kg/m³",
        "T∞ = 1098.25 K",
        "M̄ = 17.67",
        "speed ratio s = 7.54",
        "Knudsen number",
    ] {
        assert!(s.contains(n), "'{n}' not in {s}");
    }
    let o = fmfray(&["env", "--profile", "150:600:50", "--format", "csv"]);
    let csv = stdout(&o);
    assert_eq!(csv.lines().count(), 11, "{csv}");
    assert!(csv.starts_with("altitude_km,rho_kg_m3,t_k"));
    let o = fmfray(&[
        "env",
        "--altitude-km",
        "300",
        "--date",
        "2024-05-10T12:00:00Z",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v[0]["indices_source"].as_str().unwrap().contains("record"));
    let o = fmfray(&["env", "--altitude-km", "120"]);
    assert!(stdout(&o).contains("not free-molecular"));
    fails(&["env", "--altitude-km", "20"], &["--altitude-km"]);
    fails(
        &["env", "--altitude-km", "300", "--date", "yesterday"],
        &["--date"],
    );
    // A profile takes the date (the altitudes are the profile's); a sweep without an altitude
    // refuses one.
    let o = fmfray(&[
        "env",
        "--profile",
        "200:300:100",
        "--date",
        "2014-06-01",
        "--format",
        "csv",
    ]);
    assert_eq!(stdout(&o).lines().count(), 3, "{}", stdout(&o));
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--alpha",
            "0",
            "--date",
            "2014-06-01",
        ],
        &["--date", "--altitude-km as well"],
    );
    fails(
        &["env", "--altitude-km", "300", "--date", "1900-01-01"],
        &["record", "--f107"],
    );
    fails(
        &["env", "--altitude-km", "300", "--f107", "100"],
        &["--f107"],
    );
}

/// `sweep` from the atmosphere: dimensional columns equal q A_ref C (and q A_ref L_ref C_m).
#[test]
fn sweep_with_atmosphere_gives_newtons() {
    let o = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--altitude-km",
        "300",
        "--f107",
        "150",
        "--f107a",
        "150",
        "--ap",
        "15",
        "--alpha",
        "-10:10:5",
        "--format",
        "json",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let q = v["inputs"]["environment"]["dynamic_pressure"]
        .as_f64()
        .unwrap();
    let (aref, lref) = (
        v["inputs"]["reference"]["area"].as_f64().unwrap(),
        v["inputs"]["reference"]["length"].as_f64().unwrap(),
    );
    for (row, d) in v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .zip(v["dimensional"].as_array().unwrap())
    {
        let cd = row["cd"].as_f64().unwrap();
        assert!((d[0].as_f64().unwrap() - q * aref * cd).abs() <= 1e-12 * q * aref * cd);
        assert!(
            (d[4].as_f64().unwrap() - q * aref * lref * row["cmy"].as_f64().unwrap()).abs()
                <= 1e-15
        );
    }
    let o = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--altitude-km",
        "300",
        "--alpha",
        "0",
        "-q",
    ]);
    assert!(stdout(&o)
        .lines()
        .next()
        .unwrap()
        .ends_with("aproj_m2,fd_n,fs_n,fl_n,mx_nm,my_nm,mz_nm"));
    let o = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--altitude-km",
        "110",
        "--alpha",
        "0",
        "-q",
    ]);
    assert!(stderr(&o).contains("Kn =") && stderr(&o).contains("not free-molecular"));
    fails(
        &["sweep", "meshes/box_wing.obj", "--species", "each"],
        &["--altitude-km"],
    );
    fails(
        &[
            "sweep",
            "meshes/box_wing.obj",
            "--altitude-km",
            "300",
            "--species",
            "some",
        ],
        &["--species"],
    );
    fails(
        &[
            "sweep",
            "meshes/box_wing.obj",
            "--altitude-km",
            "300",
            "--speed-ratio",
            "5",
        ],
        &["cannot be used"],
    );
}

/// Per-species vs mean gas (docs/physics.md §4.9) for the shipped satellite at 200, 400 and
/// 600 km: a small but real difference, growing with altitude as He and H gain weight.
#[test]
fn per_species_versus_mean_gas() {
    let mut diffs = Vec::new();
    for h in ["200", "400", "600"] {
        let cd = |species: &str| {
            let o = fmfray(&[
                "sweep",
                "meshes/cubesat_3u_panels.obj",
                "--altitude-km",
                h,
                "--alpha",
                "0",
                "--species",
                species,
                "--model",
                "dria",
                "--accommodation-model",
                "goodman",
                "-q",
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            rows(
                &stdout(&o)
                    .replace(",fd_n,fs_n,fl_n,mx_nm,my_nm,mz_nm", "")
                    .lines()
                    .map(|l| l.split(',').take(14).collect::<Vec<_>>().join(","))
                    .collect::<Vec<_>>()
                    .join("\n"),
            )[0][2]
        };
        let (mean, each) = (cd("mean"), cd("each"));
        let d = (each - mean) / mean;
        eprintln!("cubesat_3u_panels, DRIA + Goodman, {h} km: C_D mean gas {mean:.5}, per species {each:.5} ({d:+.3e})");
        assert!(d.abs() > 1e-5 && d.abs() < 0.1, "{h} km: {d}");
        diffs.push(d.abs());
    }
    assert!(
        diffs[2] > diffs[0],
        "the difference grows with altitude: {diffs:?}"
    );
}

/// `auto` takes a hardware adapter, or falls back to the f64 CPU path (identical output) with
/// one line saying why: no adapter, or only a software one such as lavapipe.
#[test]
fn auto_backend_prefers_hardware_or_exact_cpu() {
    let args = ["sweep", "meshes/cubesat_3u_panels.obj", "--alpha", "0,15"];
    let auto = fmfray_env(&[&args[..], &["--backend", "auto"]].concat(), &[]);
    assert!(auto.status.success(), "{}", stderr(&auto));
    let e = stderr(&auto);
    if e.contains("only a software GPU adapter")
        || e.contains("no usable GPU")
        || e.contains("built without")
    {
        let cpu = fmfray_env(&[&args[..], &["--backend", "cpu"]].concat(), &[]);
        assert_eq!(stdout(&auto), stdout(&cpu));
        assert_eq!(
            e.lines().filter(|l| l.contains("using the CPU")).count(),
            1,
            "{e}"
        );
    } else {
        assert!(
            e.contains("backend gpu"),
            "auto must say which backend it chose: {e}"
        );
    }
}

/// `fmfray stability` on the shipped L/D = 5 cylinder with the centre of mass at x_cg/L = 0.3:
/// C_mα within 1 % of docs/physics.md §7.3's −6.9724 /rad, trim at 0, and the §9 conditions.
#[test]
fn stability_command() {
    let o = fmfray(&[
        "stability",
        "meshes/cylinder_ld5.obj",
        "--cog",
        "1.0,0,0",
        "--inertia",
        "20,21,21",
        "--aref",
        "0.7853981633974483",
        "--lref",
        "1",
        "--accommodation",
        "0.8",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let cma = v["cm_alpha"].as_f64().unwrap();
    assert!((cma + 6.9724).abs() < 0.01 * 6.9724, "C_mα = {cma}");
    assert_eq!(v["trim_alpha_deg"].as_f64(), Some(0.0));
    assert_eq!(v["conditions"].as_array().unwrap().len(), 7);
    let o = fmfray(&[
        "stability",
        "meshes/cylinder_ld5.obj",
        "--cog",
        "1.0,0,0",
        "--inertia",
        "20,21,21",
        "--altitude-km",
        "300",
    ]);
    let t = stdout(&o);
    // The verdict says what it covers (the conditions, at the mean q).
    assert!(
        t.contains("a_p =") && t.contains("verdict (the conditions above, mean q):"),
        "{t}"
    );
    fails(
        &[
            "stability",
            "meshes/cube.obj",
            "--cog",
            "0,0,0",
            "--inertia",
            "1,1,5",
        ],
        &["--inertia", "triangle"],
    );
    fails(
        &[
            "stability",
            "meshes/cube.obj",
            "--cog",
            "0,0",
            "--inertia",
            "1,1,1",
        ],
        &["--cog"],
    );
}

#[test]
fn response_command() {
    // k2 = (Ix − Iz)/Iy > 0: gravity gradient alone keeps pitch bounded; then k2 = 0 with
    // a_p = 0.25 puts pitch at half the orbit rate, the Mathieu resonance of a day/night q.
    let o = fmfray(&[
        "response",
        "--inertia",
        "2,3,1.5",
        "--orbits",
        "2",
        "--samples-per-orbit",
        "100",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(s.starts_with("orbit,theta_deg,phi_deg,psi_deg"));
    assert_eq!(s.lines().count(), 202);
    // An initial pitch rate alone: θ(τ) = (θ̇₀/ω) sin(ωτ) with ω = sqrt(3k2), k2 = 0.5/3; at
    // 360 deg/orbit θ̇₀ = 1 rad per unit τ, so the amplitude is 1/ω rad.
    let o = fmfray(&[
        "response",
        "--inertia",
        "2,3,1.5",
        "--initial-deg",
        "0,0,0",
        "--initial-rates",
        "360,0,0",
        "--orbits",
        "3",
        "--samples-per-orbit",
        "2000",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let peak = stdout(&o)
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap().abs())
        .fold(0.0, f64::max);
    let expect = (1.0 / 0.5f64.sqrt()).to_degrees();
    assert!((peak - expect).abs() < 1e-3 * expect, "{peak} vs {expect}");
    assert!(
        stderr(&o).contains("Floquet") && stderr(&o).contains("bounded"),
        "{}",
        stderr(&o)
    );
    let o = fmfray(&[
        "response",
        "--inertia",
        "1,1.5,1",
        "--a-p",
        "0.25",
        "--q-orbit",
        "day-night:3",
        "--orbits",
        "1",
    ]);
    // The multipliers say what they cover: q as it varies around the orbit.
    assert!(
        stderr(&o)
            .contains("pitch Floquet multipliers over one orbit, q varying day to night (ratio 3)")
            && stderr(&o).contains("growing"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("roll–yaw Floquet"));
    fails(&["response", "--inertia", "1,2"], &["--inertia"]);
    fails(
        &[
            "response",
            "--inertia",
            "2,3,1.5",
            "--q-orbit",
            "day-night:0.5",
        ],
        &["--q-orbit", "R ≥ 1"],
    );
    fails(
        &[
            "response",
            "--inertia",
            "2,3,1.5",
            "--q-orbit",
            "atmosphere",
        ],
        &["--q-orbit", "--altitude-km"],
    );
}

/// `fmfray dumping`: torque capacity per axis is q A_ref L_ref × the extreme C_M over the offsets,
/// and the momentum per orbit is that torque times the orbit period.
#[test]
fn dumping_command() {
    let o = fmfray(&[
        "dumping",
        "meshes/cubesat_3u_panels.obj",
        "--cog",
        "0,0,0",
        "--altitude-km",
        "300",
        "--offset-limit",
        "5",
        "--steps",
        "5",
        "--mass",
        "4",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let (q, period) = (v["q_pa"].as_f64().unwrap(), v["period_s"].as_f64().unwrap());
    let pitch = &v["axes"][1];
    let t = pitch["max_torque_nm"]
        .as_f64()
        .unwrap()
        .abs()
        .max(pitch["min_torque_nm"].as_f64().unwrap().abs());
    assert!(
        (pitch["momentum_per_orbit_nms"].as_f64().unwrap() - t * period).abs()
            < 1e-12 * t * period + 1e-18
    );
    assert!(t > 0.0 && q > 0.0 && (5000.0..6000.0).contains(&period));
    // A ±5° pitch offset gives |C_m| ≈ 0.1 (C_mα ≈ −1.27 /rad): torque ≈ q A L · 0.11.
    let r = &v["reference"];
    let cm = t / (q * r["area"].as_f64().unwrap() * r["length"].as_f64().unwrap());
    assert!((0.05..0.2).contains(&cm), "|C_m| = {cm}");
    assert!(v["delta_v_per_year_m_s"][1].as_f64().is_some());
    fails(
        &["dumping", "meshes/cubesat_3u_panels.obj", "--cog", "0,0,0"],
        &["--altitude-km"],
    );
    fails(
        &[
            "dumping",
            "meshes/cubesat_3u_panels.obj",
            "--cog",
            "0,0,0",
            "--altitude-km",
            "300",
            "--mass",
            "-1",
        ],
        &["--mass"],
    );
}

/// `fmfray tpmc`: the sweep's columns plus errors and counts; the closed-form cube through the
/// CLI within 3σ; `--compare` prints the side-by-side table; per-panel loads; clear errors.
#[test]
fn tpmc_command() {
    let o = fmfray(&[
        "tpmc",
        "meshes/cube.obj",
        "--alpha",
        "0",
        "--beta",
        "0,45",
        "--particles",
        "200000",
        "--seed",
        "5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert_eq!(
        header,
        format!("{HEADER},cd_err,cs_err,cl_err,cx_err,cy_err,cz_err,cmx_err,cmy_err,cmz_err,particles,rays,multi_hit_frac")
    );
    let r: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // docs/physics.md §6.5 cube, Sentman α_E = 1, τ_w = 0.3, s = 8 (the CLI defaults).
    for (row, exact) in r.iter().zip([2.419071, 3.112923]) {
        assert!(
            (row[2] - exact).abs() < 3.0 * row[14],
            "{} ± {} vs {exact}",
            row[2],
            row[14]
        );
        assert_eq!(row[23], 200000.0);
        assert_eq!(row[25], 0.0, "a convex body has no multiple hits");
    }
    let e = stderr(&o);
    assert!(
        e.contains("M casts/s") && e.contains("hits per particle"),
        "{e}"
    );
    // The up-front estimate (a pilot of 3000 particles, before the run) and the measured time:
    // a guide within a factor of 20 either way even on a loaded test machine.
    let between = |a: &str, b: &str| -> f64 {
        let l = e
            .lines()
            .find(|l| l.contains(a) && l.contains(b))
            .unwrap_or_else(|| panic!("{e}"));
        let rest = &l[l.find(a).unwrap() + a.len()..];
        rest[..rest.find(b).unwrap()].trim().parse().unwrap()
    };
    let estimate = between("tpmc: about", " s on");
    let measured = between("ray casts in", " s =");
    assert!(
        e.contains("estimated from a pilot of 3000 particles"),
        "{e}"
    );
    assert!(
        estimate > measured / 20.0 && estimate < measured * 20.0,
        "estimate {estimate} s, measured {measured} s"
    );

    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("db.csv");
    let panels = dir.path().join("panels.csv");
    // The V-groove, specular and hyperthermal, 100k particles, writing per-panel loads to `out`.
    let groove = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "tpmc",
            "meshes/v_groove_90.obj",
            "--model",
            "maxwell",
            "--accommodation",
            "0",
            "--speed-ratio",
            "10000",
            "--particles",
            "100000",
            "--panel-out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        fmfray(&args)
    };
    let o = groove(
        &panels,
        &[
            "--aref",
            "2.8284271247461903",
            "--compare",
            "--out",
            db.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    assert!(table.contains("| C_D panel | C_D TPMC | Δ/σ |"), "{table}");
    let row = table.lines().last().unwrap();
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    let panel_cd: f64 = cells[3].parse().unwrap();
    let tpmc_cd: f64 = cells[4].split(' ').next().unwrap().parse().unwrap();
    assert!(
        (panel_cd - 2.0).abs() < 1e-3 && (tpmc_cd - 4.0).abs() < 5e-3,
        "{row}"
    );
    assert!(std::fs::read_to_string(&db).unwrap().starts_with(HEADER));
    let p = std::fs::read_to_string(&panels).unwrap();
    let mut lines = p.lines();
    assert_eq!(
        lines.next(),
        Some("panel,material,area_m2,cfx_area,cfy_area,cfz_area,cp,ctau,hits")
    );
    // Specular hyperthermal: each inner panel carries c_p ≈ 4γ² = 2 from the first hit plus
    // the same again from the second (both hits at 45°), so c_p ≈ 4; the back faces carry nothing.
    let mut loaded = 0;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let hits: u64 = f[8].parse().unwrap();
        if hits > 0 {
            let cp: f64 = f[6].parse().unwrap();
            assert!((cp - 4.0).abs() < 0.25, "{l}");
            loaded += 1;
        }
    }
    assert_eq!(
        loaded, 64,
        "the 64 inner triangles are hit, the 64 outer ones not"
    );
    // The same loads as VTK cell data for ParaView.
    let vtk = dir.path().join("groove.vtk");
    let o = groove(&vtk, &["-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = parse_legacy_vtk(&std::fs::read_to_string(&vtk).unwrap());
    let (cp, hits) = (&v.arrays["cp"], &v.arrays["tpmc_hits"]);
    assert_eq!(hits.iter().filter(|&&h| h > 0.0).count(), 64);
    for (c, h) in cp.iter().zip(hits) {
        if *h > 0.0 {
            assert!((c - 4.0).abs() < 0.25, "{c}");
        } else {
            assert_eq!(*c, 0.0);
        }
    }
    fails(
        &["tpmc", "meshes/cube.obj", "--panel-out", "x.txt"],
        &["--panel-out", ".csv, .vtu or .vtk"],
    );

    fails(
        &["tpmc", "meshes/cube.obj", "--model", "newton"],
        &["--model", "scattering kernel"],
    );
    fails(
        &["tpmc", "meshes/cube.obj", "--particles", "10"],
        &["--particles", "at least 640"],
    );
    fails(
        &[
            "tpmc",
            "meshes/cube.obj",
            "--alpha",
            "0,5",
            "--panel-out",
            "x.csv",
        ],
        &["--panel-out", "single attitude"],
    );
}

/// A legacy ASCII VTK file read by a parser written here (independent of vtkio's reader):
/// points, triangle cells, and every cell-data array by name.
struct LegacyVtk {
    points: Vec<[f64; 3]>,
    cells: Vec<[usize; 3]>,
    arrays: std::collections::HashMap<String, Vec<f64>>,
}

fn parse_legacy_vtk(text: &str) -> LegacyVtk {
    let mut t = text.split_whitespace().peekable();
    let mut out = LegacyVtk {
        points: vec![],
        cells: vec![],
        arrays: Default::default(),
    };
    let num = |t: &mut std::iter::Peekable<std::str::SplitWhitespace>| -> f64 {
        t.next().unwrap().parse().unwrap()
    };
    let mut n_cells = 0;
    while let Some(tok) = t.next() {
        match tok {
            "POINTS" => {
                let n = num(&mut t) as usize;
                t.next();
                out.points = (0..n)
                    .map(|_| [num(&mut t), num(&mut t), num(&mut t)])
                    .collect();
            }
            "CELLS" => {
                n_cells = num(&mut t) as usize;
                t.next();
                for _ in 0..n_cells {
                    assert_eq!(num(&mut t), 3.0, "triangles only");
                    out.cells.push([
                        num(&mut t) as usize,
                        num(&mut t) as usize,
                        num(&mut t) as usize,
                    ]);
                }
            }
            "CELL_TYPES" => {
                let n = num(&mut t) as usize;
                for _ in 0..n {
                    assert_eq!(num(&mut t), 5.0, "VTK_TRIANGLE");
                }
            }
            "SCALARS" => {
                let name = t.next().unwrap().to_string();
                t.next();
                t.next();
                assert_eq!(t.next(), Some("LOOKUP_TABLE"));
                t.next();
                let v = (0..n_cells).map(|_| num(&mut t)).collect();
                out.arrays.insert(name, v);
            }
            "VECTORS" => {
                let name = t.next().unwrap().to_string();
                t.next();
                let v = (0..3 * n_cells).map(|_| num(&mut t)).collect();
                out.arrays.insert(name, v);
            }
            _ => {}
        }
    }
    out
}

/// `fmfray panels`: VTK cell data read back (a parser written here for the legacy file, vtkio
/// for the XML one) agrees with the sweep's own numbers: Σ A_i (force per area)_i = A_ref C_F.
#[test]
fn panels_vtk_fields_match_the_sweep() {
    let d = tempfile::tempdir().unwrap();
    let (vtk, vtu) = (d.path().join("p.vtk"), d.path().join("p.vtu"));
    let common = [
        "meshes/box_wing.obj",
        "--alpha",
        "20",
        "--beta",
        "30",
        "--shadow",
        "raycast",
        "--model",
        "dria",
        "--accommodation",
        "0.9",
    ];
    for out in [&vtk, &vtu] {
        let mut args = vec!["panels"];
        args.extend(common);
        args.extend(["--out", out.to_str().unwrap()]);
        let o = fmfray(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let mut args = vec!["sweep"];
    args.extend(common);
    args.extend(["--aref", "1"]);
    let sweep = rows(&stdout(&fmfray(&args)));
    let (cx, cy, cz) = (sweep[0][5], sweep[0][6], sweep[0][7]);
    let v = parse_legacy_vtk(&std::fs::read_to_string(&vtk).unwrap());
    assert_eq!(v.points.len(), 304);
    assert_eq!(v.cells.len(), 740);
    let f = &v.arrays["force_per_area_body"];
    let mut sum = [0.0; 3];
    for (i, c) in v.cells.iter().enumerate() {
        let [a, b, e] = c.map(|k| glam::DVec3::from_array(v.points[k]));
        let area = 0.5 * (b - a).cross(e - a).length();
        for k in 0..3 {
            sum[k] += area * f[3 * i + k];
        }
    }
    for (s, c) in sum.iter().zip([cx, cy, cz]) {
        assert!((s - c).abs() < 1e-9 * cx.abs(), "Σ A f = {s} vs sweep {c}");
    }
    let lit = &v.arrays["lit_fraction"];
    assert!(lit.iter().all(|&x| (0.0..=1.0).contains(&x)));
    assert!(
        lit.iter().any(|&x| x < 1.0),
        "the bus shadows part of an array here"
    );
    let inc = &v.arrays["incidence_deg"];
    assert!(inc.iter().all(|&x| (0.0..=180.0).contains(&x)));
    for name in ["cp", "ctau", "material_id", "force_per_area_mesh"] {
        assert!(v.arrays.contains_key(name), "{name}");
    }
    // Shadowed panels carry nothing: f = 0 ⇒ c_p = c_τ = 0.
    for (i, &l) in lit.iter().enumerate() {
        if l == 0.0 {
            assert_eq!(v.arrays["cp"][i], 0.0);
        }
    }
    // The XML file, read by vtkio, holds the same cells and values.
    use vtkio::model::{Attribute, DataSet, Piece};
    let x = vtkio::Vtk::import(&vtu).unwrap();
    let DataSet::UnstructuredGrid { pieces, .. } = x.data else {
        panic!("not an unstructured grid")
    };
    let Piece::Inline(p) = &pieces[0] else {
        panic!("not inline")
    };
    assert_eq!(p.cells.num_cells(), 740);
    let cp = p
        .data
        .cell
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == "cp" => d.data.clone().cast_into::<f64>(),
            _ => None,
        })
        .unwrap();
    for (a, b) in cp.iter().zip(&v.arrays["cp"]) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-30), "{a} vs {b}");
    }
}

fn png_size(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// `sweep --plot`, `plot` (PNG and SVG) and `render` write images that decode, at the asked size,
/// with content; `tpmc --plot` draws error bars from its database.
#[test]
fn plots_and_renders_decode() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_string_lossy().into_owned();
    let o = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "-20:20:5",
        "--beta",
        "0,20",
        "--out",
        &p("db.csv"),
        "--plot",
        &p("db.png"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (w, h, px) = png_size(Path::new(&p("db.png")));
    assert_eq!((w, h), (1200, 900));
    let ink = px.chunks(3).filter(|c| c != &[255, 255, 255]).count();
    assert!(
        ink > (w * h / 50) as usize,
        "the plot has content: {ink} pixels"
    );
    let o = fmfray(&[
        "plot",
        &p("db.csv"),
        "--out",
        &p("db.svg"),
        "--size",
        "800x600",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(p("db.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("width=\"800\"") && svg.contains("height=\"600\"")
    );
    for label in [
        "C_D [–]",
        "C_L [–]",
        "C_S [–]",
        "C_m (pitch) [–]",
        "α [deg]",
        "β = 0°",
        "β = 20°",
    ] {
        assert!(svg.contains(label), "{label} missing");
    }
    let o = fmfray(&[
        "tpmc",
        "meshes/cube.obj",
        "--alpha",
        "0,10,20",
        "--particles",
        "20000",
        "--plot",
        &p("tpmc.svg"),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(p("tpmc.svg")).unwrap();
    assert!(svg.contains("± 1σ"));
    let o = fmfray(&[
        "render",
        "meshes/cubesat_3u_panels.obj",
        "--alpha",
        "10",
        "--beta",
        "10",
        "--view",
        "30,20",
        "--size",
        "400",
        "--out",
        &p("cp.png"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (w, h, _) = png_size(Path::new(&p("cp.png")));
    assert!(w > 400 && w <= 400 + 200 && h >= 300, "{w}×{h}");
}

/// `fmfray run`: a case reproduces the command line exactly (golden: the same bytes), records
/// itself in JSON, and every shipped case expands to valid commands; one runs end to end.
#[test]
fn run_case_files() {
    let d = tempfile::tempdir().unwrap();
    let root = root();
    let case = format!(
        "# test case\nmesh = \"{}\"\nmodel = \"sentman\"\naccommodation = 0.9\nmaterials = {{ array = {{ accommodation = 0.8 }} }}\naref = 1.5\n\n[sweep]\nalpha = [-10, 0, 10]\nbeta = \"0,5\"\nshadow = \"raycast\"\nbackend = \"cpu\"\nout = \"db.csv\"\n\n[panels]\nalpha = 10\nout = \"p.vtk\"\n",
        root.join("meshes/box_wing.obj").display()
    );
    let case_path = write(d.path(), "case.toml", &case);
    let out_dir = d.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let o = fmfray(&[
        "run",
        &case_path,
        "--out-dir",
        out_dir.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let direct = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--model",
        "sentman",
        "--accommodation",
        "0.9",
        "--material",
        "array:accommodation=0.8",
        "--aref",
        "1.5",
        "--alpha",
        "-10,0,10",
        "--beta",
        "0,5",
        "--shadow",
        "raycast",
        "--backend",
        "cpu",
    ]);
    assert_eq!(
        std::fs::read_to_string(out_dir.join("db.csv")).unwrap(),
        stdout(&direct),
        "the case gives exactly the command line's database"
    );
    assert!(std::fs::read_to_string(out_dir.join("p.vtk"))
        .unwrap()
        .contains("CELL_DATA 740"));
    // JSON records the case.
    let json_case = case.replace("out = \"db.csv\"", "out = \"db.json\"\nformat = \"json\"");
    let json_path = write(d.path(), "json.toml", &json_case);
    let o = fmfray(&[
        "run",
        &json_path,
        "--out-dir",
        out_dir.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("db.json")).unwrap()).unwrap();
    assert_eq!(v["inputs"]["case"]["file"], json_path.as_str());
    assert_eq!(v["inputs"]["case"]["contents"]["sweep"]["beta"], "0,5");
    // Every shipped mesh has a case, and every case builds (every key checked) without running.
    let cases = root.join("cases");
    for m in std::fs::read_dir(root.join("meshes")).unwrap() {
        let name = m.unwrap().path();
        if name.extension().is_some_and(|e| e == "obj") {
            let c = cases.join(format!(
                "{}.toml",
                name.file_stem().unwrap().to_string_lossy()
            ));
            assert!(c.exists(), "no example case for {}", name.display());
            let o = fmfray(&["run", c.to_str().unwrap(), "--dry-run"]);
            assert!(o.status.success(), "{}: {}", c.display(), stderr(&o));
            assert!(stdout(&o).starts_with("[sweep]\n"), "{}", stdout(&o));
        }
    }
    let shipped = d.path().join("shipped");
    std::fs::create_dir(&shipped).unwrap();
    let o = fmfray(&[
        "run",
        "cases/box_wing.toml",
        "--out-dir",
        shipped.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "box_wing_db.csv",
        "box_wing_db.png",
        "box_wing_panels.vtu",
        "box_wing_cp.png",
        "box_wing_tpmc.csv",
        "box_wing_srp.csv",
        "box_wing_orbit.csv",
        "box_wing_orbit.png",
    ] {
        assert!(shipped.join(f).metadata().unwrap().len() > 300, "{f}");
    }
    // The [srp] section: the Sun's angles as lists, its own optical materials, the shared
    // shadow method.
    let dry = stdout(&fmfray(&["run", "cases/box_wing.toml", "--dry-run"]));
    let srp = dry
        .split("\n\n")
        .find(|s| s.starts_with("[srp]\n"))
        .expect("an [srp] section");
    for part in [
        "sun_beta = [0, 45]",
        "shadow = \"raycast\"   # shared",
        "materials = { array = { diffuse = 0.15, specular = 0.05 }, bus = { diffuse = 0.2, specular = 0.6 } }",
    ] {
        assert!(srp.contains(part), "{part} not in {srp}");
    }
    assert!(
        !srp.contains("\n  alpha = "),
        "the sweep's angles stay in [sweep]: {srp}"
    );
    assert!(
        stdout(&o).contains("| C_D panel | C_D TPMC |"),
        "the tpmc section compares"
    );
}

/// Bad visual and case inputs: clear errors and no output file left behind.
#[test]
fn visual_and_case_errors() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_string_lossy().into_owned();
    fails(
        &[
            "render",
            "meshes/cube.obj",
            "--field",
            "heat",
            "--out",
            &p("x.png"),
        ],
        &["--field", "heat", "cp, ctau, lit"],
    );
    fails(
        &[
            "render",
            "meshes/cube.obj",
            "--field",
            "pressure",
            "--out",
            &p("x.png"),
        ],
        &["--altitude-km"],
    );
    fails(
        &["render", "meshes/cube.obj", "--out", &p("x.svg")],
        &["--out", ".png"],
    );
    fails(
        &["panels", "meshes/cube.obj", "--out", &p("x.txt")],
        &[".vtu", ".vtk"],
    );
    fails(
        &[
            "panels",
            "meshes/cube.obj",
            "--out",
            "/nonexistent/dir/p.vtu",
        ],
        &["/nonexistent/dir"],
    );
    fails(
        &[
            "render",
            "meshes/cube.obj",
            "--out",
            "/nonexistent/dir/r.png",
        ],
        &["/nonexistent/dir"],
    );
    let csv = write(d.path(), "db.csv", "alpha_deg,beta_deg,cd\n0,0,2\n");
    fails(
        &["plot", &csv, "--out", &p("x.png")],
        &["db.csv:1", "no column 'cl'"],
    );
    let csv = write(
        d.path(),
        "db2.csv",
        "alpha_deg,beta_deg,cd,cs,cl,cmy\n0,0,2,0,0,0\n5,0,2.1,0,x,0\n",
    );
    fails(&["plot", &csv, "--out", &p("x.png")], &["db2.csv:3", "'x'"]);
    let bad = write(
        d.path(),
        "bad.toml",
        "mesh = \"m.obj\"\n[sweep\nalpha = 1\n",
    );
    fails(&["run", &bad], &["bad.toml", "malformed TOML", "line 2"]);
    let unknown = write(
        d.path(),
        "unknown.toml",
        &format!(
            "mesh = \"{}\"\n[sweep]\nalpha = 1\nspeed-ration = 8\nout = \"db.csv\"\n",
            root().join("meshes/cube.obj").display()
        ),
    );
    fails(
        &["run", &unknown, "--out-dir", d.path().to_str().unwrap()],
        &[
            "unknown.toml",
            "[sweep] takes no key 'speed_ration'",
            "speed_ratio",
        ],
    );
    // Typed values: a point is three numbers, a command line's mini-language is named.
    let typed = write(
        d.path(),
        "typed.toml",
        &format!(
            "mesh = \"{}\"\n[sweep]\nref_point = \"0.1,0,0\"\nout = \"db.csv\"\n",
            root().join("meshes/cube.obj").display()
        ),
    );
    fails(
        &["run", &typed],
        &[
            "typed.toml",
            "[sweep]",
            "invalid ref_point = \"0.1,0,0\": three finite numbers [x, y, z]",
        ],
    );
    // A job's own check, run from a case, names the case's key, not the flag.
    let cold = write(
        d.path(),
        "cold.toml",
        &format!(
            "mesh = \"{}\"\nt_wall = -5\n[sweep]\nalpha = 0\nout = \"db.csv\"\n",
            root().join("meshes/cube.obj").display()
        ),
    );
    let e = stderr(&fmfray(&[
        "run",
        &cold,
        "--out-dir",
        d.path().to_str().unwrap(),
    ]));
    assert!(
        e.contains("cold.toml: [sweep]: invalid t_wall = -5") && !e.contains("--t-wall"),
        "{e}"
    );
    let renamed = write(
        d.path(),
        "renamed.toml",
        "mesh = \"x.obj\"\nmaterial = [\"array:accommodation=0.8\"]\n[sweep]\n",
    );
    fails(
        &["run", &renamed],
        &["renamed.toml", "'material' is written materials = {NAME"],
    );
    let shared = write(
        d.path(),
        "shared.toml",
        "mesh = \"x.obj\"\nparticle = 5\n[sweep]\n",
    );
    fails(&["run", &shared], &["unknown key 'particle'"]);
    let names: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names
            .iter()
            .all(|n| n.ends_with(".toml") || n.ends_with(".csv") && n.starts_with("db")),
        "no output files: {names:?}"
    );
}

/// `stability --map --cog-scan --response`: the σ_x–σ_z map (PNG at its size), the centre-of-mass
/// scan (table, neutral point, SVG plot) and the response with q from the atmosphere along the
/// orbit (CSV, plot, Floquet multipliers for pitch and roll–yaw).
#[test]
fn stability_map_scan_and_response() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_string_lossy().into_owned();
    let o = fmfray(&[
        "stability",
        "meshes/cylinder_ld5.obj",
        "--cog",
        "1,0,0",
        "--inertia",
        "2,25,25",
        "--aref",
        "0.7853981633974483",
        "--lref",
        "1",
        "--altitude-km",
        "400",
        "--inclination",
        "51.6",
        "--map",
        &p("map.png"),
        "--cog-scan=-1.5:1.5:0.5",
        "--cog-scan-plot",
        &p("scan.svg"),
        "--response",
        &p("resp.csv"),
        "--response-plot",
        &p("resp.png"),
        "--q-orbit",
        "atmosphere",
        "--orbits",
        "3",
        "--samples-per-orbit",
        "400",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("centre-of-mass scan"), "{text}");
    // Mid-length of the closed cylinder (mesh x = 0) is the neutral point (docs/physics.md §7.3).
    let np: f64 = text
        .lines()
        .find(|l| l.starts_with("neutral point"))
        .and_then(|l| l.split("x = ").nth(1))
        .and_then(|v| v.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(np.abs() < 1e-6, "neutral point {np}");
    assert!(text.contains("pitch Floquet") && text.contains("roll–yaw Floquet"));
    let (w, h, _) = png_size(Path::new(&p("map.png")));
    assert_eq!((w, h), (1400, 700));
    let svg = std::fs::read_to_string(p("scan.svg")).unwrap();
    assert!(svg.contains("C_mα") && svg.contains("neutral point"));
    let csv = std::fs::read_to_string(p("resp.csv")).unwrap();
    assert!(csv.starts_with("orbit,theta_deg,phi_deg,psi_deg\n"));
    assert_eq!(csv.lines().count(), 3 * 400 + 2);
    assert_eq!(png_size(Path::new(&p("resp.png"))).0, 1000);
    fails(
        &[
            "stability",
            "meshes/cube.obj",
            "--cog",
            "0,0,0",
            "--inertia",
            "1,1,1",
            "--cog-scan-plot",
            &p("x.png"),
        ],
        &["--cog-scan"],
    );
}

/// `dumping --array`: the box-wing's two wings turned in opposite senses about their span axis
/// give equal and opposite roll torques at ±θ and nothing in pitch or yaw (the body is symmetric);
/// turned together they give no torque at all. Bad specs name what is wrong.
#[test]
fn dumping_with_array_angles() {
    let run = |arrays: &[&str]| {
        let mut args = vec![
            "dumping",
            "meshes/box_wing.obj",
            "--cog",
            "0,0,0",
            "--altitude-km",
            "300",
            "--steps",
            "7",
            "--array-limit",
            "30",
            "--format",
            "json",
        ];
        for a in arrays {
            args.extend(["--array", a]);
        }
        let o = fmfray(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str::<serde_json::Value>(&stdout(&o)).unwrap()
    };
    let diff = run(&[
        "array@y>0:axis=0,1,0:point=0,0,0",
        "array@y<0:axis=0,1,0:point=0,0,0:sense=-1",
    ]);
    let axes = diff["axes"].as_array().unwrap();
    let (hi, lo) = (
        axes[0]["max_torque_nm"].as_f64().unwrap(),
        axes[0]["min_torque_nm"].as_f64().unwrap(),
    );
    assert!(hi > 1e-5 && (hi + lo).abs() < 1e-9 * hi, "roll {hi} / {lo}");
    assert_eq!(axes[0]["max_at_deg"][0].as_f64().unwrap().abs(), 30.0);
    for k in [1, 2] {
        assert!(axes[k]["max_torque_nm"].as_f64().unwrap().abs() < 1e-12 * hi);
    }
    assert!(diff["control"].as_str().unwrap().contains("array angle"));
    let together = run(&["array:axis=0,1,0:point=0,0,0"]);
    for k in 0..3 {
        let t = &together["axes"][k];
        assert!(t["max_torque_nm"].as_f64().unwrap().abs() < 1e-12 * hi);
        assert!(t["min_torque_nm"].as_f64().unwrap().abs() < 1e-12 * hi);
    }
    for (spec, needle) in [
        ("solar:axis=0,1,0:point=0,0,0", "no material 'solar'"),
        ("array@q>0:axis=0,1,0:point=0,0,0", "'q>0'"),
        ("array:point=0,0,0", "axis= is missing"),
        ("array@z>0:axis=0,1,0:point=0,0,0", "selects no panels"),
        ("array:axis=0,1,0:point=0,0,0:sense=2", "sense is 1 or -1"),
    ] {
        fails(
            &[
                "dumping",
                "meshes/box_wing.obj",
                "--cog",
                "0,0,0",
                "--altitude-km",
                "300",
                "--array",
                spec,
            ],
            &["--array", needle],
        );
    }
}

/// Runs `args` with `--backend gpu`; `None` (skipped, reason printed) when no adapter is usable
/// and FMF_REQUIRE_GPU is not 1.
fn on_gpu(test: &str, args: &[&str]) -> Option<Output> {
    let o = fmfray_env(&[args, &["--backend", "gpu"]].concat(), &[]);
    if !o.status.success() && stderr(&o).contains("no GPU adapter") {
        assert_ne!(
            std::env::var("FMF_REQUIRE_GPU").as_deref(),
            Ok("1"),
            "FMF_REQUIRE_GPU=1 but: {}",
            stderr(&o)
        );
        eprintln!("skipping {test}: {}", stderr(&o));
        return None;
    }
    assert!(o.status.success(), "{args:?} --backend gpu: {}", stderr(&o));
    Some(o)
}

/// `--shadow raycast --backend gpu` (the ray engine) gives the CPU's coefficients to 1e-5 of
/// C_D through `sweep`, and `panels`, `stability` accept the backend.
#[test]
fn gpu_raycast_shadows_through_the_cli() {
    let args = [
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "-20:40:20",
        "--beta",
        "-30,0,45",
        "--shadow",
        "raycast",
        "-q",
    ];
    let Some(gpu) = on_gpu("gpu_raycast_shadows_through_the_cli", &args) else {
        return;
    };
    let cpu = fmfray(&[&args[..], &["--backend", "cpu"]].concat());
    let (g, c) = (rows(&stdout(&gpu)), rows(&stdout(&cpu)));
    assert_eq!(g.len(), 12);
    for (a, b) in g.iter().zip(&c) {
        for k in 2..14 {
            assert!(
                (a[k] - b[k]).abs() <= 1e-5 * b[2].abs(),
                "α={} β={} column {k}: {} vs {}",
                b[0],
                b[1],
                a[k],
                b[k]
            );
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let at = [
        "meshes/box_wing.obj",
        "--alpha",
        "20",
        "--beta",
        "-30",
        "--shadow",
        "raycast",
    ];
    for (command, file) in [("panels", "p.vtu"), ("render", "r.png")] {
        let out = dir.path().join(file);
        let args = [&[command][..], &at, &["--out", out.to_str().unwrap(), "-q"]].concat();
        on_gpu("gpu_raycast_shadows_through_the_cli", &args);
        assert!(std::fs::metadata(&out).unwrap().len() > 1000, "{command}");
    }
    on_gpu(
        "gpu_raycast_shadows_through_the_cli",
        &[
            "stability",
            "meshes/box_wing.obj",
            "--cog",
            "0,0,0",
            "--inertia",
            "20,21,21",
            "--shadow",
            "raycast",
        ],
    );
    // Dumping rebuilds the shadows for every array angle: the GPU gives the CPU's table.
    let dumping = [
        "dumping",
        "meshes/box_wing.obj",
        "--cog",
        "0.1,0,0",
        "--shadow",
        "raycast",
        "--array",
        "array@y>0:axis=0,1,0:point=0,0,0",
        "--steps",
        "3",
        "--altitude-km",
        "300",
        "--format",
        "json",
    ];
    let g = on_gpu("gpu_raycast_shadows_through_the_cli", &dumping).unwrap();
    let c = fmfray(&[&dumping[..], &["--backend", "cpu"]].concat());
    assert!(c.status.success(), "{}", stderr(&c));
    let (g, c): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&g.stdout).unwrap(),
        serde_json::from_slice(&c.stdout).unwrap(),
    );
    let nums = |v: &serde_json::Value| -> Vec<f64> {
        fn walk(v: &serde_json::Value, out: &mut Vec<f64>) {
            match v {
                serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
                serde_json::Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
                serde_json::Value::Object(o) => o.values().for_each(|x| walk(x, out)),
                _ => {}
            }
        }
        let mut out = Vec::new();
        walk(v, &mut out);
        out
    };
    let (ng, nc) = (nums(&g["axes"]), nums(&c["axes"]));
    assert!(!nc.is_empty() && ng.len() == nc.len(), "{g}");
    // Each value to 1e-5 of itself (torques ~1e-4 N·m, momenta, drag, angles), 1e-12 absolute
    // for the ones that vanish by symmetry.
    for (a, b) in ng.iter().zip(&nc) {
        assert!(
            (a - b).abs() <= 1e-5 * b.abs() + 1e-12,
            "dumping GPU {a} vs CPU {b}"
        );
    }
}

/// `tpmc --backend gpu` writes the CPU's columns with results within 3 combined σ, and its
/// `--panel-out` loads (recorded on the device) sum to the database's C_D.
#[test]
fn gpu_tpmc_through_the_cli() {
    let args = [
        "tpmc",
        "meshes/box_wing.obj",
        "--alpha",
        "0",
        "--beta",
        "0,45",
        "--particles",
        "200000",
        "-q",
    ];
    let Some(gpu) = on_gpu("gpu_tpmc_through_the_cli", &args) else {
        return;
    };
    let cpu = fmfray(&[&args[..], &["--backend", "cpu"]].concat());
    assert!(cpu.status.success(), "{}", stderr(&cpu));
    let (g, c) = (stdout(&gpu), stdout(&cpu));
    assert_eq!(g.lines().next(), c.lines().next(), "same columns");
    let parse = |s: &str| -> Vec<Vec<f64>> {
        s.lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect()
    };
    for (a, b) in parse(&g).iter().zip(&parse(&c)) {
        let s = (a[14] * a[14] + b[14] * b[14]).sqrt();
        assert!(
            (a[2] - b[2]).abs() <= 3.0 * s,
            "C_D {} vs {} (σ {s})",
            a[2],
            b[2]
        );
        assert_eq!(a[23], 200000.0);
    }
    let dir = tempfile::tempdir().unwrap();
    let loads = dir.path().join("loads.csv");
    let one = fmfray(&[
        "tpmc",
        "meshes/box_wing.obj",
        "--particles",
        "100000",
        "--backend",
        "gpu",
        "--panel-out",
        loads.to_str().unwrap(),
        "-q",
    ]);
    assert!(one.status.success(), "{}", stderr(&one));
    let db = stdout(&one);
    let row: Vec<f64> = db
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // The loads' x force (body frame) over q, summed, is C_X · A_ref.
    let text = std::fs::read_to_string(&loads).unwrap();
    let (mut fx, mut hits) = (0.0, 0.0);
    for l in text.lines().skip(1) {
        let v: Vec<&str> = l.split(',').collect();
        let area: f64 = v[2].parse().unwrap();
        fx += v[3].parse::<f64>().unwrap() * area;
        hits += v[8].parse::<f64>().unwrap();
    }
    assert!(hits > 10_000.0, "{hits} hits");
    assert!(
        (fx / row[11] - row[5]).abs() <= 1e-5 * row[2],
        "Σ loads x {} vs C_X·A_ref {}",
        fx,
        row[5] * row[11]
    );
}

/// A closed pipe ends the program quietly (SIGPIPE, as `head` users expect), never with a panic
/// (exit 101) on the next write to stdout or stderr.
#[cfg(unix)]
#[test]
fn closed_pipe_ends_quietly() {
    use std::io::{BufRead, BufReader};
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_fmfray"))
        .args([
            "sweep",
            "meshes/box_wing.obj",
            "--backend",
            "cpu",
            "--alpha",
            "-90:90:0.5",
            "--beta",
            "-90:90:5",
        ])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("alpha_deg"));
    drop(child.stderr.take());
    // stdout and stderr are closed now: the next write must not panic.
    let status = child.wait().unwrap();
    assert_ne!(status.code(), Some(101), "panicked on a closed pipe");
    assert!(
        status.success() || status.signal() == Some(libc_sigpipe()),
        "unexpected status {status:?}"
    );
}

#[cfg(unix)]
fn libc_sigpipe() -> i32 {
    13 // SIGPIPE on Linux and the BSDs
}

/// Issue 13, item 1: extreme but parseable inputs end with an error naming the input, never a
/// database of NaN or inf with exit 0; nothing is written.
#[test]
fn non_finite_results_are_never_written() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("db.csv");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--speed-ratio", "1e-300"], "--speed-ratio"),
        (vec!["--t-inf", "1e-300"], "--t-inf"),
        (vec!["--t-wall", "1e155"], "--t-wall = 1e155"),
        (
            vec!["--aref", "1e-320"],
            "--aref = 1e-320: a reference area from 1e-18 to 1e18 m²",
        ),
        (
            vec!["--lref", "1e300"],
            "--lref = 1e300: a reference length from 1e-9 to 1e9 m",
        ),
        (
            vec!["--velocity", "1e300"],
            "--velocity/--molar-mass/--t-inf = 1e300/15.9994/1000, giving s = 9.8",
        ),
        (vec!["--scale", "1e300"], "--scale"),
        (vec!["--arg-latitude", "nan"], "--arg-latitude"),
        (
            vec!["--altitude-km", "300", "--arg-latitude", "nan"],
            "--arg-latitude",
        ),
    ] {
        let mut a = vec![
            "sweep",
            "meshes/cube.obj",
            "--alpha",
            "0,30",
            "--out",
            o,
            "-q",
        ];
        a.extend(&args);
        fails(&a, &[needle]);
        assert!(!out.exists(), "{args:?} wrote {o}");
    }
    fails(
        &["info", "meshes/cube.obj", "--scale", "1e200"],
        &["spans 1e200 m", "--scale"],
    );
}

/// Issue 13, item 7: requests beyond a stated bound are refused up front with the size and the
/// bound; inputs that are not regular files are refused before they are read.
#[test]
fn work_is_bounded_up_front() {
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--alpha",
            "-180:180:0.01",
            "--beta",
            "-180:180:0.1",
        ],
        &["36001 × 3601 = 129639601 attitudes", "at most 4000000"],
    );
    fails(
        &["mesh", "cylinder", "--segments", "100000000"],
        &["--segments", "1048576"],
    );
    fails(
        &["tpmc", "meshes/cube.obj", "--particles", "100000000000"],
        &["--particles", "1e9"],
    );
    fails(
        &["bench-shadow", "--attitudes", "1000000"],
        &["--attitudes", "1 to 1000"],
    );
    fails(
        &[
            "response",
            "--inertia",
            "1,2,3",
            "--a-p",
            "1e12",
            "--a-y",
            "1",
        ],
        &["integration steps", "bound 2e7"],
    );
    let d = tempfile::tempdir().unwrap();
    let folder = d.path().join("case.toml");
    std::fs::create_dir(&folder).unwrap();
    fails(&["run", folder.to_str().unwrap()], &["not a regular file"]);
    let db = d.path().join("db.csv");
    std::fs::create_dir(&db).unwrap();
    let png = d.path().join("p.png");
    fails(
        &["plot", db.to_str().unwrap(), "--out", png.to_str().unwrap()],
        &["not a regular file"],
    );
    // A TOML error quotes at most a short excerpt of a long line.
    let long = d.path().join("long.toml");
    std::fs::write(
        &long,
        format!(
            "mesh = \"meshes/cube.obj\"\nmodel = [{}\n",
            "1, ".repeat(5000)
        ),
    )
    .unwrap();
    let o = fmfray(&["run", long.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("malformed TOML") && e.lines().all(|l| l.chars().count() < 400),
        "{e}"
    );
}

/// Issue 17: `-q/--quiet` is one global flag: every command takes it, before or after the
/// command name, and with it a successful run prints nothing on stderr (these runs have no
/// warnings).
#[test]
fn every_command_takes_the_global_quiet_flag() {
    let d = tempfile::tempdir().unwrap();
    let p = |name: &str| d.path().join(name).to_str().unwrap().to_string();
    let (db, vtu, png, plot, obj) = (
        p("db.csv"),
        p("p.vtu"),
        p("r.png"),
        p("plot.svg"),
        p("m.obj"),
    );
    let o = fmfray(&[
        "sweep",
        "meshes/cube.obj",
        "--alpha",
        "0,10",
        "--out",
        &db,
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let commands: Vec<Vec<&str>> = vec![
        vec!["info", "meshes/cube.obj"],
        vec!["sweep", "meshes/cube.obj", "--alpha", "0"],
        vec!["mesh", "cube", "--out", &obj],
        vec!["env", "--altitude-km", "300"],
        vec![
            "stability",
            "meshes/cubesat_3u_panels.obj",
            "--cog",
            "0,0,0",
            "--inertia",
            "1,2,3",
        ],
        vec![
            "response",
            "--inertia",
            "1,2,3",
            "--a-p",
            "1",
            "--a-y",
            "1",
            "--orbits",
            "0.1",
        ],
        vec![
            "dumping",
            "meshes/cubesat_3u_panels.obj",
            "--cog",
            "0,0,0",
            "--altitude-km",
            "300",
        ],
        vec![
            "tpmc",
            "meshes/cube.obj",
            "--alpha",
            "0",
            "--particles",
            "2000",
        ],
        vec!["panels", "meshes/cube.obj", "--out", &vtu],
        vec!["plot", &db, "--out", &plot],
        vec!["render", "meshes/cube.obj", "--out", &png],
        vec!["run", "cases/cube.toml", "--dry-run"],
    ];
    for args in &commands {
        for before in [true, false] {
            let mut a: Vec<&str> = if before { vec!["-q"] } else { vec![] };
            a.extend(args.iter().copied());
            if !before {
                a.push("--quiet");
            }
            let o = fmfray(&a);
            assert!(o.status.success(), "{a:?}: {}", stderr(&o));
            assert_eq!(stderr(&o), "", "{a:?} printed on stderr");
        }
    }
}

/// The SVG's texts, the legend boxes (the translucent white rectangles) and the plotted points
/// (markers, and the vertices of the 2-px curves, sampled along each segment) that lie outside
/// every legend sample line.
struct Svg {
    texts: Vec<String>,
    legends: Vec<[f64; 4]>,
    points: Vec<(f64, f64)>,
}

fn read_svg(path: &Path) -> Svg {
    let s = std::fs::read_to_string(path).unwrap();
    let attr = |tag: &str, name: &str| -> Option<f64> {
        let tag = format!(" {tag}");
        let k = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        tag[k..].split('"').next()?.parse().ok()
    };
    let texts = s
        .split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..t.find("</text>")?];
            Some(body.trim().replace("&amp;", "&"))
        })
        .collect();
    let tags = |name: &str| -> Vec<&str> {
        s.split(&format!("<{name} "))
            .skip(1)
            .map(|t| &t[..t.find('>').unwrap_or(t.len())])
            .collect()
    };
    let legends: Vec<[f64; 4]> = tags("rect")
        .into_iter()
        .filter(|t| t.contains("opacity=\"0.85\""))
        .map(|t| {
            let (x, y) = (attr(t, "x").unwrap(), attr(t, "y").unwrap());
            [
                x,
                y,
                x + attr(t, "width").unwrap(),
                y + attr(t, "height").unwrap(),
            ]
        })
        .collect();
    let inside = |p: (f64, f64)| {
        legends
            .iter()
            .any(|b| p.0 >= b[0] && p.0 <= b[2] && p.1 >= b[1] && p.1 <= b[3])
    };
    let mut points: Vec<(f64, f64)> = tags("circle")
        .into_iter()
        .map(|t| (attr(t, "cx").unwrap(), attr(t, "cy").unwrap()))
        .collect();
    for t in tags("polyline") {
        if !t.contains("stroke-width=\"2\"") {
            continue;
        }
        let k = t.find("points=\"").unwrap() + 8;
        let v: Vec<(f64, f64)> = t[k..]
            .split('"')
            .next()
            .unwrap()
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        // A legend's own sample line lies wholly inside its box.
        if v.iter().all(|&p| inside(p)) {
            continue;
        }
        for s in v.windows(2) {
            for k in 0..=8 {
                let f = k as f64 / 8.0;
                points.push((
                    s[0].0 + f * (s[1].0 - s[0].0),
                    s[0].1 + f * (s[1].1 - s[0].1),
                ));
            }
        }
    }
    Svg {
        texts,
        legends,
        points,
    }
}

/// Issue 17: the database plot, the centre-of-mass scan and a divergent response, decoded from
/// SVG: tick labels are round and short (no `e-17`, no trailing zeros, zero as `0`), no legend box
/// covers a plotted point or curve, and the divergent response stays within ±30° with the
/// crossing marked and the Floquet growth stated.
#[test]
fn pictures_have_clean_ticks_free_legends_and_honest_responses() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n);
    let o = fmfray(&[
        "sweep",
        "meshes/cubesat_3u_panels.obj",
        "--alpha=-30:30:5",
        "--beta",
        "0,10,20",
        "--plot",
        p("db.svg").to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fmfray(&[
        "stability",
        "meshes/cylinder_ld5.obj",
        "--cog",
        "1,0,0",
        "--inertia",
        "2,25,25",
        "--altitude-km",
        "400",
        "--cog-scan=-1.5:1.5:0.25",
        "--cog-scan-plot",
        p("scan.svg").to_str().unwrap(),
        "--map",
        p("map.svg").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fmfray(&[
        "response",
        "--inertia",
        "1,2,3",
        "--a-p",
        "1",
        "--a-y",
        "1",
        "--orbits",
        "3",
        "--plot",
        p("resp.svg").to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for (name, legends) in [("db.svg", 4), ("scan.svg", 1), ("resp.svg", 3)] {
        let svg = read_svg(&p(name));
        assert_eq!(svg.legends.len(), legends, "{name}: legend boxes");
        assert!(
            svg.points.len() > 50,
            "{name}: {} plotted points",
            svg.points.len()
        );
        let numbers: Vec<&String> = svg
            .texts
            .iter()
            .filter(|t| t.parse::<f64>().is_ok())
            .collect();
        assert!(numbers.len() > 10, "{name}: tick labels {numbers:?}");
        for t in &numbers {
            let mantissa = t.split('e').next().unwrap();
            let trailing_zero = mantissa.contains('.') && mantissa.ends_with('0');
            let rounding_noise = ["e-15", "e-16", "e-17", "e-18"]
                .iter()
                .any(|n| t.contains(n));
            assert!(!(trailing_zero || rounding_noise), "{name}: tick label {t}");
            assert!(
                t.as_str() == "0" || t.parse::<f64>().unwrap() != 0.0,
                "{name}: {t}"
            );
        }
        assert!(
            numbers.iter().any(|t| t.as_str() == "0"),
            "{name}: no 0 tick"
        );
        for b in &svg.legends {
            for q in &svg.points {
                assert!(
                    !(q.0 >= b[0] - 1.0
                        && q.0 <= b[2] + 1.0
                        && q.1 >= b[1] - 1.0
                        && q.1 <= b[3] + 1.0),
                    "{name}: legend {b:?} covers plotted point {q:?}"
                );
            }
        }
    }
    // The stability map's legends cover neither panel's body mark (the 3-px cross).
    let map = std::fs::read_to_string(p("map.svg")).unwrap();
    let legends = read_svg(&p("map.svg")).legends;
    assert_eq!(legends.len(), 2);
    let marks: Vec<(f64, f64)> = map
        .split("<polyline ")
        .filter(|t| t.contains("stroke-width=\"3\""))
        .flat_map(|t| {
            let k = t.find("points=\"").unwrap() + 8;
            t[k..]
                .split('"')
                .next()
                .unwrap()
                .split_whitespace()
                .map(|q| {
                    let (x, y) = q.split_once(',').unwrap();
                    (x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap())
                })
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(marks.len(), 8, "two crosses of two strokes");
    for b in &legends {
        for q in &marks {
            assert!(
                !(q.0 >= b[0] && q.0 <= b[2] && q.1 >= b[1] && q.1 <= b[3]),
                "map legend {b:?} covers the body mark {q:?}"
            );
        }
    }
    // The divergent response: every angle tick within ±30°, the crossing in the legends and the
    // growth per orbit under the title.
    let resp = read_svg(&p("resp.svg"));
    let text = resp.texts.join("\n");
    assert_eq!(
        text.matches("leaves ±30° (small-angle limit) at").count(),
        3,
        "{text}"
    );
    assert!(
        text.contains("pitch: largest Floquet multiplier |λ| = 7228"),
        "{text}"
    );
    let ticks: Vec<f64> = resp.texts.iter().filter_map(|t| t.parse().ok()).collect();
    assert!(ticks.iter().all(|v| v.abs() <= 30.0), "{ticks:?}");
}

/// Issue 16: `sweep --shard K/N` computes contiguous parts of the attitude list and `merge`
/// joins them — given in any order — into the whole run's database byte for byte, as CSV and
/// as JSON (with ray-cast shadows and NRLMSISE-00, so every input is recorded); missing,
/// repeated or foreign parts are refused.
#[test]
fn shards_merge_into_the_whole_run() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    let base = [
        "sweep",
        "meshes/box_wing.obj",
        "--alpha=-20:20:5",
        "--beta",
        "0,10,20",
        "--shadow",
        "raycast",
        "--altitude-km",
        "300",
        "--backend",
        "cpu",
        "-q",
    ];
    let run = |extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend(extra);
        let o = fmfray(&a);
        assert!(o.status.success(), "{a:?}: {}", stderr(&o));
        stdout(&o)
    };
    let whole_csv = run(&[]);
    let whole_json = run(&["--format", "json"]);
    let n = 4;
    let parts: Vec<String> = (1..=n).map(|k| p(&format!("part{k}.json"))).collect();
    for (k, path) in parts.iter().enumerate() {
        let shard = format!("{}/{n}", k + 1);
        run(&["--shard", &shard, "--format", "json", "--out", path]);
    }
    let shuffled = [&parts[2], &parts[0], &parts[3], &parts[1]];
    let mut args = vec!["merge"];
    args.extend(shuffled.iter().map(|s| s.as_str()));
    let o = fmfray(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), whole_csv, "merged CSV");
    args.extend(["--format", "json"]);
    let o = fmfray(&args);
    assert_eq!(stdout(&o), whole_json, "merged JSON");
    // Refused: a missing part, a part twice, a part of another run, a whole run, bad shards.
    fails(
        &["merge", &parts[0], &parts[1], &parts[2]],
        &["3 of 4 parts"],
    );
    fails(
        &["merge", &parts[0], &parts[0], &parts[1], &parts[2]],
        &["part 2"],
    );
    let other = p("other.json");
    let o = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--alpha=-20:20:5",
        "--beta",
        "0,10,20",
        "--shadow",
        "raycast",
        "--altitude-km",
        "310",
        "--backend",
        "cpu",
        "-q",
        "--shard",
        "2/4",
        "--format",
        "json",
        "--out",
        &other,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    fails(
        &["merge", &parts[0], &other, &parts[2], &parts[3]],
        &["other inputs"],
    );
    let whole = p("whole.json");
    std::fs::write(&whole, &whole_json).unwrap();
    fails(&["merge", &whole], &["not a part"]);
    fails(
        &["sweep", "meshes/cube.obj", "--shard", "0/3"],
        &["--shard"],
    );
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--alpha",
            "0,1",
            "--shard",
            "1/3",
        ],
        &["N ≤ 2"],
    );
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--shard",
            "1/2",
            "--plot",
            &p("x.png"),
        ],
        &["--plot"],
    );
    // TPMC: the streams stay keyed by the attitude's index in the whole grid, so the merged
    // CSV is the whole run's byte for byte (its JSON differs only in the wall time).
    let tpmc = [
        "tpmc",
        "meshes/box_wing.obj",
        "--alpha",
        "0,10,20",
        "--beta",
        "0,45",
        "--particles",
        "20000",
        "--backend",
        "cpu",
        "-q",
    ];
    let o = fmfray(&tpmc);
    assert!(o.status.success(), "{}", stderr(&o));
    let whole = stdout(&o);
    let tparts: Vec<String> = (1..=3).map(|k| p(&format!("tpmc{k}.json"))).collect();
    for (k, path) in tparts.iter().enumerate() {
        let mut a = tpmc.to_vec();
        let shard = format!("{}/3", k + 1);
        a.extend(["--shard", &shard, "--format", "json", "--out", path]);
        let o = fmfray(&a);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = fmfray(&["merge", &tparts[1], &tparts[2], &tparts[0]]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), whole, "merged TPMC CSV");
    fails(
        &["merge", &tparts[0], &parts[1], &tparts[2]],
        &["parts of 3"],
    );
    let mut a = tpmc.to_vec();
    a.extend(["--shard", "1/2", "--compare"]);
    fails(&a, &["--compare"]);
}

/// `fmfray srp`: the sweep's columns with the forces at P = Φ/c, per-material optical
/// properties, per-panel VTK, and the bad inputs refused with what to do.
#[test]
fn srp_command_writes_the_sweeps_columns_at_the_suns_pressure() {
    let d = tempfile::tempdir().unwrap();
    let vtk = d.path().join("srp.vtk");
    let o = fmfray(&[
        "srp",
        "meshes/box_wing.obj",
        "--sun-alpha",
        "-30:30:30",
        "--sun-beta",
        "0,60",
        "--diffuse",
        "0.1",
        "--material",
        "array:specular=0.6,diffuse=0.2",
        "--shadow",
        "raycast",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let header = text.lines().next().unwrap();
    assert_eq!(header, format!("{HEADER},fd_n,fs_n,fl_n,mx_nm,my_nm,mz_nm"));
    let p = fmfray::srp::pressure(fmfray::srp::SOLAR_FLUX_1AU, 1.0);
    let mut n = 0;
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (cd, aref, lref, fd, mx) = (v[2], v[11], v[12], v[14], v[17]);
        assert!(cd > 0.0, "the light pushes along its travel: {line}");
        assert!((fd - p * aref * cd).abs() <= 1e-15 * fd.abs(), "{line}");
        assert!(
            (mx - p * aref * lref * v[8]).abs() <= 1e-15 * mx.abs().max(1e-30),
            "{line}"
        );
        n += 1;
    }
    assert_eq!(n, 6);
    // Per-panel fields at one attitude, in Pa.
    let o = fmfray(&[
        "srp",
        "meshes/box_wing.obj",
        "--sun-alpha",
        "20",
        "--panel-out",
        vtk.to_str().unwrap(),
        "--distance-au",
        "2",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let body = std::fs::read_to_string(&vtk).unwrap();
    assert!(body.contains("pressure_pa") && body.contains("lit_fraction"));
    assert!(
        body.contains(&format!("pressure_pa={}", p / 4.0)),
        "P at 2 AU in the title"
    );
    for (args, needles) in [
        (
            vec!["--material", "panel:specular=0.5"],
            vec!["--material", "bus, array"],
        ),
        (
            vec!["--material", "array:specular=0.7,diffuse=0.4"],
            vec![
                "invalid --specular + --diffuse (material array) = 1.1",
                "at most 1",
            ],
        ),
        (
            vec!["--material", "array:albedo=0.3"],
            vec!["specular and diffuse"],
        ),
        (vec!["--diffuse", "1.5"], vec!["invalid --diffuse = 1.5"]),
        (vec!["--solar-flux=-1"], vec!["--solar-flux", "0 < Φ ≤ 1e5"]),
        (
            vec!["--sun-alpha", "0,10", "--panel-out", "x.vtk"],
            vec!["--panel-out", "a single attitude"],
        ),
        (
            vec!["--sun-alpha", "abc"],
            vec!["invalid --sun-alpha = abc"],
        ),
        (
            vec!["--sun-beta", "0:400:1"],
            vec!["invalid --sun-beta = 181"],
        ),
    ] {
        let mut a = vec!["srp", "meshes/box_wing.obj"];
        a.extend(args);
        fails(&a, &needles);
    }
}

/// A sweep over altitude (`--altitude-km a,b` / `start:end:step`, `--activity`): each block of
/// rows equals the sweep at that altitude alone, byte for byte, with `fmfray env`'s
/// environment beside it; the activity levels are ECSS's indices; lists are refused where one
/// altitude is meant.
#[test]
fn sweeps_over_altitude_equal_separate_runs_with_the_environment_beside_them() {
    let base = [
        "sweep",
        "meshes/cubesat_3u_panels.obj",
        "--alpha",
        "0,15",
        "--beta",
        "0,10",
        "--shadow",
        "raycast",
        "--activity",
        "low",
        "--date",
        "2014-06-01",
        "-q",
    ];
    let mut args = base.to_vec();
    args.extend(["--altitude-km", "200:400:200"]);
    let o = fmfray(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!("altitude_km,{HEADER},rho_kg_m3,t_inf_k,s,q_pa,fd_n,fs_n,fl_n,mx_nm,my_nm,mz_nm")
    );
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), 8);
    for (k, h) in ["200", "400"].iter().enumerate() {
        let mut one = base.to_vec();
        one.extend(["--altitude-km", h]);
        let single = stdout(&fmfray(&one));
        let env = stdout(&fmfray(&[
            "env",
            "--altitude-km",
            h,
            "--activity",
            "low",
            "--date",
            "2014-06-01",
            "--format",
            "csv",
        ]));
        let e: Vec<&str> = env.lines().nth(1).unwrap().split(',').collect();
        // env's columns: altitude_km, rho_kg_m3, t_k, …, s (8), q_pa (9).
        let (rho, t, s, q) = (e[1], e[2], e[8], e[9]);
        for (i, row) in single.lines().skip(1).enumerate() {
            let v: Vec<&str> = row.split(',').collect();
            let got: Vec<&str> = body[k * 4 + i].split(',').collect();
            assert_eq!(got[0], *h);
            assert_eq!(got[1..15], v[..14], "coefficients at {h} km");
            assert_eq!(got[19..], v[14..], "forces at {h} km");
            let num = |x: &str| x.parse::<f64>().unwrap();
            for (g, want, what) in [
                (got[15], rho, "ρ"),
                (got[16], t, "T∞"),
                (got[17], s, "s"),
                (got[18], q, "q"),
            ] {
                assert_eq!(num(g), num(want), "{what} at {h} km");
            }
        }
    }
    // --activity high is F10.7 = F10.7A = 250, Ap = 45.
    let j: serde_json::Value = serde_json::from_str(&stdout(&fmfray(&[
        "env",
        "--altitude-km",
        "300",
        "--activity",
        "high",
        "--format",
        "json",
    ])))
    .unwrap();
    assert_eq!(
        (
            j[0]["f107"].as_f64(),
            j[0]["f107a"].as_f64(),
            j[0]["ap"].as_f64()
        ),
        (Some(250.0), Some(250.0), Some(45.0))
    );
    // Issue 32 item 10: one definition of a level, echoed as the user gave it; the default
    // indices are not called a level.
    let source = |extra: &[&str]| -> String {
        let mut a = vec!["env", "--altitude-km", "300", "--format", "json"];
        a.extend_from_slice(extra);
        let j: serde_json::Value = serde_json::from_str(&stdout(&fmfray(&a))).unwrap();
        j[0]["indices_source"].as_str().unwrap().to_string()
    };
    assert_eq!(
        source(&["--activity", "moderate"]),
        "activity moderate (ECSS-E-ST-10-04C: F10.7 = F10.7A = 140, Ap = 15)"
    );
    let default = source(&[]);
    assert!(
        default.contains("150") && !default.contains("moderate"),
        "{default}"
    );
    assert_eq!(
        source(&["--f107", "140", "--f107a", "140", "--ap", "15"]),
        "given (f107, f107a, ap)"
    );
    // An env profile from the list syntax too.
    assert_eq!(
        stdout(&fmfray(&[
            "env",
            "--altitude-km",
            "200,250,300",
            "--format",
            "csv"
        ]))
        .lines()
        .count(),
        4
    );
    let cube = "meshes/cube.obj";
    fails(
        &[
            "sweep",
            cube,
            "--altitude-km",
            "300",
            "--activity",
            "extreme",
        ],
        &["--activity", "low, moderate or high"],
    );
    fails(
        &[
            "sweep",
            cube,
            "--altitude-km",
            "300",
            "--activity",
            "low",
            "--f107",
            "100",
        ],
        &["--activity"],
    );
    fails(
        &["sweep", cube, "--altitude-km", "200,300", "--shard", "1/2"],
        &["--shard", "one geometry and altitude per part"],
    );
    fails(
        &["sweep", cube, "--altitude-km", "200:abc:10"],
        &["--altitude-km", "km"],
    );
    // A sweep over altitude plots over α with a curve per altitude (and `fmfray plot --x
    // altitude_km` plots along altitude: the hinge test below).
    let d = tempfile::tempdir().unwrap();
    let png = d.path().join("h.png");
    let o = fmfray(&[
        "sweep",
        cube,
        "--altitude-km",
        "200,300",
        "--alpha",
        "0,10",
        "-q",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    // Options that only shape the atmosphere are refused without an altitude, not ignored.
    fails(
        &["sweep", cube, "--activity", "low"],
        &["--activity", "--altitude-km as well"],
    );
    fails(
        &[
            "sweep", cube, "--f107", "100", "--f107a", "100", "--ap", "4",
        ],
        &["--f107", "--altitude-km as well"],
    );
    // (tpmc takes a list as sweep does: tpmc_blocks_equal_separate_runs.)
    fails(
        &[
            "stability",
            cube,
            "--cog",
            "0,0,0",
            "--inertia",
            "1,1,1",
            "--altitude-km",
            "200,300",
        ],
        &["--altitude-km", "one altitude here"],
    );
}

/// Hinge angles as database dimensions (`--hinge NAME=SPEC --hinge-angles NAME=LIST`): a
/// hinge at 0° gives the plain sweep bit for bit; a hinged plate matches the hand integration
/// (Newton: `2 sin²δ` on the windward face, the force at the turned centroid); the rows run
/// over every combination, first hinge slowest; `fmfray plot --x NAME_deg|altitude_km` plots
/// along them; bad hinges are refused with the flag named.
#[test]
fn hinge_angles_are_database_dimensions() {
    let wing = "w=array@y>0:axis=0,1,0:point=0,0,0";
    let base = [
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "-10,0,25",
        "--beta",
        "0,5",
        "--shadow",
        "raycast",
        "--backend",
        "cpu",
        "-q",
    ];
    let plain = stdout(&fmfray(&base));
    let mut args = base.to_vec();
    args.extend(["--hinge", wing, "--hinge-angles", "w=0,20"]);
    let o = fmfray(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), format!("w_deg,{HEADER}"));
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), 12);
    for (row, want) in body[..6].iter().zip(plain.lines().skip(1)) {
        assert_eq!(
            row.strip_prefix("0,").unwrap(),
            want,
            "w = 0 is the plain sweep"
        );
    }
    assert!(body[6..].iter().all(|r| r.starts_with("20,")));
    assert_ne!(body[6].strip_prefix("20,"), body[0].strip_prefix("0,"));

    // A two-sided 1 m² plate hinged at its trailing edge x = −0.5 m (mesh frame) about +y,
    // edge-on to the flow at α = 0: turned by δ its front edge dips, the upper face n =
    // (sin δ, 0, cos δ) meets the flow and takes p = 2 sin²δ q (Newton), so F/q = −2 sin²δ n A
    // at the centroid c = (−0.5 + 0.5 cos δ, 0, −0.5 sin δ); moments about the origin.
    let o = fmfray(&[
        "sweep",
        "meshes/flat_plate.obj",
        "--model",
        "newton",
        "--alpha",
        "0",
        "--aref",
        "1",
        "--lref",
        "1",
        "--ref-point",
        "0,0,0",
        "--hinge",
        "flap=plate:axis=0,1,0:point=-0.5,0,0",
        "--hinge-angles",
        "flap=10:60:25",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = numbers(&stdout(&o));
    assert_eq!(r.len(), 3);
    for (row, d) in r.iter().zip([10.0f64, 35.0, 60.0]) {
        assert_eq!(row[0], d);
        let t = d.to_radians();
        let f = [
            -2.0 * t.sin().powi(3),
            0.0,
            -2.0 * t.sin().powi(2) * t.cos(),
        ];
        let c = [-0.5 + 0.5 * t.cos(), 0.0, -0.5 * t.sin()];
        let my_mesh = c[2] * f[0] - c[0] * f[2];
        // Body axes: x forward, y right, z down (y and z flip from the mesh frame).
        let (cx, cz, cmy) = (row[6], row[8], row[10]);
        assert!((cx - f[0]).abs() < 1e-12, "cx {cx} vs {} at {d}°", f[0]);
        assert!((cz + f[2]).abs() < 1e-12, "cz {cz} vs {} at {d}°", -f[2]);
        assert!(
            (cmy + my_mesh).abs() < 1e-12,
            "cmy {cmy} vs {} at {d}°",
            -my_mesh
        );
        assert!((row[3] - 2.0 * t.sin().powi(3)).abs() < 1e-12, "cd at {d}°");
    }

    // Two hinges and two altitudes: every combination, first hinge slowest, altitude fastest.
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("db.csv");
    let o = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "0,10",
        "--hinge",
        wing,
        "--hinge",
        "e=array@y<0:axis=0,1,0:point=0,0,0:sense=-1",
        "--hinge-angles",
        "e=-15,15",
        "--hinge-angles",
        "w=0:30:15",
        "--altitude-km",
        "250,350",
        "--out",
        db.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&db).unwrap();
    assert!(text.starts_with(&format!("w_deg,e_deg,altitude_km,{HEADER},rho_kg_m3")));
    let r = numbers(&text);
    assert_eq!(r.len(), 3 * 2 * 2 * 2);
    let lead: Vec<[f64; 4]> = r.iter().map(|v| [v[0], v[1], v[2], v[3]]).collect();
    assert_eq!(lead[0], [0.0, -15.0, 250.0, 0.0]);
    assert_eq!(lead[3], [0.0, -15.0, 350.0, 10.0]);
    assert_eq!(lead[4], [0.0, 15.0, 250.0, 0.0]);
    assert_eq!(lead[23], [30.0, 15.0, 350.0, 10.0]);
    let data = fmfray::plot::parse_database(&text, "db", "w_deg").unwrap();
    assert_eq!(data.keys, ["e_deg", "altitude_km", "alpha_deg", "beta_deg"]);
    let curves = data.curves();
    assert_eq!(curves.len(), 2 * 2 * 2);
    assert_eq!(curves[0].1, "e = -15°, h = 250 km, α = 0°");
    for x in ["w_deg", "altitude_km", "alpha_deg"] {
        let png = d.path().join(format!("{x}.png"));
        let o = fmfray(&[
            "plot",
            db.to_str().unwrap(),
            "--x",
            x,
            "--out",
            png.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{x}: {}", stderr(&o));
        assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    }
    fails(
        &[
            "plot",
            db.to_str().unwrap(),
            "--x",
            "cd",
            "--out",
            d.path().join("n.png").to_str().unwrap(),
        ],
        &["--x", "w_deg, e_deg, altitude_km, alpha_deg, beta_deg"],
    );

    let m = "meshes/box_wing.obj";
    for (extra, needles) in [
        (
            vec![
                "--hinge",
                "w=solar:axis=0,1,0:point=0,0,0",
                "--hinge-angles",
                "w=0",
            ],
            vec!["--hinge", "no material 'solar'", "bus, array"],
        ),
        (
            vec!["--hinge", wing, "--hinge-angles", "w=0,200"],
            vec!["--hinge-angles w", "within ±180°"],
        ),
        (vec!["--hinge", wing], vec!["--hinge", "--hinge-angles w="]),
        (
            vec!["--hinge-angles", "w=0"],
            vec!["--hinge-angles", "a --hinge of that name"],
        ),
        (
            vec![
                "--hinge",
                "alpha=array:axis=0,1,0:point=0,0,0",
                "--hinge-angles",
                "alpha=0",
            ],
            vec!["--hinge", "other than alpha"],
        ),
        (
            vec![
                "--hinge",
                "a=array:axis=0,1,0:point=0,0,0",
                "--hinge",
                wing,
                "--hinge-angles",
                "a=0",
                "--hinge-angles",
                "w=0",
            ],
            vec!["--hinge", "also a's"],
        ),
        (
            vec![
                "--hinge",
                "w=array:axis=0,0,0:point=0,0,0",
                "--hinge-angles",
                "w=0",
            ],
            vec!["--hinge", "the axis is zero"],
        ),
        (
            vec!["--hinge", wing, "--hinge-angles", "w=0", "--shard", "1/2"],
            vec!["--shard", "one geometry and altitude per part"],
        ),
    ] {
        let mut a = vec!["sweep", m];
        a.extend(extra);
        fails(&a, &needles);
    }
    fails(
        &[
            "tpmc",
            m,
            "--hinge",
            wing,
            "--hinge-angles",
            "w=0,10",
            "--panel-out",
            "p.csv",
        ],
        &["--panel-out", "one geometry and altitude"],
    );
}

/// TPMC over hinge angles and altitudes: each block equals the run at that geometry and
/// altitude alone, bit for bit (the random streams are keyed by attitude, so every block
/// flies the same particles), and the hinge at 0° equals the run without one.
#[test]
fn tpmc_blocks_equal_separate_runs() {
    let base = [
        "tpmc",
        "meshes/box_wing.obj",
        "--alpha",
        "0,20",
        "--particles",
        "20000",
        "--batches",
        "8",
        "--backend",
        "cpu",
        "-q",
    ];
    let wing = "w=array@y>0:axis=0,1,0:point=0,0,0";
    let mut args = base.to_vec();
    args.extend([
        "--hinge",
        wing,
        "--hinge-angles",
        "w=0,25",
        "--altitude-km",
        "200,300",
    ]);
    let o = fmfray(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let header = text.lines().next().unwrap();
    assert!(header.starts_with(&format!(
        "w_deg,altitude_km,{HEADER},rho_kg_m3,t_inf_k,s,q_pa,fd_n"
    )));
    assert!(header.ends_with("cmz_err,particles,rays,multi_hit_frac"));
    let body: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(body.len(), 8);
    // (w, h) = (0, 200): the plain run at 200 km; (25, 300): the hinge at 25° alone at 300 km.
    let mut plain = base.to_vec();
    plain.extend(["--altitude-km", "200"]);
    let plain = stdout(&fmfray(&plain));
    for (got, row) in body[..2].iter().zip(plain.lines().skip(1)) {
        let v: Vec<&str> = row.split(',').collect();
        assert_eq!(got[2..16], v[..14], "coefficients at w = 0, 200 km");
        assert_eq!(got[20..], v[14..], "forces and errors at w = 0, 200 km");
    }
    let mut one = base.to_vec();
    one.extend([
        "--hinge",
        wing,
        "--hinge-angles",
        "w=25",
        "--altitude-km",
        "300",
    ]);
    let one = stdout(&fmfray(&one));
    for (got, row) in body[6..].iter().zip(one.lines().skip(1)) {
        let v: Vec<&str> = row.split(',').collect();
        assert_eq!(got[0], "25");
        assert_eq!(got[1], "300");
        assert_eq!(got[2..16], v[1..15], "coefficients at w = 25°, 300 km");
        assert_eq!(got[20..], v[15..], "forces and errors at w = 25°, 300 km");
    }
}

/// The GPU backend runs every hinge geometry too (a shadow map and panel kernel per geometry):
/// its rows equal the CPU's to 1e-5 of C_D, row for row over the combinations.
#[test]
fn gpu_sweeps_over_hinge_angles() {
    let args = [
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "-20:40:30",
        "--beta",
        "0,30",
        "--shadow",
        "raycast",
        "--hinge",
        "w=array@y>0:axis=0,1,0:point=0,0,0",
        "--hinge-angles",
        "w=0,40,80",
        "-q",
    ];
    let Some(gpu) = on_gpu("gpu_sweeps_over_hinge_angles", &args) else {
        return;
    };
    let cpu = fmfray(&[&args[..], &["--backend", "cpu"]].concat());
    let (g, c) = (numbers(&stdout(&gpu)), numbers(&stdout(&cpu)));
    assert_eq!(g.len(), 3 * 3 * 2);
    for (a, b) in g.iter().zip(&c) {
        assert_eq!(a[..3], b[..3]);
        for k in 3..15 {
            assert!(
                (a[k] - b[k]).abs() <= 1e-5 * b[3].abs(),
                "w={} α={} β={} column {k}: {} vs {}",
                b[0],
                b[1],
                b[2],
                a[k],
                b[k]
            );
        }
    }
}

/// `fmfray orbit`: one circular orbit with sun-tracking arrays. The momentum per orbit is the
/// periodic trapezoidal integral of the tabulated torque; the eclipse fraction sampled with the
/// cylinder test meets its closed form; one-axis tracking about the orbit normal leaves exactly
/// the Sun's elevation over the orbit plane as the incidence; feathered and held nights do what
/// they say; a configuration symmetric about the x–z plane in an equatorial orbit (no sideslip)
/// makes no secular roll or yaw torque, and a differential offset ±δ makes opposite roll and yaw
/// momenta with the same pitch.
#[test]
fn orbit_with_sun_tracking_arrays() {
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut a = vec![
            "orbit",
            "meshes/box_wing.obj",
            "--cog",
            "0.1,0,0",
            "--altitude-km",
            "300",
            "--date",
            "2024-06-21T12:00:00Z",
            "--ltan",
            "10.5",
            "--track",
            "array@y>0:axis=0,1,0:point=0,0,0",
            "--track",
            "array@y<0:axis=0,1,0:point=0,0,0:sense=-1",
            "--sun-face",
            "0,0,1",
            "--format",
            "json",
            "-q",
        ];
        a.extend(extra);
        let o = fmfray(&a);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        serde_json::from_str(&stdout(&o)).unwrap()
    };
    let num = |v: &serde_json::Value| v.as_f64().unwrap();
    let j = json(&[
        "--inclination",
        "51.6",
        "--track-offset",
        "5",
        "--shadow",
        "raycast",
        "--night",
        "feather",
    ]);
    let s = &j["summary"];
    let pts = j["points"].as_array().unwrap();
    assert_eq!(pts.len(), 72);
    let dt = num(&s["period_s"]) / 72.0;
    for i in 0..3 {
        let torque = |k: usize| num(&pts[k % 72]["torque_nm"][i]);
        let h: f64 = (0..72)
            .map(|k| 0.5 * (torque(k) + torque(k + 1)) * dt)
            .sum();
        let want = num(&s["momentum_per_orbit_nms"][i]);
        assert!(
            (h - want).abs() <= 1e-12 * want.abs().max(1e-30),
            "axis {i}: {h} vs {want}"
        );
        let last = num(&pts[71]["momentum_nms"][i]) + 0.5 * (torque(71) + torque(0)) * dt;
        assert!((last - want).abs() <= 1e-12 * want.abs().max(1e-30));
    }
    assert!(num(&s["momentum_per_orbit_nms"][2]).abs() > 1e-2, "{s}");
    // The eclipse: the closed form from the Sun's elevation, and the sampled share near it.
    let (r, re) = (6_378_137.0 + 300e3, 6_378_137.0f64);
    let b = num(&s["sun_beta_deg"]).to_radians();
    let f = ((r * r - re * re).sqrt() / (r * b.cos())).acos() / std::f64::consts::PI;
    assert!((num(&s["eclipse_fraction"]) - f).abs() < 1e-12);
    assert!((num(&s["eclipse_fraction_sampled"]) - f).abs() < 1.5 / 72.0);
    for p in pts {
        if p["sunlit"].as_bool().unwrap() {
            // Tracking about the orbit normal leaves |β_s| (the 5° offset adds to it in plane).
            let inc = num(&p["incidence_deg"]).to_radians();
            let want = (b.cos() * 5f64.to_radians().cos()).acos();
            assert!(
                (inc - want).abs() < 1e-9,
                "{} vs {}",
                inc.to_degrees(),
                want.to_degrees()
            );
        } else {
            assert_eq!(
                num(&p["drag_n"]),
                num(&p["drag_feathered_n"]),
                "feathered at night"
            );
        }
    }
    assert!(num(&s["mean_drag_n"]) > num(&s["mean_drag_feathered_n"]));
    // Held at night: the angle of the last sunlit position.
    let j = json(&["--inclination", "51.6", "--night", "hold"]);
    let pts = j["points"].as_array().unwrap();
    let first_dark = (1..72)
        .find(|&k| !pts[k]["sunlit"].as_bool().unwrap())
        .unwrap();
    for k in first_dark..72 {
        if pts[k]["sunlit"].as_bool().unwrap() {
            break;
        }
        assert_eq!(pts[k]["theta_deg"], pts[first_dark - 1]["theta_deg"]);
    }
    // Symmetric about the x–z plane, no sideslip (equatorial, so no co-rotation cross wind):
    // no secular roll or yaw; ±δ differential: opposite roll and yaw, the same pitch.
    let sym = json(&["--inclination", "0"]);
    let scale = 1e-3 * num(&sym["summary"]["period_s"]);
    for i in [0, 2] {
        let h = num(&sym["summary"]["momentum_per_orbit_nms"][i]);
        assert!(h.abs() < 1e-12 * scale, "axis {i}: {h}");
    }
    let (p, m) = (
        json(&["--inclination", "0", "--track-offset", "4"]),
        json(&["--inclination", "0", "--track-offset", "-4"]),
    );
    let h = |j: &serde_json::Value, i: usize| num(&j["summary"]["momentum_per_orbit_nms"][i]);
    assert!(h(&p, 2).abs() > 1e-3, "a differential offset makes yaw");
    for (i, sign) in [(0, -1.0), (1, 1.0), (2, -1.0)] {
        assert!(
            (h(&p, i) - sign * h(&m, i)).abs() < 1e-9 * h(&p, 2).abs(),
            "axis {i}: {} vs {}",
            h(&p, i),
            h(&m, i)
        );
    }
    // The offsets' effect is reported beside the nominal orbit.
    let d = num(&p["summary"]["offset_momentum_change_nms"][2]);
    assert!(
        (d - (h(&p, 2) - num(&p["summary"]["nominal_momentum_per_orbit_nms"][2]))).abs() < 1e-15
    );

    let m = "meshes/box_wing.obj";
    let base = [
        "orbit",
        m,
        "--cog",
        "0,0,0",
        "--altitude-km",
        "300",
        "--track",
        "array:axis=0,1,0:point=0,0,0",
    ];
    for (extra, needles) in [
        (vec!["--inclination", "51.6", "--ltan", "6"], vec!["--date"]),
        (
            vec!["--date", "2024-01-01", "--ltan", "6"],
            vec!["--inclination"],
        ),
        (
            vec!["--date", "2024-01-01", "--inclination", "97"],
            vec!["--ltan/--raan"],
        ),
        (
            vec![
                "--date",
                "2024-01-01",
                "--inclination",
                "97",
                "--ltan",
                "25",
            ],
            vec!["--ltan", "0 to 24"],
        ),
        (
            vec![
                "--date",
                "2024-01-01",
                "--inclination",
                "97",
                "--ltan",
                "6",
                "--night",
                "sleep",
            ],
            vec!["--night", "track, feather or hold"],
        ),
        (
            vec![
                "--date",
                "2024-01-01",
                "--inclination",
                "97",
                "--ltan",
                "6",
                "--sun-face",
                "0,1,0",
            ],
            vec!["--sun-face", "right angles"],
        ),
        (
            vec![
                "--date",
                "2024-01-01",
                "--inclination",
                "97",
                "--ltan",
                "6",
                "--positions",
                "1",
            ],
            vec!["--positions"],
        ),
    ] {
        let mut a = base.to_vec();
        if !extra.contains(&"--sun-face") {
            a.extend(["--sun-face", "0,0,1"]);
        }
        a.extend(extra);
        fails(&a, &needles);
    }
}

/// `--model schamberg` (docs/physics.md §4.11) through the command line: ν = 1, φ₀ = 0,
/// α_E = 0 gives the specular hyperthermal plate of Storch with σ_n = σ_t = 0 (to rounding);
/// the material keys nu/phi0 reach the law; TPMC and the GPU backend refuse it with the way out.
#[test]
fn schamberg_through_the_command_line() {
    let plate = |extra: &[&str]| {
        let mut a = vec![
            "sweep",
            "meshes/flat_plate.obj",
            "--alpha",
            "10,30,60",
            "-q",
        ];
        a.extend(extra);
        let o = fmfray(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        rows(&stdout(&o))
    };
    let s = plate(&[
        "--model",
        "schamberg",
        "--nu",
        "1",
        "--phi0",
        "0",
        "--accommodation",
        "0",
    ]);
    let t = plate(&["--model", "storch", "--sigma-n", "0", "--sigma-t", "0"]);
    for (a, b) in s.iter().zip(&t) {
        for k in 2..14 {
            assert!((a[k] - b[k]).abs() < 1e-14, "α = {}: column {k}", a[0]);
        }
    }
    let spread = plate(&[
        "--model",
        "schamberg",
        "--nu",
        "1",
        "--phi0",
        "40",
        "--accommodation",
        "0",
    ]);
    let by_key = plate(&[
        "--model",
        "schamberg",
        "--material",
        "plate:nu=1,phi0=40,accommodation=0",
    ]);
    assert_eq!(spread, by_key);
    assert!(
        spread[1][2] > s[1][2],
        "a spread beam takes more drag than the pencil"
    );
    let o = fmfray(&[
        "sweep",
        "meshes/cube.obj",
        "--model",
        "schamberg",
        "--alpha",
        "0",
    ]);
    assert!(stderr(&o).contains("ν = 1, φ₀ = 0°"), "{}", stderr(&o));
    fails(
        &["tpmc", "meshes/cube.obj", "--model", "schamberg"],
        &["--model", "scattering kernel"],
    );
    fails(
        &[
            "sweep",
            "meshes/cube.obj",
            "--model",
            "schamberg",
            "--phi0",
            "100",
        ],
        &["--phi0", "[0, 90] degrees"],
    );
    let o = fmfray(&[
        "sweep",
        "meshes/cube.obj",
        "--model",
        "schamberg",
        "--backend",
        "gpu",
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("cpu for --model schamberg") || e.contains("no GPU adapter"),
        "{e}"
    );
}

/// `fmfray table build|eval` (issue 15 part 1): a table built from a sweep returns the
/// database's own values at its knots (to rounding), interpolates between them within the
/// grid's accuracy, carries a hinge axis, and refuses points outside the grid, databases over
/// altitude and incomplete grids.
#[test]
fn aerodynamic_table_from_a_database() {
    let d = tempfile::tempdir().unwrap();
    let (db, table) = (d.path().join("db.csv"), d.path().join("t.json"));
    let p = |x: &Path| x.to_str().unwrap().to_string();
    let o = fmfray(&[
        "sweep",
        "meshes/cubesat_3u_panels.obj",
        "--alpha",
        "-30:30:5",
        "--beta",
        "-20:20:10",
        "--out",
        &p(&db),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fmfray(&["table", "build", &p(&db), "--out", &p(&table)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let at = |a: &str, b: &str| {
        let o = fmfray(&["table", "eval", &p(&table), "--alpha", a, "--beta", b]);
        assert!(o.status.success(), "{}", stderr(&o));
        numbers(&stdout(&o))
    };
    let knots = at("-30:30:5", "-20:20:10");
    let want = rows(&std::fs::read_to_string(&db).unwrap());
    assert_eq!(knots.len(), want.len());
    for (k, w) in knots.iter().zip(&want) {
        assert_eq!(k[..2], w[..2]);
        for c in 2..11 {
            assert!(
                (k[c] - w[c]).abs() < 1e-12,
                "α={} β={} column {c}: {} vs {}",
                w[0],
                w[1],
                k[c],
                w[c]
            );
        }
    }
    // Between knots: within the 5° grid's accuracy of a direct sweep; the derivative of C_D in α
    // near its central difference over the direct sweep.
    let mid = at("12.5", "5");
    let direct = rows(&stdout(&fmfray(&[
        "sweep",
        "meshes/cubesat_3u_panels.obj",
        "--alpha",
        "12.4,12.5,12.6",
        "--beta",
        "5",
        "-q",
    ])));
    assert!(
        (mid[0][2] - direct[1][2]).abs() < 2e-3 * direct[1][2],
        "{} vs {}",
        mid[0][2],
        direct[1][2]
    );
    let fd = (direct[2][2] - direct[0][2]) / 0.2f64.to_radians();
    assert!(
        (mid[0][11] - fd).abs() < 0.05 * fd.abs().max(0.1),
        "dC_D/dα {} vs {fd}",
        mid[0][11]
    );
    fails(
        &["table", "eval", &p(&table), "--alpha", "31", "--beta", "0"],
        &["alpha = 31", "outside the table (-30° … 30°)"],
    );
    fails(
        &[
            "table",
            "eval",
            &p(&table),
            "--alpha",
            "0",
            "--beta",
            "0",
            "--hinge",
            "5",
        ],
        &["--hinge", "a table with a hinge axis"],
    );
    // A hinge axis.
    let (hdb, ht) = (d.path().join("h.csv"), d.path().join("h.json"));
    let o = fmfray(&[
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "0:20:5",
        "--beta",
        "0,10",
        "--hinge",
        "arrays=array:axis=0,1,0:point=0,0,0",
        "--hinge-angles",
        "arrays=-30:30:10",
        "--out",
        &p(&hdb),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fmfray(&["table", "build", &p(&hdb), "--out", &p(&ht)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fmfray(&[
        "table",
        "eval",
        &p(&ht),
        "--alpha",
        "10",
        "--beta",
        "10",
        "--hinge",
        "20",
    ]);
    let v = numbers(&stdout(&o));
    let w: Vec<Vec<f64>> = numbers(&std::fs::read_to_string(&hdb).unwrap())
        .into_iter()
        .filter(|r| r[0] == 20.0 && r[1] == 10.0 && r[2] == 10.0)
        .collect();
    assert!(
        (v[0][3] - w[0][3]).abs() < 1e-12,
        "{} vs {}",
        v[0][3],
        w[0][3]
    );
    // Refused: altitude blocks, a hole in the grid.
    let alt = d.path().join("alt.csv");
    let o = fmfray(&[
        "sweep",
        "meshes/cube.obj",
        "--alpha",
        "0,10",
        "--beta",
        "0,5",
        "--altitude-km",
        "200,300",
        "--out",
        &p(&alt),
        "-q",
    ]);
    assert!(o.status.success());
    fails(
        &[
            "table",
            "build",
            &p(&alt),
            "--out",
            &p(&d.path().join("x.json")),
        ],
        &["altitude_km", "one table per altitude"],
    );
    let text = std::fs::read_to_string(&db).unwrap();
    let holed: String = text
        .lines()
        .take(text.lines().count() - 1)
        .map(|l| format!("{l}\n"))
        .collect();
    let hp = d.path().join("holed.csv");
    std::fs::write(&hp, holed).unwrap();
    fails(
        &[
            "table",
            "build",
            &p(&hp),
            "--out",
            &p(&d.path().join("y.json")),
        ],
        &["every combination exactly once"],
    );
}
