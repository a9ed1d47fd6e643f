//! Python keyword arguments → the library's typed jobs (`engine::jobs`): numbers, sequences and
//! NumPy arrays, dicts, [`PyHinge`] objects and enum names as strings; no command line, no
//! parser of flags. Each keyword is taken once; one that no job field takes is an error that
//! lists the keywords there are. Errors are `fmfray.Error` naming the keyword.

use crate::{err, Error, PyMesh};
use engine::database::AngleGrid;
use engine::gsi::SurfaceParams;
use engine::jobs::atmosphere::Atmosphere;
use engine::jobs::setup::{
    DriveInput, FlowInputs, HingeInput, LoadedMesh, MaterialEdit, MeshInput, ReferenceInputs, Side,
    StreamInput,
};
use engine::mesh::LoadOptions;
use glam::DVec3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::Arc;

/// A hinged part as a database dimension: `Hinge("wing", material="array", axis=(0, 1, 0),
/// point=(0, 0, 0), angles=[0, 30, 60], side="y>0", sense=1)` — the panels of `material` (only
/// those whose centroid is on `side` of the origin, when given) turned by `sense · θ` about
/// `axis` through `point` (mesh frame, metres) for each `θ` of `angles` \[deg\]. The database
/// gains the column `NAME_deg`.
#[pyclass(name = "Hinge", module = "fmfray", frozen)]
#[derive(Clone)]
pub struct PyHinge {
    pub(crate) input: HingeInput,
}

#[pymethods]
impl PyHinge {
    #[new]
    #[pyo3(signature = (name, *, material, axis, point, angles, side = None, sense = 1.0))]
    fn new(
        name: String,
        material: String,
        axis: &Bound<'_, PyAny>,
        point: &Bound<'_, PyAny>,
        angles: &Bound<'_, PyAny>,
        side: Option<String>,
        sense: f64,
    ) -> PyResult<Self> {
        Ok(Self {
            input: HingeInput {
                name,
                drive: drive("", material, side.as_deref(), axis, point, sense)?,
                angles_deg: angle_list("angles", angles)?,
            },
        })
    }

    /// The hinge's name (its column is `NAME_deg`).
    #[getter]
    fn name(&self) -> String {
        self.input.name.clone()
    }

    /// The angles \[deg\].
    #[getter]
    fn angles(&self) -> Vec<f64> {
        self.input.angles_deg.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Hinge({:?}, {}, angles={:?})",
            self.input.name, self.input.drive, self.input.angles_deg
        )
    }
}

/// A turning part: `material`'s panels (on `side` of the origin, `"y>0"` …, when given) turned
/// by `sense · θ` about `axis` through `point` (mesh frame, metres); `prefix` names the keyword
/// in errors (`"track[0]."`).
fn drive(
    prefix: &str,
    material: String,
    side: Option<&str>,
    axis: &Bound<'_, PyAny>,
    point: &Bound<'_, PyAny>,
    sense: f64,
) -> PyResult<DriveInput> {
    let side = match side {
        None => None,
        Some(s) => {
            let b = s.as_bytes();
            if b.len() != 3 || !b"xyz".contains(&b[0]) || !b"<>".contains(&b[1]) || b[2] != b'0' {
                return Err(Error::new_err(format!(
                    "invalid {prefix}side = {s:?}: one of x>0, x<0, y>0, y<0, z>0, z<0"
                )));
            }
            Some(Side {
                axis: (b[0] - b'x') as usize,
                positive: b[1] == b'>',
            })
        }
    };
    if sense != 1.0 && sense != -1.0 {
        return Err(Error::new_err(format!(
            "invalid {prefix}sense = {sense}: 1 or -1"
        )));
    }
    Ok(DriveInput {
        material,
        side,
        axis: vec3(&format!("{prefix}axis"), axis)?,
        point: vec3(&format!("{prefix}point"), point)?,
        sense,
    })
}

/// Three finite numbers from a sequence or array.
pub fn vec3(name: &str, v: &Bound<'_, PyAny>) -> PyResult<DVec3> {
    let xs: Vec<f64> = if v.is_instance_of::<PyString>() {
        Vec::new()
    } else {
        v.try_iter()
            .and_then(|it| it.map(|x| x?.extract::<f64>()).collect())
            .unwrap_or_default()
    };
    match xs.as_slice() {
        [x, y, z] if xs.iter().all(|x| x.is_finite()) => Ok(DVec3::new(*x, *y, *z)),
        _ => Err(Error::new_err(format!(
            "invalid {name} = {}: three finite numbers (x, y, z), a tuple or an array",
            v.repr()?
        ))),
    }
}

/// Angles \[deg\]: a number, a sequence or array of numbers, or a `"start:end:step"` range.
pub fn angle_list(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(s) = v.extract::<String>() {
        return engine::database::parse_angles(name, &s).map_err(err);
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(vec![x]);
    }
    let list = v.try_iter().and_then(|it| {
        it.map(|x| x?.extract::<f64>())
            .collect::<PyResult<Vec<f64>>>()
    });
    match list {
        Ok(xs) if !xs.is_empty() => Ok(xs),
        _ => Err(Error::new_err(format!(
            "invalid {name} = {}: angles in degrees, a number, a non-empty sequence or array of numbers, or a 'start:end:step' string",
            v.repr()?
        ))),
    }
}

/// The keyword arguments of one call, taken one by one.
pub struct Kw<'py> {
    dict: Option<Bound<'py, PyDict>>,
    taken: Vec<&'static str>,
    command: &'static str,
}

impl<'py> Kw<'py> {
    /// The keywords of `command`'s call.
    pub fn new(command: &'static str, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        Ok(Self {
            dict: kwargs.map(|d| d.copy()).transpose()?,
            taken: Vec::new(),
            command,
        })
    }

    /// Takes `name` (`None` also when given as `None`).
    pub fn take(&mut self, name: &'static str) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.taken.push(name);
        let Some(d) = &self.dict else {
            return Ok(None);
        };
        let v = d.get_item(name)?;
        if v.is_some() {
            d.del_item(name)?;
        }
        Ok(v.filter(|v| !v.is_none()))
    }

    fn typed<T: for<'a> FromPyObject<'a, 'py>>(
        &mut self,
        name: &'static str,
        what: &str,
    ) -> PyResult<Option<T>> {
        match self.take(name)? {
            None => Ok(None),
            Some(v) => v.extract::<T>().map(Some).map_err(|_| {
                Error::new_err(format!(
                    "invalid {name} = {}: {what}",
                    v.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            }),
        }
    }

    /// A number.
    pub fn f64(&mut self, name: &'static str) -> PyResult<Option<f64>> {
        self.typed(name, "a number")
    }

    /// A number, or `default`.
    pub fn f64_or(&mut self, name: &'static str, default: f64) -> PyResult<f64> {
        Ok(self.f64(name)?.unwrap_or(default))
    }

    /// A whole number from 0 to 2³² − 1.
    pub fn u32(&mut self, name: &'static str) -> PyResult<Option<u32>> {
        self.typed(name, "a whole number from 0 to 4294967295")
    }

    /// A whole number ≥ 0 (a seed).
    pub fn typed_u64(&mut self, name: &'static str) -> PyResult<Option<u64>> {
        self.typed(name, "a whole number ≥ 0")
    }

    /// A whole number ≥ 0.
    pub fn usize(&mut self, name: &'static str) -> PyResult<Option<usize>> {
        self.typed(name, "a whole number ≥ 0")
    }

    /// A string.
    pub fn string(&mut self, name: &'static str) -> PyResult<Option<String>> {
        self.typed(name, "a string")
    }

    /// `True` or `False` (default `False`).
    pub fn flag(&mut self, name: &'static str) -> PyResult<bool> {
        self.flag_or(name, false)
    }

    /// `True` or `False`, or `default`.
    pub fn flag_or(&mut self, name: &'static str, default: bool) -> PyResult<bool> {
        Ok(self
            .typed::<bool>(name, "True or False")?
            .unwrap_or(default))
    }

    /// Two numbers `(lo, hi)`; `what` says what they are.
    pub fn pair(&mut self, name: &'static str, what: &str) -> PyResult<Option<(f64, f64)>> {
        self.typed(name, what)
    }

    /// A parsed enum name (`"cll"`, `"raycast"`), or `default`.
    pub fn parsed<T: std::str::FromStr<Err = engine::error::Error>>(
        &mut self,
        name: &'static str,
        default: T,
    ) -> PyResult<T> {
        match self.string(name)? {
            None => Ok(default),
            Some(s) => s.parse().map_err(err),
        }
    }

    /// Three numbers.
    pub fn vec3(&mut self, name: &'static str) -> PyResult<Option<DVec3>> {
        self.take(name)?.map(|v| vec3(name, &v)).transpose()
    }

    /// Refuses `names` with `why` (options of the command line that a call does not take).
    pub fn refuse(&mut self, names: &[&'static str], why: &str) -> PyResult<()> {
        for n in names {
            if self.take(n)?.is_some() {
                return Err(Error::new_err(format!("{n} is not taken here: {why}")));
            }
        }
        self.taken.retain(|t| !names.contains(t));
        Ok(())
    }

    /// Every keyword taken: one left is not a keyword of this call.
    pub fn finish(self) -> PyResult<()> {
        let Some(d) = self.dict else {
            return Ok(());
        };
        if let Some((k, _)) = d.iter().next() {
            let mut names = self.taken.clone();
            names.sort_unstable();
            names.dedup();
            return Err(Error::new_err(format!(
                "{} takes no keyword {}: it takes {}",
                self.command,
                k.repr()?,
                names.join(", ")
            )));
        }
        Ok(())
    }
}

/// The mesh of a call: a `Mesh` (its load options were given to `Mesh.load`), or a path with
/// the load keywords `scale`, `flip_normals`, `drop_degenerate`, `drop_duplicates`, `lenient`.
pub fn mesh_input(
    mesh: &Bound<'_, PyAny>,
    kw: &mut Kw<'_>,
) -> PyResult<(MeshInput, Option<Arc<LoadedMesh>>)> {
    const LOAD: [&str; 5] = [
        "scale",
        "flip_normals",
        "drop_degenerate",
        "drop_duplicates",
        "lenient",
    ];
    if let Ok(m) = mesh.cast::<PyMesh>() {
        let m = m.get();
        kw.refuse(
            &LOAD,
            "it is a load option: give it to Mesh.load or Mesh.from_arrays, or pass a path",
        )?;
        return Ok((
            MeshInput {
                path: m.path.clone(),
                options: m.loaded.options,
            },
            Some(m.loaded.clone()),
        ));
    }
    let path: PathBuf = mesh.extract().map_err(|_| {
        Error::new_err(format!(
            "invalid mesh = {}: a fmfray.Mesh or a path to a mesh file",
            mesh.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })?;
    let options = load_options(kw)?;
    Ok((MeshInput { path, options }, None))
}

/// The load options: `scale` (file units to metres), `flip_normals`, `drop_degenerate`,
/// `drop_duplicates`, `lenient` (the import checks of `fmfray::mesh::load`).
pub fn load_options(kw: &mut Kw<'_>) -> PyResult<LoadOptions> {
    Ok(LoadOptions {
        scale: kw.f64_or("scale", 1.0)?,
        flip_normals: kw.flag("flip_normals")?,
        drop_degenerate: kw.flag("drop_degenerate")?,
        drop_duplicates: kw.flag("drop_duplicates")?,
        lenient: kw.flag("lenient")?,
    })
}

/// The gas and surfaces: `model`, `gas`, `speed_ratio` or `velocity` (with `molar_mass`),
/// `t_inf` \[K\], `t_wall` \[K\], `accommodation`, `sigma_n`, `sigma_t`, `alpha_n`, `nu`,
/// `phi0` \[deg\], `tr_convention`, and `materials={"NAME": {"accommodation": 0.9, …}}`.
pub fn flow_inputs(kw: &mut Kw<'_>) -> PyResult<FlowInputs> {
    let d = FlowInputs::default();
    let model = kw.parsed("model", d.model)?;
    let gas = kw.parsed("gas", d.gas)?;
    let speed_ratio = kw.f64("speed_ratio")?;
    let velocity = kw.f64("velocity")?;
    let molar_mass = kw.f64("molar_mass")?;
    let stream =
        match (speed_ratio, velocity) {
            (Some(_), Some(_)) => return Err(Error::new_err(
                "speed_ratio and velocity: give one (the speed ratio, or the speed with its gas)",
            )),
            (Some(s), None) => StreamInput::SpeedRatio(s),
            (None, Some(v)) => StreamInput::Velocity {
                speed: v,
                molar_mass,
            },
            (None, None) if molar_mass.is_some() => return Err(Error::new_err(
                "molar_mass is taken with velocity (a speed ratio already holds the gas's mass)",
            )),
            (None, None) => StreamInput::Default,
        };
    let base = SurfaceParams::default();
    let tr_convention = match kw.string("tr_convention")?.as_deref() {
        None | Some("koppenwallner") => engine::gsi::TrConvention::Koppenwallner,
        Some("moe") => engine::gsi::TrConvention::Moe,
        Some(other) => {
            return Err(Error::new_err(format!(
                "invalid tr_convention = {other:?}: koppenwallner or moe"
            )))
        }
    };
    let surface = SurfaceParams {
        wall_temperature: kw.f64_or("t_wall", base.wall_temperature)?,
        accommodation: kw.f64_or("accommodation", base.accommodation)?,
        sigma_n: kw.f64_or("sigma_n", base.sigma_n)?,
        sigma_t: kw.f64_or("sigma_t", base.sigma_t)?,
        alpha_n: kw.f64_or("alpha_n", base.alpha_n)?,
        tr_convention,
        nu: kw.f64_or("nu", base.nu)?,
        phi0: kw.f64_or("phi0", 0.0)?.to_radians(),
    };
    let materials = match kw.take("materials")? {
        None => Vec::new(),
        Some(v) => material_edits(&v)?,
    };
    kw.refuse(
        &["material"],
        "give materials={\"NAME\": {\"accommodation\": 0.9, …}} (a dict per material)",
    )?;
    Ok(FlowInputs {
        model,
        gas,
        stream,
        t_inf: kw.f64_or("t_inf", d.t_inf)?,
        surface,
        materials,
    })
}

/// One material's keyed numbers, in the dict's order.
type Keyed = (String, Vec<(String, f64)>);

/// `{"NAME": {"key": number, …}, …}` as `(name, [(key, value)])` in the dict's order;
/// `example` shows the form in errors.
fn per_material(v: &Bound<'_, PyAny>, example: &str) -> PyResult<Vec<Keyed>> {
    let d = v
        .cast::<PyDict>()
        .map_err(|_| Error::new_err(format!("invalid materials: a dict {example}")))?;
    let mut out = Vec::new();
    for (name, props) in d.iter() {
        let material: String = name.extract()?;
        let props = props.cast::<PyDict>().map_err(|_| {
            Error::new_err(format!("invalid materials[{material:?}]: a dict {example}"))
        })?;
        let mut values = Vec::new();
        for (k, x) in props.iter() {
            let key: String = k.extract()?;
            let x: f64 = x.extract().map_err(|_| {
                Error::new_err(format!(
                    "invalid materials[{material:?}][{key:?}]: a number"
                ))
            })?;
            values.push((key, x));
        }
        out.push((material, values));
    }
    Ok(out)
}

/// `{"NAME": {"accommodation": 0.9, "t_wall": 350, "phi0": 5 (deg), …}}`.
fn material_edits(v: &Bound<'_, PyAny>) -> PyResult<Vec<MaterialEdit>> {
    let mut out = Vec::new();
    for (material, values) in per_material(v, "{\"NAME\": {\"accommodation\": 0.9, …}}")? {
        let mut e = MaterialEdit {
            material: material.clone(),
            ..Default::default()
        };
        for (key, x) in values {
            let slot = match key.as_str() {
                "accommodation" => &mut e.accommodation,
                "sigma_n" => &mut e.sigma_n,
                "sigma_t" => &mut e.sigma_t,
                "alpha_n" => &mut e.alpha_n,
                "t_wall" => &mut e.t_wall,
                "nu" => &mut e.nu,
                "phi0" => {
                    e.phi0 = Some(x.to_radians());
                    continue;
                }
                other => {
                    return Err(Error::new_err(format!(
                        "invalid materials[{material:?}]: keys accommodation, sigma_n, sigma_t, alpha_n, t_wall, nu, phi0 (not {other:?})"
                    )))
                }
            };
            *slot = Some(x);
        }
        out.push(e);
    }
    Ok(out)
}

/// `aref` \[m²\], `lref` \[m\], `ref_point` (x, y, z) \[m\], mesh frame.
pub fn reference_inputs(kw: &mut Kw<'_>) -> PyResult<ReferenceInputs> {
    Ok(ReferenceInputs {
        area: kw.f64("aref")?,
        length: kw.f64("lref")?,
        point: kw.vec3("ref_point")?,
    })
}

/// Altitudes \[km\]: a number, a non-empty sequence or array of numbers, or `"start:end:step"`.
pub fn altitudes(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    numbers(name, v, "km")
}

/// The atmosphere: `altitude_km` (a number, a sequence/array or `"start:end:step"`: several
/// are a database dimension), `activity`, `date`, `lat`, `lon` \[deg\], `f107`, `f107a`, `ap`,
/// `inclination`, `arg_latitude` \[deg\]; with `gas`: `species`, `accommodation_model`,
/// `surface_mass` \[g/mol\], `ks` (how a database takes the gas and its accommodation).
pub fn atmosphere(kw: &mut Kw<'_>, gas: bool) -> PyResult<Atmosphere> {
    let d = Atmosphere::default();
    let altitudes_km = match kw.take("altitude_km")? {
        None => Vec::new(),
        Some(v) => altitudes("altitude_km", &v)?,
    };
    let mut a = Atmosphere {
        altitudes_km,
        date: kw.string("date")?,
        lat: kw.f64_or("lat", d.lat)?,
        lon: kw.f64_or("lon", d.lon)?,
        activity: kw
            .string("activity")?
            .map(|s| s.parse())
            .transpose()
            .map_err(err)?,
        f107: kw.f64("f107")?,
        f107a: kw.f64("f107a")?,
        ap: kw.f64("ap")?,
        inclination: kw.f64("inclination")?,
        arg_latitude: kw.f64_or("arg_latitude", d.arg_latitude)?,
        ..d
    };
    if gas {
        a.species = kw.parsed("species", a.species)?;
        a.accommodation_model = kw.parsed("accommodation_model", a.accommodation_model)?;
        a.surface_mass = kw.f64_or("surface_mass", a.surface_mass)?;
        a.ks = kw.f64_or("ks", a.ks)?;
    }
    Ok(a)
}

/// `hinges=[Hinge(…), …]`.
pub fn hinges(kw: &mut Kw<'_>) -> PyResult<Vec<HingeInput>> {
    kw.refuse(
        &["hinge", "hinge_angles"],
        "give hinges=[fmfray.Hinge(\"wing\", material=…, axis=…, point=…, angles=…)]",
    )?;
    let Some(v) = kw.take("hinges")? else {
        return Ok(Vec::new());
    };
    let items: Vec<Bound<'_, PyAny>> = v
        .try_iter()
        .and_then(|it| it.collect::<PyResult<Vec<_>>>())
        .map_err(|_| Error::new_err("invalid hinges: a list of fmfray.Hinge"))?;
    items
        .iter()
        .map(|h| {
            h.cast::<PyHinge>()
                .map(|h| h.get().input.clone())
                .map_err(|_| Error::new_err("invalid hinges: a list of fmfray.Hinge"))
        })
        .collect()
}

/// `shard`: `"K/N"` or `(K, N)`.
pub fn shard(kw: &mut Kw<'_>) -> PyResult<Option<engine::jobs::grid::Shard>> {
    let Some(v) = kw.take("shard")? else {
        return Ok(None);
    };
    if let Ok(s) = v.extract::<String>() {
        return s.parse().map(Some).map_err(err);
    }
    let (k, n): (usize, usize) = v
        .extract()
        .map_err(|_| Error::new_err("invalid shard: \"K/N\" or (K, N), 1 ≤ K ≤ N"))?;
    Ok(Some(engine::jobs::grid::Shard { k, n }))
}

/// The α/β grid of a call \[deg\] (`names` for its errors; defaults: α `default_alpha`, β 0).
pub fn grid(
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    names: (&str, &str),
    default_alpha: Vec<f64>,
) -> PyResult<AngleGrid> {
    let a = alpha.map(|a| angle_list(names.0, a)).transpose()?;
    let b = beta.map(|b| angle_list(names.1, b)).transpose()?;
    AngleGrid::new(a.unwrap_or(default_alpha), b.unwrap_or(vec![0.0]))
        .map_err(|e| err(e.renamed(|name| name.replace("alpha", names.0).replace("beta", names.1))))
}

/// `materials={"NAME": {"specular": 0.05, "diffuse": 0.15}}` of `srp`.
pub fn optical_edits(kw: &mut Kw<'_>) -> PyResult<Vec<engine::jobs::srp::OpticalEdit>> {
    kw.refuse(
        &["material"],
        "give materials={\"NAME\": {\"specular\": …, \"diffuse\": …}} (a dict per material)",
    )?;
    let Some(v) = kw.take("materials")? else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (material, values) in per_material(&v, "{\"NAME\": {\"specular\": …, \"diffuse\": …}}")?
    {
        let mut e = engine::jobs::srp::OpticalEdit {
            material: material.clone(),
            ..Default::default()
        };
        for (key, x) in values {
            match key.as_str() {
                "specular" => e.specular = Some(x),
                "diffuse" => e.diffuse = Some(x),
                other => {
                    return Err(Error::new_err(format!(
                        "invalid materials[{material:?}]: keys specular and diffuse (not {other:?})"
                    )))
                }
            }
        }
        out.push(e);
    }
    Ok(out)
}

/// Turning parts, `name=[{"material": "array", "axis": (0, 1, 0), "point": (0, 0, 0),
/// "side": "y>0", "sense": -1}, …]` (`side` and `sense` optional): the arrays of `dumping`, the
/// tracking arrays of `orbit`.
pub fn drives(kw: &mut Kw<'_>, name: &'static str) -> PyResult<Vec<DriveInput>> {
    let Some(v) = kw.take(name)? else {
        return Ok(Vec::new());
    };
    let bad = || {
        Error::new_err(format!(
            "invalid {name}: a list of dicts {{\"material\": …, \"axis\": (x, y, z), \"point\": (x, y, z)[, \"side\": \"y>0\", \"sense\": -1]}}"
        ))
    };
    let items: Vec<Bound<'_, PyAny>> = v
        .try_iter()
        .and_then(|it| it.collect::<PyResult<Vec<_>>>())
        .map_err(|_| bad())?;
    let mut out = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        let d = item.cast::<PyDict>().map_err(|_| bad())?;
        let prefix = format!("{name}[{k}].");
        for key in d.keys() {
            let key: String = key.extract()?;
            if !["material", "axis", "point", "side", "sense"].contains(&key.as_str()) {
                return Err(Error::new_err(format!(
                    "invalid {prefix}{key}: the keys are material, axis, point, side, sense"
                )));
            }
        }
        let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
            d.get_item(key)?
                .ok_or_else(|| Error::new_err(format!("{prefix}{key} is missing")))
        };
        let material: String = get("material")?
            .extract()
            .map_err(|_| Error::new_err(format!("invalid {prefix}material: a material name")))?;
        let side: Option<String> = match d.get_item("side")? {
            Some(x) if !x.is_none() => Some(x.extract()?),
            _ => None,
        };
        let sense: f64 = match d.get_item("sense")? {
            Some(x) if !x.is_none() => x.extract()?,
            _ => 1.0,
        };
        out.push(drive(
            &prefix,
            material,
            side.as_deref(),
            &get("axis")?,
            &get("point")?,
            sense,
        )?);
    }
    Ok(out)
}

/// Numbers: a number, a non-empty sequence or array, or `"start:end:step"` (`unit` for errors).
pub fn numbers(name: &str, v: &Bound<'_, PyAny>, unit: &str) -> PyResult<Vec<f64>> {
    if let Ok(s) = v.extract::<String>() {
        return engine::database::parse_range(name, &s).map_err(err);
    }
    if let Ok(h) = v.extract::<f64>() {
        return Ok(vec![h]);
    }
    v.try_iter()
        .and_then(|it| it.map(|x| x?.extract::<f64>()).collect::<PyResult<Vec<f64>>>())
        .ok()
        .filter(|hs| !hs.is_empty())
        .ok_or_else(|| {
            Error::new_err(format!(
                "invalid {name} = {}: a number, a non-empty sequence or array of numbers, or 'start:end:step' [{unit}]",
                v.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })
}

/// A keyword that must be given.
pub fn required<T>(name: &str, v: Option<T>, what: &str) -> PyResult<T> {
    v.ok_or_else(|| Error::new_err(format!("{name} is required: {what}")))
}

/// The body of the attitude jobs: the mesh, the flow and atmosphere keywords, `cog` (x, y, z)
/// \[m, mesh frame\] (required), `aref`, `lref`, `shadow`, `backend`.
pub fn body_spec(
    mesh: &Bound<'_, PyAny>,
    kw: &mut Kw<'_>,
) -> PyResult<(engine::jobs::body::BodySpec, Option<Arc<LoadedMesh>>)> {
    kw.refuse(
        &["ref_point"],
        "the attitude jobs take moments about the centre of mass: give cog=(x, y, z)",
    )?;
    let (mesh, loaded) = mesh_input(mesh, kw)?;
    let spec = engine::jobs::body::BodySpec {
        mesh,
        flow: flow_inputs(kw)?,
        atmosphere: atmosphere(kw, true)?,
        cog: required(
            "cog",
            kw.vec3("cog")?,
            "the centre of mass (x, y, z) in metres, mesh frame",
        )?,
        aref: kw.f64("aref")?,
        lref: kw.f64("lref")?,
        shadow: kw.parsed("shadow", engine::shadow::ShadowKind::None)?,
        backend: kw.parsed("backend", engine::jobs::backend::BackendChoice::Auto)?,
    };
    Ok((spec, loaded))
}

/// The linearised response's keywords: `initial_deg` (θ, φ, ψ) \[deg\], `initial_rates`
/// \[deg per orbit\], `orbits`, `samples_per_orbit`, `q_orbit` (`"constant"`,
/// `"day-night:R"`, `"atmosphere"`).
pub fn response_settings(kw: &mut Kw<'_>) -> PyResult<engine::jobs::stability::ResponseSettings> {
    let d = engine::jobs::stability::ResponseSettings::default();
    Ok(engine::jobs::stability::ResponseSettings {
        initial_deg: kw
            .vec3("initial_deg")?
            .map_or(d.initial_deg, |v| v.to_array()),
        initial_rates: kw
            .vec3("initial_rates")?
            .map_or(d.initial_rates, |v| v.to_array()),
        orbits: kw.f64_or("orbits", d.orbits)?,
        samples_per_orbit: kw
            .usize("samples_per_orbit")?
            .unwrap_or(d.samples_per_orbit),
        q_orbit: kw.parsed("q_orbit", d.q_orbit)?,
    })
}
