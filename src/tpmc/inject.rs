//! TPMC injection: the control box, the injection surface per gas direction (`Injection::Tight`:
//! the least-inflow cut of an area-minimising box tree; `Injection::Box`: the control box) and
//! its faces' inward fluxes (docs/physics.md §10.2).

use super::*;

impl Tpmc<'_> {
    /// The control box `(lo, hi)` \[m\], body frame.
    pub fn control_box(&self) -> (DVec3, DVec3) {
        (self.lo, self.hi)
    }

    /// The injection surface of gas direction `u`. [`Injection::Tight`] takes the cut of the
    /// upper BVH (a set of at most [`MAX_INJECTION_BOXES`] nodes that covers every triangle)
    /// with the least total inflow, exactly, by dynamic programming over the tree.
    pub fn inflow(&self, u: DVec3, injection: Injection) -> Inflow {
        let flux = |lo, hi| {
            box_faces(lo, hi, u, self.s)
                .iter()
                .map(|f| f.3)
                .sum::<f64>()
        };
        let chosen: Vec<(DVec3, DVec3)> = match injection {
            Injection::Box => vec![(self.lo, self.hi)],
            Injection::Tight => {
                const K: usize = MAX_INJECTION_BOXES;
                // best[i][k]: least inflow covering node i's triangles with ≤ k + 1 boxes, and
                // how many of them go to the left child (0: node i itself).
                let n = self.nodes.len();
                let mut best = vec![[(f64::INFINITY, 0usize); K]; n];
                for i in (0..n).rev() {
                    let (lo, hi, children) = self.nodes[i];
                    best[i][0] = (flux(lo, hi), 0);
                    if let Some((l, r)) = children {
                        for k in 1..K {
                            for kl in 1..=k {
                                let w = best[l][kl - 1].0 + best[r][k - kl].0;
                                if w < best[i][k].0 {
                                    best[i][k] = (w, kl);
                                }
                            }
                        }
                    }
                    // "At most k + 1 boxes": never worse than with fewer.
                    for k in 1..K {
                        if best[i][k - 1].0 <= best[i][k].0 {
                            best[i][k] = best[i][k - 1];
                        }
                    }
                }
                // Fewest boxes within 0.1 % of the least inflow, then unfold the choices.
                let least = best[0][K - 1].0;
                let k0 = (0..K)
                    .find(|&k| best[0][k].0 <= least * 1.001)
                    .unwrap_or(K - 1);
                let mut out = Vec::new();
                let mut stack = vec![(0usize, k0)];
                while let Some((i, k)) = stack.pop() {
                    let (w, kl) = best[i][k];
                    let (lo, hi, children) = self.nodes[i];
                    match children {
                        Some((l, r)) if kl > 0 && w < best[i][0].0 => {
                            stack.push((l, kl - 1));
                            stack.push((r, k - kl));
                        }
                        _ => out.push((lo, hi)),
                    }
                }
                out
            }
        };
        let mut faces = Vec::with_capacity(6 * chosen.len());
        for (b, &(lo, hi)) in chosen.iter().enumerate() {
            for (k, at_hi, _, w) in box_faces(lo, hi, u, self.s) {
                faces.push((b, k, at_hi, w));
            }
        }
        let total = faces.iter().map(|f| f.3).sum();
        faces.retain(|f| f.3 > 0.0);
        Inflow {
            boxes: chosen,
            faces,
            total,
        }
    }
}

/// The six faces of box `[lo, hi]` (body frame) for gas direction `u` at speed ratio `s`:
/// `(axis, at_hi, area, inward flux A h(u·n_in))` (docs/physics.md §2).
pub(super) fn box_faces(lo: DVec3, hi: DVec3, u: DVec3, s: f64) -> [(usize, bool, f64, f64); 6] {
    let ext = hi - lo;
    let mut out = [(0, false, 0.0, 0.0); 6];
    for k in 0..3 {
        let area = ext[(k + 1) % 3] * ext[(k + 2) % 3];
        for (j, at_hi) in [false, true].into_iter().enumerate() {
            // Inward normal: +e_k on the low face, −e_k on the high face.
            let gamma = if at_hi { -u[k] } else { u[k] };
            out[2 * k + j] = (k, at_hi, area, area * FaceFlux::new(gamma, s).h);
        }
    }
    out
}

/// The base-2 radical inverse of `j` in \[0, 1): 0, ½, ¼, ¾, ⅛, …
#[inline]
pub(super) fn van_der_corput(j: u64) -> f64 {
    (j.reverse_bits() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Whether the half-line `p + t d`, `t ≥ 0`, meets the box `[lo, hi]`, given `inv = 1/d`
/// (a zero component gives ±∞ there; the NaN of `0·∞` is ignored by `min`/`max`).
#[inline]
pub(super) fn ray_meets_box(p: DVec3, inv: DVec3, lo: DVec3, hi: DVec3) -> bool {
    let a = (lo - p) * inv;
    let b = (hi - p) * inv;
    let t0 = a.min(b).max_element().max(0.0);
    let t1 = a.max(b).min_element();
    t0 <= t1
}

/// One node of the injection tree: box (body frame \[m\]) and children.
pub(super) type InjectionNode = (DVec3, DVec3, Option<(usize, usize)>);

/// The tree whose cuts [`Tpmc::inflow`] chooses from: top-down over triangle centroids, each node
/// split (16 bins on each axis) where the two children's boxes have the least total surface
/// area — tight boxes, whatever the triangle counts (a BVH's SAH weighs by count and lumps small
/// parts with large ones) — to depth 8; boxes widened by `margin` \[m\].
pub(super) fn injection_tree(panels: &Panels, margin: f64) -> Vec<InjectionNode> {
    fn bounds(corners: &[[DVec3; 3]], ids: &[u32]) -> (DVec3, DVec3) {
        ids.iter().flat_map(|&i| corners[i as usize]).fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), v| (lo.min(v), hi.max(v)),
        )
    }
    fn half_area(lo: DVec3, hi: DVec3) -> f64 {
        let e = (hi - lo).max(DVec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
    fn node(
        corners: &[[DVec3; 3]],
        cent: &[DVec3],
        ids: &mut [u32],
        depth: usize,
        margin: f64,
        out: &mut Vec<InjectionNode>,
    ) -> usize {
        let (lo, hi) = bounds(corners, ids);
        let me = out.len();
        out.push((lo - DVec3::splat(margin), hi + DVec3::splat(margin), None));
        if depth >= 8 || ids.len() < 2 {
            return me;
        }
        let (clo, chi) = ids.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(a, b), &i| (a.min(cent[i as usize]), b.max(cent[i as usize])),
        );
        const BINS: usize = 16;
        let mut best = (half_area(lo, hi), 0usize, 0usize);
        for axis in 0..3 {
            let w = chi[axis] - clo[axis];
            if w <= 0.0 {
                continue;
            }
            let bin = |i: u32| {
                (((cent[i as usize][axis] - clo[axis]) / w * BINS as f64) as usize).min(BINS - 1)
            };
            let mut boxes = [(
                DVec3::splat(f64::INFINITY),
                DVec3::splat(f64::NEG_INFINITY),
                0usize,
            ); BINS];
            for &i in ids.iter() {
                let b = &mut boxes[bin(i)];
                for v in corners[i as usize] {
                    b.0 = b.0.min(v);
                    b.1 = b.1.max(v);
                }
                b.2 += 1;
            }
            for cut in 1..BINS {
                let join = |r: &[(DVec3, DVec3, usize)]| {
                    r.iter().fold(
                        (
                            DVec3::splat(f64::INFINITY),
                            DVec3::splat(f64::NEG_INFINITY),
                            0,
                        ),
                        |(a, b, n), x| (a.min(x.0), b.max(x.1), n + x.2),
                    )
                };
                let (l, r) = (join(&boxes[..cut]), join(&boxes[cut..]));
                if l.2 == 0 || r.2 == 0 {
                    continue;
                }
                let cost = half_area(l.0, l.1) + half_area(r.0, r.1);
                if cost < best.0 {
                    best = (cost, axis, cut);
                }
            }
        }
        if best.2 == 0 {
            return me;
        }
        let (axis, cut) = (best.1, best.2);
        let w = chi[axis] - clo[axis];
        let left_of = |i: u32| {
            ((((cent[i as usize][axis] - clo[axis]) / w * BINS as f64) as usize).min(BINS - 1))
                < cut
        };
        let mut mid = 0;
        for j in 0..ids.len() {
            if left_of(ids[j]) {
                ids.swap(j, mid);
                mid += 1;
            }
        }
        let (l, r) = ids.split_at_mut(mid);
        let li = node(corners, cent, l, depth + 1, margin, out);
        let ri = node(corners, cent, r, depth + 1, margin, out);
        out[me].2 = Some((li, ri));
        me
    }
    let cent: Vec<DVec3> = panels
        .corners
        .iter()
        .map(|c| (c[0] + c[1] + c[2]) / 3.0)
        .collect();
    let mut ids: Vec<u32> = (0..panels.corners.len() as u32).collect();
    let mut out = Vec::new();
    node(&panels.corners, &cent, &mut ids, 0, margin, &mut out);
    out
}
