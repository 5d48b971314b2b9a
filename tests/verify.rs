//! The safety verdict for the controller that drives: the proven bound against a dense
//! parry2d sweep (not the checker the bound is built on), a path that only the tangent tracker drives safely, and accepted
//! plans confirmed in physics.

mod common;

use common::parry_signed_distance;

use smoothpath::collision::{obstacle_rects, FootprintCheck, FootprintChecker};
use smoothpath::experiment::{run_trial, Evaluator, ExperimentConfig};
use smoothpath::geom::{wrap_angle, Point};
use smoothpath::map::{Components, Rect};
use smoothpath::pipeline::{PipelineParams, Prepared};
use smoothpath::robot::Robot;
use smoothpath::safety::SafetyParams;
use smoothpath::sim::Simulation;
use smoothpath::track::{kinematic, Controller, Steering};
use smoothpath::verify::{verify_path, DriveModel};
use smoothpath::world::World;

const D_S: f64 = 0.05;

fn checker(world: &World) -> FootprintChecker {
    FootprintChecker::new(
        &world.obstacles,
        Robot::default(),
        FootprintCheck {
            required: D_S,
            check_step: 0.02,
            heading_step: 0.05,
            heading_window: 0.1,
        },
    )
}

/// Independent sweep: parry2d's signed distance from the footprint to every obstacle
/// rectangle near the motion, at every 2 mm and 0.004 rad of the predicted motion (poses
/// interpolated linearly within each control period, as the body moves). parry2d is the
/// oracle, not the `FootprintChecker` the bound is built on.
fn swept_min(rects: &[Rect], robot: &Robot, poses: &[[f64; 4]]) -> f64 {
    // Only rectangles within this of a period's start can hold the minimum: the
    // footprint's reach plus a metre, more than any clearance compared here.
    let reach = robot.footprint.circumscribed_radius() + 1.0;
    let mut min = f64::INFINITY;
    for w in poses.windows(2) {
        let (a, b) = (w[0], w[1]);
        let near: Vec<&Rect> = rects
            .iter()
            .filter(|r| {
                let dx = (r.min.x - a[1]).max(a[1] - r.max.x).max(0.0);
                let dy = (r.min.y - a[2]).max(a[2] - r.max.y).max(0.0);
                dx.hypot(dy) <= reach
            })
            .collect();
        let dth = wrap_angle(b[3] - a[3]);
        let n = (((b[1] - a[1]).hypot(b[2] - a[2]) / 2e-3)
            .max(dth.abs() / 4e-3)
            .ceil() as usize)
            .max(1);
        for k in 0..n {
            let f = k as f64 / n as f64;
            let (x, y) = (a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]));
            for r in &near {
                min = min.min(parry_signed_distance(robot, x, y, a[3] + f * dth, r));
            }
        }
    }
    min
}

#[test]
fn proven_bound_never_exceeds_a_dense_sweep_on_200_accepted_plans() {
    let mut accepted = 0;
    let mut gaps = (f64::INFINITY, f64::NEG_INFINITY);
    for name in ["paper_office", "clutter"] {
        let world = World::builtin(name).unwrap();
        let robot = Robot::default();
        let model = DriveModel::new(robot.clone());
        let sp = SafetyParams::default();
        let paper = Prepared::new(&world, PipelineParams::default()).unwrap();
        let safe = Prepared::with_safety(&world, PipelineParams::default(), robot.clone(), sp)
            .unwrap()
            .verify_with(model.clone())
            .unwrap();
        let comps = Components::new(&paper.inflated);
        let cfg = ExperimentConfig {
            trials: 150,
            seed: 21,
            ..Default::default()
        };
        let rects = obstacle_rects(&world.obstacles);
        for k in 0..cfg.trials {
            let (t, kept) = run_trial(&safe, &comps, &cfg, k, &Evaluator::default()).unwrap();
            let Some((plan, _)) = kept else { continue };
            let s = t.plan.as_ref().unwrap().safety.as_ref().unwrap();
            let p = s.prediction.as_ref().unwrap();
            assert!(s.met);
            let run = kinematic::predict_route(
                &plan.route(),
                &model.robot,
                &model.controller,
                &model.harness,
            )
            .unwrap();
            let swept = swept_min(&rects, &robot, &run.poses);
            // parry2d works in f32: a few micrometres of rounding on a 10 m map.
            assert!(
                p.verdict.proven_clearance <= swept + 2e-5,
                "{name} trial {k}: proven {} > swept {swept}",
                p.verdict.proven_clearance
            );
            assert!(
                swept >= D_S + model.margin - 2e-5,
                "{name} trial {k}: swept {swept}"
            );
            // The bound is tight: within a few millimetres of the sweep's minimum.
            assert!(
                swept - p.verdict.proven_clearance < 5e-3,
                "{name} trial {k}"
            );
            let gap = swept - p.verdict.proven_clearance;
            gaps = (gaps.0.min(gap), gaps.1.max(gap));
            accepted += 1;
        }
    }
    eprintln!(
        "parry2d sweep minus proven bound over {accepted} plans: {:.2e} to {:.2e} m",
        gaps.0, gaps.1
    );
    assert!(accepted >= 200, "only {accepted} accepted plans");
}

/// 6 m × 4 m, free but for a block inside the corner of the path below.
fn corner_world(gap: f64) -> World {
    common::world_where("corner", 6.0, 4.0, |x, y| x < 3.0 - gap && y > 0.6 + gap)
}

#[test]
fn a_corner_the_tangent_tracker_keeps_but_pure_pursuit_cuts_is_rejected_for_pure_pursuit() {
    let world = corner_world(0.25);
    let c = checker(&world);
    let path = [
        Point::new(0.6, 0.6),
        Point::new(3.0, 0.6),
        Point::new(3.0, 3.4),
    ];
    let robot = Robot::default();
    let model = |steering| DriveModel {
        controller: Controller {
            steering,
            ..Controller::default()
        },
        ..DriveModel::new(robot.clone())
    };
    let required = D_S + 0.005;
    let tangent = verify_path(&c, &model(Steering::Tangent), &path, required).unwrap();
    let pursuit = verify_path(&c, &model(Steering::PurePursuit), &path, required).unwrap();
    eprintln!("tangent {tangent:?}\npursuit {pursuit:?}");
    assert!(tangent.holds(required), "tangent {tangent:?}");
    assert!(!pursuit.holds(required), "pursuit {pursuit:?}");
    // Physics confirms both verdicts.
    for (steering, safe) in [(Steering::Tangent, true), (Steering::PurePursuit, false)] {
        let run = Simulation::new(&world, robot.clone(), model(steering).controller)
            .follow(&path)
            .unwrap();
        eprintln!("{steering:?}: physics min {}", run.min_clearance);
        assert_eq!(
            run.min_clearance >= D_S,
            safe,
            "{steering:?}: {}",
            run.min_clearance
        );
    }
}
