//! `fmfray run CASE.toml`: the case's sections built into jobs by the library
//! ([`crate::jobs::case`]: keys are the jobs' field names, typed, as Python's keywords), their
//! output keys read into [`Outputs`], then each run by the same `run_*` as its command.

use super::args::{PlotArgs, RunArgs};
use super::Outputs;
use crate::error::{Error, Result};
use crate::jobs::case::{CaseJob, CaseSection};
use crate::jobs::keys::Value;
use std::path::{Path, PathBuf};

pub use crate::jobs::case::{plan, read_case, SECTIONS};

/// A section's [`Outputs`] from its output keys (files already resolved); `quiet` is the
/// command line's `-q`.
fn outputs(s: &CaseSection, quiet: bool) -> std::result::Result<Outputs, String> {
    let mut o = Outputs {
        format: if matches!(s.name, "stability" | "dumping") {
            "text"
        } else {
            "csv"
        }
        .into(),
        quiet,
        ..Outputs::default()
    };
    for (key, v) in &s.outputs {
        let file = || v.as_str().map(PathBuf::from);
        let flag = || match v {
            Value::Bool(b) => Ok(*b),
            v => Err(format!("invalid {key} = {v}: true or false")),
        };
        match key.as_str() {
            "out" => o.out = file(),
            "plot" => o.plot = file(),
            "panel_out" => o.panel_out = file(),
            "summary" => o.summary = file(),
            "map" => o.map = file(),
            "cog_scan_plot" => o.cog_scan_plot = file(),
            "response" => o.response = file(),
            "response_plot" => o.response_plot = file(),
            "format" => {
                o.format = v
                    .as_str()
                    .ok_or_else(|| format!("invalid format = {v}: a string"))?
                    .to_string()
            }
            "compare" => o.compare = flag()?,
            "timing" => o.timing = flag()?,
            _ => o.quiet |= flag()?,
        }
    }
    Ok(o)
}

pub(super) fn run_case(a: RunArgs) -> Result<()> {
    let table = read_case(&a.case)?;
    let out_dir = a.out_dir.clone().unwrap_or_else(|| PathBuf::from("."));
    // Build every section (and read its outputs) before running any, so a bad key fails
    // before work starts.
    let sections = crate::jobs::case::build(&a.case, &table, &out_dir)?;
    if a.dry_run {
        return super::emit(None, &crate::jobs::case::listing(&sections));
    }
    let mut runs = Vec::with_capacity(sections.len());
    for s in sections {
        let o = outputs(&s, a.quiet).map_err(|e| {
            Error::Output(format!("case file {}: [{}]: {e}", a.case.display(), s.name))
        })?;
        let o = Outputs {
            inputs: vec![a.case.clone()],
            ..o
        };
        runs.push((s.name, s.job, o));
    }
    // The output folder named by `--out-dir` is made when missing (its parent must exist).
    if let Some(dir) = &a.out_dir {
        if !dir.is_dir() {
            std::fs::create_dir(dir).map_err(|source| Error::Io {
                path: dir.clone(),
                source,
            })?;
        }
    }
    for (name, job, o) in runs {
        // The runners speak the command line's words; a case's errors name its keys.
        run(job, &o, &a.case).map_err(|e| {
            Error::Input(format!(
                "case file {}: [{name}]: {}",
                a.case.display(),
                super::flags::fields_text(&e.to_string())
            ))
        })?;
    }
    Ok(())
}

/// Runs one section's job with its outputs, as its command does.
fn run(job: CaseJob, o: &Outputs, case: &Path) -> Result<()> {
    let t0 = std::time::Instant::now();
    let out = o.out.as_deref().unwrap_or(Path::new(""));
    match job {
        CaseJob::Sweep(spec) => super::run_sweep(spec, o, t0)?,
        CaseJob::Tpmc(spec) => super::tpmc::run_tpmc(spec, o, t0)?,
        CaseJob::Panels(spec) => super::visual::run_panels(spec, Some(case), out, o.quiet)?,
        CaseJob::Render(spec) => super::visual::run_render(spec, Some(case), out, o.quiet)?,
        CaseJob::Stability(spec) => super::attitude::run_stability(spec, o)?,
        CaseJob::Dumping(spec) => super::attitude::run_dumping(spec, o)?,
        CaseJob::Orbit(spec) => super::attitude::run_orbit(spec, o)?,
        CaseJob::Srp(spec) => super::srp::run_srp(spec, o)?,
        CaseJob::Plot(p) => super::visual::plot(PlotArgs {
            database: p.database,
            out: out.to_path_buf(),
            title: p.title,
            size: p.size.unwrap_or_else(|| super::visual::PLOT_SIZE.into()),
            x: p.x.unwrap_or_else(|| super::visual::PLOT_X.into()),
        })?,
        CaseJob::Perigee(spec) => super::attitude::run_perigee(spec, o)?,
    }
    Ok(())
}
