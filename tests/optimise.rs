//! The optimisation mode: near the any-angle length, collision-free, and off by default.

mod common;

use common::parry_signed_distance;
use smoothpath::geom::path_length;
use smoothpath::map::Components;
use smoothpath::pipeline::{PipelineParams, Prepared, Source};
use smoothpath::plan::anyangle::theta_star;
use smoothpath::rng::Rng;
use smoothpath::world::World;

/// On 30 random pairs of paper_office every plan is seeded by the any-angle path, is
/// collision-free (each sample and each leg between samples checked cell by cell on the
/// planning grid), and its length is within 1.03 of the Theta* length on that grid at
/// worst and 1.01 at the median (observed: 1.0040 median, 1.013 max on 100 pairs with
/// `bench optimum`); the paper's pipeline is much longer on the same pairs.
#[test]
fn optimise_is_near_the_any_angle_length() {
    let world = World::paper_office();
    let opt = Prepared::new(
        &world,
        PipelineParams {
            optimise: true,
            ..PipelineParams::default()
        },
    )
    .unwrap();
    let paper = Prepared::new(&world, PipelineParams::default()).unwrap();
    let comp = Components::new(&opt.inflated);
    let mut rng = Rng::new(11, 0);
    let (mut ratios, mut paper_ratios) = (Vec::new(), Vec::new());
    for k in 0..30 {
        let (s, g) = comp
            .sample_pair(&opt.inflated, &mut rng, 3.0, 1000)
            .unwrap();
        let any = theta_star(&opt.inflated, s, g).unwrap().length;
        let p = opt.plan(s, g, k).unwrap();
        assert_eq!(p.source, Source::AnyAngle, "pair {k}");
        let samples = &p.smoothed.samples;
        for w in samples.windows(2) {
            assert!(
                opt.inflated.segment_free(&w[0], &w[1]),
                "pair {k}: leg {:?}",
                w
            );
        }
        ratios.push(path_length(samples) / any);
        let q = paper.plan(s, g, k).unwrap();
        paper_ratios.push(path_length(&q.smoothed.samples) / any);
    }
    ratios.sort_by(f64::total_cmp);
    paper_ratios.sort_by(f64::total_cmp);
    let (median, worst) = (ratios[15], ratios[29]);
    assert!(
        median <= 1.01 && worst <= 1.03,
        "median {median}, worst {worst}"
    );
    assert!(
        ratios[0] >= 0.97,
        "shorter than the any-angle length: {}",
        ratios[0]
    );
    assert!(
        paper_ratios[15] > median + 0.03,
        "paper {} vs optimise {median}",
        paper_ratios[15]
    );
}

/// Without the flag the paper's pipeline runs: no seed grid, RRT-Connect plans.
#[test]
fn optimise_is_off_by_default() {
    let world = World::paper_office();
    let p = Prepared::new(&world, PipelineParams::default()).unwrap();
    assert!(p.seed_grids.is_empty());
    let plan = p
        .plan(
            smoothpath::geom::Point::new(1.0, 3.0),
            smoothpath::geom::Point::new(8.0, 8.0),
            1,
        )
        .unwrap();
    assert_eq!(plan.source, Source::RrtConnect);
}

/// Plans `pairs` random pairs of `world` in the optimisation mode with `--safety 0.05`,
/// asserts each plan met the requirement and that its run reaches the goal with no
/// contact and a footprint
/// clearance of at least D_s, measured every tenth step by parry2d against the obstacle
/// rectangles (independent of the pipeline's checker); returns each plan's source and
/// its length over the Theta* length on the safety pipeline's planning grid.
fn drive_optimised_with_safety(world: &World, pairs: usize, seed: u64) -> Vec<(Source, f64)> {
    use smoothpath::prelude::*;
    let robot = Robot::default();
    let safety = SafetyParams {
        clearance: 0.05,
        ..SafetyParams::default()
    };
    let params = PipelineParams {
        optimise: true,
        ..PipelineParams::default()
    };
    let opt = Prepared::with_safety(world, params, robot.clone(), safety)
        .unwrap()
        .verify_with(smoothpath::verify::DriveModel::new(robot.clone()))
        .unwrap();
    let comp = Components::new(&opt.inflated);
    let rects = world.obstacles.rectangles();
    let sim = Simulation::new(world, robot.clone(), Controller::default());
    let mut rng = Rng::new(seed, 0);
    let mut out = Vec::new();
    for k in 0..pairs {
        let (s, g) = comp
            .sample_pair(&opt.inflated, &mut rng, 3.0, 1000)
            .unwrap();
        let p = opt.plan(s, g, k as u64).unwrap();
        assert!(p.safety.as_ref().unwrap().met, "pair {k}");
        let any = theta_star(&opt.inflated, s, g).unwrap().length;
        out.push((p.source, path_length(&p.smoothed.samples) / any));
        let run = sim.follow_route(&p.route()).unwrap();
        common::assert_drove_clear(&run, &format!("pair {k}"), 0.05);
        for t in run.trajectory.unwrap().iter().step_by(10) {
            let d = rects
                .iter()
                .map(|r| parry_signed_distance(&robot, t[1], t[2], t[3], r))
                .fold(f64::INFINITY, f64::min);
            assert!(d >= 0.05 - 2e-4, "pair {k} at t = {}: {d}", t[0]);
        }
    }
    out
}

fn median(v: &[(Source, f64)]) -> f64 {
    let mut r: Vec<f64> = v.iter().map(|x| x.1).collect();
    r.sort_by(f64::total_cmp);
    r[r.len() / 2]
}

/// paper_office with `--safety 0.05`: most plans are seeded (the taut band or an
/// any-angle seed with failing spans re-planned locally), every one drives clear, and
/// the median is within 1.02 of the Theta* length (observed 1.005 on 40 pairs with
/// `bench optimum --safety 0.05`).
#[test]
fn optimise_with_safety_drives_clear() {
    let pairs = 12;
    let runs = drive_optimised_with_safety(&World::paper_office(), pairs, 5);
    let seeded = runs
        .iter()
        .filter(|r| matches!(r.0, Source::AnyAngle | Source::TautBand))
        .count();
    assert!(seeded * 6 >= pairs * 5, "{seeded} of {pairs} seeded");
    assert!(median(&runs) <= 1.02, "median: {runs:?}");
    eprintln!("{runs:?}");
}

/// maze with `--safety 0.05`, where the seeds fail at the 180° turns round thin wall
/// ends: the taut band (an arc 2.5–10 cm wider than the search disc round each corner)
/// solves at least two thirds of the pairs, each band plan drives clear and is within
/// 1.05 of the Theta* length (observed: 33 of 38 plans are bands, all plans' median 1.017,
/// band plans at most 1.033 on 40 pairs with `bench optimum --safety 0.05`).
#[test]
fn optimise_with_safety_bands_round_the_maze_walls() {
    let pairs = 6;
    let runs = drive_optimised_with_safety(&World::builtin("maze").unwrap(), pairs, 7);
    let bands: Vec<f64> = runs
        .iter()
        .filter(|r| r.0 == Source::TautBand)
        .map(|r| r.1)
        .collect();
    assert!(bands.len() * 3 >= pairs * 2, "{runs:?}");
    assert!(bands.iter().all(|&r| r <= 1.05), "{runs:?}");
    eprintln!("{runs:?}");
}
