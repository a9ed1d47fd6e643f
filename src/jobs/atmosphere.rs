//! The atmosphere a job flies through, typed: altitudes, date, place, solar and geomagnetic
//! indices, orbit inclination, how the gas is taken (mean or per species) and how the surface
//! accommodates it. It becomes the free stream by NRLMSISE-00 ([`crate::environment::compute`],
//! docs/physics.md §8) and, for database jobs, the flows ([`flows`]): the weighted panel laws
//! the panel method sums.
//!
//! Units: altitudes \[km\], angles \[deg\] (they are the `env` record's and the files' values,
//! recorded as given), F10.7 \[sfu\], surface molar mass \[g/mol\].

use super::setup::{FlowInputs, FlowSetup};
use crate::environment::{compute, goodman, sesam, EnvInputs, Environment};
use crate::error::{Error, Result};
use crate::gsi::FreeStream;
use crate::mesh::Mesh;

/// A named level of solar and geomagnetic activity: `(F10.7 = F10.7A, Ap)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activity {
    /// F10.7 = 65 sfu, Ap = 0.
    Low,
    /// F10.7 = 140 sfu, Ap = 15.
    Moderate,
    /// F10.7 = 250 sfu, Ap = 45.
    High,
}

/// The levels by name, with their `(F10.7 = F10.7A [sfu], Ap)`: ECSS-E-ST-10-04C's low,
/// moderate and high (long-term) levels.
pub const ACTIVITY_LEVELS: [(&str, f64, f64); 3] = [
    ("low", 65.0, 0.0),
    ("moderate", 140.0, 15.0),
    ("high", 250.0, 45.0),
];

impl std::str::FromStr for Activity {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "low" => Ok(Activity::Low),
            "moderate" => Ok(Activity::Moderate),
            "high" => Ok(Activity::High),
            other => Err(Error::parameter(
                "activity",
                other,
                "low, moderate or high (or `f107`, `f107a` and `ap`)",
            )),
        }
    }
}

impl Activity {
    /// Its name.
    pub fn name(self) -> &'static str {
        ACTIVITY_LEVELS[self as usize].0
    }

    /// `(F10.7, F10.7A, Ap)`.
    pub fn indices(self) -> (f64, f64, f64) {
        let (_, f, ap) = ACTIVITY_LEVELS[self as usize];
        (f, f, ap)
    }
}

/// The gas a database takes from the atmosphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpeciesMode {
    /// One gas of the mean molar mass.
    Mean,
    /// Every species at its own speed ratio, weighted by its mass fraction.
    Each,
}

impl SpeciesMode {
    /// Its name: `mean`, `each`.
    pub fn name(self) -> &'static str {
        match self {
            SpeciesMode::Mean => "mean",
            SpeciesMode::Each => "each",
        }
    }
}

impl std::str::FromStr for SpeciesMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "mean" => Ok(SpeciesMode::Mean),
            "each" => Ok(SpeciesMode::Each),
            other => Err(Error::parameter("species", other, "mean or each")),
        }
    }
}

/// How the energy accommodation follows from the atmosphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccommodationModel {
    /// The surfaces' own `α_E`.
    Constant,
    /// Goodman's formula from the gas-to-surface mass ratio (docs/physics.md §8.4).
    Goodman,
    /// SESAM: Goodman blended with atomic-oxygen adsorption (docs/physics.md §8.4).
    Sesam,
}

impl AccommodationModel {
    /// Its name: `constant`, `goodman`, `sesam`.
    pub fn name(self) -> &'static str {
        match self {
            AccommodationModel::Constant => "constant",
            AccommodationModel::Goodman => "goodman",
            AccommodationModel::Sesam => "sesam",
        }
    }
}

impl std::str::FromStr for AccommodationModel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "constant" => Ok(AccommodationModel::Constant),
            "goodman" => Ok(AccommodationModel::Goodman),
            "sesam" => Ok(AccommodationModel::Sesam),
            other => Err(Error::parameter(
                "accommodation_model",
                other,
                "constant, goodman or sesam",
            )),
        }
    }
}

/// The atmosphere of a job. Without altitudes there is none: the free stream is the flow's own
/// (speed ratio and `T∞`), and every input that only shapes the atmosphere is refused.
#[derive(Clone, Debug, PartialEq)]
pub struct Atmosphere {
    /// Altitudes \[km\]: none, one, or several (a database dimension).
    pub altitudes_km: Vec<f64>,
    /// ISO 8601 UTC date and time (`None`: the model's standard day 172, 29000 s UT).
    pub date: Option<String>,
    /// Latitude \[deg north\].
    pub lat: f64,
    /// Longitude \[deg east\].
    pub lon: f64,
    /// A named activity level (instead of `f107`, `f107a`, `ap`).
    pub activity: Option<Activity>,
    /// Previous day's F10.7 \[sfu\].
    pub f107: Option<f64>,
    /// 81-day average F10.7 \[sfu\].
    pub f107a: Option<f64>,
    /// Daily Ap.
    pub ap: Option<f64>,
    /// Orbit inclination \[deg\] (the atmosphere co-rotates with the Earth).
    pub inclination: Option<f64>,
    /// Argument of latitude \[deg\].
    pub arg_latitude: f64,
    /// Mean gas or every species.
    pub species: SpeciesMode,
    /// Energy accommodation model.
    pub accommodation_model: AccommodationModel,
    /// Surface molar mass \[g/mol\] of Goodman's formula.
    pub surface_mass: f64,
    /// Goodman's `K_s` ∈ \[2.4, 3.6\].
    pub ks: f64,
}

impl Default for Atmosphere {
    /// No atmosphere; when altitudes are set: the embedded solar record for the date, the
    /// equator at longitude 0, mean gas, constant accommodation, `M_s = 65 g/mol`, `K_s = 2.4`.
    fn default() -> Self {
        Self {
            altitudes_km: Vec::new(),
            date: None,
            lat: 0.0,
            lon: 0.0,
            activity: None,
            f107: None,
            f107a: None,
            ap: None,
            inclination: None,
            arg_latitude: 0.0,
            species: SpeciesMode::Mean,
            accommodation_model: AccommodationModel::Constant,
            surface_mass: 65.0,
            ks: 2.4,
        }
    }
}

impl Atmosphere {
    /// The one altitude \[km\] of a job that takes one (`None` without altitudes).
    pub fn altitude(&self) -> Result<Option<f64>> {
        match self.altitudes_km.as_slice() {
            [] => Ok(None),
            [h] => Ok(Some(*h)),
            hs => Err(Error::parameter(
                "altitude_km",
                format!("{} altitudes", hs.len()),
                "one altitude here (a list or range is a database dimension of sweep, and a profile of env)",
            )),
        }
    }

    /// The altitudes \[km\] of a list of two or more (a database dimension), else `None`.
    pub fn several_altitudes(&self) -> Option<Vec<f64>> {
        (self.altitudes_km.len() > 1).then(|| self.altitudes_km.clone())
    }

    /// This atmosphere at each of its altitudes (one element for a single altitude or none).
    pub fn per_altitude(&self) -> Vec<Self> {
        match self.several_altitudes() {
            Some(hs) => hs.iter().map(|&h| self.at_altitude(h)).collect(),
            None => vec![self.clone()],
        }
    }

    /// This atmosphere at the one altitude `h` \[km\].
    pub fn at_altitude(&self, h: f64) -> Self {
        Self {
            altitudes_km: vec![h],
            ..self.clone()
        }
    }

    /// `(F10.7, F10.7A, Ap)`: the activity level's or as given.
    fn indices(&self) -> (Option<f64>, Option<f64>, Option<f64>) {
        match self.activity {
            Some(level) => {
                let (f, fa, ap) = level.indices();
                (Some(f), Some(fa), Some(ap))
            }
            None => (self.f107, self.f107a, self.ap),
        }
    }

    /// NRLMSISE-00's inputs at altitude `h` \[km\].
    pub fn inputs(&self, h: f64) -> EnvInputs {
        let (f107, f107a, ap) = self.indices();
        EnvInputs {
            altitude_km: h,
            date: self.date.clone(),
            latitude_deg: self.lat,
            longitude_deg: self.lon,
            f107,
            f107a,
            ap,
            inclination_deg: self.inclination,
            arg_latitude_deg: self.arg_latitude,
        }
    }

    /// Every number finite (also those only used with an altitude: a NaN ignored today is a
    /// wrong answer when the job grows an altitude), and nothing that shapes an atmosphere
    /// given without one.
    pub fn check(&self) -> Result<()> {
        let first_bad_altitude = self.altitudes_km.iter().copied().find(|x| !x.is_finite());
        let given = [
            ("altitude_km", first_bad_altitude),
            ("lat", Some(self.lat)),
            ("lon", Some(self.lon)),
            ("f107", self.f107),
            ("f107a", self.f107a),
            ("ap", self.ap),
            ("inclination", self.inclination),
            ("arg_latitude", Some(self.arg_latitude)),
            ("surface_mass", Some(self.surface_mass)),
            ("ks", Some(self.ks)),
        ];
        if let Some((name, Some(v))) = given
            .iter()
            .find(|(_, v)| v.is_some_and(|v| !v.is_finite()))
        {
            return Err(Error::parameter(name, v, "a finite number"));
        }
        if !(self.surface_mass.is_finite() && self.surface_mass > 0.0) {
            return Err(Error::parameter(
                "surface_mass",
                self.surface_mass,
                "a surface molar mass > 0 g/mol",
            ));
        }
        if !(2.4..=3.6).contains(&self.ks) {
            return Err(Error::parameter(
                "ks",
                self.ks,
                "Goodman's K_s in [2.4, 3.6] (ADBSat's bounds)",
            ));
        }
        let d = Self::default();
        if self.accommodation_model == AccommodationModel::Constant {
            // Goodman's inputs shape nothing under a constant accommodation: refused, not ignored.
            for (name, v, default) in [
                ("surface_mass", self.surface_mass, d.surface_mass),
                ("ks", self.ks, d.ks),
            ] {
                if v != default {
                    return Err(Error::parameter(
                        name,
                        v,
                        "`accommodation_model` goodman or sesam as well (it is Goodman's input; the constant model takes `accommodation`)",
                    ));
                }
            }
        }
        if self.activity.is_some() && (self.f107, self.f107a, self.ap) != (None, None, None) {
            return Err(Error::parameter(
                "activity",
                self.activity.map_or("", Activity::name),
                "either a level or `f107`, `f107a` and `ap`, not both",
            ));
        }
        if self.altitudes_km.is_empty() {
            // Inputs that only shape the atmosphere are refused without one, not ignored.
            let given = [
                ("date", self.date.clone()),
                ("activity", self.activity.map(|a| a.name().to_string())),
                ("f107", self.f107.map(|v| v.to_string())),
                ("f107a", self.f107a.map(|v| v.to_string())),
                ("ap", self.ap.map(|v| v.to_string())),
            ];
            if let Some((name, Some(v))) = given.iter().find(|g| g.1.is_some()) {
                return Err(Error::parameter(
                    name,
                    v,
                    "`altitude_km` as well (it sets the atmosphere)",
                ));
            }
        }
        Ok(())
    }

    /// The environment at the one altitude, when there is one (checked first).
    pub fn resolve(&self) -> Result<Option<Environment>> {
        self.check()?;
        match self.altitude()? {
            Some(h) => Ok(Some(self.environment(h)?)),
            None => Ok(None),
        }
    }

    /// NRLMSISE-00 at altitude `h` \[km\] ([`compute`]), its solar indices' source as the
    /// user gave them: a named level says its name and values (ECSS-E-ST-10-04C, docs/physics.md
    /// §8), not "given".
    pub fn environment(&self, h: f64) -> Result<Environment> {
        let mut env = compute(&self.inputs(h))?;
        if let Some(level) = self.activity {
            let (f, _, ap) = level.indices();
            env.indices_source = format!(
                "activity {} (ECSS-E-ST-10-04C: F10.7 = F10.7A = {f}, Ap = {ap})",
                level.name()
            );
        }
        Ok(env)
    }

    /// Energy accommodation from the accommodation model (`None` for constant), with a note
    /// saying how it was found; `M_s` and `K_s` as [`Atmosphere::check`] (which
    /// [`Atmosphere::resolve`] runs first) leaves them.
    pub fn accommodation(&self, env: &Environment) -> Result<Option<(f64, String)>> {
        let g = goodman(env.mean_molar_mass, self.surface_mass, self.ks);
        Ok(match self.accommodation_model {
            AccommodationModel::Constant => None,
            AccommodationModel::Goodman => Some((
                g.min(1.0),
                format!(
                    "Goodman: μ = {:.4}, K_s = {} → α_E = {g:.4}",
                    env.mean_molar_mass / self.surface_mass,
                    self.ks
                ),
            )),
            AccommodationModel::Sesam => {
                let (a, theta, p) =
                    sesam(env.oxygen_density(), env.relative_speed, env.speed_ratio, g);
                Some((
                    a.min(1.0),
                    format!(
                        "SESAM: P_O = {p:.3e} Torr, θ = {theta:.4}, Goodman {g:.4} → α_E = {a:.4}"
                    ),
                ))
            }
        })
    }
}

/// Weighted flow setups, the environment they came from, and the accommodation model's note.
pub type Flows = (Vec<(f64, FlowSetup)>, Option<Environment>, Option<String>);

/// The flow setups of a database at one altitude (or none): one (weight 1) from `flow`, or from
/// the environment either the mean gas or every species at its own speed ratio with its mass
/// fraction as weight (docs/physics.md §8.3).
pub fn flows(flow: &FlowInputs, atmosphere: &Atmosphere, mesh: &Mesh) -> Result<Flows> {
    let Some(env) = atmosphere.resolve()? else {
        if atmosphere.species != SpeciesMode::Mean
            || atmosphere.accommodation_model != AccommodationModel::Constant
        {
            return Err(Error::parameter(
                "species/accommodation_model",
                format!(
                    "{}/{}",
                    atmosphere.species.name(),
                    atmosphere.accommodation_model.name()
                ),
                "`altitude_km` as well (they need the atmosphere)",
            ));
        }
        return Ok((vec![(1.0, flow.setup(mesh)?)], None, None));
    };
    let (alpha, note) = match atmosphere.accommodation(&env)? {
        Some((a, n)) => (Some(a), Some(n)),
        None => (None, None),
    };
    let base_species = flow.gas;
    let t = env.temperature;
    let v = env.relative_speed;
    let setups = match atmosphere.species {
        SpeciesMode::Mean => {
            let fs = FreeStream::from_velocity(v, env.mean_molar_mass, t, base_species)?;
            let src = format!(
                "NRLMSISE-00 at {} km: V = {v:.1} m/s, T∞ = {t:.1} K, M̄ = {:.3} g/mol (mean gas)",
                env.inputs.altitude_km, env.mean_molar_mass
            );
            vec![(1.0, flow.setup_with(mesh, Some((fs, src)), alpha)?)]
        }
        SpeciesMode::Each => {
            let mut out = Vec::new();
            for c in env.constituents.iter().filter(|c| c.mass_fraction > 0.0) {
                let fs = FreeStream::from_velocity(v, c.molar_mass, t, c.species)?;
                let src = format!(
                    "NRLMSISE-00 at {} km: species {} (mass fraction {:.4e}), s = {:.4}",
                    env.inputs.altitude_km, c.name, c.mass_fraction, c.speed_ratio
                );
                let setup = match flow.setup_with(mesh, Some((fs, src.clone())), alpha) {
                    // The CLL fit has no Ar parameters: Ar (a trace) falls back to the mean fit species.
                    Err(Error::Parameter { name, .. }) if name.starts_with("gas") => {
                        let fs = FreeStream::from_velocity(v, c.molar_mass, t, base_species)?;
                        flow.setup_with(
                            mesh,
                            Some((
                                fs,
                                format!(
                                    "{src}; CLL fit of {} (none for {})",
                                    base_species.name(),
                                    c.name
                                ),
                            )),
                            alpha,
                        )?
                    }
                    r => r?,
                };
                out.push((c.mass_fraction, setup));
            }
            out
        }
    };
    Ok((setups, Some(env), note))
}
