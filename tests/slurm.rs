//! `scripts/shards-slurm.sbatch` on a real Slurm cluster: one experiment as a 4-task job
//! array, merged by a job that depends on it, gives the tables of a single process byte
//! for byte; and a task cancelled mid-run (`scancel`, held after its first journaled chunk
//! by the test hook, so the moment is chosen, not timed) and re-submitted alone with
//! `--resume` gives them too.
//!
//! CI starts a one-node cluster (`scripts/slurm-local.sh start`) and sets
//! `SMOOTHPATH_REQUIRE_SLURM=1`; without a cluster the test SKIPs visibly.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use common::{fresh_dir, smoothpath, STABLE_TABLES};

const FLAGS: [&str; 4] = ["--trials", "400", "--seed", "5"];
const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/shards-slurm.sbatch");
const BIN: &str = env!("CARGO_BIN_EXE_smoothpath");

/// Whether a Slurm controller answers with an idle or busy node.
fn has_cluster() -> bool {
    Command::new("sinfo")
        .args(["-h", "-o", "%t"])
        .output()
        .is_ok_and(|o| {
            o.status.success() && {
                let s = String::from_utf8_lossy(&o.stdout);
                s.lines().any(|l| {
                    l.starts_with("idle") || l.starts_with("mix") || l.starts_with("alloc")
                })
            }
        })
}

/// `sbatch --parsable ARGS` → the job id.
fn sbatch(dir: &Path, env: &[(&str, &str)], args: &[&str]) -> String {
    let mut export = String::from("ALL");
    for (k, v) in env {
        export.push_str(&format!(",{k}={v}"));
    }
    let o = Command::new("sbatch")
        .current_dir(dir)
        .arg("--parsable")
        .arg(format!("--export={export}"))
        .arg(format!("--output={}/%x-%A_%a.log", dir.display()))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "sbatch {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout)
        .trim()
        .split(';')
        .next()
        .unwrap()
        .to_string()
}

/// Waits until none of `jobs` is queued or running (10 minutes at most).
fn wait_for(jobs: &[&str]) {
    let t0 = Instant::now();
    loop {
        let o = Command::new("squeue")
            .args(["-h", "-o", "%i %T", "-j", &jobs.join(",")])
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout);
        if out.trim().is_empty() {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(600),
            "jobs still queued after 10 min:\n{out}"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// The array of tasks 0–3 into `out`; returns its job id.
fn submit_array(dir: &Path, out: &Path, env: &[(&str, &str)]) -> String {
    let mut a = vec![
        "--array=0-3",
        "--cpus-per-task=1",
        SCRIPT,
        out.to_str().unwrap(),
    ];
    a.extend(FLAGS);
    sbatch(dir, env, &a)
}

fn submit_merge(dir: &Path, out: &Path, after: &str) -> String {
    let wrap = format!(
        "{BIN} merge --out {o} {o}/trials-shard-0-of-4.jsonl {o}/trials-shard-1-of-4.jsonl {o}/trials-shard-2-of-4.jsonl {o}/trials-shard-3-of-4.jsonl",
        o = out.display()
    );
    sbatch(
        dir,
        &[],
        &[
            &format!("--dependency=afterok:{after}"),
            "--job-name=smoothpath-merge",
            "--wrap",
            &wrap,
        ],
    )
}

fn same_tables(single: &Path, merged: &Path, what: &str) {
    for name in STABLE_TABLES {
        let a = std::fs::read(single.join(name)).unwrap();
        let b = std::fs::read(merged.join(name)).unwrap_or_else(|e| panic!("{what}: {name}: {e}"));
        assert!(a == b, "{what}: {name} differs from the single run's");
    }
}

fn logs(dir: &Path) -> String {
    let mut s = String::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "log") {
            s += &format!(
                "== {}\n{}",
                e.path().display(),
                std::fs::read_to_string(e.path()).unwrap_or_default()
            );
        }
    }
    s
}

#[test]
fn a_slurm_job_array_and_a_cancelled_resubmitted_task_merge_to_the_single_run() {
    if !has_cluster() {
        assert!(
            std::env::var_os("SMOOTHPATH_REQUIRE_SLURM").is_none(),
            "SMOOTHPATH_REQUIRE_SLURM is set but no Slurm cluster answers `sinfo`"
        );
        common::skip("no Slurm cluster answers `sinfo` (bash scripts/slurm-local.sh start)");
        return;
    }
    let root = fresh_dir("slurm");
    let single = root.join("single");
    let mut a = vec!["experiment", "--out", single.to_str().unwrap()];
    a.extend(FLAGS);
    let r = smoothpath(&a);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));

    // 1. The array, then the merge after it.
    let out = root.join("array");
    let array = submit_array(&root, &out, &[("SMOOTHPATH", BIN)]);
    let merge = submit_merge(&root, &out, &array);
    wait_for(&[&array, &merge]);
    assert!(
        out.join("tables.md").exists(),
        "no merged tables:\n{}",
        logs(&root)
    );
    same_tables(&single, &out, "array + merge");

    // 2. Task 2 held after its first journaled chunk (64 of its 100 trials), cancelled
    //    there, re-submitted alone with --resume, then merged.
    let out2 = root.join("cancelled");
    let release: PathBuf = root.join("release");
    let wrapper = root.join("held.sh");
    std::fs::write(
        &wrapper,
        format!(
            "#!/bin/sh\nif [ \"$SLURM_ARRAY_TASK_ID\" = 2 ]; then export SMOOTHPATH_TEST_HOOK=chunk-journaled:pause={}; fi\nexec {BIN} \"$@\"\n",
            release.display()
        ),
    )
    .unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&wrapper, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let array = submit_array(&root, &out2, &[("SMOOTHPATH", wrapper.to_str().unwrap())]);
    let reached = root.join("release.reached");
    let t0 = Instant::now();
    while !reached.exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "task 2 never reached the hold:\n{}",
            logs(&root)
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let o = Command::new("scancel")
        .arg(format!("{array}_2"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    wait_for(&[&array]);
    assert!(
        !out2.join("trials-shard-2-of-4.jsonl").exists(),
        "the cancelled shard finished"
    );
    let journal = std::fs::read_dir(&out2)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| {
            p.to_string_lossy().contains("shard-2-of-4") && p.to_string_lossy().contains("partial")
        })
        .unwrap_or_else(|| panic!("no journal of shard 2 in {}", out2.display()));
    let kept = std::fs::read_to_string(&journal).unwrap().lines().count();
    assert_eq!(
        kept, 64,
        "the hold comes after the first chunk of 64 trials"
    );
    let mut a = vec![
        "--array=2",
        "--cpus-per-task=1",
        SCRIPT,
        out2.to_str().unwrap(),
    ];
    a.extend(FLAGS);
    a.push("--resume");
    let again = sbatch(&root, &[("SMOOTHPATH", BIN), ("SHARDS", "4")], &a);
    let merge = submit_merge(&root, &out2, &again);
    wait_for(&[&again, &merge]);
    assert!(
        out2.join("tables.md").exists(),
        "no merged tables:\n{}",
        logs(&root)
    );
    same_tables(&single, &out2, "cancelled, resumed + merge");
    let log = logs(&root);
    assert!(
        log.contains("resuming: 64 of 100 trials already in"),
        "the re-submitted task did not resume:\n{log}"
    );
}
