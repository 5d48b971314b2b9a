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

/// A safety failure after the SE(2) fallback keeps both causes as typed errors: the disc
/// rounds' (`primary`) and the fallback's (`fallback`), whose messages are exactly the
/// parts of the error text (issue 25, item 6). The query is trial 11 of the committed
/// `results/real_maps/hospital` set, whose table row has this very text.
#[test]
fn an_unsafe_failure_keeps_its_primary_and_fallback_causes() {
    let Some(maps) = common::shared_maps() else {
        return;
    };
    let dir = fresh_dir("failure-causes");
    let json = dir.join("plan.json");
    let yaml = maps.join("ros/hospital.yaml");
    let r = smoothpath(&[
        "plan",
        "--world",
        yaml.to_str().unwrap(),
        "--start",
        "7.773244305905911,10.25796407145818",
        "--goal=-13.118607922610199,16.647491928640395",
        "--seed",
        "453629437536120477",
        "--safety",
        "0.05",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let failure: smoothpath::plan::PlanError =
        serde_json::from_value(v["failure"].clone()).unwrap();
    let smoothpath::plan::PlanError::Unsafe {
        primary: Some(primary),
        fallback: Some(fallback),
        ..
    } = &failure
    else {
        panic!("not an unsafe failure with both causes: {}", v["failure"]);
    };
    let smoothpath::plan::PlanError::Unsafe { reason: first, .. } = primary.as_ref() else {
        panic!("primary cause: {primary:?}");
    };
    assert!(matches!(
        **fallback,
        smoothpath::plan::PlanError::Se2Budget(_)
    ));
    assert_eq!(
        v["error"].as_str().unwrap(),
        format!("no path keeps the safety distance: {first}; the SE(2) fallback: {fallback}")
    );
    // The chain a caller walks with `Error::source`.
    let source = std::error::Error::source(&failure).map(|s| s.to_string());
    assert_eq!(source, Some(primary.to_string()));
    assert_eq!(v["termination"], "failed");
    let _ = std::fs::remove_dir_all(&dir);
}
