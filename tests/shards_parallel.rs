//! `scripts/shards-parallel.sh`: one experiment as shards run by GNU parallel, then
//! merged, gives the tables of a single process byte for byte. CI installs GNU parallel
//! and sets SMOOTHPATH_REQUIRE_PARALLEL=1, so there the test cannot skip.

mod common;

use std::process::Command;

use common::{fresh_dir, smoothpath, STABLE_TABLES};

fn has_parallel() -> bool {
    Command::new("parallel")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Markdown tables without their `Command:` line (the commands differ by design).
fn without_command(text: &str) -> String {
    text.lines()
        .filter(|l| !l.starts_with("Command: "))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn gnu_parallel_shards_merge_to_the_single_process_tables() {
    if !has_parallel() {
        assert!(
            std::env::var_os("SMOOTHPATH_REQUIRE_PARALLEL").is_none(),
            "SMOOTHPATH_REQUIRE_PARALLEL is set but GNU parallel is not installed"
        );
        common::skip("GNU parallel is not installed (apt install parallel)");
        return;
    }
    let root = fresh_dir("shards-parallel");
    let (single, sharded) = (root.join("single"), root.join("sharded"));
    let flags = ["--trials", "24", "--seed", "5"];
    let mut a = vec!["experiment", "--out", single.to_str().unwrap()];
    a.extend(flags);
    let r = smoothpath(&a);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/shards-parallel.sh");
    let r = Command::new("bash")
        .arg(script)
        .args(["4", sharded.to_str().unwrap()])
        .args(flags)
        .env("SMOOTHPATH", env!("CARGO_BIN_EXE_smoothpath"))
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for i in 0..4 {
        assert!(sharded
            .join(format!("trials-shard-{i}-of-4.jsonl"))
            .exists());
    }
    let read = |d: &std::path::Path, n: &str| std::fs::read(d.join(n)).unwrap();
    for name in STABLE_TABLES {
        assert!(
            read(&single, name) == read(&sharded, name),
            "{name} differs between the single run and the merged shards"
        );
    }
    let md = |d| without_command(&String::from_utf8(read(d, "tables.md")).unwrap());
    assert_eq!(md(&single), md(&sharded));
    // The merged records are the single run's, trial by trial, timings aside.
    let trials = |d| -> Vec<serde_json::Value> {
        String::from_utf8(read(d, "trials.jsonl"))
            .unwrap()
            .lines()
            .map(|l| {
                let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
                v["timing_us"] = serde_json::Value::Null;
                v["metrics"]["executionTime"] = serde_json::Value::Null;
                v
            })
            .collect()
    };
    assert_eq!(trials(&single), trials(&sharded));
}
