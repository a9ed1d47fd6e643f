//! Behaviour kept through refactors: every shipped case file (`cases/*.toml`), run end to end by
//! the binary, writes the same CSV and JSON bytes as recorded in `tests/golden/cases.txt`.
//!
//! Each case runs as shipped (its CSV, VTK and JSON files and what it prints on stdout), then
//! once more with its `sweep`, `tpmc` and `srp` sections writing `--format json` (the inputs
//! record, mesh report, rows and dimensional loads), and once with its `stability`, `dumping`
//! and `orbit` sections in `--format json`. The record holds, per output file, its length and
//! a 64-bit FNV-1a hash of its bytes, with only what must vary between two runs of the same
//! inputs taken out first: the temporary output folder's path (written as `$OUT`), the
//! checkout's path (`$ROOT`) and the wall-clock times in JSON (`seconds`, `run_seconds` …,
//! written as `0`). Every number, column, row and record key is compared.
//!
//! A change that is meant to change an output records the new bytes with
//! `FMF_BLESS=1 cargo test --release --test cases_golden`, and says so in its commit.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// 64-bit FNV-1a.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Wall-clock times: the only numbers of a JSON output that differ between two runs.
fn is_time_key(key: &str) -> bool {
    key == "seconds" || key.ends_with("_seconds") || key == "cpu_s" || key == "wall_s"
}

fn mask_times(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m.iter_mut() {
                if is_time_key(k) && x.is_number() {
                    *x = serde_json::Value::from(0);
                } else {
                    mask_times(x);
                }
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(mask_times),
        _ => {}
    }
}

/// The bytes that are compared: the file with the output folder named `$OUT` and, for JSON,
/// its times masked (the document re-printed the way fmfray prints it).
fn comparable(path: &Path, out: &Path) -> Vec<u8> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The checkout as given and as resolved (the JSON variant names its mesh by the resolved
    // path): a clone reached through a link masks the same.
    let real_root = root.canonicalize().unwrap();
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .replace(&out.display().to_string(), "$OUT")
        .replace(&real_root.display().to_string(), "$ROOT")
        .replace(&root.display().to_string(), "$ROOT");
    if path.extension().is_some_and(|e| e == "json") {
        let mut v: serde_json::Value = serde_json::from_str(&text)
            .unwrap_or_else(|e| panic!("{}: not JSON: {e}", path.display()));
        mask_times(&mut v);
        (serde_json::to_string_pretty(&v).unwrap() + "\n").into_bytes()
    } else {
        text.into_bytes()
    }
}

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_under(&p, out);
        } else if p.extension().is_some_and(|e| {
            ["csv", "json", "vtu", "vtk", "stdout"]
                .iter()
                .any(|x| e == *x)
        }) {
            out.push(p);
        }
    }
}

/// A case's table with its mesh named by its full path (the variants run from the output
/// folder), and the case's stem.
fn variant_base(case: &Path) -> (toml::Table, String) {
    let text = std::fs::read_to_string(case).unwrap();
    let mut table: toml::Table = text.parse().unwrap();
    let stem = case.file_stem().unwrap().to_string_lossy().into_owned();
    let mesh_dir = case.parent().unwrap();
    if let Some(toml::Value::String(m)) = table.get("mesh").cloned() {
        let full = mesh_dir.join(m).canonicalize().unwrap();
        table.insert(
            "mesh".into(),
            toml::Value::String(full.display().to_string()),
        );
    }
    (table, stem)
}

/// The JSON variant of a case: its `sweep`, `tpmc` and `srp` sections only, each writing
/// `STEM_SECTION.json` with `--format json` (no plots), the mesh given by its full path.
fn json_variant(case: &Path) -> Option<String> {
    let (mut table, stem) = variant_base(case);
    let mut any = false;
    for section in [
        "sweep",
        "tpmc",
        "srp",
        "panels",
        "render",
        "stability",
        "dumping",
        "orbit",
        "plot",
        "perigee",
    ] {
        let keep = matches!(section, "sweep" | "tpmc" | "srp");
        match table.get_mut(section) {
            Some(toml::Value::Table(t)) if keep => {
                t.remove("plot");
                t.insert("format".into(), toml::Value::String("json".into()));
                t.insert(
                    "out".into(),
                    toml::Value::String(format!("{stem}_{section}.json")),
                );
                any = true;
            }
            Some(_) => {
                table.remove(section);
            }
            None => {}
        }
    }
    any.then(|| toml::to_string(&table).unwrap())
}

/// The attitude variant of a case: its `stability` and `dumping` sections printing
/// `--format json` (the whole document, on stdout), its `orbit` section writing
/// `STEM_orbit.json`; no plots. `None` for a case with none of them.
fn attitude_variant(case: &Path) -> Option<String> {
    let (mut table, stem) = variant_base(case);
    let mut any = false;
    let sections: Vec<String> = table
        .iter()
        .filter(|(_, v)| v.is_table())
        .map(|(k, _)| k.clone())
        .collect();
    for section in sections {
        match (section.as_str(), table.get_mut(&section)) {
            ("stability" | "dumping" | "orbit", Some(toml::Value::Table(t))) => {
                for k in ["plot", "map", "cog_scan_plot", "response_plot"] {
                    t.remove(k);
                }
                t.insert("format".into(), toml::Value::String("json".into()));
                if section == "orbit" {
                    t.insert(
                        "out".into(),
                        toml::Value::String(format!("{stem}_orbit.json")),
                    );
                }
                any = true;
            }
            _ => {
                table.remove(&section);
            }
        }
    }
    any.then(|| toml::to_string(&table).unwrap())
}

/// Runs `fmfray run CASE --quiet --out-dir OUT` in the checkout; what it prints on stdout goes to
/// `OUT/NAME.stdout`.
fn run_case(case: &Path, out: &Path, name: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let run = Command::new(env!("CARGO_BIN_EXE_fmfray"))
        .current_dir(root)
        .arg("run")
        .arg(case)
        .args(["--quiet", "--out-dir"])
        .arg(out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}: {}",
        case.display(),
        String::from_utf8_lossy(&run.stderr)
    );
    std::fs::write(out.join(format!("{name}.stdout")), &run.stdout).unwrap();
}

/// `case/file → (length, hash)` of every CSV and JSON output of every shipped case.
fn run_cases() -> BTreeMap<String, (usize, u64)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut cases: Vec<PathBuf> = std::fs::read_dir(root.join("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 17, "the shipped cases are missing");
    let mut record = BTreeMap::new();
    for case in &cases {
        let name = case.file_stem().unwrap().to_string_lossy().into_owned();
        let dir = tempfile::tempdir().unwrap();
        run_case(case.strip_prefix(root).unwrap(), dir.path(), "shipped");
        for (variant, text) in [
            ("json_variant", json_variant(case)),
            ("attitude_variant", attitude_variant(case)),
        ] {
            if let Some(text) = text {
                let path = dir.path().join(format!("{variant}.toml"));
                std::fs::write(&path, text).unwrap();
                run_case(&path, dir.path(), variant);
            }
        }
        let mut files = Vec::new();
        files_under(dir.path(), &mut files);
        files.sort();
        for f in files {
            let bytes = comparable(&f, dir.path());
            let key = format!("{name}/{}", f.strip_prefix(dir.path()).unwrap().display());
            record.insert(key, (bytes.len(), fnv1a(&bytes)));
        }
    }
    record
}

#[test]
fn every_shipped_case_writes_the_recorded_bytes() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/cases.txt");
    let got = run_cases();
    let text: String = got
        .iter()
        .map(|(k, (n, h))| format!("{k} {n} {h:016x}\n"))
        .collect();
    if std::env::var("FMF_BLESS").as_deref() == Ok("1") {
        std::fs::create_dir_all(golden.parent().unwrap()).unwrap();
        std::fs::write(&golden, &text).unwrap();
        eprintln!("recorded {} outputs in {}", got.len(), golden.display());
        return;
    }
    let want = std::fs::read_to_string(&golden).expect("tests/golden/cases.txt");
    let differ: Vec<String> = want
        .lines()
        .zip(text.lines())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("  recorded {a}\n  now      {b}"))
        .collect();
    assert!(
        differ.is_empty() && want.lines().count() == text.lines().count(),
        "outputs changed ({} recorded, {} now):\n{}",
        want.lines().count(),
        text.lines().count(),
        differ.join("\n")
    );
}

#[test]
fn the_hash_tells_a_changed_digit() {
    // The comparison can fail: one digit in a row is another hash.
    let a = b"alpha_deg,cd\n0,2.13697662\n";
    let b = b"alpha_deg,cd\n0,2.13697663\n";
    assert_ne!(fnv1a(a), fnv1a(b));
    assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
    // Times are masked, nothing else is.
    let mut v =
        serde_json::json!({"seconds": 1.5, "rows": [{"cd": 2.0, "run_seconds": 3}], "s": 8.0});
    mask_times(&mut v);
    assert_eq!(
        v,
        serde_json::json!({"seconds": 0, "rows": [{"cd": 2.0, "run_seconds": 0}], "s": 8.0})
    );
}
