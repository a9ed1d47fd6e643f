//! `fmfray panels`, `plot` and `render`: results people can look at.

use super::args::{AttitudeOpts, PanelsArgs, PlotArgs, RenderArgs};
use super::echo_inputs;
use super::flags::rename;
use crate::error::{Error, Result};
use crate::jobs::fields::{FieldsJob, FieldsSpec, RenderJob, RenderSpec};
use crate::output::vtk::{panel_vtk, VtkFormat};
use crate::output::write_atomic;
use crate::plot::{read_database, DatabasePlot, ImageFormat, PlotData};
use std::path::Path;

impl AttitudeOpts {
    /// The typed attitude these flags give.
    pub fn spec(&self) -> Result<FieldsSpec> {
        Ok(FieldsSpec {
            mesh: self.mesh.input(),
            flow: self.flow.inputs()?,
            atmosphere: self.env.atmosphere()?,
            alpha: self.alpha,
            beta: self.beta,
            shadow: self.shadows.shadow.parse()?,
            shadow_options: self.shadows.options(),
            backend: self.backend.parse()?,
        })
    }
}

/// Echoes a fields job's set-up as `command` (unless `quiet`): the backend's notice, the inputs.
fn echo(job: &FieldsJob<'_>, command: &str, quiet: bool) {
    super::print_notices(job.notices(), quiet);
    echo_inputs(&job.echo(command), quiet);
}

pub(super) fn panels(a: PanelsArgs) -> Result<()> {
    let spec = a.at.spec().map_err(rename)?;
    run_panels(spec, None, &a.out, a.at.quiet)
}

/// Evaluates one attitude's per-panel fields and writes them to `out` (VTK); `case` is the case
/// A job's inputs, which its outputs may not replace: its mesh and, in a case run, the case file.
fn inputs<'a>(mesh: &'a Path, case: Option<&'a Path>) -> Vec<&'a Path> {
    std::iter::once(mesh).chain(case).collect()
}

/// file it came from, named in the file's title.
pub(super) fn run_panels(
    spec: FieldsSpec,
    case: Option<&Path>,
    out: &Path,
    quiet: bool,
) -> Result<()> {
    let format = VtkFormat::of(out)?;
    crate::output::check_outputs(
        &[("--out", Some(out))],
        None,
        &inputs(&spec.mesh.path, case),
    )?;
    let title = format!(
        "fmfray panels {} alpha_deg={} beta_deg={} model={}{}",
        spec.mesh.path.display(),
        spec.alpha,
        spec.beta,
        spec.flow.model.name(),
        case.map_or(String::new(), |c| format!(" case={}", c.display()))
    );
    let (job, r) = (|| {
        let job = FieldsJob::new(spec, None)?;
        echo(&job, "panels", quiet);
        let r = job.run()?;
        Ok((job, r))
    })()
    .map_err(rename)?;
    let bytes = panel_vtk(&job.mesh().mesh, &r.fields, r.q, &[], format, &title)?;
    write_atomic(out, &bytes)?;
    if !quiet {
        eprintln!(
            "panels: {} cells written to {}",
            r.fields.len(),
            out.display()
        );
    }
    Ok(())
}

/// `plot`'s defaults: the picture's size and the dimension along the x axis.
pub const PLOT_SIZE: &str = "1200x900";
/// See [`PLOT_SIZE`].
pub const PLOT_X: &str = "alpha_deg";

/// Parses `WIDTHxHEIGHT`.
fn parse_size(s: &str) -> Result<(u32, u32)> {
    let bad = || {
        Error::parameter(
            "--size",
            s,
            "WIDTHxHEIGHT in pixels, each 200–8000 (e.g. 1200x900)",
        )
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if (200..=8000).contains(&w) && (200..=8000).contains(&h) {
        Ok((w, h))
    } else {
        Err(bad())
    }
}

/// Writes the database plot to `out` (`.png` or `.svg`, 1200 × 900).
pub(super) fn write_plot(data: &PlotData, title: &str, out: &Path, size: (u32, u32)) -> Result<()> {
    crate::output::write_atomic(out, &plot_image(data, title, out, size)?)
}

/// The database text `--format` asks for and, with a plot, the CSV it is drawn from (made once
/// when both are the CSV).
pub(super) fn database_texts(
    format: &str,
    plot: bool,
    csv: impl FnOnce() -> String,
    json: impl FnOnce() -> Result<String>,
    mat: impl FnOnce() -> Result<Vec<u8>>,
) -> Result<(Vec<u8>, Option<String>)> {
    match format {
        "csv" => {
            let text = csv();
            let plot_csv = plot.then(|| text.clone());
            Ok((text.into_bytes(), plot_csv))
        }
        "mat" => Ok((mat()?, plot.then(csv))),
        _ => Ok((json()?.into_bytes(), plot.then(csv))),
    }
}

/// A database command's outputs: the database `text` to `out` (or stdout without one) and, with
/// `plot`, the plot of its CSV (`csv`: the database as `--format csv` writes it) over α under
/// `title`, all made before any is written.
pub(super) fn write_database(
    out: Option<&Path>,
    text: &[u8],
    plot: Option<(&Path, &str)>,
    title: &str,
) -> Result<()> {
    write_database_and_plot(out, text, plot.map(|(p, csv)| (p, csv, title)))?;
    if out.is_none() {
        super::emit_bytes(text)?;
    }
    Ok(())
}

/// Writes a database (`out`, when given) and its plot (`plot`, when given) together, all or none:
/// the plot is drawn first, then both are written by [`crate::output::write_all`].
pub(super) fn write_database_and_plot(
    out: Option<&Path>,
    text: &[u8],
    plot: Option<(&Path, &str, &str)>,
) -> Result<()> {
    let image = match plot {
        Some((p, csv, title)) => {
            let data = crate::plot::parse_database(csv, "the database", "alpha_deg")?;
            Some((p, plot_image(&data, title, p, (1200, 900))?))
        }
        None => None,
    };
    write_outputs(out, text, image)
}

/// Writes a command's text output (`out`, when given) and its picture (`image`: path and bytes,
/// when given) together, all or none ([`crate::output::write_all`]).
pub(super) fn write_outputs(
    out: Option<&Path>,
    text: &[u8],
    image: Option<(&Path, Vec<u8>)>,
) -> Result<()> {
    let mut files: Vec<(&Path, &[u8])> = Vec::new();
    if let Some(out) = out {
        files.push((out, text));
    }
    if let Some((p, bytes)) = &image {
        files.push((p, bytes));
    }
    crate::output::write_all(&files)
}

/// The database plot's file contents for `out` (`.png` or `.svg` by its extension).
pub(super) fn plot_image(
    data: &PlotData,
    title: &str,
    out: &Path,
    (width, height): (u32, u32),
) -> Result<Vec<u8>> {
    if data.rows.is_empty() {
        return Err(Error::Output("nothing to plot: no rows".into()));
    }
    let format = ImageFormat::of(out, "--plot/--out", &[ImageFormat::Png, ImageFormat::Svg])?;
    crate::plot::draw_image(format, width, height, &DatabasePlot { data, title })
}

pub(super) fn plot(a: PlotArgs) -> Result<()> {
    let size = parse_size(&a.size)?;
    ImageFormat::of(&a.out, "--out", &[ImageFormat::Png, ImageFormat::Svg])?;
    crate::output::check_outputs(&[("--out", Some(&a.out))], None, &[&a.database])?;
    let data = read_database(&a.database, &a.x)?;
    let title = a.title.unwrap_or_else(|| {
        a.database
            .file_name()
            .map_or("database".into(), |n| n.to_string_lossy().into_owned())
    });
    write_plot(&data, &title, &a.out, size)
}

pub(super) fn render(a: RenderArgs) -> Result<()> {
    let spec = || -> Result<RenderSpec> {
        let range = match &a.range {
            None => None,
            Some(t) => {
                let v: Vec<f64> = t.split(',').filter_map(|x| x.trim().parse().ok()).collect();
                if v.len() != 2 {
                    return Err(Error::parameter("--range", t, "LO,HI with LO < HI"));
                }
                Some((v[0], v[1]))
            }
        };
        Ok(RenderSpec {
            at: a.at.spec()?,
            field: a.field.parse()?,
            view: a.view.parse()?,
            size: a.size,
            range,
            shade: !a.flat,
            edges: a.edges,
        })
    };
    run_render(spec().map_err(rename)?, None, &a.out, a.at.quiet)
}

/// Draws one field's picture and writes it to `out` (PNG).
pub(super) fn run_render(
    spec: RenderSpec,
    case: Option<&Path>,
    out: &Path,
    quiet: bool,
) -> Result<()> {
    ImageFormat::of(out, "--out", &[ImageFormat::Png])?;
    crate::output::check_outputs(
        &[("--out", Some(out))],
        None,
        &inputs(&spec.at.mesh.path, case),
    )?;
    let pic = (|| {
        let job = RenderJob::new(spec, None)?;
        echo(job.fields(), "render", quiet);
        job.run()
    })()
    .map_err(rename)?;
    write_atomic(out, &pic.png)?;
    if !quiet {
        eprintln!(
            "render: {}×{} px written to {}",
            pic.size.0,
            pic.size.1,
            out.display()
        );
    }
    Ok(())
}
