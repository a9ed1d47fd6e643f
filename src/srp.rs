//! Solar radiation pressure on the panels (docs/physics.md §11): the flat-plate law of Luthcke et
//! al. (1997) that ADBSat uses (`coeff_solar`), as a panel-method law
//! ([`SurfaceLaw`]) over the sunlight's pressure `P = Φ/c` in place of the gas's `q`.
//!
//! A panel of area `A`, outward normal `n`, lit by light travelling along `u` (from the Sun),
//! with `γ = cos θ = −u·n > 0`, specular reflectivity `ρ_s` and diffuse (Lambertian)
//! reflectivity `ρ_d` (the rest, `1 − ρ_s − ρ_d`, absorbed; no transmission) takes
//!
//! ```text
//! F = P A γ [ (1 − ρ_s) u − 2 (ρ_s γ + ρ_d/3) n ]
//! ```
//!
//! (Montenbruck & Gill 2000, eq. 3.75, with the diffuse term of Luthcke et al.). ADBSat writes
//! it as a normal coefficient `c_n = 2(ρ_d/3 γ + ρ_s γ²)` along `−n` plus an incident one
//! `c_s = (1 − ρ_s) γ` along `u`; with `u = −γ n + sin θ t` that is the panel method's
//! `c_p = (1 + ρ_s) γ² + (2ρ_d/3) γ` into the wall and `c_τ = (1 − ρ_s) γ sin θ` along `t`.
//! Panels facing away from the Sun (`γ ≤ 0`) take nothing.

use crate::aero::SurfaceLaw;
use crate::error::{Error, Result};

/// Total solar irradiance at 1 AU \[W/m²\] (Kopp & Lean 2011: 1360.8 ± 0.5 at solar
/// minimum).
pub const SOLAR_FLUX_1AU: f64 = 1361.0;

/// Speed of light \[m/s\] (exact).
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

/// The radiation pressure `P = Φ/c` \[Pa\] of an irradiance `flux` \[W/m²\] at 1 AU, at
/// `distance_au` from the Sun (inverse square).
pub fn pressure(flux: f64, distance_au: f64) -> f64 {
    flux / SPEED_OF_LIGHT / (distance_au * distance_au)
}

/// The optical properties of one surface.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Optical {
    /// Specular reflectivity `ρ_s` ∈ \[0, 1\].
    pub specular: f64,
    /// Diffuse (Lambertian) reflectivity `ρ_d` ∈ \[0, 1\], `ρ_s + ρ_d ≤ 1`.
    pub diffuse: f64,
}

impl Optical {
    /// Checked properties; `what` names the material for the message (`""`: every material).
    pub fn new(specular: f64, diffuse: f64, what: &str) -> Result<Self> {
        let named = |name: &str| {
            if what.is_empty() {
                name.to_string()
            } else {
                format!("{name} ({what})")
            }
        };
        for (name, v) in [("specular", specular), ("diffuse", diffuse)] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(Error::parameter(
                    &named(name),
                    v,
                    "a reflectivity between 0 and 1",
                ));
            }
        }
        if specular + diffuse > 1.0 + 1e-12 {
            return Err(Error::parameter(
                &named("specular + diffuse"),
                specular + diffuse,
                "at most 1 (the rest is absorbed; nothing is transmitted)",
            ));
        }
        Ok(Self { specular, diffuse })
    }

    /// The absorbed fraction `1 − ρ_s − ρ_d`.
    pub fn absorbed(&self) -> f64 {
        (1.0 - self.specular - self.diffuse).max(0.0)
    }

    /// ADBSat's `(c_n, c_s)` (`coeff_solar`) at `γ > 0`: normal and incident coefficients.
    pub fn normal_and_incident(&self, gamma: f64) -> (f64, f64) {
        (
            2.0 * (self.diffuse / 3.0 * gamma + self.specular * gamma * gamma),
            (1.0 - self.specular) * gamma,
        )
    }
}

impl SurfaceLaw for Optical {
    #[inline]
    fn coefficients(&self, gamma: f64) -> (f64, f64) {
        if gamma <= 0.0 {
            return (0.0, 0.0);
        }
        let sin = (1.0 - gamma * gamma).max(0.0).sqrt();
        let (cn, cs) = self.normal_and_incident(gamma);
        // The incident part along u = −γ n + sin θ t: γ c_s into the wall, sin θ c_s along t.
        (cn + cs * gamma, cs * sin)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_checked_and_the_pressure_is_flux_over_c() {
        assert!(Optical::new(0.5, 0.5, "").is_ok());
        let e = Optical::new(0.7, 0.4, "material array").unwrap_err();
        assert!(
            e.to_string()
                .contains("invalid specular + diffuse (material array) = 1.1"),
            "{e}"
        );
        assert!(Optical::new(-0.1, 0.0, "material x").is_err());
        assert!(Optical::new(f64::NAN, 0.0, "").is_err());
        // 1361 W/m² / c = 4.5398e-6 Pa, the usual 4.56e-6 to 0.5 %.
        let p = pressure(SOLAR_FLUX_1AU, 1.0);
        assert!((p - 4.539_77e-6).abs() < 1e-10, "{p}");
        assert!((pressure(SOLAR_FLUX_1AU, 2.0) - p / 4.0).abs() < 1e-20);
    }
}
