//! Gas–surface scattering kernels of TPMC, one per material, bound to the same parameters as the
//! panel law they are compared with.
//!
//! Velocities are in units of the relative speed `V`; a thermal speed at temperature `T` is then
//! `sqrt(T/T∞)/s`.

use super::sample::{diffuse, tangent_basis, Rng};
use crate::error::{Error, Result};
use crate::gsi::{GsiModel, PanelLaw, TrConvention};
use glam::DVec3;
use std::f64::consts::PI;

/// A reflection kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kernel {
    /// Maxwell: a fraction `diffuse` re-emitted diffusely at `T_w` (thermal speed `c_wall`),
    /// the rest reflected specularly (`--model maxwell`, `α_E` = diffuse fraction; α_E = 0 is
    /// pure specular). The panel law of §4.2 is this kernel's single-reflection integral.
    Maxwell {
        /// Diffuse fraction `α_E`.
        diffuse: f64,
        /// `sqrt(T_w/T∞)/s`.
        c_wall: f64,
    },
    /// Diffuse re-emission at `T_r` (`--model sentman|dria`, §4.5–4.6). A molecule's first hit
    /// uses the panel law's `T_r` (from the free-stream energy `½mV²`); a later hit uses the
    /// molecule's own kinetic energy in the same convention, `T_r = (1−α_E) f m v²/k + α_E T_w`
    /// with `f = ¼` (Koppenwallner) or `⅓` (Moe).
    DiffuseTr {
        /// `α_E`.
        alpha: f64,
        /// `T_w/T∞`.
        tau_w: f64,
        /// `s`.
        s: f64,
        /// `2f`: ½ (Koppenwallner) or ⅔ (Moe), so `T_r/T∞ = (1−α_E)·2f·s²|v|² + α_E τ_w`.
        energy_factor: f64,
        /// First-hit `sqrt(T_r/T∞)/s`.
        c_first: f64,
    },
    /// Cercignani–Lampis–Lord (Lord 1991): normal energy accommodation `α_n`, tangential momentum
    /// accommodation `σ_t` (tangential energy accommodation `α_t = σ_t(2 − σ_t)`), at `T_w`.
    Cll {
        /// `α_n` ∈ (0, 1].
        alpha_n: f64,
        /// `σ_t` ∈ \[0, 2\].
        sigma_t: f64,
        /// `sqrt(T_w/T∞)/s`.
        c_wall: f64,
    },
}

impl Kernel {
    /// The kernel that matches `law`'s model and parameters; an error for models that are not a
    /// scattering kernel (Newton, Storch, Cook, Schaaf–Chambré).
    pub fn from_law(law: &PanelLaw) -> Result<Self> {
        let p = &law.params;
        let c_wall = law.tau_w.sqrt() / law.s;
        Ok(match law.model {
            GsiModel::Maxwell => Kernel::Maxwell {
                diffuse: p.accommodation,
                c_wall,
            },
            GsiModel::Sentman | GsiModel::Dria => Kernel::DiffuseTr {
                alpha: p.accommodation,
                tau_w: law.tau_w,
                s: law.s,
                energy_factor: match p.tr_convention {
                    TrConvention::Koppenwallner => 0.5,
                    TrConvention::Moe => 2.0 / 3.0,
                },
                c_first: law.tr_over_tinf.sqrt() / law.s,
            },
            GsiModel::Cll => Kernel::Cll {
                alpha_n: p.alpha_n,
                sigma_t: p.sigma_t,
                c_wall,
            },
            m => {
                return Err(Error::parameter(
                    "model",
                    m.name(),
                    "a model with a scattering kernel for tpmc: maxwell (specular/diffuse mix; \
                     `accommodation` 0 is specular), sentman or dria (diffuse at T_r), cll",
                ))
            }
        })
    }

    /// The velocity after a hit: `v` incident (`v·n < 0`), `n` the outward normal of the side
    /// hit, `first` whether this is the molecule's first hit.
    #[inline]
    pub fn reflect(&self, v: DVec3, n: DVec3, first: bool, rng: &mut Rng) -> DVec3 {
        match *self {
            Kernel::Maxwell { diffuse: a, c_wall } => {
                if a >= 1.0 || (a > 0.0 && rng.uniform() < a) {
                    diffuse(n, c_wall, rng)
                } else {
                    v - 2.0 * v.dot(n) * n
                }
            }
            Kernel::DiffuseTr {
                alpha,
                tau_w,
                s,
                energy_factor,
                c_first,
            } => {
                let c = if first || alpha >= 1.0 {
                    c_first
                } else {
                    ((1.0 - alpha) * energy_factor * s * s * v.length_squared() + alpha * tau_w)
                        .sqrt()
                        / s
                };
                diffuse(n, c, rng)
            }
            Kernel::Cll {
                alpha_n,
                sigma_t,
                c_wall,
            } => {
                let vn = -v.dot(n);
                let vt = v + vn * n;
                let b = vt.length();
                let (t1, t2) = if b > 1e-300 {
                    let t1 = vt / b;
                    (t1, n.cross(t1))
                } else {
                    tangent_basis(n)
                };
                let a = vn / c_wall;
                let r = (-alpha_n * rng.uniform().ln()).sqrt();
                let th = 2.0 * PI * rng.uniform();
                let q = (1.0 - alpha_n).max(0.0).sqrt() * a;
                let vn_out = (r * r + q * q + 2.0 * r * q * th.cos()).sqrt();
                let alpha_t = sigma_t * (2.0 - sigma_t);
                let r = (-alpha_t * rng.uniform().ln()).sqrt();
                let (st, ct) = (2.0 * PI * rng.uniform()).sin_cos();
                let vt1 = (1.0 - sigma_t) * b / c_wall + r * ct;
                let vt2 = r * st;
                c_wall * (vn_out * n + vt1 * t1 + vt2 * t2)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// CLL: the mean tangential velocity after reflection is `(1 − σ_t) v_t` and the mean normal
    /// energy is `(1 − α_n) v_n² + α_n c_w²` (Lord 1991's defining properties); α_n = σ_t = 1
    /// is diffuse at `T_w`.
    #[test]
    fn cll_moments() {
        let n = DVec3::Z;
        let v = DVec3::new(0.8, 0.0, -0.6);
        let c = 0.1;
        let m = 200_000;
        for &(an, st) in &[(1.0, 1.0), (0.5, 0.7), (0.2, 1.3)] {
            let k = Kernel::Cll {
                alpha_n: an,
                sigma_t: st,
                c_wall: c,
            };
            let mut rng = Rng::new(11, 0, 0);
            let (mut vt, mut en, mut vy) = (0.0, 0.0, 0.0);
            for _ in 0..m {
                let w = k.reflect(v, n, true, &mut rng);
                assert!(w.z >= 0.0);
                vt += w.x;
                vy += w.y;
                en += w.z * w.z;
            }
            let (vt, en, vy) = (vt / m as f64, en / m as f64, vy / m as f64);
            let et = (1.0 - an) * 0.36 + an * c * c;
            assert!((vt - (1.0 - st) * 0.8).abs() < 3e-3, "{an},{st}: {vt}");
            assert!(vy.abs() < 2e-3, "{vy}");
            assert!((en - et).abs() < 0.01 * et, "{an},{st}: {en} vs {et}");
        }
    }

    /// Maxwell with α_E = 0 is an exact mirror.
    #[test]
    fn specular_is_a_mirror() {
        let k = Kernel::Maxwell {
            diffuse: 0.0,
            c_wall: 0.1,
        };
        let n = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        let v = DVec3::new(-0.2, -0.9, 0.1);
        let w = k.reflect(v, n, true, &mut Rng::new(0, 0, 0));
        assert!((w.dot(n) + v.dot(n)).abs() < 1e-15);
        assert!(((w - w.dot(n) * n) - (v - v.dot(n) * n)).length() < 1e-15);
    }
}
