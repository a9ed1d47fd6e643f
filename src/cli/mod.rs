//! The command-line interface: flags → checked configuration → run. Results go to stdout or
//! `--out`; inputs, warnings, progress and timing go to stderr.

pub mod args;
pub mod attitude;
pub mod case;
pub mod config;
pub mod env;
pub mod flags;
pub mod srp;
pub mod tpmc;
pub mod visual;

use crate::database::AngleGrid;
use crate::error::{Error, Result};
use crate::mesh::generate;
use crate::output::write_atomic;
use args::{Cli, Command, InfoArgs, MeshGenArgs, SweepArgs};
use std::io::Write;
use std::time::Instant;

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    dispatch(cli).map_err(flags::rename)
}

fn dispatch(cli: Cli) -> Result<()> {
    // `-q/--quiet` is global: every command takes it. Commands whose stderr holds only results,
    // warnings and errors (info, env, plot, bench-shadow, stability, table eval) have
    // nothing for it to silence.
    let quiet = cli.quiet;
    match cli.command {
        Command::Info(a) => info(a),
        Command::Sweep(mut a) => {
            a.quiet = quiet;
            sweep(*a)
        }
        Command::Mesh(mut a) => {
            a.quiet = quiet;
            mesh_gen(a)
        }
        Command::BenchShadow(a) => bench_shadow(*a),
        Command::Env(a) => env::env_command(a),
        Command::Stability(a) => attitude::stability(*a),
        Command::Response(mut a) => {
            a.quiet = quiet;
            attitude::response(a)
        }
        Command::Dumping(mut a) => {
            a.quiet = quiet;
            attitude::dumping(*a)
        }
        Command::Orbit(mut a) => {
            a.quiet = quiet;
            attitude::orbit(*a)
        }
        Command::Tpmc(mut a) => {
            a.quiet = quiet;
            tpmc::tpmc(*a)
        }
        Command::Panels(mut a) => {
            a.at.quiet = quiet;
            visual::panels(*a)
        }
        Command::Srp(mut a) => {
            a.quiet = quiet;
            srp::srp(*a)
        }
        Command::Plot(a) => visual::plot(a),
        Command::Merge(a) => merge(a),
        Command::Table(t) => match t {
            args::TableCommand::Build(a) => table_build(a, quiet),
            args::TableCommand::Eval(a) => table_eval(a),
        },
        Command::Perigee(mut a) => {
            a.quiet = quiet;
            attitude::perigee(*a)
        }
        Command::Render(mut a) => {
            a.at.quiet = quiet;
            visual::render(*a)
        }
        Command::Run(mut a) => {
            a.quiet = quiet;
            case::run_case(a)
        }
    }
}

/// True when `path` ends in `.ext` (any case).
fn has_extension(path: &std::path::Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Writes `bytes` to stdout.
pub(crate) fn emit_bytes(bytes: &[u8]) -> Result<()> {
    let mut so = std::io::stdout().lock();
    so.write_all(bytes)
        .and_then(|_| so.flush())
        .map_err(|source| Error::Io {
            path: "<stdout>".into(),
            source,
        })
}

pub(crate) fn emit(out: Option<&std::path::Path>, text: &str) -> Result<()> {
    match out {
        Some(p) => write_atomic(p, text.as_bytes()),
        None => {
            let mut so = std::io::stdout().lock();
            so.write_all(text.as_bytes())
                .and_then(|_| so.flush())
                .map_err(|source| Error::Io {
                    path: "<stdout>".into(),
                    source,
                })
        }
    }
}

fn info(a: InfoArgs) -> Result<()> {
    // No panels: `info` needs the checks only (panels would double the memory of a large mesh).
    let (_, report, timing) = crate::mesh::load_timed(&a.mesh.mesh, &a.mesh.options())?;
    if a.timing {
        eprintln!(
            "timing: load {:.3} s = read {:.3} s + parse {:.3} s + weld {:.3} s + checks {:.3} s",
            timing.total_s, timing.read_s, timing.parse_s, timing.weld_s, timing.checks_s
        );
    }
    let r = &report;
    let text = match a.format.as_str() {
        "json" => serde_json::to_string_pretty(r).map_err(|e| Error::Output(e.to_string()))? + "\n",
        "text" => r.text(&a.mesh.mesh),
        other => return Err(Error::parameter("--format", other, "text or json")),
    };
    emit(None, &text)
}

/// `--format` of a database command: csv, json or mat (ADBSat's AEDB, a binary file: it needs
/// `out`, the `--out` file).
pub(crate) fn check_database_format(format: &str, out: Option<&std::path::Path>) -> Result<()> {
    match format {
        "csv" | "json" => Ok(()),
        "mat" if out.is_some() => Ok(()),
        "mat" => Err(Error::Output(
            "--format mat writes a binary MAT file: give --out FILE.mat".into(),
        )),
        _ => Err(Error::parameter("--format", format, "csv, json or mat")),
    }
}

/// The outputs of a database command, checked before any work: `--format` (csv or json),
/// `--out`, `--plot` (.png or .svg), the per-panel file `--panel-out` and the JSON
/// `--summary`, one file each and none of them `input` (the mesh or table read) or another
/// input of the run ([`Outputs::inputs`]).
pub(crate) fn check_database_outputs(o: &Outputs, input: &std::path::Path) -> Result<()> {
    check_database_format(&o.format, o.out.as_deref())?;
    let mut inputs = vec![input];
    inputs.extend(o.inputs.iter().map(|p| p.as_path()));
    crate::output::check_outputs(
        &[
            ("--out", o.out.as_deref()),
            ("--plot", o.plot.as_deref()),
            ("--panel-out", o.panel_out.as_deref()),
            ("--summary", o.summary.as_deref()),
        ],
        Some(&o.format),
        &inputs,
    )?;
    if let Some(p) = &o.plot {
        use crate::plot::ImageFormat;
        ImageFormat::of(p, "--plot", &[ImageFormat::Png, ImageFormat::Svg])?;
    }
    if let Some(p) = &o.summary {
        crate::output::check_extension("--summary", p, &["json"], "the JSON summary")?;
    }
    Ok(())
}

pub use crate::jobs::record::Echo;
pub use crate::jobs::sweep::SweepOutput;

/// The command line's [`crate::jobs::Progress`]: the bar on stderr (silent with `quiet`), notes
/// in its words (fields renamed to flags).
pub fn progress(quiet: bool) -> crate::jobs::bar::StderrProgress {
    crate::jobs::bar::StderrProgress::new(quiet, flags::rename_text)
}

/// The typed sweep these flags give: texts parsed (`--alpha`, `--beta`, `--ref-point`,
/// `--hinge`, `--material`, …), degrees kept for the grid's columns; the job checks the rest.
pub fn sweep_spec(a: &SweepArgs) -> Result<crate::jobs::sweep::SweepSpec> {
    Ok(crate::jobs::sweep::SweepSpec {
        mesh: a.mesh.input(),
        flow: a.flow.inputs()?,
        reference: a.reference.inputs()?,
        atmosphere: a.env.atmosphere()?,
        grid: AngleGrid::parse(&a.alpha, &a.beta)?,
        hinges: config::hinge_inputs(&a.hinges.hinge, &a.hinges.hinge_angles)?,
        shadow: a.shadows.shadow.parse()?,
        shadow_options: a.shadows.options(),
        backend: a.backend.parse()?,
        shard: a.shard.as_deref().map(str::parse).transpose()?,
        case_file: None,
    })
}

/// What a command writes and prints: the command line's output flags, or a case section's
/// output keys (`out`, `plot`, `format`, …; [`case`]). Each command reads the ones it has.
#[derive(Clone, Debug, Default)]
pub struct Outputs {
    /// `--format` (each command's default when built from its flags).
    pub format: String,
    /// `--out`.
    pub out: Option<std::path::PathBuf>,
    /// `--plot`.
    pub plot: Option<std::path::PathBuf>,
    /// `--panel-out`.
    pub panel_out: Option<std::path::PathBuf>,
    /// `--summary` (perigee).
    pub summary: Option<std::path::PathBuf>,
    /// `--map` (stability).
    pub map: Option<std::path::PathBuf>,
    /// `--cog-scan-plot` (stability).
    pub cog_scan_plot: Option<std::path::PathBuf>,
    /// `--response FILE.csv` (stability).
    pub response: Option<std::path::PathBuf>,
    /// `--response-plot` (stability).
    pub response_plot: Option<std::path::PathBuf>,
    /// `--compare` (tpmc).
    pub compare: bool,
    /// `--timing` (sweep).
    pub timing: bool,
    /// `-q/--quiet`.
    pub quiet: bool,
    /// Inputs beside the job's own mesh or table that no output may replace (the case file of
    /// `fmfray run`).
    pub inputs: Vec<std::path::PathBuf>,
}

/// Sets up and runs `sweep` ([`crate::jobs::sweep::SweepJob`]) without writing anything, with
/// the input echo and progress on stderr unless `o.quiet`. Output paths are checked up front.
/// Errors in the command line's words.
pub fn sweep_output(spec: crate::jobs::sweep::SweepSpec, o: &Outputs) -> Result<SweepOutput> {
    let run = || -> Result<SweepOutput> {
        check_database_outputs(o, &spec.mesh.path)?;
        if spec.shard.is_some() {
            for (flag, given) in [
                ("--plot", o.plot.is_some()),
                ("--format mat", o.format == "mat"),
            ] {
                if given {
                    return Err(per_part(flag));
                }
            }
        }
        let job = crate::jobs::sweep::SweepJob::new(spec, None)?;
        print_notices(&job.setup().notices, o.quiet);
        echo_inputs(&job.echo(), o.quiet);
        if !o.quiet {
            if let Some(hs) = job.spec().atmosphere.several_altitudes() {
                eprintln!(
                    "  altitudes [km]: {} (the environment above is the first's; each is computed the same way)",
                    hs.iter().map(|h| h.to_string()).collect::<Vec<_>>().join(", ")
                );
            }
            for h in &job.setup().hinges.0 {
                eprintln!(
                    "  hinge {}: {} panels about {:?} through {:?} m (body frame), angles [deg]: {}",
                    h.name,
                    h.drive.panels.len(),
                    h.drive.axis.to_array(),
                    h.drive.point.to_array(),
                    h.angles_deg
                        .iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
        job.run(&progress(o.quiet))
    };
    run().map_err(flags::rename)
}

/// A job's notices (the backend chosen and why) on stderr in the command line's words, unless
/// `quiet`.
pub(crate) fn print_notices(notices: &[String], quiet: bool) {
    if !quiet {
        for n in notices {
            eprintln!("fmfray: {}", flags::rename_text(n));
        }
    }
}

/// An output that a part of a sharded run cannot have.
fn per_part(flag: &str) -> Error {
    Error::parameter(
        flag,
        "given with --shard",
        "no per-part outputs: merge the parts (fmfray merge) first",
    )
}

fn table_build(a: args::TableBuildArgs, quiet: bool) -> Result<()> {
    crate::output::check_outputs(&[("--out", Some(&a.out))], None, &[&a.database])?;
    crate::output::check_extension("--out", &a.out, &["json"], "the table (JSON)")?;
    let t = crate::jobs::table::build(&a.database)?;
    write_atomic(&a.out, t.to_json()?.as_bytes())?;
    if quiet {
        return Ok(());
    }
    eprintln!(
        "table: {} over {} written to {}",
        t.values.len(),
        t.axes
            .iter()
            .map(|x| format!("{} ({} values)", x.name, x.knots.len()))
            .collect::<Vec<_>>()
            .join(" × "),
        a.out.display()
    );
    Ok(())
}

fn table_eval(a: args::TableEvalArgs) -> Result<()> {
    let t = crate::jobs::table::load(&a.table)?;
    let angles = |flag: &str, s: &str| crate::database::parse_angles(flag, s);
    let hinge = a
        .hinge
        .as_deref()
        .map(|h| angles("--hinge", h))
        .transpose()?;
    let csv = crate::jobs::table::eval_csv(
        &t,
        &angles("--alpha", &a.alpha)?,
        &angles("--beta", &a.beta)?,
        hinge.as_deref(),
    )
    .map_err(flags::rename)?;
    emit(None, &csv)
}

/// `fmfray merge`: reads the parts and writes [`merge_output`]'s database.
fn merge(a: args::MergeArgs) -> Result<()> {
    check_database_format(&a.format, a.out.as_deref())?;
    let parts: Vec<&std::path::Path> = a.parts.iter().map(|p| p.as_path()).collect();
    crate::output::check_outputs(&[("--out", a.out.as_deref())], Some(&a.format), &parts)?;
    let mut texts = Vec::with_capacity(a.parts.len());
    for path in &a.parts {
        texts.push((
            path.display().to_string(),
            crate::input::read_text(path, "database part", 16 << 30)?,
        ));
    }
    let merged = merge_output(&texts).map_err(flags::rename)?;
    let bytes = match a.format.as_str() {
        "csv" => merged.csv().into_bytes(),
        "mat" => merged.mat()?,
        _ => merged.json()?.into_bytes(),
    };
    match &a.out {
        Some(p) => write_atomic(p, &bytes),
        None => emit_bytes(&bytes),
    }
}

pub use crate::jobs::merge::{merge_output, Merged};

fn sweep(a: SweepArgs) -> Result<()> {
    let t0 = Instant::now();
    let spec = sweep_spec(&a).map_err(flags::rename)?;
    run_sweep(
        spec,
        &Outputs {
            format: a.format.clone(),
            out: a.out.clone(),
            plot: a.plot.clone(),
            timing: a.timing,
            quiet: a.quiet,
            ..Outputs::default()
        },
        t0,
    )
}

/// Runs a sweep and writes its outputs; `t0` is when the command began (its timing line).
fn run_sweep(spec: crate::jobs::sweep::SweepSpec, a: &Outputs, t0: Instant) -> Result<()> {
    let out = sweep_output(spec, a)?;
    let t_sweep = t0.elapsed();
    let (text, csv) = visual::database_texts(
        &a.format,
        a.plot.is_some(),
        || out.csv(),
        || out.json(),
        || out.mat(),
    )?;
    visual::write_database(
        a.out.as_deref(),
        &text,
        a.plot.as_deref().zip(csv.as_deref()),
        &out.title,
    )?;
    if a.timing {
        let t_out = t0.elapsed();
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        let [t_load, t_setup, up, sh, dis, rb] = out.timing.stages;
        eprintln!(
            "timing [ms]: load {:.3}  setup {:.3}  upload {:.3}  shadow {:.3}  dispatch {:.3}  readback {:.3}  output {:.3}  total {:.3}  ({} attitudes × {} panels, backend {}, {} CPU threads)",
            ms(t_load),
            ms(t_setup - t_load),
            ms(up),
            ms(sh),
            ms(dis),
            ms(rb),
            ms(t_out - t_sweep),
            ms(t_out),
            out.rows.len(),
            out.timing.panels,
            out.timing.backend,
            rayon::current_num_threads()
        );
    }
    Ok(())
}

/// Echoes a run's inputs to stderr (unless `quiet`), and always its warnings
/// ([`Echo::warnings`]: the mesh's, and the Knudsen number's when the flow is not
/// free-molecular).
pub(crate) fn echo_inputs(e: &Echo, quiet: bool) {
    for w in e.mesh_warnings() {
        eprintln!("fmfray: warning: {}", flags::rename_text(&w));
    }
    if !quiet {
        for line in e.lines() {
            eprintln!("{line}");
        }
    }
    if let Some(w) = e.flow_warning() {
        eprintln!("fmfray: warning: {w}");
    }
}

pub use crate::jobs::backend::{accel, Backend};

/// Resolves `--backend` ([`crate::jobs::backend::choose`]), saying the choice on stderr unless
/// `quiet`.
pub fn choose_backend(name: &str, quiet: bool) -> Result<Backend> {
    let run = || -> Result<Backend> {
        let chosen = crate::jobs::backend::choose(name.parse()?)?;
        print_notices(chosen.notice.as_slice(), quiet);
        Ok(chosen.backend)
    };
    run().map_err(flags::rename)
}

fn bench_shadow(a: args::BenchShadowArgs) -> Result<()> {
    let spec = || -> Result<crate::jobs::bench::BenchShadowSpec> {
        Ok(crate::jobs::bench::BenchShadowSpec {
            meshes: a.meshes.clone(),
            scale: a.scale,
            flow: a.flow.inputs()?,
            attitudes: a.attitudes,
            time_cap: a.time_cap,
            quick: a.quick,
            backend: a.backend.parse()?,
        })
    };
    let text = spec()
        .and_then(|s| crate::jobs::bench::run(&s, &progress(false)))
        .map_err(flags::rename)?;
    emit(None, &text)
}

fn mesh_gen(a: MeshGenArgs) -> Result<()> {
    let sizes = generate::Sizes {
        level: a.level,
        segments: a.segments,
        length_over_diameter: a.length_over_diameter,
        half_angle_deg: a.half_angle,
    };
    if a.kind == "all" {
        if let Some(out) = &a.out {
            return Err(Error::parameter(
                "--out",
                out.display(),
                "no file with `all`, which writes every shipped mesh into --dir",
            ));
        }
        if sizes != generate::Sizes::default() {
            return Err(Error::Input(
                "fmfray mesh all writes the shipped meshes as shipped: --level, --segments, --length-over-diameter and --half-angle size one generated mesh (give its KIND)".into(),
            ));
        }
        let dir = a.dir.unwrap_or_else(|| "meshes".into());
        std::fs::create_dir_all(&dir).map_err(|source| Error::Io {
            path: dir.clone(),
            source,
        })?;
        for s in generate::shipped()? {
            let path = dir.join(s.file);
            write_atomic(
                &path,
                generate::to_obj(&s.mesh, &format!("{}: {}", s.file, s.description)).as_bytes(),
            )?;
            if !a.quiet {
                eprintln!(
                    "wrote {} ({} triangles)",
                    path.display(),
                    s.mesh.triangles.len()
                );
            }
        }
        return Ok(());
    }
    if let Some(dir) = &a.dir {
        return Err(Error::parameter(
            "--dir",
            dir.display(),
            "no folder for one mesh: --dir is for `all`; name the file with --out",
        ));
    }
    let mesh = generate::of_kind(&a.kind, &sizes)
        // `kind` is the positional KIND here.
        .map_err(|e| {
            flags::rename(e.renamed(|n| if n == "kind" { "KIND".into() } else { n.into() }))
        })?;
    let comment = format!("fmfray mesh {}", a.kind);
    match a.out.as_deref() {
        Some(p) if has_extension(p, "stl") => write_atomic(p, &generate::to_stl(&mesh, &comment)),
        Some(p) if !has_extension(p, "obj") => Err(Error::parameter(
            "--out",
            p.display(),
            "a file name ending in .obj (Wavefront OBJ) or .stl (binary STL)",
        )),
        out => emit(out, &generate::to_obj(&mesh, &comment)),
    }
}
