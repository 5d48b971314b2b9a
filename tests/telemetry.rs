//! `simulate --telemetry`: one row per step and run whose columns agree with the run's
//! own report, computed independently here from the rows.

mod common;

use common::{fresh_dir, smoothpath, TRIAL0_SIMULATE as ARGS};
use serde_json::Value;

#[test]
fn telemetry_rows_agree_with_the_runs() {
    let dir = fresh_dir("telemetry");
    let (csv, json, tj) = (dir.join("t.csv"), dir.join("r.json"), dir.join("t.json"));
    let mut args = ARGS.to_vec();
    args.extend([
        "--telemetry",
        csv.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    let out = smoothpath(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let mut touched = 0;
    for run in report["runs"].as_array().unwrap() {
        let name = run["path"].as_str().unwrap();
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == name).collect();
        let num = |r: &Vec<&str>, c: &str| r[col(c)].parse::<f64>().unwrap();
        assert_eq!(
            mine.len() as u64,
            run["steps"].as_u64().unwrap() + 1,
            "{name}"
        );
        // The clearance column's minimum is the run's minimum clearance (rows are
        // rounded to 1e-6).
        let min = mine
            .iter()
            .map(|r| num(r, "clearance"))
            .fold(f64::INFINITY, f64::min);
        let want = run["min_clearance"].as_f64().unwrap();
        assert!((min - want).abs() <= 1e-6, "{name}: {min} vs {want}");
        // Contact starts counted from the flags are the run's contacts.
        let flags: Vec<bool> = mine.iter().map(|r| num(r, "in_contact") == 1.0).collect();
        let starts = (0..flags.len())
            .filter(|&k| flags[k] && (k == 0 || !flags[k - 1]))
            .count();
        assert_eq!(starts as u64, run["contacts"].as_u64().unwrap(), "{name}");
        touched += (starts > 0) as usize;
        // Time steps by dt; progress never goes back; speed is |v|.
        let dt = run["dt"].as_f64().unwrap();
        for (k, r) in mine.iter().enumerate() {
            assert!((num(r, "t") - k as f64 * dt).abs() < 1e-6);
            let v = num(r, "vx").hypot(num(r, "vy"));
            assert!((num(r, "speed") - v).abs() < 3e-6, "{name} row {k}");
            if k > 0 {
                assert!(num(r, "progress") >= num(mine[k - 1], "progress"));
            }
        }
        // The distance the rows drive is the run's distance driven.
        let driven: f64 = mine
            .windows(2)
            .map(|w| (num(w[1], "x") - num(w[0], "x")).hypot(num(w[1], "y") - num(w[0], "y")))
            .sum();
        let want = run["distance_driven"].as_f64().unwrap();
        assert!(
            (driven - want).abs() < 1e-3 * want.max(1.0),
            "{name}: {driven} vs {want}"
        );
    }
    assert!(touched >= 1, "the query was chosen for a contact");

    // The JSON form holds the same columns.
    let mut args = ARGS.to_vec();
    args.extend(["--telemetry", tj.to_str().unwrap()]);
    assert!(smoothpath(&args).status.success());
    let t: Value = serde_json::from_slice(&std::fs::read(&tj).unwrap()).unwrap();
    let runs = t["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    let n = rows.iter().filter(|r| r[0] == "raw").count();
    assert_eq!(runs[0]["path"], "raw");
    assert_eq!(runs[0]["clearance"].as_array().unwrap().len(), n);

    // Both to stdout is a usage error before any work.
    let mut args = ARGS.to_vec();
    args.extend(["--telemetry", "-", "--json", "-"]);
    let out = smoothpath(&args);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--telemetry -"));
}

#[test]
fn run_json_has_no_f32_noise() {
    let dir = fresh_dir("telemetry-noise");
    let json = dir.join("r.json");
    let mut args = ARGS.to_vec();
    args.extend(["--json", json.to_str().unwrap()]);
    assert!(smoothpath(&args).status.success());
    let text = std::fs::read_to_string(&json).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let mut n = 0;
    for run in v["runs"].as_array().unwrap() {
        let poses = run["trajectory"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|p| p.as_array().unwrap());
        for x in poses.chain(run["min_clearance_pose"].as_array().unwrap()) {
            // The f32 pose is written to 1e-6, not with digits it does not have.
            let s = x.to_string();
            let decimals = s.split_once('.').map_or(0, |(_, d)| d.len());
            assert!(decimals <= 6, "{s} in {}", run["path"]);
            n += 1;
        }
    }
    assert!(n > 1000, "{n} values checked");
}
