//! # fmfray: free-molecular-flow aerodynamics of satellites
//!
//! A panel-method engine for forces and torques on spacecraft in free-molecular flow (very low
//! Earth orbit, roughly 150–600 km), following Mostaza-Prieto (2017) and ADBSat's conventions.
//! The physics is written down in `docs/physics.md`, the project's physics manual; section
//! numbers below refer to it.
//!
//! ## Conventions (docs/physics.md §1)
//! * **SI throughout**; angles are radians inside the library and degrees only at the CLI and
//!   in files (`alpha_deg`).
//! * **Mesh frame** (the CAD file): x forward, y left, z up. **Body frame**: x forward, y right,
//!   z down. `(x, y, z)_body = (x, −y, −z)_mesh`.
//! * **Flow angles**: the body's velocity through the air is
//!   `V_b = V (cos α cos β, sin β, sin α cos β)` in body axes; the gas moves along `u = −V_b/V`.
//! * **Wind frame**: `x_w = V_b/V`, `z_w = (−sin α, 0, cos α)`, `y_w = z_w × x_w` (Etkin;
//!   ADBSat `dcmbody2wind`). `C_D = −C_F·x_w`, `C_S = C_F·y_w`, `C_L = −C_F·z_w`.
//! * **Panel loads**: `c_p > 0` pushes into the wall; the force on a panel of area `A` is
//!   `q A (−c_p n + c_τ t)`, with `n` the outward normal and `t` the shear direction.
//! * **Moments** are taken about an explicit reference point (default: the mesh origin) and
//!   given in body axes: `cmx` roll, `cmy` pitch, `cmz` yaw. `F = q A_ref C_F`,
//!   `M = q A_ref L_ref C_M`.
//!
//! ## Pipeline
//! [`mesh`] (import, checks, body-frame [`mesh::Panels`]) → [`shadow`] (lit fraction and lit
//! centroid per panel, per attitude) → [`gsi`] (f64 reference panel laws, `(c_p, c_τ)`) →
//! [`aero`] (panel sums → coefficients) → [`database`] (α/β sweep) → [`output`].
//!
//! ```
//! use fmfray::{database::Case, aero::Reference, frames::FlowAngles, gsi::*, mesh::generate, shadow::BackFaceOnly};
//! // A two-sided 1 m² plate in the x–y plane at α = 90°: flow normal to it.
//! let (plate, _) = generate::flat_plate(1.0).unwrap();
//! let panels = plate.panels();
//! let stream = FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap();
//! let params = SurfaceParams { wall_temperature: 300.0, ..Default::default() };
//! let law = PanelLaw::new(GsiModel::Sentman, &params, &stream).unwrap();
//! let case = Case { panels: &panels, laws: vec![law], shadow: &BackFaceOnly,
//!     reference: Reference { area: 1.0, length: 1.0, point_body: [0.0; 3] } };
//! let c = case.evaluate(FlowAngles::from_degrees(90.0, 0.0)).unwrap();
//! assert!((c.cd - 2.13697662).abs() < 1e-8); // docs/physics.md §6.2, s = 8, τ_w = 0.3, a = 90°
//! ```

pub mod aero;
pub mod bvh;
pub mod cli;
pub mod database;
pub mod environment;
pub mod error;
pub mod frames;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod gsi;
pub mod input;
pub mod interrupt;
pub mod jobs;
pub mod kernels;
pub mod layout;
pub mod mesh;
pub mod optimal;
pub mod orbit;
pub mod output;
pub mod plot;
pub mod rays;
pub mod shadow;
pub mod srp;
pub mod stability;
pub mod table;
pub mod tpmc;

pub use error::{Error, Result};
