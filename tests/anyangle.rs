//! The any-angle length against independent oracles: a brute-force visibility graph on
//! small random grids (sampled line of sight, Dijkstra), and the MovingAI octile optima,
//! which no any-angle path may exceed.

mod common;

use smoothpath::geom::Point;
use smoothpath::map::{Cell, Grid, OccupancyMap};
use smoothpath::plan::anyangle::theta_star;
use smoothpath::rng::Rng;

/// Whether the point (cell units) is in closed free space as the oracle sees it: a cell
/// interior must be free; on an edge one side must be; at a lattice point not all four
/// cells blocked.
fn point_free(blocked: &dyn Fn(i64, i64) -> bool, x: f64, y: f64) -> bool {
    let on = |v: f64| (v - v.round()).abs() < 1e-12;
    let xs: Vec<i64> = if on(x) {
        vec![x.round() as i64 - 1, x.round() as i64]
    } else {
        vec![x.floor() as i64]
    };
    let ys: Vec<i64> = if on(y) {
        vec![y.round() as i64 - 1, y.round() as i64]
    } else {
        vec![y.floor() as i64]
    };
    xs.iter().any(|&i| ys.iter().any(|&j| !blocked(i, j)))
}

/// Line of sight by sampling every 1/512 cell, plus a pinch test at each lattice point
/// strictly inside the segment (checked exactly: endpoints are lattice points or centres).
fn sampled_sight(blocked: &dyn Fn(i64, i64) -> bool, a: (f64, f64), b: (f64, f64)) -> bool {
    let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    let n = (len * 512.0).ceil().max(1.0) as usize;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        if !point_free(blocked, a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)) {
            return false;
        }
    }
    // Lattice points on the open segment: t = k / g of the integer step (doubled units).
    let (ax, ay, bx, by) = (
        (2.0 * a.0) as i64,
        (2.0 * a.1) as i64,
        (2.0 * b.0) as i64,
        (2.0 * b.1) as i64,
    );
    let (dx, dy) = (bx - ax, by - ay);
    let g = gcd(dx.abs(), dy.abs()).max(1);
    for k in 1..g {
        let (px, py) = (ax + dx / g * k, ay + dy / g * k);
        if px % 2 == 0 && py % 2 == 0 && dx != 0 && dy != 0 {
            let (i, j) = (px / 2, py / 2);
            let (sx, sy) = (dx.signum(), dy.signum());
            // The two cells the segment only touches at this point.
            let side1 = blocked(
                if sx > 0 { i } else { i - 1 },
                if sy > 0 { j - 1 } else { j },
            );
            let side2 = blocked(
                if sx > 0 { i - 1 } else { i },
                if sy > 0 { j } else { j - 1 },
            );
            if side1 && side2 {
                return false;
            }
        }
        if px % 2 == 0 && py % 2 == 0 && (dx == 0 || dy == 0) {
            let (i, j) = (px / 2, py / 2);
            let [lb, rb, la, ra] = [
                blocked(i - 1, j - 1),
                blocked(i, j - 1),
                blocked(i - 1, j),
                blocked(i, j),
            ];
            // Along either axis the free side may not switch across the point.
            let pinch = (rb && la) || (lb && ra);
            if pinch {
                return false;
            }
        }
    }
    true
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Exact any-angle length (cell units) by Dijkstra over the visibility graph of the
/// start, the goal and every lattice point with exactly one blocked cell around it.
fn brute_force(
    blocked: &dyn Fn(i64, i64) -> bool,
    w: i64,
    h: i64,
    s: (f64, f64),
    g: (f64, f64),
) -> Option<f64> {
    let mut v = vec![s, g];
    for j in 0..=h {
        for i in 0..=w {
            let n = [(i - 1, j - 1), (i, j - 1), (i - 1, j), (i, j)]
                .iter()
                .filter(|&&(a, b)| blocked(a, b))
                .count();
            if n == 1 {
                v.push((i as f64, j as f64));
            }
        }
    }
    let mut dist = vec![f64::INFINITY; v.len()];
    let mut done = vec![false; v.len()];
    dist[0] = 0.0;
    loop {
        let u = (0..v.len())
            .filter(|&k| !done[k] && dist[k].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))?;
        if u == 1 {
            return Some(dist[1]);
        }
        done[u] = true;
        for k in 0..v.len() {
            if !done[k] && sampled_sight(blocked, v[u], v[k]) {
                let d = dist[u] + ((v[k].0 - v[u].0).powi(2) + (v[k].1 - v[u].1).powi(2)).sqrt();
                if d < dist[k] {
                    dist[k] = d;
                }
            }
        }
    }
}

fn grid_of(w: usize, h: usize, cells: &[bool]) -> Grid {
    let map = OccupancyMap {
        name: "t".into(),
        width: w,
        height: h,
        resolution: 1.0,
        origin: Point::origin(),
        cells: cells
            .iter()
            .map(|&b| if b { Cell::Occupied } else { Cell::Free })
            .collect(),
    };
    map.obstacles()
}

/// On 60 random 14 × 11 grids (30 % blocked, harsher than real maps), Theta* is never
/// below the exact optimum and at most 3.5 % above it (observed: mean 0.26 %, worst
/// 3.03 %); it finds a path exactly when the brute force does.
#[test]
fn theta_star_is_near_the_visibility_graph_optimum() {
    let (w, h) = (14usize, 11usize);
    let mut rng = Rng::new(3, 0);
    let (mut compared, mut worst, mut sum) = (0, 1.0f64, 0.0);
    for _ in 0..60 {
        let cells: Vec<bool> = (0..w * h).map(|_| rng.below(10) < 3).collect();
        let blocked = |i: i64, j: i64| {
            i < 0 || j < 0 || i >= w as i64 || j >= h as i64 || cells[j as usize * w + i as usize]
        };
        let free: Vec<usize> = (0..w * h).filter(|&k| !cells[k]).collect();
        let pick = |r: &mut Rng| {
            let k = free[r.below(free.len() as u64) as usize];
            ((k % w) as f64 + 0.5, (k / w) as f64 + 0.5)
        };
        let (s, g) = (pick(&mut rng), pick(&mut rng));
        let grid = grid_of(w, h, &cells);
        let theta = theta_star(&grid, Point::new(s.0, s.1), Point::new(g.0, g.1));
        let exact = brute_force(&blocked, w as i64, h as i64, s, g);
        assert_eq!(theta.is_some(), exact.is_some(), "{s:?} → {g:?}");
        if let (Some(t), Some(e)) = (theta, exact) {
            assert!(t.length >= e - 1e-9, "theta {} below exact {e}", t.length);
            if e > 0.0 {
                let r = t.length / e;
                worst = worst.max(r);
                sum += r;
                compared += 1;
            }
        }
    }
    eprintln!(
        "theta*/exact over {compared}: mean {:.4}, worst {worst:.4}",
        sum / compared as f64
    );
    assert!(compared >= 30, "{compared}");
    assert!(worst <= 1.035, "worst ratio {worst}");
}

/// A pinch between two diagonal blocked cells does not let a path through, and a path
/// along an obstacle's edge is allowed.
#[test]
fn pinches_block_and_edges_do_not() {
    // 3 × 2: blocked (1,0) and (0,1)... as a 2 × 2 checkerboard inside a wall-free map.
    let cells = [false, true, true, false];
    let grid = grid_of(2, 2, &cells);
    assert!(theta_star(&grid, Point::new(0.5, 0.5), Point::new(1.5, 1.5)).is_none());
    // An L of blocked cells: the path hugs the corner at (1, 1).
    let cells = [false, false, false, true, false, false, true, true, false];
    let grid = grid_of(3, 3, &cells);
    let p = theta_star(&grid, Point::new(0.5, 0.5), Point::new(2.5, 2.5)).unwrap();
    let e = 2.0f64.sqrt() * 2.0;
    assert!(
        (p.length - e).abs() < 1e-9,
        "{} vs {e}: {:?}",
        p.length,
        p.points
    );
}

/// MovingAI problems: the published octile optimum ≥ the any-angle length ≥ the straight
/// line.
#[test]
fn movingai_octile_bounds_the_any_angle_length() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    for name in ["arena", "lak303d"] {
        let map =
            smoothpath::map::load_movingai(&dir.join(format!("movingai/{name}.map")), 1.0).unwrap();
        let grid = map.obstacles();
        let probs =
            smoothpath::map::load_scen(&dir.join(format!("movingai/{name}.map.scen"))).unwrap();
        let mut checked = 0;
        for p in probs.iter().step_by((probs.len() / 60).max(1)) {
            let (s, g) = p.endpoints(1.0);
            let a = theta_star(&grid, s, g).unwrap_or_else(|| panic!("{name}: {p:?} unsolved"));
            assert!(
                a.length <= p.optimal + 1e-4,
                "{name}: any-angle {} > octile {}",
                a.length,
                p.optimal
            );
            assert!(
                a.length >= (g - s).norm() - 1e-9,
                "{name}: {} vs octile {}",
                a.length,
                p.optimal
            );
            checked += 1;
        }
        assert!(checked >= 50, "{name}: {checked}");
    }
}
