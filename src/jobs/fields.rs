//! One attitude's per-panel fields (`fmfray panels`, `fmfray.panels`) and their picture
//! (`fmfray render`, `fmfray.render`): pressure and shear coefficients, lit fraction, incidence
//! and force per area on every panel (docs/physics.md §3, §5), mixtures (`species` each) summed
//! by mass fraction.
//!
//! Frames: the fields are per panel in triangle order; `force_per_area` is in the body frame
//! (x forward, y right, z down), over the dynamic pressure.

use super::atmosphere::Atmosphere;
use super::backend::{accel, BackendChoice};
use super::record::Echo;
use super::setup::{FlowInputs, FlowSetup, LoadedMesh, MeshInput, MeshOf};
use crate::aero::PanelField;
use crate::database::{AngleGrid, ReferenceChoice};
use crate::environment::Environment;
use crate::error::{Error, Result};
use crate::frames::FlowAngles;
use crate::plot::render::{Picture, Style, Viewpoint};
use crate::shadow::{ShadowKind, ShadowMethod, ShadowOptions};

/// One attitude of one body: every input, typed. [`FieldsJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct FieldsSpec {
    /// The mesh.
    pub mesh: MeshInput,
    /// The gas and the surfaces.
    pub flow: FlowInputs,
    /// The atmosphere at one altitude (adds pressure and shear in Pa), or none.
    pub atmosphere: Atmosphere,
    /// Angle of attack α \[deg\].
    pub alpha: f64,
    /// Sideslip β \[deg\].
    pub beta: f64,
    /// The shadow method.
    pub shadow: ShadowKind,
    /// Its rays per panel and shadow-map resolution.
    pub shadow_options: ShadowOptions,
    /// Where raycast and map shadows run.
    pub backend: BackendChoice,
}

impl FieldsSpec {
    /// `mesh` at α = β = 0 with every other input at its default.
    pub fn new(mesh: MeshInput) -> Self {
        Self {
            mesh,
            flow: FlowInputs::default(),
            atmosphere: Atmosphere::default(),
            alpha: 0.0,
            beta: 0.0,
            shadow: ShadowKind::None,
            shadow_options: ShadowOptions::default(),
            backend: BackendChoice::Auto,
        }
    }
}

/// A checked attitude, ready to evaluate: the mesh, the flows, the shadow method built.
pub struct FieldsJob<'m> {
    spec: FieldsSpec,
    loaded: MeshOf<'m>,
    flows: Vec<(f64, FlowSetup)>,
    environment: Option<Environment>,
    accommodation_note: Option<String>,
    choice: ReferenceChoice,
    grid: AngleGrid,
    shadow: Box<dyn ShadowMethod>,
    notices: Vec<String>,
}

impl<'m> FieldsJob<'m> {
    /// Checks `spec` and sets it up; `lent` is a mesh already loaded.
    pub fn new(spec: FieldsSpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        if !(spec.alpha.is_finite() && spec.beta.is_finite()) {
            return Err(Error::parameter(
                "alpha/beta",
                format!("{}/{}", spec.alpha, spec.beta),
                "finite angles in degrees",
            ));
        }
        spec.atmosphere.altitude()?;
        let loaded = MeshOf::load(&spec.mesh, lent)?;
        let (flows, environment, accommodation_note) =
            super::atmosphere::flows(&spec.flow, &spec.atmosphere, &loaded.mesh)?;
        let chosen = super::backend::choose(spec.backend)?;
        let shadow = spec.shadow.build(
            &loaded.panels,
            &spec.shadow_options.for_mesh(&loaded.options),
            accel(&chosen.backend, spec.shadow)?,
        )?;
        let choice =
            crate::database::default_reference(&loaded.mesh, &loaded.panels, None, None, None)?;
        let grid = AngleGrid {
            alpha_deg: vec![spec.alpha],
            beta_deg: vec![spec.beta],
        };
        Ok(Self {
            spec,
            loaded,
            flows,
            environment,
            accommodation_note,
            choice,
            grid,
            shadow,
            notices: chosen.notice.into_iter().collect(),
        })
    }

    /// The flow in a picture's words ([`super::setup::flow_caption`]).
    pub fn flow_caption(&self) -> String {
        let altitudes: Vec<f64> = self
            .environment
            .iter()
            .map(|e| e.inputs.altitude_km)
            .collect();
        super::setup::flow_caption(&self.flows, &altitudes)
    }

    /// The inputs as given.
    pub fn spec(&self) -> &FieldsSpec {
        &self.spec
    }

    /// What the set-up decided that a user may want to know (the backend chosen).
    pub fn notices(&self) -> &[String] {
        &self.notices
    }

    /// What the CLI echoes, for `command`.
    pub fn echo<'s>(&'s self, command: &'s str) -> Echo<'s> {
        Echo {
            command,
            mesh: &self.spec.mesh.path,
            loaded: &self.loaded,
            flows: &self.flows,
            environment: self.environment.as_ref(),
            accommodation_note: self.accommodation_note.as_deref(),
            choice: &self.choice,
            grid: &self.grid,
            shadow: self.shadow.name(),
        }
    }

    /// The mesh.
    pub fn mesh(&self) -> &LoadedMesh {
        &self.loaded
    }

    /// Evaluates the attitude's fields.
    ///
    /// ```
    /// use fmfray::jobs::{fields::{FieldsJob, FieldsSpec}, setup::MeshInput};
    /// let mesh = MeshInput::new(concat!(env!("CARGO_MANIFEST_DIR"), "/meshes/cube.obj"));
    /// let job = FieldsJob::new(FieldsSpec::new(mesh), None)?; // head-on, Sentman, s = 8
    /// let out = job.run()?;
    /// // Σ area × (force per area over q) = F/q; over A_ref = 1 m² it is the unit cube's
    /// // C_D = c_d(1) + c_d(−1) + 4 c_d(0) = 2.419071 (docs/physics.md §6.5).
    /// let panels = &job.mesh().panels.panels;
    /// let f: glam::DVec3 = panels.iter().zip(&out.fields).map(|(p, f)| p.area * f.force_per_area).sum();
    /// assert!((f.length() - 2.419071).abs() < 1e-6);
    /// assert!(out.q.is_none()); // no atmosphere: coefficients only
    /// # Ok::<(), fmfray::Error>(())
    /// ```
    pub fn run(&self) -> Result<PanelFields> {
        let loaded = &self.loaded;
        let angles = FlowAngles::from_degrees(self.spec.alpha, self.spec.beta);
        let u = angles.flow_dir_body();
        let lit = self.shadow.lit(&loaded.panels, u)?;
        let mut fields = vec![PanelField::default(); loaded.panels.panels.len()];
        for (w, f) in &self.flows {
            let part = crate::aero::panel_fields(&loaded.panels.panels, &f.laws, lit.as_deref(), u);
            for (acc, p) in fields.iter_mut().zip(part) {
                acc.cp += w * p.cp;
                acc.ctau += w * p.ctau;
                acc.force_per_area += *w * p.force_per_area;
                acc.lit = p.lit;
                acc.incidence_deg = p.incidence_deg;
            }
        }
        Ok(PanelFields {
            fields,
            q: self.environment.as_ref().map(|e| e.dynamic_pressure),
            angles,
        })
    }
}

/// One attitude's per-panel fields.
pub struct PanelFields {
    /// One field per panel (triangle order).
    pub fields: Vec<PanelField>,
    /// Dynamic pressure \[Pa\], with an atmosphere.
    pub q: Option<f64>,
    /// The attitude.
    pub angles: FlowAngles,
}

/// A field `render` can show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderField {
    /// Pressure coefficient `c_p` (averaged over each panel, so shadows show).
    Cp,
    /// Shear coefficient `c_τ`.
    Ctau,
    /// Lit fraction.
    Lit,
    /// Incidence \[deg\].
    Incidence,
    /// Pressure \[Pa\] (needs the atmosphere).
    Pressure,
    /// Shear stress \[Pa\] (needs the atmosphere).
    Shear,
}

/// The fields `render` can show: name, value, colour-bar label.
pub const RENDER_FIELDS: [(&str, RenderField, &str); 6] = [
    ("cp", RenderField::Cp, "c_p [–]"),
    ("ctau", RenderField::Ctau, "c_τ [–]"),
    ("lit", RenderField::Lit, "lit fraction [–]"),
    ("incidence", RenderField::Incidence, "incidence [deg]"),
    ("pressure", RenderField::Pressure, "p [Pa]"),
    ("shear", RenderField::Shear, "τ [Pa]"),
];

impl RenderField {
    /// Its name and colour-bar label.
    pub fn name_and_label(self) -> (&'static str, &'static str) {
        let (n, _, l) = RENDER_FIELDS
            .iter()
            .find(|(_, f, _)| *f == self)
            .expect("every field is listed");
        (n, l)
    }

    /// Its value on a panel, with the dynamic pressure `q` \[Pa\] for pressure and shear.
    pub fn value(self, f: &PanelField, q: f64) -> f64 {
        match self {
            Self::Cp => f.cp,
            Self::Ctau => f.ctau,
            Self::Lit => f.lit,
            Self::Incidence => f.incidence_deg,
            Self::Pressure => q * f.cp,
            Self::Shear => q * f.ctau,
        }
    }
}

impl std::str::FromStr for RenderField {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        RENDER_FIELDS
            .iter()
            .find(|(n, _, _)| *n == s)
            .map(|(_, f, _)| *f)
            .ok_or_else(|| {
                Error::parameter(
                    "field",
                    s,
                    "one of cp, ctau, lit, incidence, pressure, shear",
                )
            })
    }
}

/// A picture of one field on the mesh: every input, typed. [`RenderJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct RenderSpec {
    /// The body and attitude.
    pub at: FieldsSpec,
    /// The field.
    pub field: RenderField,
    /// Where the picture is taken from.
    pub view: Viewpoint,
    /// Pixels along the longer side of the mesh's view, 16–4096.
    pub size: u32,
    /// The colour bar's range `(lo, hi)` (default: the field's min and max).
    pub range: Option<(f64, f64)>,
    /// Light shading (each panel's brightness, never its hue, follows its angle to the viewer).
    pub shade: bool,
    /// Darkened panel edges.
    pub edges: bool,
}

impl RenderSpec {
    /// `c_p` seen from upstream, 700 px, shaded.
    pub fn new(at: FieldsSpec) -> Self {
        Self {
            at,
            field: RenderField::Cp,
            view: Viewpoint::Flow,
            size: 700,
            range: None,
            shade: true,
            edges: false,
        }
    }
}

/// A checked picture, ready to draw.
pub struct RenderJob<'m> {
    spec: RenderSpec,
    fields: FieldsJob<'m>,
}

impl<'m> RenderJob<'m> {
    /// Checks `spec` and sets up its attitude; `lent` is a mesh already loaded.
    pub fn new(spec: RenderSpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        if let Some((lo, hi)) = spec.range {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::parameter(
                    "range",
                    format!("{lo},{hi}"),
                    "LO,HI with LO < HI",
                ));
            }
        }
        if !(16..=4096).contains(&spec.size) {
            return Err(Error::parameter("size", spec.size, "16 to 4096 pixels"));
        }
        if matches!(spec.field, RenderField::Pressure | RenderField::Shear)
            && spec.at.atmosphere.altitudes_km.is_empty()
        {
            return Err(Error::parameter(
                "field",
                spec.field.name_and_label().0,
                "`altitude_km` as well (pressure and shear in Pa need the dynamic pressure); or use cp / ctau",
            ));
        }
        let fields = FieldsJob::new(spec.at.clone(), lent)?;
        Ok(Self { spec, fields })
    }

    /// The attitude's set-up (echo, notices).
    pub fn fields(&self) -> &FieldsJob<'m> {
        &self.fields
    }

    /// Evaluates the fields and draws them (PNG).
    pub fn run(&self) -> Result<Picture> {
        let (s, at) = (&self.spec, &self.spec.at);
        let r = self.fields.run()?;
        let q = r.q.unwrap_or(1.0);
        let values: Vec<f64> = r.fields.iter().map(|f| s.field.value(f, q)).collect();
        let u = r.angles.flow_dir_body();
        let label = s.field.name_and_label().1;
        let title = format!(
            "{} — {label} at α = {}°, β = {}°, seen {}\n{}; shadows: {}",
            at.mesh.label(),
            at.alpha,
            at.beta,
            s.view.seen(),
            self.fields.flow_caption(),
            at.shadow.name(),
        );
        crate::plot::render::render(
            &self.fields.mesh().panels,
            &values,
            &s.view.camera(u),
            s.size,
            &title,
            label,
            s.range,
            &Style {
                shade: s.shade,
                edges: s.edges,
                flow_dir_body: Some(u),
            },
        )
    }
}
