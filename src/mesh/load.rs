//! Mesh import: Wavefront OBJ (tobj; `usemtl` groups become material ids) and STL (stl_io;
//! binary and ASCII), followed by the checks of [`super::check`].
//!
//! OBJ files are first scanned line by line, so that a bad number or index is reported with its
//! line; the triangles tobj produces keep file order, so later messages cite lines too.

use super::check::{check_topology, degenerate_triangles, describe, weld, MeshReport};
use super::Mesh;
use crate::error::{Error, Result};
use glam::DVec3;
use std::collections::HashMap;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

/// How to read a mesh file.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct LoadOptions {
    /// Factor from file units to metres (e.g. 0.001 for a CAD mesh in mm).
    pub scale: f64,
    /// Reverse every triangle's winding (for meshes whose normals point inward).
    pub flip_normals: bool,
    /// Drop zero-area triangles with a warning instead of failing.
    pub drop_degenerate: bool,
    /// Report inconsistent winding as a warning instead of an error.
    pub lenient: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            scale: 1.0,
            flip_normals: false,
            drop_degenerate: false,
            lenient: false,
        }
    }
}

/// Reads, scales and checks a mesh. The format follows the extension (`.obj`, `.stl`).
pub fn load(path: &Path, opts: &LoadOptions) -> Result<(Mesh, MeshReport)> {
    if !(opts.scale.is_finite() && opts.scale > 0.0) {
        return Err(Error::parameter(
            "--scale",
            opts.scale,
            "a factor > 0 from file units to metres",
        ));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let (raw, lines) = match ext.as_deref() {
        Some("obj") => read_obj(path, &bytes)?,
        Some("stl") => (read_stl(path, &bytes)?, None),
        _ => {
            return Err(Error::mesh(
                path,
                "unknown mesh format: the file name must end in .obj or .stl",
            ))
        }
    };
    finish(raw, lines, opts)
}

/// Builds a checked mesh from raw parts (used by the loaders and the generators).
pub fn finish(
    mut mesh: Mesh,
    mut lines: Option<Vec<u32>>,
    opts: &LoadOptions,
) -> Result<(Mesh, MeshReport)> {
    let path = mesh.source.clone();
    if mesh.triangles.is_empty() {
        return Err(Error::mesh(
            path,
            "the mesh has no triangles (empty file, or no faces)",
        ));
    }
    for (i, v) in mesh.vertices.iter().enumerate() {
        if !v.is_finite() {
            return Err(Error::mesh(
                path,
                format!(
                    "vertex {i} has a non-finite coordinate ({}, {}, {}); fix the file",
                    v.x, v.y, v.z
                ),
            ));
        }
    }
    for v in &mut mesh.vertices {
        *v *= opts.scale;
    }
    if opts.flip_normals {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
    let mut warnings = Vec::new();
    let bad = degenerate_triangles(&mesh);
    if !bad.is_empty() {
        let first = describe(bad[0], lines.as_deref());
        if !opts.drop_degenerate {
            return Err(Error::mesh(
                path,
                format!(
                    "{} degenerate (zero-area) triangle(s), first: {first}; they have no normal. \
                     Pass --drop-degenerate to drop them, or fix the mesh",
                    bad.len()
                ),
            ));
        }
        warnings.push(format!(
            "dropped {} degenerate (zero-area) triangle(s), first: {first}",
            bad.len()
        ));
        let mut keep = vec![true; mesh.triangles.len()];
        for &b in &bad {
            keep[b] = false;
        }
        let mut k = 0;
        mesh.triangles.retain(|_| (keep[k], k += 1).0);
        k = 0;
        mesh.material.retain(|_| (keep[k], k += 1).0);
        if let Some(l) = lines.as_mut() {
            k = 0;
            l.retain(|_| (keep[k], k += 1).0);
        }
        if mesh.triangles.is_empty() {
            return Err(Error::mesh(
                path,
                "every triangle is degenerate: nothing is left",
            ));
        }
    }
    let mut report = check_topology(&mesh, lines.as_deref(), opts.lenient)?;
    warnings.append(&mut report.warnings);
    report.warnings = warnings;
    Ok((mesh, report))
}

/// The OBJ pre-scan: validates numbers and indices with line numbers, collects `usemtl` names
/// in order of first use, and records the source line of every triangle tobj will produce.
struct ObjScan {
    usemtl: Vec<String>,
    triangle_lines: Vec<u32>,
}

fn scan_obj(path: &Path, text: &str) -> Result<ObjScan> {
    let err = |line: usize, msg: String| Error::mesh(path, format!("line {line}: {msg}"));
    let mut nv = 0i64;
    let mut usemtl: Vec<String> = Vec::new();
    let mut triangle_lines = Vec::new();
    let mut pending: Vec<(usize, i64)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let line = raw.trim();
        let mut w = line.split_whitespace();
        match w.next() {
            Some("v") => {
                let xs: Vec<&str> = w.take(3).collect();
                if xs.len() < 3 {
                    return Err(err(ln, format!("vertex needs 3 coordinates: '{line}'")));
                }
                for x in xs {
                    match x.parse::<f64>() {
                        Ok(v) if v.is_finite() => {}
                        Ok(_) => {
                            return Err(err(
                                ln,
                                format!(
                                    "vertex {nv} has a non-finite coordinate '{x}'; fix the file"
                                ),
                            ))
                        }
                        Err(_) => return Err(err(ln, format!("'{x}' is not a number"))),
                    }
                }
                nv += 1;
            }
            Some("f") => {
                let idx: Vec<&str> = w.collect();
                if idx.len() < 3 {
                    return Err(err(
                        ln,
                        format!("a face needs at least 3 vertices: '{line}'"),
                    ));
                }
                for tok in &idx {
                    let first = tok.split('/').next().unwrap_or("");
                    let k: i64 = first
                        .parse()
                        .map_err(|_| err(ln, format!("'{tok}' is not a vertex index")))?;
                    match k {
                        0 => return Err(err(ln, "vertex index 0 (OBJ indices start at 1)".into())),
                        k if k < 0 && -k > nv => {
                            return Err(err(
                                ln,
                                format!("relative vertex index {k} points before the first vertex"),
                            ))
                        }
                        k if k > 0 => pending.push((ln, k)),
                        _ => {}
                    }
                }
                triangle_lines.extend(std::iter::repeat_n(ln as u32, idx.len() - 2));
            }
            Some("usemtl") => {
                let name = line["usemtl".len()..].trim().to_string();
                if !name.is_empty() && !usemtl.contains(&name) {
                    usemtl.push(name);
                }
            }
            _ => {}
        }
    }
    if let Some(&(ln, k)) = pending.iter().find(|(_, k)| *k > nv) {
        return Err(err(
            ln,
            format!("vertex index {k} is out of range: the file has {nv} vertices"),
        ));
    }
    Ok(ObjScan {
        usemtl,
        triangle_lines,
    })
}

const SENTINEL_MTL: &str = "__fmfray_usemtl_names__";

fn read_obj(path: &Path, bytes: &[u8]) -> Result<(Mesh, Option<Vec<u32>>)> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        Error::mesh(
            path,
            format!(
                "not a text OBJ file (invalid UTF-8 at byte {})",
                e.valid_up_to()
            ),
        )
    })?;
    // Lone carriage returns (classic Mac line endings) end lines too; CRLF stays one break.
    let normalized;
    let text = if text.bytes().any(|b| b == b'\r') {
        normalized = text.replace("\r\n", "\n").replace('\r', "\n");
        normalized.as_str()
    } else {
        text
    };
    let bytes = text.as_bytes();
    let scan = scan_obj(path, text)?;
    // GSI parameters come from the command line, so .mtl contents are not needed; a synthetic
    // material library made of the `usemtl` names keeps the groups even without the .mtl file.
    let names = scan.usemtl.clone();
    let loader = move |p: &Path| -> tobj::MTLLoadResult {
        if p == Path::new(SENTINEL_MTL) {
            let mats = names
                .iter()
                .map(|n| tobj::Material {
                    name: n.clone(),
                    ..Default::default()
                })
                .collect();
            let map = names
                .iter()
                .enumerate()
                .map(|(i, n)| (n.clone(), i))
                .collect();
            Ok((mats, map))
        } else {
            Err(tobj::LoadError::OpenFileFailed)
        }
    };
    let header = format!("mtllib {SENTINEL_MTL}\n");
    let mut reader = BufReader::new(header.as_bytes().chain(bytes));
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut reader, &opts, loader)
        .map_err(|e| Error::mesh(path, format!("OBJ parse error: {e}")))?;

    // Material 0 is "default" (faces before any usemtl); usemtl names follow.
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut material = Vec::new();
    for m in &models {
        let base = (positions.len()) as u32;
        for p in m.mesh.positions.chunks_exact(3) {
            positions.push(DVec3::new(p[0], p[1], p[2]));
        }
        let mat = m.mesh.material_id.map_or(0, |i| i as u32 + 1);
        for t in m.mesh.indices.chunks_exact(3) {
            triangles.push([base + t[0], base + t[1], base + t[2]]);
            material.push(mat);
        }
    }
    let lines = (scan.triangle_lines.len() == triangles.len()).then_some(scan.triangle_lines);
    let mut material_names = vec!["default".to_string()];
    material_names.extend(scan.usemtl);
    let mesh = assemble(
        path.to_path_buf(),
        positions,
        triangles,
        material,
        material_names,
    );
    Ok((mesh, lines))
}

/// For a binary STL (80-byte header, u32 count, 50 bytes per triangle), an error unless the size
/// matches the count exactly: a truncated file, or one holding more triangles than its header
/// says, is refused with both numbers. A file that starts with `solid` and does not match a
/// binary layout is left to the ASCII reader.
fn check_binary_stl_size(path: &Path, bytes: &[u8]) -> Result<()> {
    if bytes.len() < 84 {
        if bytes.trim_ascii_start().starts_with(b"solid") {
            return Ok(());
        }
        return Err(Error::mesh(
            path,
            format!(
                "truncated: {} bytes, shorter than a binary STL's 84-byte header and count",
                bytes.len()
            ),
        ));
    }
    let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    let expected = 84 + 50 * count;
    let len = bytes.len() as u64;
    if len == expected || bytes.trim_ascii_start().starts_with(b"solid") {
        return Ok(());
    }
    let held = (len - 84) / 50;
    Err(Error::mesh(
        path,
        if len < expected {
            format!(
                "truncated: header says {count} triangles, file holds {held} (expected {expected} bytes, found {len}); re-export or re-download the file"
            )
        } else {
            format!(
                "the header says {count} triangles but the file holds {held}{} ({len} bytes for {expected}); the file is corrupt: re-export it",
                if (len - 84) % 50 == 0 { "" } else { " and a partial one" }
            )
        },
    ))
}

fn read_stl(path: &Path, bytes: &[u8]) -> Result<Mesh> {
    check_binary_stl_size(path, bytes)?;
    let mut cur = std::io::Cursor::new(bytes);
    let stl = stl_io::read_stl(&mut cur)
        .map_err(|e| Error::mesh(path, format!("STL parse error: {e}")))?;
    let positions: Vec<DVec3> = stl
        .vertices
        .iter()
        .map(|v| DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
        .collect();
    let mut triangles = Vec::with_capacity(stl.faces.len());
    for (i, f) in stl.faces.iter().enumerate() {
        if f.vertices.iter().any(|&k| k >= positions.len()) {
            return Err(Error::mesh(
                path,
                format!("triangle {i} has a vertex index out of range"),
            ));
        }
        triangles.push(f.vertices.map(|k| k as u32));
    }
    let n = triangles.len();
    Ok(assemble(
        path.to_path_buf(),
        positions,
        triangles,
        vec![0; n],
        vec!["default".into()],
    ))
}

/// Welds identical positions, remaps triangles and drops unused material names.
pub(crate) fn assemble(
    source: PathBuf,
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    material: Vec<u32>,
    material_names: Vec<String>,
) -> Mesh {
    let (vertices, remap) = weld(&positions);
    let triangles = triangles
        .into_iter()
        .map(|t| t.map(|k| remap[k as usize]))
        .collect();
    let mut used: HashMap<u32, u32> = HashMap::new();
    let mut names = Vec::new();
    let mut ids: Vec<u32> = material.clone();
    ids.sort_unstable();
    ids.dedup();
    for id in ids {
        used.insert(id, names.len() as u32);
        names.push(material_names[id as usize].clone());
    }
    let material = material.iter().map(|m| used[m]).collect();
    Mesh {
        vertices,
        triangles,
        material,
        material_names: names,
        source,
    }
}
