//! Orbit geometry, in one room: circular orbits ([`CircularOrbit`]: `orbit`, the atmosphere
//! along an orbit), Keplerian ellipses ([`EllipticOrbit`]: the perigee pass), the orbital frame,
//! the ground track of a circular orbit, the Earth's cylindrical shadow, sidereal time and the
//! node of a local time.
//!
//! Frames and units: ECI is the equatorial frame of date (x to the equinox, z to the pole);
//! metres, seconds, radians. The orbital frame has x along track, y = −orbit normal, z nadir
//! (docs/physics.md §9).

pub mod circular;
pub mod elliptic;

pub use circular::CircularOrbit;
pub use elliptic::{orbital_frame, EllipticOrbit};

use crate::environment::R_EARTH;
use glam::DVec3;
use std::f64::consts::{PI, TAU};

/// Whether a point `r` \[m\] (ECI) is in the Earth's cylindrical shadow for the Sun direction
/// `sun` (unit, ECI): behind the Earth and within `R_E` of the Earth–Sun line.
pub fn in_shadow(r: DVec3, sun: DVec3) -> bool {
    let along = r.dot(sun);
    along < 0.0 && (r - along * sun).length() < R_EARTH
}

/// Greenwich mean sidereal time \[rad\] at Julian Date `jd` (UT), Meeus (1998) eq. 12.4.
pub fn gmst(jd: f64) -> f64 {
    let d = jd - 2_451_545.0;
    let t = d / 36_525.0;
    (280.460_618_37 + 360.985_647_366_29 * d + 0.000_387_933 * t * t - t * t * t / 38_710_000.0)
        .to_radians()
        .rem_euclid(TAU)
}

/// The right ascension of the ascending node \[rad\] for a local time of the ascending node
/// `ltan_h` \[h\]: `Ω = α_☉ + (LTAN − 12 h) · 15°/h` (mean sun taken as the true one).
pub fn raan_from_ltan(ltan_h: f64, sun: DVec3) -> f64 {
    (sun.y.atan2(sun.x) + (ltan_h - 12.0) * PI / 12.0).rem_euclid(TAU)
}

/// The ground track of a circular orbit about a non-rotating Earth: latitude and longitude
/// \[rad\] at argument of latitude `u` for inclination `i` and the node's longitude `node`
/// \[rad\]: `sin φ = sin i sin u`, `λ = node + atan2(cos i sin u, cos u)`.
pub fn ground_track(i: f64, node: f64, u: f64) -> (f64, f64) {
    let lat = (i.sin() * u.sin()).asin();
    let lon = node + (i.cos() * u.sin()).atan2(u.cos());
    (lat, lon)
}

/// The node's longitude \[rad\] of the circular orbit of inclination `i` whose ground track is
/// at longitude `lon` at argument of latitude `u` (the inverse of [`ground_track`]'s λ).
pub fn node_longitude(i: f64, u: f64, lon: f64) -> f64 {
    lon - (i.cos() * u.sin()).atan2(u.cos())
}
