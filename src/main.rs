//! The `smoothpath` command line: parse, convert to checked configs, call the library.

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(broken) = e.downcast_ref::<cli::LimitsBroken>() {
                for line in &broken.0 {
                    eprintln!("limit broken: {line}");
                }
                return ExitCode::from(3);
            }
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
