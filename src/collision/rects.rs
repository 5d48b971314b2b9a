//! Exact signed distance between the robot's rectangular footprint and axis-aligned
//! obstacle rectangles, in f64, with a bucket grid so a query touches only nearby ones.

use crate::geom::{segment_distance, Point, Vector};
use crate::map::{Grid, Rect};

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
    let rect = [
        r.min,
        Point::new(r.max.x, r.min.y),
        r.max,
        Point::new(r.min.x, r.max.y),
    ];
    let project = |s: &[Point; 4], n: &Vector| {
        s.iter()
            .map(|p| n.dot(&p.coords))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            })
    };
    let mut depth = f64::INFINITY;
    let axes = [
        Vector::x(),
        Vector::y(),
        (poly[1] - poly[0]).normalize(),
        (poly[2] - poly[1]).normalize(),
    ];
    for n in &axes {
        let (a0, a1) = project(poly, n);
        let (b0, b1) = project(&rect, n);
        let overlap = (a1 - b0).min(b1 - a0);
        if overlap <= 0.0 {
            depth = f64::NEG_INFINITY;
            break;
        }
        depth = depth.min(overlap);
    }
    if depth > 0.0 {
        return -depth;
    }
    let mut d = f64::INFINITY;
    for k in 0..4 {
        for p in poly {
            d = d.min(segment_distance(p, &rect[k], &rect[(k + 1) % 4]).0);
        }
        for p in &rect {
            d = d.min(segment_distance(p, &poly[k], &poly[(k + 1) % 4]).0);
        }
    }
    d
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

impl ObstacleIndex {
    /// Buckets of `bucket` metres over the rectangles' extent.
    pub fn new(rects: Vec<Rect>, bucket: f64) -> Self {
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
        let clamp = |v: f64, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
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

    /// Exact signed distance from the footprint to the nearest rectangle: buckets are
    /// searched in boxes that double until the nearest one found lies within the box.
    pub fn clearance(&self, poly: &[Point; 4]) -> f64 {
        if self.rects.is_empty() {
            return f64::INFINITY;
        }
        let (mut lo, mut hi) = (poly[0], poly[0]);
        for p in poly {
            lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        let span = (self.nx.max(self.ny) as f64) * self.bucket;
        let mut r = self.bucket;
        let mut best = f64::INFINITY;
        // Buckets already scanned by a smaller box: each growth scans only the new ring.
        let mut done: Option<(usize, usize, usize, usize)> = None;
        loop {
            let (i0, j0, i1, j1) = self.range(lo - Vector::repeat(r), hi + Vector::repeat(r));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    if done.is_some_and(|(a0, b0, a1, b1)| i >= a0 && i <= a1 && j >= b0 && j <= b1)
                    {
                        continue;
                    }
                    for &k in &self.buckets[j * self.nx + i] {
                        let rect = &self.rects[k as usize];
                        // The bounding boxes' gap never exceeds the true distance: a
                        // separated rectangle that far away cannot improve on `best`
                        // (overlapping boxes may hide a deeper penetration).
                        let gx = (rect.min.x - hi.x).max(lo.x - rect.max.x).max(0.0);
                        let gy = (rect.min.y - hi.y).max(lo.y - rect.max.y).max(0.0);
                        let gap = gx.hypot(gy);
                        if gap > 0.0 && gap >= best {
                            continue;
                        }
                        // A rectangle listed in several buckets may be measured twice;
                        // cheaper than a visited set per query.
                        best = best.min(rect_distance(poly, rect));
                    }
                }
            }
            if best <= r || r > 2.0 * span {
                return best;
            }
            done = Some((i0, j0, i1, j1));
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
}
