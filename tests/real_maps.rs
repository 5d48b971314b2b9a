//! Third-party maps from ../shared/maps (skipped with a message when absent).

mod common;

use smoothpath::map::load_world;
use smoothpath::pipeline::{PipelineParams, Prepared};
use smoothpath::world::World;

/// Shares (free, occupied, unknown) in percent, as SOURCES.md measured them.
const ROS: [(&str, f64, f64, f64); 3] = [
    ("turtlebot3_world", 5.4, 0.6, 94.1),
    ("aws_small_house", 25.2, 1.4, 73.4),
    ("warehouse", 84.5, 1.8, 13.7),
];

#[test]
fn ros_maps_classify_like_map_server() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    for (name, free, occ, unk) in ROS {
        let map = load_world(&dir.join("ros").join(format!("{name}.yaml"))).unwrap();
        let (f, o, u) = map.counts();
        let n = (map.width * map.height) as f64;
        let pct = |c: usize| 100.0 * c as f64 / n;
        assert!((pct(f) - free).abs() < 0.06, "{name} free {}", pct(f));
        assert!((pct(o) - occ).abs() < 0.06, "{name} occupied {}", pct(o));
        assert!((pct(u) - unk).abs() < 0.06, "{name} unknown {}", pct(u));
    }
}

#[test]
fn warehouse_frame_has_negative_origin() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let w = World::load(dir.join("ros/warehouse.yaml")).unwrap();
    assert_eq!((w.map.width, w.map.height), (1006, 1674));
    assert_eq!(
        w.obstacles.origin(),
        smoothpath::geom::Point::new(-15.1, -25.0)
    );
    // Planning works with negative coordinates on a real map.
    let params = PipelineParams {
        inflate: smoothpath::inflate::InflateParams {
            width: 0.3,
            ..Default::default()
        },
        ..Default::default()
    };
    let p = Prepared::new(&w, params).unwrap();
    assert_eq!(p.inflation.width_cells, 11); // 0.3 m / 0.03 m = 10 → next odd
    let comps = smoothpath::map::Components::new(&p.inflated);
    let cfg = smoothpath::experiment::ExperimentConfig::default();
    // Every seed of the first five pairs plans, collision-free, inside the map's
    // negative-coordinate frame (observed: 25 of 25).
    let (lo, hi) = (w.obstacles.origin(), w.obstacles.max_corner());
    for k in 0..5 {
        let (s, g) = smoothpath::experiment::trial_pair(&p, &comps, &cfg, k).unwrap();
        for seed in 0..5 {
            let plan = p
                .plan(s, g, seed)
                .unwrap_or_else(|e| panic!("pair {k} seed {seed}: {e}"));
            assert!(plan.collision_free, "pair {k} seed {seed}");
            for q in &plan.smoothed.samples {
                assert!(q.x >= lo.x && q.y >= lo.y && q.x <= hi.x && q.y <= hi.y);
            }
        }
    }
}

#[test]
fn willow_grey_walls_are_unknown_and_block() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let w = World::load(dir.join("ros/willow-2010-02-18-0.10.yaml")).unwrap();
    let (_, occ, unk) = w.map.counts();
    assert!(occ < 1000 && unk > 200_000, "occupied {occ}, unknown {unk}");
    assert_eq!(w.obstacles.blocked_count(), occ + unk);
}

#[test]
fn movingai_maps_load() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let m = smoothpath::map::load_movingai(&dir.join("movingai/Berlin_0_256.map"), 0.05).unwrap();
    assert_eq!((m.width, m.height), (256, 256));
    assert_eq!(m.counts().0, 48_147);
    let m = smoothpath::map::load_movingai(&dir.join("movingai/8room_000.map"), 0.05).unwrap();
    assert_eq!(m.counts().0, 206_642);
}

/// `experiment --world willow… --safety 0.05`'s trial 21 (a 28 m query the oracle of
/// `examples/feasibility.rs` proves feasible): the disc search's paths leave 1.6 mm and the
/// default SE(2) search runs out of expansions in a dead end; the coarse second search
/// finds the way, and the plan drives clean in physics (every 25th pose also measured by
/// parry2d against the obstacle rectangles, independent of the crate's distance code).
#[test]
fn willow_trial_21_is_solved_by_the_coarse_se2_search_and_drives_clean() {
    use smoothpath::geom::Point;
    use smoothpath::pipeline::Source;
    use smoothpath::prelude::*;
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let world = World::load(dir.join("ros/willow-2010-02-18-0.10.yaml")).unwrap();
    let robot = Robot::default();
    let mut params = PipelineParams::default();
    params.rrt.max_iterations = 1_000_000;
    let model = smoothpath::verify::DriveModel::new(robot.clone());
    let safe = Prepared::with_safety(&world, params, robot.clone(), SafetyParams::default())
        .unwrap()
        .verify_with(model.clone())
        .unwrap();
    let (start, goal) = (
        Point::new(48.1787969050772, 45.04332846540109),
        Point::new(21.161718955492702, 35.97631446678299),
    );
    let plan = safe.plan(start, goal, 3944525137113669001).unwrap();
    assert_eq!(plan.source, Source::Se2Search);
    assert!(plan.safety.as_ref().unwrap().met);
    let run = Simulation::new(&world, robot.clone(), model.controller)
        .with_harness(model.harness)
        .follow_route(&plan.route())
        .unwrap();
    eprintln!(
        "length {:.2} m, physics min clearance {:.4} m",
        path_length(&plan.smoothed.samples),
        run.min_clearance
    );
    common::assert_drove_clear(&run, "willow trial 21", 0.05);
    let rects = world.obstacles.rectangles();
    let poses = run.trajectory.as_ref().unwrap();
    assert!(poses.len() > 1000, "{} poses", poses.len());
    for t in poses.iter().step_by(25) {
        let d = rects
            .iter()
            .map(|r| common::parry_signed_distance(&robot, t[1], t[2], t[3], r))
            .fold(f64::INFINITY, f64::min);
        assert!(d >= 0.05 - 2e-4, "at t = {}: {d}", t[0]);
    }
}

/// The obstacle index's exact and capped footprint clearances on a real map's walls
/// (turtlebot3_world: its rectangles plus the edge walls) against parry2d's distance to
/// every rectangle, brute force: 1500 poses sampled near the walls (where nearby
/// rectangles are dismissed by their bounds rather than measured), caps either side of
/// the answer. parry2d works in f32: observed within 2e-6 m.
#[test]
fn index_clearance_matches_parry_brute_force_on_a_real_map() {
    use smoothpath::collision::{obstacle_rects, ObstacleIndex};
    use smoothpath::robot::Robot;
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let world = World::load(dir.join("ros/turtlebot3_world.yaml")).unwrap();
    let rects = obstacle_rects(&world.obstacles);
    let index = ObstacleIndex::build(rects.clone());
    let robot = Robot::default();
    let (lo, hi) = (world.obstacles.origin(), world.obstacles.max_corner());
    let mut rng = smoothpath::rng::Rng::new(11, 0);
    let mut next = || rng.next_f64();
    let (mut near, mut worst) = (0, 0.0f64);
    while near < 1500 {
        let (px, py) = (lo.x + next() * (hi.x - lo.x), lo.y + next() * (hi.y - lo.y));
        let th = next() * std::f64::consts::TAU - std::f64::consts::PI;
        let want = rects
            .iter()
            .map(|r| common::parry_signed_distance(&robot, px, py, th, r))
            .fold(f64::INFINITY, f64::min);
        if want > 0.4 {
            continue;
        }
        near += 1;
        let poly = robot.footprint.place(px, py, th);
        let got = index.clearance(&poly);
        worst = worst.max((got - want).abs());
        assert!(
            (got - want).abs() < 1e-5,
            "({px}, {py}, {th}): {got} vs parry2d {want}"
        );
        for cap in [want - 0.01, want + 1e-4, want + 0.05, 0.0, 0.2] {
            let capped = index.clearance_capped(&poly, cap);
            assert_eq!(capped, got.min(cap), "({px}, {py}, {th}) cap {cap}");
        }
    }
    eprintln!("1500 poses near walls: worst difference from parry2d {worst:.2e} m");
}
