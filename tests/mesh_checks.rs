//! Mesh import and checks: every bad input gives an error naming the file and the line,
//! vertex or triangle, never a panic or a silent wrong answer.

use fmfray::mesh::{load, LoadOptions};
use std::path::PathBuf;

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn err(path: &std::path::Path, opts: LoadOptions) -> String {
    load(path, &opts).unwrap_err().to_string()
}

const CUBE_V: &str = "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\nv -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n";
const CUBE_F: &str = "f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

#[test]
fn cube_with_materials_loads() {
    let d = tempfile::tempdir().unwrap();
    let text = format!(
        "mtllib missing.mtl\n{CUBE_V}usemtl gold\n{}usemtl kapton\n{}",
        &CUBE_F[..40],
        &CUBE_F[40..]
    );
    let p = write(&d, "cube.obj", &text);
    let (m, r) = load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.material_names, vec!["gold", "kapton"]);
    assert_eq!(r.triangles, 12);
    assert!(r.closed && r.warnings.is_empty());
    assert!((r.enclosed_volume_m3 - 1.0).abs() < 1e-12 && (r.total_area_m2 - 6.0).abs() < 1e-12);
    assert_eq!(
        m.material.iter().filter(|&&k| k == 0).count(),
        5,
        "5 faces before the second usemtl"
    );
}

#[test]
fn scale_converts_to_metres() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        &d,
        "cube_mm.obj",
        &format!("{CUBE_V}{CUBE_F}").replace("0.5", "500"),
    );
    let (_, r) = load(
        &p,
        &LoadOptions {
            scale: 1e-3,
            ..Default::default()
        },
    )
    .unwrap();
    assert!((r.enclosed_volume_m3 - 1.0).abs() < 1e-12);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    assert!(err(
        &p,
        LoadOptions {
            scale: 0.0,
            ..Default::default()
        }
    )
    .contains("invalid scale"));
    // The same file read as metres is a 1 km box: the report warns and names the scale. A
    // box of 5 mm warns the other way; 1 cm … 100 m is quiet.
    let units = |scale: f64| {
        let (_, r) = load(
            &p,
            &LoadOptions {
                scale,
                ..Default::default()
            },
        )
        .unwrap();
        r.warnings
            .iter()
            .find(|w| w.contains("across"))
            .cloned()
            .unwrap_or_default()
    };
    let big = units(1.0);
    assert!(
        big.contains("1.0000e3 m across") && big.contains("`scale` 0.001"),
        "{big}"
    );
    assert!(units(5e-6).contains("smaller than any spacecraft"));
    assert_eq!(units(2e-5), "", "2 cm is a spacecraft's size");
    assert_eq!(units(0.0999), "", "99.9 m too");
}

#[test]
fn nan_vertex_names_the_line() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        &d,
        "nan.obj",
        &format!("{CUBE_V}{CUBE_F}").replacen("v 0.5 0.5 -0.5", "v 0.5 nan -0.5", 1),
    );
    let e = err(&p, LoadOptions::default());
    assert!(
        e.contains("nan.obj") && e.contains("line 3") && e.contains("non-finite"),
        "{e}"
    );
}

/// CR-only (classic Mac) and CRLF line endings read as the same mesh as LF ones, and errors
/// still name the right line.
#[test]
fn cr_and_crlf_line_endings() {
    let d = tempfile::tempdir().unwrap();
    let lf = format!("{CUBE_V}{CUBE_F}");
    let (m, _) = load(&write(&d, "lf.obj", &lf), &LoadOptions::default()).unwrap();
    for (name, text) in [
        ("cr.obj", lf.replace('\n', "\r")),
        ("crlf.obj", lf.replace('\n', "\r\n")),
    ] {
        let (c, _) = load(&write(&d, name, &text), &LoadOptions::default()).unwrap();
        assert_eq!(c.triangles, m.triangles, "{name}");
        assert_eq!(c.vertices, m.vertices, "{name}");
        let bad = text.replacen("v 0.5 0.5 -0.5", "v 0.5 nan -0.5", 1);
        let e = err(&write(&d, name, &bad), LoadOptions::default());
        assert!(
            e.contains("line 3") && e.contains("non-finite"),
            "{name}: {e}"
        );
    }
}

#[test]
fn empty_and_missing_files() {
    let d = tempfile::tempdir().unwrap();
    let p = write(&d, "empty.obj", "");
    let e = err(&p, LoadOptions::default());
    assert!(e.contains("empty.obj") && e.contains("no triangles"), "{e}");
    let missing = d.path().join("nope.obj");
    let e = err(&missing, LoadOptions::default());
    assert!(e.contains("nope.obj"), "{e}");
    let p = write(&d, "mesh.ply", "ply");
    assert!(err(&p, LoadOptions::default()).contains(".obj or .stl"));
}

#[test]
fn out_of_range_index_names_the_line() {
    let d = tempfile::tempdir().unwrap();
    let p = write(&d, "idx.obj", &format!("{CUBE_V}{CUBE_F}f 1 2 9\n"));
    let e = err(&p, LoadOptions::default());
    assert!(e.contains("line 21") && e.contains("out of range"), "{e}");
    let p = write(&d, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    assert!(err(&p, LoadOptions::default()).contains("line 4"));
}

#[test]
fn inward_cube_suggests_flip_normals() {
    let d = tempfile::tempdir().unwrap();
    let flipped: String = CUBE_F
        .lines()
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            format!("f {} {} {}\n", w[1], w[3], w[2])
        })
        .collect();
    let p = write(&d, "inward.obj", &format!("{CUBE_V}{flipped}"));
    let e = err(&p, LoadOptions::default());
    assert!(
        e.contains("inward") && e.contains("`flip_normals`") && e.contains("line 9"),
        "{e}"
    );
    let (_, r) = load(
        &p,
        &LoadOptions {
            flip_normals: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!((r.enclosed_volume_m3 - 1.0).abs() < 1e-12);
}

#[test]
fn degenerate_triangle_is_an_error_or_dropped() {
    let d = tempfile::tempdir().unwrap();
    let p = write(&d, "degen.obj", &format!("{CUBE_V}{CUBE_F}f 1 2 2\n"));
    let e = err(&p, LoadOptions::default());
    assert!(
        e.contains("degenerate")
            && e.contains("triangle 12 (line 21)")
            && e.contains("`drop_degenerate`"),
        "{e}"
    );
    let (m, r) = load(
        &p,
        &LoadOptions {
            drop_degenerate: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(m.triangles.len(), 12);
    assert!(r.warnings.iter().any(|w| w.contains("dropped 1")));
}

#[test]
fn inconsistent_winding_names_both_triangles() {
    let d = tempfile::tempdir().unwrap();
    // Flip one face of the cube: its edges now run the same way as its neighbours'.
    let f = CUBE_F.replacen("f 5 6 7", "f 5 7 6", 1);
    let p = write(&d, "wind.obj", &format!("{CUBE_V}{f}"));
    let e = err(&p, LoadOptions::default());
    assert!(
        e.contains("inconsistent winding")
            && e.contains("triangle 2 (line 11)")
            && e.contains("`lenient`"),
        "{e}"
    );
    let (_, r) = load(
        &p,
        &LoadOptions {
            lenient: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        !r.closed
            && r.warnings
                .iter()
                .any(|w| w.contains("inconsistent winding"))
    );
}

#[test]
fn open_mesh_warns() {
    let d = tempfile::tempdir().unwrap();
    // Drop the last face (two triangles): four open edges remain.
    let faces: Vec<&str> = CUBE_F.lines().take(10).collect();
    let p = write(&d, "open.obj", &format!("{CUBE_V}{}\n", faces.join("\n")));
    let (_, r) = load(&p, &LoadOptions::default()).unwrap();
    assert!(!r.closed && r.open_edges == 4, "{r:?}");
    assert!(r.warnings.iter().any(|w| w.contains("4 open edge(s)")));
}

fn stl_ascii_cube() -> String {
    let v: Vec<[f32; 3]> = CUBE_V
        .lines()
        .map(|l| {
            let w: Vec<f32> = l
                .split_whitespace()
                .skip(1)
                .map(|x| x.parse().unwrap())
                .collect();
            [w[0], w[1], w[2]]
        })
        .collect();
    let mut s = String::from("solid cube\n");
    for l in CUBE_F.lines() {
        let idx: Vec<usize> = l
            .split_whitespace()
            .skip(1)
            .map(|x| x.parse::<usize>().unwrap() - 1)
            .collect();
        s += "facet normal 0 0 0\nouter loop\n";
        for i in idx {
            s += &format!("vertex {} {} {}\n", v[i][0], v[i][1], v[i][2]);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid cube\n"
}

#[test]
fn stl_ascii_and_binary() {
    let d = tempfile::tempdir().unwrap();
    let p = write(&d, "cube.stl", &stl_ascii_cube());
    let (m, r) = load(&p, &LoadOptions::default()).unwrap();
    assert_eq!((m.triangles.len(), m.vertices.len()), (12, 8));
    assert!(r.closed && (r.enclosed_volume_m3 - 1.0).abs() < 1e-12);
    // Binary: write the same triangles with stl_io's own writer.
    let tris: Vec<stl_io::Triangle> = m
        .triangles
        .iter()
        .map(|t| stl_io::Triangle {
            normal: stl_io::Normal::new([0.0; 3]),
            vertices: t.map(|k| {
                let v = m.vertices[k as usize];
                stl_io::Vertex::new([v.x as f32, v.y as f32, v.z as f32])
            }),
        })
        .collect();
    let pb = d.path().join("cube_bin.stl");
    let mut f = std::fs::File::create(&pb).unwrap();
    stl_io::write_stl(&mut f, tris.iter()).unwrap();
    drop(f);
    let (mb, rb) = load(&pb, &LoadOptions::default()).unwrap();
    assert_eq!(mb.triangles.len(), 12);
    assert!((rb.enclosed_volume_m3 - 1.0).abs() < 1e-12);
    // A binary file cut short, or holding more triangles than its header says, is refused with
    // both counts (not "failed to fill whole buffer", not a silent partial mesh).
    let full = std::fs::read(&pb).unwrap();
    let cut = d.path().join("cut.stl");
    std::fs::write(&cut, &full[..84 + 50 * 7 + 20]).unwrap();
    let e = err(&cut, LoadOptions::default());
    assert!(
        e.contains("cut.stl") && e.contains("truncated: header says 12 triangles, file holds 7"),
        "{e}"
    );
    let mut lying = full.clone();
    lying[80..84].copy_from_slice(&10u32.to_le_bytes());
    let lie = d.path().join("lie.stl");
    std::fs::write(&lie, &lying).unwrap();
    let e = err(&lie, LoadOptions::default());
    assert!(
        e.contains("header says 10 triangles but the file holds 12"),
        "{e}"
    );
    std::fs::write(d.path().join("tiny.stl"), [0u8; 40]).unwrap();
    let e = err(&d.path().join("tiny.stl"), LoadOptions::default());
    assert!(e.contains("truncated: 40 bytes"), "{e}");
    let p = write(&d, "bad.stl", "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 nan\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n");
    let e = err(&p, LoadOptions::default());
    assert!(e.contains("bad.stl"), "{e}");
}

/// Every shipped mesh is exactly what the generator makes (so `fmfray mesh all` regenerates them).
#[test]
fn shipped_meshes_match_the_generator() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("meshes");
    for s in fmfray::mesh::generate::shipped().unwrap() {
        let (m, r) = load(&dir.join(s.file), &LoadOptions::default()).unwrap();
        assert_eq!(m.triangles.len(), s.mesh.triangles.len(), "{}", s.file);
        for t in 0..m.triangles.len() {
            assert_eq!(
                m.triangle(t),
                s.mesh.triangle(t),
                "{} triangle {t} differs (run `fmfray mesh all`)",
                s.file
            );
        }
        assert_eq!(m.material_names, s.mesh.material_names);
        assert!(r.warnings.is_empty(), "{}: {:?}", s.file, r.warnings);
    }
}
