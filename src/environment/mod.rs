//! The free stream from the atmosphere (docs/physics.md §2, §5, §8): NRLMSISE-00 in process
//! (crate `nrlmsise00`, bit-exact with the reference C, with the observed F10.7/Ap record
//! embedded), a circular orbit with an optional co-rotating atmosphere, per-species and
//! mean-gas speed ratios, dynamic pressure, Knudsen number, and accommodation models.

use crate::error::{Error, Result};
use crate::gsi::Species;
use nrlmsise00::{Input, MagneticActivity, Model};

/// Boltzmann constant \[J/K\].
pub const K_B: f64 = 1.380_649e-23;
/// Avogadro constant \[1/mol\].
pub const N_A: f64 = 6.022_140_76e23;
/// Earth's gravitational parameter \[m³/s²\].
pub const MU_EARTH: f64 = 3.986_004_418e14;
/// Earth's equatorial radius \[m\] (WGS-84).
pub const R_EARTH: f64 = 6_378_137.0;
/// Earth's rotation rate \[rad/s\] (Vallado 2013).
pub const OMEGA_EARTH: f64 = 7.292_115_9e-5;
/// Hard-sphere molecular diameter for the mean free path \[m\] (air-like gas, docs/physics.md §2).
pub const HARD_SPHERE_DIAMETER: f64 = 3.7e-10;

/// A constituent of the NRLMSISE-00 output.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Constituent {
    /// Name (`AnO` is anomalous oxygen).
    pub name: &'static str,
    /// The species whose gas–surface parameters it uses (anomalous O uses O's).
    pub species: Species,
    /// Number density \[1/m³\].
    pub number_density: f64,
    /// Molar mass \[g/mol\].
    pub molar_mass: f64,
    /// Mass fraction `ρ_j / ρ` (of the sum over constituents).
    pub mass_fraction: f64,
    /// Speed ratio `s_j = V / sqrt(2 k T∞ / m_j)` at the relative speed.
    pub speed_ratio: f64,
}

/// Where and when, and what solar activity.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EnvInputs {
    /// Geodetic altitude \[km\].
    pub altitude_km: f64,
    /// Date and time (UTC), ISO 8601; `None`: day 172 at 29000 s UT (the model's standard case).
    pub date: Option<String>,
    /// Latitude \[deg north\].
    pub latitude_deg: f64,
    /// Longitude \[deg east\].
    pub longitude_deg: f64,
    /// Previous day's F10.7 \[sfu\]; with `f107a` and `ap`, overrides the embedded record.
    pub f107: Option<f64>,
    /// 81-day centred average F10.7 \[sfu\].
    pub f107a: Option<f64>,
    /// Daily Ap.
    pub ap: Option<f64>,
    /// Orbit inclination \[deg\]; with it the atmosphere co-rotates with the Earth.
    pub inclination_deg: Option<f64>,
    /// Argument of latitude \[deg\] (position along the orbit from the ascending node).
    pub arg_latitude_deg: f64,
}

/// The free stream at one point of a circular orbit.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Environment {
    /// The inputs.
    pub inputs: EnvInputs,
    /// Day of year and seconds of day used.
    pub day_of_year: i32,
    /// Seconds of the day (UT).
    pub seconds_of_day: f64,
    /// F10.7, F10.7A and Ap used, and where they came from.
    pub f107: f64,
    /// 81-day average F10.7 used.
    pub f107a: f64,
    /// Daily Ap used (the record's daily mean when from the record).
    pub ap: f64,
    /// Where the solar indices came from.
    pub indices_source: String,
    /// Constituents.
    pub constituents: Vec<Constituent>,
    /// Total mass density `gtd7d` (anomalous O included) \[kg/m³\].
    pub density: f64,
    /// Temperature at altitude `T∞` \[K\].
    pub temperature: f64,
    /// Exospheric temperature \[K\].
    pub exospheric_temperature: f64,
    /// Number-weighted mean molar mass \[g/mol\].
    pub mean_molar_mass: f64,
    /// Circular orbit speed `sqrt(μ/r)` \[m/s\].
    pub orbit_speed: f64,
    /// Speed relative to the (co-rotating, when an inclination is given) atmosphere \[m/s\].
    pub relative_speed: f64,
    /// Along-track component of the relative velocity \[m/s\].
    pub along_track_speed: f64,
    /// Cross-track component (along the orbit normal) \[m/s\].
    pub cross_track_speed: f64,
    /// Apparent sideslip from the cross-track wind, `atan(cross/along)` \[deg\].
    pub apparent_sideslip_deg: f64,
    /// Mean-gas speed ratio at the relative speed.
    pub speed_ratio: f64,
    /// Dynamic pressure `½ ρ V_rel²` \[Pa\].
    pub dynamic_pressure: f64,
    /// Total number density \[1/m³\].
    pub total_number_density: f64,
    /// Hard-sphere mean free path \[m\].
    pub mean_free_path: f64,
}

impl Environment {
    /// Knudsen number `λ / L` for reference length `L` \[m\].
    pub fn knudsen(&self, length: f64) -> f64 {
        self.mean_free_path / length
    }

    /// Number density of atomic oxygen (incl. anomalous) \[1/m³\].
    pub fn oxygen_density(&self) -> f64 {
        self.constituents
            .iter()
            .filter(|c| c.species == Species::O)
            .map(|c| c.number_density)
            .sum()
    }
}

/// Parses `YYYY-MM-DD[THH:MM[:SS[.fff]]]\[Z\]` (UTC) into (year, month, day, hour, minute, second).
pub fn parse_date(s: &str) -> Result<(i64, u32, u32, u32, u32, f64)> {
    let bad = || {
        Error::parameter(
            "date",
            s,
            "an ISO 8601 UTC date, YYYY-MM-DD or YYYY-MM-DDTHH:MM:SS[Z]",
        )
    };
    let t = s.trim().trim_end_matches('Z');
    let (date, time) = t.split_once(['T', ' ']).unwrap_or((t, "00:00:00"));
    let d: Vec<&str> = date.split('-').collect();
    if d.len() != 3 {
        return Err(bad());
    }
    let (y, mo, da): (i64, u32, u32) = (
        d[0].parse().map_err(|_| bad())?,
        d[1].parse().map_err(|_| bad())?,
        d[2].parse().map_err(|_| bad())?,
    );
    let h: Vec<&str> = time.split(':').collect();
    let hh: u32 = h.first().unwrap_or(&"0").parse().map_err(|_| bad())?;
    let mi: u32 = h.get(1).unwrap_or(&"0").parse().map_err(|_| bad())?;
    let ss: f64 = h.get(2).unwrap_or(&"0").parse().map_err(|_| bad())?;
    let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    let days_in = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    if !(1..=12).contains(&mo)
        || da == 0
        || da > days_in[mo as usize - 1]
        || hh > 23
        || mi > 59
        || !(0.0..61.0).contains(&ss)
    {
        return Err(bad());
    }
    Ok((y, mo, da, hh, mi, ss))
}

/// Evaluates NRLMSISE-00 (`gtd7d`) and the orbit at `inputs`.
pub fn compute(inputs: &EnvInputs) -> Result<Environment> {
    let h = inputs.altitude_km;
    if !(h.is_finite() && (80.0..=1000.0).contains(&h)) {
        return Err(Error::parameter("altitude_km", h, "an altitude from 80 to 1000 km (NRLMSISE-00 with real solar drivers; free-molecular flow starts near 150 km)"));
    }
    if !(-90.0..=90.0).contains(&inputs.latitude_deg) {
        return Err(Error::parameter(
            "lat",
            inputs.latitude_deg,
            "a latitude in [−90, 90] degrees",
        ));
    }
    if !inputs.longitude_deg.is_finite() {
        return Err(Error::parameter(
            "lon",
            inputs.longitude_deg,
            "a finite longitude in degrees east",
        ));
    }
    let given = [inputs.f107, inputs.f107a, inputs.ap];
    let n_given = given.iter().filter(|v| v.is_some()).count();
    if n_given != 0 && n_given != 3 {
        return Err(Error::parameter("f107/f107a/ap", format!("{given:?}"), "all three solar indices together, or none (then the embedded record for `date` is used)"));
    }
    // Ap is 0 on the quietest days (ECSS's low activity); a flux of 0 is no Sun.
    for (name, v, zero_ok, hi) in [
        ("f107", inputs.f107, false, 500.0),
        ("f107a", inputs.f107a, false, 500.0),
        ("ap", inputs.ap, true, 400.0),
    ] {
        if let Some(v) = v {
            let lo_ok = if zero_ok { v >= 0.0 } else { v > 0.0 };
            if !(v.is_finite() && lo_ok && v <= hi) {
                let open = if zero_ok { "[" } else { "(" };
                return Err(Error::parameter(
                    name,
                    v,
                    &format!("a value in {open}0, {hi}]"),
                ));
            }
        }
    }
    let (doy, sod, mjd) = match &inputs.date {
        Some(d) => {
            let (y, mo, da, hh, mi, ss) = parse_date(d)?;
            let mjd = nrlmsise00::drivers::mjd(y, mo, da, hh, mi, ss);
            (
                nrlmsise00::drivers::day_of_year(mjd),
                nrlmsise00::drivers::seconds_of_day(mjd),
                Some(mjd),
            )
        }
        None => (172, 29000.0, None),
    };
    let (f107, f107a, magnetic, ap, source) = match (inputs.f107, inputs.f107a, inputs.ap, mjd) {
        (Some(f), Some(fa), Some(ap), _) => (
            f,
            fa,
            MagneticActivity::Daily { ap },
            ap,
            "given (f107, f107a, ap)".to_string(),
        ),
        (_, _, _, Some(mjd)) => {
            let rec = nrlmsise00::drivers::Drivers::embedded();
            let set = rec.at(mjd).map_err(|e| {
                Error::parameter("date", inputs.date.clone().unwrap_or_default(), &format!("a date inside the embedded F10.7/Ap record ({e}); or give `f107`, `f107a` and `ap`"))
            })?;
            let ap = match set.magnetic {
                MagneticActivity::Daily { ap } => ap,
                MagneticActivity::Off { daily_ap } => daily_ap,
                MagneticActivity::History { ap } => ap[0],
            };
            (
                set.f107,
                set.f107_average,
                set.magnetic,
                ap,
                "embedded GFZ record for the date".to_string(),
            )
        }
        _ => (
            150.0,
            150.0,
            MagneticActivity::Daily { ap: 4.0 },
            4.0,
            "default (F10.7 = F10.7A = 150, Ap = 4: NRLMSISE-00's reference inputs; `activity` names a level)".to_string(),
        ),
    };
    let out = Model::new().gtd7d::<f64>(&Input::consistent(
        doy,
        sod,
        h,
        inputs.latitude_deg,
        inputs.longitude_deg,
        f107a,
        f107,
        magnetic,
    ));
    let table = [
        ("He", Species::He, out.helium),
        ("O", Species::O, out.atomic_oxygen),
        ("N2", Species::N2, out.molecular_nitrogen),
        ("O2", Species::O2, out.molecular_oxygen),
        ("Ar", Species::Ar, out.argon),
        ("H", Species::H, out.hydrogen),
        ("N", Species::N, out.atomic_nitrogen),
        ("AnO", Species::O, out.anomalous_oxygen),
    ];
    let n_tot: f64 = table.iter().map(|t| t.2).sum();
    let rho_sum: f64 = table.iter().map(|t| t.2 * t.1.molar_mass_g_per_mol()).sum();
    let mbar = rho_sum / n_tot; // g/mol
    let t_inf = out.temperature;
    // Orbit and relative wind (docs/physics.md §8).
    let r = R_EARTH + h * 1e3;
    let v = (MU_EARTH / r).sqrt();
    let (along, cross) = match inputs.inclination_deg {
        Some(i) => {
            if !(0.0..=180.0).contains(&i) {
                return Err(Error::parameter(
                    "inclination",
                    i,
                    "an inclination in [0, 180] degrees",
                ));
            }
            let (i, u) = (i.to_radians(), inputs.arg_latitude_deg.to_radians());
            (
                v - OMEGA_EARTH * r * i.cos(),
                OMEGA_EARTH * r * i.sin() * u.cos(),
            )
        }
        None => (v, 0.0),
    };
    let v_rel = (along * along + cross * cross).sqrt();
    let s_of = |molar_mass: f64| v_rel / (2.0 * K_B * t_inf / (molar_mass * 1e-3 / N_A)).sqrt();
    let constituents = table
        .iter()
        .map(|&(name, species, n)| {
            let m = species.molar_mass_g_per_mol();
            Constituent {
                name,
                species,
                number_density: n,
                molar_mass: m,
                mass_fraction: n * m / rho_sum,
                speed_ratio: s_of(m),
            }
        })
        .collect();
    Ok(Environment {
        inputs: inputs.clone(),
        day_of_year: doy,
        seconds_of_day: sod,
        f107,
        f107a,
        ap,
        indices_source: source,
        constituents,
        density: out.total_mass,
        temperature: t_inf,
        exospheric_temperature: out.exospheric_temperature,
        mean_molar_mass: mbar,
        orbit_speed: v,
        relative_speed: v_rel,
        along_track_speed: along,
        cross_track_speed: cross,
        apparent_sideslip_deg: cross.atan2(along).to_degrees(),
        speed_ratio: s_of(mbar),
        dynamic_pressure: 0.5 * out.total_mass * v_rel * v_rel,
        total_number_density: n_tot,
        mean_free_path: 1.0
            / (2f64.sqrt() * std::f64::consts::PI * HARD_SPHERE_DIAMETER.powi(2) * n_tot),
    })
}

/// The atmosphere at `samples` points equally spaced in argument of latitude around one circular
/// orbit, starting at `inputs.arg_latitude_deg` (τ = 0) with the ground point at `--lon`: inclination
/// `inputs.inclination_deg` (equatorial when not given), latitude and longitude following the
/// ground track (so `--lat` is replaced by the orbit's own latitude), at the run's UT. Local solar
/// time changes with longitude, so the day/night bulge is swept; the Earth's rotation during the
/// orbit (≈ 6 % of a day) is neglected, which makes the profile exactly periodic.
pub fn along_orbit(inputs: &EnvInputs, samples: usize) -> Result<Vec<Environment>> {
    let i = inputs.inclination_deg.unwrap_or(0.0).to_radians();
    let u0 = inputs.arg_latitude_deg.to_radians();
    let node = crate::orbit::node_longitude(i, u0, inputs.longitude_deg.to_radians());
    (0..samples)
        .map(|k| {
            let u = u0 + 2.0 * std::f64::consts::PI * k as f64 / samples as f64;
            let (lat, lon) = crate::orbit::ground_track(i, node, u);
            let mut at = inputs.clone();
            at.latitude_deg = lat.to_degrees();
            at.longitude_deg = (lon.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
            at.arg_latitude_deg = u.to_degrees();
            compute(&at)
        })
        .collect()
}

/// Goodman's energy accommodation (docs/physics.md §5): `α_E = K_s μ/(1 + μ)²`,
/// `μ = m̄_gas / m_surface`.
pub fn goodman(mean_gas_molar_mass: f64, surface_molar_mass: f64, ks: f64) -> f64 {
    let mu = mean_gas_molar_mass / surface_molar_mass;
    ks * mu / (1.0 + mu).powi(2)
}

/// SESAM (Pilinski et al. 2013, as ADBSat `accom_SESAM.m`, docs/physics.md §5): atomic-oxygen
/// Langmuir coverage `θ = K_L P_O/(1 + K_L P_O)` blended with Goodman: `α_E = (1 − θ) α_G + θ`.
/// `n_o` is the atomic-oxygen number density \[1/m³\], `v` the relative speed \[m/s\], `s` the
/// speed ratio, `alpha_goodman` Goodman's value. Returns `(α_E, θ, P_O \[Torr\])`.
pub fn sesam(n_o: f64, v: f64, s: f64, alpha_goodman: f64) -> (f64, f64, f64) {
    let ev: f64 = 1.602_176_634e-19;
    let (e_b, t_ab, k_l0, k_lf): (f64, f64, f64, f64) = (5.7 * ev, 93.31, 5e6, 3e4);
    let m_o = Species::O.molar_mass_g_per_mol() * 1e-3 / N_A;
    let e_r = 0.5 * m_o * v * v;
    let kt = K_B * t_ab;
    let sp = std::f64::consts::PI.sqrt();
    let num = (std::f64::consts::PI * kt * e_r).sqrt() * (libm::erf((e_b.sqrt() - e_r.sqrt()) / kt.sqrt()) + libm::erf((e_r / kt).sqrt()))
        // kT e^{−(E_b+E_r)/kT}(e^{E_b/kT} − e^{2√(E_b E_r)/kT}), with the exponents combined
        // (E_b/kT ≈ 709 would overflow on its own).
        + kt * ((-e_r / kt).exp() - (-(e_b.sqrt() - e_r.sqrt()).powi(2) / kt).exp());
    let den = (std::f64::consts::PI * kt * e_r).sqrt() * (libm::erf((e_r / kt).sqrt()) + 1.0)
        + kt * (-e_r / kt).exp();
    let s_o = num / den;
    let k_l = s_o * k_l0 + k_lf;
    let rho_o = n_o * m_o;
    let bracket = (2.0 * s * s + 1.0) / (sp * s.powi(3)) * (-s * s).exp()
        + (4.0 * s.powi(4) + 4.0 * s * s - 1.0) / (2.0 * s.powi(4)) * libm::erf(s);
    let p_o = 0.5 * rho_o * v * v * bracket / 133.322;
    let theta = k_l * p_o / (1.0 + k_l * p_o);
    ((1.0 - theta) * alpha_goodman + theta, theta, p_o)
}

pub mod sun;
#[cfg(test)]
mod tests;
