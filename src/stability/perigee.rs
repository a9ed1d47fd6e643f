//! Perigee attitude manoeuvres during electric orbit raising (thesis ch. 6; docs/physics.md
//! §9.2, §9.6): a rigid body with reaction wheels through the perigee pass of a transfer orbit,
//! with aerodynamic torques from a smooth [`AeroTable`] and the gravity-gradient torque, steered
//! by the optimal control of [`crate::optimal`] to dump (or not gather) wheel momentum.
//!
//! Frames: the *entry frame* is the orbital frame at the arc's entry, held fixed in inertial
//! space (x along track, y = −orbit normal, z nadir); the state quaternion turns body vectors
//! into it. Body axes are the engine's (x forward, y right, z down): the nominal attitude has
//! the body axes on the orbital frame's. SI units; angles in radians.

use glam::{DMat3, DQuat, DVec3};

use super::pass::EllipticOrbit;
use crate::environment::{MU_EARTH, OMEGA_EARTH, R_EARTH};
use crate::error::{Error, Result};
use crate::optimal::{
    FinalTime, Gpm, Mesh, NlpSolver, Ocp, OcpBounds, OcpSolution, Scalar, SolverSettings,
};
use crate::table::AeroTable;

/// How far inside the table's α and β range the flow angles are held \[rad\] (1e-4 rad).
pub const TABLE_MARGIN: f64 = 1e-4;

/// How far beyond the table's α/β/hinge range the model continues the edge linearly \[rad\]
/// (1°): room for the polynomials between collocation points and for the re-flight; the path
/// constraints keep the collocation points themselves inside.
pub const EDGE_SLACK: f64 = 0.017_453_292_519_943_295;

/// RK4 steps of the nominal pass that starts every solve and is reported beside it.
pub const NOMINAL_STEPS: usize = 2000;

/// The re-flight tolerance: RK4 flying the interpolated optimal control and the collocation
/// agree on the quaternion (1e-4 ≈ 0.01° of attitude) and on the wheel momenta (relative to the
/// limit) to this at every interval end.
pub const REFLIGHT_TOL: f64 = 1e-4;

/// A wheel set: unit spin axes in body axes and per-wheel limits.
#[derive(Clone, Debug)]
pub struct Wheels {
    /// Spin axes (body, unit).
    pub axes: Vec<DVec3>,
    /// Momentum limit per wheel \[N·m·s\].
    pub h_max: f64,
    /// Torque limit per wheel \[N·m\].
    pub tau_max: f64,
}

impl Wheels {
    /// Three wheels on the body axes.
    pub fn orthogonal(h_max: f64, tau_max: f64) -> Result<Self> {
        Self::checked(vec![DVec3::X, DVec3::Y, DVec3::Z], h_max, tau_max)
    }

    /// Four wheels in a pyramid about body z: axes `(cos β cos φ_k, cos β sin φ_k, sin β)`,
    /// `φ_k = 45° + 90° k`, `β` the elevation (35.26° gives equal capacity on every axis).
    pub fn pyramid(elevation: f64, h_max: f64, tau_max: f64) -> Result<Self> {
        if !(elevation.is_finite() && elevation > 0.0 && elevation < std::f64::consts::FRAC_PI_2) {
            return Err(Error::parameter(
                "pyramid_deg",
                elevation.to_degrees(),
                "an elevation between 0 and 90 degrees (exclusive)",
            ));
        }
        let axes = (0..4)
            .map(|k| {
                let phi = (45.0 + 90.0 * k as f64).to_radians();
                DVec3::new(
                    elevation.cos() * phi.cos(),
                    elevation.cos() * phi.sin(),
                    elevation.sin(),
                )
            })
            .collect();
        Self::checked(axes, h_max, tau_max)
    }

    fn checked(axes: Vec<DVec3>, h_max: f64, tau_max: f64) -> Result<Self> {
        for (flag, v) in [("wheel_momentum", h_max), ("wheel_torque", tau_max)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::parameter(flag, v, "a positive limit per wheel"));
            }
        }
        Ok(Self {
            axes,
            h_max,
            tau_max,
        })
    }

    /// Number of wheels.
    pub fn n(&self) -> usize {
        self.axes.len()
    }

    /// `A w` (body axes) for per-wheel values `w` (momenta or torques).
    pub fn body<S: Scalar>(&self, w: &[S]) -> [S; 3] {
        let mut out = [S::cst(0.0); 3];
        for (a, &v) in self.axes.iter().zip(w) {
            for (o, c) in out.iter_mut().zip(a.to_array()) {
                if c != 0.0 {
                    *o = *o + v * c;
                }
            }
        }
        out
    }

    /// The least-norm per-wheel values `A⁺ b = Aᵀ (A Aᵀ)⁻¹ b` for a body vector `b`.
    pub fn distribute(&self, b: DVec3) -> Vec<f64> {
        let aat = self.axes.iter().fold(DMat3::ZERO, |m, a| m + outer(*a, *a));
        let y = aat.inverse() * b;
        self.axes.iter().map(|a| a.dot(y)).collect()
    }
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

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
        let entry_frame = super::pass::orbital_frame(r0, v0);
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
            sunlit: !super::orbit::in_shadow(r, self.sun_eci),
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

/// The aerodynamic model: a table about the centre of mass.
#[derive(Clone, Copy)]
pub struct AeroModel<'a> {
    /// Coefficients over α, β\[, the array angle\].
    pub table: &'a AeroTable,
}

/// The spacecraft: inertia about the centre of mass (body axes), wheels, torques on.
pub struct Spacecraft<'a> {
    /// Inertia \[kg·m²\] (body axes, about the centre of mass), wheels' included.
    pub inertia: DMat3,
    /// The wheels.
    pub wheels: Wheels,
    /// Aerodynamic torque from this table, or none.
    pub aero: Option<AeroModel<'a>>,
    /// The gravity-gradient torque on or off.
    pub gravity_gradient: bool,
}

/// What the manoeuvre minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Cost {
    /// `½ |h_w(t_f)|²`: the momentum left at exit (momentum dumped).
    Final,
    /// `½ ∫ |h_w|² dt / T`: the momentum carried through the pass.
    Integral,
    /// `max_{i,t} |h_{w,i}|`: the peak wheel momentum.
    Peak,
    /// `½ ∫ |τ_w|² dt`: control effort (slews).
    Effort,
}

impl std::str::FromStr for Cost {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "final" => Ok(Self::Final),
            "integral" => Ok(Self::Integral),
            "peak" => Ok(Self::Peak),
            "effort" => Ok(Self::Effort),
            _ => Err(Error::parameter(
                "cost",
                s,
                "final (momentum left at exit), integral, peak or effort",
            )),
        }
    }
}

/// A rotating array whose angle the manoeuvre may choose.
#[derive(Clone, Copy, Debug)]
pub struct FreeArray {
    /// The hinge axis (body, unit; the table's hinge angle turns about it, right-handed).
    pub axis: DVec3,
    /// The cells' normal at angle 0 (body, unit, ⟂ axis).
    pub normal: DVec3,
    /// The angle's range \[rad\] (within the table's hinge axis).
    pub range: (f64, f64),
    /// The most rate \[rad/s\].
    pub rate_max: f64,
    /// The least `cos` of the Sun's incidence on the cells while in sunlight (−1: none).
    pub sun_floor: f64,
}

/// The array's angle: fixed, or a state with its rate as a control.
#[derive(Clone, Copy, Debug)]
pub enum ArrayAngle {
    /// Held \[rad\] (the table's hinge value, when it has a hinge axis).
    Fixed(f64),
    /// Free, starting at `start` \[rad\].
    Free {
        /// The drive.
        array: FreeArray,
        /// The angle at entry \[rad\].
        start: f64,
    },
}

/// Attitude and rate at the horizon's ends (entry frame, body rates \[rad/s\]).
#[derive(Clone, Copy, Debug)]
pub struct Ends {
    /// Body-to-entry quaternion at entry.
    pub q0: DQuat,
    /// Body rates at entry.
    pub w0: DVec3,
    /// At exit.
    pub qf: DQuat,
    /// Body rates at exit.
    pub wf: DVec3,
}

/// The nominal attitude at `c`: body axes on the orbital frame, turning with it.
pub fn nominal(c: &Conditions) -> (DQuat, DVec3) {
    // The orbital frame turns about −y (the orbit normal is −y) by `turn`.
    (
        DQuat::from_rotation_y(-c.turn),
        DVec3::new(0.0, -c.turn_rate, 0.0),
    )
}

impl Ends {
    /// Nominal pointing at both ends of `pass`.
    pub fn nominal(pass: &dyn PassConditions) -> Self {
        let (t0, tf) = pass.span();
        let (q0, w0) = nominal(&pass.at(t0));
        let (qf, wf) = nominal(&pass.at(tf));
        Self { q0, w0, qf, wf }
    }
}

/// A perigee manoeuvre: spacecraft, pass, cost, limits, array and ends.
pub struct Manoeuvre<'a> {
    /// The spacecraft.
    pub craft: &'a Spacecraft<'a>,
    /// The pass.
    pub pass: &'a dyn PassConditions,
    /// The cost.
    pub cost: Cost,
    /// Weight of `½ ∫ |τ_w/τ_max|² dt / T` added to costs other than effort (regularises
    /// singular arcs; 0 allowed).
    pub effort_weight: f64,
    /// Wheel momenta at entry \[N·m·s\].
    pub h0: Vec<f64>,
    /// The most body rate per axis \[rad/s\].
    pub rate_max: f64,
    /// The array.
    pub array: ArrayAngle,
    /// Attitudes at the ends.
    pub ends: Ends,
}

/// State layout: q (4), ω/ω_s (3), h/h_max (n), \[δ\], \[peak\]; controls τ/τ_max (n), \[δ̇/δ̇_max\].
struct Layout {
    n: usize,
    delta: Option<usize>,
    peak: Option<usize>,
    nx: usize,
    nu: usize,
    nc: usize,
    /// Path constraint rows: α, β (with aero), peak (n), sun (free array).
    c_alpha: Option<usize>,
    c_peak: Option<usize>,
    c_sun: Option<usize>,
}

/// The torques at a state (body axes \[N·m\]) and the flow angles \[rad\].
#[derive(Clone, Copy, Debug, Default)]
pub struct Torques {
    /// Aerodynamic.
    pub aero: [f64; 3],
    /// Gravity gradient.
    pub gravity: [f64; 3],
    /// α.
    pub alpha: f64,
    /// β.
    pub beta: f64,
}

impl<'a> Manoeuvre<'a> {
    fn layout(&self) -> Layout {
        let n = self.craft.wheels.n();
        let mut nx = 7 + n;
        let delta = matches!(self.array, ArrayAngle::Free { .. }).then(|| {
            nx += 1;
            nx - 1
        });
        let peak = (self.cost == Cost::Peak).then(|| {
            nx += 1;
            nx - 1
        });
        let nu = n + delta.is_some() as usize;
        let mut nc = 0;
        let mut take = |k: usize| {
            nc += k;
            nc - k
        };
        let c_alpha = self.craft.aero.is_some().then(|| take(2));
        let c_peak = peak.is_some().then(|| take(n));
        let c_sun = delta.is_some().then(|| take(1));
        Layout {
            n,
            delta,
            peak,
            nx,
            nu,
            nc,
            c_alpha,
            c_peak,
            c_sun,
        }
    }

    /// The rate scale ω_s \[rad/s\] (scaled rates are ω/ω_s).
    fn w_scale(&self) -> f64 {
        self.rate_max
    }

    fn horizon(&self) -> f64 {
        let (a, b) = self.pass.span();
        b - a
    }

    /// Checks the inputs.
    pub fn check(&self) -> Result<()> {
        let w = &self.craft.wheels;
        if self.h0.len() != w.n() {
            return Err(Error::parameter(
                "wheel_h0",
                format!("{:?}", self.h0),
                &format!("{} values, one per wheel [N·m·s]", w.n()),
            ));
        }
        if let Some(h) = self
            .h0
            .iter()
            .find(|h| !(h.is_finite() && h.abs() <= w.h_max))
        {
            return Err(Error::parameter(
                "wheel_h0",
                h,
                &format!("momenta within the wheels' limit ±{} N·m·s", w.h_max),
            ));
        }
        if !(self.rate_max.is_finite() && self.rate_max > 0.0) {
            return Err(Error::parameter(
                "rate_max",
                self.rate_max.to_degrees(),
                "a positive body-rate limit [deg/s]",
            ));
        }
        if !(self.effort_weight.is_finite() && self.effort_weight >= 0.0) {
            return Err(Error::parameter(
                "effort_weight",
                self.effort_weight,
                "a weight ≥ 0",
            ));
        }
        let j = self.craft.inertia;
        let sym = (j - j.transpose())
            .abs()
            .to_cols_array()
            .iter()
            .fold(0.0f64, |a, b| a.max(*b));
        let ev = symmetric_eigen(j);
        if sym
            > 1e-9
                * j.abs()
                    .to_cols_array()
                    .iter()
                    .fold(0.0f64, |a, b| a.max(*b))
            || ev.iter().any(|e| !(e.is_finite() && *e > 0.0))
            || ev[0] + ev[1] < ev[2] * (1.0 - 1e-12)
        {
            return Err(Error::parameter(
                "inertia",
                format!("{:?}", j.to_cols_array()),
                "a symmetric positive-definite inertia satisfying the triangle inequality [kg·m²]",
            ));
        }
        if let (Some(a), ArrayAngle::Free { array, start }) = (self.craft.aero, self.array) {
            if a.table.axes.len() != 3 {
                return Err(Error::parameter(
                    "array free",
                    "a table without a hinge axis",
                    "a table over α, β and the array's hinge angle",
                ));
            }
            let ax = &a.table.axes[2];
            let (lo, hi) = (ax.knots[0], *ax.knots.last().expect("knots"));
            let inside = array.range.0 >= lo - 1e-12
                && array.range.1 <= hi + 1e-12
                && array.range.0 < array.range.1
                && (array.range.0..=array.range.1).contains(&start);
            if !inside {
                return Err(Error::parameter(
                    "array_range",
                    format!(
                        "{}:{} (start {})",
                        array.range.0.to_degrees(),
                        array.range.1.to_degrees(),
                        start.to_degrees()
                    ),
                    &format!(
                        "a range inside the table's {} axis ({}° … {}°) holding the entry angle",
                        ax.name,
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                ));
            }
            if !(array.rate_max.is_finite() && array.rate_max > 0.0) {
                return Err(Error::parameter(
                    "array_rate",
                    array.rate_max.to_degrees(),
                    "a positive rate [deg/s]",
                ));
            }
        }
        if let (Some(a), ArrayAngle::Fixed(d)) = (self.craft.aero, self.array) {
            if a.table.axes.len() == 2 && d != 0.0 {
                return Err(Error::parameter(
                    "array_angle",
                    d.to_degrees(),
                    "0: the table has no hinge axis to turn the arrays on (sweep with `hinges`)",
                ));
            }
            if a.table.axes.len() == 3 {
                a.table.axes[2]
                    .weights(d)
                    .map_err(|e| Error::parameter("array_angle", d.to_degrees(), &e.to_string()))?;
            }
        }
        Ok(())
    }

    /// The torques and flow angles at state `x` (layout of this manoeuvre) and time `t`.
    fn torques<S: Scalar>(
        &self,
        t: f64,
        q: [S; 4],
        delta: Option<S>,
    ) -> Option<([S; 3], [S; 3], S, S)> {
        let c = self.pass.at(t);
        let n2 = q[0].sq() + q[1].sq() + q[2].sq() + q[3].sq();
        let zero = S::cst(0.0);
        let mut aero = [zero; 3];
        let mut gg = [zero; 3];
        let (mut alpha, mut beta) = (zero, zero);
        if self.craft.gravity_gradient {
            let nadir = rotate_back(q, (-c.r.normalize()).to_array());
            let o = nadir.map(|v| v / n2);
            let jo = mat_vec(self.craft.inertia, o);
            let k = 3.0 * MU_EARTH / c.r.length().powi(3);
            gg = cross(o, jo).map(|v| v * k);
        }
        if let Some(a) = self.craft.aero {
            let v = rotate_back(q, c.wind.to_array()).map(|v| v / n2);
            let speed = (v[0].sq() + v[1].sq() + v[2].sq()).sqrt();
            alpha = v[2].atan2(v[0]);
            beta = (v[1] / speed).asin();
            let mut args = vec![alpha, beta];
            let table = a.table;
            match (table.axes.len(), delta, self.array) {
                (3, Some(d), _) => args.push(d),
                (3, None, ArrayAngle::Fixed(d)) => args.push(S::cst(d)),
                _ => {}
            }
            // Up to EDGE_SLACK beyond the grid (between collocation points, and in the re-flight,
            // which the path constraints do not hold), the table's edge continues linearly.
            let mut x: Vec<f64> = args.iter().map(|s| s.value()).collect();
            let mut beyond = vec![0.0; x.len()];
            for ((v, b), ax) in x.iter_mut().zip(&mut beyond).zip(&table.axes) {
                let (lo, hi) = (ax.knots[0], *ax.knots.last().expect("knots"));
                let c = v.clamp(lo, hi);
                if (*v - c).abs() > EDGE_SLACK {
                    return None;
                }
                *b = *v - c;
                *v = c;
            }
            let (val, hess) = table.eval_second(&x).ok()?;
            let k = c.q_dyn * table.aref_m2 * table.lref_m;
            let m = args.len();
            for (axis, col) in [6usize, 7, 8].into_iter().enumerate() {
                let g: Vec<f64> = (0..m).map(|i| val.gradient[i][col]).collect();
                let mut h: Vec<f64> = (0..m * m).map(|i| hess[i][col]).collect();
                for (i, b) in beyond.iter().enumerate() {
                    if *b != 0.0 {
                        for j in 0..m {
                            h[i * m + j] = 0.0;
                            h[j * m + i] = 0.0;
                        }
                    }
                }
                let f = val.values[col] + g.iter().zip(&beyond).map(|(g, b)| g * b).sum::<f64>();
                aero[axis] = S::chain(&args, f, &g, &h) * k;
            }
        }
        Some((aero, gg, alpha, beta))
    }

    /// The aerodynamic and gravity-gradient torques and α, β along a state history.
    pub fn torques_at(&self, t: f64, x: &[f64]) -> Torques {
        let l = self.layout();
        let q = [x[0], x[1], x[2], x[3]];
        match self.torques(t, q, l.delta.map(|i| x[i])) {
            Some((aero, gravity, alpha, beta)) => Torques {
                aero,
                gravity,
                alpha,
                beta,
            },
            None => Torques::default(),
        }
    }

    /// The array angle of state `x` \[rad\].
    pub fn array_angle(&self, x: &[f64]) -> f64 {
        match (self.layout().delta, self.array) {
            (Some(i), _) => x[i],
            (None, ArrayAngle::Fixed(d)) => d,
            (None, ArrayAngle::Free { start, .. }) => start,
        }
    }
}

/// `Rᵀ(q) v` scaled by |q|² (the body components of an entry-frame vector for a unit q).
fn rotate_back<S: Scalar>(q: [S; 4], v: [f64; 3]) -> [S; 3] {
    // q* ⊗ (0, v) ⊗ q, written out.
    let [w, x, y, z] = q;
    let (a, b, c) = (v[0], v[1], v[2]);
    let r00 = w.sq() + x.sq() - y.sq() - z.sq();
    let r11 = w.sq() - x.sq() + y.sq() - z.sq();
    let r22 = w.sq() - x.sq() - y.sq() + z.sq();
    let r01 = (x * y - w * z) * 2.0;
    let r10 = (x * y + w * z) * 2.0;
    let r02 = (x * z + w * y) * 2.0;
    let r20 = (x * z - w * y) * 2.0;
    let r12 = (y * z - w * x) * 2.0;
    let r21 = (y * z + w * x) * 2.0;
    // (Rᵀ v)_i = Σ_j R_ji v_j.
    [
        r00 * a + r10 * b + r20 * c,
        r01 * a + r11 * b + r21 * c,
        r02 * a + r12 * b + r22 * c,
    ]
}

/// `R(q) v` for a unit q (body to entry frame).
fn rotate(q: DQuat, v: DVec3) -> DVec3 {
    q * v
}

fn cross<S: Scalar>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn mat_vec<S: Scalar>(m: DMat3, v: [S; 3]) -> [S; 3] {
    let c = m.to_cols_array_2d();
    let mut out = [S::cst(0.0); 3];
    for (i, o) in out.iter_mut().enumerate() {
        for (j, vj) in v.iter().enumerate() {
            let e = c[j][i];
            if e != 0.0 {
                *o = *o + *vj * e;
            }
        }
    }
    out
}

/// Eigenvalues (ascending) of a symmetric 3 × 3 matrix, closed form (trigonometric solution
/// of the characteristic cubic).
fn symmetric_eigen(m: DMat3) -> [f64; 3] {
    let a = m.to_cols_array_2d();
    let p1 = a[1][0].powi(2) + a[2][0].powi(2) + a[2][1].powi(2);
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p == 0.0 {
        return [q; 3];
    }
    let b = (m - DMat3::IDENTITY * q) * (1.0 / p);
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let mut e = [e1, 3.0 * q - e1 - e3, e3];
    e.sort_by(f64::total_cmp);
    e
}

impl Ocp for Manoeuvre<'_> {
    fn nx(&self) -> usize {
        self.layout().nx
    }
    fn nu(&self) -> usize {
        self.layout().nu
    }
    fn nc(&self) -> usize {
        self.layout().nc
    }

    fn bounds(&self) -> OcpBounds {
        let l = self.layout();
        let (t0, tf) = self.pass.span();
        let mut b = OcpBounds::free(l.nx, l.nu, t0, FinalTime::Fixed(tf));
        let ws = self.w_scale();
        let hm = self.craft.wheels.h_max;
        // States: quaternion components within ±1 (+ margin), rates, wheel momenta.
        for i in 0..4 {
            b.x.0[i] = -1.1;
            b.x.1[i] = 1.1;
        }
        for i in 4..7 {
            b.x.0[i] = -self.rate_max / ws;
            b.x.1[i] = self.rate_max / ws;
        }
        for i in 7..7 + l.n {
            b.x.0[i] = -1.0;
            b.x.1[i] = 1.0;
        }
        for i in 0..l.n {
            b.u.0[i] = -1.0;
            b.u.1[i] = 1.0;
        }
        let e = self.ends;
        let q0 = e.q0.to_array();
        let qf = e.qf.to_array();
        // glam's quaternions are (x, y, z, w); the state is (w, x, y, z).
        let (q0, qf) = ([q0[3], q0[0], q0[1], q0[2]], [qf[3], qf[0], qf[1], qf[2]]);
        // The exit attitude by three components: the kinematics keep |q| = 1, which fixes the
        // fourth (the largest, left free); fixing all four would repeat a condition and leave
        // the constraint Jacobian rank-deficient.
        let free = (0..4)
            .max_by(|&i, &j| qf[i].abs().total_cmp(&qf[j].abs()))
            .expect("four");
        for i in 0..4 {
            b.x0.0[i] = q0[i];
            b.x0.1[i] = q0[i];
            if i != free {
                b.xf.0[i] = qf[i];
                b.xf.1[i] = qf[i];
            } else if qf[i] > 0.0 {
                b.xf.0[i] = 0.0;
            } else {
                b.xf.1[i] = 0.0;
            }
        }
        for i in 0..3 {
            b.x0.0[4 + i] = e.w0[i] / ws;
            b.x0.1[4 + i] = e.w0[i] / ws;
            b.xf.0[4 + i] = e.wf[i] / ws;
            b.xf.1[4 + i] = e.wf[i] / ws;
        }
        for i in 0..l.n {
            b.x0.0[7 + i] = self.h0[i] / hm;
            b.x0.1[7 + i] = self.h0[i] / hm;
        }
        if let (Some(i), ArrayAngle::Free { array, start }) = (l.delta, self.array) {
            b.x.0[i] = array.range.0;
            b.x.1[i] = array.range.1;
            b.x0.0[i] = start;
            b.x0.1[i] = start;
            b.u.0[l.n] = -1.0;
            b.u.1[l.n] = 1.0;
        }
        if let Some(i) = l.peak {
            b.x.0[i] = 0.0;
            b.x.1[i] = 1.0;
        }
        b.path = (vec![f64::NEG_INFINITY; l.nc], vec![f64::INFINITY; l.nc]);
        if let (Some(r), Some(a)) = (l.c_alpha, self.craft.aero) {
            // A hair inside the grid, so that the re-flight of a control riding the table's
            // edge stays on the table.
            for k in 0..2 {
                let ax = &a.table.axes[k];
                b.path.0[r + k] = ax.knots[0] + TABLE_MARGIN;
                b.path.1[r + k] = *ax.knots.last().expect("knots") - TABLE_MARGIN;
            }
        }
        if let Some(r) = l.c_peak {
            for k in 0..l.n {
                b.path.0[r + k] = 0.0;
            }
        }
        if let Some(r) = l.c_sun {
            b.path.0[r] = 0.0;
        }
        b
    }

    fn dynamics<S: Scalar>(&self, t: S, x: &[S], u: &[S], dx: &mut [S]) -> bool {
        let l = self.layout();
        let ws = self.w_scale();
        let w = &self.craft.wheels;
        let q = [x[0], x[1], x[2], x[3]];
        let om = [x[4] * ws, x[5] * ws, x[6] * ws];
        let hw: Vec<S> = x[7..7 + l.n].iter().map(|&h| h * w.h_max).collect();
        let tw: Vec<S> = u[..l.n].iter().map(|&v| v * w.tau_max).collect();
        let hb = w.body(&hw);
        let tb = w.body(&tw);
        let Some((aero, gg, _, _)) = self.torques(t.value(), q, l.delta.map(|i| x[i])) else {
            return false;
        };
        let j = self.craft.inertia;
        let jw = mat_vec(j, om);
        let total = [jw[0] + hb[0], jw[1] + hb[1], jw[2] + hb[2]];
        let gyro = cross(om, total);
        let rhs = [
            aero[0] + gg[0] - gyro[0] - tb[0],
            aero[1] + gg[1] - gyro[1] - tb[1],
            aero[2] + gg[2] - gyro[2] - tb[2],
        ];
        let wdot = mat_vec(j.inverse(), rhs);
        for i in 0..3 {
            dx[4 + i] = wdot[i] / ws;
        }
        // q̇ = ½ q ⊗ (0, ω).
        let [qw, qx, qy, qz] = q;
        let [p, r, s] = om;
        dx[0] = (-(qx * p) - qy * r - qz * s) * 0.5;
        dx[1] = (qw * p + qy * s - qz * r) * 0.5;
        dx[2] = (qw * r - qx * s + qz * p) * 0.5;
        dx[3] = (qw * s + qx * r - qy * p) * 0.5;
        for i in 0..l.n {
            dx[7 + i] = u[i] * (w.tau_max / w.h_max);
        }
        if let (Some(i), ArrayAngle::Free { array, .. }) = (l.delta, self.array) {
            dx[i] = u[l.n] * array.rate_max;
        }
        if let Some(i) = l.peak {
            dx[i] = S::cst(0.0);
        }
        true
    }

    fn running_cost<S: Scalar>(&self, _t: S, x: &[S], u: &[S]) -> S {
        let l = self.layout();
        let big_t = self.horizon();
        let effort = u[..l.n].iter().fold(S::cst(0.0), |a, &v| a + v.sq()) * (0.5 / big_t);
        match self.cost {
            Cost::Effort => effort,
            Cost::Integral => {
                x[7..7 + l.n].iter().fold(S::cst(0.0), |a, &v| a + v.sq()) * (0.5 / big_t)
                    + effort * self.effort_weight
            }
            _ => effort * self.effort_weight,
        }
    }

    fn terminal_cost<S: Scalar>(&self, _tf: S, xf: &[S]) -> S {
        let l = self.layout();
        match self.cost {
            Cost::Final => xf[7..7 + l.n].iter().fold(S::cst(0.0), |a, &v| a + v.sq()) * 0.5,
            Cost::Peak => xf[l.peak.expect("peak state")],
            _ => S::cst(0.0),
        }
    }

    fn path<S: Scalar>(&self, t: S, x: &[S], _u: &[S], c: &mut [S]) -> bool {
        let l = self.layout();
        if let Some(r) = l.c_alpha {
            let q = [x[0], x[1], x[2], x[3]];
            let cnd = self.pass.at(t.value());
            let v = rotate_back(q, cnd.wind.to_array());
            let speed = (v[0].sq() + v[1].sq() + v[2].sq()).sqrt();
            c[r] = v[2].atan2(v[0]);
            c[r + 1] = (v[1] / speed).asin();
        }
        if let (Some(r), Some(p)) = (l.c_peak, l.peak) {
            for k in 0..l.n {
                c[r + k] = x[p] - x[7 + k].sq();
            }
        }
        if let (Some(r), Some(i), ArrayAngle::Free { array, .. }) = (l.c_sun, l.delta, self.array) {
            let cnd = self.pass.at(t.value());
            if cnd.sunlit {
                let q = [x[0], x[1], x[2], x[3]];
                let n2 = q[0].sq() + q[1].sq() + q[2].sq() + q[3].sq();
                let s = rotate_back(q, cnd.sun.to_array()).map(|v| v / n2);
                let (a, n0) = (array.axis, array.normal);
                let an = a.cross(n0);
                let (sd, cd) = (x[i].sin(), x[i].cos());
                // Rodrigues with n0 ⟂ a: n(δ) = n0 cos δ + (a × n0) sin δ.
                let nv = [
                    cd * n0.x + sd * an.x,
                    cd * n0.y + sd * an.y,
                    cd * n0.z + sd * an.z,
                ];
                c[r] = nv[0] * s[0] + nv[1] * s[1] + nv[2] * s[2] - array.sun_floor;
            } else {
                c[r] = S::cst(1.0);
            }
        }
        true
    }

    fn guess(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        let l = self.layout();
        let (q, w) = nominal(&self.pass.at(t));
        let mut x = vec![0.0; l.nx];
        let qa = q.to_array();
        x[..4].copy_from_slice(&[qa[3], qa[0], qa[1], qa[2]]);
        for i in 0..3 {
            x[4 + i] = w[i] / self.w_scale();
        }
        for i in 0..l.n {
            x[7 + i] = self.h0[i] / self.craft.wheels.h_max;
        }
        if let (Some(i), ArrayAngle::Free { start, .. }) = (l.delta, self.array) {
            x[i] = start;
        }
        if let Some(i) = l.peak {
            x[i] = 1.0;
        }
        (x, vec![0.0; l.nu])
    }
}

/// One row of a manoeuvre's time history.
#[derive(Clone, Debug, serde::Serialize)]
pub struct HistoryRow {
    /// Time from perigee \[s\].
    pub t_s: f64,
    /// Altitude \[km\].
    pub altitude_km: f64,
    /// Dynamic pressure \[Pa\].
    pub q_dyn_pa: f64,
    /// Body-to-entry-frame quaternion (w, x, y, z).
    pub q: [f64; 4],
    /// Roll, pitch, yaw from the orbital frame (3-2-1) \[deg\].
    pub euler_deg: [f64; 3],
    /// Body rates \[deg/s\].
    pub w_deg_s: [f64; 3],
    /// Wheel momenta \[N·m·s\].
    pub h_nms: Vec<f64>,
    /// Wheel torques \[N·m\] (on the wheels; the body feels the opposite).
    pub tau_nm: Vec<f64>,
    /// Array angle \[deg\].
    pub array_deg: f64,
    /// α \[deg\].
    pub alpha_deg: f64,
    /// β \[deg\].
    pub beta_deg: f64,
    /// Aerodynamic torque (body) \[N·m\].
    pub aero_nm: [f64; 3],
    /// Gravity-gradient torque (body) \[N·m\].
    pub gravity_nm: [f64; 3],
    /// Total angular momentum in the entry frame `R(q)(Jω + A h_w)` \[N·m·s\].
    pub momentum_nms: [f64; 3],
    /// Whether the spacecraft is in sunlight.
    pub sunlit: bool,
    /// With a free array: the Sun's incidence on its cells \[deg\] (0: face on).
    pub sun_incidence_deg: Option<f64>,
}

/// A solved manoeuvre.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ManoeuvreResult {
    /// The time history at the state points.
    pub rows: Vec<HistoryRow>,
    /// The cost in physical units: N·m·s for final/peak, N²·m²·s for effort, N²·m²·s² / s
    /// for integral (its mean square, ½ ⟨|h|²⟩).
    pub cost: f64,
    /// The NLP's objective (scaled).
    pub objective: f64,
    /// KKT residuals.
    pub kkt: crate::optimal::Kkt,
    /// Whether the KKT residuals pass.
    pub accepted: bool,
    /// Re-propagation error: the largest |RK4 − collocation| at interval ends over the wheel
    /// momenta \[N·m·s\], the rates \[rad/s\] and the quaternion.
    pub repropagation: Repropagation,
    /// `|H(t_f) − H(t_0) − ∫ R(q) T_ext dt|` \[N·m·s\] (entry frame; Gauss quadrature).
    pub momentum_balance_error: f64,
    /// The largest ||q| − 1| along the solution.
    pub quaternion_norm_error: f64,
    /// Solver, status, iterations, seconds.
    pub solver: SolverReport,
    /// Bounds and constraints active at the Gauss points (counts).
    pub active: Active,
    /// The nominal pass (the solve's starting guess): the wheels holding the orbital pointing,
    /// [`NOMINAL_STEPS`] RK4 steps.
    #[serde(skip)]
    pub nominal: Vec<HistoryRow>,
}

/// Re-propagation errors.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Repropagation {
    /// Wheel momentum \[N·m·s\].
    pub h_nms: f64,
    /// Body rates \[rad/s\].
    pub w_rad_s: f64,
    /// Quaternion components.
    pub q: f64,
}

/// The solver's own report (information only).
#[derive(Clone, Debug, serde::Serialize)]
pub struct SolverReport {
    /// Its name.
    pub name: String,
    /// Its status.
    pub status: String,
    /// Iterations.
    pub iterations: usize,
    /// Solve time \[s\].
    pub seconds: f64,
    /// NLP variables and constraints.
    pub variables: usize,
    /// Constraints.
    pub constraints: usize,
}

/// Active bounds at the Gauss points.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Active {
    /// Wheel momentum at its limit (points × wheels).
    pub wheel_momentum: usize,
    /// Wheel torque at its limit.
    pub wheel_torque: usize,
    /// Body rate at its limit.
    pub rate: usize,
    /// Flow angles at the table's edge.
    pub table_edge: usize,
    /// Array Sun incidence at its floor.
    pub sun_floor: usize,
    /// Array rate at its limit.
    pub array_rate: usize,
}

impl Manoeuvre<'_> {
    /// The history row at time `t`, state `x` (this manoeuvre's layout) and control `u`.
    pub fn row(&self, t: f64, x: &[f64], u: &[f64]) -> HistoryRow {
        let l = self.layout();
        let w = &self.craft.wheels;
        let c = self.pass.at(t);
        let qn = DQuat::from_xyzw(x[1], x[2], x[3], x[0]);
        let q = qn.normalize();
        let om = DVec3::new(x[4], x[5], x[6]) * self.w_scale();
        let h: Vec<f64> = x[7..7 + l.n].iter().map(|v| v * w.h_max).collect();
        let tq = self.torques_at(t, x);
        let hb = DVec3::from_array(w.body(&h));
        let total = rotate(q, self.craft.inertia * om + hb);
        let (nq, _) = nominal(&c);
        let rel = nq.inverse() * q;
        let (yaw, pitch, roll) = rel.to_euler(glam::EulerRot::ZYX);
        HistoryRow {
            t_s: t,
            altitude_km: c.altitude / 1e3,
            q_dyn_pa: c.q_dyn,
            q: [x[0], x[1], x[2], x[3]],
            euler_deg: [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()],
            w_deg_s: om.to_array().map(f64::to_degrees),
            h_nms: h,
            tau_nm: u[..l.n].iter().map(|v| v * w.tau_max).collect(),
            array_deg: self.array_angle(x).to_degrees(),
            alpha_deg: tq.alpha.to_degrees(),
            beta_deg: tq.beta.to_degrees(),
            aero_nm: tq.aero,
            gravity_nm: tq.gravity,
            momentum_nms: total.to_array(),
            sunlit: c.sunlit,
            sun_incidence_deg: match self.array {
                ArrayAngle::Free { array, .. } => {
                    let d = self.array_angle(x);
                    let n = array.normal * d.cos() + array.axis.cross(array.normal) * d.sin();
                    Some(
                        n.dot(q.inverse() * c.sun)
                            .clamp(-1.0, 1.0)
                            .acos()
                            .to_degrees(),
                    )
                }
                ArrayAngle::Fixed(_) => None,
            },
        }
    }

    /// Solves the manoeuvre on `mesh` with `solver`.
    pub fn solve(
        &self,
        mesh: Mesh,
        solver: &dyn NlpSolver,
        settings: &SolverSettings,
    ) -> Result<ManoeuvreResult> {
        self.check()?;
        let l = self.layout();
        let nz = l.nx + l.nu;
        if nz <= 13 {
            self.solve_n::<13>(mesh, solver, settings)
        } else if nz <= 18 {
            self.solve_n::<18>(mesh, solver, settings)
        } else {
            Err(Error::Input(format!(
                "{nz} variables per node: at most 18 (four wheels, a free array and the peak cost)"
            )))
        }
    }

    fn solve_n<const N: usize>(
        &self,
        mesh: Mesh,
        solver: &dyn NlpSolver,
        settings: &SolverSettings,
    ) -> Result<ManoeuvreResult> {
        // Start from the nominal pass (the wheels holding the orbital pointing): a trajectory
        // that satisfies the dynamics, its momenta clamped to the limits by the transcription.
        let nominal = self.nominal_pass(NOMINAL_STEPS)?;
        let l = self.layout();
        let guess = |t: f64| -> (Vec<f64>, Vec<f64>) {
            let (mut x, mut u) = self.guess(t);
            let (t0, tf) = self.pass.span();
            let f = ((t - t0) / (tf - t0) * (nominal.len() - 1) as f64)
                .clamp(0.0, (nominal.len() - 1) as f64);
            let i = (f.floor() as usize).min(nominal.len() - 2);
            let (a, b, r) = (&nominal[i], &nominal[i + 1], f - i as f64);
            let w = &self.craft.wheels;
            for k in 0..l.n {
                x[7 + k] = ((1.0 - r) * a.h_nms[k] + r * b.h_nms[k]) / w.h_max;
                u[k] = ((1.0 - r) * a.tau_nm[k] + r * b.tau_nm[k]) / w.tau_max;
            }
            if let Some(p) = l.peak {
                x[p] = nominal
                    .iter()
                    .flat_map(|r| r.h_nms.iter())
                    .fold(0.0f64, |m, h| m.max((h / w.h_max).powi(2)))
                    .min(1.0);
            }
            (x, u)
        };
        let gpm = Gpm::<_, N>::new(self, mesh.clone())?.with_guess(&guess);
        let out = solver.solve(&gpm, settings)?;
        let sol = gpm.solution(&out)?;
        // A control that takes the re-flight outside the model (the table's grid) is an
        // unbounded error, not a failure of the run.
        let err = gpm
            .repropagate(&sol, 40)
            .map(|(_, e)| e)
            .unwrap_or_else(|_| vec![f64::INFINITY; l.nx]);
        let w = &self.craft.wheels;
        let repropagation = Repropagation {
            h_nms: err[7..7 + l.n].iter().fold(0.0f64, |a, b| a.max(*b)) * w.h_max,
            w_rad_s: err[4..7].iter().fold(0.0f64, |a, b| a.max(*b)) * self.w_scale(),
            q: err[..4].iter().fold(0.0f64, |a, b| a.max(*b)),
        };
        // Accepted by first-order optimality and by the re-flight, not by the solver's word.
        let accepted = sol.kkt.accepted(1e-6, 1e-7)
            && repropagation.h_nms <= REFLIGHT_TOL * w.h_max
            && repropagation.q <= REFLIGHT_TOL;
        let rows: Vec<HistoryRow> = sol
            .t
            .iter()
            .zip(&sol.x)
            .map(|(&t, x)| self.row(t, x, &gpm.control_at(&sol, t)))
            .collect();
        let momentum_balance_error = self.momentum_balance(&sol, &rows, &mesh);
        let quaternion_norm_error = sol
            .x
            .iter()
            .map(|x| ((x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]).sqrt() - 1.0).abs())
            .fold(0.0, f64::max);
        let active = self.active(&sol, mesh.nodes);
        let cost = self.physical_cost(&rows, &sol);
        Ok(ManoeuvreResult {
            rows,
            cost,
            objective: sol.cost,
            kkt: sol.kkt,
            accepted,
            repropagation,
            momentum_balance_error,
            quaternion_norm_error,
            solver: SolverReport {
                name: solver.name().to_string(),
                status: out.status.clone(),
                iterations: out.iterations,
                seconds: out.seconds,
                variables: out.x.len(),
                constraints: out.lambda.len(),
            },
            active,
            nominal,
        })
    }

    /// `|ΔH − ∫ R(q) T_ext dt|` with the integral by each interval's Gauss quadrature.
    fn momentum_balance(&self, sol: &OcpSolution, rows: &[HistoryRow], mesh: &Mesh) -> f64 {
        let (_, w) = crate::optimal::legendre::gauss_points(mesh.nodes);
        let k_n = mesh.nodes;
        let mut integral = DVec3::ZERO;
        for s in 0..mesh.breaks.len() - 1 {
            let len = (sol.tf - sol.t[0]) * (mesh.breaks[s + 1] - mesh.breaks[s]);
            for k in 0..k_n {
                let row = &rows[s * (k_n + 1) + 1 + k];
                let q = DQuat::from_xyzw(row.q[1], row.q[2], row.q[3], row.q[0]).normalize();
                let t = DVec3::from_array(row.aero_nm) + DVec3::from_array(row.gravity_nm);
                integral += rotate(q, t) * (w[k] * len / 2.0);
            }
        }
        let h0 = DVec3::from_array(rows[0].momentum_nms);
        let hf = DVec3::from_array(rows.last().expect("rows").momentum_nms);
        (hf - h0 - integral).length()
    }

    fn physical_cost(&self, rows: &[HistoryRow], sol: &OcpSolution) -> f64 {
        let last = rows.last().expect("rows");
        match self.cost {
            Cost::Final => last.h_nms.iter().map(|h| h * h).sum::<f64>().sqrt(),
            Cost::Peak => rows
                .iter()
                .flat_map(|r| r.h_nms.iter())
                .fold(0.0f64, |a, h| a.max(h.abs())),
            Cost::Effort => sol.cost * self.craft.wheels.tau_max.powi(2) * self.horizon(),
            Cost::Integral => sol.cost * self.craft.wheels.h_max.powi(2),
        }
    }

    fn active(&self, sol: &OcpSolution, per: usize) -> Active {
        let l = self.layout();
        // Within 1e-4 of a limit counts as on it (an interior point stops a barrier's width
        // short of its bounds).
        let tol = 1e-4;
        let mut a = Active::default();
        for (i, u) in sol.u.iter().enumerate() {
            // The state at Gauss point i.
            let s = i / per;
            let x = &sol.x[s + 1 + i];
            a.wheel_momentum += x[7..7 + l.n].iter().filter(|h| h.abs() > 1.0 - tol).count();
            a.wheel_torque += u[..l.n].iter().filter(|v| v.abs() > 1.0 - tol).count();
            a.rate += x[4..7]
                .iter()
                .filter(|w| w.abs() * self.w_scale() > self.rate_max * (1.0 - tol))
                .count();
            if l.delta.is_some() {
                a.array_rate += (u[l.n].abs() > 1.0 - tol) as usize;
            }
            let t = sol.t_u[i];
            let tq = self.torques_at(t, x);
            if let Some(m) = self.craft.aero {
                for (k, v) in [tq.alpha, tq.beta].into_iter().enumerate() {
                    let ax = &m.table.axes[k];
                    let span = ax.knots.last().expect("knots") - ax.knots[0];
                    if (v - ax.knots[0]).abs() < TABLE_MARGIN + tol * span
                        || (ax.knots.last().expect("knots") - v).abs() < TABLE_MARGIN + tol * span
                    {
                        a.table_edge += 1;
                    }
                }
            }
            if let ArrayAngle::Free { array, .. } = self.array {
                let c = self.pass.at(t);
                if c.sunlit {
                    let q = DQuat::from_xyzw(x[1], x[2], x[3], x[0]).normalize();
                    let s = q.inverse() * c.sun;
                    let d = x[l.delta.expect("delta")];
                    let n = array.normal * d.cos() + array.axis.cross(array.normal) * d.sin();
                    if n.dot(s) - array.sun_floor < 1e-5 {
                        a.sun_floor += 1;
                    }
                }
            }
        }
        a
    }

    /// The nominal pass: the wheels hold the orbital pointing (rates and attitude prescribed),
    /// `ḣ_b = T_ext − J ω̇ − ω × (J ω + h_b)`, per wheel by the least-norm distribution; RK4 with
    /// `steps` steps; rows at `steps + 1` equal times.
    pub fn nominal_pass(&self, steps: usize) -> Result<Vec<HistoryRow>> {
        self.check()?;
        let (t0, tf) = self.pass.span();
        let w = &self.craft.wheels;
        let j = self.craft.inertia;
        let dt = (tf - t0) / steps as f64;
        let delta = match self.array {
            ArrayAngle::Fixed(d) => d,
            ArrayAngle::Free { start, .. } => start,
        };
        let state_at = |t: f64| -> Vec<f64> {
            let (q, om) = nominal(&self.pass.at(t));
            let qa = q.to_array();
            let mut x = vec![0.0; self.layout().nx];
            x[..4].copy_from_slice(&[qa[3], qa[0], qa[1], qa[2]]);
            for i in 0..3 {
                x[4 + i] = om[i] / self.w_scale();
            }
            if let Some(i) = self.layout().delta {
                x[i] = delta;
            }
            x
        };
        // ḣ_b at time t for body wheel momentum hb.
        let hdot = |t: f64, hb: DVec3| -> DVec3 {
            let c = self.pass.at(t);
            let (_, om) = nominal(&c);
            // ω = (0, −θ̇, 0); ω̇ by a central difference of θ̇ (smooth, analytic orbit).
            let e = 1e-3;
            let wd =
                (nominal(&self.pass.at(t + e)).1 - nominal(&self.pass.at(t - e)).1) / (2.0 * e);
            let tq = self.torques_at(t, &state_at(t));
            let text = DVec3::from_array(tq.aero) + DVec3::from_array(tq.gravity);
            text - j * wd - om.cross(j * om + hb)
        };
        let mut hb = DVec3::from_array(w.body(&self.h0));
        let null = DVec3::from_array(w.body(&self.h0));
        let h_null: Vec<f64> = {
            // The part of h0 the body does not see stays on the wheels.
            let d = w.distribute(null);
            self.h0.iter().zip(&d).map(|(a, b)| a - b).collect()
        };
        let mut rows = Vec::with_capacity(steps + 1);
        for k in 0..=steps {
            let t = t0 + k as f64 * dt;
            let dh = hdot(t, hb);
            let per: Vec<f64> = w
                .distribute(hb)
                .iter()
                .zip(&h_null)
                .map(|(a, b)| a + b)
                .collect();
            let tau: Vec<f64> = w.distribute(dh);
            let mut x = state_at(t);
            for i in 0..w.n() {
                x[7 + i] = per[i] / w.h_max;
            }
            let u: Vec<f64> = tau.iter().map(|v| v / w.tau_max).collect();
            rows.push(self.row(t, &x, &u));
            if k == steps {
                break;
            }
            let k1 = dh;
            let k2 = hdot(t + dt / 2.0, hb + k1 * (dt / 2.0));
            let k3 = hdot(t + dt / 2.0, hb + k2 * (dt / 2.0));
            let k4 = hdot(t + dt, hb + k3 * dt);
            hb += (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (dt / 6.0);
        }
        Ok(rows)
    }
}
