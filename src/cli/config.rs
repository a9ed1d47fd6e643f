//! Checked run configuration: raw flags become a mesh, panel laws, reference and grid, with
//! every range checked before any work starts.

use super::args::{FlowOpts, MeshOpts, RefOpts};
use crate::database::ReferenceChoice;
use crate::error::{Error, Result};
use crate::gsi::{GsiModel, Species, SurfaceParams, TrConvention};
use crate::jobs::setup::{
    DriveInput, FlowInputs, HingeInput, MaterialEdit, MeshInput, ReferenceInputs, Side, StreamInput,
};
use crate::mesh::{LoadOptions, Mesh};
use glam::DVec3;

pub use crate::jobs::setup::{describe_materials, FlowSetup, LoadedMesh};

impl MeshOpts {
    /// The mesh's file name, for titles.
    pub fn label(&self) -> String {
        self.input().label()
    }

    /// The load options these flags give.
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            scale: self.scale,
            flip_normals: self.flip_normals,
            drop_degenerate: self.drop_degenerate,
            drop_duplicates: self.drop_duplicates,
            lenient: self.lenient,
        }
    }

    /// The job's mesh input.
    pub fn input(&self) -> MeshInput {
        MeshInput {
            path: self.mesh.clone(),
            options: self.options(),
        }
    }

    /// Loads and checks the mesh.
    pub fn load(&self) -> Result<LoadedMesh> {
        self.input().load()
    }
}

impl FlowOpts {
    /// The typed flow these flags give (model, gas, `T_r` convention and `--material` specs
    /// parsed; ranges are checked by the job).
    pub fn inputs(&self) -> Result<FlowInputs> {
        let model: GsiModel = self.model.parse()?;
        let gas: Species = self.gas.parse()?;
        let tr_convention = match self.tr_convention.as_str() {
            "koppenwallner" => TrConvention::Koppenwallner,
            "moe" => TrConvention::Moe,
            other => {
                return Err(Error::parameter(
                    "--tr-convention",
                    other,
                    "koppenwallner or moe",
                ))
            }
        };
        let stream = match (self.speed_ratio, self.velocity) {
            (Some(s), _) => StreamInput::SpeedRatio(s),
            (None, Some(v)) => StreamInput::Velocity {
                speed: v,
                molar_mass: self.molar_mass,
            },
            (None, None) => StreamInput::Default,
        };
        let surface = SurfaceParams {
            wall_temperature: self.t_wall,
            accommodation: self.accommodation,
            sigma_n: self.sigma_n,
            sigma_t: self.sigma_t,
            alpha_n: self.alpha_n,
            tr_convention,
            nu: self.nu,
            phi0: self.phi0.to_radians(),
        };
        Ok(FlowInputs {
            model,
            gas,
            stream,
            t_inf: self.t_inf,
            surface,
            materials: self
                .materials
                .iter()
                .map(|s| material_edit(s))
                .collect::<Result<_>>()?,
        })
    }

    /// Checks the flow options and binds a panel law to each material of `mesh`.
    pub fn setup(&self, mesh: &Mesh) -> Result<FlowSetup> {
        self.inputs()?.setup(mesh)
    }
}

/// Parses `NAME:key=value,...` (`--material`).
fn material_edit(spec: &str) -> Result<MaterialEdit> {
    let bad = |why: String| Error::parameter("--material", spec, &why);
    let (name, kvs) = spec
        .split_once(':')
        .ok_or_else(|| bad("NAME:key=value[,key=value...]".into()))?;
    let mut edit = MaterialEdit {
        material: name.to_string(),
        ..Default::default()
    };
    for kv in kvs.split(',') {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| bad(format!("key=value, not '{kv}'")))?;
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| bad(format!("a number for {k}")))?;
        let slot = match k.trim() {
            "accommodation" => &mut edit.accommodation,
            "sigma-n" => &mut edit.sigma_n,
            "sigma-t" => &mut edit.sigma_t,
            "alpha-n" => &mut edit.alpha_n,
            "t-wall" => &mut edit.t_wall,
            "nu" => &mut edit.nu,
            "phi0" => {
                edit.phi0 = Some(v.to_radians());
                continue;
            }
            other => {
                return Err(bad(format!(
                "keys accommodation, sigma-n, sigma-t, alpha-n, t-wall, nu, phi0 (not '{other}')"
            )))
            }
        };
        *slot = Some(v);
    }
    Ok(edit)
}

impl RefOpts {
    /// The typed reference inputs (`--ref-point` parsed).
    pub fn inputs(&self) -> Result<ReferenceInputs> {
        Ok(ReferenceInputs {
            area: self.aref,
            length: self.lref,
            point: match &self.ref_point {
                None => None,
                Some(s) => Some(parse_point("--ref-point", s)?),
            },
        })
    }

    /// Reference area, length and point, with defaults as [`crate::database::default_reference`]
    /// documents.
    pub fn resolve(&self, loaded: &LoadedMesh) -> Result<ReferenceChoice> {
        self.inputs()?.resolve(loaded)
    }
}

/// Parses `x,y,z` \[m\].
pub fn parse_point(name: &str, s: &str) -> Result<DVec3> {
    three(name, s, "three finite numbers x,y,z in metres").map(DVec3::from_array)
}

/// Three comma-separated finite numbers.
pub(crate) fn three(name: &str, s: &str, what: &str) -> Result<[f64; 3]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .unwrap_or_default();
    if v.len() == 3 && v.iter().all(|x| x.is_finite()) {
        Ok([v[0], v[1], v[2]])
    } else {
        Err(Error::parameter(name, s, what))
    }
}

/// Parses an articulated part, `MATERIAL[@side]:axis=…:point=…[:sense=-1]` (mesh frame): `--array`
/// of `dumping`, `--track` of `orbit`, the part after `NAME=` of `--hinge` (`flag` names it).
pub(crate) fn drive_input(flag: &str, spec: &str) -> Result<DriveInput> {
    let bad = |why: &str| {
        Error::parameter(
            flag,
            spec,
            &format!("MATERIAL[@y>0]:axis=AX,AY,AZ:point=PX,PY,PZ[:sense=-1] (mesh frame): {why}"),
        )
    };
    let mut parts = spec.split(':');
    let head = parts.next().unwrap_or_default().trim();
    let (material, side) = match head.split_once('@') {
        Some((m, c)) => (m, Some(c)),
        None => (head, None),
    };
    let side = match side {
        None => None,
        Some(c) => {
            let b = c.as_bytes();
            if b.len() != 3 || !b"xyz".contains(&b[0]) || !b"<>".contains(&b[1]) || b[2] != b'0' {
                return Err(bad(&format!(
                    "'{c}' is not one of x>0, x<0, y>0, y<0, z>0, z<0"
                )));
            }
            Some(Side {
                axis: (b[0] - b'x') as usize,
                positive: b[1] == b'>',
            })
        }
    };
    let (mut axis, mut point, mut sense) = (None, None, 1.0);
    for kv in parts {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| bad(&format!("'{kv}' is not key=value")))?;
        match k.trim() {
            "axis" => axis = Some(three(&format!("{flag} axis"), v, "AX,AY,AZ")?),
            "point" => point = Some(three(&format!("{flag} point"), v, "PX,PY,PZ")?),
            "sense" => {
                sense = match v.trim() {
                    "1" | "+1" => 1.0,
                    "-1" => -1.0,
                    _ => return Err(bad("sense is 1 or -1")),
                }
            }
            other => return Err(bad(&format!("unknown key '{other}'"))),
        }
    }
    let axis = DVec3::from_array(axis.ok_or_else(|| bad("axis= is missing"))?);
    let point = DVec3::from_array(point.ok_or_else(|| bad("point= is missing"))?);
    Ok(DriveInput {
        material: material.to_string(),
        side,
        axis,
        point,
        sense,
    })
}

/// The hinge dimensions of a database: `--hinge NAME=SPEC` ([`drive_input`]'s syntax after the
/// name), repeatable, each with `--hinge-angles NAME=LIST|RANGE` \[deg\]; resolved on the mesh
/// by the job.
pub fn hinge_inputs(hinges: &[String], angles: &[String]) -> Result<Vec<HingeInput>> {
    let mut lists: Vec<(&str, Vec<f64>)> = Vec::new();
    for a in angles {
        let (name, list) = a.split_once('=').ok_or_else(|| {
            Error::parameter("--hinge-angles", a, "NAME=LIST|RANGE, e.g. flap=-30:30:10")
        })?;
        let name = name.trim();
        if lists.iter().any(|(n, _)| *n == name) {
            return Err(Error::parameter(
                "--hinge-angles",
                a,
                "one list per hinge (join the angles: NAME=a,b,c)",
            ));
        }
        lists.push((
            name,
            crate::database::parse_angles(&format!("--hinge-angles {name}"), list)?,
        ));
    }
    let mut out = Vec::new();
    for h in hinges {
        let (name, spec) = h.split_once('=').ok_or_else(|| {
            Error::parameter(
                "--hinge",
                h,
                "NAME=MATERIAL[@y>0]:axis=AX,AY,AZ:point=PX,PY,PZ[:sense=-1] (mesh frame)",
            )
        })?;
        let name = name.trim();
        let k = lists.iter().position(|(n, _)| *n == name).ok_or_else(|| {
            Error::parameter(
                "--hinge",
                h,
                &format!("its angles as well: --hinge-angles {name}=LIST|RANGE"),
            )
        })?;
        out.push(HingeInput {
            name: name.to_string(),
            drive: drive_input("--hinge", spec)?,
            angles_deg: lists.remove(k).1,
        });
    }
    if let Some((n, _)) = lists.first() {
        return Err(Error::parameter(
            "--hinge-angles",
            n,
            "a --hinge of that name (angles for a hinge that is not defined)",
        ));
    }
    Ok(out)
}
