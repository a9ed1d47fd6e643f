//! ADBSat-compatible MAT databases (`--format mat`, docs/guide.md "MATLAB and Octave").
//!
//! One variable, `aedb`, laid out as ADBSat's `toolbox/postpro/mergeAEDB.m` makes it, so that
//! the scripts written for ADBSat's databases run on fmfray's unchanged:
//!
//! * `aoa`, `aos`: `meshgrid` matrices \[rad\], rows over α, columns over β (the grid's distinct
//!   angles, sorted, as `mergeAEDB` sorts them);
//! * `aero.Cf_wX … Cf_wZ`: force coefficients in wind axes with ADBSat's signs
//!   (`Cf_wX = −C_D`, `Cf_wY = C_S`, `Cf_wZ = −C_L`); `aero.Cf_fX … Cf_fZ` in flight axes
//!   (x aft, y right, z up: `(−C_x, C_y, −C_z)`); `aero.Cm_BX … Cm_BZ` body-axis moment
//!   coefficients about the run's reference point (`C_l, C_m, C_n`);
//! * `solar.Cf_sX … Cf_sZ`, `solar.Cm_sBX … Cm_sBZ`: the same for sunlight (`fmfray srp`),
//!   NaN in a gas database, as `mergeAEDB` writes them without solar data (and `aero` is NaN in
//!   an `srp` database);
//! * `AreaProj` \[m²\] (lit projected area), `AreaRef` \[m²\], `LenRef` \[m\];
//! * `param_eq`: the run's inputs under ADBSat's names ([`param_eq`]).
//!
//! fmfray's own extras are in `aedb.fmfray` ([`aedb`]): the angles in degrees, the reference
//! point, the outer dimensions, 1 σ errors and counts of TPMC, the panel method beside TPMC,
//! per-altitude environments and the inputs record as JSON text. A database over hinge angles
//! or several altitudes has one array dimension per outer column after α and β
//! (`Cf_wX(i, j, k, …)`, the columns in the CSV's order), `aedb.fmfray.dims` naming them.
//!
//! The values are the CSV's bit for bit: signs flip exactly and degrees become radians by one
//! multiplication by `π/180`, as MATLAB's `deg2rad`. The file is built in memory (compressed
//! MAT v7 through matrw), read back once as a check, and written by `write_atomic`.

use crate::error::{Error, Result};
use matrw::interface::types::compressed_array::CompressedArray;
use matrw::{CellArray, MatFile, MatVariable, MatlabType, NumericArray, Structure};

/// What the loads of a database are: the gas's (`sweep`, `tpmc`) or sunlight's (`srp`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loads {
    /// Aerodynamic coefficients: `aedb.aero`.
    Aero,
    /// Solar radiation pressure coefficients: `aedb.solar`.
    Solar,
}

/// A database table as its CSV has it: column names and one array per column.
#[derive(Clone, Copy)]
pub struct Table<'a> {
    /// Column names, in the CSV's order.
    pub names: &'a [String],
    /// One array per column.
    pub columns: &'a [Vec<f64>],
}

impl<'a> Table<'a> {
    fn get(&self, name: &str) -> Option<&'a [f64]> {
        let k = self.names.iter().position(|n| n == name)?;
        Some(self.columns[k].as_slice())
    }

    fn need(&self, name: &str) -> Result<&'a [f64]> {
        self.get(name).ok_or_else(|| {
            Error::Output(format!(
                "the database has no column {name}: not a sweep, tpmc or srp database"
            ))
        })
    }

    fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
}

/// Where each row goes in the arrays: the distinct angles and outer values, sorted, and the
/// column-major linear index of each row.
struct Layout {
    alpha: Vec<f64>,
    beta: Vec<f64>,
    dims: Vec<(String, Vec<f64>)>,
    shape: Vec<usize>,
    index: Vec<usize>,
}

/// The distinct values of `v`, sorted (`−0` as `0`).
fn distinct(v: &[f64]) -> Vec<f64> {
    let mut u: Vec<f64> = v.iter().map(|x| x + 0.0).collect();
    u.sort_by(f64::total_cmp);
    u.dedup();
    u
}

fn position(list: &[f64], x: f64) -> usize {
    list.partition_point(|v| v.total_cmp(&(x + 0.0)).is_lt())
}

impl Layout {
    /// The layout of `t`'s rows: α, β, then the outer columns (those before `alpha_deg`).
    fn of(t: &Table) -> Result<Self> {
        let (alpha_deg, beta_deg) = (t.need("alpha_deg")?, t.need("beta_deg")?);
        let (alpha, beta) = (distinct(alpha_deg), distinct(beta_deg));
        let (na, nb) = (alpha.len(), beta.len());
        let first = t.names.iter().position(|n| n == "alpha_deg").unwrap_or(0);
        let outer: Vec<(&String, &[f64])> = t.names[..first]
            .iter()
            .zip(&t.columns[..first])
            .map(|(n, c)| (n, c.as_slice()))
            .collect();
        let dims: Vec<(String, Vec<f64>)> = outer
            .iter()
            .map(|(n, c)| (n.to_string(), distinct(c)))
            .collect();
        let mut shape = vec![na, nb];
        shape.extend(dims.iter().map(|(_, v)| v.len()));
        let total: usize = shape.iter().product();
        let mut seen = vec![false; total];
        let mut index = Vec::with_capacity(t.rows());
        for i in 0..t.rows() {
            let mut at = position(&alpha, alpha_deg[i]) + na * position(&beta, beta_deg[i]);
            let mut stride = na * nb;
            for ((_, c), (_, values)) in outer.iter().zip(&dims) {
                at += stride * position(values, c[i]);
                stride *= values.len();
            }
            if std::mem::replace(&mut seen[at], true) {
                let at_outer: String = outer
                    .iter()
                    .map(|(n, c)| format!(", {n} {}", c[i]))
                    .collect();
                return Err(Error::Output(format!(
                    "`format` mat stores each attitude once on a full α × β grid (ADBSat's meshgrid), \
                     but the rows give α {}°, β {}°{at_outer} twice: give each angle once",
                    alpha_deg[i], beta_deg[i]
                )));
            }
            index.push(at);
        }
        if index.len() != total {
            let sizes: String = dims
                .iter()
                .map(|(n, v)| format!(" × {} of {n}", v.len()))
                .collect();
            return Err(Error::Output(format!(
                "`format` mat stores a full grid ({na} values of α × {nb} of β{sizes}), but the rows hold {} \
                 of its {total} attitudes: write a whole run (merge the parts of a sharded run first)",
                index.len()
            )));
        }
        Ok(Self {
            alpha,
            beta,
            dims,
            shape,
            index,
        })
    }

    /// The array of a per-row column times `sign` (±1: exact), in place.
    fn array(&self, column: &[f64], sign: f64) -> MatVariable {
        let mut v = vec![f64::NAN; self.index.len()];
        for (x, &at) in column.iter().zip(&self.index) {
            v[at] = sign * x;
        }
        numeric(self.shape.clone(), v)
    }

    /// An all-NaN array of the database's shape.
    fn nan(&self) -> MatVariable {
        numeric(self.shape.clone(), vec![f64::NAN; self.index.len()])
    }

    /// `[aos, aoa] = meshgrid(aos_u, aoa_u)` \[rad\].
    fn meshgrids(&self) -> (MatVariable, MatVariable) {
        let (na, nb) = (self.alpha.len(), self.beta.len());
        let (mut aoa, mut aos) = (Vec::with_capacity(na * nb), Vec::with_capacity(na * nb));
        for b in &self.beta {
            for a in &self.alpha {
                aoa.push(a.to_radians());
                aos.push(b.to_radians());
            }
        }
        (numeric(vec![na, nb], aoa), numeric(vec![na, nb], aos))
    }
}

fn numeric(dim: Vec<usize>, v: Vec<f64>) -> MatVariable {
    let dim = if v.is_empty() { vec![0, 0] } else { dim };
    MatVariable::NumericArray(
        NumericArray::new(dim, MatlabType::F64(v), None).expect("dimensions match the values"),
    )
}

fn scalar(x: f64) -> MatVariable {
    numeric(vec![1, 1], vec![x])
}

fn row_vector(v: Vec<f64>) -> MatVariable {
    let n = v.len();
    numeric(vec![1, n], v)
}

/// A character row vector of ASCII text (anything else escaped as JSON `\uXXXX`, which
/// MATLAB's `jsondecode` and Python's `json` read back).
fn text(s: &str) -> MatVariable {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_ascii() {
            out.push(c);
        } else {
            let mut units = [0u16; 2];
            for u in c.encode_utf16(&mut units) {
                out.push_str(&format!("\\u{u:04x}"));
            }
        }
    }
    let n = out.len();
    MatVariable::NumericArray(
        NumericArray::new(vec![1, n], MatlabType::from(out.as_str()), None)
            .expect("one character per value"),
    )
}

fn cell_row(items: Vec<MatVariable>) -> MatVariable {
    let n = items.len();
    MatVariable::CellArray(CellArray::new(vec![1, n], items).expect("one cell per item"))
}

fn structure(fields: Vec<(&str, MatVariable)>) -> MatVariable {
    MatVariable::Structure(Structure::new(
        fields
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
    ))
}

/// ADBSat's aerodynamic fields (`mergeAEDB.m`) as (field, CSV column, sign): wind-axis forces
/// (`calc_coeff.m`: `Cf_w = L_wb C_B`, whose x axis points upstream: `Cf_wX = −C_D`,
/// `Cf_wZ = −C_L`), flight-axis forces (`Cf_f = L_fb C_B`, `L_fb = diag(−1, 1, −1)`) and
/// body-axis moments about the reference point.
pub const AERO_FIELDS: [(&str, &str, f64); 9] = [
    ("Cf_wX", "cd", -1.0),
    ("Cf_wY", "cs", 1.0),
    ("Cf_wZ", "cl", -1.0),
    ("Cf_fX", "cx", -1.0),
    ("Cf_fY", "cy", 1.0),
    ("Cf_fZ", "cz", -1.0),
    ("Cm_BX", "cmx", 1.0),
    ("Cm_BY", "cmy", 1.0),
    ("Cm_BZ", "cmz", 1.0),
];

/// ADBSat's solar fields (`mergeAEDB.m`) as (field, CSV column, sign): the light's wind-axis
/// forces (`Cf_s = L_wg C_s,G`) and body-axis moments (`Cm_S = L_bg C_ms,G`).
pub const SOLAR_FIELDS: [(&str, &str, f64); 6] = [
    ("Cf_sX", "cd", -1.0),
    ("Cf_sY", "cs", 1.0),
    ("Cf_sZ", "cl", -1.0),
    ("Cm_sBX", "cmx", 1.0),
    ("Cm_sBY", "cmy", 1.0),
    ("Cm_sBZ", "cmz", 1.0),
];

/// ADBSat's name of a GSI model (`coeff_<name>.m`); fmfray's for the one ADBSat lacks.
fn adbsat_model(name: &str) -> &str {
    match name {
        "schaaf-chambre" => "schaaf",
        "storch" => "storchHyp",
        "dria" => "DRIA",
        "cll" => "CLL",
        other => other,
    }
}

/// `param_eq`: the run's inputs under ADBSat's names, from the inputs record. Gas databases:
/// `gsi_model`, the accommodation parameters ADBSat's model reads (`alpha`; `sigmaN`, `sigmaT`;
/// `alphaN`, `sigmaT`) and `Tw` \[K\], one value per material in the inputs' order (ADBSat's
/// per-material vectors); `accom_model` (`goodman`, `SESAM`) when one set `alpha`; the free
/// stream's `Tinf` \[K\], `s`, `mmean` \[g/mol\], `Rmean = R/mmean` \[J/(kg·K)\] and
/// `vth = sqrt(2 Rmean Tinf)` \[m/s\]; with an atmosphere (the first altitude's), `rho` in
/// MATLAB's `atmosnrlmsise00` order (number densities of He, O, N₂, O₂, Ar \[m⁻³\], total mass
/// density \[kg/m³\], H, N, anomalous O \[m⁻³\]), `Texo` \[K\] and `vinf` \[m/s\] (the speed
/// relative to the atmosphere). `srp`: `sol_cR` (specular) and `sol_cD` (diffuse) per material.
pub fn param_eq(inputs: &serde_json::Value, loads: Loads) -> MatVariable {
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let mut f: Vec<(&str, MatVariable)> = Vec::new();
    if loads == Loads::Solar {
        let optical = inputs["optical"].as_array().cloned().unwrap_or_default();
        let per = |key: &str| row_vector(optical.iter().map(|m| num(&m[key])).collect());
        f.push(("sol_cR", per("specular")));
        f.push(("sol_cD", per("diffuse")));
        return structure(f);
    }
    let model = inputs["model"].as_str().unwrap_or("");
    f.push(("gsi_model", text(adbsat_model(model))));
    let materials: Vec<serde_json::Value> = inputs["materials"]
        .as_array()
        .map(|m| m.iter().map(|p| p[1].clone()).collect())
        .unwrap_or_default();
    let per = |key: &str| row_vector(materials.iter().map(|m| num(&m[key])).collect());
    let keys: &[(&str, &str)] = match model {
        "maxwell" | "sentman" | "cook" | "dria" => &[("alpha", "accommodation")],
        "schaaf-chambre" | "storch" => &[("sigmaN", "sigma_n"), ("sigmaT", "sigma_t")],
        "cll" => &[("alphaN", "alpha_n"), ("sigmaT", "sigma_t")],
        "schamberg" => &[("alpha", "accommodation"), ("nu", "nu"), ("phi0", "phi0")],
        _ => &[],
    };
    for (name, key) in keys {
        f.push((name, per(key)));
    }
    if let Some(m) = inputs["accommodation_model"].as_str() {
        let name = if m.starts_with("SESAM") {
            "SESAM"
        } else {
            "goodman"
        };
        f.push(("accom_model", text(name)));
    }
    f.push(("Tw", per("wall_temperature")));
    let fs = &inputs["free_stream"];
    let (t, mmean) = (num(&fs["temperature"]), num(&fs["molar_mass"]));
    let rmean = crate::gsi::R_UNIVERSAL * 1e3 / mmean;
    f.push(("Tinf", scalar(t)));
    f.push(("s", scalar(num(&fs["speed_ratio"]))));
    f.push(("mmean", scalar(mmean)));
    f.push(("Rmean", scalar(rmean)));
    f.push(("vth", scalar((2.0 * rmean * t).sqrt())));
    let env = &inputs["environment"];
    if env.is_object() {
        let constituents = env["constituents"].as_array().cloned().unwrap_or_default();
        let n = |name: &str| {
            constituents
                .iter()
                .find(|c| c["name"] == name)
                .map_or(0.0, |c| num(&c["number_density"]))
        };
        let rho = vec![
            n("He"),
            n("O"),
            n("N2"),
            n("O2"),
            n("Ar"),
            num(&env["density"]),
            n("H"),
            n("N"),
            n("AnO"),
        ];
        f.push(("rho", row_vector(rho)));
        f.push(("Texo", scalar(num(&env["exospheric_temperature"]))));
        f.push(("vinf", scalar(num(&env["relative_speed"]))));
    }
    structure(f)
}

/// The `aedb` variable ([module docs](self)) of the database `table` (the CSV's columns) that
/// `command` (`sweep`, `tpmc`, `srp`) wrote, with `panel` the panel method's columns beside
/// TPMC (row for row) and `inputs` its inputs record.
pub fn aedb(
    command: &str,
    table: Table,
    panel: Option<Table>,
    inputs: &serde_json::Value,
) -> Result<MatVariable> {
    let l = Layout::of(&table)?;
    let (aoa, aos) = l.meshgrids();
    let loads = if command == "srp" {
        Loads::Solar
    } else {
        Loads::Aero
    };
    let signed = |t: &Table, column: &str, sign: f64| -> Result<MatVariable> {
        Ok(l.array(t.need(column)?, sign))
    };
    let group = |fields: &[(&'static str, &str, f64)], of: Loads| -> Result<MatVariable> {
        let mut out = Vec::with_capacity(fields.len());
        for &(name, column, sign) in fields {
            out.push((
                name,
                if of == loads {
                    signed(&table, column, sign)?
                } else {
                    l.nan()
                },
            ));
        }
        Ok(structure(out))
    };
    let aero = group(&AERO_FIELDS, Loads::Aero)?;
    let solar = group(&SOLAR_FIELDS, Loads::Solar)?;
    let mut extras: Vec<(&str, MatVariable)> = vec![
        ("version", text(env!("CARGO_PKG_VERSION"))),
        ("command", text(command)),
        ("alpha_deg", row_vector(l.alpha.clone())),
        ("beta_deg", row_vector(l.beta.clone())),
        (
            "ref_point_m",
            row_vector(
                inputs["reference_point_mesh_m"]
                    .as_array()
                    .map(|p| p.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
                    .unwrap_or_else(|| reference_point(inputs)),
            ),
        ),
        (
            "dims",
            structure(vec![
                (
                    "names",
                    cell_row(l.dims.iter().map(|(n, _)| text(n)).collect()),
                ),
                (
                    "values",
                    cell_row(l.dims.iter().map(|(_, v)| row_vector(v.clone())).collect()),
                ),
            ]),
        ),
    ];
    let q = match loads {
        Loads::Aero => inputs["environment"]["dynamic_pressure"].as_f64(),
        Loads::Solar => inputs["pressure_pa"].as_f64(),
    };
    if let Some(q) = q {
        extras.push(("q_pa", scalar(q)));
    }
    let env_columns = ["rho_kg_m3", "t_inf_k", "s", "q_pa"];
    if let (Some(alt), true) = (
        table.get("altitude_km"),
        env_columns.iter().all(|c| table.get(c).is_some()),
    ) {
        // One value per altitude: the first row of each.
        let altitudes = distinct(alt);
        let mut fields = vec![("altitude_km", row_vector(altitudes.clone()))];
        for c in env_columns {
            let column = table.need(c)?;
            let per: Vec<f64> = altitudes
                .iter()
                .map(|h| column[alt.iter().position(|x| x == h).unwrap_or(0)])
                .collect();
            fields.push((c, row_vector(per)));
        }
        extras.push(("env", structure(fields)));
    }
    if command == "tpmc" {
        let mut err = Vec::with_capacity(AERO_FIELDS.len());
        for &(name, column, _) in &AERO_FIELDS {
            err.push((name, l.array(table.need(&format!("{column}_err"))?, 1.0)));
        }
        extras.push(("err", structure(err)));
        for c in ["particles", "rays", "multi_hit_frac"] {
            extras.push((c, l.array(table.need(c)?, 1.0)));
        }
        if let Some(p) = &panel {
            let mut fields = Vec::with_capacity(AERO_FIELDS.len() + 1);
            for &(name, column, sign) in &AERO_FIELDS {
                fields.push((name, signed(p, column, sign)?));
            }
            fields.push(("AreaProj", l.array(p.need("aproj_m2")?, 1.0)));
            extras.push(("panel", structure(fields)));
        }
    }
    let inputs_text = serde_json::to_string(inputs).map_err(|e| Error::Output(e.to_string()))?;
    extras.push(("inputs", text(&inputs_text)));
    let first =
        |c: &str| -> Result<f64> { Ok(table.need(c)?.first().copied().unwrap_or(f64::NAN)) };
    Ok(structure(vec![
        ("aoa", aoa),
        ("aos", aos),
        ("AreaRef", scalar(first("aref_m2")?)),
        ("LenRef", scalar(first("lref_m")?)),
        ("AreaProj", l.array(table.need("aproj_m2")?, 1.0)),
        ("aero", aero),
        ("solar", solar),
        ("param_eq", param_eq(inputs, loads)),
        ("fmfray", structure(extras)),
    ]))
}

/// The MAT file of [`aedb`]: the variable `aedb`, compressed MAT v7.
pub fn aedb_bytes(
    command: &str,
    table: Table,
    panel: Option<Table>,
    inputs: &serde_json::Value,
) -> Result<Vec<u8>> {
    mat_bytes(vec![("aedb", aedb(command, table, panel, inputs)?)])
}

/// [`aedb_bytes`] of a database as its CSV text (`panel_csv`: the panel method's beside TPMC).
pub fn aedb_of_csv(
    command: &str,
    csv: &str,
    panel_csv: Option<&str>,
    inputs: &serde_json::Value,
) -> Result<Vec<u8>> {
    let columns_of = |text| crate::input::DatabaseText::parse(text, "the database")?.columns();
    let (names, columns) = columns_of(csv)?;
    let panel = panel_csv.map(columns_of).transpose()?;
    aedb_bytes(
        command,
        Table {
            names: &names,
            columns: &columns,
        },
        panel
            .as_ref()
            .map(|(names, columns)| Table { names, columns }),
        inputs,
    )
}

/// The reference point in the mesh frame from the record's body-frame point (`y`, `z`
/// negated), for records without `reference_point_mesh_m`.
fn reference_point(inputs: &serde_json::Value) -> Vec<f64> {
    let p = &inputs["reference"]["point_body"];
    let g = |i: usize| p[i].as_f64().unwrap_or(f64::NAN);
    vec![g(0), -g(1), -g(2)]
}

/// The 116-byte descriptive text of the header: fixed, so that one run's file is the same
/// bytes every time (matrw writes the clock there).
const HEADER_TEXT: &str = concat!(
    "MATLAB 5.0 MAT-file, Platform: GLNXA64, Created by: fmfray ",
    env!("CARGO_PKG_VERSION")
);

/// A MAT v7 file of `vars` (each compressed), in memory, read back once as a check.
pub fn mat_bytes(vars: Vec<(&str, MatVariable)>) -> Result<Vec<u8>> {
    use binrw::BinWrite;
    let names: Vec<String> = vars.iter().map(|(n, _)| n.to_string()).collect();
    let mut file = MatFile::new();
    for (name, v) in vars {
        file.insert(
            name,
            MatVariable::Compressed(CompressedArray { value: Box::new(v) }),
        );
    }
    let bad = |e: String| Error::Output(format!("encoding the MAT file: {e}"));
    let header =
        matrw::parser::header::MatFileHeader::new(matrw::parser::header::MatFileVerFlag::V7);
    let mut out = std::io::Cursor::new(Vec::new());
    header
        .write_options(&mut out, binrw::Endian::Little, ())
        .map_err(|e| bad(e.to_string()))?;
    matrw::parser::v7::matfile7::MatFile7::from(file)
        .write_options(&mut out, binrw::Endian::Little, ())
        .map_err(|e| bad(e.to_string()))?;
    let mut bytes = out.into_inner();
    if bytes.len() < 128 || !bytes.starts_with(b"MATLAB 5.0 MAT-file") {
        return Err(bad("the header was not written".into()));
    }
    let mut head = HEADER_TEXT.as_bytes().to_vec();
    head.resize(116, b' ');
    bytes[..116].copy_from_slice(&head);
    let back = matrw::load_matfile_from_u8(&bytes).map_err(|e| bad(format!("{e:?}")))?;
    if let Some(n) = names.iter().find(|n| !back.contains(n)) {
        return Err(bad(format!("the variable {n} did not read back")));
    }
    Ok(bytes)
}
