//! `--shadow panel`: the thesis's binary test (Mostaza-Prieto 2017 §3.2.3, App. A.2;
//! ADBSat `shadowAnaly.m`; docs/physics.md §3.1). A forward-facing panel (γ > 0) is shadowed when
//! its centroid, projected along the flow, falls inside a backward-facing triangle (γ < 0) that
//! lies upstream of it. Shadowed panels get lit fraction 0, the others 1; the lit centroid is
//! the panel centroid.
//!
//! The search is accelerated with a uniform 2-D grid over the projection plane (about one cell
//! per back-facing triangle); [`brute_force`] gives the same answers in O(N²) and the tests
//! check that.

use super::view::View;
use super::{LitPanel, ShadowMethod};
use crate::error::Result;
use crate::mesh::Panels;
use glam::DVec3;
use rayon::prelude::*;

/// The thesis's panel test.
#[derive(Clone, Copy, Debug, Default)]
pub struct PanelTest;

struct Projected {
    /// 2-D corners.
    p: [[f64; 2]; 3],
    /// 3-D corner and normal, for the depth test.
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

fn setup(panels: &Panels, u: DVec3) -> (View, Vec<usize>, Vec<Projected>, f64) {
    let view = View::new(u);
    let mut front = Vec::new();
    let mut back = Vec::new();
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for (i, p) in panels.panels.iter().enumerate() {
        let g = -u.dot(p.normal);
        if g > 0.0 {
            front.push(i);
        } else if g < 0.0 {
            let c = panels.corners[i];
            back.push(Projected {
                p: c.map(|v| view.project(v)),
                v0: c[0],
                n: p.normal,
            });
        }
        for v in panels.corners[i] {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let eps = 1e-9 * (hi - lo).length();
    (view, front, back, eps)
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
pub fn brute_force(panels: &Panels, u: DVec3) -> Vec<LitPanel> {
    let (view, front, back, eps) = setup(panels, u);
    let mut shadowed = vec![false; panels.panels.len()];
    for &i in &front {
        let c = panels.panels[i].centroid;
        let q = view.project(c);
        shadowed[i] = back
            .iter()
            .any(|t| inside(&t.p, q) && upstream_of(t, c, &view, eps));
    }
    result(panels, &shadowed)
}

impl ShadowMethod for PanelTest {
    fn name(&self) -> &'static str {
        "panel"
    }

    fn lit(&self, panels: &Panels, u: DVec3) -> Result<Option<Vec<LitPanel>>> {
        let (view, front, back, eps) = setup(panels, u);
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
                    .any(|&j| {
                        let t = &back[j as usize];
                        inside(&t.p, q) && upstream_of(t, c, &view, eps)
                    })
            })
            .collect();
        let mut shadowed = vec![false; panels.panels.len()];
        for (&i, h) in front.iter().zip(hits) {
            shadowed[i] = h;
        }
        Ok(Some(result(panels, &shadowed)))
    }
}
