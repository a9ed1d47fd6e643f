//! Reaction wheels: spin axes (orthogonal, pyramid), limits and the least-norm split of a body
//! torque (docs/physics.md §9.2).

use super::*;

/// A wheel set: unit spin axes in body axes and per-wheel limits.
#[derive(Clone, Debug)]
pub struct Wheels {
    /// Spin axes (body, unit).
    pub axes: Vec<DVec3>,
    /// Momentum limit per wheel \[N·m·s\].
    pub h_max: f64,
    /// Torque limit per wheel \[N·m\].
    pub tau_max: f64,
}

/// The largest wheel momentum accepted \[N·m·s\].
pub const MAX_WHEEL_MOMENTUM: f64 = 1e5;
/// The largest wheel torque accepted \[N·m\].
pub const MAX_WHEEL_TORQUE: f64 = 1e3;
/// The largest body-rate limit accepted \[rad/s\] (one turn per second).
pub const MAX_RATE: f64 = std::f64::consts::TAU;

impl Wheels {
    /// Three wheels on the body axes.
    pub fn orthogonal(h_max: f64, tau_max: f64) -> Result<Self> {
        Self::checked(vec![DVec3::X, DVec3::Y, DVec3::Z], h_max, tau_max)
    }

    /// Four wheels in a pyramid about body z: axes `(cos β cos φ_k, cos β sin φ_k, sin β)`,
    /// `φ_k = 45° + 90° k`, `β` the elevation (35.26° gives equal capacity on every axis).
    pub fn pyramid(elevation: f64, h_max: f64, tau_max: f64) -> Result<Self> {
        if !(elevation.is_finite() && elevation > 0.0 && elevation < std::f64::consts::FRAC_PI_2) {
            return Err(Error::parameter(
                "pyramid_deg",
                elevation.to_degrees(),
                "an elevation between 0 and 90 degrees (exclusive)",
            ));
        }
        let axes = (0..4)
            .map(|k| {
                let phi = (45.0 + 90.0 * k as f64).to_radians();
                DVec3::new(
                    elevation.cos() * phi.cos(),
                    elevation.cos() * phi.sin(),
                    elevation.sin(),
                )
            })
            .collect();
        Self::checked(axes, h_max, tau_max)
    }

    pub(super) fn checked(axes: Vec<DVec3>, h_max: f64, tau_max: f64) -> Result<Self> {
        // Beyond the largest control-moment gyroscopes flown (a few thousand N·m·s, about
        // 10³ N·m) the solve only loses its scaling: 10⁹ N·m ran for minutes (issue 28).
        for (flag, v, max, unit) in [
            ("wheel_momentum", h_max, MAX_WHEEL_MOMENTUM, "N·m·s"),
            ("wheel_torque", tau_max, MAX_WHEEL_TORQUE, "N·m"),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                return Err(Error::parameter(
                    flag,
                    v,
                    &format!("a positive limit per wheel up to {max:e} {unit} (beyond any wheel or control-moment gyroscope)"),
                ));
            }
        }
        Ok(Self {
            axes,
            h_max,
            tau_max,
        })
    }

    /// Number of wheels.
    pub fn n(&self) -> usize {
        self.axes.len()
    }

    /// `A w` (body axes) for per-wheel values `w` (momenta or torques).
    pub fn body<S: Scalar>(&self, w: &[S]) -> [S; 3] {
        let mut out = [S::cst(0.0); 3];
        for (a, &v) in self.axes.iter().zip(w) {
            for (o, c) in out.iter_mut().zip(a.to_array()) {
                if c != 0.0 {
                    *o = *o + v * c;
                }
            }
        }
        out
    }

    /// The least-norm per-wheel values `A⁺ b = Aᵀ (A Aᵀ)⁻¹ b` for a body vector `b`.
    pub fn distribute(&self, b: DVec3) -> Vec<f64> {
        let aat = self.axes.iter().fold(DMat3::ZERO, |m, a| m + outer(*a, *a));
        let y = aat.inverse() * b;
        self.axes.iter().map(|a| a.dot(y)).collect()
    }
}

pub(super) fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}
