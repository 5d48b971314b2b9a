//! One writer per result set, and nothing finished ever lost: a second run on a folder
//! in use fails at once naming the holder; a run stopped at any moment of its write
//! phase (killed, or a write failing) keeps every finished trial for `--resume`; and a
//! command whose outputs cannot all be written leaves none of them.
//!
//! The moments are reached through the binary's test hook (`SMOOTHPATH_TEST_HOOK`,
//! `src/cli/hook.rs`), so nothing here depends on timing.

mod common;

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};

use common::{fresh_dir, paused, STABLE_TABLES};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_smoothpath"))
}

/// `experiment --no-sim --threads 1 --trials N --out OUT` plus `extra`.
fn experiment(trials: usize, out: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.args(["experiment", "--no-sim", "--threads", "1", "--trials"])
        .arg(trials.to_string())
        .arg("--out")
        .arg(out)
        .args(extra)
        .stdout(Stdio::null());
    c
}

fn run(mut c: Command) -> Output {
    c.stderr(Stdio::piped()).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Releases a paused run and returns how it ended.
fn release(child: Child, release: &Path) -> Output {
    std::fs::write(release, "").unwrap();
    child.wait_with_output().unwrap()
}

/// The trial count every file of the result set in `out` agrees on; panics on a mixed,
/// torn or partial set.
fn set_trials(out: &Path) -> usize {
    let read =
        |n: &str| std::fs::read_to_string(out.join(n)).unwrap_or_else(|e| panic!("{n}: {e}"));
    let json: serde_json::Value = serde_json::from_str(&read("experiment.json")).unwrap();
    let pairs: serde_json::Value = serde_json::from_str(&read("pairs.json")).unwrap();
    let records = read("trials.jsonl");
    for (k, line) in records.lines().enumerate() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(v["trial"].as_u64(), Some(k as u64), "trials.jsonl line {k}");
    }
    let counts = [
        json["trials"].as_array().unwrap().len(),
        records.lines().count(),
        pairs["pairs"].as_array().unwrap().len(),
        read("table2.csv").lines().count() - 1,
    ];
    assert!(
        counts.iter().all(|&c| c == counts[0]),
        "mixed set: {counts:?}"
    );
    counts[0]
}

/// The names of the entries of `dir` that `pick` keeps (temporary files left behind).
fn names_in(dir: &Path, pick: impl Fn(&str) -> bool) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| pick(n))
        .collect()
}

fn tables(out: &Path) -> Vec<(String, Vec<u8>)> {
    STABLE_TABLES
        .iter()
        .filter(|n| !n.starts_with("physics"))
        .map(|n| (n.to_string(), std::fs::read(out.join(n)).unwrap()))
        .collect()
}

#[test]
fn a_second_run_on_a_folder_in_use_fails_at_once_naming_the_holder() {
    let dir = fresh_dir("one-writer");
    let out = dir.join("D");
    // The first run holds the folder (paused just after taking its lock).
    let (a, pid, rel) = paused(experiment(20, &out, &[]), "locked", &dir, "a");
    let b = run(experiment(6, &out, &[]));
    assert_eq!(b.status.code(), Some(1), "{}", stderr(&b));
    let msg = stderr(&b);
    assert!(
        msg.contains(&format!(
            "{} is in use by another smoothpath run (PID {pid})",
            out.display()
        )),
        "{msg}"
    );
    // The refused run touched nothing: the holder completes its own set alone.
    let a = release(a, &rel);
    assert!(a.status.success(), "{}", stderr(&a));
    assert_eq!(set_trials(&out), 20);

    // Two `--resume` runs at once: the same.
    let (a, pid, rel) = paused(experiment(20, &out, &["--resume"]), "locked", &dir, "ra");
    let b = run(experiment(20, &out, &["--resume"]));
    assert_eq!(b.status.code(), Some(1));
    assert!(
        stderr(&b).contains(&format!("(PID {pid})")),
        "{}",
        stderr(&b)
    );
    let a = release(a, &rel);
    assert!(a.status.success(), "{}", stderr(&a));
    assert_eq!(set_trials(&out), 20);

    // Shards of one sweep share a folder; the same shard twice, or a merge into a folder
    // a shard is writing, is refused.
    let shards = dir.join("S");
    let shard = |i: usize| experiment(20, &shards, &["--shard", &format!("{i}/2")]);
    let (s0, pid0, rel0) = paused(shard(0), "locked", &dir, "s0");
    let s1 = run(shard(1));
    assert!(s1.status.success(), "{}", stderr(&s1));
    let again = run(shard(0));
    assert_eq!(again.status.code(), Some(1));
    assert!(
        stderr(&again).contains(&format!("(PID {pid0})")),
        "{}",
        stderr(&again)
    );
    let piece = shards.join("trials-shard-1-of-2.jsonl");
    let mut merge = bin();
    merge
        .arg("merge")
        .arg("--out")
        .arg(&shards)
        .arg(&piece)
        .stdout(Stdio::null());
    let m = run(merge);
    assert_eq!(m.status.code(), Some(1));
    assert!(
        stderr(&m).contains(&format!("shard runs PID {pid0}")),
        "{}",
        stderr(&m)
    );
    assert!(release(s0, &rel0).status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_runs_started_together_never_mix() {
    // The report's case, with physics so the runs overlap: whichever gets the folder
    // writes it alone; the other fails before touching it, or runs after it.
    let dir = fresh_dir("together");
    let out = dir.join("D");
    let mut c1 = bin();
    c1.args(["experiment", "--trials", "40", "--threads", "1", "--out"])
        .arg(&out);
    let mut c2 = bin();
    c2.args(["experiment", "--trials", "12", "--threads", "1", "--out"])
        .arg(&out);
    let (c1, c2) = (
        c1.stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
        c2.stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let (o1, o2) = (
        c1.wait_with_output().unwrap(),
        c2.wait_with_output().unwrap(),
    );
    for o in [&o1, &o2] {
        assert!(
            o.status.success() || stderr(o).contains("is in use by another smoothpath run"),
            "{}",
            stderr(o)
        );
    }
    let n = set_trials(&out);
    assert!(n == 40 || n == 12, "{n}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_stopped_in_its_write_phase_keeps_every_finished_trial() {
    let dir = fresh_dir("write-phase");
    let reference = dir.join("reference");
    assert!(run(experiment(40, &reference, &[])).status.success());
    let out = dir.join("D");
    for point in [
        "batch-done",
        "journal-sealed",
        "tables-written",
        "figures-written",
        "committed",
    ] {
        for action in ["abort", "fail"] {
            assert!(run(experiment(3, &out, &[])).status.success());
            let mut c = experiment(40, &out, &[]);
            c.env("SMOOTHPATH_TEST_HOOK", format!("{point}:{action}"));
            let stopped = run(c);
            assert!(!stopped.status.success(), "{point}:{action}");
            // The folder holds the old set or the new one, never a mix ...
            let n = set_trials(&out);
            assert!(
                n == 3 || (n == 40 && point == "committed"),
                "{point}:{action}: {n}"
            );
            // ... and the finished trials are all still there for --resume.
            let resumed = run(experiment(40, &out, &["--resume"]));
            assert!(resumed.status.success(), "{}", stderr(&resumed));
            assert!(
                stderr(&resumed).contains("resuming: 40 of 40 trials already in"),
                "{point}:{action}: {}",
                stderr(&resumed)
            );
            assert_eq!(set_trials(&out), 40);
            assert_eq!(tables(&out), tables(&reference), "{point}:{action}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_write_leaves_no_ompl_log_and_the_old_set() {
    let dir = fresh_dir("ompl-all-or-nothing");
    let out = dir.join("D");
    let log = dir.join("batch.log");
    assert!(run(experiment(3, &out, &[])).status.success());
    let before = tables(&out);
    let mut c = experiment(8, &out, &["--ompl-log", log.to_str().unwrap()]);
    c.env("SMOOTHPATH_TEST_HOOK", "figures-written:fail");
    assert_eq!(run(c).status.code(), Some(1));
    assert!(
        !log.exists(),
        "the OMPL log was written without its result set"
    );
    assert_eq!(tables(&out), before);
    // An OMPL log already there is put back as it was.
    std::fs::write(&log, "previous log\n").unwrap();
    let mut c = experiment(8, &out, &["--ompl-log", log.to_str().unwrap()]);
    c.env("SMOOTHPATH_TEST_HOOK", "figures-written:fail");
    assert_eq!(run(c).status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "previous log\n");
    let ok = run(experiment(8, &out, &["--ompl-log", log.to_str().unwrap()]));
    assert!(ok.status.success(), "{}", stderr(&ok));
    assert!(std::fs::read_to_string(&log)
        .unwrap()
        .contains("smoothpath"));
    let stray = names_in(&dir, |n| n.contains(".tmp") || n.contains(".bak"));
    assert!(stray.is_empty(), "{stray:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_and_simulate_write_all_their_outputs_or_none() {
    let dir = fresh_dir("outputs");
    let json = dir.join("p.json");
    let folder = dir.join("a-folder.png");
    std::fs::create_dir(&folder).unwrap();
    let query = ["--start", "1,3", "--goal", "8,8", "--seed", "5"];
    // A --png that names a folder: no --json either.
    let mut c = bin();
    c.arg("plan")
        .args(query)
        .arg("--json")
        .arg(&json)
        .arg("--png")
        .arg(&folder);
    let o = run(c);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("is a folder, not a file"),
        "{}",
        stderr(&o)
    );
    assert!(!json.exists(), "plan left its --json behind");
    // Files that were there stay as they were.
    std::fs::write(&json, "old").unwrap();
    let (plot, tele) = (dir.join("plot.png"), dir.join("t.csv"));
    std::fs::write(&plot, "old plot").unwrap();
    let mut c = bin();
    c.arg("simulate")
        .args(query)
        .arg("--json")
        .arg(&json)
        .arg("--plot")
        .arg(&plot)
        .arg("--telemetry")
        .arg(&tele)
        .arg("--png")
        .arg(&folder);
    assert_eq!(run(c).status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&json).unwrap(), "old");
    assert_eq!(std::fs::read_to_string(&plot).unwrap(), "old plot");
    assert!(!tele.exists());
    // A --json inside a regular file names that file.
    let mut c = bin();
    c.arg("plan")
        .args(query)
        .arg("--json")
        .arg(json.join("p.json"));
    let o = run(c);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(&format!("{} is a file, so", json.display())),
        "{}",
        stderr(&o)
    );
    let stray = names_in(&dir, |n| n.starts_with('.'));
    assert!(stray.is_empty(), "{stray:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_out_link_is_followed_and_a_mount_point_refused_before_any_trial() {
    let dir = fresh_dir("out-link");
    let real = dir.join("real");
    std::fs::create_dir(&real).unwrap();
    let link = dir.join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let o = run(experiment(3, &link, &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    // The link is still a link, and the set is in the folder it names.
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(set_trials(&real), 3);
    let dangling = dir.join("dangling");
    std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
    let o = run(experiment(3, &dangling, &[]));
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("which does not exist"),
        "{}",
        stderr(&o)
    );
    // /dev/shm is its own file system on Linux: a mount point is refused at once.
    if Path::new("/dev/shm").is_dir() {
        let o = run(experiment(10_000, Path::new("/dev/shm"), &[]));
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains("is a mount point"), "{}", stderr(&o));
        // Refused before the journal was opened, so before any trial ran.
        assert!(!Path::new("/dev/shm/trials.partial.jsonl").exists());
    } else {
        common::skip("mount point case: /dev/shm is absent");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
