//! The `fmfray` binary: parse the command line, run, map the result to an exit code.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // A closed stdout or stderr (`fmfray sweep … 2>&1 | head -1`) ends the program quietly with
    // the conventional status (killed by SIGPIPE, 141 in a shell), as other command-line tools
    // do, instead of a panic on the next write: Rust ignores SIGPIPE by default.
    #[cfg(unix)]
    // SAFETY: restoring the default action of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Mesa's Vulkan device-select layer prints "error: XDG_RUNTIME_DIR is invalid" on headless
    // machines without that variable (containers, CI); it only reorders adapters, which fmfray
    // chooses itself, so switch it off there. Set before any thread starts.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    // An interrupted run removes the temporary file of an output being written.
    fmfray::output::install_signal_cleanup();
    let cli = fmfray::cli::args::Cli::parse();
    match fmfray::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ fmfray::Error::NotAccepted(_)) => {
            eprintln!("fmfray: {e}");
            ExitCode::from(fmfray::Error::NOT_ACCEPTED_STATUS)
        }
        Err(e) => {
            eprintln!("fmfray: error: {e}");
            ExitCode::FAILURE
        }
    }
}
