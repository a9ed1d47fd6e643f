//! Time response of the linearised attitude equations (REFERENCE.md §9), in orbital time
//! `τ = n t` (primes are d/dτ):
//!
//! * pitch: `θ'' + (3k2 + a_p(τ)) θ = 0`,
//! * roll–yaw: `φ'' + 4k1 φ + (k1 − 1) ψ' = 0`, `ψ'' + (k3 + a_y(τ)) ψ + (1 − k3) φ' = 0`,
//!
//! with the aerodynamic stiffness scaled by the dynamic pressure around the orbit,
//! `a(τ) = a · g(τ)`, `g = 1` (constant q) or `g(τ) = 1 + ε cos τ` with `ε = (r − 1)/(r + 1)` for a
//! day/night density ratio `r` (peak at τ = 0). Integrated with classical fixed-step RK4.

/// How the dynamic pressure varies around the orbit (mean 1).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub enum Modulation {
    /// Constant q.
    Constant,
    /// `1 + ε cos τ`, `ε = (r − 1)/(r + 1)` for day/night ratio `r ≥ 1`.
    DayNight {
        /// Day/night density ratio.
        ratio: f64,
    },
}

impl Modulation {
    /// `g(τ)`.
    pub fn factor(&self, tau: f64) -> f64 {
        match *self {
            Modulation::Constant => 1.0,
            Modulation::DayNight { ratio } => 1.0 + (ratio - 1.0) / (ratio + 1.0) * tau.cos(),
        }
    }
}

/// The linear system: inertia ratios, mean aerodynamic stiffness and its modulation.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Linear {
    /// `(k1, k2, k3)`.
    pub k: [f64; 3],
    /// Mean pitch stiffness `a_p`.
    pub a_p: f64,
    /// Mean yaw stiffness `a_y`.
    pub a_y: f64,
    /// q around the orbit.
    pub modulation: Modulation,
}

/// State `[θ, θ', φ, φ', ψ, ψ']` \[rad, rad per unit τ\].
pub type State = [f64; 6];

impl Linear {
    /// `dx/dτ`.
    pub fn rhs(&self, tau: f64, x: &State) -> State {
        let [k1, k2, k3] = self.k;
        let g = self.modulation.factor(tau);
        let [th, dth, ph, dph, ps, dps] = *x;
        [
            dth,
            -(3.0 * k2 + self.a_p * g) * th,
            dph,
            -4.0 * k1 * ph - (k1 - 1.0) * dps,
            dps,
            -(k3 + self.a_y * g) * ps - (1.0 - k3) * dph,
        ]
    }

    /// Integrates from `τ = 0` over `orbits` orbits with `steps_per_orbit` RK4 steps, returning
    /// `(τ, state)` at every step.
    pub fn integrate(&self, x0: State, orbits: f64, steps_per_orbit: usize) -> Vec<(f64, State)> {
        let h = 2.0 * std::f64::consts::PI / steps_per_orbit as f64;
        let n = (orbits * steps_per_orbit as f64).round() as usize;
        let mut out = Vec::with_capacity(n + 1);
        let (mut t, mut x) = (0.0, x0);
        out.push((t, x));
        let add =
            |a: &State, b: &State, k: f64| -> State { std::array::from_fn(|i| a[i] + k * b[i]) };
        for _ in 0..n {
            let k1 = self.rhs(t, &x);
            let k2 = self.rhs(t + 0.5 * h, &add(&x, &k1, 0.5 * h));
            let k3 = self.rhs(t + 0.5 * h, &add(&x, &k2, 0.5 * h));
            let k4 = self.rhs(t + h, &add(&x, &k3, h));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            t += h;
            out.push((t, x));
        }
        out
    }

    /// Pitch energy `θ'² + (3k2 + a_p) θ²` (per unit `I_y n²`), conserved at constant q.
    pub fn pitch_energy(&self, x: &State) -> f64 {
        x[1] * x[1] + (3.0 * self.k[1] + self.a_p) * x[0] * x[0]
    }

    /// Floquet multipliers of the pitch equation over one orbit (`τ = 2π`): the eigenvalues of
    /// the monodromy matrix; all on the unit circle (|λ| = 1) means bounded motion.
    pub fn pitch_floquet(&self, steps_per_orbit: usize) -> [(f64, f64); 2] {
        let col = |x0: State| {
            let end = self.integrate(x0, 1.0, steps_per_orbit).last().unwrap().1;
            [end[0], end[1]]
        };
        let (c1, c2) = (
            col([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            col([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),
        );
        let (tr, det) = (c1[0] + c2[1], c1[0] * c2[1] - c2[0] * c1[1]);
        let disc = tr * tr / 4.0 - det;
        if disc >= 0.0 {
            [(tr / 2.0 + disc.sqrt(), 0.0), (tr / 2.0 - disc.sqrt(), 0.0)]
        } else {
            [(tr / 2.0, (-disc).sqrt()), (tr / 2.0, -(-disc).sqrt())]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Pure gravity-gradient pitch libration: frequency `n sqrt(3 k2)`, i.e. period
    /// `2π / sqrt(3 k2)` in τ; measured from zero crossings over 10 orbits, within 0.1 %.
    #[test]
    fn gravity_gradient_pitch_frequency() {
        let k2 = 0.6;
        let sys = Linear {
            k: [0.5, k2, 0.2],
            a_p: 0.0,
            a_y: 0.0,
            modulation: Modulation::Constant,
        };
        let path = sys.integrate([0.01, 0.0, 0.0, 0.0, 0.0, 0.0], 10.0, 2000);
        let mut crossings = Vec::new();
        for w in path.windows(2) {
            let ((t0, a), (t1, b)) = (w[0], w[1]);
            if a[0] > 0.0 && b[0] <= 0.0 {
                crossings.push(t0 + (t1 - t0) * a[0] / (a[0] - b[0]));
            }
        }
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let expect = 2.0 * PI / (3.0 * k2).sqrt();
        assert!(
            ((period - expect) / expect).abs() < 1e-3,
            "period {period} vs {expect}"
        );
    }

    /// Energy of constant-q pitch motion is conserved by RK4 over 100 orbits: relative drift
    /// below 1e-6 at 2000 steps per orbit (RK4's error is O(h⁴)).
    #[test]
    fn pitch_energy_is_conserved() {
        let sys = Linear {
            k: [0.5, 0.3, 0.2],
            a_p: 2.0,
            a_y: 1.0,
            modulation: Modulation::Constant,
        };
        let path = sys.integrate([0.02, 0.01, 0.01, 0.0, 0.0, 0.005], 100.0, 2000);
        let e0 = sys.pitch_energy(&path[0].1);
        let worst = path
            .iter()
            .map(|(_, x)| ((sys.pitch_energy(x) - e0) / e0).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "energy drift {worst}");
    }

    /// Floquet: constant q gives |λ| = 1 (stable); a strong day/night modulation at the Mathieu
    /// resonance (pitch frequency ½ per orbit) gives |λ| > 1.
    #[test]
    fn floquet_multipliers() {
        let stable = Linear {
            k: [0.5, 0.6, 0.2],
            a_p: 0.0,
            a_y: 0.0,
            modulation: Modulation::Constant,
        };
        for (re, im) in stable.pitch_floquet(4000) {
            assert!(((re * re + im * im).sqrt() - 1.0).abs() < 1e-8);
        }
        // 3k2 + a_p = 0.25: natural frequency 0.5 per orbit, the first parametric resonance.
        let resonant = Linear {
            k: [0.5, 0.0, 0.2],
            a_p: 0.25,
            a_y: 0.0,
            modulation: Modulation::DayNight { ratio: 3.0 },
        };
        let m = resonant
            .pitch_floquet(4000)
            .iter()
            .map(|(re, im)| (re * re + im * im).sqrt())
            .fold(0.0, f64::max);
        assert!(m > 1.05, "parametric resonance must grow: |λ| = {m}");
    }
}
