//! `fmfray render`: an orthographic picture of the mesh with each panel coloured by a field and a
//! colour bar. Software-rendered with the shadow map's CPU rasteriser (the same coverage rule and
//! depth keys, `kernels::shadow_map::raster`) as a z-buffer, so it needs no GPU.

use super::{encode_png, ensure_font, viridis, FAMILY};
use crate::error::{Error, Result};
use crate::frames::mesh_to_body;
use crate::kernels::shadow_map::raster;
use crate::mesh::Panels;
use crate::shadow::shadow_map::{CpuRaster, ShadowMap};
use crate::shadow::view::View;
use glam::DVec3;
use plotters::prelude::*;

/// Where the picture is taken from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Unit vector from the body towards the viewer, body frame.
    pub to_viewer: DVec3,
    /// Unit vector that points up on the screen (orthogonal to `to_viewer`), body frame.
    pub up: DVec3,
}

impl Camera {
    /// A camera looking back at the body from `to_viewer` (body frame), with the mesh's up
    /// (`+z` mesh, `−z` body) on top of the screen, or the mesh's forward (`+x`) when looking
    /// along z.
    pub fn looking_from(to_viewer: DVec3) -> Self {
        let d = to_viewer.normalize();
        let up_mesh = mesh_to_body(DVec3::Z);
        let candidate = if d.dot(up_mesh).abs() > 0.99 {
            mesh_to_body(DVec3::X)
        } else {
            up_mesh
        };
        let up = (candidate - candidate.dot(d) * d).normalize();
        Self { to_viewer: d, up }
    }

    /// Parses a view ([`Viewpoint`]'s spelling) for the gas direction `flow_dir_body`.
    pub fn parse(text: &str, flow_dir_body: DVec3) -> Result<Self> {
        Ok(text.parse::<Viewpoint>()?.camera(flow_dir_body))
    }
}

/// Where a picture is taken from: from upstream, along a mesh axis, or from an azimuth and
/// elevation (mesh frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viewpoint {
    /// From upstream, looking along the gas direction.
    Flow,
    /// From a mesh axis: 0, 1, 2 for x, y, z, and its sign (`true`: +).
    Axis(usize, bool),
    /// From azimuth (from +x towards +y) and elevation (towards +z) \[deg\], mesh frame.
    AzEl(f64, f64),
}

impl Viewpoint {
    /// The camera for the gas direction `flow_dir_body` (unit, body frame).
    pub fn camera(self, flow_dir_body: DVec3) -> Camera {
        let mesh_dir = match self {
            Self::Flow => return Camera::looking_from(-flow_dir_body),
            Self::Axis(i, plus) => {
                let mut v = DVec3::ZERO;
                v[i] = if plus { 1.0 } else { -1.0 };
                v
            }
            Self::AzEl(az, el) => {
                let (az, el) = (az.to_radians(), el.to_radians());
                DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin())
            }
        };
        Camera::looking_from(mesh_to_body(mesh_dir))
    }
}

impl std::str::FromStr for Viewpoint {
    type Err = Error;
    /// `flow`, `+x`, `-x`, `+y`, `-y`, `+z`, `-z` (`x` is `+x`), or `AZ,EL` \[deg\].
    fn from_str(text: &str) -> Result<Self> {
        Ok(match text.trim() {
            "flow" => Self::Flow,
            "+x" | "x" => Self::Axis(0, true),
            "-x" => Self::Axis(0, false),
            "+y" | "y" => Self::Axis(1, true),
            "-y" => Self::Axis(1, false),
            "+z" | "z" => Self::Axis(2, true),
            "-z" => Self::Axis(2, false),
            t => {
                let v: Vec<f64> = t
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<std::result::Result<_, _>>()
                    .ok()
                    .filter(|v: &Vec<f64>| v.len() == 2 && v.iter().all(|x| x.is_finite()))
                    .ok_or_else(|| {
                        Error::parameter(
                            "view",
                            t,
                            "flow, +x, -x, +y, -y, +z, -z, or AZ,EL in degrees (mesh frame)",
                        )
                    })?;
                Self::AzEl(v[0], v[1])
            }
        })
    }
}

impl Viewpoint {
    /// Where the picture is seen from, in words: `along the flow`, `from +x`, `from azimuth
    /// 30°, elevation 20°` (mesh frame).
    pub fn seen(&self) -> String {
        match self {
            Self::Flow => "along the flow".into(),
            Self::AzEl(az, el) => format!("from azimuth {az}°, elevation {el}°"),
            axis => format!("from {axis}"),
        }
    }
}

impl std::fmt::Display for Viewpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Flow => write!(f, "flow"),
            Self::Axis(i, plus) => write!(
                f,
                "{}{}",
                if *plus { '+' } else { '-' },
                ["x", "y", "z"][*i]
            ),
            Self::AzEl(az, el) => write!(f, "{az},{el}"),
        }
    }
}

/// A rendered field.
pub struct Picture {
    /// PNG bytes.
    pub png: Vec<u8>,
    /// Image size `(width, height)` \[px\].
    pub size: (u32, u32),
}

/// Colour bar and title space around the mesh view \[px\]; the bottom strip holds the axis
/// triad.
const BAR_W: u32 = 150;
const TITLE_H: u32 = 50;
const BOTTOM: u32 = 110;
const PAD: u32 = 12;

/// How a picture is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Light shading: each panel's colour scaled by `AMBIENT + (1 − AMBIENT)|n·d|` (`d` towards
    /// the viewer, a head-light), all three channels by the same factor, so the hue of the colour
    /// bar is kept and only the brightness shows the shape.
    pub shade: bool,
    /// Panel edges: pixels where the panel changes are darkened by the same rule (×
    /// [`EDGE_DARKEN`]), so edges keep their panel's hue too.
    pub edges: bool,
    /// The gas direction (unit, body frame) for the triad's flow arrow; `None`: no arrow.
    pub flow_dir_body: Option<DVec3>,
}

impl Default for Style {
    fn default() -> Self {
        Self {
            shade: true,
            edges: false,
            flow_dir_body: None,
        }
    }
}

/// Brightness of a panel seen edge-on under [`Style::shade`].
pub const AMBIENT: f64 = 0.55;
/// Brightness factor of edge pixels under [`Style::edges`].
pub const EDGE_DARKEN: f64 = 0.6;

/// `c` with every channel scaled by `f` ∈ (0, 1]: the same hue, darker.
pub fn scaled(c: [u8; 3], f: f64) -> [u8; 3] {
    c.map(|x| (x as f64 * f).round() as u8)
}

/// Renders `values[i]` on panel `i` seen by `camera`, `size` pixels along the longer side of
/// the mesh's view, with `title` above (two lines at most: the second smaller), a colour bar labelled `label` on the right (round ticks,
/// `plot::axes::Ticks`) and an axis triad of the mesh frame (and the flow) below. `range` fixes
/// the colour-bar range (default: the values' min and max).
#[expect(clippy::too_many_arguments, reason = "one picture's inputs")]
pub fn render(
    panels: &Panels,
    values: &[f64],
    camera: &Camera,
    size: u32,
    title: &str,
    label: &str,
    range: Option<(f64, f64)>,
    style: &Style,
) -> Result<Picture> {
    if values.len() != panels.panels.len() {
        return Err(Error::Output(format!(
            "render: {} values for {} panels",
            values.len(),
            panels.panels.len()
        )));
    }
    let u = -camera.to_viewer;
    let view = View {
        u,
        e1: u.cross(camera.up),
        e2: camera.up,
    };
    let setup = ShadowMap::new(Box::new(CpuRaster), Some(size))?.setup_view(panels, view);
    let [rw, rh] = setup.res;
    // z-buffer: nearest key and its triangle.
    let mut zbuf = vec![u32::MAX; (rw * rh) as usize];
    let mut id = vec![u32::MAX; (rw * rh) as usize];
    // Exact copies of a face tie with it at every pixel and the first drawn keeps it, so only
    // the distinct faces are drawn: the same picture, and a stack of copies costs one.
    for &t in &crate::bvh::Coincident::of(panels).unique {
        raster(&setup.tris[t as usize], setup.res, |pix, _, _, key| {
            if key < zbuf[pix] {
                zbuf[pix] = key;
                id[pix] = t;
            }
        });
    }
    let (lo, hi) = range.unwrap_or_else(|| {
        values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            })
    });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (w, h) = (rw + 2 * PAD + BAR_W, rh.max(260) + TITLE_H + BOTTOM);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let top = TITLE_H + (h - TITLE_H - BOTTOM - rh) / 2;
    let brightness = |t: u32| {
        if style.shade {
            AMBIENT + (1.0 - AMBIENT) * panels.panels[t as usize].normal.dot(camera.to_viewer).abs()
        } else {
            1.0
        }
    };
    for iy in 0..rh {
        for ix in 0..rw {
            let t = id[(iy * rw + ix) as usize];
            if t == u32::MAX {
                continue;
            }
            let mut f = brightness(t);
            if style.edges {
                let other = |dx: i64, dy: i64| {
                    let (x, y) = (ix as i64 + dx, iy as i64 + dy);
                    x >= 0
                        && y >= 0
                        && x < rw as i64
                        && y < rh as i64
                        && id[(y as u32 * rw + x as u32) as usize] != t
                        && id[(y as u32 * rw + x as u32) as usize] != u32::MAX
                };
                if other(1, 0) || other(0, 1) {
                    f *= EDGE_DARKEN;
                }
            }
            let c = scaled(viridis((values[t as usize] - lo) / span), f);
            // Pixel y grows along `up`: the top image row is the largest y.
            let (px, py) = (PAD + ix, top + (rh - 1 - iy));
            let o = ((py * w + px) * 3) as usize;
            buf[o..o + 3].copy_from_slice(&c);
        }
    }
    // Colour bar: a gradient from lo (bottom) to hi (top).
    let (bx, by0, by1) = (rw + 2 * PAD + 25, TITLE_H + 10, h - BOTTOM - 10);
    for y in by0..by1 {
        let c = viridis((by1 - 1 - y) as f64 / (by1 - by0 - 1).max(1) as f64);
        for x in bx..bx + 24 {
            let o = ((y * w + x) * 3) as usize;
            buf[o..o + 3].copy_from_slice(&c);
        }
    }
    ensure_font();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| Error::Output(format!("drawing: {e}"));
        let font = (FAMILY, 18).into_font();
        // The title's first line large, a second (the flow, the shadows) smaller below it.
        let mut lines = title.lines();
        root.draw(&Text::new(
            lines.next().unwrap_or_default().to_string(),
            (10, 8),
            font.clone(),
        ))
        .map_err(err)?;
        let small = (FAMILY, 14).into_font();
        if let Some(second) = lines.next() {
            root.draw(&Text::new(second.to_string(), (10, 30), small.clone()))
                .map_err(err)?;
        }
        root.draw(&Text::new(
            label.to_string(),
            (bx as i32 - 5, (by0 as i32) - 22),
            small.clone(),
        ))
        .map_err(err)?;
        let ticks = super::axes::Ticks::new(lo, lo + span, 6);
        for &v in &ticks.values {
            let f = (v - lo) / span;
            let y = by1 as i32 - 1 - (f * (by1 - by0 - 1) as f64).round() as i32;
            root.draw(&PathElement::new(
                vec![(bx as i32 + 24, y), (bx as i32 + 30, y)],
                BLACK,
            ))
            .map_err(err)?;
            root.draw(&Text::new(
                ticks.label(v),
                (bx as i32 + 34, y - 7),
                small.clone(),
            ))
            .map_err(err)?;
        }
        // The triad: mesh x, y, z as seen on the screen, bottom left; the flow beside it.
        let len = 30.0;
        let cy = (h - 58) as i32;
        let draw_arrow = |origin: (i32, i32), d: DVec3, colour: RGBColor, name: &str| {
            let (sx, sy) = (d.dot(view.e1), d.dot(view.e2));
            let end = (
                origin.0 + (len * sx).round() as i32,
                origin.1 - (len * sy).round() as i32,
            );
            root.draw(&PathElement::new(vec![origin, end], colour.stroke_width(2)))?;
            root.draw(&Circle::new(end, 2, colour.filled()))?;
            // An axis along the line of sight shows as a dot: say whether it points out of
            // the screen or into it.
            let r = (sx * sx + sy * sy).sqrt();
            let text = if r < 0.2 {
                let toward = d.dot(camera.to_viewer) > 0.0;
                format!("{name} ({})", if toward { "out" } else { "in" })
            } else {
                name.to_string()
            };
            let (ux, uy) = if r < 0.2 {
                (1.0, 0.0)
            } else {
                (sx / r, sy / r)
            };
            let place = (
                end.0 + (9.0 * ux).round() as i32 - 4,
                end.1 - (9.0 * uy).round() as i32 - 7,
            );
            root.draw(&Text::new(
                text,
                place,
                (FAMILY, 13).into_font().color(&colour),
            ))
        };
        let caption = (FAMILY, 12).into_font().color(&BLACK.mix(0.6));
        let o = (PAD as i32 + 45, cy);
        for (name, d, colour) in [
            ("x", mesh_to_body(DVec3::X), RGBColor(200, 40, 40)),
            ("y", mesh_to_body(DVec3::Y), RGBColor(40, 150, 40)),
            ("z", mesh_to_body(DVec3::Z), RGBColor(40, 70, 200)),
        ] {
            draw_arrow(o, d, colour, name).map_err(err)?;
        }
        root.draw(&Text::new(
            "mesh axes".to_string(),
            (o.0 - 26, cy + 36),
            caption.clone(),
        ))
        .map_err(err)?;
        if let Some(f) = style.flow_dir_body {
            let o = (PAD as i32 + 150, cy);
            draw_arrow(o, f, RGBColor(0, 0, 0), "").map_err(err)?;
            root.draw(&Text::new(
                "gas flow".to_string(),
                (o.0 - 22, cy + 36),
                caption,
            ))
            .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(Picture {
        png: encode_png(&buf, w, h)?,
        size: (w, h),
    })
}
