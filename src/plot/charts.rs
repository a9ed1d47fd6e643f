//! Charts of the attitude commands: x–y line plots (centre-of-mass scans, time responses) and the
//! σ_x–σ_z stability map (thesis Figs. 4.4–4.7).

use super::{Drawing, FAMILY};
use crate::stability::{region, Region};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Lines over a common x axis.
pub struct LinePlot<'a> {
    /// Title above the chart.
    pub title: &'a str,
    /// x-axis label with unit.
    pub x_label: &'a str,
    /// y-axis label with unit.
    pub y_label: &'a str,
    /// `(legend name, points)` per line.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Draw a dot at every point (for sparse data).
    pub markers: bool,
    /// Vertical marker lines `(x, label)` (e.g. a neutral point).
    pub vlines: Vec<(f64, String)>,
}

fn bounds(it: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06)
        .max(1e-3 * hi.abs().max(lo.abs()))
        .max(1e-9);
    (lo - pad, hi + pad)
}

impl Drawing for LinePlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let pts = || self.series.iter().flat_map(|(_, p)| p.iter());
        let (x0, x1) = bounds(pts().map(|p| p.0));
        let (y0, y1) = bounds(pts().map(|p| p.1));
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, (FAMILY, 20).into_font())
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .label_style((FAMILY, 14).into_font())
            .axis_desc_style((FAMILY, 16).into_font())
            .light_line_style(RGBColor(235, 235, 235))
            .x_label_formatter(&|v| crate::output::format_short(*v))
            .y_label_formatter(&|v| crate::output::format_short(*v))
            .draw()
            .map_err(e)?;
        for (k, (name, p)) in self.series.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            chart
                .draw_series(LineSeries::new(p.iter().copied(), color.stroke_width(2)))
                .map_err(e)?
                .label(name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            if self.markers {
                chart
                    .draw_series(p.iter().map(|&q| Circle::new(q, 3, color.filled())))
                    .map_err(e)?;
            }
        }
        for (x, label) in &self.vlines {
            if (x0..=x1).contains(x) {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(*x, y0), (*x, y1)],
                        BLACK.stroke_width(1),
                    )))
                    .map_err(e)?
                    .label(label.clone())
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
            }
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
        Ok(())
    }
}

/// The σ_x–σ_z plane (`k1` across, `k3` up, both in (−1, 1)) coloured by [`Region`]: on the
/// left with gravity gradient only, on the right with the body's aerodynamic stiffness; the
/// body's own inertia set is marked.
pub struct StabilityMap<'a> {
    /// Title above both panels.
    pub title: &'a str,
    /// Pitch stiffness `a_p`.
    pub a_p: f64,
    /// Yaw stiffness `a_y`.
    pub a_y: f64,
    /// The body's `(k1, k3)`.
    pub point: (f64, f64),
    /// Cells per axis.
    pub cells: usize,
}

/// Region colours and legend names.
pub const REGION_STYLE: [(Region, (u8, u8, u8), &str); 4] = [
    (
        Region::Lyapunov,
        (46, 139, 87),
        "stable (sufficient Lyapunov conditions)",
    ),
    (
        Region::Linear,
        (152, 223, 138),
        "linearly stable only (pitch, I, II, III)",
    ),
    (Region::PitchUnstable, (255, 200, 90), "pitch unstable"),
    (Region::Unstable, (235, 235, 235), "roll–yaw unstable"),
];

impl Drawing for StabilityMap<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let root = root
            .titled(self.title, (FAMILY, 20).into_font())
            .map_err(e)?;
        let panels = root.split_evenly((1, 2));
        for (panel, (a_p, a_y, caption)) in panels.iter().zip([
            (0.0, 0.0, "gravity gradient only".to_string()),
            (
                self.a_p,
                self.a_y,
                format!(
                    "with aerodynamics: a_p = {:.3}, a_y = {:.3}",
                    self.a_p, self.a_y
                ),
            ),
        ]) {
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, (FAMILY, 16).into_font())
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(55)
                .build_cartesian_2d(-1.0f64..1.0, -1.0f64..1.0)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("σ_x = k1 = (I_y − I_z)/I_x")
                .y_desc("σ_z = k3 = (I_y − I_x)/I_z")
                .label_style((FAMILY, 13).into_font())
                .axis_desc_style((FAMILY, 14).into_font())
                .disable_mesh()
                .draw()
                .map_err(e)?;
            let n = self.cells.max(8);
            let d = 2.0 / n as f64;
            // One rectangle per run of equal cells along a row keeps SVG files small.
            let mut rects = Vec::new();
            for j in 0..n {
                let k3 = -1.0 + (j as f64 + 0.5) * d;
                let row: Vec<Region> = (0..n)
                    .map(|i| region(-1.0 + (i as f64 + 0.5) * d, k3, a_p, a_y))
                    .collect();
                let mut i = 0;
                while i < n {
                    let (r, start) = (row[i], i);
                    while i < n && row[i] == r {
                        i += 1;
                    }
                    let (_, (cr, cg, cb), _) = REGION_STYLE
                        .iter()
                        .find(|s| s.0 == r)
                        .copied()
                        .unwrap_or(REGION_STYLE[3]);
                    rects.push(Rectangle::new(
                        [
                            (-1.0 + start as f64 * d, -1.0 + j as f64 * d),
                            (-1.0 + i as f64 * d, -1.0 + (j + 1) as f64 * d),
                        ],
                        RGBColor(cr, cg, cb).filled(),
                    ));
                }
            }
            chart.draw_series(rects).map_err(e)?;
            for (_, (cr, cg, cb), name) in REGION_STYLE {
                let c = RGBColor(cr, cg, cb);
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(e)?
                    .label(name)
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled())
                    });
            }
            let (px, py) = self.point;
            chart
                .draw_series([
                    PathElement::new(
                        vec![(px - 0.04, py - 0.04), (px + 0.04, py + 0.04)],
                        BLACK.stroke_width(3),
                    ),
                    PathElement::new(
                        vec![(px - 0.04, py + 0.04), (px + 0.04, py - 0.04)],
                        BLACK.stroke_width(3),
                    ),
                ])
                .map_err(e)?
                .label("this body")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y - 5), (x + 10, y + 5)], BLACK.stroke_width(2))
                });
            super::draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 12)?;
        }
        Ok(())
    }
}
