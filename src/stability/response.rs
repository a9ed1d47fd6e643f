//! Time response of the linearised attitude equations (docs/physics.md §9), in orbital time
//! `τ = n t` (primes are d/dτ):
//!
//! * pitch: `θ'' + (3k2 + a_p(τ)) θ = 0`,
//! * roll–yaw: `φ'' + 4k1 φ + (k1 − 1) ψ' = 0`, `ψ'' + (k3 + a_y(τ)) ψ + (1 − k3) φ' = 0`,
//!
//! with the aerodynamic stiffness scaled by the dynamic pressure around the orbit,
//! `a(τ) = a · g(τ)`, `g = 1` (constant q) or `g(τ) = 1 + ε cos τ` with `ε = (r − 1)/(r + 1)` for a
//! day/night density ratio `r` (peak at τ = 0), or `g(τ) = q(τ)/q(0)` tabulated from the
//! atmosphere along the orbit. Integrated with RK4 under step-doubling error control. For periodic `g` the
//! Floquet multipliers (eigenvalues of the one-orbit monodromy matrix, 2 × 2 for pitch, 4 × 4 for
//! roll–yaw) decide stability: bounded motion needs every `|λ| ≤ 1`.

/// How the dynamic pressure varies around the orbit.
#[derive(Clone, Debug, serde::Serialize)]
pub enum Modulation {
    /// Constant q.
    Constant,
    /// `1 + ε cos τ`, `ε = (r − 1)/(r + 1)` for day/night ratio `r ≥ 1`.
    DayNight {
        /// Day/night density ratio.
        ratio: f64,
    },
    /// `q(τ)/q(0)` at `τ_k = 2πk/N`, `k = 0 … N−1` (periodic, linear in between): the atmosphere
    /// sampled along one orbit.
    Table {
        /// The samples (`values[0] = 1`).
        values: Vec<f64>,
    },
}

impl Modulation {
    /// `g(τ)`.
    pub fn factor(&self, tau: f64) -> f64 {
        match *self {
            Modulation::Constant => 1.0,
            Modulation::DayNight { ratio } => 1.0 + (ratio - 1.0) / (ratio + 1.0) * tau.cos(),
            Modulation::Table { ref values } => {
                let n = values.len();
                let x = tau.rem_euclid(2.0 * std::f64::consts::PI) / (2.0 * std::f64::consts::PI)
                    * n as f64;
                let i = (x.floor() as usize).min(n - 1);
                let f = x - i as f64;
                values[i] + f * (values[(i + 1) % n] - values[i])
            }
        }
    }
}

/// The linear system: inertia ratios, mean aerodynamic stiffness and its modulation.
#[derive(Clone, Debug, serde::Serialize)]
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

/// Local error tolerance of [`Linear::integrate`], relative to the state's size.
pub const RTOL: f64 = 1e-11;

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

    /// About how many RK4 steps [`Linear::integrate`] takes: at least one per sample, and about
    /// 300 per radian of the fastest natural frequency `ω = √max|stiffness|` (per unit τ), which
    /// the error control needs at [`RTOL`]. Used to refuse runs of hours up front.
    pub fn work_estimate(&self, orbits: f64, samples_per_orbit: usize) -> f64 {
        let stiff = self.stiffness_bounds().1;
        let per_orbit =
            (samples_per_orbit as f64).max(300.0 * 2.0 * std::f64::consts::PI * stiff.sqrt());
        orbits * per_orbit
    }

    /// The scale of the motion's exponential growth rate per unit τ where a restoring
    /// stiffness is negative: `√s + c`, with `s` the most negative stiffness over the orbit's
    /// `q` (pitch `3k2 + a_p g`, roll `4k1`, yaw `k3 + a_y g`) and `c = |k1 − 1| + |1 − k3|` the
    /// gyroscopic coupling's size; 0 when every stiffness restores (a gyroscopic instability
    /// there grows at a rate of order 1, which [`Linear::integrate`] stops at 1e150 if need be).
    pub fn growth_bound(&self) -> f64 {
        let [k1, _, k3] = self.k;
        let s = self.stiffness_bounds().0;
        if s > 0.0 {
            s.sqrt() + (k1 - 1.0).abs() + (1.0 - k3).abs()
        } else {
            0.0
        }
    }

    /// `(largest negative stiffness (as a positive number, 0 if none), largest |stiffness|,
    /// at least 1)` over the modulation's range of `q`.
    fn stiffness_bounds(&self) -> (f64, f64) {
        let g = match &self.modulation {
            Modulation::Constant => 1.0,
            Modulation::DayNight { ratio } => 1.0 + ((ratio - 1.0) / (ratio + 1.0)).abs(),
            Modulation::Table { values } => values.iter().fold(0.0f64, |m, v| m.max(v.abs())),
        };
        let [k1, k2, k3] = self.k;
        let stiff = [
            3.0 * k2.abs() + self.a_p.abs() * g,
            4.0 * k1.abs() + (k1 - 1.0).abs(),
            k3.abs() + self.a_y.abs() * g + (1.0 - k3).abs(),
        ]
        .into_iter()
        .fold(1.0f64, f64::max);
        // Most negative restoring terms: q's factor runs over [0, g] (a table's or the
        // day-night range within it), so each stiffness's worst value is at 0 or g.
        let worst = |c: f64, a: f64| (c.min(c + a * g)).min(0.0).abs();
        let negative = worst(3.0 * k2, self.a_p)
            .max(worst(4.0 * k1, 0.0))
            .max(worst(k3, self.a_y));
        (negative, stiff)
    }

    /// Integrates from `τ = 0` over `orbits` orbits, returning `(τ, state)` at
    /// `samples_per_orbit` equal intervals per orbit (and τ = 0). Between samples, classical RK4
    /// with step-doubling error control: a step `h` is compared with two steps `h/2`, the local
    /// error `‖y_{h/2,h/2} − y_h‖∞/15` is held below [`RTOL`] × the state's size (the larger of
    /// `‖x‖∞` now and at the start), the accepted state is the Richardson-extrapolated one, and
    /// the step grows or shrinks with `(tol/err)^{1/5}`.
    pub fn integrate(&self, x0: State, orbits: f64, samples_per_orbit: usize) -> Vec<(f64, State)> {
        let dt = 2.0 * std::f64::consts::PI / samples_per_orbit.max(1) as f64;
        let n = (orbits * samples_per_orbit as f64).round() as usize;
        let norm = |x: &State| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale0 = norm(&x0).max(1e-300);
        let mut out = Vec::with_capacity(n + 1);
        let (mut t, mut x) = (0.0, x0);
        out.push((t, x));
        let mut h = dt;
        for k in 1..=n {
            let t_end = k as f64 * dt;
            while t < t_end - 1e-12 * dt {
                // Grown past anything f64 holds (refused up front by the jobs, with the
                // growth bound): stop, leaving the path short.
                if x.iter().any(|v| !v.is_finite()) || norm(&x) > 1e150 * scale0 {
                    return out;
                }
                let step = h.min(t_end - t);
                let big = self.rk4(t, &x, step);
                let half = self.rk4(t, &x, 0.5 * step);
                let small = self.rk4(t + 0.5 * step, &half, 0.5 * step);
                let diff: State = std::array::from_fn(|i| small[i] - big[i]);
                let err = norm(&diff) / 15.0;
                if diff.iter().any(|v| !v.is_finite()) {
                    // The step itself overflowed: no smaller one is finite for long.
                    return out;
                }
                let tol = RTOL * norm(&x).max(scale0);
                if err <= tol {
                    t += step;
                    x = std::array::from_fn(|i| small[i] + diff[i] / 15.0);
                }
                let factor = if err > 0.0 {
                    (0.9 * (tol / err).powf(0.2)).clamp(0.2, 4.0)
                } else {
                    4.0
                };
                h = (step * factor).min(dt);
            }
            t = t_end;
            out.push((t, x));
        }
        out
    }

    /// One classical RK4 step of size `h` from `(t, x)`.
    fn rk4(&self, t: f64, x: &State, h: f64) -> State {
        let add =
            |a: &State, b: &State, k: f64| -> State { std::array::from_fn(|i| a[i] + k * b[i]) };
        let k1 = self.rhs(t, x);
        let k2 = self.rhs(t + 0.5 * h, &add(x, &k1, 0.5 * h));
        let k3 = self.rhs(t + 0.5 * h, &add(x, &k2, 0.5 * h));
        let k4 = self.rhs(t + h, &add(x, &k3, h));
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    /// Pitch energy `θ'² + (3k2 + a_p) θ²` (per unit `I_y n²`), conserved at constant q.
    pub fn pitch_energy(&self, x: &State) -> f64 {
        x[1] * x[1] + (3.0 * self.k[1] + self.a_p) * x[0] * x[0]
    }

    /// Roll–yaw energy `φ'² + 4k1 φ² + w (ψ'² + (k3 + a_y) ψ²)` with `w = I_z/I_x =
    /// (k1 − 1)/(k3 − 1)` (per unit `I_x n²`): the gyroscopic terms do no work, so it is
    /// conserved at constant q (docs/physics.md §9, multiplying the equations by `φ'` and `w ψ'`).
    pub fn roll_yaw_energy(&self, x: &State) -> f64 {
        let [k1, _, k3] = self.k;
        let w = (k1 - 1.0) / (k3 - 1.0);
        x[3] * x[3] + 4.0 * k1 * x[2] * x[2] + w * (x[5] * x[5] + (k3 + self.a_y) * x[4] * x[4])
    }

    /// The one-orbit monodromy matrix of the state components `idx` (columns: the end states
    /// of unit initial conditions).
    fn monodromy<const N: usize>(&self, idx: [usize; N]) -> [[f64; N]; N] {
        let mut m = [[0.0; N]; N];
        for (j, &c) in idx.iter().enumerate() {
            let mut x0 = [0.0; 6];
            x0[c] = 1.0;
            let path = self.integrate(x0, 1.0, 1);
            // A short path overflowed: its multipliers are infinite.
            let end = match path.as_slice() {
                [_, (_, end)] => *end,
                _ => [f64::INFINITY; 6],
            };
            for (i, &r) in idx.iter().enumerate() {
                m[i][j] = end[r];
            }
        }
        m
    }

    /// Floquet multipliers of the pitch equation over one orbit (`τ = 2π`) as `(re, im)`.
    pub fn pitch_floquet(&self) -> Vec<(f64, f64)> {
        eigenvalues(&self.monodromy([0, 1]))
    }

    /// Floquet multipliers of the coupled roll–yaw equations over one orbit (4 × 4 monodromy
    /// of `[φ, φ', ψ, ψ']`) as `(re, im)`.
    pub fn roll_yaw_floquet(&self) -> Vec<(f64, f64)> {
        eigenvalues(&self.monodromy([2, 3, 4, 5]))
    }
}

/// Largest `|λ|` of a set of multipliers.
/// Largest `|λ|` of a set of multipliers; infinite when one is not finite (an overflowed
/// monodromy), so that the verdict is "growing".
pub fn spectral_radius(l: &[(f64, f64)]) -> f64 {
    l.iter()
        .map(|(a, b)| a.hypot(*b))
        .map(|r| if r.is_nan() { f64::INFINITY } else { r })
        .fold(0.0, f64::max)
}

/// Eigenvalues of a small real matrix as `(re, im)`: the characteristic polynomial by
/// Faddeev–LeVerrier, its roots by Durand–Kerner (Weierstrass) iteration, polished by Newton.
pub fn eigenvalues<const N: usize>(a: &[[f64; N]; N]) -> Vec<(f64, f64)> {
    // det(λI − A) = λ^N + c[1] λ^{N−1} + … + c[N].
    let mut c = vec![0.0; N + 1];
    c[0] = 1.0;
    let mut m = [[0.0; N]; N];
    for k in 1..=N {
        // M_k = A M_{k−1} + c_{k−1} I, c_k = −tr(A M_k)/k.
        let mut next = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                next[i][j] = (0..N).map(|l| a[i][l] * m[l][j]).sum::<f64>();
            }
            next[i][i] += c[k - 1];
        }
        m = next;
        let tr: f64 = (0..N)
            .map(|i| (0..N).map(|l| a[i][l] * m[l][i]).sum::<f64>())
            .sum();
        c[k] = -tr / k as f64;
    }
    type C = (f64, f64);
    let mul = |x: C, y: C| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let div = |x: C, y: C| {
        let d = y.0 * y.0 + y.1 * y.1;
        ((x.0 * y.0 + x.1 * y.1) / d, (x.1 * y.0 - x.0 * y.1) / d)
    };
    let poly = |z: C| {
        c.iter().fold((0.0, 0.0), |acc, &ck| {
            let p = mul(acc, z);
            (p.0 + ck, p.1)
        })
    };
    let scale = 1.0 + c.iter().skip(1).map(|x| x.abs()).fold(0.0, f64::max);
    let mut z: Vec<C> = (0..N)
        .map(|k| {
            let th = 0.4 + 2.0 * std::f64::consts::PI * k as f64 / N as f64;
            (scale * th.cos(), scale * th.sin())
        })
        .collect();
    for _ in 0..500 {
        let mut moved: f64 = 0.0;
        for i in 0..N {
            let mut den = (1.0, 0.0);
            for j in 0..N {
                if i != j {
                    den = mul(den, (z[i].0 - z[j].0, z[i].1 - z[j].1));
                }
            }
            let d = div(poly(z[i]), den);
            z[i] = (z[i].0 - d.0, z[i].1 - d.1);
            moved = moved.max(d.0.hypot(d.1));
        }
        if moved < 1e-15 * scale {
            break;
        }
    }
    z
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

    /// Step control: a stiff pitch oscillator (20 cycles per orbit) sampled only 16 times per
    /// orbit still follows `θ₀ cos(ωτ)` to 1e-7 of θ₀ after 10 orbits (200 periods).
    #[test]
    fn step_control_resolves_stiff_motion() {
        let sys = Linear {
            k: [0.5, 0.0, 0.2],
            a_p: 400.0,
            a_y: 0.0,
            modulation: Modulation::Constant,
        };
        let path = sys.integrate([0.01, 0.0, 0.0, 0.0, 0.0, 0.0], 10.0, 16);
        assert_eq!(path.len(), 161);
        for (t, x) in &path {
            let exact = 0.01 * (20.0 * t).cos();
            assert!((x[0] - exact).abs() < 1e-9, "τ = {t}: {} vs {exact}", x[0]);
        }
    }

    /// Energy of constant-q pitch motion is conserved by RK4 over 100 orbits: relative drift
    /// below 1e-6 (the step control holds the local error to 1e-11 of the state).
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

    /// Roll–yaw energy is conserved by RK4 over 100 orbits at constant q (coupled, gyroscopic),
    /// relative drift below 1e-6.
    #[test]
    fn roll_yaw_energy_is_conserved() {
        // Ix, Iy, Iz = 2, 3, 1.5 (k = 0.75, 1/6, 2/3) with a_y = 0.4.
        let sys = Linear {
            k: [0.75, 0.5 / 3.0, 2.0 / 3.0],
            a_p: 0.0,
            a_y: 0.4,
            modulation: Modulation::Constant,
        };
        let path = sys.integrate([0.0, 0.0, 0.02, 0.003, -0.01, 0.004], 100.0, 2000);
        let e0 = sys.roll_yaw_energy(&path[0].1);
        let worst = path
            .iter()
            .map(|(_, x)| ((sys.roll_yaw_energy(x) - e0) / e0).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "energy drift {worst}");
        // The coupling is real: roll alone starts yaw.
        let mixed = sys.integrate([0.0, 0.0, 0.02, 0.0, 0.0, 0.0], 1.0, 2000);
        assert!(mixed.iter().any(|(_, x)| x[4].abs() > 1e-3));
    }

    /// Roll–yaw Floquet multipliers at constant q are `e^{±i 2π ω}` for the roots `±iω` of
    /// `λ⁴ + Bλ² + C = 0` (docs/physics.md §9); an inertia set failing condition I gives |λ| > 1.
    #[test]
    fn roll_yaw_floquet_matches_characteristic_roots() {
        let (k1, k3, a_y) = (0.75, 2.0 / 3.0, 0.4);
        let sys = Linear {
            k: [k1, 0.5 / 3.0, k3],
            a_p: 0.0,
            a_y,
            modulation: Modulation::Constant,
        };
        let b = 1.0 + 3.0 * k1 + k1 * k3 + a_y;
        let c = 4.0 * k1 * (k3 + a_y);
        let disc = (b * b - 4.0 * c).sqrt();
        let omegas = [((b + disc) / 2.0).sqrt(), ((b - disc) / 2.0).sqrt()];
        let l = sys.roll_yaw_floquet();
        assert!((spectral_radius(&l) - 1.0).abs() < 1e-8);
        for w in omegas {
            let (re, im) = ((2.0 * PI * w).cos(), (2.0 * PI * w).sin());
            for sign in [1.0, -1.0] {
                let near = l
                    .iter()
                    .map(|(a, bb)| (a - re).hypot(bb - sign * im))
                    .fold(f64::INFINITY, f64::min);
                assert!(near < 1e-7, "ω = {w}: multipliers {l:?}");
            }
        }
        // (k1, k3) = (−0.5, −0.2) fails I and III: growing motion.
        let unstable = Linear {
            k: [-0.5, 0.3, -0.2],
            a_p: 0.0,
            a_y: 0.0,
            modulation: Modulation::Constant,
        };
        assert!(spectral_radius(&unstable.roll_yaw_floquet()) > 1.01);
        // A tabulated modulation equal to the day/night cosine gives the same multipliers.
        let day_night = Linear {
            modulation: Modulation::DayNight { ratio: 3.0 },
            ..sys.clone()
        };
        let table = Linear {
            modulation: Modulation::Table {
                values: (0..720)
                    .map(|k| 1.0 + 0.5 * (2.0 * PI * k as f64 / 720.0).cos())
                    .collect(),
            },
            a_y: sys.a_y,
            ..sys.clone()
        };
        let (r1, r2) = (
            spectral_radius(&day_night.roll_yaw_floquet()),
            spectral_radius(&table.roll_yaw_floquet()),
        );
        assert!((r1 - r2).abs() < 1e-3, "{r1} vs {r2}");
    }

    /// Eigenvalues of a known 4 × 4 matrix (block rotation by 0.3 rad and scalings 2, 0.5).
    #[test]
    fn eigenvalues_of_a_known_matrix() {
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let a = [
            [c, -s, 0.0, 0.0],
            [s, c, 0.0, 0.0],
            [0.0, 0.0, 2.0, 1.0],
            [0.0, 0.0, 0.0, 0.5],
        ];
        let mut l = eigenvalues(&a);
        l.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        let expect = [(0.5, 0.0), (c, -s), (c, s), (2.0, 0.0)];
        for (g, e) in l.iter().zip(expect) {
            assert!(
                (g.0 - e.0).abs() < 1e-10 && (g.1 - e.1).abs() < 1e-10,
                "{l:?}"
            );
        }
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
        for (re, im) in stable.pitch_floquet() {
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
            .pitch_floquet()
            .iter()
            .map(|(re, im)| (re * re + im * im).sqrt())
            .fold(0.0, f64::max);
        assert!(m > 1.05, "parametric resonance must grow: |λ| = {m}");
    }
}
