//! Post-smoothing repair on a world built so that the first smoothing collides.

mod common;

use smoothpath::geom::Point;
use smoothpath::map::Grid;
use smoothpath::smooth::{repair, Fallback, MidpointRule, RepairParams, SmoothParams};

/// 5 m × 5 m: a block fills x ≥ 1, y < 4, leaving an L-shaped corridor 1 m wide.
fn l_corridor() -> Grid {
    let mut g = Grid::empty(100, 100, 0.05, Point::origin());
    for j in 0..80 {
        for i in 20..100 {
            g.set(i, j, true);
        }
    }
    g
}

fn corner_path() -> Vec<Point> {
    vec![
        Point::new(0.5, 0.5),
        Point::new(0.5, 4.5),
        Point::new(4.5, 4.5),
    ]
}

#[test]
fn midpoints_repair_a_cut_corner() {
    let g = l_corridor();
    let raw = corner_path();
    for rule in [MidpointRule::Neighbours, MidpointRule::Eq4] {
        let params = RepairParams {
            rule,
            ..Default::default()
        };
        let r = repair(
            &g,
            &raw,
            &raw,
            &[0, 1, 2],
            &SmoothParams::default(),
            &params,
        );
        assert!(
            r.initial_collision,
            "the first smoothing must cut the corner"
        );
        assert!(r.collision_free, "{rule:?}");
        assert!(common::polyline_free_bruteforce(&g, &r.samples));
        // Observed: Neighbours 1 round → 7 control points, Eq4 10 rounds → 9.
        assert!(
            (1..=params.max_rounds).contains(&r.rounds),
            "{} rounds",
            r.rounds
        );
        let ctrl = r.spline.control();
        assert!(ctrl.len() <= params.max_control_points, "{}", ctrl.len());
        assert!(ctrl.len() > 4, "the repair inserted no point");
        // Insertion only adds: the path's own points stay, in order.
        let mut next = raw.iter().peekable();
        for c in ctrl {
            if next.peek().is_some_and(|p| (**p - *c).norm() < 1e-12) {
                next.next();
            }
        }
        assert!(next.peek().is_none(), "{rule:?} lost a path point");
        if rule == MidpointRule::Neighbours {
            // Mid-points of neighbours on the legs stay on the legs: x = 0.5 going up,
            // then y = 4.5 going right.
            for c in ctrl {
                let on_up = c.x == 0.5 && (0.5..=4.5).contains(&c.y);
                let on_right = c.y == 4.5 && (0.5..=4.5).contains(&c.x);
                assert!(on_up || on_right, "control point {c:?} is off the path");
            }
        }
    }
}

#[test]
fn fallback_follows_the_polyline_when_rounds_run_out() {
    let g = l_corridor();
    let raw = corner_path();
    let params = RepairParams {
        max_rounds: 0,
        ..Default::default()
    };
    let r = repair(
        &g,
        &raw,
        &raw,
        &[0, 1, 2],
        &SmoothParams::default(),
        &params,
    );
    assert_eq!(r.fallback, Fallback::TripledPolyline);
    assert!(r.collision_free);
    assert_eq!(r.spline.control().len(), 9);
}

#[test]
fn repair_never_claims_free_when_it_is_not() {
    // A polyline that itself crosses an obstacle cannot be repaired; it must say so.
    let g = l_corridor();
    let raw = vec![Point::new(0.5, 0.5), Point::new(4.5, 4.5)];
    let r = repair(
        &g,
        &raw,
        &raw,
        &[0, 1],
        &SmoothParams::default(),
        &RepairParams::default(),
    );
    assert!(!r.collision_free);
}
