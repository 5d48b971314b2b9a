//! Issue 27's traps, as a new user meets them: a mistyped world name, the verdict on
//! screen, a path file's heading column, and an exploratory `experiment` that must not
//! overwrite the committed results. Messages are checked by their exact text.

mod common;

use std::process::{Command, Output};

use common::fresh_dir;

fn smoothpath_in(dir: &std::path::Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_smoothpath"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A results folder named like a built-in world (`experiment --out maze` makes one) does
/// not hide the world: the plan is the one made where no such folder is, byte for byte
/// (its world hash the built-in one's). A folder that is a bag (`metadata.yaml`) is
/// still read as the bag, and refused when it is not a valid one.
#[test]
fn a_folder_named_like_a_built_in_world_does_not_hide_it() {
    let (clean, shadowed) = (fresh_dir("no_folder"), fresh_dir("folder"));
    std::fs::create_dir(shadowed.join("maze")).unwrap();
    std::fs::write(shadowed.join("maze").join("table2.md"), "results").unwrap();
    let args = |out| {
        [
            "plan", "--world", "maze", "--start", "0.6,0.6", "--goal", "9.4,9.4", "--json", out,
        ]
    };
    for dir in [&clean, &shadowed] {
        let o = smoothpath_in(dir, &args("plan.json"));
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    }
    let read = |d: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("plan.json")).unwrap()).unwrap()
    };
    let (a, b) = (read(&clean), read(&shadowed));
    assert_eq!(a["world"], "maze");
    assert_eq!(a["world_hash"], b["world_hash"]);
    assert_eq!(a["smoothed"], b["smoothed"]);
    // A bag folder of that name is read as a bag.
    std::fs::write(shadowed.join("maze").join("metadata.yaml"), "not: a bag").unwrap();
    let o = smoothpath_in(&shadowed, &args("plan2.json"));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("metadata.yaml"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn a_mistyped_world_names_the_built_ins_and_the_closest() {
    let dir = fresh_dir("typo");
    let o = smoothpath_in(
        &dir,
        &[
            "plan",
            "--world",
            "paper_ofice",
            "--start",
            "1,3",
            "--goal",
            "8,8",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        text(&o.stderr),
        "error: --world paper_ofice: no such file, and not a built-in world; did you mean \
`paper_office`? the built-in worlds are paper_office, clutter, maze, large_office (or give a \
map_server YAML, a MovingAI .map file or a ROS 2 bag)\n"
    );
    // Far from every name: no guess.
    let o = smoothpath_in(
        &dir,
        &[
            "plan",
            "--world",
            "hospital.yaml",
            "--start",
            "1,3",
            "--goal",
            "8,8",
        ],
    );
    let e = text(&o.stderr);
    assert!(e.starts_with("error: --world hospital.yaml: no such file, and not a built-in world; the built-in worlds are"), "{e}");
    assert!(!e.contains("did you mean"), "{e}");
}

#[test]
fn plan_prints_the_verdict_against_the_safety_distance() {
    let dir = fresh_dir("verdict");
    let q = ["plan", "--start", "1,3", "--goal", "8,8", "--seed", "5"];
    let o = smoothpath_in(&dir, &q);
    assert!(o.status.success());
    let out = text(&o.stdout);
    // Everything but the time, which varies run to run.
    let (head, time) = out.trim_end().rsplit_once("; ").unwrap();
    assert_eq!(
        head,
        "paper_office (paper pipeline, planner rrt-connect): 50 iterations; raw 11.01 m (29 points), \
pruned 9.80 m (6 points), smoothed 9.29 m (10 control points); collision-free on the planning grid, \
1 repair rounds"
    );
    assert!(time.ends_with(" ms"), "{time}");
    let mut safe = q.to_vec();
    safe.extend(["--safety", "0.05"]);
    let o = smoothpath_in(&dir, &safe);
    assert!(o.status.success());
    let out = text(&o.stdout);
    let verdict = out.lines().nth(1).unwrap();
    assert_eq!(
        verdict,
        "SAFE: planned footprint clearance 135.0 mm (needs 70.0 mm: D_s + 20.0 mm tracking tolerance); \
driven by pure-pursuit (heading planned): proven 130.1 mm, predicted 132.9 mm (needs 55.0 mm: D_s + 5.0 mm margin)"
    );
    assert!(!out.contains("None") && !out.contains("Some("), "{out}");
    // No path keeping D_s: said as such, with rounded coordinates.
    let o = smoothpath_in(
        &dir,
        &[
            "plan",
            "--start",
            "0.05,0.05",
            "--goal",
            "8,8",
            "--safety",
            "0.05",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        text(&o.stderr),
        "the start is in an obstacle (an occupied cell); nearest valid start: (0.33, 0.33), 0.40 m away\n\
error: NO SAFE PATH: planning on paper_office from (0.050, 0.050) to (8.000, 8.000): start \
(0.05, 0.05) is inside an inflated obstacle\n"
    );
}

#[test]
fn a_heading_column_is_used_without_columns_and_said_so() {
    let dir = fresh_dir("heading-header");
    let csv = dir.join("p.csv");
    std::fs::write(
        &csv,
        "x,y,theta\n1,3,0\n2.5,3,0\n2.5,3,1.5707963\n2.5,3.6,1.5707963\n",
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let mut a = vec!["simulate", "--path-file", "p.csv", "--json", "-"];
        a.extend(extra);
        let o = smoothpath_in(&dir, &a);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (v["runs"][0]["trajectory"].clone(), text(&o.stderr))
    };
    let (auto, said) = run(&[]);
    let (named, _) = run(&["--columns", "x,y,theta"]);
    let (plain, _) = run(&["--columns", "x,y"]);
    assert_eq!(
        auto, named,
        "the header's headings drive as --columns x,y,theta"
    );
    assert_ne!(auto, plain, "without the headings the run differs");
    assert!(
        said.contains("p.csv: planned headings from its `theta` column (radians, the heading of the leg leaving each point; --columns x,y drives without them)"),
        "{said}"
    );
}

#[test]
fn an_exploratory_experiment_never_writes_the_committed_results() {
    let dir = fresh_dir("default-out");
    let o = smoothpath_in(&dir, &["experiment", "--trials", "2", "--no-sim"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!dir.join("results/paper").exists(), "wrote results/paper");
    let runs: Vec<String> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.')) // the folder's lock file
        .collect();
    assert_eq!(runs.len(), 1);
    assert!(
        runs[0].starts_with("paper_office-paper-seed1-2trials-"),
        "{runs:?}"
    );
    let said = text(&o.stderr);
    assert!(
        said.contains(&format!(
            "--out not given: writing runs/{} (results/paper is only the main command's)",
            runs[0]
        )),
        "{said}"
    );
    // The main command itself (with flags that change no result) still writes there.
    let o = smoothpath_in(
        &dir,
        &["experiment", "--threads", "2", "--world", "paper_office"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(dir.join("results/paper/table2.md").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The nearest free cell centre of the planning grid, by brute force over every cell.
fn brute_nearest_free(world: &smoothpath::world::World, p: smoothpath::geom::Point) -> (f64, f64) {
    use smoothpath::pipeline::{PipelineParams, Prepared};
    let prepared = Prepared::new(world, PipelineParams::default()).unwrap();
    let g = &prepared.inflated;
    let mut best = (f64::INFINITY, (0.0, 0.0));
    for j in 0..g.height() as i64 {
        for i in 0..g.width() as i64 {
            if !g.blocked_at(i, j) {
                let c = g.cell_center(i, j);
                let d = (c - p).norm();
                if d < best.0 {
                    best = (d, (c.x, c.y));
                }
            }
        }
    }
    best.1
}

#[test]
fn a_blocked_start_says_what_blocks_it_and_the_nearest_valid_point() {
    use smoothpath::geom::Point;
    let dir = fresh_dir("blocked");
    let world = smoothpath::world::World::paper_office();
    // In the outer wall: an obstacle.
    let o = smoothpath_in(&dir, &["plan", "--start", "0.05,0.05", "--goal", "8,8"]);
    assert_eq!(o.status.code(), Some(1));
    let (x, y) = brute_nearest_free(&world, Point::new(0.05, 0.05));
    let d = (x - 0.05f64).hypot(y - 0.05);
    assert_eq!(
        text(&o.stderr).lines().next().unwrap(),
        format!("the start is in an obstacle (an occupied cell); nearest valid start: ({x:.2}, {y:.2}), {d:.2} m away")
    );
    // Free, but inside the margin: the exact distance to the nearest obstacle is given
    // (paper_office's wall cells begin at x = 5.1 m at this height).
    let o = smoothpath_in(&dir, &["plan", "--start", "1,3", "--goal", "5,5"]);
    let first = text(&o.stderr).lines().next().unwrap().to_string();
    assert!(
        first.starts_with("the goal is in a free cell but within the margin the planner keeps from obstacles: the nearest obstacle is "),
        "{first}"
    );
    let (x, y) = brute_nearest_free(&world, Point::new(5.0, 5.0));
    assert!(
        first.ends_with(&format!(
            "nearest valid goal: ({x:.2}, {y:.2}), {:.2} m away",
            (x - 5.0f64).hypot(y - 5.0)
        )),
        "{first}"
    );
    // The point offered is one the planner takes.
    let start = format!("{x},{y}");
    let o = smoothpath_in(&dir, &["plan", "--start", "1,3", "--goal", &start]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
fn simulate_says_safe_or_unsafe_against_the_requirement_in_millimetres() {
    let dir = fresh_dir("simulate-verdict");
    let o = smoothpath_in(
        &dir,
        &[
            "simulate",
            "--start",
            "1,3",
            "--goal",
            "8,8",
            "--seed",
            "2",
            "--require-clearance",
            "0.02",
        ],
    );
    assert_eq!(o.status.code(), Some(3), "the raw and pruned runs touch");
    let out = text(&o.stdout);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "path       reached  stalled  contacts contact_time (s)   clearance (mm)   time (s)  max_track (mm)"
    );
    assert_eq!(
        &lines[4..],
        [
            "raw: UNSAFE — least clearance 0.0 mm < 20.0 mm required, 2 contacts, stalled",
            "pruned: UNSAFE — least clearance 0.0 mm < 20.0 mm required, 2 contacts, reached the goal",
            "smoothed: SAFE — least clearance 50.0 mm >= 20.0 mm required, 0 contacts, reached the goal",
            "paper_office: paper pipeline, seed 2; driven in rapier2d by pure-pursuit, heading planned; required clearance 20.0 mm",
        ]
    );
    assert!(!out.contains("-0.0"), "{out}");
    assert_eq!(
        text(&o.stderr).lines().next().unwrap(),
        "limit broken: run `raw`: min clearance 0.0 mm < required 20.0 mm"
    );
    // Without a requirement there is no verdict to give.
    let o = smoothpath_in(
        &dir,
        &["simulate", "--start", "1,3", "--goal", "8,8", "--seed", "2"],
    );
    assert!(!text(&o.stdout).contains("SAFE"));
    // The safety pipeline: the plan's own verdict too, and the setup last.
    let o = smoothpath_in(
        &dir,
        &[
            "simulate", "--start", "1,3", "--goal", "8,8", "--seed", "2", "--safety", "0.05",
        ],
    );
    let out = text(&o.stdout);
    let lines: Vec<&str> = out.lines().collect();
    let n = lines.len();
    assert!(
        lines[n - 2].starts_with("plan: SAFE: planned footprint clearance "),
        "{out}"
    );
    assert_eq!(
        lines[n - 1],
        "paper_office: safety pipeline, D_s 50.0 mm, seed 2; driven in rapier2d by pure-pursuit, heading planned; required clearance 50.0 mm"
    );
}

#[test]
fn simulate_json_starts_with_its_contract_and_is_pretty_printed() {
    let dir = fresh_dir("simulate-json");
    let o = smoothpath_in(
        &dir,
        &[
            "simulate", "--start", "1,3", "--goal", "8,8", "--seed", "5", "--json", "-",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let version = env!("CARGO_PKG_VERSION");
    assert!(
        out.starts_with(&format!(
            "{{\n  \"tool\": \"smoothpath {version}\",\n  \"version\": \"{version}\",\n  \"schema\": \"smoothpath/simulate/v1\",\n  \"world\": \"paper_office\",\n"
        )),
        "{}",
        &out[..200.min(out.len())]
    );
    // The embedded plan keeps the plan contract's own order too.
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["plan"]["schema"], "smoothpath/plan/v1");
    let plan_at = out
        .find("\n  \"plan\": {\n    \"tool\"")
        .expect("the plan starts with its tool");
    assert!(plan_at < out.find("\n  \"runs\"").unwrap());
}

/// A human-facing text carries none of the machine's leftovers.
fn assert_readable(what: &str, s: &str) {
    for bad in ["Some(", "Point"] {
        assert!(!s.contains(bad), "{what} shows `{bad}`:\n{s}");
    }
    let words = s.split(|c: char| c.is_whitespace() || "|(),;/:".contains(c));
    for w in words {
        let negative_zero = w.starts_with("-0") && w[1..].chars().all(|c| c == '0' || c == '.');
        assert!(
            !["NaN", "inf", "-inf", "None"].contains(&w) && !negative_zero,
            "{what} shows `{w}`:\n{s}"
        );
    }
}

#[test]
fn experiment_prints_a_short_summary_built_from_its_records() {
    let dir = fresh_dir("experiment-summary");
    let o = smoothpath_in(
        &dir,
        &[
            "experiment",
            "--world",
            "clutter",
            "--trials",
            "12",
            "--safety",
            "0.05",
            "--out",
            "set",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("set/experiment.json")).unwrap()).unwrap();
    let (s, sim) = (&v["summary"], &v["sim_summary"][1]);
    let (paper, safe) = (&v["comparison"][0], &v["comparison"][1]);
    assert_eq!(sim["path"], "smoothed");
    let mm = |x: &serde_json::Value| format!("{:.1}", x.as_f64().unwrap() * 1e3);
    let n = |x: &serde_json::Value| x.as_u64().unwrap();
    assert_eq!(
        n(&safe["touched"]),
        0,
        "the safety pipeline's runs keep D_s"
    );
    let want = format!(
        "clutter: 12 trials (safety pipeline, D_s 50.0 mm, beside the paper's; controller pure-pursuit, heading planned)\n\
\x20 planned {} ({:.1} %), collision-free on the planning grid {}, repaired {}; smoothed ÷ raw length {:.3}\n\
\x20 physics (smoothed paths): reached {} of {}, {} runs touched ({:.2} contacts per run on average), least clearance {} mm, median {} mm\n\
\x20 SAFE: all {} accepted plans kept D_s 50.0 mm when driven (least {} mm, predicted for the controller ≥ {} mm, 0 contacts); NO SAFE PATH in {} trials\n\
\x20 the paper's pipeline on the same trials: {} of {} runs touched, least clearance {} mm\n\
\x20 tables: set/tables.md (Tables 2 and 3, the comparison, physics); figures figure3.png, physics.png\n",
        n(&s["planned"]),
        100.0 * n(&s["planned"]) as f64 / 12.0,
        n(&s["collision_free"]),
        n(&s["repaired"]),
        s["mean_ratio"].as_f64().unwrap(),
        n(&sim["reached"]),
        n(&sim["runs"]),
        n(&sim["touched"]),
        sim["mean_contacts"].as_f64().unwrap(),
        mm(&sim["min_clearance_min"]),
        mm(&sim["min_clearance_median"]),
        n(&safe["successes"]),
        mm(&safe["physics_clearance_min"]),
        mm(&safe["predicted_clearance_min"]),
        12 - n(&safe["successes"]),
        n(&paper["touched"]),
        n(&paper["successes"]),
        mm(&paper["physics_clearance_min"]),
    );
    assert_eq!(out, want);
    assert_readable("experiment's stdout", &out);
    // The tables themselves: no NaN for the paper row's unmeasured prediction, but "—"
    // explained under the table; clearances in mm, times in ms.
    let cmp = std::fs::read_to_string(dir.join("set/comparison.md")).unwrap();
    let paper_row = cmp.lines().find(|l| l.starts_with("| paper |")).unwrap();
    assert!(paper_row.ends_with(&format!("| — | — | {} |", mm(&paper["max_tracking_error"]))));
    assert!(cmp.contains("\n— : not measured"), "{cmp}");
    assert!(cmp.contains("Plan time median / p90 (ms)") && !cmp.contains("µs"));
    let tables = std::fs::read_to_string(dir.join("set/tables.md")).unwrap();
    assert_readable(
        "tables.md",
        &tables.replace("Max |physics − predicted|", ""),
    );
    // `merge` of the same records prints the same summary (naming its own folder).
    let o = smoothpath_in(&dir, &["merge", "--out", "merged", "set/trials.jsonl"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let merged = text(&o.stdout);
    assert!(merged.lines().count() <= 8, "{merged}");
    assert!(merged.contains("tables: merged/tables.md"), "{merged}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An end the planning grid takes but the footprint cannot at any heading: a 0.46 m
/// square cell around the start, wide enough for the 0.22 m search disc, too narrow for
/// the 0.5 m × 0.3 m rectangle at every heading (it reaches 0.25 m ahead at 0°, and
/// (0.25 + 0.15) / √2 = 0.28 m at 45°, past the walls at 0.23 m).
#[test]
fn an_end_no_footprint_heading_fits_is_refused_as_such() {
    use smoothpath::prelude::*;
    let world = common::world_where("cell", 4.0, 2.0, |x, y| {
        let (dx, dy) = ((x - 1.0).abs(), (y - 1.0).abs());
        dx.max(dy) > 0.23 && dx.max(dy) < 0.29
    });
    let safety = SafetyParams {
        clearance: 0.05,
        ..SafetyParams::default()
    };
    let robot = Robot::default();
    let prepared = Prepared::for_drive(
        &world,
        PipelineParams::default(),
        DriveModel::new(robot),
        safety,
    )
    .unwrap();
    // The planning grid takes the start: only the footprint refuses it.
    assert!(!prepared.inflated.point_blocked(&Point::new(1.0, 1.0)));
    match prepared.plan(Point::new(1.0, 1.0), Point::new(3.0, 1.0), 1) {
        Err(PlanError::StartNoPose {
            point,
            required,
            best,
            headings,
        }) => {
            assert_eq!(point, Point::new(1.0, 1.0));
            assert!((required - 0.07).abs() < 1e-12, "{required}");
            assert!(
                best < 0.0,
                "the rectangle crosses the walls at every heading: {best}"
            );
            // Every heading: the lattice's and the windows between them.
            assert_eq!(headings, 0);
        }
        other => panic!("expected StartNoPose, got {other:?}"),
    }
    let e = prepared
        .plan(Point::new(3.0, 1.0), Point::new(1.0, 1.0), 1)
        .unwrap_err();
    assert!(matches!(e, PlanError::GoalNoPose { .. }), "{e:?}");
    assert!(
        e.to_string().starts_with("goal (1, 1) is blocked for the footprint: at no heading (the windows between the lattice's searched to 0.0001 rad) does it keep the required 70.0 mm (the best keeps -"),
        "{e}"
    );
    assert_readable("the error", &e.to_string());
}

#[test]
fn a_safety_pipeline_always_verifies_with_the_controller_that_drives() {
    use smoothpath::prelude::*;
    let world = World::paper_office();
    let safety = SafetyParams {
        clearance: 0.05,
        ..SafetyParams::default()
    };
    let robot = Robot::default();
    // with_safety alone: the default controller's verdict, not the planned path's alone.
    let p =
        Prepared::with_safety(&world, PipelineParams::default(), robot.clone(), safety).unwrap();
    let plan = p
        .plan(Point::new(1.0, 3.0), Point::new(8.0, 8.0), 5)
        .unwrap();
    let pred = plan.safety.as_ref().unwrap().prediction.as_ref().unwrap();
    assert_eq!(pred.controller, Steering::PurePursuit);
    // The simulation drives with that very controller; `follow(&plan)` keeps the plan's
    // headings: the same run as the route with its headings.
    let sim = p.simulation();
    assert_eq!(sim.controller, Controller::default());
    assert_eq!(sim.robot, robot);
    let a = sim.follow(&plan).unwrap();
    let b = sim.follow_route(&plan.route()).unwrap();
    assert_eq!(a.min_clearance, b.min_clearance);
    assert_eq!(a.contacts, 0);
    // The traps are errors: verify_with on the paper pipeline, or for another robot.
    let paper = Prepared::new(&world, PipelineParams::default()).unwrap();
    let e = paper
        .verify_with(DriveModel::new(robot.clone()))
        .unwrap_err();
    assert_eq!(e.name, "verify_with");
    let other = Robot {
        max_speed: robot.max_speed / 2.0,
        ..robot.clone()
    };
    let e = Prepared::with_safety(&world, PipelineParams::default(), robot, safety)
        .unwrap()
        .verify_with(DriveModel::new(other))
        .unwrap_err();
    assert!(
        e.reason.contains("the driving robot must be the one"),
        "{e}"
    );
}
