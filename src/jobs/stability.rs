//! The thesis's attitude applications (docs/physics.md §9): passive stability about trim
//! (`fmfray stability`, `fmfray.stability`), the linearised attitude response
//! (`fmfray response`, `fmfray.response`) and momentum-dumping capacity (`fmfray dumping`,
//! `fmfray.dumping`).
//!
//! Units: inertia kg·m², angles in degrees where a field says `_deg` (trim, offsets, limits),
//! derivatives per radian, stiffness dimensionless (`a_p`, `a_y`: aerodynamic over
//! gravity-gradient, docs/physics.md §9), time in orbits for the response.

use super::body::{Body, BodySpec};
use super::setup::{DriveInput, LoadedMesh};
use super::Progress;
use crate::error::{Error, Result};
use crate::stability::dumping::AxisCapacity;
use crate::stability::response::{spectral_radius, Linear, Modulation, State};
use crate::stability::{CogPoint, Condition, Derivatives, Inertia};

/// The dynamic pressure around the orbit in the linearised response (docs/physics.md §9: a
/// periodic system, judged by its Floquet multipliers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QOrbit {
    /// `q` constant.
    Constant,
    /// `q ∝ 1 + ε cos τ` with `ε = (R−1)/(R+1)`: day to night ratio `R ≥ 1`.
    DayNight {
        /// `R`.
        ratio: f64,
    },
    /// NRLMSISE-00 along the circular orbit (stability only: it needs the body's altitude).
    Atmosphere,
}

impl std::str::FromStr for QOrbit {
    type Err = Error;
    /// `constant`, `day-night:R` or `atmosphere`.
    fn from_str(s: &str) -> Result<Self> {
        let text = s.trim();
        match text {
            "constant" => return Ok(Self::Constant),
            "atmosphere" => return Ok(Self::Atmosphere),
            _ => {}
        }
        if let Some(r) = text.strip_prefix("day-night:") {
            if let Ok(ratio) = r.trim().parse::<f64>() {
                return Ok(Self::DayNight { ratio });
            }
        }
        Err(Error::parameter(
            "q_orbit",
            text,
            "constant, day-night:R with a ratio R ≥ 1, or atmosphere",
        ))
    }
}

impl std::fmt::Display for QOrbit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Constant => write!(f, "constant"),
            Self::DayNight { ratio } => write!(f, "day-night:{ratio}"),
            Self::Atmosphere => write!(f, "atmosphere"),
        }
    }
}

/// How the linearised response is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResponseSettings {
    /// Initial pitch θ, roll φ, yaw ψ \[deg\].
    pub initial_deg: [f64; 3],
    /// Initial rates dθ/dt, dφ/dt, dψ/dt relative to the orbital frame \[deg per orbit\].
    pub initial_rates: [f64; 3],
    /// Orbits to integrate, in (0, 1e4].
    pub orbits: f64,
    /// Output rows per orbit, 16 … 1e6 (the integrator picks its own steps).
    pub samples_per_orbit: usize,
    /// `q` around the orbit.
    pub q_orbit: QOrbit,
}

impl Default for ResponseSettings {
    /// 1° on each angle, no rates, 10 orbits of 720 rows, constant `q`.
    fn default() -> Self {
        Self {
            initial_deg: [1.0; 3],
            initial_rates: [0.0; 3],
            orbits: 10.0,
            samples_per_orbit: 720,
            q_orbit: QOrbit::Constant,
        }
    }
}

/// Samples of the atmosphere along one orbit for [`QOrbit::Atmosphere`] (every 5° of argument
/// of latitude).
const ORBIT_SAMPLES: usize = 72;

/// About 3.6 M RK4 steps a second on this project's machine (issue 29 measured 53 s for a run
/// estimated at 1.9e8 steps): a response of more than 2e7 steps (about 6 s) is refused.
const MAX_STEPS: f64 = 2e7;

/// The largest growth `ln(|x|/|x0|)` a response may reach (e^600 ≈ 1e260, near f64's range).
const MAX_GROWTH: f64 = 600.0;

impl ResponseSettings {
    /// The ranges of every field.
    fn check(&self) -> Result<()> {
        if !(self.initial_deg.iter().all(|x| x.is_finite())) {
            return Err(Error::parameter(
                "initial_deg",
                format!("{:?}", self.initial_deg),
                "three finite angles θ, φ, ψ in degrees",
            ));
        }
        if !(self.initial_rates.iter().all(|x| x.is_finite())) {
            return Err(Error::parameter(
                "initial_rates",
                format!("{:?}", self.initial_rates),
                "three finite rates in degrees per orbit",
            ));
        }
        if let QOrbit::DayNight { ratio } = self.q_orbit {
            if !(ratio.is_finite() && ratio >= 1.0) {
                return Err(Error::parameter(
                    "q_orbit",
                    self.q_orbit,
                    "constant, day-night:R with a ratio R ≥ 1, or atmosphere",
                ));
            }
        }
        if !(self.orbits.is_finite()
            && self.orbits > 0.0
            && self.orbits <= 1e4
            && (16..=1_000_000).contains(&self.samples_per_orbit))
        {
            return Err(Error::parameter(
                "orbits/samples_per_orbit",
                format!("{}/{}", self.orbits, self.samples_per_orbit),
                "0 < orbits ≤ 1e4 and 16…1e6 samples per orbit",
            ));
        }
        Ok(())
    }

    /// The modulation of `q`; [`QOrbit::Atmosphere`] needs the inputs at the body's altitude.
    fn modulation(&self, env: Option<&crate::environment::EnvInputs>) -> Result<Modulation> {
        Ok(match self.q_orbit {
            QOrbit::Constant => Modulation::Constant,
            QOrbit::DayNight { ratio } => Modulation::DayNight { ratio },
            QOrbit::Atmosphere => {
                let Some(inputs) = env else {
                    return Err(Error::parameter(
                        "q_orbit",
                        "atmosphere",
                        "constant or day-night:R here (atmosphere needs the body's `altitude_km`: integrate the response within a stability analysis)",
                    ));
                };
                let along = crate::environment::along_orbit(inputs, ORBIT_SAMPLES)?;
                let q0 = along[0].dynamic_pressure;
                Modulation::Table {
                    values: along.iter().map(|e| e.dynamic_pressure / q0).collect(),
                }
            }
        })
    }

    /// Refuses a response of `sys` that would take minutes, or that grows past what f64 holds
    /// (by more than e^600, over the run or over the one orbit of the Floquet multipliers).
    fn check_work(&self, sys: &Linear) -> Result<()> {
        let rate = sys.growth_bound();
        let per_orbit = 2.0 * std::f64::consts::PI * rate;
        if per_orbit > MAX_GROWTH {
            return Err(Error::parameter(
                "a_p/a_y",
                format!("{}/{}", sys.a_p, sys.a_y),
                &format!(
                    "a stiffness whose motion grows less than e^{MAX_GROWTH} per orbit (this one: up to e^{per_orbit:.0}, a body that tumbles at once): |a| up to about {:.0e} when negative",
                    (MAX_GROWTH / (2.0 * std::f64::consts::PI)).powi(2)
                ),
            ));
        }
        if per_orbit * self.orbits > MAX_GROWTH {
            return Err(Error::parameter(
                "orbits",
                self.orbits,
                &format!(
                    "at most {:.3} orbits: the motion grows by up to e^{per_orbit:.1} per orbit (unstable), past e^{MAX_GROWTH} over {} orbits, where no linear response means anything; the Floquet multipliers give the growth per orbit",
                    MAX_GROWTH / per_orbit,
                    self.orbits
                ),
            ));
        }
        let work = sys.work_estimate(self.orbits, self.samples_per_orbit);
        if work > MAX_STEPS {
            return Err(Error::parameter(
                "orbits",
                self.orbits,
                &format!(
                    "fewer orbits: this stiffness needs about {work:.1e} integration steps (bound {MAX_STEPS:.0e}, about 6 s); the linear response of so stiff a system is a fast oscillation whose envelope the Floquet multipliers already give"
                ),
            ));
        }
        Ok(())
    }

    /// Integrates `sys` from the initial state (its work checked by [`Self::check_work`]); an
    /// error when the motion outgrew f64 (a gyroscopic instability over many orbits).
    fn integrate(&self, sys: &Linear) -> Result<ResponseOutput> {
        let (x0, r0) = (self.initial_deg, self.initial_rates);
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
            self.orbits,
            self.samples_per_orbit,
        );
        let rows = (self.orbits * self.samples_per_orbit as f64).round() as usize + 1;
        if path.len() < rows {
            let at = path.last().map_or(0.0, |p| p.0) / (2.0 * std::f64::consts::PI);
            return Err(Error::parameter(
                "orbits",
                self.orbits,
                &format!(
                    "at most {at:.2} orbits: the motion grows past 1e150 times its start there (unstable); the Floquet multipliers give the growth per orbit"
                ),
            ));
        }
        let (pitch, roll_yaw) = (sys.pitch_floquet(), sys.roll_yaw_floquet());
        Ok(ResponseOutput {
            path,
            pitch_max_abs: spectral_radius(&pitch),
            roll_yaw_max_abs: spectral_radius(&roll_yaw),
            pitch,
            roll_yaw,
            modulation: sys.modulation.clone(),
        })
    }
}

/// A finished linearised response: the angles over time and the Floquet multipliers over one
/// orbit.
#[derive(Clone, Debug)]
pub struct ResponseOutput {
    /// `(τ, [θ, θ', φ, φ', ψ, ψ'])` per row, `τ = n t` \[rad, rad per unit τ\].
    pub path: Vec<(f64, State)>,
    /// Pitch multipliers `(re, im)`.
    pub pitch: Vec<(f64, f64)>,
    /// Roll–yaw multipliers `(re, im)`.
    pub roll_yaw: Vec<(f64, f64)>,
    /// Largest pitch `|λ|`.
    pub pitch_max_abs: f64,
    /// Largest roll–yaw `|λ|`.
    pub roll_yaw_max_abs: f64,
    /// The modulation of `q` integrated.
    pub modulation: Modulation,
}

/// A multiplier `|λ|` bounded (within 1e-6 of 1) or growing.
pub fn verdict(r: f64) -> &'static str {
    if r <= 1.0 + 1e-6 {
        "bounded"
    } else {
        "growing"
    }
}

impl ResponseOutput {
    /// The picture of the response: θ, φ, ψ over time, clipped at the small-angle bound, the
    /// Floquet growth of pitch and roll–yaw under `title`.
    pub fn chart<'a>(&self, title: &'a str) -> crate::plot::charts::ResponsePlot<'a> {
        let growth = |what: &str, x: f64| {
            format!(
                "{what}: largest Floquet multiplier |λ| = {} per orbit ({})",
                crate::output::format_short(x),
                verdict(x)
            )
        };
        crate::plot::charts::ResponsePlot {
            title,
            notes: vec![
                growth("pitch", self.pitch_max_abs),
                growth("roll–yaw", self.roll_yaw_max_abs),
            ],
            series: vec![
                ("pitch θ".into(), self.series(0)),
                ("roll φ".into(), self.series(2)),
                ("yaw ψ".into(), self.series(4)),
            ],
            bound_deg: crate::plot::charts::SMALL_ANGLE_BOUND_DEG,
        }
    }

    /// One angle over time: `(orbit, degrees)`; `i` = 0 pitch θ, 2 roll φ, 4 yaw ψ.
    pub fn series(&self, i: usize) -> Vec<(f64, f64)> {
        let two_pi = 2.0 * std::f64::consts::PI;
        self.path
            .iter()
            .map(|(t, x)| (t / two_pi, x[i].to_degrees()))
            .collect()
    }

    /// `orbit,theta_deg,phi_deg,psi_deg` per row.
    pub fn csv(&self) -> String {
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut csv = String::from("orbit,theta_deg,phi_deg,psi_deg\n");
        for (t, x) in &self.path {
            csv += &format!(
                "{},{},{},{}\n",
                t / two_pi,
                x[0].to_degrees(),
                x[2].to_degrees(),
                x[4].to_degrees()
            );
        }
        csv
    }

    /// The Floquet report, a line per motion.
    pub fn lines(&self) -> Vec<String> {
        let fmt = |l: &[(f64, f64)]| {
            l.iter()
                .map(|(a, b)| format!("{a:.6}{b:+.6}i"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let (rp, rr) = (self.pitch_max_abs, self.roll_yaw_max_abs);
        // What the multipliers cover: the response with q as it varies around the orbit (a
        // periodic system can grow where the constant-q conditions hold: parametric resonance).
        let q = match &self.modulation {
            Modulation::Constant => "constant q".to_string(),
            Modulation::DayNight { ratio } => format!("q varying day to night (ratio {ratio})"),
            Modulation::Table { .. } => "q from NRLMSISE-00 along the orbit".to_string(),
        };
        vec![
            format!(
                "pitch Floquet multipliers over one orbit, {q}: {} (max |λ| = {rp:.6}: {})",
                fmt(&self.pitch),
                verdict(rp)
            ),
            format!(
                "roll–yaw Floquet multipliers over one orbit, {q}: {} (max |λ| = {rr:.6}: {})",
                fmt(&self.roll_yaw),
                verdict(rr)
            ),
        ]
    }

    /// The multipliers as JSON.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "pitch_floquet": self.pitch, "roll_yaw_floquet": self.roll_yaw,
            "pitch_max_abs": self.pitch_max_abs, "roll_yaw_max_abs": self.roll_yaw_max_abs,
            "modulation": self.modulation,
        })
    }
}

/// The linearised response of a given stiffness: every input, typed. [`ResponseJob::new`]
/// checks it.
#[derive(Clone, Debug, PartialEq)]
pub struct ResponseSpec {
    /// Principal moments of inertia `I_x, I_y, I_z` \[kg·m²\].
    pub inertia: [f64; 3],
    /// Mean pitch aerodynamic stiffness `a_p` (from the stability job).
    pub a_p: f64,
    /// Mean yaw aerodynamic stiffness `a_y`.
    pub a_y: f64,
    /// The integration (`q_orbit` constant or day-night: atmosphere needs a body).
    pub settings: ResponseSettings,
}

/// A checked response, ready to integrate.
pub struct ResponseJob {
    sys: Linear,
    settings: ResponseSettings,
}

impl ResponseJob {
    /// Checks `spec`: the inertia a rigid body's, finite stiffness, the settings' ranges, and a
    /// bounded amount of work.
    pub fn new(spec: ResponseSpec) -> Result<Self> {
        let [x, y, z] = spec.inertia;
        let inertia = Inertia::new(x, y, z)?;
        if !(spec.a_p.is_finite() && spec.a_y.is_finite()) {
            return Err(Error::parameter(
                "a_p/a_y",
                format!("{}/{}", spec.a_p, spec.a_y),
                "finite stiffness values",
            ));
        }
        spec.settings.check()?;
        let sys = Linear {
            k: inertia.ratios(),
            a_p: spec.a_p,
            a_y: spec.a_y,
            modulation: spec.settings.modulation(None)?,
        };
        spec.settings.check_work(&sys)?;
        Ok(Self {
            sys,
            settings: spec.settings,
        })
    }

    /// Integrates the response.
    ///
    /// ```
    /// use fmfray::jobs::stability::{ResponseJob, ResponseSettings, ResponseSpec};
    /// // Gravity gradient only: pitch obeys θ'' + 3k2 θ = 0 in τ = n t (docs/physics.md §9),
    /// // k2 = (I_x − I_z)/I_y = 0.5, so θ(τ) = θ0 cos(√1.5 τ) from rest.
    /// let spec = ResponseSpec {
    ///     inertia: [2.5, 3.0, 1.0],
    ///     a_p: 0.0,
    ///     a_y: 0.0,
    ///     settings: ResponseSettings { initial_deg: [1.0, 0.0, 0.0], orbits: 1.0, ..Default::default() },
    /// };
    /// let out = ResponseJob::new(spec)?.run()?;
    /// let (orbit, theta) = *out.series(0).last().unwrap();
    /// let exact = (1.5f64.sqrt() * 2.0 * std::f64::consts::PI * orbit).cos();
    /// assert!((orbit - 1.0).abs() < 1e-12 && (theta - exact).abs() < 1e-7);
    /// assert!((out.pitch_max_abs - 1.0).abs() < 1e-9); // an undamped oscillation: |λ| = 1
    /// # Ok::<(), fmfray::Error>(())
    /// ```
    pub fn run(&self) -> Result<ResponseOutput> {
        self.settings.integrate(&self.sys)
    }
}

/// Passive stability about trim: every input, typed. [`StabilityJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct StabilitySpec {
    /// The body about its centre of mass (without `altitude_km`: gravity gradient only).
    pub body: BodySpec,
    /// Principal moments of inertia `I_x, I_y, I_z` \[kg·m²\] (body axes).
    pub inertia: [f64; 3],
    /// Centre-of-mass positions along x \[m, mesh frame\] to scan (`C_mα`, `C_nβ` and the
    /// neutral point), or none.
    pub cog_scan: Option<Vec<f64>>,
    /// Integrate the linearised response with this body's `a_p`, `a_y`, or not.
    pub response: Option<ResponseSettings>,
}

/// A checked stability analysis, ready to run.
pub struct StabilityJob<'m> {
    spec: StabilitySpec,
    body: Body<'m>,
    inertia: Inertia,
    modulation: Option<Modulation>,
}

impl<'m> StabilityJob<'m> {
    /// Checks `spec` and sets up the body; `lent` is a mesh already loaded.
    pub fn new(spec: StabilitySpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        if let Some(xs) = &spec.cog_scan {
            if xs.is_empty() || xs.iter().any(|x| !x.is_finite()) {
                return Err(Error::parameter(
                    "cog_scan",
                    format!("{xs:?}"),
                    "finite centre-of-mass positions x in metres (mesh frame)",
                ));
            }
        }
        let [x, y, z] = spec.inertia;
        let inertia = Inertia::new(x, y, z)?;
        if let Some(r) = &spec.response {
            r.check()?;
        }
        let body = Body::new(&spec.body, "stability", lent)?;
        let modulation = match &spec.response {
            Some(r) => Some(r.modulation(body.environment.as_ref().map(|e| &e.inputs))?),
            None => None,
        };
        Ok(Self {
            spec,
            body,
            inertia,
            modulation,
        })
    }

    /// The body.
    pub fn body(&self) -> &Body<'m> {
        &self.body
    }

    /// Trim, derivatives, stiffness, conditions and verdict, the scan and the response.
    ///
    /// ```
    /// use fmfray::jobs::{body::BodySpec, setup::MeshInput, stability::{StabilityJob, StabilitySpec}};
    /// let mesh = MeshInput::new(concat!(env!("CARGO_MANIFEST_DIR"), "/meshes/cube.obj"));
    /// let spec = StabilitySpec {
    ///     body: BodySpec::new(mesh, glam::DVec3::ZERO), // no altitude: gravity gradient only
    ///     inertia: [2.5, 3.0, 1.0],
    ///     cog_scan: None,
    ///     response: None,
    /// };
    /// let out = StabilityJob::new(spec, None)?.run()?;
    /// // k1 = (I_y − I_z)/I_x, k2 = (I_x − I_z)/I_y, k3 = (I_y − I_x)/I_z (docs/physics.md §9):
    /// for (k, want) in out.k.iter().zip([0.8, 0.5, 0.5]) {
    ///     assert!((k - want).abs() < 1e-15);
    /// }
    /// assert_eq!((out.a_p, out.a_y), (0.0, 0.0));
    /// assert!(out.verdict().starts_with("stable")); // I_y > I_x > I_z: the Lagrange region
    /// # Ok::<(), fmfray::Error>(())
    /// ```
    pub fn run(&self) -> Result<StabilityOutput> {
        use crate::stability::{
            cog_scan, conditions, derivatives, neutral_point, orbit_rate, stiffness, trim,
        };
        let body = &self.body;
        let (environment, choice) = (&body.environment, &body.choice);
        let case = body.case();
        let (ta, tb) = trim(&case, 10.0)?;
        let (a0, b0) = (ta.unwrap_or(0.0), tb.unwrap_or(0.0));
        let d = derivatives(&case, a0, b0)?;
        let k = self.inertia.ratios();
        let (q, n) = match environment {
            Some(e) => (e.dynamic_pressure, orbit_rate(e.inputs.altitude_km)),
            None => (0.0, f64::NAN),
        };
        let (a_p, a_y) = if environment.is_some() {
            stiffness(
                q,
                choice.reference.area,
                choice.reference.length,
                n,
                &self.inertia,
                &d,
            )
        } else {
            (0.0, 0.0)
        };
        let conds = conditions(k, a_p, a_y);
        let scan = match &self.spec.cog_scan {
            Some(xs) => Some(cog_scan(&case, a0, b0, xs)?),
            None => None,
        };
        let neutral = scan.as_deref().and_then(neutral_point);
        let response = match (&self.spec.response, &self.modulation) {
            (Some(r), Some(m)) => {
                // The stiffness is known only now: the work is checked here, not in `new`.
                let sys = Linear {
                    k,
                    a_p,
                    a_y,
                    modulation: m.clone(),
                };
                r.check_work(&sys)?;
                Some(r.integrate(&sys)?)
            }
            _ => None,
        };
        Ok(StabilityOutput {
            trim: (ta, tb),
            derivatives: d,
            inertia: self.inertia.principal,
            k,
            q,
            n,
            a_p,
            a_y,
            conditions: conds,
            scan,
            neutral,
            response,
            reference: choice.reference,
            environment: environment.clone(),
        })
    }
}

/// A finished stability analysis.
pub struct StabilityOutput {
    /// Trim `(α*, β*)` \[deg\] within ±10° (`None`: none there; the analysis is about 0).
    pub trim: (Option<f64>, Option<f64>),
    /// Derivatives at trim \[1/rad\].
    pub derivatives: Derivatives,
    /// `I_x, I_y, I_z` \[kg·m²\].
    pub inertia: [f64; 3],
    /// `k1, k2, k3`.
    pub k: [f64; 3],
    /// Dynamic pressure \[Pa\] (0 without an atmosphere).
    pub q: f64,
    /// Orbit rate \[rad/s\] (NaN without an atmosphere).
    pub n: f64,
    /// Pitch stiffness `a_p`.
    pub a_p: f64,
    /// Yaw stiffness `a_y`.
    pub a_y: f64,
    /// The four linear conditions, then the Lyapunov ones.
    pub conditions: Vec<Condition>,
    /// The centre-of-mass scan.
    pub scan: Option<Vec<CogPoint>>,
    /// The neutral point x \[m, mesh frame\] (`C_mα = 0`).
    pub neutral: Option<f64>,
    /// The response.
    pub response: Option<ResponseOutput>,
    /// The reference quantities.
    pub reference: crate::aero::Reference,
    /// The atmosphere.
    pub environment: Option<crate::environment::Environment>,
}

impl StabilityOutput {
    /// The verdict: stable by the sufficient Lyapunov conditions, marginally stable in the
    /// linear model, or unstable.
    pub fn verdict(&self) -> &'static str {
        let linear = self.conditions[..4].iter().all(|c| c.holds);
        let lyapunov = self.conditions[4..].iter().all(|c| c.holds);
        match (linear, lyapunov) {
            (_, true) => "stable (sufficient Lyapunov conditions hold)",
            (true, false) => "marginally stable in the linear model (all roots imaginary); the sufficient conditions do not all hold",
            (false, _) => "unstable",
        }
    }

    /// The JSON document (`--format json`).
    pub fn doc(&self) -> serde_json::Value {
        let d = &self.derivatives;
        serde_json::json!({
            "trim_alpha_deg": self.trim.0, "trim_beta_deg": self.trim.1, "step_deg": crate::stability::STEP_DEG,
            "derivatives_per_rad": d, "cm_alpha": d.cm_alpha(), "cn_beta": d.cn_beta(),
            "inertia_kg_m2": self.inertia, "k1_k2_k3": self.k, "q_pa": self.q, "orbit_rate_rad_s": self.n,
            "a_p": self.a_p, "a_y": self.a_y, "conditions": self.conditions, "verdict": self.verdict(),
            "reference": self.reference, "environment": self.environment,
            "cog_scan": self.scan, "neutral_point_x_m": self.neutral,
            "response": self.response.as_ref().map(ResponseOutput::json),
        })
    }

    /// The text report (fields named in backticks, as `altitude_km`).
    pub fn text(&self) -> String {
        let d = &self.derivatives;
        let k = self.k;
        let (ta, tb) = self.trim;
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
            self.inertia, k[0], k[1], k[2]
        );
        match &self.environment {
            Some(e) => s += &format!("q = {:.4e} Pa at {} km, n = {:.5e} rad/s; aerodynamic stiffness a_p = {:.5}, a_y = {:.5}\n", self.q, e.inputs.altitude_km, self.n, self.a_p, self.a_y),
            None => s += "no `altitude_km`: gravity gradient only (a_p = a_y = 0)\n",
        }
        for c in &self.conditions {
            s += &format!(
                "  {:<26} {:+.6}  {}\n",
                c.name,
                c.margin,
                if c.holds { "holds" } else { "FAILS" }
            );
        }
        // The verdict is the conditions' (mean q); a response's Floquet lines below say their own.
        s += &format!(
            "verdict (the conditions above, mean q): {}\n",
            self.verdict()
        );
        if let Some(scan) = &self.scan {
            s += "centre-of-mass scan (mesh-frame x; y, z as `cog`):\n  x_m        C_mα [1/rad]   C_nβ [1/rad]\n";
            for c in scan {
                s += &format!(
                    "  {:<10.4} {:+.6}      {:+.6}\n",
                    c.x_m, c.cm_alpha, c.cn_beta
                );
            }
            match self.neutral {
                Some(x) => s += &format!("neutral point (C_mα = 0): x = {x:.5} m; a centre of mass ahead of it is statically stable in pitch\n"),
                None => s += "neutral point: none (C_mα does not change with x)\n",
            }
        }
        if let Some(r) = &self.response {
            for l in r.lines() {
                s += &l;
                s.push('\n');
            }
        }
        s
    }
}

/// Momentum-dumping capacity by attitude offsets or by articulated arrays (docs/physics.md
/// §9.1): every input, typed. [`DumpingJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct DumpingSpec {
    /// The body (`altitude_km` required: it sets `q` and the orbit period).
    pub body: BodySpec,
    /// Largest attitude offset from trim in α and β \[deg\], in (0, 45].
    pub offset_limit: f64,
    /// Offsets (or array angles) per angle across ±limit, 2 … 101.
    pub steps: usize,
    /// Spacecraft mass \[kg\], for the ΔV per year of the drag increment.
    pub mass: Option<f64>,
    /// Articulated arrays as the control instead of the attitude.
    pub arrays: Vec<DriveInput>,
    /// Largest array angle θ \[deg\] with `arrays`, in (0, 90].
    pub array_limit: f64,
}

impl DumpingSpec {
    /// Attitude offsets within ±5° in 11 steps, no arrays, no mass.
    pub fn new(body: BodySpec) -> Self {
        Self {
            body,
            offset_limit: 5.0,
            steps: 11,
            mass: None,
            arrays: Vec::new(),
            array_limit: 30.0,
        }
    }
}

/// A checked dumping analysis, ready to run.
pub struct DumpingJob<'m> {
    spec: DumpingSpec,
    body: Body<'m>,
    drives: Vec<crate::mesh::Drive>,
}

impl<'m> DumpingJob<'m> {
    /// Checks `spec` and sets up the body and the arrays; `lent` is a mesh already loaded.
    pub fn new(spec: DumpingSpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        if spec.body.atmosphere.altitude()?.is_none() {
            return Err(Error::parameter(
                "altitude_km",
                "(none)",
                "an altitude: the dynamic pressure and orbit period come from the atmosphere",
            ));
        }
        if !(spec.offset_limit.is_finite()
            && spec.offset_limit > 0.0
            && spec.offset_limit <= 45.0
            && (2..=101).contains(&spec.steps))
        {
            return Err(Error::parameter(
                "offset_limit/steps",
                format!("{}/{}", spec.offset_limit, spec.steps),
                "a limit in (0, 45] degrees and 2…101 steps",
            ));
        }
        if let Some(m) = spec.mass {
            if !(m.is_finite() && m > 0.0) {
                return Err(Error::parameter("mass", m, "a mass > 0 kg"));
            }
        }
        let limit_ok =
            spec.array_limit.is_finite() && spec.array_limit > 0.0 && spec.array_limit <= 90.0;
        if !spec.arrays.is_empty() && !limit_ok {
            return Err(Error::parameter(
                "array_limit",
                spec.array_limit,
                "an angle in (0, 90] degrees",
            ));
        }
        let body = Body::new(&spec.body, "dumping", lent)?;
        let drives = spec
            .arrays
            .iter()
            .map(|d| d.resolve("arrays", &body.loaded))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { spec, body, drives })
    }

    /// The body.
    pub fn body(&self) -> &Body<'m> {
        &self.body
    }

    /// The capacity per axis about trim; `progress` hears of every attitude (or array angle).
    pub fn run(&self, progress: &dyn Progress) -> Result<DumpingOutput> {
        use crate::stability::dumping::{array_capacity, capacity};
        let (body, spec, drives) = (&self.body, &self.spec, &self.drives);
        let env = body.environment.as_ref().expect("checked: an altitude");
        let case = body.case();
        let (ta, tb) = crate::stability::trim(&case, 10.0)?;
        let trim = (ta.unwrap_or(0.0), tb.unwrap_or(0.0));
        let period =
            2.0 * std::f64::consts::PI / crate::stability::orbit_rate(env.inputs.altitude_km);
        let q = env.dynamic_pressure;
        let axes = if drives.is_empty() {
            progress.start(spec.steps * spec.steps, "attitudes");
            capacity(
                &case,
                trim,
                spec.offset_limit,
                spec.steps,
                q,
                period,
                &|d| progress.tick(d),
            )?
        } else {
            progress.start(spec.steps, "array angles");
            array_capacity(
                &body.loaded.panels,
                &body.laws,
                &|moved: &crate::mesh::Panels| body.shadow_for(moved),
                body.choice.reference,
                trim,
                drives,
                (spec.array_limit, spec.steps),
                (q, period),
                &|d| progress.tick(d),
            )?
        };
        progress.finish();
        let control = if drives.is_empty() {
            format!("attitude offsets within ±{}°", spec.offset_limit)
        } else {
            format!(
                "array angle θ within ±{}° at the trim attitude ({} drive{}, {} panels)",
                spec.array_limit,
                drives.len(),
                if drives.len() == 1 { "" } else { "s" },
                drives.iter().map(|d| d.panels.len()).sum::<usize>()
            )
        };
        Ok(DumpingOutput {
            trim,
            q,
            altitude_km: env.inputs.altitude_km,
            period,
            control,
            offset_limit: spec.offset_limit,
            array_limit: (!drives.is_empty()).then_some(spec.array_limit),
            axes,
            mass: spec.mass,
            reference: body.choice.reference,
        })
    }
}

/// A finished dumping analysis.
pub struct DumpingOutput {
    /// Trim `(α, β)` \[deg\] (0 where none within ±10°).
    pub trim: (f64, f64),
    /// Dynamic pressure \[Pa\].
    pub q: f64,
    /// The altitude \[km\].
    pub altitude_km: f64,
    /// Orbit period \[s\].
    pub period: f64,
    /// The control, in words.
    pub control: String,
    /// The attitude offset limit \[deg\].
    pub offset_limit: f64,
    /// The array angle limit \[deg\], with arrays.
    pub array_limit: Option<f64>,
    /// Roll, pitch, yaw.
    pub axes: Vec<AxisCapacity>,
    /// The mass \[kg\], when given.
    pub mass: Option<f64>,
    /// The reference quantities.
    pub reference: crate::aero::Reference,
}

impl DumpingOutput {
    /// The ΔV per year \[m/s\] of each axis's drag increment, with a mass.
    pub fn delta_v(&self) -> Vec<Option<f64>> {
        self.axes
            .iter()
            .map(|c| {
                self.mass
                    .map(|m| crate::stability::dumping::delta_v_per_year(c.drag_increment_n, m))
            })
            .collect()
    }

    /// The JSON document (`--format json`).
    pub fn doc(&self) -> serde_json::Value {
        serde_json::json!({"trim_deg": self.trim, "q_pa": self.q, "period_s": self.period, "control": self.control, "offset_limit_deg": self.offset_limit, "array_limit_deg": self.array_limit, "axes": self.axes, "delta_v_per_year_m_s": self.delta_v(), "reference": self.reference})
    }

    /// The text report, a line per axis.
    pub fn text(&self) -> String {
        let at = |v: (f64, f64)| {
            if self.array_limit.is_none() {
                format!("(α, β) = ({:.2}, {:.2})°", v.0, v.1)
            } else {
                format!("θ = {:.2}°", v.0)
            }
        };
        let names = ["roll (x)", "pitch (y)", "yaw (z)"];
        let (trim, control) = (self.trim, &self.control);
        let mut s = format!(
            "q = {:.4e} Pa at {} km, orbit period {:.1} s, trim (α, β) = ({:.3}, {:.3})°, control: {control}\n",
            self.q, self.altitude_km, self.period, trim.0, trim.1
        );
        for ((c, n), dv) in self.axes.iter().zip(names).zip(self.delta_v()) {
            s += &format!(
                "{n:<10} torque {:+.4e} N·m at {}, {:+.4e} N·m at {}; momentum per orbit {:.4e} N·m·s; drag increment {:+.4e} N",
                c.max_torque_nm, at(c.max_at_deg), c.min_torque_nm, at(c.min_at_deg), c.momentum_per_orbit_nms, c.drag_increment_n
            );
            if let (Some(m), Some(dv)) = (self.mass, dv) {
                s += &format!(" (ΔV {dv:.4e} m/s per year at {m} kg)");
            }
            s += "\n";
        }
        s
    }
}
