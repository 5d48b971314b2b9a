//! Footprint shapes (issue 26): the rectangle, an off-centre convex polygon, a bumper
//! polygon and a circle. Their exact f64 distances against parry2d's on random poses,
//! the obstacle index against brute force, the limits a polygon must keep, and the
//! physics collider against the shape the checks measure.

mod common;

use smoothpath::collision::{obstacle_rects, ObstacleIndex};
use smoothpath::footprint::Footprint;
use smoothpath::geom::Point;
use smoothpath::map::Rect;
use smoothpath::rng::Rng;
use smoothpath::robot::Robot;
use smoothpath::sim::PhysicsScene;
use smoothpath::world::World;

fn pts(v: &[[f64; 2]]) -> Vec<Point> {
    v.iter().map(|p| Point::new(p[0], p[1])).collect()
}

/// The shapes under test: the default rectangle; a 0.6 × 0.4 m base whose rotation
/// centre is 0.1 m behind its centroid; a base with a chamfered bumper (six vertices,
/// clockwise as some Nav2 files write them); a circle of radius 0.22 m.
fn shapes() -> Vec<(&'static str, Footprint)> {
    vec![
        ("rectangle", Footprint::default()),
        (
            "off-centre",
            Footprint::polygon(&pts(&[[0.4, 0.2], [-0.2, 0.2], [-0.2, -0.2], [0.4, -0.2]]))
                .unwrap(),
        ),
        (
            "bumper",
            Footprint::polygon(&pts(&[
                [0.35, 0.1],
                [0.35, -0.1],
                [0.25, -0.22],
                [-0.25, -0.22],
                [-0.25, 0.22],
                [0.25, 0.22],
            ]))
            .unwrap(),
        ),
        ("circle", Footprint::circle(0.22)),
        ("L-shape", l_shape()),
    ]
}

/// A non-convex L: a 0.6 × 0.4 m base with a 0.2 × 0.2 m notch at its front left (a
/// mast or an arm's bay), the rotation centre 0.1 m behind the notch's corner.
fn l_shape() -> Footprint {
    Footprint::polygon(&l_outline()).unwrap()
}

/// The L's vertices (robot frame).
fn l_outline() -> Vec<Point> {
    pts(&[
        [0.3, -0.2],
        [0.3, 0.0],
        [0.1, 0.0],
        [0.1, 0.2],
        [-0.3, 0.2],
        [-0.3, -0.2],
    ])
}

#[test]
fn every_shape_matches_parry2d_on_random_poses() {
    let mut rng = Rng::new(26, 0);
    let mut next = || rng.next_f64();
    for (name, f) in shapes() {
        let robot = Robot::with_footprint(f.clone());
        let (mut worst, mut apart, mut overlapping) = (0.0f64, 0, 0);
        for _ in 0..100_000 {
            let (x, y, th) = (next() * 10.0, next() * 10.0, next() * 6.3 - 3.15);
            let c = Point::new(x + 1.6 * next() - 0.8, y + 1.6 * next() - 0.8);
            let (hx, hy) = (0.01 + 0.5 * next(), 0.01 + 0.5 * next());
            let r = Rect {
                min: Point::new(c.x - hx, c.y - hy),
                max: Point::new(c.x + hx, c.y + hy),
            };
            let ours = f.place(x, y, th).distance(&r);
            let theirs = common::parry_signed_distance(&robot, x, y, th, &r);
            worst = worst.max((ours - theirs).abs());
            assert!(
                (ours - theirs).abs() < 2e-5,
                "{name} at ({x}, {y}, {th}) vs {r:?}: ours {ours}, parry2d {theirs}"
            );
            if ours > 0.0 {
                apart += 1;
            } else {
                overlapping += 1;
            }
        }
        eprintln!(
            "{name}: 100000 poses ({apart} apart, {overlapping} overlapping), worst difference from parry2d {worst:.2e} m"
        );
        assert!(
            apart > 10_000 && overlapping > 10_000,
            "{name}: {apart} / {overlapping}"
        );
    }
}

#[test]
fn the_index_finds_each_shapes_nearest_obstacle() {
    // Brute force over every obstacle rectangle of a built-in world, against the
    // bucketed search (and its capped form) for every shape.
    let world = World::builtin("clutter").unwrap();
    let rects = obstacle_rects(&world.obstacles);
    let index = ObstacleIndex::build(rects.clone());
    let mut rng = Rng::new(7, 0);
    let mut next = || rng.next_f64();
    for (name, f) in shapes() {
        for _ in 0..1500 {
            let (x, y, th) = (next() * 10.0, next() * 10.0, next() * 6.3);
            let placed = f.place(x, y, th);
            let want = rects
                .iter()
                .map(|r| placed.distance(r))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(index.clearance(&placed), want, "{name} at ({x}, {y}, {th})");
            for cap in [0.0, 0.05, want + 1e-4] {
                assert_eq!(index.clearance_capped(&placed, cap), want.min(cap));
            }
        }
    }
}

#[test]
fn radii_are_about_the_rotation_centre() {
    let s = shapes();
    // Off-centre: the far corners are (0.4, ±0.2); the nearest edge is 0.2 m away.
    let off = &s[1].1;
    assert!((off.circumscribed_radius() - 0.2f64.hypot(0.4)).abs() < 1e-15);
    assert!((off.inscribed_radius() - 0.2).abs() < 1e-15);
    assert_eq!(off.extent(), (0.6000000000000001, 0.4));
    // Stored counter-clockwise whichever way it was written.
    let bumper = &s[2].1;
    let v = bumper.outline(0.0, 0.0, 0.0);
    let area: f64 = (0..v.len())
        .map(|k| v[k].x * v[(k + 1) % v.len()].y - v[(k + 1) % v.len()].x * v[k].y)
        .sum();
    assert!(area > 0.0);
    assert!((bumper.inscribed_radius() - 0.22).abs() < 1e-12);
    let c = Footprint::circle(0.22);
    assert_eq!(
        (c.inscribed_radius(), c.circumscribed_radius()),
        (0.22, 0.22)
    );
    // The L: the notch's corner (0.1, 0) is nearest; the back corners farthest.
    let l = &s[4].1;
    assert!((l.inscribed_radius() - 0.1).abs() < 1e-15);
    assert!((l.circumscribed_radius() - 0.3f64.hypot(0.2)).abs() < 1e-15);
    assert_eq!(l.extent(), (0.6, 0.4));
    // A rotation centre outside the polygon has no inscribed disc.
    let outside = Footprint::polygon(&pts(&[[0.1, 0.1], [0.5, 0.1], [0.5, 0.3], [0.1, 0.3]]));
    assert_eq!(outside.unwrap().inscribed_radius(), 0.0);
}

#[test]
fn a_bad_polygon_is_refused_naming_the_vertex() {
    let err = |v: &[[f64; 2]]| Footprint::polygon(&pts(v)).unwrap_err().to_string();
    let e = err(&[[0.3, 0.2], [0.3, -0.2]]);
    assert!(e.contains("2 vertices") && e.contains("3 to 64"), "{e}");
    let e = err(&[[0.3, 0.2], [0.3, f64::NAN], [-0.3, 0.0]]);
    assert!(e.contains("vertex 1") && e.contains("finite"), "{e}");
    let e = err(&[[0.3, 0.2], [2e4, 0.0], [-0.3, 0.0]]);
    assert!(e.contains("vertex 1") && e.contains("10 km"), "{e}");
    let e = err(&[[0.3, 0.2], [0.3, -0.2], [0.3, 0.2]]);
    assert!(e.contains("vertex 2") && e.contains("repeats"), "{e}");
    let e = err(&[[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]]);
    assert!(e.contains("non-zero area"), "{e}");
    // A bow tie, an outline touching itself at a vertex, and a spike folding back.
    let e = err(&[[0.0, 0.0], [0.4, 0.4], [0.4, 0.0], [0.0, 0.3]]);
    assert!(
        e.contains("vertex 2") && e.contains("touches or crosses"),
        "{e}"
    );
    let e = err(&[[0.0, 0.0], [0.4, 0.0], [0.4, 0.4], [0.2, 0.0], [0.0, 0.4]]);
    assert!(e.contains("vertex 2") && e.contains("simple"), "{e}");
    let e = err(&[[0.0, 0.0], [0.4, 0.0], [0.2, 0.0], [0.2, 0.3]]);
    assert!(e.contains("vertex 1") && e.contains("simple"), "{e}");
    // A pentagram turns the same way at every vertex but winds round twice.
    let star: Vec<[f64; 2]> = (0..5)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 + k as f64 * 4.0 * std::f64::consts::PI / 5.0;
            [0.3 * a.cos(), 0.3 * a.sin()]
        })
        .collect();
    let e = err(&star);
    assert!(e.contains("touches or crosses"), "{e}");
}

#[test]
fn the_collider_is_the_shape_the_checks_measure() {
    // Each shape pushed into a thin wall at x = 3 rests with its front (the outline's
    // furthest point along +x) against it, and the clearance there is about 0.
    let wall = Rect {
        min: Point::new(3.0, -1.0),
        max: Point::new(3.01, 4.0),
    };
    for (name, f) in shapes() {
        let robot = Robot::with_footprint(f.clone());
        let mut scene = PhysicsScene::new(vec![wall], &robot, Point::new(2.0, 1.5), 0.0, 0.01);
        for _ in 0..300 {
            scene.step(1.0, 0.0, 0.0);
        }
        // The outline at the pose physics ended in (an L pushed at its lower half turns
        // a little against the wall): its furthest point along +x.
        let s = scene.state();
        let end = match f {
            Footprint::Circle { radius } => s.position.x + radius,
            _ => f
                .outline(s.position.x, s.position.y, s.theta)
                .iter()
                .map(|p| p.x)
                .fold(f64::MIN, f64::max),
        };
        assert!((end - 3.0).abs() < 2e-3, "{name}: front ends at {end}");
        assert!(
            scene.clearance().abs() < 2e-3,
            "{name}: clearance {}",
            scene.clearance()
        );
    }
}

/// A few non-convex footprints: the L, a base with a notch in its back (a mast bay), and
/// a comb of three teeth.
fn non_convex() -> Vec<(&'static str, Vec<Point>)> {
    vec![
        ("L", l_outline()),
        (
            "notch",
            pts(&[
                [0.3, 0.2],
                [-0.3, 0.2],
                [-0.3, 0.05],
                [-0.15, 0.05],
                [-0.15, -0.05],
                [-0.3, -0.05],
                [-0.3, -0.2],
                [0.3, -0.2],
            ]),
        ),
        (
            "comb",
            pts(&[
                [-0.25, -0.1],
                [0.25, -0.1],
                [0.25, 0.1],
                [0.15, 0.1],
                [0.15, 0.0],
                [0.05, 0.0],
                [0.05, 0.1],
                [-0.05, 0.1],
                [-0.05, 0.0],
                [-0.15, 0.0],
                [-0.15, 0.1],
                [-0.25, 0.1],
            ]),
        ),
    ]
}

#[test]
fn a_non_convex_footprint_is_cut_into_convex_parts_that_cover_it_exactly() {
    use parry2d::math::Vector;
    use parry2d::utils::{point_in_convex_poly2d, point_in_poly2d};
    let v32 = |p: &Point| Vector::new(p.x as f32, p.y as f32);
    let mut rng = Rng::new(41, 0);
    for (name, outline) in non_convex() {
        let Footprint::Compound(c) = Footprint::polygon(&outline).unwrap() else {
            panic!("{name} is not convex");
        };
        let area = |v: &[Point]| {
            let n = v.len();
            0.5 * (0..n)
                .map(|k| v[k].x * v[(k + 1) % n].y - v[(k + 1) % n].x * v[k].y)
                .sum::<f64>()
        };
        // Counter-clockwise convex parts whose areas add up to the outline's.
        let total: f64 = c.parts().iter().map(|p| area(p)).sum();
        assert!(
            (total - area(&outline).abs()).abs() < 1e-12,
            "{name}: {total}"
        );
        let poly: Vec<Vector> = outline.iter().map(v32).collect();
        let parts: Vec<Vec<Vector>> = c
            .parts()
            .iter()
            .map(|p| p.iter().map(v32).collect())
            .collect();
        // Every point of the box is in the outline exactly when it is in a part
        // (parry's point-in-polygon tests; points within 1 µm of an edge left out).
        let (mut inside, mut outside) = (0, 0);
        for _ in 0..20_000 {
            let p = Point::new(0.7 * rng.next_f64() - 0.35, 0.5 * rng.next_f64() - 0.25);
            let near_edge = (0..outline.len()).any(|k| {
                let (a, b) = (outline[k], outline[(k + 1) % outline.len()]);
                smoothpath::geom::segment_distance(&p, &a, &b).0 < 1e-6
            }) || c.parts().iter().any(|q| {
                (0..q.len()).any(|k| {
                    smoothpath::geom::segment_distance(&p, &q[k], &q[(k + 1) % q.len()]).0 < 1e-6
                })
            });
            if near_edge {
                continue;
            }
            let in_outline = point_in_poly2d(v32(&p), &poly);
            let in_parts = parts
                .iter()
                .filter(|q| point_in_convex_poly2d(v32(&p), q))
                .count();
            assert_eq!(
                in_parts,
                usize::from(in_outline),
                "{name}: ({}, {}) in outline {in_outline}, in {in_parts} parts",
                p.x,
                p.y
            );
            if in_outline {
                inside += 1;
            } else {
                outside += 1;
            }
        }
        eprintln!(
            "{name}: {} parts; {inside} points inside, {outside} outside",
            c.parts().len()
        );
        assert!(
            inside > 2_000 && outside > 2_000,
            "{name}: {inside} / {outside}"
        );
    }
}

#[test]
fn physics_moves_the_rotation_centre_as_commanded_for_every_shape() {
    // Turning in place must leave the rotation centre where it is, and a translation
    // while turning must carry it exactly along the command, whatever the shape's centre
    // of mass (rapier's velocities are the centre of mass's).
    for (name, f) in shapes() {
        let robot = Robot::with_footprint(f.clone());
        let mut scene = PhysicsScene::new(vec![], &robot, Point::new(5.0, 5.0), 0.3, 0.01);
        for _ in 0..200 {
            scene.step(0.0, 0.0, 2.0);
        }
        let s = scene.state();
        let drift = (s.position - Point::new(5.0, 5.0)).norm();
        assert!(
            drift < 1e-4,
            "{name}: turning in place moved the centre {drift} m"
        );
        assert!(s.velocity.norm() < 1e-4, "{name}: {:?}", s.velocity);
        for _ in 0..100 {
            scene.step(0.3, -0.2, -1.5);
        }
        let s = scene.state();
        let want = Point::new(5.0 + 0.3, 5.0 - 0.2);
        let off = (s.position - want).norm();
        assert!(off < 1e-3, "{name}: at {:?}, wanted {want:?}", s.position);
        assert!(
            (s.velocity - smoothpath::geom::Vector::new(0.3, -0.2)).norm() < 1e-4,
            "{name}: {:?}",
            s.velocity
        );
    }
}
