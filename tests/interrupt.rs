//! `kill -9` at any moment of an experiment leaves its output folder holding the old
//! result set or the new one, never a mix; the next run clears what a killed one left.
//!
//! Both outcomes are asserted at named moments held by the binary's test hook (killed
//! while its figures are written: the old set; killed just after the commit: the new
//! one), so the test never depends on timing. Kills at moments spread over a run's
//! measured length add moments between those points; each must leave one whole set,
//! whichever it is.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use serde_json::Value;

fn experiment(trials: &str, out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_smoothpath"));
    // Trajectories make the records large (tens of MB), so the final writes take a
    // good share of the run and the kills below land inside them.
    c.args([
        "experiment",
        "--trials",
        trials,
        "--threads",
        "1",
        "--trajectories",
    ])
    .arg("--out")
    .arg(out)
    .stdout(Stdio::null())
    .stderr(Stdio::null());
    c
}

/// The trial count every file of the set agrees on; panics on a mixed or partial set.
fn set_trials(out: &Path) -> usize {
    let read = |name: &str| {
        std::fs::read_to_string(out.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let json: Value = serde_json::from_str(&read("experiment.json")).unwrap();
    let pairs: Value = serde_json::from_str(&read("pairs.json")).unwrap();
    let counts = [
        json["trials"].as_array().unwrap().len(),
        read("trials.jsonl").lines().count(),
        pairs["pairs"].as_array().unwrap().len(),
        read("table2.csv").lines().count() - 1,
        (read("physics.csv").lines().count() - 1) / 2, // raw and smoothed rows
    ];
    let n = counts[0];
    assert!(counts.iter().all(|&c| c == n), "mixed set: {counts:?}");
    assert!(
        read("tables.md").contains(&format!("\n{n} trials, ")),
        "tables.md"
    );
    let stray: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(stray.is_empty(), "temporary files in the set: {stray:?}");
    n
}

fn staging_left(out: &Path) -> Vec<String> {
    let name = out.file_name().unwrap().to_string_lossy().into_owned();
    std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&format!(".{name}.")))
        // The folder's lock file stays beside it (src/output/lock.rs says why).
        .filter(|n| *n != format!(".{name}.lock"))
        .collect()
}

#[test]
fn kill_at_random_moments_leaves_the_old_set_or_the_new() {
    let root = std::env::temp_dir().join(format!("smoothpath-kill-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let out = root.join("set");
    assert!(experiment("3", &out).status().unwrap().success());
    assert_eq!(set_trials(&out), 3);
    // How long a whole 30-trial run takes here: the kills are spread over it, most of
    // them near the end, where the files are written and swapped in.
    let scratch = root.join("timing");
    assert!(experiment("3", &scratch).status().unwrap().success());
    let t0 = Instant::now();
    assert!(experiment("30", &scratch).status().unwrap().success());
    let full = t0.elapsed();
    // Every run has its own trial count, so after each kill the set must have the
    // previous count or the new one.
    let mut seen = std::collections::BTreeSet::new();
    let mut prev = 3;
    for k in 0..14 {
        let n = 30 + k;
        let frac = 0.7 + 0.05 * k as f64;
        let mut child = experiment(&n.to_string(), &out).spawn().unwrap();
        std::thread::sleep(full.mul_f64(frac));
        let _ = child.kill(); // SIGKILL
        child.wait().unwrap();
        let m = set_trials(&out);
        assert!(
            m == prev || m == n,
            "{m} trials after a kill at {frac} of a {n}-trial run over a {prev}-trial set"
        );
        seen.insert(if m == n { "new" } else { "old" });
        prev = m;
    }
    eprintln!("sets seen after timed kills: {seen:?}");
    // The two outcomes, each at a moment the hook holds the run: SIGKILL before the swap
    // keeps the old set, after it the new one.
    for (point, n, want) in [("figures-written", 50, prev), ("committed", 51, 51)] {
        let (mut child, _, _) =
            common::paused(experiment(&n.to_string(), &out), point, &root, point);
        let _ = child.kill();
        child.wait().unwrap();
        assert_eq!(
            set_trials(&out),
            want,
            "killed at {point} of a {n}-trial run over a {prev}-trial set"
        );
    }
    // A complete run clears the staging folders the killed runs left beside the set.
    let done = experiment("5", &out).status().unwrap();
    assert!(done.success());
    assert_eq!(set_trials(&out), 5);
    assert_eq!(staging_left(&out), Vec::<String>::new());
    let _ = std::fs::remove_dir_all(&root);
}
