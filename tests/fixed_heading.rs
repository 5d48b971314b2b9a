//! The fixed-heading mode of the safety pipeline, planned in the configuration space of
//! the footprint at that heading, against independent oracles: a corridor the footprint
//! passes only lengthwise then a shaft only sideways (parry2d's distance along the path,
//! at the one heading), and pairs of the built-in worlds that a disc of the circumscribed
//! radius + requirement joins (so the footprint fits at *every* heading, the fixed one
//! included) — every one solved and driven clear in physics without turning.

mod common;

use common::parry_signed_distance;
use smoothpath::collision::{obstacle_rects, FootprintCheck, FootprintChecker};
use smoothpath::footprint::Footprint;
use smoothpath::geom::{wrap_angle, Point};
use smoothpath::inflate::{inflate, InflateParams, Shape};
use smoothpath::map::Components;
use smoothpath::pipeline::{PipelineParams, Prepared};
use smoothpath::plan::PlanError;
use smoothpath::robot::Robot;
use smoothpath::safety::SafetyParams;
use smoothpath::sim::{SimReport, Simulation};
use smoothpath::track::{Controller, HeadingMode};
use smoothpath::verify::DriveModel;
use smoothpath::world::World;

/// 4 m × 4 m: a corridor 0.48 m high (y 1.00–1.48, x 0.5–3.0) that the footprint fits
/// only lengthwise (0.3 + 2 × 0.07 ≤ 0.48 < 0.5 + 2 × 0.07), joined at its end to a shaft
/// 0.66 m wide (x 2.34–3.00, up to y 3.5) that it fits only across (0.5 + 0.14 ≤ 0.66):
/// at heading 0 the whole way is a translation; at any heading it is not.
fn corridor_and_shaft() -> World {
    common::world_where("corridor_and_shaft", 4.0, 4.0, |x, y| {
        let corridor = (0.5..3.0).contains(&x) && (1.0..1.48).contains(&y);
        let shaft = (2.34..3.0).contains(&x) && (1.0..3.5).contains(&y);
        !(corridor || shaft)
    })
}

fn fixed(heading: Option<f64>) -> DriveModel {
    let mut model = DriveModel::new(Robot::default());
    model.controller = Controller {
        heading: HeadingMode::Fixed,
        fixed_heading: heading,
        ..Controller::default()
    };
    model
}

fn prepared(world: &World, model: &DriveModel) -> Prepared {
    Prepared::with_safety(
        world,
        PipelineParams::default(),
        model.robot.clone(),
        SafetyParams::default(),
    )
    .unwrap()
    .verify_with(model.clone())
    .unwrap()
}

/// parry2d's least clearance of the footprint at heading `th` along the polyline, every
/// 5 mm.
fn swept_at(world: &World, points: &[Point], th: f64) -> f64 {
    let robot = Robot::default();
    let rects = obstacle_rects(&world.obstacles);
    let mut min = f64::INFINITY;
    for w in points.windows(2) {
        let n = ((w[1] - w[0]).norm() / 5e-3).ceil().max(1.0) as usize;
        for s in 0..=n {
            let p = w[0] + (w[1] - w[0]) * (s as f64 / n as f64);
            for r in &rects {
                min = min.min(parry_signed_distance(&robot, p.x, p.y, th, r));
            }
        }
    }
    min
}

/// The physics run never turned: every recorded heading within 1e-4 rad of `th` (the
/// body's pose is f32).
fn assert_held(run: &SimReport, th: f64, what: &str) {
    let traj = run.trajectory.as_ref().expect("trajectory");
    let worst = traj
        .iter()
        .map(|p| wrap_angle(p[3] - th).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "{what}: the heading left {th} by {worst} rad");
}

#[test]
fn a_corridor_then_a_shaft_is_solved_at_the_one_heading_that_fits_both() {
    let world = corridor_and_shaft();
    let (start, goal) = (Point::new(1.0, 1.24), Point::new(2.67, 3.0));
    let model = fixed(Some(0.0));
    let plan = prepared(&world, &model).plan(start, goal, 1).unwrap();
    let s = plan.safety.as_ref().unwrap();
    assert!(s.met, "{s:?}");
    let req = SafetyParams::default().required();
    // The path as driven at heading 0 keeps the requirement, by parry2d every 5 mm (the
    // pipeline proves it by bisection to 0.1 mm; the sampled oracle may only be higher).
    let swept = swept_at(&world, &plan.smoothed.samples, 0.0);
    assert!(swept >= req - 1e-6, "parry2d: {swept} < {req}");
    let sim = Simulation::new(&world, model.robot.clone(), model.controller);
    let run = sim.follow_route(&plan.route()).unwrap();
    common::assert_drove_clear(&run, "corridor and shaft", 0.05);
    assert_held(&run, 0.0, "corridor and shaft");
}

#[test]
fn a_fixed_heading_the_start_cannot_hold_is_refused_as_such() {
    // The default heading is the direction to the goal, ~46.5°: in the 0.48 m corridor the
    // footprint at that heading cannot keep 70 mm (parry2d says so first).
    let world = corridor_and_shaft();
    let (start, goal) = (Point::new(1.0, 1.24), Point::new(2.67, 3.0));
    let th = (goal.y - start.y).atan2(goal.x - start.x);
    let req = SafetyParams::default().required();
    let at_start = obstacle_rects(&world.obstacles)
        .iter()
        .map(|r| parry_signed_distance(&Robot::default(), start.x, start.y, th, r))
        .fold(f64::INFINITY, f64::min);
    assert!(at_start < req, "{at_start}");
    let e = prepared(&world, &fixed(None))
        .plan(start, goal, 1)
        .unwrap_err();
    assert!(
        matches!(e, PlanError::StartNoPose { headings: 1, .. }),
        "{e:?}"
    );
    let text = e.to_string();
    assert!(
        text.contains("at the fixed heading it does not keep"),
        "{text}"
    );
}

/// The finding: on pairs a disc of r_c + 0.07 m joins, the fixed heading used to
/// be refused on 14 of 18. Six such pairs per world on paper_office, clutter and maze
/// (each end also measured exactly as that disc): all solved, their predicted and their
/// physics runs clear, the heading never turning.
#[test]
fn every_pair_a_circumscribed_disc_joins_is_solved_at_a_fixed_heading() {
    let model = fixed(None);
    let sp = SafetyParams::default();
    let r_c = model.robot.footprint.circumscribed_radius();
    let mut solved = 0;
    for name in ["paper_office", "clutter", "maze"] {
        let world = World::resolve(name).unwrap();
        let prepared = prepared(&world, &model);
        let (wide_grid, _) = inflate(
            &world.obstacles,
            &InflateParams {
                shape: Shape::Disc,
                radius: r_c + sp.required(),
                ..InflateParams::default()
            },
        );
        let comps = Components::new(&wide_grid);
        let disc = FootprintChecker::new(
            &world.obstacles,
            Robot::with_footprint(Footprint::circle(r_c)),
            FootprintCheck {
                required: sp.required(),
                ..sp.check()
            },
        );
        let sim = Simulation::new(&world, model.robot.clone(), model.controller);
        let mut rng = smoothpath::rng::Rng::new(29, 0);
        let mut k = 0;
        while k < 6 {
            let (s, g) = comps
                .sample_pair(&wide_grid, &mut rng, 3.0, 10_000)
                .unwrap();
            if disc.clearance(&s, 0.0) < sp.required() || disc.clearance(&g, 0.0) < sp.required() {
                continue;
            }
            let what = format!("{name} pair {k} {s:?} → {g:?}");
            let plan = prepared
                .plan(s, g, k)
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            assert!(plan.safety.as_ref().unwrap().met, "{what}");
            let run = sim.follow_route(&plan.route()).unwrap();
            common::assert_drove_clear(&run, &what, sp.clearance);
            assert_held(&run, (g.y - s.y).atan2(g.x - s.x), &what);
            solved += 1;
            k += 1;
        }
    }
    assert_eq!(solved, 18);
}
