//! `fmfray stability`, `response`, `dumping`, `orbit` and `perigee`: flags to the attitude jobs
//! (`crate::jobs::{stability, orbit, perigee}`), and their reports, plots and files.

use super::flags::rename;
use super::{args, config, emit};
use crate::error::{Error, Result};
use crate::jobs::body::BodySpec;
use crate::jobs::orbit::{Node, OrbitJob, OrbitSpec};
use crate::jobs::perigee::{PerigeeJob, PerigeeSpec};
use crate::jobs::stability::{
    DumpingJob, DumpingSpec, ResponseJob, ResponseOutput, ResponseSettings, ResponseSpec,
    StabilityJob, StabilityOutput, StabilitySpec,
};
use crate::plot::charts::{LinePlot, StabilityMap};

impl args::BodyOpts {
    /// The typed body these flags give (`--cog`, `--shadow`, `--backend` parsed).
    pub fn spec(&self) -> Result<BodySpec> {
        Ok(BodySpec {
            mesh: self.mesh.input(),
            flow: self.flow.inputs()?,
            atmosphere: self.env.atmosphere()?,
            cog: config::parse_point("--cog", &self.cog)?,
            aref: self.aref,
            lref: self.lref,
            shadow: self.shadow.parse()?,
            backend: self.backend.parse()?,
        })
    }
}

impl args::IntegrateOpts {
    /// The typed response settings these flags give.
    pub fn settings(&self) -> Result<ResponseSettings> {
        Ok(ResponseSettings {
            initial_deg: config::three(
                "--initial-deg",
                &self.initial_deg,
                "three angles θ,φ,ψ in degrees",
            )?,
            initial_rates: config::three(
                "--initial-rates",
                &self.initial_rates,
                "three rates in degrees per orbit",
            )?,
            orbits: self.orbits,
            samples_per_orbit: self.samples_per_orbit,
            q_orbit: self.q_orbit.parse()?,
        })
    }
}

/// Three comma-separated numbers of `--inertia`.
fn inertia_of(s: &str) -> Result<[f64; 3]> {
    config::three("--inertia", s, "three numbers Ix,Iy,Iz in kg·m²")
}

/// Line charts are 1000 × 650 px; the three-panel response 1000 × 900; the two-panel stability
/// map 1400 × 700.
const CHART: (u32, u32) = (1000, 650);
const RESPONSE: (u32, u32) = (1000, 900);
const MAP: (u32, u32) = (1400, 700);

/// The response's three angles over time, with the Floquet growth under the title.
fn response_plot(r: &ResponseOutput, path: &std::path::Path, title: &str) -> Result<()> {
    crate::plot::write_image(path, "plot", &r.chart(title), RESPONSE)
}

/// The typed stability analysis these flags give.
pub fn stability_spec(a: &args::StabilityArgs) -> Result<StabilitySpec> {
    Ok(StabilitySpec {
        body: a.body.spec()?,
        inertia: inertia_of(&a.inertia)?,
        cog_scan: a
            .cog_scan
            .as_deref()
            .map(|t| crate::database::parse_range("--cog-scan", t))
            .transpose()?,
        response: match a.response {
            Some(_) => Some(a.integrate.settings()?),
            None => None,
        },
    })
}

/// `fmfray stability`: the report (text or JSON) on stdout; the map, the scan's plot, the
/// response's CSV and plot where their flags say.
pub(super) fn stability(a: args::StabilityArgs) -> Result<()> {
    let o = super::Outputs {
        format: a.format.clone(),
        map: a.map.clone(),
        cog_scan_plot: a.cog_scan_plot.clone(),
        response: a.response.clone(),
        response_plot: a.response_plot.clone(),
        ..super::Outputs::default()
    };
    let spec = stability_spec(&a).map_err(rename)?;
    run_stability(spec, &o)
}

/// The outputs of `stability`, checked before any work (`scan`: a centre-of-mass scan asked).
fn check_stability_outputs(a: &super::Outputs, scan: bool, mesh: &std::path::Path) -> Result<()> {
    if !matches!(a.format.as_str(), "text" | "json") {
        return Err(Error::parameter("--format", &a.format, "text or json"));
    }
    crate::output::check_outputs(
        &[
            ("--map", a.map.as_deref()),
            ("--cog-scan-plot", a.cog_scan_plot.as_deref()),
            ("--response", a.response.as_deref()),
            ("--response-plot", a.response_plot.as_deref()),
        ],
        None,
        &std::iter::once(mesh)
            .chain(a.inputs.iter().map(|p| p.as_path()))
            .collect::<Vec<_>>(),
    )?;
    if let Some(p) = &a.response {
        crate::output::check_extension("--response", p, &["csv"], "the response's CSV")?;
    }
    if a.cog_scan_plot.is_some() && !scan {
        return Err(Error::parameter(
            "--cog-scan-plot",
            "given",
            "--cog-scan x0:x1:dx as well",
        ));
    }
    if a.response_plot.is_some() && a.response.is_none() {
        return Err(Error::parameter(
            "--response-plot",
            "given",
            "--response FILE.csv as well",
        ));
    }
    Ok(())
}

/// Runs a stability analysis; prints its report and writes the files `a` names.
pub(super) fn run_stability(spec: StabilitySpec, a: &super::Outputs) -> Result<()> {
    check_stability_outputs(a, spec.cog_scan.is_some(), &spec.body.mesh.path)?;
    let mesh_name = spec.body.mesh.label();
    let out = StabilityJob::new(spec, None)
        .and_then(|job| job.run())
        .map_err(rename)?;
    stability_files(a, &out, &mesh_name)?;
    if a.format == "json" {
        let text =
            serde_json::to_string_pretty(&out.doc()).map_err(|e| Error::Output(e.to_string()))?;
        emit(None, &(text + "\n"))
    } else {
        emit(None, &super::flags::rename_text(&out.text()))
    }
}

/// The files of `stability`'s flags: the scan's plot, the map, the response's CSV and plot.
fn stability_files(a: &super::Outputs, out: &StabilityOutput, mesh_name: &str) -> Result<()> {
    if let (Some(scan), Some(p)) = (&out.scan, &a.cog_scan_plot) {
        let title = format!("{mesh_name}: static stability against centre-of-mass position");
        let chart = LinePlot {
            title: &title,
            x_label: "centre of mass x [m] (mesh frame, forward +)",
            y_label: "derivative [1/rad]",
            series: vec![
                (
                    "C_mα".into(),
                    scan.iter().map(|c| (c.x_m, c.cm_alpha)).collect(),
                ),
                (
                    "C_nβ".into(),
                    scan.iter().map(|c| (c.x_m, c.cn_beta)).collect(),
                ),
            ],
            markers: true,
            vlines: out
                .neutral
                .map(|x| {
                    // To 0.1 mm, and a rounded -0 printed as 0.
                    let r = (x * 1e4).round() / 1e4 + 0.0;
                    vec![(x, format!("neutral point x = {r} m"))]
                })
                .unwrap_or_default(),
            bands: None,
        };
        crate::plot::write_image(p, "plot", &chart, CHART)?;
    }
    if let Some(p) = &a.map {
        let title = format!(
            "{mesh_name}: pitch and roll–yaw stability in the σ_x–σ_z plane (docs/physics.md §9)"
        );
        let chart = StabilityMap {
            title: &title,
            a_p: out.a_p,
            a_y: out.a_y,
            point: (out.k[0], out.k[2]),
            cells: 200,
        };
        crate::plot::write_image(p, "--map", &chart, MAP)?;
    }
    if let (Some(path), Some(r)) = (&a.response, &out.response) {
        if let Some(p) = &a.response_plot {
            response_plot(r, p, &format!("{mesh_name}: linearised attitude response"))?;
        }
        crate::output::write_atomic(path, r.csv().as_bytes())?;
    }
    Ok(())
}

/// `fmfray response`: the angles (CSV) on stdout, the Floquet report on stderr.
pub(super) fn response(a: args::ResponseArgs) -> Result<()> {
    let spec = || -> Result<ResponseSpec> {
        Ok(ResponseSpec {
            inertia: inertia_of(&a.inertia)?,
            a_p: a.a_p,
            a_y: a.a_y,
            settings: a.integrate.settings()?,
        })
    };
    let r = spec()
        .and_then(ResponseJob::new)
        .and_then(|j| j.run())
        .map_err(rename)?;
    if let Some(p) = &a.plot {
        response_plot(&r, p, "linearised attitude response")?;
    }
    if !a.quiet {
        for l in r.lines() {
            eprintln!("{l}");
        }
    }
    emit(None, &r.csv())
}

/// The typed dumping analysis these flags give.
pub fn dumping_spec(a: &args::DumpingArgs) -> Result<DumpingSpec> {
    Ok(DumpingSpec {
        body: a.body.spec()?,
        offset_limit: a.offset_limit,
        steps: a.steps,
        mass: a.mass,
        arrays: a
            .arrays
            .iter()
            .map(|s| config::drive_input("--array", s))
            .collect::<Result<_>>()?,
        array_limit: a.array_limit,
    })
}

/// `fmfray dumping`: the capacity per axis (text or JSON) on stdout.
pub(super) fn dumping(a: args::DumpingArgs) -> Result<()> {
    let spec = dumping_spec(&a).map_err(rename)?;
    run_dumping(
        spec,
        &super::Outputs {
            format: a.format.clone(),
            quiet: a.quiet,
            ..super::Outputs::default()
        },
    )
}

/// Runs a dumping analysis and prints it.
pub(super) fn run_dumping(spec: DumpingSpec, a: &super::Outputs) -> Result<()> {
    if !matches!(a.format.as_str(), "text" | "json") {
        return Err(Error::parameter("--format", &a.format, "text or json"));
    }
    let out = DumpingJob::new(spec, None)
        .and_then(|job| job.run(&super::progress(a.quiet)))
        .map_err(rename)?;
    let text = if a.format == "json" {
        serde_json::to_string_pretty(&out.doc()).map_err(|e| Error::Output(e.to_string()))? + "\n"
    } else {
        out.text()
    };
    emit(None, &text)
}

/// The typed orbit these flags give (`--track` specs, `--sun-face`, the node, `--night`
/// parsed).
pub fn orbit_spec(a: &args::OrbitArgs) -> Result<OrbitSpec> {
    Ok(OrbitSpec {
        body: a.body.spec()?,
        track: a
            .track
            .iter()
            .map(|s| config::drive_input("--track", s))
            .collect::<Result<_>>()?,
        sun_face: a
            .sun_face
            .as_deref()
            .map(|f| config::three("--sun-face", f, "NX,NY,NZ (mesh frame)"))
            .transpose()?
            .map(glam::DVec3::from_array),
        node: match (a.ltan, a.raan) {
            (Some(l), _) => Some(Node::Ltan(l)),
            (None, Some(r)) => Some(Node::Raan(r)),
            (None, None) => None,
        },
        track_offset: a.track_offset,
        roll_offset: a.roll_offset,
        pitch_offset: a.pitch_offset,
        yaw_offset: a.yaw_offset,
        night: a.night.parse()?,
        positions: a.positions,
    })
}

/// `fmfray orbit`: the table (CSV) or document (JSON) to `--out` or stdout, the plot, the summary
/// on stderr.
pub(super) fn orbit(a: args::OrbitArgs) -> Result<()> {
    let o = super::Outputs {
        format: a.format.clone(),
        out: a.out.clone(),
        plot: a.plot.clone(),
        quiet: a.quiet,
        ..super::Outputs::default()
    };
    let spec = orbit_spec(&a).map_err(rename)?;
    run_orbit(spec, &o)
}

/// Flies one orbit and writes its table, plot and summary.
pub(super) fn run_orbit(spec: OrbitSpec, a: &super::Outputs) -> Result<()> {
    super::check_database_outputs(a, &spec.body.mesh.path)?;
    let mesh_label = spec.body.mesh.label();
    let altitude = spec.body.atmosphere.altitude().map_err(rename)?;
    let inclination = spec.body.atmosphere.inclination;
    let night = spec.night.name();
    let out = OrbitJob::new(spec, None)
        .and_then(|job| job.run(&super::progress(a.quiet)))
        .map_err(rename)?;
    let text = if a.format == "json" {
        serde_json::to_string_pretty(&out.doc()).map_err(|e| Error::Output(e.to_string()))? + "\n"
    } else {
        out.csv()
    };
    let image = match &a.plot {
        None => None,
        Some(p) => {
            let title = format!(
                "{} — {} km, i = {}°, Sun {:.1}° above the plane, night: {}",
                mesh_label,
                altitude.unwrap_or_default(),
                inclination.unwrap_or(0.0),
                out.run.sun_beta_deg,
                night
            );
            let chart = out.chart(&title);
            let format = crate::plot::ImageFormat::of(
                p,
                "--plot",
                &[crate::plot::ImageFormat::Png, crate::plot::ImageFormat::Svg],
            )?;
            Some((p, crate::plot::draw_image(format, 1200, 1100, &chart)?))
        }
    };
    super::visual::write_outputs(
        a.out.as_deref(),
        text.as_bytes(),
        image.map(|(p, b)| (p.as_path(), b)),
    )?;
    if a.out.is_none() {
        emit(None, &text)?;
    }
    if !a.quiet && a.format == "csv" {
        eprint!("{}", out.text());
    }
    Ok(())
}

/// The typed perigee pass these flags give (`--inertia`, `--wheel-h0`, `--array-range`, the
/// axes and the names parsed).
pub fn perigee_spec(a: &args::PerigeeArgs) -> Result<PerigeeSpec> {
    let numbers = |flag: &str, s: &str| crate::database::parse_range(flag, s);
    let axis = |flag: &str, v: &Option<String>, what: &str| -> Result<Option<glam::DVec3>> {
        v.as_deref()
            .map(|s| config::three(flag, s, what).map(glam::DVec3::from_array))
            .transpose()
    };
    let inertia: Vec<f64> = a
        .inertia
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            Error::parameter(
                "--inertia",
                &a.inertia,
                "IXX,IYY,IZZ[,IXY,IXZ,IYZ] in kg·m² (body axes, about the centre of mass)",
            )
        })?;
    let array_range = match &a.array_range {
        None => None,
        Some(r) => match numbers("--array-range", &r.replace(':', ","))?.as_slice() {
            [lo, hi] => Some((*lo, *hi)),
            _ => return Err(Error::parameter("--array-range", r, "LO:HI in degrees")),
        },
    };
    Ok(PerigeeSpec {
        database: a.database.clone(),
        perigee_km: a.perigee_km,
        apogee_km: a.apogee_km,
        inclination: a.inclination,
        raan: a.raan,
        arg_perigee: a.arg_perigee,
        ceiling_km: a.ceiling_km,
        date: a.date.clone(),
        f107: a.f107,
        f107a: a.f107a,
        ap: a.ap,
        inertia,
        wheels: a.wheels.parse()?,
        pyramid_deg: a.pyramid_deg,
        wheel_momentum: a.wheel_momentum,
        wheel_torque: a.wheel_torque,
        wheel_h0: a
            .wheel_h0
            .as_deref()
            .map(|s| numbers("--wheel-h0", s))
            .transpose()?,
        cost: a.cost.parse()?,
        effort_weight: a.effort_weight,
        rate_max: a.rate_max,
        array: a.array.parse()?,
        array_angle: a.array_angle,
        array_range,
        array_rate: a.array_rate,
        array_axis: axis(
            "--array-axis",
            &a.array_axis,
            "the hinge axis X,Y,Z (mesh frame)",
        )?,
        sun_face: axis(
            "--sun-face",
            &a.sun_face,
            "the cells' normal X,Y,Z at angle 0 (mesh frame)",
        )?,
        sun_max_deg: a.sun_max_deg,
        aero: !a.no_aero,
        gravity_gradient: !a.no_gravity_gradient,
        intervals: a.intervals,
        nodes: a.nodes,
        tol: a.tol,
        max_iter: a.max_iter,
    })
}

/// `fmfray perigee`: the history (CSV) or document (JSON) to `--out` or stdout, the summary, the
/// plot, the report on stderr.
pub(super) fn perigee(a: args::PerigeeArgs) -> Result<()> {
    let o = super::Outputs {
        format: a.format.clone(),
        out: a.out.clone(),
        plot: a.plot.clone(),
        summary: a.summary.clone(),
        quiet: a.quiet,
        ..super::Outputs::default()
    };
    let spec = perigee_spec(&a).map_err(rename)?;
    run_perigee(spec, &o)
}

/// Flies one perigee pass and writes its history, summary and plot.
pub(super) fn run_perigee(spec: PerigeeSpec, a: &super::Outputs) -> Result<()> {
    super::check_database_outputs(a, &spec.database)?;
    let database = spec.database.clone();
    let (perigee_km, cost, array) = (spec.perigee_km, spec.cost.name(), spec.array.name());
    let run = PerigeeJob::new(spec)
        .and_then(|job| job.run(&super::progress(a.quiet)))
        .map_err(rename)?;
    let text = if a.format == "json" {
        serde_json::to_string_pretty(&run.doc()).map_err(|e| Error::Output(e.to_string()))? + "\n"
    } else {
        run.csv()
    };
    let image = match &a.plot {
        None => None,
        Some(p) => {
            let format = crate::plot::ImageFormat::of(
                p,
                "--plot",
                &[crate::plot::ImageFormat::Png, crate::plot::ImageFormat::Svg],
            )?;
            let title = format!(
                "{} — perigee {} km, cost {}, arrays {}",
                database
                    .file_name()
                    .map_or(database.display().to_string(), |f| f
                        .to_string_lossy()
                        .into_owned()),
                perigee_km,
                cost,
                array
            );
            Some((
                p,
                crate::plot::draw_image(format, 1200, 1300, &run.chart(&title))?,
            ))
        }
    };
    super::visual::write_outputs(
        a.out.as_deref(),
        text.as_bytes(),
        image.map(|(p, b)| (p.as_path(), b)),
    )?;
    if let Some(s) = &a.summary {
        let doc = serde_json::to_string_pretty(&run.summary())
            .map_err(|e| Error::Output(e.to_string()))?;
        crate::output::write_atomic(s, (doc + "\n").as_bytes())?;
    }
    if a.out.is_none() {
        emit(None, &text)?;
    }
    if !a.quiet {
        eprint!("{}", run.text());
    }
    // Written for inspection, marked (`accepted: false` and the reasons in the JSON and the
    // summary), and refused by the exit status, under `-q` too.
    if !run.optimal.accepted {
        let written: Vec<String> = [a.out.as_deref(), a.summary.as_deref(), a.plot.as_deref()]
            .into_iter()
            .flatten()
            .map(|p| p.display().to_string())
            .collect();
        return Err(Error::NotAccepted(format!(
            "{}; the outputs ({}) are written for inspection, marked accepted: false",
            run.optimal.not_accepted_because.join("; "),
            if written.is_empty() {
                "stdout".to_string()
            } else {
                written.join(", ")
            }
        )));
    }
    Ok(())
}
