//! The robot's footprint as one value: every consumer — inflation, the safety pipeline's
//! radii and exact clearances, the SE(2) search, the rapier collider, figures, bags and
//! records — asks it for what it needs instead of assuming a rectangle.
//!
//! A shape is described in the robot frame (x forward, y left, REP 103) about the
//! rotation centre, the frame's origin. Today the one shape is the centred rectangle; a
//! new shape is a new [`Footprint`] variant with its answers here, a [`Placed`] variant
//! for its exact distance to an obstacle box, and a collider in `sim/scene.rs`.

use crate::geom::{Point, Vector};
use crate::map::Rect;
use crate::params::{size, ParamError};

/// The robot's outline in its own frame, about the rotation centre (metres).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Footprint {
    /// A rectangle centred on the rotation centre: `length` along the heading, `width`
    /// across it (the paper's robot, 0.5 m × 0.3 m).
    Rectangle {
        /// Along the heading, metres.
        length: f64,
        /// Across the heading, metres.
        width: f64,
    },
}

impl Default for Footprint {
    fn default() -> Self {
        Footprint::rectangle(0.5, 0.3)
    }
}

impl Footprint {
    /// A centred rectangle, `length` along the heading and `width` across it (metres).
    pub fn rectangle(length: f64, width: f64) -> Self {
        Footprint::Rectangle { length, width }
    }

    /// Rejects non-positive, non-finite or unbounded sizes, naming the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            Footprint::Rectangle { length, width } => {
                size("robot_length", *length)?;
                size("robot_width", *width)
            }
        }
    }

    /// The extent along and across the heading of the footprint's box in the robot
    /// frame, metres: the records' `length` and `width`.
    pub fn extent(&self) -> (f64, f64) {
        match self {
            Footprint::Rectangle { length, width } => (*length, *width),
        }
    }

    /// Radius of the largest disc about the rotation centre inside the footprint,
    /// metres: a disc of this radius plus the requirement clear of obstacles is
    /// necessary for the footprint to keep the requirement at some heading.
    pub fn inscribed_radius(&self) -> f64 {
        match self {
            Footprint::Rectangle { length, width } => length.min(*width) / 2.0,
        }
    }

    /// Radius of the smallest disc about the rotation centre holding the footprint,
    /// metres: a disc of this radius plus the requirement clear of obstacles lets the
    /// footprint keep the requirement at every heading, and it bounds how far a point of
    /// the footprint moves per radian of turn.
    pub fn circumscribed_radius(&self) -> f64 {
        match self {
            Footprint::Rectangle { length, width } => 0.5 * length.hypot(*width),
        }
    }

    /// Side of the paper's square structuring element (Eq. 3): the robot's width.
    pub fn inflation_width(&self) -> f64 {
        match self {
            Footprint::Rectangle { width, .. } => *width,
        }
    }

    /// The footprint at pose (x, y, θ) in the map frame, ready for exact distances to
    /// obstacle boxes.
    pub fn place(&self, x: f64, y: f64, theta: f64) -> Placed {
        match self {
            Footprint::Rectangle { length, width } => {
                Placed::Quad(Quad::new(rectangle_corners(*length, *width, x, y, theta)))
            }
        }
    }

    /// The outline at pose (x, y, θ) in the map frame, counter-clockwise: what a figure
    /// draws and a `geometry_msgs/PolygonStamped` carries.
    pub fn outline(&self, x: f64, y: f64, theta: f64) -> Vec<Point> {
        self.place(x, y, theta).vertices().to_vec()
    }
}

/// Corners of a centred `length` × `width` rectangle at pose (x, y, θ), counter-clockwise
/// from the front left.
fn rectangle_corners(length: f64, width: f64, x: f64, y: f64, theta: f64) -> [Point; 4] {
    let (hx, hy) = (length / 2.0, width / 2.0);
    let (s, c) = theta.sin_cos();
    let at = |u: f64, v: f64| Point::new(x + c * u - s * v, y + s * u + c * v);
    [at(hx, hy), at(-hx, hy), at(-hx, -hy), at(hx, -hy)]
}

/// A footprint placed at one pose, with what does not depend on the obstacle (its box,
/// its separating axes and projections, its edges) computed once for many boxes.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum Placed {
    /// A convex quadrilateral (the rectangle).
    Quad(Quad),
}

impl Placed {
    /// The vertices in the map frame, counter-clockwise.
    pub fn vertices(&self) -> &[Point] {
        match self {
            Placed::Quad(q) => &q.pts,
        }
    }

    /// The axis-aligned box (lower and upper corners) in the map frame.
    pub fn bounds(&self) -> (Point, Point) {
        match self {
            Placed::Quad(q) => (q.lo, q.hi),
        }
    }

    /// Signed distance to the box `r`: the separation when apart, minus the penetration
    /// depth (the smallest separating-axis overlap) when overlapping.
    pub fn distance(&self, r: &Rect) -> f64 {
        match self {
            Placed::Quad(q) => q.distance_exact(r),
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
        }
    }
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
        let (mut lo, mut hi) = (pts[0], pts[0]);
        for p in &pts {
            lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        let axis = |n: Vector| {
            let (a, b) = project(&pts, &n);
            (n, a, b)
        };
        let edge = |k: usize| {
            let e = pts[(k + 1) % 4] - pts[k];
            (e, e.norm_squared())
        };
        let axes = [
            axis((pts[1] - pts[0]).normalize()),
            axis((pts[2] - pts[1]).normalize()),
        ];
        let edges = [edge(0), edge(1), edge(2), edge(3)];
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
        match self.penetration(r, &rect) {
            Some(depth) => -depth,
            None => self.separation(r, &rect),
        }
    }

    /// The penetration depth (the smallest overlap over the separating axes: x and y for
    /// the boxes, then the quadrilateral's own normals), or `None` when an axis
    /// separates the two.
    fn penetration(&self, r: &Rect, rect: &[Point; 4]) -> Option<f64> {
        let boxes = [
            (self.lo.x, self.hi.x, r.min.x, r.max.x),
            (self.lo.y, self.hi.y, r.min.y, r.max.y),
        ];
        let own = self.axes.iter().map(|(n, a0, a1)| {
            let (b0, b1) = project(rect, n);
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

    /// The distance of two separated shapes: the nearest pair is a vertex of one against
    /// an edge of the other. A vertex against the rectangle's four edges is its distance
    /// to the box; the rectangle's corners go against the quadrilateral's edges. The
    /// square root is taken once, of the smallest square.
    fn separation(&self, r: &Rect, rect: &[Point; 4]) -> f64 {
        let mut d2 = f64::INFINITY;
        for p in &self.pts {
            let dx = (r.min.x - p.x).max(p.x - r.max.x).max(0.0);
            let dy = (r.min.y - p.y).max(p.y - r.max.y).max(0.0);
            d2 = d2.min(dx * dx + dy * dy);
        }
        for p in rect {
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

#[cfg(test)]
mod tests {
    use super::*;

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
        let mut rng = crate::rng::Rng::new(3, 0);
        let mut next = || rng.next_f64();
        let (mut dismissed, mut measured) = (0, 0);
        for _ in 0..20_000 {
            let (cx, cy, th) = (next() * 4.0, next() * 4.0, next() * 6.3);
            let placed = Footprint::default().place(cx, cy, th);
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
            dismissed > 10_000 && measured > 10_000,
            "{dismissed} {measured}"
        );
    }
}
