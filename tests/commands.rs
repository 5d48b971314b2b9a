//! Commands a real base accepts (issue 26 item 5): an angular acceleration limit that the
//! rapier body's own recorded rotation obeys (and the prediction's commands alike), and
//! a speed command that follows the regulation instead of toggling between full
//! acceleration and full braking. The oracle is the physics body's recorded poses and
//! velocities (rapier's integrator, in f32), differenced here.

mod common;

use smoothpath::geom::wrap_angle;
use smoothpath::prelude::*;
use smoothpath::track::kinematic;
use smoothpath::track::smoothness::measure;
use smoothpath::verify::DriveModel;

/// Largest |Δω| / dt of a physics run, from the body's recorded headings.
fn peak_angular_accel(run: &SimReport) -> f64 {
    let t = run.trajectory.as_deref().unwrap();
    let w: Vec<f64> = t
        .windows(2)
        .map(|p| wrap_angle(p[1][3] - p[0][3]) / run.dt)
        .collect();
    w.windows(2)
        .map(|x| (x[1] - x[0]).abs() / run.dt)
        .fold(0.0, f64::max)
}

#[test]
fn the_turn_rate_changes_no_faster_than_max_angular_accel_in_physics_and_prediction() {
    let world = World::paper_office();
    // The paper pipeline's raw path: corners where the tracker turns hard.
    let plan = Prepared::new(&world, PipelineParams::default())
        .unwrap()
        .plan(Point::new(1.0, 3.0), Point::new(8.0, 8.0), 5)
        .unwrap();
    let free = Robot {
        max_angular_accel: None,
        ..Robot::default()
    };
    // Nav2's limit is the default.
    let limited = Robot::default();
    assert_eq!(limited.max_angular_accel, Some(3.2));
    let unlimited = Simulation::new(&world, free, Controller::default())
        .follow(&plan.raw.points)
        .unwrap();
    let run = Simulation::new(&world, limited.clone(), Controller::default())
        .follow(&plan.raw.points)
        .unwrap();
    assert!(run.reached_goal && unlimited.reached_goal);
    // Without the limit the turn rate jumps (the test can fail); with it the body's
    // rotation stays within 3.2 rad/s² up to its f32 headings' rounding.
    let (free_peak, peak) = (peak_angular_accel(&unlimited), peak_angular_accel(&run));
    eprintln!("peak angular accel: unlimited {free_peak}, limited {peak}");
    assert!(free_peak > 100.0, "{free_peak}");
    assert!(peak <= 3.2 + 0.01, "{peak}");
    assert!(peak >= 3.0, "the limit is reached at the corners: {peak}");
    // The prediction (f64) commands within α·dt of its last turn rate, exactly.
    let p = kinematic::predict(
        &plan.raw.points,
        &limited,
        &Controller::default(),
        &Default::default(),
    )
    .unwrap();
    assert!(p.reached_goal());
    let dw = p
        .commands
        .windows(2)
        .map(|c| (c[1][2] - c[0][2]).abs())
        .fold(0.0, f64::max);
    assert!(dw <= 3.2 * 0.01 + 1e-12, "{dw}");
    // And the measure the README's table uses agrees with the differences above.
    let v: Vec<(f64, f64)> = run.telemetry.iter().map(|s| (s.vx, s.vy)).collect();
    let m = measure(run.trajectory.as_deref().unwrap(), &v, run.dt);
    assert!((m.peak_angular_accel - peak).abs() < 1e-9);
}

/// The issue's run: `simulate --safety 0.05`, seed 5, (1, 3) → (8, 8) on paper_office.
fn issue_run(robot: Robot, speed_smoothing_time: Option<f64>) -> SimReport {
    let world = World::paper_office();
    let mut model = DriveModel::new(robot.clone());
    model.controller.speed_smoothing_time = speed_smoothing_time;
    let safety = SafetyParams {
        clearance: 0.05,
        ..SafetyParams::default()
    };
    let prepared = Prepared::for_drive(&world, PipelineParams::default(), model, safety).unwrap();
    let plan = prepared
        .plan(Point::new(1.0, 3.0), Point::new(8.0, 8.0), 5)
        .unwrap();
    let run = prepared.simulation().follow(&plan).unwrap();
    common::assert_drove_clear(&run, "issue run", 0.05);
    run
}

#[test]
fn the_smoothed_speed_law_follows_the_regulation_without_chatter() {
    let v =
        |r: &SimReport| -> Vec<(f64, f64)> { r.telemetry.iter().map(|s| (s.vx, s.vy)).collect() };
    let before = Robot {
        max_angular_accel: None,
        ..Robot::default()
    };
    let toggled = issue_run(before, None);
    let m0 = measure(
        toggled.trajectory.as_deref().unwrap(),
        &v(&toggled),
        toggled.dt,
    );
    // The defaults: Nav2's angular limit and the 0.1 s filter.
    assert_eq!(Controller::default().speed_smoothing_time, Some(0.1));
    let smooth = issue_run(Robot::default(), Some(0.1));
    let m1 = measure(
        smooth.trajectory.as_deref().unwrap(),
        &v(&smooth),
        smooth.dt,
    );
    // The step-by-step law reverses its acceleration about 20 times a second here, at
    // the full ±1 m/s² (a jerk of 200 m/s³); the filtered one about once a second.
    eprintln!("step-by-step {m0:?}\nsmoothed {m1:?}");
    assert!(m0.reversals_per_second() > 15.0, "{m0:?}");
    assert!(m0.peak_jerk > 190.0, "{m0:?}");
    assert!(m1.reversals_per_second() < 1.5, "{m1:?}");
    // The filter's jerk bound, a_max / τ = 10 m/s³, holds on this run (f32 velocities).
    assert!(m1.peak_jerk <= 10.05, "{m1:?}");
    assert!(m1.peak_angular_accel <= 3.21, "{m1:?}");
    // Smooth is not slow: the goal within 10 % of the toggled run's time.
    let (t0, t1) = (toggled.time_to_goal.unwrap(), smooth.time_to_goal.unwrap());
    assert!(t1 <= 1.1 * t0, "{t1} vs {t0}");
}

#[test]
fn bad_limits_are_refused_naming_the_flag() {
    for (flag, value, want) in [
        ("--max-angular-accel", "-1", "--max-angular-accel must be"),
        (
            "--max-angular-accel",
            "1e9",
            "--max-angular-accel must be at most",
        ),
        (
            "--speed-smoothing-time",
            "NaN",
            "--speed-smoothing-time must be",
        ),
        (
            "--speed-smoothing-time",
            "100",
            "--speed-smoothing-time must be at most",
        ),
    ] {
        let out = common::smoothpath(&["simulate", "--start", "1,3", "--goal", "8,8", flag, value]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{flag} {value}: {err}");
        assert!(err.contains(want), "{flag} {value}: {err}");
    }
    // A limit and the flag that drops it, or a filter and the law without it, is usage.
    for (a, b) in [
        ("--max-angular-accel=3", "--no-max-angular-accel"),
        ("--speed-smoothing-time=0.2", "--step-speed-law"),
    ] {
        let out = common::smoothpath(&["simulate", "--start", "1,3", "--goal", "8,8", a, b]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{a} {b}: {err}");
        assert!(err.contains("cannot be used with"), "{a} {b}: {err}");
    }
}
