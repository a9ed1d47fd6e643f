//! The Sun's apparent position, low precision (docs/physics.md §8.1): the Astronomical
//! Almanac's / Meeus's (1998, ch. 25, "low accuracy") series, good to about 0.01° from 1950 to
//! 2050 — the accuracy that sun-tracking arrays, eclipses and radiation pressure need. Groundwork
//! for issue 14 part 1 (sun-tracking arrays along the orbit) and issue 15 (perigee passes).

use glam::DVec3;

/// The Sun seen from the Earth's centre at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunPosition {
    /// Apparent ecliptic longitude λ \[deg\], 0…360 (mean equinox of date).
    pub longitude_deg: f64,
    /// Apparent right ascension α \[deg\], 0…360.
    pub right_ascension_deg: f64,
    /// Apparent declination δ \[deg\].
    pub declination_deg: f64,
    /// Distance \[AU\].
    pub distance_au: f64,
    /// True obliquity of the ecliptic ε \[deg\].
    pub obliquity_deg: f64,
}

impl SunPosition {
    /// The unit vector to the Sun in the equatorial frame of date (x to the equinox, z to the
    /// celestial pole).
    pub fn direction(&self) -> DVec3 {
        let (sa, ca) = self.right_ascension_deg.to_radians().sin_cos();
        let (sd, cd) = self.declination_deg.to_radians().sin_cos();
        DVec3::new(cd * ca, cd * sa, sd)
    }
}

/// The Sun's apparent position at Julian Ephemeris Date `jde` (TT; UT differs by about a
/// minute, 0.0007° of solar longitude).
pub fn sun_position(jde: f64) -> SunPosition {
    let t = (jde - 2_451_545.0) / 36_525.0;
    let l0 = 280.46646 + 36_000.769_83 * t + 0.000_303_2 * t * t;
    let m = 357.52911 + 35_999.050_29 * t - 0.000_153_7 * t * t;
    let e = 0.016_708_634 - 0.000_042_037 * t - 0.000_000_126_7 * t * t;
    let mr = m.to_radians();
    let c = (1.914_602 - 0.004_817 * t - 0.000_014 * t * t) * mr.sin()
        + (0.019_993 - 0.000_101 * t) * (2.0 * mr).sin()
        + 0.000_289 * (3.0 * mr).sin();
    let true_longitude = l0 + c;
    let nu = (m + c).to_radians();
    let distance_au = 1.000_001_018 * (1.0 - e * e) / (1.0 + e * nu.cos());
    // Nutation in longitude and aberration, to first order.
    let omega = (125.04 - 1_934.136 * t).to_radians();
    let lambda = true_longitude - 0.00569 - 0.00478 * omega.sin();
    let eps0 = 23.0
        + 26.0 / 60.0
        + (21.448 - 46.8150 * t - 0.00059 * t * t + 0.001_813 * t * t * t) / 3600.0;
    let eps = eps0 + 0.00256 * omega.cos();
    let (sl, cl) = lambda.to_radians().sin_cos();
    let (se, ce) = eps.to_radians().sin_cos();
    let alpha = (ce * sl).atan2(cl).to_degrees().rem_euclid(360.0);
    let delta = (se * sl).asin().to_degrees();
    SunPosition {
        longitude_deg: lambda.rem_euclid(360.0),
        right_ascension_deg: alpha,
        declination_deg: delta,
        distance_au,
        obliquity_deg: eps,
    }
}

/// The Julian Date of a calendar date and time (`--date`'s fields; Gregorian calendar).
pub fn julian_date(year: i64, month: u32, day: u32, hour: u32, minute: u32, second: f64) -> f64 {
    nrlmsise00::drivers::mjd(year, month, day, hour, minute, second) + 2_400_000.5
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Meeus (1998), Example 25.a: 1992 October 13.0 TD. The low-accuracy series gives
    /// λ = 199.90895°, α = 198.38083°, δ = −7.78507°, R = 0.99766 AU, ε = 23.43999° (printed to
    /// these digits); the full VSOP87 theory (Example 25.b) α = 198.378178°, δ = −7.783872°,
    /// which the series meets to 0.01°.
    #[test]
    fn meeus_example_25a() {
        let jde = julian_date(1992, 10, 13, 0, 0, 0.0);
        assert_eq!(jde, 2_448_908.5);
        let s = sun_position(jde);
        for (got, want, tol, what) in [
            (s.longitude_deg, 199.90895, 1e-5, "λ"),
            (s.right_ascension_deg, 198.38083, 1e-5, "α"),
            (s.declination_deg, -7.78507, 1e-5, "δ"),
            (s.distance_au, 0.99766, 1e-5, "R"),
            (s.obliquity_deg, 23.43999, 1e-5, "ε"),
            (s.right_ascension_deg, 198.378178, 0.01, "α vs VSOP87"),
            (s.declination_deg, -7.783872, 0.01, "δ vs VSOP87"),
        ] {
            assert!((got - want).abs() < tol, "{what}: {got} vs {want}");
        }
        let d = s.direction();
        assert!((d.length() - 1.0).abs() < 1e-15);
        assert!((d.z.asin().to_degrees() - s.declination_deg).abs() < 1e-12);
    }

    /// Equinoxes and solstices of 2024 (Astronomical Almanac: March 20 03:06, June 20 20:51,
    /// September 22 12:44, December 21 09:20 UT): λ = 0°, 90°, 180°, 270° there, to 0.01°, and
    /// the declination ±ε at the solstices.
    #[test]
    fn equinoxes_and_solstices_of_2024() {
        for (month, day, hour, minute, lambda) in [
            (3, 20, 3, 6, 0.0),
            (6, 20, 20, 51, 90.0),
            (9, 22, 12, 44, 180.0),
            (12, 21, 9, 20, 270.0),
        ] {
            // TT = UT + 69 s in 2024.
            let s = sun_position(julian_date(2024, month, day, hour, minute, 69.0));
            let diff = (s.longitude_deg - lambda + 180.0).rem_euclid(360.0) - 180.0;
            assert!(diff.abs() < 0.01, "{month}/{day}: λ = {}", s.longitude_deg);
            if lambda == 90.0 || lambda == 270.0 {
                let want = if lambda == 90.0 {
                    s.obliquity_deg
                } else {
                    -s.obliquity_deg
                };
                assert!(
                    (s.declination_deg - want).abs() < 1e-3,
                    "{}",
                    s.declination_deg
                );
            }
        }
    }
}
