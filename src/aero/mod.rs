//! Panel sums → force and moment coefficients (docs/physics.md §3).
//!
//! `C_F = (1/A_ref) Σ f_i A_i (−c_p n_i + c_τ t_i)` and
//! `C_M = (1/(A_ref L_ref)) Σ f_i A_i (r_i − r_ref) × (−c_p n_i + c_τ t_i)`, body frame, with
//! `r_i` the lit centroid. Wind-frame `C_D = −C_F·x_w`, `C_S = C_F·y_w`, `C_L = −C_F·z_w`.

use crate::frames::FlowAngles;
use crate::gsi::PanelLaw;
use crate::mesh::Panel;
use crate::shadow::LitPanel;

impl PanelSums {
    /// The f64 sums that a GPU kernel's f32 totals stand for.
    pub fn from_gpu(s: &crate::layout::GpuSums) -> Self {
        Self {
            force: DVec3::from_array(s.force.map(f64::from)),
            moment: DVec3::from_array(s.moment.map(f64::from)),
            projected_area: f64::from(s.projected_area),
        }
    }
}
use glam::DVec3;
use rayon::prelude::*;

/// Reference quantities of a coefficient set.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct Reference {
    /// Reference area `A_ref` \[m²\].
    pub area: f64,
    /// Reference length `L_ref` \[m\].
    pub length: f64,
    /// Moment reference point \[m\], body frame.
    pub point_body: [f64; 3],
}

impl Reference {
    /// Accepted reference lengths \[m\]: the mesh extents `mesh::load` accepts.
    pub const LENGTH_RANGE: (f64, f64) = (1e-9, 1e9);
    /// Accepted reference areas \[m²\]: the squares of [`Reference::LENGTH_RANGE`].
    pub const AREA_RANGE: (f64, f64) = (1e-18, 1e18);

    /// Checks a reference length given as `option`: inside [`Reference::LENGTH_RANGE`], where
    /// moment coefficients stay normal numbers (a length of 1e300 m leaves them denormal).
    pub fn check_length(option: &str, l: f64) -> crate::error::Result<f64> {
        Self::in_range(
            option,
            l,
            Self::LENGTH_RANGE,
            "a reference length from 1e-9 to 1e9 m",
        )
    }

    /// Checks a reference area given as `option`: inside [`Reference::AREA_RANGE`].
    pub fn check_area(option: &str, a: f64) -> crate::error::Result<f64> {
        Self::in_range(
            option,
            a,
            Self::AREA_RANGE,
            "a reference area from 1e-18 to 1e18 m²",
        )
    }

    fn in_range(
        option: &str,
        x: f64,
        (lo, hi): (f64, f64),
        expected: &str,
    ) -> crate::error::Result<f64> {
        if x.is_finite() && (lo..=hi).contains(&x) {
            Ok(x)
        } else {
            Err(crate::error::Error::parameter(option, x, expected))
        }
    }
}

/// Dimensional panel sums of one attitude, divided by the dynamic pressure.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PanelSums {
    /// `Σ f A (−c_p n + c_τ t)` \[m²\], body frame: the force over `q`.
    pub force: DVec3,
    /// `Σ f A (r − r_ref) × (−c_p n + c_τ t)` \[m³\], body frame: the moment over `q`.
    pub moment: DVec3,
    /// `Σ f A max(γ, 0)` \[m²\]: the lit area projected on the plane normal to the flow (the
    /// silhouette area for a convex body).
    pub projected_area: f64,
}

impl std::ops::Add for PanelSums {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            force: self.force + o.force,
            moment: self.moment + o.moment,
            projected_area: self.projected_area + o.projected_area,
        }
    }
}

/// The coefficients of one attitude.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Coefficients {
    /// Drag coefficient `C_D` (wind frame).
    pub cd: f64,
    /// Side-force coefficient `C_S` (wind frame, along `y_w`).
    pub cs: f64,
    /// Lift coefficient `C_L` (wind frame, along `−z_w`).
    pub cl: f64,
    /// Body-axis force coefficient `C_X`.
    pub cx: f64,
    /// Body-axis force coefficient `C_Y`.
    pub cy: f64,
    /// Body-axis force coefficient `C_Z`.
    pub cz: f64,
    /// Roll moment coefficient `C_l` (body x) about the reference point.
    pub cmx: f64,
    /// Pitch moment coefficient `C_m` (body y).
    pub cmy: f64,
    /// Yaw moment coefficient `C_n` (body z).
    pub cmz: f64,
    /// Projected lit area \[m²\].
    pub aproj_m2: f64,
}

/// Panels per work unit of the parallel sum. Partial sums are added in chunk order, so the
/// result does not depend on the thread count.
const CHUNK: usize = 8192;

/// A flat-plate law: the pressure and shear coefficients `(c_p, c_τ)` of one panel side at
/// incidence `γ = cos δ = −u·n` ∈ \[−1, 1\], over the reference pressure of the run (the gas's
/// `q` for the GSI laws, [`PanelLaw`]; the sunlight's `P = Φ/c` for radiation pressure,
/// [`crate::srp::Optical`]). Every sum, field and database of the panel method takes any law.
pub trait SurfaceLaw: Sync {
    /// `(c_p, c_τ)` at incidence `γ`: `c_p` into the wall along `−n`, `c_τ` along the flow's
    /// tangential direction.
    fn coefficients(&self, gamma: f64) -> (f64, f64);
}

impl SurfaceLaw for PanelLaw {
    #[inline]
    fn coefficients(&self, gamma: f64) -> (f64, f64) {
        PanelLaw::coefficients(self, gamma)
    }
}

/// Force per unit area over `q` on one panel: `−c_p n + c_τ t`, with `γ = −u·n` and
/// `t = (u − (u·n)n)/‖…‖` (0 at normal incidence). Returns `(γ, −c_p n + c_τ t)`.
#[inline]
pub fn panel_traction<L: SurfaceLaw>(normal: DVec3, flow_dir_body: DVec3, law: &L) -> (f64, DVec3) {
    let gamma = -flow_dir_body.dot(normal);
    let t_raw = flow_dir_body + gamma * normal;
    let s_delta = t_raw.length();
    let t = if s_delta > 1e-12 {
        t_raw / s_delta
    } else {
        DVec3::ZERO
    };
    let (cp, ct) = law.coefficients(gamma.clamp(-1.0, 1.0));
    (gamma, -cp * normal + ct * t)
}

/// Sums forces and moments over panels for gas direction `flow_dir_body`; `laws[m]` is the law
/// of material `m`; `lit` is `None` when every panel is fully lit.
pub fn integrate<L: SurfaceLaw>(
    panels: &[Panel],
    laws: &[L],
    lit: Option<&[LitPanel]>,
    flow_dir_body: DVec3,
    ref_point_body: DVec3,
) -> PanelSums {
    let partials: Vec<PanelSums> = panels
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let base = c * CHUNK;
            let mut s = PanelSums::default();
            for (k, p) in chunk.iter().enumerate() {
                let (frac, centroid) = match lit {
                    Some(l) => (l[base + k].fraction, l[base + k].centroid),
                    None => (1.0, p.centroid),
                };
                if frac <= 0.0 {
                    continue;
                }
                let (gamma, traction) =
                    panel_traction(p.normal, flow_dir_body, &laws[p.material as usize]);
                let f = (frac * p.area) * traction;
                s.force += f;
                s.moment += (centroid - ref_point_body).cross(f);
                s.projected_area += frac * p.area * gamma.max(0.0);
            }
            s
        })
        .collect();
    partials
        .into_iter()
        .fold(PanelSums::default(), |a, b| a + b)
}

impl PanelSums {
    /// Non-dimensionalises with `reference` and resolves the force in wind axes.
    pub fn coefficients(&self, angles: &FlowAngles, reference: &Reference) -> Coefficients {
        let cf = self.force / reference.area;
        let cm = self.moment / (reference.area * reference.length);
        let [x_w, y_w, z_w] = angles.wind_axes_body();
        Coefficients {
            cd: -cf.dot(x_w),
            cs: cf.dot(y_w),
            cl: -cf.dot(z_w),
            cx: cf.x,
            cy: cf.y,
            cz: cf.z,
            cmx: cm.x,
            cmy: cm.y,
            cmz: cm.z,
            aproj_m2: self.projected_area,
        }
    }
}

/// What one panel carries at one attitude (for `fmfray panels` and `fmfray render`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PanelField {
    /// Pressure coefficient averaged over the panel, `f c_p(γ)` (`p = q c_p`, into the wall):
    /// a shadowed panel shows 0, a half-lit one half its law's value.
    pub cp: f64,
    /// Shear coefficient averaged over the panel, `f c_τ(γ)` (`τ = q c_τ` along `t`).
    pub ctau: f64,
    /// Lit fraction `f` ∈ \[0, 1\].
    pub lit: f64,
    /// Incidence angle `δ = acos γ` between the outward normal and the oncoming flow `−u`
    /// \[deg\]: 0 at normal incidence, 90 edge-on, > 90 on back faces.
    pub incidence_deg: f64,
    /// Force per unit area over `q`, panel-averaged, `f (−c_p n + c_τ t)` \[–\], body frame:
    /// `Σ A_i × this = F/q`, the sweep's force.
    pub force_per_area: DVec3,
}

/// `(c_p, c_τ)` of a force per area over `q` on a wall of outward normal `n`: `c_p = −f·n` (into
/// the wall), `c_τ = |f − (f·n) n|` (shared by the panel method's and TPMC's per-panel fields).
#[inline]
pub fn pressure_and_shear(normal: DVec3, force_per_area: DVec3) -> (f64, f64) {
    let fnormal = force_per_area.dot(normal);
    (-fnormal, (force_per_area - fnormal * normal).length())
}

/// Per-panel fields for gas direction `flow_dir_body`, with the same laws, lit data and traction
/// as [`integrate`] (so the area-weighted sum of `force_per_area` is its force).
pub fn panel_fields<L: SurfaceLaw>(
    panels: &[Panel],
    laws: &[L],
    lit: Option<&[LitPanel]>,
    flow_dir_body: DVec3,
) -> Vec<PanelField> {
    panels
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let frac = lit.map_or(1.0, |l| l[i].fraction);
            let (gamma, traction) =
                panel_traction(p.normal, flow_dir_body, &laws[p.material as usize]);
            let force_per_area = if frac > 0.0 {
                frac * traction
            } else {
                DVec3::ZERO
            };
            let (cp, ctau) = pressure_and_shear(p.normal, force_per_area);
            PanelField {
                cp,
                ctau,
                lit: frac,
                incidence_deg: gamma.clamp(-1.0, 1.0).acos().to_degrees(),
                force_per_area,
            }
        })
        .collect()
}
