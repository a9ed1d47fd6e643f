//! Shadowing: which part of each panel the free stream reaches, per attitude.
//!
//! A [`ShadowMethod`] returns, for one flow direction, each panel's lit fraction `f_i ∈ \[0, 1\]`
//! and the centroid of its lit part (the moment arm), docs/physics.md §3–3.1. The panel laws still
//! apply their own back-face rule (hyperthermal models load nothing at `γ ≤ 0`), so a method
//! only says what upstream geometry hides from forward-facing panels.
//!
//! | `--shadow` | method | lit fraction | cost per attitude |
//! |---|---|---|---|
//! | `none` | back-face rule only | 1 | — |
//! | `panel` | thesis centroid-in-projected-triangle test ([`panel`]) | 0 or 1 | O(N) with a 2-D grid (O(N²) brute force) |
//! | `raycast` | `K` stratified rays per panel on a parry3d BVH ([`raycast`]) | k/K | O(K N log N) |
//! | `map` | orthographic shadow map, GPU or CPU twin ([`shadow_map`]) | visible/covered pixels | O(N + pixels) |

pub mod panel;
pub mod raycast;
pub mod shadow_map;
pub mod view;

use crate::error::{Error, Result};
use crate::mesh::Panels;
use glam::DVec3;
use std::str::FromStr;

/// The lit part of one panel at one attitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LitPanel {
    /// Lit fraction of the panel's area, 0..=1.
    pub fraction: f64,
    /// Centroid of the lit part \[m\], body frame (the panel centroid when fully lit).
    pub centroid: DVec3,
}

/// Per-attitude shadow computation. Implementations are built once per mesh (acceleration
/// structures included) and queried for every attitude, possibly from several threads.
pub trait ShadowMethod: Send + Sync {
    /// The `--shadow` name.
    fn name(&self) -> &'static str;

    /// Lit fraction and lit centroid of every panel for gas direction `flow_dir_body` (unit,
    /// body frame). `None` means every panel is fully lit (only the back-face rule applies),
    /// which lets the integrator skip the per-panel array.
    fn lit(&self, panels: &Panels, flow_dir_body: DVec3) -> Result<Option<Vec<LitPanel>>>;

    /// [`ShadowMethod::lit`] for several gas directions (attitudes in parallel by default; a
    /// device method answers the batch at once).
    fn lit_many(&self, panels: &Panels, flow_dirs: &[DVec3]) -> Result<Vec<Option<Vec<LitPanel>>>> {
        use rayon::prelude::*;
        flow_dirs.par_iter().map(|&u| self.lit(panels, u)).collect()
    }
}

/// `--shadow none`: no geometric shadowing, only each model's own back-face rule. Exact for
/// convex bodies; over-counts the load on non-convex ones.
#[derive(Clone, Copy, Debug, Default)]
pub struct BackFaceOnly;

impl ShadowMethod for BackFaceOnly {
    fn name(&self) -> &'static str {
        "none"
    }
    fn lit(&self, _panels: &Panels, _flow_dir_body: DVec3) -> Result<Option<Vec<LitPanel>>> {
        Ok(None)
    }
}

/// The `--shadow` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShadowKind {
    /// Back-face rule only.
    None,
    /// The thesis's binary panel test, as ADBSat applies it.
    Panel,
    /// The binary panel test without ADBSat's 90.0001° split and centroid tolerances.
    PanelStrict,
    /// BVH ray casting.
    Raycast,
    /// Orthographic shadow map.
    Map,
}

/// Options of the shadow methods.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct ShadowOptions {
    /// Rays per forward-facing panel (`raycast`), a perfect square; `None`:
    /// [`raycast::default_samples`].
    pub samples: Option<usize>,
    /// Shadow-map resolution (`map`); `None` is adaptive.
    pub map_res: Option<u32>,
    /// The mesh file's unit \[m\] (its `--scale`; `None`: 1 m), which scales the `panel`
    /// test's tolerances as ADBSat's are in file units ([`panel::PanelTest::file_unit`]). Set by
    /// the jobs from the mesh's load options ([`ShadowOptions::for_mesh`]); not an input of its own.
    #[serde(skip)]
    pub file_unit: Option<f64>,
}

impl ShadowOptions {
    /// These options for a mesh read with `load` (its scale is the file unit).
    pub fn for_mesh(self, load: &crate::mesh::LoadOptions) -> Self {
        Self {
            file_unit: Some(load.scale),
            ..self
        }
    }
}

/// Opens a [`crate::rays::RayDevice`] on a BVH (the GPU's, for `--backend gpu`).
pub type RayDeviceFactory<'a> =
    Box<dyn Fn(std::sync::Arc<crate::bvh::Bvh>) -> Result<Box<dyn crate::rays::RayDevice>> + 'a>;

/// Where the shadow methods run when not on the CPU reference paths.
#[derive(Default)]
pub struct Accel<'a> {
    /// The shadow map's rasteriser (default: the CPU twin).
    pub raster: Option<Box<dyn shadow_map::Rasteriser>>,
    /// The ray engine for `raycast` (default: parry3d on the CPU).
    pub rays: Option<RayDeviceFactory<'a>>,
}

impl ShadowKind {
    /// Builds the method for a mesh's panels. The map uses `accel.raster` (the GPU when given,
    /// else the CPU twin); `raycast` uses `accel.rays` (the GPU BVH when given, else parry3d).
    ///
    /// A mesh with stacks of exact copies ([`crate::bvh::Coincident`]) gets the method of its
    /// distinct faces, each copy taking its first's lit part ([`Stacked`]): the panel tests
    /// compare every candidate with every shadower in a grid cell, so a stack of `k` copies
    /// would cost `k²` there, and a shadow map would split a stack's pixels among its copies.
    pub fn build(
        self,
        panels: &Panels,
        opts: &ShadowOptions,
        accel: Accel<'_>,
    ) -> Result<Box<dyn ShadowMethod>> {
        if self == ShadowKind::None {
            return Ok(Box::new(BackFaceOnly));
        }
        let co = crate::bvh::Coincident::of(panels);
        if co.unique.len() == panels.panels.len() {
            return self.build_distinct(panels, &co, opts, accel);
        }
        let distinct = Stacked::gather(panels, &co.unique);
        let slot = co.slots();
        let inner = self.build_distinct(&distinct, &co.distinct(&slot), opts, accel)?;
        Ok(Box::new(Stacked {
            inner,
            unique: co.unique,
            slot,
        }))
    }

    /// [`ShadowKind::build`] for panels with no stacked copies (`co` their coincidences).
    fn build_distinct(
        self,
        panels: &Panels,
        co: &crate::bvh::Coincident,
        opts: &ShadowOptions,
        accel: Accel<'_>,
    ) -> Result<Box<dyn ShadowMethod>> {
        let samples = || {
            opts.samples
                .unwrap_or_else(|| raycast::default_samples(panels.panels.len()))
        };
        Ok(match self {
            ShadowKind::None => Box::new(BackFaceOnly),
            ShadowKind::Panel => {
                Box::new(panel::PanelTest::ADBSAT.in_file_units(opts.file_unit.unwrap_or(1.0)))
            }
            ShadowKind::PanelStrict => Box::new(panel::PanelTest::STRICT),
            ShadowKind::Raycast => match accel.rays {
                Some(open) => {
                    let bvh = crate::bvh::Bvh::build(panels, co)?;
                    Box::new(raycast::DeviceRayCast::new(
                        panels,
                        samples(),
                        open(std::sync::Arc::new(bvh))?,
                    )?)
                }
                None => Box::new(raycast::RayCastShadow::with_coincident(
                    panels,
                    samples(),
                    co,
                )?),
            },
            ShadowKind::Map => Box::new(shadow_map::ShadowMap::new(
                accel
                    .raster
                    .unwrap_or_else(|| Box::new(shadow_map::CpuRaster)),
                opts.map_res,
            )?),
        })
    }
}

/// A shadow method run on a mesh's distinct faces, for a mesh with stacks of exact copies: each
/// copy is the same triangle as its first, so it takes the first's lit fraction and centroid
/// (what the panel tests and ray casting give it on the whole mesh, since a copy decides and
/// blocks exactly what its first does), and the method's work does not grow with the stacks.
pub struct Stacked {
    inner: Box<dyn ShadowMethod>,
    /// The distinct panels ([`crate::bvh::Coincident::unique`]).
    unique: Vec<u32>,
    /// Per panel, its first's index among the distinct panels.
    slot: Vec<u32>,
}

impl Stacked {
    fn gather(panels: &Panels, ids: &[u32]) -> Panels {
        Panels {
            panels: ids.iter().map(|&i| panels.panels[i as usize]).collect(),
            corners: ids.iter().map(|&i| panels.corners[i as usize]).collect(),
        }
    }

    fn expand(&self, lit: Option<Vec<LitPanel>>) -> Option<Vec<LitPanel>> {
        lit.map(|l| self.slot.iter().map(|&k| l[k as usize]).collect())
    }

    fn distinct(&self, panels: &Panels) -> Result<Panels> {
        if panels.panels.len() != self.slot.len() {
            return Err(Error::Output(format!(
                "shadow method built for {} panels asked about {}",
                self.slot.len(),
                panels.panels.len()
            )));
        }
        Ok(Self::gather(panels, &self.unique))
    }
}

impl ShadowMethod for Stacked {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn lit(&self, panels: &Panels, flow_dir_body: DVec3) -> Result<Option<Vec<LitPanel>>> {
        let d = self.distinct(panels)?;
        Ok(self.expand(self.inner.lit(&d, flow_dir_body)?))
    }
    fn lit_many(&self, panels: &Panels, flow_dirs: &[DVec3]) -> Result<Vec<Option<Vec<LitPanel>>>> {
        let d = self.distinct(panels)?;
        Ok(self
            .inner
            .lit_many(&d, flow_dirs)?
            .into_iter()
            .map(|l| self.expand(l))
            .collect())
    }
}

impl ShadowKind {
    /// Its name, as the built method reports it ([`ShadowMethod::name`]) and records name it.
    pub fn name(self) -> &'static str {
        match self {
            ShadowKind::None => "none",
            ShadowKind::Panel => "panel",
            ShadowKind::PanelStrict => "panel-strict",
            ShadowKind::Raycast => "raycast",
            ShadowKind::Map => "map",
        }
    }
}

impl FromStr for ShadowKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "none" => Ok(ShadowKind::None),
            "panel" => Ok(ShadowKind::Panel),
            "panel-strict" => Ok(ShadowKind::PanelStrict),
            "raycast" => Ok(ShadowKind::Raycast),
            "map" => Ok(ShadowKind::Map),
            _ => Err(Error::parameter(
                "shadow",
                s,
                "none, panel, panel-strict, raycast or map",
            )),
        }
    }
}
