//! Schaaf & Chambré (1958) panel law with normal and tangential momentum accommodation
//! (docs/physics.md §4.3).

use super::flux::{sin_delta, FaceFlux, SQRT_PI};

/// Schaaf–Chambré panel law, one side, exact for a drifting Maxwellian.
///
/// `c_p = (2 − σ_n) P_i(γ) + σ_n (√π/(2s)) sqrt(τ_w) h(γ)`, `c_τ = σ_t sin δ h(γ)`, with
/// `τ_w = T_w/T∞`. Back faces carry the thermal load (it decays like `exp(−s²γ²)`).
#[inline]
pub fn schaaf_chambre(gamma: f64, s: f64, sigma_n: f64, sigma_t: f64, tau_w: f64) -> (f64, f64) {
    let f = FaceFlux::new(gamma, s);
    let cp = (2.0 - sigma_n) * f.p_i + sigma_n * (SQRT_PI / (2.0 * s)) * tau_w.sqrt() * f.h;
    let ct = sigma_t * sin_delta(gamma) * f.h;
    (cp, ct)
}
