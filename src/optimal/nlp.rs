//! Nonlinear programs and the solvers behind them (docs/physics.md §9.6): [`Nlp`] is what the
//! transcription offers (values, exact sparse first and second derivatives), [`NlpSolver`] what
//! a solver must do with it; [`Ripopt`] is the one shipped (`ripopt`, a pure-Rust filter
//! interior-point method). A result is judged by [`kkt_residuals`], computed here from the
//! problem's own derivatives, not by the solver's status.

use std::cell::Cell;
use std::time::Instant;

/// A nonlinear program `min f(x)` s.t. `g_l ≤ g(x) ≤ g_u`, `x_l ≤ x ≤ x_u`, with sparse
/// derivatives in triplet form (each position once).
pub trait Nlp {
    /// Number of variables.
    fn n(&self) -> usize;
    /// Number of constraints.
    fn m(&self) -> usize;
    /// Variable bounds (±∞ where none).
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64]);
    /// Constraint bounds (equal for equalities).
    fn constraint_bounds(&self, gl: &mut [f64], gu: &mut [f64]);
    /// The initial point.
    fn initial(&self, x: &mut [f64]);
    /// `f(x)`; `None` where it cannot be evaluated.
    fn objective(&self, x: &[f64]) -> Option<f64>;
    /// `∇f(x)`.
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> bool;
    /// `g(x)`.
    fn constraints(&self, x: &[f64], g: &mut [f64]) -> bool;
    /// The Jacobian's positions (rows, columns).
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>);
    /// The Jacobian's values in that order.
    fn jacobian(&self, x: &[f64], vals: &mut [f64]) -> bool;
    /// The lower triangle's positions of the Lagrangian's Hessian.
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>);
    /// `∇²(σ f + Σ λ_i g_i)` at those positions.
    fn hessian(&self, x: &[f64], sigma: f64, lambda: &[f64], vals: &mut [f64]) -> bool;
}

/// What a solver returns: the point and its multipliers (`L = f + λᵀg − z_lᵀ(x − x_l) +
/// z_uᵀ(x − x_u)`), its own status and counts.
#[derive(Clone, Debug)]
pub struct NlpOutcome {
    /// The point.
    pub x: Vec<f64>,
    /// Constraint multipliers λ.
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers (≥ 0).
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers (≥ 0).
    pub z_upper: Vec<f64>,
    /// The solver's status, as it words it (information only).
    pub status: String,
    /// Iterations.
    pub iterations: usize,
    /// Wall time of the solve \[s\].
    pub seconds: f64,
}

/// Solver settings common to any solver.
#[derive(Clone, Debug)]
pub struct SolverSettings {
    /// Convergence tolerance (scaled KKT error).
    pub tol: f64,
    /// The most iterations.
    pub max_iter: usize,
    /// A progress line per iteration on stderr.
    pub progress: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            tol: 1e-9,
            max_iter: 500,
            progress: false,
        }
    }
}

/// A nonlinear-programming solver.
pub trait NlpSolver {
    /// Its name, for reports.
    fn name(&self) -> &'static str;
    /// Solves `nlp`; an error only where it could not run (interrupted, bad problem).
    fn solve(&self, nlp: &dyn Nlp, settings: &SolverSettings) -> crate::error::Result<NlpOutcome>;
}

/// `ripopt` 0.8 (pure-Rust Ipopt-style filter interior point, sparse LDLᵀ).
#[derive(Clone, Copy, Debug, Default)]
pub struct Ripopt;

struct Adapter<'a>(&'a dyn Nlp);

impl ripopt::NlpProblem for Adapter<'_> {
    fn num_variables(&self) -> usize {
        self.0.n()
    }
    fn num_constraints(&self) -> usize {
        self.0.m()
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64]) {
        self.0.bounds(xl, xu)
    }
    fn constraint_bounds(&self, gl: &mut [f64], gu: &mut [f64]) {
        self.0.constraint_bounds(gl, gu)
    }
    fn initial_point(&self, x0: &mut [f64]) {
        self.0.initial(x0)
    }
    fn objective(&self, x: &[f64], _: bool, obj: &mut f64) -> bool {
        match self.0.objective(x) {
            Some(v) if v.is_finite() => {
                *obj = v;
                true
            }
            _ => false,
        }
    }
    fn gradient(&self, x: &[f64], _: bool, g: &mut [f64]) -> bool {
        self.0.gradient(x, g)
    }
    fn constraints(&self, x: &[f64], _: bool, g: &mut [f64]) -> bool {
        self.0.constraints(x, g) && g.iter().all(|v| v.is_finite())
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        self.0.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], _: bool, vals: &mut [f64]) -> bool {
        self.0.jacobian(x, vals)
    }
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        self.0.hessian_structure()
    }
    fn hessian_values(&self, x: &[f64], _: bool, s: f64, l: &[f64], vals: &mut [f64]) -> bool {
        self.0.hessian(x, s, l, vals)
    }
}

thread_local! {
    static PROGRESS: Cell<bool> = const { Cell::new(false) };
    static INTERRUPTED: Cell<bool> = const { Cell::new(false) };
}

/// ripopt's per-iteration callback: the progress line and the stop request
/// ([`crate::interrupt`]).
unsafe extern "C" fn on_iteration(
    alg_mod: i32,
    iter: i32,
    obj: f64,
    inf_pr: f64,
    inf_du: f64,
    mu: f64,
    d_norm: f64,
    _reg: f64,
    _alpha_du: f64,
    alpha_pr: f64,
    _ls: i32,
    _user: *mut std::ffi::c_void,
) -> i32 {
    if PROGRESS.get() {
        eprintln!(
            "nlp {iter:4}{} cost {obj:+.9e}  primal {inf_pr:.2e}  dual {inf_du:.2e}  \
             mu {mu:.1e}  step {d_norm:.2e}  alpha {alpha_pr:.2}",
            if alg_mod == 1 { "r" } else { " " }
        );
    }
    if crate::interrupt::check().is_err() {
        INTERRUPTED.set(true);
        return 0;
    }
    1
}

impl NlpSolver for Ripopt {
    fn name(&self) -> &'static str {
        "ripopt 0.8 (filter interior point)"
    }

    fn solve(&self, nlp: &dyn Nlp, settings: &SolverSettings) -> crate::error::Result<NlpOutcome> {
        let options = ripopt::SolverOptions {
            tol: settings.tol,
            max_iter: settings.max_iter,
            print_level: 0,
            // Bounds are limits (wheel momentum, state constraints): not relaxed by 1e-8.
            bound_relax_factor: 0.0,
            ..Default::default()
        };
        PROGRESS.set(settings.progress);
        INTERRUPTED.set(false);
        ripopt::intermediate::set_intermediate_callback(Some((
            on_iteration as ripopt::c_api::IntermediateCb,
            std::ptr::null_mut(),
        )));
        let start = Instant::now();
        let r = ripopt::solve(&Adapter(nlp), &options);
        let seconds = start.elapsed().as_secs_f64();
        ripopt::intermediate::set_intermediate_callback(None);
        if INTERRUPTED.get() {
            return Err(crate::error::Error::Interrupted);
        }
        Ok(NlpOutcome {
            x: r.x,
            lambda: r.constraint_multipliers,
            z_lower: r.bound_multipliers_lower,
            z_upper: r.bound_multipliers_upper,
            status: format!("{:?}", r.status),
            iterations: r.iterations,
            seconds,
        })
    }
}

/// First-order optimality of an outcome, from the problem's own derivatives (max norms).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Kkt {
    /// `‖∇f + Jᵀλ − z_l + z_u‖∞` over the variables that are not fixed.
    pub stationarity: f64,
    /// The largest constraint or bound violation.
    pub primal: f64,
    /// The largest `|z (x − bound)|` and `|λ_i| · distance to an inactive constraint bound`.
    pub complementarity: f64,
    /// `‖∇f‖∞`, the scale for stationarity.
    pub gradient_scale: f64,
}

impl Kkt {
    /// Accepted: stationarity within `tol · max(1, ‖∇f‖∞)`, primal within `tol_primal`,
    /// complementarity within `√tol`.
    pub fn accepted(&self, tol: f64, tol_primal: f64) -> bool {
        self.stationarity <= tol * self.gradient_scale.max(1.0)
            && self.primal <= tol_primal
            && self.complementarity <= tol.sqrt()
    }
}

/// The KKT residuals of `out` for `nlp`.
pub fn kkt_residuals(nlp: &dyn Nlp, out: &NlpOutcome) -> Kkt {
    let (n, m) = (nlp.n(), nlp.m());
    let x = &out.x;
    let mut r = vec![0.0; n];
    nlp.gradient(x, &mut r);
    let gradient_scale = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let (rows, cols) = nlp.jacobian_structure();
    let mut vals = vec![0.0; rows.len()];
    nlp.jacobian(x, &mut vals);
    for ((&i, &j), v) in rows.iter().zip(&cols).zip(&vals) {
        r[j] += v * out.lambda[i];
    }
    let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
    nlp.bounds(&mut xl, &mut xu);
    let mut primal = 0.0f64;
    let mut compl = 0.0f64;
    for j in 0..n {
        r[j] += out.z_upper[j] - out.z_lower[j];
        primal = primal.max(xl[j] - x[j]).max(x[j] - xu[j]);
        if xl[j].is_finite() {
            compl = compl.max((out.z_lower[j] * (x[j] - xl[j])).abs());
        }
        if xu[j].is_finite() {
            compl = compl.max((out.z_upper[j] * (xu[j] - x[j])).abs());
        }
    }
    let mut g = vec![0.0; m];
    nlp.constraints(x, &mut g);
    let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
    nlp.constraint_bounds(&mut gl, &mut gu);
    for i in 0..m {
        primal = primal.max(gl[i] - g[i]).max(g[i] - gu[i]);
        if gl[i] != gu[i] {
            // An inequality's multiplier must vanish away from the bound it pushes on.
            let gap = if out.lambda[i] > 0.0 {
                gu[i] - g[i]
            } else {
                g[i] - gl[i]
            };
            if gap.is_finite() {
                compl = compl.max((out.lambda[i] * gap).abs());
            }
        }
    }
    Kkt {
        // A fixed variable's multiplier is whatever balances it (solvers that take fixed
        // variables out of the problem report none): its row says nothing.
        stationarity: r
            .iter()
            .zip(xl.iter().zip(&xu))
            .filter(|(_, (l, u))| l != u)
            .fold(0.0f64, |a, (v, _)| a.max(v.abs())),
        primal: primal.max(0.0),
        complementarity: compl,
        gradient_scale,
    }
}
