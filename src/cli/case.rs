//! `fmfray run CASE.toml`: a case file holds every option of `sweep`, `tpmc`, `panels`,
//! `render`, `stability`, `dumping`, `orbit`, `srp` and `plot`, so a run is reproducible from one file.
//!
//! Top-level keys are shared by every mesh command (all but `plot`) that has such an option; a
//! table per command (`[sweep]`, `[tpmc]`, `[panels]`, `[render]`, `[stability]`, `[dumping]`,
//! `[orbit]`, `[srp]`, `[plot]`) adds or overrides keys for that command and makes it run, in that order. Keys are the long option names (`model`,
//! `speed-ratio` or `speed_ratio`, …): `true` gives a flag, arrays repeat the option (`material`)
//! or, for `alpha`/`beta`, list the angles. The case expands to ordinary command lines parsed by
//! the same clap definitions as the command line, so every option works and none is
//! re-implemented. `mesh` is relative to the case file's folder; output paths (`out`, `plot`,
//! `panel-out`) and the `[plot]` `database` are relative to `--out-dir` (default: the current
//! folder). JSON outputs record the case (`inputs.case`: file and contents).

use super::args::{Cli, RunArgs};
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

/// Keys naming output (or `[plot]` input) files, resolved against the output folder.
const OUTPUT_KEYS: [&str; 5] = ["out", "plot", "panel-out", "database", "summary"];

fn case_error(path: &Path, what: impl std::fmt::Display) -> Error {
    Error::Output(format!("case file {}: {what}", path.display()))
}

pub use crate::jobs::record::read_case;

fn value_text(path: &Path, key: &str, v: &toml::Value) -> Result<String> {
    Ok(match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => f.to_string(),
        toml::Value::Array(a) if matches!(key, "alpha" | "beta" | "sun-alpha" | "sun-beta") => a
            .iter()
            .map(|x| value_text(path, key, x))
            .collect::<Result<Vec<_>>>()?
            .join(","),
        _ => {
            return Err(case_error(
                path,
                format!("key '{key}': expected a string, number, boolean or (for repeated options) an array, got {v}"),
            ))
        }
    })
}

/// The command lines a case expands to (each starting with the program name).
pub fn expand(case_path: &Path, table: &toml::Table, out_dir: &Path) -> Result<Vec<Vec<String>>> {
    let case_dir = case_path.parent().unwrap_or(Path::new("."));
    let mut shared: Vec<(String, toml::Value)> = Vec::new();
    for (k, v) in table {
        let key = k.replace('_', "-");
        if v.is_table() {
            if !SECTIONS.contains(&key.as_str()) {
                return Err(case_error(
                    case_path,
                    format!(
                        "unknown section [{k}]: expected one of [{}]",
                        SECTIONS.join("], ["),
                    ),
                ));
            }
        } else {
            shared.push((key, v.clone()));
        }
    }
    for (k, _) in &shared {
        if k != "mesh"
            && !SECTIONS
                .iter()
                .filter(|c| !matches!(**c, "plot" | "perigee"))
                .any(|c| long_options(c).contains(k))
        {
            return Err(case_error(
                case_path,
                format!(
                    "unknown key '{k}': no command has an option --{k} (see fmfray sweep --help)"
                ),
            ));
        }
    }
    let mut lines = Vec::new();
    for section in SECTIONS {
        let Some(toml::Value::Table(sec)) = table.get(section) else {
            continue;
        };
        // Shared keys go to the mesh commands that have such an option (e.g. `aref` reaches
        // `sweep` and `tpmc` but not `panels`); section keys always go, so clap names any typo.
        let accepted = long_options(section);
        // `[plot]` and `[perigee]` read a database, not the mesh: no shared keys.
        let mut keys: Vec<(String, toml::Value)> = if matches!(section, "plot" | "perigee") {
            Vec::new()
        } else {
            // `srp`'s `material` holds optical properties, not the gas's: a shared `material`
            // is the gas's and stays out of `[srp]` (give its own in the section).
            shared
                .iter()
                .filter(|(k, _)| k == "mesh" || accepted.contains(k))
                .filter(|(k, _)| !(section == "srp" && k == "material"))
                .cloned()
                .collect()
        };
        for (k, v) in sec {
            let key = k.replace('_', "-");
            keys.retain(|(s, _)| *s != key);
            keys.push((key, v.clone()));
        }
        let positional = if matches!(section, "plot" | "perigee") {
            "database"
        } else {
            "mesh"
        };
        let Some(pos) = keys.iter().position(|(k, _)| k == positional) else {
            return Err(case_error(
                case_path,
                format!("[{section}] needs '{positional}' (in the section or, for mesh, at the top level)"),
            ));
        };
        let (_, pv) = keys.remove(pos);
        let pv = PathBuf::from(value_text(case_path, positional, &pv)?);
        let base = if positional == "mesh" {
            case_dir
        } else {
            out_dir
        };
        let mut argv = vec![
            "fmfray".to_string(),
            section.to_string(),
            resolve(base, &pv),
        ];
        for (k, v) in keys {
            match v {
                toml::Value::Boolean(true) => argv.push(format!("--{k}")),
                toml::Value::Boolean(false) => {}
                toml::Value::Array(items)
                    if !matches!(k.as_str(), "alpha" | "beta" | "sun-alpha" | "sun-beta") =>
                {
                    for item in &items {
                        argv.push(format!("--{k}"));
                        argv.push(value_text(case_path, &k, item)?);
                    }
                }
                v => {
                    let mut text = value_text(case_path, &k, &v)?;
                    if OUTPUT_KEYS.contains(&k.as_str()) {
                        text = resolve(out_dir, Path::new(&text));
                    }
                    argv.push(format!("--{k}"));
                    argv.push(text);
                }
            }
        }
        if matches!(section, "sweep" | "tpmc" | "panels") {
            argv.push("--case-file".into());
            argv.push(case_path.display().to_string());
        }
        lines.push(argv);
    }
    if lines.is_empty() {
        return Err(case_error(
            case_path,
            format!(
                "no command to run: add a [{}] section",
                SECTIONS.join("], [")
            ),
        ));
    }
    Ok(lines)
}

/// The long option names of a command, from the same clap definitions the command line uses.
fn long_options(command: &str) -> Vec<String> {
    use clap::CommandFactory;
    let cli = Cli::command();
    // The global options (`--quiet`) belong to every command.
    let global: Vec<String> = cli
        .get_arguments()
        .filter(|a| a.is_global_set())
        .filter_map(|a| a.get_long().map(str::to_string))
        .collect();
    cli.find_subcommand(command)
        .map(|c| {
            c.get_arguments()
                .filter_map(|a| a.get_long().map(str::to_string))
                .chain(global)
                .collect()
        })
        .unwrap_or_default()
}

fn resolve(base: &Path, p: &Path) -> String {
    if p.is_absolute() {
        p.display().to_string()
    } else {
        base.join(p).display().to_string()
    }
}

/// Quotes an argument for the `--dry-run` listing when the shell would split it.
fn quote(a: &str) -> String {
    if a.is_empty() || a.contains(|c: char| c.is_whitespace() || "'\"$`\\*?;&|<>()".contains(c)) {
        format!("'{}'", a.replace('\'', r"'\''"))
    } else {
        a.to_string()
    }
}

pub(super) fn run_case(a: RunArgs) -> Result<()> {
    use clap::Parser;
    let table = read_case(&a.case)?;
    let out_dir = a.out_dir.clone().unwrap_or_else(|| PathBuf::from("."));
    let mut lines = expand(&a.case, &table, &out_dir)?;
    if a.quiet {
        // Global: every command takes it.
        for l in lines.iter_mut() {
            if !l.iter().any(|x| x == "--quiet") {
                l.push("--quiet".into());
            }
        }
    }
    // Parse every command before running any, so a bad key fails before work starts.
    let mut parsed = Vec::new();
    for argv in &lines {
        let cli = Cli::try_parse_from(argv).map_err(|e| {
            case_error(
                &a.case,
                format!(
                    "[{}]: {}",
                    argv[1],
                    e.render().to_string().trim_end().replace("\n\n", "\n")
                ),
            )
        })?;
        parsed.push(cli);
    }
    if a.dry_run {
        let text: String = lines
            .iter()
            .map(|l| l.iter().map(|x| quote(x)).collect::<Vec<_>>().join(" ") + "\n")
            .collect();
        return super::emit(None, &text);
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
    for cli in parsed {
        super::run(cli)?;
    }
    Ok(())
}
