//! Physics is independent of where the map lies: the same map at its own origin, at
//! 10⁵ m and at 10⁷ m (UTM-style) drives the same run. Rapier works in f32, so before the
//! scene ran in the map's frame a 10⁷ m origin left it about 1 m of resolution and the
//! robot stalled.

use smoothpath::geom::{Point, Vector};
use smoothpath::map::{paper_office, OccupancyMap};
use smoothpath::pipeline::{PipelineParams, Prepared};
use smoothpath::robot::Robot;
use smoothpath::sim::{SimReport, Simulation};
use smoothpath::track::Controller;
use smoothpath::world::World;

/// Agreement of clearances, tracking errors and trajectories between origins, metres
/// (observed: 0 for clearance, 6 µm for tracking).
const TOL: f64 = 2e-5;

/// Agreement of the driven trajectories pose by pose, metres (observed: 0.21 mm at
/// 10⁵ m, 2.6 mm at 10⁷ m). The rounding of the path points at the far origin (≤ 2 nm) is
/// what differs: moving every point of the same path by ±2 nm at origin 0 moves the
/// trajectory by 1.6 mm too, the f32 solver amplifying it over 2300 steps. Before the
/// map frame, a 10⁷ m origin stalled the robot.
const TRACK_TOL: f64 = 5e-3;

fn office_at(origin: Point) -> World {
    let map: OccupancyMap = paper_office();
    World::try_from_map(OccupancyMap { origin, ..map }).unwrap()
}

/// The smoothed path of the paper_office plan from (2, 2) to (8, 8) with `seed`.
fn office_path(seed: u64) -> Vec<Point> {
    let world = office_at(Point::origin());
    let prepared = Prepared::new(&world, PipelineParams::default()).unwrap();
    let plan = prepared
        .plan(Point::new(2.0, 2.0), Point::new(8.0, 8.0), seed)
        .unwrap();
    plan.smoothed.samples
}

/// Drives the smoothed path of one paper_office plan, moved by `shift`, on the map at
/// origin `shift`.
fn run_at(shift: Vector, path: &[Point]) -> SimReport {
    let world = office_at(Point::origin() + shift);
    let sim = Simulation::new(&world, Robot::default(), Controller::default());
    let moved: Vec<Point> = path.iter().map(|p| p + shift).collect();
    sim.follow(&moved).unwrap()
}

/// Origins a user would have, and points not representable the same way at each: the
/// runs agree to a stated tolerance (contacts and steps exactly).
#[test]
fn far_origins_drive_the_same_run() {
    let path = office_path(7);
    let base = run_at(Vector::zeros(), &path);
    assert!(base.reached_goal, "{base:?}");
    for shift in [Vector::new(1e5, 1e5), Vector::new(1e7, -1e7)] {
        let r = run_at(shift, &path);
        assert_eq!(r.reached_goal, base.reached_goal, "{shift:?}");
        assert_eq!(r.contacts, base.contacts, "{shift:?}");
        assert_eq!(r.steps, base.steps, "{shift:?}");
        // f64 path points at 10⁷ m are only good to 2 nm; the f32 scene then sees the same
        // local numbers up to one f32 step now and then, so runs agree to micrometres.
        assert!(
            (r.min_clearance - base.min_clearance).abs() < TOL,
            "{shift:?}: {} vs {}",
            r.min_clearance,
            base.min_clearance
        );
        assert!(
            (r.max_tracking_error - base.max_tracking_error).abs() < TOL,
            "{shift:?}: {} vs {}",
            r.max_tracking_error,
            base.max_tracking_error
        );
        let (a, b) = (
            r.trajectory.as_ref().unwrap(),
            base.trajectory.as_ref().unwrap(),
        );
        assert_eq!(a.len(), b.len());
        let worst = a
            .iter()
            .zip(b)
            .map(|(p, q)| ((p[1] - shift.x - q[1]).abs()).max((p[2] - shift.y - q[2]).abs()))
            .fold(0.0, f64::max);
        assert!(
            worst < TRACK_TOL,
            "{shift:?}: trajectories differ by {worst} m"
        );
        let moved_start = [base.start[0] + shift.x, base.start[1] + shift.y];
        assert!((r.start[0] - moved_start[0]).abs() < TOL);
        assert!((r.start[1] - moved_start[1]).abs() < TOL);
    }
}

/// With a power-of-two origin and path points on a 2⁻²⁰ m lattice, moving into and out of
/// the map frame is exact, so the run is the same bit for bit.
#[test]
fn exactly_representable_origins_are_bit_identical() {
    let q = (2.0f64).powi(20);
    let path: Vec<Point> = office_path(3)
        .iter()
        .map(|p| Point::new((p.x * q).round() / q, (p.y * q).round() / q))
        .collect();
    let base = run_at(Vector::zeros(), &path);
    for shift in [
        Vector::new(131072.0, 131072.0),
        Vector::new(8388608.0, -8388608.0),
    ] {
        let mut r = run_at(shift, &path);
        r.translate(-shift.x, -shift.y);
        assert_eq!(r, base, "{shift:?}");
    }
}
