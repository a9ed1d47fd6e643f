//! Axes a reader trusts at a glance: round ticks at a 1, 2, 2.5 or 5 × 10ᵏ step, labels with the
//! fewest digits that tell them apart (zero printed `0`, no trailing zeros, no `-5.551e-17`),
//! a label area as wide as the longest label, and the legend in a corner that no curve passes
//! through (or above the data, with head-room added, when every corner is taken).

use super::FAMILY;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::MultiLineText;
use plotters::prelude::*;

/// Round tick values over a range.
#[derive(Clone, Debug, PartialEq)]
pub struct Ticks {
    /// The tick values, increasing; each an integer multiple of `step` (computed as `i · step`,
    /// so zero is exactly zero).
    pub values: Vec<f64>,
    /// The step: `m · 10ᵉ` with `m` ∈ {1, 2, 2.5, 5}.
    pub step: f64,
    /// Decimal digits that tell the ticks apart (`step = M · 10^(−decimals)` with `M` an integer),
    /// or, with `scientific`, the digits of the mantissa.
    decimals: usize,
    /// Labels in scientific notation (ticks of 10⁵ and more, or steps below 10⁻⁴).
    scientific: bool,
}

impl Ticks {
    /// About `target` ticks (at least 2) at a round step inside `[lo, hi]`. A degenerate or
    /// non-finite range is widened to `[lo − 1, lo + 1]` (or `[−1, 1]`).
    pub fn new(lo: f64, hi: f64, target: usize) -> Self {
        let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 1.0, lo + 1.0)
        } else {
            (-1.0, 1.0)
        };
        let target = target.max(2);
        let raw = (hi - lo) / target as f64;
        let e = raw.log10().floor() as i32;
        // Round steps `M · 10^E` (the mantissa an integer, so the label digits follow exactly)
        // around the raw one, each with its tick count in the range.
        let candidates: Vec<(i64, i32, i64, i64)> = (e - 1..=e + 1)
            .flat_map(|k| [(1, k), (2, k), (25, k - 1), (5, k)])
            .map(|(m, x)| {
                let step = m as f64 * 10f64.powi(x);
                let first = (lo / step - 1e-9).ceil() as i64;
                let last = (hi / step + 1e-9).floor() as i64;
                (m, x, first, last)
            })
            .collect();
        let step_of = |c: &(i64, i32, i64, i64)| c.0 as f64 * 10f64.powi(c.1);
        // The smallest round step at least as large as the raw one, unless another gives a tick
        // count nearer the target (from 0.005 the next round step is 0.01: ±0.018 would get 3
        // ticks instead of 7).
        let first_up = candidates
            .iter()
            .filter(|c| step_of(c) >= raw * (1.0 - 1e-12))
            .min_by(|a, b| step_of(a).total_cmp(&step_of(b)))
            .copied()
            .unwrap_or((1, e + 1, 0, 0));
        let miss = |c: &(i64, i32, i64, i64)| ((c.3 - c.2 + 1) - target as i64).abs();
        let (int_m, int_e, first, last) = candidates
            .iter()
            .filter(|c| c.3 > c.2 && miss(c) < miss(&first_up))
            .min_by(|a, b| {
                miss(a)
                    .cmp(&miss(b))
                    .then(step_of(b).total_cmp(&step_of(a)))
            })
            .copied()
            .unwrap_or(first_up);
        let step = int_m as f64 * 10f64.powi(int_e);
        let values: Vec<f64> = (first..=last).map(|i| i as f64 * step).collect();
        let biggest = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let scientific = biggest >= 1e5 || step < 1e-4;
        let decimals = if scientific {
            // Mantissa digits: from the biggest tick's exponent down to the step's last digit.
            (biggest.log10().floor() as i32 - int_e).max(0) as usize
        } else {
            (-int_e).max(0) as usize
        };
        Ticks {
            values,
            step,
            decimals,
            scientific,
        }
    }

    /// The label of tick value `v`: zero as `0`, otherwise the fewest digits that tell the
    /// ticks apart, trailing zeros dropped (`0.5`, `1`, `1.5`; `2.5e-5`).
    pub fn label(&self, v: f64) -> String {
        if v.abs() < 1e-6 * self.step {
            return "0".into();
        }
        if self.scientific {
            let s = format!("{:.*e}", self.decimals, v);
            let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
            return format!("{}e{exp}", trim_zeros(mantissa));
        }
        trim_zeros(&format!("{:.*}", self.decimals, v)).to_string()
    }

    /// Every label, in tick order.
    pub fn labels(&self) -> Vec<String> {
        self.values.iter().map(|&v| self.label(v)).collect()
    }
}

/// `"1.500"` → `"1.5"`, `"2.000"` → `"2"`; strings without a decimal point are kept.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// A linear f64 axis whose tick marks and grid lines are exactly its [`Ticks`] (plotters' own
/// key points accumulate rounding: `-5.551e-17`).
pub struct TickAxis {
    inner: RangedCoordf64,
    ticks: Vec<f64>,
}

impl TickAxis {
    /// The axis `[lo, hi]` with `ticks` as its key points.
    pub fn new(lo: f64, hi: f64, ticks: &Ticks) -> Self {
        Self {
            inner: (lo..hi).into(),
            ticks: ticks.values.clone(),
        }
    }
}

impl Ranged for TickAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }
    fn key_points<H: KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        self.ticks.clone()
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// The coordinate system of every x–y chart: f64 axes with [`Ticks`] as key points.
pub type Coords = Cartesian2d<TickAxis, TickAxis>;

/// What a chart frame shows.
pub struct Frame<'s> {
    /// x range (already padded).
    pub x: (f64, f64),
    /// y range (already padded).
    pub y: (f64, f64),
    /// x-axis title with unit.
    pub x_desc: &'s str,
    /// y-axis title with unit.
    pub y_desc: &'s str,
    /// Tick-label font size \[px\].
    pub label_font: u32,
    /// Axis-title font size \[px\].
    pub desc_font: u32,
    /// Margin around the chart \[px\].
    pub margin: u32,
    /// Ticks wanted per axis (about).
    pub ticks: (usize, usize),
    /// The least width of the y tick labels \[px\]: charts stacked one above the other give
    /// them all their widest, so that their x axes line up (0: this chart's own).
    pub y_label_min: u32,
}

/// A chart's legend: its lines and where it goes.
pub struct Legend<'s> {
    /// One label per entry, in drawing order.
    pub labels: &'s [String],
    /// Font size \[px\].
    pub font: u32,
}

/// The legend box's size \[px\] as plotters lays it out (text block + 30 px sample + 10 px
/// margins).
pub(crate) fn legend_size(legend: &Legend<'_>) -> Option<(i32, i32)> {
    if legend.labels.is_empty() {
        return None;
    }
    let style: TextStyle = (FAMILY, legend.font).into_font().into();
    let mut text = MultiLineText::<_, &str>::new((0, 0), &style);
    for l in legend.labels {
        text.push_line(l.as_str());
    }
    let (w, h) = text.estimate_dimension().ok()?;
    Some((w + 30 + 20, h + 20))
}

/// The four corners plotters can put a legend in, with the box's top-left corner relative to
/// the plotting area for a box of `size` in an area of `dim`.
pub(crate) fn corners(size: (i32, i32), dim: (u32, u32)) -> [(SeriesLabelPosition, (i32, i32)); 4] {
    let (w, h) = size;
    let (aw, ah) = (dim.0 as i32, dim.1 as i32);
    [
        (SeriesLabelPosition::UpperRight, (aw - w - 5, 5)),
        (SeriesLabelPosition::UpperLeft, (5, 5)),
        (SeriesLabelPosition::LowerRight, (aw - w - 5, ah - h - 5)),
        (SeriesLabelPosition::LowerLeft, (5, ah - h - 5)),
    ]
}

/// The width of the widest of `ticks`' labels in `style` on `area` \[px\].
pub fn label_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ticks: &Ticks,
    style: &TextStyle,
) -> u32 {
    ticks
        .labels()
        .iter()
        .map(|l| area.estimate_text_size(l, style).map_or(0, |s| s.0))
        .max()
        .unwrap_or(0)
}

/// Builds the chart on `area` with round ticks and draws its axes, choosing the legend's corner
/// so that the box covers no point of `curves` (each a polyline in data coordinates, sampled
/// along every segment) and, when every corner is taken, raising the top of the y range until
/// the upper corners are clear. Returns the chart and the legend position to draw with.
pub fn frame<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    f: &Frame<'_>,
    curves: &[Vec<(f64, f64)>],
    legend: Option<&Legend<'_>>,
) -> Result<(ChartContext<'a, DB, Coords>, SeriesLabelPosition), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let label_style: TextStyle = (FAMILY, f.label_font).into_font().into();
    let build = |y_hi: f64| -> Result<(ChartContext<'a, DB, Coords>, Ticks, Ticks), String> {
        let xt = Ticks::new(f.x.0, f.x.1, f.ticks.0);
        let yt = Ticks::new(f.y.0, y_hi, f.ticks.1);
        // The y label area holds the widest tick label, a gap and the rotated axis title.
        let widest = label_width(area, &yt, &label_style).max(f.y_label_min);
        let chart = ChartBuilder::on(area)
            .margin(f.margin)
            .x_label_area_size(f.label_font + f.desc_font + 18)
            .y_label_area_size(widest + f.desc_font + 22)
            .build_cartesian_2d(
                TickAxis::new(f.x.0, f.x.1, &xt),
                TickAxis::new(f.y.0, y_hi, &yt),
            )
            .map_err(e)?;
        Ok((chart, xt, yt))
    };
    let size = legend.and_then(legend_size);
    let free = |chart: &ChartContext<'a, DB, Coords>| -> Option<SeriesLabelPosition> {
        let Some((w, h)) = size else {
            return Some(SeriesLabelPosition::UpperRight);
        };
        let pa = chart.plotting_area();
        let (bx, by) = pa.get_base_pixel();
        let px: Vec<(i32, i32)> = curves
            .iter()
            .flat_map(|c| {
                let single = (c.len() == 1).then(|| c[0]);
                c.windows(2)
                    .flat_map(|s| {
                        (0..=16).map(move |k| {
                            let t = k as f64 / 16.0;
                            (
                                s[0].0 + t * (s[1].0 - s[0].0),
                                s[0].1 + t * (s[1].1 - s[0].1),
                            )
                        })
                    })
                    .chain(single)
                    .collect::<Vec<_>>()
            })
            .map(|p| {
                let q = chart.backend_coord(&p);
                (q.0 - bx, q.1 - by)
            })
            .collect();
        corners((w, h), pa.dim_in_pixel())
            .into_iter()
            .find(|&(_, (x, y))| {
                // 4 px of clearance: markers have a 3 px radius.
                !px.iter().any(|&(qx, qy)| {
                    qx >= x - 4 && qx <= x + w + 4 && qy >= y - 4 && qy <= y + h + 4
                })
            })
            .map(|c| c.0)
    };
    let (mut chart, mut xt, mut yt) = build(f.y.1)?;
    let mut spot = free(&chart);
    if spot.is_none() {
        if let Some((_, h)) = size {
            // Head-room: the top `h + 14` px of the plot above every point.
            let ah = chart.plotting_area().dim_in_pixel().1 as f64;
            let frac = ((h as f64 + 14.0) / ah).min(0.6);
            let span = f.y.1 - f.y.0;
            let y_hi = f.y.1 + span * frac / (1.0 - frac);
            (chart, xt, yt) = build(y_hi)?;
            spot = free(&chart);
        }
    }
    chart
        .configure_mesh()
        .x_desc(f.x_desc)
        .y_desc(f.y_desc)
        .label_style(label_style.clone())
        .axis_desc_style((FAMILY, f.desc_font).into_font())
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(225, 225, 225))
        .x_label_formatter(&|v| xt.label(*v))
        .y_label_formatter(&|v| yt.label(*v))
        .draw()
        .map_err(e)?;
    Ok((chart, spot.unwrap_or(SeriesLabelPosition::UpperRight)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_ticks_and_short_labels() {
        // A C_m axis around zero: the tick at zero is 0, not -5.551e-17.
        let t = Ticks::new(-0.0123, 0.0081, 6);
        assert_eq!(t.step, 0.005);
        assert_eq!(t.labels(), ["-0.01", "-0.005", "0", "0.005"]);
        assert!(t.values.contains(&0.0));
        let t = Ticks::new(0.0, 2.7, 6);
        assert_eq!(t.labels(), ["0", "0.5", "1", "1.5", "2", "2.5"]);
        let t = Ticks::new(-180.0, 180.0, 8);
        assert_eq!(t.step, 50.0);
        assert_eq!(t.labels()[0], "-150");
        let t = Ticks::new(0.0, 1.0, 4);
        assert_eq!(t.step, 0.25);
        assert_eq!(t.labels(), ["0", "0.25", "0.5", "0.75", "1"]);
        let t = Ticks::new(10.0, 110.0, 4);
        assert_eq!(t.step, 25.0);
        assert_eq!(t.labels(), ["25", "50", "75", "100"]);
        // Large and tiny numbers in scientific notation, still distinct and short.
        let t = Ticks::new(0.0, 3e8, 6);
        assert_eq!(
            t.labels(),
            ["0", "5e7", "1e8", "1.5e8", "2e8", "2.5e8", "3e8"]
        );
        let t = Ticks::new(1e-6, 5e-6, 4);
        assert_eq!(t.labels(), ["1e-6", "2e-6", "3e-6", "4e-6", "5e-6"]);
        // Issue 32 item 11: a C_L panel reaching ±0.018 gets 7 ticks, not 3 (0.01 apart).
        let t = Ticks::new(-0.018, 0.018, 7);
        assert_eq!(t.step, 0.005);
        assert_eq!(t.values.len(), 7);
        // Never fewer than half the ticks asked for, nor more than twice, on any span.
        for k in 0..400 {
            let hi = 10f64.powf(-4.0 + k as f64 / 50.0);
            for target in [5, 7, 8, 10] {
                let n = Ticks::new(-0.3 * hi, hi, target).values.len();
                assert!(n * 2 >= target && n <= 2 * target, "{hi} {target}: {n}");
            }
        }
        // Degenerate ranges still give ticks.
        assert!(Ticks::new(2.0, 2.0, 5).values.len() >= 2);
        assert!(Ticks::new(f64::NAN, 1.0, 5).values.len() >= 2);
        // Every label distinct, none with a trailing zero or an e-17.
        for (lo, hi) in [
            (-1e-3, 7e-3),
            (2.3, 2.4),
            (-0.6, 0.6),
            (0.0, 1.0e4),
            (19.1, 19.6),
        ] {
            let l = Ticks::new(lo, hi, 6).labels();
            let mut d = l.clone();
            d.dedup();
            assert_eq!(d.len(), l.len(), "{l:?}");
            for s in &l {
                assert!(!s.contains("e-17") && !s.contains("e-16"), "{s}");
                let mantissa = s.split('e').next().unwrap();
                assert!(!(mantissa.contains('.') && mantissa.ends_with('0')), "{s}");
            }
        }
    }
}
