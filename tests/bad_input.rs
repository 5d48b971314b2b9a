//! Hostile input from issue 11's corpus that used to panic, allocate without bound or
//! succeed on garbage: each now ends with a clear error (exit 1 from the CLI, a typed
//! `Err` from the library).

use std::process::Command;

use smoothpath::geom::Point;
use smoothpath::robot::Robot;
use smoothpath::sim::{SimError, Simulation};
use smoothpath::track::{kinematic, Controller, Harness};
use smoothpath::world::World;

fn smoothpath(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_smoothpath"))
        .args(args)
        .output()
        .unwrap()
}

/// `plan --world WORLD --start 1,1 --goal 2,2`.
fn plan_from_1_1(world: &str) -> std::process::Output {
    smoothpath(&["plan", "--world", world, "--start", "1,1", "--goal", "2,2"])
}

fn tmpfile(name: &str, text: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("smoothpath-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `plan` on the MovingAI map `text`, written as `name`.
fn plan_on_map(name: &str, text: &str) -> std::process::Output {
    let p = tmpfile(name, text);
    smoothpath(&[
        "plan",
        "--world",
        p.to_str().unwrap(),
        "--start",
        "0.01,0.01",
        "--goal",
        "0.1,0.01",
    ])
}

/// `simulate` on paper_office along the path file `p`, plus `extra` flags.
fn simulate_file(p: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "simulate",
        "--world",
        "paper_office",
        "--path-file",
        p.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    smoothpath(&args)
}

fn fails_naming(out: &std::process::Output, what: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for w in what {
        assert!(err.contains(w), "stderr lacks {w:?}: {err}");
    }
}

#[test]
fn movingai_header_whose_cell_count_overflows_is_refused() {
    let out = plan_on_map(
        "overflow.map",
        "type octile\nheight 9223372036854775808\nwidth 4\nmap\n....\n",
    );
    fails_naming(&out, &["overflow.map", "limit"]);
}

#[test]
fn movingai_header_larger_than_its_file_is_refused_before_allocating() {
    // 60 bytes declaring 10¹⁰ cells (used to allocate about 10 GB before the row check).
    let out = plan_on_map(
        "huge.map",
        "type octile\nheight 100000\nwidth 100000\nmap\n....\n....\n",
    );
    fails_naming(&out, &["huge.map", "100000"]);
    let out = plan_on_map(
        "short.map",
        "type octile\nheight 1000\nwidth 1000\nmap\n....\n",
    );
    fails_naming(&out, &["short.map", "only"]);
}

#[test]
fn a_path_off_the_map_is_an_error_not_a_success() {
    // paper_office is 10 m × 10 m; this path lies entirely to its right.
    let p = tmpfile("off.csv", "x,y\n20,5\n25,5\n");
    let out = simulate_file(&p, &[]);
    fails_naming(&out, &["outside the map"]);
}

#[test]
fn library_refuses_off_map_and_huge_points_without_panicking() {
    let world = World::paper_office();
    let sim = Simulation::new(&world, Robot::default(), Controller::default());
    for path in [
        vec![Point::new(20.0, 5.0), Point::new(25.0, 5.0)],
        vec![Point::new(1.0, 1.0), Point::new(1e300, -1e300)],
        vec![Point::new(-1e300, 1e300), Point::new(1.0, 1.0)],
    ] {
        match sim.follow(&path) {
            Err(SimError::OffMap { index, .. }) => assert!(index < path.len()),
            other => panic!("{path:?}: expected OffMap, got {other:?}"),
        }
    }
    // The kinematic predictor has no map: a path of 10³⁰⁰ m is refused, not driven (its
    // step budget used to be unbounded).
    let path = [Point::new(0.0, 0.0), Point::new(1e300, -1e300)];
    let r = kinematic::predict(
        &path,
        &Robot::default(),
        &Controller::default(),
        &Harness::default(),
    );
    assert!(matches!(r, Err(kinematic::PredictError::BadPath)), "{r:?}");
}

#[test]
fn hand_made_maps_are_checked_not_trusted() {
    use smoothpath::map::{Cell, OccupancyMap};
    let map = |w: usize, h: usize, n: usize, res: f64, ox: f64| OccupancyMap {
        name: "hand".into(),
        width: w,
        height: h,
        resolution: res,
        origin: Point::new(ox, 0.0),
        cells: vec![Cell::Free; n],
    };
    for (m, field) in [
        (map(10, 10, 99, 0.05, 0.0), "cells"),
        (map(usize::MAX, 2, 4, 0.05, 0.0), "cells"),
        (map(0, 0, 0, 0.05, 0.0), "cells"),
        (map(10, 10, 100, 0.0, 0.0), "resolution"),
        (map(10, 10, 100, f64::NAN, 0.0), "resolution"),
        (map(10, 10, 100, 0.05, f64::INFINITY), "origin"),
    ] {
        let e = World::try_from_map(m).unwrap_err();
        assert_eq!(e.name, field, "{e}");
    }
    assert!(World::try_from_map(map(10, 10, 100, 0.05, -3.0)).is_ok());
}

#[test]
fn trial_and_thread_counts_are_bounded() {
    for (flag, value) in [
        ("--trials", "0"),
        ("--trials", "1000000000000000"),
        ("--threads", "1000000"),
    ] {
        let out = smoothpath(&[
            "experiment",
            flag,
            value,
            "--no-sim",
            "--out",
            "/nonexistent/x",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(flag) && err.contains(value), "{err}");
        assert!(!std::path::Path::new("/nonexistent/x").exists());
    }
}

#[test]
fn an_rrt_step_far_below_the_cell_size_is_refused() {
    // 1e-300 m used to make CONNECT loop without advancing (5.8 GB in 20 s).
    for flag in ["--step", "--threshold"] {
        let out = smoothpath(&["plan", "--start", "1,3", "--goal", "8,8", flag, "1e-300"]);
        fails_naming(&out, &[flag, "1e-300", "cell size"]);
    }
    let world = World::paper_office();
    let mut p = smoothpath::pipeline::PipelineParams::default();
    p.rrt.step = 0.001; // a twentieth of the 0.02 m cell
    let e = smoothpath::pipeline::Prepared::new(&world, p).unwrap_err();
    assert_eq!(e.name, "step");
}

/// Runs `experiment … --shard I/N` into `dir` and returns the shard file.
fn shard(dir: &std::path::Path, extra: &[&str], i: usize, n: usize) -> String {
    let spec = format!("{i}/{n}");
    let mut args = vec!["experiment", "--shard", &spec];
    args.extend_from_slice(extra);
    if !extra.contains(&"--seed") {
        args.extend_from_slice(&["--seed", "4"]);
    }
    args.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    let out = smoothpath(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir.join(format!("trials-shard-{i}-of-{n}.jsonl"))
        .to_string_lossy()
        .into_owned()
}

fn merge(files: &[&str]) -> std::process::Output {
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out_dir = tmpfile(&format!("merged-{k}"), "").with_extension("d");
    let mut args = vec!["merge", "--out", out_dir.to_str().unwrap()];
    args.extend_from_slice(files);
    let out = smoothpath(&args);
    if !out.status.success() {
        assert!(
            !out_dir.exists(),
            "a failed merge left {}",
            out_dir.display()
        );
    }
    out
}

#[test]
fn merge_refuses_shards_of_other_experiments_and_lost_trials() {
    let root = tmpfile("shards", "").with_extension("d");
    let _ = std::fs::remove_dir_all(&root);
    let d = |name: &str| root.join(name);
    let base = ["--trials", "4", "--no-sim"];
    let first = shard(&d("base"), &base, 0, 2);
    let second = shard(&d("base"), &base, 1, 2);
    assert!(merge(&[&first, &second]).status.success());
    for (extra, field) in [
        (vec!["--trials", "4", "--no-sim", "--seed", "5"], "seed"),
        (
            vec!["--trials", "4", "--no-sim", "--world", "clutter"],
            "world",
        ),
        (
            vec!["--trials", "4", "--no-sim", "--safety", "0.05"],
            "baseline",
        ),
        (vec!["--trials", "4"], "physics"),
        (
            vec!["--trials", "4", "--no-sim", "--step", "0.3"],
            "params_hash",
        ),
        // A 6-trial run's second shard holds trials 1, 3, 5: trial 5 would be lost.
        (vec!["--trials", "6", "--no-sim"], "trials"),
    ] {
        let other = shard(&d(field), &extra, 1, 2);
        let out = merge(&[&first, &other]);
        fails_naming(&out, &[&other, "another experiment", field]);
    }
    // Shards of another split, a truncated last line, a dropped last record.
    let third = shard(&d("split3"), &base, 1, 3);
    fails_naming(&merge(&[&first, &third]), &[&third, "shard"]);
    let text = std::fs::read_to_string(&second).unwrap();
    let cut = tmpfile("cut.jsonl", &text[..text.len() - 40]);
    fails_naming(
        &merge(&[&first, cut.to_str().unwrap()]),
        &["cut.jsonl", "line 2"],
    );
    let lines: Vec<&str> = text.lines().collect();
    let short = tmpfile("short.jsonl", &format!("{}\n", lines[0]));
    fails_naming(
        &merge(&[&first, short.to_str().unwrap()]),
        &["trial 3 is missing"],
    );
}

#[test]
fn a_physics_run_that_cannot_run_is_counted_not_dropped() {
    use smoothpath::experiment::{run_trial, summary, Evaluator, ExperimentConfig};
    use smoothpath::map::Components;
    use smoothpath::pipeline::{PipelineParams, Prepared};
    let world = World::paper_office();
    let p = Prepared::new(&world, PipelineParams::default()).unwrap();
    let comps = Components::new(&p.inflated);
    let bad = Controller {
        lookahead: -1.0,
        ..Controller::default()
    };
    let eval = Evaluator {
        sim: Some(Simulation::new(&world, Robot::default(), bad)),
        checker: None,
    };
    let cfg = ExperimentConfig::default();
    let t = run_trial(&p, &comps, &cfg, 0, &eval).unwrap().0;
    assert!(t.plan.is_ok());
    assert!(t.runs.is_empty());
    assert_eq!(t.sim_errors.len(), 2, "{:?}", t.sim_errors);
    assert!(t.sim_errors[0].starts_with("raw: ") && t.sim_errors[0].contains("lookahead"));
    assert_eq!(summary(&[t][..]).unwrap().sim_errors, 2);
}

#[test]
fn library_entry_points_refuse_instead_of_panicking() {
    use smoothpath::experiment::{run_trial, Evaluator, ExperimentConfig, ExperimentError};
    use smoothpath::map::Components;
    use smoothpath::pipeline::{PipelineParams, Prepared};
    use smoothpath::smooth::BSpline;
    let pts = [Point::new(0.0, 0.0), Point::new(1.0, 1.0)];
    for (ctrl, t0, t1) in [
        (&pts[..], 5.0, 0.0),
        (&pts[..], 0.0, 0.0),
        (&pts[..], 0.0, f64::NAN),
        (&[][..], 0.0, 5.0),
        (&[Point::new(f64::NAN, 0.0)][..], 0.0, 5.0),
    ] {
        assert!(
            BSpline::try_new(ctrl, t0, t1).is_err(),
            "{ctrl:?} {t0} {t1}"
        );
    }
    assert!(BSpline::try_new(&pts, 0.0, 5.0).is_ok());
    // A batch with an empty list of given pairs.
    let world = World::paper_office();
    let p = Prepared::new(&world, PipelineParams::default()).unwrap();
    let comps = Components::new(&p.inflated);
    let cfg = ExperimentConfig {
        pairs: Some(Vec::new()),
        ..ExperimentConfig::default()
    };
    let r = run_trial(&p, &comps, &cfg, 0, &Evaluator::default());
    assert!(matches!(
        r,
        Err(ExperimentError::Config { name: "pairs", .. })
    ));
    // NaN path points are refused, not driven to "0 contacts, clearance inf".
    let sim = Simulation::new(&world, Robot::default(), Controller::default());
    let r = sim.follow(&[Point::new(f64::NAN, 1.0), Point::new(2.0, 2.0)]);
    assert!(
        matches!(r, Err(SimError::NonFinite { index: 0, .. })),
        "{r:?}"
    );
    assert!(matches!(sim.follow(&[]), Err(SimError::EmptyPath)));
}

/// A world YAML beside a copy of the built-in image, with `resolution` replaced.
fn yaml_with_resolution(res: &str) -> std::path::PathBuf {
    let png = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/paper_office.png");
    let yaml = tmpfile(
        &format!("res-{res}.yaml"),
        &format!(
            "image: {}\nresolution: {res}\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
            png.display()
        ),
    );
    yaml
}

#[test]
fn absurd_sizes_are_refused_not_looped_on() {
    // resolution 1e-300 used to spin forever in the inflation's doubling loop, 1e30 to
    // make CONNECT crawl; --robot-width 1e300 the same loop.
    for res in ["1e-300", "1e30", "0", "-0.05"] {
        let yaml = yaml_with_resolution(res);
        let out = plan_from_1_1(yaml.to_str().unwrap());
        fails_naming(&out, &[&format!("res-{res}.yaml"), "resolution"]);
    }
    for (flag, value) in [("--robot-width", "1e300"), ("--robot-length", "-1")] {
        let out = smoothpath(&["plan", "--start", "2,2", "--goal", "8,8", flag, value]);
        fails_naming(&out, &[flag]);
        let out = smoothpath(&[
            "experiment",
            "--trials",
            "2",
            flag,
            value,
            "--out",
            "/nonexistent/y",
        ]);
        fails_naming(&out, &[flag]);
    }
    // A huge square element in the library is clamped to the map, not looped on.
    let g = smoothpath::map::Grid::empty(10, 10, 0.05, Point::origin());
    let d = smoothpath::map::dilate_square(&g, usize::MAX / 2);
    assert_eq!(d.blocked_count(), 100);
}

#[test]
fn csv_exports_with_a_bom_or_semicolons_keep_their_first_point() {
    // Both used to drop (1, 1) silently as a "header".
    for (name, text) in [
        ("bom.csv", "\u{feff}1,1\n2,2\n3,3\n"),
        ("semi.csv", "x;y\n1;1\n2;2\n3;3\n"),
    ] {
        let p = tmpfile(name, text);
        let out = simulate_file(&p, &["--json", "-"]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|e| panic!("{name}: {e}: {}", String::from_utf8_lossy(&out.stderr)));
        assert_eq!(
            v["runs"][0]["start"],
            serde_json::json!([1.0, 1.0]),
            "{name}"
        );
    }
    let p = tmpfile("ab.csv", "a,b\n1,1\n2,2\n");
    let out = simulate_file(&p, &[]);
    fails_naming(&out, &["ab.csv", "line 1", "header"]);
}

#[test]
fn a_failed_command_leaves_no_output_behind() {
    let png = tmpfile("left.png", "");
    std::fs::remove_file(&png).unwrap();
    let out = smoothpath(&[
        "plan",
        "--start",
        "2,2",
        "--goal",
        "8,8",
        "--png",
        png.to_str().unwrap(),
        "--json",
        "/proc/nonexistent/o.json",
    ]);
    fails_naming(&out, &["/proc/nonexistent/o.json"]);
    assert!(!png.exists(), "the PNG of a failed command was left");
    let dir = png.parent().unwrap();
    let stray: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

#[test]
fn json_to_a_closed_stdout_is_an_error() {
    let bin = env!("CARGO_BIN_EXE_smoothpath");
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("'{bin}' plan --start 2,2 --goal 8,8 --json - >&-"))
        .output()
        .unwrap();
    fails_naming(&out, &["stdout is closed"]);
    // Discarding the output on purpose still works.
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "'{bin}' plan --start 2,2 --goal 8,8 --json - >/dev/null"
        ))
        .output()
        .unwrap();
    assert!(out.status.success());
}

#[test]
fn tree_growth_is_capped() {
    use smoothpath::pipeline::{PipelineParams, Prepared};
    use smoothpath::plan::PlanError;
    // A step of a tenth of the cell, and trees capped at 500 nodes: a CONNECT across the
    // 10 m map alone would add 5000.
    let world = World::paper_office();
    let mut p = PipelineParams::default();
    p.rrt.step = 0.002;
    p.rrt.threshold = 0.002;
    p.rrt.max_nodes = 500;
    let prepared = Prepared::new(&world, p).unwrap();
    let e = prepared
        .plan(Point::new(2.0, 2.0), Point::new(8.0, 8.0), 1)
        .unwrap_err();
    assert_eq!(e, PlanError::NodeBudget(500), "{e}");
    let out = smoothpath(&[
        "plan",
        "--start",
        "2,2",
        "--goal",
        "8,8",
        "--step",
        "0.002",
        "--threshold",
        "0.002",
        "--max-nodes",
        "500",
    ]);
    fails_naming(&out, &["500 nodes", "--max-nodes"]);
}

#[test]
fn the_cell_cap_is_a_flag() {
    let png = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/paper_office.yaml");
    let args = |cap: &str| {
        smoothpath(&[
            "plan",
            "--world",
            png.to_str().unwrap(),
            "--start",
            "2,2",
            "--goal",
            "8,8",
            "--max-cells",
            cap,
        ])
    };
    // paper_office is 500 × 500 = 250 000 cells.
    fails_naming(&args("249999"), &["500 × 500", "249999", "--max-cells"]);
    assert!(args("250000").status.success());
}

#[test]
fn an_error_prints_its_cause_once() {
    // A YAML whose image is missing: the I/O cause is printed once, not once per layer.
    let yaml = tmpfile(
        "lost-image.yaml",
        "image: nosuch.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    let out = plan_from_1_1(yaml.to_str().unwrap());
    fails_naming(&out, &["nosuch.pgm"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
    // A name that is neither a file nor a built-in world says so once.
    let out = smoothpath(&[
        "plan",
        "--world",
        "nosuch.yaml",
        "--start",
        "1,1",
        "--goal",
        "2,2",
    ]);
    fails_naming(&out, &["nosuch.yaml"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("no such file").count(), 1, "{err}");
}
