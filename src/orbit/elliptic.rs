//! A Keplerian ellipse about a spherical Earth (no J2), from perigee and apogee altitudes, and
//! the orbital frame of a position and velocity (the perigee pass, docs/physics.md §9.5). Time
//! `t` is from perigee passage.

use crate::environment::{MU_EARTH, R_EARTH};
use crate::error::{Error, Result};
use glam::{DMat3, DVec3};
use std::f64::consts::TAU;

/// A Keplerian ellipse about a spherical Earth (no J2).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct EllipticOrbit {
    /// Semi-major axis \[m\].
    pub a: f64,
    /// Eccentricity, 0 ≤ e < 1.
    pub e: f64,
    /// Inclination \[rad\].
    pub inclination: f64,
    /// Right ascension of the ascending node \[rad\].
    pub raan: f64,
    /// Argument of perigee \[rad\].
    pub arg_perigee: f64,
}

impl EllipticOrbit {
    /// From perigee and apogee altitudes over the equatorial radius \[m\] (perigee ≤ apogee,
    /// perigee above 80 km) and the orientation \[rad\].
    pub fn from_altitudes(
        perigee_m: f64,
        apogee_m: f64,
        inclination: f64,
        raan: f64,
        arg_perigee: f64,
    ) -> Result<Self> {
        if !(perigee_m.is_finite()
            && apogee_m.is_finite()
            && perigee_m >= 80e3
            && apogee_m >= perigee_m)
        {
            return Err(Error::parameter(
                "perigee_km/apogee_km",
                format!("{}/{}", perigee_m / 1e3, apogee_m / 1e3),
                "a perigee of at least 80 km and an apogee at or above it",
            ));
        }
        if !(inclination.is_finite() && (0.0..=std::f64::consts::PI).contains(&inclination)) {
            return Err(Error::parameter(
                "inclination",
                inclination.to_degrees(),
                "0 to 180 degrees",
            ));
        }
        let (rp, ra) = (R_EARTH + perigee_m, R_EARTH + apogee_m);
        Ok(Self {
            a: 0.5 * (rp + ra),
            e: (ra - rp) / (ra + rp),
            inclination,
            raan: raan.rem_euclid(TAU),
            arg_perigee: arg_perigee.rem_euclid(TAU),
        })
    }

    /// Mean motion `n = sqrt(μ/a³)` \[rad/s\].
    pub fn mean_motion(&self) -> f64 {
        (MU_EARTH / self.a.powi(3)).sqrt()
    }

    /// Period \[s\].
    pub fn period(&self) -> f64 {
        TAU / self.mean_motion()
    }

    /// Perigee radius `a(1 − e)` \[m\].
    pub fn perigee_radius(&self) -> f64 {
        self.a * (1.0 - self.e)
    }

    /// The perifocal-to-ECI rotation `R3(−Ω) R1(−i) R3(−ω)` (columns: perigee direction, 90°
    /// ahead in the plane, orbit normal).
    pub fn perifocal(&self) -> DMat3 {
        DMat3::from_rotation_z(self.raan)
            * DMat3::from_rotation_x(self.inclination)
            * DMat3::from_rotation_z(self.arg_perigee)
    }

    /// The eccentric anomaly at time `t` from perigee \[rad\]: Kepler's equation `E − e sin E = M`,
    /// `M = n t`, by Newton's method from `E = M` (|residual| < 1e-15).
    pub fn eccentric_anomaly(&self, t: f64) -> f64 {
        let m = self.mean_motion() * t;
        let mut ecc = if self.e > 0.8 {
            std::f64::consts::PI.copysign(m)
        } else {
            m
        };
        for _ in 0..50 {
            let f = ecc - self.e * ecc.sin() - m;
            let step = f / (1.0 - self.e * ecc.cos());
            ecc -= step;
            if step.abs() < 1e-15 * ecc.abs().max(1.0) {
                break;
            }
        }
        ecc
    }

    /// Position and inertial velocity \[m, m/s\] at time `t` from perigee, ECI.
    pub fn state(&self, t: f64) -> (DVec3, DVec3) {
        let ecc = self.eccentric_anomaly(t);
        let (s, c) = ecc.sin_cos();
        let b = self.a * (1.0 - self.e * self.e).sqrt();
        let rdot = self.mean_motion() / (1.0 - self.e * c);
        let q = self.perifocal();
        (
            q * DVec3::new(self.a * (c - self.e), b * s, 0.0),
            q * DVec3::new(-self.a * s * rdot, b * c * rdot, 0.0),
        )
    }

    /// The time from perigee \[s\] at which the orbit climbs through radius `r` \[m\] (outbound),
    /// or `None` when `r` is outside `[r_p, r_a]`.
    pub fn time_at_radius(&self, r: f64) -> Option<f64> {
        let cos_e = (1.0 - r / self.a) / self.e;
        if self.e == 0.0 || !(-1.0..=1.0).contains(&cos_e) {
            return None;
        }
        let ecc = cos_e.acos();
        Some((ecc - self.e * ecc.sin()) / self.mean_motion())
    }
    /// The time from perigee \[s\] at which the orbit climbs through `ceiling_m` altitude (the
    /// arc below it is `|t| ≤` this); an error naming `--ceiling-km` outside the orbit's range.
    pub fn arc_exit(&self, ceiling_m: f64) -> Result<f64> {
        self.time_at_radius(R_EARTH + ceiling_m).ok_or_else(|| {
            Error::parameter(
                "ceiling_km",
                ceiling_m / 1e3,
                &format!(
                    "an altitude above the perigee ({:.1} km) and below the apogee ({:.1} km)",
                    (self.perigee_radius() - R_EARTH) / 1e3,
                    (self.a * (1.0 + self.e) - R_EARTH) / 1e3
                ),
            )
        })
    }
}

/// The orbital frame at position `r` and velocity `v` (columns, ECI): z nadir, y = −orbit
/// normal, x = y × z (along track, level).
pub fn orbital_frame(r: DVec3, v: DVec3) -> DMat3 {
    let z = -r.normalize();
    let y = -r.cross(v).normalize();
    DMat3::from_cols(y.cross(z), y, z)
}
