//! `experiment --ompl-log`: the log is read by OMPL's own reader
//! (`ompl.tools.readBenchmarkLog`, what `ompl_benchmark_statistics.py` calls; the OMPL
//! Python package from PyPI) into the Planner Arena database, and the database holds the
//! trials' own numbers. CI installs the package and sets SMOOTHPATH_REQUIRE_OMPL=1; where
//! it is absent the reader test skips, and the format test still compares the log line
//! by line with `tests/fixtures/ompl_accepted.log`, a log the real script accepted.

mod common;

use std::path::Path;
use std::process::Command;

use common::{fresh_dir, smoothpath};
use serde_json::Value;

fn has_ompl() -> bool {
    Command::new("python3")
        .args(["-c", "from ompl.tools import readBenchmarkLog"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Runs a 4-trial safety experiment with its OMPL log; returns (out dir, log).
fn experiment(name: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let d = fresh_dir(name);
    let (out, log) = (d.join("set"), d.join("bench.log"));
    let r = smoothpath(&[
        "experiment",
        "--trials",
        "4",
        "--safety",
        "0.05",
        "--out",
        out.to_str().unwrap(),
        "--ompl-log",
        log.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    (out, log)
}

/// Rows of `sql` on the database `db`, through Python's sqlite3, as JSON.
fn query(db: &Path, sql: &str) -> Value {
    let script = format!(
        "import json, sqlite3; c = sqlite3.connect({:?}); print(json.dumps(c.execute({sql:?}).fetchall()))",
        db.to_str().unwrap()
    );
    let o = Command::new("python3")
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn ompls_reader_loads_the_log_with_the_trials_numbers() {
    if !has_ompl() {
        assert!(
            std::env::var_os("SMOOTHPATH_REQUIRE_OMPL").is_none(),
            "SMOOTHPATH_REQUIRE_OMPL is set but `from ompl.tools import readBenchmarkLog` fails"
        );
        common::skip("the OMPL Python package is not installed (pip install ompl)");
        return;
    }
    let (out, log) = experiment("ompl-reader");
    let db = log.with_extension("db");
    // What ompl_benchmark_statistics.py does with a log: read it, then compute its views.
    let script = format!(
        "from ompl.tools import readBenchmarkLog, computeViews\nreadBenchmarkLog({0:?}, [{1:?}], False)\ncomputeViews({0:?}, False)",
        db.to_str().unwrap(),
        log.to_str().unwrap()
    );
    let o = Command::new("python3")
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let planners = query(&db, "SELECT name FROM plannerConfigs ORDER BY id");
    let names: Vec<&str> = planners
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r[0].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "smoothpath_safety_pure-pursuit_raw",
            "smoothpath_safety_pure-pursuit",
            "smoothpath_paper_pure-pursuit_raw",
            "smoothpath_paper_pure-pursuit",
        ]
    );
    let best = query(&db, "SELECT COUNT(*) FROM bestPlannerConfigs");
    assert_eq!(best[0][0], 4, "Planner Arena's view has every planner");

    // The smoothed planners' rows are the records' numbers, trial by trial.
    let records: Vec<Value> = std::fs::read_to_string(out.join("trials.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    for (planner, pick) in [(2, None), (4, Some("paper"))] {
        let rows = query(
            &db,
            &format!(
                "SELECT trial, solved, valid, solution_length, solution_clearance, physics_contacts, physics_min_clearance, seed FROM runs WHERE plannerid = {planner} ORDER BY trial"
            ),
        );
        let rows = rows.as_array().unwrap();
        assert_eq!(rows.len(), 4);
        for (row, rec) in rows.iter().zip(&records) {
            let rec = pick.map_or(rec, |k| &rec[k]);
            let close = |a: &Value, b: &Value| match (a.as_f64(), b.as_f64()) {
                (Some(a), Some(b)) => (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                _ => a.is_null() && b.is_null(),
            };
            assert_eq!(row[0], rec["trial"]);
            assert_eq!(row[1], i64::from(rec["ok"].as_bool().unwrap()));
            assert_eq!(
                row[2],
                i64::from(rec["metrics"]["isPathValid"].as_bool().unwrap())
            );
            assert!(close(&row[3], &rec["metrics"]["pathLength"]), "{row}");
            assert!(close(&row[4], &rec["metrics"]["clearance"]), "{row}");
            let smoothed = rec["runs"]
                .as_array()
                .and_then(|r| r.iter().find(|r| r["path"] == "smoothed"));
            match smoothed {
                Some(run) => {
                    assert_eq!(row[5], run["contacts"]);
                    assert!(close(&row[6], &run["min_clearance"]), "{row}");
                }
                None => assert!(row[5].is_null() && row[6].is_null(), "{row}"),
            }
            assert_eq!(row[7].as_str().unwrap(), rec["seed"].to_string());
        }
    }
}

/// A line's shape: numbers and the free-text fields masked.
fn shape(line: &str) -> String {
    if line.starts_with("Running on ") || line.starts_with("Starting at ") {
        return line
            .split_whitespace()
            .take(2)
            .collect::<Vec<_>>()
            .join(" ");
    }
    line.split(' ')
        .map(|tok| {
            let t = tok.trim_end_matches(';');
            if t.parse::<f64>().is_ok()
                || t == "nan"
                || t.chars().all(|c| c.is_ascii_hexdigit()) && t.len() == 16
            {
                tok.replace(t, "#")
            } else {
                tok.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The log without the free text between `<<<|` and `|>>>`.
fn shapes(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for l in text.lines() {
        match l {
            "<<<|" => inside = true,
            "|>>>" => inside = false,
            _ if inside => continue,
            _ => {}
        }
        out.push(shape(l));
    }
    out
}

#[test]
fn the_log_keeps_the_format_the_real_script_accepted() {
    let (_, log) = experiment("ompl-format");
    let fixture = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/ompl_accepted.log"
    );
    let want = shapes(&std::fs::read_to_string(fixture).unwrap());
    let got = shapes(&std::fs::read_to_string(&log).unwrap());
    // The fixture has 3 runs per planner, this log 4: compare the run lines' shape once.
    let dedup = |v: Vec<String>| {
        let mut v = v;
        v.dedup();
        v
    };
    assert_eq!(dedup(got), dedup(want));
}
