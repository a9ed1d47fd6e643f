//! `fmfray env`, and the environment options of `sweep`: the free stream from NRLMSISE-00.

use super::args::{EnvArgs, EnvOpts, FlowOpts};
use super::flags::rename;
use crate::database::parse_range;
use crate::environment::{compute, EnvInputs, Environment};
use crate::error::{Error, Result};
use crate::jobs::atmosphere::{AccommodationModel, Activity, Atmosphere, Flows, SpeciesMode};
use crate::mesh::Mesh;

impl EnvOpts {
    /// The typed atmosphere these flags give (`--activity`, `--species` and
    /// `--accommodation-model` parsed; the rest is checked by the job).
    pub fn atmosphere(&self) -> Result<Atmosphere> {
        Ok(Atmosphere {
            altitudes_km: self
                .altitude_km
                .as_ref()
                .map_or(Vec::new(), |h| h.0.clone()),
            date: self.date.clone(),
            lat: self.lat,
            lon: self.lon,
            activity: self
                .activity
                .as_deref()
                .map(str::parse::<Activity>)
                .transpose()?,
            f107: self.f107,
            f107a: self.f107a,
            ap: self.ap,
            inclination: self.inclination,
            arg_latitude: self.arg_latitude,
            species: self.species.parse::<SpeciesMode>()?,
            accommodation_model: self.accommodation_model.parse::<AccommodationModel>()?,
            surface_mass: self.surface_mass,
            ks: self.ks,
        })
    }

    /// The one altitude \[km\] of a command that takes one (`None` without `--altitude-km`).
    pub fn altitude(&self) -> Result<Option<f64>> {
        match &self.altitude_km {
            None => Ok(None),
            Some(h) if h.0.len() == 1 => Ok(Some(h.0[0])),
            Some(h) => Err(Error::parameter(
                "--altitude-km",
                format!("{} altitudes", h.0.len()),
                "one altitude here (a list or range is a database dimension of sweep, and a profile of env)",
            )),
        }
    }

    /// The altitudes \[km\] of a list or range of two or more (a database dimension), else `None`.
    pub fn several_altitudes(&self) -> Option<Vec<f64>> {
        self.altitude_km
            .as_ref()
            .filter(|h| h.0.len() > 1)
            .map(|h| h.0.clone())
    }

    /// These options at each altitude of a list (one element for a single altitude or none).
    pub fn per_altitude(&self) -> Vec<Self> {
        match self.several_altitudes() {
            Some(hs) => hs
                .iter()
                .map(|&h| Self {
                    altitude_km: Some(super::args::Altitudes(vec![h])),
                    ..self.clone()
                })
                .collect(),
            None => vec![self.clone()],
        }
    }

    /// The inputs at altitude `h` \[km\].
    pub fn inputs(&self, h: f64) -> Result<EnvInputs> {
        Ok(self.atmosphere().map_err(rename)?.inputs(h))
    }

    /// The environment, when `--altitude-km` is given (one altitude).
    pub fn resolve(&self) -> Result<Option<Environment>> {
        self.altitude()?;
        self.atmosphere().and_then(|a| a.resolve()).map_err(rename)
    }
}

/// The flow setups of a command at the one altitude of `env_opts` (or none):
/// [`crate::jobs::atmosphere::flows`], in the command line's words.
pub fn flows(flow: &FlowOpts, env_opts: &EnvOpts, mesh: &Mesh) -> Result<Flows> {
    env_opts.altitude()?;
    let flow = flow.inputs()?;
    let atmosphere = env_opts.atmosphere()?;
    crate::jobs::atmosphere::flows(&flow, &atmosphere, mesh).map_err(rename)
}

/// Weighted flow setups, the environment they came from, and the accommodation model's note.
pub type SweepFlows = Flows;

/// The atmosphere at each altitude of `env`, before anything is printed: what the command line
/// prints and the Python package returns (the same code for both).
pub struct EnvOutput {
    /// One environment per altitude, in the order given.
    pub envs: Vec<Environment>,
    /// The length \[m\] of the Knudsen numbers (`--lref`).
    pub lref: f64,
}

impl EnvOutput {
    /// `--format json`.
    pub fn json(&self) -> Result<String> {
        Ok(
            serde_json::to_string_pretty(&self.envs).map_err(|e| Error::Output(e.to_string()))?
                + "\n",
        )
    }

    /// `--format csv`: one row per altitude; number densities \[1/m³\] and speed ratios per
    /// species.
    pub fn csv(&self) -> String {
        let names: Vec<&str> = self.envs[0].constituents.iter().map(|c| c.name).collect();
        let mut s = "altitude_km,rho_kg_m3,t_k,t_exo_k,mbar_g_mol,v_orbit_m_s,v_rel_m_s,beta_apparent_deg,s,q_pa,kn".to_string();
        for n in &names {
            s += &format!(",n_{n}_m3");
        }
        for n in &names {
            s += &format!(",s_{n}");
        }
        s += "\n";
        for e in &self.envs {
            s += &format!(
                "{},{:e},{},{},{},{},{},{},{},{:e},{:e}",
                e.inputs.altitude_km,
                e.density,
                e.temperature,
                e.exospheric_temperature,
                e.mean_molar_mass,
                e.orbit_speed,
                e.relative_speed,
                e.apparent_sideslip_deg,
                e.speed_ratio,
                e.dynamic_pressure,
                e.knudsen(self.lref)
            );
            for c in &e.constituents {
                s += &format!(",{:e}", c.number_density);
            }
            for c in &e.constituents {
                s += &format!(",{}", c.speed_ratio);
            }
            s += "\n";
        }
        s
    }

    /// `--format text`.
    pub fn text(&self) -> String {
        let mut s = String::new();
        for e in &self.envs {
            s += &format!(
                "altitude {} km, day {} at {} s UT, lat {}°, lon {}°\n",
                e.inputs.altitude_km,
                e.day_of_year,
                e.seconds_of_day,
                e.inputs.latitude_deg,
                e.inputs.longitude_deg
            );
            s += &format!(
                "  F10.7 = {}, F10.7A = {}, Ap = {} ({})\n",
                e.f107, e.f107a, e.ap, e.indices_source
            );
            s += &format!(
                "  density ρ = {:.5e} kg/m³ (gtd7d, anomalous O included)\n",
                e.density
            );
            s += &format!(
                "  temperature T∞ = {:.2} K, exospheric {:.2} K\n",
                e.temperature, e.exospheric_temperature
            );
            s += &format!("  mean molar mass M̄ = {:.4} g/mol\n", e.mean_molar_mass);
            s += &format!("  circular speed V = {:.2} m/s; relative speed {:.2} m/s (along {:.2}, cross {:.2}; apparent sideslip {:.3}°)\n", e.orbit_speed, e.relative_speed, e.along_track_speed, e.cross_track_speed, e.apparent_sideslip_deg);
            s += &format!(
                "  speed ratio s = {:.4} (mean gas), dynamic pressure q = {:.4e} Pa\n",
                e.speed_ratio, e.dynamic_pressure
            );
            s += &format!(
                "  Knudsen number Kn = {:.3e} for L = {} m (hard-sphere λ = {:.3e} m){}\n",
                e.knudsen(self.lref),
                self.lref,
                e.mean_free_path,
                if e.knudsen(self.lref) < 10.0 {
                    "  — not free-molecular (Kn < 10)"
                } else {
                    ""
                }
            );
            s += "  species      n [1/m³]      mass fraction   s_j\n";
            for c in &e.constituents {
                s += &format!(
                    "  {:<4} {:>16.5e} {:>14.5e} {:>9.4}\n",
                    c.name, c.number_density, c.mass_fraction, c.speed_ratio
                );
            }
        }
        s
    }
}

/// Checks `env`'s inputs and computes the atmosphere at every altitude (NRLMSISE-00).
pub fn env_output(a: &EnvArgs) -> Result<EnvOutput> {
    crate::aero::Reference::check_length("--lref", a.lref)?;
    let heights = match (&a.profile, a.env.altitude_km.as_ref().map(|h| h.0.clone())) {
        (Some(p), _) => parse_range("--profile", p).map_err(|_| {
            Error::parameter("--profile", p, "start:end:step in km, e.g. 150:600:10")
        })?,
        (None, Some(h)) => h,
        (None, None) => {
            return Err(Error::parameter(
                "--altitude-km",
                "(none)",
                "an altitude in km, or --profile start:end:step",
            ))
        }
    };
    let envs: Vec<Environment> = heights
        .iter()
        .map(|&h| compute(&a.env.inputs(h)?))
        .collect::<Result<_>>()?;
    Ok(EnvOutput { envs, lref: a.lref })
}

/// `fmfray env`: prints [`env_output`] as text, CSV or JSON.
pub fn env_command(a: EnvArgs) -> Result<()> {
    if !matches!(a.format.as_str(), "text" | "csv" | "json") {
        return Err(Error::parameter("--format", &a.format, "text, csv or json"));
    }
    let out = env_output(&a)?;
    let text = match a.format.as_str() {
        "json" => out.json()?,
        "csv" => out.csv(),
        "text" => out.text(),
        other => return Err(Error::parameter("--format", other, "text, csv or json")),
    };
    super::emit(None, &text)
}
