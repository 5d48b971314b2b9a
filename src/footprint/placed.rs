//! A footprint placed at one pose and its exact f64 distance to an obstacle box: the
//! rectangle and convex polygons by separating axes and vertex–edge distances, the disc
//! by its centre, a non-convex footprint over its convex parts.

use crate::geom::{Point, Vector};
use crate::map::Rect;

use super::bounds;
/// A footprint placed at one pose, with what does not depend on the obstacle (its box,
/// its separating axes and projections, its edges) computed once for many boxes.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum Placed {
    /// A convex quadrilateral (the rectangle).
    Quad(Quad),
    /// A convex polygon.
    Convex(Convex),
    /// A disc.
    Circle(Disc),
    /// Convex parts of a non-convex footprint.
    Parts(Parts),
}

impl Placed {
    /// The axis-aligned box (lower and upper corners) in the map frame.
    pub fn bounds(&self) -> (Point, Point) {
        match self {
            Placed::Quad(q) => (q.lo, q.hi),
            Placed::Convex(c) => (c.lo, c.hi),
            Placed::Circle(d) => {
                let r = Vector::repeat(d.radius);
                (d.centre - r, d.centre + r)
            }
            Placed::Parts(p) => (p.lo, p.hi),
        }
    }

    /// Signed distance to the box `r`: the separation when apart, minus the penetration
    /// depth (the smallest separating-axis overlap) when overlapping.
    pub fn distance(&self, r: &Rect) -> f64 {
        match self {
            Placed::Quad(q) => q.distance_exact(r),
            Placed::Convex(c) => c.distance(r),
            Placed::Circle(d) => d.distance(r),
            Placed::Parts(p) => p.distance_below(r, f64::INFINITY),
        }
    }

    /// Squared gap between the footprint's box and `r` (0 when the boxes overlap): a
    /// lower bound of the squared distance.
    pub(crate) fn box_gap2(&self, r: &Rect) -> f64 {
        let (lo, hi) = self.bounds();
        let gx = (r.min.x - hi.x).max(lo.x - r.max.x).max(0.0);
        let gy = (r.min.y - hi.y).max(lo.y - r.max.y).max(0.0);
        gx * gx + gy * gy
    }

    /// The exact signed distance to `r` when it may be below `best`; otherwise some value
    /// that is at least `best` (the caller keeps its `best`).
    pub(crate) fn distance_below(&self, r: &Rect, best: f64) -> f64 {
        match self {
            Placed::Quad(q) => q.distance_below(r, best),
            Placed::Convex(c) => c.distance_below(r, best),
            Placed::Circle(d) => d.distance(r),
            Placed::Parts(p) => p.distance_below(r, best),
        }
    }
}

/// The convex parts of a non-convex footprint placed in the map frame.
#[derive(Clone, Debug)]
pub struct Parts {
    parts: Vec<Convex>,
    lo: Point,
    hi: Point,
}

impl Parts {
    pub(super) fn new(parts: Vec<Convex>) -> Self {
        let (mut lo, mut hi) = (parts[0].lo, parts[0].hi);
        for p in &parts {
            lo = Point::new(lo.x.min(p.lo.x), lo.y.min(p.lo.y));
            hi = Point::new(hi.x.max(p.hi.x), hi.y.max(p.hi.y));
        }
        Parts { parts, lo, hi }
    }

    /// The least signed distance over the parts (see [`Compound`]) when it may be below
    /// `best`; a part whose box, or whose separating-axis bound, is already `best` (or the
    /// nearest part so far) away is not measured, as its distance can only be larger.
    /// Otherwise some value that is at least `best`.
    fn distance_below(&self, r: &Rect, best: f64) -> f64 {
        let mut d = f64::INFINITY;
        for p in &self.parts {
            let gx = (r.min.x - p.hi.x).max(p.lo.x - r.max.x).max(0.0);
            let gy = (r.min.y - p.hi.y).max(p.lo.y - r.max.y).max(0.0);
            let gap = gx.hypot(gy);
            // A part whose box touches may still overlap deeper than any so far.
            if gap > 0.0 && gap >= best.min(d) + DISMISS_MARGIN {
                d = d.min(gap);
                continue;
            }
            d = d.min(p.distance_below(r, best.min(d)));
        }
        d
    }
}

/// A convex polygon placed in the map frame (counter-clockwise), prepared for many boxes.
#[derive(Clone, Debug)]
pub struct Convex {
    pts: Vec<Point>,
    lo: Point,
    hi: Point,
    /// Each edge's unit outward normal and the polygon's extent along it.
    axes: Vec<(Vector, f64, f64)>,
    /// Edge vectors and squared lengths, for the vertex–edge distances.
    edges: Vec<(Vector, f64)>,
}

impl Convex {
    pub(super) fn new(pts: Vec<Point>) -> Self {
        let (lo, hi) = bounds(&pts);
        let edges = edges(&pts);
        let axes = edges
            .iter()
            .map(|(e, _)| {
                let normal = Vector::new(e.y, -e.x).normalize();
                let (a, b) = extent_along(&pts, &normal);
                (normal, a, b)
            })
            .collect();
        Convex {
            pts,
            lo,
            hi,
            axes,
            edges,
        }
    }

    /// Signed distance to the box `r`, exact for two convex polygons
    /// ([`polygon_distance`]).
    fn distance(&self, r: &Rect) -> f64 {
        let shape = (self.pts.as_slice(), (self.lo, self.hi));
        polygon_distance(shape, &self.axes, &self.edges, r)
    }

    /// The exact signed distance when it may be below `best`; otherwise some value that
    /// is at least `best`: a pair the separating-axis bound puts `best` away is dismissed
    /// unmeasured, as [`Quad`] does (most boxes of a clearance query are such pairs).
    fn distance_below(&self, r: &Rect, best: f64) -> f64 {
        if best.is_finite() {
            let gap = gap_bound((self.lo, self.hi), &self.axes, r);
            if gap >= best + DISMISS_MARGIN {
                return gap;
            }
        }
        self.distance(r)
    }
}

/// A disc placed in the map frame.
#[derive(Clone, Debug)]
pub struct Disc {
    pub(super) centre: Point,
    pub(super) radius: f64,
}

impl Disc {
    /// Signed distance to the box `r`: the centre's distance to the box less the radius,
    /// or, with the centre inside, minus the radius plus the centre's depth.
    fn distance(&self, r: &Rect) -> f64 {
        let c = self.centre;
        let dx = (r.min.x - c.x).max(c.x - r.max.x);
        let dy = (r.min.y - c.y).max(c.y - r.max.y);
        if dx < 0.0 && dy < 0.0 {
            dx.max(dy) - self.radius
        } else {
            dx.max(0.0).hypot(dy.max(0.0)) - self.radius
        }
    }
}

/// The extent of `s` along `n`.
fn extent_along(s: &[Point], n: &Vector) -> (f64, f64) {
    s.iter()
        .map(|p| n.dot(&p.coords))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// A convex quadrilateral placed in the map frame, prepared for many boxes.
#[derive(Clone, Debug)]
pub struct Quad {
    pts: [Point; 4],
    lo: Point,
    hi: Point,
    /// The quadrilateral's two edge normals and its extent along each.
    axes: [(Vector, f64, f64); 2],
    /// Edge vectors and squared lengths, for the vertex–edge distances.
    edges: [(Vector, f64); 4],
}

impl Quad {
    /// Prepares the quadrilateral with counter-clockwise corners `pts` (a parallelogram:
    /// its two edge normals are all its separating axes).
    pub fn new(pts: [Point; 4]) -> Self {
        let (lo, hi) = bounds(&pts);
        let axis = |n: Vector| {
            let (a, b) = extent_along(&pts, &n);
            (n, a, b)
        };
        let axes = [
            axis((pts[1] - pts[0]).normalize()),
            axis((pts[2] - pts[1]).normalize()),
        ];
        // Fixed-size, no allocation: this is the rectangle's per-query path.
        let edges = std::array::from_fn(|k| edge(&pts, k));
        Quad {
            pts,
            lo,
            hi,
            axes,
            edges,
        }
    }

    /// The exact signed distance when it may be below `best`; otherwise some value that
    /// is at least `best`. A pair is first bounded by its widest separating-axis gap (a
    /// projection never exceeds the distance), the rectangle's extent along the
    /// quadrilateral's normals taken from its centre and half sizes (two products
    /// instead of four corners); only a pair that bound cannot dismiss is measured
    /// exactly, with the same arithmetic as ever. The dismissal keeps a margin far above
    /// rounding, so it never drops a pair the exact arithmetic would have kept.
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
        gap_bound((self.lo, self.hi), &self.axes, r)
    }

    fn distance_exact(&self, r: &Rect) -> f64 {
        polygon_distance((&self.pts, (self.lo, self.hi)), &self.axes, &self.edges, r)
    }
}

/// The widest gap between a convex polygon (its box, its edge normals with its extent
/// along each) and the box `r` along the x and y axes and the polygon's normals: a lower
/// bound of their distance (negative when every axis overlaps), the box's extent along a
/// normal taken from its centre and half sizes (two products instead of four corners),
/// rounded like any few products.
fn gap_bound((lo, hi): (Point, Point), axes: &[(Vector, f64, f64)], r: &Rect) -> f64 {
    let (cx, cy) = (0.5 * (r.min.x + r.max.x), 0.5 * (r.min.y + r.max.y));
    let (hx, hy) = (0.5 * (r.max.x - r.min.x), 0.5 * (r.max.y - r.min.y));
    let mut gap = (r.min.x - hi.x)
        .max(lo.x - r.max.x)
        .max(r.min.y - hi.y)
        .max(lo.y - r.max.y);
    for (n, a0, a1) in axes {
        let (c, e) = (n.x * cx + n.y * cy, n.x.abs() * hx + n.y.abs() * hy);
        gap = gap.max(c - e - a1).max(a0 - c - e);
    }
    gap
}

/// Edge `k` of a closed polygon (from vertex `k` to the next) and its squared length.
fn edge(pts: &[Point], k: usize) -> (Vector, f64) {
    let e = pts[(k + 1) % pts.len()] - pts[k];
    (e, e.norm_squared())
}

/// Every edge of a closed polygon ([`edge`]).
fn edges(pts: &[Point]) -> Vec<(Vector, f64)> {
    (0..pts.len()).map(|k| edge(pts, k)).collect()
}

/// Signed distance between a convex polygon (its vertices and box, its edge normals with
/// its extent along each, its edges) and the box `r`: minus the penetration depth when
/// every separating axis overlaps, else the nearest vertex–edge distance.
fn polygon_distance(
    (pts, (lo, hi)): (&[Point], (Point, Point)),
    axes: &[(Vector, f64, f64)],
    edges: &[(Vector, f64)],
    r: &Rect,
) -> f64 {
    let rect = [
        r.min,
        Point::new(r.max.x, r.min.y),
        r.max,
        Point::new(r.min.x, r.max.y),
    ];
    match penetration((lo, hi), axes, r, &rect) {
        Some(depth) => -depth,
        None => separation((pts, (lo, hi)), edges, r, &rect),
    }
}

/// The penetration depth (the smallest overlap over the separating axes: x and y for
/// the boxes, then the polygon's own normals), or `None` when an axis separates the two.
fn penetration(
    (lo, hi): (Point, Point),
    axes: &[(Vector, f64, f64)],
    r: &Rect,
    rect: &[Point; 4],
) -> Option<f64> {
    let boxes = [
        (lo.x, hi.x, r.min.x, r.max.x),
        (lo.y, hi.y, r.min.y, r.max.y),
    ];
    let own = axes.iter().map(|(n, a0, a1)| {
        let (b0, b1) = extent_along(rect, n);
        (*a0, *a1, b0, b1)
    });
    let mut depth = f64::INFINITY;
    for (a0, a1, b0, b1) in boxes.into_iter().chain(own) {
        let overlap = (a1 - b0).min(b1 - a0);
        if overlap <= 0.0 {
            return None;
        }
        depth = depth.min(overlap);
    }
    Some(depth)
}

/// The distance of two separated convex shapes: the nearest pair is a vertex of one
/// against an edge of the other. A vertex against the rectangle's four edges is its
/// distance to the box; the rectangle's corners go against the polygon's edges. The
/// square root is taken once, of the smallest square.
fn separation(
    (pts, (lo, hi)): (&[Point], (Point, Point)),
    edges: &[(Vector, f64)],
    r: &Rect,
    rect: &[Point; 4],
) -> f64 {
    let mut d2 = f64::INFINITY;
    for p in pts {
        let dx = (r.min.x - p.x).max(p.x - r.max.x).max(0.0);
        let dy = (r.min.y - p.y).max(p.y - r.max.y).max(0.0);
        d2 = d2.min(dx * dx + dy * dy);
    }
    for p in rect {
        // A corner outside the polygon's box by more than the nearest square so far
        // cannot bring any edge nearer (its edges lie inside that box).
        let dx = (lo.x - p.x).max(p.x - hi.x).max(0.0);
        let dy = (lo.y - p.y).max(p.y - hi.y).max(0.0);
        if dx * dx + dy * dy > d2 * (1.0 + 1e-9) {
            continue;
        }
        for (k, (e, len2)) in edges.iter().enumerate() {
            d2 = d2.min(segment_distance2(p, &pts[k], e, *len2));
        }
    }
    d2.sqrt()
}

/// How far a separating-axis gap must pass the best distance so far before a pair is
/// dismissed unmeasured, metres: many orders above the rounding of map-sized coordinates
/// (about 1e-13 m), far below any distance a check asks about.
const DISMISS_MARGIN: f64 = 1e-9;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footprint::Footprint;

    fn unit() -> Rect {
        Rect {
            min: Point::new(0.0, 0.0),
            max: Point::new(1.0, 1.0),
        }
    }

    fn square(cx: f64, cy: f64, h: f64) -> Placed {
        Footprint::rectangle(2.0 * h, 2.0 * h).place(cx, cy, 0.0)
    }

    #[test]
    fn apart_overlapping_and_diagonal() {
        assert!((square(2.0, 0.5, 0.5).distance(&unit()) - 0.5).abs() < 1e-12);
        assert!((square(1.2, 0.5, 0.5).distance(&unit()) + 0.3).abs() < 1e-12);
        // Corner to corner: Euclidean, not the per-axis gap.
        let d = square(2.5, 2.5, 0.5).distance(&unit());
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn radii_and_outline_of_the_rectangle() {
        let f = Footprint::default();
        assert_eq!(f.inscribed_radius(), 0.15);
        assert!((f.circumscribed_radius() - 0.5 * 0.34f64.sqrt()).abs() < 1e-15);
        assert_eq!(f.inflation_width(), 0.3);
        // Every vertex at the circumscribed radius from the pose, counter-clockwise.
        let o = f.outline(1.0, 2.0, 0.7);
        let area: f64 = (0..4)
            .map(|k| {
                let (a, b) = (o[k], o[(k + 1) % 4]);
                a.x * b.y - b.x * a.y
            })
            .sum();
        assert!((0.5 * area - 0.15).abs() < 1e-12);
        for p in &o {
            let r = (p - Point::new(1.0, 2.0)).norm();
            assert!((r - f.circumscribed_radius()).abs() < 1e-12);
        }
    }

    #[test]
    fn a_dismissed_pair_is_never_nearer_than_the_best() {
        // Rotated 0.5 × 0.3 footprints against rectangles of every shape, and bests either
        // side of the true distance: the answer is the exact one, or one that is no better
        // than the best while the exact one is not better either.
        // The same for an off-centre pentagon and a non-convex L (its convex parts).
        let pentagon = Footprint::polygon(&[
            Point::new(0.4, 0.2),
            Point::new(0.1, -0.25),
            Point::new(-0.2, -0.2),
            Point::new(-0.25, 0.1),
            Point::new(0.0, 0.3),
        ])
        .unwrap();
        let l = Footprint::polygon(&[
            Point::new(0.3, -0.2),
            Point::new(0.3, 0.0),
            Point::new(0.1, 0.0),
            Point::new(0.1, 0.2),
            Point::new(-0.3, 0.2),
            Point::new(-0.3, -0.2),
        ])
        .unwrap();
        assert!(matches!(pentagon, Footprint::Polygon(_)));
        assert!(matches!(l, Footprint::Compound(_)));
        let mut rng = crate::rng::Rng::new(3, 0);
        let mut next = || rng.next_f64();
        let (mut dismissed, mut measured) = (0, 0);
        for k in 0..60_000 {
            let (cx, cy, th) = (next() * 4.0, next() * 4.0, next() * 6.3);
            let rectangle = Footprint::default();
            let shape = [&rectangle, &pentagon, &l][k % 3];
            let placed = shape.place(cx, cy, th);
            let min = Point::new(next() * 4.0, next() * 4.0);
            let r = Rect {
                min,
                max: Point::new(min.x + next() * 2.0, min.y + next() * 0.3),
            };
            let exact = placed.distance(&r);
            for best in [exact - 0.1, exact - 1e-6, exact, exact + 1e-6, exact + 0.3] {
                let got = placed.distance_below(&r, best);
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
            dismissed > 30_000 && measured > 30_000,
            "{dismissed} {measured}"
        );
    }
}
