//! `import fmfray`: the engine from Python with NumPy arrays in and out.
//!
//! Every function builds the command line it stands for (`sweep(mesh, alpha=…, model="cll",
//! alpha_n=0.5)` is `fmfray sweep MESH --alpha … --model cll --alpha-n 0.5`), parses it with the
//! command line's own definitions (so names, defaults and checks are the same) and runs the same
//! library code (`engine::cli::sweep_output`); results come back as arrays instead of text. Long
//! calls release the GIL. Errors raise `fmfray.Error` (a `ValueError`) with the command line's
//! messages.

use clap::Parser;
use engine::cli::args::{Cli, Command};
use engine::cli::config::LoadedMesh;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use std::path::PathBuf;
use std::sync::Arc;

pyo3::create_exception!(
    fmfray,
    Error,
    PyValueError,
    "An input fmfray refuses (the command line's message)."
);

fn err(e: impl std::fmt::Display) -> PyErr {
    Error::new_err(e.to_string())
}

/// A checked mesh: vertices \[m\] in the mesh frame, triangles counter-clockwise seen from
/// outside, a material per triangle, and the import report.
#[pyclass(name = "Mesh", module = "fmfray", frozen)]
struct PyMesh {
    loaded: Arc<LoadedMesh>,
    /// The file it came from, or `<arrays>`.
    path: PathBuf,
}

/// `--opt value` pairs from Python keyword arguments: `_` becomes `-`; `True` is a flag and
/// `False` leaves it out; lists and tuples repeat the option (`material=["a=…", "b=…"]`); other
/// values are written with `str()` (Python's float repr reads back exactly).
fn options(kwargs: Option<&Bound<'_, PyDict>>, argv: &mut Vec<String>) -> PyResult<()> {
    let Some(kw) = kwargs else {
        return Ok(());
    };
    for (k, v) in kw.iter() {
        let name = format!("--{}", k.extract::<String>()?.replace('_', "-"));
        if let Ok(b) = v.extract::<bool>() {
            if v.is_instance_of::<pyo3::types::PyBool>() {
                if b {
                    argv.push(name);
                }
                continue;
            }
        }
        if v.is_none() {
            continue;
        }
        // `--name=value`, so that a value starting with `-` is never read as an option.
        if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
            for item in v.try_iter()? {
                argv.push(format!("{name}={}", item?.str()?));
            }
            continue;
        }
        argv.push(format!("{name}={}", v.str()?));
    }
    Ok(())
}

/// Angles as the command line takes them: a number, a `start:end:step` string, or a sequence /
/// array of numbers (joined with commas; each reads back bit for bit).
fn angles(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(s);
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(format_f64(x));
    }
    let list = v.call_method0("__iter__").and_then(|_| {
        v.try_iter()?
            .map(|x| x.and_then(|x| x.extract::<f64>()))
            .collect::<PyResult<Vec<f64>>>()
    });
    match list {
        Ok(xs) if !xs.is_empty() => Ok(xs.into_iter().map(format_f64).collect::<Vec<_>>().join(",")),
        _ => Err(Error::new_err(format!(
            "angles must be a number, a 'start:end:step' string or a non-empty sequence of numbers, not {}",
            v.repr()?
        ))),
    }
}

/// Rust's shortest round-trip form of an f64 (the parser reads it back exactly).
fn format_f64(x: f64) -> String {
    format!("{x:?}")
}

fn parse(argv: &[String]) -> PyResult<Command> {
    Cli::try_parse_from(argv)
        .map(|c| c.command)
        .map_err(|e| err(e.render().to_string().trim_end()))
}

#[pymethods]
impl PyMesh {
    /// Loads an OBJ or STL file with the command line's import checks (`scale` converts file
    /// units to metres; `flip_normals`, `lenient`, `drop_degenerate`, `drop_duplicates` as the
    /// flags of the same names).
    #[staticmethod]
    #[pyo3(signature = (path, **kwargs))]
    fn load(py: Python<'_>, path: PathBuf, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut argv = vec!["fmfray".into(), "info".into(), path.display().to_string()];
        options(kwargs, &mut argv)?;
        let Command::Info(a) = parse(&argv)? else {
            unreachable!("parsed as info")
        };
        let loaded = Arc::new(py.detach(|| a.mesh.load()).map_err(err)?);
        Ok(Self { loaded, path })
    }

    /// A mesh from arrays (e.g. from trimesh or CAD): `vertices` (N, 3) float64 \[m\],
    /// `triangles` (M, 3) integer vertex indices, counter-clockwise seen from outside,
    /// `materials` an optional list of M material names (default: all `default`). The same
    /// checks as a file: finite coordinates, indices in range, degenerate and duplicated
    /// faces, winding, closedness.
    #[staticmethod]
    #[pyo3(signature = (vertices, triangles, materials = None, **kwargs))]
    fn from_arrays(
        py: Python<'_>,
        vertices: PyReadonlyArray2<'_, f64>,
        triangles: &Bound<'_, PyAny>,
        materials: Option<Vec<String>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let v = vertices.as_array();
        if v.ncols() != 3 {
            return Err(Error::new_err(format!(
                "vertices must have shape (N, 3), not {:?}",
                vertices.shape()
            )));
        }
        let np = py.import("numpy")?;
        let tri = np.call_method1("asarray", (triangles, "int64"))?;
        let tri: PyReadonlyArray2<'_, i64> = tri
            .extract()
            .map_err(|_| Error::new_err("triangles must be a 2-D integer array of shape (M, 3)"))?;
        let t = tri.as_array();
        if t.ncols() != 3 {
            return Err(Error::new_err(format!(
                "triangles must have shape (M, 3), not {:?}",
                tri.shape()
            )));
        }
        let n = v.nrows();
        let mut triangles = Vec::with_capacity(t.nrows());
        for (i, row) in t.outer_iter().enumerate() {
            let mut out = [0u32; 3];
            for k in 0..3 {
                let j = row[k];
                if j < 0 || j as usize >= n {
                    return Err(Error::new_err(format!(
                        "triangle {i} refers to vertex {j}; the mesh has {n} vertices (indices 0 to {})",
                        n.saturating_sub(1)
                    )));
                }
                out[k] = j as u32;
            }
            triangles.push(out);
        }
        let (material, material_names) = match materials {
            None => (vec![0; triangles.len()], vec!["default".to_string()]),
            Some(m) if m.len() == triangles.len() => {
                let mut names: Vec<String> = Vec::new();
                let ids = m
                    .iter()
                    .map(|name| match names.iter().position(|x| x == name) {
                        Some(k) => k as u32,
                        None => {
                            names.push(name.clone());
                            (names.len() - 1) as u32
                        }
                    })
                    .collect();
                (ids, names)
            }
            Some(m) => {
                return Err(Error::new_err(format!(
                    "materials has {} names for {} triangles",
                    m.len(),
                    triangles.len()
                )))
            }
        };
        let mesh = engine::mesh::Mesh {
            vertices: v
                .outer_iter()
                .map(|r| glam::DVec3::new(r[0], r[1], r[2]))
                .collect(),
            triangles,
            material,
            material_names,
            source: PathBuf::from("<arrays>"),
        };
        let mut argv = vec!["fmfray".into(), "info".into(), "<arrays>".into()];
        options(kwargs, &mut argv)?;
        let Command::Info(a) = parse(&argv)? else {
            unreachable!("parsed as info")
        };
        let options = a.mesh.options();
        let loaded = py
            .detach(|| {
                let (mesh, report) = engine::mesh::load::finish(mesh, None, &options)?;
                let panels = mesh.panels();
                Ok::<_, engine::error::Error>(LoadedMesh {
                    mesh,
                    report,
                    panels,
                    options,
                })
            })
            .map_err(err)?;
        Ok(Self {
            loaded: Arc::new(loaded),
            path: PathBuf::from("<arrays>"),
        })
    }

    /// The import report (`fmfray info --format json`): triangle count, area, bounding box,
    /// closedness, volume, materials, warnings.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.loaded.report).map_err(err)?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// Vertices (N, 3) \[m\], mesh frame (after `scale`).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v = &self.loaded.mesh.vertices;
        let flat: Vec<f64> = v.iter().flat_map(|p| p.to_array()).collect();
        flat.into_pyarray(py)
            .reshape([v.len(), 3])
            .expect("N × 3 elements")
    }

    /// Triangles (M, 3) as vertex indices (int64).
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let t = &self.loaded.mesh.triangles;
        let flat: Vec<i64> = t.iter().flat_map(|c| c.map(i64::from)).collect();
        flat.into_pyarray(py)
            .reshape([t.len(), 3])
            .expect("M × 3 elements")
    }

    /// Material names, one per material id.
    #[getter]
    fn material_names(&self) -> Vec<String> {
        self.loaded.mesh.material_names.clone()
    }

    fn __len__(&self) -> usize {
        self.loaded.mesh.triangles.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "fmfray.Mesh({}: {} triangles, materials {})",
            self.path.display(),
            self.loaded.mesh.triangles.len(),
            self.loaded.mesh.material_names.join(", ")
        )
    }
}

/// A database: NumPy columns named as the CSV's (`alpha_deg`, `beta_deg`, `cd`, … and the
/// dimensional ones with `altitude_km`), the inputs' JSON record, and the CSV the command line
/// writes.
#[pyclass(name = "Result", module = "fmfray", frozen)]
struct PyResult_ {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    csv: String,
    inputs: String,
    /// TPMC: the panel method's columns at the same attitudes.
    panel_method: Option<(Vec<String>, Vec<Vec<f64>>)>,
}

#[pymethods]
impl PyResult_ {
    /// Column names, in the CSV's order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.names.clone()
    }

    /// One column as a float64 array.
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        match self.names.iter().position(|n| n == name) {
            Some(k) => Ok(self.columns[k].clone().into_pyarray(py)),
            None => Err(pyo3::exceptions::PyKeyError::new_err(format!(
                "no column '{name}'; columns: {}",
                self.names.join(", ")
            ))),
        }
    }

    fn __len__(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Every column as a dict of float64 arrays.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (n, c) in self.names.iter().zip(&self.columns) {
            d.set_item(n, c.clone().into_pyarray(py))?;
        }
        Ok(d)
    }

    /// A pandas DataFrame of the columns (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas")?;
        pd.call_method1("DataFrame", (self.to_dict(py)?,))
    }

    /// TPMC results: the panel method's columns at the same attitudes (a dict of float64
    /// arrays); `None` for a sweep.
    #[getter]
    fn panel_method<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some((names, cols)) = &self.panel_method else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        for (n, c) in names.iter().zip(cols) {
            d.set_item(n, c.clone().into_pyarray(py))?;
        }
        Ok(Some(d))
    }

    /// The database exactly as `fmfray sweep|tpmc … --format csv` writes it.
    fn to_csv(&self) -> String {
        self.csv.clone()
    }

    /// The inputs as recorded in `--format json` (`inputs`): mesh, model, flow, materials,
    /// reference, grid, shadow method, atmosphere, backend.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.inputs.as_str(),))
    }

    fn __repr__(&self) -> String {
        format!(
            "fmfray.Result({} rows; columns {})",
            self.__len__(),
            self.names.join(", ")
        )
    }
}

/// Columns of a database CSV (header, then rows of numbers).
fn columns_of(csv: &str) -> PyResult<(Vec<String>, Vec<Vec<f64>>)> {
    let mut lines = csv.lines();
    let names: Vec<String> = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols = vec![Vec::new(); names.len()];
    for line in lines {
        for (k, x) in line.split(',').enumerate() {
            cols[k].push(x.parse::<f64>().map_err(err)?);
        }
    }
    Ok((names, cols))
}

/// The command line of `command` on `mesh` (a `Mesh` or a path) over `alpha` × `beta`, with
/// the keyword options; and the `Mesh`'s loaded data when one was given.
fn command_line(
    command: &str,
    mesh: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(Vec<String>, Option<Arc<LoadedMesh>>)> {
    let preloaded: Option<(Arc<LoadedMesh>, PathBuf)> = mesh
        .cast::<PyMesh>()
        .ok()
        .map(|m| (m.get().loaded.clone(), m.get().path.clone()));
    let path = match &preloaded {
        Some((_, p)) => p.display().to_string(),
        None => mesh.extract::<PathBuf>()?.display().to_string(),
    };
    let mut argv = vec!["fmfray".to_string(), command.into(), path];
    if let Some(a) = alpha {
        argv.push(format!("--alpha={}", angles(a)?));
    }
    if let Some(b) = beta {
        argv.push(format!("--beta={}", angles(b)?));
    }
    options(kwargs, &mut argv)?;
    if preloaded.is_some() {
        for o in [
            "--scale",
            "--flip-normals",
            "--lenient",
            "--drop-degenerate",
            "--drop-duplicates",
        ] {
            if argv
                .iter()
                .any(|x| x == o || x.starts_with(&format!("{o}=")))
            {
                return Err(Error::new_err(format!(
                    "{o} is a load option: give it to Mesh.load or Mesh.from_arrays, or pass a path"
                )));
            }
        }
    }
    for o in ["--out", "--plot", "--format", "--panel-out", "--compare"] {
        if argv
            .iter()
            .any(|x| x == o || x.starts_with(&format!("{o}=")))
        {
            return Err(Error::new_err(format!(
                "{o} is not taken here: the result holds the database (to_csv(), to_pandas())"
            )));
        }
    }
    Ok((argv, preloaded.map(|p| p.0)))
}

fn result_of(csv: String, inputs: &serde_json::Value) -> PyResult<PyResult_> {
    let (names, columns) = columns_of(&csv)?;
    Ok(PyResult_ {
        names,
        columns,
        csv,
        inputs: inputs.to_string(),
        panel_method: None,
    })
}

/// `fmfray sweep`: the attitude database of `mesh` (a `Mesh` or a path) over `alpha` × `beta`
/// \[deg\] (numbers, sequences/arrays, or `"start:end:step"`), with every option of the command
/// line as a keyword (`model="cll"`, `alpha_n=0.5`, `shadow="raycast"`, `altitude_km=300`, …;
/// the same names with `_` for `-`, the same defaults and checks). `progress=True` draws the
/// command line's progress bar on stderr. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (mesh, alpha = None, beta = None, progress = false, **kwargs))]
fn sweep(
    py: Python<'_>,
    mesh: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    progress: bool,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyResult_> {
    let (argv, loaded) = command_line("sweep", mesh, alpha, beta, kwargs)?;
    let Command::Sweep(mut a) = parse(&argv)? else {
        unreachable!("parsed as sweep")
    };
    a.quiet = !progress;
    let out = py
        .detach(move || engine::cli::sweep_output(&a, loaded.as_deref()))
        .map_err(err)?;
    result_of(out.csv(), &out.inputs)
}

/// `fmfray tpmc`: test-particle Monte Carlo (multiple reflections) with the same inputs as
/// `sweep` plus `particles`, `seed`, `max_bounces`, `batches`, `injection`, `backend`; columns are
/// the sweep's plus `cd_err` … `cmz_err` (1σ), `particles`, `rays`, `multi_hit_frac`, the CSV the
/// command line writes; `.panel_method` holds the panel method's rows at the same attitudes.
/// The random streams are keyed by (seed, attitude, particle): the same inputs give the same
/// numbers as the command line, bit for bit. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (mesh, alpha = None, beta = None, progress = false, **kwargs))]
fn tpmc(
    py: Python<'_>,
    mesh: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    progress: bool,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyResult_> {
    let (argv, loaded) = command_line("tpmc", mesh, alpha, beta, kwargs)?;
    let Command::Tpmc(mut a) = parse(&argv)? else {
        unreachable!("parsed as tpmc")
    };
    a.quiet = !progress;
    let out = py
        .detach(move || {
            let owned;
            let l = match loaded.as_deref() {
                Some(l) => l,
                None => {
                    owned = a.mesh.load()?;
                    &owned
                }
            };
            engine::cli::tpmc::tpmc_output(&a, l)
        })
        .map_err(err)?;
    let mut r = result_of(out.csv(), &out.inputs)?;
    let panel = engine::output::to_csv(
        &out.result.panel_rows,
        out.reference.area,
        out.reference.length,
        out.q,
    );
    let (names, columns) = columns_of(&panel)?;
    r.panel_method = Some((names, columns));
    Ok(r)
}

/// The engine's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn fmfray(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add_class::<PyMesh>()?;
    m.add_class::<PyResult_>()?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(tpmc, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    Ok(())
}
