//! One failure shape (issue 25, item 3): a failed trial of `experiment` carries the same
//! `solved`, `termination`, `error` and `failure` as `plan --json` writes for the very
//! same query (its start, goal and per-trial seed), so a user's reader handles both.

mod common;

use serde_json::Value;

use common::{fresh_dir, smoothpath};

#[test]
fn a_failed_trial_record_is_the_failed_plan_of_its_query() {
    let dir = fresh_dir("failure-shape");
    let out = dir.join("set");
    let o = out.to_str().unwrap();
    // Clutter at D_s = 0.05: about a quarter of the queries have no safe path.
    let base = ["--world", "clutter", "--safety", "0.05"];
    let mut args = vec!["experiment", "--trials", "24", "--no-sim", "--no-baseline"];
    args.extend(base);
    args.extend(["--out", o]);
    let r = smoothpath(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let records: Vec<Value> = std::fs::read_to_string(out.join("trials.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let failed: Vec<&Value> = records.iter().filter(|r| r["ok"] == false).collect();
    assert!(!failed.is_empty(), "no trial failed: pick a harder setting");
    for rec in &records {
        // Success and failure both say whether the query was solved and how it ended.
        assert_eq!(rec["solved"], rec["ok"], "trial {}", rec["trial"]);
        assert!(rec["termination"].is_string(), "trial {}", rec["trial"]);
    }
    for rec in failed.iter().take(3) {
        let point = |k: &str| format!("{},{}", rec[k][0], rec[k][1]);
        let (start, goal, seed) = (point("start"), point("goal"), rec["seed"].to_string());
        let json = dir.join(format!("plan-{}.json", rec["trial"]));
        let mut args = vec!["plan", "--start", &start, "--goal", &goal, "--seed", &seed];
        args.extend(base);
        args.extend(["--json", json.to_str().unwrap()]);
        let r = smoothpath(&args);
        assert_eq!(
            r.status.code(),
            Some(1),
            "trial {}: plan did not fail",
            rec["trial"]
        );
        let plan: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        for key in ["solved", "termination", "error", "failure"] {
            assert_eq!(plan[key], rec[key], "trial {}: `{key}`", rec["trial"]);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
