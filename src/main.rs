//! The `fmfray` binary: parse the command line, run, map the result to an exit code.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = fmfray::cli::args::Cli::parse();
    match fmfray::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmfray: error: {e}");
            ExitCode::FAILURE
        }
    }
}
