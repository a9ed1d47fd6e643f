//! Shared helpers for the integration tests.
#![allow(dead_code, reason = "each test binary uses a different subset")]

use fmfray::aero::{Coefficients, Reference};
use fmfray::database::Case;
use fmfray::frames::FlowAngles;
use fmfray::gsi::{FreeStream, GsiModel, PanelLaw, Species, SurfaceParams};
use fmfray::mesh::{Mesh, Panels};
use fmfray::shadow::BackFaceOnly;

/// The thesis reference flow: s = 8, T∞ = 1000 K (so τ_w = 0.3 at T_w = 300 K).
pub fn stream(s: f64) -> FreeStream {
    FreeStream::from_speed_ratio(s, 1000.0, Species::O).unwrap()
}

/// A panel law with the default surface (T_w = 300 K, full accommodation) edited by `edit`.
pub fn law(model: GsiModel, s: f64, edit: impl FnOnce(&mut SurfaceParams)) -> PanelLaw {
    let mut p = SurfaceParams::default();
    edit(&mut p);
    PanelLaw::new(model, &p, &stream(s)).unwrap()
}

/// Sentman with full accommodation at T_w/T∞ = `tau_w` (T∞ = 1000 K).
pub fn sentman_full(s: f64, tau_w: f64) -> PanelLaw {
    law(GsiModel::Sentman, s, |p| {
        p.wall_temperature = 1000.0 * tau_w
    })
}

/// Evaluates one attitude with the same law on every material, back-face rule only.
pub fn coefficients(
    mesh: &Mesh,
    panels: &Panels,
    law: PanelLaw,
    reference: Reference,
    alpha_deg: f64,
    beta_deg: f64,
) -> Coefficients {
    let case = Case {
        panels,
        laws: vec![law; mesh.material_names.len()],
        shadow: &BackFaceOnly,
        reference,
    };
    case.evaluate(FlowAngles::from_degrees(alpha_deg, beta_deg))
        .unwrap()
}

/// A reference with the given area and length about the origin.
pub fn reference(area: f64, length: f64) -> Reference {
    Reference {
        area,
        length,
        point_body: [0.0; 3],
    }
}

/// Relative difference.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
