//! The Gauss pseudospectral method on several intervals (docs/physics.md §9.6): an
//! optimal-control problem ([`Ocp`]) becomes a sparse nonlinear program ([`Gpm`], an [`Nlp`])
//! with states at each interval's start and Legendre–Gauss points, controls at the Gauss points,
//! the dynamics collocated there, each interval's end state by Gauss quadrature (and shared with
//! the next interval's start), the cost by quadrature; exact sparse Jacobians and Hessians from
//! the model written once over [`Scalar`]. [`Gpm::solution`] reads the trajectory, the costates
//! from the multipliers and the KKT residuals; [`Gpm::repropagate`] flies the control with RK4.

use std::collections::HashMap;

use super::dual::{Dual, Dual2, Scalar};
use super::legendre::{differentiation_matrix, gauss_points, lagrange_weights};
use super::nlp::{kkt_residuals, Kkt, Nlp, NlpOutcome};
use crate::error::{Error, Result};

/// The final time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FinalTime {
    /// Given \[s\].
    Fixed(f64),
    /// Free within `[lo, hi]`, starting the solve at `guess`.
    Free {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
        /// Initial guess.
        guess: f64,
    },
}

/// Bounds on states, controls and the ends (±∞ where none).
#[derive(Clone, Debug)]
pub struct OcpBounds {
    /// Initial time \[s\].
    pub t0: f64,
    /// Final time.
    pub tf: FinalTime,
    /// State bounds everywhere.
    pub x: (Vec<f64>, Vec<f64>),
    /// Control bounds.
    pub u: (Vec<f64>, Vec<f64>),
    /// Initial state bounds (equal where fixed).
    pub x0: (Vec<f64>, Vec<f64>),
    /// Final state bounds.
    pub xf: (Vec<f64>, Vec<f64>),
    /// Path constraint bounds.
    pub path: (Vec<f64>, Vec<f64>),
}

impl OcpBounds {
    /// Unbounded states and controls with no path constraints, `nx` states and `nu` controls.
    pub fn free(nx: usize, nu: usize, t0: f64, tf: FinalTime) -> Self {
        let inf = |n| (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]);
        Self {
            t0,
            tf,
            x: inf(nx),
            u: inf(nu),
            x0: inf(nx),
            xf: inf(nx),
            path: inf(0),
        }
    }
}

/// An optimal-control problem: `min Φ(t_f, x(t_f)) + ∫ L(t, x, u) dt` subject to `ẋ = f(t, x,
/// u)`, path constraints `c(t, x, u)` within bounds, and bounds. The model functions are generic
/// over [`Scalar`] so that the transcription gets exact derivatives; they return `false` where
/// the model cannot be evaluated (the solver then shortens its step).
pub trait Ocp {
    /// Number of states.
    fn nx(&self) -> usize;
    /// Number of controls.
    fn nu(&self) -> usize;
    /// Number of path constraints.
    fn nc(&self) -> usize {
        0
    }
    /// The bounds.
    fn bounds(&self) -> OcpBounds;
    /// `ẋ = f(t, x, u)`.
    fn dynamics<S: Scalar>(&self, t: S, x: &[S], u: &[S], dx: &mut [S]) -> bool;
    /// `L(t, x, u)`.
    fn running_cost<S: Scalar>(&self, _t: S, _x: &[S], _u: &[S]) -> S {
        S::cst(0.0)
    }
    /// `Φ(t_f, x_f)`.
    fn terminal_cost<S: Scalar>(&self, _tf: S, _xf: &[S]) -> S {
        S::cst(0.0)
    }
    /// `c(t, x, u)`.
    fn path<S: Scalar>(&self, _t: S, _x: &[S], _u: &[S], _c: &mut [S]) -> bool {
        true
    }
    /// The initial guess at time `t` (states, controls).
    fn guess(&self, t: f64) -> (Vec<f64>, Vec<f64>);
}

/// The mesh: `intervals` equal (or given) parts of the horizon with `nodes` Gauss points each.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Interval ends as fractions of the horizon, 0 first and 1 last, increasing.
    pub breaks: Vec<f64>,
    /// Gauss points per interval.
    pub nodes: usize,
}

impl Mesh {
    /// `intervals` equal intervals of `nodes` points.
    pub fn uniform(intervals: usize, nodes: usize) -> Self {
        Self {
            breaks: (0..=intervals)
                .map(|i| i as f64 / intervals as f64)
                .collect(),
            nodes,
        }
    }
}

/// The optimal trajectory as read from a solved [`Gpm`].
#[derive(Clone, Debug)]
pub struct OcpSolution {
    /// Times of the state points (each interval's start, its Gauss points; the final time last) \[s\].
    pub t: Vec<f64>,
    /// States there.
    pub x: Vec<Vec<f64>>,
    /// Times of the Gauss points \[s\].
    pub t_u: Vec<f64>,
    /// Controls at the Gauss points.
    pub u: Vec<Vec<f64>>,
    /// Costate estimates at the Gauss points (from the collocation and quadrature multipliers).
    pub costate: Vec<Vec<f64>>,
    /// Path-constraint multipliers ν at the Gauss points, in continuous time: the NLP's
    /// multipliers over `w_k h_s/2` (the quadrature weight of the point), so that with
    /// `H = L + λᵀf` the control stationarity reads `∂H/∂u + νᵀ ∂c/∂u + ζ_u = 0` (docs/physics.md
    /// §9.6; ν > 0 pushes on an upper bound).
    pub path_multipliers: Vec<Vec<f64>>,
    /// Control-bound multipliers ζ_u = (z_U − z_L)/(w_k h_s/2) at the Gauss points.
    pub control_bound_multipliers: Vec<Vec<f64>>,
    /// State-bound multipliers ζ_x = (z_U − z_L)/(w_k h_s/2) at the Gauss points.
    pub state_bound_multipliers: Vec<Vec<f64>>,
    /// The final time \[s\].
    pub tf: f64,
    /// The cost.
    pub cost: f64,
    /// First-order optimality of the NLP's solution.
    pub kkt: Kkt,
}

/// The transcription; `N` is the most node variables (states + controls + 1 for a free final
/// time) the dual numbers carry.
pub struct Gpm<'a, P: Ocp, const N: usize> {
    ocp: &'a P,
    bounds: OcpBounds,
    mesh: Mesh,
    tau: Vec<f64>,
    w: Vec<f64>,
    d: Vec<f64>,
    free_tf: bool,
    n_var: usize,
    n_con: usize,
    jac: Pattern,
    hess: Pattern,
    start: Option<Vec<f64>>,
}

/// Unique (row, column) positions and the slot of each contribution in walking order.
#[derive(Default)]
struct Pattern {
    rows: Vec<usize>,
    cols: Vec<usize>,
    slots: Vec<usize>,
}

impl Pattern {
    fn build(entries: impl Iterator<Item = (usize, usize)>) -> Self {
        let mut map = HashMap::new();
        let mut p = Self::default();
        for (r, c) in entries {
            let next = p.rows.len();
            let s = *map.entry((r, c)).or_insert_with(|| {
                p.rows.push(r);
                p.cols.push(c);
                next
            });
            p.slots.push(s);
        }
        p
    }
}

impl<'a, P: Ocp, const N: usize> Gpm<'a, P, N> {
    /// Transcribes `ocp` on `mesh`.
    pub fn new(ocp: &'a P, mesh: Mesh) -> Result<Self> {
        let (nx, nu, nc) = (ocp.nx(), ocp.nu(), ocp.nc());
        let bounds = ocp.bounds();
        let free_tf = matches!(bounds.tf, FinalTime::Free { .. });
        let nz = nx + nu + free_tf as usize;
        if nz > N {
            return Err(Error::Input(format!(
                "the problem has {nz} variables per node; this transcription carries {N}"
            )));
        }
        if mesh.nodes < 1 || mesh.breaks.len() < 2 || mesh.nodes > 64 {
            return Err(Error::Input(
                "a mesh needs at least one interval of 1 to 64 Gauss points".into(),
            ));
        }
        if mesh.breaks[0] != 0.0
            || *mesh.breaks.last().expect("breaks") != 1.0
            || !mesh.breaks.windows(2).all(|w| w[1] > w[0])
        {
            return Err(Error::Input(
                "mesh breaks must increase from 0 to 1 (fractions of the horizon)".into(),
            ));
        }
        for (what, (lo, hi), n) in [
            ("state", &bounds.x, nx),
            ("control", &bounds.u, nu),
            ("initial state", &bounds.x0, nx),
            ("final state", &bounds.xf, nx),
            ("path constraint", &bounds.path, nc),
        ] {
            if lo.len() != n || hi.len() != n || !lo.iter().zip(hi).all(|(l, h)| l <= h) {
                return Err(Error::Input(format!(
                    "{what} bounds: {n} pairs with lower ≤ upper needed"
                )));
            }
        }
        // The end points hold both their own bounds and the path's: an empty intersection is
        // a problem with no solution (and no starting point inside the bounds).
        for (what, (lo, hi)) in [("initial", &bounds.x0), ("final", &bounds.xf)] {
            if let Some(i) = (0..nx).find(|&i| lo[i].max(bounds.x.0[i]) > hi[i].min(bounds.x.1[i]))
            {
                return Err(Error::Input(format!(
                    "the {what} state {i} must lie in [{}, {}], outside its path bounds [{}, {}]: no trajectory can start or end there",
                    lo[i], hi[i], bounds.x.0[i], bounds.x.1[i]
                )));
            }
        }
        let (tau, w) = gauss_points(mesh.nodes);
        let d = differentiation_matrix(&tau);
        let s = mesh.breaks.len() - 1;
        let k = mesh.nodes;
        let n_var = (s * (k + 1) + 1) * nx + s * k * nu + free_tf as usize;
        let n_con = s * (k * nx + nx + k * nc);
        let mut g = Self {
            ocp,
            bounds,
            mesh,
            tau,
            w,
            d,
            free_tf,
            n_var,
            n_con,
            jac: Pattern::default(),
            hess: Pattern::default(),
            start: None,
        };
        let mut jac = Vec::new();
        g.walk_jacobian(None, &mut |r, c, _| jac.push((r, c)));
        g.jac = Pattern::build(jac.into_iter());
        let mut hess = Vec::new();
        g.walk_hessian(None, 0.0, &[], &mut |r, c, _| hess.push((r, c)));
        g.hess = Pattern::build(hess.into_iter());
        Ok(g)
    }

    /// Starts the solve from `guess(t) = (states, controls)` instead of [`Ocp::guess`] (a
    /// trajectory computed once, e.g. a nominal run).
    pub fn with_guess(mut self, guess: &dyn Fn(f64) -> (Vec<f64>, Vec<f64>)) -> Self {
        let mut x = vec![0.0; self.n_var];
        self.fill_initial(&mut x, guess);
        self.start = Some(x);
        self
    }

    fn fill_initial(&self, x: &mut [f64], guess: &dyn Fn(f64) -> (Vec<f64>, Vec<f64>)) {
        let (nx, nu) = (self.ocp.nx(), self.ocp.nu());
        let t0 = self.bounds.t0;
        let tf = match self.bounds.tf {
            FinalTime::Fixed(t) => t,
            FinalTime::Free { guess, .. } => guess,
        };
        let k_n = self.mesh.nodes;
        let put_x = |p: usize, t: f64, x: &mut [f64]| {
            let (g, _) = guess(t);
            x[self.xi(p)..self.xi(p) + nx].copy_from_slice(&g);
        };
        for s in 0..self.intervals() {
            put_x(s * (k_n + 1), t0 + (tf - t0) * self.mesh.breaks[s], x);
            for k in 0..k_n {
                let t = t0 + (tf - t0) * self.fraction(s, k).0;
                put_x(s * (k_n + 1) + 1 + k, t, x);
                let (_, u) = guess(t);
                let up = self.ui(s, k);
                x[up..up + nu].copy_from_slice(&u);
            }
        }
        put_x(self.intervals() * (k_n + 1), tf, x);
        if self.free_tf {
            x[self.tfi()] = tf;
        }
        // Inside the bounds, where the interior point starts anyway.
        let (mut xl, mut xu) = (vec![0.0; self.n_var], vec![0.0; self.n_var]);
        self.bounds(&mut xl, &mut xu);
        for ((v, l), u) in x.iter_mut().zip(&xl).zip(&xu) {
            *v = v.clamp(*l, *u);
        }
    }

    /// Interval `s`'s first collocation row, its quadrature rows' start and its path rows'
    /// start (rows: K·nx collocation, nx quadrature, K·nc path per interval).
    fn rows_of(&self, s: usize) -> (usize, usize, usize) {
        let (nx, nc, k_n) = (self.ocp.nx(), self.ocp.nc(), self.mesh.nodes);
        let row = s * (k_n * nx + nx + k_n * nc);
        (row, row + k_n * nx, row + k_n * nx + nx)
    }

    fn intervals(&self) -> usize {
        self.mesh.breaks.len() - 1
    }

    /// Index of state point `p` (interval `s`: `s (K + 1)` its start, `+ k` its Gauss point k).
    fn xi(&self, p: usize) -> usize {
        p * self.ocp.nx()
    }

    fn ui(&self, s: usize, k: usize) -> usize {
        let nx = self.ocp.nx();
        let pts = self.intervals() * (self.mesh.nodes + 1) + 1;
        pts * nx + (s * self.mesh.nodes + k) * self.ocp.nu()
    }

    fn tfi(&self) -> usize {
        self.n_var - 1
    }

    fn tf(&self, x: &[f64]) -> f64 {
        match self.bounds.tf {
            FinalTime::Fixed(t) => t,
            FinalTime::Free { .. } => x[self.tfi()],
        }
    }

    /// Horizon fraction of Gauss point `k` of interval `s`, and the interval's length fraction.
    fn fraction(&self, s: usize, k: usize) -> (f64, f64) {
        let (a, b) = (self.mesh.breaks[s], self.mesh.breaks[s + 1]);
        (a + (self.tau[k] + 1.0) / 2.0 * (b - a), b - a)
    }

    /// The node variables `z = (x, u[, t_f])` of Gauss point (s, k) and their global indices.
    fn node(&self, x: &[f64], s: usize, k: usize) -> (Vec<f64>, Vec<usize>) {
        let (nx, nu) = (self.ocp.nx(), self.ocp.nu());
        let xp = self.xi(s * (self.mesh.nodes + 1) + 1 + k);
        let up = self.ui(s, k);
        let mut idx: Vec<usize> = (xp..xp + nx).chain(up..up + nu).collect();
        if self.free_tf {
            idx.push(self.tfi());
        }
        let z = idx
            .iter()
            .map(|&i| x.get(i).copied().unwrap_or(0.0))
            .collect();
        (z, idx)
    }

    /// At node variables `z` (as scalars S): time, `(h/2) f`, `(h/2) L`, `c`.
    fn node_model<S: Scalar>(&self, z: &[S], s: usize, k: usize) -> Option<(Vec<S>, S, Vec<S>)> {
        let (nx, nu, nc) = (self.ocp.nx(), self.ocp.nu(), self.ocp.nc());
        let t0 = self.bounds.t0;
        let tf = if self.free_tf {
            z[nx + nu]
        } else {
            S::cst(self.tf(&[]))
        };
        let (frac, len) = self.fraction(s, k);
        let span = tf - t0;
        let t = span * frac + t0;
        let half = span * (len / 2.0);
        let (xs, us) = (&z[..nx], &z[nx..nx + nu]);
        let mut f = vec![S::cst(0.0); nx];
        if !self.ocp.dynamics(t, xs, us, &mut f) {
            return None;
        }
        let mut c = vec![S::cst(0.0); nc];
        if !self.ocp.path(t, xs, us, &mut c) {
            return None;
        }
        let l = self.ocp.running_cost(t, xs, us) * half;
        Some((f.into_iter().map(|v| v * half).collect(), l, c))
    }

    fn duals<D: Scalar>(z: &[f64], var: impl Fn(f64, usize) -> D) -> Vec<D> {
        z.iter().enumerate().map(|(i, &v)| var(v, i)).collect()
    }

    /// The final state's indices and (with a free final time) t_f's.
    fn final_vars(&self) -> Vec<usize> {
        let p = self.intervals() * (self.mesh.nodes + 1);
        let mut v: Vec<usize> = (self.xi(p)..self.xi(p) + self.ocp.nx()).collect();
        if self.free_tf {
            v.push(self.tfi());
        }
        v
    }

    fn terminal<S: Scalar>(&self, z: &[S]) -> S {
        let nx = self.ocp.nx();
        let tf = if self.free_tf {
            z[nx]
        } else {
            S::cst(self.tf(&[]))
        };
        self.ocp.terminal_cost(tf, &z[..nx])
    }

    /// Every Jacobian contribution in a fixed order; values only when `x` is given.
    fn walk_jacobian(&self, x: Option<&[f64]>, emit: &mut dyn FnMut(usize, usize, f64)) -> bool {
        let (nx, nc) = (self.ocp.nx(), self.ocp.nc());
        let k_n = self.mesh.nodes;
        for s in 0..self.intervals() {
            let start = s * (k_n + 1);
            let (row, quad_row, path_row) = self.rows_of(s);
            for k in 0..k_n {
                let (z, idx) = self.node(x.unwrap_or(&[]), s, k);
                let model = match x {
                    Some(_) => match self.node_model(&Self::duals(&z, Dual::<N>::var), s, k) {
                        Some(m) => Some(m),
                        None => return false,
                    },
                    None => None,
                };
                for i in 0..nx {
                    let r = row + k * nx + i;
                    for j in 0..=k_n {
                        emit(r, self.xi(start + j) + i, self.d[k * (k_n + 1) + j]);
                    }
                    for (a, &col) in idx.iter().enumerate() {
                        let v = model.as_ref().map_or(0.0, |m| m.0[i].g[a]);
                        emit(r, col, -v);
                        emit(quad_row + i, col, -self.w[k] * v);
                    }
                }
                for j in 0..nc {
                    for (a, &col) in idx.iter().enumerate() {
                        emit(
                            path_row + k * nc + j,
                            col,
                            model.as_ref().map_or(0.0, |m| m.2[j].g[a]),
                        );
                    }
                }
            }
            for i in 0..nx {
                emit(quad_row + i, self.xi(start + k_n + 1) + i, 1.0);
                emit(quad_row + i, self.xi(start) + i, -1.0);
            }
        }
        true
    }

    /// Every lower-triangle Hessian contribution of `σ J + λᵀ g` in a fixed order.
    fn walk_hessian(
        &self,
        x: Option<&[f64]>,
        sigma: f64,
        lambda: &[f64],
        emit: &mut dyn FnMut(usize, usize, f64),
    ) -> bool {
        let (nx, nc) = (self.ocp.nx(), self.ocp.nc());
        let k_n = self.mesh.nodes;
        let mut put = |idx: &[usize], h: Option<&[[f64; N]; N]>| {
            for (a, &ga) in idx.iter().enumerate() {
                for (b, &gb) in idx.iter().enumerate() {
                    if ga >= gb {
                        emit(ga, gb, h.map_or(0.0, |h| h[a][b]));
                    }
                }
            }
        };
        for s in 0..self.intervals() {
            let (row, quad_row, path_row) = self.rows_of(s);
            for k in 0..k_n {
                let (z, idx) = self.node(x.unwrap_or(&[]), s, k);
                match x {
                    None => put(&idx, None),
                    Some(_) => {
                        let Some((f, l, c)) =
                            self.node_model(&Self::duals(&z, Dual2::<N>::var), s, k)
                        else {
                            return false;
                        };
                        // φ = σ w_k (h/2) L − Σ_i (λ_col + w_k λ_quad)(h/2) f_i + Σ_j μ_j c_j.
                        let mut phi = l * (sigma * self.w[k]);
                        for (i, fi) in f.iter().enumerate() {
                            let m = lambda[row + k * nx + i] + self.w[k] * lambda[quad_row + i];
                            phi = phi - *fi * m;
                        }
                        for (j, cj) in c.iter().enumerate() {
                            phi = phi + *cj * lambda[path_row + k * nc + j];
                        }
                        put(&idx, Some(&phi.h));
                    }
                }
            }
        }
        let fv = self.final_vars();
        match x {
            None => put(&fv, None),
            Some(x) => {
                let z: Vec<f64> = fv.iter().map(|&i| x[i]).collect();
                let t = self.terminal(&Self::duals(&z, Dual2::<N>::var)) * sigma;
                put(&fv, Some(&t.h));
            }
        }
        true
    }

    /// The trajectory, costates and KKT residuals of a solver's outcome.
    pub fn solution(&self, out: &NlpOutcome) -> Result<OcpSolution> {
        let (nx, nu) = (self.ocp.nx(), self.ocp.nu());
        let x = &out.x;
        let tf = self.tf(x);
        let t0 = self.bounds.t0;
        let k_n = self.mesh.nodes;
        let cost = self
            .objective(x)
            .ok_or_else(|| Error::Input("the optimal point cannot be evaluated".into()))?;
        let mut sol = OcpSolution {
            t: Vec::new(),
            x: Vec::new(),
            t_u: Vec::new(),
            u: Vec::new(),
            costate: Vec::new(),
            path_multipliers: Vec::new(),
            control_bound_multipliers: Vec::new(),
            state_bound_multipliers: Vec::new(),
            tf,
            cost,
            kkt: kkt_residuals(self, out),
        };
        let nc = self.ocp.nc();
        for s in 0..self.intervals() {
            let start = s * (k_n + 1);
            sol.t.push(t0 + (tf - t0) * self.mesh.breaks[s]);
            sol.x.push(x[self.xi(start)..self.xi(start) + nx].to_vec());
            let (row, quad_row, path_row) = self.rows_of(s);
            for k in 0..k_n {
                let (frac, len) = self.fraction(s, k);
                let t = t0 + (tf - t0) * frac;
                // The point's quadrature weight w_k h_s/2 [s]: NLP multipliers over it are the
                // continuous-time ones.
                let weight = self.w[k] * (tf - t0) * len / 2.0;
                let bound = |i: usize| (out.z_upper[i] - out.z_lower[i]) / weight;
                let xp = self.xi(start + 1 + k);
                sol.t.push(t);
                sol.x.push(x[xp..xp + nx].to_vec());
                sol.t_u.push(t);
                let up = self.ui(s, k);
                sol.u.push(x[up..up + nu].to_vec());
                sol.path_multipliers.push(
                    (0..nc)
                        .map(|j| out.lambda[path_row + k * nc + j] / weight)
                        .collect(),
                );
                sol.control_bound_multipliers
                    .push((up..up + nu).map(bound).collect());
                sol.state_bound_multipliers
                    .push((xp..xp + nx).map(bound).collect());
                // λ(τ_k) = −(Λ_k / w_k + Λ_quad) with L = f + Λᵀg (§9.6).
                sol.costate.push(
                    (0..nx)
                        .map(|i| {
                            -(out.lambda[row + k * nx + i] / self.w[k] + out.lambda[quad_row + i])
                        })
                        .collect(),
                );
            }
        }
        let end = self.xi(self.intervals() * (k_n + 1));
        sol.t.push(tf);
        sol.x.push(x[end..end + nx].to_vec());
        Ok(sol)
    }

    /// The control at time `t`: within each interval, the polynomial through its Gauss points
    /// (at a break, the later interval's). A caller that knows the interval it integrates over
    /// uses [`Gpm::control_in`]: a time rounded at a break may fall in either.
    pub fn control_at(&self, sol: &OcpSolution, t: f64) -> Vec<f64> {
        let t0 = self.bounds.t0;
        let frac = ((t - t0) / (sol.tf - t0)).clamp(0.0, 1.0);
        let s = match self.mesh.breaks.partition_point(|&b| b <= frac) {
            0 => 0,
            p => (p - 1).min(self.intervals() - 1),
        };
        self.control_in(sol, s, t)
    }

    /// The control at time `t` by interval `s`'s polynomial (`t` clamped into the interval, so
    /// a time that rounds a hair outside it never extrapolates the polynomial).
    pub fn control_in(&self, sol: &OcpSolution, s: usize, t: f64) -> Vec<f64> {
        let t0 = self.bounds.t0;
        let frac = (t - t0) / (sol.tf - t0);
        let (a, b) = (self.mesh.breaks[s], self.mesh.breaks[s + 1]);
        let tau = (2.0 * (frac - a) / (b - a) - 1.0).clamp(-1.0, 1.0);
        let l = lagrange_weights(&self.tau, tau);
        let k_n = self.mesh.nodes;
        (0..self.ocp.nu())
            .map(|j| (0..k_n).map(|k| l[k] * sol.u[s * k_n + k][j]).sum())
            .collect()
    }

    /// Flies the optimal control from the solution's initial state with classical RK4
    /// (`steps` per interval) and returns the states at each interval end (after the initial
    /// one) and the largest difference from the solution's there, per state.
    pub fn repropagate(
        &self,
        sol: &OcpSolution,
        steps: usize,
    ) -> Result<(Vec<Vec<f64>>, Vec<f64>)> {
        let nx = self.ocp.nx();
        let t0 = self.bounds.t0;
        let k_n = self.mesh.nodes;
        let mut xs = sol.x[0].clone();
        let mut ends = Vec::new();
        let mut err = vec![0.0f64; nx];
        // Each step flies its own interval's control polynomial (issue 28: a time fraction
        // rounded below an interval's start used to pick the previous interval's, extrapolated).
        let f = |s: usize, t: f64, x: &[f64]| -> Result<Vec<f64>> {
            let mut d = vec![0.0; nx];
            if !self.ocp.dynamics(t, x, &self.control_in(sol, s, t), &mut d) {
                return Err(Error::Input(format!(
                    "the re-propagation left the model's domain at t = {t} s"
                )));
            }
            Ok(d)
        };
        for s in 0..self.intervals() {
            let (ta, tb) = (
                t0 + (sol.tf - t0) * self.mesh.breaks[s],
                t0 + (sol.tf - t0) * self.mesh.breaks[s + 1],
            );
            let h = (tb - ta) / steps as f64;
            for i in 0..steps {
                let t = ta + i as f64 * h;
                let (tm, te) = (t + h / 2.0, t + h);
                let k1 = f(s, t, &xs)?;
                let y: Vec<f64> = xs.iter().zip(&k1).map(|(x, k)| x + h / 2.0 * k).collect();
                let k2 = f(s, tm, &y)?;
                let y: Vec<f64> = xs.iter().zip(&k2).map(|(x, k)| x + h / 2.0 * k).collect();
                let k3 = f(s, tm, &y)?;
                let y: Vec<f64> = xs.iter().zip(&k3).map(|(x, k)| x + h * k).collect();
                let k4 = f(s, te, &y)?;
                for j in 0..nx {
                    xs[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
            }
            let target = &sol.x[(s + 1) * (k_n + 1)];
            for j in 0..nx {
                err[j] = err[j].max((xs[j] - target[j]).abs());
            }
            ends.push(xs.clone());
        }
        Ok((ends, err))
    }
}

impl<P: Ocp, const N: usize> Nlp for Gpm<'_, P, N> {
    fn n(&self) -> usize {
        self.n_var
    }
    fn m(&self) -> usize {
        self.n_con
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64]) {
        let (nx, nu) = (self.ocp.nx(), self.ocp.nu());
        let b = &self.bounds;
        let pts = self.intervals() * (self.mesh.nodes + 1) + 1;
        for p in 0..pts {
            for i in 0..nx {
                let (mut lo, mut hi) = (b.x.0[i], b.x.1[i]);
                if p == 0 {
                    lo = lo.max(b.x0.0[i]);
                    hi = hi.min(b.x0.1[i]);
                }
                if p == pts - 1 {
                    lo = lo.max(b.xf.0[i]);
                    hi = hi.min(b.xf.1[i]);
                }
                xl[p * nx + i] = lo;
                xu[p * nx + i] = hi;
            }
        }
        for q in 0..self.intervals() * self.mesh.nodes {
            for j in 0..nu {
                xl[pts * nx + q * nu + j] = b.u.0[j];
                xu[pts * nx + q * nu + j] = b.u.1[j];
            }
        }
        if let FinalTime::Free { lo, hi, .. } = b.tf {
            xl[self.tfi()] = lo;
            xu[self.tfi()] = hi;
        }
    }

    fn constraint_bounds(&self, gl: &mut [f64], gu: &mut [f64]) {
        let nc = self.ocp.nc();
        let k_n = self.mesh.nodes;
        for s in 0..self.intervals() {
            let (row, _, path_row) = self.rows_of(s);
            gl[row..path_row].fill(0.0);
            gu[row..path_row].fill(0.0);
            for k in 0..k_n {
                let r = path_row + k * nc;
                gl[r..r + nc].copy_from_slice(&self.bounds.path.0);
                gu[r..r + nc].copy_from_slice(&self.bounds.path.1);
            }
        }
    }

    fn initial(&self, x: &mut [f64]) {
        match &self.start {
            Some(s) => x.copy_from_slice(s),
            None => self.fill_initial(x, &|t| self.ocp.guess(t)),
        }
    }

    fn objective(&self, x: &[f64]) -> Option<f64> {
        let mut j = 0.0;
        for s in 0..self.intervals() {
            for k in 0..self.mesh.nodes {
                let (z, _) = self.node(x, s, k);
                let (_, l, _) = self.node_model(&z, s, k)?;
                j += self.w[k] * l;
            }
        }
        let z: Vec<f64> = self.final_vars().iter().map(|&i| x[i]).collect();
        Some(j + self.terminal(&z))
    }

    fn gradient(&self, x: &[f64], g: &mut [f64]) -> bool {
        g.iter_mut().for_each(|v| *v = 0.0);
        for s in 0..self.intervals() {
            for k in 0..self.mesh.nodes {
                let (z, idx) = self.node(x, s, k);
                let Some((_, l, _)) = self.node_model(&Self::duals(&z, Dual::<N>::var), s, k)
                else {
                    return false;
                };
                for (a, &i) in idx.iter().enumerate() {
                    g[i] += self.w[k] * l.g[a];
                }
            }
        }
        let fv = self.final_vars();
        let z: Vec<f64> = fv.iter().map(|&i| x[i]).collect();
        let t = self.terminal(&Self::duals(&z, Dual::<N>::var));
        for (a, &i) in fv.iter().enumerate() {
            g[i] += t.g[a];
        }
        true
    }

    fn constraints(&self, x: &[f64], g: &mut [f64]) -> bool {
        let (nx, nc) = (self.ocp.nx(), self.ocp.nc());
        let k_n = self.mesh.nodes;
        for s in 0..self.intervals() {
            let start = s * (k_n + 1);
            let (row, quad_row, path_row) = self.rows_of(s);
            for i in 0..nx {
                g[quad_row + i] = x[self.xi(start + k_n + 1) + i] - x[self.xi(start) + i];
            }
            for k in 0..k_n {
                let (z, _) = self.node(x, s, k);
                let Some((f, _, c)) = self.node_model(&z, s, k) else {
                    return false;
                };
                for i in 0..nx {
                    let dx: f64 = (0..=k_n)
                        .map(|j| self.d[k * (k_n + 1) + j] * x[self.xi(start + j) + i])
                        .sum();
                    g[row + k * nx + i] = dx - f[i];
                    g[quad_row + i] -= self.w[k] * f[i];
                }
                g[path_row + k * nc..path_row + (k + 1) * nc].copy_from_slice(&c);
            }
        }
        true
    }

    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        (self.jac.rows.clone(), self.jac.cols.clone())
    }

    fn jacobian(&self, x: &[f64], vals: &mut [f64]) -> bool {
        vals.iter_mut().for_each(|v| *v = 0.0);
        let mut n = 0;
        let slots = &self.jac.slots;
        self.walk_jacobian(Some(x), &mut |_, _, v| {
            vals[slots[n]] += v;
            n += 1;
        })
    }

    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        (self.hess.rows.clone(), self.hess.cols.clone())
    }

    fn hessian(&self, x: &[f64], sigma: f64, lambda: &[f64], vals: &mut [f64]) -> bool {
        vals.iter_mut().for_each(|v| *v = 0.0);
        let mut n = 0;
        let slots = &self.hess.slots;
        self.walk_hessian(Some(x), sigma, lambda, &mut |_, _, v| {
            vals[slots[n]] += v;
            n += 1;
        })
    }
}
