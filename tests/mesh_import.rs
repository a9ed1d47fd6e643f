//! The fast importer (issue 18): the same meshes as a plain reference reader, vertex for vertex;
//! STL binary and ASCII against OBJ; duplicated faces found (and dropped on request); special
//! files refused before anything is read.

use fmfray::mesh::{generate, load, LoadOptions, Mesh};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Vertices, triangles, `usemtl` names, and per triangle its material (0 = none, else 1 + the
/// name's index).
type Reference = (Vec<[f64; 3]>, Vec<[u32; 3]>, Vec<String>, Vec<usize>);

/// The reference reader: `tobj` (triangulate, single index; the `usemtl` names given to it as
/// a material library so that the groups survive without a .mtl file), then one std HashMap
/// over the coordinate bits (±0 equal) numbering vertices in order of first appearance — the
/// loader this project used before its own parser.
fn reference_obj(text: &str) -> Reference {
    let mut names: Vec<String> = Vec::new();
    for l in text.lines() {
        if let Some(n) = l.trim().strip_prefix("usemtl ") {
            if !names.iter().any(|x| x == n.trim()) {
                names.push(n.trim().to_string());
            }
        }
    }
    let lib = names.clone();
    let loader = move |_: &Path| -> tobj::MTLLoadResult {
        let mats = lib
            .iter()
            .map(|n| tobj::Material {
                name: n.clone(),
                ..Default::default()
            })
            .collect();
        Ok((
            mats,
            lib.iter()
                .enumerate()
                .map(|(i, n)| (n.clone(), i))
                .collect(),
        ))
    };
    let src = format!("mtllib names\n{text}");
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut src.as_bytes(), &opts, loader).unwrap();
    let mut map: HashMap<[u64; 3], u32> = HashMap::new();
    let (mut verts, mut tris, mut mats) = (Vec::new(), Vec::new(), Vec::new());
    for m in &models {
        let p = &m.mesh.positions;
        for t in m.mesh.indices.chunks_exact(3) {
            tris.push([t[0], t[1], t[2]].map(|k| {
                let v = [
                    p[3 * k as usize],
                    p[3 * k as usize + 1],
                    p[3 * k as usize + 2],
                ];
                *map.entry(v.map(|c| (c + 0.0).to_bits()))
                    .or_insert_with(|| {
                        verts.push(v);
                        verts.len() as u32 - 1
                    })
            }));
            mats.push(m.mesh.material_id.map_or(0, |i| i + 1));
        }
    }
    (verts, tris, names, mats)
}

/// The reference STL reader: `stl_io`, then the same first-appearance weld.
fn reference_stl(bytes: &[u8]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let stl = stl_io::read_stl(&mut std::io::Cursor::new(bytes)).unwrap();
    let mut map: HashMap<[u64; 3], u32> = HashMap::new();
    let mut verts = Vec::new();
    let tris = stl
        .faces
        .iter()
        .map(|f| {
            f.vertices.map(|k| {
                let v = stl.vertices[k].0.map(f64::from);
                *map.entry(v.map(|c| (c + 0.0).to_bits()))
                    .or_insert_with(|| {
                        verts.push(v);
                        verts.len() as u32 - 1
                    })
            })
        })
        .collect();
    (verts, tris)
}

fn same_as_reference(m: &Mesh, text: &str) {
    let (v, t, names, mats) = reference_obj(text);
    let verts: Vec<[f64; 3]> = m.vertices.iter().map(|p| p.to_array()).collect();
    assert_eq!(verts, v, "{}: vertices", m.source.display());
    assert_eq!(m.triangles, t, "{}: triangles", m.source.display());
    let used: Vec<String> = m
        .material
        .iter()
        .map(|&k| m.material_names[k as usize].clone())
        .collect();
    let expected: Vec<String> = mats
        .iter()
        .map(|&k| {
            if k == 0 {
                "default".to_string()
            } else {
                names[k - 1].clone()
            }
        })
        .collect();
    assert_eq!(used, expected, "{}: materials", m.source.display());
}

#[test]
fn shipped_meshes_load_vertex_for_vertex_as_the_reference_reader() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "obj") {
            let (m, _) = load(&p, &LoadOptions::default()).unwrap();
            same_as_reference(&m, &std::fs::read_to_string(&p).unwrap());
            n += 1;
        }
    }
    assert!(n >= 16, "{n} shipped meshes");
}

#[test]
fn shuffled_repeated_vertices_weld_in_order_of_first_use() {
    // A box-wing written with every vertex three times (shuffled lines, one copy −0.0-signed
    // where it is zero) and faces that pick copies at random: it welds to the same mesh.
    let (m, _) = generate::box_wing().unwrap();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let nv = m.vertices.len();
    let mut order: Vec<usize> = (0..3 * nv).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, rnd() as usize % (i + 1));
    }
    let mut text = String::new();
    let mut line_of = vec![0usize; 3 * nv];
    for (line, &k) in order.iter().enumerate() {
        let v = m.vertices[k % nv];
        let neg = |c: f64| {
            if c == 0.0 && k / nv == 1 {
                "-0".to_string()
            } else {
                format!("{c}")
            }
        };
        text += &format!("v {} {} {}\n", neg(v.x), neg(v.y), neg(v.z));
        line_of[k] = line + 1;
    }
    for t in &m.triangles {
        let c = t.map(|k| line_of[k as usize + nv * (rnd() as usize % 3)]);
        text += &format!("f {} {} {}\n", c[0], c[1], c[2]);
    }
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "shuffled.obj", text.as_bytes());
    let (w, r) = load(&p, &LoadOptions::default()).unwrap();
    same_as_reference(&w, &text);
    assert_eq!(w.vertices.len(), nv);
    let (_, r0) = fmfray::mesh::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/box_wing.obj"),
        &LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(r.total_area_m2, r0.total_area_m2);
    assert_eq!(r.enclosed_volume_m3, r0.enclosed_volume_m3);
    assert_eq!(
        (r.components, r.closed, r.open_edges),
        (r0.components, r0.closed, r0.open_edges)
    );
}

#[test]
fn stl_binary_and_ascii_give_the_obj_mesh() {
    // A cuboid whose coordinates are exact in f32, so its STL reads back to the same numbers.
    let d = tempfile::tempdir().unwrap();
    let (m, _) =
        generate::cuboid(glam::DVec3::new(2.0, 1.0, 0.5), [2, 2, 4], "default", "c").unwrap();
    let bin = write(d.path(), "c.stl", &generate::to_stl(&m, "cuboid"));
    let (b, rb) = load(&bin, &LoadOptions::default()).unwrap();
    let obj = write(d.path(), "c.obj", generate::to_obj(&m, "cuboid").as_bytes());
    let (o, ro) = load(&obj, &LoadOptions::default()).unwrap();
    assert_eq!(b.vertices, o.vertices);
    assert_eq!(b.triangles, o.triangles);
    let (rv, rt) = reference_stl(&std::fs::read(&bin).unwrap());
    assert_eq!(
        b.vertices.iter().map(|v| v.to_array()).collect::<Vec<_>>(),
        rv
    );
    assert_eq!(b.triangles, rt);
    assert_eq!(rb.total_area_m2, ro.total_area_m2);
    assert_eq!(rb.enclosed_volume_m3, ro.enclosed_volume_m3);
    // ASCII, two solids, CRLF: the same again, with facet lines in messages.
    let mut text = String::new();
    for (s, range) in [
        (0, 0..b.triangles.len() / 2),
        (1, b.triangles.len() / 2..b.triangles.len()),
    ] {
        text += &format!("solid part{s}\r\n");
        for t in range {
            text += "  facet normal 0 0 0\r\n    outer loop\r\n";
            for v in b.triangle(t) {
                text += &format!(
                    "      vertex {} {} {}\r\n",
                    v.x as f32, v.y as f32, v.z as f32
                );
            }
            text += "    endloop\r\n  endfacet\r\n";
        }
        text += &format!("endsolid part{s}\r\n");
    }
    let asc = write(d.path(), "a.stl", text.as_bytes());
    let (a, _) = load(&asc, &LoadOptions::default()).unwrap();
    assert_eq!(a.vertices, o.vertices);
    // stl_io reads one solid: compare it with the first.
    let first = &text[..text.find("endsolid part0").unwrap()];
    let (rv, _) = reference_stl(format!("{first}endsolid part0\n").as_bytes());
    assert_eq!(
        a.vertices[..rv.len()]
            .iter()
            .map(|v| v.to_array())
            .collect::<Vec<_>>(),
        rv
    );
    assert_eq!(a.triangles, o.triangles);
    let bad = text.replacen("outer loop", "outer lop", 1);
    let e = load(
        &write(d.path(), "bad.stl", bad.as_bytes()),
        &LoadOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("line 3: expected 'outer loop', found 'outer lop'"),
        "{e}"
    );
    let cut = &text[..text.len() / 3];
    let e = load(
        &write(d.path(), "cut.stl", cut.as_bytes()),
        &LoadOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("'endsolid' is missing"), "{e}");
}

#[test]
fn a_binary_stl_whose_header_starts_with_solid_is_binary() {
    let d = tempfile::tempdir().unwrap();
    let (m, _) = generate::cuboid(glam::DVec3::ONE, [1, 1, 1], "default", "cube").unwrap();
    let mut bytes = generate::to_stl(&m, "x");
    bytes[..16].copy_from_slice(b"solid SolidWorks");
    let (b, r) = load(&write(d.path(), "s.stl", &bytes), &LoadOptions::default()).unwrap();
    assert_eq!((b.triangles.len(), r.closed), (12, true));
    assert!((r.enclosed_volume_m3 - 1.0).abs() < 1e-12);
    bytes.truncate(bytes.len() - 30);
    let e = load(&write(d.path(), "t.stl", &bytes), &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("truncated: header says 12 triangles, file holds 11"),
        "{e}"
    );
}

/// Duplicated faces are refused, naming the first pair's lines and the flag, as zero-area faces
/// are (issue 29: kept, two copies of every face were twice the drag), and dropped on request.
#[test]
fn duplicated_faces_are_refused_and_dropped_on_request() {
    let d = tempfile::tempdir().unwrap();
    let cube =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/cube.obj"))
            .unwrap();
    let faces: String = cube
        .lines()
        .filter(|l| l.starts_with("f "))
        .map(|l| format!("{l}\n"))
        .collect();
    let twice = write(d.path(), "twice.obj", format!("{cube}{faces}").as_bytes());
    let w = load(&twice, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(w.contains("twice.obj"), "{w}");
    assert!(
        w.contains("12 duplicated face(s)") && w.contains("`drop_duplicates`"),
        "{w}"
    );
    let first_face_line = cube.lines().position(|l| l.starts_with("f ")).unwrap() + 1;
    let copy_line = cube.lines().count() + 1;
    assert!(
        w.contains(&format!(
            "triangle 12 (line {copy_line}), a copy of triangle 0 (line {first_face_line})"
        )),
        "{w}"
    );
    let opts = LoadOptions {
        drop_duplicates: true,
        ..Default::default()
    };
    let (m, r) = load(&twice, &opts).unwrap();
    assert_eq!((m.triangles.len(), r.closed), (12, true));
    assert!((r.total_area_m2 - 6.0).abs() < 1e-12 && (r.enclosed_volume_m3 - 1.0).abs() < 1e-12);
    assert!(r
        .warnings
        .iter()
        .any(|w| w.starts_with("dropped 12 duplicated face(s)")));
    // A rotated copy (same winding) is a duplicate; the reversed face of a two-sided sheet is not.
    let sheet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 1\nf 2 3 1\n";
    let w = load(
        &write(d.path(), "sheet.obj", sheet.as_bytes()),
        &LoadOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        w.contains("1 duplicated face(s)")
            && w.contains("triangle 2 (line 6), a copy of triangle 0 (line 4)"),
        "{w}"
    );
    let (_, r) = load(
        &write(
            d.path(),
            "plate.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 1\n",
        ),
        &LoadOptions::default(),
    )
    .unwrap();
    assert!(r.warnings.is_empty() && r.closed, "{:?}", r.warnings);
}

#[test]
fn folders_and_devices_are_refused_before_reading() {
    let d = tempfile::tempdir().unwrap();
    let folder = d.path().join("mesh.obj");
    std::fs::create_dir(&folder).unwrap();
    let e = load(&folder, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a regular file"), "{e}");
    #[cfg(unix)]
    {
        let dev = d.path().join("zero.stl");
        std::os::unix::fs::symlink("/dev/zero", &dev).unwrap();
        let e = load(&dev, &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }
}
