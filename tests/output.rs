//! Outputs are written whole or not at all, through symbolic links, streamed into pipes and
//! devices, with short temporary names; one command never writes two outputs to one file.

use fmfray::output::{check_outputs, write_atomic};
use std::path::Path;

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

#[test]
fn regular_files_and_names_at_the_length_limit() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("db.csv");
    write_atomic(&p, b"one\n").unwrap();
    write_atomic(&p, b"two\n").unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), b"two\n");
    // A 255-byte name (the usual limit): the temporary name is short, so this works.
    let long = d.path().join(format!("{}.csv", "x".repeat(251)));
    write_atomic(&long, b"long\n").unwrap();
    assert_eq!(std::fs::read(&long).unwrap(), b"long\n");
    assert!(leftovers(d.path()).is_empty());
    // A folder is refused, and a missing folder fails without leaving anything.
    assert!(write_atomic(d.path(), b"x")
        .unwrap_err()
        .to_string()
        .contains("is a folder"));
    assert!(write_atomic(&d.path().join("no/such/dir/f.csv"), b"x").is_err());
    assert!(leftovers(d.path()).is_empty());
}

#[cfg(unix)]
#[test]
fn symlinks_are_followed_and_pipes_streamed() {
    let d = tempfile::tempdir().unwrap();
    let target = d.path().join("real.csv");
    std::fs::write(&target, b"old\n").unwrap();
    let link = d.path().join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    write_atomic(&link, b"new\n").unwrap();
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink(),
        "still a link"
    );
    assert_eq!(std::fs::read(&target).unwrap(), b"new\n");
    // A named pipe gets the bytes (the reader sees them), and stays a pipe.
    let fifo = d.path().join("pipe");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo with a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    write_atomic(&fifo, b"through the pipe\n").unwrap();
    assert_eq!(reader.join().unwrap(), b"through the pipe\n");
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // A device: /dev/null takes the bytes and is still a device.
    write_atomic(Path::new("/dev/null"), b"discarded").unwrap();
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    assert!(leftovers(d.path()).is_empty());
}

#[test]
fn two_outputs_on_one_file_and_mismatched_extensions_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let x = d.path().join("x.png");
    let same = d.path().join(".").join("x.png");
    let e = check_outputs(&[("--out", Some(&x)), ("--plot", Some(&same))], None, &[]).unwrap_err();
    assert!(e.to_string().contains("--out and --plot both name"), "{e}");
    let json = d.path().join("db.json");
    let e = check_outputs(&[("--out", Some(&json))], Some("csv"), &[]).unwrap_err();
    assert!(e.to_string().contains("pass `format` json"), "{e}");
    check_outputs(
        &[("--out", Some(&json)), ("--plot", Some(&x))],
        Some("json"),
        &[],
    )
    .unwrap();
    check_outputs(
        &[("--out", Some(&d.path().join("db.txt")))],
        Some("csv"),
        &[],
    )
    .unwrap();
    check_outputs(&[("--out", None), ("--plot", None)], Some("csv"), &[]).unwrap();
}

#[test]
fn several_outputs_are_written_all_or_none() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("db.csv");
    std::fs::write(&a, b"old\n").unwrap();
    let missing = d.path().join("no-such-folder").join("plot.png");
    assert!(fmfray::output::write_all(&[(&a, b"new\n"), (&missing, b"png")]).is_err());
    assert_eq!(
        std::fs::read(&a).unwrap(),
        b"old\n",
        "the first file is untouched"
    );
    assert!(leftovers(d.path()).is_empty());
    let b = d.path().join("plot.svg");
    fmfray::output::write_all(&[(&a, b"new\n"), (&b, b"<svg/>")]).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), b"new\n");
    assert_eq!(std::fs::read(&b).unwrap(), b"<svg/>");
    // The up-front check names the option and the missing folder.
    let e = check_outputs(&[("--plot", Some(&missing))], None, &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("--plot") && e.contains("does not exist"), "{e}");
    assert!(leftovers(d.path()).is_empty(), "the write probe is removed");
}

/// Issue 29: an output may not be an input (the same path, another spelling, a symbolic link
/// or a hard link to it); a database named for another kind of file (`db.png`) is refused; a
/// name ending in `/` is a folder even when it does not exist; a path under a file says so.
#[test]
fn outputs_never_replace_inputs_and_say_what_they_are() {
    let d = tempfile::tempdir().unwrap();
    let mesh = d.path().join("sat.obj");
    std::fs::write(&mesh, "v 0 0 0\n").unwrap();
    let link = d.path().join("link.obj");
    std::os::unix::fs::symlink(&mesh, &link).unwrap();
    let hard = d.path().join("hard.obj");
    std::fs::hard_link(&mesh, &hard).unwrap();
    let spelled = d.path().join(".").join("sat.obj");
    for out in [&mesh, &link, &hard, &spelled] {
        let e = check_outputs(&[("--out", Some(out))], Some("csv"), &[&mesh]).unwrap_err();
        assert!(
            e.to_string().contains("is the input") && e.to_string().contains("sat.obj"),
            "{e}"
        );
    }
    // Any output, not only the database: a summary over the case file.
    let case = d.path().join("case.toml");
    std::fs::write(&case, "").unwrap();
    let e = check_outputs(
        &[
            ("--out", Some(&d.path().join("db.csv"))),
            ("--summary", Some(&case)),
        ],
        Some("csv"),
        &[&mesh, &case],
    )
    .unwrap_err();
    assert!(e.to_string().contains("--summary"), "{e}");
    assert_eq!(std::fs::read_to_string(&mesh).unwrap(), "v 0 0 0\n");
    // A stream (the terminal, a pipe) is never an input's replacement.
    check_outputs(
        &[("--out", Some(Path::new("/dev/null")))],
        Some("csv"),
        &[&mesh],
    )
    .unwrap();
    for (name, why) in [
        ("db.png", "names a .png file, but it gets the csv database"),
        ("db.obj", "names a .obj file"),
        ("db.vtu", "name it .csv"),
    ] {
        let e =
            check_outputs(&[("--out", Some(&d.path().join(name)))], Some("csv"), &[]).unwrap_err();
        assert!(e.to_string().contains(why), "{name}: {e}");
    }
    let e = check_outputs(&[("--out", Some(Path::new("no-such-dir/")))], None, &[]).unwrap_err();
    assert!(e.to_string().contains("names a folder"), "{e}");
    let e = check_outputs(&[("--out", Some(&mesh.join("x.csv")))], None, &[]).unwrap_err();
    assert!(e.to_string().contains("is a file, not a folder"), "{e}");
}

/// Issue 29: a write removes the temporary files that killed processes left in its folder
/// (`.fmf-PID-N.tmp` of a PID that no longer runs), and leaves a live process's and every other
/// file alone.
#[test]
fn stale_temporaries_of_dead_processes_are_removed_on_the_next_write() {
    let d = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = d.path().join(format!(".fmf-{dead}-3.tmp"));
    let live = d.path().join(format!(".fmf-{}-77.tmp", std::process::id()));
    let other = d.path().join(".fmf-notes.tmp");
    for f in [&stale, &live, &other] {
        std::fs::write(f, "partial").unwrap();
    }
    write_atomic(&d.path().join("db.csv"), b"a,b\n").unwrap();
    assert!(!stale.exists(), "the dead process's temporary stays");
    assert!(live.exists() && other.exists());
}

/// Issue 29: SIGTERM or SIGINT while an output is being written leaves neither a temporary file
/// nor a partial output: the temporary is registered for removal before it is created. The
/// signal is sent as soon as the temporary appears (a 1.3M-triangle OBJ takes tens of ms to
/// write and sync), a few times each.
#[test]
fn a_signal_during_the_final_write_leaves_no_temporary() {
    let bin = env!("CARGO_BIN_EXE_fmfray");
    let mut caught = 0;
    for (k, sig) in [libc::SIGTERM, libc::SIGINT, libc::SIGTERM, libc::SIGINT]
        .into_iter()
        .enumerate()
    {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("big.obj");
        let mut child = std::process::Command::new(bin)
            .args(["-q", "mesh", "icosphere", "--level", "8", "--out"])
            .arg(&out)
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        let mut sent = false;
        while t0.elapsed().as_secs() < 60 {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            if !leftovers(d.path()).is_empty() {
                // SAFETY: signalling our own child.
                unsafe { libc::kill(child.id() as libc::pid_t, sig) };
                sent = true;
                break;
            }
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
        let status = child.wait().unwrap();
        assert!(
            leftovers(d.path()).is_empty(),
            "run {k}: a temporary stayed: {:?}",
            leftovers(d.path())
        );
        if sent && !out.exists() {
            caught += 1;
            use std::os::unix::process::ExitStatusExt;
            assert_eq!(status.signal(), Some(sig), "run {k}: {status:?}");
        }
    }
    assert!(caught >= 1, "no signal landed during a write");
}
