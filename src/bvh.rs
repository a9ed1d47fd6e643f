//! The BVH of the ray-tracing kernels (`shaders/raytrace.wgsl` and its twin
//! [`crate::kernels::raytrace`]), built once per mesh on the host.
//!
//! Binned surface-area heuristic (16 bins on the longest centroid axis, traversal cost 1 against
//! 1 per triangle; MacDonald & Booth 1990, Wald 2007), leaves of at most [`MAX_LEAF`] triangles,
//! depth below [`BVH_STACK`] so the kernels' fixed stack never overflows. A range whose centroids
//! coincide (stacked duplicate faces) is split at its index median, so no input makes the build
//! quadratic. Nodes are stored depth first (the left child follows its parent).
//!
//! Coordinates are f32 relative to [`Bvh::origin`] (the centre of the mesh's bounding box,
//! subtracted in f64), so the rounding of every corner is at most half an ulp of the mesh's
//! half-size. Each node box is widened by a few ulps of its coordinates, so the f32 slab test
//! can only over-report a box, never miss one.

use crate::error::{Error, Result};
use crate::layout::{GpuBvhNode, GpuRayPanel, GpuTri, BVH_STACK};
use crate::mesh::Panels;
use glam::{DVec3, Vec3};

/// Most triangles in a leaf that the heuristic may keep; larger ranges are always split.
pub const MAX_LEAF: usize = 8;
const BINS: usize = 16;

/// A BVH ready for upload: nodes, triangles in BVH order, and per-panel data.
#[derive(Clone, Debug)]
pub struct Bvh {
    /// Nodes, depth first; node 0 is the root.
    pub nodes: Vec<GpuBvhNode>,
    /// Triangles in leaf order, each naming its panel.
    pub tris: Vec<GpuTri>,
    /// Per panel (panel order): normal, material, twin and its triangle's index in `tris`.
    pub panels: Vec<GpuRayPanel>,
    /// Body-frame point subtracted from every coordinate \[m\].
    pub origin: DVec3,
    /// Bounding box of the mesh, body frame \[m\].
    pub bounds: [DVec3; 2],
    /// Depth of the deepest leaf (root = 0).
    pub depth: usize,
}

#[derive(Clone, Copy)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    const EMPTY: Self = Self {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
    };
    fn grow(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }
    fn join(&mut self, o: &Aabb) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
    }
    fn half_area(&self) -> f32 {
        let e = (self.hi - self.lo).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

impl Bvh {
    /// Builds the BVH of `panels` with `co` their coincident panels ([`Coincident::of`]): one
    /// triangle per [`Coincident::unique`] panel, each copy in a stack pointing at its first.
    pub fn build(panels: &Panels, co: &Coincident) -> Result<Self> {
        Self::build_with(panels, co, true)
    }

    /// [`Bvh::build`], the upper levels' subtrees in parallel or not (the same nodes either way).
    fn build_with(panels: &Panels, co: &Coincident, parallel: bool) -> Result<Self> {
        let n = panels.corners.len();
        if n == 0 {
            return Err(Error::parameter("mesh", "empty", "at least one triangle"));
        }
        if n >= u32::MAX as usize / 4 {
            return Err(Error::parameter(
                "mesh",
                format!("{n} triangles"),
                "fewer than 2³⁰ triangles for the GPU BVH; use `backend` cpu",
            ));
        }
        let (lo, hi) = panels.bounds();
        let origin = 0.5 * (lo + hi);
        use rayon::prelude::*;
        if co.first.len() != n {
            return Err(Error::Output(format!(
                "BVH: coincidence table of {} panels for a mesh of {n}",
                co.first.len()
            )));
        }
        let corners: Vec<[Vec3; 3]> = co
            .unique
            .par_iter()
            .map(|&i| panels.corners[i as usize].map(|v| (v - origin).as_vec3()))
            .collect();
        let boxes: Vec<Aabb> = corners
            .par_iter()
            .map(|c| {
                let mut b = Aabb::EMPTY;
                c.iter().for_each(|&v| b.grow(v));
                b
            })
            .collect();
        let centroids: Vec<Vec3> = boxes.par_iter().map(|b| 0.5 * (b.lo + b.hi)).collect();
        let mut order: Vec<u32> = (0..corners.len() as u32).collect();
        let (nodes, depth) = subtree(&boxes, &centroids, &mut order, 0, 0, parallel);
        let mut tri_of_panel = vec![0u32; n];
        let tris: Vec<GpuTri> = order
            .iter()
            .enumerate()
            .map(|(k, &u)| {
                let i = co.unique[u as usize];
                tri_of_panel[i as usize] = k as u32;
                let c = &corners[u as usize];
                GpuTri {
                    v0: c[0].to_array(),
                    panel: i,
                    v1: c[1].to_array(),
                    _pad1: 0,
                    v2: c[2].to_array(),
                    _pad2: 0,
                }
            })
            .collect();
        let gpu_panels = panels
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| GpuRayPanel {
                normal: p.normal.as_vec3().to_array(),
                material: p.material,
                twin: co.twin[i],
                tri: tri_of_panel[co.first[i] as usize],
                _pad: [0; 2],
            })
            .collect();
        Ok(Self {
            nodes,
            tris,
            panels: gpu_panels,
            origin,
            bounds: [lo, hi],
            depth,
        })
    }

    /// Bytes of the three arrays as uploaded.
    pub fn bytes(&self) -> [u64; 3] {
        [
            size_of_val(&self.nodes[..]) as u64,
            size_of_val(&self.tris[..]) as u64,
            size_of_val(&self.panels[..]) as u64,
        ]
    }
}

/// Ranges below this many triangles, or deeper than [`PAR_DEPTH`], are built serially.
const PAR_MIN: usize = 16_384;
const PAR_DEPTH: usize = 6;

/// The nodes (depth first, root first, indices local to the returned array; leaves' triangle
/// indices global) of the subtree over `ids`, and its deepest leaf. With `parallel`, the two
/// halves of large upper ranges are built on two threads and stitched: the split decisions
/// and the depth-first order do not change, so neither does any node.
fn subtree(
    boxes: &[Aabb],
    centroids: &[Vec3],
    ids: &mut [u32],
    first: usize,
    depth: usize,
    parallel: bool,
) -> (Vec<GpuBvhNode>, usize) {
    let mut b = Builder {
        boxes,
        centroids,
        nodes: Vec::new(),
        depth,
    };
    if !parallel || ids.len() < PAR_MIN || depth >= PAR_DEPTH {
        b.nodes.reserve(ids.len());
        b.node(ids, first, depth);
        return (b.nodes, b.depth);
    }
    let (mut node, split) = b.plan(ids, first, depth);
    let Some((mid, axis)) = split else {
        return (vec![node], depth);
    };
    let (l, r) = ids.split_at_mut(mid);
    let ((left, dl), (right, dr)) = rayon::join(
        || subtree(boxes, centroids, l, first, depth + 1, true),
        || subtree(boxes, centroids, r, first + mid, depth + 1, true),
    );
    let nl = left.len() as u32;
    node.a = 1 + nl;
    node.b = axis as u32;
    let shift = |v: Vec<GpuBvhNode>, by: u32| {
        v.into_iter().map(move |mut x| {
            if x.b >> 2 == 0 {
                x.a += by;
            }
            x
        })
    };
    let mut out = Vec::with_capacity(1 + left.len() + right.len());
    out.push(node);
    out.extend(shift(left, 1));
    out.extend(shift(right, 1 + nl));
    (out, dl.max(dr))
}

struct Builder<'a> {
    boxes: &'a [Aabb],
    centroids: &'a [Vec3],
    nodes: Vec<GpuBvhNode>,
    depth: usize,
}

impl Builder<'_> {
    /// The node of `ids` (which starts at triangle `first` in the final order) as a leaf, and how
    /// to split it — `(size of the left part, axis)` after partitioning `ids` — or `None` to keep
    /// it a leaf.
    fn plan(
        &self,
        ids: &mut [u32],
        first: usize,
        depth: usize,
    ) -> (GpuBvhNode, Option<(usize, usize)>) {
        let mut bounds = Aabb::EMPTY;
        let mut cbounds = Aabb::EMPTY;
        for &i in ids.iter() {
            bounds.join(&self.boxes[i as usize]);
            cbounds.grow(self.centroids[i as usize]);
        }
        // Widen by a few ulps of the coordinates: the f32 slab test may then over-report a box,
        // never miss one.
        let pad = (bounds.lo.abs().max(bounds.hi.abs()) * 4.0 * f32::EPSILON)
            + Vec3::splat(f32::MIN_POSITIVE);
        let node = GpuBvhNode {
            lo: (bounds.lo - pad).to_array(),
            a: first as u32,
            hi: (bounds.hi + pad).to_array(),
            b: (ids.len() as u32) << 2,
        };
        let n = ids.len();
        if n <= 2 || depth + 1 >= BVH_STACK - 1 {
            return (node, None);
        }
        let (axis, split) = self.split(ids, &bounds, &cbounds);
        let mid = match split {
            Some(mid) => mid,
            None if n <= MAX_LEAF => return (node, None),
            // Coincident centroids or no better split: halve the range by index.
            None => n / 2,
        };
        (node, Some((mid, axis)))
    }

    /// Emits the node of `ids` and its subtree depth first; returns its index.
    fn node(&mut self, ids: &mut [u32], first: usize, depth: usize) -> u32 {
        let index = self.nodes.len() as u32;
        let (node, split) = self.plan(ids, first, depth);
        self.nodes.push(node);
        let Some((mid, axis)) = split else {
            self.depth = self.depth.max(depth);
            return index;
        };
        let (l, r) = ids.split_at_mut(mid);
        self.node(l, first, depth + 1);
        let right = self.node(r, first + mid, depth + 1);
        let node = &mut self.nodes[index as usize];
        node.a = right;
        node.b = axis as u32;
        index
    }

    /// Binned SAH on the longest centroid axis: partitions `ids` in place and returns the axis
    /// and the size of the left part, or `None` when a leaf is cheaper (or nothing separates).
    fn split(&self, ids: &mut [u32], bounds: &Aabb, cb: &Aabb) -> (usize, Option<usize>) {
        let ext = cb.hi - cb.lo;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let (c0, w) = (cb.lo[axis], ext[axis]);
        if w.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return (axis, None);
        }
        let scale = BINS as f32 / w;
        let bin_of = |i: u32| -> usize {
            (((self.centroids[i as usize][axis] - c0) * scale) as usize).min(BINS - 1)
        };
        let mut bins = [(Aabb::EMPTY, 0usize); BINS];
        for &i in ids.iter() {
            let b = &mut bins[bin_of(i)];
            b.0.join(&self.boxes[i as usize]);
            b.1 += 1;
        }
        // Sweep from the right for the right-hand areas, then from the left.
        let mut right = [(0.0f32, 0usize); BINS];
        let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
        for k in (1..BINS).rev() {
            acc.join(&bins[k].0);
            cnt += bins[k].1;
            right[k] = (acc.half_area(), cnt);
        }
        let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
        let mut best = (f32::INFINITY, 0usize);
        for k in 0..BINS - 1 {
            acc.join(&bins[k].0);
            cnt += bins[k].1;
            let (ra, rc) = right[k + 1];
            if cnt == 0 || rc == 0 {
                continue;
            }
            let cost = acc.half_area() * cnt as f32 + ra * rc as f32;
            if cost < best.0 {
                best = (cost, k);
            }
        }
        let n = ids.len();
        let leaf_cost = bounds.half_area() * n as f32;
        let split_cost = bounds.half_area() + best.0;
        if !best.0.is_finite() || (n <= MAX_LEAF && split_cost >= leaf_cost) {
            return (axis, None);
        }
        let mut mid = 0;
        for j in 0..n {
            if bin_of(ids[j]) <= best.1 {
                ids.swap(j, mid);
                mid += 1;
            }
        }
        if mid == 0 || mid == n {
            return (axis, None);
        }
        (axis, Some(mid))
    }
}

/// The coincident panels of a mesh: faces that share all three corners (exact coordinates).
///
/// Two uses. A two-sided sheet pairs each face with its reverse ([`Coincident::twin`]): a ray
/// that meets a face from behind is taken by its twin. And a *stack* of copies (a face written
/// many times by an exporter, or `--drop-duplicates` not given) must not cost each ray a test per
/// copy: the ray structures (this BVH and parry3d's, [`crate::shadow::raycast::body_bvh`]) hold
/// one triangle per exact corner sequence ([`Coincident::unique`]), the copies stand behind the
/// first, and a hit on a stack goes to its first panel in index order. Copies with the same
/// corners in the same order are the same triangle bit for bit, so nothing else changes: a stack
/// holds at most six distinct sequences (three rotations of two windings), whatever its height.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Coincident {
    /// Per panel, the first panel (in index order) with the same corners and the opposite
    /// normal, or `u32::MAX`: none.
    pub twin: Vec<u32>,
    /// Per panel, the first panel with exactly its corner sequence (itself when no earlier panel
    /// repeats it): the one that stands for it in the ray structures.
    pub first: Vec<u32>,
    /// The panels that stand for themselves (`first[i] == i`), increasing: triangle `k` of the
    /// ray structures is panel `unique[k]`.
    pub unique: Vec<u32>,
}

impl Coincident {
    /// Finds the coincident panels of `panels`. Panels are grouped by their sorted exact corner
    /// coordinates with a parallel sort (no hash map: 5M triangles take about a second), so a
    /// group's members stay in index order and the work is linear in each group.
    pub fn of(panels: &Panels) -> Self {
        use rayon::prelude::*;
        let bits = |c: &[DVec3; 3]| c.map(|v| v.to_array().map(f64::to_bits));
        let keys: Vec<[[u64; 3]; 3]> = panels
            .corners
            .par_iter()
            .map(|c| {
                let mut k = bits(c);
                k.sort_unstable();
                k
            })
            .collect();
        let mut order: Vec<u32> = (0..keys.len() as u32).collect();
        order
            .par_sort_unstable_by(|&a, &b| keys[a as usize].cmp(&keys[b as usize]).then(a.cmp(&b)));
        let n = panels.panels.len();
        let mut twin = vec![u32::MAX; n];
        let mut first: Vec<u32> = (0..n as u32).collect();
        let mut start = 0;
        while start < order.len() {
            let key = &keys[order[start] as usize];
            let mut end = start + 1;
            while end < order.len() && keys[order[end] as usize] == *key {
                end += 1;
            }
            let ids = &order[start..end];
            if ids.len() > 1 {
                // Same corners, same plane: every normal is ±n0. Each side's twin is the first
                // panel (in index order) of the other side.
                let n0 = panels.panels[ids[0] as usize].normal;
                let side = |j: u32| panels.panels[j as usize].normal.dot(n0);
                let up = ids.iter().copied().find(|&j| side(j) > 0.999);
                let down = ids.iter().copied().find(|&j| side(j) < -0.999);
                // At most six distinct corner sequences share the sorted corners.
                let mut seen: Vec<([[u64; 3]; 3], u32)> = Vec::new();
                for &i in ids {
                    let other = if side(i) > 0.0 { down } else { up };
                    if let Some(j) = other {
                        twin[i as usize] = j;
                    }
                    let seq = bits(&panels.corners[i as usize]);
                    match seen.iter().find(|(s, _)| *s == seq) {
                        Some(&(_, j)) => first[i as usize] = j,
                        None => seen.push((seq, i)),
                    }
                }
            }
            start = end;
        }
        let unique = (0..n as u32).filter(|&i| first[i as usize] == i).collect();
        Self {
            twin,
            first,
            unique,
        }
    }

    /// Per panel, the index of its first among [`Coincident::unique`] (where a method run on
    /// the distinct faces put its result).
    pub fn slots(&self) -> Vec<u32> {
        let mut slot = vec![0u32; self.first.len()];
        for (k, &i) in self.unique.iter().enumerate() {
            slot[i as usize] = k as u32;
        }
        for i in 0..slot.len() {
            slot[i] = slot[self.first[i] as usize];
        }
        slot
    }

    /// The coincidences of the distinct faces alone (the panels `unique`, in that order), from
    /// `slots` ([`Coincident::slots`]) without a second sort: no copies are left, and a twin —
    /// the first panel of the other side, so itself a first — keeps its slot.
    pub fn distinct(&self, slots: &[u32]) -> Coincident {
        let m = self.unique.len() as u32;
        Coincident {
            twin: self
                .unique
                .iter()
                .map(|&i| match self.twin[i as usize] {
                    u32::MAX => u32::MAX,
                    t => slots[t as usize],
                })
                .collect(),
            first: (0..m).collect(),
            unique: (0..m).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::MeshBuilder;

    /// The parallel build gives exactly the serial build's nodes and triangle order.
    #[test]
    fn parallel_build_equals_serial() {
        let (m, _) = crate::mesh::generate::box_wing_refined(60).unwrap();
        let p = m.panels();
        assert!(p.panels.len() > 4 * PAR_MIN);
        let t = Coincident::of(&p);
        let (a, b) = (
            Bvh::build_with(&p, &t, true).unwrap(),
            Bvh::build_with(&p, &t, false).unwrap(),
        );
        assert_eq!(a.nodes, b.nodes);
        assert_eq!(a.tris, b.tris);
        assert_eq!(a.panels, b.panels);
        assert_eq!(a.depth, b.depth);
    }

    /// A two-sided sheet pairs each face with its reverse; a stack of coincident copies (three
    /// facing up, two down, the same triangle) pairs each with the first of the other side; a
    /// closed box has none.
    #[test]
    fn twins_pair_coincident_reversed_faces() {
        let mut b = MeshBuilder::default();
        b.material("sheet");
        b.two_sided_grid(DVec3::ZERO, DVec3::X, DVec3::Y, 2, 1);
        let p = b.build("sheet").unwrap().0.panels();
        let co = Coincident::of(&p);
        assert_eq!(
            co.unique.len(),
            p.panels.len(),
            "reversed faces are distinct triangles"
        );
        for (i, &j) in co.twin.iter().enumerate() {
            assert_ne!(j, u32::MAX, "panel {i} has no twin");
            assert_eq!(
                p.corners[i]
                    .map(|v| v.to_array())
                    .iter()
                    .map(|v| v.map(f64::to_bits))
                    .collect::<std::collections::BTreeSet<_>>(),
                p.corners[j as usize]
                    .map(|v| v.to_array())
                    .iter()
                    .map(|v| v.map(f64::to_bits))
                    .collect()
            );
            assert!(p.panels[i].normal.dot(p.panels[j as usize].normal) < -0.999);
        }
        let tri = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let up = crate::mesh::Panel {
            centroid: (tri[0] + tri[1] + tri[2]) / 3.0,
            normal: DVec3::Z,
            area: 0.5,
            material: 0,
        };
        let down = crate::mesh::Panel {
            normal: -DVec3::Z,
            ..up
        };
        let rev = [tri[0], tri[2], tri[1]];
        let rot = [tri[1], tri[2], tri[0]];
        let stack = Panels {
            panels: vec![up, down, up, down, up, up],
            corners: vec![tri, rev, tri, rev, tri, rot],
        };
        let co = Coincident::of(&stack);
        assert_eq!(co.twin, vec![1, 0, 1, 0, 1, 1]);
        // Exact copies stand behind their first; the rotated copy is its own triangle.
        assert_eq!(co.first, vec![0, 1, 0, 1, 0, 5]);
        assert_eq!(co.unique, vec![0, 1, 5]);
        // The distinct faces' own table, derived, equals a fresh one.
        let distinct = Panels {
            panels: co
                .unique
                .iter()
                .map(|&i| stack.panels[i as usize])
                .collect(),
            corners: co
                .unique
                .iter()
                .map(|&i| stack.corners[i as usize])
                .collect(),
        };
        assert_eq!(co.distinct(&co.slots()), Coincident::of(&distinct));
        assert_eq!(co.slots(), vec![0, 1, 0, 1, 0, 2]);
        // The BVH holds the three distinct triangles; every copy points at its first's.
        let bvh = Bvh::build(&stack, &co).unwrap();
        assert_eq!(bvh.tris.len(), 3);
        for (i, gp) in bvh.panels.iter().enumerate() {
            assert_eq!(bvh.tris[gp.tri as usize].panel, co.first[i], "panel {i}");
        }
        let closed = crate::mesh::generate::cuboid(DVec3::ONE, [2, 2, 2], "m", "c")
            .unwrap()
            .0
            .panels();
        let co = Coincident::of(&closed);
        assert!(co.twin.iter().all(|&j| j == u32::MAX));
        assert_eq!(co.unique.len(), closed.panels.len());
    }
}
