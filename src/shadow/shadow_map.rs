//! `--shadow map`: an orthographic shadow map along the flow, rasterised by
//! `shaders/shadow_map.wgsl` on the GPU or by its CPU twin [`crate::kernels::shadow_map`]
//! (coverage rule and depth quantisation documented there).
//!
//! Per forward-facing panel: lit fraction = visible pixels / covered pixels of that same
//! triangle (so an unoccluded panel is exactly 1, whatever the resolution), lit centroid = mean
//! of the visible pixel centres, back-projected on the panel's plane. Panels smaller than a pixel
//! (no pixel centre inside) are lit when their centroid's depth wins the pixel it falls in.
//! Resolution: the map is rectangular, fitted to the projected mesh; `--map-res` sets the pixels
//! along its longer side, by default such that the median forward-facing panel covers about
//! [`PIXELS_PER_MEDIAN_PANEL`] pixels, and at least [`MIN_DEFAULT_RES`] (… 4096).

use super::view::View;
use super::{LitPanel, ShadowMethod};
use crate::error::{Error, Result};
use crate::kernels::shadow_map::shadow_map;
use crate::layout::{MapCounts, MapTri};
use crate::mesh::Panels;
use glam::DVec3;

/// Default resolution target: pixels covered by the median forward-facing panel. Four keeps
/// 100k-triangle meshes within the ≤ 100 ms budget per attitude on two CPU cores, with lit-area
/// errors ≲ 1e-4 there (`fmfray bench-shadow`); coarse meshes get [`MIN_DEFAULT_RES`].
pub const PIXELS_PER_MEDIAN_PANEL: f64 = 4.0;

/// Fewest pixels along the map's longer side at the default resolution: coarse meshes (a few
/// hundred large panels, as satellite CAD often is) then still resolve shadow edges to a
/// projected lit-area error ≤ 1e-3 (≲ 4e-4 on the shipped meshes and 2e-4 on two offset 16 × 16
/// plates; tests/shadow_agreement.rs), for 2 MB of map.
pub const MIN_DEFAULT_RES: u32 = 512;

/// Largest map side \[px\] (two 4-byte buffers of res² pixels must fit one storage binding).
pub const MAX_RES: u32 = 4096;

/// A rasteriser for the map: the CPU twin, or the GPU kernel.
pub trait Rasteriser: Send + Sync {
    /// Runs the three passes; returns per-triangle counts.
    fn rasterise(&self, tris: &[MapTri], res: [u32; 2]) -> Result<Vec<MapCounts>>;
    /// A name for messages.
    fn name(&self) -> String;
}

/// The CPU twin rasteriser.
pub struct CpuRaster;

impl Rasteriser for CpuRaster {
    fn rasterise(&self, tris: &[MapTri], res: [u32; 2]) -> Result<Vec<MapCounts>> {
        let n = (res[0] as usize) * (res[1] as usize);
        let (mut depth, mut id) = (vec![0u32; n], vec![0u32; n]);
        let mut counts = vec![MapCounts::default(); tris.len()];
        shadow_map(tris, res, &mut depth, &mut id, &mut counts);
        Ok(counts)
    }
    fn name(&self) -> String {
        "cpu twin".into()
    }
}

/// The shadow-map method.
pub struct ShadowMap {
    raster: Box<dyn Rasteriser>,
    res: Option<u32>,
}

/// A map prepared for one attitude: triangles in pixel space and the view mapping.
pub struct MapSetup {
    /// Triangles in pixel space.
    pub tris: Vec<MapTri>,
    /// Resolution `[width, height]` \[px\].
    pub res: [u32; 2],
    view: View,
    origin: [f64; 2],
    pixel: f64,
}

impl ShadowMap {
    /// A map with the given rasteriser and resolution (`None`: adaptive).
    pub fn new(raster: Box<dyn Rasteriser>, res: Option<u32>) -> Result<Self> {
        if let Some(r) = res {
            if !(16..=MAX_RES).contains(&r) {
                return Err(Error::parameter(
                    "map_res",
                    r,
                    &format!("a resolution from 16 to {MAX_RES} pixels per side"),
                ));
            }
        }
        Ok(Self { raster, res })
    }

    /// Projects the mesh for gas direction `u`.
    pub fn setup(&self, panels: &Panels, u: DVec3) -> MapSetup {
        self.setup_view(panels, View::new(u))
    }

    /// Projects the mesh along `view.u` with the given in-plane axes (pixel x along `e1`, pixel
    /// y along `e2`); `fmfray render` picks axes with the mesh's up direction on screen.
    pub fn setup_view(&self, panels: &Panels, view: View) -> MapSetup {
        let u = view.u;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let (mut w_min, mut w_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut front_areas = Vec::new();
        for (p, c) in panels.panels.iter().zip(&panels.corners) {
            for v in c {
                let q = view.project(*v);
                for k in 0..2 {
                    lo[k] = lo[k].min(q[k]);
                    hi[k] = hi[k].max(q[k]);
                }
                let w = view.upstream(*v);
                w_min = w_min.min(w);
                w_max = w_max.max(w);
            }
            let g = -u.dot(p.normal);
            if g > 0.0 {
                front_areas.push(p.area * g);
            }
        }
        let ext = [(hi[0] - lo[0]).max(1e-12), (hi[1] - lo[1]).max(1e-12)];
        let long = ext[0].max(ext[1]);
        // Pixels along the longer side (plus one pixel of margin each side).
        let n_long = self.res.unwrap_or_else(|| {
            if front_areas.is_empty() {
                return MIN_DEFAULT_RES;
            }
            let mid = front_areas.len() / 2;
            let median = *front_areas
                .select_nth_unstable_by(mid, |a, b| a.total_cmp(b))
                .1;
            ((long / (median / PIXELS_PER_MEDIAN_PANEL).sqrt()).ceil() as u32 + 2)
                .clamp(MIN_DEFAULT_RES, MAX_RES)
        });
        let pixel = long / (n_long as f64 - 2.0);
        let res = [0, 1].map(|k| (((ext[k] / pixel).ceil() as u32) + 2).clamp(3, MAX_RES));
        let origin = [lo[0] - pixel, lo[1] - pixel];
        let w_range = (w_max - w_min).max(1e-12);
        let tris = panels
            .panels
            .iter()
            .zip(&panels.corners)
            .map(|(p, c)| {
                let px = c.map(|v| {
                    let q = view.project(v);
                    [
                        ((q[0] - origin[0]) / pixel) as f32,
                        ((q[1] - origin[1]) / pixel) as f32,
                    ]
                });
                let d = c.map(|v| ((w_max - view.upstream(v)) / w_range) as f32);
                let ccw = crate::kernels::shadow_map::edge(px[0], px[1], px[2]) >= 0.0;
                let (p1, p2, d1, d2) = if ccw {
                    (px[1], px[2], d[1], d[2])
                } else {
                    (px[2], px[1], d[2], d[1])
                };
                MapTri {
                    p0: px[0],
                    p1,
                    p2,
                    depth: [d[0], d1, d2],
                    front: u32::from(-u.dot(p.normal) > 0.0),
                    _pad: [0; 2],
                }
            })
            .collect();
        MapSetup {
            tris,
            res,
            view,
            origin,
            pixel,
        }
    }

    /// Lit panels from rasterised counts (shared by the CPU and GPU rasterisers).
    pub fn finish(panels: &Panels, s: &MapSetup, counts: &[MapCounts]) -> Vec<LitPanel> {
        let u = s.view.u;
        panels
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let full = LitPanel {
                    fraction: 1.0,
                    centroid: p.centroid,
                };
                if -u.dot(p.normal) <= 0.0 {
                    return full;
                }
                let c = &counts[i];
                if c.visible == c.total {
                    return full;
                }
                if c.visible == 0 {
                    return LitPanel {
                        fraction: 0.0,
                        centroid: p.centroid,
                    };
                }
                let sum = |v: [u32; 2]| v[0] as f64 + v[1] as f64 * 4_294_967_296.0;
                let n = c.visible as f64;
                let (mx, my) = (sum(c.sum_x) / n + 0.5, sum(c.sum_y) / n + 0.5);
                let q = DVec3::ZERO
                    + s.view.e1 * (s.origin[0] + mx * s.pixel)
                    + s.view.e2 * (s.origin[1] + my * s.pixel);
                // Back-project along u onto the panel's plane.
                let t = p.normal.dot(p.centroid - q) / p.normal.dot(u);
                LitPanel {
                    fraction: n / c.total as f64,
                    centroid: q + t * u,
                }
            })
            .collect()
    }

    /// The rasteriser's name.
    pub fn rasteriser(&self) -> String {
        self.raster.name()
    }
}

impl ShadowMethod for ShadowMap {
    fn name(&self) -> &'static str {
        "map"
    }

    fn lit(&self, panels: &Panels, u: DVec3) -> Result<Option<Vec<LitPanel>>> {
        let s = self.setup(panels, u);
        let counts = self.raster.rasterise(&s.tris, s.res)?;
        Ok(Some(Self::finish(panels, &s, &counts)))
    }
}
