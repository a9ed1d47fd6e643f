//! The free stream from NRLMSISE-00 (`fmfray env`, `fmfray.env`): the atmosphere, the orbit's
//! co-rotating wind, speed ratios, dynamic pressure and Knudsen number at each altitude
//! (docs/physics.md §8).

use super::atmosphere::Atmosphere;
use crate::environment::Environment;
use crate::error::{Error, Result};

/// What `env` is asked for: the atmosphere at one or several altitudes, and the length of its
/// Knudsen numbers.
#[derive(Clone, Debug)]
pub struct EnvSpec {
    /// Altitudes \[km\] (at least one), date, place, indices, inclination.
    pub atmosphere: Atmosphere,
    /// The length \[m\] of the Knudsen numbers (the body's).
    pub lref: f64,
}

/// A checked `env` job.
pub struct EnvJob {
    spec: EnvSpec,
}

impl EnvJob {
    /// Checks `spec`: an altitude at least, finite inputs, a positive length.
    pub fn new(spec: EnvSpec) -> Result<Self> {
        crate::aero::Reference::check_length("lref", spec.lref)?;
        if spec.atmosphere.altitudes_km.is_empty() {
            return Err(Error::parameter(
                "altitude_km",
                "(none)",
                "an altitude in km, or several (a profile)",
            ));
        }
        spec.atmosphere.check()?;
        Ok(Self { spec })
    }

    /// The atmosphere at every altitude, in the order given.
    ///
    /// ```
    /// use fmfray::jobs::{atmosphere::Atmosphere, env::{EnvJob, EnvSpec}};
    /// let atmosphere = Atmosphere { altitudes_km: vec![200.0, 400.0], ..Default::default() };
    /// let out = EnvJob::new(EnvSpec { atmosphere, lref: 1.0 })?.run()?;
    /// // Density falls by more than an order of magnitude from 200 to 400 km.
    /// assert!(out.envs[0].density > 10.0 * out.envs[1].density);
    /// # Ok::<(), fmfray::Error>(())
    /// ```
    pub fn run(&self) -> Result<EnvOutput> {
        let a = &self.spec.atmosphere;
        let envs: Vec<Environment> = a
            .altitudes_km
            .iter()
            .map(|&h| a.environment(h))
            .collect::<Result<_>>()?;
        Ok(EnvOutput {
            envs,
            lref: self.spec.lref,
        })
    }
}

/// The atmosphere at each altitude, before anything is printed: what the command line prints
/// and the Python package returns (the same code for both).
pub struct EnvOutput {
    /// One environment per altitude, in the order given.
    pub envs: Vec<Environment>,
    /// The length \[m\] of the Knudsen numbers.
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
