//! The paper's planner end to end on the built-in worlds.

mod common;

use common::{polyline_free_bruteforce, segment_free_bruteforce};
use smoothpath::experiment::{run_trial, summary, ExperimentConfig};
use smoothpath::geom::Point;
use smoothpath::map::{Components, Grid, OccupancyMap};
use smoothpath::pipeline::{PipelineParams, PlanReport, Prepared};
use smoothpath::plan::{PlanError, Planner, RrtConnect, RrtParams};
use smoothpath::prune::{prune, PruneParams};
use smoothpath::rng::Rng;
use smoothpath::world::World;

fn raw_paths_free(world: &World, seeds: u64, max_iterations: usize) {
    let prepared = Prepared::new(world, PipelineParams::default()).unwrap();
    let planner = RrtConnect::new(RrtParams {
        max_iterations,
        ..Default::default()
    });
    let mut solved = 0;
    let comps = Components::new(&prepared.inflated);
    let cfg = ExperimentConfig::default();
    for k in 0..seeds {
        let (start, goal) =
            smoothpath::experiment::trial_pair(&prepared, &comps, &cfg, k as usize).unwrap();
        let mut rng = Rng::new(k, 0);
        let plan = match planner.plan(&prepared.inflated, start, goal, &mut rng) {
            Ok(p) => p,
            Err(PlanError::NoPath(_)) => continue,
            Err(e) => panic!("{} seed {k}: {e}", world.name()),
        };
        solved += 1;
        assert_eq!(plan.points.first(), Some(&start));
        assert_eq!(plan.points.last(), Some(&goal));
        for w in plan.points.windows(2) {
            assert!(
                segment_free_bruteforce(&prepared.inflated, &w[0], &w[1]),
                "{} seed {k}: edge {:?} -> {:?} crosses an inflated cell",
                world.name(),
                w[0],
                w[1]
            );
        }
        // Pruned points are a subsequence of the raw path and stay free.
        let pruned = prune(
            &plan.points,
            &PruneParams::default(),
            Some(&prepared.inflated),
        );
        assert_eq!(pruned.indices.first(), Some(&0));
        assert_eq!(pruned.indices.last(), Some(&(plan.points.len() - 1)));
        assert!(pruned.indices.windows(2).all(|w| w[0] < w[1]));
        for (p, &i) in pruned.points.iter().zip(&pruned.indices) {
            assert_eq!(*p, plan.points[i]);
        }
        assert!(
            polyline_free_bruteforce(&prepared.inflated, &pruned.points),
            "{} seed {k}: pruned path collides",
            world.name()
        );
        // Collision-aware pruning keeps every point plain reducepoly keeps.
        let plain = prune::<Grid>(
            &plan.points,
            &PruneParams {
                collision_aware: false,
                ..Default::default()
            },
            None,
        );
        assert!(plain.indices.iter().all(|i| pruned.indices.contains(i)));
    }
    // RRT-Connect may honestly run out of iterations in a maze, but rarely.
    assert!(
        solved as f64 >= 0.95 * seeds as f64,
        "{}: solved {solved} of {seeds}",
        world.name()
    );
}

#[test]
fn raw_paths_are_free_on_small_worlds() {
    for name in ["paper_office", "clutter", "maze"] {
        raw_paths_free(&World::builtin(name).unwrap(), 200, 10_000);
    }
}

#[test]
fn raw_paths_are_free_on_large_world() {
    // 40 m x 40 m with 0.9 m doors needs a larger budget than the paper's 10 m map.
    raw_paths_free(&World::builtin("large_office").unwrap(), 20, 200_000);
}

#[test]
fn smoothed_paths_are_free_and_shorter_on_paper_office() {
    let world = World::paper_office();
    let prepared = Prepared::new(&world, PipelineParams::default()).unwrap();
    let comps = Components::new(&prepared.inflated);
    let cfg = ExperimentConfig {
        trials: 100,
        ..Default::default()
    };
    let trials: Vec<_> = (0..cfg.trials)
        .map(|k| {
            run_trial(&prepared, &comps, &cfg, k, &Default::default())
                .unwrap()
                .0
        })
        .collect();
    for t in &trials {
        let p = t.plan.as_ref().unwrap();
        assert!(p.smoothed.collision_free, "trial {}", t.index);
        let pts: Vec<Point> = p
            .smoothed
            .points
            .iter()
            .map(|q| Point::new(q[0], q[1]))
            .collect();
        assert!(
            polyline_free_bruteforce(&prepared.inflated, &pts),
            "trial {} smoothed collides",
            t.index
        );
        assert_eq!(pts.len(), 501);
    }
    let s = summary(&trials).unwrap();
    assert_eq!(s.collision_free, 100);
    assert!(
        s.repaired > 0,
        "some trials should need repair, as in the paper"
    );
    // The paper's after/before ratios run from about 0.83 to 0.90.
    assert!(
        (0.80..=0.92).contains(&s.mean_ratio),
        "mean ratio {}",
        s.mean_ratio
    );
}

#[test]
fn same_seed_same_plan_bits() {
    let world = World::builtin("clutter").unwrap();
    let prepared = Prepared::new(&world, PipelineParams::default()).unwrap();
    let comps = Components::new(&prepared.inflated);
    let (s, g) =
        smoothpath::experiment::trial_pair(&prepared, &comps, &ExperimentConfig::default(), 3)
            .unwrap();
    let mut a = PlanReport::new(&prepared.plan(s, g, 99).unwrap(), &prepared);
    let mut b = PlanReport::new(&prepared.plan(s, g, 99).unwrap(), &prepared);
    a.timing_us = Default::default();
    b.timing_us = Default::default();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    let c = PlanReport::new(&prepared.plan(s, g, 100).unwrap(), &prepared);
    assert_ne!(a.raw.points, c.raw.points);
}

fn two_rooms() -> World {
    // 4 m × 2 m with a full wall at x = 2: the halves are not connected.
    let mut g = Grid::empty(80, 40, 0.05, Point::origin());
    for j in 0..40 {
        g.set(40, j, true);
    }
    let cells = g
        .to_bools()
        .iter()
        .map(|&b| {
            if b {
                smoothpath::map::Cell::Occupied
            } else {
                smoothpath::map::Cell::Free
            }
        })
        .collect();
    World::from_map(OccupancyMap {
        name: "two_rooms".into(),
        width: 80,
        height: 40,
        resolution: 0.05,
        origin: Point::origin(),
        cells,
    })
}

#[test]
fn typed_errors() {
    let world = two_rooms();
    let params = PipelineParams {
        rrt: RrtParams {
            max_iterations: 500,
            ..Default::default()
        },
        ..Default::default()
    };
    let prepared = Prepared::new(&world, params).unwrap();
    let err = |s, g| prepared.plan(s, g, 1).unwrap_err();
    assert!(matches!(
        err(Point::new(2.0, 1.0), Point::new(3.0, 1.0)),
        PlanError::StartBlocked(_)
    ));
    assert!(matches!(
        err(Point::new(1.0, 1.0), Point::new(5.0, 1.0)),
        PlanError::GoalOutside(_)
    ));
    assert!(matches!(
        err(Point::new(-0.1, 1.0), Point::new(3.0, 1.0)),
        PlanError::StartOutside(_)
    ));
    assert!(matches!(
        err(Point::new(1.0, 1.0), Point::new(3.0, 1.0)),
        PlanError::NoPath(500)
    ));
}

#[test]
fn committed_worlds_match_generators() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds");
    for name in smoothpath::map::BUILTIN {
        let loaded = World::load(dir.join(format!("{name}.yaml"))).unwrap();
        let generated = World::builtin(name).unwrap();
        assert_eq!(
            loaded.obstacles, generated.obstacles,
            "worlds/{name} differs from its generator: run `smoothpath worlds`"
        );
    }
}
