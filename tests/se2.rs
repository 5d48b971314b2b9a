//! The SE(2) fallback search of the safety pipeline, against independent geometry: its
//! paths swept densely with parry2d's distance, a door the footprint cannot pass by
//! construction, and a tight door solved end to end and confirmed in physics.

mod common;

use common::parry_signed_distance;
use smoothpath::collision::{obstacle_rects, FootprintCheck, FootprintChecker};
use smoothpath::geom::{wrap_angle, Point, Vector};
use smoothpath::map::{Cell, OccupancyMap};
use smoothpath::pipeline::{PipelineParams, Prepared, Source};
use smoothpath::plan::{plan_se2, PlanError, Se2Params};
use smoothpath::robot::Robot;
use smoothpath::safety::SafetyParams;
use smoothpath::sim::Simulation;
use smoothpath::track::{Controller, HeadingMode};
use smoothpath::verify::DriveModel;
use smoothpath::world::World;

const REQUIRED: f64 = 0.07;

/// 6 m × 3 m with a 0.2 m wall at x = 2.9..3.1 pierced by a door of `door` metres
/// (a multiple of the 0.02 m cells) from y = 1.28.
fn door_world(door: f64) -> World {
    common::world_where("door", 6.0, 3.0, |x, y| {
        (2.9..3.1).contains(&x) && !(1.28..1.28 + door).contains(&y)
    })
}

fn checker(world: &World) -> FootprintChecker {
    FootprintChecker::new(
        &world.obstacles,
        Robot::default(),
        FootprintCheck {
            required: REQUIRED,
            check_step: 0.02,
            heading_step: 0.05,
            heading_window: 0.1,
        },
    )
}

/// parry2d's signed distance from the footprint at (x, y, θ) to the nearest obstacle
/// rectangle (map edge included).
fn parry_clearance(world: &World, robot: &Robot, x: f64, y: f64, th: f64) -> f64 {
    obstacle_rects(&world.obstacles)
        .iter()
        .map(|r| parry_signed_distance(robot, x, y, th, r))
        .fold(f64::INFINITY, f64::min)
}

/// The polyline driven as the tangent tracker drives it — each leg at its own heading,
/// the shorter turn in place at each vertex — swept at 5 mm and 0.01 rad with parry2d.
fn swept_min(world: &World, points: &[Point]) -> f64 {
    let robot = Robot::default();
    let heading = |a: &Point, b: &Point| (b.y - a.y).atan2(b.x - a.x);
    let mut min = f64::INFINITY;
    for (k, w) in points.windows(2).enumerate() {
        let th = heading(&w[0], &w[1]);
        let n = ((w[1] - w[0]).norm() / 5e-3).ceil().max(1.0) as usize;
        for s in 0..=n {
            let p = w[0] + (w[1] - w[0]) * (s as f64 / n as f64);
            min = min.min(parry_clearance(world, &robot, p.x, p.y, th));
        }
        if let Some(next) = points.get(k + 2) {
            let dth = wrap_angle(heading(&w[1], next) - th);
            let m = (dth.abs() / 0.01).ceil() as usize;
            for s in 0..=m {
                let t = th + dth * s as f64 / m.max(1) as f64;
                min = min.min(parry_clearance(world, &robot, w[1].x, w[1].y, t));
            }
        }
    }
    min
}

#[test]
fn se2_paths_keep_the_requirement_under_an_independent_sweep() {
    // The door admits the footprint head-on only: 0.5 m against 0.3 m + 2 × 0.07 m.
    let world = door_world(0.5);
    let c = checker(&world);
    let bounds = (world.obstacles.origin(), world.obstacles.max_corner());
    for (start, goal) in [
        (Point::new(1.0, 1.5), Point::new(5.0, 1.5)),
        (Point::new(1.0, 0.5), Point::new(5.0, 2.5)),
        (Point::new(2.4, 2.6), Point::new(3.6, 0.4)),
    ] {
        let raw = plan_se2(&c, &Se2Params::default(), REQUIRED, start, goal, bounds).unwrap();
        assert_eq!(raw.points.first(), Some(&start));
        assert_eq!(raw.points.last(), Some(&goal));
        let swept = swept_min(&world, &raw.points);
        eprintln!(
            "{start:?} → {goal:?}: {} vertices, swept min {swept:.4}",
            raw.points.len()
        );
        // f32 parry against the f64 proof: a 0.1 mm allowance.
        assert!(
            swept >= REQUIRED - 1e-4,
            "{start:?} → {goal:?}: swept {swept}"
        );
    }
}

#[test]
fn a_door_narrower_than_the_footprint_plus_twice_the_requirement_is_proven_closed() {
    // 0.40 m < 0.3 m + 2 × 0.07 m: no pose of the footprint fits through the 0.2 m deep
    // door, so the halves are disconnected.
    let world = door_world(0.40);
    let c = checker(&world);
    let bounds = (world.obstacles.origin(), world.obstacles.max_corner());
    let r = plan_se2(
        &c,
        &Se2Params::default(),
        REQUIRED,
        Point::new(1.0, 1.5),
        Point::new(5.0, 1.5),
        bounds,
    );
    assert!(
        matches!(r, Err(PlanError::Se2Exhausted(n)) if n > 1000),
        "{r:?}"
    );
    // A goal that keeps the requirement at no heading is refused at once, as such: its
    // best heading (across the door) keeps (0.40 − 0.30) / 2 = 0.05 m each side. With
    // the windows between lattice headings searched too, the refusal covers every
    // heading (`headings: 0`); without them, the 64 of the lattice.
    for (end_windows, searched) in [(true, 0), (false, 64)] {
        let r = plan_se2(
            &c,
            &Se2Params {
                end_windows,
                ..Se2Params::default()
            },
            REQUIRED,
            Point::new(1.0, 1.5),
            Point::new(2.7, 1.5),
            bounds,
        );
        assert!(
            matches!(r, Err(PlanError::GoalNoPose { best, headings, .. })
                if (best - 0.05).abs() < 1e-9 && headings == searched),
            "{r:?}"
        );
    }
}

#[test]
fn the_safety_pipeline_passes_a_tight_door_and_physics_confirms_it() {
    let world = door_world(0.46);
    let robot = Robot::default();
    let sp = SafetyParams::default();
    let safe = Prepared::with_safety(&world, PipelineParams::default(), robot.clone(), sp)
        .unwrap()
        .verify_with(DriveModel::new(robot.clone()))
        .unwrap();
    let plan = safe
        .plan(Point::new(1.0, 1.5), Point::new(5.0, 1.5), 7)
        .unwrap();
    let s = plan.safety.as_ref().unwrap();
    let p = s.prediction.as_ref().unwrap();
    eprintln!(
        "source {:?}, proven {}",
        plan.source, p.verdict.proven_clearance
    );
    // 1 cm of slack each side: the disc search cannot thread it, the SE(2) search does.
    assert_eq!(plan.source, Source::Se2Search);
    assert!(p.verdict.proven_clearance >= sp.clearance + 0.005);
    // Geometry caps any passage of the door at (0.46 − 0.30) / 2 = 0.08 m.
    assert!(p.verdict.proven_clearance <= 0.08 + 1e-9);
    let run = Simulation::new(&world, robot, Controller::default())
        .follow_route(&plan.route())
        .unwrap();
    assert!(run.reached_goal);
    assert_eq!(run.contacts, 0);
    eprintln!("physics min {}", run.min_clearance);
    assert!(
        (sp.clearance..=0.08).contains(&run.min_clearance),
        "physics min {}",
        run.min_clearance
    );
}

/// 4 m × 4 m: a corridor 0.48 m high (y 1.00–1.48, x 0.5–3.0) that the footprint fits
/// only lengthwise (0.3 + 2 × 0.07 ≤ 0.48 < 0.5 + 2 × 0.07), joined at its end to a shaft
/// 0.66 m wide (x 2.34–3.00, up to y 3.5) where it cannot turn either (a turn needs
/// 2 × (0.2915 + 0.07) = 0.72 m): the shaft is reached only by translating sideways.
fn sideways_world() -> World {
    common::world_where("sideways", 4.0, 4.0, |x, y| {
        let corridor = (0.5..3.0).contains(&x) && (1.0..1.48).contains(&y);
        let shaft = (2.34..3.0).contains(&x) && (1.0..3.5).contains(&y);
        !(corridor || shaft)
    })
}

/// The route as planned — each leg at its planned heading, the shorter turn in place at
/// each vertex — swept at 5 mm and 0.01 rad with parry2d.
fn swept_planned(world: &World, points: &[Point], headings: &[f64]) -> f64 {
    let robot = Robot::default();
    let mut min = f64::INFINITY;
    for (k, w) in points.windows(2).enumerate() {
        let th = headings[k];
        let n = ((w[1] - w[0]).norm() / 5e-3).ceil().max(1.0) as usize;
        for s in 0..=n {
            let p = w[0] + (w[1] - w[0]) * (s as f64 / n as f64);
            min = min.min(parry_clearance(world, &robot, p.x, p.y, th));
        }
        let dth = wrap_angle(headings[k + 1] - th);
        let m = (dth.abs() / 0.01).ceil().max(1.0) as usize;
        for s in 0..=m {
            let t = th + dth * s as f64 / m as f64;
            min = min.min(parry_clearance(world, &robot, w[1].x, w[1].y, t));
        }
    }
    min
}

#[test]
fn a_shaft_reached_only_sideways_is_solved_by_the_planned_heading_tracker() {
    let world = sideways_world();
    let robot = Robot::default();
    let sp = SafetyParams::default();
    let (start, goal) = (Point::new(1.0, 1.24), Point::new(2.67, 3.0));
    let c = checker(&world);
    let bounds = (world.obstacles.origin(), world.obstacles.max_corner());
    // Driving along the heading, the shaft is proven unreachable (the goal itself is
    // valid: an exhausted search, not a refused goal).
    let r = plan_se2(&c, &Se2Params::default(), REQUIRED, start, goal, bounds);
    assert!(
        matches!(r, Err(PlanError::Se2Exhausted(n)) if n > 0),
        "{r:?}"
    );
    // Translating sideways, it is reached, and the route keeps the requirement under an
    // independent sweep (f32 parry against the f64 proof: 0.1 mm allowance).
    let sideways = Se2Params {
        sideways: true,
        ..Se2Params::default()
    };
    let raw = plan_se2(&c, &sideways, REQUIRED, start, goal, bounds).unwrap();
    let headings = raw.headings.as_deref().unwrap();
    let swept = swept_planned(&world, &raw.points, headings);
    eprintln!("{} vertices, swept min {swept:.4}", raw.points.len());
    assert!(swept >= REQUIRED - 1e-4, "swept {swept}");
    // End to end under each heading mode of the safety pipeline.
    for heading in [HeadingMode::Planned, HeadingMode::Tangent] {
        let model = DriveModel {
            controller: Controller {
                heading,
                ..Controller::default()
            },
            ..DriveModel::new(robot.clone())
        };
        let safe = Prepared::with_safety(&world, PipelineParams::default(), robot.clone(), sp)
            .unwrap()
            .verify_with(model.clone())
            .unwrap();
        let plan = safe.plan(start, goal, 3);
        if heading == HeadingMode::Tangent {
            assert!(plan.is_err(), "tangent heading cannot enter the shaft");
            continue;
        }
        let plan = plan.unwrap();
        assert_eq!(plan.source, Source::Se2Search);
        let p = plan.safety.as_ref().unwrap().prediction.as_ref().unwrap();
        assert!(p.verdict.proven_clearance >= sp.clearance + model.margin);
        let run = Simulation::new(&world, robot.clone(), model.controller)
            .follow_route(&plan.route())
            .unwrap();
        eprintln!(
            "proven {:.4}, physics min {:.4}",
            p.verdict.proven_clearance, run.min_clearance
        );
        assert!(run.reached_goal);
        assert_eq!(run.contacts, 0);
        // Geometry caps the shaft at (0.66 − 0.5) / 2 = 0.08 m at heading 0.
        assert!(
            (sp.clearance..=0.08 + 1e-3).contains(&run.min_clearance),
            "physics min {}",
            run.min_clearance
        );
        // Up the shaft the long axis stays across it: the body moved sideways.
        let traj = run.trajectory.as_ref().unwrap();
        let up: Vec<_> = traj.iter().filter(|q| q[2] > 2.0).collect();
        assert!(!up.is_empty());
        assert!(up.iter().all(|q| wrap_angle(q[3]).abs() < 0.05));
        // Without its headings the same path cannot be driven safely.
        let blind = Simulation::new(&world, robot.clone(), model.controller)
            .follow(plan.smoothed_points())
            .unwrap();
        assert!(blind.contacts > 0 || !blind.reached_goal || blind.min_clearance < sp.clearance);
    }
}

/// The optimisation mode's taut SE(2) paths: through the door's middle the straight line
/// is the shortest way (geometry: the footprint keeps 0.1 m > 0.07 m from both jambs), so
/// the taut path must be that line within 1 %, never longer than the plain search's, and
/// still keep the requirement under the independent parry2d sweep.
#[test]
fn taut_se2_paths_are_pulled_straight_and_still_keep_the_requirement() {
    let world = door_world(0.5);
    let c = checker(&world);
    let bounds = (world.obstacles.origin(), world.obstacles.max_corner());
    let plain = Se2Params {
        sideways: true,
        ..Se2Params::default()
    };
    let taut = Se2Params {
        taut: true,
        ..plain
    };
    let len = |p: &[Point]| smoothpath::geom::path_length(p);
    for (start, goal, shortest) in [
        (Point::new(1.0, 1.53), Point::new(5.0, 1.53), Some(4.0)),
        (Point::new(1.0, 0.5), Point::new(5.0, 2.5), None),
        (Point::new(2.4, 2.6), Point::new(3.6, 0.4), None),
    ] {
        let a = plan_se2(&c, &plain, REQUIRED, start, goal, bounds).unwrap();
        let b = plan_se2(&c, &taut, REQUIRED, start, goal, bounds).unwrap();
        let swept = swept_planned(&world, &b.points, b.headings.as_deref().unwrap());
        eprintln!(
            "{start:?} → {goal:?}: plain {:.4} m, taut {:.4} m ({} vertices), swept {swept:.4}",
            len(&a.points),
            len(&b.points),
            b.points.len()
        );
        assert_eq!(b.points.first(), Some(&start));
        assert_eq!(b.points.last(), Some(&goal));
        assert!(len(&b.points) <= len(&a.points) + 1e-9);
        assert!(swept >= REQUIRED - 1e-4, "swept {swept}");
        if let Some(s) = shortest {
            assert!(len(&b.points) <= 1.01 * s, "taut {}", len(&b.points));
        }
    }
}

/// A search cut short by its budget says so, with the budget and the flag that raises it;
/// the same query with the default budget is solved (the shaft above, planned heading).
#[test]
fn a_budget_limited_fallback_names_its_budget_and_flag() {
    let world = sideways_world();
    let robot = Robot::default();
    let (start, goal) = (Point::new(1.0, 1.24), Point::new(2.67, 3.0));
    let model = DriveModel::new(robot.clone());
    let plan_with = |sp: SafetyParams| {
        Prepared::with_safety(&world, PipelineParams::default(), robot.clone(), sp)
            .unwrap()
            .verify_with(model.clone())
            .unwrap()
            .plan(start, goal, 3)
    };
    assert!(plan_with(SafetyParams::default()).is_ok());
    let e = plan_with(SafetyParams {
        se2_max_expansions: Some(3),
        ..SafetyParams::default()
    })
    .unwrap_err()
    .to_string();
    // The fine search gave up at 3, the coarse one at twice that: the last budget stands.
    assert!(
        e.contains("gave up after 6 expansions (raise --se2-max-expansions)"),
        "{e}"
    );
    let bad = SafetyParams {
        se2_max_expansions: Some(0),
        ..SafetyParams::default()
    };
    let err = bad.validate().unwrap_err();
    assert_eq!(err.name, "se2_max_expansions");
}

/// Four posts of one 5 mm cell in an open 5 m × 4 m room, beside the four corners of
/// the footprint placed at the returned pose with its long axis at 92.8° (between the
/// lattice's 90° and 95.6°), 6 mm beyond the requirement: there it keeps 0.07 m only
/// within about ±1.5° of that heading.
fn posts_world() -> (World, Point) {
    let res = 0.005;
    let (nw, nh) = (1000usize, 800usize);
    let centre = Point::new(3.0, 2.0);
    let h = 92.8f64.to_radians();
    let (u, v) = (
        Vector::new(h.cos(), h.sin()),
        Vector::new(-h.sin(), h.cos()),
    );
    let lateral = 0.15 + REQUIRED + 0.006 + 0.5 * res;
    let mut cells = vec![Cell::Free; nw * nh];
    for (a, b) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let p = centre + u * (0.22 * a) + v * (lateral * b);
        let (i, j) = ((p.x / res) as usize, (p.y / res) as usize);
        cells[j * nw + i] = Cell::Occupied;
    }
    let world = World::from_map(OccupancyMap {
        name: "posts".into(),
        width: nw,
        height: nh,
        resolution: res,
        origin: Point::origin(),
        cells,
    });
    (world, centre)
}

/// Headings (1e-4 rad apart over the whole turn) at which parry2d's clearance of the
/// footprint at `p` keeps `required`.
fn parry_window(world: &World, p: Point, required: f64) -> Vec<f64> {
    let robot = Robot::default();
    let rects = obstacle_rects(&world.obstacles);
    let n = (std::f64::consts::TAU / 1e-4) as usize;
    (0..n)
        .map(|k| k as f64 * 1e-4)
        .filter(|&t| {
            rects
                .iter()
                .map(|r| parry_signed_distance(&robot, p.x, p.y, t, r))
                .fold(f64::INFINITY, f64::min)
                >= required
        })
        .collect()
}

#[test]
fn an_end_that_fits_only_between_lattice_headings_is_found_and_reached() {
    let (world, goal) = posts_world();
    let bounds = (world.obstacles.origin(), world.obstacles.max_corner());
    // The oracle: parry2d finds the window, and it holds none of the 64 lattice headings.
    let window = parry_window(&world, goal, REQUIRED);
    let step = std::f64::consts::TAU / 64.0;
    // The footprint is symmetric: the window and its twin half a turn away.
    let near = |t: f64, c: f64| wrap_angle(t - c).abs() < 0.1;
    let c = 92.8f64.to_radians();
    assert!(!window.is_empty());
    assert!(window
        .iter()
        .all(|&t| near(t, c) || near(t, c + std::f64::consts::PI)));
    let widest = window
        .iter()
        .map(|&t| {
            wrap_angle(t - c)
                .abs()
                .min(wrap_angle(t - c - std::f64::consts::PI).abs())
        })
        .fold(0.0f64, f64::max);
    eprintln!(
        "window ±{:.2}° about 92.8°, {} samples",
        widest.to_degrees(),
        window.len()
    );
    assert!(
        widest < 2.5f64.to_radians(),
        "the window reaches a lattice heading"
    );
    assert!((0..64).all(|k| parry_clearance(
        &world,
        &Robot::default(),
        goal.x,
        goal.y,
        k as f64 * step
    ) < REQUIRED));
    let c = checker(&world);
    let start = Point::new(1.0, 1.0);
    for sideways in [false, true] {
        let lattice_only = Se2Params {
            sideways,
            end_windows: false,
            ..Se2Params::default()
        };
        let r = plan_se2(&c, &lattice_only, REQUIRED, start, goal, bounds);
        assert!(matches!(r, Err(PlanError::GoalNoPose { .. })), "{r:?}");
        let windows = Se2Params {
            end_windows: true,
            ..lattice_only
        };
        let raw = plan_se2(&c, &windows, REQUIRED, start, goal, bounds).unwrap();
        let end = *raw.points.last().unwrap();
        assert!((end - goal).norm() < 1e-9);
        let swept = match raw.headings.as_deref() {
            Some(h) => swept_planned(&world, &raw.points, h),
            None => swept_min(&world, &raw.points),
        };
        let n = raw.points.len();
        let arrival = match raw.headings.as_deref() {
            Some(h) => h[n - 2],
            None => (raw.points[n - 1] - raw.points[n - 2])
                .y
                .atan2((raw.points[n - 1] - raw.points[n - 2]).x),
        };
        let at_goal = parry_clearance(&world, &Robot::default(), goal.x, goal.y, arrival);
        eprintln!(
            "sideways {sideways}: {n} vertices, arrival {:.3}°, parry at the goal {at_goal:.5}, swept {swept:.5}",
            arrival.to_degrees()
        );
        assert!(at_goal >= REQUIRED - 1e-5, "{at_goal}");
        assert!(swept >= REQUIRED - 1e-4, "swept {swept}");
        // And from the window as a start, back out to the open room.
        let r = plan_se2(&c, &lattice_only, REQUIRED, goal, start, bounds);
        assert!(matches!(r, Err(PlanError::StartNoPose { .. })), "{r:?}");
        let raw = plan_se2(&c, &windows, REQUIRED, goal, start, bounds).unwrap();
        let swept = match raw.headings.as_deref() {
            Some(h) => swept_planned(&world, &raw.points, h),
            None => swept_min(&world, &raw.points),
        };
        eprintln!("out: {} vertices, swept {swept:.5}", raw.points.len());
        assert!(swept >= REQUIRED - 1e-4, "swept {swept}");
    }
    // 1 cm toward one pair of posts no heading keeps the requirement (parry2d finds none
    // either), and the refusal says that every heading was searched.
    let h = 92.8f64.to_radians();
    let off = goal + Vector::new(-h.sin(), h.cos()) * 0.01;
    assert!(parry_window(&world, off, REQUIRED).is_empty());
    let windows = Se2Params {
        end_windows: true,
        ..Se2Params::default()
    };
    let e = plan_se2(&c, &windows, REQUIRED, start, off, bounds).unwrap_err();
    assert!(
        matches!(e, PlanError::GoalNoPose { headings: 0, .. }),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("at no heading (the windows between"),
        "{e}"
    );
}

/// Clutter, trial 36 of `experiment --safety 0.05 --heading tangent` with a 0.6 × 0.4 m
/// base turning 0.1 m behind its centroid: the disc rounds fail and the drive-along-heading
/// SE(2) fallback's path ends in a half turn in place at (9.51, 9.19), where turning
/// through heading 0 would hit the wall (parry2d) and turning through π keeps 0.11 m.
#[test]
fn the_tangent_tracker_drives_the_fallback_leg_by_leg_and_turns_the_proven_way() {
    let world = World::resolve("clutter").unwrap();
    let pts =
        smoothpath::footprint::parse_nav2("[[0.4,0.2],[0.4,-0.2],[-0.2,-0.2],[-0.2,0.2]]").unwrap();
    let robot = Robot::with_footprint(smoothpath::footprint::Footprint::polygon(&pts).unwrap());
    let at = Point::new(9.506380803492, 9.187995261918);
    let clear = |th: f64| parry_clearance(&world, &robot, at.x, at.y, th);
    assert!(
        clear(0.0) < 0.0,
        "the short way round is blocked: {}",
        clear(0.0)
    );
    assert!(clear(std::f64::consts::PI) > 0.1);
    let model = DriveModel {
        controller: Controller {
            heading: HeadingMode::Tangent,
            ..Controller::default()
        },
        ..DriveModel::new(robot.clone())
    };
    let mut params = PipelineParams::default();
    params.inflate.width = robot.footprint.inflation_width();
    let sp = SafetyParams::default();
    let safe = Prepared::with_safety(&world, params, robot.clone(), sp)
        .unwrap()
        .verify_with(model.clone())
        .unwrap();
    let (start, goal) = (
        Point::new(2.5493595310449275, 4.259985377544668),
        Point::new(9.61274319146644, 6.110164198306092),
    );
    let plan = safe.plan(start, goal, 1213155998070047303).unwrap();
    assert_eq!(plan.source, Source::Se2Search);
    // Its headings are its legs' directions: the tracker drives it along its heading.
    let route = plan.route();
    let h = route
        .headings
        .expect("the fallback's path carries its headings");
    for (k, w) in route.points.windows(2).enumerate() {
        let leg = (w[1].y - w[0].y).atan2(w[1].x - w[0].x);
        assert!(
            wrap_angle(h[k] - leg).abs() < 1e-6,
            "leg {k}: {} vs {leg}",
            h[k]
        );
    }
    let run = Simulation::new(&world, robot.clone(), model.controller)
        .follow_route(&route)
        .unwrap();
    common::assert_drove_clear(&run, "tangent fallback", sp.clearance);
    // At the half turn the body swings through π, never through 0; parry2d confirms
    // every pose it took there.
    let traj = run.trajectory.as_ref().unwrap();
    let turning: Vec<_> = traj
        .iter()
        .filter(|q| (Point::new(q[1], q[2]) - at).norm() < 0.02)
        .collect();
    assert!(turning
        .iter()
        .any(|q| wrap_angle(q[3] - std::f64::consts::PI).abs() < 0.1));
    assert!(turning.iter().all(|q| wrap_angle(q[3]).abs() > 1.0));
    for q in traj.iter().step_by(5) {
        let c = parry_clearance(&world, &robot, q[1], q[2], q[3]);
        assert!(c >= sp.clearance - 1e-4, "pose {q:?}: parry2d {c}");
    }
}
