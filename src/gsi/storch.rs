//! Storch (2002) hyperthermal Schaaf–Chambré limit (docs/physics.md §4.4).

use super::flux::{sin_delta, SQRT_PI};

/// Storch hyperthermal panel law: `c_p = 2γ[σ_n V_w/V + (2 − σ_n)γ]`, `c_τ = 2σ_t γ sin δ`
/// for `γ > 0`, zero on back faces, with `V_w/V = (√π/(2s)) sqrt(τ_w)`.
#[inline]
pub fn storch(gamma: f64, s: f64, sigma_n: f64, sigma_t: f64, tau_w: f64) -> (f64, f64) {
    if gamma <= 0.0 {
        return (0.0, 0.0);
    }
    let vw_over_v = SQRT_PI / (2.0 * s) * tau_w.sqrt();
    let cp = 2.0 * gamma * (sigma_n * vw_over_v + (2.0 - sigma_n) * gamma);
    let ct = 2.0 * sigma_t * gamma * sin_delta(gamma);
    (cp, ct)
}
