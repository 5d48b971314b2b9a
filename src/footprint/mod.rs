//! The robot's footprint as one value: every consumer — inflation, the safety pipeline's
//! radii and exact clearances, the SE(2) search, the rapier collider, figures, bags and
//! records — asks it for what it needs instead of assuming a rectangle.
//!
//! A shape is described in the robot frame (x forward, y left, REP 103) about the
//! rotation centre, the frame's origin, which need not be the shape's centroid: the
//! centred rectangle (the paper's robot), any convex polygon (Nav2's `footprint`) and the
//! circle (Nav2's `robot_radius`), and a simple non-convex polygon, cut into convex parts
//! ([`Compound`]). A new shape is a new [`Footprint`] variant with its
//! answers here, a [`Placed`] variant for its exact distance to an obstacle box, and a
//! collider in `sim/scene.rs`.
//!
//! Every distance is exact f64 arithmetic of our own (separating axes and vertex–edge
//! distances for polygons, centre–box distance for the circle); parry2d is the tests'
//! independent oracle, since it works in f32.

mod decompose;
mod placed;

pub use placed::{Convex, Disc, Parts, Placed, Quad};

use std::sync::Arc;

use crate::geom::Point;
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
    /// A simple polygon that is not convex (an L, a notch), with its convex parts (made
    /// by [`Footprint::polygon`]).
    Compound(Arc<Compound>),
}

/// A non-convex footprint: its outline in the robot frame (counter-clockwise) and the
/// convex parts whose union it is (interiors disjoint), found once by ear clipping and
/// Hertel–Mehlhorn's merge of the triangles. Distances are over the parts: exact when
/// apart (the nearest part's distance), and when overlapping minus the deepest part's
/// penetration (a lower bound of the whole outline's, which no check needs exactly:
/// overlap already fails every requirement).
#[derive(Clone, Debug, PartialEq)]
pub struct Compound {
    outline: Vec<Point>,
    parts: Vec<Vec<Point>>,
}

impl Compound {
    /// The outline, robot frame, counter-clockwise.
    pub fn outline(&self) -> &[Point] {
        &self.outline
    }

    /// The convex parts, robot frame, each counter-clockwise.
    pub fn parts(&self) -> &[Vec<Point>] {
        &self.parts
    }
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

    /// A polygon footprint from its vertices in the robot frame (metres, either winding;
    /// stored counter-clockwise): [`Footprint::Polygon`] when convex, else
    /// [`Footprint::Compound`] with its convex parts. Refused, naming the vertex: fewer
    /// than three distinct vertices, more than [`MAX_VERTICES`], a coordinate that is not
    /// finite or beyond 10 km, repeated vertices, zero area, or an outline that touches
    /// or crosses itself.
    pub fn polygon(vertices: &[Point]) -> Result<Self, ParamError> {
        check_vertices(vertices)?;
        if let Some(k) = decompose::crossing(vertices) {
            return Err(vertex_error(
                vertices,
                k,
                "starts an edge that touches or crosses another edge (the outline must be simple)",
            ));
        }
        let mut v = vertices.to_vec();
        if signed_area(&v) < 0.0 {
            v.reverse();
        }
        if decompose::is_convex(&v) {
            return Ok(Footprint::Polygon(v.into()));
        }
        let parts = decompose::convex_parts(&v).ok_or_else(|| {
            ParamError::new(
                "footprint",
                format!("{} vertices", v.len()),
                "could not be cut into convex parts",
            )
        })?;
        Ok(Footprint::Compound(Arc::new(Compound {
            outline: v,
            parts,
        })))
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
            // Only `polygon` makes one, after its checks; these are the cheap ones again.
            Footprint::Compound(c) => check_vertices(&c.outline),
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
            Footprint::Compound(c) => {
                let (lo, hi) = bounds(&c.outline);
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
            // Not convex: the nearest point of the outline, when the centre is inside.
            Footprint::Compound(c) => {
                let o = Point::origin();
                if !decompose::contains(&c.outline, o) {
                    return 0.0;
                }
                let n = c.outline.len();
                (0..n)
                    .map(|k| {
                        crate::geom::segment_distance(&o, &c.outline[k], &c.outline[(k + 1) % n]).0
                    })
                    .fold(f64::INFINITY, f64::min)
            }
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
            Footprint::Compound(c) => c
                .outline
                .iter()
                .map(|p| p.coords.norm())
                .fold(0.0, f64::max),
        }
    }

    /// Side of the paper's square structuring element (Eq. 3): the robot's width.
    pub fn inflation_width(&self) -> f64 {
        match self {
            Footprint::Rectangle { width, .. } => *width,
            _ => self.extent().1,
        }
    }

    /// How tables name the footprint: `0.5 m × 0.3 m` (a rectangle), `4-vertex polygon`,
    /// `6-vertex non-convex polygon`, `r = 0.22 m round`.
    pub fn describe(&self) -> String {
        use crate::human::coord;
        match self {
            Footprint::Rectangle { length, width } => {
                format!("{} m × {} m", coord(*length), coord(*width))
            }
            Footprint::Polygon(v) => format!("{}-vertex polygon", v.len()),
            Footprint::Compound(c) => format!("{}-vertex non-convex polygon", c.outline.len()),
            Footprint::Circle { radius } => format!("r = {} m round", coord(*radius)),
        }
    }

    /// The footprint in Nav2's `footprint` string form (`[[x, y], …]`, metres), or None
    /// for a circle (Nav2's `robot_radius`).
    pub fn nav2_string(&self) -> Option<String> {
        let pts: Vec<Point> = match self {
            Footprint::Rectangle { .. } => self.outline(0.0, 0.0, 0.0),
            Footprint::Polygon(v) => v.to_vec(),
            Footprint::Compound(c) => c.outline.clone(),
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
            Footprint::Compound(c) => Placed::Parts(Parts::new(
                c.parts
                    .iter()
                    .map(|p| Convex::new(transform(p, x, y, theta)))
                    .collect(),
            )),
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
            Footprint::Compound(c) => transform(&c.outline, x, y, theta),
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

/// An error naming vertex `k` of `v`.
fn vertex_error(v: &[Point], k: usize, reason: &'static str) -> ParamError {
    let p = v[k];
    ParamError::new(
        "footprint",
        format!("vertex {k} ({}, {})", p.x, p.y),
        reason,
    )
}

/// Any polygon footprint's limits: the vertex count, finite coordinates within 10 km,
/// no repeated vertex, a non-zero area.
fn check_vertices(v: &[Point]) -> Result<(), ParamError> {
    let bad = |k: usize, reason: &'static str| vertex_error(v, k, reason);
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
    Ok(())
}

/// A convex polygon footprint's limits (see [`Footprint::polygon`]).
fn check_polygon(v: &[Point]) -> Result<(), ParamError> {
    check_vertices(v)?;
    let bad = |k: usize, reason: &'static str| vertex_error(v, k, reason);
    let area = signed_area(v);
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
            "makes a convex polygon's outline turn the other way (give it to Footprint::polygon, which cuts a non-convex outline into convex parts)",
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
