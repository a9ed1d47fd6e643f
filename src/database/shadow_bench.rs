//! `fmfray bench-shadow`: every shadow method on each mesh, timed and compared with a
//! high-resolution reference.
//!
//! * Time: median over the attitudes of one full evaluation (shadow method + panel sums) \[ms\].
//! * Reference: ray casting with many samples per panel (4096 below 2k triangles, 1024 below 20k,
//!   64 below 200k, 16 above), the "highest-resolution answer" (docs/physics.md §3.1: ray casting is
//!   exact for hyperthermal flow as the sample count grows).
//! * Errors: worst over the attitudes of the projected lit area's (`Σ f A γ`) relative error,
//!   |ΔC_D| and |ΔC_m|.
//! * A method whose time, extrapolated linearly in N from the previous mesh, would exceed the time
//!   cap is not run and is marked.

use crate::aero::{integrate, Coefficients, Reference};
use crate::error::Result;
use crate::frames::FlowAngles;
use crate::gsi::PanelLaw;
use crate::mesh::Panels;
use crate::shadow::{LitPanel, ShadowMethod};
use glam::DVec3;
use std::time::Instant;

/// One table row.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchRow {
    /// Mesh label.
    pub mesh: String,
    /// Triangles.
    pub triangles: usize,
    /// Method label.
    pub method: String,
    /// Median time per attitude \[ms\], `None` when skipped.
    pub ms_per_attitude: Option<f64>,
    /// Worst relative lit-area error.
    pub lit_area_error: Option<f64>,
    /// Worst |ΔC_D|.
    pub dcd: Option<f64>,
    /// Worst |ΔC_m| (pitch).
    pub dcm: Option<f64>,
    /// Rays per second per CPU thread (ray casting only).
    pub rays_per_s_per_thread: Option<f64>,
    /// Notes (skips, sample counts).
    pub note: String,
}

/// The attitudes of the benchmark \[deg\].
pub fn attitudes(n: usize) -> Vec<(f64, f64)> {
    let base = [
        (10.0, 20.0),
        (25.0, -35.0),
        (-15.0, 45.0),
        (40.0, 10.0),
        (5.0, -60.0),
        (-30.0, -20.0),
        (60.0, 30.0),
    ];
    (0..n).map(|i| base[i % base.len()]).collect()
}

/// Projected lit area `Σ f A γ` over forward-facing panels \[m²\]: the area the flow sees
/// lit (what hyperthermal loads scale with). Weighting by `γ = −u·n` keeps panels that are
/// edge-on to the flow (`γ` ≈ 0, no projected area, where "lit" is a tie) from swinging it.
pub fn lit_area(p: &Panels, lit: &Option<Vec<LitPanel>>, u: DVec3) -> f64 {
    p.panels
        .iter()
        .enumerate()
        .filter(|(_, q)| -u.dot(q.normal) > 0.0)
        .map(|(i, q)| q.area * -u.dot(q.normal) * lit.as_ref().map_or(1.0, |l| l[i].fraction))
        .sum()
}

/// Evaluates one method at one attitude: (time \[s\], lit area, coefficients).
pub fn evaluate(
    m: &dyn ShadowMethod,
    p: &Panels,
    laws: &[PanelLaw],
    r: &Reference,
    a: (f64, f64),
) -> Result<(f64, f64, Coefficients)> {
    let angles = FlowAngles::from_degrees(a.0, a.1);
    let u = angles.flow_dir_body();
    let t = Instant::now();
    let lit = m.lit(p, u)?;
    let sums = integrate(
        &p.panels,
        laws,
        lit.as_deref(),
        u,
        DVec3::from_array(r.point_body),
    );
    let dt = t.elapsed().as_secs_f64();
    Ok((dt, lit_area(p, &lit, u), sums.coefficients(&angles, r)))
}

/// Reference sample count for an `n`-triangle mesh.
pub fn reference_samples(n: usize) -> usize {
    if n < 2_000 {
        4096
    } else if n < 20_000 {
        1024
    } else if n < 200_000 {
        64
    } else {
        16
    }
}

/// Runs `methods` (label, method, rays per forward panel if it casts rays) on one mesh.
/// `prev` carries `(triangles, seconds per attitude)` per method label from the previous mesh,
/// for the time-cap prediction; it is updated.
#[expect(
    clippy::too_many_arguments,
    reason = "one call site; the arguments are the benchmark's inputs"
)]
pub fn bench_mesh(
    label: &str,
    p: &Panels,
    laws: &[PanelLaw],
    r: &Reference,
    methods: &[(String, &dyn ShadowMethod, Option<usize>)],
    reference: &dyn ShadowMethod,
    n_att: usize,
    cap_s: f64,
    prev: &mut std::collections::HashMap<String, (usize, f64)>,
) -> Result<Vec<BenchRow>> {
    let n = p.panels.len();
    let atts = attitudes(n_att);
    let truth: Vec<(f64, Coefficients)> = atts
        .iter()
        .map(|&a| evaluate(reference, p, laws, r, a).map(|(_, l, c)| (l, c)))
        .collect::<Result<_>>()?;
    let threads = rayon::current_num_threads() as f64;
    let mut rows = Vec::new();
    for (name, m, rays) in methods {
        let mut row = BenchRow {
            mesh: label.to_string(),
            triangles: n,
            method: name.clone(),
            ms_per_attitude: None,
            lit_area_error: None,
            dcd: None,
            dcm: None,
            rays_per_s_per_thread: None,
            note: String::new(),
        };
        if let Some(&(n0, t0)) = prev.get(name) {
            let predicted = t0 * n as f64 / n0 as f64;
            if predicted > cap_s {
                row.note =
                    format!("skipped: predicted {predicted:.1} s per attitude > cap {cap_s} s");
                rows.push(row);
                prev.insert(name.clone(), (n, predicted));
                continue;
            }
        }
        let mut times = Vec::new();
        let (mut ea, mut ed, mut em) = (0f64, 0f64, 0f64);
        for (k, &a) in atts.iter().enumerate() {
            let (dt, area, c) = evaluate(*m, p, laws, r, a)?;
            times.push(dt);
            ea = ea.max(((area - truth[k].0) / truth[k].0).abs());
            ed = ed.max((c.cd - truth[k].1.cd).abs());
            em = em.max((c.cmy - truth[k].1.cmy).abs());
            if dt > cap_s {
                row.note = format!(
                    "stopped after {} attitude(s): {dt:.1} s > cap {cap_s} s",
                    k + 1
                );
                break;
            }
        }
        times.sort_by(f64::total_cmp);
        let med = times[times.len() / 2];
        row.ms_per_attitude = Some(med * 1e3);
        row.lit_area_error = Some(ea);
        row.dcd = Some(ed);
        row.dcm = Some(em);
        if let Some(k) = rays {
            let u = FlowAngles::from_degrees(atts[0].0, atts[0].1).flow_dir_body();
            let front = p.panels.iter().filter(|q| -u.dot(q.normal) > 0.0).count();
            // A GPU's rays are the device's, not any CPU thread's.
            let per = if name.ends_with("-gpu") { 1.0 } else { threads };
            row.rays_per_s_per_thread = Some((front * k) as f64 / med / per);
            if row.note.is_empty() {
                row.note = format!("{k} rays/panel");
            }
        }
        prev.insert(name.clone(), (n, med));
        rows.push(row);
    }
    Ok(rows)
}

/// The markdown table.
pub fn markdown(rows: &[BenchRow], reference_note: &str) -> String {
    let f = |v: Option<f64>, fmt: &dyn Fn(f64) -> String| v.map_or("—".to_string(), fmt);
    let mut s = "| mesh | triangles | method | ms/attitude | lit-area error | abs ΔC_D | abs ΔC_m | rays/s (per CPU thread; -gpu: device) | note |\n|---|---|---|---|---|---|---|---|---|\n".to_string();
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.mesh,
            r.triangles,
            r.method,
            f(r.ms_per_attitude, &|v| format!("{v:.2}")),
            f(r.lit_area_error, &|v| format!("{v:.2e}")),
            f(r.dcd, &|v| format!("{v:.2e}")),
            f(r.dcm, &|v| format!("{v:.2e}")),
            f(r.rays_per_s_per_thread, &|v| format!("{:.2}M", v / 1e6)),
            r.note
        );
    }
    s + &format!("\n{reference_note}\n")
}
