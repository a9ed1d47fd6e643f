//! A perigee pass of an elliptic transfer orbit (issue 15 part 2; docs/physics.md §9.5):
//! two-body Keplerian motion from perigee and apogee altitudes, the arc below a chosen altitude
//! around perigee, and along it the geometry a perigee manoeuvre needs — position, inertial and
//! co-rotating-wind velocity, the orbital frame (nadir, along-track), latitude and longitude with
//! the Earth turning under the pass, and the Sun at the epoch.
//!
//! Frames and units as [`super::orbit`]: ECI is the equatorial frame of date; metres, seconds,
//! radians. Time `t` is from perigee passage.

use crate::environment::{OMEGA_EARTH, R_EARTH};
use crate::error::{Error, Result};
use glam::DVec3;

pub use crate::orbit::{orbital_frame, EllipticOrbit};

/// One sample of a pass.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PassPoint {
    /// Time from perigee \[s\].
    pub t_s: f64,
    /// Position \[m\], ECI.
    pub position_m: [f64; 3],
    /// Inertial velocity \[m/s\], ECI.
    pub velocity_m_s: [f64; 3],
    /// Velocity relative to the co-rotating atmosphere \[m/s\], ECI.
    pub wind_m_s: [f64; 3],
    /// Altitude over the equatorial radius (spherical Earth) \[km\].
    pub altitude_km: f64,
    /// Geocentric latitude \[deg\].
    pub lat_deg: f64,
    /// Longitude east \[deg\], with the Earth's rotation since the epoch.
    pub lon_deg: f64,
    /// The orbital frame's axes (x along track ⟂ nadir, y = −orbit normal, z nadir) in ECI.
    pub frame: [[f64; 3]; 3],
}

/// The arc below `ceiling_m` altitude \[m\] around perigee, sampled at `samples` equal time
/// steps from its entry to its exit; `epoch_gmst` \[rad\] turns the Earth (longitudes).
pub fn perigee_arc(
    orbit: &EllipticOrbit,
    ceiling_m: f64,
    samples: usize,
    epoch_gmst: f64,
) -> Result<Vec<PassPoint>> {
    if samples < 2 {
        return Err(Error::parameter("samples", samples, "at least 2"));
    }
    let t_exit = orbit.arc_exit(ceiling_m)?;
    Ok((0..samples)
        .map(|k| {
            let t = -t_exit + 2.0 * t_exit * k as f64 / (samples - 1) as f64;
            let (r, v) = orbit.state(t);
            let wind = v - DVec3::Z.cross(r) * OMEGA_EARTH;
            let f = orbital_frame(r, v);
            let (x, y, z) = (f.x_axis, f.y_axis, f.z_axis);
            let lon = r.y.atan2(r.x) - epoch_gmst - OMEGA_EARTH * t;
            PassPoint {
                t_s: t,
                position_m: r.to_array(),
                velocity_m_s: v.to_array(),
                wind_m_s: wind.to_array(),
                altitude_km: (r.length() - R_EARTH) / 1e3,
                lat_deg: (r.z / r.length()).asin().to_degrees(),
                lon_deg: (lon.to_degrees() + 180.0).rem_euclid(360.0) - 180.0,
                frame: [x.to_array(), y.to_array(), z.to_array()],
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::MU_EARTH;

    fn gto() -> EllipticOrbit {
        EllipticOrbit::from_altitudes(
            250e3,
            35_786e3,
            27f64.to_radians(),
            40f64.to_radians(),
            178f64.to_radians(),
        )
        .unwrap()
    }

    /// Two-body invariants along a 250 × 35,786 km transfer orbit: vis-viva `v² = μ(2/r − 1/a)`,
    /// the angular momentum vector and the eccentricity vector constant to 1e-9; the perigee
    /// at t = 0 on the apsidal line at `a(1 − e)`; one period brings the state back.
    #[test]
    fn keplerian_invariants() {
        let o = gto();
        let (r0, v0) = o.state(0.0);
        assert!((r0.length() - (R_EARTH + 250e3)).abs() < 1e-6);
        assert!(r0.dot(v0).abs() < 1e-6 * r0.length() * v0.length());
        let h0 = r0.cross(v0);
        let ecc0 = v0.cross(h0) / MU_EARTH - r0.normalize();
        assert!((ecc0.length() - o.e).abs() < 1e-12);
        assert!((ecc0.normalize() - r0.normalize()).length() < 1e-9);
        for k in 0..40 {
            let t = o.period() * (k as f64 / 40.0 - 0.3);
            let (r, v) = o.state(t);
            let vv = MU_EARTH * (2.0 / r.length() - 1.0 / o.a);
            assert!(
                (v.length_squared() - vv).abs() < 1e-9 * vv,
                "vis-viva at {t}"
            );
            assert!((r.cross(v) - h0).length() < 1e-9 * h0.length(), "h at {t}");
            let ecc = v.cross(h0) / MU_EARTH - r.normalize();
            assert!((ecc - ecc0).length() < 1e-9, "e vector at {t}");
            let m = o.mean_motion() * t;
            let ea = o.eccentric_anomaly(t);
            assert!((ea - o.e * ea.sin() - m).abs() < 1e-12 * m.abs().max(1.0));
        }
        let (r1, v1) = o.state(o.period());
        assert!((r1 - r0).length() < 1e-6 * r0.length() && (v1 - v0).length() < 1e-6 * v0.length());
        // The orbit normal's inclination and node.
        let n = h0.normalize();
        assert!((n.z.acos() - 27f64.to_radians()).abs() < 1e-12);
        assert!((n.x.atan2(-n.y) - 40f64.to_radians()).abs() < 1e-12);
    }

    /// The arc below 600 km: it starts and ends at 600 km, is symmetric about perigee, has its
    /// lowest point at 250 km, and its orbital frame is right-handed with z nadir; the wind is the
    /// inertial velocity less `ω_E × r`. A circular orbit (e = 0) matches `CircularOrbit`.
    #[test]
    fn the_perigee_arc() {
        let o = gto();
        let arc = perigee_arc(&o, 600e3, 101, 0.3).unwrap();
        assert!(
            (arc[0].altitude_km - 600.0).abs() < 1e-6
                && (arc[100].altitude_km - 600.0).abs() < 1e-6
        );
        assert!((arc[50].altitude_km - 250.0).abs() < 1e-9 && arc[50].t_s.abs() < 1e-9);
        assert!((arc[10].altitude_km - arc[90].altitude_km).abs() < 1e-6);
        for p in &arc {
            let [x, y, z] = p.frame.map(DVec3::from_array);
            assert!((x.cross(y) - z).length() < 1e-12);
            let r = DVec3::from_array(p.position_m);
            assert!((z + r.normalize()).length() < 1e-12);
            let w = DVec3::from_array(p.velocity_m_s) - DVec3::Z.cross(r) * OMEGA_EARTH;
            assert!((DVec3::from_array(p.wind_m_s) - w).length() < 1e-9);
        }
        // The arc lasts 2 t(600 km): here about 15 minutes.
        let span = arc[100].t_s - arc[0].t_s;
        assert!((600.0..1200.0).contains(&span), "{span} s");
        assert!(perigee_arc(&o, 200e3, 11, 0.0).is_err(), "below perigee");
        assert!(perigee_arc(&o, 40_000e3, 11, 0.0).is_err(), "above apogee");
        let c = EllipticOrbit::from_altitudes(400e3, 400e3, 0.9, 0.4, 0.0).unwrap();
        let k = super::super::orbit::CircularOrbit {
            altitude_m: 400e3,
            inclination: 0.9,
            raan: 0.4,
        };
        for t in [0.0, 500.0, 2000.0] {
            let (r, v) = c.state(t);
            let u = c.mean_motion() * t;
            assert!((r - k.position(u)).length() < 1e-6);
            assert!((v - k.velocity(u)).length() < 1e-9);
        }
        assert!(EllipticOrbit::from_altitudes(300e3, 200e3, 0.0, 0.0, 0.0).is_err());
        assert!(EllipticOrbit::from_altitudes(50e3, 200e3, 0.0, 0.0, 0.0).is_err());
    }
}
