//! The obstacle rectangles of a map and a bucket grid over them, so an exact footprint
//! clearance (the placed footprint's f64 distances, `footprint::Placed`) touches only
//! nearby ones.

use crate::footprint::{Placed, Quad};
use crate::geom::{Point, Vector};
use crate::map::{Grid, Rect};
use crate::params::ParamError;

/// Thickness of the walls added outside the map edge, metres.
pub const EDGE_WALL: f64 = 1.0;

/// The obstacle rectangles of a grid: merged blocked cells (row runs) plus walls outside
/// each edge, so that leaving the map is a collision like any other.
pub fn obstacle_rects(grid: &Grid) -> Vec<Rect> {
    let mut rects = grid.rectangles();
    let (lo, hi) = (grid.origin(), grid.max_corner());
    let t = EDGE_WALL;
    rects.push(Rect {
        min: Point::new(lo.x - t, lo.y - t),
        max: Point::new(hi.x + t, lo.y),
    });
    rects.push(Rect {
        min: Point::new(lo.x - t, hi.y),
        max: Point::new(hi.x + t, hi.y + t),
    });
    rects.push(Rect {
        min: Point::new(lo.x - t, lo.y),
        max: Point::new(lo.x, hi.y),
    });
    rects.push(Rect {
        min: Point::new(hi.x, lo.y),
        max: Point::new(hi.x + t, hi.y),
    });
    rects
}

/// Signed distance between a convex quadrilateral (counter-clockwise corners, a
/// parallelogram such as a placed rectangle) and a rectangle: the separation when apart,
/// minus the penetration depth when overlapping (the smallest separating-axis overlap).
pub fn rect_distance(poly: &[Point; 4], r: &Rect) -> f64 {
    Placed::Quad(Quad::new(*poly)).distance(r)
}

/// Obstacle rectangles bucketed on a uniform grid for nearest-obstacle queries.
#[derive(Clone, Debug)]
pub struct ObstacleIndex {
    rects: Vec<Rect>,
    origin: Point,
    bucket: f64,
    nx: usize,
    ny: usize,
    buckets: Vec<Vec<u32>>,
}

/// Bucket size of [`ObstacleIndex::build`], metres.
pub const DEFAULT_BUCKET: f64 = 0.5;

/// Most buckets an index holds (4 × 10⁶, tens of MB of empty lists at most).
pub const MAX_BUCKETS: usize = 4_000_000;

impl ObstacleIndex {
    /// The index with the default bucket of [`DEFAULT_BUCKET`] metres.
    pub fn build(rects: Vec<Rect>) -> Self {
        Self::with_bucket(rects, DEFAULT_BUCKET)
    }

    /// Buckets of `bucket` metres over the rectangles' extent (widened where the extent
    /// would need more than [`MAX_BUCKETS`]: the answers are the same, only the work per
    /// query changes). Refuses a bucket that is not positive and finite.
    pub fn new(rects: Vec<Rect>, bucket: f64) -> Result<Self, ParamError> {
        if !(bucket.is_finite() && bucket > 0.0) {
            return Err(ParamError::new(
                "bucket",
                bucket,
                "must be a positive finite size in metres",
            ));
        }
        Ok(Self::with_bucket(rects, bucket))
    }

    fn with_bucket(rects: Vec<Rect>, bucket: f64) -> Self {
        let (mut lo, mut hi) = (
            Point::new(f64::MAX, f64::MAX),
            Point::new(f64::MIN, f64::MIN),
        );
        for r in &rects {
            lo = Point::new(lo.x.min(r.min.x), lo.y.min(r.min.y));
            hi = Point::new(hi.x.max(r.max.x), hi.y.max(r.max.y));
        }
        if rects.is_empty() {
            (lo, hi) = (Point::origin(), Point::new(1.0, 1.0));
        }
        let area = (hi.x - lo.x) * (hi.y - lo.y);
        let bucket = bucket.max((area / MAX_BUCKETS as f64).sqrt());
        let nx = (((hi.x - lo.x) / bucket).ceil() as usize).max(1);
        let ny = (((hi.y - lo.y) / bucket).ceil() as usize).max(1);
        let mut index = ObstacleIndex {
            rects,
            origin: lo,
            bucket,
            nx,
            ny,
            buckets: vec![Vec::new(); nx * ny],
        };
        for (k, r) in index.rects.iter().enumerate() {
            let (i0, j0, i1, j1) = index.range(r.min, r.max);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    index.buckets[j * nx + i].push(k as u32);
                }
            }
        }
        index
    }

    /// The rectangles.
    pub fn rects(&self) -> &[Rect] {
        &self.rects
    }

    fn range(&self, lo: Point, hi: Point) -> (usize, usize, usize, usize) {
        let clamp = |v: f64, n: usize| (crate::geom::floor_i64(v).max(0) as usize).min(n - 1);
        let f = |p: Point| {
            (
                (p.x - self.origin.x) / self.bucket,
                (p.y - self.origin.y) / self.bucket,
            )
        };
        let (u0, v0) = f(lo);
        let (u1, v1) = f(hi);
        (
            clamp(u0, self.nx),
            clamp(v0, self.ny),
            clamp(u1, self.nx),
            clamp(v1, self.ny),
        )
    }

    /// `min(clearance, cap)`: exact below `cap`, `cap` otherwise. For checks that only ask
    /// whether the footprint comes within `cap` (and how near): one box of `cap` around
    /// the footprint is searched, and no rectangle whose box is `cap` away is measured.
    pub fn clearance_capped(&self, quad: &Placed, cap: f64) -> f64 {
        let (lo, hi) = quad.bounds();
        let m = Vector::repeat(cap.max(0.0));
        let mut best = cap;
        self.scan(quad, self.range(lo - m, hi + m), |_, _, _| false, &mut best);
        best
    }

    /// The nearest obstacle point to `p` within `cap` and its distance (0 inside an
    /// obstacle), or `None` when nothing lies within `cap`: the direction a point must
    /// move to gain clearance fastest.
    pub fn nearest_point(&self, p: &Point, cap: f64) -> Option<(f64, Point)> {
        let m = Vector::repeat(cap.max(0.0));
        let (i0, j0, i1, j1) = self.range(p - m, p + m);
        let mut best: Option<(f64, Point)> = None;
        for j in j0..=j1 {
            for i in i0..=i1 {
                for &k in &self.buckets[j * self.nx + i] {
                    let r = &self.rects[k as usize];
                    let q = Point::new(p.x.clamp(r.min.x, r.max.x), p.y.clamp(r.min.y, r.max.y));
                    let d = (p - q).norm();
                    if d <= cap && best.is_none_or(|(b, _)| d < b) {
                        best = Some((d, q));
                    }
                }
            }
        }
        best
    }

    /// Lowers `best` to the distance of every rectangle listed in the buckets of `area`
    /// (except those `skip` names by bucket and index) that could come nearer. The box gap
    /// never exceeds the true distance, so a separated rectangle whose gap reaches `best`
    /// cannot improve on it (overlapping boxes may hide a deeper penetration); the margin
    /// keeps rounding of the square on the safe side. A rectangle listed in several
    /// buckets may be measured twice, cheaper than a visited set per query.
    fn scan(
        &self,
        quad: &Placed,
        (i0, j0, i1, j1): (usize, usize, usize, usize),
        skip: impl Fn(usize, usize, u32) -> bool,
        best: &mut f64,
    ) {
        let bound2 = |best: f64| {
            if best <= 0.0 {
                0.0
            } else {
                best * best * (1.0 + 1e-12)
            }
        };
        let mut bound = bound2(*best);
        for j in j0..=j1 {
            for i in i0..=i1 {
                for &k in &self.buckets[j * self.nx + i] {
                    if skip(i, j, k) {
                        continue;
                    }
                    let rect = &self.rects[k as usize];
                    let gap2 = quad.box_gap2(rect);
                    if gap2 > 0.0 && gap2 >= bound {
                        continue;
                    }
                    let d = quad.distance_below(rect, *best);
                    if d < *best {
                        *best = d;
                        bound = bound2(d);
                    }
                }
            }
        }
    }

    /// Exact signed distance from the footprint to the nearest rectangle: buckets are
    /// searched in boxes that double until the nearest one found lies within the box.
    pub fn clearance(&self, quad: &Placed) -> f64 {
        if self.rects.is_empty() {
            return f64::INFINITY;
        }
        let (lo, hi) = quad.bounds();
        let span = (self.nx.max(self.ny) as f64) * self.bucket;
        let mut r = self.bucket;
        let (i0, j0, i1, j1) = self.range(lo - Vector::repeat(r), hi + Vector::repeat(r));
        // Measure the rectangle with the nearest box first: the rest are then mostly
        // rejected by their box gap alone.
        let seed = (j0..=j1)
            .flat_map(|j| (i0..=i1).map(move |i| (i, j)))
            .flat_map(|(i, j)| self.buckets[j * self.nx + i].iter())
            .map(|&k| (quad.box_gap2(&self.rects[k as usize]), k))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, k)| k);
        let mut best = seed.map_or(f64::INFINITY, |k| quad.distance(&self.rects[k as usize]));
        // Buckets already scanned by a smaller box: each growth scans only the new ring.
        let mut done: Option<(usize, usize, usize, usize)> = None;
        loop {
            let area = self.range(lo - Vector::repeat(r), hi + Vector::repeat(r));
            let skip = |i: usize, j: usize, k: u32| {
                Some(k) == seed
                    || done.is_some_and(|(a0, b0, a1, b1)| i >= a0 && i <= a1 && j >= b0 && j <= b1)
            };
            self.scan(quad, area, skip, &mut best);
            if best <= r || r > 2.0 * span {
                return best;
            }
            done = Some(area);
            r *= 2.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capped_clearance_is_the_exact_one_below_the_cap() {
        // A field of unit squares; footprints at pseudo-random poses and caps.
        let rects: Vec<Rect> = (0..6)
            .flat_map(|i| (0..6).map(move |j| (i, j)))
            .map(|(i, j)| Rect {
                min: Point::new(i as f64 * 1.7, j as f64 * 1.3),
                max: Point::new(i as f64 * 1.7 + 1.0, j as f64 * 1.3 + 0.4),
            })
            .collect();
        let index = ObstacleIndex::build(rects);
        let mut rng = crate::rng::Rng::new(7, 0);
        let mut next = || rng.next_f64();
        for _ in 0..2000 {
            let (cx, cy, th) = (next() * 10.0, next() * 8.0, next() * 6.3);
            let poly = crate::footprint::Footprint::default().place(cx, cy, th);
            let exact = index.clearance(&poly);
            for cap in [-0.05, 0.0, 0.02, 0.07, 0.3, 1.0] {
                assert_eq!(
                    index.clearance_capped(&poly, cap),
                    exact.min(cap),
                    "cap {cap}"
                );
            }
        }
    }
}
