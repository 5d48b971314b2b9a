//! The optimisation mode: near the any-angle length, collision-free, and off by default.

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
