//! The `vdcgen` command line: evaluate, generate, check and benchmark manipulator models.
//!
//! Exit codes: 0 success, 1 evaluation (domain) error, 2 usage or model error.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    // Lost output is a failure too: standard output is flushed and checked last.
    match cli::run(args).and_then(|()| cli::finish_stdout()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(e.code())
        }
    }
}
