//! Gas species of the thermosphere and their molar masses.

use crate::error::{Error, Result};
use std::str::FromStr;

/// A neutral species of the upper atmosphere (NRLMSISE-00's set, anomalous O aside).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Species {
    /// Atomic oxygen.
    O,
    /// Molecular nitrogen.
    N2,
    /// Molecular oxygen.
    O2,
    /// Atomic nitrogen.
    N,
    /// Helium.
    He,
    /// Atomic hydrogen.
    H,
    /// Argon.
    Ar,
}

impl Species {
    /// Molar mass \[g/mol\] (standard atomic weights, IUPAC 2007).
    pub fn molar_mass_g_per_mol(self) -> f64 {
        match self {
            Species::O => 15.9994,
            Species::N2 => 28.0134,
            Species::O2 => 31.9988,
            Species::N => 14.0067,
            Species::He => 4.002_602,
            Species::H => 1.007_94,
            Species::Ar => 39.948,
        }
    }

    /// The name as written on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Species::O => "O",
            Species::N2 => "N2",
            Species::O2 => "O2",
            Species::N => "N",
            Species::He => "He",
            Species::H => "H",
            Species::Ar => "Ar",
        }
    }
}

impl FromStr for Species {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "O" => Species::O,
            "N2" => Species::N2,
            "O2" => Species::O2,
            "N" => Species::N,
            "He" => Species::He,
            "H" => Species::H,
            "Ar" => Species::Ar,
            _ => return Err(Error::parameter("gas", s, "one of O, N2, O2, N, He, H, Ar")),
        })
    }
}
