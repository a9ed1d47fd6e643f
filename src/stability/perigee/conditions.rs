//! Where the spacecraft flies: the conditions along the perigee arc (`PassConditions`, `Pass`
//! with NRLMSISE-00 sampled along it, `Quiet`), in the entry frame (docs/physics.md §9.5).

use super::*;

/// The environment at one time of the pass, in the entry frame.
#[derive(Clone, Copy, Debug)]
pub struct Conditions {
    /// Position \[m\].
    pub r: DVec3,
    /// Velocity relative to the co-rotating atmosphere \[m/s\].
    pub wind: DVec3,
    /// Dynamic pressure `½ ρ |wind|²` \[Pa\].
    pub q_dyn: f64,
    /// Altitude \[m\].
    pub altitude: f64,
    /// Unit vector to the Sun.
    pub sun: DVec3,
    /// Whether the spacecraft is in sunlight (cylindrical shadow).
    pub sunlit: bool,
    /// The orbital frame's turn since entry about the orbit normal \[rad\] (true anomaly change).
    pub turn: f64,
    /// Its rate `|r × v| / r²` \[rad/s\].
    pub turn_rate: f64,
}

/// Where the spacecraft flies: the conditions along the horizon `[t0, tf]` (s).
pub trait PassConditions: Sync {
    /// The horizon \[s\].
    fn span(&self) -> (f64, f64);
    /// The conditions at `t`.
    fn at(&self, t: f64) -> Conditions;
}

/// The perigee arc of an elliptic orbit below a ceiling, with NRLMSISE-00 density sampled
/// along it (`ln ρ` interpolated linearly between samples at most 0.5 s apart) and a fixed Sun.
pub struct Pass {
    /// The orbit.
    pub orbit: EllipticOrbit,
    /// Entry and exit times from perigee \[s\].
    pub t_entry: f64,
    /// Exit time \[s\].
    pub t_exit: f64,
    /// Entry frame axes in ECI (columns: x, y, z).
    pub entry_frame: DMat3,
    /// Sun direction, ECI.
    pub sun_eci: DVec3,
    r0: DVec3,
    normal: DVec3,
    ln_rho: Vec<f64>,
    dt: f64,
}

impl Pass {
    /// The arc of `orbit` below `ceiling_m` altitude; `density(t, altitude_m, lat_rad,
    /// lon_rad)` \[kg/m³\] is sampled along it (`gmst0` \[rad\] turns the Earth at perigee).
    pub fn new(
        orbit: EllipticOrbit,
        ceiling_m: f64,
        gmst0: f64,
        sun_eci: DVec3,
        density: &dyn Fn(f64, f64, f64, f64) -> Result<f64>,
    ) -> Result<Self> {
        let t_exit = orbit.arc_exit(ceiling_m)?;
        let t_entry = -t_exit;
        let (r0, v0) = orbit.state(t_entry);
        let entry_frame = crate::stability::pass::orbital_frame(r0, v0);
        let n = ((t_exit - t_entry) / 0.5).ceil() as usize + 1;
        let dt = (t_exit - t_entry) / (n - 1) as f64;
        let ln_rho = (0..n)
            .map(|k| {
                let t = t_entry + k as f64 * dt;
                let (r, _) = orbit.state(t);
                let lat = (r.z / r.length()).asin();
                let lon = r.y.atan2(r.x) - gmst0 - OMEGA_EARTH * t;
                let rho = density(t, r.length() - R_EARTH, lat, lon)?;
                if !(rho.is_finite() && rho > 0.0) {
                    return Err(Error::Input(format!(
                        "the atmosphere gave a density of {rho} kg/m³ at t = {t:.1} s"
                    )));
                }
                Ok(rho.ln())
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            orbit,
            t_entry,
            t_exit,
            entry_frame,
            sun_eci: sun_eci.normalize(),
            r0,
            normal: r0.cross(v0).normalize(),
            ln_rho,
            dt,
        })
    }

    /// The density at `t` \[kg/m³\].
    pub fn density(&self, t: f64) -> f64 {
        let x = ((t - self.t_entry) / self.dt).clamp(0.0, (self.ln_rho.len() - 1) as f64);
        let i = (x.floor() as usize).min(self.ln_rho.len() - 2);
        let f = x - i as f64;
        ((1.0 - f) * self.ln_rho[i] + f * self.ln_rho[i + 1]).exp()
    }
}

impl PassConditions for Pass {
    fn span(&self) -> (f64, f64) {
        (self.t_entry, self.t_exit)
    }

    fn at(&self, t: f64) -> Conditions {
        let (r, v) = self.orbit.state(t);
        let wind = v - DVec3::Z.cross(r) * OMEGA_EARTH;
        let to_entry = self.entry_frame.transpose();
        let turn = self.normal.dot(self.r0.cross(r)).atan2(self.r0.dot(r));
        Conditions {
            r: to_entry * r,
            wind: to_entry * wind,
            q_dyn: 0.5 * self.density(t) * wind.length_squared(),
            altitude: r.length() - R_EARTH,
            sun: to_entry * self.sun_eci,
            sunlit: !crate::stability::orbit::in_shadow(r, self.sun_eci),
            turn,
            turn_rate: r.cross(v).length() / r.length_squared(),
        }
    }
}

/// No environment over `[0, duration]`: no air, no gravity gradient (a far, fixed position), for
/// slews and the conservation checks.
pub struct Quiet {
    /// The horizon's length \[s\].
    pub duration: f64,
}

impl PassConditions for Quiet {
    fn span(&self) -> (f64, f64) {
        (0.0, self.duration)
    }
    fn at(&self, _t: f64) -> Conditions {
        Conditions {
            r: DVec3::new(0.0, 0.0, -1e12),
            wind: DVec3::X,
            q_dyn: 0.0,
            altitude: 1e12,
            sun: DVec3::X,
            sunlit: false,
            turn: 0.0,
            turn_rate: 0.0,
        }
    }
}
