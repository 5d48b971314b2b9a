//! `smoothpath map`: what it prints is the map file's own numbers, what it draws is the
//! grid's classes (checked against a brute-force inflation and brute-force footprint
//! poses), and a failed `plan --png` still draws the query with the refused end marked.

mod common;

use common::{fresh_dir, smoothpath};
use smoothpath::ends::{EndClass, Ends};
use smoothpath::map::Cell;

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The extent, resolution and origin printed are the YAML's and the PGM header's (read
/// here, not by the library).
#[test]
fn map_prints_the_files_own_extent_resolution_and_origin() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let yaml = dir.join("ros/turtlebot3_world.yaml");
    let pgm = std::fs::read(dir.join("ros/turtlebot3_world.pgm")).unwrap();
    // P5, comment lines, then width and height.
    let header: Vec<String> = String::from_utf8_lossy(&pgm[..200])
        .lines()
        .filter(|l| !l.starts_with('#'))
        .take(2)
        .map(str::to_string)
        .collect();
    let wh: Vec<usize> = header[1]
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let y = std::fs::read_to_string(&yaml).unwrap();
    let field = |k: &str| {
        y.lines()
            .find_map(|l| l.strip_prefix(&format!("{k}: ")))
            .unwrap()
            .to_string()
    };
    let res: f64 = field("resolution").parse().unwrap();
    let origin: Vec<f64> = field("origin")
        .trim_matches(|c| c == '[' || c == ']')
        .split(',')
        .map(|v| v.trim().parse().unwrap())
        .collect();
    let o = smoothpath(&["map", "--world", yaml.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let n = |x: f64| {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    assert_eq!(
        out.lines().next().unwrap(),
        format!(
            "turtlebot3_world: {} × {} cells at {} m/cell; extent x {} to {} m, y {} to {} m (map frame); origin ({}, {}, yaw {} rad)",
            wh[0],
            wh[1],
            n(res),
            n(origin[0]),
            n(origin[0] + wh[0] as f64 * res),
            n(origin[1]),
            n(origin[1] + wh[1] as f64 * res),
            n(origin[0]),
            n(origin[1]),
            n(origin[2]),
        )
    );
}

/// The paper pipeline's classes by brute force: occupied cells are obstacles, a free cell
/// within 7 cells (Chebyshev) of an obstacle cell is the 15-cell square element's margin,
/// the rest valid. The printed shares and the drawn colours' shares both match.
#[test]
fn map_draws_and_counts_the_grids_classes() {
    let world = smoothpath::world::World::paper_office();
    let m = &world.map;
    let (w, h) = (m.width as i64, m.height as i64);
    let occupied = |i: i64, j: i64| m.cell(i as usize, j as usize) != Some(Cell::Free);
    let mut counts = [0usize; 3]; // obstacle, margin, valid
    for j in 0..h {
        for i in 0..w {
            let k = if occupied(i, j) {
                0
            } else {
                let near = (j - 7..=j + 7).any(|b| {
                    (i - 7..=i + 7).any(|a| a >= 0 && b >= 0 && a < w && b < h && occupied(a, b))
                });
                if near {
                    1
                } else {
                    2
                }
            };
            counts[k] += 1;
        }
    }
    let share = |k: usize| 100.0 * counts[k] as f64 / (w * h) as f64;
    let d = fresh_dir("map-classes");
    let png = d.join("map.png");
    let o = smoothpath(&["map", "--png", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        text(&o.stdout).lines().nth(1).unwrap(),
        format!(
            "  obstacle {:.1} %, inflation margin the planner keeps {:.1} %, valid start or goal {:.1} % (paper pipeline)",
            share(0),
            share(1),
            share(2)
        )
    );
    // What is drawn: the figure of `map`, each cell's centre pixel in its class's colour
    // (pixels the grid lines or the cell's edges touch left out).
    let prepared = smoothpath::pipeline::Prepared::new(
        &world,
        smoothpath::pipeline::PipelineParams::default(),
    )
    .unwrap();
    let ends = Ends::new(m, &prepared.inflated);
    let (img, [l, t, r, b], [x0, x1, y0, y1]) = smoothpath::figure::Figure::new(m, None, "t")
        .with_ends(&ends)
        .render_with_panel()
        .unwrap();
    let colours = [[0u8, 0, 0], [250, 222, 185], [255, 255, 255]];
    let (mut checked, mut agree) = (0, 0);
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (
                (i as f64 + 0.5) * m.resolution,
                (j as f64 + 0.5) * m.resolution,
            );
            let u = l as f64 + (x - x0) / (x1 - x0) * (r - l) as f64;
            let v = t as f64 + (y1 - y) / (y1 - y0) * (b - t) as f64;
            let k = if occupied(i, j) {
                0
            } else if (j - 7..=j + 7).any(|b| {
                (i - 7..=i + 7).any(|a| a >= 0 && b >= 0 && a < w && b < h && occupied(a, b))
            }) {
                1
            } else {
                2
            };
            let p = img.get_pixel(u as u32, v as u32).0;
            if colours.contains(&p) {
                checked += 1;
                agree += (p == colours[k]) as usize;
            }
        }
    }
    // Observed: every checked cell agrees; most cells are checked (a grid line or an
    // anti-aliased cell edge takes the rest).
    assert!(checked > 200_000, "{checked} cells checked");
    assert_eq!(
        agree,
        checked,
        "{} of {checked} cells drawn in another class",
        checked - agree
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The class an end must have: the map's cell, the planning grid, and whether the
/// footprint `fits` there by the exact clearance (the oracle of the two tests below).
fn expected_class(
    map: &smoothpath::map::OccupancyMap,
    planning: &smoothpath::map::Grid,
    q: smoothpath::geom::Point,
    fits: bool,
) -> EndClass {
    match map.cell_at(&q) {
        Some(Cell::Occupied) => EndClass::Obstacle,
        _ if planning.point_blocked(&q) && fits => EndClass::FootprintOnly,
        _ if planning.point_blocked(&q) => EndClass::Margin,
        _ if fits => EndClass::Valid,
        _ => EndClass::NoHeading,
    }
}

/// The default pipeline prepared with the safety pipeline at D_s = 0.05 m.
fn safety_prepared(world: &smoothpath::world::World) -> smoothpath::pipeline::Prepared {
    use smoothpath::prelude::*;
    let safety = SafetyParams {
        clearance: 0.05,
        ..SafetyParams::default()
    };
    Prepared::with_safety(world, PipelineParams::default(), Robot::default(), safety).unwrap()
}

/// With the safety pipeline an end is valid where some of the 64 headings keeps
/// D_s + tolerance: the bounds `Ends` decides by agree with exact clearances at every
/// heading, on random points of paper_office.
#[test]
fn footprint_classes_agree_with_exact_clearances_at_every_heading() {
    use smoothpath::prelude::*;
    let world = World::paper_office();
    let p = safety_prepared(&world);
    let checker = &p.safety.as_ref().unwrap().checker;
    let ends = Ends::new(&world.map, &p.inflated).with_footprint(checker, 64);
    let mut rng = smoothpath::rng::Rng::new(11, 0);
    let mut seen = std::collections::BTreeMap::new();
    for _ in 0..4000 {
        let q = Point::new(rng.uniform(0.0, 10.0), rng.uniform(0.0, 10.0));
        let fits = (0..64).any(|k| {
            checker.clearance(&q, k as f64 * std::f64::consts::TAU / 64.0) >= checker.required()
        });
        let want = expected_class(&world.map, &p.inflated, q, fits);
        assert_eq!(ends.class_at(q), want, "at {q:?}");
        *seen.entry(want).or_insert(0) += 1;
    }
    // The sample reaches the classes that matter.
    for c in [EndClass::Obstacle, EndClass::Margin, EndClass::Valid] {
        assert!(seen.get(&c).copied().unwrap_or(0) > 100, "{seen:?}");
    }
}

/// A robot that holds one heading: an end is valid where the footprint at that heading
/// keeps D_s + tolerance — the exact clearance at that heading decides, on random points
/// of clutter, and fewer ends are valid than for a robot that turns.
#[test]
fn fixed_heading_classes_agree_with_the_exact_clearance_at_that_heading() {
    use smoothpath::prelude::*;
    let world = World::builtin("clutter").unwrap();
    let p = safety_prepared(&world);
    let checker = &p.safety.as_ref().unwrap().checker;
    let h = 0.7;
    let fixed = Ends::new(&world.map, &p.inflated).with_footprint_at(checker, h);
    let turning = Ends::new(&world.map, &p.inflated).with_footprint(checker, 64);
    let mut rng = smoothpath::rng::Rng::new(12, 0);
    let (mut only_turning, mut valid) = (0, 0);
    for _ in 0..4000 {
        let q = Point::new(rng.uniform(0.0, 10.0), rng.uniform(0.0, 10.0));
        let fits = checker.clearance(&q, h) >= checker.required();
        let want = expected_class(&world.map, &p.inflated, q, fits);
        assert_eq!(fixed.class_at(q), want, "at {q:?}");
        valid += (want == EndClass::Valid) as usize;
        only_turning +=
            (want == EndClass::NoHeading && turning.class_at(q) == EndClass::Valid) as usize;
    }
    assert!(
        valid > 1000 && only_turning > 10,
        "{valid} valid, {only_turning} valid only turning"
    );
    // The command says which census it draws.
    let fixed_map = [
        "map",
        "--world",
        "clutter",
        "--safety",
        "0.05",
        "--heading",
        "fixed",
    ];
    let out = smoothpath(&fixed_map);
    assert!(out.status.success());
    assert!(
        text(&out.stderr).contains("without --fixed-heading"),
        "{}",
        text(&out.stderr)
    );
    let out = smoothpath(&[&fixed_map[..], &["--fixed-heading", "0.7"]].concat());
    assert!(out.status.success());
    assert!(
        text(&out.stdout).contains("keeps D at no heading"),
        "{}",
        text(&out.stdout)
    );
}

/// A refused start still gets its picture: `plan --png` on a blocked start exits 1 and
/// draws the query with a red cross on the start and the nearest valid start in green.
#[test]
fn a_failed_plan_still_draws_its_png_with_the_refused_end_marked() {
    let d = fresh_dir("map-fail");
    let png = d.join("fail.png");
    let o = smoothpath(&[
        "plan",
        "--start",
        "0.05,0.05",
        "--goal",
        "8,8",
        "--png",
        png.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let img = image::open(&png).unwrap().to_rgb8();
    let count = |c: [u8; 3]| {
        let (w, _) = img.dimensions();
        img.enumerate_pixels()
            .filter(|(x, _, p)| {
                *x < w - 280 && (0..3).all(|k| (p.0[k] as i32 - c[k] as i32).abs() <= 30)
            })
            .count()
    };
    assert!(
        count([220, 0, 0]) > 60,
        "no red cross: {}",
        count([220, 0, 0])
    );
    assert!(count([0, 158, 115]) > 40, "no nearest valid start");
    assert!(text(&o.stderr).contains("(the failed query)"));
    let _ = std::fs::remove_dir_all(&d);
}
