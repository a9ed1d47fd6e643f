//! Writers for the coefficient database: CSV and JSON, written whole or not at all.

pub mod mat;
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
    to_csv_with(rows, aref, lref, q, None, &[], &[])
}

/// The outer dimensions of a database (altitude, hinge angles): the rows are one block of the
/// α/β grid per entry of `values`, in order.
#[derive(Clone, Debug, Default)]
pub struct Blocks {
    /// The leading columns' names (`NAME_deg`, …, `altitude_km`), slowest first.
    pub columns: Vec<String>,
    /// The leading values of each block.
    pub values: Vec<Vec<f64>>,
    /// With several altitudes, each block's environment: its columns (`rho_kg_m3`, `t_inf_k`,
    /// `s` of the mean gas, `q_pa`) follow the sweep's, and its `q` gives the dimensional loads.
    pub envs: Option<Vec<crate::environment::Environment>>,
}

impl Blocks {
    /// The blocks of a run over hinge angles (`hinge_columns`, `NAME_deg`) and, when `several`,
    /// altitudes: `runs` holds each block's hinge angles and environment, in order. `None` for
    /// a run with neither (a plain grid).
    pub fn of_runs(
        hinge_columns: Vec<String>,
        runs: Vec<(Vec<f64>, Option<crate::environment::Environment>)>,
        several: bool,
    ) -> Option<Self> {
        if hinge_columns.is_empty() && !several {
            return None;
        }
        let mut columns = hinge_columns;
        let (mut values, mut envs) = (Vec::new(), Vec::new());
        for (mut v, e) in runs {
            if several {
                let e = e.expect("several altitudes give environments");
                v.push(e.inputs.altitude_km);
                envs.push(e);
            }
            values.push(v);
        }
        if several {
            columns.push("altitude_km".into());
        }
        Some(Self {
            columns,
            values,
            envs: several.then_some(envs),
        })
    }

    /// The JSON record: the columns, each block's values and rows per block.
    pub fn record(&self, rows: usize) -> serde_json::Value {
        serde_json::json!({
            "columns": self.columns,
            "values": self.values,
            "rows_per_block": self.per_block(rows),
        })
    }

    /// Rows per block.
    pub fn per_block(&self, rows: usize) -> usize {
        (rows / self.values.len().max(1)).max(1)
    }

    /// The dimensional loads of every row: at each block's `q` with environments, else at `q`.
    pub fn dimensional(
        &self,
        rows: &[Row],
        aref: f64,
        lref: f64,
        q: Option<f64>,
    ) -> Option<Vec<[f64; 6]>> {
        match &self.envs {
            None => q.map(|q| dimensional(rows, aref, lref, q)),
            Some(envs) => Some(
                rows.chunks(self.per_block(rows.len()))
                    .zip(envs)
                    .flat_map(|(b, e)| dimensional(b, aref, lref, e.dynamic_pressure))
                    .collect(),
            ),
        }
    }
}

/// The dimensional loads of every row, at each block's `q` with environments (several
/// altitudes), else at `q` (none without an atmosphere).
pub fn dimensional_of(
    rows: &[Row],
    aref: f64,
    lref: f64,
    q: Option<f64>,
    blocks: Option<&Blocks>,
) -> Option<Vec<[f64; 6]>> {
    match blocks {
        Some(b) => b.dimensional(rows, aref, lref, q),
        None => q.map(|q| dimensional(rows, aref, lref, q)),
    }
}

/// [`to_csv`] with the outer dimensions' columns first (`blocks`) and `extra_header` columns
/// appended, `extra[i]` holding row `i`'s values (TPMC's statistical errors and counts). A row
/// is: leading values, [`CSV_HEADER`]'s columns, the block's environment (several altitudes),
/// the dimensional loads (with `q` or environments), the extra columns.
pub fn to_csv_with(
    rows: &[Row],
    aref: f64,
    lref: f64,
    q: Option<f64>,
    blocks: Option<&Blocks>,
    extra_header: &[&str],
    extra: &[Vec<f64>],
) -> String {
    let mut s = String::with_capacity(64 + rows.len() * 200);
    let mut header: Vec<&str> = Vec::new();
    if let Some(b) = blocks {
        header.extend(b.columns.iter().map(String::as_str));
    }
    header.push(CSV_HEADER);
    let envs = blocks.and_then(|b| b.envs.as_deref());
    if envs.is_some() {
        header.push("rho_kg_m3,t_inf_k,s,q_pa");
    }
    let dims = dimensional_of(rows, aref, lref, q, blocks);
    if dims.is_some() {
        header.push(CSV_DIMENSIONAL);
    }
    header.extend(extra_header);
    s.push_str(&header.join(","));
    s.push('\n');
    let per = blocks.map_or(rows.len().max(1), |b| b.per_block(rows.len()));
    for (i, r) in rows.iter().enumerate() {
        let mut v: Vec<f64> = Vec::with_capacity(40);
        if let Some(b) = blocks {
            v.extend(&b.values[i / per]);
        }
        v.extend(row_values(r, aref, lref));
        if let Some(e) = envs.map(|e| &e[i / per]) {
            v.extend([e.density, e.temperature, e.speed_ratio, e.dynamic_pressure]);
        }
        if let Some(d) = &dims {
            v.extend(d[i]);
        }
        if let Some(e) = extra.get(i) {
            v.extend(e);
        }
        let line: Vec<String> = v.into_iter().map(format_number).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// The values of [`CSV_HEADER`]'s columns for one row.
fn row_values(r: &Row, aref: f64, lref: f64) -> [f64; 14] {
    let c = &r.coefficients;
    [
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
    ]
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

/// Writes `contents` to `path` whole or not at all.
///
/// - A regular file (or a new name) is written to a temporary file beside it (`.fmf-PID-N.tmp`,
///   short, so that names near the system's limit still work), synced, then renamed over it:
///   readers never see half a file, and a failure leaves the old file as it was.
/// - A symbolic link is followed: its final target is replaced the same way, and the link
///   stays a link.
/// - A FIFO, a character device or a terminal (`--out /dev/stdout`, a named pipe) cannot be
///   replaced; the contents are streamed into it.
///
/// The temporary file is removed on failure and, through [`install_signal_cleanup`], when the
/// program is interrupted (SIGINT, SIGTERM, SIGHUP) at any moment of the write: it is
/// registered for removal before it is created. Only a SIGKILL or a power loss can leave one
/// behind; it is never the output itself, and the next write into that folder removes the
/// temporary files of processes that no longer run ([`remove_stale_temporaries`]).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    write_all(&[(path, contents)])
}

/// Writes several outputs of one command, all or none (as far as a file system allows): every
/// regular target is first written and synced to its temporary file; only when all of them
/// succeeded are they renamed over their targets (a rename does not fail for want of space),
/// and pipes or devices streamed into. On any failure the temporary files are removed and no
/// target is touched. The rules of [`write_atomic`] apply to each.
pub fn write_all(files: &[(&Path, &[u8])]) -> Result<()> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| Error::Io { path: p, source }
    };
    // (target, temporary) of each regular file; streams for later.
    let mut staged: Vec<(std::path::PathBuf, std::path::PathBuf, usize)> = Vec::new();
    let mut streams = Vec::new();
    #[cfg(unix)]
    let mut guards = Vec::new();
    let mut fail = None;
    for (k, &(path, contents)) in files.iter().enumerate() {
        match stage(path, contents) {
            Ok(Staged::Stream) => streams.push(k),
            Ok(Staged::File(target, tmp, guard)) => {
                #[cfg(unix)]
                guards.push(guard);
                #[cfg(not(unix))]
                let () = guard;
                staged.push((target, tmp, k));
            }
            Err(e) => {
                fail = Some(e);
                break;
            }
        }
    }
    if let Some(e) = fail {
        for (_, tmp, _) in &staged {
            let _ = std::fs::remove_file(tmp);
        }
        return Err(e);
    }
    for (target, tmp, k) in &staged {
        if let Err(e) = std::fs::rename(tmp, target) {
            for (_, t, _) in &staged {
                let _ = std::fs::remove_file(t);
            }
            return Err(io(files[*k].0)(e));
        }
    }
    #[cfg(unix)]
    drop(guards);
    for k in streams {
        let (path, contents) = files[k];
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io(path))?;
        f.write_all(contents)
            .and_then(|_| f.flush())
            .map_err(io(path))?;
    }
    Ok(())
}

/// How one output will be written.
enum Staged {
    /// A pipe or device: streamed into after the files are in place.
    Stream,
    /// A regular file (or new name): its final target, the synced temporary beside it, and
    /// the temporary's registration for removal on a signal.
    File(std::path::PathBuf, std::path::PathBuf, Guard),
}

#[cfg(unix)]
type Guard = cleanup::Pending;
#[cfg(not(unix))]
type Guard = ();

/// Writes `contents` to a temporary file beside `path`'s final target (or notes a stream).
fn stage(path: &Path, contents: &[u8]) -> Result<Staged> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| Error::Io { path: p, source }
    };
    if let Ok(meta) = std::fs::metadata(path) {
        if meta.is_dir() {
            return Err(Error::Output(format!(
                "{}: is a folder; give a file name",
                path.display()
            )));
        }
        if !meta.is_file() {
            return Ok(Staged::Stream);
        }
    }
    let target = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).map_err(io(path))?,
        _ => path.to_path_buf(),
    };
    if target.file_name().is_none() {
        return Err(Error::Output(format!(
            "{}: not a file name",
            path.display()
        )));
    }
    let tmp = temporary_beside(&target);
    remove_stale_temporaries(tmp.parent().unwrap_or(Path::new(".")));
    // Registered before it exists, so that a signal at any moment of the write removes it.
    #[cfg(unix)]
    let guard = cleanup::Pending::new(&tmp);
    #[cfg(not(unix))]
    let guard = ();
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()
    })();
    match result {
        Ok(()) => Ok(Staged::File(target, tmp, guard)),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(io(path)(e))
        }
    }
}

/// A short, unique temporary name in `target`'s folder: `.fmf-PID-N.tmp`.
fn temporary_beside(target: &Path) -> std::path::PathBuf {
    static SERIAL: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    dir.join(format!(
        ".fmf-{}-{}.tmp",
        std::process::id(),
        SERIAL.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ))
}

/// Removes, in `dir`, the temporary files `.fmf-PID-N.tmp` that [`write_atomic`] left there in
/// a process that was killed (SIGKILL, a power loss) and no longer runs; a live process's, or
/// any other file, is left alone. Failures are ignored: this is tidying, not the write.
pub fn remove_stale_temporaries(dir: &Path) {
    #[cfg(unix)]
    {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let name = e.file_name();
            let Some(pid) = name.to_str().and_then(temporary_pid) else {
                continue;
            };
            // SAFETY: signal 0 only asks whether the process exists.
            let gone = pid != std::process::id()
                && unsafe { libc::kill(pid as libc::pid_t, 0) } == -1
                && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH);
            if gone && e.file_type().is_ok_and(|t| t.is_file()) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    #[cfg(not(unix))]
    let _ = dir;
}

/// The PID in a temporary's name `.fmf-PID-N.tmp`, or `None` for any other name.
fn temporary_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(".fmf-")?.strip_suffix(".tmp")?;
    let (pid, n) = rest.split_once('-')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    (digits(pid) && digits(n))
        .then(|| pid.parse().ok())
        .flatten()
}

/// Removes the temporary files of [`write_atomic`] when the program is interrupted, then lets
/// the signal end it as usual. Call once, at start-up, before other threads exist.
pub fn install_signal_cleanup() {
    #[cfg(unix)]
    cleanup::install();
}

#[cfg(unix)]
/// The temporary files being written, for the signal handler: a few slots of C strings, so that
/// the handler only loads pointers and calls `unlink` (both async-signal-safe).
mod cleanup {
    use std::ffi::CString;
    use std::path::Path;
    use std::sync::atomic::{AtomicPtr, Ordering::SeqCst};

    const SLOTS: usize = 8;
    static PENDING: [AtomicPtr<libc::c_char>; SLOTS] =
        [const { AtomicPtr::new(std::ptr::null_mut()) }; SLOTS];

    /// One registered temporary file; unregistered (and its string freed) on drop.
    pub(super) struct Pending(Option<usize>);

    impl Pending {
        pub(super) fn new(path: &Path) -> Self {
            use std::os::unix::ffi::OsStrExt;
            let Ok(c) = CString::new(path.as_os_str().as_bytes()) else {
                return Self(None);
            };
            let ptr = c.into_raw();
            for (i, slot) in PENDING.iter().enumerate() {
                if slot
                    .compare_exchange(std::ptr::null_mut(), ptr, SeqCst, SeqCst)
                    .is_ok()
                {
                    return Self(Some(i));
                }
            }
            // SAFETY: `ptr` came from `CString::into_raw` just above and was not stored.
            drop(unsafe { CString::from_raw(ptr) });
            Self(None)
        }
    }

    impl Drop for Pending {
        fn drop(&mut self) {
            if let Some(i) = self.0 {
                let ptr = PENDING[i].swap(std::ptr::null_mut(), SeqCst);
                if !ptr.is_null() {
                    // SAFETY: the slot held a pointer from `CString::into_raw` (see `new`).
                    drop(unsafe { CString::from_raw(ptr) });
                }
            }
        }
    }

    extern "C" fn on_signal(sig: libc::c_int) {
        for slot in &PENDING {
            let ptr = slot.load(SeqCst);
            if !ptr.is_null() {
                // SAFETY: a NUL-terminated string owned by a live `Pending`; unlink is
                // async-signal-safe.
                unsafe {
                    libc::unlink(ptr);
                }
            }
        }
        // SAFETY: restore the default action and re-raise, so the exit status says the signal.
        unsafe {
            libc::signal(sig, libc::SIG_DFL);
            libc::raise(sig);
        }
    }

    pub(super) fn install() {
        for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            // SAFETY: installs a handler that only calls async-signal-safe functions.
            unsafe {
                libc::signal(
                    sig,
                    on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t,
                );
            }
        }
    }
}

/// Checks, before any work, that output `p` of option `o` can be written: an existing pipe or
/// device, or a file name in an existing folder where a file can be created (tried with a
/// temporary file, removed at once).
fn writable(o: &str, p: &Path) -> Result<()> {
    let text = p.as_os_str().to_string_lossy();
    if text.ends_with('/') || text.ends_with(std::path::MAIN_SEPARATOR) || p.file_name().is_none() {
        return Err(Error::Output(format!(
            "{o} {}: names a folder; give a file name",
            p.display()
        )));
    }
    match std::fs::metadata(p) {
        Ok(m) if m.is_dir() => {
            return Err(Error::Output(format!(
                "{o} {}: is a folder; give a file name",
                p.display()
            )))
        }
        Ok(m) if !m.is_file() => return Ok(()),
        _ => {}
    }
    let target = std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        let why = if dir.exists() {
            "is a file, not a folder"
        } else {
            "does not exist; create it first"
        };
        return Err(Error::Output(format!(
            "{o} {}: {} {why}",
            p.display(),
            dir.display()
        )));
    }
    let probe = temporary_beside(&target);
    match std::fs::File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(Error::Output(format!(
            "{o} {}: cannot write in {} ({e})",
            p.display(),
            dir.display()
        ))),
    }
}

/// Do `a` and `b` name one file: the same path, or (both existing) the same inode, through
/// links and hard links alike?
pub fn same_file(a: &Path, b: &Path) -> bool {
    let key = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    if key(a) == key(b) {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}

/// The extensions fmfray reads or writes: an output named with one of them must be of that
/// kind (`--out db.png` for a CSV database is refused; an unknown extension is the user's).
const KNOWN_EXTENSIONS: [&str; 10] = [
    "csv", "json", "png", "svg", "vtu", "vtk", "obj", "stl", "toml", "mat",
];

/// Refuses `path` (output `o`) when its extension is one fmfray knows and not in `allowed`
/// (`what` says what the file holds, for the message).
pub fn check_extension(o: &str, path: &Path, allowed: &[&str], what: &str) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some(e) if KNOWN_EXTENSIONS.contains(&e) && !allowed.contains(&e) => {
            Err(Error::Output(format!(
                "{o} {} names a .{e} file, but it gets {what}: name it .{}",
                path.display(),
                allowed.join(" or .")
            )))
        }
        _ => Ok(()),
    }
}

/// Refuses, before any work: an output that names one of the command's `inputs` (the same
/// file, through links too: writing it would destroy the input), an output whose folder is
/// missing or not writable or that names a folder, two outputs of one command on the same
/// file, and a database file whose extension (`.csv`, `.json`, or another kind's such as
/// `.png`) says another format than `format`: the format is always `format`'s, and a file
/// named for another kind would be read wrongly by the next tool. `outputs` are (name, path)
/// pairs, named as the caller's user knows them; with `format` (a database command's), the
/// first is the database file.
pub fn check_outputs(
    outputs: &[(&str, Option<&Path>)],
    format: Option<&str>,
    inputs: &[&Path],
) -> Result<()> {
    let given: Vec<(&str, &Path)> = outputs
        .iter()
        .filter_map(|&(o, p)| p.map(|p| (o, p)))
        .collect();
    for &(o, p) in &given {
        let is_stream = std::fs::metadata(p).is_ok_and(|m| !m.is_file() && !m.is_dir());
        if let Some(input) = inputs.iter().find(|i| !is_stream && same_file(p, i)) {
            return Err(Error::Output(format!(
                "{o} {} is the input {}: writing there would destroy it; name another file",
                p.display(),
                input.display()
            )));
        }
    }
    for (i, &(o1, p1)) in given.iter().enumerate() {
        for &(o2, p2) in &given[..i] {
            if same_file(p1, p2) && std::fs::metadata(p1).map_or(true, |m| m.is_file()) {
                return Err(Error::Output(format!(
                    "{o2} and {o1} both name {}: give each output its own file",
                    p1.display()
                )));
            }
        }
    }
    for &(o, p) in &given {
        writable(o, p)?;
    }
    if let (Some(fmt), Some(&(o, Some(out)))) = (format, outputs.first()) {
        let ext = out
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if let Some(ext @ ("csv" | "json" | "mat")) = ext.as_deref() {
            if ext != fmt {
                return Err(Error::Output(format!(
                    "{o} {} names a .{ext} file but `format` is {fmt}: pass `format` {ext}, or name the file .{fmt}",
                    out.display()
                )));
            }
        }
        check_extension(o, out, &[fmt], &format!("the {fmt} database"))?;
    }
    Ok(())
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

/// A duration for people: `0.42 s`, `12 s`, `3.5 min`, `2.1 h`.
pub fn duration(secs: f64) -> String {
    if secs < 10.0 {
        format!("{secs:.2} s")
    } else if secs < 120.0 {
        format!("{secs:.0} s")
    } else if secs < 7200.0 {
        format!("{:.1} min", secs / 60.0)
    } else {
        format!("{:.1} h", secs / 3600.0)
    }
}
