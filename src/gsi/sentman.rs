//! Sentman (1961) diffuse re-emission at `T_r` (docs/physics.md §4.5).

use super::flux::{sin_delta, FaceFlux, SQRT_PI};

/// How the re-emission temperature `T_r` follows from the energy accommodation `α_E`
/// (docs/physics.md §4.5 table). Both neglect the thermal part of the incident energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrConvention {
    /// `T_r/T∞ = (1−α_E) s²/2 + α_E τ_w` (Koppenwallner 2009; ADBSat since Aug 2024, DRIA).
    #[default]
    Koppenwallner,
    /// `T_r/T∞ = (1−α_E) 2s²/3 + α_E τ_w` (Moe, Moe & Rice 2004; the thesis-era ADBSat).
    Moe,
}

impl TrConvention {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            TrConvention::Koppenwallner => "koppenwallner",
            TrConvention::Moe => "moe",
        }
    }
}

/// `T_r/T∞` from the energy accommodation coefficient `α_E`, speed ratio `s` and `τ_w = T_w/T∞`.
#[inline]
pub fn tr_over_tinf(accommodation: f64, s: f64, tau_w: f64, convention: TrConvention) -> f64 {
    let c = match convention {
        TrConvention::Koppenwallner => 0.5,
        TrConvention::Moe => 2.0 / 3.0,
    };
    (1.0 - accommodation) * c * s * s + accommodation * tau_w
}

/// Sentman panel law, one side: incident momentum plus diffuse re-emission at `T_r`, complete
/// tangential accommodation.
/// `c_p = P_i(γ) + (√π/(2s)) sqrt(T_r/T∞) h(γ)`, `c_τ = sin δ h(γ)`.
#[inline]
pub fn sentman(gamma: f64, s: f64, tr_over_tinf: f64) -> (f64, f64) {
    let f = FaceFlux::new(gamma, s);
    let cp = f.p_i + (SQRT_PI / (2.0 * s)) * tr_over_tinf.sqrt() * f.h;
    let ct = sin_delta(gamma) * f.h;
    (cp, ct)
}
