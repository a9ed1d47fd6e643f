//! A circular orbit (`fmfray orbit`, `--q-orbit atmosphere`): ECI geometry, the co-rotating
//! wind, the orbital frame, the Sun's elevation over the plane and the eclipse fraction
//! (docs/physics.md §9.3).

use crate::environment::{MU_EARTH, OMEGA_EARTH, R_EARTH};
use glam::{DMat3, DVec3};
use std::f64::consts::{PI, TAU};

/// A circular orbit: radius from the altitude over the equatorial radius, inclination, right
/// ascension of the ascending node.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct CircularOrbit {
    /// Altitude over the equatorial radius \[m\].
    pub altitude_m: f64,
    /// Inclination \[rad\].
    pub inclination: f64,
    /// Right ascension of the ascending node \[rad\] (equatorial frame of date).
    pub raan: f64,
}

impl CircularOrbit {
    /// The radius `R_E + h` \[m\].
    pub fn radius(&self) -> f64 {
        R_EARTH + self.altitude_m
    }

    /// The orbit rate `n = sqrt(μ/r³)` \[rad/s\].
    pub fn rate(&self) -> f64 {
        (MU_EARTH / self.radius().powi(3)).sqrt()
    }

    /// The period `2π/n` \[s\].
    pub fn period(&self) -> f64 {
        TAU / self.rate()
    }

    /// Unit vectors of the node line and of the in-plane direction 90° ahead of it, ECI.
    fn plane(&self) -> (DVec3, DVec3) {
        let (so, co) = self.raan.sin_cos();
        let (si, ci) = self.inclination.sin_cos();
        (DVec3::new(co, so, 0.0), DVec3::new(-so * ci, co * ci, si))
    }

    /// The orbit normal `ĥ = r̂ × v̂`, ECI.
    pub fn normal(&self) -> DVec3 {
        let (p, q) = self.plane();
        p.cross(q)
    }

    /// Position \[m\] at argument of latitude `u` \[rad\], ECI.
    pub fn position(&self, u: f64) -> DVec3 {
        let (p, q) = self.plane();
        self.radius() * (p * u.cos() + q * u.sin())
    }

    /// Inertial velocity \[m/s\] at argument of latitude `u`, ECI.
    pub fn velocity(&self, u: f64) -> DVec3 {
        let (p, q) = self.plane();
        self.radius() * self.rate() * (-p * u.sin() + q * u.cos())
    }

    /// The velocity relative to an atmosphere co-rotating with the Earth, `v − ω_E ẑ × r`
    /// \[m/s\], ECI.
    pub fn relative_velocity(&self, u: f64) -> DVec3 {
        self.velocity(u) - DVec3::Z.cross(self.position(u)) * OMEGA_EARTH
    }

    /// The orbital frame's axes (x along track, y = −ĥ, z nadir) as the rows of a matrix that
    /// takes ECI vectors to orbital-frame components.
    pub fn orbital_frame(&self, u: f64) -> DMat3 {
        let z = -self.position(u).normalize();
        let y = -self.normal();
        let x = y.cross(z);
        DMat3::from_cols(x, y, z).transpose()
    }

    /// The Sun's elevation over the orbit plane β_s = asin(ĥ·ŝ) \[rad\].
    pub fn sun_beta(&self, sun: DVec3) -> f64 {
        self.normal().dot(sun).clamp(-1.0, 1.0).asin()
    }

    /// The fraction of the orbit in the Earth's cylindrical shadow, closed form:
    /// `f = acos(sqrt(r² − R_E²)/(r cos β_s))/π` when `|β_s| < asin(R_E/r)`, else 0.
    pub fn eclipse_fraction(&self, sun: DVec3) -> f64 {
        let r = self.radius();
        let b = self.sun_beta(sun);
        let x = (r * r - R_EARTH * R_EARTH).sqrt() / (r * b.cos());
        if x >= 1.0 {
            0.0
        } else {
            x.acos() / PI
        }
    }
}
