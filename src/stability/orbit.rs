//! One circular orbit with sun-tracking solar arrays (thesis §5.3.2–5.3.3, §5.4.2;
//! docs/physics.md §9.3): the orbit's geometry in the equatorial frame of date, the Sun and the
//! Earth's cylindrical shadow, the one-axis tracking angle of each array, and along the orbit the
//! aerodynamic torque, the momentum it accumulates and the drag of tracking vs feathered arrays.
//!
//! Frames: ECI is the equatorial frame of date (x to the equinox, z to the pole); the orbital
//! frame is x along track, y along the negative orbit normal, z nadir (§9); the body frame is the
//! orbital frame turned by the attitude offsets (yaw ψ about z, then pitch θ about y, then roll φ
//! about x). All angles are radians here; lengths m, times s, torques N·m, momenta N·m·s.

use crate::aero::Reference;
use crate::database::Case;
use crate::error::{Error, Result};
use crate::frames::FlowAngles;
use crate::gsi::PanelLaw;
use crate::mesh::{Drive, Panels};
use crate::stability::dumping::ShadowBuilder;
use glam::{DMat3, DVec3};
use std::f64::consts::{PI, TAU};

pub use crate::orbit::{gmst, in_shadow, raan_from_ltan, CircularOrbit};

/// The attitude offsets from the orbital frame \[rad\]: roll φ, pitch θ, yaw ψ (3-2-1).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Offsets {
    /// Roll φ about x \[rad\].
    pub roll: f64,
    /// Pitch θ about y \[rad\].
    pub pitch: f64,
    /// Yaw ψ about z \[rad\].
    pub yaw: f64,
}

impl Offsets {
    /// The matrix taking orbital-frame components to body components,
    /// `R_x(φ)ᵀ R_y(θ)ᵀ R_z(ψ)ᵀ` for the frame turned by ψ, θ, φ in turn.
    pub fn body_from_orbital(&self) -> DMat3 {
        (DMat3::from_rotation_z(self.yaw)
            * DMat3::from_rotation_y(self.pitch)
            * DMat3::from_rotation_x(self.roll))
        .transpose()
    }
}

/// The angle \[rad\] about a unit hinge axis `k` that turns a normal `n0` (⟂ `k`) closest to
/// the Sun `s` (all body frame): `θ* = atan2((k × n0)·s, n0·s)`; the cosine of the sun incidence
/// there is the length of `s`'s projection on the plane ⟂ `k`.
pub fn tracking_angle(k: DVec3, n0: DVec3, s: DVec3) -> (f64, f64) {
    let (a, b) = (n0.dot(s), k.cross(n0).dot(s));
    (b.atan2(a), a.hypot(b))
}

/// The angle \[rad\] about `k` that puts the normal `n0` edge-on to the flow `u` (the one of the
/// two nearer to `near`): `n(θ)·u = 0`.
pub fn feather_angle(k: DVec3, n0: DVec3, u: DVec3, near: f64) -> f64 {
    let (a, b) = (n0.dot(u), k.cross(n0).dot(u));
    let t = (-a).atan2(b);
    let wrap = |x: f64| (x + PI).rem_euclid(TAU) - PI;
    if wrap(t - near).abs() <= wrap(t + PI - near).abs() {
        t
    } else {
        wrap(t + PI)
    }
}

/// What the arrays do in the Earth's shadow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Night {
    /// Keep tracking the (hidden) Sun's direction.
    Track,
    /// Turn edge-on to the flow (least drag).
    Feather,
    /// Hold the angle of the last sunlit position.
    Hold,
}

impl Night {
    /// The name, as the command line and case files spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Track => "track",
            Self::Feather => "feather",
            Self::Hold => "hold",
        }
    }
}

impl std::str::FromStr for Night {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "track" => Ok(Self::Track),
            "feather" => Ok(Self::Feather),
            "hold" => Ok(Self::Hold),
            _ => Err(Error::parameter("night", s, "track, feather or hold")),
        }
    }
}

/// A sun-tracking array: the part it moves and its sun-facing normal at θ = 0 (body frame, ⟂ the
/// hinge axis).
#[derive(Clone, Debug)]
pub struct TrackedArray {
    /// The panels and hinge.
    pub drive: Drive,
    /// The cell side's normal at θ = 0, body frame (unit, ⟂ `drive.axis`).
    pub sun_face: DVec3,
}

/// The aerodynamics of the body: panels, laws at the reference gas, reference quantities, and the
/// shadow method for each turned geometry.
pub struct Aero<'a> {
    /// The panels at θ = 0.
    pub panels: &'a Panels,
    /// The laws (the orbit's reference gas: coefficients at its speed ratio; q varies).
    pub laws: &'a [PanelLaw],
    /// Reference area, length and point.
    pub reference: Reference,
    /// Builds the shadow method of a turned geometry.
    pub shadow: &'a ShadowBuilder<'a>,
}

/// The run's inputs.
#[derive(Clone, Debug)]
pub struct OrbitSetup {
    /// The orbit.
    pub orbit: CircularOrbit,
    /// The Sun direction (unit, ECI), held for the orbit (it moves 0.07° in 100 min).
    pub sun: DVec3,
    /// The arrays.
    pub arrays: Vec<TrackedArray>,
    /// Attitude offsets from the orbital frame.
    pub offsets: Offsets,
    /// Offset of each array from sun pointing \[rad\] (times each drive's sense: opposite senses
    /// make it differential).
    pub track_offset: f64,
    /// What the arrays do in eclipse.
    pub night: Night,
    /// Positions around the orbit (equally spaced in argument of latitude from the node).
    pub positions: usize,
}

/// One position along the orbit.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OrbitPoint {
    /// Argument of latitude \[deg\].
    pub u_deg: f64,
    /// Time from the node \[s\].
    pub t_s: f64,
    /// Geocentric latitude and longitude (at the epoch's Earth rotation) \[deg\].
    pub lat_deg: f64,
    /// Longitude \[deg east\].
    pub lon_deg: f64,
    /// In sunlight.
    pub sunlit: bool,
    /// Each array's angle θ \[deg\].
    pub theta_deg: Vec<f64>,
    /// The first array's sun incidence (normal to Sun) \[deg\] (90: edge-on; > 90: cells away);
    /// `None` (and no `incidence_deg` key or column) when no array tracks the Sun.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub incidence_deg: Option<f64>,
    /// Flow angles \[deg\].
    pub alpha_deg: f64,
    /// Sideslip \[deg\].
    pub beta_deg: f64,
    /// Dynamic pressure \[Pa\].
    pub q_pa: f64,
    /// Aerodynamic torque, body axes \[N·m\].
    pub torque_nm: [f64; 3],
    /// Momentum accumulated from the node (trapezoidal rule), body axes \[N·m·s\].
    pub momentum_nms: [f64; 3],
    /// Drag \[N\].
    pub drag_n: f64,
    /// Drag with the arrays feathered at the same attitude \[N\].
    pub drag_feathered_n: f64,
}

/// One orbit: the points and the sums.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OrbitRun {
    /// The points, from the node.
    pub points: Vec<OrbitPoint>,
    /// Period \[s\].
    pub period_s: f64,
    /// Sun elevation over the orbit plane \[deg\].
    pub sun_beta_deg: f64,
    /// The eclipse fraction's closed form ([`CircularOrbit::eclipse_fraction`]).
    pub eclipse_fraction: f64,
    /// The share of positions in shadow.
    pub eclipse_fraction_sampled: f64,
    /// Momentum per orbit, body axes \[N·m·s\]: the periodic trapezoidal integral of the torque.
    pub momentum_per_orbit_nms: [f64; 3],
    /// Mean drag with the arrays as flown \[N\].
    pub mean_drag_n: f64,
    /// Mean drag with the arrays feathered \[N\].
    pub mean_drag_feathered_n: f64,
}

/// The sums of one orbit of `points` spaced `dt` \[s\]: the periodic trapezoidal rule (every
/// interval's mean of its ends, the last closing on the first: for a periodic function this is
/// the rectangle rule, spectrally accurate), written into each point's `momentum_nms`.
pub fn accumulate(points: &mut [OrbitPoint], dt: f64) -> [f64; 3] {
    let n = points.len();
    let mut h = [0.0; 3];
    for k in 0..n {
        points[k].momentum_nms = h;
        let (a, b) = (points[k].torque_nm, points[(k + 1) % n].torque_nm);
        for i in 0..3 {
            h[i] += 0.5 * (a[i] + b[i]) * dt;
        }
    }
    h
}

/// Positions around the orbit: 2 … 100000.
pub fn check_positions(n: usize) -> Result<()> {
    if (2..=100_000).contains(&n) {
        Ok(())
    } else {
        Err(Error::parameter(
            "positions",
            n,
            "2 to 100000 positions around the orbit",
        ))
    }
}

/// Flies one orbit: at each position the orbit's geometry, the Sun (and shadow), the arrays'
/// tracking (or night) angles plus the offset, the co-rotating wind in body axes, `q` from
/// `dynamic_pressure(u, lat, lon)` \[Pa\], the torque `q A_ref L_ref C_M` and drag
/// `q A_ref C_D`, and the drag with the arrays feathered; then the momentum per orbit.
pub fn fly(
    setup: &OrbitSetup,
    aero: &Aero<'_>,
    dynamic_pressure: &(dyn Fn(f64, f64, f64) -> Result<f64> + Sync),
    epoch_gmst: f64,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<OrbitRun> {
    let o = &setup.orbit;
    check_positions(setup.positions)?;
    let n = setup.positions;
    let (period, dt) = (o.period(), o.period() / n as f64);
    let body_from_orbital = setup.offsets.body_from_orbital();
    let r = &aero.reference;
    // The arrays turned to their angles, and the coefficients there.
    let evaluate = |thetas: &[f64], angles: FlowAngles| -> Result<crate::aero::Coefficients> {
        let mut moved = aero.panels.clone();
        for (a, &t) in setup.arrays.iter().zip(thetas) {
            moved.rotate(&a.drive.panels, a.drive.axis, a.drive.point, t);
        }
        let shadow = (aero.shadow)(&moved)?;
        Case {
            panels: &moved,
            laws: aero.laws.to_vec(),
            shadow: shadow.as_ref(),
            reference: *r,
        }
        .evaluate(angles)
    };
    // Geometry, Sun and tracking first, so that `hold` can look back to the last sunlit angle.
    struct Where {
        u: f64,
        sunlit: bool,
        sun_body: DVec3,
        flow_body: DVec3,
        angles: FlowAngles,
        track: Vec<f64>,
        lat: f64,
        lon: f64,
    }
    let at: Vec<Where> = (0..n)
        .map(|k| {
            let u = TAU * k as f64 / n as f64;
            let frame = body_from_orbital * o.orbital_frame(u);
            let rpos = o.position(u);
            let v_b = frame * o.relative_velocity(u);
            let sun_body = frame * setup.sun;
            let track = setup
                .arrays
                .iter()
                .map(|a| tracking_angle(a.drive.axis, a.sun_face, sun_body).0)
                .collect();
            Where {
                u,
                sunlit: !in_shadow(rpos, setup.sun),
                sun_body,
                flow_body: -v_b.normalize(),
                angles: FlowAngles::from_velocity_body(v_b),
                track,
                lat: (rpos.z / rpos.length()).asin(),
                lon: rpos.y.atan2(rpos.x) - epoch_gmst,
            }
        })
        .collect();
    // The last sunlit position at or before each one (cyclically), in two passes.
    let mut last_sunlit: Vec<Option<usize>> = vec![None; n];
    let mut seen = None;
    for k in (0..2 * n).map(|k| k % n) {
        if at[k].sunlit {
            seen = Some(k);
        }
        last_sunlit[k] = seen;
    }
    let mut points = Vec::with_capacity(n);
    for (k, w) in at.iter().enumerate() {
        crate::interrupt::check()?;
        let feathered: Vec<f64> = setup
            .arrays
            .iter()
            .zip(&w.track)
            .map(|(a, &t)| feather_angle(a.drive.axis, a.sun_face, w.flow_body, t))
            .collect();
        let base: Vec<f64> = if w.sunlit {
            w.track.clone()
        } else {
            match setup.night {
                Night::Track => w.track.clone(),
                Night::Feather => feathered.clone(),
                Night::Hold => match last_sunlit[k] {
                    Some(j) => at[j].track.clone(),
                    None => w.track.clone(),
                },
            }
        };
        // The offset applies where the arrays follow the Sun (not when feathered at night).
        let feather_night = !w.sunlit && setup.night == Night::Feather;
        let thetas: Vec<f64> = setup
            .arrays
            .iter()
            .zip(&base)
            .map(|(a, &t)| {
                if feather_night {
                    t
                } else {
                    t + a.drive.sense * setup.track_offset
                }
            })
            .collect();
        let incidence = setup.arrays.first().map(|a| {
            let k_axis = a.drive.axis;
            let nrm = a.sun_face * thetas[0].cos() + k_axis.cross(a.sun_face) * thetas[0].sin();
            nrm.dot(w.sun_body).clamp(-1.0, 1.0).acos().to_degrees()
        });
        let q = dynamic_pressure(w.u, w.lat, w.lon)?;
        let c = evaluate(&thetas, w.angles)?;
        // Feathered at night, the arrays already are: one geometry, one evaluation.
        let cf = if thetas == feathered {
            c
        } else {
            evaluate(&feathered, w.angles)?
        };
        let m = q * r.area * r.length;
        points.push(OrbitPoint {
            u_deg: 360.0 * k as f64 / n as f64,
            t_s: k as f64 * dt,
            lat_deg: w.lat.to_degrees(),
            lon_deg: (w.lon.to_degrees() + 180.0).rem_euclid(360.0) - 180.0,
            sunlit: w.sunlit,
            theta_deg: thetas.iter().map(|t| t.to_degrees()).collect(),
            incidence_deg: incidence,
            alpha_deg: w.angles.alpha.to_degrees(),
            beta_deg: w.angles.beta.to_degrees(),
            q_pa: q,
            torque_nm: [m * c.cmx, m * c.cmy, m * c.cmz],
            momentum_nms: [0.0; 3],
            drag_n: q * r.area * c.cd,
            drag_feathered_n: q * r.area * cf.cd,
        });
        progress(k + 1);
    }
    let h = accumulate(&mut points, dt);
    let mean = |f: &dyn Fn(&OrbitPoint) -> f64| points.iter().map(f).sum::<f64>() / n as f64;
    Ok(OrbitRun {
        period_s: period,
        sun_beta_deg: o.sun_beta(setup.sun).to_degrees(),
        eclipse_fraction: o.eclipse_fraction(setup.sun),
        eclipse_fraction_sampled: at.iter().filter(|w| !w.sunlit).count() as f64 / n as f64,
        momentum_per_orbit_nms: h,
        mean_drag_n: mean(&|p| p.drag_n),
        mean_drag_feathered_n: mean(&|p| p.drag_feathered_n),
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::R_EARTH;

    fn orbit(h_km: f64, i_deg: f64, raan_deg: f64) -> CircularOrbit {
        CircularOrbit {
            altitude_m: h_km * 1e3,
            inclination: i_deg.to_radians(),
            raan: raan_deg.to_radians(),
        }
    }

    /// The orbit's geometry: |r| = R_E + h, v ⟂ r with |v| = n r, the node on the x–y plane at
    /// Ω, the highest latitude = i, and the orbital frame right-handed with z nadir, x along v.
    #[test]
    fn geometry_of_a_circular_orbit() {
        let o = orbit(400.0, 51.6, 30.0);
        for k in 0..12 {
            let u = TAU * k as f64 / 12.0;
            let (r, v) = (o.position(u), o.velocity(u));
            assert!((r.length() - o.radius()).abs() < 1e-6);
            assert!(r.dot(v).abs() < 1e-3 * o.radius());
            assert!((v.length() - o.rate() * o.radius()).abs() < 1e-9);
            let f = o.orbital_frame(u);
            let (x, y, z) = (f.row(0), f.row(1), f.row(2));
            assert!((x.cross(y) - z).length() < 1e-12);
            assert!((z + r.normalize()).length() < 1e-12);
            assert!((x - v.normalize()).length() < 1e-12);
        }
        let node = o.position(0.0);
        assert!(node.z.abs() < 1e-6);
        assert!((node.y.atan2(node.x) - 30f64.to_radians()).abs() < 1e-12);
        let top = o.position(PI / 2.0);
        assert!(((top.z / top.length()).asin() - 51.6f64.to_radians()).abs() < 1e-12);
        // The period at 400 km: 2π sqrt(r³/μ) = 5553.6 s.
        assert!((o.period() - 5553.6).abs() < 0.1, "{}", o.period());
    }

    /// The eclipse fraction of a circular orbit: sampled with the cylinder test at 100,000
    /// positions it equals the closed form to 2e-5, for Sun elevations from 0 to past the
    /// eclipse-free limit asin(R_E/r); at β_s = 0 it is asin(R_E/r)/π (0.3901 at 400 km: 36.1 of 92.6 min).
    #[test]
    fn eclipse_fraction_matches_its_closed_form() {
        let o = orbit(400.0, 0.0, 0.0);
        let limit = (R_EARTH / o.radius()).asin();
        assert!((o.eclipse_fraction(DVec3::X) - limit / PI).abs() < 1e-12);
        assert!((limit / PI - 0.3901).abs() < 1e-4, "{}", limit / PI);
        let n = 100_000;
        for b in [0.0, 20.0, 50.0, 69.0, 71.0, 85.0] {
            let b: f64 = f64::to_radians(b);
            let sun = DVec3::new(b.cos(), 0.0, b.sin());
            let shadow = (0..n)
                .filter(|&k| in_shadow(o.position(TAU * k as f64 / n as f64), sun))
                .count() as f64
                / n as f64;
            let f = o.eclipse_fraction(sun);
            assert!(
                (shadow - f).abs() < 2e-5,
                "β_s = {b}: sampled {shadow}, closed {f}"
            );
            if b > limit {
                assert_eq!(f, 0.0);
            }
        }
    }

    /// The tracking angle turns the normal onto the Sun's projection, and the feather angle puts
    /// it edge-on to the flow.
    #[test]
    fn tracking_and_feathering_angles() {
        let (k, n0) = (DVec3::Y, DVec3::NEG_Z);
        for a in [-170.0f64, -60.0, 0.0, 35.0, 120.0] {
            let t = a.to_radians();
            let s = (DVec3::new(-t.sin(), 0.3, -t.cos())).normalize();
            let (th, c) = tracking_angle(k, n0, s);
            let n = n0 * th.cos() + k.cross(n0) * th.sin();
            let proj = (s - k * k.dot(s)).normalize();
            assert!((n - proj).length() < 1e-12, "{a}: {n} vs {proj}");
            assert!((c - n.dot(s)).abs() < 1e-12);
            let u = DVec3::new(-t.cos(), 0.1, t.sin()).normalize();
            let f = feather_angle(k, n0, u, th);
            let nf = n0 * f.cos() + k.cross(n0) * f.sin();
            assert!(nf.dot(u).abs() < 1e-12);
        }
    }

    /// `accumulate` is the periodic trapezoidal rule: a torque `sin u` gives no momentum per
    /// orbit, a constant `c` gives `c P`.
    #[test]
    fn momentum_is_the_integral_of_the_torque() {
        let n = 36;
        let mut pts: Vec<OrbitPoint> = (0..n)
            .map(|k| {
                let u = TAU * k as f64 / n as f64;
                OrbitPoint {
                    u_deg: u.to_degrees(),
                    t_s: 0.0,
                    lat_deg: 0.0,
                    lon_deg: 0.0,
                    sunlit: true,
                    theta_deg: vec![],
                    incidence_deg: None,
                    alpha_deg: 0.0,
                    beta_deg: 0.0,
                    q_pa: 0.0,
                    torque_nm: [u.sin(), 2.0, (3.0 * u).cos()],
                    momentum_nms: [0.0; 3],
                    drag_n: 0.0,
                    drag_feathered_n: 0.0,
                }
            })
            .collect();
        let h = accumulate(&mut pts, 10.0);
        assert!(h[0].abs() < 1e-12 && h[2].abs() < 1e-12);
        assert!((h[1] - 2.0 * 10.0 * n as f64).abs() < 1e-9);
        assert_eq!(pts[0].momentum_nms, [0.0; 3]);
        assert!((pts[1].momentum_nms[1] - 20.0).abs() < 1e-12);
    }

    /// GMST at 1987 April 10, 0h UT is 13h 10m 46.3668s (Meeus Example 12.a).
    #[test]
    fn sidereal_time_of_meeus_example_12a() {
        let g = gmst(2_446_895.5).to_degrees() / 15.0;
        let want = 13.0 + 10.0 / 60.0 + 46.3668 / 3600.0;
        assert!((g - want).abs() * 3600.0 < 1e-3, "{g} h");
    }
}
