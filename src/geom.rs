//! Plane geometry in metres: points, polylines and their lengths.

use nalgebra::{Point2, Vector2};

use crate::params::ParamError;

/// A point in the world frame, metres.
pub type Point = Point2<f64>;
/// A displacement in the world frame, metres.
pub type Vector = Vector2<f64>;

/// Total length of a polyline (Eq. 5 summed over consecutive points), metres.
pub fn path_length(points: &[Point]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Arc length from the first point to each point of a polyline, metres.
pub fn arc_lengths(points: &[Point]) -> Vec<f64> {
    let mut cum = vec![0.0; points.len()];
    for k in 1..points.len() {
        cum[k] = cum[k - 1] + (points[k] - points[k - 1]).norm();
    }
    cum
}

/// Most points [`densify`] makes (10⁷, 160 MB): a finer spacing over a longer path is
/// refused before anything is allocated.
pub const MAX_DENSE_POINTS: usize = 10_000_000;

/// `points` with extra points on every leg, evenly spaced and at most `spacing` apart
/// (empty for no points). Refuses a spacing that is not positive and finite, points that
/// are not finite, and a result of more than [`MAX_DENSE_POINTS`].
pub fn densify(points: &[Point], spacing: f64) -> Result<Vec<Point>, ParamError> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(ParamError::new(
            "densify_spacing",
            spacing,
            "must be a positive finite distance",
        ));
    }
    if let Some(p) = points
        .iter()
        .find(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        return Err(ParamError::new(
            "densify_points",
            format!("({}, {})", p.x, p.y),
            "must be finite",
        ));
    }
    let legs: Vec<f64> = points
        .windows(2)
        .map(|w| ((w[1] - w[0]).norm() / spacing).ceil().max(1.0))
        .collect();
    let total = legs.iter().sum::<f64>() + 1.0;
    if total > MAX_DENSE_POINTS as f64 {
        return Err(ParamError::new(
            "densify_spacing",
            spacing,
            "gives more than 10⁷ points on this path",
        ));
    }
    let mut out = Vec::with_capacity(total as usize);
    out.extend(points.first().copied());
    for (w, &n) in points.windows(2).zip(&legs) {
        let n = n as usize;
        out.extend((1..=n).map(|k| w[0] + (w[1] - w[0]) * (k as f64 / n as f64)));
    }
    Ok(out)
}

/// Smoothness as OMPL's `PathGeometric::smoothness` and MATLAB's `pathmetrics` define
/// it: over each pair of consecutive segments of lengths a and b meeting at the outside
/// angle θ, the sum of (2θ / (a + b))² — 0 for a straight path, larger for sharper or
/// more frequent turns (so it also grows with the sampling of a curve).
pub fn smoothness(points: &[Point]) -> f64 {
    let mut s = 0.0;
    for w in points.windows(3) {
        let (a, b, c) = (
            (w[1] - w[0]).norm(),
            (w[2] - w[1]).norm(),
            (w[2] - w[0]).norm(),
        );
        let cos = (a * a + b * b - c * c) / (2.0 * a * b);
        // Like OMPL: a degenerate or straight triple adds nothing.
        if cos > -1.0 && cos < 1.0 {
            let k = 2.0 * (std::f64::consts::PI - cos.acos()) / (a + b);
            s += k * k;
        }
    }
    s
}

/// Perpendicular distance of `p` to the infinite line through `a` and `b`
/// (distance to `a` when the two coincide), as MATLAB's `reducepoly` measures it.
pub fn line_distance(p: &Point, a: &Point, b: &Point) -> f64 {
    let ab = b - a;
    let len = ab.norm();
    if len == 0.0 {
        return (p - a).norm();
    }
    (ab.x * (p.y - a.y) - ab.y * (p.x - a.x)).abs() / len
}

/// Distance of `p` to the closed segment `a`–`b`, and the segment parameter in [0, 1].
pub fn segment_distance(p: &Point, a: &Point, b: &Point) -> (f64, f64) {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let s = if len2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    };
    ((p - (a + ab * s)).norm(), s)
}

/// Converts points to `[x, y]` pairs for JSON and CSV output.
pub fn to_pairs(points: &[Point]) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p.x, p.y]).collect()
}

/// ⌊x⌋ as an `i64`: exactly `x.floor() as i64` (saturating at the ends, NaN → 0), as one
/// truncating conversion and a compare. On the baseline x86-64 target (no SSE4.1
/// `roundsd`) `f64::floor` is a call into the software libm, and it sat on every grid
/// traversal, nearest-node and obstacle-bucket lookup: 9 % of an RRT-Connect run's
/// instructions.
#[inline]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::TAU;
    // `%` is the identity below one turn (the common case: a difference of two wrapped
    // angles), and a libm call: skip it there, same result.
    let mut a = if a.abs() < TAU { a } else { a % TAU };
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// Where a rotated map's own frame sits in the world: map_server's origin yaw turns the
/// image about its lower-left corner `pivot`. The grid, planner and physics work in the map
/// frame, where cells are axis-aligned; this converts at the edges (flags in, records out).
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Frame {
    /// The point the image turns about (the YAML origin), metres.
    pub pivot: Point,
    /// The turn, radians, counter-clockwise.
    pub yaw: f64,
}

impl Frame {
    /// Whether the frames coincide (then both conversions return their input unchanged,
    /// bit for bit).
    pub fn is_identity(&self) -> bool {
        self.yaw == 0.0
    }

    fn turn(&self, p: Point, yaw: f64) -> Point {
        let (s, c) = yaw.sin_cos();
        let d = p - self.pivot;
        Point::new(
            self.pivot.x + c * d.x - s * d.y,
            self.pivot.y + s * d.x + c * d.y,
        )
    }

    /// World position of a map-frame point.
    pub fn to_world(&self, q: Point) -> Point {
        if self.is_identity() {
            return q;
        }
        self.turn(q, self.yaw)
    }

    /// Map-frame position of a world point.
    pub fn to_map(&self, p: Point) -> Point {
        if self.is_identity() {
            return p;
        }
        self.turn(p, -self.yaw)
    }

    /// World heading of a map-frame heading, wrapped to (−π, π].
    pub fn heading_to_world(&self, h: f64) -> f64 {
        if self.is_identity() {
            return h;
        }
        wrap_angle(h + self.yaw)
    }

    /// Map-frame heading of a world heading, wrapped to (−π, π].
    pub fn heading_to_map(&self, h: f64) -> f64 {
        if self.is_identity() {
            return h;
        }
        wrap_angle(h - self.yaw)
    }

    /// [`Frame::to_world`] on `[x, y]` pairs.
    pub fn pairs_to_world(&self, pts: &mut [[f64; 2]]) {
        for p in pts {
            let w = self.to_world(Point::new(p[0], p[1]));
            *p = [w.x, w.y];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_i64_is_floor_then_cast_everywhere() {
        // The oracle is std's own floor and saturating cast, over the edges (zeros,
        // halves, integers, the i64 range's ends, infinities, NaN) and a sweep of
        // random bit patterns (every exponent).
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.5,
            -1.5,
            2.0 - f64::EPSILON,
            -1e-300,
            1e-300,
            4503599627370495.5,
            -4503599627370495.5,
            9007199254740993.0,
            9.223372036854775e18,
            9.3e18,
            -9.223372036854776e18,
            -9.3e18,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let mut state = 0x9e3779b97f4a7c15u64;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            xs.push(f64::from_bits(state));
            xs.push((state >> 11) as f64 / 1e12 - 4e3); // map-sized coordinates
        }
        for x in xs {
            assert_eq!(
                floor_i64(x),
                x.floor() as i64,
                "x = {x:e} ({:#x})",
                x.to_bits()
            );
        }
    }

    #[test]
    fn smoothness_of_a_right_angle_is_pi_squared_over_four() {
        // Unit legs, outside angle π/2: k = 2 (π/2) / 2, s = k².
        let p = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
        ];
        let want = std::f64::consts::FRAC_PI_2.powi(2);
        assert!((smoothness(&p) - want).abs() < 1e-12);
        // Straight and repeated points add nothing.
        let q = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(2.0, 0.0),
        ];
        assert_eq!(smoothness(&q), 0.0);
    }

    #[test]
    fn length_of_right_angle() {
        let pts = [
            Point::new(0.0, 0.0),
            Point::new(3.0, 0.0),
            Point::new(3.0, 4.0),
        ];
        assert_eq!(path_length(&pts), 7.0);
    }

    #[test]
    fn line_distance_is_perpendicular() {
        let d = line_distance(
            &Point::new(5.0, 2.0),
            &Point::new(0.0, 0.0),
            &Point::new(1.0, 0.0),
        );
        assert_eq!(d, 2.0);
    }

    #[test]
    fn segment_distance_clamps() {
        let (d, s) = segment_distance(
            &Point::new(-3.0, 4.0),
            &Point::new(0.0, 0.0),
            &Point::new(1.0, 0.0),
        );
        assert_eq!((d, s), (5.0, 0.0));
    }

    #[test]
    fn frame_turns_about_the_pivot() {
        let f = Frame {
            pivot: Point::new(1.0, 2.0),
            yaw: std::f64::consts::FRAC_PI_2,
        };
        // A quarter turn maps the map's +x axis onto the world's +y axis.
        let w = f.to_world(Point::new(3.0, 2.0));
        assert!((w - Point::new(1.0, 4.0)).norm() < 1e-12, "{w}");
        let back = f.to_map(w);
        assert!((back - Point::new(3.0, 2.0)).norm() < 1e-12);
        assert!(
            (f.heading_to_world(std::f64::consts::FRAC_PI_2) - std::f64::consts::PI).abs() < 1e-12
        );
        let id = Frame::default();
        let p = Point::new(0.1, 0.7);
        assert_eq!(id.to_world(p), p);
    }
}
