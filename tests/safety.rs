//! The safety pipeline: footprint checks are conservative, and successful plans keep D_s
//! in physics with zero contacts.

mod common;

use smoothpath::collision::FootprintChecker;
use smoothpath::experiment::{run_trial, Evaluator, ExperimentConfig};
use smoothpath::footprint::Footprint;
use smoothpath::geom::{path_length, Point};
use smoothpath::map::{Components, DistanceField};
use smoothpath::pipeline::{PipelineParams, Prepared};
use smoothpath::safety::SafetyParams;
use smoothpath::sim::{Controller, Robot, Simulation};
use smoothpath::world::World;

#[test]
fn distance_field_lower_bound_is_conservative() {
    let world = World::builtin("clutter").unwrap();
    let field = DistanceField::new(&world.obstacles);
    let robot = Robot::with_footprint(Footprint::rectangle(1e-6, 1e-6));
    let checker = FootprintChecker::new(
        &world.obstacles,
        robot,
        SafetyParams {
            clearance: 0.0,
            tracking_tolerance: 0.0,
            ..Default::default()
        }
        .check(),
    );
    let mut rng = smoothpath::rng::Rng::new(3, 0);
    for _ in 0..3000 {
        let p = Point::new(rng.uniform(0.0, 10.0), rng.uniform(0.0, 10.0));
        // A vanishing footprint measures the exact point distance to the obstacles.
        let exact = checker.clearance(&p, 0.0);
        assert!(
            field.lower_bound(&p) <= exact.max(0.0) + 1e-9,
            "{p:?}: bound {} > exact {exact}",
            field.lower_bound(&p)
        );
        assert!(
            exact - field.lower_bound(&p) <= 0.02 * 1.5 + 1e-6,
            "bound too loose at {p:?}"
        );
    }
}

#[test]
fn pose_ok_never_accepts_an_unsafe_pose() {
    let world = World::paper_office();
    let params = SafetyParams::default();
    let checker = FootprintChecker::new(&world.obstacles, Robot::default(), params.check());
    let mut rng = smoothpath::rng::Rng::new(4, 0);
    let mut accepted = 0;
    for _ in 0..3000 {
        let p = Point::new(rng.uniform(0.0, 10.0), rng.uniform(0.0, 10.0));
        let th = rng.uniform(-3.2, 3.2);
        if checker.pose_ok(&p, th) {
            accepted += 1;
            assert!(checker.clearance(&p, th) >= params.required() - 1e-12);
        }
    }
    assert!(accepted > 500);
}

#[test]
fn successful_safety_plans_keep_the_distance_in_physics() {
    let world = World::paper_office();
    let robot = Robot::default();
    let sp = SafetyParams {
        clearance: 0.05,
        ..Default::default()
    };
    let paper = Prepared::new(&world, PipelineParams::default()).unwrap();
    let safe = Prepared::with_safety(&world, PipelineParams::default(), robot.clone(), sp)
        .unwrap()
        .verify_with(smoothpath::verify::DriveModel::new(robot.clone()))
        .unwrap();
    let comps = Components::new(&paper.inflated);
    let cfg = ExperimentConfig {
        trials: 40,
        seed: 9,
        ..Default::default()
    };
    let eval = Evaluator {
        sim: Some(Simulation::new(&world, robot, Controller::default())),
        checker: None,
    };
    let mut successes = 0;
    for k in 0..cfg.trials {
        let t = run_trial(&safe, &comps, &cfg, k, &eval).unwrap().0;
        let Ok(plan) = &t.plan else { continue };
        let s = plan.safety.as_ref().unwrap();
        assert_eq!(s.required_clearance, 0.07);
        // A safety plan is returned only when its verdict holds.
        assert!(s.met);
        successes += 1;
        assert!(s.min_planned_clearance >= s.required_clearance - 1e-9);
        assert!(plan.smoothed.collision_free);
        let run = t.runs.iter().find(|r| r.path == "smoothed").unwrap();
        assert_eq!(run.contacts, 0, "trial {k}");
        // The default controller's predicted run was proven to keep D_s + 5 mm and
        // physics stays within 1 mm of the prediction (measured), so physics keeps
        // D_s + 4 mm (observed here: 0.0617 m at worst).
        assert!(
            run.min_clearance >= sp.clearance + 0.004,
            "trial {k}: {}",
            run.min_clearance
        );
        assert!(run.reached_goal, "trial {k}");
    }
    // Observed 28 of 40 (74.6 % over 1000 trials of this world).
    assert!(successes >= 25, "only {successes} of 40 succeeded");
}

#[test]
fn start_too_close_for_the_safety_distance_fails_honestly() {
    let world = World::paper_office();
    let safe = Prepared::with_safety(
        &world,
        PipelineParams::default(),
        Robot::default(),
        SafetyParams::default(),
    )
    .unwrap();
    // 0.2 m from the outer wall's inner face: fine for the paper, not for 0.15 + 0.07 m.
    let err = safe
        .plan(Point::new(0.3, 3.0), Point::new(2.6, 3.0), 1)
        .unwrap_err();
    assert!(
        matches!(err, smoothpath::plan::PlanError::StartBlocked(_)),
        "{err}"
    );
    let paper = Prepared::new(&world, PipelineParams::default()).unwrap();
    assert!(paper
        .plan(Point::new(0.3, 3.0), Point::new(2.6, 3.0), 1)
        .is_ok());
}

#[test]
fn shortcut_is_shorter_and_pruned_from_it() {
    let world = World::paper_office();
    let params = PipelineParams {
        shortcut: Some(200),
        ..Default::default()
    };
    let prepared = Prepared::new(&world, params).unwrap();
    let comps = Components::new(&prepared.inflated);
    let cfg = ExperimentConfig::default();
    let mut ratio = 0.0;
    for k in 0..30 {
        let t = run_trial(&prepared, &comps, &cfg, k, &Evaluator::default())
            .unwrap()
            .0;
        let p = t.plan.unwrap();
        let sc = p.shortcut.as_ref().unwrap();
        assert!(sc.length <= p.raw.length + 1e-9);
        let sc_pts = common::from_pairs(&sc.points);
        assert!(smoothpath::validity::polyline_free(
            &prepared.inflated,
            &sc_pts
        ));
        for q in &p.pruned.points {
            assert!(
                sc.points.contains(q),
                "pruned point {q:?} not in the shortcut path"
            );
        }
        assert!(p.smoothed.collision_free);
        ratio += path_length(&sc_pts) / p.raw.length;
    }
    assert!(ratio / 30.0 < 0.85, "mean shortcut ratio {}", ratio / 30.0);
}
