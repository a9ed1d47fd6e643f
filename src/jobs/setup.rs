//! The typed inputs every mesh job shares, and what they become once checked against a mesh:
//! the mesh itself ([`MeshInput`] → [`LoadedMesh`]), the gas and its surfaces ([`FlowInputs`]
//! → [`FlowSetup`], one panel law per material), the reference quantities
//! ([`ReferenceInputs`]) and hinged parts ([`DriveInput`], [`HingeInput`] → [`Hinges`]).
//!
//! Frames and units (docs/physics.md §1): points and axes given here are in the **mesh frame**
//! (x forward, y left, z up) in metres, as a CAD user reads them off the file; the resolved
//! values ([`crate::mesh::Drive`], [`crate::aero::Reference`]) are in the body frame.
//! Temperatures are kelvin, speeds m/s, molar masses g/mol, Schamberg's φ₀ radians.
//!
//! Errors name the job's fields (`t_inf`, `materials`, `ref_point`, `hinges`), never a
//! command-line flag: the CLI renames them (`cli::flags`).

use crate::database::hinge::{Hinge, Hinges};
use crate::database::{default_reference, ReferenceChoice};
use crate::error::{Error, Result};
use crate::gsi::{FreeStream, GsiModel, PanelLaw, Species, SurfaceParams};
use crate::mesh::{load, Drive, LoadOptions, Mesh, MeshReport, Panels};
use glam::DVec3;
use std::path::PathBuf;

/// A mesh file and how to load it.
#[derive(Clone, Debug)]
pub struct MeshInput {
    /// The file (.obj, .stl).
    pub path: PathBuf,
    /// Scale, normal flips, what to drop, lenience ([`LoadOptions`]).
    pub options: LoadOptions,
}

impl MeshInput {
    /// The file with the default load options.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            options: LoadOptions::default(),
        }
    }

    /// The file's name, for titles.
    pub fn label(&self) -> String {
        self.path
            .file_name()
            .map_or("mesh".into(), |n| n.to_string_lossy().into_owned())
    }

    /// Loads and checks the mesh (every check of [`crate::mesh::load`]).
    pub fn load(&self) -> Result<LoadedMesh> {
        let (mesh, report) = load(&self.path, &self.options)?;
        let panels = mesh.panels();
        Ok(LoadedMesh {
            mesh,
            report,
            panels,
            options: self.options,
        })
    }
}

/// A loaded, checked mesh with its body-frame panels.
pub struct LoadedMesh {
    /// The mesh (mesh frame).
    pub mesh: Mesh,
    /// Its report (warnings included).
    pub report: MeshReport,
    /// Body-frame panels.
    pub panels: Panels,
    /// The load options used.
    pub options: LoadOptions,
}

/// A job's mesh: loaded by the job, or lent by the caller (a mesh made from arrays in Python,
/// or one loaded once for several jobs).
pub enum MeshOf<'m> {
    /// Loaded by the job's constructor.
    Owned(Box<LoadedMesh>),
    /// Lent by the caller.
    Lent(&'m LoadedMesh),
}

impl std::ops::Deref for MeshOf<'_> {
    type Target = LoadedMesh;
    fn deref(&self) -> &LoadedMesh {
        match self {
            MeshOf::Owned(m) => m,
            MeshOf::Lent(m) => m,
        }
    }
}

impl<'m> MeshOf<'m> {
    /// `lent` when given, else `input` loaded.
    pub fn load(input: &MeshInput, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        Ok(match lent {
            Some(m) => MeshOf::Lent(m),
            None => MeshOf::Owned(Box::new(input.load()?)),
        })
    }
}

/// How the free stream's speed is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StreamInput {
    /// The molecular speed ratio `s = V/√(2kT∞/m)` (8 when nothing is given: the thesis's case).
    SpeedRatio(f64),
    /// The speed `V` \[m/s\] and, optionally, the molar mass \[g/mol\] (default: the gas's).
    Velocity {
        /// `V` \[m/s\].
        speed: f64,
        /// `M` \[g/mol\].
        molar_mass: Option<f64>,
    },
    /// Nothing given: `s = 8`.
    Default,
}

/// Changes to one material's surface parameters, applied in order over the common ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MaterialEdit {
    /// The mesh's material name.
    pub material: String,
    /// Energy accommodation `α_E`.
    pub accommodation: Option<f64>,
    /// Normal momentum accommodation `σ_n`.
    pub sigma_n: Option<f64>,
    /// Tangential momentum accommodation `σ_t`.
    pub sigma_t: Option<f64>,
    /// CLL normal energy accommodation `α_n`.
    pub alpha_n: Option<f64>,
    /// Wall temperature \[K\].
    pub t_wall: Option<f64>,
    /// Schamberg's ν.
    pub nu: Option<f64>,
    /// Schamberg's φ₀ \[rad\].
    pub phi0: Option<f64>,
}

impl MaterialEdit {
    fn apply(&self, p: &mut SurfaceParams) {
        let set = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut p.accommodation, self.accommodation);
        set(&mut p.sigma_n, self.sigma_n);
        set(&mut p.sigma_t, self.sigma_t);
        set(&mut p.alpha_n, self.alpha_n);
        set(&mut p.wall_temperature, self.t_wall);
        set(&mut p.nu, self.nu);
        set(&mut p.phi0, self.phi0);
    }
}

/// The gas and the surfaces of a run: a GSI model, the free stream, the surface parameters
/// common to every material and each material's changes.
#[derive(Clone, Debug)]
pub struct FlowInputs {
    /// The gas–surface interaction model.
    pub model: GsiModel,
    /// The gas species (its molar mass; the fit of models that have one per gas).
    pub gas: Species,
    /// The free stream's speed.
    pub stream: StreamInput,
    /// Free-stream temperature `T∞` \[K\].
    pub t_inf: f64,
    /// Surface parameters of every material (`T_w` \[K\], accommodations, `T_r` convention,
    /// Schamberg's ν and φ₀ \[rad\]).
    pub surface: SurfaceParams,
    /// Per-material changes, applied in order.
    pub materials: Vec<MaterialEdit>,
}

impl Default for FlowInputs {
    /// Sentman, atomic oxygen, `s = 8`, `T∞ = 1000 K`, the default surface (`T_w = 300 K`,
    /// full accommodation).
    fn default() -> Self {
        Self {
            model: GsiModel::Sentman,
            gas: Species::O,
            stream: StreamInput::Default,
            t_inf: 1000.0,
            surface: SurfaceParams::default(),
            materials: Vec::new(),
        }
    }
}

/// The flow and the per-material panel laws of a run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FlowSetup {
    /// The model.
    pub model: GsiModel,
    /// The free stream.
    pub stream: FreeStream,
    /// Surface parameters of each material id (same order as the mesh's material names).
    pub materials: Vec<(String, SurfaceParams)>,
    /// How the speed ratio was obtained.
    pub speed_ratio_source: String,
    #[serde(skip)]
    /// Panel law of each material id.
    pub laws: Vec<PanelLaw>,
}

/// A picture's words for the flow of a run: the model, then the atmosphere's altitudes
/// (`300 km`, `150–600 km`, NRLMSISE-00; `per species` when several gases are summed) or the
/// free stream (`s = 8, T∞ = 1000 K`) — e.g. `sentman, s = 8, T∞ = 1000 K`.
pub fn flow_caption(flows: &[(f64, FlowSetup)], altitudes_km: &[f64]) -> String {
    let Some((_, first)) = flows.first() else {
        return String::new();
    };
    let short = |x: f64| format!("{}", (x * 1000.0).round() / 1000.0);
    let gas = match altitudes_km {
        [] => format!(
            "s = {}, T∞ = {} K",
            short(first.stream.speed_ratio),
            short(first.stream.temperature)
        ),
        [h] => format!("{} km", short(*h)),
        [h0, .., h1] => format!("{}–{} km", short(*h0), short(*h1)),
    };
    let atmosphere = if altitudes_km.is_empty() {
        ""
    } else if flows.len() > 1 {
        " (NRLMSISE-00, per species)"
    } else {
        " (NRLMSISE-00)"
    };
    format!("{}, {gas}{atmosphere}", first.model.name())
}

impl FlowInputs {
    /// Checks the flow and binds a panel law to each material of `mesh`.
    pub fn setup(&self, mesh: &Mesh) -> Result<FlowSetup> {
        self.setup_with(mesh, None, None)
    }

    /// As [`FlowInputs::setup`], with the free stream (and how it was obtained) and the energy
    /// accommodation optionally given (by the atmosphere) instead of taken from the inputs.
    pub fn setup_with(
        &self,
        mesh: &Mesh,
        stream: Option<(FreeStream, String)>,
        accommodation: Option<f64>,
    ) -> Result<FlowSetup> {
        let species = self.gas;
        // What the atmosphere sets is refused from the inputs, not silently replaced.
        let d = Self::default();
        if stream.is_some() {
            let given = match self.stream {
                StreamInput::SpeedRatio(s) => Some(("speed_ratio", s.to_string())),
                StreamInput::Velocity { speed, .. } => Some(("velocity", speed.to_string())),
                StreamInput::Default if self.t_inf.to_bits() != d.t_inf.to_bits() => {
                    Some(("t_inf", self.t_inf.to_string()))
                }
                StreamInput::Default => None,
            };
            if let Some((name, v)) = given {
                return Err(Error::parameter(
                    name,
                    v,
                    "no value with `altitude_km`: NRLMSISE-00 gives the speed, T∞ and the gas there (drop it, or drop `altitude_km`)",
                ));
            }
        }
        if accommodation.is_some()
            && self.surface.accommodation.to_bits() != d.surface.accommodation.to_bits()
        {
            return Err(Error::parameter(
                "accommodation",
                self.surface.accommodation,
                "no value with `accommodation_model` goodman or sesam, which sets α_E (per material: `materials`)",
            ));
        }
        let (stream, speed_ratio_source) = match stream {
            Some(given) => given,
            None => match self.stream {
                StreamInput::SpeedRatio(s) => (
                    FreeStream::from_speed_ratio(s, self.t_inf, species)?,
                    "given (speed_ratio)".to_string(),
                ),
                StreamInput::Velocity { speed, molar_mass } => {
                    let m = molar_mass.unwrap_or(species.molar_mass_g_per_mol());
                    (
                        FreeStream::from_velocity(speed, m, self.t_inf, species)?,
                        format!("from V = {speed} m/s, M = {m} g/mol, T∞ = {} K", self.t_inf),
                    )
                }
                StreamInput::Default => (
                    FreeStream::from_speed_ratio(8.0, self.t_inf, species)?,
                    "default".to_string(),
                ),
            },
        };
        let mut base = self.surface;
        if let Some(a) = accommodation {
            base.accommodation = a;
        }
        base.validate()?;
        let mut materials: Vec<(String, SurfaceParams)> = mesh
            .material_names
            .iter()
            .map(|n| (n.clone(), base))
            .collect();
        for edit in &self.materials {
            let Some(entry) = materials.iter_mut().find(|(n, _)| *n == edit.material) else {
                return Err(Error::parameter(
                    "materials",
                    &edit.material,
                    &format!("a material of the mesh: {}", mesh.material_names.join(", ")),
                ));
            };
            edit.apply(&mut entry.1);
        }
        let laws = materials
            .iter()
            .map(|(name, p)| {
                PanelLaw::new(self.model, p, &stream)
                    .map_err(|e| e.renamed(|n| format!("{n} (material {name})")))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(FlowSetup {
            model: self.model,
            stream,
            materials,
            speed_ratio_source,
            laws,
        })
    }
}

/// One line per material describing the parameters the model reads.
pub fn describe_materials(setup: &FlowSetup) -> Vec<String> {
    setup
        .materials
        .iter()
        .map(|(name, p)| {
            let parts: Vec<String> = setup
                .model
                .parameter_names()
                .iter()
                .map(|k| match *k {
                    "accommodation" => format!("α_E = {}", p.accommodation),
                    "t-wall" => format!("T_w = {} K", p.wall_temperature),
                    "tr-convention" => format!("T_r: {}", p.tr_convention.name()),
                    "sigma-n" => format!("σ_n = {}", p.sigma_n),
                    "sigma-t" => format!("σ_t = {}", p.sigma_t),
                    "alpha-n" => format!("α_n = {}", p.alpha_n),
                    "nu" => format!("ν = {}", p.nu),
                    "phi0" => {
                        let d = format!("{:.10}", p.phi0.to_degrees());
                        format!("φ₀ = {}°", d.trim_end_matches('0').trim_end_matches('.'))
                    }
                    "gas" => format!("fit for {}", setup.stream.species.name()),
                    _ => String::new(),
                })
                .collect();
            let parts = if parts.is_empty() {
                "no parameters".to_string()
            } else {
                parts.join(", ")
            };
            format!("material {name}: {parts}")
        })
        .collect()
}

/// Reference area, length and moment point; each `None` takes [`default_reference`]'s default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceInputs {
    /// `A_ref` \[m²\] (default: the frontal area at α = β = 0).
    pub area: Option<f64>,
    /// `L_ref` \[m\] (default: the body's length along x).
    pub length: Option<f64>,
    /// The moment reference point \[m\], mesh frame (default: the mesh origin).
    pub point: Option<DVec3>,
}

impl ReferenceInputs {
    /// The reference quantities on `loaded`, with the notes saying where each came from.
    pub fn resolve(&self, loaded: &LoadedMesh) -> Result<ReferenceChoice> {
        default_reference(
            &loaded.mesh,
            &loaded.panels,
            self.area,
            self.length,
            self.point,
        )
    }
}

/// A side of the mesh's origin that selects a part's panels by their centroids (mesh frame).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Side {
    /// 0, 1, 2: x, y, z.
    pub axis: usize,
    /// `true`: the centroid's coordinate > 0; `false`: < 0.
    pub positive: bool,
}

/// An articulated part of the mesh: a material's panels (optionally those on one side), turned
/// about an axis through a point (mesh frame).
#[derive(Clone, Debug, PartialEq)]
pub struct DriveInput {
    /// The material whose panels turn.
    pub material: String,
    /// Only the panels whose centroid is on this side.
    pub side: Option<Side>,
    /// The hinge axis (mesh frame; any length but zero).
    pub axis: DVec3,
    /// A point on the axis \[m\], mesh frame.
    pub point: DVec3,
    /// +1 or −1: the part turns by `sense · θ` (two wings with opposite senses: differential).
    pub sense: f64,
}

impl std::fmt::Display for DriveInput {
    /// The command line's spelling, `MATERIAL[@y>0]:axis=AX,AY,AZ:point=PX,PY,PZ[:sense=-1]`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.material)?;
        if let Some(s) = self.side {
            let c = ["x", "y", "z"][s.axis];
            write!(f, "@{c}{}0", if s.positive { '>' } else { '<' })?;
        }
        let (a, p) = (self.axis, self.point);
        write!(
            f,
            ":axis={},{},{}:point={},{},{}",
            a.x, a.y, a.z, p.x, p.y, p.z
        )?;
        if self.sense < 0.0 {
            write!(f, ":sense=-1")?;
        }
        Ok(())
    }
}

impl DriveInput {
    /// The part on `loaded` (body frame); `field` names it in errors (`hinges`, `arrays`).
    pub fn resolve(&self, field: &str, loaded: &LoadedMesh) -> Result<Drive> {
        let bad = |why: &str| {
            Error::parameter(
                field,
                self,
                &format!(
                    "MATERIAL[@y>0]:axis=AX,AY,AZ:point=PX,PY,PZ[:sense=-1] (mesh frame): {why}"
                ),
            )
        };
        let id = loaded
            .mesh
            .material_names
            .iter()
            .position(|n| *n == self.material)
            .ok_or_else(|| {
                bad(&format!(
                    "no material '{}' in the mesh (it has {})",
                    self.material,
                    loaded.mesh.material_names.join(", ")
                ))
            })?;
        if !(self.axis.is_finite() && self.point.is_finite()) {
            return Err(bad("the axis and point are finite numbers"));
        }
        if self.axis.length() == 0.0 {
            return Err(bad("the axis is zero"));
        }
        if self.sense != 1.0 && self.sense != -1.0 {
            return Err(bad("sense is 1 or -1"));
        }
        let panels: Vec<usize> = loaded
            .panels
            .panels
            .iter()
            .enumerate()
            .filter(|(_, p)| p.material as usize == id)
            .filter(|(_, p)| {
                self.side.is_none_or(|s| {
                    let c = crate::frames::body_to_mesh(p.centroid)[s.axis];
                    if s.positive {
                        c > 0.0
                    } else {
                        c < 0.0
                    }
                })
            })
            .map(|(i, _)| i)
            .collect();
        if panels.is_empty() {
            return Err(bad("it selects no panels"));
        }
        Ok(Drive {
            panels,
            axis: crate::frames::mesh_to_body(self.axis.normalize()),
            point: crate::frames::mesh_to_body(self.point),
            sense: self.sense,
        })
    }
}

/// A hinged part as a database dimension: its name (the column `NAME_deg`), the part, and its
/// angles \[deg\] in the order the rows take them.
#[derive(Clone, Debug, PartialEq)]
pub struct HingeInput {
    /// The name.
    pub name: String,
    /// The part.
    pub drive: DriveInput,
    /// The angles \[deg\] (degrees: they are the database's column values, as given).
    pub angles_deg: Vec<f64>,
}

/// The hinge dimensions on `loaded`, with [`Hinges::new`]'s checks (names, angle lists).
pub fn resolve_hinges(hinges: &[HingeInput], loaded: &LoadedMesh) -> Result<Hinges> {
    let mut out = Vec::with_capacity(hinges.len());
    for h in hinges {
        out.push(Hinge {
            name: h.name.clone(),
            drive: h.drive.resolve("hinges", loaded)?,
            angles_deg: h.angles_deg.clone(),
        });
    }
    Hinges::new(out)
}
