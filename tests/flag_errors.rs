//! A refused value names a flag the command has (issue 25, item 5): the library names
//! its parameters, the command line maps a name to a flag only when one exists. Oracle:
//! each subcommand's own `--help` text, read as a user reads it.
//!
//! Every numeric flag of `plan`, `simulate` and `experiment` is given values no parameter
//! may take (NaN, ±1e300); each run must be refused (exit 1 with a message, or 2 from
//! the argument parser), never succeed, and every `--flag` its message names must be in
//! that subcommand's `--help`. NaN must be refused naming the flag given.

mod common;

use std::collections::BTreeSet;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The long flags a help text lists, and those whose default is a number.
struct HelpFlags {
    all: BTreeSet<String>,
    numeric: Vec<String>,
}

/// Reads clap's long help: a flag line starts (after spaces) with `-x, --name` or
/// `--name`; a `[default: V]` line belongs to the flag above it.
fn help_flags(help: &str) -> HelpFlags {
    let mut all = BTreeSet::new();
    let mut numeric = Vec::new();
    let mut current: Option<String> = None;
    for line in help.lines() {
        let t = line.trim_start();
        let t = t
            .strip_prefix("-")
            .filter(|r| r.len() > 2 && r.as_bytes()[1] == b',');
        let t = t.map_or(line.trim_start(), |r| r[2..].trim_start());
        if let Some(rest) = t.strip_prefix("--") {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect();
            if !name.is_empty() && line.starts_with("  ") {
                all.insert(format!("--{name}"));
                current = Some(format!("--{name}"));
                continue;
            }
        }
        if let (Some(flag), Some(d)) = (&current, line.split("[default: ").nth(1)) {
            let value = d.split(']').next().unwrap_or("");
            if value.parse::<f64>().is_ok() && !numeric.contains(flag) {
                numeric.push(flag.clone());
            }
        }
    }
    HelpFlags { all, numeric }
}

/// Runs the binary, killing it after a minute (a value wrongly accepted could start a
/// long run; the test then fails on its success, not on a hang).
fn run(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_smoothpath"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

/// The `--words` a message names.
fn named_flags(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices("--") {
        let name: String = text[i + 2..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
            .collect();
        let before = text[..i].chars().last();
        if !name.is_empty() && !matches!(before, Some(c) if c.is_ascii_alphanumeric() || c == '-') {
            out.push(format!("--{}", name.trim_end_matches('-')));
        }
    }
    out
}

#[test]
fn refused_values_name_flags_the_command_has() {
    let out_dir = common::fresh_dir("flag-errors");
    let out = out_dir.to_str().unwrap();
    let ends = ["--world", "paper_office", "--start", "1,3", "--goal", "8,8"];
    let mut experiment = vec!["experiment", "--world", "paper_office", "--trials", "2"];
    experiment.extend(["--out", out]);
    let commands: [(&str, Vec<&str>); 3] = [
        ("plan", [&["plan"][..], &ends].concat()),
        ("simulate", [&["simulate"][..], &ends].concat()),
        ("experiment", experiment),
    ];
    let mut checked = 0;
    let mut problems = Vec::new();
    for (sub, base) in &commands {
        let help = String::from_utf8(run(&[sub, "--help"]).stdout).unwrap();
        let flags = help_flags(&help);
        assert!(
            flags.numeric.len() >= 10,
            "{sub} --help: only {:?} read as numeric flags",
            flags.numeric
        );
        for flag in &flags.numeric {
            for bad in ["nan", "-1e300", "1e300"] {
                let mut args = base.clone();
                args.extend([flag.as_str(), bad]);
                let o = run(&args);
                let err = String::from_utf8_lossy(&o.stderr);
                let code = o.status.code();
                let refused = matches!(code, Some(1) | Some(2));
                if (bad == "nan" || code != Some(0)) && !refused {
                    problems.push(format!(
                        "{sub} {flag} {bad}: exit {code:?}, not a refusal\n{err}"
                    ));
                }
                for named in named_flags(&err) {
                    if !flags.all.contains(&named) {
                        problems.push(format!(
                            "{sub} {flag} {bad}: the message names {named}, which `{sub} \
                             --help` does not list\n{err}"
                        ));
                    }
                }
                if bad == "nan" && code == Some(1) {
                    if !err.contains(flag.as_str()) {
                        problems.push(format!(
                            "{sub} {flag} nan: refused without naming it\n{err}"
                        ));
                    }
                    checked += 1;
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // Most numeric flags are f64 parameters the library itself refuses NaN for.
    assert!(
        checked >= 30,
        "only {checked} NaN refusals came from the library's checks"
    );
    let _ = std::fs::remove_dir_all(&out_dir);
}
