//! Helpers shared by the integration tests.
#![allow(dead_code)]

use smoothpath::geom::Point;
use smoothpath::map::{Cell, OccupancyMap};
use smoothpath::map::{Grid, Rect};
use smoothpath::robot::Robot;
use smoothpath::world::World;

/// A `w × h` metre world at 0.02 m/px whose cells are occupied where `blocked(x, y)` holds
/// at the cell centre.
pub fn world_where(name: &str, w: f64, h: f64, blocked: impl Fn(f64, f64) -> bool) -> World {
    let res = 0.02;
    let (nw, nh) = ((w / res).round() as usize, (h / res).round() as usize);
    let mut cells = vec![Cell::Free; nw * nh];
    for j in 0..nh {
        for i in 0..nw {
            if blocked((i as f64 + 0.5) * res, (j as f64 + 0.5) * res) {
                cells[j * nw + i] = Cell::Occupied;
            }
        }
    }
    World::from_map(OccupancyMap {
        name: name.into(),
        width: nw,
        height: nh,
        resolution: res,
        origin: Point::origin(),
        cells,
    })
}

/// Independent signed distance by parry2d (f32) between the footprint at (x, y, θ) and
/// one obstacle rectangle: GJK distance when apart, contact depth when overlapping. The
/// rectangle is parry's `Cuboid`, a polygon its `ConvexPolygon` (the vertices in the
/// robot frame, about the rotation centre), a circle its `Ball`.
pub fn parry_signed_distance(robot: &Robot, x: f64, y: f64, th: f64, r: &Rect) -> f64 {
    use parry2d::math::{Pose, Vector};
    use parry2d::query;
    use parry2d::shape::{Ball, ConvexPolygon, Cuboid, Shape};
    use smoothpath::footprint::Footprint;
    let a: Box<dyn Shape> = match &robot.footprint {
        Footprint::Rectangle { length, width } => Box::new(Cuboid::new(Vector::new(
            (length / 2.0) as f32,
            (width / 2.0) as f32,
        ))),
        Footprint::Polygon(v) => Box::new(
            ConvexPolygon::from_convex_polyline(
                v.iter()
                    .map(|p| Vector::new(p.x as f32, p.y as f32))
                    .collect(),
            )
            .expect("a convex footprint"),
        ),
        Footprint::Circle { radius } => Box::new(Ball::new(*radius as f32)),
        // Our convex parts as parry's compound: its contact is the deepest part's, the
        // depth `Compound` documents; apart, the outline's own edges measure it below.
        Footprint::Compound(c) => Box::new(parry2d::shape::Compound::new(
            c.parts()
                .iter()
                .map(|p| {
                    let pts = p
                        .iter()
                        .map(|q| Vector::new(q.x as f32, q.y as f32))
                        .collect();
                    (
                        Pose::identity(),
                        parry2d::shape::SharedShape::convex_polyline(pts).expect("a convex part"),
                    )
                })
                .collect(),
        )),
        other => panic!("no parry2d shape for {other:?}"),
    };
    let pa = Pose::new(Vector::new(x as f32, y as f32), th as f32);
    let b = Cuboid::new(Vector::new(
        ((r.max.x - r.min.x) / 2.0) as f32,
        ((r.max.y - r.min.y) / 2.0) as f32,
    ));
    let pb = Pose::new(
        Vector::new(
            ((r.max.x + r.min.x) / 2.0) as f32,
            ((r.max.y + r.min.y) / 2.0) as f32,
        ),
        0.0,
    );
    let d = query::distance(&pa, &*a, &pb, &b).unwrap().distance;
    if d > 0.0 {
        if let Footprint::Polygon(v) = &robot.footprint {
            // GJK between polygons stops within a relative tolerance (2.6e-4 m measured at
            // 0.56 m); apart, two convex polygons' distance is their nearest pair of
            // edges, which parry measures exactly (segment against segment).
            return polygon_edges_distance(v, x, y, th, r);
        }
        if let Footprint::Compound(c) = &robot.footprint {
            // Apart, any polygon's distance to a box is that of their nearest edges:
            // the outline as given, not our parts.
            return polygon_edges_distance(c.outline(), x, y, th, r);
        }
        return d as f64;
    }
    query::contact(&pa, &*a, &pb, &b, 0.0)
        .unwrap()
        .map_or(0.0, |c| c.dist as f64)
}

/// The smallest parry2d segment–segment distance between the edges of the polygon
/// `v` (robot frame) at (x, y, θ) and those of the rectangle `r`.
fn polygon_edges_distance(v: &[Point], x: f64, y: f64, th: f64, r: &Rect) -> f64 {
    use parry2d::math::{Pose, Vector};
    use parry2d::query;
    use parry2d::shape::Segment;
    let (s, c) = th.sin_cos();
    let world: Vec<Vector> = v
        .iter()
        .map(|p| {
            Vector::new(
                (x + c * p.x - s * p.y) as f32,
                (y + s * p.x + c * p.y) as f32,
            )
        })
        .collect();
    let corners = [
        Vector::new(r.min.x as f32, r.min.y as f32),
        Vector::new(r.max.x as f32, r.min.y as f32),
        Vector::new(r.max.x as f32, r.max.y as f32),
        Vector::new(r.min.x as f32, r.max.y as f32),
    ];
    let id = Pose::identity();
    let mut best = f32::INFINITY;
    for k in 0..world.len() {
        let a = Segment::new(world[k], world[(k + 1) % world.len()]);
        for j in 0..4 {
            let b = Segment::new(corners[j], corners[(j + 1) % 4]);
            best = best.min(query::distance(&id, &a, &id, &b).unwrap().distance);
        }
    }
    best as f64
}

/// Independent exact check: every cell whose interior the segment meets must be free.
/// Brute force over the segment's bounding box with a Liang–Barsky clip per cell.
pub fn segment_free_bruteforce(g: &Grid, a: &Point, b: &Point) -> bool {
    let res = g.resolution();
    let o = g.origin();
    let (u0, v0) = ((a.x - o.x) / res, (a.y - o.y) / res);
    let (u1, v1) = ((b.x - o.x) / res, (b.y - o.y) / res);
    let (imin, imax) = (u0.min(u1).floor() as i64 - 1, u0.max(u1).floor() as i64 + 1);
    let (jmin, jmax) = (v0.min(v1).floor() as i64 - 1, v0.max(v1).floor() as i64 + 1);
    for j in jmin..=jmax {
        for i in imin..=imax {
            let e = 1e-9;
            if clip(
                u0,
                v0,
                u1,
                v1,
                i as f64 + e,
                j as f64 + e,
                i as f64 + 1.0 - e,
                j as f64 + 1.0 - e,
            ) && g.blocked_at(i, j)
            {
                return false;
            }
        }
    }
    true
}

#[allow(clippy::too_many_arguments)]
fn clip(x0: f64, y0: f64, x1: f64, y1: f64, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> bool {
    let (dx, dy) = (x1 - x0, y1 - y0);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, x0 - xmin),
        (dx, xmax - x0),
        (-dy, y0 - ymin),
        (dy, ymax - y0),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    t0 <= t1
}

/// Whether a polyline is free by the brute-force check (points and legs).
pub fn polyline_free_bruteforce(g: &Grid, pts: &[Point]) -> bool {
    pts.iter().all(|p| !g.point_blocked(p))
        && pts
            .windows(2)
            .all(|w| segment_free_bruteforce(g, &w[0], &w[1]))
}

/// Path to the shared third-party maps, if present.
///
/// `SMOOTHPATH_SHARED_MAPS` names another folder; with `SMOOTHPATH_REQUIRE_SHARED=1`
/// (set by `.ci/run` when it finds the maps) an absent folder fails instead of skipping.
pub fn shared_maps() -> Option<std::path::PathBuf> {
    let p = match std::env::var_os("SMOOTHPATH_SHARED_MAPS") {
        Some(d) => std::path::PathBuf::from(d),
        None => std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps"),
    };
    if p.is_dir() {
        return Some(p);
    }
    if std::env::var_os("SMOOTHPATH_REQUIRE_SHARED").is_some_and(|v| v == "1") {
        panic!("{} is absent but SMOOTHPATH_REQUIRE_SHARED=1", p.display());
    }
    skip(&format!(
        "{} is absent; third-party map checks not run (set SMOOTHPATH_SHARED_MAPS)",
        p.display()
    ));
    None
}

/// Says that a test skipped a check, where a person sees it: straight to the process's
/// stderr, which libtest does not capture (it captures `eprintln!`), so `cargo test`
/// shows every skip with the test's name and what would enable it. `.ci/run` sets the
/// `SMOOTHPATH_REQUIRE_*` variables, under which the same tests fail instead.
pub fn skip(why: &str) {
    use std::io::Write;
    let name = std::thread::current().name().unwrap_or("?").to_string();
    let _ = writeln!(std::io::stderr().lock(), "SKIP {name}: {why}");
}

/// `[x, y]` pairs of a JSON report as points (tests read reports back; stages never do).
pub fn from_pairs(pairs: &[[f64; 2]]) -> Vec<Point> {
    pairs.iter().map(|p| Point::new(p[0], p[1])).collect()
}

/// Runs the `smoothpath` binary with `args`.
pub fn smoothpath(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_smoothpath"))
        .args(args)
        .output()
        .unwrap()
}

/// Starts `c` paused at the hook `point`; returns the child, its PID as the hook wrote
/// it, and the file whose creation releases it (`src/cli/hook.rs`: the binary's test
/// hook, so a test acts at a named moment of the run instead of after a sleep).
pub fn paused(
    mut c: std::process::Command,
    point: &str,
    dir: &std::path::Path,
    tag: &str,
) -> (std::process::Child, u32, std::path::PathBuf) {
    let release = dir.join(format!("release-{tag}"));
    let reached = dir.join(format!("release-{tag}.reached"));
    c.env(
        "SMOOTHPATH_TEST_HOOK",
        format!("{point}:pause={}", release.display()),
    )
    .stderr(std::process::Stdio::piped());
    let mut child = c.spawn().unwrap();
    let t0 = std::time::Instant::now();
    while !reached.exists() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("{tag} ended ({status}) before reaching {point}");
        }
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(120),
            "{tag}: {point}"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let pid = std::fs::read_to_string(&reached)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert_eq!(pid, child.id());
    (child, pid, release)
}

/// An empty folder of this test process, named by `name`.
pub fn fresh_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("smoothpath-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shared ROS maps (`ros/<name>.yaml` under [`shared_maps`]).
pub const ROS_MAPS: [&str; 6] = [
    "aws_small_house",
    "aws_small_warehouse",
    "hospital",
    "turtlebot3_world",
    "warehouse",
    "willow-2010-02-18-0.10",
];

/// Asserts what `simulate --safety D` promises of a run: it reached the goal with no
/// contact and kept at least `clearance`.
pub fn assert_drove_clear(run: &smoothpath::sim::SimReport, what: &str, clearance: f64) {
    assert!(
        run.reached_goal && run.contacts == 0 && run.min_clearance >= clearance,
        "{what}: reached {} contacts {} clearance {}",
        run.reached_goal,
        run.contacts,
        run.min_clearance
    );
}

/// The result files of an experiment whose bytes carry no timing and no command line.
pub const STABLE_TABLES: [&str; 7] = [
    "table2.md",
    "table2.csv",
    "table3.md",
    "table3.csv",
    "physics.md",
    "physics.csv",
    "pairs.json",
];

/// A paper_office query whose raw and pruned runs touch a wall once (trial 0 of the
/// README's main command).
pub const TRIAL0_SIMULATE: [&str; 7] = [
    "simulate",
    "--start",
    "4.781203158795639,5.458924549145351",
    "--goal",
    "9.745713619275927,7.124531516935125",
    "--seed",
    "2997120682859795853",
];
