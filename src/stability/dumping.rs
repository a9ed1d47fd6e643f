//! Momentum dumping with aerodynamic torques (REFERENCE.md §9.1; thesis ch. 5): the torque
//! available per body axis from attitude offsets within given limits, the angular momentum it
//! exchanges per orbit, and the drag it costs.
//!
//! `T = q A_ref L_ref C_M(α, β)`; over one orbit of period `P = 2π/n` at a constant offset,
//! `ΔH = ∫ q(t) dt · A_ref L_ref C_M = q̄ P A_ref L_ref C_M` (any q variation with mean q̄, such as
//! the day/night `1 + ε cos τ`, integrates to the same). The drag increment of holding the offset is
//! `ΔF_D = q A_ref (C_D(α, β) − C_D(trim))`; at mass `m` it costs `ΔV = ΔF_D / m` per second.

use crate::database::Case;
use crate::error::Result;
use crate::frames::FlowAngles;

/// Seconds in a Julian year.
pub const YEAR_S: f64 = 365.25 * 86_400.0;

/// The extreme torque about one body axis over the offset grid.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct AxisCapacity {
    /// Body axis: 0 roll (x), 1 pitch (y), 2 yaw (z).
    pub axis: usize,
    /// Largest positive torque \[N·m\] and the offset `(α, β)` \[deg\] giving it.
    pub max_torque_nm: f64,
    /// Offset of the largest positive torque \[deg\].
    pub max_at_deg: (f64, f64),
    /// Largest negative torque \[N·m\].
    pub min_torque_nm: f64,
    /// Offset of the largest negative torque \[deg\].
    pub min_at_deg: (f64, f64),
    /// Momentum exchanged per orbit at the larger of the two \[N·m·s\].
    pub momentum_per_orbit_nms: f64,
    /// Drag increment at that offset \[N\].
    pub drag_increment_n: f64,
}

/// Capacity per axis over α, β ∈ trim ± `limit_deg` in `steps` × `steps` offsets, at mean dynamic
/// pressure `q` \[Pa\] and orbit period `period_s` \[s\].
pub fn capacity(
    case: &Case<'_>,
    trim_deg: (f64, f64),
    limit_deg: f64,
    steps: usize,
    q: f64,
    period_s: f64,
) -> Result<Vec<AxisCapacity>> {
    let (a0, b0) = trim_deg;
    let r = &case.reference;
    let base = case.evaluate(FlowAngles::from_degrees(a0, b0))?;
    let n = steps.max(2);
    let offsets: Vec<f64> = (0..n)
        .map(|i| -limit_deg + 2.0 * limit_deg * i as f64 / (n - 1) as f64)
        .collect();
    let mut samples = Vec::with_capacity(n * n);
    for &da in &offsets {
        for &db in &offsets {
            let c = case.evaluate(FlowAngles::from_degrees(a0 + da, b0 + db))?;
            samples.push(((a0 + da, b0 + db), [c.cmx, c.cmy, c.cmz], c.cd));
        }
    }
    let torque = q * r.area * r.length;
    Ok((0..3)
        .map(|axis| {
            let (mut hi, mut lo) = (&samples[0], &samples[0]);
            for s in &samples {
                if s.1[axis] > hi.1[axis] {
                    hi = s;
                }
                if s.1[axis] < lo.1[axis] {
                    lo = s;
                }
            }
            let best = if hi.1[axis].abs() >= lo.1[axis].abs() {
                hi
            } else {
                lo
            };
            AxisCapacity {
                axis,
                max_torque_nm: torque * hi.1[axis],
                max_at_deg: hi.0,
                min_torque_nm: torque * lo.1[axis],
                min_at_deg: lo.0,
                momentum_per_orbit_nms: (torque * best.1[axis]).abs() * period_s,
                drag_increment_n: q * r.area * (best.2 - base.cd),
            }
        })
        .collect())
}

/// ΔV per year \[m/s\] to hold altitude against a drag increment `df` \[N\] at mass `m` \[kg\].
pub fn delta_v_per_year(df: f64, mass: f64) -> f64 {
    df / mass * YEAR_S
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::Reference;
    use crate::gsi::{FreeStream, GsiModel, PanelLaw, Species, SurfaceParams};
    use crate::mesh::generate;
    use crate::shadow::BackFaceOnly;

    /// A flat plate (Newton) at pitch offset α from edge-on, moment about a point d = 1 m behind
    /// it in its own plane: by hand, the force per q is 2 sin²α A along the plate normal and the
    /// arm d lies in the plate, so `C_m = 2 sin²α A d / (A_ref L_ref)`; over one orbit at constant
    /// q, `ΔH = q A_ref L_ref |C_m| P`; the drag increment is `ΔC_D = 2 sin³α A / A_ref`.
    #[test]
    fn momentum_per_orbit_by_hand() {
        let (m, _) = generate::flat_plate(1.0).unwrap();
        let p = m.panels();
        let law = PanelLaw::new(
            GsiModel::Newton,
            &SurfaceParams::default(),
            &FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap(),
        )
        .unwrap();
        let r = Reference {
            area: 1.0,
            length: 1.0,
            point_body: [-1.0, 0.0, 0.0],
        };
        let case = Case {
            panels: &p,
            laws: vec![law],
            shadow: &BackFaceOnly,
            reference: r,
        };
        let (q, period) = (5e-4, 5400.0);
        let cap = capacity(&case, (0.0, 0.0), 10.0, 5, q, period).unwrap();
        let a = 10f64.to_radians();
        // Pitch torque about y_b at α = ±10°: moment arm 1 m along x, force component along z.
        let cm = 2.0 * a.sin().powi(2);
        let pitch = cap[1];
        assert!(
            (pitch.max_torque_nm.abs() - q * cm).abs() < 1e-12,
            "{pitch:?}"
        );
        assert!((pitch.momentum_per_orbit_nms - q * cm * period).abs() < 1e-9);
        assert!((pitch.drag_increment_n - q * 2.0 * a.sin().powi(3)).abs() < 1e-12);
        assert!((delta_v_per_year(1e-6, 10.0) - 1e-7 * YEAR_S).abs() < 1e-9);
    }
}
