//! `fmfray env`, and the environment options of `sweep`: the free stream from NRLMSISE-00.

use super::args::{EnvArgs, EnvOpts, FlowOpts};
use super::flags::rename;
use crate::database::parse_range;
use crate::environment::EnvInputs;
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

    /// The one altitude \[km\] of a command that takes one (`None` without `--altitude-km`):
    /// [`Atmosphere::altitude`], in the command line's words.
    pub fn altitude(&self) -> Result<Option<f64>> {
        self.atmosphere().and_then(|a| a.altitude()).map_err(rename)
    }

    /// The inputs at altitude `h` \[km\].
    pub fn inputs(&self, h: f64) -> Result<EnvInputs> {
        Ok(self.atmosphere().map_err(rename)?.inputs(h))
    }
}

/// The flow setups of a command at the one altitude of `env_opts` (or none):
/// [`crate::jobs::atmosphere::flows`], in the command line's words.
pub fn flows(flow: &FlowOpts, env_opts: &EnvOpts, mesh: &Mesh) -> Result<Flows> {
    let atmosphere = env_opts.atmosphere().map_err(rename)?;
    atmosphere.altitude().map_err(rename)?;
    let flow = flow.inputs()?;
    crate::jobs::atmosphere::flows(&flow, &atmosphere, mesh).map_err(rename)
}

pub use crate::jobs::env::EnvOutput;

/// Checks `env`'s inputs and computes the atmosphere at every altitude
/// ([`crate::jobs::env::EnvJob`], NRLMSISE-00): `--profile` or `--altitude-km`, in the command
/// line's words.
pub fn env_output(a: &EnvArgs) -> Result<EnvOutput> {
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
    let atmosphere = Atmosphere {
        altitudes_km: heights,
        ..a.env.atmosphere()?
    };
    let job = crate::jobs::env::EnvJob::new(crate::jobs::env::EnvSpec {
        atmosphere,
        lref: a.lref,
    });
    job.and_then(|j| j.run()).map_err(rename)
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
