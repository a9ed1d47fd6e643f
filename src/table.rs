//! A smooth aerodynamic table (docs/physics.md §9.4): force and moment coefficients over
//! (α, β) and optionally one hinge angle, interpolated by tensor-product not-a-knot cubic splines
//! (C², exact on cubics in each variable) with analytic first derivatives, for optimisers and
//! GNC code that need continuous derivatives (issue 15's perigee manoeuvres).
//!
//! Angles are radians at this API (degrees in files); derivatives are per radian.

use crate::error::{Error, Result};

/// The coefficients a table holds, in this order.
pub const COLUMNS: [&str; 9] = ["cd", "cs", "cl", "cx", "cy", "cz", "cmx", "cmy", "cmz"];

/// The largest `|C_F|·A_ref` a table takes \[m²\] (the force over `q`).
pub const MAX_FORCE_AREA: f64 = 1e4;
/// The largest `|C_M|·A_ref·L_ref` a table takes \[m³\] (the moment over `q`).
pub const MAX_MOMENT_VOLUME: f64 = 1e6;

/// The most knots along one axis.
pub const MAX_KNOTS: usize = 2000;

/// One axis: a strictly increasing grid and the spline's second-derivative operator on it.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Its column name (`alpha_deg`, `beta_deg`, a hinge's `NAME_deg`).
    pub name: String,
    /// Knots \[rad\].
    pub knots: Vec<f64>,
    /// The same knots as given \[deg\] (files and messages use them).
    pub knots_deg: Vec<f64>,
    /// `S` (n × n, row-major): the knot second derivatives are `M = S y` for values `y`.
    second: Vec<f64>,
}

impl Axis {
    /// An axis on `knots_deg` (strictly increasing, at least 2, at most [`MAX_KNOTS`]).
    pub fn new(name: &str, knots_deg: &[f64]) -> Result<Self> {
        let n = knots_deg.len();
        if !(2..=MAX_KNOTS).contains(&n) {
            return Err(Error::Input(format!(
                "table axis {name}: {n} values; a table needs 2 to {MAX_KNOTS} along each axis"
            )));
        }
        if let Some(w) = knots_deg
            .windows(2)
            .find(|w| !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]))
        {
            return Err(Error::Input(format!(
                "table axis {name}: values must increase strictly ({} then {})",
                w[0], w[1]
            )));
        }
        let knots: Vec<f64> = knots_deg.iter().map(|d| d.to_radians()).collect();
        let second = second_derivative_operator(&knots);
        Ok(Self {
            name: name.to_string(),
            knots,
            knots_deg: knots_deg.to_vec(),
            second,
        })
    }

    /// The weights `c(x)` and `c'(x)` with `s(x) = Σ c_j y_j`, `s'(x) = Σ c'_j y_j` for any
    /// values `y` on the knots; an error outside `[x_0, x_{n−1}]`.
    pub fn weights(&self, x: f64) -> Result<(Vec<f64>, Vec<f64>)> {
        self.weights2(x).map(|(c, d, _)| (c, d))
    }

    /// The cell `i` holding `x` and the local weights of `(y_i, y_{i+1}, M_i, M_{i+1})` in
    /// `s = u y_i + t y_{i+1} + h²/6 [(u³ − u) M_i + (t³ − t) M_{i+1}]` with their first and
    /// second derivatives (`[order][term]`); an error outside the grid.
    fn local(&self, x: f64) -> Result<(usize, [[f64; 4]; 3])> {
        let (i, x) = self.cell(x)?;
        let k = &self.knots;
        let h = k[i + 1] - k[i];
        let t = (x - k[i]) / h;
        let u = 1.0 - t;
        Ok((
            i,
            [
                [
                    u,
                    t,
                    h * h / 6.0 * (u * u * u - u),
                    h * h / 6.0 * (t * t * t - t),
                ],
                [
                    -1.0 / h,
                    1.0 / h,
                    h / 6.0 * (1.0 - 3.0 * u * u),
                    h / 6.0 * (3.0 * t * t - 1.0),
                ],
                [0.0, 0.0, u, t],
            ],
        ))
    }

    /// The cell `i` (`x_i ≤ x ≤ x_{i+1}`) and `x` clamped into the grid; an error outside.
    fn cell(&self, x: f64) -> Result<(usize, f64)> {
        let k = &self.knots;
        let n = k.len();
        let (lo, hi) = (k[0], k[n - 1]);
        // A query on the end knots given in degrees may round a hair outside.
        let tol = 1e-12 * (hi - lo).max(1.0);
        if !(x.is_finite() && x >= lo - tol && x <= hi + tol) {
            return Err(Error::Input(format!(
                "{} = {}° is outside the table ({}° … {}°): extend the database's grid (the table \
                 does not extrapolate)",
                self.name.trim_end_matches("_deg"),
                // As given: 30°, not the 29.999999999999996° its radians give back.
                (x.to_degrees() * 1e9).round() / 1e9,
                self.knots_deg[0],
                self.knots_deg[n - 1]
            )));
        }
        let x = x.clamp(lo, hi);
        let i = match k.partition_point(|&v| v <= x) {
            0 => 0,
            p => (p - 1).min(n - 2),
        };
        Ok((i, x))
    }

    /// [`Axis::weights`] and the second derivative's, `s''(x) = Σ c''_j y_j` (piecewise linear
    /// in x: `s'' = (1 − t) M_i + t M_{i+1}`).
    pub fn weights2(&self, x: f64) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        let (i, x) = self.cell(x)?;
        let k = &self.knots;
        let n = k.len();
        let h = k[i + 1] - k[i];
        let t = (x - k[i]) / h;
        let u = 1.0 - t;
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        let mut e = vec![0.0; n];
        c[i] += u;
        c[i + 1] += t;
        d[i] -= 1.0 / h;
        d[i + 1] += 1.0 / h;
        // s = u y_i + t y_{i+1} + h²/6 [(u³ − u) M_i + (t³ − t) M_{i+1}], M = S y.
        let (ai, bi) = (h * h / 6.0 * (u * u * u - u), h * h / 6.0 * (t * t * t - t));
        let (dai, dbi) = (h / 6.0 * (1.0 - 3.0 * u * u), h / 6.0 * (3.0 * t * t - 1.0));
        for j in 0..n {
            let (si, sj) = (self.second[i * n + j], self.second[(i + 1) * n + j]);
            c[j] += ai * si + bi * sj;
            d[j] += dai * si + dbi * sj;
            e[j] = u * si + t * sj;
        }
        Ok((c, d, e))
    }
}

/// The not-a-knot spline's operator `S` with `M = S y` (row-major n × n): `M = 0` for 2 knots
/// (a line), the parabola's constant second derivative for 3, else the tridiagonal continuity
/// equations with the third derivative continuous at the second and last-but-one knots, solved
/// for the identity's columns by Gaussian elimination with partial pivoting.
fn second_derivative_operator(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut s = vec![0.0; n * n];
    if n == 2 {
        return s;
    }
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    if n == 3 {
        // y'' = 2 f[x0, x1, x2] everywhere.
        let w = [
            2.0 / (h[0] * (h[0] + h[1])),
            -2.0 / (h[0] * h[1]),
            2.0 / (h[1] * (h[0] + h[1])),
        ];
        for r in 0..3 {
            s[r * 3..r * 3 + 3].copy_from_slice(&w);
        }
        return s;
    }
    // A M = B y: rows 1..n−2 continuity of s'; rows 0 and n−1 not-a-knot.
    let mut a = vec![0.0; n * n];
    let mut b = vec![0.0; n * n];
    a[0] = h[1];
    a[1] = -(h[0] + h[1]);
    a[2] = h[0];
    for i in 1..n - 1 {
        a[i * n + i - 1] = h[i - 1];
        a[i * n + i] = 2.0 * (h[i - 1] + h[i]);
        a[i * n + i + 1] = h[i];
        b[i * n + i - 1] = 6.0 / h[i - 1];
        b[i * n + i] = -6.0 / h[i - 1] - 6.0 / h[i];
        b[i * n + i + 1] = 6.0 / h[i];
    }
    let l = n - 1;
    a[l * n + l - 2] = h[l - 1];
    a[l * n + l - 1] = -(h[l - 2] + h[l - 1]);
    a[l * n + l] = h[l - 2];
    // Solve A S = B, column block at once.
    for col in 0..n {
        let p = (col..n)
            .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
            .expect("rows");
        if p != col {
            for k in 0..n {
                a.swap(p * n + k, col * n + k);
                b.swap(p * n + k, col * n + k);
            }
        }
        let d = a[col * n + col];
        for r in 0..n {
            if r == col {
                continue;
            }
            let f = a[r * n + col] / d;
            if f == 0.0 {
                continue;
            }
            for k in 0..n {
                a[r * n + k] -= f * a[col * n + k];
                b[r * n + k] -= f * b[col * n + k];
            }
        }
    }
    for r in 0..n {
        let d = a[r * n + r];
        for k in 0..n {
            s[r * n + k] = b[r * n + k] / d;
        }
    }
    s
}

/// A value of the table and its derivatives per radian along each axis.
#[derive(Clone, Debug, PartialEq)]
pub struct TableValue {
    /// The coefficients, [`COLUMNS`]' order.
    pub values: [f64; 9],
    /// `∂/∂x_k` of each coefficient \[1/rad\], one array per axis.
    pub gradient: Vec<[f64; 9]>,
}

/// Coefficients over two or three axes (α, β, optionally a hinge angle), tensor-product
/// not-a-knot cubic splines.
#[derive(Clone, Debug)]
pub struct AeroTable {
    /// The axes, slowest first in `values` (α, β\[, hinge\] as given).
    pub axes: Vec<Axis>,
    /// `values[point][column]`, points row-major over the axes (the last axis fastest).
    pub values: Vec<[f64; 9]>,
    /// Reference area \[m²\] and length \[m\] of the coefficients.
    pub aref_m2: f64,
    /// Reference length \[m\].
    pub lref_m: f64,
    /// Where the data came from (free text: the database file, its inputs).
    pub source: String,
    /// `derived[mask]`: the values with each axis `a` in `mask` (bit a) replaced by its knot
    /// second derivatives `S_a y` along that axis, so that an evaluation touches the 4 local
    /// terms per axis (`u y_i + t y_{i+1} + A (S y)_i + B (S y)_{i+1}`) instead of every knot.
    derived: Vec<Vec<[f64; 9]>>,
}

impl AeroTable {
    /// Fills [`AeroTable::derived`] from the values.
    fn with_derived(mut self) -> Self {
        let dims: Vec<usize> = self.axes.iter().map(|a| a.knots.len()).collect();
        let nd = dims.len();
        let mut derived = vec![self.values.clone()];
        for mask in 1usize..(1 << nd) {
            // Apply S along the highest axis of the mask to the tensor without it.
            let a = usize::BITS as usize - 1 - mask.leading_zeros() as usize;
            let src = &derived[mask & !(1 << a)];
            let n = dims[a];
            let stride: usize = dims[a + 1..].iter().product();
            let mut out = vec![[0.0; 9]; src.len()];
            for (p, o) in out.iter_mut().enumerate() {
                let i = (p / stride) % n;
                let base = p - i * stride;
                for j in 0..n {
                    let w = self.axes[a].second[i * n + j];
                    if w != 0.0 {
                        let v = &src[base + j * stride];
                        for k in 0..9 {
                            o[k] += w * v[k];
                        }
                    }
                }
            }
            derived.push(out);
        }
        self.derived = derived;
        self
    }

    /// Builds the table from rows of a database: each row's axis values \[deg\] (in `names`'
    /// order) and coefficients; the rows must fill the full grid exactly once, in any order.
    pub fn from_rows(
        names: &[&str],
        rows: &[(Vec<f64>, [f64; 9])],
        (aref_m2, lref_m): (f64, f64),
        source: &str,
    ) -> Result<Self> {
        let mut grids: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (x, _) in rows {
            for (g, &v) in grids.iter_mut().zip(x) {
                g.push(v);
            }
        }
        for g in &mut grids {
            g.sort_by(f64::total_cmp);
            g.dedup();
        }
        let axes = names
            .iter()
            .zip(&grids)
            .map(|(n, g)| Axis::new(n, g))
            .collect::<Result<Vec<_>>>()?;
        let total: usize = grids.iter().map(Vec::len).product();
        if rows.len() != total {
            return Err(Error::Input(format!(
                "the database has {} rows but its axes make a {} grid of {total}: a table needs \
                 every combination exactly once",
                rows.len(),
                grids
                    .iter()
                    .map(|g| g.len().to_string())
                    .collect::<Vec<_>>()
                    .join(" × ")
            )));
        }
        let mut values = vec![[f64::NAN; 9]; total];
        let mut seen = vec![false; total];
        for (x, c) in rows {
            let mut idx = 0;
            for (g, &v) in grids.iter().zip(x) {
                idx = idx * g.len() + g.partition_point(|&u| u < v);
            }
            if std::mem::replace(&mut seen[idx], true) {
                return Err(Error::Input(format!(
                    "the database repeats the point {x:?}: a table needs every combination once"
                )));
            }
            if c.iter().any(|v| !v.is_finite()) {
                return Err(Error::Input(format!("a non-finite coefficient at {x:?}")));
            }
            values[idx] = *c;
        }
        Ok(Self {
            axes,
            values,
            aref_m2,
            lref_m,
            source: source.to_string(),
            derived: Vec::new(),
        }
        .with_derived())
    }

    /// A table from a database CSV (any `sweep` or `tpmc` output): the axes (α, β and at most
    /// one hinge column) and the nine coefficients, with the reference quantities.
    pub fn from_database(text: &str, source: &str) -> Result<Self> {
        let db = crate::input::DatabaseText::parse(text, source)?;
        if db.find("altitude_km").is_some() {
            return Err(db.error(
                1,
                "an altitude_km column: build one table per altitude (the table's axes are α, β and one hinge)",
            ));
        }
        let hinges: Vec<&str> = db
            .header
            .iter()
            .copied()
            .filter(|h| h.ends_with("_deg") && *h != "alpha_deg" && *h != "beta_deg")
            .collect();
        if hinges.len() > 1 {
            return Err(db.error(
                1,
                format!(
                    "hinge columns {}: a table takes at most one hinge axis",
                    hinges.join(", ")
                ),
            ));
        }
        let mut names = vec!["alpha_deg", "beta_deg"];
        names.extend(&hinges);
        let ix: Vec<usize> = names.iter().map(|n| db.column(n)).collect::<Result<_>>()?;
        let ic: Vec<usize> = COLUMNS
            .iter()
            .map(|n| db.column(n))
            .collect::<Result<_>>()?;
        let (ia, il) = (db.column("aref_m2")?, db.column("lref_m")?);
        let mut rows = Vec::new();
        let mut reference = None;
        for r in 0..db.rows.len() {
            let x = ix
                .iter()
                .map(|&i| db.number(r, i))
                .collect::<Result<Vec<_>>>()?;
            let mut c = [0.0; 9];
            for (v, &i) in c.iter_mut().zip(&ic) {
                *v = db.number(r, i)?;
            }
            let refs = (db.number(r, ia)?, db.number(r, il)?);
            // F/q = C·A_ref and M/q = C·A_ref·L_ref of any spacecraft are far below these (the
            // ISS's arrays total ~2,500 m²); one corrupt value beyond them made the perigee
            // solve run for minutes (issue 28).
            for (k, v) in c.iter().enumerate() {
                let (size, max, unit) = if k < 6 {
                    ((v * refs.0).abs(), MAX_FORCE_AREA, "m²")
                } else {
                    ((v * refs.0 * refs.1).abs(), MAX_MOMENT_VOLUME, "m³")
                };
                if size.is_nan() || size > max {
                    return Err(db.error(
                        db.rows[r].0,
                        format!(
                            "{} = {v:e} gives |C|·A_ref{} = {size:.3e} {unit}, beyond any spacecraft's {max:e} {unit}: a corrupt value, or a reference area or length far too small",
                            COLUMNS[k],
                            if k < 6 { "" } else { "·L_ref" }
                        ),
                    ));
                }
            }
            if *reference.get_or_insert(refs) != refs {
                return Err(db.error(
                    db.rows[r].0,
                    "the reference area or length changes between rows",
                ));
            }
            rows.push((x, c));
        }
        let reference = reference.ok_or_else(|| db.error(2, "no data rows"))?;
        Self::from_rows(&names, &rows, reference, source)
    }

    /// The coefficients and their derivatives at `x` \[rad\] (one value per axis); an error
    /// outside the grid.
    pub fn eval(&self, x: &[f64]) -> Result<TableValue> {
        self.eval_full(x, false).map(|(v, _)| v)
    }

    /// [`AeroTable::eval`] and the second derivatives `∂²/∂x_a∂x_b` \[1/rad²\] (row-major over
    /// the axes, symmetric), for optimisers with exact Hessians.
    pub fn eval_second(&self, x: &[f64]) -> Result<(TableValue, Vec<[f64; 9]>)> {
        self.eval_full(x, true)
    }

    fn eval_full(&self, x: &[f64], second: bool) -> Result<(TableValue, Vec<[f64; 9]>)> {
        if x.len() != self.axes.len() {
            return Err(Error::Input(format!(
                "the table has {} axes ({}), the query {} values",
                self.axes.len(),
                self.axes
                    .iter()
                    .map(|a| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                x.len()
            )));
        }
        let nd = self.axes.len();
        // Per axis: the cell, and the 4 local weights (of y_i, y_{i+1}, M_i, M_{i+1}) with their
        // first and second derivatives.
        let mut cell = Vec::with_capacity(nd);
        let mut w = Vec::with_capacity(nd);
        for (a, &v) in self.axes.iter().zip(x) {
            let (i, local) = a.local(v)?;
            cell.push(i);
            w.push(local);
        }
        let dims: Vec<usize> = self.axes.iter().map(|a| a.knots.len()).collect();
        let mut out = TableValue {
            values: [0.0; 9],
            gradient: vec![[0.0; 9]; nd],
        };
        let mut hess = vec![[0.0; 9]; if second { nd * nd } else { 0 }];
        // Every choice of (node i or i+1, value or S-transformed) per axis: 4^nd terms.
        for choice in 0..(1usize << (2 * nd)) {
            let mut idx = 0;
            let mut mask = 0;
            for a in 0..nd {
                let c = (choice >> (2 * a)) & 3;
                idx = idx * dims[a] + cell[a] + (c & 1);
                mask |= (c >> 1) << a;
            }
            let term = |a: usize, order: usize| w[a][order][(choice >> (2 * a)) & 3];
            let p = &self.derived[mask][idx];
            let base: f64 = (0..nd).map(|a| term(a, 0)).product();
            for (k, v) in p.iter().enumerate() {
                out.values[k] += base * v;
            }
            for d in 0..nd {
                let g: f64 = (0..nd).map(|a| term(a, (a == d) as usize)).product();
                for (k, v) in p.iter().enumerate() {
                    out.gradient[d][k] += g * v;
                }
                if second {
                    for e in 0..nd {
                        let h: f64 = (0..nd)
                            .map(|a| term(a, (a == d) as usize + (a == e) as usize))
                            .product();
                        for (k, v) in p.iter().enumerate() {
                            hess[d * nd + e][k] += h * v;
                        }
                    }
                }
            }
        }
        Ok((out, hess))
    }

    /// The table as JSON: version, axes (name, values in degrees), columns, values, reference,
    /// source.
    pub fn to_json(&self) -> Result<String> {
        let doc = serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "kind": "fmfray aerodynamic table (tensor not-a-knot cubic splines)",
            "axes": self.axes.iter().map(|a| serde_json::json!({
                "name": a.name,
                "values": a.knots_deg,
            })).collect::<Vec<_>>(),
            "columns": COLUMNS,
            "values": self.values,
            "aref_m2": self.aref_m2,
            "lref_m": self.lref_m,
            "source": self.source,
        });
        Ok(serde_json::to_string_pretty(&doc).map_err(|e| Error::Output(e.to_string()))? + "\n")
    }

    /// Reads a table written by [`AeroTable::to_json`] (`what` names the text in errors).
    pub fn from_json(text: &str, what: &str) -> Result<Self> {
        let bad = |why: String| {
            Error::Input(format!(
                "{what}: {why} (expected a table from `fmfray table`)"
            ))
        };
        let doc: serde_json::Value =
            serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
        if doc["columns"] != serde_json::json!(COLUMNS) {
            return Err(bad(format!("columns must be {COLUMNS:?}")));
        }
        let axes = doc["axes"]
            .as_array()
            .ok_or_else(|| bad("no axes".into()))?
            .iter()
            .map(|a| {
                let name = a["name"]
                    .as_str()
                    .ok_or_else(|| bad("an axis without a name".into()))?;
                let v: Vec<f64> = serde_json::from_value(a["values"].clone())
                    .map_err(|e| bad(format!("axis {name}: {e}")))?;
                Axis::new(name, &v)
            })
            .collect::<Result<Vec<_>>>()?;
        let values: Vec<[f64; 9]> = serde_json::from_value(doc["values"].clone())
            .map_err(|e| bad(format!("values: {e}")))?;
        let total: usize = axes.iter().map(|a| a.knots.len()).product();
        if values.len() != total || values.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad(format!(
                "{} finite values for a grid of {total}",
                values.len()
            )));
        }
        let num = |k: &str| {
            doc[k]
                .as_f64()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| bad(format!("{k} must be a number > 0")))
        };
        Ok(Self {
            axes,
            values,
            aref_m2: num("aref_m2")?,
            lref_m: num("lref_m")?,
            source: doc["source"].as_str().unwrap_or_default().to_string(),
            derived: Vec::new(),
        }
        .with_derived())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table_of(f: &dyn Fn(f64, f64) -> f64, a_deg: &[f64], b_deg: &[f64]) -> AeroTable {
        let mut rows = Vec::new();
        for &b in b_deg {
            for &a in a_deg {
                let v = f(a.to_radians(), b.to_radians());
                rows.push((vec![a, b], [v, 2.0 * v, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -v]));
            }
        }
        AeroTable::from_rows(&["alpha_deg", "beta_deg"], &rows, (1.0, 1.0), "test").unwrap()
    }

    /// Not-a-knot splines reproduce cubics: a tensor polynomial of degree ≤ 3 in each variable
    /// and its derivatives are exact (to rounding) anywhere in the grid, uneven spacing included.
    #[test]
    fn exact_on_polynomials_of_degree_three() {
        let f = |a: f64, b: f64| {
            1.0 + a - 2.0 * a * a * b + a.powi(3) + 0.5 * b.powi(3) - a.powi(3) * b.powi(2)
        };
        let fa = |a: f64, b: f64| 1.0 - 4.0 * a * b + 3.0 * a * a - 3.0 * a * a * b * b;
        let fb = |a: f64, b: f64| -2.0 * a * a + 1.5 * b * b - 2.0 * a.powi(3) * b;
        let alphas = [-40.0, -30.0, -25.0, -10.0, 0.0, 3.0, 15.0, 30.0, 45.0];
        let betas = [-20.0, -5.0, 0.0, 10.0, 12.0, 30.0];
        let t = table_of(&f, &alphas, &betas);
        for (a, b) in [
            (-40.0, -20.0),
            (-33.3, 7.0),
            (0.0, 0.0),
            (12.3, 29.9),
            (45.0, 30.0),
            (2.0, -13.0),
        ] {
            let (ar, br) = (f64::to_radians(a), f64::to_radians(b));
            let v = t.eval(&[ar, br]).unwrap();
            assert!((v.values[0] - f(ar, br)).abs() < 1e-12, "({a}, {b})");
            assert!((v.values[1] - 2.0 * f(ar, br)).abs() < 1e-12);
            assert!(
                (v.gradient[0][0] - fa(ar, br)).abs() < 1e-11,
                "∂α at ({a}, {b})"
            );
            assert!(
                (v.gradient[1][0] - fb(ar, br)).abs() < 1e-11,
                "∂β at ({a}, {b})"
            );
            assert!((v.gradient[0][8] + fa(ar, br)).abs() < 1e-11);
        }
        // Three knots: the parabola; two: the line.
        let t = table_of(&|a, b| 3.0 * a * a - b, &[0.0, 10.0, 30.0], &[0.0, 5.0]);
        let v = t.eval(&[20f64.to_radians(), 2f64.to_radians()]).unwrap();
        let (a, b) = (20f64.to_radians(), 2f64.to_radians());
        assert!((v.values[0] - (3.0 * a * a - b)).abs() < 1e-13);
        assert!((v.gradient[0][0] - 6.0 * a).abs() < 1e-12);
    }

    /// On a smooth non-polynomial, the derivatives equal central differences of the
    /// interpolant to 1e-7, and the interpolant is C² across knots (second differences agree
    /// on both sides of a knot).
    #[test]
    fn derivatives_match_finite_differences() {
        let f = |a: f64, b: f64| (2.0 * a).sin() * b.cos() + 0.3 * (a * b).exp();
        let alphas: Vec<f64> = (0..=24).map(|k| -60.0 + 5.0 * k as f64).collect();
        let betas: Vec<f64> = (0..=8).map(|k| -40.0 + 10.0 * k as f64).collect();
        let t = table_of(&f, &alphas, &betas);
        let h = 1e-6;
        for (a, b) in [(-47.0f64, 13.0f64), (3.3, -27.0), (25.0, 0.0), (50.0, 35.0)] {
            let x = [a.to_radians(), b.to_radians()];
            let v = t.eval(&x).unwrap();
            for k in 0..2 {
                let (mut p, mut m) = (x, x);
                p[k] += h;
                m[k] -= h;
                let fd =
                    (t.eval(&p).unwrap().values[0] - t.eval(&m).unwrap().values[0]) / (2.0 * h);
                assert!(
                    (v.gradient[k][0] - fd).abs() < 1e-7,
                    "axis {k} at ({a}, {b})"
                );
            }
            assert!(
                (v.values[0] - f(x[0], x[1])).abs() < 2e-4,
                "interpolation error at ({a}, {b})"
            );
        }
        // C² at the knots α = 0° and 25°: the analytic first derivative's one-sided slopes meet
        // (they differ by the third derivative times the step, ~1e-6 here; a C¹ scheme jumps
        // by O(1)).
        let slope = |a: f64| t.eval(&[a, 0.1]).unwrap().gradient[0][0];
        for k0 in [0.0, 25f64.to_radians()] {
            let e = 1e-7;
            let left = (slope(k0) - slope(k0 - e)) / e;
            let right = (slope(k0 + e) - slope(k0)) / e;
            assert!((left - right).abs() < 1e-4, "{left} vs {right}");
        }
    }

    /// The second derivatives: exact on a tensor cubic (∂²/∂α², ∂²/∂α∂β, ∂²/∂β²) and equal to
    /// central differences of the analytic gradient on a smooth function.
    #[test]
    fn second_derivatives() {
        let f = |a: f64, b: f64| 1.0 + a.powi(3) * b - 2.0 * a * b.powi(2) + b.powi(3);
        let t = table_of(
            &f,
            &[-30.0, -10.0, 0.0, 5.0, 20.0, 40.0],
            &[-20.0, 0.0, 7.0, 25.0],
        );
        let (a, b) = (12f64.to_radians(), (-4f64).to_radians());
        let (v, h) = t.eval_second(&[a, b]).unwrap();
        assert_eq!(v, t.eval(&[a, b]).unwrap());
        let want = [
            6.0 * a * b,
            3.0 * a * a - 4.0 * b,
            3.0 * a * a - 4.0 * b,
            -4.0 * a + 6.0 * b,
        ];
        for k in 0..4 {
            assert!(
                (h[k][0] - want[k]).abs() < 1e-10,
                "{k}: {} vs {}",
                h[k][0],
                want[k]
            );
            assert!((h[k][8] + want[k]).abs() < 1e-10);
        }
        let g = |a: f64, b: f64| (2.0 * a).sin() * b.cos() + 0.3 * (a * b).exp();
        let alphas: Vec<f64> = (0..=24).map(|k| -60.0 + 5.0 * k as f64).collect();
        let betas: Vec<f64> = (0..=8).map(|k| -40.0 + 10.0 * k as f64).collect();
        let t = table_of(&g, &alphas, &betas);
        let x = [17f64.to_radians(), 8f64.to_radians()];
        let (_, h) = t.eval_second(&x).unwrap();
        let e = 1e-6;
        for j in 0..2 {
            let (mut p, mut m) = (x, x);
            p[j] += e;
            m[j] -= e;
            let (gp, gm) = (t.eval(&p).unwrap(), t.eval(&m).unwrap());
            for i in 0..2 {
                let fd = (gp.gradient[i][0] - gm.gradient[i][0]) / (2.0 * e);
                assert!(
                    (h[i * 2 + j][0] - fd).abs() < 1e-6,
                    "({i},{j}) {} vs {fd}",
                    h[i * 2 + j][0]
                );
            }
        }
    }

    /// The local evaluation (4 terms per axis over the S-transformed tensors) equals the global
    /// weight sums `Σ c_j(α) c_k(β) c_l(δ) y_jkl` of [`Axis::weights`] on three axes, value and
    /// gradient.
    #[test]
    fn local_evaluation_equals_the_global_weights() {
        let (a_deg, b_deg, d_deg) = (
            [-30.0, -20.0, -5.0, 0.0, 12.0, 30.0],
            [-10.0, 0.0, 4.0, 20.0],
            [-90.0, -45.0, 0.0, 30.0, 90.0],
        );
        let mut rows = Vec::new();
        for &a in &a_deg {
            for &b in &b_deg {
                for &d in &d_deg {
                    let v =
                        (a * 0.07f64).sin() * (b * 0.03f64).cos() + (d * 0.02f64).sin() * a / 30.0;
                    rows.push((
                        vec![a, b, d],
                        [v, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0 * v, 0.0],
                    ));
                }
            }
        }
        let t = AeroTable::from_rows(&["alpha_deg", "beta_deg", "w_deg"], &rows, (1.0, 1.0), "t")
            .unwrap();
        let x = [7f64.to_radians(), 13f64.to_radians(), (-60f64).to_radians()];
        let v = t.eval(&x).unwrap();
        let w: Vec<_> = t
            .axes
            .iter()
            .zip(&x)
            .map(|(a, &q)| a.weights(q).unwrap())
            .collect();
        let (mut s, mut g) = (0.0, 0.0);
        for (p, val) in t.values.iter().enumerate() {
            let (i, j, k) = (p / 20, (p / 5) % 4, p % 5);
            s += w[0].0[i] * w[1].0[j] * w[2].0[k] * val[0];
            g += w[0].0[i] * w[1].0[j] * w[2].1[k] * val[0];
        }
        assert!((v.values[0] - s).abs() < 1e-12, "{} vs {s}", v.values[0]);
        assert!(
            (v.gradient[2][0] - g).abs() < 1e-11,
            "{} vs {g}",
            v.gradient[2][0]
        );
        assert!((v.values[7] - 2.0 * s).abs() < 1e-12);
    }

    /// Outside the grid, wrong query sizes, holes and repeats in the rows are errors; the JSON
    /// round trip gives the same numbers.
    #[test]
    fn errors_and_round_trip() {
        let t = table_of(&|a, b| a + b, &[0.0, 10.0, 20.0, 30.0], &[-5.0, 5.0]);
        let e = t.eval(&[31f64.to_radians(), 0.0]).unwrap_err().to_string();
        assert!(
            e.contains("alpha = 31") && e.contains("outside the table"),
            "{e}"
        );
        assert!(t.eval(&[0.0, (-6f64).to_radians()]).is_err());
        assert!(t.eval(&[0.0]).is_err());
        assert!(t.eval(&[f64::NAN, 0.0]).is_err());
        assert!(
            t.eval(&[30f64.to_radians(), 5f64.to_radians()]).is_ok(),
            "end knots are in"
        );
        let back = AeroTable::from_json(&t.to_json().unwrap(), "t.json").unwrap();
        let x = [12f64.to_radians(), 1f64.to_radians()];
        assert_eq!(back.eval(&x).unwrap(), t.eval(&x).unwrap());
        let row = |a: f64, b: f64| (vec![a, b], [0.0; 9]);
        let holes = [row(0.0, 0.0), row(10.0, 0.0), row(0.0, 5.0)];
        let e = AeroTable::from_rows(&["alpha_deg", "beta_deg"], &holes, (1.0, 1.0), "")
            .unwrap_err()
            .to_string();
        assert!(e.contains("every combination"), "{e}");
        let twice = [row(0.0, 0.0), row(0.0, 0.0), row(10.0, 0.0), row(10.0, 0.0)];
        assert!(AeroTable::from_rows(&["alpha_deg", "beta_deg"], &twice, (1.0, 1.0), "").is_err());
        assert!(AeroTable::from_json("{}", "x.json").is_err());
    }
}
