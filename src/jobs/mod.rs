//! # The library's front door: typed, checked jobs
//!
//! One job per command. A job is a plain struct of typed inputs (radians or degrees as each
//! field says, `DVec3` points in the mesh frame, enums, [`setup::FlowInputs`],
//! [`atmosphere::Atmosphere`]); its constructor makes **every** check and set-up step (the
//! mesh loaded and checked, materials, hinges, the atmosphere computed, the reference chosen,
//! the backend opened), so a job that exists is valid, whoever built it — the command line,
//! a case file, Python or a Rust program. `run(&job, &progress)` prints and writes nothing: it
//! returns the rows and the inputs record, and the caller writes, plots or prints them.
//!
//! Errors name the job's fields (`t_inf`, `ref_point`, `alpha`); the command line renames
//! them to its flags (`cli::flags`), Python passes them on as `fmfray.Error`.
//!
//! Start with [`sweep::SweepSpec`]:
//!
//! ```
//! use fmfray::database::AngleGrid;
//! use fmfray::jobs::{setup::{MeshInput, ReferenceInputs}, sweep::{SweepSpec, SweepJob}, Quiet};
//! let mesh = MeshInput::new(concat!(env!("CARGO_MANIFEST_DIR"), "/meshes/cube.obj"));
//! let mut sweep = SweepSpec::new(mesh, AngleGrid::new(vec![0.0], vec![0.0, 45.0])?);
//! sweep.reference = ReferenceInputs { area: Some(1.0), length: Some(1.0), point: None };
//! sweep.backend = fmfray::jobs::backend::BackendChoice::Cpu;
//! let out = SweepJob::new(sweep, None)?.run(&Quiet)?;
//! // The unit cube, Sentman, s = 8, T_w/T∞ = 0.3 (docs/physics.md §6.5):
//! // C_D = c_d(1) + c_d(−1) + 4 c_d(0) = 2.419071 head-on, 3.112923 at yaw 45°.
//! assert!((out.rows[0].coefficients.cd - 2.419071).abs() < 1e-6);
//! assert!((out.rows[1].coefficients.cd - 3.112923).abs() < 1e-6);
//! # Ok::<(), fmfray::Error>(())
//! ```
//!
//! Floors: `jobs` imports from every domain module and from nothing above it; `cli` and the
//! Python package import from `jobs`.

pub mod atmosphere;
pub mod backend;
pub mod bar;
pub mod bench;
pub mod body;
pub mod case;
pub mod env;
pub mod fields;
pub mod grid;
pub mod keys;
pub mod merge;
pub mod orbit;
pub mod perigee;
pub mod record;
pub mod setup;
pub mod srp;
pub mod stability;
pub mod sweep;
pub mod table;
pub mod tpmc;

/// Hears how far a job has come. Every method has a default that does nothing; [`Quiet`]
/// is the implementation that hears nothing.
pub trait Progress: Sync {
    /// Work of `total` units of `unit` (`attitudes`, `batches`) begins.
    fn start(&self, _total: usize, _unit: &str) {}
    /// `done` units are finished (called from any thread, in no fixed order of calls).
    fn tick(&self, _done: usize) {}
    /// The work is over (before the job assembles its result).
    fn finish(&self) {}
    /// Whether [`Progress::note`] is heard: a job does work only for its notes (TPMC's pilot
    /// run for its time estimate) when it is.
    fn wants_notes(&self) -> bool {
        false
    }
    /// A line about the run as it goes (what it found, how long it will take).
    fn note(&self, _line: &str) {}
}

/// A [`Progress`] that hears nothing.
pub struct Quiet;

impl Progress for Quiet {}

#[cfg(test)]
mod tests {
    use crate::shadow::{ShadowKind, ShadowOptions};

    #[test]
    fn a_shadow_kind_is_named_as_its_method() {
        let (plate, _) =
            crate::mesh::generate::cuboid(glam::DVec3::ONE, [1, 1, 1], "default", "cube").unwrap();
        let panels = plate.panels();
        for kind in [
            ShadowKind::None,
            ShadowKind::Panel,
            ShadowKind::PanelStrict,
            ShadowKind::Raycast,
            ShadowKind::Map,
        ] {
            let built = kind
                .build(&panels, &ShadowOptions::default(), Default::default())
                .unwrap();
            assert_eq!(built.name(), kind.name());
            assert_eq!(kind.name().parse::<ShadowKind>().unwrap(), kind);
        }
    }
}
