//! `fmfray stability`, `response` and `dumping`: the thesis's applications (docs/physics.md §9).

use super::{args, config, emit, env};
use crate::error::{Error, Result};
use crate::plot::charts::{LinePlot, StabilityMap};
use crate::shadow::ShadowKind;
use crate::stability::response::{spectral_radius, Linear, Modulation};
use crate::stability::Inertia;

/// A body ready for attitude analysis: mesh, mean-gas panel laws, environment, reference about
/// the centre of mass, and shadow method (shared by `stability` and `dumping`).
struct Body {
    loaded: std::sync::Arc<config::LoadedMesh>,
    laws: Vec<crate::gsi::PanelLaw>,
    environment: Option<crate::environment::Environment>,
    choice: crate::database::ReferenceChoice,
    shadow: Box<dyn crate::shadow::ShadowMethod>,
    /// The shadow method's kind, for turned geometries.
    kind: ShadowKind,
    /// Where the shadows run (dumping and orbit rebuild them per array angle).
    backend: super::Backend,
}

impl Body {
    /// `preloaded` replaces loading `o.mesh` (a mesh made or loaded in Python).
    fn new(
        o: &args::BodyOpts,
        command: &str,
        preloaded: Option<std::sync::Arc<config::LoadedMesh>>,
    ) -> Result<Self> {
        let loaded = match preloaded {
            Some(l) => l,
            None => std::sync::Arc::new(o.mesh.load()?),
        };
        let (mut flows, environment, _) = env::flows(&o.flow, &o.env, &loaded.mesh)?;
        if flows.len() != 1 {
            return Err(Error::parameter(
                "--species",
                &o.env.species,
                &format!("mean for {command} (each is not supported here yet)"),
            ));
        }
        let cog = config::parse_point("--cog", &o.cog)?;
        let choice = crate::database::default_reference(
            &loaded.mesh,
            &loaded.panels,
            o.aref,
            o.lref,
            Some(cog),
        )?;
        let kind = o.shadow.parse::<ShadowKind>()?;
        let backend = super::choose_backend(&o.backend, true)?;
        let shadow = kind.build(
            &loaded.panels,
            &Default::default(),
            super::accel(&backend, kind)?,
        )?;
        let laws = flows.remove(0).1.laws;
        Ok(Self {
            loaded,
            laws,
            environment,
            choice,
            shadow,
            kind,
            backend,
        })
    }

    /// The shadow method for the body's panels turned (an array angle), built as the body's own.
    fn shadow_for(
        &self,
        moved: &crate::mesh::Panels,
    ) -> Result<Box<dyn crate::shadow::ShadowMethod>> {
        self.kind.build(
            moved,
            &Default::default(),
            super::accel(&self.backend, self.kind)?,
        )
    }

    fn case(&self) -> crate::database::Case<'_> {
        crate::database::Case {
            panels: &self.loaded.panels,
            laws: self.laws.clone(),
            shadow: self.shadow.as_ref(),
            reference: self.choice.reference,
        }
    }
}

fn inertia_of(s: &str) -> Result<Inertia> {
    let [x, y, z] = config::three("--inertia", s, "three numbers Ix,Iy,Iz in kg·m²")?;
    Inertia::new(x, y, z)
}

/// The q modulation of `--q-orbit`; `atmosphere` needs the environment inputs.
fn modulation(
    o: &args::IntegrateOpts,
    env_inputs: Option<&crate::environment::EnvInputs>,
) -> Result<Modulation> {
    let text = o.q_orbit.trim();
    if text == "constant" {
        return Ok(Modulation::Constant);
    }
    if text == "atmosphere" {
        let Some(inputs) = env_inputs else {
            return Err(Error::parameter(
                "--q-orbit",
                text,
                "constant or day-night:R here (atmosphere needs a body and --altitude-km: fmfray stability MESH --altitude-km H --response FILE --q-orbit atmosphere)",
            ));
        };
        let along = crate::environment::along_orbit(inputs, ORBIT_SAMPLES)?;
        let q0 = along[0].dynamic_pressure;
        return Ok(Modulation::Table {
            values: along.iter().map(|e| e.dynamic_pressure / q0).collect(),
        });
    }
    if let Some(r) = text.strip_prefix("day-night:") {
        if let Ok(r) = r.trim().parse::<f64>() {
            if r.is_finite() && r >= 1.0 {
                return Ok(Modulation::DayNight { ratio: r });
            }
        }
    }
    Err(Error::parameter(
        "--q-orbit",
        text,
        "constant, day-night:R with a ratio R ≥ 1, or atmosphere",
    ))
}

/// Samples of the atmosphere along one orbit for `--q-orbit atmosphere` (every 5° of argument of
/// latitude).
const ORBIT_SAMPLES: usize = 72;

/// Integrates `sys` as `o` says; returns the CSV, a plot and the Floquet report lines.
fn run_response(
    sys: &Linear,
    o: &args::IntegrateOpts,
    plot: Option<&std::path::Path>,
    title: &str,
) -> Result<(String, Vec<String>, serde_json::Value)> {
    let x0 = config::three(
        "--initial-deg",
        &o.initial_deg,
        "three angles θ,φ,ψ in degrees",
    )?;
    if !(o.orbits.is_finite()
        && o.orbits > 0.0
        && o.orbits <= 1e4
        && (16..=1_000_000).contains(&o.samples_per_orbit))
    {
        return Err(Error::parameter(
            "--orbits/--samples-per-orbit",
            format!("{}/{}", o.orbits, o.samples_per_orbit),
            "0 < orbits ≤ 1e4 and 16…1e6 samples per orbit",
        ));
    }
    // About 10 M RK4 steps a second here: refuse what would take more than a few minutes.
    const MAX_STEPS: f64 = 2e9;
    let work = sys.work_estimate(o.orbits, o.samples_per_orbit);
    if work > MAX_STEPS {
        return Err(Error::parameter(
            "--orbits",
            o.orbits,
            &format!(
                "fewer orbits: this stiffness needs about {work:.1e} integration steps (bound {MAX_STEPS:.0e}, minutes); the linear response of so stiff a system is a fast oscillation whose envelope the Floquet multipliers already give"
            ),
        ));
    }
    let r0 = config::three(
        "--initial-rates",
        &o.initial_rates,
        "three rates in degrees per orbit",
    )?;
    // d/dτ with τ = n t: a rate of r deg per orbit is r·(π/180)/(2π) rad per unit τ.
    let per_tau = |r: f64| r.to_radians() / (2.0 * std::f64::consts::PI);
    let path = sys.integrate(
        [
            x0[0].to_radians(),
            per_tau(r0[0]),
            x0[1].to_radians(),
            per_tau(r0[1]),
            x0[2].to_radians(),
            per_tau(r0[2]),
        ],
        o.orbits,
        o.samples_per_orbit,
    );
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut csv = String::from("orbit,theta_deg,phi_deg,psi_deg\n");
    for (t, x) in &path {
        csv += &format!(
            "{},{},{},{}\n",
            t / two_pi,
            x[0].to_degrees(),
            x[2].to_degrees(),
            x[4].to_degrees()
        );
    }
    let (pitch, roll_yaw) = (sys.pitch_floquet(), sys.roll_yaw_floquet());
    let fmt = |l: &[(f64, f64)]| {
        l.iter()
            .map(|(a, b)| format!("{a:.6}{b:+.6}i"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let verdict = |r: f64| {
        if r <= 1.0 + 1e-6 {
            "bounded"
        } else {
            "growing"
        }
    };
    let (rp, rr) = (spectral_radius(&pitch), spectral_radius(&roll_yaw));
    let lines = vec![
        format!(
            "pitch Floquet multipliers over one orbit: {} (max |λ| = {rp:.6}: {})",
            fmt(&pitch),
            verdict(rp)
        ),
        format!(
            "roll–yaw Floquet multipliers over one orbit: {} (max |λ| = {rr:.6}: {})",
            fmt(&roll_yaw),
            verdict(rr)
        ),
    ];
    if let Some(p) = plot {
        let pick = |i: usize| -> Vec<(f64, f64)> {
            path.iter()
                .map(|(t, x)| (t / two_pi, x[i].to_degrees()))
                .collect()
        };
        let growth = |what: &str, r: f64| {
            format!(
                "{what}: largest Floquet multiplier |λ| = {} per orbit ({})",
                crate::output::format_short(r),
                verdict(r)
            )
        };
        let chart = crate::plot::charts::ResponsePlot {
            title,
            notes: vec![growth("pitch", rp), growth("roll–yaw", rr)],
            series: vec![
                ("pitch θ".into(), pick(0)),
                ("roll φ".into(), pick(2)),
                ("yaw ψ".into(), pick(4)),
            ],
            bound_deg: crate::plot::charts::SMALL_ANGLE_BOUND_DEG,
        };
        crate::plot::write_image(p, "plot", &chart, RESPONSE)?;
    }
    let json = serde_json::json!({
        "pitch_floquet": pitch, "roll_yaw_floquet": roll_yaw,
        "pitch_max_abs": rp, "roll_yaw_max_abs": rr, "modulation": sys.modulation,
    });
    Ok((csv, lines, json))
}

/// Line charts are 1000 × 650 px; the three-panel response 1000 × 900; the two-panel stability
/// map 1400 × 700.
const CHART: (u32, u32) = (1000, 650);
const RESPONSE: (u32, u32) = (1000, 900);
const MAP: (u32, u32) = (1400, 700);

/// `fmfray stability`'s analysis, before anything is printed: the JSON document
/// (`--format json`) and the text report; what the command line prints and the Python package
/// returns (the same code for both).
pub struct StabilityOutput {
    /// Trim, derivatives \[1/rad\], inertia ratios, stiffness, conditions, verdict, scan and
    /// response summary.
    pub doc: serde_json::Value,
    /// The text report.
    pub text: String,
}

/// `fmfray stability`: prints [`stability_output`].
pub(super) fn stability(a: args::StabilityArgs) -> Result<()> {
    let out = stability_output(&a, None)?;
    if a.format == "json" {
        let text =
            serde_json::to_string_pretty(&out.doc).map_err(|e| Error::Output(e.to_string()))?;
        emit(None, &(text + "\n"))
    } else {
        emit(None, &out.text)
    }
}

/// Sets up and runs the stability analysis (trim, derivatives, conditions, the optional
/// centre-of-mass scan and response, whose plots and CSV are written where their options say);
/// `preloaded` replaces loading the mesh.
pub fn stability_output(
    a: &args::StabilityArgs,
    preloaded: Option<std::sync::Arc<config::LoadedMesh>>,
) -> Result<StabilityOutput> {
    use crate::stability::{
        cog_scan, conditions, derivatives, neutral_point, orbit_rate, stiffness, trim,
    };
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
    )?;
    let scan_xs = a
        .cog_scan
        .as_deref()
        .map(|t| crate::database::parse_range("--cog-scan", t))
        .transpose()?;
    if a.cog_scan_plot.is_some() && scan_xs.is_none() {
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
    let inertia = inertia_of(&a.inertia)?;
    let body = Body::new(&a.body, "stability", preloaded)?;
    let env_inputs = match a.body.env.altitude()? {
        Some(h) => Some(a.body.env.inputs(h)?),
        None => None,
    };
    let modulation = modulation(&a.integrate, env_inputs.as_ref())?;
    let (environment, choice) = (&body.environment, &body.choice);
    let case = body.case();
    let (ta, tb) = trim(&case, 10.0)?;
    let (a0, b0) = (ta.unwrap_or(0.0), tb.unwrap_or(0.0));
    let d = derivatives(&case, a0, b0)?;
    let k = inertia.ratios();
    let (q, n) = match &environment {
        Some(e) => (e.dynamic_pressure, orbit_rate(e.inputs.altitude_km)),
        None => (0.0, f64::NAN),
    };
    let (a_p, a_y) = if environment.is_some() {
        stiffness(
            q,
            choice.reference.area,
            choice.reference.length,
            n,
            &inertia,
            &d,
        )
    } else {
        (0.0, 0.0)
    };
    let conds = conditions(k, a_p, a_y);
    let linear = conds[..4].iter().all(|c| c.holds);
    let lyapunov = conds[4..].iter().all(|c| c.holds);
    let verdict = match (linear, lyapunov) {
        (_, true) => "stable (sufficient Lyapunov conditions hold)",
        (true, false) => "marginally stable in the linear model (all roots imaginary); the sufficient conditions do not all hold",
        (false, _) => "unstable",
    };
    let mesh_name = a.body.mesh.label();
    let scan = match &scan_xs {
        Some(xs) => Some(cog_scan(&case, a0, b0, xs)?),
        None => None,
    };
    let neutral = scan.as_deref().and_then(neutral_point);
    if let (Some(scan), Some(p)) = (&scan, &a.cog_scan_plot) {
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
            vlines: neutral
                .map(|x| {
                    // To 0.1 mm, and a rounded -0 printed as 0.
                    let r = (x * 1e4).round() / 1e4 + 0.0;
                    vec![(x, format!("neutral point x = {r} m"))]
                })
                .unwrap_or_default(),
        };
        crate::plot::write_image(p, "plot", &chart, CHART)?;
    }
    if let Some(p) = &a.map {
        let title = format!(
            "{mesh_name}: pitch and roll–yaw stability in the σ_x–σ_z plane (docs/physics.md §9)"
        );
        let chart = StabilityMap {
            title: &title,
            a_p,
            a_y,
            point: (k[0], k[2]),
            cells: 200,
        };
        crate::plot::write_image(p, "--map", &chart, MAP)?;
    }
    let response = match &a.response {
        Some(path) => {
            let sys = Linear {
                k,
                a_p,
                a_y,
                modulation,
            };
            let title = format!("{mesh_name}: linearised attitude response");
            let (csv, lines, json) =
                run_response(&sys, &a.integrate, a.response_plot.as_deref(), &title)?;
            crate::output::write_atomic(path, csv.as_bytes())?;
            Some((lines, json))
        }
        None => None,
    };
    let doc = serde_json::json!({
        "trim_alpha_deg": ta, "trim_beta_deg": tb, "step_deg": crate::stability::STEP_DEG,
        "derivatives_per_rad": d, "cm_alpha": d.cm_alpha(), "cn_beta": d.cn_beta(),
        "inertia_kg_m2": inertia.principal, "k1_k2_k3": k, "q_pa": q, "orbit_rate_rad_s": n,
        "a_p": a_p, "a_y": a_y, "conditions": conds, "verdict": verdict,
        "reference": choice.reference, "environment": environment,
        "cog_scan": scan, "neutral_point_x_m": neutral,
        "response": response.as_ref().map(|r| &r.1),
    });
    let text = {
        let mut s = String::new();
        let f = |v: Option<f64>| v.map_or("none within ±10°".to_string(), |x| format!("{x:.4}°"));
        s += &format!("trim: α* = {}, β* = {} (C_m = 0, C_n = 0)\n", f(ta), f(tb));
        s += &format!(
            "derivatives at trim (central differences ±{}°) [1/rad]:\n",
            crate::stability::STEP_DEG
        );
        let names = ["C_D", "C_S", "C_L", "C_l", "C_m", "C_n"];
        for (i, nm) in names.iter().enumerate() {
            s += &format!(
                "  ∂{nm}/∂α = {:+.6}   ∂{nm}/∂β = {:+.6}\n",
                d.d_alpha[i], d.d_beta[i]
            );
        }
        let word = |restoring: bool| {
            if restoring {
                "restoring"
            } else {
                "destabilising"
            }
        };
        s += &format!(
            "C_mα = {:+.6} /rad ({}), C_nβ = {:+.6} /rad ({})\n",
            d.cm_alpha(),
            word(d.cm_alpha() < 0.0),
            d.cn_beta(),
            word(d.cn_beta() > 0.0)
        );
        s += &format!(
            "inertia Ix, Iy, Iz = {:?} kg·m²; k1 = σ_x = {:.5}, k2 = {:.5}, k3 = σ_z = {:.5}\n",
            inertia.principal, k[0], k[1], k[2]
        );
        match &environment {
            Some(e) => s += &format!("q = {:.4e} Pa at {} km, n = {:.5e} rad/s; aerodynamic stiffness a_p = {:.5}, a_y = {:.5}\n", q, e.inputs.altitude_km, n, a_p, a_y),
            None => s += "no --altitude-km: gravity gradient only (a_p = a_y = 0)\n",
        }
        for c in &conds {
            s += &format!(
                "  {:<26} {:+.6}  {}\n",
                c.name,
                c.margin,
                if c.holds { "holds" } else { "FAILS" }
            );
        }
        s += &format!("verdict: {verdict}\n");
        if let Some(scan) = &scan {
            s += "centre-of-mass scan (mesh-frame x; y, z as --cog):\n  x_m        C_mα [1/rad]   C_nβ [1/rad]\n";
            for c in scan {
                s += &format!(
                    "  {:<10.4} {:+.6}      {:+.6}\n",
                    c.x_m, c.cm_alpha, c.cn_beta
                );
            }
            match neutral {
                Some(x) => s += &format!("neutral point (C_mα = 0): x = {x:.5} m; a centre of mass ahead of it is statically stable in pitch\n"),
                None => s += "neutral point: none (C_mα does not change with x)\n",
            }
        }
        if let Some((lines, _)) = &response {
            for l in lines {
                s += l;
                s.push('\n');
            }
        }
        s
    };
    Ok(StabilityOutput { doc, text })
}

pub(super) fn response(a: args::ResponseArgs) -> Result<()> {
    let inertia = inertia_of(&a.inertia)?;
    if !(a.a_p.is_finite() && a.a_y.is_finite()) {
        return Err(Error::parameter(
            "--a-p/--a-y",
            format!("{}/{}", a.a_p, a.a_y),
            "finite stiffness values",
        ));
    }
    let sys = Linear {
        k: inertia.ratios(),
        a_p: a.a_p,
        a_y: a.a_y,
        modulation: modulation(&a.integrate, None)?,
    };
    let (csv, lines, _) = run_response(
        &sys,
        &a.integrate,
        a.plot.as_deref(),
        "linearised attitude response",
    )?;
    if !a.quiet {
        for l in lines {
            eprintln!("{l}");
        }
    }
    emit(None, &csv)
}

pub(super) fn dumping(a: args::DumpingArgs) -> Result<()> {
    use crate::stability::dumping::{capacity, delta_v_per_year};
    if a.body.env.altitude_km.is_none() {
        return Err(Error::parameter(
            "--altitude-km",
            "(none)",
            "an altitude: the dynamic pressure and orbit period come from the atmosphere",
        ));
    }
    if !(a.offset_limit.is_finite()
        && a.offset_limit > 0.0
        && a.offset_limit <= 45.0
        && (2..=101).contains(&a.steps))
    {
        return Err(Error::parameter(
            "--offset-limit/--steps",
            format!("{}/{}", a.offset_limit, a.steps),
            "a limit in (0, 45] degrees and 2…101 steps",
        ));
    }
    if let Some(m) = a.mass {
        if !(m.is_finite() && m > 0.0) {
            return Err(Error::parameter("--mass", m, "a mass > 0 kg"));
        }
    }
    let body = Body::new(&a.body, "dumping", None)?;
    let env = body.environment.as_ref().expect("altitude given");
    let choice = &body.choice;
    let case = body.case();
    let (ta, tb) = crate::stability::trim(&case, 10.0)?;
    let trim = (ta.unwrap_or(0.0), tb.unwrap_or(0.0));
    let period = 2.0 * std::f64::consts::PI / crate::stability::orbit_rate(env.inputs.altitude_km);
    let drives = a
        .arrays
        .iter()
        .map(|spec| config::parse_drive("--array", spec, &body.loaded))
        .collect::<Result<Vec<_>>>()?;
    let progress = super::Progress::new(
        if drives.is_empty() {
            a.steps * a.steps
        } else {
            a.steps
        },
        if drives.is_empty() {
            "attitudes"
        } else {
            "array angles"
        },
        false,
    );
    let caps = if drives.is_empty() {
        capacity(
            &case,
            trim,
            a.offset_limit,
            a.steps,
            env.dynamic_pressure,
            period,
            &|d| progress.tick(d),
        )?
    } else {
        if !(a.array_limit.is_finite() && a.array_limit > 0.0 && a.array_limit <= 90.0) {
            return Err(Error::parameter(
                "--array-limit",
                a.array_limit,
                "an angle in (0, 90] degrees",
            ));
        }
        crate::stability::dumping::array_capacity(
            &body.loaded.panels,
            &body.laws,
            &|moved: &crate::mesh::Panels| body.shadow_for(moved),
            choice.reference,
            trim,
            &drives,
            (a.array_limit, a.steps),
            (env.dynamic_pressure, period),
            &|d| progress.tick(d),
        )?
    };
    drop(progress);
    let control = if drives.is_empty() {
        format!("attitude offsets within ±{}°", a.offset_limit)
    } else {
        format!(
            "array angle θ within ±{}° at the trim attitude ({} drive{}, {} panels)",
            a.array_limit,
            drives.len(),
            if drives.len() == 1 { "" } else { "s" },
            drives.iter().map(|d| d.panels.len()).sum::<usize>()
        )
    };
    let at = |v: (f64, f64)| {
        if drives.is_empty() {
            format!("(α, β) = ({:.2}, {:.2})°", v.0, v.1)
        } else {
            format!("θ = {:.2}°", v.0)
        }
    };
    let names = ["roll (x)", "pitch (y)", "yaw (z)"];
    let text = if a.format == "json" {
        let dv: Vec<Option<f64>> = caps
            .iter()
            .map(|c| a.mass.map(|m| delta_v_per_year(c.drag_increment_n, m)))
            .collect();
        let doc = serde_json::json!({"trim_deg": trim, "q_pa": env.dynamic_pressure, "period_s": period, "control": control, "offset_limit_deg": a.offset_limit, "array_limit_deg": (!drives.is_empty()).then_some(a.array_limit), "axes": caps, "delta_v_per_year_m_s": dv, "reference": choice.reference});
        serde_json::to_string_pretty(&doc).map_err(|e| Error::Output(e.to_string()))? + "\n"
    } else if a.format == "text" {
        let mut s = format!(
            "q = {:.4e} Pa at {} km, orbit period {:.1} s, trim (α, β) = ({:.3}, {:.3})°, control: {control}\n",
            env.dynamic_pressure, env.inputs.altitude_km, period, trim.0, trim.1
        );
        for (c, n) in caps.iter().zip(names) {
            s += &format!(
                "{n:<10} torque {:+.4e} N·m at {}, {:+.4e} N·m at {}; momentum per orbit {:.4e} N·m·s; drag increment {:+.4e} N",
                c.max_torque_nm, at(c.max_at_deg), c.min_torque_nm, at(c.min_at_deg), c.momentum_per_orbit_nms, c.drag_increment_n
            );
            if let Some(m) = a.mass {
                s += &format!(
                    " (ΔV {:.4e} m/s per year at {m} kg)",
                    delta_v_per_year(c.drag_increment_n, m)
                );
            }
            s += "\n";
        }
        s
    } else {
        return Err(Error::parameter("--format", &a.format, "text or json"));
    };
    emit(None, &text)
}

/// A finished `orbit` run: the orbit as flown and, with offsets, the nominal orbit beside it.
pub struct OrbitOutput {
    /// The orbit as flown (with the offsets).
    pub run: crate::stability::orbit::OrbitRun,
    /// The same orbit with no attitude or tracking offsets (when any offset is given): the
    /// offsets' effect on each axis (e.g. a roll or yaw dumping offset's coupling into pitch)
    /// is the difference.
    pub nominal: Option<crate::stability::orbit::OrbitRun>,
    /// The inputs as the JSON records them.
    pub inputs: serde_json::Value,
    /// The arrays' count.
    arrays: usize,
}

impl OrbitOutput {
    /// The table per position as CSV.
    pub fn csv(&self) -> String {
        let mut head = vec!["u_deg", "t_s", "lat_deg", "lon_deg", "sunlit"];
        let thetas: Vec<String> = (1..=self.arrays).map(|k| format!("theta{k}_deg")).collect();
        head.extend(thetas.iter().map(String::as_str));
        head.extend([
            "incidence_deg",
            "alpha_deg",
            "beta_deg",
            "q_pa",
            "tx_nm",
            "ty_nm",
            "tz_nm",
            "hx_nms",
            "hy_nms",
            "hz_nms",
            "drag_n",
            "drag_feathered_n",
        ]);
        let mut s = head.join(",") + "\n";
        for p in &self.run.points {
            let mut v = vec![
                p.u_deg,
                p.t_s,
                p.lat_deg,
                p.lon_deg,
                f64::from(u8::from(p.sunlit)),
            ];
            v.extend(&p.theta_deg);
            v.extend([p.incidence_deg, p.alpha_deg, p.beta_deg, p.q_pa]);
            v.extend(p.torque_nm);
            v.extend(p.momentum_nms);
            v.extend([p.drag_n, p.drag_feathered_n]);
            let line: Vec<String> = v.into_iter().map(crate::output::format_number).collect();
            s += &(line.join(",") + "\n");
        }
        s
    }

    /// The document `--format json` writes: version, inputs, summary and every point.
    pub fn doc(&self) -> serde_json::Value {
        serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "command": "orbit",
            "inputs": self.inputs,
            "summary": self.summary(),
            "points": self.run.points,
        })
    }

    /// The summary as JSON values.
    pub fn summary(&self) -> serde_json::Value {
        let r = &self.run;
        let mut v = serde_json::json!({
            "period_s": r.period_s,
            "sun_beta_deg": r.sun_beta_deg,
            "eclipse_fraction": r.eclipse_fraction,
            "eclipse_fraction_sampled": r.eclipse_fraction_sampled,
            "momentum_per_orbit_nms": r.momentum_per_orbit_nms,
            "peak_torque_nm": peak(r),
            "mean_drag_n": r.mean_drag_n,
            "mean_drag_feathered_n": r.mean_drag_feathered_n,
            "drag_impulse_per_orbit_ns": r.mean_drag_n * r.period_s,
            "tracking_drag_cost_per_orbit_ns": (r.mean_drag_n - r.mean_drag_feathered_n) * r.period_s,
        });
        if let Some(n) = &self.nominal {
            let h = r.momentum_per_orbit_nms;
            let h0 = n.momentum_per_orbit_nms;
            v["nominal_momentum_per_orbit_nms"] = serde_json::json!(h0);
            v["offset_momentum_change_nms"] =
                serde_json::json!([h[0] - h0[0], h[1] - h0[1], h[2] - h0[2]]);
            v["nominal_mean_drag_n"] = serde_json::json!(n.mean_drag_n);
        }
        v
    }

    /// The summary as text lines.
    pub fn text(&self) -> String {
        let r = &self.run;
        let h = r.momentum_per_orbit_nms;
        let pk = peak(r);
        let mut s = format!(
            "orbit: period {:.1} s, Sun {:.2}° above the orbit plane, eclipse {:.4} of the orbit (closed form; {:.4} of the positions)\n\
             momentum per orbit [N·m·s]: roll {:+.4e}, pitch {:+.4e}, yaw {:+.4e} (peak torque {:.3e}, {:.3e}, {:.3e} N·m)\n\
             drag: mean {:.4e} N as flown, {:.4e} N feathered; tracking costs {:+.4e} N·s per orbit\n",
            r.period_s,
            r.sun_beta_deg,
            r.eclipse_fraction,
            r.eclipse_fraction_sampled,
            h[0],
            h[1],
            h[2],
            pk[0],
            pk[1],
            pk[2],
            r.mean_drag_n,
            r.mean_drag_feathered_n,
            (r.mean_drag_n - r.mean_drag_feathered_n) * r.period_s
        );
        if let Some(n) = &self.nominal {
            let h0 = n.momentum_per_orbit_nms;
            s += &format!(
                "without the offsets [N·m·s]: roll {:+.4e}, pitch {:+.4e}, yaw {:+.4e}; the offsets change them by {:+.4e}, {:+.4e}, {:+.4e}\n",
                h0[0], h0[1], h0[2], h[0] - h0[0], h[1] - h0[1], h[2] - h0[2]
            );
        }
        s
    }
}

/// The largest |torque| per axis along the orbit \[N·m\].
fn peak(r: &crate::stability::orbit::OrbitRun) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for p in &r.points {
        for (m, t) in m.iter_mut().zip(p.torque_nm) {
            *m = m.max(t.abs());
        }
    }
    m
}

/// Sets up and flies `orbit` (checks, body, orbit, Sun, arrays, the atmosphere along the orbit)
/// without writing anything; `preloaded` replaces loading the mesh (a mesh made in Python).
pub fn orbit_output(
    a: &args::OrbitArgs,
    preloaded: Option<std::sync::Arc<config::LoadedMesh>>,
) -> Result<OrbitOutput> {
    use crate::stability::orbit::{self, CircularOrbit, Offsets, OrbitSetup, TrackedArray};
    let env_o = &a.body.env;
    let h = env_o.altitude()?.ok_or_else(|| {
        Error::parameter(
            "--altitude-km",
            "(none)",
            "an altitude: the orbit's radius and the atmosphere along it",
        )
    })?;
    let inclination = env_o.inclination.ok_or_else(|| {
        Error::parameter(
            "--inclination",
            "(none)",
            "the orbit's inclination in degrees",
        )
    })?;
    let date = env_o.date.as_deref().ok_or_else(|| {
        Error::parameter(
            "--date",
            "(none)",
            "the epoch (ISO 8601 UTC): it places the Sun",
        )
    })?;
    if !(inclination.is_finite() && (0.0..=180.0).contains(&inclination)) {
        return Err(Error::parameter(
            "--inclination",
            inclination,
            "0 to 180 degrees",
        ));
    }
    let night: orbit::Night = a.night.parse()?;
    for (flag, v, lim) in [
        ("--track-offset", a.track_offset, 180.0),
        ("--roll-offset", a.roll_offset, 90.0),
        ("--pitch-offset", a.pitch_offset, 90.0),
        ("--yaw-offset", a.yaw_offset, 180.0),
    ] {
        if !(v.is_finite() && v.abs() <= lim) {
            return Err(Error::parameter(
                flag,
                v,
                &format!("an angle within ±{lim}°"),
            ));
        }
    }
    super::check_database_outputs(&a.format, a.out.as_deref(), a.plot.as_deref(), None)?;
    let (y, mo, d, hh, mi, sec) = crate::environment::parse_date(date)?;
    let jd = crate::environment::sun::julian_date(y, mo, d, hh, mi, sec);
    let sun = crate::environment::sun::sun_position(jd).direction();
    let raan = match (a.ltan, a.raan) {
        (Some(l), None) if l.is_finite() && (0.0..=24.0).contains(&l) => {
            orbit::raan_from_ltan(l, sun)
        }
        (Some(l), None) => return Err(Error::parameter("--ltan", l, "0 to 24 hours")),
        (None, Some(r)) if r.is_finite() => r.to_radians().rem_euclid(std::f64::consts::TAU),
        (None, Some(r)) => return Err(Error::parameter("--raan", r, "an angle in degrees")),
        _ => {
            return Err(Error::parameter(
                "--ltan/--raan",
                "(none)",
                "the node: --ltan HOURS (local time of the ascending node) or --raan DEG",
            ))
        }
    };
    let body = Body::new(&a.body, "orbit", preloaded)?;
    let face = a
        .sun_face
        .as_deref()
        .map(|f| config::three("--sun-face", f, "NX,NY,NZ (mesh frame)"))
        .transpose()?;
    let arrays = a
        .track
        .iter()
        .map(|spec| {
            let drive = config::parse_drive("--track", spec, &body.loaded)?;
            let f = face.ok_or_else(|| {
                Error::parameter(
                    "--sun-face",
                    "(none)",
                    "the arrays' cell-side normal at θ = 0 (mesh frame), e.g. 0,0,1",
                )
            })?;
            let n = crate::frames::mesh_to_body(glam::DVec3::from_array(f));
            if n.length() == 0.0 || n.normalize().dot(drive.axis).abs() > 1e-6 {
                return Err(Error::parameter(
                    "--sun-face",
                    format!("{f:?}"),
                    "a normal at right angles to every --track axis",
                ));
            }
            Ok(TrackedArray {
                drive,
                sun_face: n.normalize(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let offsets = Offsets {
        roll: a.roll_offset.to_radians(),
        pitch: a.pitch_offset.to_radians(),
        yaw: a.yaw_offset.to_radians(),
    };
    let setup = OrbitSetup {
        orbit: CircularOrbit {
            altitude_m: h * 1e3,
            inclination: inclination.to_radians(),
            raan,
        },
        sun,
        arrays,
        offsets,
        track_offset: a.track_offset.to_radians(),
        night,
        positions: a.positions,
    };
    let shadow = |moved: &crate::mesh::Panels| body.shadow_for(moved);
    let aero = orbit::Aero {
        panels: &body.loaded.panels,
        laws: &body.laws,
        reference: body.choice.reference,
        shadow: &shadow,
    };
    let inputs = env_o.inputs(h)?;
    let q = |u: f64, lat: f64, lon: f64| -> Result<f64> {
        let mut at = inputs.clone();
        at.latitude_deg = lat.to_degrees();
        at.longitude_deg = (lon.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
        at.arg_latitude_deg = u.to_degrees();
        Ok(crate::environment::compute(&at)?.dynamic_pressure)
    };
    let offset_given = [a.track_offset, a.roll_offset, a.pitch_offset, a.yaw_offset]
        .iter()
        .any(|&v| v != 0.0);
    let runs = if offset_given { 2 } else { 1 };
    let progress = super::Progress::new(a.positions * runs, "orbit positions", a.quiet);
    let g = orbit::gmst(jd);
    let run = orbit::fly(&setup, &aero, &q, g, &|k| progress.tick(k))?;
    let nominal = if offset_given {
        let plain = OrbitSetup {
            offsets: Offsets::default(),
            track_offset: 0.0,
            ..setup.clone()
        };
        Some(orbit::fly(&plain, &aero, &q, g, &|k| {
            progress.tick(a.positions + k)
        })?)
    } else {
        None
    };
    drop(progress);
    let inputs = serde_json::json!({
        "mesh": a.body.mesh.mesh,
        "orbit": setup.orbit,
        "date": date,
        "sun_eci": sun.to_array(),
        "offsets_deg": [a.roll_offset, a.pitch_offset, a.yaw_offset],
        "track_offset_deg": a.track_offset,
        "night": night,
        "arrays": a.track,
        "sun_face_mesh": face,
        "positions": a.positions,
        "reference": body.choice.reference,
        "model": a.body.flow.model,
        "shadow": a.body.shadow,
        "laws_at": "the reference gas at --altitude-km (q varies along the orbit, the coefficients do not)",
    });
    Ok(OrbitOutput {
        run,
        nominal,
        inputs,
        arrays: setup.arrays.len(),
    })
}

pub(super) fn orbit(a: args::OrbitArgs) -> Result<()> {
    let out = orbit_output(&a, None)?;
    let text = if a.format == "json" {
        serde_json::to_string_pretty(&out.doc()).map_err(|e| Error::Output(e.to_string()))? + "\n"
    } else {
        out.csv()
    };
    let image = match &a.plot {
        None => None,
        Some(p) => {
            let pts = &out.run.points;
            let series = |f: &dyn Fn(&crate::stability::orbit::OrbitPoint, usize) -> f64| {
                ["roll (x)", "pitch (y)", "yaw (z)"]
                    .iter()
                    .enumerate()
                    .map(|(i, n)| {
                        (
                            n.to_string(),
                            pts.iter().map(|p| (p.u_deg, f(p, i))).collect(),
                        )
                    })
                    .collect::<Vec<_>>()
            };
            let title = format!(
                "{} — {} km, i = {}°, Sun {:.1}° above the plane, night: {}",
                a.body.mesh.label(),
                a.body.env.altitude()?.unwrap_or_default(),
                a.body.env.inclination.unwrap_or(0.0),
                out.run.sun_beta_deg,
                a.night
            );
            let chart = crate::plot::charts::Stacked(vec![
                LinePlot {
                    title: &title,
                    x_label: "argument of latitude u [deg]",
                    y_label: "aerodynamic torque [N·m]",
                    series: series(&|p, i| p.torque_nm[i]),
                    markers: false,
                    vlines: Vec::new(),
                },
                LinePlot {
                    title: "accumulated momentum from the node",
                    x_label: "argument of latitude u [deg]",
                    y_label: "momentum [N·m·s]",
                    series: series(&|p, i| p.momentum_nms[i]),
                    markers: false,
                    vlines: Vec::new(),
                },
            ]);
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
        &text,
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

/// `fmfray perigee`: the flags to a [`crate::stability::perigee_job::PerigeeJob`].
pub fn perigee_job(a: &args::PerigeeArgs) -> Result<crate::stability::perigee_job::PerigeeJob> {
    use crate::stability::perigee::{ArrayAngle, FreeArray, Wheels};
    let table = crate::stability::perigee_job::load_table(&a.database)?;
    let orbit = crate::stability::pass::EllipticOrbit::from_altitudes(
        a.perigee_km * 1e3,
        a.apogee_km * 1e3,
        a.inclination.to_radians(),
        a.raan.to_radians(),
        a.arg_perigee.to_radians(),
    )?;
    if !(a.ceiling_km.is_finite() && a.ceiling_km <= 1000.0) {
        return Err(Error::parameter(
            "--ceiling-km",
            a.ceiling_km,
            "an altitude up to 1000 km (NRLMSISE-00's range; the torques above are negligible)",
        ));
    }
    let v: Vec<f64> = a
        .inertia
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .unwrap_or_default();
    let inertia = match v.as_slice() {
        [x, y, z] => glam::DMat3::from_diagonal(glam::DVec3::new(*x, *y, *z)),
        // Products of inertia I_xy = ∫xy dm: the tensor's off-diagonal entries are −I_xy.
        [x, y, z, xy, xz, yz] => glam::DMat3::from_cols(
            glam::DVec3::new(*x, -xy, -xz),
            glam::DVec3::new(-xy, *y, -yz),
            glam::DVec3::new(-xz, -yz, *z),
        ),
        _ => {
            return Err(Error::parameter(
                "--inertia",
                &a.inertia,
                "IXX,IYY,IZZ[,IXY,IXZ,IYZ] in kg·m² (body axes, about the centre of mass)",
            ))
        }
    };
    let wheels = match a.wheels.as_str() {
        "orthogonal" => Wheels::orthogonal(a.wheel_momentum, a.wheel_torque)?,
        "pyramid" => Wheels::pyramid(a.pyramid_deg.to_radians(), a.wheel_momentum, a.wheel_torque)?,
        w => return Err(Error::parameter("--wheels", w, "orthogonal or pyramid")),
    };
    let h0 = match &a.wheel_h0 {
        None => vec![0.0; wheels.n()],
        Some(s) => crate::database::parse_range("--wheel-h0", s)?,
    };
    let cost: crate::stability::perigee::Cost = a.cost.parse()?;
    let array = match a.array.as_str() {
        "fixed" => ArrayAngle::Fixed(a.array_angle.to_radians()),
        "free" => {
            let hinge = table.axes.get(2).ok_or_else(|| {
                Error::parameter(
                    "--array",
                    "free",
                    &format!(
                        "a table with a hinge axis ({} has only {}): sweep with --hinge and --hinge-angles",
                        a.database.display(),
                        table.axes.iter().map(|x| x.name.as_str()).collect::<Vec<_>>().join(", ")
                    ),
                )
            })?;
            let range = match &a.array_range {
                None => (hinge.knots[0], *hinge.knots.last().expect("knots")),
                Some(r) => {
                    let v = crate::database::parse_range("--array-range", &r.replace(':', ","))?;
                    match v.as_slice() {
                        [lo, hi] => (lo.to_radians(), hi.to_radians()),
                        _ => return Err(Error::parameter("--array-range", r, "LO:HI in degrees")),
                    }
                }
            };
            let need = |flag: &str, v: &Option<String>, what: &str| -> Result<glam::DVec3> {
                let s = v
                    .as_deref()
                    .ok_or_else(|| Error::parameter(flag, "(none)", what))?;
                let b = crate::frames::mesh_to_body(glam::DVec3::from_array(config::three(
                    flag, s, what,
                )?));
                if b.length() == 0.0 {
                    return Err(Error::parameter(flag, s, what));
                }
                Ok(b.normalize())
            };
            let axis = need(
                "--array-axis",
                &a.array_axis,
                "the hinge axis X,Y,Z (mesh frame)",
            )?;
            let normal = need(
                "--sun-face",
                &a.sun_face,
                "the cells' normal X,Y,Z at angle 0 (mesh frame)",
            )?;
            if normal.dot(axis).abs() > 1e-6 {
                return Err(Error::parameter(
                    "--sun-face",
                    a.sun_face.as_deref().unwrap_or_default(),
                    "a normal at right angles to --array-axis",
                ));
            }
            if !(a.sun_max_deg.is_finite() && (0.0..=180.0).contains(&a.sun_max_deg)) {
                return Err(Error::parameter(
                    "--sun-max-deg",
                    a.sun_max_deg,
                    "0 to 180 degrees",
                ));
            }
            ArrayAngle::Free {
                array: FreeArray {
                    axis,
                    normal,
                    range,
                    rate_max: a.array_rate.to_radians(),
                    sun_floor: if a.sun_max_deg >= 180.0 {
                        -2.0
                    } else {
                        a.sun_max_deg.to_radians().cos()
                    },
                },
                start: a.array_angle.to_radians(),
            }
        }
        s => return Err(Error::parameter("--array", s, "fixed or free")),
    };
    if !(1..=1000).contains(&a.intervals) || !(1..=40).contains(&a.nodes) {
        return Err(Error::parameter(
            "--intervals/--nodes",
            format!("{}/{}", a.intervals, a.nodes),
            "1 to 1000 intervals of 1 to 40 Legendre–Gauss points",
        ));
    }
    if !(a.tol.is_finite() && a.tol > 0.0 && a.tol < 1e-2) {
        return Err(Error::parameter("--tol", a.tol, "a tolerance in (0, 0.01)"));
    }
    let indices = match (a.f107, a.f107a, a.ap) {
        (Some(f), Some(fa), Some(ap)) => Some((f, fa, ap)),
        (None, None, None) => None,
        _ => {
            return Err(Error::parameter(
                "--f107/--f107a/--ap",
                "(some)",
                "all three solar indices together, or none",
            ))
        }
    };
    let inputs = serde_json::json!({
        "database": a.database.display().to_string(),
        "table_axes": table.axes.iter().map(|x| &x.name).collect::<Vec<_>>(),
        "perigee_km": a.perigee_km, "apogee_km": a.apogee_km, "inclination_deg": a.inclination,
        "raan_deg": a.raan, "arg_perigee_deg": a.arg_perigee, "ceiling_km": a.ceiling_km,
        "date": a.date, "indices": indices.map(|i| [i.0, i.1, i.2]),
        "inertia_kgm2": inertia.to_cols_array_2d(), "wheels": a.wheels,
        "wheel_axes_body": wheels.axes.iter().map(|x| x.to_array()).collect::<Vec<_>>(),
        "wheel_momentum_nms": a.wheel_momentum, "wheel_torque_nm": a.wheel_torque,
        "wheel_h0_nms": h0, "cost": a.cost, "effort_weight": a.effort_weight,
        "rate_max_deg_s": a.rate_max, "array": a.array, "array_angle_deg": a.array_angle,
        "array_range": a.array_range, "array_rate_deg_s": a.array_rate,
        "array_axis": a.array_axis, "sun_face": a.sun_face, "sun_max_deg": a.sun_max_deg,
        "aero": !a.no_aero, "gravity_gradient": !a.no_gravity_gradient,
        "intervals": a.intervals, "nodes": a.nodes, "tol": a.tol,
    });
    Ok(crate::stability::perigee_job::PerigeeJob {
        table,
        orbit,
        ceiling_m: a.ceiling_km * 1e3,
        date: a.date.clone(),
        indices,
        inertia,
        wheels,
        h0,
        cost,
        effort_weight: a.effort_weight,
        rate_max: a.rate_max.to_radians(),
        array,
        aero: !a.no_aero,
        gravity_gradient: !a.no_gravity_gradient,
        mesh: crate::optimal::Mesh::uniform(a.intervals, a.nodes),
        settings: crate::optimal::SolverSettings {
            tol: a.tol,
            max_iter: a.max_iter,
            progress: !a.quiet,
        },
        inputs,
    })
}

pub(super) fn perigee(a: args::PerigeeArgs) -> Result<()> {
    super::check_database_outputs(&a.format, a.out.as_deref(), a.plot.as_deref(), None)?;
    if let Some(s) = &a.summary {
        crate::output::check_outputs(&[("--summary", Some(s))], None)?;
    }
    let job = perigee_job(&a)?;
    let run = crate::stability::perigee_job::run(&job)?;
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
                a.database
                    .file_name()
                    .map_or(a.database.display().to_string(), |f| f
                        .to_string_lossy()
                        .into_owned()),
                a.perigee_km,
                a.cost,
                a.array
            );
            Some((
                p,
                crate::plot::draw_image(format, 1200, 1300, &perigee_chart(&run, &title))?,
            ))
        }
    };
    super::visual::write_outputs(
        a.out.as_deref(),
        &text,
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
    Ok(())
}

/// Wheel momentum (optimal, nominal dashed by name), attitude from the orbital frame, flow angles
/// and array angle, stacked.
fn perigee_chart<'a>(
    run: &crate::stability::perigee_job::PerigeeRun,
    title: &'a str,
) -> crate::plot::charts::Stacked<'a> {
    let o = &run.optimal.rows;
    let n = run.axes.len();
    let mut h: Vec<(String, Vec<(f64, f64)>)> = (0..n)
        .map(|k| {
            (
                format!("wheel {} optimal", k + 1),
                o.iter().map(|r| (r.t_s, r.h_nms[k])).collect(),
            )
        })
        .collect();
    h.extend((0..n).map(|k| {
        (
            format!("wheel {} nominal attitude", k + 1),
            run.nominal
                .iter()
                .step_by(10)
                .map(|r| (r.t_s, r.h_nms[k]))
                .collect(),
        )
    }));
    let euler = ["roll", "pitch", "yaw"]
        .iter()
        .enumerate()
        .map(|(i, nm)| {
            (
                nm.to_string(),
                o.iter().map(|r| (r.t_s, r.euler_deg[i])).collect(),
            )
        })
        .collect();
    let angles = vec![
        (
            "α".to_string(),
            o.iter().map(|r| (r.t_s, r.alpha_deg)).collect(),
        ),
        (
            "β".to_string(),
            o.iter().map(|r| (r.t_s, r.beta_deg)).collect(),
        ),
        (
            "array".to_string(),
            o.iter().map(|r| (r.t_s, r.array_deg)).collect(),
        ),
    ];
    crate::plot::charts::Stacked(vec![
        LinePlot {
            title,
            x_label: "time from perigee [s]",
            y_label: "wheel momentum [N·m·s]",
            series: h,
            markers: false,
            vlines: Vec::new(),
        },
        LinePlot {
            title: "optimal attitude from the orbital frame (3-2-1)",
            x_label: "time from perigee [s]",
            y_label: "angle [deg]",
            series: euler,
            markers: false,
            vlines: Vec::new(),
        },
        LinePlot {
            title: "flow angles and array angle",
            x_label: "time from perigee [s]",
            y_label: "angle [deg]",
            series: angles,
            markers: false,
            vlines: Vec::new(),
        },
    ])
}
