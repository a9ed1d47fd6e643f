//! Mesh file parsers: Wavefront OBJ and STL (binary and ASCII), read in chunks so that memory
//! follows the mesh, not the file, with every error naming its line.
//!
//! **OBJ.** The file is read 16 MiB at a time, each chunk cut at a line break; a chunk is split
//! at line breaks into pieces parsed in parallel (rayon) and merged in file order, so the first
//! error in the file is the one reported, with its line. Supported: `v x y z [w | r g b]`
//! (positions divided by `w`), `f` with `v`, `v/vt`, `v//vn`, `v/vt/vn` tokens and negative
//! (relative) indices, polygons fanned from their first vertex `(v0, vi, vi+1)`, `usemtl`
//! groups as materials. `vt`/`vn` data, `o`/`g`/`s`/`mtllib` and unknown statements are ignored
//! (GSI parameters come from the command line); `l` line elements have no area and are skipped
//! with a warning. Line breaks may be LF, CRLF or CR alone. These are the semantics of `tobj`
//! with `triangulate` that earlier versions used, minus its checks of texture/normal indices.
//!
//! **STL.** A file whose size is exactly `84 + 50·count` is binary (even when its header starts
//! with `solid`, as some CAD exporters write); otherwise one that starts with `solid` is ASCII
//! (`facet normal … / outer loop / vertex ×3 / endloop / endfacet`, several solids allowed);
//! anything else is a binary file whose size does not match its count, refused with both
//! numbers. Coordinates are `f32`, widened exactly to `f64`.

use super::weld::Welder;
use crate::error::{Error, Result};
use glam::DVec3;
use rayon::prelude::*;
use std::io::Read;
use std::path::Path;
use std::time::{Duration, Instant};

/// Bytes read per chunk.
const CHUNK: usize = 16 << 20;

/// An OBJ file as read: positions in file order, triangles as indices into them (fanned, in file
/// order), and per triangle its material (0 = before any `usemtl`, then `usemtl` names in order
/// of first appearance, 1-based) and source line.
pub(crate) struct ObjData {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    pub material: Vec<u32>,
    pub material_names: Vec<String>,
    pub lines: Vec<u32>,
    pub warnings: Vec<String>,
}

/// Time spent in `read` calls and in parsing.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ReadTiming {
    pub read: Duration,
    pub parse: Duration,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Opens a mesh file, refusing what is not a regular file before reading any of it.
pub(crate) fn open(path: &Path) -> Result<(std::fs::File, u64)> {
    crate::input::open_regular(path, "mesh (.obj or .stl)").map_err(|e| match e {
        Error::Input(m) => Error::mesh(
            path,
            m.split_once(": ").map_or(m.clone(), |x| x.1.to_string()),
        ),
        e => e,
    })
}

/// Fills `buf` from `file` (until full or end of file), counting the time into `t`.
fn fill(file: &mut std::fs::File, buf: &mut [u8], t: &mut Duration, path: &Path) -> Result<usize> {
    let start = Instant::now();
    let mut n = 0;
    while n < buf.len() {
        match file.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(io_err(path)(e)),
        }
    }
    *t += start.elapsed();
    Ok(n)
}

/// The lines of `text`: a line ends at LF, CRLF or a lone CR.
fn lines(text: &str) -> impl Iterator<Item = &str> {
    let b = text.as_bytes();
    let mut pos = 0;
    std::iter::from_fn(move || {
        if pos >= b.len() {
            return None;
        }
        let end = memchr::memchr2(b'\n', b'\r', &b[pos..]).map_or(b.len(), |e| pos + e);
        let line = &text[pos..end];
        pos = match b.get(end) {
            Some(b'\r') if b.get(end + 1) == Some(&b'\n') => end + 2,
            Some(_) => end + 1,
            None => end,
        };
        Some(line)
    })
}

/// The position just after the line break that ends the line containing `at` (LF, CRLF or a
/// lone CR), or `None` when the text ends first or a CR is the last byte (it may be half of a
/// CRLF).
fn after_break(b: &[u8], at: usize) -> Option<usize> {
    let e = at + memchr::memchr2(b'\n', b'\r', b.get(at..)?)?;
    match (b[e], b.get(e + 1)) {
        (b'\n', _) => Some(e + 1),
        (_, Some(b'\n')) => Some(e + 2),
        (_, Some(_)) => Some(e + 1),
        (_, None) => None,
    }
}

/// Where to cut a buffer so that it ends at a line break: after its last LF, or else after its
/// last CR that is not the final byte.
fn last_break(b: &[u8]) -> Option<usize> {
    if let Some(i) = memchr::memrchr(b'\n', b) {
        return Some(i + 1);
    }
    let i = memchr::memrchr(b'\r', b)?;
    if i + 1 < b.len() {
        Some(i + 1)
    } else {
        memchr::memrchr(b'\r', &b[..i]).map(|j| j + 1)
    }
}

/// Streams a text file in chunks of whole lines: `f` gets each chunk (UTF-8 checked; `kind`
/// names the format in the message) and whether it is the last. `prefix` holds bytes already
/// read from the start of the file.
#[allow(clippy::too_many_arguments)]
fn text_chunks(
    path: &Path,
    file: &mut std::fs::File,
    len: u64,
    prefix: &[u8],
    kind: &str,
    chunk: usize,
    timing: &mut ReadTiming,
    mut f: impl FnMut(&str, bool) -> Result<()>,
) -> Result<()> {
    let mut buf = vec![0u8; chunk.min(len as usize + 1).max(prefix.len() + 1)];
    buf[..prefix.len()].copy_from_slice(prefix);
    let mut held = prefix.len();
    let mut offset = 0u64;
    loop {
        let n = fill(file, &mut buf[held..], &mut timing.read, path)?;
        let total = held + n;
        let eof = total < buf.len();
        let cut = if eof {
            total
        } else {
            match last_break(&buf[..total]) {
                Some(c) => c,
                None => {
                    // One line longer than the buffer: grow it.
                    held = total;
                    buf.resize(buf.len() * 2, 0);
                    continue;
                }
            }
        };
        let start = Instant::now();
        let text = std::str::from_utf8(&buf[..cut]).map_err(|e| {
            Error::mesh(
                path,
                format!(
                    "not a text {kind} file (invalid UTF-8 at byte {})",
                    offset + e.valid_up_to() as u64
                ),
            )
        })?;
        f(text, eof)?;
        timing.parse += start.elapsed();
        if eof {
            return Ok(());
        }
        buf.copy_within(cut..total, 0);
        held = total - cut;
        offset += cut as u64;
    }
}

/// One vertex index of a face, as written.
#[derive(Clone, Copy)]
enum Index {
    /// 0-based absolute index.
    Abs(u32),
    /// Negative index `k` (counts back from the vertices read so far).
    Rel(i64),
}

/// An error found in a piece.
enum PieceError {
    Message(String),
    /// A non-finite coordinate `.1` of the piece's `.0`-th vertex.
    NonFinite(usize, String),
}

/// A relative index: triangle and corner in the piece, vertices the piece had read before the
/// face, the index `k < 0`, and the face's line in the piece.
struct Relative {
    triangle: u32,
    corner: u8,
    before: i64,
    k: i64,
    line: u32,
}

/// What a piece of OBJ text holds, with lines counted from the piece's start.
#[derive(Default)]
struct Piece {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    relative: Vec<Relative>,
    /// Per triangle: `u32::MAX` for the material in force at the piece's start, else an index
    /// into `usemtl`.
    material: Vec<u32>,
    usemtl: Vec<String>,
    lines: Vec<u32>,
    line_count: u32,
    /// `l` elements: count and first line.
    line_elements: (usize, u32),
    error: Option<(u32, PieceError)>,
}

fn is_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\x0b' | '\x0c')
}

/// The whitespace-separated tokens of a line.
fn tokens(line: &str) -> impl Iterator<Item = &str> {
    line.split(is_space).filter(|t| !t.is_empty())
}

/// Parses a decimal integer with an optional sign; magnitudes beyond 18 digits saturate.
fn parse_int(t: &[u8]) -> Option<i64> {
    let (neg, digits) = match t.first()? {
        b'-' => (true, &t[1..]),
        b'+' => (false, &t[1..]),
        _ => (false, t),
    };
    if digits.is_empty() || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    if digits.len() > 18 {
        return Some(if neg { i64::MIN } else { i64::MAX });
    }
    let v = digits
        .iter()
        .fold(0i64, |v, &d| v * 10 + i64::from(d - b'0'));
    Some(if neg { -v } else { v })
}

/// Parses a face token `v`, `v/vt`, `v//vn` or `v/vt/vn` into its position index.
fn face_index(tok: &str) -> Option<i64> {
    let mut parts = tok.as_bytes().split(|&c| c == b'/');
    let v = parse_int(parts.next()?)?;
    let mut n = 1;
    for p in parts {
        n += 1;
        if n > 3 || (!p.is_empty() && parse_int(p).is_none()) {
            return None;
        }
    }
    Some(v)
}

impl Piece {
    fn parse(text: &str) -> Piece {
        let mut piece = Piece::default();
        let mut face: Vec<Index> = Vec::new();
        for line in lines(text) {
            piece.line_count += 1;
            let ln = piece.line_count;
            if let Err(e) = piece.line(line, ln, &mut face) {
                piece.error = Some((ln, e));
                break;
            }
        }
        piece
    }

    fn line(
        &mut self,
        raw: &str,
        ln: u32,
        face: &mut Vec<Index>,
    ) -> std::result::Result<(), PieceError> {
        let line = raw.trim_matches(is_space);
        let mut w = tokens(line);
        let msg = |s: String| Err(PieceError::Message(s));
        match w.next() {
            Some("v") => {
                let mut p = [0.0f64; 3];
                for c in &mut p {
                    let Some(x) = w.next() else {
                        return msg(format!("vertex needs 3 coordinates: '{line}'"));
                    };
                    match x.parse::<f64>() {
                        Ok(v) if v.is_finite() => *c = v,
                        Ok(_) => return Err(PieceError::NonFinite(self.positions.len(), x.into())),
                        Err(_) => return msg(format!("'{x}' is not a number")),
                    }
                }
                let (extra, rest) = (w.next(), w.count());
                match (extra, rest) {
                    (None, _) | (Some(_), 2) => {}
                    (Some(x), 0) => match x.parse::<f64>() {
                        Ok(wt) if wt != 0.0 && wt.is_finite() => p = p.map(|c| c / wt),
                        Ok(wt) => {
                            return msg(format!(
                                "vertex weight w = {wt} in '{line}': it must be finite and non-zero"
                            ))
                        }
                        Err(_) => return msg(format!("'{x}' is not a number")),
                    },
                    _ => {
                        return msg(format!(
                            "a vertex is 'v x y z', 'v x y z w' or 'v x y z r g b': '{line}'"
                        ))
                    }
                }
                self.positions.push(DVec3::from_array(p));
            }
            Some("f") => {
                face.clear();
                for tok in w {
                    let Some(k) = face_index(tok) else {
                        return msg(format!("'{tok}' is not a vertex index"));
                    };
                    face.push(match k {
                        0 => return msg("vertex index 0 (OBJ indices start at 1)".into()),
                        k if k < 0 => Index::Rel(k),
                        k if k > i64::from(u32::MAX) => {
                            return msg(format!(
                                "vertex index {tok} is out of range: an OBJ file holds at most {} vertices",
                                u32::MAX
                            ))
                        }
                        k => Index::Abs((k - 1) as u32),
                    });
                }
                if face.len() < 3 {
                    return msg(format!("a face needs at least 3 vertices: '{line}'"));
                }
                let before = self.positions.len() as i64;
                let material = self
                    .usemtl
                    .len()
                    .checked_sub(1)
                    .map_or(u32::MAX, |m| m as u32);
                for i in 1..face.len() - 1 {
                    let triangle = self.triangles.len() as u32;
                    let mut tri = [0u32; 3];
                    for (corner, idx) in [face[0], face[i], face[i + 1]].into_iter().enumerate() {
                        match idx {
                            Index::Abs(a) => tri[corner] = a,
                            Index::Rel(k) => self.relative.push(Relative {
                                triangle,
                                corner: corner as u8,
                                before,
                                k,
                                line: ln,
                            }),
                        }
                    }
                    self.triangles.push(tri);
                    self.lines.push(ln);
                    self.material.push(material);
                }
            }
            Some("usemtl") => {
                let name = line["usemtl".len()..].trim_matches(is_space);
                if name.is_empty() {
                    return msg("usemtl needs a material name".into());
                }
                self.usemtl.push(name.to_string());
            }
            Some("l") => {
                if self.line_elements.0 == 0 {
                    self.line_elements.1 = ln;
                }
                self.line_elements.0 += 1;
            }
            _ => {}
        }
        Ok(())
    }
}

/// Splits `text` (whole lines) into about `n` pieces at line breaks.
fn split_lines(text: &str, n: usize) -> Vec<&str> {
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(n);
    let mut start = 0;
    for i in 1..n {
        let target = (b.len() * i / n).max(start);
        match after_break(b, target) {
            Some(cut) if cut < b.len() => {
                out.push(&text[start..cut]);
                start = cut;
            }
            _ => break,
        }
    }
    out.push(&text[start..]);
    out
}

/// The merge of pieces, in file order.
struct ObjMerge {
    data: ObjData,
    /// Lines before the next piece.
    line_base: u32,
    /// Material in force (0 = default).
    current: u32,
    /// `l` elements: count and first line.
    line_elements: (usize, u32),
    /// Material id (1-based) of each `usemtl` name seen (a file may hold thousands of groups).
    material_ids: std::collections::HashMap<String, u32>,
}

impl ObjMerge {
    /// Appends a piece; its relative indices are resolved (and checked) before its own error
    /// is reported, so the first error in file order wins.
    fn push(&mut self, path: &Path, piece: Piece) -> Result<()> {
        let err = |line: u32, msg: String| Error::mesh(path, format!("line {line}: {msg}"));
        let base_v = self.data.positions.len() as i64;
        if let Some(r) = piece.relative.iter().find(|r| base_v + r.before + r.k < 0) {
            return Err(err(
                self.line_base + r.line,
                format!(
                    "relative vertex index {} points before the first vertex",
                    r.k
                ),
            ));
        }
        if let Some((ln, e)) = piece.error {
            return Err(err(
                self.line_base + ln,
                match e {
                    PieceError::Message(m) => m,
                    PieceError::NonFinite(k, x) => format!(
                        "vertex {} has a non-finite coordinate '{x}'; fix the file",
                        base_v as usize + k
                    ),
                },
            ));
        }
        let d = &mut self.data;
        let base_t = d.triangles.len();
        d.positions.extend_from_slice(&piece.positions);
        d.triangles.extend_from_slice(&piece.triangles);
        for r in &piece.relative {
            d.triangles[base_t + r.triangle as usize][r.corner as usize] =
                (base_v + r.before + r.k) as u32;
        }
        let line_base = self.line_base;
        d.lines.extend(piece.lines.iter().map(|l| line_base + l));
        let ids: Vec<u32> = piece
            .usemtl
            .iter()
            .map(|name| {
                *self.material_ids.entry(name.clone()).or_insert_with(|| {
                    d.material_names.push(name.clone());
                    d.material_names.len() as u32
                })
            })
            .collect();
        let current = self.current;
        d.material.extend(piece.material.iter().map(|&m| {
            if m == u32::MAX {
                current
            } else {
                ids[m as usize]
            }
        }));
        if let Some(&last) = ids.last() {
            self.current = last;
        }
        if piece.line_elements.0 > 0 {
            if self.line_elements.0 == 0 {
                self.line_elements.1 = line_base + piece.line_elements.1;
            }
            self.line_elements.0 += piece.line_elements.0;
        }
        self.line_base += piece.line_count;
        Ok(())
    }
}

/// Reads an OBJ file in chunks, parsing each in parallel pieces.
pub(crate) fn read_obj(path: &Path, timing: &mut ReadTiming) -> Result<ObjData> {
    read_obj_chunked(path, CHUNK, timing)
}

/// [`read_obj`] with a given chunk size (tests use small ones to put chunk and piece
/// boundaries everywhere).
fn read_obj_chunked(path: &Path, chunk: usize, timing: &mut ReadTiming) -> Result<ObjData> {
    let (mut file, len) = open(path)?;
    let mut merge = ObjMerge {
        data: ObjData {
            positions: Vec::new(),
            triangles: Vec::new(),
            material: Vec::new(),
            material_names: Vec::new(),
            lines: Vec::new(),
            warnings: Vec::new(),
        },
        line_base: 0,
        current: 0,
        line_elements: (0, 0),
        material_ids: Default::default(),
    };
    let pieces_per_chunk = 4 * rayon::current_num_threads();
    let mut first = true;
    text_chunks(
        path,
        &mut file,
        len,
        &[],
        "OBJ",
        chunk,
        timing,
        |text, last| {
            let pieces: Vec<Piece> = split_lines(text, pieces_per_chunk)
                .into_par_iter()
                .map(Piece::parse)
                .collect();
            if first && !last {
                // Size the arrays from the first chunk's density, so that they rarely grow.
                let f = len as f64 / text.len() as f64 * 1.02;
                let nv: usize = pieces.iter().map(|p| p.positions.len()).sum();
                let nt: usize = pieces.iter().map(|p| p.triangles.len()).sum();
                let (nv, nt) = ((nv as f64 * f) as usize, (nt as f64 * f) as usize);
                let d = &mut merge.data;
                d.positions.reserve(nv);
                d.triangles.reserve(nt);
                d.material.reserve(nt);
                d.lines.reserve(nt);
            }
            first = false;
            pieces.into_iter().try_for_each(|p| merge.push(path, p))
        },
    )?;
    let start = Instant::now();
    let d = &mut merge.data;
    let nv = d.positions.len();
    if let Some(t) = d
        .triangles
        .iter()
        .position(|t| t.iter().any(|&k| k as usize >= nv))
    {
        let k = d.triangles[t]
            .iter()
            .find(|&&k| k as usize >= nv)
            .map_or(0, |&k| u64::from(k) + 1);
        return Err(Error::mesh(
            path,
            format!(
                "line {}: vertex index {k} is out of range: the file has {nv} vertices",
                d.lines[t]
            ),
        ));
    }
    let (n, first_line) = merge.line_elements;
    if n > 0 {
        d.warnings.push(format!(
            "skipped {n} line element(s) ('l', first: line {first_line}): lines have no area"
        ));
    }
    timing.parse += start.elapsed();
    Ok(merge.data)
}

/// An STL file as read and welded: the vertices as the raw bits of their `f32` coordinates (in
/// order of first appearance) and the triangles as vertex numbers.
pub(crate) struct StlData {
    pub vertices: Vec<[u32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// Source line of each triangle's `facet` (ASCII only).
    pub lines: Option<Vec<u32>>,
}

/// The binary STL size rule: `None` when the size is exactly `84 + 50·count`, else the message
/// that gives both numbers.
fn binary_size_error(len: u64, head: &[u8]) -> Option<String> {
    if len < 84 || head.len() < 84 {
        return Some(format!(
            "truncated: {len} bytes, shorter than a binary STL's 84-byte header and count"
        ));
    }
    let count = u64::from(u32::from_le_bytes([head[80], head[81], head[82], head[83]]));
    let expected = 84 + 50 * count;
    if len == expected {
        return None;
    }
    let held = (len - 84) / 50;
    Some(if len < expected {
        format!(
            "truncated: header says {count} triangles, file holds {held} (expected {expected} bytes, found {len}); re-export or re-download the file"
        )
    } else {
        format!(
            "the header says {count} triangles but the file holds {held}{} ({len} bytes for {expected}); the file is corrupt: re-export it",
            if (len - 84).is_multiple_of(50) { "" } else { " and a partial one" }
        )
    })
}

/// Reads a binary or ASCII STL file (see the module documentation for the rule).
pub(crate) fn read_stl(path: &Path, timing: &mut ReadTiming) -> Result<StlData> {
    let (mut file, len) = open(path)?;
    let mut head = vec![0u8; 84.min(len as usize)];
    let n = fill(&mut file, &mut head, &mut timing.read, path)?;
    head.truncate(n);
    let solid = head.trim_ascii_start().starts_with(b"solid");
    match binary_size_error(len, &head) {
        None => read_binary_stl(path, &mut file, &head, timing),
        // Text after `solid` (a binary header has NULs or other bytes that are not text).
        Some(msg) if solid && head.contains(&0) => Err(Error::mesh(path, msg)),
        Some(_) if solid => {
            let mut ascii = AsciiStl::new(len);
            text_chunks(
                path,
                &mut file,
                len,
                &head,
                "STL",
                CHUNK,
                timing,
                |text, _| lines(text).try_for_each(|l| ascii.line(path, l)),
            )?;
            ascii.finish(path)
        }
        Some(msg) => Err(Error::mesh(path, msg)),
    }
}

fn read_binary_stl(
    path: &Path,
    file: &mut std::fs::File,
    head: &[u8],
    timing: &mut ReadTiming,
) -> Result<StlData> {
    let count = u32::from_le_bytes([head[80], head[81], head[82], head[83]]) as usize;
    if count >= 1 << 30 {
        return Err(Error::mesh(
            path,
            format!("{count} triangles: at most 2^30 − 1 are supported"),
        ));
    }
    // A closed triangle mesh has about half as many vertices as triangles.
    let mut weld = Welder::new(count / 2);
    let mut triangles = Vec::with_capacity(count);
    let per_chunk = CHUNK / 50;
    let mut buf = vec![0u8; 50 * per_chunk.min(count.max(1))];
    let mut left = count;
    let (mut keys, mut ids) = (Vec::new(), Vec::new());
    while left > 0 {
        let tris = left.min(per_chunk);
        let bytes = &mut buf[..50 * tris];
        if fill(file, bytes, &mut timing.read, path)? < bytes.len() {
            return Err(Error::mesh(
                path,
                "the file shrank while it was read: read it again when it is complete",
            ));
        }
        let start = Instant::now();
        keys.clear();
        keys.par_extend(bytes.par_chunks_exact(50).flat_map_iter(|rec| {
            let word = |k: usize| u32::from_le_bytes([rec[k], rec[k + 1], rec[k + 2], rec[k + 3]]);
            [12, 24, 36].map(|o| [word(o), word(o + 4), word(o + 8)])
        }));
        ids.clear();
        weld.extend_ids(&keys, &mut ids);
        triangles.extend(ids.chunks_exact(3).map(|t| [t[0], t[1], t[2]]));
        timing.parse += start.elapsed();
        left -= tris;
    }
    Ok(StlData {
        vertices: weld.keys,
        triangles,
        lines: None,
    })
}

/// What the ASCII STL reader expects next.
#[derive(Clone, Copy, PartialEq)]
enum Want {
    Solid,
    FacetOrEnd,
    OuterLoop,
    Vertex(u8),
    EndLoop,
    EndFacet,
    SolidOrEof,
}

/// ASCII STL as a line-by-line state machine (so that it can stream).
struct AsciiStl {
    want: Want,
    line: u32,
    weld: Welder<[u32; 3]>,
    corner: [u32; 3],
    triangles: Vec<[u32; 3]>,
    lines: Vec<u32>,
}

impl AsciiStl {
    fn new(len: u64) -> Self {
        // About 250 bytes per facet in a typical export.
        let facets = (len / 250) as usize;
        Self {
            want: Want::Solid,
            line: 0,
            weld: Welder::new(facets / 2),
            corner: [0; 3],
            triangles: Vec::with_capacity(facets),
            lines: Vec::with_capacity(facets),
        }
    }

    fn line(&mut self, path: &Path, raw: &str) -> Result<()> {
        self.line += 1;
        let ln = self.line;
        let w: Vec<&str> = tokens(raw).collect();
        if w.is_empty() {
            return Ok(());
        }
        let err = |msg: String| Error::mesh(path, format!("line {ln}: {msg}"));
        let number = |t: &str| -> Result<u32> {
            match t.parse::<f32>() {
                Ok(v) if v.is_finite() => Ok(v.to_bits()),
                Ok(_) => Err(err(format!("non-finite coordinate '{t}'; fix the file"))),
                Err(_) => Err(err(format!("'{t}' is not a number"))),
            }
        };
        let found = || w.join(" ");
        self.want = match self.want {
            Want::Solid | Want::SolidOrEof if w[0] == "solid" => Want::FacetOrEnd,
            Want::Solid => return Err(err("an ASCII STL starts with 'solid'".into())),
            Want::SolidOrEof => {
                return Err(err(format!(
                    "expected 'solid' or the end of the file, found '{}'",
                    found()
                )))
            }
            Want::FacetOrEnd if w[0] == "endsolid" => Want::SolidOrEof,
            Want::FacetOrEnd if w.len() == 5 && w[0] == "facet" && w[1] == "normal" => {
                for t in &w[2..] {
                    number(t)?;
                }
                self.lines.push(ln);
                Want::OuterLoop
            }
            Want::FacetOrEnd => {
                return Err(err(format!(
                    "expected 'facet normal nx ny nz' or 'endsolid', found '{}'",
                    found()
                )))
            }
            Want::OuterLoop if w == ["outer", "loop"] => Want::Vertex(0),
            Want::Vertex(k) if w.len() == 4 && w[0] == "vertex" => {
                let key = [number(w[1])?, number(w[2])?, number(w[3])?];
                self.corner[k as usize] = self.weld.id(key);
                if k == 2 {
                    self.triangles.push(self.corner);
                    Want::EndLoop
                } else {
                    Want::Vertex(k + 1)
                }
            }
            Want::EndLoop if w == ["endloop"] => Want::EndFacet,
            Want::EndFacet if w == ["endfacet"] => Want::FacetOrEnd,
            want => {
                let expected = match want {
                    Want::OuterLoop => "outer loop",
                    Want::Vertex(_) => "vertex x y z",
                    Want::EndLoop => "endloop",
                    _ => "endfacet",
                };
                return Err(err(format!("expected '{expected}', found '{}'", found())));
            }
        };
        Ok(())
    }

    fn finish(self, path: &Path) -> Result<StlData> {
        match self.want {
            Want::SolidOrEof => Ok(StlData {
                vertices: self.weld.keys,
                triangles: self.triangles,
                lines: Some(self.lines),
            }),
            Want::Solid => Err(Error::mesh(
                path,
                "the mesh has no triangles (empty file, or no faces)",
            )),
            _ => Err(Error::mesh(
                path,
                format!(
                    "line {}: the file ends inside a solid (truncated?): 'endsolid' is missing",
                    self.line
                ),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn read(p: &Path, chunk: usize) -> Result<ObjData> {
        read_obj_chunked(p, chunk, &mut ReadTiming::default())
    }

    /// An OBJ text with every statement the reader knows, polygons, relative indices, groups,
    /// materials, comments, blank lines and a long comment line.
    fn sample() -> String {
        let mesh = crate::mesh::generate::icosphere(2, 1.0).unwrap().0;
        let mut s = String::from("# sample\nmtllib none.mtl\n");
        for (i, v) in mesh.vertices.iter().enumerate() {
            s += &format!("v {} {} {}\n", v.x, v.y, v.z);
            if i % 7 == 0 {
                s += "vn 0 0 1\nvt 0.5 0.5\n\n";
            }
        }
        s += &format!("# {}\n", "x".repeat(5000));
        let nv = mesh.vertices.len() as i64;
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if t % 50 == 0 {
                s += &format!("usemtl m{}\ng part{t}\n", t % 3);
            }
            let [a, b, c] = tri.map(|k| i64::from(k) + 1);
            s += &match t % 4 {
                0 => format!("f {a} {b} {c}\n"),
                1 => format!("f {a}/1 {b}/1/1 {c}//1\n"),
                2 => format!("f {} {} {}\n", a - nv - 1, b - nv - 1, c - nv - 1),
                _ => format!("\tf  {a} {b} {c}  \n"),
            };
        }
        s +=
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nusemtl m0\nf -5 -4 -3 -2 -1\nl 1 2\n";
        s
    }

    #[test]
    fn chunks_and_pieces_do_not_change_anything() {
        let d = tempfile::tempdir().unwrap();
        let text = sample();
        for (name, t) in [
            ("lf.obj", text.clone()),
            ("crlf.obj", text.replace('\n', "\r\n")),
            ("cr.obj", text.replace('\n', "\r")),
        ] {
            let p = write(d.path(), name, &t);
            let whole = read(&p, 1 << 24).unwrap();
            // The pentagon fans into three triangles; the `l` element is skipped with a warning.
            assert_eq!(whole.triangles.len(), 320 + 3, "{name}");
            assert_eq!(whole.warnings.len(), 1, "{name}");
            // In order of first `usemtl`: t = 0, 50, 100 → m0, m2, m1.
            assert_eq!(whole.material_names, ["m0", "m2", "m1"], "{name}");
            assert_eq!(whole.lines.len(), whole.triangles.len());
            for chunk in [4096, 6000, 10_007] {
                let c = read(&p, chunk).unwrap();
                assert_eq!(c.positions, whole.positions, "{name} {chunk}");
                assert_eq!(c.triangles, whole.triangles, "{name} {chunk}");
                assert_eq!(c.material, whole.material, "{name} {chunk}");
                assert_eq!(c.lines, whole.lines, "{name} {chunk}");
                assert_eq!(c.warnings, whole.warnings, "{name} {chunk}");
            }
            // The same numbers as the LF file, line for line.
            let lf = read(&d.path().join("lf.obj"), 1 << 24).unwrap();
            assert_eq!(whole.lines, lf.lines, "{name}");
            assert_eq!(whole.triangles, lf.triangles, "{name}");
        }
    }

    #[test]
    fn the_first_error_in_the_file_wins_across_chunks() {
        let d = tempfile::tempdir().unwrap();
        let text = sample();
        let lines: Vec<&str> = text.lines().collect();
        let n = lines.len();
        // A relative index before the first vertex early, a bad number late.
        let mut t: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        t[n - 2] = "v 1 nope 0".into();
        let early = t.iter().position(|l| l.starts_with("f ")).unwrap();
        t[early] = "f -100000 1 2".into();
        let p = write(d.path(), "e.obj", &(t.join("\n") + "\n"));
        for chunk in [4096, 1 << 24] {
            let e = read(&p, chunk).err().unwrap().to_string();
            assert!(
                e.contains(&format!("line {}:", early + 1)) && e.contains("-100000"),
                "{chunk}: {e}"
            );
        }
        // Out-of-range absolute indices are found after the last vertex is read.
        let p = write(
            d.path(),
            "r.obj",
            "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\nf 1 2 9\n",
        );
        let e = read(&p, 4096).err().unwrap().to_string();
        assert!(
            e.contains("line 5: vertex index 9 is out of range: the file has 3 vertices"),
            "{e}"
        );
        // A vertex with a weight is divided by it; w = 0 is refused.
        let p = write(d.path(), "w.obj", "v 2 4 6 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        assert_eq!(
            read(&p, 4096).unwrap().positions[0],
            DVec3::new(1.0, 2.0, 3.0)
        );
        for (text, needle) in [
            ("v 2 4 6 0\n", "line 1: vertex weight"),
            ("v 1 2 3 4 5\n", "line 1: a vertex is"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n",
                "line 4: '1/x' is not a vertex index",
            ),
            ("usemtl\n", "line 1: usemtl needs a material name"),
        ] {
            let p = write(d.path(), "bad.obj", text);
            let e = read(&p, 4096).err().unwrap().to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }
}
