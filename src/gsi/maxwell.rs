//! Maxwell (1879) specular/diffuse mix (docs/physics.md §4.2).

use super::schaaf_chambre::schaaf_chambre;

/// Maxwell panel law, one side: a fraction `α_E` of molecules is re-emitted diffusely at `T_w`,
/// the rest reflect specularly. Identical to Schaaf–Chambré with `σ_n = σ_t = α_E`.
///
/// This is the correct one-sided form; ADBSat's `coeff_maxwell.m` uses the two-sided plate
/// expression and zeroes back faces, which this engine deliberately does not copy.
#[inline]
pub fn maxwell(gamma: f64, s: f64, accommodation: f64, tau_w: f64) -> (f64, f64) {
    schaaf_chambre(gamma, s, accommodation, accommodation, tau_w)
}
