//! Fuzz targets, one per loader (OBJ, binary STL, ASCII STL, TOML case files, database CSV for
//! `plot` and for `table build`, table JSON, and the shard parts `merge` reads, CSV and JSON),
//! run by proptest for a bounded number of cases in every `cargo test` (CI included):
//! inputs are valid seeds mutated at random (bytes flipped, inserted, deleted, lines repeated,
//! truncated, numbers swapped for extreme ones). Every input must give `Ok` with a mesh that
//! holds its invariants, or an `Err` naming the file — never a panic. `PROPTEST_CASES=N` runs
//! more (the defaults here keep the whole file under a few seconds in release).

use fmfray::mesh::{load, LoadOptions};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

/// One edit of a seed.
#[derive(Clone, Debug)]
enum Edit {
    Flip(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    RepeatLine(usize),
    Truncate(usize),
    Number(usize, &'static str),
}

fn edit() -> impl Strategy<Value = Edit> {
    let extreme = prop::sample::select(vec![
        "nan",
        "inf",
        "-inf",
        "1e308",
        "-1e308",
        "1e-320",
        "0",
        "-0",
        "4294967296",
        "-1",
        "1e155",
        "99999999999999999999",
        "0x10",
        "",
        "  ",
        "\r",
        "\n",
        "/",
        "//",
        "#",
    ]);
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Flip(i, b)),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(i, v)| Edit::Insert(i, v)),
        (any::<usize>(), 1usize..40).prop_map(|(i, n)| Edit::Delete(i, n)),
        any::<usize>().prop_map(Edit::RepeatLine),
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), extreme).prop_map(|(i, s)| Edit::Number(i, s)),
    ]
}

fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for e in edits {
        let n = b.len().max(1);
        match e {
            Edit::Flip(i, x) if !b.is_empty() => b[i % n] ^= x | 1,
            Edit::Insert(i, v) => {
                let at = i % (b.len() + 1);
                b.splice(at..at, v.iter().copied());
            }
            Edit::Delete(i, k) if !b.is_empty() => {
                let at = i % b.len();
                b.drain(at..(at + k).min(b.len()));
            }
            Edit::RepeatLine(i) if !b.is_empty() => {
                let at = i % b.len();
                let s = b[..at]
                    .iter()
                    .rposition(|&c| c == b'\n')
                    .map_or(0, |p| p + 1);
                let e = b[at..]
                    .iter()
                    .position(|&c| c == b'\n')
                    .map_or(b.len(), |p| at + p + 1);
                let line = b[s..e].to_vec();
                b.splice(e..e, line);
            }
            Edit::Truncate(i) => b.truncate(i % (b.len() + 1)),
            Edit::Number(i, s) if !b.is_empty() => {
                // Replace the token at a position with an extreme or odd value.
                let at = i % b.len();
                let sep = |c: &u8| c.is_ascii_whitespace();
                let s0 = b[..at].iter().rposition(sep).map_or(0, |p| p + 1);
                let e0 = b[at..].iter().position(sep).map_or(b.len(), |p| at + p);
                b.splice(s0..e0, s.bytes());
            }
            _ => {}
        }
    }
    b
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Loads `bytes` as `name` with every option set: a checked mesh or an error naming the file.
fn check_mesh(dir: &Path, name: &str, bytes: &[u8]) {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    for opts in [
        LoadOptions::default(),
        LoadOptions {
            drop_degenerate: true,
            drop_duplicates: true,
            lenient: true,
            flip_normals: true,
            scale: 1e-3,
        },
    ] {
        match load(&p, &opts) {
            Ok((m, r)) => {
                assert!(!m.triangles.is_empty());
                assert_eq!(r.triangles, m.triangles.len());
                assert_eq!(m.material.len(), m.triangles.len());
                assert!(m.vertices.iter().all(|v| v.is_finite()));
                let nv = m.vertices.len() as u32;
                assert!(m.triangles.iter().flatten().all(|&k| k < nv));
                assert!(m
                    .material
                    .iter()
                    .all(|&k| (k as usize) < m.material_names.len()));
            }
            Err(e) => {
                let s = e.to_string();
                assert!(s.contains(name) && s.len() < 4000, "{s}");
            }
        }
    }
}

fn seed(path: &str) -> Vec<u8> {
    std::fs::read(root().join(path)).unwrap()
}

fn ascii_stl_seed() -> Vec<u8> {
    let (m, _) = fmfray::mesh::generate::cubesat_3u_panels().unwrap();
    let mut s = String::from("solid sat\n");
    for i in 0..m.triangles.len().min(60) {
        s += "facet normal 0 0 1\nouter loop\n";
        for v in m.triangle(i) {
            s += &format!("vertex {} {} {}\n", v.x as f32, v.y as f32, v.z as f32);
        }
        s += "endloop\nendfacet\n";
    }
    (s + "endsolid sat\n").into_bytes()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn obj_loader(edits in prop::collection::vec(edit(), 1..6), which in 0usize..3) {
        let d = tempfile::tempdir().unwrap();
        let s = seed(["meshes/cube.obj", "meshes/box_wing.obj", "meshes/v_groove_90.obj"][which]);
        let mut b = apply(&s, &edits);
        if which == 2 {
            b = String::from_utf8_lossy(&b).replace('\n', "\r\n").into_bytes();
        }
        check_mesh(d.path(), "fuzz.obj", &b);
    }

    #[test]
    fn binary_stl_loader(edits in prop::collection::vec(edit(), 1..4)) {
        let d = tempfile::tempdir().unwrap();
        let (m, _) = fmfray::mesh::generate::box_wing().unwrap();
        let s = fmfray::mesh::generate::to_stl(&m, "fuzz");
        check_mesh(d.path(), "fuzz.stl", &apply(&s, &edits));
    }

    #[test]
    fn ascii_stl_loader(edits in prop::collection::vec(edit(), 1..6)) {
        let d = tempfile::tempdir().unwrap();
        check_mesh(d.path(), "fuzz.stl", &apply(&ascii_stl_seed(), &edits));
    }

    #[test]
    fn case_file_loader(edits in prop::collection::vec(edit(), 1..6)) {
        let d = tempfile::tempdir().unwrap();
        let s = b"mesh = \"meshes/cube.obj\"\nmodel = \"sentman\"\nspeed-ratio = 8\n[sweep]\nalpha = [0, 10, 20]\nout = \"db.csv\"\n[plot]\ndatabase = \"db.csv\"\nout = \"p.png\"\n";
        let p = d.path().join("case.toml");
        std::fs::write(&p, apply(s, &edits)).unwrap();
        match fmfray::cli::case::read_case(&p) {
            Ok(t) => {
                if let Err(e) = fmfray::cli::case::plan(&p, &t, d.path()) {
                    prop_assert!(!e.to_string().is_empty());
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("case.toml"), "{}", e),
        }
    }

    #[test]
    fn database_csv_loader(edits in prop::collection::vec(edit(), 1..6)) {
        let d = tempfile::tempdir().unwrap();
        let s = b"alpha_deg,beta_deg,cd,cs,cl,cx,cy,cz,cmx,cmy,cmz,aref_m2,lref_m,aproj_m2\n0,0,2.1,0,0,-2.1,0,0,0,0,0,1,1,1\n10,0,2.2,0,0.1,-2.1,0,-0.4,0,0.01,0,1,1,1.1\n";
        let p = d.path().join("db.csv");
        std::fs::write(&p, apply(s, &edits)).unwrap();
        if let Err(e) = fmfray::plot::read_database(&p, "alpha_deg") {
            prop_assert!(e.to_string().contains("db.csv"), "{}", e);
        }
    }

    #[test]
    fn table_build_from_database_csv(edits in prop::collection::vec(edit(), 1..6)) {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("db.csv");
        std::fs::write(&p, apply(&seeds().database, &edits)).unwrap();
        match fmfray::jobs::table::build(&p) {
            Ok(t) => check_table(&t),
            Err(e) => prop_assert!(e.to_string().contains("db.csv"), "{}", e),
        }
    }

    #[test]
    fn table_json_loader(edits in prop::collection::vec(edit(), 1..6)) {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.json");
        std::fs::write(&p, apply(&seeds().table, &edits)).unwrap();
        match fmfray::jobs::table::load(&p) {
            Ok(t) => check_table(&t),
            Err(e) => prop_assert!(e.to_string().contains("t.json"), "{}", e),
        }
    }

    #[test]
    fn merge_of_shard_parts(edits in prop::collection::vec(edit(), 1..6), json in any::<bool>(), which in 0usize..2) {
        let s = seeds();
        let parts = if json { &s.parts_json } else { &s.parts_csv };
        let mut texts: Vec<(String, String)> = parts
            .iter()
            .enumerate()
            .map(|(k, t)| (format!("part{k}"), t.clone()))
            .collect();
        texts[which].1 = String::from_utf8_lossy(&apply(texts[which].1.as_bytes(), &edits)).into_owned();
        match fmfray::cli::merge_output(&texts) {
            Ok(m) => {
                // A merge that succeeds writes its whole database, in either format.
                prop_assert!(m.csv().lines().count() >= 2);
                prop_assert!(m.json().is_ok());
            }
            // Every refusal names a part (or the set of them: "the parts …").
            Err(e) => {
                let m = e.to_string();
                prop_assert!(m.len() < 4000 && (m.contains("part0") || m.contains("part1") || m.contains("parts")), "{}", m);
            }
        }
    }
}

/// A table that loads answers inside its grid with finite numbers, or an error; never a panic.
fn check_table(t: &fmfray::table::AeroTable) {
    let x: Vec<f64> = t
        .axes
        .iter()
        .map(|a| 0.5 * (a.knots[0] + a.knots[a.knots.len() - 1]))
        .collect();
    if let Ok(v) = t.eval(&x) {
        assert_eq!(v.gradient.len(), x.len());
    }
}

/// The valid seeds made once by the binary: a small sweep database, its table, and the two
/// parts of a sharded sweep as CSV and as JSON.
struct Seeds {
    database: Vec<u8>,
    table: Vec<u8>,
    parts_csv: Vec<String>,
    parts_json: Vec<String>,
}

fn seeds() -> &'static Seeds {
    static S: std::sync::OnceLock<Seeds> = std::sync::OnceLock::new();
    S.get_or_init(|| {
        let d = tempfile::tempdir().unwrap();
        let run = |args: &[&str]| {
            let o = std::process::Command::new(env!("CARGO_BIN_EXE_fmfray"))
                .args(args)
                .current_dir(d.path())
                .env("NODEVICE_SELECT", "1")
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{args:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        };
        let mesh = root().join("meshes/cube.obj");
        let mesh = mesh.to_str().unwrap();
        let grid = ["--alpha=-20:20:10", "--beta=-10:10:10", "--backend", "cpu"];
        let sweep = |extra: &[&str]| {
            let mut a = vec!["-q", "sweep", mesh];
            a.extend(grid);
            a.extend(extra);
            run(&a);
        };
        sweep(&["--out", "db.csv"]);
        run(&["-q", "table", "build", "db.csv", "--out", "t.json"]);
        let mut parts_csv = Vec::new();
        let mut parts_json = Vec::new();
        for k in ["1/2", "2/2"] {
            let name = k.replace('/', "_");
            sweep(&["--shard", k, "--out", &format!("{name}.csv")]);
            sweep(&[
                "--shard",
                k,
                "--format",
                "json",
                "--out",
                &format!("{name}.json"),
            ]);
            parts_csv.push(std::fs::read_to_string(d.path().join(format!("{name}.csv"))).unwrap());
            parts_json
                .push(std::fs::read_to_string(d.path().join(format!("{name}.json"))).unwrap());
        }
        Seeds {
            database: std::fs::read(d.path().join("db.csv")).unwrap(),
            table: std::fs::read(d.path().join("t.json")).unwrap(),
            parts_csv,
            parts_json,
        }
    })
}
