//! Mesh checks: degenerate triangles, winding consistency, closedness, enclosed volume.
//!
//! Edges are compared by vertex index after welding identical positions, so a mesh exported as
//! a triangle soup (STL) is checked as well as an indexed one.

use super::Mesh;
use crate::error::{Error, Result};
use glam::DVec3;
use rustc_hash::FxHashMap as HashMap;

/// What `fmfray info` prints, and the warnings a load produced.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MeshReport {
    /// Number of triangles.
    pub triangles: usize,
    /// Number of distinct vertices.
    pub vertices: usize,
    /// Total surface area \[m²\].
    pub total_area_m2: f64,
    /// Bounding box minimum \[m\], mesh frame.
    pub bbox_min_m: [f64; 3],
    /// Bounding box maximum \[m\], mesh frame.
    pub bbox_max_m: [f64; 3],
    /// Edge-connected components.
    pub components: usize,
    /// True when every edge is shared by as many triangles in one direction as in the other.
    pub closed: bool,
    /// Edges used by a single triangle.
    pub open_edges: usize,
    /// Signed volume enclosed by the closed components \[m³\] (divergence theorem).
    pub enclosed_volume_m3: f64,
    /// `(name, triangles, area \[m²\])` per material.
    pub materials: Vec<(String, usize, f64)>,
    /// Warnings, each naming the triangles concerned.
    pub warnings: Vec<String>,
}

/// Describes triangle `t` for a message: its index and, where known, its source line.
pub(crate) fn describe(t: usize, lines: Option<&[u32]>) -> String {
    match lines.and_then(|l| l.get(t)) {
        Some(line) => format!("triangle {t} (line {line})"),
        None => format!("triangle {t}"),
    }
}

/// Finds degenerate triangles (repeated vertices, or `2A ≤ 1e-10 · (longest edge)²`, i.e. a
/// normal that rounding would decide). Returns their indices.
pub fn degenerate_triangles(mesh: &Mesh) -> Vec<usize> {
    (0..mesh.triangles.len())
        .filter(|&i| {
            let [a, b, c] = mesh.triangles[i];
            if a == b || b == c || a == c {
                return true;
            }
            let [p, q, r] = mesh.triangle(i);
            let e2 = (q - p)
                .length_squared()
                .max((r - q).length_squared())
                .max((p - r).length_squared());
            let twice_area = (q - p).cross(r - p).length();
            twice_area.is_nan() || twice_area <= 1e-10 * e2
        })
        .collect()
}

/// Union–find over triangles.
struct Dsu(Vec<u32>);
impl Dsu {
    fn find(&mut self, mut i: u32) -> u32 {
        while self.0[i as usize] != i {
            let p = self.0[i as usize];
            self.0[i as usize] = self.0[p as usize];
            i = p;
        }
        i
    }
    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.0[a as usize] = b;
        }
    }
}

/// Runs the topology checks and builds the report. Errors on winding conflicts (unless
/// `lenient`) and on closed components whose normals point inward.
pub fn check_topology(mesh: &Mesh, lines: Option<&[u32]>, lenient: bool) -> Result<MeshReport> {
    let path = mesh.source.clone();
    // Undirected edge (lo, hi) -> (uses lo→hi, uses hi→lo, first triangle each way).
    let mut edges: HashMap<(u32, u32), [u32; 4]> =
        HashMap::with_capacity_and_hasher(mesh.triangles.len() * 2, Default::default());
    let mut dsu = Dsu((0..mesh.triangles.len() as u32).collect());
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            let e = edges.entry(key).or_insert([0, 0, u32::MAX, u32::MAX]);
            let dir = usize::from(a > b);
            e[dir] += 1;
            if e[2 + dir] == u32::MAX {
                e[2 + dir] = t as u32;
            }
            let other = e[2 + (1 - dir)];
            let first = e[2 + dir];
            if other != u32::MAX {
                dsu.union(t as u32, other);
            }
            if first != t as u32 {
                dsu.union(t as u32, first);
            }
        }
    }
    let mut warnings = Vec::new();
    let mut open = 0usize;
    let mut first_open = None;
    let mut conflicts = Vec::new();
    let mut unbalanced_comp = vec![false; mesh.triangles.len()];
    for (&(lo, hi), e) in &edges {
        let (f, b) = (e[0], e[1]);
        if f + b == 1 {
            open += 1;
            first_open.get_or_insert((lo, hi, e[2].min(e[3])));
        } else if f.abs_diff(b) >= 2 {
            conflicts.push((lo, hi, e[2], e[3], f, b));
        }
        if f != b {
            let t = e[2].min(e[3]);
            let root = dsu.find(t);
            unbalanced_comp[root as usize] = true;
        }
    }
    conflicts.sort();
    if !conflicts.is_empty() {
        let (lo, hi, t0, t1, f, b) = conflicts[0];
        let which = if t0 != u32::MAX && t1 != u32::MAX {
            format!(
                "{} and {}",
                describe(t0 as usize, lines),
                describe(t1 as usize, lines)
            )
        } else {
            describe(t0.min(t1) as usize, lines)
        };
        let msg = format!(
            "inconsistent winding: {} edge(s) are traversed in the same direction by neighbouring \
             triangles; first: edge {lo}–{hi} ({f}× one way, {b}× the other), {which}. \
             Their normals disagree, so one side faces inward. Re-orient the faces in your \
             modeller (e.g. Blender: Recalculate Outside), or pass --lenient to go on anyway",
            conflicts.len()
        );
        if lenient {
            warnings.push(msg);
        } else {
            return Err(Error::mesh(path, msg));
        }
    }
    if let Some((lo, hi, t)) = first_open {
        warnings.push(format!(
            "{open} open edge(s): the mesh is not closed (first: edge {lo}–{hi} of {}). \
             Thin plates and open shells are legal; check for holes otherwise",
            describe(t as usize, lines)
        ));
    }

    // Components, their closedness and signed volume.
    let mut comp_volume: HashMap<u32, (f64, u32, usize)> = HashMap::default();
    for (t, _) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = mesh.triangle(t);
        let v6 = a.dot(b.cross(c));
        let root = dsu.find(t as u32);
        let e = comp_volume.entry(root).or_insert((0.0, t as u32, 0));
        e.0 += v6 / 6.0;
        e.2 += 1;
    }
    let (lo, hi) = mesh.bounding_box();
    let diag = (hi - lo).length();
    let mut volume = 0.0;
    let mut roots: Vec<_> = comp_volume.into_iter().collect();
    roots.sort_by_key(|(_, (_, first, _))| *first);
    for (root, (v, first, count)) in &roots {
        if unbalanced_comp[*root as usize] {
            continue;
        }
        volume += v;
        if *v < -1e-9 * diag.powi(3) {
            return Err(Error::mesh(
                path,
                format!(
                    "the closed surface starting at {} ({count} triangles) encloses a negative \
                     volume ({v:.6e} m³): its normals point inward. Pass --flip-normals to reverse \
                     the winding of every triangle",
                    describe(*first as usize, lines)
                ),
            ));
        }
    }
    let closed = !unbalanced_comp.iter().any(|&u| u);

    let mut materials: Vec<(String, usize, f64)> = mesh
        .material_names
        .iter()
        .map(|n| (n.clone(), 0, 0.0))
        .collect();
    let mut total = 0.0;
    for t in 0..mesh.triangles.len() {
        let a = mesh.area_vector(t).length();
        let m = &mut materials[mesh.material[t] as usize];
        m.1 += 1;
        m.2 += a;
        total += a;
    }
    Ok(MeshReport {
        triangles: mesh.triangles.len(),
        vertices: mesh.vertices.len(),
        total_area_m2: total,
        bbox_min_m: lo.to_array(),
        bbox_max_m: hi.to_array(),
        components: roots.len(),
        closed,
        open_edges: open,
        enclosed_volume_m3: volume,
        materials,
        warnings,
    })
}

/// Welds vertices with bit-identical positions; returns the new vertex list and the remap.
pub(crate) fn weld(positions: &[DVec3]) -> (Vec<DVec3>, Vec<u32>) {
    let mut map: HashMap<[u64; 3], u32> =
        HashMap::with_capacity_and_hasher(positions.len(), Default::default());
    let mut out = Vec::new();
    let remap = positions
        .iter()
        .map(|p| {
            // +0.0 and −0.0 are the same point.
            let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits);
            *map.entry(key).or_insert_with(|| {
                out.push(*p);
                (out.len() - 1) as u32
            })
        })
        .collect();
    (out, remap)
}
