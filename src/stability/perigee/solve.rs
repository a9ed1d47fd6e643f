//! Solving the manoeuvre: the nominal pass as the first guess, the GPM, acceptance by the KKT
//! residuals and a re-flight, and the history rows, momentum balance and active bounds of the
//! result (docs/physics.md §9.2).

use super::*;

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
    /// Whether the KKT residuals, the re-flight and the solver's stop all pass.
    pub accepted: bool,
    /// What failed when not accepted, one line each (KKT, re-flight, iteration cap); empty when
    /// accepted.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub not_accepted_because: Vec<String>,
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
    /// The optimum's states, controls and multipliers at the Gauss points (`--format json`'s
    /// `multipliers`), for checking it outside fmfray.
    #[serde(skip)]
    pub multipliers: Multipliers,
}

/// The optimum at the Gauss points in the transcription's scaled variables, with its
/// continuous-time multipliers (docs/physics.md §9.6): with `H = L + λᵀf`, the control
/// stationarity `∂H/∂u + νᵀ ∂c/∂u + ζ_u = 0` holds at every point (tested), and ν, ζ vanish
/// where their constraint or bound is inactive.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Multipliers {
    /// How to read the arrays.
    pub convention: &'static str,
    /// The states' names (scaled variables: `wx/w_s` is ω_x over `scales.rate_rad_s`).
    pub state_names: Vec<String>,
    /// The controls' names (`tau1/tau_max`, and `array_rate/array_rate_max` with a free array).
    pub control_names: Vec<String>,
    /// The path constraints' names (`alpha`, `beta` [rad]; `peak_h1` …; `sun_incidence`).
    pub path_names: Vec<String>,
    /// The scales: body rate \[rad/s\], wheel momentum \[N·m·s\], wheel torque \[N·m\], array
    /// rate \[rad/s\] (0 without a free array).
    pub scales: [f64; 4],
    /// Times of the Gauss points \[s\].
    pub t_s: Vec<f64>,
    /// States there.
    pub x: Vec<Vec<f64>>,
    /// Controls there.
    pub u: Vec<Vec<f64>>,
    /// Costates λ.
    pub costate: Vec<Vec<f64>>,
    /// Path-constraint multipliers ν (> 0 on an upper bound).
    pub path: Vec<Vec<f64>>,
    /// State-bound multipliers ζ_x (> 0 on an upper bound).
    pub state_bounds: Vec<Vec<f64>>,
    /// Control-bound multipliers ζ_u (> 0 on an upper bound).
    pub control_bounds: Vec<Vec<f64>>,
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

    pub(super) fn solve_n<const N: usize>(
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
        // Accepted by first-order optimality and by the re-flight, not by the solver's word;
        // each failure said.
        let mut not_accepted_because = Vec::new();
        if !sol.kkt.accepted(1e-6, 1e-7) {
            let k = &sol.kkt;
            not_accepted_because.push(format!(
                "KKT: stationarity {:.1e} (tolerance {:.1e}), primal {:.1e} (1e-7), complementarity {:.1e} (1e-3)",
                k.stationarity,
                1e-6 * k.gradient_scale.max(1.0),
                k.primal,
                k.complementarity
            ));
        }
        if !(repropagation.h_nms <= REFLIGHT_TOL * w.h_max && repropagation.q <= REFLIGHT_TOL) {
            not_accepted_because.push(format!(
                "re-flight: |Δh| {:.1e} N·m·s (tolerance {:.1e}), |Δq| {:.1e} ({REFLIGHT_TOL:.0e})",
                repropagation.h_nms,
                REFLIGHT_TOL * w.h_max,
                repropagation.q
            ));
        }
        if out.status.to_ascii_lowercase().contains("iter") {
            not_accepted_because.push(format!(
                "iteration cap: the solver stopped after {} iterations ({}); raise `max_iter`",
                out.iterations, out.status
            ));
        }
        let accepted = not_accepted_because.is_empty();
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
            not_accepted_because,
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
            multipliers: self.multipliers(&sol, mesh.nodes),
        })
    }

    /// [`Multipliers`] of a solution on a mesh of `per` Gauss points per interval.
    fn multipliers(&self, sol: &OcpSolution, per: usize) -> Multipliers {
        let l = self.layout();
        let n = l.n;
        let mut state_names: Vec<String> = ["q0", "q1", "q2", "q3", "wx/w_s", "wy/w_s", "wz/w_s"]
            .map(String::from)
            .to_vec();
        state_names.extend((1..=n).map(|i| format!("h{i}/h_max")));
        if l.delta.is_some() {
            state_names.push("array_rad".into());
        }
        if l.peak.is_some() {
            state_names.push("peak".into());
        }
        let mut control_names: Vec<String> = (1..=n).map(|i| format!("tau{i}/tau_max")).collect();
        let mut path_names = Vec::new();
        if self.craft.aero.is_some() {
            path_names.extend(["alpha".to_string(), "beta".to_string()]);
        }
        if l.peak.is_some() {
            path_names.extend((1..=n).map(|i| format!("peak_h{i}")));
        }
        let array_rate = match self.array {
            ArrayAngle::Free { array, .. } => {
                control_names.push("array_rate/array_rate_max".into());
                path_names.push("sun_incidence".into());
                array.rate_max
            }
            ArrayAngle::Fixed(_) => 0.0,
        };
        Multipliers {
            convention: "Gauss points of the transcription (docs/physics.md §9.6), scaled variables; H = L + λᵀf with L the running cost and f the dynamics in these variables; at every point ∂H/∂u + νᵀ ∂c/∂u + ζ_u = 0, ν and ζ > 0 pushing on an upper bound, < 0 on a lower one, 0 when inactive",
            state_names,
            control_names,
            path_names,
            scales: [
                self.w_scale(),
                self.craft.wheels.h_max,
                self.craft.wheels.tau_max,
                array_rate,
            ],
            t_s: sol.t_u.clone(),
            // The state points interleave interval starts with the Gauss points (as `active`).
            x: (0..sol.u.len())
                .map(|i| sol.x[i / per + 1 + i].clone())
                .collect(),
            u: sol.u.clone(),
            costate: sol.costate.clone(),
            path: sol.path_multipliers.clone(),
            state_bounds: sol.state_bound_multipliers.clone(),
            control_bounds: sol.control_bound_multipliers.clone(),
        }
    }

    /// `|ΔH − ∫ R(q) T_ext dt|` with the integral by each interval's Gauss quadrature.
    pub(super) fn momentum_balance(
        &self,
        sol: &OcpSolution,
        rows: &[HistoryRow],
        mesh: &Mesh,
    ) -> f64 {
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

    pub(super) fn physical_cost(&self, rows: &[HistoryRow], sol: &OcpSolution) -> f64 {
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

    pub(super) fn active(&self, sol: &OcpSolution, per: usize) -> Active {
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
