//! `import fmfray`: the engine from Python with NumPy arrays in and out.
//!
//! Every function reads its typed keywords ([`kw`]: numbers, tuples, NumPy arrays, dicts,
//! `fmfray.Hinge`, enum names as strings) into the library's job (`engine::jobs`), the same
//! typed job the command line and case files build, so names, defaults, checks and numbers are
//! the same; results come back as arrays and dicts instead of text. Errors raise `fmfray.Error`
//! (a `ValueError`) naming the keyword. Long calls run on a thread of their own while Python waits with the GIL released,
//! checking for Ctrl-C: a `KeyboardInterrupt` stops the job between attitudes.
//!
//! This is the extension module `fmfray._fmfray`; `python/pkg/fmfray/` is the Python package
//! around it (`fmfray.distributed` for Dask clusters).

mod kw;

use engine::jobs::setup::LoadedMesh;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;
use std::sync::Arc;

pyo3::create_exception!(
    fmfray,
    Error,
    PyValueError,
    "An input fmfray refuses (the command line's message)."
);

pyo3::create_exception!(
    fmfray,
    FmfrayWarning,
    pyo3::exceptions::PyUserWarning,
    "What a user must hear of a job's inputs: a mesh's import warnings, a Knudsen number below 10 where the panel method is not valid. Filter it with Python's `warnings` module."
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

/// Runs `job` on a thread of its own while the calling thread waits with the GIL released,
/// looking for Ctrl-C (Python's signal handlers) every 20 ms. On `KeyboardInterrupt` the job
/// is asked to stop ([`engine::interrupt`]: it does before its next attitude, TPMC batch or ray
/// dispatch) and the exception is raised once it has, with no partial result.
fn run_job<T: Send>(
    py: Python<'_>,
    job: impl FnOnce() -> engine::error::Result<T> + Send,
) -> PyResult<T> {
    std::thread::scope(|scope| {
        // The job says it is over through `done`; a job that panics says nothing, and
        // `is_finished` sees it.
        let done = std::sync::Arc::new((std::sync::Mutex::new(false), std::sync::Condvar::new()));
        let said = done.clone();
        let handle = scope.spawn(move || {
            let r = job();
            let warnings = WARNINGS.with(|w| std::mem::take(&mut *w.borrow_mut()));
            *said.0.lock().unwrap_or_else(|p| p.into_inner()) = true;
            said.1.notify_all();
            (r, warnings)
        });
        // Wake as soon as the job ends; look at Python's signal handlers every 20 ms meanwhile.
        loop {
            let over = py.detach(|| {
                let (flag, bell) = &*done;
                let g = flag.lock().unwrap_or_else(|p| p.into_inner());
                let (g, _) = bell
                    .wait_timeout_while(g, std::time::Duration::from_millis(20), |d| !*d)
                    .unwrap_or_else(|p| p.into_inner());
                *g
            });
            if over || handle.is_finished() {
                break;
            }
            if let Err(e) = py.check_signals() {
                engine::interrupt::request();
                let _ = py.detach(move || handle.join());
                engine::interrupt::release();
                return Err(e);
            }
        }
        match handle.join() {
            Ok((r, warnings)) => {
                let category = py.get_type::<FmfrayWarning>();
                for w in warnings {
                    PyErr::warn(
                        py,
                        &category,
                        &std::ffi::CString::new(w).unwrap_or_default(),
                        1,
                    )?;
                }
                r.map_err(err)
            }
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

/// The bytes of a [`LoadedMesh`] for pickling (a `Mesh` sent to the workers of a cluster): a
/// little-endian u64 header length, a JSON header (source path, material names, report, load
/// options, counts), then the vertices (f64 × 3), triangles (u32 × 3) and material ids (u32),
/// little-endian. The panels are rebuilt from them with the same code, bit for bit.
fn mesh_state(l: &LoadedMesh, path: &std::path::Path) -> Vec<u8> {
    let m = &l.mesh;
    let header = serde_json::json!({
        "path": path, "source": m.source, "material_names": m.material_names,
        "report": l.report, "options": l.options,
        "vertices": m.vertices.len(), "triangles": m.triangles.len(),
    })
    .to_string();
    let mut out =
        Vec::with_capacity(8 + header.len() + m.vertices.len() * 24 + m.triangles.len() * 16);
    out.extend_from_slice(&(header.len() as u64).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in &m.vertices {
        for x in v.to_array() {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    for t in &m.triangles {
        for i in t {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    for id in &m.material {
        out.extend_from_slice(&id.to_le_bytes());
    }
    out
}

/// The inverse of [`mesh_state`].
fn mesh_from_state(state: &[u8]) -> PyResult<(LoadedMesh, PathBuf)> {
    let bad = || Error::new_err("not a pickled fmfray.Mesh (or one from another fmfray version)");
    let take = |at: &mut usize, n: usize| -> PyResult<&[u8]> {
        let s = state.get(*at..*at + n).ok_or_else(bad)?;
        *at += n;
        Ok(s)
    };
    let mut at = 0;
    let len = u64::from_le_bytes(take(&mut at, 8)?.try_into().map_err(|_| bad())?) as usize;
    let header: serde_json::Value =
        serde_json::from_slice(take(&mut at, len)?).map_err(|_| bad())?;
    fn field<T: serde::de::DeserializeOwned>(h: &serde_json::Value, k: &str) -> PyResult<T> {
        serde_json::from_value(h[k].clone())
            .map_err(|e| Error::new_err(format!("a pickled fmfray.Mesh without a valid {k}: {e}")))
    }
    let (nv, nt): (usize, usize) = (field(&header, "vertices")?, field(&header, "triangles")?);
    let f64s = take(&mut at, nv * 24)?;
    let vertices = f64s
        .chunks_exact(24)
        .map(|c| {
            let x = |k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8 bytes"));
            glam::DVec3::new(x(0), x(1), x(2))
        })
        .collect();
    let u32s = |bytes: &[u8]| -> Vec<u32> {
        bytes
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect()
    };
    let tri = u32s(take(&mut at, nt * 12)?);
    let material = u32s(take(&mut at, nt * 4)?);
    if at != state.len() {
        return Err(bad());
    }
    let mesh = engine::mesh::Mesh {
        vertices,
        triangles: tri.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        material,
        material_names: field(&header, "material_names")?,
        source: field(&header, "source")?,
    };
    let panels = mesh.panels();
    let loaded = LoadedMesh {
        mesh,
        report: field(&header, "report")?,
        panels,
        options: field(&header, "options")?,
    };
    Ok((loaded, field(&header, "path")?))
}

#[pymethods]
impl PyMesh {
    /// Loads an OBJ or STL file with the command line's import checks (`scale` converts file
    /// units to metres; `flip_normals`, `lenient`, `drop_degenerate`, `drop_duplicates` as the
    /// flags of the same names), typed: numbers and `True`/`False`.
    #[staticmethod]
    #[pyo3(signature = (path, **kwargs))]
    fn load(py: Python<'_>, path: PathBuf, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut k = kw::keys("Mesh.load", kwargs)?;
        let input = engine::jobs::setup::MeshInput {
            path: path.clone(),
            options: engine::jobs::keys::load_options(&mut k).map_err(err)?,
        };
        k.finish().map_err(err)?;
        let loaded = Arc::new(py.detach(|| input.load()).map_err(err)?);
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
        let mut k = kw::keys("Mesh.from_arrays", kwargs)?;
        let options = engine::jobs::keys::load_options(&mut k).map_err(err)?;
        k.finish().map_err(err)?;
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

    /// Pickling (a `Mesh` sent to the workers of a cluster): the checked mesh as bytes, rebuilt
    /// without reading the file again or repeating the checks.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let m = slf.get();
        let state = mesh_state(&m.loaded, &m.path);
        Ok((
            slf.get_type().getattr("_from_state")?,
            (PyBytes::new(slf.py(), &state),),
        ))
    }

    /// The mesh from [`PyMesh::__reduce__`]'s bytes.
    #[staticmethod]
    fn _from_state(py: Python<'_>, state: &[u8]) -> PyResult<Self> {
        let (loaded, path) = py.detach(|| mesh_from_state(state))?;
        Ok(Self {
            loaded: Arc::new(loaded),
            path,
        })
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
    /// `--format json`'s document (for `fmfray.merge` of parts).
    json: String,
    inputs: String,
    /// TPMC: the panel method's columns at the same attitudes.
    panel_method: Option<(Vec<String>, Vec<Vec<f64>>)>,
    /// The database command (`sweep`, `tpmc`, `srp`) whose rows these are, for `to_mat`; empty
    /// for other results.
    command: String,
}

/// A pickled `Result`: column names, columns, the CSV / JSON / inputs texts and the command,
/// the panel method.
type ResultState = (
    Vec<String>,
    Vec<Vec<f64>>,
    [String; 4],
    Option<(Vec<String>, Vec<Vec<f64>>)>,
);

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

    /// The database exactly as `--format json` writes it (what `fmfray.merge` takes for a part
    /// run with `shard="K/N"`).
    fn to_json(&self) -> String {
        self.json.clone()
    }

    /// The database as `--format mat` writes it: ADBSat's AEDB struct (variable `aedb`, as
    /// ADBSat's `mergeAEDB.m` makes it, fmfray's extras in `aedb.fmfray`) as the bytes of a MAT
    /// v7 file, for MATLAB/Octave's `load` or `scipy.io.loadmat` (docs/guide.md, "MATLAB and
    /// Octave"). Results of `sweep`, `tpmc`, `srp` and `merge` only.
    fn to_mat<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        if !matches!(self.command.as_str(), "sweep" | "tpmc" | "srp") {
            return Err(PyValueError::new_err(
                "to_mat: only the databases of sweep, tpmc, srp and merge have a MAT form",
            ));
        }
        let inputs: serde_json::Value = serde_json::from_str(&self.inputs).map_err(err)?;
        let table = engine::output::mat::Table {
            names: &self.names,
            columns: &self.columns,
        };
        let panel = self
            .panel_method
            .as_ref()
            .map(|(names, columns)| engine::output::mat::Table { names, columns });
        let bytes = py
            .detach(|| engine::output::mat::aedb_bytes(&self.command, table, panel, &inputs))
            .map_err(err)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// The inputs as recorded in `--format json` (`inputs`): mesh, model, flow, materials,
    /// reference, grid, shadow method, atmosphere, backend.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.inputs.as_str(),))
    }

    /// Pickling (a result returned by a task on a cluster): its columns, texts and inputs.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (ResultState,))> {
        let r = slf.get();
        let state = (
            r.names.clone(),
            r.columns.clone(),
            [
                r.csv.clone(),
                r.json.clone(),
                r.inputs.clone(),
                r.command.clone(),
            ],
            r.panel_method.clone(),
        );
        Ok((slf.get_type().getattr("_from_state")?, (state,)))
    }

    /// The result from [`PyResult_::__reduce__`]'s state.
    #[staticmethod]
    fn _from_state(state: ResultState) -> Self {
        let (names, columns, [csv, json, inputs, command], panel_method) = state;
        Self {
            names,
            columns,
            csv,
            json,
            inputs,
            panel_method,
            command,
        }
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

fn result_of(csv: String, json: String, inputs: &serde_json::Value) -> PyResult<PyResult_> {
    let (names, columns) = columns_of(&csv)?;
    Ok(PyResult_ {
        names,
        columns,
        csv,
        json,
        inputs: inputs.to_string(),
        panel_method: None,
        command: String::new(),
    })
}

/// The result of a database command (`sweep`, `tpmc`, `srp`): [`result_of`] that `to_mat` can
/// write.
fn database_of(
    command: &str,
    csv: String,
    json: String,
    inputs: &serde_json::Value,
) -> PyResult<PyResult_> {
    let mut r = result_of(csv, json, inputs)?;
    r.command = command.to_string();
    Ok(r)
}

/// A TPMC result with the panel method's columns beside it.
fn tpmc_result(out: &engine::jobs::tpmc::TpmcOutput) -> PyResult<PyResult_> {
    let mut r = database_of("tpmc", out.csv(), out.json().map_err(err)?, &out.inputs)?;
    let panel = engine::output::to_csv(
        &out.result.panel_rows,
        out.reference.area,
        out.reference.length,
        out.q,
    );
    r.panel_method = Some(columns_of(&panel)?);
    Ok(r)
}

/// The typed sweep of a call: `mesh` (a `Mesh` or a path), `alpha` × `beta` \[deg\] and the
/// keywords, built by the case files' builder ([`engine::jobs::keys::sweep`]); the `Mesh`'s
/// data when one was given.
fn sweep_spec(
    mesh: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(engine::jobs::sweep::SweepSpec, Option<Arc<LoadedMesh>>)> {
    let mut k = kw::keys("sweep", kwargs)?;
    kw::insert(&mut k, "alpha", alpha)?;
    kw::insert(&mut k, "beta", beta)?;
    refuse_outputs(&mut k)?;
    kw::build(mesh, k, engine::jobs::keys::sweep)
}

/// Options of the command line that a call does not take: its result holds the database.
fn refuse_outputs(k: &mut engine::jobs::keys::Keys) -> PyResult<()> {
    k.refuse(
        &["out", "plot", "format", "panel_out", "compare"],
        "the result holds the database (to_csv(), to_json(), to_pandas(), panel_method)",
    )
    .map_err(err)
}

thread_local! {
    /// The warnings of the job running on this thread, issued when it ends ([`run_job`]).
    static WARNINGS: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// A job's warnings (the mesh's; a Knudsen number below 10, where the panel method is not
/// valid), kept for [`run_job`] to issue as `fmfray.FmfrayWarning`s through Python's
/// `warnings` (shown once per call site by the default filter; silenced by a filter).
fn warn(echo: &engine::jobs::record::Echo<'_>) {
    WARNINGS.with(|w| w.borrow_mut().extend(echo.warnings()));
}

/// A job's progress for Python: the command line's bar on stderr with `progress=True`, else
/// nothing.
fn progress_of(progress: bool) -> engine::jobs::bar::StderrProgress {
    engine::jobs::bar::StderrProgress::new(!progress, str::to_string)
}

/// `fmfray sweep`: the attitude database of `mesh` (a `Mesh` or a path) over `alpha` × `beta`
/// \[deg\] (numbers, sequences/arrays, or `"start:end:step"`; default α −30:30:5, β 0) with
/// typed keywords: the flow (`model="cll"`, `alpha_n=0.5`, `speed_ratio=7.5`, `t_inf` \[K\],
/// `t_wall` \[K\], `materials={"array": {"accommodation": 0.9}}`, …), the reference (`aref`
/// \[m²\], `lref` \[m\], `ref_point=(x, y, z)` \[m, mesh frame\]), the atmosphere
/// (`altitude_km=300` or an array, `date`, `activity`, …), `hinges=[fmfray.Hinge(…)]`,
/// `shadow="raycast"`, `backend="cpu"`, `shard=(k, n)`. `progress=True` draws the command
/// line's progress bar on stderr. The GIL is released while it runs; the numbers are the
/// command line's, bit for bit.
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
    let (spec, loaded) = sweep_spec(mesh, alpha, beta, kwargs)?;
    let out = run_job(py, move || {
        let job = engine::jobs::sweep::SweepJob::new(spec, loaded.as_deref())?;
        warn(&job.echo());
        job.run(&progress_of(progress))
    })?;
    database_of("sweep", out.csv(), out.json().map_err(err)?, &out.inputs)
}

/// The typed TPMC run of a call: the sweep's keywords (default α 0, shadow raycast) and
/// `particles`, `seed`, `max_bounces`, `batches`, `injection` ([`engine::jobs::keys::tpmc`]).
fn tpmc_spec(
    mesh: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(engine::jobs::tpmc::TpmcSpec, Option<Arc<LoadedMesh>>)> {
    let mut k = kw::keys("tpmc", kwargs)?;
    kw::insert(&mut k, "alpha", alpha)?;
    kw::insert(&mut k, "beta", beta)?;
    refuse_outputs(&mut k)?;
    kw::build(mesh, k, engine::jobs::keys::tpmc)
}

/// `fmfray tpmc`: test-particle Monte Carlo (multiple reflections) with the same keywords as
/// `sweep` plus `particles`, `seed`, `max_bounces`, `batches`, `injection`; `shadow` (default
/// raycast) is the panel method's beside it. Columns are the sweep's plus `cd_err` … `cmz_err`
/// (1σ), `particles`, `rays`, `multi_hit_frac`, the CSV the command line writes;
/// `.panel_method` holds the panel method's rows at the same attitudes. The random streams are
/// keyed by (seed, attitude, particle): the same inputs give the same numbers as the command
/// line, bit for bit. The GIL is released while it runs.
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
    let (spec, loaded) = tpmc_spec(mesh, alpha, beta, kwargs)?;
    let out = run_job(py, move || {
        let job = engine::jobs::tpmc::TpmcJob::new(spec, loaded.as_deref())?;
        warn(&job.echo());
        job.run(&progress_of(progress))
    })?;
    tpmc_result(&out)
}

/// One task of a TPMC run whose particles are spread over workers (`fmfray.distributed`):
/// traces batches `first..end` (of `batches`) of every attitude (of part `shard` when given)
/// on the CPU engine and returns their raw sums as JSON (exact: shortest round-trip numbers).
/// The same keywords as `tpmc`; `backend="cpu"` is required.
#[pyfunction]
#[pyo3(signature = (mesh, first, end, alpha = None, beta = None, **kwargs))]
fn _tpmc_batches(
    py: Python<'_>,
    mesh: &Bound<'_, PyAny>,
    first: usize,
    end: usize,
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let (spec, loaded) = tpmc_spec(mesh, alpha, beta, kwargs)?;
    let sums = run_job(py, move || {
        engine::jobs::tpmc::TpmcJob::for_batches(spec, loaded.as_deref())?.trace_batches(first..end)
    })?;
    serde_json::to_string(&sums).map_err(err)
}

/// Joins the batch tasks of [`_tpmc_batches`] into the `tpmc` result of the same inputs, bit
/// for bit. `parts`: `(first, end, jsons)` per batch range, in any order, covering every batch
/// once; `jsons` the sums of the grid's parts (`shard` 1/N … N/N) in order, or of the whole
/// grid.
#[pyfunction]
#[pyo3(signature = (mesh, parts, alpha = None, beta = None, **kwargs))]
fn _tpmc_join(
    py: Python<'_>,
    mesh: &Bound<'_, PyAny>,
    parts: Vec<(usize, usize, Vec<String>)>,
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyResult_> {
    let (mut spec, loaded) = tpmc_spec(mesh, alpha, beta, kwargs)?;
    let attitudes = spec.grid.attitudes().len();
    let mut ranges = Vec::with_capacity(parts.len());
    for (first, end, jsons) in parts {
        let mut sums: Vec<engine::tpmc::BatchSums> = Vec::new();
        for json in jsons {
            let part: Vec<engine::tpmc::BatchSums> = serde_json::from_str(&json)
                .map_err(|e| err(format!("batch sums {first}..{end}: {e}")))?;
            sums.extend(part);
        }
        ranges.push((first..end, sums));
    }
    spec.batch_sums = Some(
        engine::tpmc::BatchSums::interleave(ranges, attitudes, spec.options.batches)
            .map_err(err)?,
    );
    let out = run_job(py, move || {
        engine::jobs::tpmc::TpmcJob::new(spec, loaded.as_deref())?.run(&engine::jobs::Quiet)
    })?;
    tpmc_result(&out)
}

/// `fmfray merge`: the whole run's result from the JSON of its parts (`Result.to_json()` of
/// runs with `shard="K/N"`, or the files `--shard … --format json` wrote), in any order; the
/// same checks and the same numbers as the command line (bit for bit the whole run's).
#[pyfunction]
fn merge(py: Python<'_>, parts: Vec<String>) -> PyResult<PyResult_> {
    let texts: Vec<(String, String)> = parts
        .into_iter()
        .enumerate()
        .map(|(i, t)| (format!("part {}", i + 1), t))
        .collect();
    let merged = py
        .detach(move || engine::jobs::merge::merge_output(&texts))
        .map_err(err)?;
    match &merged {
        engine::jobs::merge::Merged::Sweep(o) => {
            database_of("sweep", o.csv(), o.json().map_err(err)?, &o.inputs)
        }
        engine::jobs::merge::Merged::Tpmc(o) => tpmc_result(o),
    }
}

/// The keys of a call with the attitude `alpha`, `beta` \[deg\] (numbers) among them.
fn attitude_keys(
    command: &str,
    alpha: Option<f64>,
    beta: Option<f64>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<engine::jobs::keys::Keys> {
    use engine::jobs::keys::Value;
    let mut k = kw::keys(command, kwargs)?;
    for (name, v) in [("alpha", alpha), ("beta", beta)] {
        if let Some(x) = v {
            k.insert(name, Value::Float(x), None, false);
        }
    }
    Ok(k)
}

/// `fmfray panels`: per-panel fields of one attitude (`alpha`, `beta` \[deg\], numbers), as
/// a dict of NumPy arrays in triangle order: `cp`, `ctau` (pressure and shear coefficients,
/// panel-averaged), `lit_fraction`, `incidence_deg`, `material_id`, `area_m2`, and (M, 3)
/// arrays `force_per_area_body` and `force_per_area_mesh` (force per area over q, body / mesh
/// frame; Σ area × this = F/q), `centroid_body_m`, `normal_body`; with `altitude_km` also
/// `pressure_pa` and `shear_pa`. The same numbers as the cells of the command line's VTK file.
#[pyfunction]
#[pyo3(signature = (mesh, alpha = None, beta = None, progress = false, **kwargs))]
fn panels<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    alpha: Option<f64>,
    beta: Option<f64>,
    progress: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let _ = progress; // one attitude: nothing to show
    let mut k = attitude_keys("panels", alpha, beta, kwargs)?;
    refuse_outputs(&mut k)?;
    let (spec, loaded) = kw::build(mesh, k, engine::jobs::keys::fields)?;
    let (r, loaded_mesh) = run_job(py, move || {
        let mesh = match loaded {
            Some(l) => l,
            None => Arc::new(spec.mesh.load()?),
        };
        let job = engine::jobs::fields::FieldsJob::new(spec, Some(&mesh))?;
        warn(&job.echo("panels"));
        let r = job.run()?;
        Ok((r, mesh))
    })?;
    let d = PyDict::new(py);
    let scalars = |f: &dyn Fn(&engine::aero::PanelField) -> f64| -> Vec<f64> {
        r.fields.iter().map(f).collect()
    };
    let vectors = |v: Vec<glam::DVec3>| -> Bound<'py, PyArray2<f64>> {
        let n = v.len();
        let flat: Vec<f64> = v.iter().flat_map(|x| x.to_array()).collect();
        flat.into_pyarray(py)
            .reshape([n, 3])
            .expect("n × 3 elements")
    };
    let p = &loaded_mesh.panels.panels;
    d.set_item("cp", scalars(&|f| f.cp).into_pyarray(py))?;
    d.set_item("ctau", scalars(&|f| f.ctau).into_pyarray(py))?;
    d.set_item("lit_fraction", scalars(&|f| f.lit).into_pyarray(py))?;
    d.set_item(
        "incidence_deg",
        scalars(&|f| f.incidence_deg).into_pyarray(py),
    )?;
    d.set_item(
        "material_id",
        loaded_mesh
            .mesh
            .material
            .iter()
            .map(|&m| i64::from(m))
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item(
        "area_m2",
        p.iter()
            .map(|p| p.area)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item(
        "force_per_area_body",
        vectors(r.fields.iter().map(|f| f.force_per_area).collect()),
    )?;
    d.set_item(
        "force_per_area_mesh",
        vectors(
            r.fields
                .iter()
                .map(|f| engine::frames::body_to_mesh(f.force_per_area))
                .collect(),
        ),
    )?;
    d.set_item(
        "centroid_body_m",
        vectors(p.iter().map(|p| p.centroid).collect()),
    )?;
    d.set_item("normal_body", vectors(p.iter().map(|p| p.normal).collect()))?;
    if let Some(q) = r.q {
        d.set_item("pressure_pa", scalars(&|f| q * f.cp).into_pyarray(py))?;
        d.set_item("shear_pa", scalars(&|f| q * f.ctau).into_pyarray(py))?;
    }
    Ok(d)
}

/// `fmfray srp`: solar radiation pressure coefficients over the sunlight's direction of travel
/// `sun_alpha` × `sun_beta` \[deg\] (as the sweep's flow angles; default 0, 0), with
/// `specular`, `diffuse` (every material) and `materials={"NAME": {"specular": …, "diffuse":
/// …}}`, `shadow`, `shadow_samples`, `map_res`, `solar_flux` \[W/m²\], `distance_au`, `aref`,
/// `lref`, `ref_point`; the sweep's columns (`cd` along the light) and the forces \[N\] and
/// moments \[N·m\] at `P = Φ/c`. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (mesh, sun_alpha = None, sun_beta = None, progress = false, **kwargs))]
fn srp(
    py: Python<'_>,
    mesh: &Bound<'_, PyAny>,
    sun_alpha: Option<&Bound<'_, PyAny>>,
    sun_beta: Option<&Bound<'_, PyAny>>,
    progress: bool,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyResult_> {
    let mut k = kw::keys("srp", kwargs)?;
    kw::insert(&mut k, "sun_alpha", sun_alpha)?;
    kw::insert(&mut k, "sun_beta", sun_beta)?;
    refuse_outputs(&mut k)?;
    let (spec, loaded) = kw::build(mesh, k, engine::jobs::keys::srp)?;
    let out = run_job(py, move || {
        engine::jobs::srp::SrpJob::new(spec, loaded.as_deref())?.run(&progress_of(progress))
    })?;
    database_of("srp", out.csv(), out.json().map_err(err)?, &out.inputs)
}

/// `fmfray env`: the atmosphere (NRLMSISE-00) and flow at `altitude_km` \[km\] (a number, a
/// sequence or array, or `"start:end:step"`; `profile` is the same), with `date`, `lat`, `lon`
/// \[deg\], `f107`, `f107a`, `ap` or `activity`, `inclination`, `arg_latitude` \[deg\] and
/// `lref` \[m\] (the Knudsen number's length). Columns as `--format csv` (`altitude_km`,
/// `rho_kg_m3`, `t_k`, `s`, `q_pa`, `kn`, number densities \[1/m³\] and speed ratios per
/// species); `.inputs` holds `--format json`'s list of environments.
#[pyfunction]
#[pyo3(signature = (**kwargs))]
fn env(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<PyResult_> {
    let mut k = kw::keys("env", kwargs)?;
    k.refuse(
        &["format"],
        "the result holds the table (to_csv(), to_pandas(), inputs)",
    )
    .map_err(err)?;
    let spec = engine::jobs::keys::env(&mut k).map_err(err)?;
    k.finish().map_err(err)?;
    let out = run_job(py, move || engine::jobs::env::EnvJob::new(spec)?.run())?;
    let json = out.json().map_err(err)?;
    let list: serde_json::Value = serde_json::from_str(&json).map_err(err)?;
    result_of(out.csv(), json, &list)
}

/// A JSON document as a Python object (dicts, lists, numbers).
fn py_json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// The response's angles as a dict of arrays: `orbit`, `theta_deg`, `phi_deg`, `psi_deg`.
fn response_rows<'py>(
    py: Python<'py>,
    r: &engine::jobs::stability::ResponseOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let orbit: Vec<f64> = r.series(0).iter().map(|p| p.0).collect();
    d.set_item("orbit", orbit.into_pyarray(py))?;
    for (name, i) in [("theta_deg", 0), ("phi_deg", 2), ("psi_deg", 4)] {
        let v: Vec<f64> = r.series(i).iter().map(|p| p.1).collect();
        d.set_item(name, v.into_pyarray(py))?;
    }
    Ok(d)
}

/// `fmfray stability`: trim, stability derivatives \[1/rad\], the linear and Lyapunov
/// conditions and the verdict, as `--format json`'s document (a dict). Keywords: `inertia=(Ix,
/// Iy, Iz)` \[kg·m²\] and `cog=(x, y, z)` \[m, mesh frame\] (required), the flow and
/// atmosphere (`altitude_km=300`: without it, gravity gradient only), `aref`, `lref`, `shadow`,
/// `backend`; `cog_scan` (x positions \[m\]: a sequence, an array or `"x0:x1:dx"`);
/// `response=True` with `initial_deg`, `initial_rates` \[deg/orbit\], `orbits`,
/// `samples_per_orbit`, `q_orbit` integrates the linearised response (its multipliers under
/// `"response"`, its angles as arrays under `"response_rows"`). The GIL is released while it
/// runs.
#[pyfunction]
#[pyo3(signature = (mesh, **kwargs))]
fn stability<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut k = kw::keys("stability", kwargs)?;
    k.refuse(
        &["map", "cog_scan_plot", "response_plot", "format"],
        "the result is the document; plot it from its values",
    )
    .map_err(err)?;
    let (spec, loaded) = kw::build(mesh, k, engine::jobs::keys::stability)?;
    let out = run_job(py, move || {
        engine::jobs::stability::StabilityJob::new(spec, loaded.as_deref())?.run()
    })?;
    let doc = py_json(py, &out.doc())?;
    if let Some(r) = &out.response {
        doc.set_item("response_rows", response_rows(py, r)?)?;
    }
    Ok(doc)
}

/// `fmfray response`: the linearised attitude response of a given stiffness (no mesh):
/// `inertia=(Ix, Iy, Iz)` \[kg·m²\] (required), `a_p`, `a_y` (from `stability`), `initial_deg`
/// (θ, φ, ψ) \[deg\], `initial_rates` \[deg per orbit\], `orbits`, `samples_per_orbit`,
/// `q_orbit` (`"constant"` or `"day-night:R"`). A `Result` with the columns `orbit`,
/// `theta_deg`, `phi_deg`, `psi_deg` (the command line's CSV); `.inputs` holds the Floquet
/// multipliers.
#[pyfunction]
#[pyo3(signature = (**kwargs))]
fn response(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<PyResult_> {
    let mut k = kw::keys("response", kwargs)?;
    k.refuse(&["plot"], "the result holds the angles")
        .map_err(err)?;
    let spec = engine::jobs::keys::response(&mut k).map_err(err)?;
    k.finish().map_err(err)?;
    let r = run_job(py, move || {
        engine::jobs::stability::ResponseJob::new(spec)?.run()
    })?;
    let json = r.json();
    result_of(r.csv(), json.to_string(), &json)
}

/// `fmfray dumping`: the momentum each axis can dump per orbit by attitude offsets (or by
/// turning `arrays`), as `--format json`'s document (a dict). Keywords: `cog=(x, y, z)` \[m\]
/// and `altitude_km` (required), the flow and atmosphere, `aref`, `lref`, `shadow`, `backend`;
/// `offset_limit` \[deg\], `steps`, `mass` \[kg\] (ΔV per year), `arrays=[{"material":
/// "array", "axis": (0, 1, 0), "point": (0, 0, 0), "side": "y>0", "sense": -1}]` and
/// `array_limit` \[deg\]. `progress=True` draws the progress bar on stderr.
#[pyfunction]
#[pyo3(signature = (mesh, progress = false, **kwargs))]
fn dumping<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    progress: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut k = kw::keys("dumping", kwargs)?;
    k.refuse(&["format"], "the result is the document")
        .map_err(err)?;
    let (spec, loaded) = kw::build(mesh, k, engine::jobs::keys::dumping)?;
    let out = run_job(py, move || {
        engine::jobs::stability::DumpingJob::new(spec, loaded.as_deref())?
            .run(&progress_of(progress))
    })?;
    py_json(py, &out.doc())
}

/// `fmfray orbit`: one circular orbit with sun-tracking arrays, as `--format json`'s document (a
/// dict: `inputs`, `summary` — momentum per orbit, eclipse fraction, drag as flown and feathered,
/// the offsets' effect — and `points`, one dict per position). Keywords: `cog=(x, y, z)` \[m\],
/// `altitude_km`, `inclination` \[deg\], `date` (required), `ltan` \[h\] or `raan` \[deg\],
/// `track=[{"material": "array", "axis": (0, 1, 0), "point": (0, 0, 0), "side": "y>0"}, …]`,
/// `sun_face=(nx, ny, nz)` (mesh frame), `track_offset`, `roll_offset`, `pitch_offset`,
/// `yaw_offset` \[deg\], `night` (`"track"`, `"feather"`, `"hold"`), `positions`, and the flow
/// keywords. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (mesh, progress = false, **kwargs))]
fn orbit<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    progress: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    use engine::jobs::orbit::OrbitJob;
    let mut k = kw::keys("orbit", kwargs)?;
    refuse_outputs(&mut k)?;
    let (spec, loaded) = kw::build(mesh, k, engine::jobs::keys::orbit)?;
    let out = run_job(py, move || {
        OrbitJob::new(spec, loaded.as_deref())?.run(&progress_of(progress))
    })?;
    py_json(py, &out.doc())
}

/// `fmfray perigee`: one perigee pass of a transfer orbit, flown at the nominal attitude and along
/// the optimal manoeuvre (docs/physics.md §9.2), from `database` (a table JSON or a database CSV
/// with moments about the centre of mass). Keywords (units as the command line's): `inertia`
/// (Ixx, Iyy, Izz[, Ixy, Ixz, Iyz]) \[kg·m²\] (required), `perigee_km`, `apogee_km`,
/// `inclination`, `raan`, `arg_perigee` \[deg\], `ceiling_km`, `date`, `f107`, `f107a`, `ap`,
/// `wheels` (`"orthogonal"`, `"pyramid"`), `pyramid_deg`, `wheel_momentum` \[N·m·s\],
/// `wheel_torque` \[N·m\], `wheel_h0` (one per wheel), `cost` (`"final"`, `"integral"`,
/// `"peak"`, `"effort"`), `effort_weight`, `rate_max` \[deg/s\], `array` (`"fixed"`,
/// `"free"`), `array_angle`, `array_range=(lo, hi)` \[deg\], `array_rate` \[deg/s\],
/// `array_axis`, `sun_face` (mesh frame), `sun_max_deg`, `aero`, `gravity_gradient` (booleans),
/// `intervals`, `nodes`, `tol`, `max_iter`. A `Result` with the optimal history's columns (the
/// command line's CSV); `.to_json()` is `--format json`'s document (inputs, summary, rows).
/// `progress=True` prints the solver's iterations on stderr.
#[pyfunction]
#[pyo3(signature = (database, progress = false, **kwargs))]
fn perigee(
    py: Python<'_>,
    database: PathBuf,
    progress: bool,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyResult_> {
    use engine::jobs::perigee::PerigeeJob;
    let mut k = kw::keys("perigee", kwargs)?;
    refuse_outputs(&mut k)?;
    k.refuse(&["summary"], "the result's JSON holds the summary")
        .map_err(err)?;
    let s = engine::jobs::keys::perigee(database, &mut k).map_err(err)?;
    k.finish().map_err(err)?;
    let run = run_job(py, move || PerigeeJob::new(s)?.run(&progress_of(progress)))?;
    let doc = run.doc();
    result_of(run.csv(), doc.to_string(), &run.inputs)
}

/// `fmfray render`: a picture (PNG bytes) of one per-panel field at one attitude: `field`
/// (`"cp"`, `"ctau"`, `"lit"`, `"incidence"`, `"pressure"`, `"shear"`: the last two need
/// `altitude_km`), `view` (`"flow"`, `"+x"` … `"-z"`, or `(azimuth, elevation)` \[deg\], mesh
/// frame), `size` \[px\], `range=(lo, hi)` of the colour bar, `shade`, `edges`, and the keywords
/// of `panels`. `open("cp.png", "wb").write(fmfray.render(mesh, alpha=10))`.
#[pyfunction]
#[pyo3(signature = (mesh, alpha = None, beta = None, **kwargs))]
fn render<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    alpha: Option<f64>,
    beta: Option<f64>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let mut k = attitude_keys("render", alpha, beta, kwargs)?;
    k.refuse(
        &["out", "flat"],
        "the result is the PNG's bytes; shade=False draws flat colours",
    )
    .map_err(err)?;
    let (spec, loaded) = kw::build(mesh, k, engine::jobs::keys::render)?;
    let pic = run_job(py, move || {
        let job = engine::jobs::fields::RenderJob::new(spec, loaded.as_deref())?;
        warn(&job.fields().echo("render"));
        job.run()
    })?;
    Ok(PyBytes::new(py, &pic.png))
}

/// The size of a run, for splitting it into tasks (`fmfray.distributed`): the number of
/// attitudes of `command` (`sweep` or `tpmc`) over `alpha` × `beta` with the keywords, and its
/// TPMC batches (the `batches` keyword or its default). Nothing is loaded or run.
#[pyfunction]
#[pyo3(signature = (command, alpha = None, beta = None, **kwargs))]
fn _plan(
    py: Python<'_>,
    command: &str,
    alpha: Option<&Bound<'_, PyAny>>,
    beta: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(usize, usize)> {
    let placeholder = pyo3::types::PyString::new(py, "mesh");
    let mesh = placeholder.as_any();
    match command {
        "sweep" => {
            let (s, _) = sweep_spec(mesh, alpha, beta, kwargs)?;
            Ok((s.grid.attitudes().len(), 1))
        }
        "tpmc" => {
            let (s, _) = tpmc_spec(mesh, alpha, beta, kwargs)?;
            Ok((s.grid.attitudes().len(), s.options.batches))
        }
        _ => Err(Error::new_err(format!(
            "no plan for {command}: sweep or tpmc"
        ))),
    }
}

/// A smooth aerodynamic table (`fmfray table`): the coefficients over α, β (and one hinge) as
/// tensor not-a-knot cubic splines with analytic derivatives (docs/physics.md §9.4).
#[pyclass(name = "Table", module = "fmfray", frozen)]
struct PyTable(engine::table::AeroTable);

#[pymethods]
impl PyTable {
    /// Builds the table from a database of `sweep` or `tpmc` — a `Result` or the path of its
    /// CSV — over α × β or α × β × one hinge's `NAME_deg`, the grid complete.
    #[staticmethod]
    fn build(database: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(r) = database.cast::<PyResult_>() {
            return engine::table::AeroTable::from_database(&r.get().csv, "the Result")
                .map(Self)
                .map_err(err);
        }
        let path: PathBuf = database.extract().map_err(|_| {
            Error::new_err(format!(
                "invalid database = {}: a fmfray.Result of sweep or tpmc, or the path of its CSV",
                database.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        engine::jobs::table::build(&path).map(Self).map_err(err)
    }

    /// Reads a table written by `fmfray table build` or `Table.to_json()` (a path).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        engine::jobs::table::load(&path).map(Self).map_err(err)
    }

    /// The table as JSON text (`fmfray table build`'s file).
    fn to_json(&self) -> PyResult<String> {
        self.0.to_json().map_err(err)
    }

    /// The axes' names and knots [deg].
    #[getter]
    fn axes(&self) -> Vec<(String, Vec<f64>)> {
        self.0
            .axes
            .iter()
            .map(|a| (a.name.clone(), a.knots_deg.clone()))
            .collect()
    }

    /// Reference area \[m²\] of the coefficients.
    #[getter]
    fn aref_m2(&self) -> f64 {
        self.0.aref_m2
    }

    /// Reference length \[m\] of the coefficients.
    #[getter]
    fn lref_m(&self) -> f64 {
        self.0.lref_m
    }

    /// The coefficients and their derivatives per radian at points given in degrees (numbers or
    /// equal-length sequences/arrays; `hinge_deg` for a table with a hinge axis): a dict of arrays
    /// `cd` … `cmz` and `d{coefficient}_d{axis}` (e.g. `dcmy_dalpha`, per radian). Points outside
    /// the grid raise `fmfray.Error`.
    #[pyo3(signature = (alpha_deg, beta_deg, hinge_deg = None))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        alpha_deg: &Bound<'py, PyAny>,
        beta_deg: &Bound<'py, PyAny>,
        hinge_deg: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let vec = |v: &Bound<'py, PyAny>| -> PyResult<Vec<f64>> {
            match v.extract::<f64>() {
                Ok(x) => Ok(vec![x]),
                Err(_) => v.extract::<Vec<f64>>(),
            }
        };
        let mut cols = vec![vec(alpha_deg)?, vec(beta_deg)?];
        if let Some(h) = hinge_deg {
            cols.push(vec(h)?);
        }
        let n = cols.iter().map(Vec::len).max().unwrap_or(0);
        if cols.iter().any(|c| c.len() != n && c.len() != 1) {
            return Err(Error::new_err(
                "alpha_deg, beta_deg and hinge_deg: numbers or sequences of one length",
            ));
        }
        let names: Vec<String> = self
            .0
            .axes
            .iter()
            .map(|a| a.name.trim_end_matches("_deg").to_string())
            .collect();
        let mut values: Vec<Vec<f64>> = (0..9).map(|_| Vec::with_capacity(n)).collect();
        let mut grads: Vec<Vec<Vec<f64>>> = (0..names.len())
            .map(|_| (0..9).map(|_| Vec::with_capacity(n)).collect())
            .collect();
        for k in 0..n {
            let x: Vec<f64> = cols
                .iter()
                .map(|c| c[if c.len() == 1 { 0 } else { k }].to_radians())
                .collect();
            let v = self.0.eval(&x).map_err(err)?;
            for (c, val) in values.iter_mut().zip(v.values) {
                c.push(val);
            }
            for (g, gv) in grads.iter_mut().zip(&v.gradient) {
                for (c, val) in g.iter_mut().zip(gv) {
                    c.push(*val);
                }
            }
        }
        let d = PyDict::new(py);
        for (name, c) in engine::table::COLUMNS.iter().zip(values) {
            d.set_item(*name, c.into_pyarray(py))?;
        }
        for (axis, g) in names.iter().zip(grads) {
            for (name, c) in engine::table::COLUMNS.iter().zip(g) {
                d.set_item(format!("d{name}_d{axis}"), c.into_pyarray(py))?;
            }
        }
        Ok(d)
    }
}

/// The engine's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// The Earth as fmfray models it (docs/physics.md §8): equatorial radius \[m\] (WGS-84),
/// gravitational parameter \[m³/s²\], rotation rate \[rad/s\], and WGS-84's flattening.
#[pyfunction]
fn _earth() -> (f64, f64, f64, f64) {
    use engine::environment::{MU_EARTH, OMEGA_EARTH, R_EARTH};
    (R_EARTH, MU_EARTH, OMEGA_EARTH, 1.0 / 298.257_223_563)
}

/// Greenwich mean sidereal time \[rad\] at Julian Date `jd` (UT): `orbit::gmst`, Meeus eq. 12.4.
#[pyfunction]
fn _gmst(jd: f64) -> f64 {
    engine::orbit::gmst(jd)
}

#[pymodule]
#[pyo3(name = "_fmfray")]
fn fmfray(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // As the command line (src/main.rs): Mesa's Vulkan device-select layer prints "error:
    // XDG_RUNTIME_DIR is invalid" on headless machines without that variable; it only reorders
    // adapters, which fmfray chooses itself. Set at import, before any GPU probe.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    m.add("Error", m.py().get_type::<Error>())?;
    m.add("FmfrayWarning", m.py().get_type::<FmfrayWarning>())?;
    m.add_class::<PyMesh>()?;
    m.add_class::<PyResult_>()?;
    m.add_class::<PyTable>()?;
    m.add_class::<kw::PyHinge>()?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(tpmc, m)?)?;
    m.add_function(wrap_pyfunction!(panels, m)?)?;
    m.add_function(wrap_pyfunction!(env, m)?)?;
    m.add_function(wrap_pyfunction!(srp, m)?)?;
    m.add_function(wrap_pyfunction!(stability, m)?)?;
    m.add_function(wrap_pyfunction!(orbit, m)?)?;
    m.add_function(wrap_pyfunction!(response, m)?)?;
    m.add_function(wrap_pyfunction!(dumping, m)?)?;
    m.add_function(wrap_pyfunction!(perigee, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(_tpmc_batches, m)?)?;
    m.add_function(wrap_pyfunction!(_tpmc_join, m)?)?;
    m.add_function(wrap_pyfunction!(_plan, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(_earth, m)?)?;
    m.add_function(wrap_pyfunction!(_gmst, m)?)?;
    Ok(())
}
