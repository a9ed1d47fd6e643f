//! Attitude stability with aerodynamic and gravity-gradient torques (docs/physics.md §7.3, §9;
//! thesis ch. 4): trim, stability derivatives by central differences, aerodynamic stiffness,
//! inertia ratios and the linear stability conditions.
//!
//! Conventions: body axes x forward, y right, z down; pitch up by θ gives α = θ, yaw right by ψ
//! gives β = −ψ (docs/physics.md §1); moments about the centre of mass (the case's reference point).

pub mod dumping;
pub mod orbit;
pub mod pass;
pub mod perigee;
pub mod response;

use crate::aero::Coefficients;
use crate::database::Case;
use crate::error::{Error, Result};
use crate::frames::FlowAngles;

/// Central-difference step of the derivatives \[deg\] (docs/physics.md §9: ≤ 0.5°).
pub const STEP_DEG: f64 = 0.5;

/// First-order derivatives of the coefficients with respect to α and β [1/rad].
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Derivatives {
    /// ∂C/∂α for (C_D, C_S, C_L, C_l, C_m, C_n).
    pub d_alpha: [f64; 6],
    /// ∂C/∂β for (C_D, C_S, C_L, C_l, C_m, C_n).
    pub d_beta: [f64; 6],
}

impl Derivatives {
    /// `C_mα` [1/rad].
    pub fn cm_alpha(&self) -> f64 {
        self.d_alpha[4]
    }
    /// `C_nβ` [1/rad].
    pub fn cn_beta(&self) -> f64 {
        self.d_beta[5]
    }
}

fn vector(c: &Coefficients) -> [f64; 6] {
    [c.cd, c.cs, c.cl, c.cmx, c.cmy, c.cmz]
}

/// Derivatives at `(α, β)` \[deg\] by central differences of ±[`STEP_DEG`].
pub fn derivatives(case: &Case<'_>, alpha_deg: f64, beta_deg: f64) -> Result<Derivatives> {
    let h = STEP_DEG;
    let at = |a: f64, b: f64| {
        case.evaluate(FlowAngles::from_degrees(a, b))
            .map(|c| vector(&c))
    };
    let (ap, am) = (at(alpha_deg + h, beta_deg)?, at(alpha_deg - h, beta_deg)?);
    let (bp, bm) = (at(alpha_deg, beta_deg + h)?, at(alpha_deg, beta_deg - h)?);
    let d = (2.0 * h).to_radians();
    Ok(Derivatives {
        d_alpha: std::array::from_fn(|k| (ap[k] - am[k]) / d),
        d_beta: std::array::from_fn(|k| (bp[k] - bm[k]) / d),
    })
}

/// Trim near α = β = 0: α* with C_m = 0 (at β = 0) and β* with C_n = 0 (at α*), by secant
/// steps within ±`range_deg`. `None` for an axis without a trim in range.
pub fn trim(case: &Case<'_>, range_deg: f64) -> Result<(Option<f64>, Option<f64>)> {
    let solve = |f: &dyn Fn(f64) -> Result<f64>| -> Result<Option<f64>> {
        let (mut x0, mut x1) = (0.0, STEP_DEG);
        let mut f0 = f(x0)?;
        if f0.abs() < 1e-12 {
            return Ok(Some(0.0));
        }
        let mut f1 = f(x1)?;
        for _ in 0..40 {
            if f1.abs() < 1e-12 {
                break;
            }
            if f1 == f0 {
                return Ok(if f1.abs() < 1e-9 { Some(x1) } else { None });
            }
            let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
            if !x2.is_finite() || x2.abs() > range_deg {
                return Ok(None);
            }
            (x0, f0, x1) = (x1, f1, x2);
            f1 = f(x1)?;
        }
        Ok((f1.abs() < 1e-9).then_some(x1))
    };
    let alpha = solve(&|a| {
        case.evaluate(FlowAngles::from_degrees(a, 0.0))
            .map(|c| c.cmy)
    })?;
    let a0 = alpha.unwrap_or(0.0);
    let beta = solve(&|b| {
        case.evaluate(FlowAngles::from_degrees(a0, b))
            .map(|c| c.cmz)
    })?;
    Ok((alpha, beta))
}

/// Principal moments of inertia [kg·m²] and the inertia ratios of Hughes (1986).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Inertia {
    /// `I_x, I_y, I_z` [kg·m²].
    pub principal: [f64; 3],
}

impl Inertia {
    /// Checks positivity and the triangle inequalities of a rigid body.
    pub fn new(ix: f64, iy: f64, iz: f64) -> Result<Self> {
        let i = [ix, iy, iz];
        if i.iter().any(|v| !(v.is_finite() && *v > 0.0))
            || ix + iy < iz
            || iy + iz < ix
            || iz + ix < iy
        {
            return Err(Error::parameter(
                "inertia",
                format!("{ix},{iy},{iz}"),
                "positive principal moments Ix,Iy,Iz [kg·m²] obeying the triangle inequalities",
            ));
        }
        Ok(Self { principal: i })
    }
    /// `(k1, k2, k3) = ((I_y − I_z)/I_x, (I_x − I_z)/I_y, (I_y − I_x)/I_z)`; k1 = σ_x, k3 = σ_z.
    pub fn ratios(&self) -> [f64; 3] {
        let [x, y, z] = self.principal;
        [(y - z) / x, (x - z) / y, (y - x) / z]
    }
}

/// One stability condition: its value (the margin; > 0 is satisfied) and whether it holds.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Condition {
    /// Name as in docs/physics.md §9.
    pub name: &'static str,
    /// The quantity that must be positive.
    pub margin: f64,
    /// `margin > 0`.
    pub holds: bool,
}

/// docs/physics.md §9: pitch `3k2 + a_p > 0`; roll–yaw I `B = 1 + 3k1 + k1k3 + a_y > 0`,
/// II `C = 4k1(k3 + a_y) > 0`, III `B² − 4C > 0` (necessary and sufficient for the undamped linear
/// model); and the sufficient (Lyapunov) set `k1 > 0`, `k3 + a_y > 0`, `3k2 + a_p > 0`.
pub fn conditions(k: [f64; 3], a_p: f64, a_y: f64) -> Vec<Condition> {
    let [k1, k2, k3] = k;
    let b = 1.0 + 3.0 * k1 + k1 * k3 + a_y;
    let c = 4.0 * k1 * (k3 + a_y);
    let mk = |name, margin: f64| Condition {
        name,
        margin,
        holds: margin > 0.0,
    };
    vec![
        mk("pitch: 3k2 + a_p", 3.0 * k2 + a_p),
        mk("I: 1 + 3k1 + k1 k3 + a_y", b),
        mk("II: 4 k1 (k3 + a_y)", c),
        mk("III: B² − 4C", b * b - 4.0 * c),
        mk("Lyapunov: k1", k1),
        mk("Lyapunov: k3 + a_y", k3 + a_y),
        mk("Lyapunov: 3k2 + a_p", 3.0 * k2 + a_p),
    ]
}

/// Aerodynamic stiffness `(a_p, a_y) = (−q A L C_mα / (n² I_y), q A L C_nβ / (n² I_z))`.
pub fn stiffness(
    q: f64,
    aref: f64,
    lref: f64,
    n: f64,
    inertia: &Inertia,
    d: &Derivatives,
) -> (f64, f64) {
    let qal = q * aref * lref;
    let [_, iy, iz] = inertia.principal;
    (
        -qal * d.cm_alpha() / (n * n * iy),
        qal * d.cn_beta() / (n * n * iz),
    )
}

/// One point of a centre-of-mass scan.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct CogPoint {
    /// Centre-of-mass x \[m\], mesh frame (y, z as given).
    pub x_m: f64,
    /// `C_mα` about that point \[1/rad\].
    pub cm_alpha: f64,
    /// `C_nβ` about that point \[1/rad\].
    pub cn_beta: f64,
}

/// `C_mα` and `C_nβ` at `(α, β)` \[deg\] about centres of mass at mesh-frame `x` positions
/// `xs` (y and z of the case's reference point kept): the four ±[`STEP_DEG`] sweeps are run once
/// and their moments transferred, `M' = M − (r' − r) × F` (docs/physics.md §3), which is exact.
pub fn cog_scan(
    case: &Case<'_>,
    alpha_deg: f64,
    beta_deg: f64,
    xs: &[f64],
) -> Result<Vec<CogPoint>> {
    let h = STEP_DEG;
    let mut sums = Vec::with_capacity(4);
    for (a, b) in [
        (alpha_deg + h, beta_deg),
        (alpha_deg - h, beta_deg),
        (alpha_deg, beta_deg + h),
        (alpha_deg, beta_deg - h),
    ] {
        let angles = FlowAngles::from_degrees(a, b);
        sums.push((angles, case.sums(angles)?));
    }
    let d = (2.0 * h).to_radians();
    let r0 = glam::DVec3::from_array(case.reference.point_body);
    Ok(xs
        .iter()
        .map(|&x| {
            // Mesh x is body x (docs/physics.md §1).
            let shift = glam::DVec3::new(x - r0.x, 0.0, 0.0);
            let mut reference = case.reference;
            reference.point_body = (r0 + shift).to_array();
            let c = |k: usize| -> Coefficients {
                let (angles, s) = &sums[k];
                let moved = crate::aero::PanelSums {
                    moment: s.moment - shift.cross(s.force),
                    ..*s
                };
                moved.coefficients(angles, &reference)
            };
            CogPoint {
                x_m: x,
                cm_alpha: (c(0).cmy - c(1).cmy) / d,
                cn_beta: (c(2).cmz - c(3).cmz) / d,
            }
        })
        .collect())
}

/// The neutral point of a scan: the x \[m\] where `C_mα = 0`, from the first and last points
/// (`C_mα` is exactly linear in x); `None` when it does not change with x.
pub fn neutral_point(scan: &[CogPoint]) -> Option<f64> {
    let (a, b) = (scan.first()?, scan.last()?);
    let slope = (b.cm_alpha - a.cm_alpha) / (b.x_m - a.x_m);
    (slope.is_finite() && slope != 0.0).then(|| a.x_m - a.cm_alpha / slope)
}

/// `k2` of an inertia set with ratios `k1`, `k3`: `(k1 − k3)/(1 − k1 k3)` (Hughes 1986).
pub fn k2_from(k1: f64, k3: f64) -> f64 {
    (k1 - k3) / (1.0 - k1 * k3)
}

/// Where an inertia set falls for given aerodynamic stiffness (the σ_x–σ_z map).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Region {
    /// The sufficient (Lyapunov) conditions hold: stable.
    Lyapunov,
    /// Pitch and roll–yaw conditions I, II, III hold (all roots imaginary), not Lyapunov.
    Linear,
    /// Roll–yaw stable, pitch unstable.
    PitchUnstable,
    /// Roll–yaw unstable.
    Unstable,
}

/// The region of `(k1, k3)` = `(σ_x, σ_z)` for stiffness `a_p`, `a_y`.
pub fn region(k1: f64, k3: f64, a_p: f64, a_y: f64) -> Region {
    let c = conditions([k1, k2_from(k1, k3), k3], a_p, a_y);
    let roll_yaw = c[1].holds && c[2].holds && c[3].holds;
    if !roll_yaw {
        Region::Unstable
    } else if !c[0].holds {
        Region::PitchUnstable
    } else if c[4..].iter().all(|x| x.holds) {
        Region::Lyapunov
    } else {
        Region::Linear
    }
}

/// Circular orbit rate `n = sqrt(μ/r³)` [rad/s] at altitude `h_km`.
pub fn orbit_rate(h_km: f64) -> f64 {
    let r = crate::environment::R_EARTH + h_km * 1e3;
    (crate::environment::MU_EARTH / r.powi(3)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/physics.md §9 check values: pass/fail exactly as listed.
    #[test]
    fn roll_yaw_check_cases() {
        let case = |k1: f64, k3: f64, a_y: f64| {
            let c = conditions([k1, 0.1, k3], 0.0, a_y);
            [c[1].holds, c[2].holds, c[3].holds]
        };
        assert_eq!(case(0.5, 0.2, 0.0), [true, true, true]);
        assert_eq!(case(0.5, -0.2, 0.0), [true, false, true]);
        assert_eq!(
            case(0.5, -0.2, 1.0),
            [true, true, true],
            "aerodynamic yaw stiffness rescues it"
        );
        assert_eq!(case(-0.5, -0.2, 0.0), [false, true, false]);
    }

    /// The map's regions: the §9 check cases land where the conditions say, and a_y moves
    /// (0.5, −0.2) from unstable to stable.
    #[test]
    fn regions() {
        assert_eq!(region(0.5, 0.2, 0.0, 0.0), Region::Lyapunov);
        assert_eq!(region(0.5, -0.2, 0.0, 0.0), Region::Unstable);
        assert_eq!(region(0.5, -0.2, 0.0, 1.0), Region::Lyapunov);
        assert_eq!(region(-0.5, -0.2, 0.0, 0.0), Region::Unstable);
        // DeBra–Delp region (k1 < 0, k3 < 0, roll–yaw stable), not Lyapunov.
        assert_eq!(region(-0.02, -0.5, 0.0, 0.0), Region::Linear);
        // Pitch needs k2 > 0: k1 < k3 without a_p fails it.
        assert_eq!(region(0.2, 0.6, 0.0, 0.0), Region::PitchUnstable);
        assert_eq!(region(0.2, 0.6, 2.0, 0.0), Region::Lyapunov);
        let i = Inertia::new(2.0, 3.0, 1.5).unwrap();
        let [k1, k2, k3] = i.ratios();
        assert!((k2_from(k1, k3) - k2).abs() < 1e-15);
    }

    #[test]
    fn inertia_ratios_and_checks() {
        let i = Inertia::new(2.0, 3.0, 1.5).unwrap();
        let [k1, k2, k3] = i.ratios();
        assert!(
            (k1 - 0.75).abs() < 1e-15
                && (k2 - 0.5 / 3.0).abs() < 1e-15
                && (k3 - 2.0 / 3.0).abs() < 1e-15
        );
        assert!(Inertia::new(1.0, 1.0, 3.0).is_err(), "triangle inequality");
        assert!(Inertia::new(-1.0, 1.0, 1.0).is_err());
    }
}
