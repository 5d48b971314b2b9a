//! The robot's footprint as one value: every consumer — inflation, the safety pipeline's
//! radii and exact clearances, the SE(2) search, the rapier collider, figures, bags and
//! records — asks it for what it needs instead of assuming a rectangle.
//!
//! A shape is described in the robot frame (x forward, y left, REP 103) about the
//! rotation centre, the frame's origin, which need not be the shape's centroid: the
//! centred rectangle (the paper's robot), any convex polygon (Nav2's `footprint`) and the
//! circle (Nav2's `robot_radius`). A new shape is a new [`Footprint`] variant with its
//! answers here, a [`Placed`] variant for its exact distance to an obstacle box, and a
//! collider in `sim/scene.rs`.
//!
//! Every distance is exact f64 arithmetic of our own (separating axes and vertex–edge
//! distances for polygons, centre–box distance for the circle); parry2d is the tests'
//! independent oracle, since it works in f32.

use std::sync::Arc;

use crate::geom::{Point, Vector};
use crate::map::Rect;
use crate::params::{size, ParamError, MAX_SIZE};

/// Vertices a polygon footprint may have (Nav2 footprints have a handful; the bound keeps
/// every query's cost bounded).
pub const MAX_VERTICES: usize = 64;

/// Vertices of the polygon a circle footprint is drawn and published as (Nav2 publishes
/// a `robot_radius` footprint with 16 points).
pub const CIRCLE_OUTLINE: usize = 16;

/// Parses a footprint in Nav2's string form, `[[x, y], [x, y], …]` (metres; spaces
/// free), into its vertices.
pub fn parse_nav2(text: &str) -> Result<Vec<Point>, String> {
    let t = text.trim();
    let inner = t
        .strip_prefix('[')
        .and_then(|t| t.strip_suffix(']'))
        .ok_or("expected [[x, y], …]")?
        .trim();
    let mut pts = Vec::new();
    let mut rest = inner;
    while !rest.is_empty() {
        let open = rest
            .strip_prefix('[')
            .ok_or("expected [x, y] for each vertex")?;
        let close = open.find(']').ok_or("a vertex is missing its ]")?;
        let nums: Vec<&str> = open[..close].split(',').map(str::trim).collect();
        let [x, y] = nums[..] else {
            return Err(format!("vertex {} is not [x, y]", pts.len()));
        };
        let num = |v: &str| {
            v.parse::<f64>()
                .map_err(|_| format!("vertex {}: `{v}` is not a number", pts.len()))
        };
        pts.push(Point::new(num(x)?, num(y)?));
        if pts.len() > MAX_VERTICES {
            return Err(format!("more than {} vertices", MAX_VERTICES));
        }
        rest = open[close + 1..].trim_start();
        rest = rest.strip_prefix(',').unwrap_or(rest).trim_start();
    }
    Ok(pts)
}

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
    /// A convex polygon in the robot frame, counter-clockwise, about the rotation centre
    /// (checked by [`Footprint::polygon`]).
    Polygon(Arc<[Point]>),
    /// A disc of `radius` metres about the rotation centre.
    Circle {
        /// Metres.
        radius: f64,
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

    /// A circle of `radius` metres about the rotation centre.
    pub fn circle(radius: f64) -> Self {
        Footprint::Circle { radius }
    }

    /// A convex polygon footprint from its vertices in the robot frame (metres, either
    /// winding; stored counter-clockwise). Refused, naming the vertex: fewer than three
    /// distinct vertices, more than [`MAX_VERTICES`], a coordinate that is not finite or
    /// beyond 10 km, repeated vertices, zero area, a self-intersecting outline, or one
    /// that is not convex.
    pub fn polygon(vertices: &[Point]) -> Result<Self, ParamError> {
        check_polygon(vertices)?;
        let mut v = vertices.to_vec();
        if signed_area(&v) < 0.0 {
            v.reverse();
        }
        Ok(Footprint::Polygon(v.into()))
    }

    /// Rejects non-positive, non-finite or unbounded sizes and bad polygons, naming the
    /// parameter (and the vertex).
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            Footprint::Rectangle { length, width } => {
                size("robot_length", *length)?;
                size("robot_width", *width)
            }
            Footprint::Polygon(v) => check_polygon(v),
            Footprint::Circle { radius } => size("robot_radius", *radius),
        }
    }

    /// The extent along and across the heading of the footprint's box in the robot
    /// frame, metres: the records' `length` and `width`.
    pub fn extent(&self) -> (f64, f64) {
        match self {
            Footprint::Rectangle { length, width } => (*length, *width),
            Footprint::Polygon(v) => {
                let (lo, hi) = bounds(v);
                (hi.x - lo.x, hi.y - lo.y)
            }
            Footprint::Circle { radius } => (2.0 * radius, 2.0 * radius),
        }
    }

    /// Radius of the largest disc about the rotation centre inside the footprint,
    /// metres: a disc of this radius plus the requirement clear of obstacles is
    /// necessary for the footprint to keep the requirement at some heading.
    pub fn inscribed_radius(&self) -> f64 {
        match self {
            Footprint::Rectangle { length, width } => length.min(*width) / 2.0,
            // Counter-clockwise: the origin is inside when it is left of every edge, and
            // the largest disc about it then reaches the nearest edge's line.
            Footprint::Polygon(v) => (0..v.len())
                .map(|k| {
                    let (a, b) = (v[k], v[(k + 1) % v.len()]);
                    let e = b - a;
                    (e.x * (-a.y) - e.y * (-a.x)) / e.norm()
                })
                .fold(f64::INFINITY, f64::min)
                .max(0.0),
            Footprint::Circle { radius } => *radius,
        }
    }

    /// Radius of the smallest disc about the rotation centre holding the footprint,
    /// metres: a disc of this radius plus the requirement clear of obstacles lets the
    /// footprint keep the requirement at every heading, and it bounds how far a point of
    /// the footprint moves per radian of turn.
    pub fn circumscribed_radius(&self) -> f64 {
        match self {
            Footprint::Rectangle { length, width } => 0.5 * length.hypot(*width),
            Footprint::Polygon(v) => v.iter().map(|p| p.coords.norm()).fold(0.0, f64::max),
            Footprint::Circle { radius } => *radius,
        }
    }

    /// Side of the paper's square structuring element (Eq. 3): the robot's width.
    pub fn inflation_width(&self) -> f64 {
        match self {
            Footprint::Rectangle { width, .. } => *width,
            Footprint::Polygon(_) | Footprint::Circle { .. } => self.extent().1,
        }
    }

    /// The footprint in Nav2's `footprint` string form (`[[x, y], …]`, metres), or None
    /// for a circle (Nav2's `robot_radius`).
    pub fn nav2_string(&self) -> Option<String> {
        let pts: Vec<Point> = match self {
            Footprint::Rectangle { .. } => self.outline(0.0, 0.0, 0.0),
            Footprint::Polygon(v) => v.to_vec(),
            Footprint::Circle { .. } => return None,
        };
        let items: Vec<String> = pts.iter().map(|p| format!("[{}, {}]", p.x, p.y)).collect();
        Some(format!("[{}]", items.join(", ")))
    }

    /// The footprint at pose (x, y, θ) in the map frame, ready for exact distances to
    /// obstacle boxes.
    pub fn place(&self, x: f64, y: f64, theta: f64) -> Placed {
        match self {
            Footprint::Rectangle { length, width } => {
                Placed::Quad(Quad::new(rectangle_corners(*length, *width, x, y, theta)))
            }
            Footprint::Polygon(v) => Placed::Convex(Convex::new(transform(v, x, y, theta))),
            Footprint::Circle { radius } => Placed::Circle(Disc {
                centre: Point::new(x, y),
                radius: *radius,
            }),
        }
    }

    /// The outline at pose (x, y, θ) in the map frame, counter-clockwise: what a figure
    /// draws and a `geometry_msgs/PolygonStamped` carries (a circle as a regular polygon
    /// of [`CIRCLE_OUTLINE`] vertices).
    pub fn outline(&self, x: f64, y: f64, theta: f64) -> Vec<Point> {
        match self {
            Footprint::Circle { radius } => (0..CIRCLE_OUTLINE)
                .map(|k| {
                    let a = theta + std::f64::consts::TAU * k as f64 / CIRCLE_OUTLINE as f64;
                    Point::new(x + radius * a.cos(), y + radius * a.sin())
                })
                .collect(),
            Footprint::Rectangle { length, width } => {
                rectangle_corners(*length, *width, x, y, theta).to_vec()
            }
            Footprint::Polygon(v) => transform(v, x, y, theta),
        }
    }
}

/// `pts` (robot frame) at pose (x, y, θ) in the map frame.
fn transform(pts: &[Point], x: f64, y: f64, theta: f64) -> Vec<Point> {
    let (s, c) = theta.sin_cos();
    pts.iter()
        .map(|p| Point::new(x + c * p.x - s * p.y, y + s * p.x + c * p.y))
        .collect()
}

/// Twice-signed area over two: positive for a counter-clockwise polygon.
fn signed_area(v: &[Point]) -> f64 {
    0.5 * (0..v.len())
        .map(|k| {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
}

/// The axis-aligned box of `v`.
fn bounds(v: &[Point]) -> (Point, Point) {
    let (mut lo, mut hi) = (v[0], v[0]);
    for p in v {
        lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    (lo, hi)
}

/// The polygon footprint's limits (see [`Footprint::polygon`]).
fn check_polygon(v: &[Point]) -> Result<(), ParamError> {
    let bad = |k: usize, reason: &'static str| {
        let p = v[k];
        ParamError::new(
            "footprint",
            format!("vertex {k} ({}, {})", p.x, p.y),
            reason,
        )
    };
    if v.len() < 3 || v.len() > MAX_VERTICES {
        return Err(ParamError::new(
            "footprint",
            format!("{} vertices", v.len()),
            "needs 3 to 64 vertices",
        ));
    }
    for (k, p) in v.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.x.abs() <= MAX_SIZE && p.y.abs() <= MAX_SIZE) {
            return Err(bad(k, "must be finite and within 10 km (10000 m)"));
        }
        if v[..k].contains(p) {
            return Err(bad(k, "repeats an earlier vertex"));
        }
    }
    let area = signed_area(v);
    if area.abs() <= 1e-12 {
        return Err(ParamError::new(
            "footprint",
            format!("area {area}"),
            "must enclose a non-zero area",
        ));
    }
    // Convex and simple: every turn has the winding's sign (or is straight), and the
    // edges' directions go round exactly once.
    let n = v.len();
    let turn = |k: usize| {
        let (a, b, c) = (v[k], v[(k + 1) % n], v[(k + 2) % n]);
        let (e, f) = (b - a, c - b);
        e.x * f.y - e.y * f.x
    };
    if let Some(k) = (0..n).find(|&k| turn(k) * area < 0.0) {
        return Err(bad(
            (k + 1) % n,
            "makes the outline non-convex or self-intersecting (non-convex footprints are not supported yet)",
        ));
    }
    let swept: f64 = (0..n)
        .map(|k| {
            let (a, b, c) = (v[k], v[(k + 1) % n], v[(k + 2) % n]);
            let (e, f) = (b - a, c - b);
            (e.x * f.y - e.y * f.x).atan2(e.dot(&f)).abs()
        })
        .sum();
    if (swept - std::f64::consts::TAU).abs() > 1e-6 {
        return Err(ParamError::new(
            "footprint",
            format!(
                "{n} vertices winding {:.3} turns",
                swept / std::f64::consts::TAU
            ),
            "must not intersect itself",
        ));
    }
    Ok(())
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
    /// A convex polygon.
    Convex(Convex),
    /// A disc.
    Circle(Disc),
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
        }
    }

    /// Signed distance to the box `r`: the separation when apart, minus the penetration
    /// depth (the smallest separating-axis overlap) when overlapping.
    pub fn distance(&self, r: &Rect) -> f64 {
        match self {
            Placed::Quad(q) => q.distance_exact(r),
            Placed::Convex(c) => c.distance(r),
            Placed::Circle(d) => d.distance(r),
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
            Placed::Convex(c) => c.distance(r),
            Placed::Circle(d) => d.distance(r),
        }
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
    fn new(pts: Vec<Point>) -> Self {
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
}

/// A disc placed in the map frame.
#[derive(Clone, Debug)]
pub struct Disc {
    centre: Point,
    radius: f64,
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
        polygon_distance((&self.pts, (self.lo, self.hi)), &self.axes, &self.edges, r)
    }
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
