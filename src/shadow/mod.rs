//! Shadowing: which part of each panel the free stream reaches, per attitude.
//!
//! A [`ShadowMethod`] returns, for one flow direction, each panel's lit fraction `f_i ∈ [0, 1]`
//! and the centroid of its lit part (the moment arm), REFERENCE.md §3–3.1. The panel laws still
//! apply their own back-face rule (hyperthermal models load nothing at `γ ≤ 0`), so the method
//! only has to say what upstream geometry hides.

use crate::error::Result;
use crate::mesh::Panels;
use glam::DVec3;
use std::str::FromStr;

/// The lit part of one panel at one attitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LitPanel {
    /// Lit fraction of the panel's area, 0..=1.
    pub fraction: f64,
    /// Centroid of the lit part [m], body frame (the panel centroid when fully lit).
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
}

impl ShadowKind {
    /// Builds the method for a mesh's panels.
    pub fn build(self, _panels: &Panels) -> Result<Box<dyn ShadowMethod>> {
        match self {
            ShadowKind::None => Ok(Box::new(BackFaceOnly)),
        }
    }
}

impl FromStr for ShadowKind {
    type Err = crate::error::Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "none" => Ok(ShadowKind::None),
            _ => Err(crate::error::Error::parameter(
                "--shadow",
                s,
                "none (the only method so far)",
            )),
        }
    }
}
