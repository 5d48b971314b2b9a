//! Nearest-neighbour search of a growing tree: a linear scan while the tree is small, a
//! bucket grid once it is large. Both give the same answer — the nearest node, the lowest
//! index among equally near ones — so a plan does not depend on which one ran.

use crate::geom::Point;

/// Below this many nodes the linear scan is faster than the grid (measured by
/// `smoothpath bench nearest`: about even at 96 nodes, the grid 2.6× faster at 200 and 635× at 10⁵).
pub const LINEAR_MAX: usize = 96;

/// Most buckets of one grid: bounds memory on huge maps (≈ 1.5 MB of empty buckets).
const MAX_BUCKETS: usize = 1 << 16;

/// Squared distance, written once so the scan and the grid round alike.
#[inline]
fn d2(n: &Point, q: &Point) -> f64 {
    (n.x - q.x) * (n.x - q.x) + (n.y - q.y) * (n.y - q.y)
}

/// The nearest of `nodes` to `q` (lowest index among ties) and its squared distance.
pub fn linear(nodes: &[Point], q: &Point) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (k, n) in nodes.iter().enumerate() {
        let d = d2(n, q);
        if d < best.1 {
            best = (k, d);
        }
    }
    best
}

/// Node indices bucketed by a square grid over the planning bounds.
#[derive(Clone, Debug)]
pub struct Buckets {
    lo: Point,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Each bucket's nodes with their points: the ring scan reads them in place instead of
    /// following the index into the tree's node list (a cache miss a node).
    cells: Vec<Vec<(u32, Point)>>,
    /// The occupied buckets' bounding box (x0, y0, x1, y1); empty while x0 > x1. A tree
    /// fills a small part of a large map, and rings outside this box hold nothing.
    occupied: (usize, usize, usize, usize),
}

impl Buckets {
    /// An empty grid over `lo..hi` whose cells are at least `min_cell` wide (the RRT's
    /// step: finer cells only add empty rings to search).
    pub fn new(lo: Point, hi: Point, min_cell: f64) -> Self {
        let (w, h) = ((hi.x - lo.x).max(1e-9), (hi.y - lo.y).max(1e-9));
        let by_count = (w * h / MAX_BUCKETS as f64).sqrt();
        let cell = min_cell.max(by_count).max(1e-9);
        let nx = ((w / cell).ceil() as usize).clamp(1, MAX_BUCKETS);
        let ny = ((h / cell).ceil() as usize).clamp(1, MAX_BUCKETS / nx);
        Buckets {
            lo,
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
            occupied: (usize::MAX, usize::MAX, 0, 0),
        }
    }

    /// The bucket of `p`, clamped into the grid (points on or past the edge land in the
    /// border buckets, which keeps the ring bound valid: see [`Self::nearest`]).
    fn coords(&self, p: &Point) -> (usize, usize) {
        let f = |v: f64, n: usize| {
            // NaN floors to 0, like a negative coordinate.
            let c = crate::geom::floor_i64(v / self.cell);
            if c < 0 {
                0
            } else {
                (c as usize).min(n - 1)
            }
        };
        (f(p.x - self.lo.x, self.nx), f(p.y - self.lo.y, self.ny))
    }

    /// Files node `k` at `p`.
    pub fn insert(&mut self, k: usize, p: &Point) {
        let (cx, cy) = self.coords(p);
        self.cells[cy * self.nx + cx].push((k as u32, *p));
        let o = &mut self.occupied;
        *o = (o.0.min(cx), o.1.min(cy), o.2.max(cx), o.3.max(cy));
    }

    /// The nearest of `nodes` (all filed here) to `q`, lowest index among ties, searched
    /// ring by ring around `q`'s bucket, each ring clipped to the occupied box (rings
    /// before the box are skipped: they are empty). After ring `r`, every unvisited bucket
    /// is at least `r · cell` from `q` (a clamped `q` only moves further from them), so
    /// the search ends once the best distance is strictly below that. It falls back to the
    /// scan when the rings would visit more buckets than there are nodes.
    pub fn nearest(&self, nodes: &[Point], q: &Point) -> (usize, f64) {
        let (x0, y0, x1, y1) = self.occupied;
        if x0 > x1 {
            return linear(nodes, q);
        }
        let (cx, cy) = self.coords(q);
        // Chebyshev distance from q's bucket to the occupied box.
        let gap = |c: usize, a: usize, b: usize| a.saturating_sub(c).max(c.saturating_sub(b));
        let first = gap(cx, x0, x1).max(gap(cy, y0, y1));
        let mut best = (usize::MAX, f64::INFINITY);
        let mut visited = 0usize;
        let max_r = self.nx.max(self.ny);
        for r in first..=max_r {
            if best.0 != usize::MAX {
                let reach = r.saturating_sub(1) as f64 * self.cell;
                if best.1 < reach * reach {
                    break;
                }
            }
            visited += self.ring(cx, cy, r, |k, p| {
                let d = d2(p, q);
                if d < best.1 || (d == best.1 && k < best.0) {
                    best = (k, d);
                }
            });
            if visited > nodes.len() {
                return linear(nodes, q);
            }
        }
        if best.0 == usize::MAX {
            return linear(nodes, q);
        }
        best
    }

    /// Calls `f` for each node in the buckets at Chebyshev distance exactly `r` from
    /// (`cx`, `cy`) inside the occupied box; returns how many buckets it looked in.
    fn ring(&self, cx: usize, cy: usize, r: usize, mut f: impl FnMut(usize, &Point)) -> usize {
        let (bx0, by0, bx1, by1) = self.occupied;
        let (cx, cy, r) = (cx as isize, cy as isize, r as isize);
        let (bx0, by0, bx1, by1) = (bx0 as isize, by0 as isize, bx1 as isize, by1 as isize);
        let mut seen = 0;
        let mut visit = |x: isize, y: isize| {
            seen += 1;
            for (k, p) in &self.cells[y as usize * self.nx + x as usize] {
                f(*k as usize, p);
            }
        };
        let row = |y: isize, visit: &mut dyn FnMut(isize, isize)| {
            if (by0..=by1).contains(&y) {
                for x in (cx - r).max(bx0)..=(cx + r).min(bx1) {
                    visit(x, y);
                }
            }
        };
        if r == 0 {
            row(cy, &mut visit);
            return seen;
        }
        row(cy - r, &mut visit);
        row(cy + r, &mut visit);
        for x in [cx - r, cx + r] {
            if (bx0..=bx1).contains(&x) {
                for y in (cy - r + 1).max(by0)..=(cy + r - 1).min(by1) {
                    visit(x, y);
                }
            }
        }
        seen
    }
}

/// A tree's nodes with the index that answers nearest-node queries.
#[derive(Clone, Debug)]
pub struct Index {
    buckets: Option<Buckets>,
    lo: Point,
    hi: Point,
    min_cell: f64,
}

impl Index {
    /// An index over the planning bounds `lo..hi` for a tree grown with steps of `step`.
    pub fn new(lo: Point, hi: Point, step: f64) -> Self {
        Index {
            buckets: None,
            lo,
            hi,
            min_cell: step,
        }
    }

    /// Records that `nodes` gained its last node; builds the grid when the tree
    /// outgrows the scan.
    pub fn added(&mut self, nodes: &[Point]) {
        match &mut self.buckets {
            Some(b) => {
                let k = nodes.len() - 1;
                b.insert(k, &nodes[k]);
            }
            None if nodes.len() > LINEAR_MAX => {
                let mut b = Buckets::new(self.lo, self.hi, self.min_cell);
                for (k, p) in nodes.iter().enumerate() {
                    b.insert(k, p);
                }
                self.buckets = Some(b);
            }
            None => {}
        }
    }

    /// The nearest of `nodes` to `q` (lowest index among ties), squared distance.
    pub fn nearest(&self, nodes: &[Point], q: &Point) -> (usize, f64) {
        match &self.buckets {
            Some(b) => b.nearest(nodes, q),
            None => linear(nodes, q),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The grid answers exactly as the brute-force scan, ties and points outside the
    /// bounds included.
    #[test]
    fn grid_matches_the_scan() {
        let mut rng = Rng::new(7, 0);
        for trial in 0..40 {
            let (lo, hi) = (Point::new(-1.0, 2.0), Point::new(9.0, 5.0));
            let cell = [0.05, 0.4, 3.0][trial % 3];
            let mut index = Index::new(lo, hi, cell);
            let mut nodes = Vec::new();
            for k in 0..600 {
                // Every fifth node repeats an earlier one: exact ties.
                let p = if k % 5 == 4 {
                    nodes[rng.below(nodes.len() as u64) as usize]
                } else {
                    Point::new(rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y))
                };
                nodes.push(p);
                index.added(&nodes);
                let q = if k % 7 == 0 {
                    Point::new(rng.uniform(-5.0, 14.0), rng.uniform(-3.0, 9.0))
                } else if k % 11 == 0 {
                    nodes[rng.below(nodes.len() as u64) as usize]
                } else {
                    Point::new(rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y))
                };
                assert_eq!(
                    index.nearest(&nodes, &q),
                    linear(&nodes, &q),
                    "trial {trial} node {k}"
                );
            }
            assert!(index.buckets.is_some());
        }
    }

    /// Grid cells never exceed the cap, whatever the bounds.
    #[test]
    fn grid_size_is_bounded() {
        let b = Buckets::new(Point::new(0.0, 0.0), Point::new(7000.0, 3.0), 0.001);
        assert!(b.nx * b.ny <= MAX_BUCKETS, "{} × {}", b.nx, b.ny);
        let b = Buckets::new(Point::new(0.0, 0.0), Point::new(700.0, 700.0), 0.005);
        assert!(b.nx * b.ny <= MAX_BUCKETS, "{} × {}", b.nx, b.ny);
    }
    /// A tree in one corner of a large map, queried from everywhere: the rings clipped
    /// to the occupied box answer as the scan does.
    #[test]
    fn clustered_tree_matches_the_scan() {
        let mut rng = Rng::new(11, 0);
        let (lo, hi) = (Point::new(0.0, 0.0), Point::new(50.0, 30.0));
        let mut index = Index::new(lo, hi, 0.4);
        let mut nodes = Vec::new();
        for k in 0..3000 {
            nodes.push(Point::new(rng.uniform(2.0, 6.0), rng.uniform(1.0, 4.0)));
            index.added(&nodes);
            let q = Point::new(rng.uniform(-5.0, 55.0), rng.uniform(-5.0, 35.0));
            assert_eq!(index.nearest(&nodes, &q), linear(&nodes, &q), "node {k}");
        }
    }
}
