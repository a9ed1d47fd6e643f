//! Perigee manoeuvres (docs/physics.md §9.2, §9.6): the rigid body with wheels against closed
//! forms and conservation laws, and a perigee pass solved and checked by re-propagation.

use fmfray::optimal::{Mesh, Ripopt, SolverSettings};
use fmfray::stability::pass::EllipticOrbit;
use fmfray::stability::perigee::*;
use fmfray::table::AeroTable;
use glam::{DMat3, DQuat, DVec3};

fn settings() -> SolverSettings {
    SolverSettings {
        tol: 1e-10,
        max_iter: 300,
        progress: false,
    }
}

fn rest_to_rest(q0: DQuat, qf: DQuat) -> Ends {
    Ends {
        q0,
        w0: DVec3::ZERO,
        qf,
        wf: DVec3::ZERO,
    }
}

/// A body of `inertia` with three wheels of torque limit `tau_max` \[N·m\], no external torque,
/// over `duration` \[s\].
fn slew_body(inertia: DMat3, tau_max: f64, duration: f64) -> (Spacecraft<'static>, Quiet) {
    let craft = Spacecraft {
        inertia,
        wheels: Wheels::orthogonal(50.0, tau_max).unwrap(),
        aero: None,
        gravity_gradient: false,
    };
    (craft, Quiet { duration })
}

/// The least-effort rest-to-rest slew of `craft` by `theta` \[rad\] about z.
fn slew_about_z<'a>(craft: &'a Spacecraft<'a>, pass: &'a Quiet, theta: f64) -> Manoeuvre<'a> {
    Manoeuvre {
        craft,
        pass,
        cost: Cost::Effort,
        effort_weight: 0.0,
        h0: vec![0.0; 3],
        rate_max: 5f64.to_radians(),
        array: ArrayAngle::Fixed(0.0),
        ends: rest_to_rest(DQuat::IDENTITY, DQuat::from_rotation_z(theta)),
    }
}

/// Rest-to-rest slew about one principal axis with no external torque: the least
/// `½ ∫ |τ|² dt` is `6 I² Θ² / T³` (θ(t) cubic), for a spherical and an asymmetric body.
#[test]
fn single_axis_slew_matches_the_closed_form() {
    let (theta, big_t) = (30f64.to_radians(), 60.0);
    for inertia in [
        DMat3::from_diagonal(DVec3::splat(100.0)),
        DMat3::from_diagonal(DVec3::new(150.0, 220.0, 300.0)),
    ] {
        let (craft, pass) = slew_body(inertia, 5.0, big_t);
        let m = slew_about_z(&craft, &pass, theta);
        let r = m.solve(Mesh::uniform(6, 8), &Ripopt, &settings()).unwrap();
        let iz = inertia.z_axis.z;
        let exact = 6.0 * iz * iz * theta * theta / big_t.powi(3);
        assert!(r.accepted, "{:?} {}", r.kkt, r.solver.status);
        assert!(
            (r.cost - exact).abs() < 1e-8 * exact,
            "J {} vs {exact}",
            r.cost
        );
        // The wheel about z carries the body's momentum: h_z = −I_z θ̇, back to 0 at rest.
        let last = r.rows.last().unwrap();
        assert!(
            last.h_nms.iter().all(|h| h.abs() < 1e-9),
            "{:?}",
            last.h_nms
        );
        assert!(r.repropagation.q < 1e-8, "{:?}", r.repropagation);
    }
}

/// With no external torque the inertial angular momentum `R(q)(J ω + A h_w)` is constant:
/// an asymmetric body with four pyramid wheels carrying momentum slews about a skew axis.
#[test]
fn momentum_is_conserved_without_external_torque() {
    let inertia = DMat3::from_cols(
        DVec3::new(120.0, 4.0, -3.0),
        DVec3::new(4.0, 180.0, 6.0),
        DVec3::new(-3.0, 6.0, 250.0),
    );
    let craft = Spacecraft {
        inertia,
        wheels: Wheels::pyramid(35.26f64.to_radians(), 20.0, 2.0).unwrap(),
        aero: None,
        gravity_gradient: false,
    };
    let pass = Quiet { duration: 80.0 };
    let axis = DVec3::new(1.0, 1.0, 0.3).normalize();
    let m = Manoeuvre {
        craft: &craft,
        pass: &pass,
        cost: Cost::Effort,
        effort_weight: 0.0,
        h0: vec![3.0, -2.0, 1.0, 0.5],
        rate_max: 5f64.to_radians(),
        array: ArrayAngle::Fixed(0.0),
        ends: rest_to_rest(
            DQuat::IDENTITY,
            DQuat::from_axis_angle(axis, 40f64.to_radians()),
        ),
    };
    let r = m.solve(Mesh::uniform(10, 8), &Ripopt, &settings()).unwrap();
    assert!(r.accepted, "{:?}", r.kkt);
    let h0 = DVec3::from_array(r.rows[0].momentum_nms);
    assert!(h0.length() > 1.0);
    for row in &r.rows {
        let h = DVec3::from_array(row.momentum_nms);
        assert!(
            (h - h0).length() < 1e-9 * h0.length(),
            "t {}: {h} vs {h0}",
            row.t_s
        );
    }
    assert!(r.momentum_balance_error < 1e-9 * h0.length());
    assert!(
        r.quaternion_norm_error < 1e-9,
        "{}",
        r.quaternion_norm_error
    );
}

/// A fixed place for the torque checks: nadir along the entry frame's +z at radius `r`.
struct Fixed {
    r: f64,
}
impl PassConditions for Fixed {
    fn span(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn at(&self, _t: f64) -> Conditions {
        Conditions {
            r: DVec3::new(0.0, 0.0, -self.r),
            wind: DVec3::new(7800.0, 0.0, 0.0),
            q_dyn: 2e-3,
            altitude: self.r - 6_378_137.0,
            sun: DVec3::X,
            sunlit: true,
            turn: 0.0,
            turn_rate: 0.0,
        }
    }
}

/// The gravity-gradient torque at a pitch θ is `3 μ/r³ (I_z − I_x) sin θ cos θ` about y; the
/// aerodynamic torque is `q A L C_m(α, β)` with α = θ for a pitch-up (the engine's convention).
#[test]
fn torques_against_closed_forms() {
    let table = linear_table();
    let inertia = DMat3::from_diagonal(DVec3::new(2000.0, 3000.0, 4500.0));
    let craft = Spacecraft {
        inertia,
        wheels: Wheels::orthogonal(50.0, 0.5).unwrap(),
        aero: Some(AeroModel { table: &table }),
        gravity_gradient: true,
    };
    let r = 6_378_137.0 + 250e3;
    let pass = Fixed { r };
    let m = Manoeuvre {
        craft: &craft,
        pass: &pass,
        cost: Cost::Final,
        effort_weight: 0.0,
        h0: vec![0.0; 3],
        rate_max: 1.0,
        array: ArrayAngle::Fixed(0.0),
        ends: rest_to_rest(DQuat::IDENTITY, DQuat::IDENTITY),
    };
    let n2 = 3.986_004_418e14 / r.powi(3);
    for deg in [-25.0f64, 7.0, 20.0] {
        let th = deg.to_radians();
        let q = DQuat::from_rotation_y(th);
        let x = [q.w, q.x, q.y, q.z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let t = m.torques_at(0.0, &x);
        let want = 3.0 * n2 * (4500.0 - 2000.0) * th.sin() * th.cos();
        assert!(
            (t.gravity[1] - want).abs() < 1e-12 * want.abs().max(1e-9),
            "{deg}: {:?} vs {want}",
            t.gravity
        );
        assert!(t.gravity[0].abs() < 1e-15 && t.gravity[2].abs() < 1e-15);
        assert!((t.alpha - th).abs() < 1e-12 && t.beta.abs() < 1e-12);
        let cm = table.eval(&[th, 0.0]).unwrap().values;
        let k = 2e-3 * table.aref_m2 * table.lref_m;
        for i in 0..3 {
            assert!((t.aero[i] - k * cm[6 + i]).abs() < 1e-15, "{i}");
        }
    }
    // A yaw to the right by ψ gives β = −ψ.
    let q = DQuat::from_rotation_z(10f64.to_radians());
    let t = m.torques_at(0.0, &[q.w, q.x, q.y, q.z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!((t.beta + 10f64.to_radians()).abs() < 1e-12);
}

/// Coefficients linear in α and β (a weathercock with a pitch bias), over ±40° × ±30°.
fn linear_table() -> AeroTable {
    let mut rows = Vec::new();
    for b in (-30..=30).step_by(10) {
        for a in (-40..=40).step_by(10) {
            let (ar, br) = ((a as f64).to_radians(), (b as f64).to_radians());
            let cmy = 0.02 - 0.15 * ar;
            let cmz = 0.12 * br + 0.01;
            rows.push((
                vec![a as f64, b as f64],
                [3.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.0, cmy, cmz],
            ));
        }
    }
    AeroTable::from_rows(&["alpha_deg", "beta_deg"], &rows, (60.0, 2.0), "test").unwrap()
}

/// A pass with an exponential atmosphere (the library's NRLMSISE-00 path is the command's).
fn gto_pass() -> Pass {
    let orbit = EllipticOrbit::from_altitudes(250e3, 35_786e3, 0.1, 0.0, 0.0).unwrap();
    let rho = |_t: f64, h: f64, _lat: f64, _lon: f64| Ok(6e-11 * (-(h - 250e3) / 45e3).exp());
    Pass::new(orbit, 450e3, 0.0, DVec3::new(0.3, 0.9, 0.1), &rho).unwrap()
}

/// Through a 250 km perigee with the biased table: the optimal attitude dumps momentum that the
/// nominal attitude gathers; the result is accepted by its KKT residuals, the RK4 re-flight of
/// its control agrees, and the momentum dumped equals the integral of the external torques.
#[test]
fn a_perigee_pass_dumps_momentum() {
    let table = linear_table();
    let craft = Spacecraft {
        inertia: DMat3::from_diagonal(DVec3::new(4000.0, 3000.0, 6000.0)),
        wheels: Wheels::orthogonal(30.0, 0.3).unwrap(),
        aero: Some(AeroModel { table: &table }),
        gravity_gradient: true,
    };
    let pass = gto_pass();
    let m = Manoeuvre {
        craft: &craft,
        pass: &pass,
        cost: Cost::Final,
        effort_weight: 1e-3,
        h0: vec![0.0, 2.0, 1.0],
        rate_max: 0.5f64.to_radians(),
        array: ArrayAngle::Fixed(0.0),
        ends: Ends::nominal(&pass),
    };
    let nominal = m.nominal_pass(2000).unwrap();
    let r = m.solve(Mesh::uniform(20, 8), &Ripopt, &settings()).unwrap();
    assert!(r.accepted, "{:?} {}", r.kkt, r.solver.status);
    let hn = nominal
        .last()
        .unwrap()
        .h_nms
        .iter()
        .map(|h| h * h)
        .sum::<f64>()
        .sqrt();
    assert!(r.cost < 0.9 * hn, "optimal {} vs nominal {hn}", r.cost);
    let dh = (DVec3::from_array(r.rows.last().unwrap().momentum_nms)
        - DVec3::from_array(r.rows[0].momentum_nms))
    .length();
    assert!(dh > 0.1, "ΔH {dh}");
    assert!(
        r.momentum_balance_error < 1e-6 * dh,
        "{} of {dh}",
        r.momentum_balance_error
    );
    assert!(r.repropagation.h_nms < 1e-6, "{:?}", r.repropagation);
    // Nominal pointing at both ends.
    for row in [&r.rows[0], r.rows.last().unwrap()] {
        assert!(
            row.euler_deg.iter().all(|e| e.abs() < 1e-6),
            "{:?}",
            row.euler_deg
        );
    }
    eprintln!(
        "nominal exit |h| {hn:.4}, optimal {:.4} N·m·s, {} iterations, {:.2} s",
        r.cost, r.solver.iterations, r.solver.seconds
    );
}

/// The transcription's exact derivatives of a perigee manoeuvre (aerodynamic table, gravity
/// gradient, wheels) against central differences at a perturbed nominal point: the constraint
/// Jacobian, the objective gradient and the Lagrangian's Hessian (with random multipliers).
#[test]
fn exact_derivatives_match_differences() {
    use fmfray::optimal::{Gpm, Nlp};
    let table = linear_table();
    let craft = Spacecraft {
        inertia: DMat3::from_cols(
            DVec3::new(4000.0, 30.0, 0.0),
            DVec3::new(30.0, 3000.0, -20.0),
            DVec3::new(0.0, -20.0, 6000.0),
        ),
        wheels: Wheels::pyramid(0.6, 30.0, 0.3).unwrap(),
        aero: Some(AeroModel { table: &table }),
        gravity_gradient: true,
    };
    let pass = gto_pass();
    let m = Manoeuvre {
        craft: &craft,
        pass: &pass,
        cost: Cost::Integral,
        effort_weight: 0.1,
        h0: vec![0.0, 2.0, 1.0, -1.0],
        rate_max: 0.5f64.to_radians(),
        array: ArrayAngle::Fixed(0.0),
        ends: Ends::nominal(&pass),
    };
    let g = Gpm::<_, 18>::new(&m, Mesh::uniform(2, 3)).unwrap();
    let (n, mm) = (g.n(), g.m());
    let mut x = vec![0.0; n];
    g.initial(&mut x);
    // A deterministic perturbation off the nominal.
    for (i, v) in x.iter_mut().enumerate() {
        *v += 0.01 * ((i as f64 * 1.7).sin());
    }
    let lambda: Vec<f64> = (0..mm).map(|i| (i as f64 * 0.37).cos()).collect();
    let sigma = 0.7;
    let (rows, cols) = g.jacobian_structure();
    let mut jac = vec![0.0; rows.len()];
    assert!(g.jacobian(&x, &mut jac));
    let mut dense = vec![0.0; n * mm];
    for ((&r, &c), v) in rows.iter().zip(&cols).zip(&jac) {
        dense[r * n + c] += v;
    }
    let mut grad = vec![0.0; n];
    assert!(g.gradient(&x, &mut grad));
    // ∇L = σ ∇f + Jᵀλ, for the Hessian's differences.
    let grad_l = |x: &[f64]| -> Vec<f64> {
        let mut gl = vec![0.0; n];
        g.gradient(x, &mut gl);
        gl.iter_mut().for_each(|v| *v *= sigma);
        let mut jv = vec![0.0; rows.len()];
        g.jacobian(x, &mut jv);
        for ((&r, &c), v) in rows.iter().zip(&cols).zip(&jv) {
            gl[c] += v * lambda[r];
        }
        gl
    };
    let (hr, hc) = g.hessian_structure();
    let mut hv = vec![0.0; hr.len()];
    assert!(g.hessian(&x, sigma, &lambda, &mut hv));
    let mut hd = vec![0.0; n * n];
    for ((&r, &c), v) in hr.iter().zip(&hc).zip(&hv) {
        assert!(r >= c, "lower triangle");
        hd[r * n + c] += v;
        if r != c {
            hd[c * n + r] += v;
        }
    }
    let e = 1e-6;
    let (mut worst_j, mut worst_h, mut worst_g) = (0.0f64, 0.0f64, 0.0f64);
    for j in 0..n {
        let (mut p, mut q) = (x.clone(), x.clone());
        p[j] += e;
        q[j] -= e;
        let (mut gp, mut gq) = (vec![0.0; mm], vec![0.0; mm]);
        g.constraints(&p, &mut gp);
        g.constraints(&q, &mut gq);
        for i in 0..mm {
            let fd = (gp[i] - gq[i]) / (2.0 * e);
            worst_j = worst_j.max((fd - dense[i * n + j]).abs() / (1.0 + fd.abs()));
        }
        let fd = (g.objective(&p).unwrap() - g.objective(&q).unwrap()) / (2.0 * e);
        worst_g = worst_g.max((fd - grad[j]).abs() / (1.0 + fd.abs()));
        let (lp, lq) = (grad_l(&p), grad_l(&q));
        for i in 0..n {
            let fd = (lp[i] - lq[i]) / (2.0 * e);
            worst_h = worst_h.max((fd - hd[i * n + j]).abs() / (1.0 + fd.abs()));
        }
    }
    assert!(worst_j < 1e-7, "Jacobian {worst_j}");
    assert!(worst_g < 1e-7, "gradient {worst_g}");
    assert!(worst_h < 1e-6, "Hessian {worst_h}");
}

/// `--format json`'s multipliers let the optimum be checked outside the solver: at every Gauss
/// point `∂H/∂u + ζ_u = 0` with `H = L + λᵀf` (finite differences of the model's own running
/// cost and dynamics), on a slew within its torque limit (ζ_u = 0) and on one that saturates
/// it (ζ_u ≠ 0 exactly where |u| = 1, with the bound's sign). Issue 28, item 5.
#[test]
fn the_multipliers_satisfy_control_stationarity() {
    use fmfray::optimal::Ocp;
    let (theta, big_t) = (30f64.to_radians(), 60.0);
    let inertia = DMat3::from_diagonal(DVec3::new(150.0, 220.0, 300.0));
    // The unconstrained optimum's peak torque is 6 I Θ/T² = 0.26 N·m about z.
    for tau_max in [5.0, 0.2] {
        let (craft, pass) = slew_body(inertia, tau_max, big_t);
        let m = slew_about_z(&craft, &pass, theta);
        let r = m.solve(Mesh::uniform(6, 8), &Ripopt, &settings()).unwrap();
        assert!(r.accepted, "τ_max {tau_max}: {:?}", r.not_accepted_because);
        let mu = &r.multipliers;
        assert_eq!(mu.t_s.len(), 48);
        assert_eq!(mu.x.len(), 48);
        assert_eq!(
            mu.control_names,
            ["tau1/tau_max", "tau2/tau_max", "tau3/tau_max"]
        );
        let nx = m.nx();
        let (mut worst, mut active) = (0.0f64, 0);
        for p in 0..mu.t_s.len() {
            let (t, x, u, lam, zu) = (
                mu.t_s[p],
                &mu.x[p],
                &mu.u[p],
                &mu.costate[p],
                &mu.control_bounds[p],
            );
            for j in 0..u.len() {
                let e = 1e-6;
                let (mut up, mut um) = (u.clone(), u.clone());
                up[j] += e;
                um[j] -= e;
                let (mut fp, mut fm) = (vec![0.0; nx], vec![0.0; nx]);
                assert!(m.dynamics(t, x, &up, &mut fp) && m.dynamics(t, x, &um, &mut fm));
                let dl = (m.running_cost(t, x, &up) - m.running_cost(t, x, &um)) / (2.0 * e);
                let terms: Vec<f64> = (0..nx)
                    .map(|i| lam[i] * (fp[i] - fm[i]) / (2.0 * e))
                    .collect();
                let dh = dl + terms.iter().sum::<f64>() + zu[j];
                let scale = dl.abs() + terms.iter().map(|v| v.abs()).sum::<f64>() + zu[j].abs();
                worst = worst.max(dh.abs() / scale.max(1e-12));
                if zu[j].abs() > 1e-6 * scale {
                    active += 1;
                    assert!(
                        (u[j] - zu[j].signum()).abs() < 1e-6,
                        "ζ {} at u {} (point {p}, control {j})",
                        zu[j],
                        u[j]
                    );
                }
            }
        }
        eprintln!("τ_max {tau_max} N·m: stationarity residual {worst:.2e}, bound active at {active} point-controls");
        assert!(
            worst < 1e-6,
            "τ_max {tau_max}: stationarity residual {worst:.2e}"
        );
        if tau_max < 1.0 {
            assert!(active >= 4, "the torque limit is active at {active} points");
        } else {
            assert_eq!(active, 0);
        }
    }
}
