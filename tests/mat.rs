//! `--format mat`: ADBSat's AEDB struct (`mergeAEDB.m`) read back with matrw and compared with
//! the CSV bit for bit, rebuilt from ADBSat's own definitions (`calc_coeff.m`), and refused
//! where it cannot hold the rows.

use fmfray::frames::{body_to_mesh, FlowAngles};
use fmfray::jobs::fields::{FieldsJob, FieldsSpec};
use fmfray::jobs::setup::MeshInput;
use glam::DVec3;
use matrw::{MatVariable, MatlabType};
use std::path::PathBuf;
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_fmfray"))
        .args(args)
        .current_dir(root())
        .env("NODEVICE_SELECT", "1")
        .output()
        .unwrap();
    o
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// The `aedb` of a MAT file written by `args` plus `--format mat --out FILE`, and the CSV of the
/// same run.
fn aedb_and_csv(
    args: &[&str],
    dir: &tempfile::TempDir,
) -> (MatVariable, Vec<String>, Vec<Vec<f64>>) {
    let mat = dir.path().join("db.mat");
    let mut a = args.to_vec();
    let m = mat.to_str().unwrap().to_string();
    a.extend(["--format", "mat", "--out", &m, "-q"]);
    ok(&a);
    let mut c = args.to_vec();
    c.push("-q");
    let csv = ok(&c);
    let bytes = std::fs::read(&mat).unwrap();
    assert!(
        bytes.starts_with(b"MATLAB 5.0 MAT-file"),
        "MAT v5/v7 header"
    );
    let mut file = matrw::load_matfile_from_u8(&bytes).unwrap();
    let aedb = file.take("aedb").expect("the variable aedb");
    let (names, columns) = fmfray::input::DatabaseText::parse(&csv, "csv")
        .unwrap()
        .columns()
        .unwrap();
    (aedb, names, columns)
}

/// Any numeric array as f64 (matrw stores whole numbers in smaller integer types, as MATLAB does;
/// MATLAB and SciPy's `mat_dtype` load them as double).
fn values(v: &MatVariable) -> Vec<f64> {
    let MatVariable::NumericArray(a) = v else {
        panic!("not a numeric array: {v:?}")
    };
    match a.numeric_type() {
        MatlabType::F64(x) => x.clone(),
        MatlabType::U8(x) => x.iter().map(|&v| v as f64).collect(),
        MatlabType::I8(x) => x.iter().map(|&v| v as f64).collect(),
        MatlabType::U16(x) => x.iter().map(|&v| v as f64).collect(),
        MatlabType::I16(x) => x.iter().map(|&v| v as f64).collect(),
        MatlabType::U32(x) => x.iter().map(|&v| v as f64).collect(),
        MatlabType::I32(x) => x.iter().map(|&v| v as f64).collect(),
        other => panic!("unexpected type {other:?}"),
    }
}

fn field<'a>(v: &'a MatVariable, path: &str) -> &'a MatVariable {
    path.split('.').fold(v, |v, f| &v[f])
}

fn text(v: &MatVariable) -> String {
    let MatVariable::NumericArray(a) = v else {
        panic!("not a char array")
    };
    match a.numeric_type() {
        MatlabType::UTF8(c) | MatlabType::UTF16(c) => c.iter().collect(),
        other => panic!("not text: {other:?}"),
    }
}

fn column<'a>(names: &[String], columns: &'a [Vec<f64>], name: &str) -> &'a [f64] {
    &columns[names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name}"))]
}

/// Column-major index of row `i` in the AEDB's arrays: α, β, then the outer columns.
fn index_of(aedb: &MatVariable, names: &[String], columns: &[Vec<f64>], i: usize) -> usize {
    let alpha = values(field(aedb, "fmfray.alpha_deg"));
    let beta = values(field(aedb, "fmfray.beta_deg"));
    let find = |list: &[f64], x: f64| list.iter().position(|v| *v == x).unwrap();
    let mut at = find(&alpha, column(names, columns, "alpha_deg")[i])
        + alpha.len() * find(&beta, column(names, columns, "beta_deg")[i]);
    let mut stride = alpha.len() * beta.len();
    let dims = field(aedb, "fmfray.dims");
    let (MatVariable::CellArray(dn), MatVariable::CellArray(dv)) =
        (&dims["names"], &dims["values"])
    else {
        panic!("dims are cells")
    };
    for k in 0..dn
        .dim
        .iter()
        .product::<usize>()
        .min(dv.dim.iter().product())
    {
        let name = text(&dims["names"][k]);
        let list = values(&dims["values"][k]);
        at += stride * find(&list, column(names, columns, &name)[i]);
        stride *= list.len();
    }
    at
}

const FIELDS: [(&str, &str, f64); 10] = [
    ("aero.Cf_wX", "cd", -1.0),
    ("aero.Cf_wY", "cs", 1.0),
    ("aero.Cf_wZ", "cl", -1.0),
    ("aero.Cf_fX", "cx", -1.0),
    ("aero.Cf_fY", "cy", 1.0),
    ("aero.Cf_fZ", "cz", -1.0),
    ("aero.Cm_BX", "cmx", 1.0),
    ("aero.Cm_BY", "cmy", 1.0),
    ("aero.Cm_BZ", "cmz", 1.0),
    ("AreaProj", "aproj_m2", 1.0),
];

/// Every field of every row equals the CSV's value (sign applied) bit for bit, and `aoa`/`aos`
/// are the row's angles times π/180.
fn equals_csv(
    aedb: &MatVariable,
    names: &[String],
    columns: &[Vec<f64>],
    fields: &[(&str, &str, f64)],
) {
    let rows = columns[0].len();
    let arrays: Vec<Vec<f64>> = fields
        .iter()
        .map(|(f, _, _)| values(field(aedb, f)))
        .collect();
    let (aoa, aos) = (values(&aedb["aoa"]), values(&aedb["aos"]));
    let na = values(field(aedb, "fmfray.alpha_deg")).len();
    for i in 0..rows {
        let at = index_of(aedb, names, columns, i);
        for ((f, c, sign), a) in fields.iter().zip(&arrays) {
            let want = sign * column(names, columns, c)[i];
            assert_eq!(
                a[at].to_bits(),
                want.to_bits(),
                "row {i} {f}: {} vs {want}",
                a[at]
            );
        }
        let (ia, ib) = (at % na, (at / na) % (aoa.len() / na));
        let rad = |d: f64| d * (std::f64::consts::PI / 180.0);
        assert_eq!(
            aoa[ia + na * ib],
            rad(column(names, columns, "alpha_deg")[i])
        );
        assert_eq!(
            aos[ia + na * ib],
            rad(column(names, columns, "beta_deg")[i])
        );
    }
    assert_eq!(
        values(&aedb["AreaRef"]),
        vec![column(names, columns, "aref_m2")[0]]
    );
    assert_eq!(
        values(&aedb["LenRef"]),
        vec![column(names, columns, "lref_m")[0]]
    );
}

#[test]
fn sweep_over_a_hinge_and_altitudes_equals_its_csv_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "sweep",
        "meshes/box_wing.obj",
        "--alpha",
        "-20:20:10",
        "--beta",
        "0,15",
        "--hinge",
        "wing=array@y>0:axis=0,1,0:point=0,0,0",
        "--hinge-angles",
        "wing=0,30,60",
        "--altitude-km",
        "200,300",
        "--shadow",
        "raycast",
        "--backend",
        "cpu",
    ];
    let (aedb, names, columns) = aedb_and_csv(&args, &dir);
    equals_csv(&aedb, &names, &columns, &FIELDS);
    let MatVariable::NumericArray(a) = field(&aedb, "aero.Cf_wX") else {
        panic!()
    };
    assert_eq!(a.dim, vec![5, 2, 3, 2], "α × β × wing × altitude");
    for f in ["solar.Cf_sX", "solar.Cm_sBZ"] {
        assert!(
            values(field(&aedb, f)).iter().all(|v| v.is_nan()),
            "{f} NaN in a gas database"
        );
    }
    // Per-altitude environment, and param_eq under ADBSat's names.
    let q = values(field(&aedb, "fmfray.env.q_pa"));
    let qcol = column(&names, &columns, "q_pa");
    let alt = column(&names, &columns, "altitude_km");
    for (k, h) in [200.0, 300.0].iter().enumerate() {
        let i = alt.iter().position(|x| x == h).unwrap();
        assert_eq!(q[k], qcol[i]);
    }
    assert_eq!(text(field(&aedb, "param_eq.gsi_model")), "sentman");
    assert_eq!(values(field(&aedb, "param_eq.Tw")), vec![300.0, 300.0]);
    let rho = values(field(&aedb, "param_eq.rho"));
    let first = alt.iter().position(|x| *x == 200.0).unwrap();
    assert_eq!(
        rho[5],
        column(&names, &columns, "rho_kg_m3")[first],
        "total mass density"
    );
    assert!(
        rho[1] > 1e15 && rho[2] > 1e15,
        "O and N₂ number densities [m⁻³] at 200 km"
    );
    let inputs: serde_json::Value =
        serde_json::from_str(&text(field(&aedb, "fmfray.inputs"))).unwrap();
    let s = values(field(&aedb, "param_eq.s"))[0];
    assert_eq!(
        Some(s),
        inputs["free_stream"]["speed_ratio"].as_f64(),
        "the laws' speed ratio"
    );
    assert!((s / column(&names, &columns, "s")[first] - 1.0).abs() < 1e-10);
    assert_eq!(inputs["model"], "sentman");
    assert_eq!(inputs["shadow"], "raycast");
}

#[test]
fn tpmc_keeps_its_errors_counts_and_panel_method() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "tpmc",
        "meshes/box_wing.obj",
        "--alpha",
        "0,10",
        "--beta",
        "0,5",
        "--particles",
        "20000",
        "--backend",
        "cpu",
    ];
    let (aedb, names, columns) = aedb_and_csv(&args, &dir);
    equals_csv(&aedb, &names, &columns, &FIELDS[..9]);
    let errors: Vec<(String, String, f64)> = FIELDS[..9]
        .iter()
        .map(|(f, c, _)| (f.replace("aero.", "fmfray.err."), format!("{c}_err"), 1.0))
        .chain(
            ["particles", "rays", "multi_hit_frac"]
                .map(|c| (format!("fmfray.{c}"), c.to_string(), 1.0)),
        )
        .collect();
    let errors: Vec<(&str, &str, f64)> = errors
        .iter()
        .map(|(a, b, s)| (a.as_str(), b.as_str(), *s))
        .collect();
    equals_csv(&aedb, &names, &columns, &errors);
    // The panel method beside it: the JSON's panel_method rows.
    let mut j = args.to_vec();
    j.extend(["--format", "json", "-q"]);
    let doc: serde_json::Value = serde_json::from_str(&ok(&j)).unwrap();
    let panel = values(field(&aedb, "fmfray.panel.Cf_wX"));
    let na = 2;
    for r in doc["panel_method"].as_array().unwrap() {
        let (a, b) = (
            r["alpha_deg"].as_f64().unwrap(),
            r["beta_deg"].as_f64().unwrap(),
        );
        let at = [0.0, 10.0].iter().position(|x| *x == a).unwrap()
            + na * [0.0, 5.0].iter().position(|x| *x == b).unwrap();
        assert_eq!(panel[at], -r["cd"].as_f64().unwrap());
    }
    let e = values(field(&aedb, "fmfray.err.Cf_wX"));
    assert!(
        e.iter().all(|v| *v > 0.0 && *v < 0.05),
        "σ(C_D) of 20k particles: {e:?}"
    );
}

#[test]
fn srp_fills_the_solar_fields_and_leaves_aero_nan() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "srp",
        "meshes/box_wing.obj",
        "--sun-alpha",
        "0,30",
        "--sun-beta",
        "0,10,20",
        "--specular",
        "0.2",
        "--diffuse",
        "0.3",
        "--shadow",
        "raycast",
    ];
    let (aedb, names, columns) = aedb_and_csv(&args, &dir);
    equals_csv(
        &aedb,
        &names,
        &columns,
        &[
            ("solar.Cf_sX", "cd", -1.0),
            ("solar.Cf_sY", "cs", 1.0),
            ("solar.Cf_sZ", "cl", -1.0),
            ("solar.Cm_sBX", "cmx", 1.0),
            ("solar.Cm_sBY", "cmy", 1.0),
            ("solar.Cm_sBZ", "cmz", 1.0),
            ("AreaProj", "aproj_m2", 1.0),
        ],
    );
    assert!(values(field(&aedb, "aero.Cf_wX"))
        .iter()
        .all(|v| v.is_nan()));
    assert_eq!(values(field(&aedb, "param_eq.sol_cR")), vec![0.2, 0.2]);
    assert_eq!(values(field(&aedb, "param_eq.sol_cD")), vec![0.3, 0.3]);
}

#[test]
fn merged_parts_write_the_whole_runs_mat() {
    let dir = tempfile::tempdir().unwrap();
    let base = [
        "sweep",
        "meshes/cube.obj",
        "--alpha",
        "-10:10:5",
        "--beta",
        "0,20",
        "-q",
    ];
    let mut parts = Vec::new();
    for k in 1..=3 {
        let p = dir.path().join(format!("part{k}.json"));
        let mut a = base.to_vec();
        let (shard, out) = (format!("{k}/3"), p.to_str().unwrap().to_string());
        a.extend(["--shard", &shard, "--format", "json", "--out", &out]);
        ok(&a);
        parts.push(out);
    }
    let merged = dir.path().join("merged.mat");
    let mut m = vec![
        "merge",
        "--format",
        "mat",
        "--out",
        merged.to_str().unwrap(),
    ];
    m.extend(parts.iter().map(String::as_str));
    ok(&m);
    let whole = dir.path().join("whole.mat");
    let mut w = base.to_vec();
    w.extend(["--format", "mat", "--out", whole.to_str().unwrap()]);
    ok(&w);
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&whole).unwrap(),
        "the merged parts' MAT file is the whole run's, byte for byte"
    );
}

#[test]
fn mat_is_refused_where_it_cannot_hold_the_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.mat");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec![
                "sweep",
                "meshes/cube.obj",
                "--alpha",
                "0",
                "--beta",
                "0",
                "--format",
                "mat",
            ],
            "give --out FILE.mat",
        ),
        (
            vec![
                "sweep",
                "meshes/cube.obj",
                "--alpha",
                "0,5,0",
                "--beta",
                "0",
                "--format",
                "mat",
                "--out",
                o,
            ],
            "twice: give each angle once",
        ),
        (
            vec![
                "sweep",
                "meshes/cube.obj",
                "--alpha",
                "0:10:5",
                "--beta",
                "0",
                "--shard",
                "1/2",
                "--format",
                "mat",
                "--out",
                o,
            ],
            "merge the parts",
        ),
        (
            vec![
                "sweep",
                "meshes/cube.obj",
                "--alpha",
                "0",
                "--beta",
                "0",
                "--out",
                o,
            ],
            "pass --format mat",
        ),
    ] {
        let r = run(&args);
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{args:?} should fail");
        assert!(e.contains(needle), "{args:?}: '{needle}' not in {e}");
        assert!(!e.contains("panicked"));
        assert!(!out.exists(), "nothing written");
    }
}

/// ADBSat's `calc_coeff.m`, transcribed: the direction-cosine matrices and the panel sums in the
/// geometric (mesh) frame, with fmfray's per-panel `c_p`, `c_τ` the only input from fmfray. The
/// struct built from them equals the MAT file's.
#[test]
fn adbsat_definitions_rebuild_the_struct() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = "meshes/box_wing.obj";
    let (alphas, betas) = ([-20.0, 10.0, 35.0], [-15.0, 0.0, 25.0]);
    let (aedb, _, _) = aedb_and_csv(
        &[
            "sweep",
            mesh,
            "--alpha",
            "-20,10,35",
            "--beta",
            "-15,0,25",
            "--aref",
            "2.5",
            "--lref",
            "1.3",
            "--backend",
            "cpu",
        ],
        &dir,
    );
    let (m, _) = fmfray::mesh::load(&root().join(mesh), &Default::default()).unwrap();
    let (aref, lref) = (2.5, 1.3);
    type M3 = [[f64; 3]; 3];
    let mul = |a: &M3, v: [f64; 3]| -> [f64; 3] {
        [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
    };
    let t = |a: &M3| -> M3 { [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i])) };
    let mm = |a: &M3, b: &M3| -> M3 {
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
    };
    let l_gb: M3 = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
    let l_fb: M3 = [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
    let got = |f: &str| values(field(&aedb, f));
    let (na, _) = (alphas.len(), betas.len());
    for (ib, &b) in betas.iter().enumerate() {
        for (ia, &a) in alphas.iter().enumerate() {
            let (aoa, aos) = (f64::to_radians(a), f64::to_radians(b));
            let (ca, sa, cb, sb) = (aoa.cos(), aoa.sin(), aos.cos(), aos.sin());
            let l_wb: M3 = [
                [cb * ca, sb, sa * cb],
                [-sb * ca, cb, -sa * sb],
                [-sa, 0.0, ca],
            ];
            let l_gw = mm(&l_gb, &t(&l_wb));
            let vdir = mul(&l_gw, [-1.0, 0.0, 0.0]);
            // ADBSat's flow direction is fmfray's, in the mesh frame.
            let u = body_to_mesh(FlowAngles::from_degrees(a, b).flow_dir_body());
            assert!(
                (DVec3::from_array(vdir) - u).length() < 1e-15,
                "flow direction at α {a} β {b}"
            );
            let mut spec = FieldsSpec::new(MeshInput::new(root().join(mesh)));
            spec.alpha = a;
            spec.beta = b;
            let fields = FieldsJob::new(spec, None).unwrap().run().unwrap().fields;
            let (mut cf, mut cm) = (DVec3::ZERO, DVec3::ZERO);
            let v = DVec3::from_array(vdir);
            for (tri, f) in m.triangles.iter().zip(&fields) {
                let [p, q, r] = tri.map(|i| m.vertices[i as usize]);
                let cross = (q - p).cross(r - p);
                let (area, n, bar) = (cross.length() / 2.0, cross.normalize(), (p + q + r) / 3.0);
                let tau = n.cross(v.cross(n));
                let tau = if tau.length() > 0.0 {
                    tau / tau.length()
                } else {
                    DVec3::ZERO
                };
                cf += (tau * f.ctau - n * f.cp) * area;
                cm += (bar.cross(tau) * f.ctau + bar.cross(-n) * f.cp) * area;
            }
            let cf_g = (cf / aref).to_array();
            let cm_g = (cm / (aref * lref)).to_array();
            let cf_w = mul(&t(&l_gw), cf_g);
            let cf_f = mul(&mm(&l_fb, &t(&l_gb)), cf_g);
            let cm_b = mul(&t(&l_gb), cm_g);
            let at = ia + na * ib;
            for (name, want) in [
                ("aero.Cf_wX", cf_w[0]),
                ("aero.Cf_wY", cf_w[1]),
                ("aero.Cf_wZ", cf_w[2]),
                ("aero.Cf_fX", cf_f[0]),
                ("aero.Cf_fY", cf_f[1]),
                ("aero.Cf_fZ", cf_f[2]),
                ("aero.Cm_BX", cm_b[0]),
                ("aero.Cm_BY", cm_b[1]),
                ("aero.Cm_BZ", cm_b[2]),
            ] {
                let g = got(name)[at];
                assert!(
                    (g - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "α {a} β {b} {name}: MAT {g} vs ADBSat's definition {want}"
                );
            }
        }
    }
}

/// A MATLAB user's `a:step:b` (`-45:1:45`) read as fmfray's `start:end:step` gave only −45 and 0,
/// quietly; now it is refused with the range written the other way round.
#[test]
fn matlab_order_ranges_are_refused_not_misread() {
    for (range, fix) in [("-45:1:45", "-45:45:1"), ("0:10:20", "0:20:10")] {
        let o = run(&[
            "sweep",
            "meshes/cube.obj",
            &format!("--alpha={range}"),
            "--beta",
            "0",
        ]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{range} should be refused");
        assert!(
            e.contains("MATLAB's order is start:step:end") && e.contains(&format!("write {fix}")),
            "{range}: {e}"
        );
    }
    // A step that does not land on the end is still fine (0, 3, 6, 9; 0, 6), and so are a single
    // value and a negative range.
    for (range, rows) in [
        ("0:10:3", 4),
        ("0:10:6", 2),
        ("5:5:1", 1),
        ("-90:-30:10", 7),
    ] {
        let csv = ok(&[
            "sweep",
            "meshes/cube.obj",
            &format!("--alpha={range}"),
            "--beta",
            "0",
            "-q",
        ]);
        assert_eq!(csv.lines().count(), rows + 1, "{range}");
    }
}
