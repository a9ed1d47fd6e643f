//! Optimal control (docs/physics.md §9.6): the Gauss pseudospectral method on several
//! Legendre–Gauss intervals ([`gpm`]), forward-mode dual numbers for its exact derivatives
//! ([`dual`]), and the nonlinear-programming solver behind a small trait ([`nlp`]). Used by the
//! perigee manoeuvres of [`crate::stability::perigee`].

pub mod dual;
pub mod gpm;
pub mod legendre;
pub mod nlp;

pub use dual::{Dual, Dual2, Scalar};
pub use gpm::{FinalTime, Gpm, Mesh, Ocp, OcpBounds, OcpSolution};
pub use nlp::{kkt_residuals, Kkt, Nlp, NlpOutcome, NlpSolver, Ripopt, SolverSettings};
