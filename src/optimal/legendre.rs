//! Legendre–Gauss points, weights and the Gauss pseudospectral differentiation matrix
//! (docs/physics.md §9.6).

/// `P_n(x)` and `P_n'(x)` by the three-term recurrence.
pub fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let n = n as f64;
    // P_n' = n (x P_n − P_{n−1}) / (x² − 1), inside (−1, 1).
    (p1, n * (x * p1 - p0) / (x * x - 1.0))
}

/// The `n` Legendre–Gauss points in (−1, 1), increasing, and their weights
/// `w_k = 2 / ((1 − τ_k²) P_n'(τ_k)²)`: Newton's method from Chebyshev-like guesses.
pub fn gauss_points(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut tau = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        // Root i (decreasing in i) of P_n.
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(n, x);
            let dx = p / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre(n, x);
        tau[n - 1 - i] = x;
        w[n - 1 - i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    (tau, w)
}

/// The Gauss pseudospectral differentiation matrix `D` (n × (n + 1), row-major): the derivative
/// at the Gauss points `τ_1 … τ_n` of the Lagrange interpolant through `τ_0 = −1, τ_1 … τ_n`
/// (barycentric form).
pub fn differentiation_matrix(tau: &[f64]) -> Vec<f64> {
    let n = tau.len();
    let pts: Vec<f64> = std::iter::once(-1.0).chain(tau.iter().copied()).collect();
    let m = n + 1;
    let b: Vec<f64> = (0..m)
        .map(|j| {
            1.0 / (0..m)
                .filter(|&k| k != j)
                .map(|k| pts[j] - pts[k])
                .product::<f64>()
        })
        .collect();
    let mut d = vec![0.0; n * m];
    for k in 1..m {
        let mut diag = 0.0;
        for j in 0..m {
            if j != k {
                let v = b[j] / b[k] / (pts[k] - pts[j]);
                d[(k - 1) * m + j] = v;
                diag -= v;
            }
        }
        d[(k - 1) * m + k] = diag;
    }
    d
}

/// The Lagrange basis through `pts` evaluated at `x`.
pub fn lagrange_weights(pts: &[f64], x: f64) -> Vec<f64> {
    (0..pts.len())
        .map(|j| {
            (0..pts.len())
                .filter(|&k| k != j)
                .map(|k| (x - pts[k]) / (pts[j] - pts[k]))
                .product()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_quadrature_is_exact_to_degree_2n_minus_1() {
        for n in [1, 2, 5, 8, 16, 40] {
            let (tau, w) = gauss_points(n);
            assert!(tau.windows(2).all(|p| p[1] > p[0]));
            for deg in 0..2 * n {
                let q: f64 = tau
                    .iter()
                    .zip(&w)
                    .map(|(t, w)| w * t.powi(deg as i32))
                    .sum();
                let exact = if deg % 2 == 1 {
                    0.0
                } else {
                    2.0 / (deg as f64 + 1.0)
                };
                assert!((q - exact).abs() < 1e-13, "n {n} deg {deg}: {q} vs {exact}");
            }
        }
        // The published 3-point rule.
        let (tau, w) = gauss_points(3);
        assert!((tau[2] - (0.6f64).sqrt()).abs() < 1e-15 && (w[1] - 8.0 / 9.0).abs() < 1e-15);
    }

    #[test]
    fn differentiation_is_exact_on_degree_n() {
        let n = 7;
        let (tau, _) = gauss_points(n);
        let d = differentiation_matrix(&tau);
        let pts: Vec<f64> = std::iter::once(-1.0).chain(tau.iter().copied()).collect();
        for deg in 0..=n as i32 {
            for k in 0..n {
                let s: f64 = (0..=n).map(|j| d[k * (n + 1) + j] * pts[j].powi(deg)).sum();
                let exact = if deg == 0 {
                    0.0
                } else {
                    deg as f64 * tau[k].powi(deg - 1)
                };
                assert!((s - exact).abs() < 1e-11, "deg {deg}: {s} vs {exact}");
            }
        }
    }
}
