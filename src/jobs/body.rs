//! A body about its centre of mass, as the attitude jobs take it (`stability`, `dumping`,
//! `orbit`; docs/physics.md §9): the mesh, the mean gas's panel laws at the one altitude (or
//! the flow's own free stream), the reference quantities about the centre of mass and the
//! shadow method.
//!
//! Frames and units: the centre of mass is in the mesh frame \[m\]; the reference it gives is in
//! the body frame (docs/physics.md §1).

use super::atmosphere::{Atmosphere, SpeciesMode};
use super::backend::{accel, Backend, BackendChoice};
use super::setup::{FlowInputs, LoadedMesh, MeshInput, MeshOf};
use crate::database::{Case, ReferenceChoice};
use crate::environment::Environment;
use crate::error::{Error, Result};
use crate::gsi::PanelLaw;
use crate::mesh::Panels;
use crate::shadow::{ShadowKind, ShadowMethod};
use glam::DVec3;

/// What a body is made of: every input, typed. [`Body::new`] checks it.
#[derive(Clone, Debug)]
pub struct BodySpec {
    /// The mesh.
    pub mesh: MeshInput,
    /// The gas and the surfaces (the atmosphere's mean gas replaces the free stream when it
    /// has an altitude).
    pub flow: FlowInputs,
    /// The atmosphere at one altitude (or none: no dynamic pressure, gravity gradient only).
    pub atmosphere: Atmosphere,
    /// The centre of mass \[m\], mesh frame: the moment reference point.
    pub cog: DVec3,
    /// `A_ref` \[m²\] (default: the frontal area at α = β = 0).
    pub aref: Option<f64>,
    /// `L_ref` \[m\] (default: the body's length along x).
    pub lref: Option<f64>,
    /// The shadow method.
    pub shadow: ShadowKind,
    /// Where raycast and map shadows run.
    pub backend: BackendChoice,
}

impl BodySpec {
    /// `mesh` about `cog` \[m, mesh frame\] with every other input at its default (Sentman,
    /// `s = 8`, no atmosphere, no shadows, backend auto).
    pub fn new(mesh: MeshInput, cog: DVec3) -> Self {
        Self {
            mesh,
            flow: FlowInputs::default(),
            atmosphere: Atmosphere::default(),
            cog,
            aref: None,
            lref: None,
            shadow: ShadowKind::None,
            backend: BackendChoice::Auto,
        }
    }
}

/// A checked body: the mesh loaded, one panel law per material (the mean gas), the
/// environment at the altitude, the reference about the centre of mass and the shadow method
/// built.
pub struct Body<'m> {
    /// The mesh.
    pub loaded: MeshOf<'m>,
    /// One panel law per material.
    pub laws: Vec<PanelLaw>,
    /// The atmosphere at the altitude, when one was given.
    pub environment: Option<Environment>,
    /// The reference quantities about the centre of mass, and where they came from.
    pub choice: ReferenceChoice,
    shadow: Box<dyn ShadowMethod>,
    kind: ShadowKind,
    backend: Backend,
}

impl<'m> Body<'m> {
    /// Checks `spec` for `command` (named in its errors) and sets it up; `lent` is a mesh
    /// already loaded. The attitude jobs take the mean gas only (`species` = mean).
    pub fn new(spec: &BodySpec, command: &str, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        spec.atmosphere.altitude()?;
        let loaded = MeshOf::load(&spec.mesh, lent)?;
        let (mut flows, environment, _) =
            super::atmosphere::flows(&spec.flow, &spec.atmosphere, &loaded.mesh)?;
        if flows.len() != 1 {
            return Err(Error::parameter(
                "species",
                SpeciesMode::Each.name(),
                &format!("mean for {command} (each is not supported here yet)"),
            ));
        }
        if !spec.cog.is_finite() {
            return Err(Error::parameter(
                "cog",
                format!("{:?}", spec.cog.to_array()),
                "three finite numbers x, y, z in metres (mesh frame)",
            ));
        }
        let choice = crate::database::default_reference(
            &loaded.mesh,
            &loaded.panels,
            spec.aref,
            spec.lref,
            Some(spec.cog),
        )?;
        // The attitude jobs say nothing of the backend they chose.
        let backend = super::backend::choose(spec.backend)?.backend;
        let shadow = spec.shadow.build(
            &loaded.panels,
            &crate::shadow::ShadowOptions::default().for_mesh(&loaded.options),
            accel(&backend, spec.shadow)?,
        )?;
        let laws = flows.remove(0).1.laws;
        Ok(Self {
            loaded,
            laws,
            environment,
            choice,
            shadow,
            kind: spec.shadow,
            backend,
        })
    }

    /// The shadow method for the body's panels turned (an array angle), built as the body's own.
    pub fn shadow_for(&self, moved: &Panels) -> Result<Box<dyn ShadowMethod>> {
        self.kind
            .build(moved, &Default::default(), accel(&self.backend, self.kind)?)
    }

    /// The body as the panel method evaluates it.
    pub fn case(&self) -> Case<'_> {
        Case {
            panels: &self.loaded.panels,
            laws: self.laws.clone(),
            shadow: self.shadow.as_ref(),
            reference: self.choice.reference,
        }
    }
}
