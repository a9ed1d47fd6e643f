//! Perigee attitude manoeuvres during electric orbit raising (thesis ch. 6; docs/physics.md
//! §9.2, §9.6): a rigid body with reaction wheels through the perigee pass of a transfer orbit,
//! with aerodynamic torques from a smooth [`AeroTable`] and the gravity-gradient torque, steered
//! by the optimal control of [`crate::optimal`] to dump (or not gather) wheel momentum.
//!
//! Frames: the *entry frame* is the orbital frame at the arc's entry, held fixed in inertial
//! space (x along track, y = −orbit normal, z nadir); the state quaternion turns body vectors
//! into it. Body axes are the engine's (x forward, y right, z down): the nominal attitude has
//! the body axes on the orbital frame's. SI units; angles in radians.
//!
//! Files: `wheels.rs` the wheel sets, `conditions.rs` the pass's conditions, `manoeuvre.rs` the
//! optimal-control problem, `solve.rs` its solution and what is reported of it.

use glam::{DMat3, DQuat, DVec3};

use super::pass::EllipticOrbit;
use crate::environment::{MU_EARTH, OMEGA_EARTH, R_EARTH};
use crate::error::{Error, Result};
use crate::optimal::{
    FinalTime, Gpm, Mesh, NlpSolver, Ocp, OcpBounds, OcpSolution, Scalar, SolverSettings,
};
use crate::table::AeroTable;

/// How far inside the table's α and β range the flow angles are held \[rad\] (1e-4 rad).
pub const TABLE_MARGIN: f64 = 1e-4;

/// How far beyond the table's α/β/hinge range the model continues the edge linearly \[rad\]
/// (1°): room for the polynomials between collocation points and for the re-flight; the path
/// constraints keep the collocation points themselves inside.
pub const EDGE_SLACK: f64 = 0.017_453_292_519_943_295;

/// RK4 steps of the nominal pass that starts every solve and is reported beside it.
pub const NOMINAL_STEPS: usize = 2000;

/// The re-flight tolerance: RK4 flying the interpolated optimal control and the collocation
/// agree on the quaternion (1e-4 ≈ 0.01° of attitude) and on the wheel momenta (relative to the
/// limit) to this at every interval end.
pub const REFLIGHT_TOL: f64 = 1e-4;

mod conditions;
mod manoeuvre;
mod solve;
mod wheels;

pub use conditions::{Conditions, Pass, PassConditions, Quiet};
pub use manoeuvre::*;
pub use solve::*;
pub use wheels::{Wheels, MAX_RATE, MAX_WHEEL_MOMENTUM, MAX_WHEEL_TORQUE};
