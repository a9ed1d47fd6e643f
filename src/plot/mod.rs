//! Pictures of results, headless: coefficient curves (PNG or SVG, plotters) and pressure maps
//! (PNG, software-rendered with the shadow-map rasteriser's CPU twin). The font is bundled
//! (`assets/fonts/DejaVuSans.ttf`, Bitstream Vera licence), so no system font library is used.
//! Every picture is built in memory and returned as bytes, so files are written whole or not at
//! all.

pub mod axes;
pub mod charts;
pub mod render;

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// The bundled font.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The font family every picture uses.
pub const FAMILY: &str = "sans-serif";

/// Registers the bundled font with plotters once per process.
pub fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The bundled file is a valid TrueType font; a failure would show as missing text.
            let _ = plotters::style::register_font(FAMILY, style, FONT);
        }
    });
}

/// The colours of a chart's lines, in order: Okabe & Ito's (2008) palette for colour-blind
/// readers, less its yellow (unreadable on white): blue, vermillion, bluish green, reddish
/// purple, orange, sky blue, black; then again.
pub const SERIES_COLOURS: [(u8, u8, u8); 7] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
];

/// The colour of a chart's `k`-th line ([`SERIES_COLOURS`]).
pub fn series_colour(k: usize) -> RGBAColor {
    let (r, g, b) = SERIES_COLOURS[k % SERIES_COLOURS.len()];
    RGBColor(r, g, b).to_rgba()
}

/// An image file type, from the output path's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// Portable Network Graphics (8-bit RGB).
    Png,
    /// Scalable Vector Graphics.
    Svg,
}

impl ImageFormat {
    /// The format of `path` (`.png` or `.svg`), naming `option` in the error.
    pub fn of(path: &Path, option: &str, allowed: &[ImageFormat]) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let f = match ext.as_deref() {
            Some("png") => ImageFormat::Png,
            Some("svg") => ImageFormat::Svg,
            _ => ImageFormat::Svg,
        };
        if ext.as_deref().is_some_and(|e| e == "png" || e == "svg") && allowed.contains(&f) {
            Ok(f)
        } else {
            let names: Vec<&str> = allowed
                .iter()
                .map(|f| match f {
                    ImageFormat::Png => ".png",
                    ImageFormat::Svg => ".svg",
                })
                .collect();
            Err(Error::parameter(
                option,
                path.display(),
                &format!("a file ending in {}", names.join(" or ")),
            ))
        }
    }
}

/// Encodes 8-bit RGB pixels (row-major, top row first) as PNG.
pub fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_filter(png::FilterType::Paeth);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut w = enc
            .write_header()
            .map_err(|e| Error::Output(format!("encoding PNG: {e}")))?;
        w.write_image_data(rgb)
            .map_err(|e| Error::Output(format!("encoding PNG: {e}")))?;
    }
    Ok(out)
}

/// Something plotters can draw on any backend (a chart, a stability map).
pub trait Drawing {
    /// Draws on `root`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String>;
}

/// Draws `drawing` on a `width × height` canvas and returns the file's bytes.
pub fn draw_image(
    format: ImageFormat,
    width: u32,
    height: u32,
    drawing: &impl Drawing,
) -> Result<Vec<u8>> {
    ensure_font();
    match format {
        ImageFormat::Png => {
            let mut buf = vec![255u8; (width * height * 3) as usize];
            {
                let root =
                    BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
                drawing
                    .draw(&root)
                    .map_err(|e| Error::Output(format!("drawing: {e}")))?;
                root.present()
                    .map_err(|e| Error::Output(format!("drawing: {e}")))?;
            }
            encode_png(&buf, width, height)
        }
        ImageFormat::Svg => {
            let mut s = String::new();
            {
                let root = SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
                drawing
                    .draw(&root)
                    .map_err(|e| Error::Output(format!("drawing: {e}")))?;
                root.present()
                    .map_err(|e| Error::Output(format!("drawing: {e}")))?;
            }
            Ok(s.into_bytes())
        }
    }
}

/// Draws a chart's legend in the house style: translucent white box, thin border.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_size: u32,
) -> std::result::Result<(), String> {
    chart
        .configure_series_labels()
        .label_font((FAMILY, font_size).into_font())
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .position(position)
        .draw()
        .map_err(|e| e.to_string())
}

/// One database row as the plot needs it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotRow {
    /// The value along the x axis (the `--x` column).
    pub x: f64,
    /// The values of the other dimension columns ([`PlotData::keys`]): a curve per distinct key.
    pub key: Vec<f64>,
    /// `[C_D, C_L, C_S, C_m]`.
    pub values: [f64; 4],
    /// 1-σ errors of the same (TPMC databases), if present.
    pub errors: Option<[f64; 4]>,
}

/// A database ready to plot: curves over one dimension column, one per combination of the others.
#[derive(Clone, Debug)]
pub struct PlotData {
    /// The x column (`alpha_deg`, `beta_deg`, `altitude_km` or a hinge's `NAME_deg`).
    pub x: String,
    /// The other dimension columns, in file order.
    pub keys: Vec<String>,
    /// The rows (at least one).
    pub rows: Vec<PlotRow>,
}

/// The four plotted quantities: column, axis label.
pub const QUANTITIES: [(&str, &str); 4] = [
    ("cd", "C_D [–]"),
    ("cl", "C_L [–]"),
    ("cs", "C_S [–]"),
    ("cmy", "C_m (pitch) [–]"),
];

/// Whether a database column is a dimension (a plot can run along it): `alpha_deg`,
/// `beta_deg`, `altitude_km` and the hinges' `NAME_deg`.
pub fn is_dimension(column: &str) -> bool {
    column == "altitude_km" || column.ends_with("_deg")
}

/// A dimension column as a symbol and its unit: `alpha_deg` → (α, °).
fn symbol(column: &str) -> (String, &'static str) {
    match column {
        "alpha_deg" => ("α".into(), "deg"),
        "beta_deg" => ("β".into(), "deg"),
        "altitude_km" => ("h".into(), "km"),
        c => (c.trim_end_matches("_deg").to_string(), "deg"),
    }
}

impl PlotData {
    /// The x-axis label, e.g. `α [deg]`, `altitude [km]`.
    pub fn x_label(&self) -> String {
        match self.x.as_str() {
            "altitude_km" => "altitude [km]".into(),
            c => {
                let (s, u) = symbol(c);
                format!("{s} [{u}]")
            }
        }
    }

    /// The distinct keys, sorted, with their legend labels: the key columns whose values vary
    /// (`β = 5°, flap = 10°`), or the first key column when none does (`β = 0°`).
    pub fn curves(&self) -> Vec<(Vec<f64>, String)> {
        let mut keys: Vec<Vec<f64>> = self.rows.iter().map(|r| r.key.clone()).collect();
        keys.sort_by(|a, b| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        keys.dedup();
        let varies: Vec<bool> = (0..self.keys.len())
            .map(|k| keys.iter().any(|v| v[k] != keys[0][k]))
            .collect();
        let shown: Vec<usize> = match (0..self.keys.len()).filter(|&k| varies[k]).collect() {
            v if Vec::is_empty(&v) => (0..self.keys.len().min(1)).collect(),
            v => v,
        };
        keys.into_iter()
            .map(|v| {
                let label = shown
                    .iter()
                    .map(|&k| {
                        let (s, u) = symbol(&self.keys[k]);
                        let u = if u == "deg" {
                            "°".to_string()
                        } else {
                            format!(" {u}")
                        };
                        format!("{s} = {}{u}", v[k])
                    })
                    .collect::<Vec<_>>()
                    .join(", ");
                (v, label)
            })
            .collect()
    }
}

/// Reads a database CSV written by `sweep`, `tpmc` or `srp` ([`parse_database`] of the file).
pub fn read_database(path: &Path, x: &str) -> Result<PlotData> {
    let text = crate::input::read_text(path, "database CSV", 4 << 30)?;
    parse_database(&text, &path.display().to_string(), x)
}

/// Parses a database CSV (columns found by name; `*_err` columns give error bars) for a plot
/// along the dimension column `x` (`alpha_deg`, `beta_deg`, `altitude_km`, `NAME_deg`); the
/// other dimension columns key the curves. `source` names the text in errors.
pub fn parse_database(text: &str, source: &str, x: &str) -> Result<PlotData> {
    let db = crate::input::DatabaseText::parse(text, source)?;
    db.column("alpha_deg")?;
    db.column("beta_deg")?;
    let dims: Vec<&str> = db
        .header
        .iter()
        .copied()
        .filter(|h| is_dimension(h))
        .collect();
    let ix = db.find(x).filter(|_| is_dimension(x)).ok_or_else(|| {
        Error::parameter(
            "x",
            x,
            &format!("a dimension column of {source}: {}", dims.join(", ")),
        )
    })?;
    let keys: Vec<String> = dims
        .iter()
        .filter(|d| **d != x)
        .map(|d| d.to_string())
        .collect();
    let ik: Vec<usize> = keys.iter().map(|k| db.column(k)).collect::<Result<_>>()?;
    let iv = QUANTITIES
        .iter()
        .map(|(c, _)| db.column(c))
        .collect::<Result<Vec<_>>>()?;
    let ie: Option<Vec<usize>> = QUANTITIES
        .iter()
        .map(|(c, _)| db.find(&format!("{c}_err")))
        .collect();
    let mut rows = Vec::new();
    for r in 0..db.rows.len() {
        let num = |i: usize| db.number(r, i);
        let values = [num(iv[0])?, num(iv[1])?, num(iv[2])?, num(iv[3])?];
        let errors = match &ie {
            Some(e) => Some([num(e[0])?, num(e[1])?, num(e[2])?, num(e[3])?]),
            None => None,
        };
        rows.push(PlotRow {
            x: num(ix)?,
            key: ik.iter().map(|&i| num(i)).collect::<Result<_>>()?,
            values,
            errors,
        });
    }
    if rows.is_empty() {
        return Err(db.error(2, "no data rows"));
    }
    Ok(PlotData {
        x: x.to_string(),
        keys,
        rows,
    })
}

/// Draws `drawing` at `size` and writes it to `path` whole or not at all, as PNG or SVG by the
/// path's extension (`option` names the flag in the error for any other).
pub fn write_image(
    path: &Path,
    option: &str,
    drawing: &impl Drawing,
    (width, height): (u32, u32),
) -> Result<()> {
    let format = ImageFormat::of(path, option, &[ImageFormat::Png, ImageFormat::Svg])?;
    crate::output::write_atomic(path, &draw_image(format, width, height, drawing)?)
}

/// The database plot: C_D, C_L, C_S and C_m over one dimension (α unless told), one curve per
/// combination of the others (β, hinge angles, altitude), 2 × 2 panels with labelled axes and a
/// legend; error bars where the rows have errors.
pub struct DatabasePlot<'a> {
    /// The data (at least one row).
    pub data: &'a PlotData,
    /// Title above the panels.
    pub title: &'a str,
}

impl Drawing for DatabasePlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        draw_database(root, self.data, self.title)
    }
}

fn draw_database<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &PlotData,
    title: &str,
) -> std::result::Result<(), String> {
    let rows = &data.rows;
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, (FAMILY, 22).into_font()).map_err(e)?;
    let (keys, labels): (Vec<Vec<f64>>, Vec<String>) = data.curves().into_iter().unzip();
    let x_desc = data.x_label();
    let (amin, amax) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.x), b.max(r.x))
        });
    let (amin, amax) = if amax > amin {
        (amin, amax)
    } else {
        (amin - 1.0, amax + 1.0)
    };
    for (q, area) in root.split_evenly((2, 2)).iter().enumerate() {
        let (lo, hi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                let err = r.errors.map_or(0.0, |x| x[q]);
                (a.min(r.values[q] - err), b.max(r.values[q] + err))
            });
        let pad = ((hi - lo) * 0.06)
            .max(1e-3 * hi.abs().max(lo.abs()))
            .max(1e-6);
        let curves: Vec<Vec<(f64, f64, f64)>> = keys
            .iter()
            .map(|key| {
                let mut pts: Vec<(f64, f64, f64)> = rows
                    .iter()
                    .filter(|r| &r.key == key)
                    .map(|r| (r.x, r.values[q], r.errors.map_or(0.0, |x| x[q])))
                    .collect();
                pts.sort_by(|x, y| x.0.total_cmp(&y.0));
                pts
            })
            .collect();
        // The legend keeps clear of the curves and of the error bars' ends.
        let mut avoid: Vec<Vec<(f64, f64)>> = curves
            .iter()
            .map(|c| c.iter().map(|p| (p.0, p.1)).collect())
            .collect();
        for c in &curves {
            avoid.extend(
                c.iter()
                    .filter(|p| p.2 > 0.0)
                    .map(|p| vec![(p.0, p.1 - p.2), (p.0, p.1 + p.2)]),
            );
        }
        let (mut chart, spot) = axes::frame(
            area,
            &axes::Frame {
                x: (amin, amax),
                y: (lo - pad, hi + pad),
                x_desc: &x_desc,
                y_desc: QUANTITIES[q].1,
                label_font: 14,
                desc_font: 16,
                margin: 12,
                ticks: (6, 7),
                y_label_min: 0,
            },
            &avoid,
            Some(&axes::Legend {
                labels: &labels,
                font: 13,
            }),
        )?;
        for (k, pts) in curves.iter().enumerate() {
            let color = series_colour(k);
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.0, p.1)),
                    color.stroke_width(2),
                ))
                .map_err(e)?
                .label(labels[k].clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series(
                    pts.iter()
                        .map(|p| Circle::new((p.0, p.1), 3, color.filled())),
                )
                .map_err(e)?;
            if pts.iter().any(|p| p.2 > 0.0) {
                chart
                    .draw_series(
                        pts.iter().map(|p| {
                            PathElement::new(vec![(p.0, p.1 - p.2), (p.0, p.1 + p.2)], color)
                        }),
                    )
                    .map_err(e)?;
            }
        }
        draw_legend(&mut chart, spot, 13)?;
    }
    Ok(())
}

/// Viridis colour map at `t` ∈ \[0, 1\] (9 control points of matplotlib's table, linear in between).
pub fn viridis(t: f64) -> [u8; 3] {
    const C: [[f64; 3]; 9] = [
        [68.0, 1.0, 84.0],
        [71.0, 44.0, 122.0],
        [59.0, 81.0, 139.0],
        [44.0, 113.0, 142.0],
        [33.0, 144.0, 141.0],
        [39.0, 173.0, 129.0],
        [92.0, 200.0, 99.0],
        [170.0, 220.0, 50.0],
        [253.0, 231.0, 37.0],
    ];
    let x = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 8.0;
    let i = (x.floor() as usize).min(7);
    let f = x - i as f64;
    [0, 1, 2].map(|k| (C[i][k] + f * (C[i + 1][k] - C[i][k])).round() as u8)
}
