//! Python keyword arguments → the library's keys (`engine::jobs::keys`): numbers, sequences
//! and NumPy arrays, dicts, [`PyHinge`] objects and enum names as strings become the
//! [`Value`]s that case files also give, and the same builders make the jobs, so Python and a
//! case file check and compute the same. Errors are `fmfray.Error` naming the keyword, its
//! value shown as Python's `repr`.

use crate::{err, Error, PyMesh};
use engine::jobs::keys::{Keys, Value};
use engine::jobs::setup::{HingeInput, LoadedMesh, MeshInput};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use std::path::PathBuf;
use std::sync::Arc;

/// A hinged part as a database dimension: `Hinge("wing", material="array", axis=(0, 1, 0),
/// point=(0, 0, 0), angles=[0, 30, 60], side="y>0", sense=1)` — the panels of `material` (only
/// those whose centroid is on `side` of the origin, when given) turned by `sense · θ` about
/// `axis` through `point` (mesh frame, metres) for each `θ` of `angles` \[deg\]. The database
/// gains the column `NAME_deg`. The same as a dict (or a case file's table) with these keys.
#[pyclass(name = "Hinge", module = "fmfray", frozen)]
#[derive(Clone)]
pub struct PyHinge {
    /// As a table of keys (what `hinges=[…]` hands to the builder).
    pub(crate) value: Value,
    /// Checked.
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
        let mut t = vec![
            ("name".to_string(), Value::Str(name)),
            ("material".to_string(), Value::Str(material)),
            ("axis".to_string(), value(axis)?),
            ("point".to_string(), value(point)?),
            ("angles".to_string(), value(angles)?),
            ("sense".to_string(), Value::Float(sense)),
        ];
        if let Some(s) = side {
            t.push(("side".to_string(), Value::Str(s)));
        }
        let value = Value::Table(t);
        let input = engine::jobs::keys::hinge("", &value).map_err(err)?;
        Ok(Self { value, input })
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

/// A Python value as a [`Value`]: `bool`, integers, floats (NumPy scalars too), `str`,
/// sequences and arrays (lists, nested for 2-D), dicts, [`PyHinge`] (its table).
pub fn value(v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v.extract::<i64>().map(Value::Int).or_else(|_| {
            Err(Error::new_err(format!(
                "{} does not fit a 64-bit integer",
                v.repr()?
            )))
        });
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Value::Str(v.extract()?));
    }
    if let Ok(h) = v.cast::<PyHinge>() {
        return Ok(h.get().value.clone());
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = Vec::with_capacity(d.len());
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| {
                Error::new_err(format!(
                    "dict key {}: a string",
                    k.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })?;
            if !x.is_none() {
                t.push((k, value(&x)?));
            }
        }
        return Ok(Value::Table(t));
    }
    // NumPy scalars that are not Python ints or floats.
    if v.hasattr("dtype")? && v.getattr("ndim")?.extract::<usize>()? == 0 {
        if let Ok(i) = v.extract::<i64>() {
            return Ok(Value::Int(i));
        }
        if let Ok(x) = v.extract::<f64>() {
            return Ok(Value::Float(x));
        }
    }
    if let Ok(it) = v.try_iter() {
        return Ok(Value::List(
            it.map(|x| value(&x?)).collect::<PyResult<Vec<_>>>()?,
        ));
    }
    Err(Error::new_err(format!(
        "{}: not a number, string, sequence, array or dict",
        v.repr()?
    )))
}

/// The keywords of `command`'s call as [`Keys`] (`None` values left out), each shown as its
/// `repr` in errors.
pub fn keys(command: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Keys> {
    let mut k = Keys::new(command, "keyword");
    if let Some(d) = kwargs {
        for (name, v) in d.iter() {
            let name: String = name.extract()?;
            insert(&mut k, &name, Some(&v))?;
        }
    }
    Ok(k)
}

/// Adds keyword `name` (a named parameter such as `alpha`) unless it is `None`.
pub fn insert(k: &mut Keys, name: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
    if let Some(v) = v.filter(|v| !v.is_none()) {
        let shown = v.repr()?.to_string();
        let parsed = value(v).map_err(|e| {
            Error::new_err(format!("invalid {name} = {shown}: {}", e.value(v.py())))
        })?;
        k.insert(name, parsed, Some(shown), false);
    }
    Ok(())
}

/// The mesh of a call: a `Mesh` (its load options were given to `Mesh.load`), or a path with
/// the load keywords `scale`, `flip_normals`, `drop_degenerate`, `drop_duplicates`, `lenient`.
pub fn mesh_input(
    mesh: &Bound<'_, PyAny>,
    k: &mut Keys,
) -> PyResult<(MeshInput, Option<Arc<LoadedMesh>>)> {
    if let Ok(m) = mesh.cast::<PyMesh>() {
        let m = m.get();
        k.refuse(
            &engine::jobs::keys::LOAD_KEYS,
            "it is a load option: give it to Mesh.load or Mesh.from_arrays, or pass a path",
        )
        .map_err(err)?;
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
    Ok((engine::jobs::keys::mesh(path, k).map_err(err)?, None))
}

/// The job of a call on `mesh` from its keywords `k`: the mesh ([`mesh_input`]), then
/// `builder` (one of `engine::jobs::keys`'s, as a case file's section uses), every keyword
/// taken; the `Mesh`'s data when one was given.
pub fn build<S>(
    mesh: &Bound<'_, PyAny>,
    mut k: Keys,
    builder: fn(MeshInput, &mut Keys) -> engine::error::Result<S>,
) -> PyResult<(S, Option<Arc<LoadedMesh>>)> {
    let (mesh, loaded) = mesh_input(mesh, &mut k)?;
    let spec = builder(mesh, &mut k).map_err(err)?;
    k.finish().map_err(err)?;
    Ok((spec, loaded))
}
