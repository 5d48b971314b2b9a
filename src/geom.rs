//! Plane geometry in metres: points, polylines and their lengths.

use nalgebra::{Point2, Vector2};

/// A point in the world frame, metres.
pub type Point = Point2<f64>;
/// A displacement in the world frame, metres.
pub type Vector = Vector2<f64>;

/// Total length of a polyline (Eq. 5 summed over consecutive points), metres.
pub fn path_length(points: &[Point]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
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

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
