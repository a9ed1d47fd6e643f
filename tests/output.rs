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
    let e = check_outputs(&[("--out", Some(&x)), ("--plot", Some(&same))], None).unwrap_err();
    assert!(e.to_string().contains("--out and --plot both name"), "{e}");
    let json = d.path().join("db.json");
    let e = check_outputs(&[("--out", Some(&json))], Some("csv")).unwrap_err();
    assert!(e.to_string().contains("pass `format` json"), "{e}");
    check_outputs(
        &[("--out", Some(&json)), ("--plot", Some(&x))],
        Some("json"),
    )
    .unwrap();
    check_outputs(&[("--out", Some(&d.path().join("db.txt")))], Some("csv")).unwrap();
    check_outputs(&[("--out", None), ("--plot", None)], Some("csv")).unwrap();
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
    let e = check_outputs(&[("--plot", Some(&missing))], None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--plot") && e.contains("does not exist"), "{e}");
    assert!(leftovers(d.path()).is_empty(), "the write probe is removed");
}
