//! Newton hyperthermal impact theory (docs/physics.md §4.1).

/// Newtonian panel law: the incident normal momentum is absorbed, nothing is re-emitted.
/// `c_p = 2γ²`, `c_τ = 0` for `γ > 0`; zero on back faces. Not specular reflection
/// (that would give `4γ²`).
#[inline]
pub fn newton(gamma: f64) -> (f64, f64) {
    if gamma > 0.0 {
        (2.0 * gamma * gamma, 0.0)
    } else {
        (0.0, 0.0)
    }
}
