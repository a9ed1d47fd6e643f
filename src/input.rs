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
