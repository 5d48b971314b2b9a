//! Physics validation: walls stop the robot, clearance is exact, headings behave.

mod common;

use common::parry_signed_distance;
use smoothpath::geom::Point;
use smoothpath::map::{Cell, OccupancyMap};
use smoothpath::sim::{obstacle_rects, Controller, HeadingMode, PhysicsScene, Robot, Simulation};
use smoothpath::world::World;

/// A free map of `w × h` metres at 0.02 m/px with the given blocked rectangles (metres).
fn world_with(w: f64, h: f64, blocks: &[(f64, f64, f64, f64)]) -> World {
    let res = 0.02;
    let (nw, nh) = ((w / res).round() as usize, (h / res).round() as usize);
    let mut cells = vec![Cell::Free; nw * nh];
    for &(x0, y0, x1, y1) in blocks {
        for j in (y0 / res).round() as usize..(y1 / res).round() as usize {
            for i in (x0 / res).round() as usize..(x1 / res).round() as usize {
                cells[j * nw + i] = Cell::Occupied;
            }
        }
    }
    World::from_map(OccupancyMap {
        name: "test".into(),
        width: nw,
        height: nh,
        resolution: res,
        origin: Point::origin(),
        cells,
    })
}

fn sim(world: &World, heading: HeadingMode) -> Simulation {
    Simulation::new(
        world,
        Robot::default(),
        Controller {
            heading,
            ..Controller::default()
        },
    )
}

#[test]
fn wall_stops_the_robot_without_tunnelling() {
    let world = world_with(6.0, 3.0, &[(3.0, 0.0, 3.1, 3.0)]);
    let run = sim(&world, HeadingMode::Tangent)
        .follow(&[Point::new(1.0, 1.5), Point::new(5.0, 1.5)])
        .unwrap();
    assert!(run.contacts > 0);
    assert!(!run.reached_goal);
    assert!(run.stalled, "pushing into a wall ends as stalled");
    let max_x = run
        .trajectory
        .unwrap()
        .iter()
        .map(|s| s[1])
        .fold(f64::MIN, f64::max);
    // Observed: centre at 2.750006, penetration 6 µm (0.5 m/s, 0.01 s steps).
    assert!(max_x <= 3.0 - 0.25 + 1e-4, "centre reached x = {max_x}");
    assert!(run.max_penetration < 1e-4, "{}", run.max_penetration);
    assert_eq!(
        run.contact_flags.last(),
        Some(&true),
        "it ends resting against the wall"
    );
}

#[test]
fn clearance_parallel_to_wall_is_offset_minus_half_width() {
    let world = world_with(6.0, 3.0, &[(0.0, 0.0, 6.0, 0.5)]);
    for offset in [0.2, 0.4] {
        let y = 0.5 + offset;
        let run = sim(&world, HeadingMode::Tangent)
            .follow(&[Point::new(1.0, y), Point::new(5.0, y)])
            .unwrap();
        assert!(run.reached_goal);
        assert_eq!(run.contacts, 0);
        assert!(
            (run.min_clearance - (offset - 0.15)).abs() < 1e-3,
            "offset {offset}: {}",
            run.min_clearance
        );
    }
}

#[test]
fn open_space_reaches_goal_without_contact() {
    let world = world_with(6.0, 6.0, &[]);
    let path = [
        Point::new(1.0, 1.0),
        Point::new(3.0, 1.5),
        Point::new(4.5, 4.5),
    ];
    let run = sim(&world, HeadingMode::Tangent).follow(&path).unwrap();
    assert!(run.reached_goal);
    assert_eq!(run.contacts, 0);
    let end = run.trajectory.as_ref().unwrap().last().unwrap();
    assert!((end[1] - 4.5).hypot(end[2] - 4.5) <= Controller::default().goal_tolerance);
    assert!(run.time_to_goal.is_some());
    assert!(run.distance_driven > 4.5);
}

#[test]
fn right_angle_turn_heading_modes() {
    let world = world_with(6.0, 6.0, &[]);
    let path = [
        Point::new(1.0, 1.0),
        Point::new(4.0, 1.0),
        Point::new(4.0, 4.0),
    ];
    let robot = Robot::default();
    // Tangent: the long axis ends along the second leg (+y) and never turns faster than allowed.
    let run = sim(&world, HeadingMode::Tangent).follow(&path).unwrap();
    assert!(run.reached_goal);
    let traj = run.trajectory.unwrap();
    let end = traj.last().unwrap();
    assert!(
        (end[3] - std::f64::consts::FRAC_PI_2).abs() < 0.05,
        "end heading {}",
        end[3]
    );
    for w in traj.windows(2) {
        let rate = smoothpath::geom::wrap_angle(w[1][3] - w[0][3]).abs() / run.dt;
        assert!(rate <= robot.max_turn_rate + 1e-3, "turn rate {rate}");
    }
    // Fixed: the heading stays at the direction from start to goal (π/4 here) all the
    // way, or at the one given.
    let run = sim(&world, HeadingMode::Fixed).follow(&path).unwrap();
    assert!(run.reached_goal);
    for s in run.trajectory.unwrap() {
        let off = (s[3] - std::f64::consts::FRAC_PI_4).abs();
        assert!(off < 1e-3, "heading drifted to {}", s[3]);
    }
    let given = Simulation::new(
        &world,
        Robot::default(),
        Controller {
            heading: HeadingMode::Fixed,
            fixed_heading: Some(0.0),
            ..Controller::default()
        },
    );
    let run = given.follow(&path).unwrap();
    assert!(run.reached_goal);
    for s in run.trajectory.unwrap() {
        assert!(s[3].abs() < 1e-3, "heading drifted to {}", s[3]);
    }
}

#[test]
fn fast_clearance_matches_brute_force() {
    let world = World::paper_office();
    let rects = obstacle_rects(&world.obstacles);
    let robot = Robot::default();
    let mut rng = smoothpath::rng::Rng::new(11, 0);
    for _ in 0..2000 {
        let (x, y, th) = (
            rng.uniform(0.0, 10.0),
            rng.uniform(0.0, 10.0),
            rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
        );
        let scene = PhysicsScene::new(rects.clone(), &robot, Point::new(x, y), th, 0.01);
        let fast = scene.clearance();
        let brute = rects
            .iter()
            .map(|r| parry_signed_distance(&robot, x, y, th, r))
            .fold(f64::INFINITY, f64::min);
        assert!(
            (fast - brute).abs() < 2e-4,
            "pose ({x}, {y}, {th}): fast {fast} vs brute {brute}"
        );
    }
}

#[test]
fn seams_between_rectangles_do_not_split_a_contact() {
    // A wall whose top is flat at y = 0.5 but whose bottom is jagged, so it is merged
    // into several rectangles with seams along the top surface.
    let mut blocks = vec![(0.0, 0.2, 6.0, 0.5)];
    for k in 0..12 {
        blocks.push((k as f64 * 0.5, 0.0, k as f64 * 0.5 + 0.24, 0.2));
    }
    let world = world_with(6.0, 3.0, &blocks);
    let s = sim(&world, HeadingMode::Tangent);
    assert!(s.obstacle_count() > 10);
    // Drive along the wall 1 cm closer than the half width: it touches all the way.
    let run = s
        .follow(&[Point::new(1.0, 0.64), Point::new(5.0, 0.64)])
        .unwrap();
    assert!(run.contact_steps > 100);
    assert_eq!(run.contacts, 1, "one continuous contact");
}

#[test]
fn same_path_same_report() {
    let world = World::paper_office();
    let path = [
        Point::new(1.0, 3.0),
        Point::new(3.0, 3.0),
        Point::new(3.5, 4.5),
    ];
    let s = sim(&world, HeadingMode::Tangent);
    let a = serde_json::to_string(&s.follow(&path).unwrap()).unwrap();
    let b = serde_json::to_string(&s.follow(&path).unwrap()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn cusp_turns_in_place_and_reaches_the_goal() {
    // Regression: a path that doubles back (a cusp, as clustered control points make)
    // must not leave the robot translating while rotated, nor stall at the cusp.
    let world = world_with(6.0, 6.0, &[]);
    let mut path: Vec<Point> = (0..=100)
        .map(|k| Point::new(1.0 + 0.02 * k as f64, 3.0))
        .collect();
    path.extend((1..=100).map(|k| Point::new(3.0 - 0.02 * k as f64, 3.0 + 0.0002 * k as f64)));
    // The heading-window model of the planned-path check describes the tangent law.
    let run = Simulation::new(
        &world,
        Robot::default(),
        Controller {
            steering: smoothpath::track::Steering::Tangent,
            ..Controller::default()
        },
    )
    .follow(&path)
    .unwrap();
    assert!(
        run.reached_goal,
        "stalled {} at {:?}",
        run.stalled,
        run.trajectory.as_ref().and_then(|t| t.last())
    );
    // The safety checks' model of the tracker: its heading stays within the range of the
    // path's leg headings within 0.1 m of arc length of where it is (plus a small lag).
    let mut cum = vec![0.0];
    for w in path.windows(2) {
        cum.push(cum.last().unwrap() + (w[1] - w[0]).norm());
    }
    let leg_heading = |k: usize| (path[k + 1].y - path[k].y).atan2(path[k + 1].x - path[k].x);
    for st in run.trajectory.unwrap() {
        let p = Point::new(st[1], st[2]);
        let (k, _) = (0..path.len() - 1)
            .map(|k| {
                (
                    k,
                    smoothpath::geom::segment_distance(&p, &path[k], &path[k + 1]).0,
                )
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let near: Vec<f64> = (0..path.len() - 1)
            .filter(|&j| cum[j + 1] >= cum[k] - 0.1 && cum[j] <= cum[k + 1] + 0.1)
            .map(leg_heading)
            .collect();
        let dist = |h: f64| {
            near.iter()
                .map(|&t| smoothpath::geom::wrap_angle(h - t).abs())
                .fold(f64::INFINITY, f64::min)
        };
        let (lo, hi) = near
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                (a.min(t), b.max(t))
            });
        let inside = st[3] >= lo - 0.05 && st[3] <= hi + 0.05;
        assert!(
            inside || dist(st[3]) < 0.05,
            "t {}: heading {} outside the legs' range [{lo}, {hi}]",
            st[0],
            st[3]
        );
    }
}

#[test]
fn corner_of_infinite_curvature_is_passed() {
    // Regression: tripled control points put many samples on one corner; the curvature
    // limit there must not freeze the robot short of the corner.
    let world = world_with(6.0, 6.0, &[]);
    let corner = Point::new(3.0, 1.0);
    let mut path = vec![Point::new(1.0, 1.0)];
    path.extend(
        std::iter::repeat_n(corner, 5)
            .enumerate()
            .map(|(k, c)| c + smoothpath::geom::Vector::new(1e-7 * k as f64, 0.0)),
    );
    path.push(Point::new(3.0, 4.0));
    let run = sim(&world, HeadingMode::Tangent).follow(&path).unwrap();
    assert!(run.reached_goal && !run.stalled);
}

/// A wall far thinner than one step's travel: 1 cm against 25 cm per step (5 m/s at the
/// 0.05 s step). Pushed into it for 100 steps, the robot never passes it and ends
/// resting on the near side (observed: front at most 0.45 mm into the wall).
/// Rapier's speculative contacts stop it here even with CCD off (measured); the test pins
/// what users rely on, whichever mechanism provides it.
#[test]
fn a_wall_thinner_than_one_step_is_not_tunnelled() {
    use smoothpath::map::Rect;
    let wall = Rect {
        min: Point::new(3.0, -1.0),
        max: Point::new(3.01, 4.0),
    };
    let robot = Robot::default();
    let half = robot.footprint.extent().0 / 2.0;
    let mut scene = PhysicsScene::new(vec![wall], &robot, Point::new(2.0, 1.5), 0.0, 0.05);
    let (mut front, mut touched) = (f64::MIN, 0);
    for _ in 0..100 {
        scene.step(5.0, 0.0, 0.0);
        front = front.max(scene.state().position.x + half);
        touched += scene.in_contact() as usize;
    }
    assert!(front <= 3.0 + 1e-3, "the front reached x = {front}");
    let end = scene.state().position.x + half;
    assert!(
        (end - 3.0).abs() < 1e-3,
        "ends at {end}, not against the wall"
    );
    assert!(touched > 90, "in contact for {touched} of 100 steps");
}
