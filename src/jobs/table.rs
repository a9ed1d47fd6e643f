//! Smooth aerodynamic tables (`fmfray table build|eval`, `fmfray.Table`; docs/physics.md §9.4):
//! a database's coefficients over α, β (and one hinge) as tensor not-a-knot cubic splines, and
//! their values and derivatives per radian at any point of the grid.

use crate::error::{Error, Result};
use crate::table::{AeroTable, COLUMNS};
use std::path::Path;

/// Builds the table of a database CSV of `sweep` or `tpmc` (α × β, or α × β × one hinge's
/// `NAME_deg`; the rows must fill the grid).
pub fn build(database: &Path) -> Result<AeroTable> {
    let text = crate::input::read_text(database, "database CSV", 4 << 30)?;
    let name = database.display().to_string();
    AeroTable::from_database(&text, &name).map_err(|e| naming(e, &name))
}

/// Reads a table written by [`build`] (`AeroTable::to_json`).
pub fn load(path: &Path) -> Result<AeroTable> {
    let text = crate::input::read_text(path, "table (JSON)", 1 << 30)?;
    let name = path.display().to_string();
    AeroTable::from_json(&text, &name).map_err(|e| naming(e, &name))
}

/// `e` with the file it is about in front, unless it names it already (every table error
/// says which file: a perigee pass or a Python session may read several).
fn naming(e: Error, file: &str) -> Error {
    if e.to_string().contains(file) {
        e
    } else {
        Error::Input(format!("{file}: {e}"))
    }
}

/// A table (`.json`) or a database CSV (any `sweep`/`tpmc` output, built into a table here).
pub fn load_table(path: &Path) -> Result<AeroTable> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        load(path)
    } else {
        build(path)
    }
}

/// The table at every point of `alpha` × `beta` (× `hinge`, for a table with a hinge axis)
/// \[deg\]: a CSV with the point, the nine coefficients and their derivatives per radian along
/// each axis (`d{coefficient}_d{axis}_per_rad`), hinge outermost, then β, then α.
pub fn eval_csv(
    t: &AeroTable,
    alpha: &[f64],
    beta: &[f64],
    hinge: Option<&[f64]>,
) -> Result<String> {
    let hinges: Vec<f64> = match (hinge, t.axes.len()) {
        (Some(h), 3) => h.to_vec(),
        (None, 2) => vec![f64::NAN],
        (Some(_), _) => {
            return Err(Error::parameter(
                "hinge",
                "given",
                "a table with a hinge axis",
            ))
        }
        (None, _) => {
            return Err(Error::parameter(
                "hinge",
                "(none)",
                &format!("the hinge angles of this table's axis {}", t.axes[2].name),
            ))
        }
    };
    // Each point is a row of ~30 numbers (about 600 bytes): bounded as a sweep's attitudes.
    let points = alpha.len() as u128 * beta.len() as u128 * hinges.len() as u128;
    if points > crate::database::MAX_ATTITUDES as u128 {
        return Err(Error::parameter(
            "alpha/beta",
            format!(
                "{} × {}{} = {points} points",
                alpha.len(),
                beta.len(),
                if hinge.is_some() {
                    format!(" × {}", hinges.len())
                } else {
                    String::new()
                }
            ),
            &format!(
                "at most {} points per evaluation (about {} GB of CSV): a larger step, or several evaluations",
                crate::database::MAX_ATTITUDES,
                crate::database::MAX_ATTITUDES * 600 / 1_000_000_000
            ),
        ));
    }
    let names: Vec<&str> = t.axes.iter().map(|x| x.name.as_str()).collect();
    let mut head: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    head.extend(COLUMNS.iter().map(|c| c.to_string()));
    for n in &names {
        let short = n.trim_end_matches("_deg");
        head.extend(COLUMNS.iter().map(|c| format!("d{c}_d{short}_per_rad")));
    }
    let mut out = head.join(",") + "\n";
    for &h in &hinges {
        for &b in beta {
            for &al in alpha {
                let mut x = vec![al.to_radians(), b.to_radians()];
                if !h.is_nan() {
                    x.push(h.to_radians());
                }
                let v = t.eval(&x)?;
                let mut row: Vec<f64> = vec![al, b];
                if !h.is_nan() {
                    row.push(h);
                }
                row.extend(v.values);
                for g in &v.gradient {
                    row.extend(g);
                }
                let line: Vec<String> = row.into_iter().map(crate::output::format_number).collect();
                out += &(line.join(",") + "\n");
            }
        }
    }
    Ok(out)
}
