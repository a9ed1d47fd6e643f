//! Writers for the coefficient database: CSV and JSON, written whole or not at all.

pub mod vtk;

use crate::database::Row;
use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// The CSV header, one row per attitude (scripts rely on it: keep it stable).
pub const CSV_HEADER: &str =
    "alpha_deg,beta_deg,cd,cs,cl,cx,cy,cz,cmx,cmy,cmz,aref_m2,lref_m,aproj_m2";

/// Extra CSV columns when the dynamic pressure is known (an atmosphere was given): forces in the
/// wind frame \[N\] and body-axis moments about the reference point \[N·m\].
pub const CSV_DIMENSIONAL: &str = "fd_n,fs_n,fl_n,mx_nm,my_nm,mz_nm";

/// Dimensional loads of each row: `[F_D, F_S, F_L, M_x, M_y, M_z] = q A_ref \[C_D, C_S, C_L\] ∪
/// q A_ref L_ref \[C_l, C_m, C_n\]` \[N, N·m\].
pub fn dimensional(rows: &[Row], aref: f64, lref: f64, q: f64) -> Vec<[f64; 6]> {
    rows.iter()
        .map(|r| {
            let c = &r.coefficients;
            let (f, m) = (q * aref, q * aref * lref);
            [
                f * c.cd,
                f * c.cs,
                f * c.cl,
                m * c.cmx,
                m * c.cmy,
                m * c.cmz,
            ]
        })
        .collect()
}

/// Formats the database as CSV; with `q` \[Pa\] the dimensional columns follow. Numbers use Rust's
/// shortest round-trip form, so no digit is lost.
pub fn to_csv(rows: &[Row], aref: f64, lref: f64, q: Option<f64>) -> String {
    to_csv_with(rows, aref, lref, q, &[], &[])
}

/// [`to_csv`] with `extra_header` columns appended, `extra[i]` holding row `i`'s values (TPMC's
/// statistical errors and counts).
pub fn to_csv_with(
    rows: &[Row],
    aref: f64,
    lref: f64,
    q: Option<f64>,
    extra_header: &[&str],
    extra: &[Vec<f64>],
) -> String {
    let mut s = String::with_capacity(64 + rows.len() * 200);
    s.push_str(CSV_HEADER);
    if q.is_some() {
        s.push(',');
        s.push_str(CSV_DIMENSIONAL);
    }
    for h in extra_header {
        s.push(',');
        s.push_str(h);
    }
    s.push('\n');
    let dims = q.map(|q| dimensional(rows, aref, lref, q));
    for (i, r) in rows.iter().enumerate() {
        let c = &r.coefficients;
        let v = [
            r.alpha_deg,
            r.beta_deg,
            c.cd,
            c.cs,
            c.cl,
            c.cx,
            c.cy,
            c.cz,
            c.cmx,
            c.cmy,
            c.cmz,
            aref,
            lref,
            c.aproj_m2,
        ];
        let mut line: Vec<String> = v.iter().map(|&x| format_number(x)).collect();
        if let Some(d) = &dims {
            line.extend(d[i].iter().map(|&x| format_number(x)));
        }
        if let Some(e) = extra.get(i) {
            line.extend(e.iter().map(|&x| format_number(x)));
        }
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// Shortest round-trip text of `x`: plain for 1e-4 ≤ |x| < 1e15, scientific otherwise;
/// `-0` prints as `0`.
pub fn format_number(x: f64) -> String {
    let x = x + 0.0;
    if x == 0.0 || (1e-4..1e15).contains(&x.abs()) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Writes `contents` to `path` atomically: into a temporary file beside it, then renamed over
/// it, so a failure leaves no partial file.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::Output(format!("{}: not a file name", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Four significant digits for labels (colour bars, tables): `0.0123`, `-1.235`, `1.2e-5`.
pub fn format_short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return if x.is_finite() {
            "0".into()
        } else {
            x.to_string()
        };
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}
