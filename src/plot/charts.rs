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
    /// Shaded x intervals `(from, to)` behind the lines (eclipses), with their legend name.
    pub bands: Option<(String, Vec<(f64, f64)>)>,
}

/// The fill of [`LinePlot::bands`]: a grey that white-ish legends and the grid stand out from.
const BAND: RGBColor = RGBColor(215, 215, 222);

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

/// The tick-label font of a [`LinePlot`] \[px\].
const LINE_LABEL_FONT: u32 = 14;

/// The ticks a [`LinePlot`] asks for on its x and y axes (about).
const LINE_TICKS: (usize, usize) = (8, 7);

impl LinePlot<'_> {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = || self.series.iter().flat_map(|(_, p)| p.iter());
        (bounds(pts().map(|p| p.0)), bounds(pts().map(|p| p.1)))
    }

    /// The width of its widest y tick label on `area` \[px\] (before any head-room for the
    /// legend, which can only add a tick of the same width or less).
    fn y_label_width<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> u32 {
        let (_, (y0, y1)) = self.ranges();
        let style: TextStyle = (FAMILY, LINE_LABEL_FONT).into_font().into();
        super::axes::label_width(area, &super::axes::Ticks::new(y0, y1, LINE_TICKS.1), &style)
    }

    fn draw_aligned<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        y_label_min: u32,
    ) -> std::result::Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let root = root
            .titled(self.title, (FAMILY, 20).into_font())
            .map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let vlines: Vec<&(f64, String)> = self
            .vlines
            .iter()
            .filter(|(x, _)| (x0..=x1).contains(x))
            .collect();
        let bands: Vec<(f64, f64)> = self
            .bands
            .iter()
            .flat_map(|b| b.1.iter())
            .map(|&(a, b)| (a.max(x0), b.min(x1)))
            .filter(|(a, b)| b > a)
            .collect();
        let labels: Vec<String> = self
            .series
            .iter()
            .map(|s| s.0.clone())
            .chain(vlines.iter().map(|v| v.1.clone()))
            .chain(
                self.bands
                    .iter()
                    .filter(|_| !bands.is_empty())
                    .map(|b| b.0.clone()),
            )
            .collect();
        let mut avoid: Vec<Vec<(f64, f64)>> = self.series.iter().map(|s| s.1.clone()).collect();
        avoid.extend(vlines.iter().map(|v| vec![(v.0, y0), (v.0, y1)]));
        let (mut chart, spot) = super::axes::frame(
            &root,
            &super::axes::Frame {
                x: (x0, x1),
                y: (y0, y1),
                x_desc: self.x_label,
                y_desc: self.y_label,
                label_font: LINE_LABEL_FONT,
                desc_font: 16,
                margin: 15,
                ticks: LINE_TICKS,
                y_label_min,
            },
            &avoid,
            Some(&super::axes::Legend {
                labels: &labels,
                font: 13,
            }),
        )?;
        let y_range = chart.y_range();
        if let (Some((name, _)), false) = (&self.bands, bands.is_empty()) {
            chart
                .draw_series(bands.iter().map(|&(a, b)| {
                    Rectangle::new(
                        [(a, y_range.start), (b, y_range.end)],
                        BAND.mix(0.75).filled(),
                    )
                }))
                .map_err(e)?
                .label(name.clone())
                .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], BAND.filled()));
        }
        for (k, (name, p)) in self.series.iter().enumerate() {
            let color = super::series_colour(k);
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
        for (x, label) in vlines {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(*x, y0), (*x, y_range.end)],
                    BLACK.stroke_width(1),
                )))
                .map_err(e)?
                .label(label.clone())
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        }
        super::draw_legend(&mut chart, spot, 13)?;
        Ok(())
    }
}

impl Drawing for LinePlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        self.draw_aligned(root, 0)
    }
}

/// Charts one above the other, sharing the picture's height equally, their y label areas as
/// wide as the widest so that their x axes line up.
pub struct Stacked<'a>(pub Vec<LinePlot<'a>>);

impl Drawing for Stacked<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let areas = root.split_evenly((self.0.len().max(1), 1));
        let widest = self
            .0
            .iter()
            .zip(&areas)
            .map(|(c, a)| c.y_label_width(a))
            .max()
            .unwrap_or(0);
        for (chart, area) in self.0.iter().zip(&areas) {
            chart.draw_aligned(area, widest)?;
        }
        Ok(())
    }
}

/// The x intervals where `flag` holds along `points` (`(x, flag)`, x increasing), each from
/// half-way to the last point outside to half-way to the next (the data's own ends kept), for
/// [`LinePlot::bands`].
pub fn intervals_where(points: &[(f64, bool)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < points.len() {
        if !points[i].1 {
            i += 1;
            continue;
        }
        let start = i;
        while i < points.len() && points[i].1 {
            i += 1;
        }
        let from = if start == 0 {
            points[0].0
        } else {
            0.5 * (points[start - 1].0 + points[start].0)
        };
        let to = if i == points.len() {
            points[i - 1].0
        } else {
            0.5 * (points[i - 1].0 + points[i].0)
        };
        out.push((from, to));
    }
    out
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

/// Region colours and legend names: Okabe & Ito's bluish green, sky blue and orange (told
/// apart by colour-blind readers, and by lightness in grey), and a mid grey that stands out
/// from the white page.
pub const REGION_STYLE: [(Region, (u8, u8, u8), &str); 4] = [
    (
        Region::Lyapunov,
        (0, 158, 115),
        "stable (sufficient Lyapunov conditions)",
    ),
    (
        Region::Linear,
        (86, 180, 233),
        "linearly stable only (pitch, I, II, III)",
    ),
    (Region::PitchUnstable, (230, 159, 0), "pitch unstable"),
    (Region::Unstable, (185, 185, 185), "roll–yaw unstable"),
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
        let ticks = super::axes::Ticks::new(-1.0, 1.0, 10);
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
                .build_cartesian_2d(
                    super::axes::TickAxis::new(-1.0, 1.0, &ticks),
                    super::axes::TickAxis::new(-1.0, 1.0, &ticks),
                )
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("σ_x = k1 = (I_y − I_z)/I_x")
                .y_desc("σ_z = k3 = (I_y − I_x)/I_z")
                .label_style((FAMILY, 13).into_font())
                .axis_desc_style((FAMILY, 14).into_font())
                .x_label_formatter(&|v| ticks.label(*v))
                .y_label_formatter(&|v| ticks.label(*v))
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
                    // The × drawn on the map.
                    EmptyElement::at((x + 7, y))
                        + PathElement::new(vec![(-5, -5), (5, 5)], BLACK.stroke_width(2))
                        + PathElement::new(vec![(-5, 5), (5, -5)], BLACK.stroke_width(2))
                });
            // The legend covers part of the map: the corner whose box hides the fewest region
            // boundaries (cells unlike the box's most common region), never the body's mark.
            let labels: Vec<String> = REGION_STYLE
                .iter()
                .map(|r| r.2.to_string())
                .chain(["this body".to_string()])
                .collect();
            let size = super::axes::legend_size(&super::axes::Legend {
                labels: &labels,
                font: 12,
            });
            let dim = chart.plotting_area().dim_in_pixel();
            let corner = size
                .and_then(|(w, h)| {
                    let to_data = |x: i32, y: i32| {
                        (
                            -1.0 + 2.0 * x as f64 / dim.0 as f64,
                            1.0 - 2.0 * y as f64 / dim.1 as f64,
                        )
                    };
                    super::axes::corners((w, h), dim)
                        .into_iter()
                        .filter_map(|(pos, (x, y))| {
                            let (x0, y1) = to_data(x - 8, y - 8);
                            let (x1, y0) = to_data(x + w + 8, y + h + 8);
                            if (x0..=x1).contains(&px) && (y0..=y1).contains(&py) {
                                return None;
                            }
                            let mut counts = [0usize; 4];
                            for i in 0..24 {
                                for j in 0..12 {
                                    let k1 = x0 + (x1 - x0) * (i as f64 + 0.5) / 24.0;
                                    let k3 = y0 + (y1 - y0) * (j as f64 + 0.5) / 12.0;
                                    let r = region(k1, k3, a_p, a_y);
                                    counts[REGION_STYLE
                                        .iter()
                                        .position(|s| s.0 == r)
                                        .unwrap_or(3)] += 1;
                                }
                            }
                            let hidden = 24 * 12 - counts.iter().max().copied().unwrap_or(0);
                            Some((hidden, pos))
                        })
                        .min_by_key(|c| c.0)
                        .map(|c| c.1)
                })
                .unwrap_or(SeriesLabelPosition::LowerRight);
            super::draw_legend(&mut chart, corner, 12)?;
        }
        Ok(())
    }
}

/// Where the small-angle (linearised) attitude model ends: responses are drawn within
/// ±[`SMALL_ANGLE_BOUND_DEG`] and stop where they leave it.
pub const SMALL_ANGLE_BOUND_DEG: f64 = 30.0;

/// `points` up to the first one beyond ±`bound`, ending at the interpolated crossing, and the
/// crossing's x (`None`: the curve stays inside).
pub fn clip_at(points: &[(f64, f64)], bound: f64) -> (Vec<(f64, f64)>, Option<f64>) {
    let mut out = Vec::with_capacity(points.len());
    for (k, &(x, y)) in points.iter().enumerate() {
        if y.abs() <= bound {
            out.push((x, y));
            continue;
        }
        let edge = bound.copysign(y);
        let cross = match k.checked_sub(1).map(|j| points[j]) {
            Some((x0, y0)) if y != y0 => x0 + (edge - y0) / (y - y0) * (x - x0),
            _ => x,
        };
        out.push((cross, edge));
        return (out, Some(cross));
    }
    (out, None)
}

/// The linearised attitude response: one panel per angle (pitch θ, roll φ, yaw ψ), so that each
/// stays readable, drawn within ±`bound_deg` (the small-angle model's reach). A response that
/// leaves the bound stops there, with a vertical mark and its time in the legend; `notes` (the
/// Floquet growth per orbit) go under the title.
pub struct ResponsePlot<'a> {
    /// Title above the panels.
    pub title: &'a str,
    /// Lines under the title (e.g. the Floquet multipliers' growth per orbit).
    pub notes: Vec<String>,
    /// `(name, (time [orbits], angle [deg]))` per angle, top to bottom.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// The bound \[deg\].
    pub bound_deg: f64,
}

impl Drawing for ResponsePlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let root = root
            .titled(self.title, (FAMILY, 20).into_font())
            .map_err(e)?;
        let (top, rest) = root.split_vertically(18 * self.notes.len() as u32 + 6);
        for (i, n) in self.notes.iter().enumerate() {
            top.draw_text(
                n,
                &(FAMILY, 14).into_font().color(&BLACK.mix(0.8)),
                (60, 18 * i as i32),
            )
            .map_err(e)?;
        }
        let (t0, t1) = bounds(self.series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
        let t0 = t0.max(
            self.series
                .iter()
                .flat_map(|s| s.1.first().map(|p| p.0))
                .fold(f64::INFINITY, f64::min),
        );
        let t1 = t1.min(
            self.series
                .iter()
                .flat_map(|s| s.1.last().map(|p| p.0))
                .fold(f64::NEG_INFINITY, f64::max),
        );
        let areas = rest.split_evenly((self.series.len().max(1), 1));
        // Each angle clipped at the bound, with its y range.
        let clipped: Vec<_> = self
            .series
            .iter()
            .map(|(_, pts)| {
                let (shown, cross) = clip_at(pts, self.bound_deg);
                let (y0, y1) = bounds(shown.iter().map(|p| p.1));
                (
                    shown,
                    cross,
                    y0.max(-self.bound_deg),
                    y1.min(self.bound_deg),
                )
            })
            .collect();
        // One y label width for all panels, so that their x axes line up.
        let label_style: TextStyle = (FAMILY, 13).into_font().into();
        let widest = clipped
            .iter()
            .zip(&areas)
            .map(|((_, _, y0, y1), area)| {
                super::axes::label_width(area, &super::axes::Ticks::new(*y0, *y1, 5), &label_style)
            })
            .max()
            .unwrap_or(0);
        for (k, ((name, _), ((shown, cross, y0, y1), area))) in self
            .series
            .iter()
            .zip(clipped.into_iter().zip(&areas))
            .enumerate()
        {
            let mut labels = vec![name.clone()];
            if let Some(t) = cross {
                labels.push(format!(
                    "leaves ±{}° (small-angle limit) at {} orbits",
                    self.bound_deg,
                    crate::output::format_short(t)
                ));
            }
            let mut avoid = vec![shown.clone()];
            if let Some(t) = cross {
                avoid.push(vec![(t, y0), (t, y1)]);
            }
            let y_desc = format!("{name} [deg]");
            let (mut chart, spot) = super::axes::frame(
                area,
                &super::axes::Frame {
                    x: (t0, t1),
                    y: (y0, y1),
                    x_desc: if k + 1 == self.series.len() {
                        "time [orbits]"
                    } else {
                        ""
                    },
                    y_desc: &y_desc,
                    label_font: 13,
                    desc_font: 15,
                    margin: 8,
                    ticks: (10, 5),
                    y_label_min: widest,
                },
                &avoid,
                Some(&super::axes::Legend {
                    labels: &labels,
                    font: 12,
                }),
            )?;
            let color = super::series_colour(k);
            chart
                .draw_series(LineSeries::new(
                    shown.iter().copied(),
                    color.stroke_width(2),
                ))
                .map_err(e)?
                .label(labels[0].clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            if let Some(t) = cross {
                let y_top = chart.y_range().end;
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(t, y0), (t, y_top)],
                        BLACK.stroke_width(2),
                    )))
                    .map_err(e)?
                    .label(labels[1].clone())
                    .legend(|(x, y)| {
                        PathElement::new(
                            vec![(x + 10, y - 6), (x + 10, y + 6)],
                            BLACK.stroke_width(2),
                        )
                    });
            }
            super::draw_legend(&mut chart, spot, 12)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::clip_at;

    #[test]
    fn eclipses_are_shaded_between_the_points() {
        use super::intervals_where;
        let pts: Vec<(f64, bool)> = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0]
            .iter()
            .zip([false, true, true, false, false, true])
            .map(|(&x, f)| (x, f))
            .collect();
        assert_eq!(intervals_where(&pts), vec![(5.0, 25.0), (45.0, 50.0)]);
        assert!(intervals_where(&[(0.0, false), (1.0, false)]).is_empty());
        assert_eq!(
            intervals_where(&[(0.0, true), (1.0, true)]),
            vec![(0.0, 1.0)]
        );
    }

    #[test]
    fn responses_stop_at_the_bound() {
        let pts = [(0.0, 0.0), (1.0, 20.0), (2.0, 40.0), (3.0, 80.0)];
        let (shown, cross) = clip_at(&pts, 30.0);
        assert_eq!(cross, Some(1.5));
        assert_eq!(shown, vec![(0.0, 0.0), (1.0, 20.0), (1.5, 30.0)]);
        let down = [(0.0, -10.0), (2.0, -50.0)];
        assert_eq!(
            clip_at(&down, 30.0),
            (vec![(0.0, -10.0), (1.0, -30.0)], Some(1.0))
        );
        let inside = [(0.0, 1.0), (1.0, -29.0)];
        assert_eq!(clip_at(&inside, 30.0), (inside.to_vec(), None));
    }
}
