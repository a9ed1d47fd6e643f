//! `--shadow panel`: the thesis's binary test exactly as ADBSat applies it (Mostaza-Prieto 2017
//! §3.2.3, App. A.2; ADBSat `shadowAnaly.m` and `insidetri.m`; docs/physics.md §3.1), and
//! `--shadow panel-strict`, the same idea without ADBSat's tolerances.
//!
//! **ADBSat's rule** ([`PanelRule::Adbsat`]). With δ the angle between the panel normal and the
//! direction the body moves (cos δ = γ): panels with δ ≤ 90.0001° are *forward-facing* and can be
//! shadowed, those with δ > 90.0001° are *backward-facing* and shadow. A forward panel is
//! shadowed (lit fraction 0: it loses every load, thermal ones included) when its centroid `c`,
//! projected along the flow, falls inside a backward triangle — barycentric `u ≥ 0, v ≥ 0,
//! u + v < 1` — on whose outer side it lies: `n·(c − A) > 1e-5` with `n` the triangle's unit
//! normal and `A` its first corner (ADBSat since its commit 3228f08, PR #5, March 2025; before
//! it compared the two centroids' upstream distances). ADBSat's two pre-filters on the upstream
//! extents (1e-4) are kept, so the decisions are the same, panel for panel. ADBSat works in the
//! file's units, so both tolerances are scaled by [`PanelTest::file_unit`] (the mesh's
//! `--scale`): a mesh in mm gets 1e-8 m and 1e-7 m. The 90.0001° split makes panels parallel to the flow (δ = 90°)
//! forward-facing, so such a panel behind an upstream body is shadowed and loses the thermal
//! pressure and shear that a gas at rest relative to it would still exert: not physical, but
//! what ADBSat's databases contain (for Sentman on a box behind a shield it moves C_D by about 1 %).
//!
//! **Strict** ([`PanelRule::Strict`]): forward is γ > 0, backward γ < 0 (a panel exactly
//! parallel to the flow is neither, so it keeps its loads), and "upstream" is the intersection
//! of the line along the flow through the centroid with the triangle's plane (relative
//! tolerance 1e-9 of the mesh size) rather than a comparison of centroids.
//!
//! Both are accelerated with a uniform 2-D grid over the projection plane (about one cell per
//! backward triangle); [`brute_force`] gives the same answers in O(N²) and the tests check that.

use super::view::View;
use super::{LitPanel, ShadowMethod};
use crate::error::Result;
use crate::mesh::Panels;
use glam::DVec3;
use rayon::prelude::*;

/// Which panels can shadow and be shadowed, and what "upstream" means (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PanelRule {
    /// ADBSat's `shadowAnaly.m`, decision for decision (`--shadow panel`).
    #[default]
    Adbsat,
    /// γ > 0 shadowed by γ < 0, upstream by plane intersection (`--shadow panel-strict`).
    Strict,
}

/// The thesis's panel test.
#[derive(Clone, Copy, Debug)]
pub struct PanelTest {
    /// The rule.
    pub rule: PanelRule,
    /// The mesh file's unit \[m\] (its `--scale`): ADBSat's tolerances (1e-5 for the plane
    /// side, 1e-4 for the pre-filters) are in file units, so they are this many metres each.
    pub file_unit: f64,
}

impl Default for PanelTest {
    fn default() -> Self {
        Self::ADBSAT
    }
}

impl PanelTest {
    /// ADBSat's rule (`--shadow panel`) on a mesh in metres.
    pub const ADBSAT: PanelTest = PanelTest {
        rule: PanelRule::Adbsat,
        file_unit: 1.0,
    };
    /// The strict rule (`--shadow panel-strict`).
    pub const STRICT: PanelTest = PanelTest {
        rule: PanelRule::Strict,
        file_unit: 1.0,
    };

    /// `self` for a mesh read in units of `file_unit` metres (its `--scale`).
    pub fn in_file_units(self, file_unit: f64) -> Self {
        Self { file_unit, ..self }
    }

    /// ADBSat's plane-side tolerance \[m\]: 1e-5 file units.
    fn side_tol(&self) -> f64 {
        1e-5 * self.file_unit
    }

    /// ADBSat's pre-filter tolerance \[m\]: 1e-4 file units (`10e-5` in `shadowAnaly.m`).
    fn prefilter_tol(&self) -> f64 {
        1e-4 * self.file_unit
    }
}

/// `cos 90.0001°`: ADBSat's forward/backward split on γ = cos δ.
fn adbsat_split() -> f64 {
    (90.0001f64).to_radians().cos()
}

struct Projected {
    /// 2-D corners.
    p: [[f64; 2]; 3],
    /// First corner `A` and unit normal `n`, for the depth and plane-side tests.
    v0: DVec3,
    n: DVec3,
}

/// Is the 2-D point inside (or on the boundary of) the triangle?
fn inside(t: &[[f64; 2]; 3], q: [f64; 2]) -> bool {
    let cross = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let area = cross(t[0], t[1], t[2]);
    if area == 0.0 {
        return false;
    }
    let (w0, w1, w2) = (
        cross(t[1], t[2], q) / area,
        cross(t[2], t[0], q) / area,
        cross(t[0], t[1], q) / area,
    );
    let tol = -1e-12;
    w0 >= tol && w1 >= tol && w2 >= tol
}

/// ADBSat's `insidetri` with the point at the origin of `t`'s coordinates relative to it
/// (`t` already translated): barycentric `u ≥ 0, v ≥ 0, u + v < 1` with `A, B, C` the corners
/// in order, in its arithmetic order (so that the boundary cases fall the same way).
fn inside_adbsat(t: &[[f64; 2]; 3]) -> bool {
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let sub = |a: [f64; 2], b: [f64; 2]| [a[0] - b[0], a[1] - b[1]];
    let (a, b, c) = (t[0], t[1], t[2]);
    let (v0, v1, v2) = (sub(c, a), sub(b, a), sub([0.0, 0.0], a));
    let (d00, d01, d02, d11, d12) = (
        dot(v0, v0),
        dot(v0, v1),
        dot(v0, v2),
        dot(v1, v1),
        dot(v1, v2),
    );
    let inv = 1.0 / (d00 * d11 - d01 * d01);
    let u = (d11 * d02 - d01 * d12) * inv;
    let v = (d00 * d12 - d01 * d02) * inv;
    u >= 0.0 && v >= 0.0 && u + v < 1.0
}

/// Is triangle `t` upstream of point `c` along the line through `c` parallel to the flow?
fn upstream_of(t: &Projected, c: DVec3, view: &View, eps: f64) -> bool {
    let denom = -t.n.dot(view.u);
    if denom.abs() < 1e-300 {
        return false;
    }
    // c + s(−u) on the plane of t.
    let s = t.n.dot(t.v0 - c) / denom;
    s > eps
}

/// The view, the panels that may be shadowed, the triangles that may shadow, and the strict
/// rule's depth tolerance.
fn setup(panels: &Panels, u: DVec3, test: PanelTest) -> (View, Vec<usize>, Vec<Projected>, f64) {
    let rule = test.rule;
    let view = View::new(u);
    let split = match rule {
        PanelRule::Adbsat => adbsat_split(),
        PanelRule::Strict => 0.0,
    };
    let mut front = Vec::new();
    let mut back = Vec::new();
    // Upstream extents (min, max of −u·corner) for ADBSat's pre-filters.
    let mut front_extent = Vec::new();
    let mut back_extent = Vec::new();
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for (i, p) in panels.panels.iter().enumerate() {
        let g = -u.dot(p.normal);
        let c = panels.corners[i];
        let w = c.map(|v| -u.dot(v));
        let extent = (w[0].min(w[1]).min(w[2]), w[0].max(w[1]).max(w[2]));
        let is_front = match rule {
            PanelRule::Adbsat => g >= split,
            PanelRule::Strict => g > 0.0,
        };
        if is_front {
            front.push(i);
            front_extent.push(extent);
        } else if g < split {
            back.push(Projected {
                p: c.map(|v| view.project(v)),
                v0: c[0],
                n: p.normal,
            });
            back_extent.push(extent);
        }
        for v in c {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if rule == PanelRule::Adbsat && !front.is_empty() && !back.is_empty() {
        // shadowAnaly.m: candidates that reach below the most upstream back-triangle minimum,
        // back triangles that reach above the lowest candidate minimum (tolerance 1e-4 file
        // units).
        let min_front = front_extent
            .iter()
            .map(|e| e.0)
            .fold(f64::INFINITY, f64::min);
        let max_back = back_extent
            .iter()
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max);
        let tol = test.prefilter_tol();
        let mut k = 0;
        front.retain(|_| (front_extent[k].0 - max_back < tol, k += 1).0);
        k = 0;
        back.retain(|_| (back_extent[k].1 - min_front > tol, k += 1).0);
    }
    let eps = 1e-9 * (hi - lo).length();
    (view, front, back, eps)
}

/// Does back triangle `t` shadow the panel with centroid `c` (projected: `q`)?
fn shadows(test: PanelTest, t: &Projected, c: DVec3, q: [f64; 2], view: &View, eps: f64) -> bool {
    match test.rule {
        PanelRule::Strict => inside(&t.p, q) && upstream_of(t, c, view, eps),
        PanelRule::Adbsat => {
            let moved = t.p.map(|v| [v[0] - q[0], v[1] - q[1]]);
            // shadowAnaly.m since 3228f08: c on the outer side of the shadower's plane.
            inside_adbsat(&moved) && t.n.dot(c - t.v0) > test.side_tol()
        }
    }
}

fn result(panels: &Panels, shadowed: &[bool]) -> Vec<LitPanel> {
    panels
        .panels
        .iter()
        .zip(shadowed)
        .map(|(p, &s)| LitPanel {
            fraction: if s { 0.0 } else { 1.0 },
            centroid: p.centroid,
        })
        .collect()
}

/// The O(N²) reference version of the test (same answers as [`PanelTest`]).
pub fn brute_force(panels: &Panels, u: DVec3, test: PanelTest) -> Vec<LitPanel> {
    let (view, front, back, eps) = setup(panels, u, test);
    let mut shadowed = vec![false; panels.panels.len()];
    for &i in &front {
        let c = panels.panels[i].centroid;
        let q = view.project(c);
        shadowed[i] = back.iter().any(|t| shadows(test, t, c, q, &view, eps));
    }
    result(panels, &shadowed)
}

impl ShadowMethod for PanelTest {
    fn name(&self) -> &'static str {
        match self.rule {
            PanelRule::Adbsat => "panel",
            PanelRule::Strict => "panel-strict",
        }
    }

    fn lit(&self, panels: &Panels, u: DVec3) -> Result<Option<Vec<LitPanel>>> {
        let test = *self;
        let (view, front, back, eps) = setup(panels, u, test);
        if back.is_empty() || front.is_empty() {
            return Ok(None);
        }
        // Uniform grid over the back triangles' 2-D bounding box, ~1 cell per triangle.
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for t in &back {
            for q in t.p {
                for k in 0..2 {
                    lo[k] = lo[k].min(q[k]);
                    hi[k] = hi[k].max(q[k]);
                }
            }
        }
        let side = (back.len() as f64).sqrt().ceil().clamp(1.0, 2048.0) as usize;
        let size = [
            (hi[0] - lo[0]).max(1e-300) / side as f64,
            (hi[1] - lo[1]).max(1e-300) / side as f64,
        ];
        let cell =
            |x: f64, k: usize| (((x - lo[k]) / size[k]).floor().max(0.0) as usize).min(side - 1);
        let mut cells: Vec<Vec<u32>> = vec![Vec::new(); side * side];
        for (j, t) in back.iter().enumerate() {
            let (mut a, mut b) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for q in t.p {
                for k in 0..2 {
                    a[k] = a[k].min(q[k]);
                    b[k] = b[k].max(q[k]);
                }
            }
            for cx in cell(a[0], 0)..=cell(b[0], 0) {
                for cy in cell(a[1], 1)..=cell(b[1], 1) {
                    cells[cx * side + cy].push(j as u32);
                }
            }
        }
        let hits: Vec<bool> = front
            .par_iter()
            .map(|&i| {
                let c = panels.panels[i].centroid;
                let q = view.project(c);
                if q[0] < lo[0] || q[0] > hi[0] || q[1] < lo[1] || q[1] > hi[1] {
                    return false;
                }
                cells[cell(q[0], 0) * side + cell(q[1], 1)]
                    .iter()
                    .any(|&j| shadows(test, &back[j as usize], c, q, &view, eps))
            })
            .collect();
        let mut shadowed = vec![false; panels.panels.len()];
        for (&i, h) in front.iter().zip(hits) {
            shadowed[i] = h;
        }
        Ok(Some(result(panels, &shadowed)))
    }
}
