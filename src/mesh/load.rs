//! Mesh import: Wavefront OBJ and STL (binary and ASCII; parsers in [`super::read`]), vertex
//! welding ([`super::weld`]), then the checks of [`super::check`].
//!
//! Every triangle of an OBJ file keeps its source line, so later messages cite lines too.
//! Vertices are numbered in order of first use by the triangles (file order), whatever the
//! order of the `v` lines, and unused vertices are dropped.

use super::check::{analyse, degenerate_triangles, describe, Incidence, MeshReport};
use super::read::{read_obj, read_stl, ReadTiming};
use super::{weld, Mesh};
use crate::error::{Error, Result};
use glam::DVec3;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to read a mesh file.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct LoadOptions {
    /// Factor from file units to metres (e.g. 0.001 for a CAD mesh in mm).
    pub scale: f64,
    /// Reverse every triangle's winding (for meshes whose normals point inward).
    pub flip_normals: bool,
    /// Drop zero-area triangles with a warning instead of failing.
    pub drop_degenerate: bool,
    /// Drop faces that repeat an earlier face (same vertices, same winding) instead of warning.
    pub drop_duplicates: bool,
    /// Report inconsistent winding as a warning instead of an error.
    pub lenient: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            scale: 1.0,
            flip_normals: false,
            drop_degenerate: false,
            drop_duplicates: false,
            lenient: false,
        }
    }
}

/// Where a load spent its time \[s\] (`fmfray info --timing`).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct LoadTiming {
    /// Reading the file (time inside `read` calls).
    pub read_s: f64,
    /// Parsing the text or records into positions and triangles.
    pub parse_s: f64,
    /// Welding identical positions and numbering the vertices.
    pub weld_s: f64,
    /// Scale, flips, degenerate and duplicate faces, edges, components, volume, areas.
    pub checks_s: f64,
    /// The whole load.
    pub total_s: f64,
}

/// Reads, scales and checks a mesh. The format follows the extension (`.obj`, `.stl`).
pub fn load(path: &Path, opts: &LoadOptions) -> Result<(Mesh, MeshReport)> {
    load_timed(path, opts).map(|(m, r, _)| (m, r))
}

/// [`load`], also returning where the time went.
pub fn load_timed(path: &Path, opts: &LoadOptions) -> Result<(Mesh, MeshReport, LoadTiming)> {
    let t0 = Instant::now();
    if !(opts.scale.is_finite() && opts.scale > 0.0) {
        return Err(Error::parameter(
            "scale",
            opts.scale,
            "a factor > 0 from file units to metres",
        ));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let mut rt = ReadTiming::default();
    let (mesh, lines, warnings, weld_time) = match ext.as_deref() {
        Some("obj") => {
            let d = read_obj(path, &mut rt)?;
            let t = Instant::now();
            let (class, n) = weld::classes(d.positions.iter().map(|&p| weld::key64(p)));
            let mut triangles = d.triangles;
            let order =
                weld::number_by_first_use(&class, n, bytemuck::cast_slice_mut(&mut triangles));
            drop(class);
            let vertices = order.iter().map(|&i| d.positions[i as usize]).collect();
            drop(d.positions);
            let mut names = vec!["default".to_string()];
            names.extend(d.material_names);
            let mesh =
                with_used_materials(path.to_path_buf(), vertices, triangles, d.material, names);
            (mesh, Some(d.lines), d.warnings, t.elapsed())
        }
        Some("stl") => {
            // The STL reader welds as it parses (no copy of the corners); its time is "parse".
            let d = read_stl(path, &mut rt)?;
            let t = Instant::now();
            let vertices = d
                .vertices
                .iter()
                .map(|k| DVec3::from_array(k.map(|b| f64::from(f32::from_bits(b)))))
                .collect();
            let count = d.triangles.len();
            let mesh = Mesh {
                vertices,
                triangles: d.triangles,
                material: vec![0; count],
                material_names: vec!["default".into()],
                source: path.to_path_buf(),
            };
            (mesh, d.lines, Vec::new(), t.elapsed())
        }
        _ => {
            return Err(Error::mesh(
                path,
                "unknown mesh format: the file name must end in .obj or .stl",
            ))
        }
    };
    let t = Instant::now();
    let (mesh, mut report) = finish(mesh, lines, opts)?;
    if !warnings.is_empty() {
        let mut w = warnings;
        w.append(&mut report.warnings);
        report.warnings = w;
    }
    let timing = LoadTiming {
        read_s: rt.read.as_secs_f64(),
        parse_s: rt.parse.as_secs_f64(),
        weld_s: weld_time.as_secs_f64(),
        checks_s: t.elapsed().as_secs_f64(),
        total_s: t0.elapsed().as_secs_f64(),
    };
    Ok((mesh, report, timing))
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
    // Areas and volumes are products of coordinates: keep them far from overflow and
    // underflow (an area overflow is not a zero-area triangle).
    let (lo, hi) = mesh.bounding_box();
    let extent = (hi - lo).max_element();
    if !(extent.is_finite() && extent <= 1e9) || (extent > 0.0 && extent < 1e-9) {
        return Err(Error::mesh(
            path,
            format!(
                "the mesh spans {extent:e} m (after `scale` {:e}): outside 1e-9 … 1e9 m, where \
                 its areas and volumes stay exact; check the file's units and `scale`",
                opts.scale
            ),
        ));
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
                     Pass `drop_degenerate` to drop them, or fix the mesh",
                    bad.len()
                ),
            ));
        }
        warnings.push(format!(
            "dropped {} degenerate (zero-area) triangle(s), first: {first}",
            bad.len()
        ));
        drop_triangles(&mut mesh, lines.as_mut(), &bad);
        if mesh.triangles.is_empty() {
            return Err(Error::mesh(
                path,
                "every triangle is degenerate: nothing is left",
            ));
        }
    }
    let inc = Incidence::new(&mesh)?;
    let mut analysis = analyse(&mesh, &inc, lines.as_deref(), opts.lenient);
    if let Some(&(f, g)) = analysis.duplicates.first() {
        let n = analysis.duplicates.len();
        let (f, g) = (describe(f, lines.as_deref()), describe(g, lines.as_deref()));
        if opts.drop_duplicates {
            warnings.push(format!(
                "dropped {n} duplicated face(s) (same vertices and winding as an earlier face), first: {f}, a copy of {g}"
            ));
            let bad: Vec<usize> = analysis.duplicates.iter().map(|d| d.0).collect();
            drop(inc);
            drop_triangles(&mut mesh, lines.as_mut(), &bad);
            let inc = Incidence::new(&mesh)?;
            analysis = analyse(&mesh, &inc, lines.as_deref(), opts.lenient);
        } else {
            // Refused, as zero-area faces are: a copy would add its area, forces and volume
            // again (two copies of every face: twice the drag), and no surface is meant twice
            // (a two-sided sheet's reversed face is not a copy).
            return Err(Error::mesh(
                path,
                format!(
                    "{n} duplicated face(s): the same vertices and winding as an earlier face (first: {f}, a copy of {g}); \
                     each copy would add its area, forces and volume again. Pass `drop_duplicates` to drop them, or fix the mesh"
                ),
            ));
        }
    }
    let mut report = analysis.report?;
    warnings.append(&mut report.warnings);
    report.warnings = warnings;
    Ok((mesh, report))
}

/// Removes the triangles `bad` (sorted indices) with their materials and lines.
fn drop_triangles(mesh: &mut Mesh, lines: Option<&mut Vec<u32>>, bad: &[usize]) {
    let mut keep = vec![true; mesh.triangles.len()];
    for &b in bad {
        keep[b] = false;
    }
    let mut k = 0;
    mesh.triangles.retain(|_| (keep[k], k += 1).0);
    k = 0;
    mesh.material.retain(|_| (keep[k], k += 1).0);
    if let Some(l) = lines {
        k = 0;
        l.retain(|_| (keep[k], k += 1).0);
    }
}

/// Welds identical positions (numbered in order of appearance), remaps triangles and drops
/// unused material names (used by the generators).
pub(crate) fn assemble(
    source: PathBuf,
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    material: Vec<u32>,
    material_names: Vec<String>,
) -> Mesh {
    let (vertices, remap) = super::check::weld(&positions);
    let triangles = triangles
        .into_iter()
        .map(|t| t.map(|k| remap[k as usize]))
        .collect();
    with_used_materials(source, vertices, triangles, material, material_names)
}

/// A mesh whose material ids are renumbered over the materials its triangles use (in the order
/// of `material_names`).
fn with_used_materials(
    source: PathBuf,
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    mut material: Vec<u32>,
    material_names: Vec<String>,
) -> Mesh {
    let mut id = vec![u32::MAX; material_names.len()];
    for &m in &material {
        id[m as usize] = 0;
    }
    let mut names = Vec::new();
    for (i, name) in material_names.into_iter().enumerate() {
        if id[i] == 0 {
            id[i] = names.len() as u32;
            names.push(name);
        }
    }
    for m in &mut material {
        *m = id[*m as usize];
    }
    Mesh {
        vertices,
        triangles,
        material,
        material_names: names,
        source,
    }
}
