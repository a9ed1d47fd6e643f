//! Flux building blocks of one face of a drifting Maxwellian (docs/physics.md §2).
//!
//! With `x = s γ`, `E = exp(−x²)` and `Z = 1 + erf(x)` (computed as `erfc(−x)` so that it keeps
//! full relative precision on back faces):
//! * `h(γ) = γ Z + E/(√π s)`: incident number flux over `n V / 2`,
//! * `P_i(γ) = γ E/(√π s) + (γ² + 1/(2s²)) Z`: incident normal momentum over `q`.

/// √π.
pub const SQRT_PI: f64 = 1.772_453_850_905_516;

/// The per-face flux quantities at incidence `γ = cos δ` and speed ratio `s`.
#[derive(Clone, Copy, Debug)]
pub struct FaceFlux {
    /// `E = exp(−s²γ²)`.
    pub e: f64,
    /// `Z = 1 + erf(sγ)`.
    pub z: f64,
    /// `h(γ) = γ Z + E/(√π s)`.
    pub h: f64,
    /// `P_i(γ) = γ E/(√π s) + (γ² + 1/(2s²)) Z`.
    pub p_i: f64,
}

impl FaceFlux {
    /// Evaluates the building blocks; `s > 0`.
    #[inline]
    pub fn new(gamma: f64, s: f64) -> Self {
        let x = s * gamma;
        let e = (-x * x).exp();
        let z = libm::erfc(-x);
        let e_over = e / (SQRT_PI * s);
        let h = gamma * z + e_over;
        let p_i = gamma * e_over + (gamma * gamma + 0.5 / (s * s)) * z;
        Self { e, z, h, p_i }
    }
}

/// `sin δ = sqrt(1 − γ²)`, clamped against rounding.
#[inline]
pub fn sin_delta(gamma: f64) -> f64 {
    (1.0 - gamma * gamma).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/physics.md §2: `h(γ) − h(−γ) = 2γ` exactly.
    #[test]
    fn h_antisymmetry_identity() {
        for &s in &[0.5, 2.0, 8.0, 30.0] {
            for i in 0..=20 {
                let g = -1.0 + 0.1 * i as f64;
                let d = FaceFlux::new(g, s).h - FaceFlux::new(-g, s).h;
                assert!((d - 2.0 * g).abs() < 1e-14, "s={s} γ={g}: {d}");
            }
        }
    }

    /// Hyperthermal limits: h → 2γ, P_i → 2γ² for γ > 0.
    #[test]
    fn hyperthermal_limit() {
        let f = FaceFlux::new(0.6, 1e4);
        assert!((f.h - 1.2).abs() < 1e-4 && (f.p_i - 0.72).abs() < 1e-4);
        let b = FaceFlux::new(-0.6, 1e4);
        assert!(b.h.abs() < 1e-12 && b.p_i.abs() < 1e-12);
    }
}
