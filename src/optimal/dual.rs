//! Forward-mode automatic differentiation for the optimal-control transcription
//! (docs/physics.md §9.6): [`Dual`] carries a value and its gradient, [`Dual2`] also its
//! Hessian, over `N` independent variables (the unused trailing ones stay zero). A model written
//! once, generic over [`Scalar`], gives its values (f64), its exact Jacobian ([`Dual`]) and its
//! exact Hessian ([`Dual2`]).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A number the models are written over: `f64`, [`Dual`] or [`Dual2`].
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant.
    fn cst(v: f64) -> Self;
    /// The value.
    fn value(&self) -> f64;
    /// `f(x_1 … x_m)` from its value, gradient `g[i] = ∂f/∂x_i` and Hessian `h[i·m + j]`
    /// (row-major, symmetric) at the arguments' values: the chain rule to the order carried.
    fn chain(args: &[Self], f: f64, g: &[f64], h: &[f64]) -> Self;

    /// `sin x`.
    fn sin(self) -> Self {
        let v = self.value();
        Self::chain(&[self], v.sin(), &[v.cos()], &[-v.sin()])
    }
    /// `cos x`.
    fn cos(self) -> Self {
        let v = self.value();
        Self::chain(&[self], v.cos(), &[-v.sin()], &[-v.cos()])
    }
    /// `√x` (x > 0 for the derivatives).
    fn sqrt(self) -> Self {
        let v = self.value();
        let s = v.sqrt();
        Self::chain(&[self], s, &[0.5 / s], &[-0.25 / (s * v)])
    }
    /// `exp x`.
    fn exp(self) -> Self {
        let e = self.value().exp();
        Self::chain(&[self], e, &[e], &[e])
    }
    /// `asin x` (|x| < 1 for the derivatives).
    fn asin(self) -> Self {
        let v = self.value();
        let r = 1.0 - v * v;
        Self::chain(&[self], v.asin(), &[1.0 / r.sqrt()], &[v / (r * r.sqrt())])
    }
    /// `atan2(self, x)`, the angle of (x, self).
    fn atan2(self, x: Self) -> Self {
        let (a, b) = (self.value(), x.value());
        let r2 = a * a + b * b;
        let r4 = r2 * r2;
        Self::chain(
            &[self, x],
            a.atan2(b),
            &[b / r2, -a / r2],
            &[
                -2.0 * a * b / r4,
                (a * a - b * b) / r4,
                (a * a - b * b) / r4,
                2.0 * a * b / r4,
            ],
        )
    }
    /// `x²`.
    fn sq(self) -> Self {
        self * self
    }
}

impl Scalar for f64 {
    fn cst(v: f64) -> Self {
        v
    }
    fn value(&self) -> f64 {
        *self
    }
    fn chain(_: &[Self], f: f64, _: &[f64], _: &[f64]) -> Self {
        f
    }
}

/// A value and its gradient over `N` variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub v: f64,
    /// `∂/∂z_i`.
    pub g: [f64; N],
}

/// A value, its gradient and its Hessian over `N` variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual2<const N: usize> {
    /// The value.
    pub v: f64,
    /// `∂/∂z_i`.
    pub g: [f64; N],
    /// `∂²/∂z_i∂z_j` (symmetric).
    pub h: [[f64; N]; N],
}

impl<const N: usize> Dual<N> {
    /// The independent variable `z_i = v`.
    pub fn var(v: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        Self { v, g }
    }
}

impl<const N: usize> Dual2<N> {
    /// The independent variable `z_i = v`.
    pub fn var(v: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        Self {
            v,
            g,
            h: [[0.0; N]; N],
        }
    }
}

impl<const N: usize> Scalar for Dual<N> {
    fn cst(v: f64) -> Self {
        Self { v, g: [0.0; N] }
    }
    fn value(&self) -> f64 {
        self.v
    }
    fn chain(args: &[Self], f: f64, g: &[f64], _: &[f64]) -> Self {
        let mut out = Self::cst(f);
        for (a, &ga) in args.iter().zip(g) {
            for k in 0..N {
                out.g[k] += ga * a.g[k];
            }
        }
        out
    }
}

impl<const N: usize> Scalar for Dual2<N> {
    fn cst(v: f64) -> Self {
        Self {
            v,
            g: [0.0; N],
            h: [[0.0; N]; N],
        }
    }
    fn value(&self) -> f64 {
        self.v
    }
    fn chain(args: &[Self], f: f64, g: &[f64], h: &[f64]) -> Self {
        let m = args.len();
        let mut out = Self::cst(f);
        for (i, a) in args.iter().enumerate() {
            for k in 0..N {
                out.g[k] += g[i] * a.g[k];
            }
            for r in 0..N {
                for c in 0..N {
                    out.h[r][c] += g[i] * a.h[r][c];
                }
            }
            for (j, b) in args.iter().enumerate() {
                let hij = h[i * m + j];
                if hij == 0.0 {
                    continue;
                }
                for r in 0..N {
                    if a.g[r] == 0.0 {
                        continue;
                    }
                    for c in 0..N {
                        out.h[r][c] += hij * a.g[r] * b.g[c];
                    }
                }
            }
        }
        out
    }
}

macro_rules! arithmetic {
    ($t:ident) => {
        impl<const N: usize> Add for $t<N> {
            type Output = Self;
            fn add(self, b: Self) -> Self {
                Self::chain(&[self, b], self.v + b.v, &[1.0, 1.0], &[0.0; 4])
            }
        }
        impl<const N: usize> Sub for $t<N> {
            type Output = Self;
            fn sub(self, b: Self) -> Self {
                Self::chain(&[self, b], self.v - b.v, &[1.0, -1.0], &[0.0; 4])
            }
        }
        impl<const N: usize> Mul for $t<N> {
            type Output = Self;
            fn mul(self, b: Self) -> Self {
                Self::chain(
                    &[self, b],
                    self.v * b.v,
                    &[b.v, self.v],
                    &[0.0, 1.0, 1.0, 0.0],
                )
            }
        }
        impl<const N: usize> Div for $t<N> {
            type Output = Self;
            fn div(self, b: Self) -> Self {
                let (x, y) = (self.v, b.v);
                Self::chain(
                    &[self, b],
                    x / y,
                    &[1.0 / y, -x / (y * y)],
                    &[0.0, -1.0 / (y * y), -1.0 / (y * y), 2.0 * x / (y * y * y)],
                )
            }
        }
        impl<const N: usize> Neg for $t<N> {
            type Output = Self;
            fn neg(self) -> Self {
                self * -1.0
            }
        }
        impl<const N: usize> Add<f64> for $t<N> {
            type Output = Self;
            fn add(mut self, b: f64) -> Self {
                self.v += b;
                self
            }
        }
        impl<const N: usize> Sub<f64> for $t<N> {
            type Output = Self;
            fn sub(mut self, b: f64) -> Self {
                self.v -= b;
                self
            }
        }
        impl<const N: usize> Div<f64> for $t<N> {
            type Output = Self;
            fn div(self, b: f64) -> Self {
                self * (1.0 / b)
            }
        }
    };
}
arithmetic!(Dual);
arithmetic!(Dual2);

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    fn mul(mut self, b: f64) -> Self {
        self.v *= b;
        self.g.iter_mut().for_each(|g| *g *= b);
        self
    }
}

impl<const N: usize> Mul<f64> for Dual2<N> {
    type Output = Self;
    fn mul(mut self, b: f64) -> Self {
        self.v *= b;
        self.g.iter_mut().for_each(|g| *g *= b);
        self.h.iter_mut().flatten().for_each(|h| *h *= b);
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A function using every operation, for the derivative checks.
    fn f<S: Scalar>(x: S, y: S) -> S {
        (x * y + x.sin() * y.cos()) / (x.sq() + 2.0).sqrt() - (y * 0.3).exp() * (x * 0.5).asin()
            + y.atan2(x + 3.0)
            - x / 4.0
            + 1.0
    }

    #[test]
    fn gradient_and_hessian_match_differences() {
        let (x0, y0) = (0.7, -1.3);
        let d = f(Dual::<2>::var(x0, 0), Dual::<2>::var(y0, 1));
        let d2 = f(Dual2::<2>::var(x0, 0), Dual2::<2>::var(y0, 1));
        assert_eq!(d.v, f(x0, y0));
        assert!((d2.v - d.v).abs() < 1e-15);
        let e = 1e-5;
        let gx = (f(x0 + e, y0) - f(x0 - e, y0)) / (2.0 * e);
        let gy = (f(x0, y0 + e) - f(x0, y0 - e)) / (2.0 * e);
        for (a, b) in [(d.g[0], gx), (d.g[1], gy), (d2.g[0], gx), (d2.g[1], gy)] {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        // The Hessian against differences of the exact gradient.
        let grad = |x: f64, y: f64| f(Dual::<2>::var(x, 0), Dual::<2>::var(y, 1)).g;
        for j in 0..2 {
            let (dx, dy) = if j == 0 { (e, 0.0) } else { (0.0, e) };
            let (p, m) = (grad(x0 + dx, y0 + dy), grad(x0 - dx, y0 - dy));
            for i in 0..2 {
                let fd = (p[i] - m[i]) / (2.0 * e);
                assert!(
                    (d2.h[i][j] - fd).abs() < 1e-8,
                    "h[{i}][{j}] {} vs {fd}",
                    d2.h[i][j]
                );
            }
        }
        assert_eq!(d2.h[0][1], d2.h[1][0]);
    }
}
