//! The SE(2) search's heuristic: an obstacle-aware lower bound of the distance to go.

use super::*;

/// The heuristic: shortest 8-connected distance to the goal over the cells where the
/// footprint's inscribed disc might keep the requirement (hybrid A*'s "obstacle-aware,
/// non-holonomic-free" heuristic). Optimistic by construction, so it only guides.
pub(super) struct Heuristic {
    lo: Point,
    cell: f64,
    w: usize,
    h: usize,
    dist: Vec<f64>,
}

impl Heuristic {
    pub(super) fn new(
        c: &FootprintChecker,
        required: f64,
        goal: Point,
        bounds: (Point, Point),
        cell: f64,
    ) -> Self {
        let (lo, hi) = bounds;
        let w = ((hi.x - lo.x) / cell).ceil().max(1.0) as usize;
        let h = ((hi.y - lo.y) / cell).ceil().max(1.0) as usize;
        let res = c.field().resolution();
        let need = c.robot().footprint.inscribed_radius() + required;
        let slack = 2.0 * res * std::f64::consts::SQRT_2 + cell * std::f64::consts::FRAC_1_SQRT_2;
        let free: Vec<bool> = (0..w * h)
            .map(|k| {
                let p = Point::new(
                    lo.x + ((k % w) as f64 + 0.5) * cell,
                    lo.y + ((k / w) as f64 + 0.5) * cell,
                );
                c.field().lower_bound(&p) + slack >= need
            })
            .collect();
        let mut dist = vec![f64::INFINITY; w * h];
        let mut heap = BinaryHeap::new();
        let gi = (((goal.x - lo.x) / cell) as usize).min(w - 1);
        let gj = (((goal.y - lo.y) / cell) as usize).min(h - 1);
        dist[gj * w + gi] = 0.0;
        heap.push(Reverse(((0.0f64).to_bits(), gj * w + gi)));
        while let Some(Reverse((db, k))) = heap.pop() {
            let d = f64::from_bits(db);
            if d > dist[k] {
                continue;
            }
            let (i, j) = ((k % w) as i64, (k / w) as i64);
            for (di, dj, len) in [
                (1, 0, 1.0),
                (-1, 0, 1.0),
                (0, 1, 1.0),
                (0, -1, 1.0),
                (1, 1, std::f64::consts::SQRT_2),
                (1, -1, std::f64::consts::SQRT_2),
                (-1, 1, std::f64::consts::SQRT_2),
                (-1, -1, std::f64::consts::SQRT_2),
            ] {
                let (ni, nj) = (i + di, j + dj);
                if ni < 0 || nj < 0 || ni >= w as i64 || nj >= h as i64 {
                    continue;
                }
                let n = nj as usize * w + ni as usize;
                let nd = d + len * cell;
                if free[n] && nd < dist[n] {
                    dist[n] = nd;
                    heap.push(Reverse((nd.to_bits(), n)));
                }
            }
        }
        Heuristic {
            lo,
            cell,
            w,
            h,
            dist,
        }
    }

    /// Distance-to-goal estimate at `q`: the grid distance, or (off the searched cells)
    /// the straight-line distance to `goal`, whichever is larger.
    pub(super) fn at(&self, q: &[f64; 3], goal: Point) -> f64 {
        let e = (q[0] - goal.x).hypot(q[1] - goal.y);
        // (NaN floors to cell 0, as `NaN as usize` did.)
        let i = crate::geom::floor_i64((q[0] - self.lo.x) / self.cell);
        let j = crate::geom::floor_i64((q[1] - self.lo.y) / self.cell);
        if i < 0 || j < 0 || i >= self.w as i64 || j >= self.h as i64 {
            return e;
        }
        let d = self.dist[j as usize * self.w + i as usize];
        // A cell the grid search never reached: still reachable by the exact search, so
        // keep it finite but unattractive.
        if d.is_finite() {
            d.max(e - self.cell)
        } else {
            10.0 * e + 100.0
        }
    }
}
