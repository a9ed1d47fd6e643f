//! Mesh checks: degenerate triangles, winding consistency, closedness, enclosed volume.
//!
//! Edges are compared by vertex index after welding identical positions, so a mesh exported as
//! a triangle soup (STL) is checked as well as an indexed one.

use super::Mesh;
use crate::error::{Error, Result};
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

/// A mesh longer than this \[m\] on its longest bounding-box side gets a units warning.
pub const LARGEST_M: f64 = 100.0;

/// A mesh shorter than this \[m\] on its longest side gets a units warning.
pub const SMALLEST_M: f64 = 0.01;

/// A mesh whose bounding-box centre is more than this many times its longest side from the
/// file's origin gets a warning (moments about a far origin).
pub const FAR_SIZES: f64 = 100.0;

/// What `fmfray info` prints, and the warnings a load produced.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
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

impl MeshReport {
    /// The report as `fmfray info` prints it, for the mesh file `mesh`.
    pub fn text(&self, mesh: &std::path::Path) -> String {
        let mut s = String::new();
        s += &format!("mesh: {}\n", mesh.display());
        s += &format!(
            "triangles: {}\nvertices: {}\n",
            self.triangles, self.vertices
        );
        s += &format!("total area: {:.9} m²\n", self.total_area_m2);
        s += &format!(
            "bounding box (mesh frame, m): x [{}, {}]  y [{}, {}]  z [{}, {}]\n",
            self.bbox_min_m[0],
            self.bbox_max_m[0],
            self.bbox_min_m[1],
            self.bbox_max_m[1],
            self.bbox_min_m[2],
            self.bbox_max_m[2]
        );
        s += &format!(
            "components: {}\nclosed: {}\nopen edges: {}\n",
            self.components,
            if self.closed { "yes" } else { "no" },
            self.open_edges
        );
        s += &format!(
            "enclosed volume: {:.9} m³ (closed components)\n",
            self.enclosed_volume_m3
        );
        s += "materials:\n";
        for (name, n, area) in &self.materials {
            s += &format!("  {name}: {n} triangles, {area:.9} m²\n");
        }
        if self.warnings.is_empty() {
            s += "warnings: none\n";
        } else {
            s += "warnings:\n";
            for w in &self.warnings {
                s += &format!("  {w}\n");
            }
        }
        s
    }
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
        .into_par_iter()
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

/// Lock-free union–find over triangles: a root is linked under the smaller of the two roots,
/// so parents only ever decrease, there are no cycles, and each component's root is its lowest
/// triangle — whatever the threads' interleaving.
struct Dsu(Vec<AtomicU32>);

impl Dsu {
    fn new(n: usize) -> Self {
        Self((0..n as u32).map(AtomicU32::new).collect())
    }
    fn find(&self, mut i: u32) -> u32 {
        loop {
            let p = self.0[i as usize].load(Relaxed);
            if p == i {
                return i;
            }
            let g = self.0[p as usize].load(Relaxed);
            if g != p {
                // Path halving; a lost race only means less halving.
                let _ = self.0[i as usize].compare_exchange_weak(p, g, Relaxed, Relaxed);
            }
            i = p;
        }
    }
    fn union(&self, a: u32, b: u32) {
        loop {
            let (ra, rb) = (self.find(a), self.find(b));
            if ra == rb {
                return;
            }
            let (hi, lo) = (ra.max(rb), ra.min(rb));
            if self.0[hi as usize]
                .compare_exchange(hi, lo, Relaxed, Relaxed)
                .is_ok()
            {
                return;
            }
        }
    }
    /// Each triangle's root, its component's lowest triangle.
    fn roots(self) -> Vec<u32> {
        let mut p: Vec<u32> = self.0.into_iter().map(AtomicU32::into_inner).collect();
        // Parents are lower, so in increasing order a parent's entry already holds its root.
        for t in 0..p.len() {
            p[t] = p[p[t] as usize];
        }
        p
    }
}

/// The triangles around each vertex (a counting sort of the corners, in triangle order): the
/// one structure behind the duplicate-face and the edge checks.
pub struct Incidence {
    /// Corners of vertex `v` at `corners[start[v]..start[v + 1]]`.
    start: Vec<u32>,
    /// Corner as `triangle << 2 | k` (`k`: the vertex's place in the triangle).
    corners: Vec<u32>,
}

impl Incidence {
    /// Builds the incidence of `mesh` (fewer than 2^30 triangles).
    pub fn new(mesh: &Mesh) -> Result<Self> {
        let nt = mesh.triangles.len();
        if nt >= 1 << 30 {
            return Err(Error::mesh(
                &mesh.source,
                format!("{nt} triangles: at most 2^30 − 1 are supported"),
            ));
        }
        let mut start = vec![0u32; mesh.vertices.len() + 1];
        for t in &mesh.triangles {
            for &v in t {
                start[v as usize + 1] += 1;
            }
        }
        for k in 1..start.len() {
            start[k] += start[k - 1];
        }
        let mut cursor = start.clone();
        let mut corners = vec![0u32; 3 * nt];
        for (i, t) in mesh.triangles.iter().enumerate() {
            for (k, &v) in t.iter().enumerate() {
                let c = &mut cursor[v as usize];
                corners[*c as usize] = (i as u32) << 2 | k as u32;
                *c += 1;
            }
        }
        Ok(Self { start, corners })
    }

    /// The corners of vertex `v`.
    fn of(&self, v: usize) -> &[u32] {
        &self.corners[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// What the pass over the edges of a range of vertices found.
#[derive(Default)]
struct EdgeScan {
    open: usize,
    /// First open edge: (triangle, lo, hi), lowest triangle first.
    first_open: Option<(u32, u32, u32)>,
    conflicts: usize,
    /// First winding conflict in (lo, hi) order: (lo, hi, first triangle each way, uses each way).
    first_conflict: Option<(u32, u32, u32, u32, u32, u32)>,
    /// One triangle of each edge used unequally often each way.
    unbalanced: Vec<u32>,
    /// (face, earlier face with the same vertices and winding).
    duplicates: Vec<(usize, usize)>,
}

impl EdgeScan {
    fn merge(mut self, later: EdgeScan) -> EdgeScan {
        self.open += later.open;
        self.first_open = match (self.first_open, later.first_open) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        self.conflicts += later.conflicts;
        self.first_conflict = self.first_conflict.or(later.first_conflict);
        self.unbalanced.extend(later.unbalanced);
        self.duplicates.extend(later.duplicates);
        self
    }

    /// The edges and faces whose lowest vertex is in `vertices`: the edges whose lower vertex is
    /// `lo` come from the triangles around `lo`; sorted by their upper vertex they give, per
    /// undirected edge, how many triangles use it each way and the first triangle each way.
    /// Faces are compared at their lowest vertex, rotated to start there.
    fn run(mesh: &Mesh, inc: &Incidence, dsu: &Dsu, vertices: std::ops::Range<usize>) -> Self {
        let mut out = EdgeScan::default();
        // (hi << 32) | (t << 1) | dir, dir 1 when the edge runs hi → lo.
        let mut list: Vec<u64> = Vec::new();
        let mut faces: Vec<(u32, u32, u32)> = Vec::new();
        for lo in vertices {
            list.clear();
            faces.clear();
            for &c in inc.of(lo) {
                let (t, k) = ((c >> 2) as usize, (c & 3) as usize);
                let tri = mesh.triangles[t];
                let (next, prev) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                let tt = (t as u64) << 1;
                if next as usize > lo {
                    list.push(u64::from(next) << 32 | tt);
                }
                if prev as usize > lo {
                    list.push(u64::from(prev) << 32 | tt | 1);
                    if next as usize > lo {
                        faces.push((next, prev, t as u32));
                    }
                }
            }
            if faces.len() > 1 {
                faces.sort_unstable();
                let mut first = 0;
                for w in 1..faces.len() {
                    if (faces[w].0, faces[w].1) == (faces[first].0, faces[first].1) {
                        out.duplicates
                            .push((faces[w].2 as usize, faces[first].2 as usize));
                    } else {
                        first = w;
                    }
                }
            }
            list.sort_unstable();
            let mut i = 0;
            let lo = lo as u32;
            while i < list.len() {
                let hi = (list[i] >> 32) as u32;
                let head = (list[i] as u32) >> 1;
                let (mut f, mut b) = (0u32, 0u32);
                let mut first = [u32::MAX; 2];
                let mut j = i;
                while j < list.len() && (list[j] >> 32) as u32 == hi {
                    let low = list[j] as u32;
                    let (t, dir) = (low >> 1, (low & 1) as usize);
                    if dir == 0 {
                        f += 1;
                    } else {
                        b += 1;
                    }
                    if first[dir] == u32::MAX {
                        first[dir] = t;
                    }
                    if t != head {
                        dsu.union(head, t);
                    }
                    j += 1;
                }
                if f + b == 1 {
                    out.open += 1;
                    let t = first[0].min(first[1]);
                    if out.first_open.is_none_or(|o| (t, lo, hi) < o) {
                        out.first_open = Some((t, lo, hi));
                    }
                } else if f.abs_diff(b) >= 2 {
                    out.conflicts += 1;
                    out.first_conflict
                        .get_or_insert((lo, hi, first[0], first[1], f, b));
                }
                if f != b {
                    out.unbalanced.push(first[0].min(first[1]));
                }
                i = j;
            }
        }
        out
    }
}

/// The checks of a mesh: the report (or the error that stopped it) and the faces that repeat an
/// earlier face (same three vertices, same cyclic order; two faces on the same vertices with
/// opposite windings, a two-sided sheet, are not repeats), as `(face, earlier face)` in face
/// order.
pub struct Analysis {
    /// The report, or a winding or inward-normal error.
    pub report: Result<MeshReport>,
    /// Repeated faces.
    pub duplicates: Vec<(usize, usize)>,
}

/// Runs the duplicate-face and topology checks and builds the report. Errors on winding
/// conflicts (unless `lenient`) and on closed components whose normals point inward.
///
/// One pass over the edges, in parallel over ranges of vertices (no hash map; the result does
/// not depend on the threads or any iteration order), then components in order of their lowest
/// triangle with their signed volumes summed in triangle order.
pub fn analyse(mesh: &Mesh, inc: &Incidence, lines: Option<&[u32]>, lenient: bool) -> Analysis {
    let nt = mesh.triangles.len();
    let dsu = Dsu::new(nt);
    let nv = mesh.vertices.len();
    let step = 1 << 16;
    let scan = (0..nv.div_ceil(step))
        .into_par_iter()
        .map(|k| EdgeScan::run(mesh, inc, &dsu, k * step..((k + 1) * step).min(nv)))
        .reduce(EdgeScan::default, EdgeScan::merge);
    let mut duplicates = scan.duplicates.clone();
    duplicates.sort_unstable();
    Analysis {
        report: report(mesh, scan, dsu, lines, lenient),
        duplicates,
    }
}

fn report(
    mesh: &Mesh,
    scan: EdgeScan,
    dsu: Dsu,
    lines: Option<&[u32]>,
    lenient: bool,
) -> Result<MeshReport> {
    let path = mesh.source.clone();
    let nt = mesh.triangles.len();
    let mut warnings = Vec::new();
    if let Some((lo, hi, t0, t1, f, b)) = scan.first_conflict {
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
             modeller (e.g. Blender: Recalculate Outside), or pass `lenient` to go on anyway",
            scan.conflicts
        );
        if lenient {
            warnings.push(msg);
        } else {
            return Err(Error::mesh(path, msg));
        }
    }
    if let Some((t, lo, hi)) = scan.first_open {
        warnings.push(format!(
            "{} open edge(s): the mesh is not closed (first: edge {lo}–{hi} of {}). \
             Thin plates and open shells are legal; check for holes otherwise",
            scan.open,
            describe(t as usize, lines)
        ));
    }

    // Components in order of their lowest triangle (each one's root), each with its signed
    // volume summed in triangle order.
    let root = dsu.roots();
    // (volume, first triangle, triangles, open); a root's component is found by binary search
    // (components are created in increasing root order).
    let mut comps: Vec<(f64, u32, usize, bool)> = Vec::new();
    let comp = |comps: &[(f64, u32, usize, bool)], r: u32| {
        comps.binary_search_by_key(&r, |c| c.1).unwrap_or(0)
    };
    // Areas per material and in total, summed in triangle order in the same pass.
    let mut materials: Vec<(String, usize, f64)> = mesh
        .material_names
        .iter()
        .map(|n| (n.clone(), 0, 0.0))
        .collect();
    let mut total = 0.0;
    let mut last = (u32::MAX, 0usize);
    for (t, &r) in root.iter().enumerate() {
        let area = mesh.area_vector(t).length();
        let m = &mut materials[mesh.material[t] as usize];
        m.1 += 1;
        m.2 += area;
        total += area;
        let c = if r == t as u32 {
            comps.push((0.0, r, 0, false));
            comps.len() - 1
        } else if r == last.0 {
            last.1
        } else {
            comp(&comps, r)
        };
        last = (r, c);
        let [a, b, cc] = mesh.triangle(t);
        let v6 = a.dot(b.cross(cc));
        let e = &mut comps[c];
        e.0 += v6 / 6.0;
        e.2 += 1;
    }
    for t in scan.unbalanced {
        let c = comp(&comps, root[t as usize]);
        comps[c].3 = true;
    }
    drop(root);
    let (lo, hi) = mesh.bounding_box();
    let diag = (hi - lo).length();
    let mut volume = 0.0;
    for &(v, first, count, open) in &comps {
        if open {
            continue;
        }
        volume += v;
        if v < -1e-9 * diag.powi(3) {
            return Err(Error::mesh(
                path,
                format!(
                    "the closed surface starting at {} ({count} triangles) encloses a negative \
                     volume ({v:.6e} m³): its normals point inward. Pass `flip_normals` to reverse \
                     the winding of every triangle",
                    describe(first as usize, lines)
                ),
            ));
        }
    }
    let closed = !comps.iter().any(|c| c.3);
    // A spacecraft is between a centimetre and a hundred metres across: a size outside that is
    // most likely a file in other units than metres (CAD exports in millimetres).
    let extent = (hi - lo).max_element();
    if extent > LARGEST_M {
        warnings.push(format!(
            "the mesh is {extent:.4e} m across (its bounding box's longest side), larger than any \
             spacecraft ({LARGEST_M} m): if the file is in millimetres, load it with `scale` 0.001 \
             (centimetres: 0.01)"
        ));
    } else if extent < SMALLEST_M {
        warnings.push(format!(
            "the mesh is {extent:.4e} m across (its bounding box's longest side), smaller than any \
             spacecraft ({SMALLEST_M} m): check `scale` (the factor from the file's units to metres)"
        ));
    }
    // Far from its own origin (a part placed in a vehicle's or a site's frame): every trace runs
    // about the mesh's centre (`BodyBvh`, `crate::bvh`), so the results are those at the origin,
    // but moments are still about the file's origin unless a reference point is given.
    let centre = 0.5 * (lo + hi);
    if centre.length() > FAR_SIZES * extent.max(f64::MIN_POSITIVE) {
        warnings.push(format!(
            "the mesh's centre lies {:.4e} m from the file's origin, {:.3e} times the mesh's size: \
             forces are unaffected (rays are traced about the mesh's centre), but moments are \
             about the origin (0, 0, 0) unless `ref_point` is given",
            centre.length(),
            centre.length() / extent
        ));
    }
    Ok(MeshReport {
        triangles: nt,
        vertices: mesh.vertices.len(),
        total_area_m2: total,
        bbox_min_m: lo.to_array(),
        bbox_max_m: hi.to_array(),
        components: comps.len(),
        closed,
        open_edges: scan.open,
        enclosed_volume_m3: volume,
        materials,
        warnings,
    })
}

/// Welds vertices with bit-identical positions (`−0.0 == +0.0`), numbered in order of first
/// appearance; returns the new vertex list (first appearance's value) and the remap.
pub(crate) fn weld(positions: &[DVec3]) -> (Vec<DVec3>, Vec<u32>) {
    let mut w = super::weld::Welder::new(positions.len());
    let remap = positions
        .iter()
        .map(|&p| w.id(super::weld::key64(p)))
        .collect();
    let out = w
        .keys
        .iter()
        .map(|k| DVec3::from_array(k.map(f64::from_bits)))
        .collect();
    (out, remap)
}
