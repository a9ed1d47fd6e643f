//! Reading input files other than meshes (case files, database CSVs): the path must be a regular
//! file of a plausible size, checked before any of it is read (`/dev/zero` or a folder is
//! refused at once, not after gigabytes).

use crate::error::{Error, Result};
use std::path::Path;

/// Opens `path` for reading, refusing what is not a regular file; returns the file and its size
/// \[bytes\]. `what` names the input in messages ("case file").
pub fn open_regular(path: &Path, what: &str) -> Result<(std::fs::File, u64)> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(Error::Input(format!(
            "{}: not a regular file (a folder, device or pipe): give the path of a {what}",
            path.display()
        )));
    }
    Ok((file, meta.len()))
}

/// Reads a text input of at most `max_bytes`.
pub fn read_text(path: &Path, what: &str, max_bytes: u64) -> Result<String> {
    use std::io::Read;
    let (file, len) = open_regular(path, what)?;
    if len > max_bytes {
        return Err(Error::Input(format!(
            "{}: {len} bytes, more than a {what} can be ({max_bytes} bytes at most): is it the right file?",
            path.display()
        )));
    }
    let mut text = String::with_capacity(len as usize);
    file.take(max_bytes + 1)
        .read_to_string(&mut text)
        .map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
    Ok(text)
}

/// `message` with every line cut to at most `width` characters (a parser's error that quotes a
/// long line of the input stays readable).
pub fn short_lines(message: &str, width: usize) -> String {
    message
        .lines()
        .map(|l| {
            if l.chars().count() > width {
                let cut: String = l.chars().take(width).collect();
                format!("{cut}…")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A database CSV (`sweep`, `tpmc`, `srp`) split for readers that find columns by name: the
/// header and the non-empty rows with their line numbers. Errors name `source`, the line and
/// what was expected.
pub struct DatabaseText<'a> {
    /// The text's name in messages (a path).
    pub source: &'a str,
    /// The column names.
    pub header: Vec<&'a str>,
    /// `(line number, fields)` of each data row.
    pub rows: Vec<(usize, Vec<&'a str>)>,
}

impl<'a> DatabaseText<'a> {
    /// Splits `text`; an empty text is an error.
    pub fn parse(text: &'a str, source: &'a str) -> Result<Self> {
        let mut lines = text.lines();
        let header: Vec<&str> = match lines.next() {
            Some(h) => h.split(',').map(str::trim).collect(),
            None => Vec::new(),
        };
        let d = Self {
            source,
            header,
            rows: lines
                .enumerate()
                .filter(|(_, l)| !l.trim().is_empty())
                .map(|(k, l)| (k + 2, l.split(',').collect()))
                .collect(),
        };
        if d.header.iter().all(|h| h.is_empty()) {
            return Err(d.error(1, "empty file"));
        }
        Ok(d)
    }

    /// An error at `line`.
    pub fn error(&self, line: usize, what: impl std::fmt::Display) -> Error {
        Error::Input(format!(
            "{}:{line}: {what} (expected a database CSV from `fmfray sweep`, `tpmc` or `srp`)",
            self.source
        ))
    }

    /// The index of column `name`, if the header has it.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| *h == name)
    }

    /// The index of column `name`, or an error naming it.
    pub fn column(&self, name: &str) -> Result<usize> {
        self.find(name)
            .ok_or_else(|| self.error(1, format!("no column '{name}'")))
    }

    /// Every column by name, each as numbers (finite, or an error naming the line).
    pub fn columns(&self) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
        let mut columns = vec![Vec::with_capacity(self.rows.len()); self.header.len()];
        for r in 0..self.rows.len() {
            for (i, c) in columns.iter_mut().enumerate() {
                c.push(self.number(r, i)?);
            }
        }
        Ok((self.header.iter().map(|h| h.to_string()).collect(), columns))
    }

    /// Field `i` of row `r` as a finite number, or an error naming the line.
    pub fn number(&self, r: usize, i: usize) -> Result<f64> {
        let (line, f) = &self.rows[r];
        let s = f
            .get(i)
            .ok_or_else(|| self.error(*line, format!("only {} fields", f.len())))?;
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.error(*line, format!("'{s}' is not a finite number")))
    }
}
