//! The command line as users' scripts call it: JSON contracts, exit codes, bad input.

use std::process::Command;

use serde_json::Value;

fn smoothpath(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_smoothpath"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs `experiment ARGS --out DIR`, asserts success and returns its `experiment.json`.
fn experiment_json(args: &[&str], dir: &std::path::Path) -> Value {
    let mut all = vec!["experiment"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    let out = smoothpath(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&std::fs::read(dir.join("experiment.json")).unwrap()).unwrap()
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("smoothpath-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn plan_json_contract() {
    let out = smoothpath(&[
        "plan", "--start", "1,3", "--goal", "8,8", "--seed", "5", "--json", "-",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["world"], "paper_office");
    assert_eq!(v["resolution"], 0.02);
    assert_eq!(v["seed"], 5);
    assert_eq!(v["start"], serde_json::json!([1.0, 3.0]));
    let p = &v["params"];
    assert_eq!(p["inflation"]["shape"], "square");
    assert_eq!(p["inflation"]["width_cells"], 15);
    assert_eq!(p["step"], 0.4);
    assert_eq!(p["threshold"], 0.4);
    // `plan`'s budget: the field's iteration cap and a time limit (the experiment keeps
    // the paper's k = 10000, see `experiment_keeps_the_papers_budget`).
    assert_eq!(p["max_iterations"], 1_000_000);
    assert_eq!(p["time_limit"], 30.0);
    assert_eq!(v["termination"], "solved");
    assert_eq!(v["solved"], true);
    assert_eq!(p["rdp_tolerance"], 0.03);
    assert_eq!(p["t_interval"], serde_json::json!([0.0, 5.0]));
    assert_eq!(p["samples"], 501);
    let raw = v["raw"]["points"].as_array().unwrap();
    assert_eq!(raw.first().unwrap(), &serde_json::json!([1.0, 3.0]));
    assert_eq!(raw.last().unwrap(), &serde_json::json!([8.0, 8.0]));
    // Lengths recomputed from the points agree to 1e-6.
    for key in ["raw", "pruned", "smoothed"] {
        let pts = v[key]["points"].as_array().unwrap();
        let len: f64 = pts
            .windows(2)
            .map(|w| {
                let (a, b) = (&w[0], &w[1]);
                let dx = b[0].as_f64().unwrap() - a[0].as_f64().unwrap();
                let dy = b[1].as_f64().unwrap() - a[1].as_f64().unwrap();
                dx.hypot(dy)
            })
            .sum();
        assert!(
            (len - v[key]["length"].as_f64().unwrap()).abs() < 1e-6,
            "{key}"
        );
    }
    assert_eq!(v["smoothed"]["points"].as_array().unwrap().len(), 501);
    assert!(v["smoothed"]["collision_free"].as_bool().unwrap());
    assert!(v["smoothed"]["repair_rounds"].is_u64());
    assert!(v["control"]["points"].as_array().unwrap().len() >= 4);
    for k in ["inflate", "plan", "prune", "smooth", "total"] {
        assert!(v["timing_us"][k].is_f64(), "timing_us.{k}");
    }
}

/// Cox–de Boor basis N_{i,k}(t) on `knots` (half-open spans), written from the
/// definition as the independent oracle of the crate's B-spline.
fn cox_de_boor(knots: &[f64], i: usize, k: usize, t: f64) -> f64 {
    if k == 0 {
        return if knots[i] <= t && t < knots[i + 1] {
            1.0
        } else {
            0.0
        };
    }
    let term = |num: f64, den: f64, n: f64| if den == 0.0 { 0.0 } else { num / den * n };
    term(
        t - knots[i],
        knots[i + k] - knots[i],
        cox_de_boor(knots, i, k - 1, t),
    ) + term(
        knots[i + k + 1] - t,
        knots[i + k + 1] - knots[i + 1],
        cox_de_boor(knots, i + 1, k - 1, t),
    )
}

/// The clamped uniform cubic B-spline of `ctrl` over [0, 5] at `t` (MATLAB
/// `bsplinepolytraj`'s knots: four-fold ends, n − 3 equal spans).
fn de_boor_reference(ctrl: &[[f64; 2]], t: f64) -> [f64; 2] {
    let n = ctrl.len();
    let spans = (n - 3) as f64;
    let mut knots = vec![0.0; 4];
    knots.extend((1..n - 3).map(|k| 5.0 * k as f64 / spans));
    knots.extend([5.0; 4]);
    if t >= 5.0 {
        return ctrl[n - 1];
    }
    let mut p = [0.0, 0.0];
    for (i, c) in ctrl.iter().enumerate() {
        let b = cox_de_boor(&knots, i, 3, t);
        p[0] += b * c[0];
        p[1] += b * c[1];
    }
    p
}

#[test]
fn smoothed_samples_are_the_b_spline_of_the_control_points() {
    // By hand first: four control points make one Bézier span, whose mid-point is
    // (P0 + 3 P1 + 3 P2 + P3) / 8.
    let quad = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]];
    let mid = de_boor_reference(&quad, 2.5);
    assert!(
        (mid[0] - 2.0).abs() < 1e-12 && (mid[1] - 1.5).abs() < 1e-12,
        "{mid:?}"
    );
    let out = smoothpath(&[
        "plan", "--start", "0.5,0.5", "--goal", "9,5.8", "--json", "-",
    ]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let ctrl: Vec<[f64; 2]> = serde_json::from_value(v["control"]["points"].clone()).unwrap();
    let samples: Vec<[f64; 2]> = serde_json::from_value(v["smoothed"]["points"].clone()).unwrap();
    assert!(ctrl.len() > 4, "a multi-span spline");
    assert_eq!(samples.len(), 501, "t = 0, 0.01, …, 5");
    let mut worst: f64 = 0.0;
    for (k, s) in samples.iter().enumerate() {
        let r = de_boor_reference(&ctrl, 5.0 * k as f64 / 500.0);
        worst = worst.max((s[0] - r[0]).abs()).max((s[1] - r[1]).abs());
    }
    assert!(
        worst < 1e-12,
        "samples differ from the Cox–de Boor curve by {worst} m"
    );
}

#[test]
fn negative_coordinates_parse() {
    let out = smoothpath(&["plan", "--start", "-3.2,1.5", "--goal", "8,8"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("start (-3.2, 1.5) is outside the map"),
        "{err}"
    );
}

#[test]
fn bad_input_exit_codes() {
    // Usage error: exit 2.
    let out = smoothpath(&["plan", "--start", "1;3", "--goal", "8,8"]);
    assert_eq!(out.status.code(), Some(2));
    // Missing world file: exit 1, names the file.
    let out = smoothpath(&[
        "plan",
        "--world",
        "/nonexistent/w.yaml",
        "--start",
        "1,3",
        "--goal",
        "8,8",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/w.yaml"));
    // Bad flag value: exit 1, names the flag.
    let out = smoothpath(&["plan", "--step", "-1", "--start", "1,3", "--goal", "8,8"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--step"));
    // Start in an obstacle.
    let out = smoothpath(&["plan", "--start", "0.05,0.05", "--goal", "8,8"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("inflated obstacle"));
}

#[test]
fn bad_yaml_names_file_and_field() {
    let d = tmpdir("yaml");
    let y = d.join("w.yaml");
    std::fs::write(&y, "image: w.png\nresolution: -0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
    let out = smoothpath(&[
        "plan",
        "--world",
        y.to_str().unwrap(),
        "--start",
        "1,1",
        "--goal",
        "2,2",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("w.yaml") && err.contains("resolution") && err.contains("-0.05"),
        "{err}"
    );
}

#[test]
fn experiment_writes_tables_and_repeats_trials() {
    let d = tmpdir("exp");
    let out = smoothpath(&[
        "experiment",
        "--trials",
        "4",
        "--seed",
        "3",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "table2.md",
        "table2.csv",
        "table3.md",
        "table3.csv",
        "experiment.json",
        "figure3.png",
        "tables.md",
    ] {
        assert!(d.join(f).is_file(), "{f}");
    }
    let v: Value =
        serde_json::from_slice(&std::fs::read(d.join("experiment.json")).unwrap()).unwrap();
    let t = &v["trials"][2];
    assert_eq!(t["trial"], 2);
    // `plan --seed` with the recorded seed repeats the trial exactly.
    let fmt = |p: &Value| format!("{},{}", p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
    let seed = t["seed"].as_u64().unwrap().to_string();
    let (s, g) = (fmt(&t["start"]), fmt(&t["goal"]));
    let out = smoothpath(&[
        "plan", "--start", &s, "--goal", &g, "--seed", &seed, "--json", "-",
    ]);
    let p: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(p["smoothed"]["points"], t["smoothed"]["points"]);
    assert_eq!(p["raw"]["points"], t["raw"]["points"]);
}

#[test]
fn experiment_is_identical_for_any_thread_count() {
    let (a, b) = (tmpdir("t1"), tmpdir("t2"));
    for (d, threads) in [(&a, "1"), (&b, "2")] {
        let out = smoothpath(&[
            "experiment",
            "--trials",
            "12",
            "--threads",
            threads,
            "--out",
            d.to_str().unwrap(),
        ]);
        assert!(out.status.success());
    }
    let strip = |d: &std::path::Path| {
        let mut v: Value =
            serde_json::from_slice(&std::fs::read(d.join("experiment.json")).unwrap()).unwrap();
        for t in v["trials"].as_array_mut().unwrap() {
            t.as_object_mut().unwrap().remove("timing_us");
            t["metrics"]
                .as_object_mut()
                .unwrap()
                .remove("executionTime");
        }
        v.as_object_mut().unwrap().remove("command");
        v
    };
    assert!(
        strip(&a) == strip(&b),
        "experiment.json differs between 1 and 2 threads"
    );
    assert_eq!(
        std::fs::read(a.join("table2.csv")).unwrap(),
        std::fs::read(b.join("table2.csv")).unwrap()
    );
}

#[test]
fn pairs_file_is_used() {
    let d = tmpdir("pairs");
    let f = d.join("pairs.json");
    std::fs::write(&f, r#"{"pairs": [{"start": [1, 3], "goal": [8, 8], "note": "x"}, {"start": [2, 2], "goal": [9, 5]}]}"#).unwrap();
    let out = smoothpath(&[
        "experiment",
        "--pairs",
        f.to_str().unwrap(),
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value =
        serde_json::from_slice(&std::fs::read(d.join("experiment.json")).unwrap()).unwrap();
    assert_eq!(v["trials"].as_array().unwrap().len(), 2);
    assert_eq!(v["trials"][1]["goal"], serde_json::json!([9.0, 5.0]));
    std::fs::write(&f, "{\"pairs\": 3}").unwrap();
    let out = smoothpath(&[
        "experiment",
        "--pairs",
        f.to_str().unwrap(),
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("pairs.json"));
}

#[test]
fn simulate_json_contract_three_rows() {
    let out = smoothpath(&[
        "simulate",
        "--world",
        "paper_office",
        "--start",
        "1,3",
        "--goal",
        "8,8",
        "--seed",
        "2",
        "--json",
        "-",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["robot"]["length"], 0.5);
    assert_eq!(v["robot"]["width"], 0.3);
    assert_eq!(v["plan"]["world"], "paper_office");
    let runs = v["runs"].as_array().unwrap();
    let names: Vec<&str> = runs.iter().map(|r| r["path"].as_str().unwrap()).collect();
    assert_eq!(names, ["raw", "pruned", "smoothed"]);
    for r in runs {
        for key in ["stalled", "reached_goal"] {
            assert!(r[key].is_boolean(), "{key}");
        }
        for key in ["contacts", "contact_steps"] {
            assert!(r[key].is_u64(), "{key}");
        }
        for key in [
            "max_penetration",
            "min_clearance",
            "duration",
            "dt",
            "max_tracking_error",
        ] {
            assert!(r[key].is_f64(), "{key}");
        }
        assert_eq!(r["start"], serde_json::json!([1.0, 3.0]));
        assert_eq!(r["goal"], serde_json::json!([8.0, 8.0]));
        let traj = r["trajectory"].as_array().unwrap();
        assert_eq!(traj.len() as u64, r["steps"].as_u64().unwrap() + 1);
        assert_eq!(traj[0].as_array().unwrap().len(), 4);
    }
    // The human summary goes to stderr when the JSON goes to stdout.
    assert!(String::from_utf8_lossy(&out.stderr).contains("smoothed"));
}

#[test]
fn simulate_path_file_csv_and_plan_json() {
    let d = tmpdir("pathfile");
    let csv = d.join("p.csv");
    std::fs::write(&csv, "x,y\n1.0,3.0\n2.2,3.0\n").unwrap();
    let out = smoothpath(&[
        "simulate",
        "--path-file",
        csv.to_str().unwrap(),
        "--json",
        "-",
        "--png",
        d.join("s.png").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["runs"][0]["path"], "file");
    assert_eq!(v["runs"][0]["reached_goal"], true);
    assert!(d.join("s.png").is_file());
    // A plan JSON as path file, choosing one path.
    let plan = d.join("plan.json");
    let out = smoothpath(&[
        "plan",
        "--start",
        "1,3",
        "--goal",
        "8,8",
        "--json",
        plan.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let out = smoothpath(&[
        "simulate",
        "--path-file",
        plan.to_str().unwrap(),
        "--paths",
        "smoothed",
        "--json",
        "-",
    ]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["runs"].as_array().unwrap().len(), 1);
    assert_eq!(v["runs"][0]["path"], "smoothed");
    // A bad CSV line names the file and the line.
    std::fs::write(&csv, "1,1\n2;2\n").unwrap();
    let out = smoothpath(&["simulate", "--path-file", csv.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("p.csv") && err.contains("line 2"), "{err}");
}

#[test]
fn experiment_has_physics_columns() {
    let d = tmpdir("expsim");
    let out = smoothpath(&["experiment", "--trials", "3", "--out", d.to_str().unwrap()]);
    assert!(out.status.success());
    let md = std::fs::read_to_string(d.join("tables.md")).unwrap();
    assert!(md.contains("Smoothed min clearance"));
    let v: Value =
        serde_json::from_slice(&std::fs::read(d.join("experiment.json")).unwrap()).unwrap();
    let runs = v["trials"][0]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert!(
        runs[0].get("trajectory").is_none(),
        "no trajectories unless --trajectories"
    );
    let out = smoothpath(&[
        "experiment",
        "--trials",
        "1",
        "--trajectories",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let v: Value =
        serde_json::from_slice(&std::fs::read(d.join("experiment.json")).unwrap()).unwrap();
    assert!(v["trials"][0]["runs"][0]["trajectory"].is_array());
}

#[test]
fn shards_merge_to_the_unsharded_result() {
    let (full, parts, merged) = (tmpdir("full"), tmpdir("parts"), tmpdir("merged"));
    let base = ["experiment", "--trials", "7", "--seed", "4", "--no-sim"];
    let out = smoothpath(&[&base[..], &["--out", full.to_str().unwrap()]].concat());
    assert!(out.status.success());
    for shard in ["0/3", "1/3", "2/3"] {
        let out = smoothpath(
            &[
                &base[..],
                &["--shard", shard, "--out", parts.to_str().unwrap()],
            ]
            .concat(),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let files: Vec<String> = (0..3)
        .map(|i| {
            parts
                .join(format!("trials-shard-{i}-of-3.jsonl"))
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let mut args = vec!["merge", "--out", merged.to_str().unwrap()];
    args.extend(files.iter().map(String::as_str));
    let out = smoothpath(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let strip = |d: &std::path::Path| {
        let text = std::fs::read_to_string(d.join("trials.jsonl")).unwrap();
        text.lines()
            .map(|l| {
                let mut v: Value = serde_json::from_str(l).unwrap();
                v.as_object_mut().unwrap().remove("timing_us");
                v["metrics"]
                    .as_object_mut()
                    .unwrap()
                    .remove("executionTime");
                v
            })
            .collect::<Vec<_>>()
    };
    assert!(
        strip(&full) == strip(&merged),
        "merged trials differ from the unsharded run"
    );
    assert_eq!(
        std::fs::read(full.join("table2.csv")).unwrap(),
        std::fs::read(merged.join("table2.csv")).unwrap()
    );
    // A missing shard is a gap; a repeated one a duplicate.
    let out = smoothpath(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        &files[0],
        &files[2],
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing"));
    let out = smoothpath(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        &files[0],
        &files[1],
        &files[2],
        &files[1],
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("more than once"));
}

#[test]
fn safety_experiment_compares_side_by_side() {
    let d = tmpdir("safety");
    let v = experiment_json(&["--trials", "6", "--safety", "0.05"], &d);
    let cmp = v["comparison"].as_array().unwrap();
    assert_eq!(cmp[0]["pipeline"], "paper");
    assert_eq!(cmp[1]["pipeline"], "safety");
    assert_eq!(cmp[1]["violations"], 0);
    let t = &v["trials"][0];
    assert!(
        t["paper"].is_object(),
        "each trial carries the paper pipeline's record"
    );
    assert!(std::fs::read_to_string(d.join("comparison.md"))
        .unwrap()
        .contains("| safety |"));
    // plan --safety reports the safety stage; plain plan does not.
    let out = smoothpath(&[
        "plan", "--start", "1,3", "--goal", "8,8", "--safety", "0.05", "--json", "-",
    ]);
    let p: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(p["params"]["inflation"]["shape"], "disc");
    assert!(p["safety"]["met"].is_boolean());
    let out = smoothpath(&["plan", "--start", "1,3", "--goal", "8,8", "--json", "-"]);
    let p: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(p.get("safety").is_none());
    let out = smoothpath(&["plan", "--start", "1,3", "--goal", "8,8", "--safety", "-1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--safety"));
    assert_eq!(p["planner"], "rrt-connect");
}

#[test]
fn no_baseline_drops_the_paper_side_and_needs_safety() {
    let d = tmpdir("no-baseline");
    let v = experiment_json(&["--trials", "3", "--safety", "0.05", "--no-baseline"], &d);
    let trials = v["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 3);
    assert!(trials.iter().all(|t| t.get("paper").is_none()));
    let cmp = v["comparison"].as_array().unwrap();
    assert_eq!(cmp.len(), 1, "the safety row alone, no empty paper row");
    assert_eq!(cmp[0]["pipeline"], "safety");
    // Without the safety pipeline there is nothing to drop: a usage error.
    let out = smoothpath(&["experiment", "--trials", "1", "--no-baseline"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--safety"));
}

#[test]
fn broken_limits_exit_3_naming_the_run_value_and_limit() {
    // A straight 1.2 m drive in open space keeps about 0.45 m: 10 m cannot be met.
    let d = tmpdir("limits");
    let csv = d.join("p.csv");
    std::fs::write(&csv, "x,y\n1,3\n2.2,3\n").unwrap();
    let csv = csv.to_str().unwrap();
    let out = smoothpath(&["simulate", "--path-file", csv, "--require-clearance", "10"]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("`file`") && err.contains("required 10000.0 mm"),
        "{err}"
    );
    // The same run within its limits passes.
    let out = smoothpath(&[
        "simulate",
        "--path-file",
        csv,
        "--require-clearance",
        "0.05",
        "--max-contacts",
        "0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A path straight into the outer wall (its end on the map edge): contacts break
    // --max-contacts 0.
    std::fs::write(d.join("w.csv"), "0.5,3\n0,3\n").unwrap();
    let out = smoothpath(&[
        "simulate",
        "--path-file",
        d.join("w.csv").to_str().unwrap(),
        "--max-contacts",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("contacts > allowed 0"));
    // experiment: the smoothed runs of the reported successes.
    let out = smoothpath(&[
        "experiment",
        "--trials",
        "2",
        "--out",
        d.join("e").to_str().unwrap(),
        "--require-clearance",
        "10",
    ]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("trial 0 smoothed"));
}

#[test]
fn pure_pursuit_is_the_default_controller_and_is_recorded() {
    let out = smoothpath(&[
        "simulate", "--start", "1,3", "--goal", "8,8", "--seed", "2", "--json", "-",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["controller"]["steering"], "pure-pursuit");
    assert_eq!(v["controller"]["use_velocity_scaled_lookahead_dist"], true);
    assert_eq!(v["robot"]["heading"], "planned");
}
