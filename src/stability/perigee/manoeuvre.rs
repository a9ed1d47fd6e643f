//! The manoeuvre as an optimal-control problem: the spacecraft, costs, the free array, the ends,
//! and the `Ocp` (dynamics, bounds, path constraints, costs) the GPM solves (docs/physics.md
//! §9.2, §9.6).

use super::*;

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

impl Cost {
    /// The name, as the command line and case files spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Final => "final",
            Self::Integral => "integral",
            Self::Peak => "peak",
            Self::Effort => "effort",
        }
    }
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
pub(super) struct Layout {
    pub(super) n: usize,
    pub(super) delta: Option<usize>,
    pub(super) peak: Option<usize>,
    pub(super) nx: usize,
    pub(super) nu: usize,
    pub(super) nc: usize,
    /// Path constraint rows: α, β (with aero), peak (n), sun (free array).
    pub(super) c_alpha: Option<usize>,
    pub(super) c_peak: Option<usize>,
    pub(super) c_sun: Option<usize>,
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
    pub(super) fn layout(&self) -> Layout {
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
    pub(super) fn w_scale(&self) -> f64 {
        self.rate_max
    }

    pub(super) fn horizon(&self) -> f64 {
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
        if !(self.rate_max.is_finite() && self.rate_max > 0.0 && self.rate_max <= MAX_RATE) {
            return Err(Error::parameter(
                "rate_max",
                self.rate_max.to_degrees(),
                "a positive body-rate limit up to 360 deg/s [deg/s] (beyond it the solve only loses its scaling: 10⁶ deg/s ran for minutes)",
            ));
        }
        // The pass starts and ends on the nominal attitude's rate (about the orbit rate at
        // perigee): a limit below it leaves no trajectory at all (issue 28: it panicked in the
        // initial guess).
        let (w0, wf) = (self.ends.w0, self.ends.wf);
        let needed = w0.abs().max(wf.abs()).max_element();
        if needed > self.rate_max {
            let (at, w) = if w0.abs().max_element() >= wf.abs().max_element() {
                ("entry", w0)
            } else {
                ("exit", wf)
            };
            return Err(Error::parameter(
                "rate_max",
                self.rate_max.to_degrees(),
                &format!(
                    "at least the body rate that holds the nominal attitude at the pass's {at}: ({:.4}, {:.4}, {:.4}) deg/s in body axes, so a limit of {:.3} deg/s or more (the pass cannot start or end within a lower one)",
                    w.x.to_degrees(),
                    w.y.to_degrees(),
                    w.z.to_degrees(),
                    (needed.to_degrees() * 1000.0).ceil() / 1000.0
                ),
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
        self.check_table_covers_the_pass()
    }

    /// The manoeuvre starts and ends on the nominal attitude and starts from the nominal pass:
    /// where that pass flies α or β outside the table's grid (beyond the linear continuation
    /// at its ends, or at all at entry and exit, which the path constraints must hold), nothing
    /// can be solved. Refused naming the time, the angles, the table's range and the range to
    /// build it over (issue 28: it said only "the optimal point cannot be evaluated").
    fn check_table_covers_the_pass(&self) -> Result<()> {
        let Some(a) = self.craft.aero else {
            return Ok(());
        };
        let (t0, tf) = self.pass.span();
        const SAMPLES: usize = 200;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut worst: Option<(f64, f64, f64)> = None;
        for k in 0..=SAMPLES {
            let t = t0 + (tf - t0) * k as f64 / SAMPLES as f64;
            let c = self.pass.at(t);
            let qn = nominal(&c).0.to_array();
            let q = [qn[3], qn[0], qn[1], qn[2]];
            let v = rotate_back(q, c.wind.to_array());
            let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let ab = [v[2].atan2(v[0]), (v[1] / speed).asin()];
            let at_end = k == 0 || k == SAMPLES;
            for (i, x) in ab.iter().enumerate() {
                lo[i] = lo[i].min(*x);
                hi[i] = hi[i].max(*x);
                let ax = &a.table.axes[i];
                let (klo, khi) = (ax.knots[0], *ax.knots.last().expect("knots"));
                let allowed = if at_end { TABLE_MARGIN } else { -EDGE_SLACK };
                if (*x < klo + allowed || *x > khi - allowed) && worst.is_none() {
                    worst = Some((t - t0, ab[0], ab[1]));
                }
            }
        }
        let Some((t, al, be)) = worst else {
            return Ok(());
        };
        let range = |i: usize| {
            let ax = &a.table.axes[i];
            format!(
                "{} {:.2}° … {:.2}°",
                ax.name.trim_end_matches("_deg"),
                ax.knots[0].to_degrees(),
                ax.knots.last().expect("knots").to_degrees()
            )
        };
        let need = |i: usize| {
            let pad = 1.0;
            format!(
                "{:.0}:{:.0}",
                (lo[i].to_degrees() - pad).floor() + 0.0,
                (hi[i].to_degrees() + pad).ceil() + 0.0
            )
        };
        Err(Error::parameter(
            "table",
            format!("{} and {}", range(0), range(1)),
            &format!(
                "a table that covers the nominal pass: {t:.1} s after entry the nominal attitude flies α {:.2}°, β {:.2}° (over the pass α {:.2}° … {:.2}°, β {:.2}° … {:.2}°); build the database over at least alpha {} and beta {}",
                al.to_degrees(),
                be.to_degrees(),
                lo[0].to_degrees(),
                hi[0].to_degrees(),
                lo[1].to_degrees(),
                hi[1].to_degrees(),
                need(0),
                need(1)
            ),
        ))
    }

    /// The torques and flow angles at state `x` (layout of this manoeuvre) and time `t`.
    pub(super) fn torques<S: Scalar>(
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
pub(super) fn rotate_back<S: Scalar>(q: [S; 4], v: [f64; 3]) -> [S; 3] {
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
pub(super) fn rotate(q: DQuat, v: DVec3) -> DVec3 {
    q * v
}

pub(super) fn cross<S: Scalar>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(super) fn mat_vec<S: Scalar>(m: DMat3, v: [S; 3]) -> [S; 3] {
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
pub(super) fn symmetric_eigen(m: DMat3) -> [f64; 3] {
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
