//! Long batches stream their records as trials finish: a run killed with `kill -9`
//! leaves its finished trials in the journal, and `--resume` runs only the rest, giving
//! tables byte-identical to an uninterrupted run's.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};

use common::{fresh_dir, paused, smoothpath, STABLE_TABLES};

/// Every result file whose bytes carry no timing (the command is the same here).
fn tables_of_a_run() -> Vec<&'static str> {
    let mut v = vec!["tables.md", "figure3.png", "physics.png"];
    v.extend(STABLE_TABLES);
    v
}

const TRIALS: &str = "300";

fn args(out: &Path) -> Vec<String> {
    ["experiment", "--trials", TRIALS, "--threads", "2", "--out"]
        .iter()
        .map(|s| s.to_string())
        .chain([out.to_string_lossy().into_owned()])
        .collect()
}

fn lines(p: &Path) -> usize {
    std::fs::read(p)
        .map(|b| b.iter().filter(|&&c| c == b'\n').count())
        .unwrap_or(0)
}

/// The trial indices of a JSON Lines file, in file order.
fn indices(p: &Path) -> Vec<u64> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["trial"]
                .as_u64()
                .unwrap()
        })
        .collect()
}

fn tables(out: &Path) -> Vec<(String, Vec<u8>)> {
    tables_of_a_run()
        .iter()
        .map(|n| {
            let bytes = std::fs::read(out.join(n)).unwrap_or_else(|e| panic!("{n}: {e}"));
            (n.to_string(), bytes)
        })
        .collect()
}

#[test]
fn resume_after_kill_gives_the_uninterrupted_tables() {
    let root = fresh_dir("resume");
    let out = root.join("set");
    // The run to interrupt: held by the test hook right after its first chunk of trials
    // was journaled and synced, then killed (SIGKILL) there, so the journal holds exactly
    // that chunk whatever the machine's speed.
    let mut run = Command::new(env!("CARGO_BIN_EXE_smoothpath"));
    run.args(args(&out)).stdout(Stdio::null());
    let (mut child, _, _) = paused(run, "chunk-journaled", &root, "resume");
    let journal = out.join("trials.partial.jsonl");
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = lines(&journal);
    assert_eq!(kept, 64, "trials in the journal after the first chunk");
    // A kill mid-write leaves a torn line; resume drops it.
    let mut bytes = std::fs::read(&journal).unwrap();
    bytes.extend_from_slice(b"{\"trial\": 99, \"ok\": tr");
    std::fs::write(&journal, bytes).unwrap();
    assert!(
        !out.join("tables.md").exists(),
        "no tables before the batch ends"
    );

    let mut a = args(&out);
    a.push("--resume".into());
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let r = smoothpath(&a);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(
        err.contains(&format!("resuming: {kept} of 300 trials already in"))
            && err.contains("torn last line"),
        "{err}"
    );
    assert!(!journal.exists(), "the journal became trials.jsonl");
    assert_eq!(
        indices(&out.join("trials.jsonl")),
        (0..300).collect::<Vec<u64>>()
    );
    let resumed = tables(&out);

    // The same command, uninterrupted, in the same folder.
    let moved = root.join("resumed");
    std::fs::rename(&out, &moved).unwrap();
    let a = args(&out);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    assert!(smoothpath(&a).status.success());
    for ((name, got), (_, want)) in resumed.iter().zip(tables(&out)) {
        assert!(*got == want, "{name} differs after the resume");
    }
}

#[test]
fn resume_refuses_another_experiments_journal() {
    let out = fresh_dir("resume-other").join("set");
    let o = out.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut a = vec!["experiment", "--trials", "3", "--no-sim", "--out", o];
        a.extend_from_slice(extra);
        smoothpath(&a)
    };
    assert!(run(&[]).status.success());
    // A finished run resumes to the same set without running anything.
    let r = run(&["--resume"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(err.contains("resuming: 3 of 3 trials"), "{err}");
    // Another seed is another experiment: refused, naming the file and the field.
    let r = run(&["--resume", "--seed", "7"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(
        err.contains("trials.partial.jsonl") && err.contains("`seed`") && err.contains('7'),
        "{err}"
    );
    // The refused journal is left as it was for the user to look at.
    assert_eq!(lines(&out.join("trials.partial.jsonl")), 3);
}
