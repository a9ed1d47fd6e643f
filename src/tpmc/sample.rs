//! Random numbers and the velocity distributions of test-particle Monte Carlo.
//!
//! Velocities here are in units of a thermal speed `c = sqrt(2kT/m)` unless a function says
//! otherwise. The RNG is counter-based: a stream is keyed by `(seed, attitude, particle)`, so a
//! particle's history does not depend on which thread traced it or in what order.

use glam::DVec3;
use std::f64::consts::PI;

/// SplitMix64 finaliser: a bijective 64-bit mixer (Steele, Lea & Flood 2014).
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A SplitMix64 stream keyed by `(seed, stream, index)`.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// The stream of particle `index` in sub-stream `stream` (e.g. the attitude) of `seed`.
    pub fn new(seed: u64, stream: u64, index: u64) -> Self {
        let k = mix64(seed ^ 0x6a09_e667_f3bc_c909)
            ^ mix64(stream.wrapping_add(0x3c6e_f372_fe94_f82b)).rotate_left(17)
            ^ mix64(index.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        Self { state: mix64(k) }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix64(self.state)
    }

    /// Uniform in the open interval (0, 1): never 0, so `ln` is always finite.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    /// Two independent normal deviates of variance ½ each (Box–Muller): the tangential
    /// components of a Maxwellian in units of `c`.
    #[inline]
    pub fn gauss_half_pair(&mut self) -> (f64, f64) {
        let r = (-self.uniform().ln()).sqrt();
        let (s, c) = (2.0 * PI * self.uniform()).sin_cos();
        (r * c, r * s)
    }
}

/// A normal component `z > 0` of a molecule crossing a surface from a Maxwellian that drifts
/// with normal speed ratio `x` towards it: pdf `∝ z exp(−(z − x)²)` on `z > 0` (the flux-
/// weighted half-range distribution; Parham & Barba 2014 explain why the `z` weight matters).
///
/// Exact rejection sampling. For `−1 ≤ x < 0` the proposal is the Rayleigh `z e^{−z²}`, accepted
/// with `e^{−2|x|z}`; for `x < −1` it is `Gamma(2, 2|x|)`, accepted with `e^{−z²}`. For `x ≥ 0` it is `(x + |w|) e^{−w²}`, `w = z − x > −x`, a two-part mixture
/// (a truncated normal of weight `x (√π/2)(1 + erf x)` and a two-sided Rayleigh of weight
/// `1 − e^{−x²}/2`) that bounds the target, accepted with `z/(x + |w|)`; acceptance ≥ ½.
pub fn inflow_normal(x: f64, rng: &mut Rng) -> f64 {
    if x < -1.0 {
        // Far upstream-moving gas: pdf ∝ z e^{−2|x|z} e^{−z²}; propose z ~ Gamma(2, 2|x|) and
        // accept with e^{−z²} (acceptance → 1 as |x| grows, 0.4 at |x| = 1).
        loop {
            let z = -(rng.uniform().ln() + rng.uniform().ln()) / (-2.0 * x);
            if rng.uniform() < (-z * z).exp() {
                return z;
            }
        }
    }
    if x < 0.0 {
        loop {
            let z = (-rng.uniform().ln()).sqrt();
            if rng.uniform() < (2.0 * x * z).exp() {
                return z;
            }
        }
    }
    let e = (-x * x).exp();
    let w1 = x * 0.5 * crate::gsi::flux::SQRT_PI * libm::erfc(-x);
    let w2 = 1.0 - 0.5 * e;
    loop {
        let w = if rng.uniform() * (w1 + w2) < w1 {
            loop {
                let (g, _) = rng.gauss_half_pair();
                if g > -x {
                    break g;
                }
            }
        } else if rng.uniform() * w2 < 0.5 {
            (-rng.uniform().ln()).sqrt()
        } else {
            -(-(1.0 - rng.uniform() * (1.0 - e)).ln()).sqrt()
        };
        let z = x + w;
        if z > 0.0 && rng.uniform() * (x + w.abs()) < z {
            return z;
        }
    }
}

/// An orthonormal pair `(t1, t2)` with `(t1, t2, n)` right-handed (Duff et al. 2017).
#[inline]
pub fn tangent_basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        DVec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A velocity re-emitted diffusely (Maxwellian flux at thermal speed `c`) from a wall of
/// outward normal `n`: normal part `c sqrt(−ln U)`, tangential parts normal of variance `c²/2`.
#[inline]
pub fn diffuse(n: DVec3, c: f64, rng: &mut Rng) -> DVec3 {
    let vn = (-rng.uniform().ln()).sqrt();
    let (g1, g2) = rng.gauss_half_pair();
    let (t1, t2) = tangent_basis(n);
    c * (vn * n + g1 * t1 + g2 * t2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Moments of `z e^{−(z−x)²}` on `z > 0`: `∫z = e^{−x²}/2 + x(√π/2)(1+erf x)`,
    /// `∫z² = (x/2)e^{−x²} + (x² + ½)(√π/2)(1+erf x)`, `∫z³ = ((x²+1)/2) e^{−x²} + (x³ + 3x/2)(√π/2)(1+erf x)`.
    fn moments(x: f64) -> (f64, f64) {
        let e = (-x * x).exp();
        let z = 0.5 * crate::gsi::flux::SQRT_PI * libm::erfc(-x);
        let m1 = 0.5 * e + x * z;
        let m2 = 0.5 * x * e + (x * x + 0.5) * z;
        let m3 = 0.5 * (x * x + 1.0) * e + (x * x * x + 1.5 * x) * z;
        (m2 / m1, m3 / m1)
    }

    /// The inflow sampler's mean and second moment match the closed forms within 4σ.
    #[test]
    fn inflow_normal_moments() {
        let n = 200_000;
        for &x in &[-20.0, -2.0, -1.0, -0.7, 0.0, 0.3, 1.0, 2.5, 8.0] {
            let mut rng = Rng::new(7, 1, (x * 1000.0) as i64 as u64);
            let (mut s1, mut s2, mut s4) = (0.0, 0.0, 0.0);
            for _ in 0..n {
                let z = inflow_normal(x, &mut rng);
                assert!(z > 0.0);
                s1 += z;
                s2 += z * z;
                s4 += z * z * z * z;
            }
            let (mean, var) = (s1 / n as f64, s2 / n as f64 - (s1 / n as f64).powi(2));
            let (e1, e2) = moments(x);
            let tol1 = 4.0 * (var / n as f64).sqrt();
            let var2 = s4 / n as f64 - (s2 / n as f64).powi(2);
            let tol2 = 4.0 * (var2 / n as f64).sqrt();
            assert!(
                (mean - e1).abs() < tol1,
                "x={x}: mean {mean} vs {e1} (±{tol1})"
            );
            assert!(
                (s2 / n as f64 - e2).abs() < tol2,
                "x={x}: <z²> {} vs {e2}",
                s2 / n as f64
            );
        }
    }

    /// Uniform deviates stay in (0, 1), and streams with neighbouring keys differ.
    #[test]
    fn rng_streams() {
        let mut a = Rng::new(1, 0, 0);
        let mut b = Rng::new(1, 0, 1);
        let mut c = Rng::new(1, 1, 0);
        let (x, y, z) = (a.next_u64(), b.next_u64(), c.next_u64());
        assert!(x != y && y != z && x != z);
        let mut mean = 0.0;
        for _ in 0..100_000 {
            let u = a.uniform();
            assert!(u > 0.0 && u < 1.0);
            mean += u;
        }
        assert!((mean / 1e5 - 0.5).abs() < 4.0 * (1.0 / 12.0f64 / 1e5).sqrt());
    }

    /// Diffuse re-emission: mean normal speed `c√π/2`, tangential variance `c²/2`, and the
    /// tangent basis is orthonormal for any normal.
    #[test]
    fn diffuse_moments_and_basis() {
        let n = DVec3::new(0.3, -0.5, 0.8).normalize();
        let (t1, t2) = tangent_basis(n);
        assert!(t1.dot(n).abs() < 1e-14 && t2.dot(n).abs() < 1e-14 && t1.dot(t2).abs() < 1e-14);
        assert!((t1.cross(t2) - n).length() < 1e-14);
        let (t1z, _) = tangent_basis(DVec3::new(0.0, 0.0, -1.0));
        assert!((t1z.length() - 1.0).abs() < 1e-14);
        let mut rng = Rng::new(3, 0, 0);
        let (m, c) = (200_000, 0.7);
        let (mut vn, mut vt2) = (0.0, 0.0);
        for _ in 0..m {
            let v = diffuse(n, c, &mut rng);
            assert!(v.dot(n) > 0.0);
            vn += v.dot(n);
            vt2 += v.dot(t1).powi(2);
        }
        let (vn, vt2) = (vn / m as f64, vt2 / m as f64);
        assert!((vn - c * 0.886_226_925_452_758).abs() < 4.0 * c * 0.46 / (m as f64).sqrt());
        assert!((vt2 - 0.5 * c * c).abs() < 4.0 * 0.5 * c * c * 1.5 / (m as f64).sqrt());
    }
}
