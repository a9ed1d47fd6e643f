//! Closed-form fit to the Cercignani–Lampis–Lord kernel (Walker, Mehta & Koller 2014), as
//! implemented in ADBSat `coeff_CLL.m` (docs/physics.md §4.8).
//!
//! **This is a fit**, not an exact solution of the CLL kernel: its parameters were fitted per
//! species to test-particle results, and the form has not been checked against the paper's
//! own equation (docs/physics.md §12). For `α_n = 1` it switches to Schaaf–Chambré with
//! `σ_n = 1`, as ADBSat does.

use super::flux::{sin_delta, FaceFlux, SQRT_PI};
use super::schaaf_chambre::schaaf_chambre;
use super::species::Species;
use crate::error::{Error, Result};

/// Fitted `(β, γ, δ, ζ)` of one species at normal energy accommodation `α_n`.
/// O, N2, O2 and N have one set; He and H depend on the `α_n` band; Ar has none.
pub fn fit_parameters(species: Species, alpha_n: f64) -> Result<[f64; 4]> {
    let band = |b: [[f64; 4]; 4]| {
        if alpha_n > 0.95 {
            b[0]
        } else if alpha_n > 0.9 {
            b[1]
        } else if alpha_n > 0.5 {
            b[2]
        } else {
            b[3]
        }
    };
    Ok(match species {
        Species::O => [5.85, 0.20, 0.48, 31.0],
        Species::N2 => [6.6, 0.22, 0.48, 35.0],
        Species::O2 => [6.3, 0.26, 0.42, 20.5],
        Species::N => [4.9, 0.32, 0.42, 8.0],
        Species::He => band([
            [6.2, 0.38, 3.3, 0.74],
            [3.8, 0.52, 3.4, 1.12],
            [3.45, 0.52, 2.4, 0.93],
            [0.08, 0.52, 4.2, 1.1],
        ]),
        Species::H => band([
            [3.9, 0.195, 1.4, 0.3],
            [3.5, 0.42, 2.0, 0.72],
            [3.45, 0.52, 2.4, 0.93],
            [0.095, 0.465, 2.9, 0.92],
        ]),
        Species::Ar => {
            return Err(Error::parameter(
                "gas",
                "Ar",
                "the CLL fit of Walker, Mehta & Koller (2014) has no parameters for Ar; \
                 use O, N2, O2, N, He or H, or another model",
            ))
        }
    })
}

/// The panel-independent factor `F = exp(−β(1−α_n)^γ) τ_w^δ ζ / s` of the fit.
pub fn fit_factor(s: f64, alpha_n: f64, tau_w: f64, fit: [f64; 4]) -> f64 {
    let [b, g, d, zeta] = fit;
    (-b * (1.0 - alpha_n).powf(g)).exp() * tau_w.powf(d) * zeta / s
}

/// CLL-fit panel law for one species: with `F` from [`fit_factor`],
/// `c_p = (1 + sqrt(1−α_n)) P_i(γ) + F (√π/(2s)) sqrt(τ_w) h(γ)`, `c_τ = σ_t sin δ h(γ)`.
/// `0 < α_n ≤ 1`; at `α_n = 1` this is Schaaf–Chambré with `σ_n = 1`.
#[inline]
pub fn cll(gamma: f64, s: f64, alpha_n: f64, sigma_t: f64, tau_w: f64, big_f: f64) -> (f64, f64) {
    if alpha_n >= 1.0 {
        return schaaf_chambre(gamma, s, 1.0, sigma_t, tau_w);
    }
    let f = FaceFlux::new(gamma, s);
    let cp =
        (1.0 + (1.0 - alpha_n).sqrt()) * f.p_i + big_f * (SQRT_PI / (2.0 * s)) * tau_w.sqrt() * f.h;
    let ct = sigma_t * sin_delta(gamma) * f.h;
    (cp, ct)
}
