//! DRIA (diffuse reflection with incomplete accommodation) in the form of Doornbos (2012)
//! and ADBSat `coeff_DRIA.m` (docs/physics.md §4.6).
//!
//! It is written here in its own drag/lift form, independently of [`super::sentman`], and
//! resolved into `(c_p, c_τ)`; the test suite checks that it equals Sentman with the
//! Koppenwallner `T_r`, as docs/physics.md §4.6 states.

use super::flux::{sin_delta, SQRT_PI};

/// DRIA panel law for one species at speed ratio `s`, with `V_r/V = sqrt(½[1 + α_E(2τ_w/s² − 1)])`
/// (the Koppenwallner convention, `4RT_w/V² = 2τ_w/s²`).
///
/// Per plate area, with `P = E/s`, `G = 1/(2s²)`, `Q = 1 + G`, `Z = 1 + erf(sγ)`, `ℓ = sin δ`:
/// `C_D = P/√π + γ Q Z + (γ/2)(V_r/V)(γ√π Z + P)`,
/// `C_L = ℓ G Z + (ℓ/2)(V_r/V)(γ√π Z + P)`; then `c_p = C_D γ + C_L ℓ`, `c_τ = C_D ℓ − C_L γ`.
#[inline]
pub fn dria(gamma: f64, s: f64, accommodation: f64, tau_w: f64) -> (f64, f64) {
    let x = s * gamma;
    let p = (-x * x).exp() / s;
    let g = 0.5 / (s * s);
    let q = 1.0 + g;
    let z = libm::erfc(-x);
    let l = sin_delta(gamma);
    let vr_over_v = (0.5 * (1.0 + accommodation * (2.0 * tau_w / (s * s) - 1.0)))
        .max(0.0)
        .sqrt();
    let re = gamma * SQRT_PI * z + p;
    let c_d = p / SQRT_PI + gamma * q * z + 0.5 * gamma * vr_over_v * re;
    let c_l = l * g * z + 0.5 * l * vr_over_v * re;
    (c_d * gamma + c_l * l, c_d * l - c_l * gamma)
}
