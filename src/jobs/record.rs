//! The inputs record every database output carries (`inputs` of `--format json`): enough to
//! rerun the job and to know where each number came from.

use super::setup::{FlowSetup, LoadedMesh};
use crate::database::{AngleGrid, ReferenceChoice};
use crate::environment::Environment;
use crate::error::{Error, Result};
use std::path::Path;

/// What a database job resolved from its inputs: what the record holds and the CLI echoes.
pub struct Echo<'a> {
    /// The command (`sweep`, `tpmc`).
    pub command: &'a str,
    /// The mesh file as given.
    pub mesh: &'a Path,
    /// The loaded mesh.
    pub loaded: &'a LoadedMesh,
    /// The weighted flows (one, or one per species).
    pub flows: &'a [(f64, FlowSetup)],
    /// The atmosphere at the first altitude, when there is one.
    pub environment: Option<&'a Environment>,
    /// How the accommodation model set `α_E`.
    pub accommodation_note: Option<&'a str>,
    /// The reference quantities and where they came from.
    pub choice: &'a ReferenceChoice,
    /// The α/β grid \[deg\].
    pub grid: &'a AngleGrid,
    /// The shadow method's name.
    pub shadow: &'a str,
}

impl Echo<'_> {
    /// What the run resolved, a line each, as the command line echoes it on stderr: the mesh,
    /// the gas and each material's parameters, the atmosphere, the reference and the grid.
    pub fn lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        let reference = self.choice.reference;
        let flow = &self.flows[0].1;
        let r = &self.loaded.report;
        out.push(format!(
            "fmfray {}: {} — {} triangles, materials {}, closed: {}",
            self.command,
            self.mesh.display(),
            r.triangles,
            self.loaded.mesh.material_names.join(", "),
            if r.closed { "yes" } else { "no" }
        ));
        let s = &flow.stream;
        out.push(format!(
            "  model {}, s = {} ({}), T∞ = {} K, gas {} ({} g/mol)",
            flow.model.name(),
            s.speed_ratio,
            flow.speed_ratio_source,
            s.temperature,
            s.species.name(),
            s.molar_mass
        ));
        for line in super::setup::describe_materials(flow) {
            out.push(format!("  {line}"));
        }
        if let Some(env) = self.environment {
            out.push(format!(
                "  atmosphere: {} km, ρ = {:.4e} kg/m³, T∞ = {:.1} K, V_rel = {:.1} m/s, q = {:.4e} Pa, F10.7 = {} / F10.7A = {} / Ap = {} ({})",
                env.inputs.altitude_km, env.density, env.temperature, env.relative_speed, env.dynamic_pressure, env.f107, env.f107a, env.ap, env.indices_source
            ));
            if self.flows.len() > 1 {
                out.push(format!(
                    "  species evaluated separately (mass-fraction weights): {}",
                    self.flows
                        .iter()
                        .map(|(w, f)| format!("{} {w:.3e}", f.stream.species.name()))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            if let Some(n) = self.accommodation_note {
                out.push(format!("  accommodation: {n}"));
            }
        }
        let p = crate::frames::body_to_mesh(glam::DVec3::from_array(reference.point_body));
        out.push(format!(
            "  A_ref = {} m² ({})",
            reference.area, self.choice.area_note
        ));
        out.push(format!(
            "  L_ref = {} m ({})",
            reference.length, self.choice.length_note
        ));
        out.push(format!("  moments about ({}, {}, {}) m, mesh frame; coefficients cmx/cmy/cmz in body axes (x fwd, y right, z down)", p.x, p.y, p.z));
        out.push(format!(
            "  α: {} values [{} … {}] deg, β: {} values [{} … {}] deg, shadow {}",
            self.grid.alpha_deg.len(),
            self.grid.alpha_deg[0],
            self.grid.alpha_deg[self.grid.alpha_deg.len() - 1],
            self.grid.beta_deg.len(),
            self.grid.beta_deg[0],
            self.grid.beta_deg[self.grid.beta_deg.len() - 1],
            self.shadow
        ));
        out
    }

    /// What a user must hear of the inputs, one line each: [`Echo::mesh_warnings`], then
    /// [`Echo::flow_warning`].
    pub fn warnings(&self) -> Vec<String> {
        let mut out = self.mesh_warnings();
        out.extend(self.flow_warning());
        out
    }

    /// The mesh's warnings, named by the mesh file.
    pub fn mesh_warnings(&self) -> Vec<String> {
        let mesh = self.mesh.display();
        let report = &self.loaded.report;
        report
            .warnings
            .iter()
            .map(|w| format!("{mesh}: {w}"))
            .collect()
    }

    /// With an atmosphere, a Knudsen number below 10 for `L_ref`: the flow is not
    /// free-molecular, and the panel method is not valid there (docs/physics.md §8).
    pub fn flow_warning(&self) -> Option<String> {
        let env = self.environment?;
        let l = self.choice.reference.length;
        let kn = env.knudsen(l);
        (kn < 10.0).then(|| {
            format!(
                "Kn = {kn:.3} < 10 at {} km for L_ref = {l} m: the flow is not free-molecular, and panel-method results are not valid there",
                env.inputs.altitude_km
            )
        })
    }
}

/// Reads and parses a case file (TOML); syntax errors name the line and column.
pub fn read_case(path: &Path) -> Result<toml::Table> {
    let text = crate::input::read_text(path, "case file (TOML)", 16 << 20)?;
    text.parse::<toml::Table>().map_err(|e| {
        Error::Output(format!(
            "case file {}: malformed TOML: {}",
            path.display(),
            crate::input::short_lines(&e.to_string(), 160)
        ))
    })
}

/// The record of a case for JSON outputs: its path and contents.
pub fn case_record(path: Option<&Path>) -> serde_json::Value {
    match path {
        None => serde_json::Value::Null,
        Some(p) => serde_json::json!({
            "file": p,
            "contents": read_case(p).ok().map(toml::Value::Table),
        }),
    }
}

/// The inputs a database's JSON records (sweep, tpmc): mesh and load options, model, free stream,
/// materials, reference, grid, shadow method, atmosphere, species weights, accommodation model
/// and the case file; `extra` (an object) adds the command's own.
pub fn inputs_json(
    e: &Echo,
    case_file: Option<&Path>,
    extra: serde_json::Value,
) -> serde_json::Value {
    let flow = &e.flows[0].1;
    let reference = e.choice.reference;
    let mut v = serde_json::json!({
        "mesh": e.mesh,
        "load_options": e.loaded.options,
        "model": flow.model,
        "free_stream": flow.stream,
        "speed_ratio_source": flow.speed_ratio_source,
        "materials": flow.materials,
        "reference": reference,
        "reference_point_mesh_m": crate::frames::body_to_mesh(glam::DVec3::from_array(reference.point_body)).to_array(),
        "area_note": e.choice.area_note,
        "length_note": e.choice.length_note,
        "grid": e.grid,
        "shadow": e.shadow,
        "environment": e.environment,
        "species_weights": e.flows.iter().map(|(w, f)| (f.stream.species.name(), *w, f.stream.speed_ratio)).collect::<Vec<_>>(),
        "accommodation_model": e.accommodation_note,
        "case": case_record(case_file),
    });
    if let (Some(m), serde_json::Value::Object(x)) = (v.as_object_mut(), extra) {
        m.extend(x);
    }
    v
}
