//! The second hardening round (issue 29), through the command line: no output destroys an
//! input, every option is checked or refused, no panic and no unbounded work, and messages
//! that name the thing and the fix. Each test fails on the code before that round.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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
        &[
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
            "--out",
            "x.csv",
            "--summary",
            "x.csv",
        ],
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
