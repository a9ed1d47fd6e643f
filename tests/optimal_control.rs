//! The Gauss pseudospectral transcription and its solver against optimal-control problems with
//! exact answers (docs/physics.md §9.6).

use fmfray::optimal::*;

fn solve<P: Ocp>(p: &P, mesh: Mesh) -> (OcpSolution, NlpOutcome) {
    let g = Gpm::<P, 6>::new(p, mesh).unwrap();
    let out = Ripopt
        .solve(
            &g,
            &SolverSettings {
                tol: 1e-10,
                ..Default::default()
            },
        )
        .unwrap();
    let sol = g.solution(&out).unwrap();
    assert!(
        sol.kkt.accepted(1e-6, 1e-8),
        "not optimal: {:?} (solver said {})",
        sol.kkt,
        out.status
    );
    (sol, out)
}

/// ẋ = u, min ½∫₀¹ (x² + u²), x(0) = 1: J* = ½ tanh 1, λ(t) = sinh(1 − t)/cosh 1.
struct Lqr;
impl Ocp for Lqr {
    fn nx(&self) -> usize {
        1
    }
    fn nu(&self) -> usize {
        1
    }
    fn bounds(&self) -> OcpBounds {
        let mut b = OcpBounds::free(1, 1, 0.0, FinalTime::Fixed(1.0));
        b.x0 = (vec![1.0], vec![1.0]);
        b
    }
    fn dynamics<S: Scalar>(&self, _t: S, _x: &[S], u: &[S], dx: &mut [S]) -> bool {
        dx[0] = u[0];
        true
    }
    fn running_cost<S: Scalar>(&self, _t: S, x: &[S], u: &[S]) -> S {
        (x[0].sq() + u[0].sq()) * 0.5
    }
    fn guess(&self, _t: f64) -> (Vec<f64>, Vec<f64>) {
        (vec![1.0], vec![0.0])
    }
}

#[test]
fn linear_quadratic_cost_and_costate_converge_spectrally() {
    let exact = 0.5 * 1f64.tanh();
    // The value, 0.38079707797788244 (to the digits an f64 holds).
    assert!((exact - 0.380_797_077_977_882_4).abs() < 1e-16);
    let mut errors = Vec::new();
    for n in [2, 4, 6, 8] {
        let (sol, _) = solve(&Lqr, Mesh::uniform(1, n));
        errors.push((sol.cost - exact).abs());
        if n == 8 {
            assert!(
                (sol.cost - exact).abs() < 1e-12,
                "J {} vs {exact}",
                sol.cost
            );
            for (t, lam) in sol.t_u.iter().zip(&sol.costate) {
                let want = (1.0 - t).sinh() / 1f64.cosh();
                assert!((lam[0] - want).abs() < 1e-8, "λ({t}) {} vs {want}", lam[0]);
            }
            for (t, x) in sol.t.iter().zip(&sol.x) {
                let want = ((1.0 - t).cosh()) / 1f64.cosh();
                assert!((x[0] - want).abs() < 1e-10, "x({t}) {} vs {want}", x[0]);
            }
        }
    }
    // Spectral: each two more points gain orders of magnitude.
    for w in errors.windows(2) {
        assert!(w[1] < w[0] * 1e-2 || w[1] < 1e-13, "errors {errors:?}");
    }
    // Several intervals reach the same answer; the costate too.
    let (sol, _) = solve(&Lqr, Mesh::uniform(5, 4));
    assert!((sol.cost - exact).abs() < 1e-11);
    for (t, lam) in sol.t_u.iter().zip(&sol.costate) {
        let want = (1.0 - t).sinh() / 1f64.cosh();
        assert!((lam[0] - want).abs() < 1e-7, "λ({t}) {} vs {want}", lam[0]);
    }
}

/// ẏ = 2.5 (−y + y u − u²), y(0) = 1, t_f = 2, min −y(2): J* = −4/(1 + 3e⁵).
struct Nonlinear;
impl Ocp for Nonlinear {
    fn nx(&self) -> usize {
        1
    }
    fn nu(&self) -> usize {
        1
    }
    fn bounds(&self) -> OcpBounds {
        let mut b = OcpBounds::free(1, 1, 0.0, FinalTime::Fixed(2.0));
        b.x0 = (vec![1.0], vec![1.0]);
        b.x = (vec![-10.0], vec![10.0]);
        b.u = (vec![-10.0], vec![10.0]);
        b
    }
    fn dynamics<S: Scalar>(&self, _t: S, x: &[S], u: &[S], dx: &mut [S]) -> bool {
        dx[0] = (-x[0] + x[0] * u[0] - u[0].sq()) * 2.5;
        true
    }
    fn terminal_cost<S: Scalar>(&self, _tf: S, xf: &[S]) -> S {
        -xf[0]
    }
    fn guess(&self, _t: f64) -> (Vec<f64>, Vec<f64>) {
        (vec![1.0], vec![0.5])
    }
}

#[test]
fn nonlinear_terminal_cost_converges_spectrally() {
    let exact = -4.0 / (1.0 + 3.0 * 5f64.exp());
    let mut errors = Vec::new();
    for n in [4, 8, 12, 16] {
        let (sol, _) = solve(&Nonlinear, Mesh::uniform(1, n));
        errors.push((sol.cost - exact).abs());
    }
    assert!(errors[3] < 1e-9, "errors {errors:?}");
    assert!(errors[1] < errors[0] * 0.1 && errors[2] < errors[1] * 0.1 || errors[2] < 1e-12);
    let (sol, _) = solve(&Nonlinear, Mesh::uniform(8, 6));
    assert!((sol.cost - exact).abs() < 1e-9, "{} vs {exact}", sol.cost);
}

/// Double integrator rest to rest, x: 0 → 1 in T = 1, min ½∫u²: J* = 6, u = 6 − 12t.
struct DoubleIntegrator;
impl Ocp for DoubleIntegrator {
    fn nx(&self) -> usize {
        2
    }
    fn nu(&self) -> usize {
        1
    }
    fn bounds(&self) -> OcpBounds {
        let mut b = OcpBounds::free(2, 1, 0.0, FinalTime::Fixed(1.0));
        b.x0 = (vec![0.0, 0.0], vec![0.0, 0.0]);
        b.xf = (vec![1.0, 0.0], vec![1.0, 0.0]);
        b
    }
    fn dynamics<S: Scalar>(&self, _t: S, x: &[S], u: &[S], dx: &mut [S]) -> bool {
        dx[0] = x[1];
        dx[1] = u[0];
        true
    }
    fn running_cost<S: Scalar>(&self, _t: S, _x: &[S], u: &[S]) -> S {
        u[0].sq() * 0.5
    }
    fn guess(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        (vec![t, 0.0], vec![0.0])
    }
}

#[test]
fn double_integrator_is_exact_from_three_points() {
    for n in [3, 5] {
        let (sol, _) = solve(&DoubleIntegrator, Mesh::uniform(1, n));
        assert!((sol.cost - 6.0).abs() < 1e-10, "N {n}: J {}", sol.cost);
        for (t, u) in sol.t_u.iter().zip(&sol.u) {
            assert!((u[0] - (6.0 - 12.0 * t)).abs() < 1e-8);
        }
    }
    // The control re-flown by RK4 ends where the collocation says.
    let g = Gpm::<_, 6>::new(&DoubleIntegrator, Mesh::uniform(4, 4)).unwrap();
    let out = Ripopt.solve(&g, &SolverSettings::default()).unwrap();
    let sol = g.solution(&out).unwrap();
    let (ends, err) = g.repropagate(&sol, 50).unwrap();
    assert!(err.iter().all(|e| *e < 1e-9), "{err:?}");
    assert!((ends.last().unwrap()[0] - 1.0).abs() < 1e-9);
}

/// Bryson–Denham: ẋ = v, v̇ = u, x(0)=0, v(0)=1, x(1)=0, v(1)=−1, x ≤ 1/9, min ½∫u²: J* = 4.
struct BrysonDenham;
impl Ocp for BrysonDenham {
    fn nx(&self) -> usize {
        2
    }
    fn nu(&self) -> usize {
        1
    }
    fn bounds(&self) -> OcpBounds {
        let mut b = OcpBounds::free(2, 1, 0.0, FinalTime::Fixed(1.0));
        b.x = (vec![-10.0, -10.0], vec![1.0 / 9.0, 10.0]);
        b.u = (vec![-50.0], vec![50.0]);
        b.x0 = (vec![0.0, 1.0], vec![0.0, 1.0]);
        b.xf = (vec![0.0, -1.0], vec![0.0, -1.0]);
        b
    }
    fn dynamics<S: Scalar>(&self, _t: S, x: &[S], u: &[S], dx: &mut [S]) -> bool {
        dx[0] = x[1];
        dx[1] = u[0];
        true
    }
    fn running_cost<S: Scalar>(&self, _t: S, _x: &[S], u: &[S]) -> S {
        u[0].sq() * 0.5
    }
    fn guess(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 1.0 - 2.0 * t], vec![-2.0])
    }
}

#[test]
fn bryson_denham_state_constraint() {
    // The constrained arc is t ∈ [1/3, 2/3]; breaks there make the pieces smooth.
    let mesh = Mesh {
        breaks: vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
        nodes: 8,
    };
    let (sol, _) = solve(&BrysonDenham, mesh);
    assert!((sol.cost - 4.0).abs() < 1e-8, "J {}", sol.cost);
    let xmax = sol.x.iter().map(|x| x[0]).fold(f64::MIN, f64::max);
    assert!((xmax - 1.0 / 9.0).abs() < 1e-9);
    // A uniform mesh that does not know the corners still gets close.
    let (sol, _) = solve(&BrysonDenham, Mesh::uniform(10, 6));
    assert!((sol.cost - 4.0).abs() < 2e-3, "J {}", sol.cost);
}

/// Brachistochrone from (0, 10) to (10, 5), g = 9.81, min t_f: t_f* = 1.8016031224530813.
struct Brachistochrone;
impl Ocp for Brachistochrone {
    fn nx(&self) -> usize {
        3
    }
    fn nu(&self) -> usize {
        1
    }
    fn bounds(&self) -> OcpBounds {
        let mut b = OcpBounds::free(
            3,
            1,
            0.0,
            FinalTime::Free {
                lo: 0.1,
                hi: 10.0,
                guess: 2.0,
            },
        );
        b.x = (vec![0.0, 0.0, 0.0], vec![20.0, 20.0, 50.0]);
        b.u = (vec![0.0], vec![std::f64::consts::PI]);
        b.x0 = (vec![0.0, 10.0, 0.0], vec![0.0, 10.0, 0.0]);
        b.xf = (vec![10.0, 5.0, 0.0], vec![10.0, 5.0, 50.0]);
        b
    }
    fn dynamics<S: Scalar>(&self, _t: S, x: &[S], u: &[S], dx: &mut [S]) -> bool {
        dx[0] = x[2] * u[0].sin();
        dx[1] = x[2] * u[0].cos();
        dx[2] = u[0].cos() * 9.80665;
        true
    }
    fn terminal_cost<S: Scalar>(&self, tf: S, _xf: &[S]) -> S {
        tf
    }
    fn guess(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        let f = t / 2.0;
        (vec![10.0 * f, 10.0 - 5.0 * f, 9.0 * f], vec![1.5])
    }
}

#[test]
fn brachistochrone_free_final_time() {
    // The angle is measured from the downward vertical here: ẏ = v cos θ with y up means the
    // bead climbs; flip y so that it falls.
    struct Down;
    impl Ocp for Down {
        fn nx(&self) -> usize {
            3
        }
        fn nu(&self) -> usize {
            1
        }
        fn bounds(&self) -> OcpBounds {
            Brachistochrone.bounds()
        }
        fn dynamics<S: Scalar>(&self, _t: S, x: &[S], u: &[S], dx: &mut [S]) -> bool {
            dx[0] = x[2] * u[0].sin();
            dx[1] = -(x[2] * u[0].cos());
            dx[2] = u[0].cos() * 9.80665;
            true
        }
        fn terminal_cost<S: Scalar>(&self, tf: S, _xf: &[S]) -> S {
            tf
        }
        fn guess(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
            Brachistochrone.guess(t)
        }
    }
    let exact = 1.801_603_122_453_081_3;
    let (sol, _) = solve(&Down, Mesh::uniform(4, 10));
    assert!((sol.tf - exact).abs() < 1e-8, "t_f {} vs {exact}", sol.tf);
    let mut errors = Vec::new();
    for n in [4, 8, 16] {
        let (sol, _) = solve(&Down, Mesh::uniform(1, n));
        errors.push((sol.tf - exact).abs());
    }
    assert!(
        errors[2] < 1e-9 && errors[1] < errors[0] * 1e-2,
        "{errors:?}"
    );
}

#[test]
fn bad_meshes_are_refused() {
    let bad = Mesh {
        breaks: vec![0.0, 0.6, 0.5, 1.0],
        nodes: 4,
    };
    let e = Gpm::<_, 6>::new(&Lqr, bad).err().unwrap().to_string();
    assert!(e.contains("increase"), "{e}");
    let e = Gpm::<_, 1>::new(&Lqr, Mesh::uniform(2, 4))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("2 variables per node"), "{e}");
}
