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
use config::describe_materials;
use std::io::{IsTerminal, Write};
use std::time::Instant;

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    dispatch(cli).map_err(flags::rename)
}

fn dispatch(cli: Cli) -> Result<()> {
    // `-q/--quiet` is global: every command takes it. Commands whose stderr holds only results,
    // warnings and errors (info, env, plot, bench-shadow, stability, dumping) have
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
            args::TableCommand::Build(a) => table_build(a),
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

pub(crate) use crate::output::duration;

/// A progress bar on stderr (indicatif) for work that takes more than a second: hidden for the
/// first second, when stderr is not a terminal, and with `--quiet`; after the first second it is
/// drawn (and its elapsed time kept moving) even before the first unit is done.
pub(crate) struct Progress {
    bar: indicatif::ProgressBar,
    start: Instant,
    shown: std::sync::Arc<std::sync::atomic::AtomicBool>,
    enabled: bool,
    /// Without a terminal (a log, CI) and not quiet: one line estimating the whole run's time
    /// at the first finished unit, when it will take more than 30 s.
    estimate: Option<(usize, String, std::sync::atomic::AtomicBool)>,
}

impl Progress {
    /// A bar over `total` units of `what` (e.g. "attitudes").
    pub(crate) fn new(total: usize, what: &str, quiet: bool) -> Self {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(total as u64),
            indicatif::ProgressDrawTarget::hidden(),
        );
        if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, ETA {{eta}}"
        )) {
            bar.set_style(style);
        }
        let enabled = !quiet && std::io::stderr().is_terminal();
        let shown = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        if enabled {
            // Shown from the first second on even when no unit has finished yet (one TPMC batch
            // of a billion particles takes minutes): the elapsed time keeps moving.
            let (weak, flag) = (bar.downgrade(), shown.clone());
            std::thread::spawn(move || {
                std::thread::sleep(std::time::Duration::from_secs(1));
                if let Some(b) = weak.upgrade() {
                    if !b.is_finished() && !flag.swap(true, std::sync::atomic::Ordering::Relaxed) {
                        b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                    }
                    b.enable_steady_tick(std::time::Duration::from_millis(500));
                }
            });
        }
        let estimate = (!quiet && !enabled).then(|| {
            (
                total,
                what.to_string(),
                std::sync::atomic::AtomicBool::new(false),
            )
        });
        Self {
            bar,
            start: Instant::now(),
            shown,
            enabled,
            estimate,
        }
    }

    /// Reports `done` units finished (from any thread).
    pub(crate) fn tick(&self, done: usize) {
        if let Some((total, what, said)) = &self.estimate {
            let t = self.start.elapsed().as_secs_f64();
            let whole = t * *total as f64 / done.max(1) as f64;
            if done > 0 && whole > 30.0 && !said.swap(true, std::sync::atomic::Ordering::Relaxed) {
                eprintln!(
                    "fmfray: {done} of {total} {what} in {t:.1} s: about {} in all",
                    duration(whole)
                );
            }
        }
        if !self.enabled {
            return;
        }
        if !self.shown.load(std::sync::atomic::Ordering::Relaxed)
            && self.start.elapsed().as_secs_f64() > 1.0
            && !self.shown.swap(true, std::sync::atomic::Ordering::Relaxed)
        {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        self.bar.set_position(done as u64);
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

/// `--format` of a database command: csv or json.
pub(crate) fn check_database_format(format: &str) -> Result<()> {
    if matches!(format, "csv" | "json") {
        Ok(())
    } else {
        Err(Error::parameter("--format", format, "csv or json"))
    }
}

/// The outputs of a database command, checked before any work: `--format` (csv or json),
/// `--out`, `--plot` (.png or .svg) and the per-panel file `--panel-out`, one file each.
pub(crate) fn check_database_outputs(
    format: &str,
    out: Option<&std::path::Path>,
    plot: Option<&std::path::Path>,
    panel_out: Option<&std::path::Path>,
) -> Result<()> {
    check_database_format(format)?;
    crate::output::check_outputs(
        &[("--out", out), ("--plot", plot), ("--panel-out", panel_out)],
        Some(format),
    )?;
    if let Some(p) = plot {
        use crate::plot::ImageFormat;
        ImageFormat::of(p, "--plot", &[ImageFormat::Png, ImageFormat::Svg])?;
    }
    Ok(())
}

pub use crate::jobs::record::Echo;
pub use crate::jobs::sweep::SweepOutput;

/// A [`crate::jobs::Progress`] for the command line: [`Progress`]'s bar (or one-line estimate)
/// on stderr, made when the job says how much work there is.
pub struct CliProgress {
    quiet: bool,
    bar: std::sync::OnceLock<Progress>,
}

impl CliProgress {
    /// Silent with `quiet`.
    pub fn new(quiet: bool) -> Self {
        Self {
            quiet,
            bar: std::sync::OnceLock::new(),
        }
    }
}

impl crate::jobs::Progress for CliProgress {
    fn start(&self, total: usize, unit: &str) {
        let _ = self.bar.set(Progress::new(total, unit, self.quiet));
    }
    fn tick(&self, done: usize) {
        if let Some(b) = self.bar.get() {
            b.tick(done);
        }
    }
    fn finish(&self) {
        if let Some(b) = self.bar.get() {
            b.bar.finish_and_clear();
        }
    }
    fn wants_notes(&self) -> bool {
        !self.quiet
    }
    fn note(&self, line: &str) {
        if !self.quiet {
            eprintln!("{}", flags::rename_text(line));
        }
    }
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
        shadow_options: crate::shadow::ShadowOptions {
            samples: a.shadows.shadow_samples,
            map_res: a.shadows.map_res,
        },
        backend: a.backend.parse()?,
        shard: a.shard.as_deref().map(str::parse).transpose()?,
        case_file: a.case_file.clone(),
    })
}

/// Sets up and runs `sweep` ([`crate::jobs::sweep::SweepJob`]) without writing anything, with
/// the input echo and progress on stderr unless `a.quiet`; `preloaded` replaces loading
/// `a.mesh.mesh` (a mesh made from arrays in Python). Output paths are checked up front.
/// Errors in the command line's words.
pub fn sweep_output(a: &SweepArgs, preloaded: Option<&config::LoadedMesh>) -> Result<SweepOutput> {
    let run = || -> Result<SweepOutput> {
        let spec = sweep_spec(a)?;
        check_database_outputs(&a.format, a.out.as_deref(), a.plot.as_deref(), None)?;
        if let (Some(_), true) = (&a.shard, a.plot.is_some()) {
            return Err(per_part("--plot"));
        }
        let job = crate::jobs::sweep::SweepJob::new(spec, preloaded)?;
        print_notices(&job.setup().notices, a.quiet);
        echo_inputs(&job.echo(), a.quiet);
        if !a.quiet {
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
        job.run(&CliProgress::new(a.quiet))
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

fn table_build(a: args::TableBuildArgs) -> Result<()> {
    crate::output::check_outputs(&[("--out", Some(&a.out))], Some("json"))?;
    let t = crate::jobs::table::build(&a.database)?;
    write_atomic(&a.out, t.to_json()?.as_bytes())?;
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
    check_database_format(&a.format)?;
    crate::output::check_outputs(&[("--out", a.out.as_deref())], Some(&a.format))?;
    let mut texts = Vec::with_capacity(a.parts.len());
    for path in &a.parts {
        texts.push((
            path.display().to_string(),
            crate::input::read_text(path, "database part", 16 << 30)?,
        ));
    }
    let merged = merge_output(&texts).map_err(flags::rename)?;
    let text = if a.format == "csv" {
        merged.csv()
    } else {
        merged.json()?
    };
    match &a.out {
        Some(p) => write_atomic(p, text.as_bytes()),
        None => emit(None, &text),
    }
}

pub use crate::jobs::merge::{merge_output, Merged};

fn sweep(a: SweepArgs) -> Result<()> {
    let t0 = Instant::now();
    let out = sweep_output(&a, None)?;
    let t_sweep = t0.elapsed();
    let (text, csv) =
        visual::database_texts(&a.format, a.plot.is_some(), || out.csv(), || out.json())?;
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
    let reference = e.choice.reference;
    let flow = &e.flows[0].1;
    for w in e.mesh_warnings() {
        eprintln!("fmfray: warning: {w}");
    }
    if !quiet {
        let r = &e.loaded.report;
        eprintln!(
            "fmfray {}: {} — {} triangles, materials {}, closed: {}",
            e.command,
            e.mesh.display(),
            r.triangles,
            e.loaded.mesh.material_names.join(", "),
            if r.closed { "yes" } else { "no" }
        );
        let s = &flow.stream;
        eprintln!(
            "  model {}, s = {} ({}), T∞ = {} K, gas {} ({} g/mol)",
            flow.model.name(),
            s.speed_ratio,
            flow.speed_ratio_source,
            s.temperature,
            s.species.name(),
            s.molar_mass
        );
        for line in describe_materials(flow) {
            eprintln!("  {line}");
        }
        if let Some(env) = e.environment {
            eprintln!(
                "  atmosphere: {} km, ρ = {:.4e} kg/m³, T∞ = {:.1} K, V_rel = {:.1} m/s, q = {:.4e} Pa, F10.7 = {} / F10.7A = {} / Ap = {} ({})",
                env.inputs.altitude_km, env.density, env.temperature, env.relative_speed, env.dynamic_pressure, env.f107, env.f107a, env.ap, env.indices_source
            );
            if e.flows.len() > 1 {
                eprintln!(
                    "  species evaluated separately (mass-fraction weights): {}",
                    e.flows
                        .iter()
                        .map(|(w, f)| format!("{} {w:.3e}", f.stream.species.name()))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            if let Some(n) = e.accommodation_note {
                eprintln!("  accommodation: {n}");
            }
        }
        let p = crate::frames::body_to_mesh(glam::DVec3::from_array(reference.point_body));
        eprintln!("  A_ref = {} m² ({})", reference.area, e.choice.area_note);
        eprintln!(
            "  L_ref = {} m ({})",
            reference.length, e.choice.length_note
        );
        eprintln!("  moments about ({}, {}, {}) m, mesh frame; coefficients cmx/cmy/cmz in body axes (x fwd, y right, z down)", p.x, p.y, p.z);
        eprintln!(
            "  α: {} values [{} … {}] deg, β: {} values [{} … {}] deg, shadow {}",
            e.grid.alpha_deg.len(),
            e.grid.alpha_deg[0],
            e.grid.alpha_deg[e.grid.alpha_deg.len() - 1],
            e.grid.beta_deg.len(),
            e.grid.beta_deg[0],
            e.grid.beta_deg[e.grid.beta_deg.len() - 1],
            e.shadow
        );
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
        .and_then(|s| crate::jobs::bench::run(&s, &CliProgress::new(false)))
        .map_err(flags::rename)?;
    emit(None, &text)
}

fn mesh_gen(a: MeshGenArgs) -> Result<()> {
    if a.kind == "all" {
        std::fs::create_dir_all(&a.dir).map_err(|source| Error::Io {
            path: a.dir.clone(),
            source,
        })?;
        for s in generate::shipped()? {
            let path = a.dir.join(s.file);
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
    let mesh = generate::of_kind(
        &a.kind,
        &generate::Sizes {
            level: a.level,
            segments: a.segments,
            length_over_diameter: a.length_over_diameter,
            half_angle_deg: a.half_angle,
        },
    )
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
