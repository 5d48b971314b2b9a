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
            eprintln!("error: {}", chain_text(&e));
            ExitCode::from(1)
        }
    }
}

/// The error and its causes joined by `: `, leaving out a cause whose text the message
/// already holds (typed errors that print their source would otherwise show it twice:
/// `x.yaml: No such file … (os error 2): No such file … (os error 2)`).
fn chain_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if text.contains(&c) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&c);
    }
    text
}
