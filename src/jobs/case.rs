//! Case files (`fmfray run CASE.toml`): one file holds the jobs of `sweep`, `tpmc`, `panels`, `render`,
//! `stability`, `dumping`, `orbit`, `srp`, `plot` and `perigee`, so a run is reproducible from
//! one file.
//!
//! Each section (`[sweep]`, `[tpmc]`, …) is one job, built from its keys by the same builders
//! as Python's keywords ([`crate::jobs::keys`]): keys are the job's field names (`t_inf`,
//! `ref_point = [0.1, 0, 0]`, `materials = {array = {accommodation = 0.9}}`,
//! `hinges = [{name = "wing", …}]`), typed values, no command line in between. Top-level keys
//! are shared: each goes to every mesh section whose job takes it (`aref` reaches `sweep` and
//! `tpmc`, not `panels`); a section's own key overrides it, and a section key its job does not
//! take is an error naming the keys it does. What a section writes is given by the output keys
//! (`out`, `plot`, `format`, `panel_out`, `compare`, `timing`, `summary`, `map`,
//! `cog_scan_plot`, `response` (a CSV path, which also asks for the response),
//! `response_plot`, `quiet`). `mesh` is relative to the case file's folder; output paths and the
//! `[plot]`/`[perigee]` `database` are relative to the output folder (`--out-dir`).
//! Sections run in the order of [`SECTIONS`]; every one is built (and its keys checked) before
//! any runs. JSON outputs of `sweep` and `tpmc` record the case (`inputs.case`: file and
//! contents). Keys may be written with `-` for `_` (`speed-ratio`).

use super::keys::{self, Keys, Value};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The commands a case may hold, in the order they run.
pub const SECTIONS: [&str; 10] = [
    "sweep",
    "tpmc",
    "panels",
    "render",
    "stability",
    "dumping",
    "orbit",
    "srp",
    "plot",
    "perigee",
];

/// Keys that say what a section writes or prints, not what its job is: the files first.
pub const OUTPUT_KEYS: [&str; 12] = [
    "out",
    "plot",
    "panel_out",
    "summary",
    "map",
    "cog_scan_plot",
    "response",
    "response_plot",
    "format",
    "compare",
    "timing",
    "quiet",
];

/// Whether output key `key` names a file (relative to the output folder): the first eight of
/// [`OUTPUT_KEYS`].
fn is_file(key: &str) -> bool {
    OUTPUT_KEYS[..8].contains(&key)
}

/// Keys of the command line that a case writes another way.
const RENAMED: [(&str, &str); 8] = [
    (
        "material",
        "materials = {NAME = {accommodation = 0.9}} (in [srp]: {NAME = {specular = 0.05, diffuse = 0.15}})",
    ),
    (
        "hinge",
        "hinges = [{name = \"wing\", material = \"array\", axis = [0, 1, 0], point = [0, 0, 0], angles = \"-90:90:15\"}]",
    ),
    ("hinge_angles", "the angles of each of hinges = [{…, angles = \"-90:90:15\"}]"),
    (
        "array",
        "in [dumping], arrays = [{material = \"array\", axis = [0, 1, 0], point = [0, 0, 0]}] (in [perigee], array = \"fixed\" or \"free\")",
    ),
    ("no_aero", "aero = false"),
    ("no_gravity_gradient", "gravity_gradient = false"),
    ("flat", "shade = false"),
    ("case_file", "nothing: a case records itself"),
];

fn case_error(path: &Path, what: impl std::fmt::Display) -> Error {
    Error::Output(format!("case file {}: {what}", path.display()))
}

pub use super::record::read_case;

/// One section's job.
pub enum CaseJob {
    /// `[sweep]`.
    Sweep(super::sweep::SweepSpec),
    /// `[tpmc]`.
    Tpmc(super::tpmc::TpmcSpec),
    /// `[panels]`.
    Panels(super::fields::FieldsSpec),
    /// `[render]`.
    Render(super::fields::RenderSpec),
    /// `[stability]`.
    Stability(super::stability::StabilitySpec),
    /// `[dumping]`.
    Dumping(super::stability::DumpingSpec),
    /// `[orbit]`.
    Orbit(super::orbit::OrbitSpec),
    /// `[srp]`.
    Srp(super::srp::SrpSpec),
    /// `[plot]`: a picture of a database (no job: the command line draws it).
    Plot(PlotSpec),
    /// `[perigee]`.
    Perigee(super::perigee::PerigeeSpec),
}

/// `[plot]`: the database to draw (`database`, under the output folder), `title`, `size`
/// (`"WIDTHxHEIGHT"`), `x` (the dimension along the x axis).
#[derive(Clone, Debug)]
pub struct PlotSpec {
    /// The database CSV.
    pub database: PathBuf,
    /// The title (default: the file's name).
    pub title: Option<String>,
    /// `WIDTHxHEIGHT` in pixels.
    pub size: Option<String>,
    /// The x-axis column.
    pub x: Option<String>,
}

/// A built section: its job, its output keys (file names resolved under the output folder),
/// and what it was given ([`listing`]).
pub struct CaseSection {
    /// The section (`sweep`, …).
    pub name: &'static str,
    /// Its job, checked as far as keys go (the job's constructor checks the rest).
    pub job: CaseJob,
    /// Its output keys (`out`, `plot`, `format`, …), files as full paths.
    pub outputs: Vec<(String, Value)>,
    listing: Vec<String>,
}

fn resolve(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// Named values, in order.
type Named = Vec<(String, Value)>;

/// A section's output keys with its files resolved under `out_dir`, and `response` as a flag
/// for the job (a CSV path asks for the response too).
fn resolve_outputs(
    given: &[(String, Value)],
    out_dir: &Path,
) -> std::result::Result<(Named, Option<bool>), String> {
    let mut out = Vec::with_capacity(given.len());
    let mut response = None;
    for (key, v) in given {
        if !is_file(key) {
            out.push((key.clone(), v.clone()));
            continue;
        }
        match v {
            Value::Bool(b) if key == "response" => {
                response = Some(*b);
                continue;
            }
            Value::Str(p) => {
                if key == "response" {
                    response = Some(true);
                }
                let p = resolve(out_dir, Path::new(p));
                out.push((key.clone(), Value::Str(p.display().to_string())));
            }
            v => return Err(format!("invalid {key} = {}: a file name", v)),
        }
    }
    Ok((out, response))
}

/// The job of section `name` from its keys (`path`: the mesh, or the database of `[plot]` and
/// `[perigee]`).
fn build_job(name: &str, path: PathBuf, k: &mut Keys, case_path: &Path) -> Result<CaseJob> {
    let case = Some(case_path.to_path_buf());
    Ok(match name {
        "sweep" => {
            let mut s = keys::sweep(keys::mesh(path, k)?, k)?;
            s.case_file = case;
            CaseJob::Sweep(s)
        }
        "tpmc" => {
            let mut s = keys::tpmc(keys::mesh(path, k)?, k)?;
            s.case_file = case;
            CaseJob::Tpmc(s)
        }
        "panels" => CaseJob::Panels(keys::fields(keys::mesh(path, k)?, k)?),
        "render" => CaseJob::Render(keys::render(keys::mesh(path, k)?, k)?),
        "stability" => CaseJob::Stability(keys::stability(keys::mesh(path, k)?, k)?),
        "dumping" => CaseJob::Dumping(keys::dumping(keys::mesh(path, k)?, k)?),
        "orbit" => CaseJob::Orbit(keys::orbit(keys::mesh(path, k)?, k)?),
        "srp" => CaseJob::Srp(keys::srp(keys::mesh(path, k)?, k)?),
        "perigee" => CaseJob::Perigee(keys::perigee(path, k)?),
        _ => CaseJob::Plot(PlotSpec {
            database: path,
            title: k.string("title")?,
            size: k.string("size")?,
            x: k.string("x")?,
        }),
    })
}

/// Every key a top-level key may be: the fields of the mesh sections' jobs (found by building
/// each from nothing but its required keys, so the list is the builders' own).
fn vocabulary() -> Vec<&'static str> {
    let mut names = vec!["mesh"];
    let three = Value::List(vec![Value::Int(1); 3]);
    for name in SECTIONS
        .iter()
        .filter(|s| !matches!(**s, "plot" | "perigee"))
    {
        let mut k = Keys::new("", "key");
        k.insert("cog", three.clone(), None, false);
        k.insert("inertia", three.clone(), None, false);
        let _ = build_job(name, PathBuf::new(), &mut k, Path::new(""));
        names.extend(k.taken());
    }
    names
}

/// Builds one section from the shared keys and its own.
fn section(
    case_path: &Path,
    name: &'static str,
    shared: &[(String, Value)],
    own: &toml::Table,
    out_dir: &Path,
) -> Result<CaseSection> {
    let err = |what: String| case_error(case_path, format!("[{name}]: {what}"));
    let reads_database = matches!(name, "plot" | "perigee");
    // The shared keys offered: none to the sections that read a database; `srp`'s `materials`
    // hold optical properties, so a shared `materials` (the gas's) is not offered to it.
    let offered: Vec<&(String, Value)> = shared
        .iter()
        .filter(|(key, _)| !(reads_database || name == "srp" && key == "materials"))
        .collect();
    let own: Vec<(String, Value)> = own
        .iter()
        .map(|(k, v)| (k.replace('-', "_"), Value::from_toml(v)))
        .collect();
    let mut k = Keys::new(format!("[{name}]"), "key");
    for (key, v) in &offered {
        k.insert(key, v.clone(), None, true);
    }
    let mut given_outputs = Vec::new();
    for (key, v) in &own {
        if let Some((_, how)) = RENAMED.iter().find(|(old, _)| old == key) {
            if !(name == "perigee" && key == "array") {
                return Err(err(format!("'{key}' is written {how} in a case file")));
            }
        }
        if OUTPUT_KEYS.contains(&key.as_str()) {
            given_outputs.push((key.clone(), v.clone()));
        } else {
            k.insert(key, v.clone(), None, false);
        }
    }
    let (outputs, response) = resolve_outputs(&given_outputs, out_dir).map_err(err)?;
    if let Some(r) = response {
        k.insert("response", Value::Bool(r), None, false);
    }
    let positional = if reads_database { "database" } else { "mesh" };
    let path = match k.take(positional) {
        Some(Value::Str(p)) => resolve(
            if reads_database {
                out_dir
            } else {
                case_path.parent().unwrap_or(Path::new("."))
            },
            Path::new(&p),
        ),
        Some(v) => return Err(err(format!("invalid {positional} = {v}: a file name"))),
        None => {
            return Err(err(format!(
                "needs '{positional}' (in the section{})",
                if reads_database {
                    ""
                } else {
                    " or at the top level"
                }
            )))
        }
    };
    let job = build_job(name, path.clone(), &mut k, case_path).map_err(|e| err(e.to_string()))?;
    if matches!(name, "panels" | "render" | "plot") && !outputs.iter().any(|(k, _)| k == "out") {
        return Err(err(format!(
            "needs 'out' (the {})",
            match name {
                "panels" => ".vtu or .vtk file",
                "render" => ".png picture",
                _ => "picture: .png or .svg",
            }
        )));
    }
    let taken = k.taken().to_vec();
    k.finish().map_err(|e| err(e.to_string()))?;
    // What the job was given: the shared keys it took, its own, then the outputs (resolved).
    let mut listing = vec![format!("  {positional} = {:?}", path.display().to_string())];
    for (key, v) in offered {
        if key != "mesh" && taken.contains(&key.as_str()) && !own.iter().any(|(o, _)| o == key) {
            listing.push(format!("  {key} = {v}   # shared"));
        }
    }
    for (key, v) in &own {
        if key != positional && !outputs.iter().any(|(o, _)| o == key) {
            listing.push(format!("  {key} = {v}"));
        }
    }
    listing.extend(outputs.iter().map(|(key, v)| format!("  {key} = {v}")));
    Ok(CaseSection {
        name,
        job,
        outputs,
        listing,
    })
}

/// Builds every section of the case at `case_path` (its table `table`; output files under
/// `out_dir`), checking every key; nothing is loaded or run.
pub fn build(case_path: &Path, table: &toml::Table, out_dir: &Path) -> Result<Vec<CaseSection>> {
    let mut shared: Vec<(String, Value)> = Vec::new();
    let known = vocabulary();
    for (k, v) in table {
        let key = k.replace('-', "_");
        if SECTIONS.contains(&key.as_str()) {
            if !v.is_table() {
                return Err(case_error(
                    case_path,
                    format!("'{k}' is a section: write [{k}] and its keys below it"),
                ));
            }
        } else if v.is_table() && !known.contains(&key.as_str()) {
            return Err(case_error(
                case_path,
                format!(
                    "unknown section [{k}]: expected one of [{}]",
                    SECTIONS.join("], [")
                ),
            ));
        } else {
            if let Some((_, how)) = RENAMED.iter().find(|(old, _)| *old == key) {
                return Err(case_error(
                    case_path,
                    format!("'{key}' is written {how} in a case file"),
                ));
            }
            if OUTPUT_KEYS.contains(&key.as_str()) {
                return Err(case_error(
                    case_path,
                    format!("'{key}' says what a section writes: put it in the section"),
                ));
            }
            // A top-level key no job has is a mistake; one only absent sections take is not.
            if !known.contains(&key.as_str()) {
                return Err(case_error(
                    case_path,
                    format!(
                        "unknown key '{key}': no job takes it (the keys are the jobs' fields: docs/guide.md, \"Case files\")"
                    ),
                ));
            }
            shared.push((key, Value::from_toml(v)));
        }
    }
    let mut sections = Vec::new();
    for name in SECTIONS {
        let Some(toml::Value::Table(own)) = table.get(name) else {
            continue;
        };
        sections.push(section(case_path, name, &shared, own, out_dir)?);
    }
    if sections.is_empty() {
        return Err(case_error(
            case_path,
            format!(
                "no command to run: add a [{}] section",
                SECTIONS.join("], [")
            ),
        ));
    }
    Ok(sections)
}

/// What each section's job is given, as `--dry-run` prints it: a `[section]` line, then its
/// keys (the shared ones it takes marked `# shared`; paths resolved), sections apart by a
/// blank line.
pub fn listing(sections: &[CaseSection]) -> String {
    sections
        .iter()
        .map(|s| format!("[{}]\n{}\n", s.name, s.listing.join("\n")))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Builds every section of the case `table` read from `case_path` (every key checked, nothing
/// run) and lists what each job is given ([`listing`]); output paths under `out_dir`.
pub fn plan(case_path: &Path, table: &toml::Table, out_dir: &Path) -> Result<String> {
    Ok(listing(&build(case_path, table, out_dir)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan_of(text: &str) -> Result<String> {
        let table: toml::Table = text.parse().unwrap();
        plan(Path::new("/cases/c.toml"), &table, Path::new("/out"))
    }

    #[test]
    fn shared_keys_reach_the_jobs_that_take_them() {
        let p = plan_of(
            "mesh = \"m.obj\"\naref = 2.0\nref_point = [0.1, 0, 0]\n\
             [sweep]\nalpha = [0, 5]\nout = \"db.csv\"\n\
             [panels]\nout = \"p.vtu\"\n\
             [stability]\ncog = [0, 0, 0]\ninertia = [1, 2, 3]\nresponse = \"r.csv\"\n",
        )
        .unwrap();
        let sections: Vec<&str> = p.split("\n\n").collect();
        assert!(sections[0].contains("aref = 2   # shared"), "{p}");
        assert!(sections[0].contains("out = \"/out/db.csv\""), "{p}");
        assert!(!sections[1].contains("aref"), "panels takes no aref: {p}");
        assert!(sections[1].contains("mesh = \"/cases/m.obj\""), "{p}");
        assert!(
            !sections[2].contains("ref_point"),
            "stability takes cog: {p}"
        );
        assert!(sections[2].contains("response = \"/out/r.csv\""), "{p}");
        // Every top-level key a job has is known, one no job has is not.
        let known = vocabulary();
        for k in [
            "t_inf",
            "materials",
            "hinges",
            "cog",
            "track",
            "particles",
            "sun_alpha",
        ] {
            assert!(known.contains(&k), "{k}");
        }
        let e = plan_of("mesh = \"m.obj\"\nparticle = 5\n[sweep]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown key 'particle'"), "{e}");
        let e = plan_of("mesh = \"m.obj\"\n[sweep]\nt_inf = \"hot\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("[sweep]: invalid t_inf = \"hot\": a number"),
            "{e}"
        );
    }
}
