//! Jobs from named, typed values — Python's keyword arguments and a case file's keys, one
//! vocabulary and one builder per command, so that `fmfray.sweep(m, t_inf=900)` and a case's
//! `t_inf = 900` give the same job, checked the same way.
//!
//! A [`Keys`] holds the values of one call (or one case section) as [`Value`]s: booleans,
//! integers, floats, strings, lists and tables — what TOML and Python both have. The builders
//! ([`sweep`], [`tpmc`], …) take each key once, by the job field's name (`t_inf`, `ref_point`,
//! `materials`); [`Keys::finish`] refuses one that no field took, listing those there are.
//! Errors name the key and say what it takes.
//!
//! Units as the jobs': angles in degrees (`alpha`, `phi0`, `inclination`), lengths in metres,
//! altitudes in km, temperatures in K; points and axes `[x, y, z]` in the mesh frame.

use super::atmosphere::Atmosphere;
use super::body::BodySpec;
use super::setup::{
    DriveInput, FlowInputs, HingeInput, MaterialEdit, MeshInput, ReferenceInputs, Side, StreamInput,
};
use crate::database::AngleGrid;
use crate::error::{Error, Result};
use crate::gsi::SurfaceParams;
use crate::mesh::LoadOptions;
use glam::DVec3;
use std::path::PathBuf;

/// A value of a key: what TOML and Python share.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `true` / `True`.
    Bool(bool),
    /// A whole number.
    Int(i64),
    /// A number.
    Float(f64),
    /// A string.
    Str(String),
    /// A sequence (a TOML array, a Python list, tuple or NumPy array).
    List(Vec<Value>),
    /// Named values in order (a TOML table, a Python dict).
    Table(Vec<(String, Value)>),
}

impl Value {
    /// The number, when it is one (an integer is one).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Float(x) => Some(*x),
            Value::Int(i) => Some(*i as f64),
            _ => None,
        }
    }

    /// The string, when it is one.
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Value::Str(s) => Some(s),
            _ => None,
        }
    }

    /// The numbers of a list of numbers.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        match self {
            Value::List(items) => items.iter().map(Value::as_f64).collect(),
            _ => None,
        }
    }

    /// From a TOML value (a date-time becomes its text).
    pub fn from_toml(v: &toml::Value) -> Self {
        match v {
            toml::Value::Boolean(b) => Value::Bool(*b),
            toml::Value::Integer(i) => Value::Int(*i),
            toml::Value::Float(f) => Value::Float(*f),
            toml::Value::String(s) => Value::Str(s.clone()),
            toml::Value::Datetime(d) => Value::Str(d.to_string()),
            toml::Value::Array(a) => Value::List(a.iter().map(Value::from_toml).collect()),
            toml::Value::Table(t) => Value::Table(
                t.iter()
                    .map(|(k, v)| (k.clone(), Value::from_toml(v)))
                    .collect(),
            ),
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{x}"),
            Value::Str(s) => write!(f, "{s:?}"),
            Value::List(items) => {
                write!(f, "[")?;
                for (k, x) in items.iter().enumerate() {
                    write!(f, "{}{x}", if k > 0 { ", " } else { "" })?;
                }
                write!(f, "]")
            }
            // As a TOML inline table.
            Value::Table(items) => {
                write!(f, "{{ ")?;
                for (k, (name, x)) in items.iter().enumerate() {
                    write!(f, "{}{name} = {x}", if k > 0 { ", " } else { "" })?;
                }
                write!(f, " }}")
            }
        }
    }
}

struct Entry {
    name: String,
    value: Value,
    /// The value as its caller wrote it (Python's `repr`), for errors.
    shown: String,
    /// Offered to every section of a case (a top-level key): one a section does not take is
    /// left, not refused.
    shared: bool,
}

/// The values of one call or one case section, taken one by one by a job's builder.
pub struct Keys {
    entries: Vec<Entry>,
    taken: Vec<&'static str>,
    command: String,
    noun: &'static str,
}

impl Keys {
    /// No values yet, for `command` (named in errors: `sweep`, `[sweep]`), whose values are
    /// called `noun`s (`keyword`, `key`).
    pub fn new(command: impl Into<String>, noun: &'static str) -> Self {
        Self {
            entries: Vec::new(),
            taken: Vec::new(),
            command: command.into(),
            noun,
        }
    }

    /// Adds `name = value`, shown in errors as `shown` (its [`Display`](std::fmt::Display) when
    /// `None`); a later value of the same name replaces it. `shared`: see [`Keys::finish`].
    pub fn insert(&mut self, name: &str, value: Value, shown: Option<String>, shared: bool) {
        self.entries.retain(|e| e.name != name);
        let shown = shown.unwrap_or_else(|| value.to_string());
        self.entries.push(Entry {
            name: name.to_string(),
            value,
            shown,
            shared,
        });
    }

    /// The names the builder took (whether given or not).
    pub fn taken(&self) -> &[&'static str] {
        &self.taken
    }

    /// Takes `name`: its value and how it was shown, if given.
    pub fn take_shown(&mut self, name: &'static str) -> Option<(Value, String)> {
        self.taken.push(name);
        let i = self.entries.iter().position(|e| e.name == name)?;
        let e = self.entries.remove(i);
        Some((e.value, e.shown))
    }

    /// Takes `name`'s value, if given.
    pub fn take(&mut self, name: &'static str) -> Option<Value> {
        self.take_shown(name).map(|v| v.0)
    }

    fn typed<T>(
        &mut self,
        name: &'static str,
        what: &str,
        get: impl Fn(&Value) -> Option<T>,
    ) -> Result<Option<T>> {
        match self.take_shown(name) {
            None => Ok(None),
            Some((v, shown)) => get(&v)
                .map(Some)
                .ok_or_else(|| Error::parameter(name, shown, what)),
        }
    }

    /// A number.
    pub fn f64(&mut self, name: &'static str) -> Result<Option<f64>> {
        self.typed(name, "a number", Value::as_f64)
    }

    /// A number, or `default`.
    pub fn f64_or(&mut self, name: &'static str, default: f64) -> Result<f64> {
        Ok(self.f64(name)?.unwrap_or(default))
    }

    fn whole<T: TryFrom<i64>>(&mut self, name: &'static str, what: &str) -> Result<Option<T>> {
        self.typed(name, what, |v| match v {
            Value::Int(i) => T::try_from(*i).ok(),
            _ => None,
        })
    }

    /// A whole number from 0 to 2³² − 1.
    pub fn u32(&mut self, name: &'static str) -> Result<Option<u32>> {
        self.whole(name, "a whole number from 0 to 4294967295")
    }

    /// A whole number ≥ 0 (a seed).
    pub fn u64(&mut self, name: &'static str) -> Result<Option<u64>> {
        self.whole(name, "a whole number ≥ 0")
    }

    /// A whole number ≥ 0.
    pub fn usize(&mut self, name: &'static str) -> Result<Option<usize>> {
        self.whole(name, "a whole number ≥ 0")
    }

    /// A string.
    pub fn string(&mut self, name: &'static str) -> Result<Option<String>> {
        self.typed(name, "a string", |v| v.as_str().map(str::to_string))
    }

    /// A boolean (default false).
    pub fn flag(&mut self, name: &'static str) -> Result<bool> {
        self.flag_or(name, false)
    }

    /// A boolean, or `default`.
    pub fn flag_or(&mut self, name: &'static str, default: bool) -> Result<bool> {
        Ok(self
            .typed(name, "true or false", |v| match v {
                Value::Bool(b) => Some(*b),
                _ => None,
            })?
            .unwrap_or(default))
    }

    /// Two numbers `(lo, hi)`; `what` says what they are.
    pub fn pair(&mut self, name: &'static str, what: &str) -> Result<Option<(f64, f64)>> {
        self.typed(name, what, |v| match v.numbers().as_deref() {
            Some([a, b]) => Some((*a, *b)),
            _ => None,
        })
    }

    /// An enum by name (`"cll"`, `"raycast"`), or `default`.
    pub fn parsed<T: std::str::FromStr<Err = Error>>(
        &mut self,
        name: &'static str,
        default: T,
    ) -> Result<T> {
        match self.string(name)? {
            None => Ok(default),
            Some(s) => s.parse(),
        }
    }

    /// Three finite numbers `[x, y, z]`.
    pub fn vec3(&mut self, name: &'static str) -> Result<Option<DVec3>> {
        self.typed(name, "three finite numbers [x, y, z]", vec3)
    }

    /// Refuses `names` with `why` (options of another front end that this one does not take).
    pub fn refuse(&mut self, names: &[&'static str], why: &str) -> Result<()> {
        for n in names {
            // A shared value is offered, not given: a section that does not take it leaves it.
            if self.entries.iter().any(|e| e.name == *n && !e.shared) {
                return Err(Error::Input(format!("{n} is not taken here: {why}")));
            }
        }
        Ok(())
    }

    /// Every value taken, but for shared ones: one left is not a `noun` of this command.
    pub fn finish(self) -> Result<()> {
        if let Some(e) = self.entries.iter().find(|e| !e.shared) {
            let mut names = self.taken.clone();
            names.sort_unstable();
            names.dedup();
            return Err(Error::Input(format!(
                "{} takes no {} '{}': it takes {}",
                self.command,
                self.noun,
                e.name,
                names.join(", ")
            )));
        }
        Ok(())
    }
}

/// Three finite numbers.
fn vec3(v: &Value) -> Option<DVec3> {
    match v.numbers().as_deref() {
        Some([x, y, z]) if [x, y, z].iter().all(|x| x.is_finite()) => Some(DVec3::new(*x, *y, *z)),
        _ => None,
    }
}

/// Numbers: a number, a non-empty list, or a `"start:end:step"` (or `"a,b,c"`) string; `unit`
/// for errors.
pub fn numbers(name: &str, v: &Value, shown: &str, unit: &str) -> Result<Vec<f64>> {
    list_of(
        name,
        v,
        shown,
        crate::database::parse_range,
        &format!("a number, a non-empty list of numbers, or 'start:end:step' [{unit}]"),
    )
}

/// Angles \[deg\]: a number, a non-empty list, or a `"start:end:step"` string.
pub fn angles(name: &str, v: &Value, shown: &str) -> Result<Vec<f64>> {
    list_of(
        name,
        v,
        shown,
        crate::database::parse_angles,
        "angles in degrees, a number, a non-empty list of numbers, or a 'start:end:step' string",
    )
}

/// A number, a non-empty list of numbers, or a string read by `parse`; `what` for errors.
fn list_of(
    name: &str,
    v: &Value,
    shown: &str,
    parse: fn(&str, &str) -> Result<Vec<f64>>,
    what: &str,
) -> Result<Vec<f64>> {
    if let Value::Str(s) = v {
        return parse(name, s);
    }
    if let Some(x) = v.as_f64() {
        return Ok(vec![x]);
    }
    v.numbers()
        .filter(|xs| !xs.is_empty())
        .ok_or_else(|| Error::parameter(name, shown, what))
}

/// The table of a value, or an error naming `name` with `example`.
fn table<'v>(name: &str, v: &'v Value, example: &str) -> Result<&'v [(String, Value)]> {
    match v {
        Value::Table(t) => Ok(t),
        _ => Err(Error::Input(format!("invalid {name}: a table {example}"))),
    }
}

/// The load options: `scale` (file units to metres), `flip_normals`, `drop_degenerate`,
/// `drop_duplicates`, `lenient` (the import checks of `fmfray::mesh::load`).
pub const LOAD_KEYS: [&str; 5] = [
    "scale",
    "flip_normals",
    "drop_degenerate",
    "drop_duplicates",
    "lenient",
];

/// [`LOAD_KEYS`] as load options.
pub fn load_options(k: &mut Keys) -> Result<LoadOptions> {
    Ok(LoadOptions {
        scale: k.f64_or("scale", 1.0)?,
        flip_normals: k.flag("flip_normals")?,
        drop_degenerate: k.flag("drop_degenerate")?,
        drop_duplicates: k.flag("drop_duplicates")?,
        lenient: k.flag("lenient")?,
    })
}

/// The mesh at `path` with the load options.
pub fn mesh(path: PathBuf, k: &mut Keys) -> Result<MeshInput> {
    Ok(MeshInput {
        path,
        options: load_options(k)?,
    })
}

/// The gas and surfaces: `model`, `gas`, `speed_ratio` or `velocity` (with `molar_mass`),
/// `t_inf` \[K\], `t_wall` \[K\], `accommodation`, `sigma_n`, `sigma_t`, `alpha_n`, `nu`,
/// `phi0` \[deg\], `tr_convention`, and `materials` (a table per material: `accommodation`,
/// `sigma_n`, `sigma_t`, `alpha_n`, `t_wall`, `nu`, `phi0`).
pub fn flow_inputs(k: &mut Keys) -> Result<FlowInputs> {
    let d = FlowInputs::default();
    let model = k.parsed("model", d.model)?;
    let gas = k.parsed("gas", d.gas)?;
    let speed_ratio = k.f64("speed_ratio")?;
    let velocity = k.f64("velocity")?;
    let molar_mass = k.f64("molar_mass")?;
    let stream =
        match (speed_ratio, velocity) {
            (Some(_), Some(_)) => return Err(Error::Input(
                "speed_ratio and velocity: give one (the speed ratio, or the speed with its gas)"
                    .into(),
            )),
            (Some(s), None) => StreamInput::SpeedRatio(s),
            (None, Some(v)) => StreamInput::Velocity {
                speed: v,
                molar_mass,
            },
            (None, None) if molar_mass.is_some() => return Err(Error::Input(
                "molar_mass is taken with velocity (a speed ratio already holds the gas's mass)"
                    .into(),
            )),
            (None, None) => StreamInput::Default,
        };
    let base = SurfaceParams::default();
    let tr_convention = match k.string("tr_convention")?.as_deref() {
        None | Some("koppenwallner") => crate::gsi::TrConvention::Koppenwallner,
        Some("moe") => crate::gsi::TrConvention::Moe,
        Some(other) => {
            return Err(Error::parameter(
                "tr_convention",
                format!("{other:?}"),
                "koppenwallner or moe",
            ))
        }
    };
    let surface = SurfaceParams {
        wall_temperature: k.f64_or("t_wall", base.wall_temperature)?,
        accommodation: k.f64_or("accommodation", base.accommodation)?,
        sigma_n: k.f64_or("sigma_n", base.sigma_n)?,
        sigma_t: k.f64_or("sigma_t", base.sigma_t)?,
        alpha_n: k.f64_or("alpha_n", base.alpha_n)?,
        tr_convention,
        nu: k.f64_or("nu", base.nu)?,
        phi0: k.f64_or("phi0", 0.0)?.to_radians(),
    };
    k.refuse(
        &["material"],
        "give materials={NAME: {accommodation: 0.9, …}}, a table per material",
    )?;
    let materials = match k.take("materials") {
        None => Vec::new(),
        Some(v) => material_edits(&v)?,
    };
    Ok(FlowInputs {
        model,
        gas,
        stream,
        t_inf: k.f64_or("t_inf", d.t_inf)?,
        surface,
        materials,
    })
}

/// One material's keyed numbers, in the table's order.
type Keyed = (String, Vec<(String, f64)>);

/// `{NAME = {key = number, …}, …}` as `(name, [(key, value)])`; `example` shows the form.
fn per_material(v: &Value, example: &str) -> Result<Vec<Keyed>> {
    let mut out = Vec::new();
    for (material, props) in table("materials", v, example)? {
        let props = table(&format!("materials[{material:?}]"), props, example)?;
        let mut values = Vec::new();
        for (key, x) in props {
            let x = x.as_f64().ok_or_else(|| {
                Error::Input(format!(
                    "invalid materials[{material:?}][{key:?}]: a number"
                ))
            })?;
            values.push((key.clone(), x));
        }
        out.push((material.clone(), values));
    }
    Ok(out)
}

/// `{NAME = {accommodation = 0.9, t_wall = 350, phi0 = 5 (deg), …}}`.
fn material_edits(v: &Value) -> Result<Vec<MaterialEdit>> {
    let mut out = Vec::new();
    for (material, values) in per_material(v, "{NAME = {accommodation = 0.9, …}}")? {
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
                    return Err(Error::Input(format!(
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

/// `aref` \[m²\], `lref` \[m\], `ref_point` `[x, y, z]` \[m\], mesh frame.
pub fn reference_inputs(k: &mut Keys) -> Result<ReferenceInputs> {
    Ok(ReferenceInputs {
        area: k.f64("aref")?,
        length: k.f64("lref")?,
        point: k.vec3("ref_point")?,
    })
}

/// The atmosphere: `altitude_km` (a number, a list or `"start:end:step"`: several are a
/// database dimension), `activity`, `date`, `lat`, `lon` \[deg\], `f107`, `f107a`, `ap`,
/// `inclination`, `arg_latitude` \[deg\]; with `gas`: `species`, `accommodation_model`,
/// `surface_mass` \[g/mol\], `ks` (how a database takes the gas and its accommodation).
pub fn atmosphere(k: &mut Keys, gas: bool) -> Result<Atmosphere> {
    let d = Atmosphere::default();
    let altitudes_km = match k.take_shown("altitude_km") {
        None => Vec::new(),
        Some((v, shown)) => numbers("altitude_km", &v, &shown, "km")?,
    };
    let mut a = Atmosphere {
        altitudes_km,
        date: k.string("date")?,
        lat: k.f64_or("lat", d.lat)?,
        lon: k.f64_or("lon", d.lon)?,
        activity: k.string("activity")?.map(|s| s.parse()).transpose()?,
        f107: k.f64("f107")?,
        f107a: k.f64("f107a")?,
        ap: k.f64("ap")?,
        inclination: k.f64("inclination")?,
        arg_latitude: k.f64_or("arg_latitude", d.arg_latitude)?,
        ..d
    };
    if gas {
        a.species = k.parsed("species", a.species)?;
        a.accommodation_model = k.parsed("accommodation_model", a.accommodation_model)?;
        a.surface_mass = k.f64_or("surface_mass", a.surface_mass)?;
        a.ks = k.f64_or("ks", a.ks)?;
    }
    Ok(a)
}

/// A side of the origin: `"y>0"` … (`prefix` names the key in errors).
fn side(prefix: &str, s: &str) -> Result<Side> {
    let b = s.as_bytes();
    if b.len() != 3 || !b"xyz".contains(&b[0]) || !b"<>".contains(&b[1]) || b[2] != b'0' {
        return Err(Error::parameter(
            &format!("{prefix}side"),
            format!("{s:?}"),
            "one of x>0, x<0, y>0, y<0, z>0, z<0",
        ));
    }
    Ok(Side {
        axis: (b[0] - b'x') as usize,
        positive: b[1] == b'>',
    })
}

/// A turning part from a table `{material, axis = [x, y, z], point = [x, y, z], side = "y>0",
/// sense = -1}` (`side` and `sense` optional; mesh frame, metres); `prefix` names it in errors
/// (`track[0].`); `extra` are the other keys the table may hold (a hinge's `name`, `angles`).
fn drive(prefix: &str, t: &[(String, Value)], extra: &[&str]) -> Result<DriveInput> {
    const KEYS: [&str; 5] = ["material", "axis", "point", "side", "sense"];
    for (key, _) in t {
        if !KEYS.contains(&key.as_str()) && !extra.contains(&key.as_str()) {
            let all: Vec<&str> = extra.iter().chain(KEYS.iter()).copied().collect();
            return Err(Error::Input(format!(
                "invalid {prefix}{key}: the keys are {}",
                all.join(", ")
            )));
        }
    }
    let get = |key: &str| t.iter().find(|(k, _)| k == key).map(|(_, v)| v);
    let need =
        |key: &str| get(key).ok_or_else(|| Error::Input(format!("{prefix}{key} is missing")));
    let material = need("material")?
        .as_str()
        .ok_or_else(|| Error::Input(format!("invalid {prefix}material: a material name")))?
        .to_string();
    let side = match get("side") {
        None => None,
        Some(v) => Some(side(
            prefix,
            v.as_str()
                .ok_or_else(|| Error::Input(format!("invalid {prefix}side: \"y>0\" …")))?,
        )?),
    };
    let sense = match get("sense") {
        None => 1.0,
        Some(v) => v.as_f64().unwrap_or(f64::NAN),
    };
    if sense != 1.0 && sense != -1.0 {
        return Err(Error::parameter(
            &format!("{prefix}sense"),
            get("sense").map_or(String::new(), |v| v.to_string()),
            "1 or -1",
        ));
    }
    let point = |key: &str| -> Result<DVec3> {
        let v = need(key)?;
        vec3(v).ok_or_else(|| {
            Error::parameter(
                &format!("{prefix}{key}"),
                v,
                "three finite numbers [x, y, z]",
            )
        })
    };
    Ok(DriveInput {
        material,
        side,
        axis: point("axis")?,
        point: point("point")?,
        sense,
    })
}

/// A hinged part from a table `{name, material, axis, point, angles, side, sense}` (see
/// [`drive`]; `angles` \[deg\] as [`angles`]).
pub fn hinge(prefix: &str, v: &Value) -> Result<HingeInput> {
    let t = table(
        prefix.trim_end_matches('.'),
        v,
        "{name, material, axis = [x, y, z], point = [x, y, z], angles[, side, sense]}",
    )?;
    let get = |key: &str| t.iter().find(|(k, _)| k == key).map(|(_, v)| v);
    let name = get("name")
        .and_then(Value::as_str)
        .ok_or_else(|| Error::Input(format!("{prefix}name is missing (a name for its column)")))?
        .to_string();
    let a = get("angles").ok_or_else(|| Error::Input(format!("{prefix}angles is missing")))?;
    Ok(HingeInput {
        name,
        drive: drive(prefix, t, &["name", "angles"])?,
        angles_deg: angles(&format!("{prefix}angles"), a, &a.to_string())?,
    })
}

/// `hinges`: a list of hinge tables ([`hinge`]).
pub fn hinges(k: &mut Keys) -> Result<Vec<HingeInput>> {
    k.refuse(
        &["hinge", "hinge_angles"],
        "give hinges=[…], a list of fmfray.Hinge or of tables {name, material, axis, point, angles[, side, sense]}",
    )?;
    let Some(v) = k.take("hinges") else {
        return Ok(Vec::new());
    };
    let Value::List(items) = v else {
        return Err(Error::Input(
            "invalid hinges: a list of {name, material, axis, point, angles[, side, sense]}".into(),
        ));
    };
    items
        .iter()
        .enumerate()
        .map(|(i, h)| hinge(&format!("hinges[{i}]."), h))
        .collect()
}

/// Turning parts, `name = [{material, axis, point[, side, sense]}, …]` ([`drive`]): the
/// arrays of `dumping`, the tracking arrays of `orbit`.
pub fn drives(k: &mut Keys, name: &'static str) -> Result<Vec<DriveInput>> {
    let Some(v) = k.take(name) else {
        return Ok(Vec::new());
    };
    let bad = || {
        Error::Input(format!(
            "invalid {name}: a list of tables {{material, axis = [x, y, z], point = [x, y, z][, side = \"y>0\", sense = -1]}}"
        ))
    };
    let Value::List(items) = v else {
        return Err(bad());
    };
    items
        .iter()
        .enumerate()
        .map(|(i, item)| match item {
            Value::Table(t) => drive(&format!("{name}[{i}]."), t, &[]),
            _ => Err(bad()),
        })
        .collect()
}

/// `shard`: `"K/N"` or `[K, N]`.
pub fn shard(k: &mut Keys) -> Result<Option<super::grid::Shard>> {
    match k.take("shard") {
        None => Ok(None),
        Some(Value::Str(s)) => s.parse().map(Some),
        Some(v) => match v.numbers().as_deref() {
            Some([a, b]) if a.fract() == 0.0 && b.fract() == 0.0 && *a >= 0.0 && *b >= 0.0 => {
                Ok(Some(super::grid::Shard {
                    k: *a as usize,
                    n: *b as usize,
                }))
            }
            _ => Err(Error::Input(
                "invalid shard: \"K/N\" or [K, N], 1 ≤ K ≤ N".into(),
            )),
        },
    }
}

/// The α/β grid \[deg\] from `names` (`alpha`, `beta` or `sun_alpha`, `sun_beta`); defaults
/// α `default_alpha`, β 0.
pub fn grid(
    k: &mut Keys,
    names: (&'static str, &'static str),
    default_alpha: Vec<f64>,
) -> Result<AngleGrid> {
    let a = k
        .take_shown(names.0)
        .map(|(v, s)| angles(names.0, &v, &s))
        .transpose()?;
    let b = k
        .take_shown(names.1)
        .map(|(v, s)| angles(names.1, &v, &s))
        .transpose()?;
    AngleGrid::new(a.unwrap_or(default_alpha), b.unwrap_or(vec![0.0]))
        .map_err(|e| e.renamed(|name| name.replace("alpha", names.0).replace("beta", names.1)))
}

/// `materials` of `srp`: `{NAME = {specular = 0.05, diffuse = 0.15}}`.
pub fn optical_edits(k: &mut Keys) -> Result<Vec<super::srp::OpticalEdit>> {
    k.refuse(
        &["material"],
        "give materials={NAME: {specular: …, diffuse: …}}, a table per material",
    )?;
    let Some(v) = k.take("materials") else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (material, values) in per_material(&v, "{NAME = {specular = …, diffuse = …}}")? {
        let mut e = super::srp::OpticalEdit {
            material: material.clone(),
            ..Default::default()
        };
        for (key, x) in values {
            match key.as_str() {
                "specular" => e.specular = Some(x),
                "diffuse" => e.diffuse = Some(x),
                other => {
                    return Err(Error::Input(format!(
                        "invalid materials[{material:?}]: keys specular and diffuse (not {other:?})"
                    )))
                }
            }
        }
        out.push(e);
    }
    Ok(out)
}

/// A value that must be given.
pub fn required<T>(name: &str, v: Option<T>, what: &str) -> Result<T> {
    v.ok_or_else(|| Error::Input(format!("{name} is required: {what}")))
}

/// The body of the attitude jobs: `mesh`, the flow and atmosphere keys, `cog` `[x, y, z]`
/// \[m, mesh frame\] (required), `aref`, `lref`, `shadow`, `backend`.
pub fn body(mesh: MeshInput, k: &mut Keys) -> Result<BodySpec> {
    k.refuse(
        &["ref_point"],
        "the attitude jobs take moments about the centre of mass: give cog = [x, y, z]",
    )?;
    Ok(BodySpec {
        mesh,
        flow: flow_inputs(k)?,
        atmosphere: atmosphere(k, true)?,
        cog: required(
            "cog",
            k.vec3("cog")?,
            "the centre of mass [x, y, z] in metres, mesh frame",
        )?,
        aref: k.f64("aref")?,
        lref: k.f64("lref")?,
        shadow: k.parsed("shadow", crate::shadow::ShadowKind::None)?,
        backend: k.parsed("backend", super::backend::BackendChoice::Auto)?,
    })
}

/// The linearised response's keys: `initial_deg` (θ, φ, ψ) \[deg\], `initial_rates` \[deg per
/// orbit\], `orbits`, `samples_per_orbit`, `q_orbit` (`"constant"`, `"day-night:R"`,
/// `"atmosphere"`).
pub fn response_settings(k: &mut Keys) -> Result<super::stability::ResponseSettings> {
    let d = super::stability::ResponseSettings::default();
    Ok(super::stability::ResponseSettings {
        initial_deg: k
            .vec3("initial_deg")?
            .map_or(d.initial_deg, |v| v.to_array()),
        initial_rates: k
            .vec3("initial_rates")?
            .map_or(d.initial_rates, |v| v.to_array()),
        orbits: k.f64_or("orbits", d.orbits)?,
        samples_per_orbit: k.usize("samples_per_orbit")?.unwrap_or(d.samples_per_orbit),
        q_orbit: k.parsed("q_orbit", d.q_orbit)?,
    })
}

/// `inertia`: the principal moments `[Ix, Iy, Iz]` \[kg·m²\] (required).
fn principal_inertia(k: &mut Keys) -> Result<[f64; 3]> {
    Ok(required(
        "inertia",
        k.vec3("inertia")?,
        "the principal moments [Ix, Iy, Iz] in kg·m²",
    )?
    .to_array())
}

/// `sweep`: `mesh`, `alpha` × `beta` \[deg\] (default −30:30:5 × 0), the flow, reference and
/// atmosphere keys, `hinges`, `shadow`, `shadow_samples`, `map_res`, `backend`, `shard`.
pub fn sweep(mesh: MeshInput, k: &mut Keys) -> Result<super::sweep::SweepSpec> {
    let default_alpha = crate::database::parse_angles("alpha", super::sweep::DEFAULT_ALPHA)?;
    let grid = grid(k, ("alpha", "beta"), default_alpha)?;
    Ok(super::sweep::SweepSpec {
        mesh,
        flow: flow_inputs(k)?,
        reference: reference_inputs(k)?,
        atmosphere: atmosphere(k, true)?,
        grid,
        hinges: hinges(k)?,
        shadow: k.parsed("shadow", crate::shadow::ShadowKind::None)?,
        shadow_options: crate::shadow::ShadowOptions {
            samples: k.usize("shadow_samples")?,
            map_res: k.u32("map_res")?,
            file_unit: None,
        },
        backend: k.parsed("backend", super::backend::BackendChoice::Auto)?,
        shard: shard(k)?,
        case_file: None,
    })
}

/// `tpmc`: the sweep's keys (default α 0, shadow raycast: the panel method's beside it) and
/// `particles`, `seed`, `max_bounces`, `batches`, `injection`.
pub fn tpmc(mesh: MeshInput, k: &mut Keys) -> Result<super::tpmc::TpmcSpec> {
    let grid = grid(k, ("alpha", "beta"), vec![0.0])?;
    let mut spec = super::tpmc::TpmcSpec::new(mesh, grid);
    spec.flow = flow_inputs(k)?;
    spec.reference = reference_inputs(k)?;
    spec.atmosphere = atmosphere(k, true)?;
    spec.hinges = hinges(k)?;
    let o = &mut spec.options;
    o.particles = k.usize("particles")?.unwrap_or(o.particles);
    o.seed = k.u64("seed")?.unwrap_or(o.seed);
    o.max_bounces = k.u32("max_bounces")?.unwrap_or(o.max_bounces);
    o.batches = k.usize("batches")?.unwrap_or(o.batches);
    o.injection = k.parsed("injection", o.injection)?;
    spec.backend = k.parsed("backend", spec.backend)?;
    spec.shadow = k.parsed("shadow", spec.shadow)?;
    spec.shard = shard(k)?;
    Ok(spec)
}

/// `panels` (and the attitude of `render`): `alpha`, `beta` \[deg\] (numbers), the flow and
/// atmosphere keys, `shadow`, `shadow_samples`, `map_res`, `backend`.
pub fn fields(mesh: MeshInput, k: &mut Keys) -> Result<super::fields::FieldsSpec> {
    let mut spec = super::fields::FieldsSpec::new(mesh);
    spec.alpha = k.f64_or("alpha", 0.0)?;
    spec.beta = k.f64_or("beta", 0.0)?;
    spec.flow = flow_inputs(k)?;
    spec.atmosphere = atmosphere(k, true)?;
    spec.shadow = k.parsed("shadow", spec.shadow)?;
    spec.shadow_options.samples = k.usize("shadow_samples")?;
    spec.shadow_options.map_res = k.u32("map_res")?;
    spec.backend = k.parsed("backend", spec.backend)?;
    Ok(spec)
}

/// `render`: the keys of [`fields`] and `field` (`"cp"`, `"ctau"`, `"lit"`, `"incidence"`,
/// `"pressure"`, `"shear"`), `view` (`"flow"`, `"+x"` … `"-z"`, or `[azimuth, elevation]`
/// \[deg\], mesh frame), `size` \[px\], `range = [lo, hi]`, `shade`, `edges`.
pub fn render(mesh: MeshInput, k: &mut Keys) -> Result<super::fields::RenderSpec> {
    use crate::plot::render::Viewpoint;
    let mut spec = super::fields::RenderSpec::new(fields(mesh, k)?);
    spec.field = k.parsed("field", spec.field)?;
    if let Some((v, shown)) = k.take_shown("view") {
        spec.view = match &v {
            Value::Str(s) => s.parse()?,
            v => match v.numbers().as_deref() {
                Some([az, el]) => Viewpoint::AzEl(*az, *el),
                _ => {
                    return Err(Error::parameter(
                        "view",
                        shown,
                        "\"flow\", \"+x\" … \"-z\", or [azimuth, elevation] in degrees",
                    ))
                }
            },
        };
    }
    spec.size = k.u32("size")?.unwrap_or(spec.size);
    spec.range = k.pair("range", "[lo, hi] of the colour bar")?;
    spec.shade = k.flag_or("shade", spec.shade)?;
    spec.edges = k.flag("edges")?;
    Ok(spec)
}

/// `srp`: `sun_alpha` × `sun_beta` \[deg\] (the sunlight's direction of travel, as the sweep's
/// flow angles; default 0 × 0), `specular`, `diffuse` (every material), `materials` (per
/// material: `specular`, `diffuse`), `shadow`, `shadow_samples`, `map_res`, `solar_flux`
/// \[W/m²\], `distance_au`, `aref`, `lref`, `ref_point`.
pub fn srp(mesh: MeshInput, k: &mut Keys) -> Result<super::srp::SrpSpec> {
    let grid = grid(k, ("sun_alpha", "sun_beta"), vec![0.0])?;
    let mut spec = super::srp::SrpSpec::new(mesh, grid);
    spec.reference = reference_inputs(k)?;
    spec.specular = k.f64_or("specular", 0.0)?;
    spec.diffuse = k.f64_or("diffuse", 0.0)?;
    spec.materials = optical_edits(k)?;
    spec.shadow = k.parsed("shadow", spec.shadow)?;
    spec.shadow_options.samples = k.usize("shadow_samples")?;
    spec.shadow_options.map_res = k.u32("map_res")?;
    spec.solar_flux = k.f64_or("solar_flux", spec.solar_flux)?;
    spec.distance_au = k.f64_or("distance_au", spec.distance_au)?;
    Ok(spec)
}

/// `env`: the atmosphere's keys (no gas), `profile` (as `altitude_km`, which it replaces) and
/// `lref` \[m\] (the Knudsen number's length).
pub fn env(k: &mut Keys) -> Result<super::env::EnvSpec> {
    let profile = k.take_shown("profile");
    let mut atmosphere = atmosphere(k, false)?;
    if let Some((p, shown)) = profile {
        atmosphere.altitudes_km = numbers("profile", &p, &shown, "km")?;
    }
    Ok(super::env::EnvSpec {
        atmosphere,
        lref: k.f64_or("lref", 1.0)?,
    })
}

/// `stability`: the body ([`body`]), `inertia = [Ix, Iy, Iz]` \[kg·m²\] (required), `cog_scan`
/// (x positions \[m\]: a list or `"x0:x1:dx"`), `response = true` with the response's keys
/// ([`response_settings`]).
pub fn stability(mesh: MeshInput, k: &mut Keys) -> Result<super::stability::StabilitySpec> {
    let body = body(mesh, k)?;
    let inertia = principal_inertia(k)?;
    let cog_scan = k
        .take_shown("cog_scan")
        .map(|(v, s)| numbers("cog_scan", &v, &s, "m"))
        .transpose()?;
    let response = k.flag("response")?;
    let settings = response_settings(k)?;
    Ok(super::stability::StabilitySpec {
        body,
        inertia,
        cog_scan,
        response: response.then_some(settings),
    })
}

/// `response` (no mesh): `inertia` (required), `a_p`, `a_y` (from `stability`) and the
/// response's keys ([`response_settings`]).
pub fn response(k: &mut Keys) -> Result<super::stability::ResponseSpec> {
    Ok(super::stability::ResponseSpec {
        inertia: principal_inertia(k)?,
        a_p: k.f64_or("a_p", 0.0)?,
        a_y: k.f64_or("a_y", 0.0)?,
        settings: response_settings(k)?,
    })
}

/// `dumping`: the body ([`body`]; `altitude_km` required by the job), `offset_limit`
/// \[deg\], `steps`, `mass` \[kg\], `arrays` ([`drives`]), `array_limit` \[deg\].
pub fn dumping(mesh: MeshInput, k: &mut Keys) -> Result<super::stability::DumpingSpec> {
    let mut spec = super::stability::DumpingSpec::new(body(mesh, k)?);
    spec.offset_limit = k.f64_or("offset_limit", spec.offset_limit)?;
    spec.steps = k.usize("steps")?.unwrap_or(spec.steps);
    spec.mass = k.f64("mass")?;
    spec.arrays = drives(k, "arrays")?;
    spec.array_limit = k.f64_or("array_limit", spec.array_limit)?;
    Ok(spec)
}

/// `orbit`: the body ([`body`]; `altitude_km`, `inclination`, `date` required by the job),
/// `ltan` \[h\] or `raan` \[deg\], `track` ([`drives`]), `sun_face = [nx, ny, nz]` (mesh
/// frame), `track_offset`, `roll_offset`, `pitch_offset`, `yaw_offset` \[deg\], `night`
/// (`"track"`, `"feather"`, `"hold"`), `positions`.
pub fn orbit(mesh: MeshInput, k: &mut Keys) -> Result<super::orbit::OrbitSpec> {
    use super::orbit::{Node, OrbitSpec};
    let body = body(mesh, k)?;
    let node = match (k.f64("ltan")?, k.f64("raan")?) {
        (Some(_), Some(_)) => {
            return Err(Error::Input(
                "ltan and raan: give one (the local time of the node, or its right ascension)"
                    .into(),
            ))
        }
        (Some(l), None) => Some(Node::Ltan(l)),
        (None, Some(r)) => Some(Node::Raan(r)),
        (None, None) => None,
    };
    let mut spec = OrbitSpec {
        node,
        ..OrbitSpec::new(body, Node::Ltan(0.0))
    };
    spec.track = drives(k, "track")?;
    spec.sun_face = k.vec3("sun_face")?;
    spec.track_offset = k.f64_or("track_offset", 0.0)?;
    spec.roll_offset = k.f64_or("roll_offset", 0.0)?;
    spec.pitch_offset = k.f64_or("pitch_offset", 0.0)?;
    spec.yaw_offset = k.f64_or("yaw_offset", 0.0)?;
    spec.night = k.parsed("night", spec.night)?;
    spec.positions = k.usize("positions")?.unwrap_or(spec.positions);
    Ok(spec)
}

/// `perigee`: from `database` (a table JSON or a database CSV), `inertia` (Ixx, Iyy, Izz[,
/// Ixy, Ixz, Iyz]) \[kg·m²\] (required) and the pass, wheels, cost, array and solver keys of
/// [`super::perigee::PerigeeSpec`] under its field names.
pub fn perigee(database: PathBuf, k: &mut Keys) -> Result<super::perigee::PerigeeSpec> {
    let (inertia, shown) = required(
        "inertia",
        k.take_shown("inertia"),
        "[Ixx, Iyy, Izz(, Ixy, Ixz, Iyz)] in kg·m²",
    )?;
    let inertia = inertia.numbers().ok_or_else(|| {
        Error::parameter(
            "inertia",
            shown,
            "three or six numbers [Ixx, Iyy, Izz(, Ixy, Ixz, Iyz)] in kg·m²",
        )
    })?;
    let mut s = super::perigee::PerigeeSpec::new(database, inertia);
    s.perigee_km = k.f64_or("perigee_km", s.perigee_km)?;
    s.apogee_km = k.f64_or("apogee_km", s.apogee_km)?;
    s.inclination = k.f64_or("inclination", s.inclination)?;
    s.raan = k.f64_or("raan", s.raan)?;
    s.arg_perigee = k.f64_or("arg_perigee", s.arg_perigee)?;
    s.ceiling_km = k.f64_or("ceiling_km", s.ceiling_km)?;
    s.date = k.string("date")?.unwrap_or(s.date);
    s.f107 = k.f64("f107")?;
    s.f107a = k.f64("f107a")?;
    s.ap = k.f64("ap")?;
    s.wheels = k.parsed("wheels", s.wheels)?;
    s.pyramid_deg = k.f64_or("pyramid_deg", s.pyramid_deg)?;
    s.wheel_momentum = k.f64_or("wheel_momentum", s.wheel_momentum)?;
    s.wheel_torque = k.f64_or("wheel_torque", s.wheel_torque)?;
    s.wheel_h0 = k
        .take_shown("wheel_h0")
        .map(|(v, shown)| numbers("wheel_h0", &v, &shown, "N·m·s"))
        .transpose()?;
    s.cost = k.parsed("cost", s.cost)?;
    s.effort_weight = k.f64_or("effort_weight", s.effort_weight)?;
    s.rate_max = k.f64_or("rate_max", s.rate_max)?;
    s.array = k.parsed("array", s.array)?;
    s.array_angle = k.f64_or("array_angle", s.array_angle)?;
    s.array_range = k.pair("array_range", "[lo, hi] in degrees")?;
    s.array_rate = k.f64_or("array_rate", s.array_rate)?;
    s.array_axis = k.vec3("array_axis")?;
    s.sun_face = k.vec3("sun_face")?;
    s.sun_max_deg = k.f64_or("sun_max_deg", s.sun_max_deg)?;
    s.aero = k.flag_or("aero", s.aero)?;
    s.gravity_gradient = k.flag_or("gravity_gradient", s.gravity_gradient)?;
    s.intervals = k.usize("intervals")?.unwrap_or(s.intervals);
    s.nodes = k.usize("nodes")?.unwrap_or(s.nodes);
    s.tol = k.f64_or("tol", s.tol)?;
    s.max_iter = k.usize("max_iter")?.unwrap_or(s.max_iter);
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(pairs: &[(&str, Value)]) -> Keys {
        let mut k = Keys::new("sweep", "keyword");
        for (n, v) in pairs {
            k.insert(n, v.clone(), None, false);
        }
        k
    }

    #[test]
    fn typed_values_and_their_errors() {
        let mut k = keys(&[
            ("t_inf", Value::Int(900)),
            (
                "ref_point",
                Value::List(vec![Value::Float(0.1), Value::Int(0)]),
            ),
            (
                "materials",
                Value::Table(vec![(
                    "array".into(),
                    Value::Table(vec![("accommodation".into(), Value::Float(0.8))]),
                )]),
            ),
        ]);
        let flow = flow_inputs(&mut k).unwrap();
        assert_eq!(flow.t_inf, 900.0);
        assert_eq!(flow.materials[0].accommodation, Some(0.8));
        let e = reference_inputs(&mut k).unwrap_err().to_string();
        assert_eq!(
            e,
            "invalid ref_point = [0.1, 0]: three finite numbers [x, y, z]"
        );
        let mut k = keys(&[("speed_ration", Value::Int(8))]);
        flow_inputs(&mut k).unwrap();
        let e = k.finish().unwrap_err().to_string();
        assert!(
            e.starts_with("sweep takes no keyword 'speed_ration': it takes "),
            "{e}"
        );
        assert!(e.contains("speed_ratio") && e.contains("t_inf"), "{e}");
        // A shared value no builder took is left, not refused.
        let mut k = Keys::new("[panels]", "key");
        k.insert("aref", Value::Float(1.0), None, true);
        k.finish().unwrap();
    }

    #[test]
    fn hinges_and_drives_from_tables() {
        let t = |pairs: Vec<(&str, Value)>| {
            Value::Table(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
        };
        let v3 = |a: f64, b: f64, c: f64| {
            Value::List(vec![Value::Float(a), Value::Float(b), Value::Float(c)])
        };
        let mut k = keys(&[(
            "hinges",
            Value::List(vec![t(vec![
                ("name", Value::Str("wing".into())),
                ("material", Value::Str("array".into())),
                ("axis", v3(0.0, 1.0, 0.0)),
                ("point", v3(0.0, 0.0, 0.0)),
                ("angles", Value::Str("-90:90:45".into())),
                ("side", Value::Str("y>0".into())),
            ])]),
        )]);
        let h = hinges(&mut k).unwrap();
        assert_eq!(h[0].name, "wing");
        assert_eq!(h[0].angles_deg, vec![-90.0, -45.0, 0.0, 45.0, 90.0]);
        assert_eq!(
            h[0].drive.side,
            Some(Side {
                axis: 1,
                positive: true
            })
        );
        let mut k = keys(&[(
            "track",
            Value::List(vec![t(vec![
                ("material", Value::Str("array".into())),
                ("axis", v3(0.0, 1.0, 0.0)),
                ("point", v3(0.0, 0.0, 0.0)),
                ("sense", Value::Int(2)),
            ])]),
        )]);
        let e = drives(&mut k, "track").unwrap_err().to_string();
        assert_eq!(e, "invalid track[0].sense = 2: 1 or -1");
    }
}
