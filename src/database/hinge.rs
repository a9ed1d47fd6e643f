//! Hinge angles as database dimensions (thesis §3.3.3, the QB50 flaps δ1, δ2; docs/physics.md
//! §3.3): each hinged part turns through its list of angles, and the database holds the grid at
//! every combination, the shadows rebuilt for each geometry.

use crate::error::{Error, Result};
use crate::mesh::{Drive, Panels};

/// One hinged part and the angles it takes.
#[derive(Clone, Debug)]
pub struct Hinge {
    /// Its name: the database column is `NAME_deg`.
    pub name: String,
    /// The panels it moves and its axis (body frame).
    pub drive: Drive,
    /// The angles \[deg\], in the order the rows take them.
    pub angles_deg: Vec<f64>,
}

/// The hinged parts of a database, in the order given (the first varies slowest).
#[derive(Clone, Debug, Default)]
pub struct Hinges(pub Vec<Hinge>);

/// The most geometries one run takes (each rebuilds its shadow method).
pub const MAX_GEOMETRIES: usize = 100_000;

impl Hinges {
    /// Checks the set: names are `[A-Za-z0-9_]` and distinct (and not `alpha`/`beta`), angles
    /// finite within ±180°, no panel moved by two hinges, at most [`MAX_GEOMETRIES`] combinations.
    pub fn new(hinges: Vec<Hinge>) -> Result<Self> {
        let mut owner = std::collections::HashMap::new();
        for (k, h) in hinges.iter().enumerate() {
            if h.name.is_empty()
                || !h
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_')
                || matches!(h.name.as_str(), "alpha" | "beta" | "altitude")
            {
                return Err(Error::parameter(
                    "hinges",
                    &h.name,
                    "a name of letters, digits and _ other than alpha, beta and altitude (the column is NAME_deg)",
                ));
            }
            if hinges[..k].iter().any(|o| o.name == h.name) {
                return Err(Error::parameter("hinges", &h.name, "each hinge once"));
            }
            if h.angles_deg.is_empty() {
                return Err(Error::parameter(
                    "hinge_angles",
                    format!("(none for {})", h.name),
                    &format!("`hinge_angles` {}=LIST|RANGE", h.name),
                ));
            }
            if let Some(a) = h
                .angles_deg
                .iter()
                .find(|a| !(a.is_finite() && a.abs() <= 180.0))
            {
                return Err(Error::parameter(
                    "hinge_angles",
                    format!("{}={a}", h.name),
                    "angles within ±180°",
                ));
            }
            for &p in &h.drive.panels {
                if let Some(o) = owner.insert(p, k) {
                    return Err(Error::parameter(
                        "hinges",
                        &h.name,
                        &format!(
                            "panels no other hinge moves (panel {p} is also {}'s)",
                            hinges[o].name
                        ),
                    ));
                }
            }
        }
        let set = Self(hinges);
        if set.count() > MAX_GEOMETRIES {
            return Err(Error::parameter(
                "hinge_angles",
                set.count(),
                &format!("at most {MAX_GEOMETRIES} combinations of hinge angles"),
            ));
        }
        Ok(set)
    }

    /// No hinges.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The column names, `NAME_deg` per hinge.
    pub fn columns(&self) -> Vec<String> {
        self.0.iter().map(|h| format!("{}_deg", h.name)).collect()
    }

    /// How many geometries: the product of the angle counts (1 without hinges).
    pub fn count(&self) -> usize {
        self.0
            .iter()
            .map(|h| h.angles_deg.len())
            .fold(1usize, usize::saturating_mul)
    }

    /// Every combination of angles \[deg\], the first hinge varying slowest (one empty
    /// combination without hinges).
    pub fn combinations(&self) -> Vec<Vec<f64>> {
        let mut out = vec![Vec::new()];
        for h in &self.0 {
            out = out
                .into_iter()
                .flat_map(|c| {
                    h.angles_deg.iter().map(move |&a| {
                        let mut c = c.clone();
                        c.push(a);
                        c
                    })
                })
                .collect();
        }
        out
    }

    /// `panels` with each hinge turned to its angle of `combination` \[deg\] (the panels
    /// themselves, not a copy, without hinges).
    pub fn geometry<'p>(
        &self,
        panels: &'p Panels,
        combination: &[f64],
    ) -> std::borrow::Cow<'p, Panels> {
        if self.is_empty() {
            return std::borrow::Cow::Borrowed(panels);
        }
        let mut moved = panels.clone();
        for (h, &a) in self.0.iter().zip(combination) {
            h.drive.turn(&mut moved, a.to_radians());
        }
        std::borrow::Cow::Owned(moved)
    }

    /// The JSON record: name, axis, point (body frame), sense, panel count, angles.
    pub fn record(&self) -> serde_json::Value {
        serde_json::Value::Array(
            self.0
                .iter()
                .map(|h| {
                    serde_json::json!({
                        "name": h.name,
                        "axis_body": h.drive.axis.to_array(),
                        "point_body_m": h.drive.point.to_array(),
                        "sense": h.drive.sense,
                        "panels": h.drive.panels.len(),
                        "angles_deg": h.angles_deg,
                    })
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn hinge(name: &str, panels: Vec<usize>, angles: &[f64]) -> Hinge {
        Hinge {
            name: name.into(),
            drive: Drive {
                panels,
                axis: DVec3::Y,
                point: DVec3::ZERO,
                sense: 1.0,
            },
            angles_deg: angles.to_vec(),
        }
    }

    #[test]
    fn combinations_run_first_hinge_slowest() {
        let set = Hinges::new(vec![
            hinge("a", vec![0], &[0.0, 10.0]),
            hinge("b", vec![1], &[-5.0, 0.0, 5.0]),
        ])
        .unwrap();
        assert_eq!(set.count(), 6);
        assert_eq!(set.columns(), ["a_deg", "b_deg"]);
        let c = set.combinations();
        assert_eq!(c.len(), 6);
        assert_eq!(c[0], [0.0, -5.0]);
        assert_eq!(c[2], [0.0, 5.0]);
        assert_eq!(c[3], [10.0, -5.0]);
        assert_eq!(Hinges::default().combinations(), vec![Vec::<f64>::new()]);
    }

    #[test]
    fn bad_sets_are_refused() {
        let bad = [
            vec![hinge("alpha", vec![0], &[0.0])],
            vec![hinge("a-b", vec![0], &[0.0])],
            vec![hinge("a", vec![0], &[0.0]), hinge("a", vec![1], &[0.0])],
            vec![hinge("a", vec![0], &[])],
            vec![hinge("a", vec![0], &[181.0])],
            vec![hinge("a", vec![0], &[f64::NAN])],
            vec![hinge("a", vec![0, 1], &[0.0]), hinge("b", vec![1], &[0.0])],
        ];
        for set in bad {
            let names: Vec<String> = set.iter().map(|h| h.name.clone()).collect();
            assert!(Hinges::new(set).is_err(), "{names:?}");
        }
    }
}
