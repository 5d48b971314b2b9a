//! Exact signed distance between the robot's rectangular footprint and axis-aligned
//! obstacle rectangles, in f64, with a bucket grid so a query touches only nearby ones.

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

/// Signed distance between a convex quadrilateral (counter-clockwise corners) and a
/// rectangle: the separation when apart, minus the penetration depth when overlapping
/// (the smallest separating-axis overlap, exact for convex polygons).
pub fn rect_distance(poly: &[Point; 4], r: &Rect) -> f64 {
    Quad::new(poly).distance(r)
}

/// A footprint prepared once per query: what does not depend on the obstacle (its box,
/// its own separating axes and projections, its edges) is not recomputed per rectangle.
struct Quad<'a> {
    pts: &'a [Point; 4],
    lo: Point,
    hi: Point,
    /// The quadrilateral's two edge normals and its extent along each.
    axes: [(Vector, f64, f64); 2],
    /// Edge vectors and squared lengths, for the vertex–edge distances.
    edges: [(Vector, f64); 4],
}

impl<'a> Quad<'a> {
    fn new(pts: &'a [Point; 4]) -> Self {
        let (mut lo, mut hi) = (pts[0], pts[0]);
        for p in pts {
            lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        let axis = |n: Vector| {
            let (a, b) = project(pts, &n);
            (n, a, b)
        };
        let edge = |k: usize| {
            let e = pts[(k + 1) % 4] - pts[k];
            (e, e.norm_squared())
        };
        Quad {
            pts,
            lo,
            hi,
            axes: [
                axis((pts[1] - pts[0]).normalize()),
                axis((pts[2] - pts[1]).normalize()),
            ],
            edges: [edge(0), edge(1), edge(2), edge(3)],
        }
    }

    /// Squared gap between the quadrilateral's bounding box and the rectangle (0 when the
    /// boxes overlap): a lower bound of the squared distance.
    fn box_gap2(&self, r: &Rect) -> f64 {
        let gx = (r.min.x - self.hi.x).max(self.lo.x - r.max.x).max(0.0);
        let gy = (r.min.y - self.hi.y).max(self.lo.y - r.max.y).max(0.0);
        gx * gx + gy * gy
    }

    fn distance(&self, r: &Rect) -> f64 {
        self.distance_exact(r)
    }

    /// The exact signed distance when it may be below `best`; otherwise some value that
    /// is at least `best` (the caller keeps its `best`). A pair is first bounded by its
    /// widest separating-axis gap (a projection never exceeds the distance), the
    /// rectangle's extent along the quadrilateral's normals taken from its centre and
    /// half sizes (two products instead of four corners); only a pair that bound cannot
    /// dismiss is measured exactly, with the same arithmetic as ever. The dismissal keeps a
    /// margin far above rounding, so it never drops a pair the exact arithmetic would have
    /// kept.
    fn distance_below(&self, r: &Rect, best: f64) -> f64 {
        if best.is_finite() {
            let gap = self.gap_bound(r);
            if gap >= best + DISMISS_MARGIN {
                return gap;
            }
        }
        self.distance_exact(r)
    }

    /// The widest gap between the two along the x and y axes and the quadrilateral's own
    /// normals: a lower bound of their distance (negative when every axis overlaps),
    /// rounded like any few products.
    fn gap_bound(&self, r: &Rect) -> f64 {
        let (cx, cy) = (0.5 * (r.min.x + r.max.x), 0.5 * (r.min.y + r.max.y));
        let (hx, hy) = (0.5 * (r.max.x - r.min.x), 0.5 * (r.max.y - r.min.y));
        let mut gap = (r.min.x - self.hi.x)
            .max(self.lo.x - r.max.x)
            .max(r.min.y - self.hi.y)
            .max(self.lo.y - r.max.y);
        for (n, a0, a1) in &self.axes {
            let (c, e) = (n.x * cx + n.y * cy, n.x.abs() * hx + n.y.abs() * hy);
            gap = gap.max(c - e - a1).max(a0 - c - e);
        }
        gap
    }

    fn distance_exact(&self, r: &Rect) -> f64 {
        let rect = [
            r.min,
            Point::new(r.max.x, r.min.y),
            r.max,
            Point::new(r.min.x, r.max.y),
        ];
        // Separating axes: x and y (the boxes), then the quadrilateral's own normals (the
        // rectangle projected onto them only when the boxes overlap).
        let boxes = [
            (self.lo.x, self.hi.x, r.min.x, r.max.x),
            (self.lo.y, self.hi.y, r.min.y, r.max.y),
        ];
        let own = self.axes.iter().map(|(n, a0, a1)| {
            let (b0, b1) = project(&rect, n);
            (*a0, *a1, b0, b1)
        });
        let mut depth = f64::INFINITY;
        let mut apart = false;
        for (a0, a1, b0, b1) in boxes.into_iter().chain(own) {
            let overlap = (a1 - b0).min(b1 - a0);
            if overlap <= 0.0 {
                apart = true;
                break;
            }
            depth = depth.min(overlap);
        }
        if !apart {
            return -depth;
        }
        // Apart: the nearest pair is a vertex of one against an edge of the other. A
        // vertex against the rectangle's four edges is its distance to the box; the
        // rectangle's corners go against the quadrilateral's edges. The square root is
        // taken once, of the smallest square.
        let mut d2 = f64::INFINITY;
        for p in self.pts {
            let dx = (r.min.x - p.x).max(p.x - r.max.x).max(0.0);
            let dy = (r.min.y - p.y).max(p.y - r.max.y).max(0.0);
            d2 = d2.min(dx * dx + dy * dy);
        }
        for p in &rect {
            // A corner outside the quadrilateral's box by more than the nearest square so
            // far cannot bring any edge nearer (its edges lie inside that box).
            let dx = (self.lo.x - p.x).max(p.x - self.hi.x).max(0.0);
            let dy = (self.lo.y - p.y).max(p.y - self.hi.y).max(0.0);
            if dx * dx + dy * dy > d2 * (1.0 + 1e-9) {
                continue;
            }
            for k in 0..4 {
                let (e, len2) = self.edges[k];
                d2 = d2.min(segment_distance2(p, &self.pts[k], &e, len2));
            }
        }
        d2.sqrt()
    }
}

/// How far a separating-axis gap must pass the best distance so far before a pair is
/// dismissed unmeasured, metres: many orders above the rounding of map-sized coordinates
/// (about 1e-13 m), far below any distance a check asks about.
const DISMISS_MARGIN: f64 = 1e-9;

/// The extent of `s` along `n`.
fn project(s: &[Point; 4], n: &Vector) -> (f64, f64) {
    s.iter()
        .map(|p| n.dot(&p.coords))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// Squared distance of `p` to the segment from `a` along `ab` (`len2` = |ab|²): the
/// same arithmetic as [`crate::geom::segment_distance`], without its square root.
fn segment_distance2(p: &Point, a: &Point, ab: &Vector, len2: f64) -> f64 {
    let s = if len2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    };
    (p - (a + ab * s)).norm_squared()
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
    pub fn clearance_capped(&self, poly: &[Point; 4], cap: f64) -> f64 {
        let quad = Quad::new(poly);
        let m = Vector::repeat(cap.max(0.0));
        let mut best = cap;
        self.scan(
            &quad,
            self.range(quad.lo - m, quad.hi + m),
            |_, _, _| false,
            &mut best,
        );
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
        quad: &Quad,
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
    pub fn clearance(&self, poly: &[Point; 4]) -> f64 {
        if self.rects.is_empty() {
            return f64::INFINITY;
        }
        let quad = Quad::new(poly);
        let span = (self.nx.max(self.ny) as f64) * self.bucket;
        let mut r = self.bucket;
        let (i0, j0, i1, j1) = self.range(quad.lo - Vector::repeat(r), quad.hi + Vector::repeat(r));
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
            let area = self.range(quad.lo - Vector::repeat(r), quad.hi + Vector::repeat(r));
            let skip = |i: usize, j: usize, k: u32| {
                Some(k) == seed
                    || done.is_some_and(|(a0, b0, a1, b1)| i >= a0 && i <= a1 && j >= b0 && j <= b1)
            };
            self.scan(&quad, area, skip, &mut best);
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

    fn unit() -> Rect {
        Rect {
            min: Point::new(0.0, 0.0),
            max: Point::new(1.0, 1.0),
        }
    }

    fn square(cx: f64, cy: f64, h: f64) -> [Point; 4] {
        [
            Point::new(cx + h, cy + h),
            Point::new(cx - h, cy + h),
            Point::new(cx - h, cy - h),
            Point::new(cx + h, cy - h),
        ]
    }

    #[test]
    fn apart_overlapping_and_diagonal() {
        assert!((rect_distance(&square(2.0, 0.5, 0.5), &unit()) - 0.5).abs() < 1e-12);
        assert!((rect_distance(&square(1.2, 0.5, 0.5), &unit()) + 0.3).abs() < 1e-12);
        // Corner to corner: Euclidean, not the per-axis gap.
        let d = rect_distance(&square(2.5, 2.5, 0.5), &unit());
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
    }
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
            let poly = crate::robot::Robot::default().corners(cx, cy, th);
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

    #[test]
    fn a_dismissed_pair_is_never_nearer_than_the_best() {
        // Rotated 0.5 × 0.3 footprints against rectangles of every shape, and bests either
        // side of the true distance: the answer is the exact one, or one that is no better
        // than the best while the exact one is not better either.
        let mut rng = crate::rng::Rng::new(3, 0);
        let mut next = || rng.next_f64();
        let (mut dismissed, mut measured) = (0, 0);
        for _ in 0..20_000 {
            let (cx, cy, th) = (next() * 4.0, next() * 4.0, next() * 6.3);
            let poly = crate::robot::Robot::default().corners(cx, cy, th);
            let min = Point::new(next() * 4.0, next() * 4.0);
            let r = Rect {
                min,
                max: Point::new(min.x + next() * 2.0, min.y + next() * 0.3),
            };
            let quad = Quad::new(&poly);
            let exact = quad.distance(&r);
            for best in [exact - 0.1, exact - 1e-6, exact, exact + 1e-6, exact + 0.3] {
                let got = quad.distance_below(&r, best);
                if got == exact {
                    measured += 1;
                } else {
                    assert!(
                        got >= best && exact >= best,
                        "{got} vs {exact}, best {best}"
                    );
                    dismissed += 1;
                }
            }
        }
        assert!(
            dismissed > 10_000 && measured > 10_000,
            "{dismissed} {measured}"
        );
    }
}
