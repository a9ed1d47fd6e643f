//! The aerodynamic database: an α/β grid of coefficient sets for one mesh, model and free stream.

pub mod hinge;
pub mod shadow_bench;

use crate::aero::{integrate, Coefficients, PanelSums, Reference};
use crate::error::{Error, Result};
use crate::frames::{mesh_to_body, FlowAngles};
use crate::gsi::PanelLaw;
use crate::mesh::{Mesh, Panels};
use crate::shadow::ShadowMethod;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Parses an angle list in degrees: `a:b:step` (inclusive of `b` when it falls on the grid) or
/// `a,b,c`, within ±180°. Negative values are fine (`-30:30:5`). `name` labels errors (`--alpha`).
pub fn parse_angles(name: &str, text: &str) -> Result<Vec<f64>> {
    let out = parse_range(name, text)?;
    if let Some(v) = out.iter().find(|v| v.abs() > 180.0) {
        return Err(Error::parameter(name, v, "angles within ±180°"));
    }
    Ok(out)
}

/// Parses `a:b:step` (inclusive of `b` on the grid) or `a,b,c` into numbers.
pub fn parse_range(name: &str, text: &str) -> Result<Vec<f64>> {
    let bad = |why: &str| Error::parameter(name, text, why);
    let num = |s: &str| -> Result<f64> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| bad("numbers: start:end:step or a,b,c"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad("finite numbers"))
        }
    };
    let out = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("a range start:end:step, e.g. -30:30:5"));
        }
        let (a, b, step) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if step <= 0.0 {
            return Err(bad("a positive step (start:end:step with start ≤ end)"));
        }
        if b < a {
            return Err(bad("start ≤ end in start:end:step"));
        }
        let n = ((b - a) / step + 1e-9).floor();
        // MATLAB's and ADBSat's a:step:b, read here as start:end:step, gives one or two values
        // short of the end where MATLAB gives many (-45:1:45: only −45 and 0, quietly).
        let short = a + n * step < b - 1e-9 * (b - a).abs().max(1.0);
        let matlab = if b > 0.0 && step >= a {
            ((step - a) / b + 1e-9).floor() + 1.0
        } else {
            0.0
        };
        if short && n < 2.0 && matlab > n + 1.0 {
            return Err(bad(&format!(
                "start:end:step (MATLAB's order is start:step:end): this reads as {a} to {b} in steps \
                 of {step}, {} short of the end; for {a} to {step} in steps of {b} write {a}:{step}:{b}",
                if n < 1.0 { "one value" } else { "two values" }
            )));
        }
        if n >= 1e6 {
            return Err(bad(&format!(
                "at most a million values ({:.3e} asked: a larger step)",
                n + 1.0
            )));
        }
        (0..=n as usize).map(|i| a + step * i as f64).collect()
    } else {
        text.split(',').map(num).collect::<Result<Vec<_>>>()?
    };
    if out.is_empty() {
        return Err(bad("at least one value"));
    }
    Ok(out)
}

/// The most attitudes one run takes (a 0.1° grid over ±90° × ±45° is 1.6M): each costs a row of
/// about 200 bytes in memory and in the output, and at least one pass over the panels.
pub const MAX_ATTITUDES: u64 = 4_000_000;

/// The α/β grid of a sweep \[deg\]; rows run over α for each β in turn.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AngleGrid {
    /// Angles of attack \[deg\].
    pub alpha_deg: Vec<f64>,
    /// Sideslip angles \[deg\].
    pub beta_deg: Vec<f64>,
}

impl AngleGrid {
    /// The grid of `alpha` and `beta` texts (`start:end:step` or `a,b,c`, degrees).
    pub fn parse(alpha: &str, beta: &str) -> Result<Self> {
        Self::new(parse_angles("alpha", alpha)?, parse_angles("beta", beta)?)
    }

    /// The grid of these angles \[deg\], checked ([`AngleGrid::check`]).
    pub fn new(alpha_deg: Vec<f64>, beta_deg: Vec<f64>) -> Result<Self> {
        let grid = Self {
            alpha_deg,
            beta_deg,
        };
        grid.check()?;
        Ok(grid)
    }

    /// Each angle list non-empty, finite and within ±180°, and at most [`MAX_ATTITUDES`]
    /// attitudes in all.
    pub fn check(&self) -> Result<()> {
        for (name, list) in [("alpha", &self.alpha_deg), ("beta", &self.beta_deg)] {
            if list.is_empty() {
                return Err(Error::parameter(name, "(none)", "at least one angle"));
            }
            if let Some(v) = list.iter().find(|v| !v.is_finite()) {
                return Err(Error::parameter(name, v, "finite numbers"));
            }
            if let Some(v) = list.iter().find(|v| v.abs() > 180.0) {
                return Err(Error::parameter(name, v, "angles within ±180°"));
            }
        }
        let n = self.alpha_deg.len() as u64 * self.beta_deg.len() as u64;
        if n > MAX_ATTITUDES {
            return Err(Error::parameter(
                "alpha × beta",
                format!(
                    "{} × {} = {n} attitudes",
                    self.alpha_deg.len(),
                    self.beta_deg.len()
                ),
                &format!(
                    "at most {MAX_ATTITUDES} attitudes per run (about {} MB of rows); use a coarser step, or split the grid over runs",
                    MAX_ATTITUDES * 200 / 1_000_000
                ),
            ));
        }
        Ok(())
    }

    /// Every `(α, β)` pair \[deg\], β-major.
    pub fn attitudes(&self) -> Vec<(f64, f64)> {
        self.beta_deg
            .iter()
            .flat_map(|&b| self.alpha_deg.iter().map(move |&a| (a, b)))
            .collect()
    }

    /// The attitudes `first..first + count` of the β-major list of part `k` of `n` (1-based):
    /// `first = (k − 1)·N/n`, the next part's first is the end, so the parts tile the grid in
    /// order. Returned as at most three product grids (a partial β row, whole rows, a partial
    /// row) whose attitudes, concatenated, are exactly that range.
    pub fn shard(&self, k: usize, n: usize) -> Result<(usize, usize, Vec<AngleGrid>)> {
        let (na, total) = (
            self.alpha_deg.len(),
            self.alpha_deg.len() * self.beta_deg.len(),
        );
        if !(1 <= k && k <= n && n <= total) {
            return Err(Error::parameter(
                "shard",
                format!("{k}/{n}"),
                &format!("K/N with 1 ≤ K ≤ N ≤ {total} (the grid's attitudes)"),
            ));
        }
        let (s, e) = ((k - 1) * total / n, k * total / n);
        let mut pieces: Vec<AngleGrid> = Vec::new();
        let mut whole: Vec<f64> = Vec::new();
        for b in s / na..=(e - 1) / na {
            let a0 = if b == s / na { s % na } else { 0 };
            let a1 = if b == (e - 1) / na {
                (e - 1) % na + 1
            } else {
                na
            };
            if a0 == 0 && a1 == na {
                whole.push(self.beta_deg[b]);
                continue;
            }
            if !whole.is_empty() {
                pieces.push(AngleGrid {
                    alpha_deg: self.alpha_deg.clone(),
                    beta_deg: std::mem::take(&mut whole),
                });
            }
            pieces.push(AngleGrid {
                alpha_deg: self.alpha_deg[a0..a1].to_vec(),
                beta_deg: vec![self.beta_deg[b]],
            });
        }
        if !whole.is_empty() {
            pieces.push(AngleGrid {
                alpha_deg: self.alpha_deg.clone(),
                beta_deg: whole,
            });
        }
        Ok((s, e - s, pieces))
    }
}

/// One row of the database.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct Row {
    /// Angle of attack \[deg\].
    pub alpha_deg: f64,
    /// Sideslip \[deg\].
    pub beta_deg: f64,
    /// The coefficients.
    #[serde(flatten)]
    pub coefficients: Coefficients,
}

/// The last check before a database is written: every coefficient of every row finite. The
/// inputs are checked on their own (ranges, the panel law at every incidence, the mesh's
/// extent); this catches what only their combination gives — e.g. a reference area or length
/// so small that `F / (q A_ref)` overflows.
pub fn check_finite(rows: &[Row]) -> Result<()> {
    for r in rows {
        let c = &r.coefficients;
        let values = [
            ("C_D", c.cd),
            ("C_S", c.cs),
            ("C_L", c.cl),
            ("C_x", c.cx),
            ("C_y", c.cy),
            ("C_z", c.cz),
            ("C_l", c.cmx),
            ("C_m", c.cmy),
            ("C_n", c.cmz),
            ("aproj_m2", c.aproj_m2),
        ];
        if let Some((name, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
            return Err(Error::Input(format!(
                "no finite result: {name} = {v} at α = {}°, β = {}°. The inputs combine into \
                 overflow: check `aref` / `lref` (not far below the body's size), `scale`, and \
                 the flow (`speed_ratio`, `t_wall`, `t_inf`); nothing was written",
                r.alpha_deg, r.beta_deg
            )));
        }
    }
    Ok(())
}

/// Everything an attitude evaluation needs, built once per run: GSI laws for the gas
/// ([`PanelLaw`], the default), or any other flat-plate law ([`crate::aero::SurfaceLaw`]: the
/// sunlight's, [`crate::srp::Optical`]).
pub struct Case<'a, L = PanelLaw> {
    /// Body-frame panels (computed once per mesh).
    pub panels: &'a Panels,
    /// Panel law of each material id.
    pub laws: Vec<L>,
    /// The shadow method.
    pub shadow: &'a dyn ShadowMethod,
    /// Reference area, length and point.
    pub reference: Reference,
}

impl<L: crate::aero::SurfaceLaw> Case<'_, L> {
    /// The dimensional panel sums (over `q`) at one attitude, f64 reference path.
    pub fn sums(&self, angles: FlowAngles) -> Result<PanelSums> {
        let u = angles.flow_dir_body();
        let lit = self.shadow.lit(self.panels, u)?;
        Ok(integrate(
            &self.panels.panels,
            &self.laws,
            lit.as_deref(),
            u,
            DVec3::from_array(self.reference.point_body),
        ))
    }

    /// The coefficients at one attitude.
    pub fn evaluate(&self, angles: FlowAngles) -> Result<Coefficients> {
        Ok(self.sums(angles)?.coefficients(&angles, &self.reference))
    }

    /// Evaluates every attitude of `grid` on the CPU (f64 reference), in parallel, in grid
    /// order. `progress` is called with the number of attitudes done so far (from worker threads);
    /// a [`crate::interrupt`] request stops it before the next attitude.
    pub fn sweep(&self, grid: &AngleGrid, progress: &(dyn Fn(usize) + Sync)) -> Result<Vec<Row>> {
        let done = AtomicUsize::new(0);
        let sums = grid
            .attitudes()
            .par_iter()
            .map(|&(a, b)| {
                crate::interrupt::check()?;
                let s = self.sums(FlowAngles::from_degrees(a, b))?;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                Ok(s)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(rows_from_sums(grid, &sums, &self.reference))
    }
}

/// Turns per-attitude panel sums (in `grid.attitudes()` order, from any backend) into rows.
pub fn rows_from_sums(grid: &AngleGrid, sums: &[PanelSums], reference: &Reference) -> Vec<Row> {
    grid.attitudes()
        .iter()
        .zip(sums)
        .map(|(&(a, b), s)| Row {
            alpha_deg: a,
            beta_deg: b,
            coefficients: s.coefficients(&FlowAngles::from_degrees(a, b), reference),
        })
        .collect()
}

/// How the default reference quantities were chosen, for the stderr echo.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReferenceChoice {
    /// The values.
    pub reference: Reference,
    /// Why `A_ref` has its value.
    pub area_note: String,
    /// Why `L_ref` has its value.
    pub length_note: String,
}

/// Default reference quantities (used unless `--aref`, `--lref`, `--ref-point` are given):
///
/// * `A_ref` = the frontal area, `Σ A_i max(0, n_i·x_b)`: the area projected along the body x
///   axis by the back-face rule, i.e. what the flow meets at α = β = 0. Drag coefficients of
///   satellites are quoted on this area (C_D ≈ 2–2.5), so it is what an engineer expects. It is
///   exact for convex bodies and over-counts overlapping parts of non-convex ones. A body with
///   no frontal area (a plate edge-on) falls back to ADBSat's half the total area.
/// * `L_ref` = the body length, the mesh's extent along x.
/// * Reference point = the mesh origin (ADBSat's choice: put the centre of mass there).
pub fn default_reference(
    mesh: &Mesh,
    panels: &Panels,
    area: Option<f64>,
    length: Option<f64>,
    point_mesh: Option<DVec3>,
) -> Result<ReferenceChoice> {
    let total: f64 = panels.panels.iter().map(|p| p.area).sum();
    let (area, area_note) = match area {
        Some(a) => (
            Reference::check_area("aref", a)?,
            "given (aref)".to_string(),
        ),
        None => {
            let frontal: f64 = panels
                .panels
                .iter()
                .map(|p| p.area * p.normal.x.max(0.0))
                .sum();
            if frontal > 1e-9 * total {
                (
                    frontal,
                    "default: frontal area at α = β = 0 (back-face rule)".to_string(),
                )
            } else {
                (
                    0.5 * total,
                    "default: half the total area (no frontal area at α = β = 0)".to_string(),
                )
            }
        }
    };
    let (lo, hi) = mesh.bounding_box();
    let (length, length_note) = match length {
        Some(l) => (
            Reference::check_length("lref", l)?,
            "given (lref)".to_string(),
        ),
        None => {
            let l = hi.x - lo.x;
            if l > 0.0 {
                (l, "default: body length along x".to_string())
            } else {
                let d = (hi - lo).length();
                (
                    d,
                    "default: bounding-box diagonal (the mesh has no extent along x)".to_string(),
                )
            }
        }
    };
    let p = point_mesh.unwrap_or(DVec3::ZERO);
    if !p.is_finite() {
        return Err(Error::parameter(
            "ref_point",
            format!("{p}"),
            "finite coordinates x,y,z in metres",
        ));
    }
    Ok(ReferenceChoice {
        reference: Reference {
            area,
            length,
            point_body: mesh_to_body(p).to_array(),
        },
        area_note,
        length_note,
    })
}

/// Mass-fraction-weighted sum of coefficient databases over the same grid (docs/physics.md §4.9:
/// `C = Σ_j (ρ_j/ρ) C_j(s_j)`); the projected area is geometric and taken from the first.
pub fn combine(parts: &[(f64, Vec<Row>)]) -> Vec<Row> {
    let Some((_, first)) = parts.first() else {
        return Vec::new();
    };
    if parts.len() == 1 {
        return first.clone();
    }
    let total: f64 = parts.iter().map(|(w, _)| w).sum();
    (0..first.len())
        .map(|i| {
            let mut c = first[i].coefficients;
            let f = |g: &dyn Fn(&Coefficients) -> f64| {
                parts
                    .iter()
                    .map(|(w, r)| w * g(&r[i].coefficients))
                    .sum::<f64>()
                    / total
            };
            c.cd = f(&|x| x.cd);
            c.cs = f(&|x| x.cs);
            c.cl = f(&|x| x.cl);
            c.cx = f(&|x| x.cx);
            c.cy = f(&|x| x.cy);
            c.cz = f(&|x| x.cz);
            c.cmx = f(&|x| x.cmx);
            c.cmy = f(&|x| x.cmy);
            c.cmz = f(&|x| x.cmz);
            Row {
                coefficients: c,
                ..first[i]
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::AngleGrid;

    /// Every part of every split of a 7 × 3 grid is the β-major range it claims, as at most
    /// three product grids, and the parts tile the grid in order; bad splits are refused.
    #[test]
    fn shards_tile_the_grid_in_order() {
        let g = AngleGrid {
            alpha_deg: vec![-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0],
            beta_deg: vec![0.0, 15.0, 30.0],
        };
        let all = g.attitudes();
        for n in 1..=all.len() {
            let mut next = 0;
            for k in 1..=n {
                let (first, count, pieces) = g.shard(k, n).unwrap();
                assert_eq!(first, next, "{k}/{n}");
                assert!(count >= 1 && pieces.len() <= 3, "{k}/{n}: {pieces:?}");
                let got: Vec<(f64, f64)> = pieces.iter().flat_map(|p| p.attitudes()).collect();
                assert_eq!(got, all[first..first + count], "{k}/{n}");
                next = first + count;
            }
            assert_eq!(next, all.len(), "n = {n}");
        }
        for (k, n) in [(0, 3), (4, 3), (1, 22)] {
            assert!(g.shard(k, n).is_err(), "{k}/{n}");
        }
    }
}
