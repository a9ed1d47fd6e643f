//! The `perigee` job (docs/physics.md §9.2): one perigee pass of a transfer orbit flown at the
//! nominal attitude and along the optimal manoeuvre, with its CSV history, JSON summary and text
//! report. The command line, case files and Python build a [`PerigeeJob`] and call [`run`].

use glam::{DMat3, DVec3};

use super::pass::EllipticOrbit;
use super::perigee::{
    AeroModel, ArrayAngle, Cost, Ends, HistoryRow, Manoeuvre, ManoeuvreResult, Pass,
    PassConditions, Spacecraft, Wheels,
};
use crate::error::Result;
use crate::optimal::{Mesh, Ripopt, SolverSettings};
use crate::table::AeroTable;

/// Everything a perigee run needs (SI, radians).
pub struct PerigeeJob {
    /// The aerodynamic table (moments about the centre of mass).
    pub table: AeroTable,
    /// The orbit (t = 0 at perigee).
    pub orbit: EllipticOrbit,
    /// The arc's ceiling \[m\].
    pub ceiling_m: f64,
    /// The perigee epoch, ISO 8601 UTC (the Sun, the Earth's turn, NRLMSISE-00's drivers).
    pub date: String,
    /// F10.7, F10.7A, Ap (else the embedded record for the date).
    pub indices: Option<(f64, f64, f64)>,
    /// Inertia about the centre of mass, body axes \[kg·m²\].
    pub inertia: DMat3,
    /// The wheels.
    pub wheels: Wheels,
    /// Wheel momenta at entry \[N·m·s\].
    pub h0: Vec<f64>,
    /// The cost.
    pub cost: Cost,
    /// The effort regularisation weight.
    pub effort_weight: f64,
    /// Body-rate limit \[rad/s\].
    pub rate_max: f64,
    /// The array.
    pub array: ArrayAngle,
    /// Aerodynamic torque on.
    pub aero: bool,
    /// Gravity-gradient torque on.
    pub gravity_gradient: bool,
    /// The collocation mesh.
    pub mesh: Mesh,
    /// Solver settings.
    pub settings: SolverSettings,
    /// Inputs as given, for the JSON record.
    pub inputs: serde_json::Value,
}

/// A finished run.
pub struct PerigeeRun {
    /// The optimal manoeuvre.
    pub optimal: ManoeuvreResult,
    /// The nominal pass (wheels holding the orbital pointing).
    pub nominal: Vec<HistoryRow>,
    /// Entry and exit times from perigee \[s\].
    pub span: (f64, f64),
    /// Peak dynamic pressure \[Pa\].
    pub q_peak: f64,
    /// The wheels' limits \[N·m·s, N·m\].
    pub limits: (f64, f64),
    /// Wheel spin axes (body).
    pub axes: Vec<[f64; 3]>,
    /// Inputs as given.
    pub inputs: serde_json::Value,
    /// Wall time of the whole run \[s\].
    pub seconds: f64,
}

/// Flies the nominal pass and solves the optimal manoeuvre.
pub fn run(job: &PerigeeJob) -> Result<PerigeeRun> {
    let start = std::time::Instant::now();
    let (y, mo, d, hh, mi, sec) = crate::environment::parse_date(&job.date)?;
    let jd = crate::environment::sun::julian_date(y, mo, d, hh, mi, sec);
    let sun = crate::environment::sun::sun_position(jd).direction();
    let gmst0 = super::orbit::gmst(jd);
    let density = |_t: f64, h: f64, lat: f64, lon: f64| -> Result<f64> {
        let inputs = crate::environment::EnvInputs {
            altitude_km: h / 1e3,
            date: Some(job.date.clone()),
            latitude_deg: lat.to_degrees(),
            longitude_deg: (lon.to_degrees() + 180.0).rem_euclid(360.0) - 180.0,
            f107: job.indices.map(|i| i.0),
            f107a: job.indices.map(|i| i.1),
            ap: job.indices.map(|i| i.2),
            inclination_deg: None,
            arg_latitude_deg: 0.0,
        };
        Ok(crate::environment::compute(&inputs)?.density)
    };
    let pass = Pass::new(job.orbit, job.ceiling_m, gmst0, sun, &density)?;
    let craft = Spacecraft {
        inertia: job.inertia,
        wheels: job.wheels.clone(),
        aero: job.aero.then_some(AeroModel { table: &job.table }),
        gravity_gradient: job.gravity_gradient,
    };
    let m = Manoeuvre {
        craft: &craft,
        pass: &pass,
        cost: job.cost,
        effort_weight: job.effort_weight,
        h0: job.h0.clone(),
        rate_max: job.rate_max,
        array: job.array,
        ends: Ends::nominal(&pass),
    };
    let mut optimal = m.solve(job.mesh.clone(), &Ripopt, &job.settings)?;
    let nominal = std::mem::take(&mut optimal.nominal);
    let (t0, tf) = pass.span();
    let q_peak = (0..=400)
        .map(|k| pass.at(t0 + (tf - t0) * k as f64 / 400.0).q_dyn)
        .fold(0.0, f64::max);
    Ok(PerigeeRun {
        optimal,
        nominal,
        span: (t0, tf),
        q_peak,
        limits: (job.wheels.h_max, job.wheels.tau_max),
        axes: job.wheels.axes.iter().map(|a| a.to_array()).collect(),
        inputs: job.inputs.clone(),
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn peak(rows: &[HistoryRow]) -> f64 {
    rows.iter()
        .flat_map(|r| r.h_nms.iter())
        .fold(0.0f64, |a, h| a.max(h.abs()))
}

/// The body-axis wheel momentum `A h_w` of a row \[N·m·s\].
fn body(axes: &[[f64; 3]], h: &[f64]) -> [f64; 3] {
    let mut b = DVec3::ZERO;
    for (a, &v) in axes.iter().zip(h) {
        b += DVec3::from_array(*a) * v;
    }
    b.to_array()
}

impl PerigeeRun {
    /// The optimal history as CSV (one row per collocation state point).
    pub fn csv(&self) -> String {
        let n = self.axes.len();
        let mut head: Vec<String> = [
            "t_s",
            "altitude_km",
            "q_pa",
            "q0",
            "q1",
            "q2",
            "q3",
            "roll_deg",
            "pitch_deg",
            "yaw_deg",
            "wx_deg_s",
            "wy_deg_s",
            "wz_deg_s",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        head.extend((1..=n).map(|k| format!("h{k}_nms")));
        head.extend((1..=n).map(|k| format!("tau{k}_nm")));
        head.extend(
            [
                "array_deg",
                "alpha_deg",
                "beta_deg",
                "aero_x_nm",
                "aero_y_nm",
                "aero_z_nm",
                "gg_x_nm",
                "gg_y_nm",
                "gg_z_nm",
            ]
            .iter()
            .map(|s| s.to_string()),
        );
        let free = self.optimal.rows[0].sun_incidence_deg.is_some();
        if free {
            head.extend(["sunlit".to_string(), "sun_incidence_deg".to_string()]);
        }
        let mut out = head.join(",") + "\n";
        for r in &self.optimal.rows {
            let mut v: Vec<f64> = vec![r.t_s, r.altitude_km, r.q_dyn_pa];
            v.extend(r.q);
            v.extend(r.euler_deg);
            v.extend(r.w_deg_s);
            v.extend(&r.h_nms);
            v.extend(&r.tau_nm);
            v.extend([r.array_deg, r.alpha_deg, r.beta_deg]);
            v.extend(r.aero_nm);
            v.extend(r.gravity_nm);
            if let Some(i) = r.sun_incidence_deg {
                v.extend([r.sunlit as u8 as f64, i]);
            }
            out += &v
                .iter()
                .map(|x| format!("{x:.10e}"))
                .collect::<Vec<_>>()
                .join(",");
            out.push('\n');
        }
        out
    }

    /// The summary (JSON): cost, momentum at exit and dumped per axis, peaks against the limit,
    /// the nominal pass beside it, active constraints, KKT residuals, re-propagation and time.
    pub fn summary(&self) -> serde_json::Value {
        let o = &self.optimal;
        let first = &o.rows[0];
        // Exit momentum, its norm, what left the wheels per body axis (entry − exit) and the peak.
        let block = |rows: &[HistoryRow]| {
            let (a, b) = (&rows[0], rows.last().expect("rows"));
            let (h0, h1) = (body(&self.axes, &a.h_nms), body(&self.axes, &b.h_nms));
            serde_json::json!({
                "wheel_momentum_exit_nms": b.h_nms,
                "exit_norm_nms": norm(&b.h_nms),
                "dumped_body_nms": [h0[0] - h1[0], h0[1] - h1[1], h0[2] - h1[2]],
                "peak_wheel_nms": peak(rows),
            })
        };
        serde_json::json!({
            "pass": {
                "entry_s": self.span.0,
                "exit_s": self.span.1,
                "peak_dynamic_pressure_pa": self.q_peak,
            },
            "cost": o.cost,
            "objective_scaled": o.objective,
            "accepted": o.accepted,
            "wheel_momentum_entry_nms": first.h_nms,
            "optimal": block(&o.rows),
            "nominal": block(&self.nominal),
            "wheel_limit_nms": self.limits.0,
            "wheel_torque_limit_nm": self.limits.1,
            "active": o.active,
            "kkt": o.kkt,
            "repropagation": o.repropagation,
            "momentum_balance_error_nms": o.momentum_balance_error,
            "quaternion_norm_error": o.quaternion_norm_error,
            "solver": o.solver,
            "run_seconds": self.seconds,
        })
    }

    /// `--format json`: version, inputs, summary and the optimal rows.
    pub fn doc(&self) -> serde_json::Value {
        serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "command": "perigee",
            "inputs": self.inputs,
            "summary": self.summary(),
            "rows": self.optimal.rows,
            "nominal_rows": self.nominal,
        })
    }

    /// The report for stderr.
    pub fn text(&self) -> String {
        let o = &self.optimal;
        let last = o.rows.last().expect("rows");
        let nlast = self.nominal.last().expect("rows");
        let f = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:+.4}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        format!(
            "perigee pass {:.1} s … {:+.1} s from perigee, peak q {:.3e} Pa\n\
             wheel momentum at entry [N·m·s]: {}\n\
             nominal attitude: exit {} (|h| {:.4}), peak {:.4} of {} N·m·s\n\
             optimal ({}): exit {} (|h| {:.4}), peak {:.4}; cost {:.6e}\n\
             {}: {} iterations, {:.2} s ({}); KKT stationarity {:.1e}, primal {:.1e}; \
             re-propagation |Δh| {:.1e} N·m·s; momentum balance {:.1e} N·m·s{}\n",
            self.span.0,
            self.span.1,
            self.q_peak,
            f(&o.rows[0].h_nms),
            f(&nlast.h_nms),
            norm(&nlast.h_nms),
            peak(&self.nominal),
            self.limits.0,
            self.inputs["cost"].as_str().unwrap_or("?"),
            f(&last.h_nms),
            norm(&last.h_nms),
            peak(&o.rows),
            o.cost,
            o.solver.name,
            o.solver.iterations,
            o.solver.seconds,
            o.solver.status,
            o.kkt.stationarity,
            o.kkt.primal,
            o.repropagation.h_nms,
            o.momentum_balance_error,
            if o.accepted {
                ""
            } else {
                "\nNOT ACCEPTED: the KKT residuals or the re-propagation are outside tolerance"
            }
        )
    }
}

/// Reads a table from `path`: a table JSON (`fmfray table build`) or a database CSV (any
/// `sweep`/`tpmc` output, built into a table here).
pub fn load_table(path: &std::path::Path) -> Result<AeroTable> {
    let text = crate::input::read_text(path, "aerodynamic table or database", 4 << 30)?;
    let what = path.display().to_string();
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        AeroTable::from_json(&text, &what)
    } else {
        AeroTable::from_database(&text, &what)
    }
}
