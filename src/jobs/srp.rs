//! Solar radiation pressure (`fmfray srp`, `fmfray.srp`): the panel method's sums, shadows,
//! reference conventions and columns with Luthcke's flat-plate law over the light's pressure
//! `P = Φ/c` (docs/physics.md §11), over the sunlight's α/β grid.

use super::grid::{for_each_block, Pieces};
use super::setup::{LoadedMesh, MeshInput, MeshOf, ReferenceInputs};
use super::Progress;
use crate::aero::Reference;
use crate::database::hinge::Hinges;
use crate::database::{AngleGrid, Case, ReferenceChoice, Row};
use crate::error::{Error, Result};
use crate::frames::FlowAngles;
use crate::shadow::{ShadowKind, ShadowOptions};
use crate::srp::Optical;

/// One material's optical properties, replacing the common ones where given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OpticalEdit {
    /// The mesh's material name.
    pub material: String,
    /// Specular reflectivity `ρ_s`.
    pub specular: Option<f64>,
    /// Diffuse reflectivity `ρ_d`.
    pub diffuse: Option<f64>,
}

/// What an SRP database is asked to do: every input, typed. [`SrpJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct SrpSpec {
    /// The mesh.
    pub mesh: MeshInput,
    /// The reference quantities.
    pub reference: ReferenceInputs,
    /// The light's α/β grid \[deg\] (the light's direction of travel in place of the gas's
    /// velocity); errors name it `sun_alpha`, `sun_beta`.
    pub grid: AngleGrid,
    /// Specular reflectivity of every material, `ρ_s` ∈ \[0, 1\].
    pub specular: f64,
    /// Diffuse reflectivity of every material, `ρ_d` ∈ \[0, 1\], `ρ_s + ρ_d ≤ 1`.
    pub diffuse: f64,
    /// Per-material changes, applied in order.
    pub materials: Vec<OpticalEdit>,
    /// The shadow method (along the light).
    pub shadow: ShadowKind,
    /// Its rays per panel and shadow-map resolution.
    pub shadow_options: ShadowOptions,
    /// Total solar irradiance at 1 AU \[W/m²\].
    pub solar_flux: f64,
    /// Distance from the Sun \[AU\].
    pub distance_au: f64,
    /// Per-panel fields of the single attitude.
    pub panel_fields: bool,
}

impl SrpSpec {
    /// SRP of `mesh` over `grid`: a black body (nothing reflected), no shadows, 1361 W/m² at
    /// 1 AU.
    pub fn new(mesh: MeshInput, grid: AngleGrid) -> Self {
        Self {
            mesh,
            reference: ReferenceInputs::default(),
            grid,
            specular: 0.0,
            diffuse: 0.0,
            materials: Vec::new(),
            shadow: ShadowKind::None,
            shadow_options: ShadowOptions::default(),
            solar_flux: crate::srp::SOLAR_FLUX_1AU,
            distance_au: 1.0,
            panel_fields: false,
        }
    }
}

/// The grid's errors under the light's names (`sun_alpha`, `sun_beta`).
pub fn sun_names(e: Error) -> Error {
    e.renamed(|name| match name {
        "alpha" => "sun_alpha".into(),
        "beta" => "sun_beta".into(),
        "alpha × beta" => "sun_alpha × sun_beta".into(),
        _ => name.to_string(),
    })
}

/// A checked SRP database, ready to run.
pub struct SrpJob<'m> {
    spec: SrpSpec,
    loaded: MeshOf<'m>,
    laws: Vec<Optical>,
    choice: ReferenceChoice,
    pressure: f64,
}

impl<'m> SrpJob<'m> {
    /// Checks `spec` and sets it up; `lent` is a mesh already loaded.
    pub fn new(spec: SrpSpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        spec.grid.check().map_err(sun_names)?;
        if spec.panel_fields && spec.grid.attitudes().len() != 1 {
            return Err(Error::parameter(
                "panel_fields",
                format!("{} attitudes", spec.grid.attitudes().len()),
                "a single attitude (one `sun_alpha` and one `sun_beta` value)",
            ));
        }
        // The Sun seen from 0.01 AU (two solar radii) to 100 AU, and a star up to ~70 times as
        // bright: the pressure stays below 3.3 Pa, so every load is finite.
        for (name, v, lo, hi, what) in [
            (
                "solar_flux",
                spec.solar_flux,
                0.0,
                1e5,
                "an irradiance at 1 AU in W/m², 0 < Φ ≤ 1e5 (the Sun: 1361)",
            ),
            (
                "distance_au",
                spec.distance_au,
                0.01,
                100.0,
                "a distance from the Sun in AU, 0.01 to 100",
            ),
        ] {
            if !(v.is_finite() && v > lo && v <= hi) || (name == "distance_au" && v < lo) {
                return Err(Error::parameter(name, v, what));
            }
        }
        let pressure = crate::srp::pressure(spec.solar_flux, spec.distance_au);
        let loaded = MeshOf::load(&spec.mesh, lent)?;
        let names = &loaded.mesh.material_names;
        let all = Optical::new(spec.specular, spec.diffuse, "")?;
        let mut laws = vec![all; names.len()];
        for edit in &spec.materials {
            let Some(k) = names.iter().position(|n| *n == edit.material) else {
                return Err(Error::parameter(
                    "materials",
                    &edit.material,
                    &format!("a material of the mesh: {}", names.join(", ")),
                ));
            };
            laws[k] = Optical::new(
                edit.specular.unwrap_or(laws[k].specular),
                edit.diffuse.unwrap_or(laws[k].diffuse),
                &format!("material {}", edit.material),
            )?;
        }
        let choice = spec.reference.resolve(&loaded)?;
        Ok(Self {
            spec,
            loaded,
            laws,
            choice,
            pressure,
        })
    }

    /// The inputs as given.
    pub fn spec(&self) -> &SrpSpec {
        &self.spec
    }

    /// The loaded mesh.
    pub fn mesh(&self) -> &LoadedMesh {
        &self.loaded
    }

    /// The optical law of each material (the mesh's order).
    pub fn laws(&self) -> &[Optical] {
        &self.laws
    }

    /// The reference quantities and where they came from.
    pub fn reference(&self) -> &ReferenceChoice {
        &self.choice
    }

    /// The radiation pressure `P = Φ/c` at the distance given \[Pa\].
    pub fn pressure(&self) -> f64 {
        self.pressure
    }

    /// Evaluates every attitude; writes and prints nothing.
    ///
    /// ```
    /// use fmfray::database::AngleGrid;
    /// use fmfray::jobs::{setup::MeshInput, srp::{SrpJob, SrpSpec}, Quiet};
    /// let mesh = MeshInput::new(concat!(env!("CARGO_MANIFEST_DIR"), "/meshes/cube.obj"));
    /// let mut spec = SrpSpec::new(mesh, AngleGrid::new(vec![0.0], vec![0.0])?);
    /// spec.specular = 1.0; // a mirror
    /// spec.reference.area = Some(1.0);
    /// let out = SrpJob::new(spec, None)?.run(&Quiet)?;
    /// // Light head-on on a mirrored unit face: F = 2 P A, so C_D = 2 (docs/physics.md §11).
    /// assert!((out.rows[0].coefficients.cd - 2.0).abs() < 1e-12);
    /// assert!((out.pressure - 1361.0 / 299_792_458.0).abs() < 1e-20);
    /// # Ok::<(), fmfray::Error>(())
    /// ```
    pub fn run(&self, progress: &dyn Progress) -> Result<SrpOutput> {
        let loaded = &*self.loaded;
        let grid = &self.spec.grid;
        let (kind, opts) = (
            self.spec.shadow,
            self.spec.shadow_options.for_mesh(&loaded.options),
        );
        progress.start(grid.attitudes().len(), "attitudes");
        let pieces = Pieces::of(grid, None)?;
        let mut rows = Vec::new();
        let mut fields = None;
        for_each_block(
            &Hinges::default(),
            &loaded.panels,
            &[()],
            |panels| kind.build(panels, &opts, Default::default()),
            |panels, shadow, _| {
                let case = Case {
                    panels,
                    laws: self.laws.clone(),
                    shadow: shadow.as_ref(),
                    reference: self.choice.reference,
                };
                for (_, piece) in &pieces.pieces {
                    rows.extend(case.sweep(piece, &|d| progress.tick(d))?);
                }
                crate::database::check_finite(&rows)?;
                if self.spec.panel_fields {
                    let r = &rows[0];
                    let u = FlowAngles::from_degrees(r.alpha_deg, r.beta_deg).flow_dir_body();
                    let lit = shadow.lit(panels, u)?;
                    fields = Some(crate::aero::panel_fields(
                        &panels.panels,
                        &self.laws,
                        lit.as_deref(),
                        u,
                    ));
                }
                Ok(())
            },
        )?;
        progress.finish();
        let inputs = serde_json::json!({
            "mesh": self.spec.mesh.path,
            "load": loaded.options,
            "optical": loaded.mesh.material_names.iter().zip(&self.laws).map(|(n, l)| serde_json::json!({
                "material": n, "specular": l.specular, "diffuse": l.diffuse, "absorbed": l.absorbed(),
            })).collect::<Vec<_>>(),
            "solar_flux_w_m2": self.spec.solar_flux,
            "distance_au": self.spec.distance_au,
            "pressure_pa": self.pressure,
            "reference": self.choice.reference,
            "grid": { "alpha_deg": grid.alpha_deg, "beta_deg": grid.beta_deg },
            "shadow": kind.name(),
            "backend": "cpu-f64",
        });
        Ok(SrpOutput {
            rows,
            reference: self.choice.reference,
            pressure: self.pressure,
            inputs,
            mesh_report: loaded.report.clone(),
            title: format!(
                "{} — solar radiation pressure; shadows: {}",
                self.spec.mesh.label(),
                self.spec.shadow.name()
            ),
            fields,
        })
    }
}

/// A finished SRP database, before anything is written.
pub struct SrpOutput {
    /// Rows over the sunlight's α/β grid (β-major): `cd` along the light, `cs`, `cl` in the
    /// light's wind axes, body-axis forces and moments about the reference point.
    pub rows: Vec<Row>,
    /// Reference area \[m²\], length \[m\] and point.
    pub reference: Reference,
    /// The radiation pressure `P = Φ/c` \[Pa\] at the distance given: the `q` of the
    /// dimensional columns.
    pub pressure: f64,
    /// The inputs' JSON record.
    pub inputs: serde_json::Value,
    /// The mesh report.
    pub mesh_report: crate::mesh::MeshReport,
    /// The plot title.
    pub title: String,
    /// Per-panel fields of the single attitude when asked (`c_p`, `c_τ` over `P`, lit
    /// fraction, incidence, force per area over `P`).
    pub fields: Option<Vec<crate::aero::PanelField>>,
}

impl SrpOutput {
    /// CSV: the sweep's columns, and the forces \[N\] and moments \[N·m\] at `P`.
    pub fn csv(&self) -> String {
        crate::output::to_csv(
            &self.rows,
            self.reference.area,
            self.reference.length,
            Some(self.pressure),
        )
    }

    /// The database as ADBSat's AEDB in a MAT file (`format` mat, [`crate::output::mat`]):
    /// `aedb.solar`, with `aedb.aero` NaN.
    pub fn mat(&self) -> Result<Vec<u8>> {
        crate::output::mat::aedb_of_csv("srp", &self.csv(), None, &self.inputs)
    }

    /// JSON.
    pub fn json(&self) -> Result<String> {
        let doc = serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "command": "srp",
            "inputs": self.inputs,
            "mesh": self.mesh_report,
            "rows": self.rows,
            "dimensional": crate::output::dimensional(&self.rows, self.reference.area, self.reference.length, self.pressure),
        });
        Ok(serde_json::to_string_pretty(&doc).map_err(|e| Error::Output(e.to_string()))? + "\n")
    }
}
