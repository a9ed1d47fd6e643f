//! Gas–surface interaction (GSI) models: the f64 reference panel laws (docs/physics.md §4).
//!
//! Each model is a pure function of the panel incidence `γ = cos δ = −u·n` returning
//! `(c_p, c_τ)`, the pressure and shear coefficients (`p = q c_p` into the wall,
//! `τ = q c_τ` along `t`). [`PanelLaw`] binds a model to one material's parameters and the free
//! stream, checking every range once, so that the per-panel call does no validation.

pub mod cll;
pub mod cook;
pub mod dria;
pub mod flux;
pub mod maxwell;
pub mod newton;
pub mod schaaf_chambre;
pub mod schamberg;
pub mod sentman;
pub mod species;
pub mod storch;

pub use sentman::TrConvention;
pub use species::Species;

use crate::error::{Error, Result};
use std::str::FromStr;

/// Universal gas constant \[J/(mol·K)\].
pub const R_UNIVERSAL: f64 = 8.314_462_618;

/// The gas–surface interaction model of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GsiModel {
    /// Newton hyperthermal impact (§4.1). No parameters.
    Newton,
    /// Maxwell specular/diffuse mix, one-sided (§4.2). Uses `α_E` (diffuse fraction), `T_w`.
    Maxwell,
    /// Schaaf & Chambré (§4.3). Uses `σ_n`, `σ_t`, `T_w`.
    SchaafChambre,
    /// Storch hyperthermal (§4.4). Uses `σ_n`, `σ_t`, `T_w`.
    Storch,
    /// Sentman diffuse at `T_r` (§4.5). Uses `α_E`, `T_w` and the `T_r` convention.
    Sentman,
    /// Cook hyperthermal diffuse (§4.7). Uses `α_E`, `T_w`.
    Cook,
    /// DRIA (§4.6), Koppenwallner `T_r`. Uses `α_E`, `T_w`.
    Dria,
    /// CLL closed-form fit (§4.8), per species. Uses `α_n`, `σ_t`, `T_w` and the gas.
    Cll,
    /// Schamberg's quasi-specular hyperthermal beam (§4.11). Uses `ν`, `φ₀`, `α_E`, `T_w`.
    Schamberg,
}

impl GsiModel {
    /// Every model, in documentation order.
    pub const ALL: [GsiModel; 9] = [
        GsiModel::Newton,
        GsiModel::Maxwell,
        GsiModel::SchaafChambre,
        GsiModel::Storch,
        GsiModel::Sentman,
        GsiModel::Cook,
        GsiModel::Dria,
        GsiModel::Cll,
        GsiModel::Schamberg,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            GsiModel::Newton => "newton",
            GsiModel::Maxwell => "maxwell",
            GsiModel::SchaafChambre => "schaaf-chambre",
            GsiModel::Storch => "storch",
            GsiModel::Sentman => "sentman",
            GsiModel::Cook => "cook",
            GsiModel::Dria => "dria",
            GsiModel::Cll => "cll",
            GsiModel::Schamberg => "schamberg",
        }
    }

    /// True for the hyperthermal laws, which put no load on back faces (`γ ≤ 0`).
    pub fn is_hyperthermal(self) -> bool {
        matches!(
            self,
            GsiModel::Newton | GsiModel::Storch | GsiModel::Cook | GsiModel::Schamberg
        )
    }

    /// The parameters this model reads, for echoing the inputs of a run.
    pub fn parameter_names(self) -> &'static [&'static str] {
        match self {
            GsiModel::Newton => &[],
            GsiModel::Maxwell | GsiModel::Cook | GsiModel::Dria => &["accommodation", "t-wall"],
            GsiModel::Sentman => &["accommodation", "t-wall", "tr-convention"],
            GsiModel::SchaafChambre | GsiModel::Storch => &["sigma-n", "sigma-t", "t-wall"],
            GsiModel::Cll => &["alpha-n", "sigma-t", "t-wall", "gas"],
            GsiModel::Schamberg => &["nu", "phi0", "accommodation", "t-wall"],
        }
    }
}

impl FromStr for GsiModel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        GsiModel::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                Error::parameter(
                    "model",
                    s,
                    "one of newton, maxwell, schaaf-chambre, storch, sentman, cook, dria, cll, schamberg",
                )
            })
    }
}

/// The free stream seen by the body, as the panel laws need it.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct FreeStream {
    /// Speed ratio `s = V / sqrt(2 k T∞ / m)` \[–\].
    pub speed_ratio: f64,
    /// Free-stream (kinetic) temperature `T∞` \[K\].
    pub temperature: f64,
    /// The single gas of the run (sets CLL's fit and, with a velocity, the molar mass).
    pub species: Species,
    /// Molar mass of the gas \[g/mol\].
    pub molar_mass: f64,
}

impl FreeStream {
    /// From a given speed ratio; the molar mass is the species'.
    pub fn from_speed_ratio(speed_ratio: f64, temperature: f64, species: Species) -> Result<Self> {
        let fs = Self {
            speed_ratio,
            temperature,
            species,
            molar_mass: species.molar_mass_g_per_mol(),
        };
        fs.validate()?;
        Ok(fs)
    }

    /// From the relative speed `V` \[m/s\] and molar mass `M` \[g/mol\]:
    /// `s = V / sqrt(2 R_u T∞ / M)` (docs/physics.md §2).
    pub fn from_velocity(
        velocity: f64,
        molar_mass: f64,
        temperature: f64,
        species: Species,
    ) -> Result<Self> {
        check_positive("velocity", velocity, "a relative speed > 0 m/s")?;
        check_positive("molar_mass", molar_mass, "a molar mass > 0 g/mol")?;
        check_positive("t_inf", temperature, "a free-stream temperature > 0 K")?;
        check_range("molar_mass", molar_mass, 1.0, 1000.0)?;
        let r = R_UNIVERSAL / (molar_mass * 1e-3);
        let fs = Self {
            speed_ratio: velocity / (2.0 * r * temperature).sqrt(),
            temperature,
            species,
            molar_mass,
        };
        // The speed ratio is derived here: name the inputs the user gave, not the speed ratio.
        fs.validate().map_err(|e| match e {
            Error::Parameter { name, expected, .. } if name == "speed_ratio" => Error::parameter(
                "velocity/molar_mass/t_inf",
                format!(
                    "{}/{}/{}, giving s = {:e}",
                    crate::error::short(velocity),
                    crate::error::short(molar_mass),
                    crate::error::short(temperature),
                    fs.speed_ratio
                ),
                &expected,
            ),
            e => e,
        })?;
        Ok(fs)
    }

    /// Ranges: `0.01 ≤ s ≤ 1e4` (the coefficients grow as 1/s below, so a slower flow is not a
    /// free-molecular drag problem; Newton is the limit above) and `1 K ≤ T∞ ≤ 1e5 K`
    /// (NRLMSISE-00's thermosphere stays within 100–3000 K).
    fn validate(&self) -> Result<()> {
        check_positive("speed_ratio", self.speed_ratio, "a speed ratio > 0")?;
        if self.speed_ratio > 1e4 {
            return Err(Error::parameter(
                "speed_ratio",
                self.speed_ratio,
                "a speed ratio ≤ 1e4 (use `model` newton for the hyperthermal limit)",
            ));
        }
        if self.speed_ratio < 1e-2 {
            return Err(Error::parameter(
                "speed_ratio",
                self.speed_ratio,
                "a speed ratio ≥ 0.01 (the coefficients grow as 1/s: near a gas at rest they \
                 say nothing; with `velocity`, check its units, m/s)",
            ));
        }
        check_positive("t_inf", self.temperature, "a free-stream temperature > 0 K")?;
        check_range("t_inf", self.temperature, 1.0, 1e5)
    }
}

/// Surface (material) parameters of the panel laws.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SurfaceParams {
    /// Wall temperature `T_w` \[K\].
    pub wall_temperature: f64,
    /// Energy accommodation coefficient `α_E` ∈ \[0, 1\] (Maxwell: diffuse fraction).
    pub accommodation: f64,
    /// Normal momentum accommodation `σ_n` ∈ \[0, 2\] (values above 1 mean back-scattering).
    pub sigma_n: f64,
    /// Tangential momentum accommodation `σ_t` ∈ \[0, 2\].
    pub sigma_t: f64,
    /// CLL normal energy accommodation `α_n` ∈ (0, 1].
    pub alpha_n: f64,
    /// How Sentman's `T_r` follows from `α_E`.
    pub tr_convention: TrConvention,
    /// Schamberg's beam-direction exponent ν ≥ 0 (`cos θ_r = cos^ν θ`; 1 is specular).
    pub nu: f64,
    /// Schamberg's beam half-width φ₀ \[rad\] in \[0, π/2\] (0: a pencil beam).
    pub phi0: f64,
}

impl Default for SurfaceParams {
    /// The thesis reference case: `T_w = 300 K`, full accommodation, Koppenwallner `T_r`.
    fn default() -> Self {
        Self {
            wall_temperature: 300.0,
            accommodation: 1.0,
            sigma_n: 1.0,
            sigma_t: 1.0,
            alpha_n: 1.0,
            tr_convention: TrConvention::Koppenwallner,
            nu: 1.0,
            phi0: 0.0,
        }
    }
}

impl SurfaceParams {
    /// Checks every range, naming the option at fault.
    pub fn validate(&self) -> Result<()> {
        check_positive("t_wall", self.wall_temperature, "a wall temperature > 0 K")?;
        if self.wall_temperature > 1e4 {
            return Err(Error::parameter(
                "t_wall",
                self.wall_temperature,
                "a wall temperature ≤ 1e4 K (no spacecraft surface survives more)",
            ));
        }
        check_range("accommodation", self.accommodation, 0.0, 1.0)?;
        check_range("sigma_n", self.sigma_n, 0.0, 2.0)?;
        check_range("sigma_t", self.sigma_t, 0.0, 2.0)?;
        check_range("alpha_n", self.alpha_n, 0.0, 1.0)?;
        check_range("nu", self.nu, 0.0, 1e4)?;
        if !(self.phi0.is_finite()
            && (0.0..=std::f64::consts::FRAC_PI_2 + 1e-12).contains(&self.phi0))
        {
            return Err(Error::parameter(
                "phi0",
                self.phi0.to_degrees(),
                "a beam half-width in [0, 90] degrees",
            ));
        }
        if self.alpha_n <= 0.0 {
            return Err(Error::parameter(
                "alpha_n",
                self.alpha_n,
                "a value in (0, 1]",
            ));
        }
        Ok(())
    }
}

fn check_positive(name: &str, v: f64, expected: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::parameter(name, v, expected))
    }
}

fn check_range(name: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(Error::parameter(
            name,
            v,
            &format!("a value in [{lo}, {hi}]"),
        ))
    }
}

/// A model bound to one material's parameters and the free stream: everything that does not
/// depend on the panel is computed once here.
#[derive(Clone, Copy, Debug)]
pub struct PanelLaw {
    /// The model.
    pub model: GsiModel,
    /// Speed ratio `s`.
    pub s: f64,
    /// `τ_w = T_w / T∞`.
    pub tau_w: f64,
    /// The material parameters.
    pub params: SurfaceParams,
    /// Sentman's `T_r/T∞` (for the other models: unused).
    pub tr_over_tinf: f64,
    /// CLL fit factor `F` of [`cll::fit_factor`] (for the other models: unused).
    pub cll_factor: f64,
}

impl PanelLaw {
    /// Binds `model` to `params` and `stream`, checking every parameter range.
    pub fn new(model: GsiModel, params: &SurfaceParams, stream: &FreeStream) -> Result<Self> {
        params.validate()?;
        stream.validate()?;
        if model == GsiModel::Dria && params.tr_convention != TrConvention::Koppenwallner {
            return Err(Error::parameter(
                "tr_convention",
                params.tr_convention.name(),
                "koppenwallner for `model` dria (DRIA is defined with it); \
                 use `model` sentman `tr_convention` moe for Moe's T_r",
            ));
        }
        let s = stream.speed_ratio;
        let tau_w = params.wall_temperature / stream.temperature;
        let cll_fit = if model == GsiModel::Cll {
            cll::fit_parameters(stream.species, params.alpha_n)?
        } else {
            [0.0; 4]
        };
        let law = Self {
            model,
            s,
            tau_w,
            params: *params,
            tr_over_tinf: sentman::tr_over_tinf(
                params.accommodation,
                s,
                tau_w,
                params.tr_convention,
            ),
            cll_factor: cll::fit_factor(s, params.alpha_n, tau_w, cll_fit),
        };
        law.check_finite()?;
        Ok(law)
    }

    /// The law must give finite `(c_p, c_τ)` at every incidence (checked on 81 values of `γ`
    /// from −1 to 1, ends included): inputs that are each in range can still combine into
    /// overflow, and a NaN database must never be written.
    fn check_finite(&self) -> Result<()> {
        for k in 0..=80 {
            let gamma = -1.0 + 2.0 * f64::from(k) / 80.0;
            let (cp, ct) = self.coefficients(gamma);
            if !(cp.is_finite() && ct.is_finite()) {
                return Err(Error::Input(format!(
                    "the {} law gives c_p = {cp}, c_τ = {ct} at incidence γ = {gamma} for s = {:e}, \
                     T_w/T∞ = {:e}: these inputs (`speed_ratio` or `velocity`, `t_wall`, `t_inf`, \
                     accommodation) are beyond what it can evaluate",
                    self.model.name(),
                    self.s,
                    self.tau_w
                )));
            }
        }
        Ok(())
    }

    /// `(c_p, c_τ)` of one panel side at incidence `γ = cos δ` ∈ \[−1, 1\].
    #[inline]
    pub fn coefficients(&self, gamma: f64) -> (f64, f64) {
        let p = &self.params;
        match self.model {
            GsiModel::Newton => newton::newton(gamma),
            GsiModel::Maxwell => maxwell::maxwell(gamma, self.s, p.accommodation, self.tau_w),
            GsiModel::SchaafChambre => {
                schaaf_chambre::schaaf_chambre(gamma, self.s, p.sigma_n, p.sigma_t, self.tau_w)
            }
            GsiModel::Storch => storch::storch(gamma, self.s, p.sigma_n, p.sigma_t, self.tau_w),
            GsiModel::Sentman => sentman::sentman(gamma, self.s, self.tr_over_tinf),
            GsiModel::Cook => cook::cook(gamma, self.s, p.accommodation, self.tau_w),
            GsiModel::Dria => dria::dria(gamma, self.s, p.accommodation, self.tau_w),
            GsiModel::Cll => cll::cll(
                gamma,
                self.s,
                p.alpha_n,
                p.sigma_t,
                self.tau_w,
                self.cll_factor,
            ),
            GsiModel::Schamberg => schamberg::schamberg(
                gamma,
                p.nu,
                p.phi0,
                cook::reemission_speed_ratio(self.s, p.accommodation, self.tau_w),
            ),
        }
    }
}

#[cfg(test)]
mod tests;
