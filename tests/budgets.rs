//! Planning budgets: which default applies where, and a failure that names the budget.

mod common;

use serde_json::Value;

use common::smoothpath;

fn tmp(name: &str) -> std::path::PathBuf {
    common::fresh_dir(&format!("budget-{name}"))
}

fn json(path: &std::path::Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// A Willow query (start and goal in one free component of the inflated grid, checked
/// by flood fill) that seed 2 cannot solve within the paper's k = 10000 but the default
/// budget of `plan` solves; the failure names the budget and its flag.
#[test]
fn willow_needs_more_than_the_papers_k() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let yaml = dir.join("ros/willow-2010-02-18-0.10.yaml");
    let (start, goal) = (
        "48.26447872995994,39.62832099517638",
        "22.302994452492403,16.04803118764623",
    );
    let world = smoothpath::world::World::load(&yaml).unwrap();
    let prepared = smoothpath::pipeline::Prepared::new(&world, Default::default()).unwrap();
    let comp = smoothpath::map::Components::new(&prepared.inflated);
    let p = |s: &str| {
        let v: Vec<f64> = s.split(',').map(|x| x.parse().unwrap()).collect();
        smoothpath::geom::Point::new(v[0], v[1])
    };
    assert!(comp.connected(&prepared.inflated, &p(start), &p(goal)));

    let d = tmp("willow");
    let (ok, bad) = (d.join("ok.json"), d.join("bad.json"));
    let base = [
        "plan",
        "--world",
        yaml.to_str().unwrap(),
        "--start",
        start,
        "--goal",
        goal,
        "--seed",
        "2",
    ];
    let out = smoothpath(&[&base[..], &["--json", ok.to_str().unwrap()]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&ok);
    assert_eq!(v["termination"], "solved");
    assert_eq!(v["params"]["max_iterations"], 1_000_000);
    assert!(
        v["iterations"].as_u64().unwrap() > 10_000,
        "{}",
        v["iterations"]
    );

    let out = smoothpath(
        &[
            &base[..],
            &["--max-iterations", "10000", "--json", bad.to_str().unwrap()],
        ]
        .concat(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("within 10000 iterations") && err.contains("--max-iterations"),
        "{err}"
    );
    let v = json(&bad);
    assert_eq!(v["solved"], false);
    assert_eq!(v["termination"], "iterations");
}

/// A time limit ends the search (OMPL's `solve(time)`), and the record says so.
#[test]
fn time_limit_ends_the_search() {
    let d = tmp("time");
    let out_file = d.join("t.json");
    let out = smoothpath(&[
        "plan",
        "--world",
        "maze",
        "--start",
        "0.5,0.5",
        "--goal",
        "9.5,9.5",
        "--time-limit",
        "0.000001",
        "--json",
        out_file.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("time limit of 0.000001 s") && err.contains("--time-limit"),
        "{err}"
    );
    assert_eq!(json(&out_file)["termination"], "time");
    // 0 switches the limit off; a negative one is a flag error.
    let out = smoothpath(&[
        "plan",
        "--start",
        "1,3",
        "--goal",
        "8,8",
        "--time-limit",
        "0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = smoothpath(&[
        "plan",
        "--start",
        "1,3",
        "--goal",
        "8,8",
        "--time-limit",
        "-2",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--time-limit"));
}

/// The experiment on the built-in worlds keeps Table 1's k = 10000 and no time limit.
#[test]
fn experiment_keeps_the_papers_budget() {
    let d = tmp("exp");
    let out = smoothpath(&[
        "experiment",
        "--trials",
        "2",
        "--no-sim",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(d.join("trials.jsonl")).unwrap();
    let first: Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(first["params"]["max_iterations"], 10_000);
    assert!(first["params"].get("time_limit").is_none());
}

/// A handful of random pairs per shared ROS map, each in one free component of the
/// inflated grid (flood fill): all solved within `plan`'s default budget of 10⁶
/// iterations (the 60-pair benchmark per map is `results/real_maps_budget.sh`).
#[test]
fn ros_maps_plan_feasible_pairs_with_the_default_budget() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let mut params = smoothpath::pipeline::PipelineParams::default();
    params.rrt.max_iterations = 1_000_000;
    for name in common::ROS_MAPS {
        let world = smoothpath::world::World::load(dir.join(format!("ros/{name}.yaml"))).unwrap();
        let prepared = smoothpath::pipeline::Prepared::new(&world, params).unwrap();
        let comp = smoothpath::map::Components::new(&prepared.inflated);
        let mut rng = smoothpath::rng::Rng::new(17, 0);
        for k in 0..4 {
            let (s, g) = comp
                .sample_pair(&prepared.inflated, &mut rng, 3.0, 10_000)
                .unwrap();
            let p = prepared.plan(s, g, k);
            assert!(p.is_ok(), "{name} pair {k} {s:?} → {g:?}: {:?}", p.err());
        }
    }
}

/// `simulate --safety 0.05`'s pipeline on two surely feasible pairs per shared ROS map:
/// both ends keep the circumscribed radius + D_s + tolerance from every obstacle and lie
/// in one region of the disc inflation by that radius (flood fill), so the robot can
/// turn freely all the way (the 50-pair oracle benchmark is `examples/feasibility.rs`,
/// `results/feasibility_ros.md`). Every plan meets the requirement within the default
/// budget, and its route driven in physics reaches the goal with no contact and at
/// least D_s of clearance.
#[test]
fn ros_maps_safety_plans_drive_clear_on_wide_pairs() {
    use smoothpath::inflate::{inflate, InflateParams, Shape};
    use smoothpath::prelude::*;
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let mut params = PipelineParams::default();
    params.rrt.max_iterations = 1_000_000;
    let robot = Robot::default();
    let safety = SafetyParams {
        clearance: 0.05,
        ..SafetyParams::default()
    };
    let model = smoothpath::verify::DriveModel::new(robot.clone());
    for name in common::ROS_MAPS {
        let world = World::load(dir.join(format!("ros/{name}.yaml"))).unwrap();
        let prepared = Prepared::with_safety(&world, params, robot.clone(), safety)
            .unwrap()
            .verify_with(model.clone())
            .unwrap();
        let wide = InflateParams {
            shape: Shape::Disc,
            radius: robot.footprint.circumscribed_radius() + safety.required(),
            ..InflateParams::default()
        };
        let (wide_grid, _) = inflate(&world.obstacles, &wide);
        let comp = smoothpath::map::Components::new(&wide_grid);
        let sim =
            Simulation::new(&world, robot.clone(), model.controller).with_harness(model.harness);
        let mut rng = smoothpath::rng::Rng::new(23, 0);
        for k in 0..2 {
            let (s, g) = comp.sample_pair(&wide_grid, &mut rng, 3.0, 10_000).unwrap();
            let p = prepared.plan(s, g, k);
            let p = p.unwrap_or_else(|e| panic!("{name} pair {k} {s:?} → {g:?}: {e}"));
            assert!(p.safety.as_ref().unwrap().met, "{name} pair {k}");
            let run = sim.follow_route(&p.route()).unwrap();
            common::assert_drove_clear(&run, &format!("{name} pair {k}"), 0.05);
        }
    }
}
