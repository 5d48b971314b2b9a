//! Property: random finite inputs to plan → smooth → follow either succeed with finite,
//! consistent reports or end in a typed error — never a panic, a NaN or an `inf`.

use proptest::prelude::*;
use smoothpath::geom::Point;
use smoothpath::pipeline::{PipelineParams, Prepared};
use smoothpath::robot::Robot;
use smoothpath::sim::Simulation;
use smoothpath::track::Controller;
use smoothpath::world::World;

fn finite(p: &Point) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

/// Cases that got as far as a physics run (printed, so a reader sees the property was
/// exercised beyond the refusals).
static FOLLOWED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn plan_smooth_follow_succeeds_consistently_or_fails_typed(
        sx in -1.0f64..11.0, sy in -1.0f64..11.0,
        gx in -1.0f64..11.0, gy in -1.0f64..11.0,
        seed in any::<u64>(),
        step in 0.002f64..3.0,
        tolerance in 0.0f64..0.5,
    ) {
        let world = World::paper_office();
        let mut params = PipelineParams::default();
        params.rrt.step = step;
        params.prune.tolerance = tolerance;
        let prepared = match Prepared::new(&world, params) {
            Ok(p) => p,
            // A typed refusal of the parameters (a step below a tenth of the cell).
            Err(e) => {
                prop_assert_eq!(e.name, "step");
                return Ok(());
            }
        };
        let (lo, hi) = (world.obstacles.origin(), world.obstacles.max_corner());
        let inside = |p: &Point| p.x >= lo.x && p.y >= lo.y && p.x <= hi.x && p.y <= hi.y;
        let plan = match prepared.plan(Point::new(sx, sy), Point::new(gx, gy), seed) {
            Ok(p) => p,
            Err(e) => {
                // Typed, with a message; off-map ends are always refused.
                prop_assert!(!e.to_string().is_empty());
                return Ok(());
            }
        };
        prop_assert!(inside(&Point::new(sx, sy)) && inside(&Point::new(gx, gy)));
        for pts in [&plan.raw.points, &plan.pruned.points, &plan.smoothed.samples] {
            prop_assert!(pts.len() >= 2);
            prop_assert!(pts.iter().all(|p| finite(p) && inside(p)));
        }
        prop_assert!((plan.raw.points[0] - Point::new(sx, sy)).norm() < 1e-9);
        prop_assert!((plan.smoothed.samples.last().unwrap() - Point::new(gx, gy)).norm() < 1e-9);
        // Pruning keeps a subsequence of the raw path: never longer (triangle inequality).
        let len = |pts: &[Point]| pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
        prop_assert!(len(&plan.pruned.points) <= len(&plan.raw.points) + 1e-9);
        let sim = Simulation::new(&world, Robot::default(), Controller::default());
        let run = sim.follow(&plan.smoothed.samples).unwrap();
        FOLLOWED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        prop_assert!(run.min_clearance.is_finite() && run.start_clearance.is_finite());
        prop_assert!(run.max_tracking_error.is_finite() && run.distance_driven.is_finite());
        prop_assert!(run.steps > 0 && run.duration > 0.0);
        prop_assert_eq!(run.reached_goal, run.time_to_goal.is_some());
        prop_assert!(run.contact_steps <= run.steps + 1);
        prop_assert!(run.contacts <= run.contact_steps);
        prop_assert_eq!(run.contacts > 0, run.contact_steps > 0);
        eprintln!("followed {} plans so far", FOLLOWED.load(std::sync::atomic::Ordering::Relaxed));
    }
}
