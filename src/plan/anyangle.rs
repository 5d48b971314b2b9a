//! Any-angle shortest paths on a grid: Theta* (Nash, Daniel, Koenig & Felner 2007) over
//! the lattice of cell corners, where a shortest path among square obstacles bends.
//!
//! Free space is the closed union of free cells: a segment may run along an obstacle's
//! edge or touch its corner, but may not enter a blocked cell's interior or squeeze
//! through the point where two blocked cells meet diagonally (no open path does). That
//! is the infimum every valid path of the planners approaches, so the any-angle length
//! is what a smoothed path is measured against. Theta* is not exact: its length is an
//! upper bound of the true any-angle optimum (`tests/anyangle.rs` measures the gap
//! against a brute-force visibility graph). Coordinates are integers in 1/[`SCALE`]
//! cell, so every line-of-sight test is exact.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::geom::Point;
use crate::map::Grid;

/// Sub-cell units of the exact arithmetic: lattice points and cell centres are exact,
/// other endpoints are rounded to 1/1024 cell.
pub const SCALE: i64 = 1024;

/// An any-angle path.
#[derive(Clone, Debug, PartialEq)]
pub struct AnyAngle {
    /// Vertices, metres: the start, the obstacle corners it bends at, the goal (as
    /// given, unrounded).
    pub points: Vec<Point>,
    /// Its length, metres.
    pub length: f64,
    /// Vertices expanded by the search.
    pub expansions: usize,
}

/// Exact line of sight on one grid.
pub struct Sight<'g> {
    grid: &'g Grid,
}

impl<'g> Sight<'g> {
    /// Line of sight on `grid`'s blocked cells (outside the map is blocked).
    pub fn new(grid: &'g Grid) -> Self {
        Sight { grid }
    }

    fn blocked(&self, i: i64, j: i64) -> bool {
        self.grid.blocked_at(i, j)
    }

    /// The point in sub-cell units, rounded.
    pub fn units(&self, p: &Point) -> (i64, i64) {
        let (u, v) = self.grid.to_cell_coords(p);
        (
            (u * SCALE as f64).round() as i64,
            (v * SCALE as f64).round() as i64,
        )
    }

    /// Whether a lattice point is a corner a path may bend at: not inside a blocked
    /// block of four and not a diagonal pinch.
    pub fn vertex_ok(&self, i: i64, j: i64) -> bool {
        let [a, b, c, d] = [
            self.blocked(i - 1, j - 1),
            self.blocked(i, j - 1),
            self.blocked(i - 1, j),
            self.blocked(i, j),
        ];
        let blocked = [a, b, c, d].iter().filter(|&&x| x).count();
        let pinch = blocked == 2 && a == d;
        blocked < 4 && !pinch
    }

    /// Whether the closed segment between two points (sub-cell units) stays in free
    /// space: each cell whose interior it crosses is free, where it runs along a grid
    /// line one side is free, and it squeezes through no diagonal pinch on the way.
    pub fn visible(&self, a: (i64, i64), b: (i64, i64)) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        if dx == 0 && dy == 0 {
            return true;
        }
        if dx == 0 {
            return self.along(a.0, a.1, b.1, |u, v| (u, v));
        }
        if dy == 0 {
            return self.along(a.1, a.0, b.0, |u, v| (v, u));
        }
        let (sx, sy) = (dx.signum(), dy.signum());
        // The cell just after `a` in the direction of travel.
        let first = |p: i64, s: i64| {
            if p.rem_euclid(SCALE) == 0 && s < 0 {
                p / SCALE - 1
            } else {
                p.div_euclid(SCALE)
            }
        };
        let (mut col, mut row) = (first(a.0, sx), first(a.1, sy));
        let next = |c: i64, s: i64| if s > 0 { (c + 1) * SCALE } else { c * SCALE };
        let (adx, ady) = (dx.abs(), dy.abs());
        loop {
            if self.blocked(col, row) {
                return false;
            }
            // Distances to the next vertical and horizontal lines, compared as the
            // parameters (X − ax)/dx and (Y − ay)/dy by cross-multiplication.
            let ex = (next(col, sx) - a.0).abs();
            let ey = (next(row, sy) - a.1).abs();
            let x_done = ex >= adx;
            let y_done = ey >= ady;
            if x_done && y_done {
                return true;
            }
            let lhs = ex as i128 * ady as i128;
            let rhs = ey as i128 * adx as i128;
            if !x_done && (y_done || lhs < rhs) {
                col += sx;
            } else if !y_done && (x_done || rhs < lhs) {
                row += sy;
            } else {
                // Through a lattice point: the two cells beside the diagonal only touch
                // the segment there; both blocked is a pinch.
                if self.blocked(col + sx, row) && self.blocked(col, row + sy) {
                    return false;
                }
                col += sx;
                row += sy;
            }
        }
    }

    /// A segment parallel to an axis: `u` is its fixed coordinate, it runs from `v0` to
    /// `v1` in the other; `cell(u, v)` maps back to (column, row).
    fn along(&self, u: i64, v0: i64, v1: i64, cell: impl Fn(i64, i64) -> (i64, i64)) -> bool {
        let (lo, hi) = (v0.min(v1), v0.max(v1));
        let blocked = |u: i64, v: i64| {
            let (i, j) = cell(u, v);
            self.blocked(i, j)
        };
        let (r0, r1) = (lo.div_euclid(SCALE), (hi - 1).div_euclid(SCALE));
        let on_line = u.rem_euclid(SCALE) == 0;
        let (left, right) = if on_line {
            (u / SCALE - 1, u / SCALE)
        } else {
            (u.div_euclid(SCALE), u.div_euclid(SCALE))
        };
        for r in r0..=r1 {
            if blocked(left, r) && blocked(right, r) {
                return false;
            }
            // A lattice point strictly inside the segment, on a grid line: the free side
            // may not switch across it.
            let y = r * SCALE;
            if on_line && y > lo && y < hi {
                let (lb, rb, la, ra) = (
                    blocked(left, r - 1),
                    blocked(right, r - 1),
                    blocked(left, r),
                    blocked(right, r),
                );
                if (rb && la) || (lb && ra) {
                    return false;
                }
            }
        }
        true
    }
}

/// Heap key of a non-negative f64 (its bits order like the value).
fn key(f: f64) -> u64 {
    f.to_bits()
}

/// Lazy Theta* (Nash, Koenig & Tovey 2010) from `start` to `goal` on `grid` (both in
/// free cells): a vertex takes its predecessor's parent on trust and checks that line of
/// sight once, when it is expanded — one check per expansion instead of one per
/// neighbour. `None` when the goal is unreachable. Deterministic: ties expand the lower
/// vertex id first.
pub fn theta_star(grid: &Grid, start: Point, goal: Point) -> Option<AnyAngle> {
    let sight = Sight::new(grid);
    let l = Lattice::new(grid, &sight, start, goal);
    let (s_id, g_id, gu) = (l.s_id, l.g_id, l.gu);
    let dist = |a: (i64, i64), b: (i64, i64)| {
        (((a.0 - b.0) as f64).powi(2) + ((a.1 - b.1) as f64).powi(2)).sqrt() / SCALE as f64
    };
    let pos = |id: usize| l.pos(id);
    let mut g = vec![f64::INFINITY; l.n_lattice + 2];
    let mut parent = vec![u32::MAX; l.n_lattice + 2];
    let mut closed = vec![false; l.n_lattice + 2];
    let mut heap = BinaryHeap::new();
    g[s_id] = 0.0;
    parent[s_id] = s_id as u32;
    heap.push(Reverse((key(dist(l.su, gu)), s_id)));
    let mut expansions = 0;
    let mut nbrs: Vec<usize> = Vec::with_capacity(10);
    while let Some(Reverse((f, s))) = heap.pop() {
        if closed[s] || f != key(g[s] + dist(pos(s), gu)) {
            continue;
        }
        let ps = parent[s] as usize;
        // The trusted parent: check it now; otherwise the best closed neighbour that sees s.
        if ps != s && !sight.visible(pos(ps), pos(s)) {
            l.neighbours(s, &mut nbrs);
            let best = nbrs
                .iter()
                .filter(|&&n| closed[n] && sight.visible(pos(n), pos(s)))
                .map(|&n| (g[n] + dist(pos(n), pos(s)), n))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            match best {
                Some((cost, n)) => {
                    g[s] = cost;
                    parent[s] = n as u32;
                }
                None => {
                    // Not reachable from what is closed yet; a later push may reach it.
                    g[s] = f64::INFINITY;
                    parent[s] = u32::MAX;
                    continue;
                }
            }
        }
        closed[s] = true;
        expansions += 1;
        if s == g_id {
            break;
        }
        let ps = parent[s] as usize;
        l.neighbours(s, &mut nbrs);
        for &t in &nbrs {
            if closed[t] || !l.usable(&sight, t) {
                continue;
            }
            let tp = pos(t);
            let cost = g[ps] + dist(pos(ps), tp);
            if cost < g[t] {
                g[t] = cost;
                parent[t] = ps as u32;
                heap.push(Reverse((key(cost + dist(tp, gu)), t)));
            }
        }
    }
    if !closed[g_id] {
        return None;
    }
    let points = l.path(grid, &parent, start, goal);
    Some(AnyAngle {
        length: crate::geom::path_length(&points),
        points,
        expansions,
    })
}

/// The vertices Theta* searches: the grid's cell corners (ids row by row over the
/// `(w + 1) × (h + 1)` lattice), then the start and the goal, each joined to the corners
/// of its cell and to the other.
struct Lattice {
    w: i64,
    h: i64,
    n_lattice: usize,
    s_id: usize,
    g_id: usize,
    /// Start and goal in the line-of-sight units.
    su: (i64, i64),
    gu: (i64, i64),
    start_corners: [usize; 4],
    goal_corners: [usize; 4],
}

impl Lattice {
    fn new(grid: &Grid, sight: &Sight, start: Point, goal: Point) -> Self {
        let (w, h) = (grid.width() as i64, grid.height() as i64);
        let n_lattice = ((w + 1) * (h + 1)) as usize;
        let (su, gu) = (sight.units(&start), sight.units(&goal));
        let cell_of = |p: (i64, i64)| (p.0.div_euclid(SCALE), p.1.div_euclid(SCALE));
        let corners = |c: (i64, i64)| {
            [(0, 0), (1, 0), (0, 1), (1, 1)]
                .map(|(di, dj)| ((c.1 + dj) * (w + 1) + c.0 + di) as usize)
        };
        Lattice {
            w,
            h,
            n_lattice,
            s_id: n_lattice,
            g_id: n_lattice + 1,
            su,
            gu,
            start_corners: corners(cell_of(su)),
            goal_corners: corners(cell_of(gu)),
        }
    }

    /// Vertex `id` in line-of-sight units.
    fn pos(&self, id: usize) -> (i64, i64) {
        let w = self.w;
        match id {
            _ if id == self.s_id => self.su,
            _ if id == self.g_id => self.gu,
            _ => ((id as i64 % (w + 1)) * SCALE, (id as i64 / (w + 1)) * SCALE),
        }
    }

    /// The neighbours of `v` into `out`: eight lattice neighbours (and the start or the
    /// goal when `v` is a corner of its cell); the start and goal see their cell's corners
    /// and each other.
    fn neighbours(&self, v: usize, out: &mut Vec<usize>) {
        let (w, h) = (self.w, self.h);
        out.clear();
        if v == self.s_id || v == self.g_id {
            out.extend(if v == self.s_id {
                self.start_corners
            } else {
                self.goal_corners
            });
            out.push(if v == self.s_id { self.g_id } else { self.s_id });
            return;
        }
        let (i, j) = (v as i64 % (w + 1), v as i64 / (w + 1));
        for (di, dj) in [
            (-1, -1),
            (0, -1),
            (1, -1),
            (-1, 0),
            (1, 0),
            (-1, 1),
            (0, 1),
            (1, 1),
        ] {
            let (a, b) = (i + di, j + dj);
            if a >= 0 && b >= 0 && a <= w && b <= h {
                out.push((b * (w + 1) + a) as usize);
            }
        }
        if self.start_corners.contains(&v) {
            out.push(self.s_id);
        }
        if self.goal_corners.contains(&v) {
            out.push(self.g_id);
        }
    }

    /// Whether a path may pass vertex `id` (the start and goal always).
    fn usable(&self, sight: &Sight, id: usize) -> bool {
        id >= self.n_lattice || {
            let p = self.pos(id);
            sight.vertex_ok(p.0 / SCALE, p.1 / SCALE)
        }
    }

    /// The path to the goal through `parent`, in metres (repeated points dropped).
    fn path(&self, grid: &Grid, parent: &[u32], start: Point, goal: Point) -> Vec<Point> {
        let mut ids = vec![self.g_id];
        while *ids.last().unwrap() != self.s_id {
            ids.push(parent[*ids.last().unwrap()] as usize);
        }
        ids.reverse();
        let res = grid.resolution();
        let o = grid.origin();
        let mut points: Vec<Point> = ids
            .iter()
            .map(|&id| match id {
                _ if id == self.s_id => start,
                _ if id == self.g_id => goal,
                _ => {
                    let (x, y) = self.pos(id);
                    Point::new(
                        o.x + (x / SCALE) as f64 * res,
                        o.y + (y / SCALE) as f64 * res,
                    )
                }
            })
            .collect();
        points.dedup();
        points
    }
}

/// `points` made valid for the planners' half-open cells: each interior vertex, and each
/// lattice point a leg passes through beside a blocked cell (inserted as a vertex), moved
/// 10⁻³ cell away from the blocked cells that touch it. The search's free space is closed
/// (a path may touch an obstacle's corner or run along its edge), while a point on a
/// cell's lower or left edge belongs to that cell; off the corner, the path is valid for
/// both, and its length changes by less than 10⁻³ cell per vertex.
pub fn nudged(grid: &Grid, points: &[Point]) -> Vec<Point> {
    let sight = Sight::new(grid);
    let eps = 1e-3;
    let res = grid.resolution();
    let o = grid.origin();
    // The lattice point at units `p`, moved off its blocked cells; `None` if none touch it.
    let off = |p: (i64, i64)| -> Option<Point> {
        let (i, j) = (p.0 / SCALE, p.1 / SCALE);
        let (mut dx, mut dy) = (0i32, 0i32);
        for (ci, cj, sx, sy) in [
            (i - 1, j - 1, 1, 1),
            (i, j - 1, -1, 1),
            (i - 1, j, 1, -1),
            (i, j, -1, -1),
        ] {
            if grid.blocked_at(ci, cj) {
                dx += sx;
                dy += sy;
            }
        }
        (dx != 0 || dy != 0).then(|| {
            Point::new(
                o.x + (i as f64 + eps * dx.signum() as f64) * res,
                o.y + (j as f64 + eps * dy.signum() as f64) * res,
            )
        })
    };
    let lattice = |p: (i64, i64)| p.0.rem_euclid(SCALE) == 0 && p.1.rem_euclid(SCALE) == 0;
    let mut out = vec![points[0]];
    for (k, w) in points.windows(2).enumerate() {
        let (a, b) = (sight.units(&w[0]), sight.units(&w[1]));
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let g = gcd(dx.abs(), dy.abs());
        if g <= 1 << 20 {
            for m in 1..g {
                let p = (a.0 + dx / g * m, a.1 + dy / g * m);
                if lattice(p) {
                    out.extend(off(p));
                }
            }
        }
        let last = k + 2 == points.len();
        out.push(match (last, lattice(b)) {
            (false, true) => off(b).unwrap_or(w[1]),
            _ => w[1],
        });
    }
    out.dedup();
    out
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}
