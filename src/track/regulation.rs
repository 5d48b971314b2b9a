//! Regulation rules as small pure functions on plain numbers (as in Nav2's regulated pure
//! pursuit), each unit-testable on its own.

use crate::geom::{wrap_angle, Point, Vector};

/// Discrete curvature at `b`: turning angle over the mean of the adjacent leg lengths.
pub fn turn_curvature(a: &Point, b: &Point, c: &Point) -> f64 {
    let (u, v) = (b - a, c - b);
    let angle = (u.x * v.y - u.y * v.x).atan2(u.dot(&v)).abs();
    let mean = 0.5 * (u.norm() + v.norm());
    if mean > 0.0 {
        angle / mean
    } else {
        0.0
    }
}

/// Speed allowed on curvature κ: the heading must keep up (v ≤ ω_max / κ, tangent mode
/// only) and the lateral acceleration v² κ must stay within `a_max`.
pub fn curvature_speed_limit(kappa: f64, max_turn_rate: Option<f64>, max_accel: f64) -> f64 {
    if kappa <= 1e-9 {
        return f64::INFINITY;
    }
    let lateral = (max_accel / kappa).sqrt();
    max_turn_rate.map_or(lateral, |w| lateral.min(w / kappa))
}

/// Highest speed now from which `v_then` can still be reached `distance` ahead by braking
/// at `max_accel`.
pub fn braking_speed_limit(v_then: f64, distance: f64, max_accel: f64) -> f64 {
    (v_then * v_then + 2.0 * max_accel * distance.max(0.0)).sqrt()
}

/// Speed factor for a heading error: 1 up to `start`, falling linearly to 0 at `stop`.
pub fn heading_speed_scale(error: f64, start: f64, stop: f64) -> f64 {
    if error <= start {
        1.0
    } else if error >= stop {
        0.0
    } else {
        (stop - error) / (stop - start)
    }
}

/// Limits the change of a velocity command to `max_accel · dt`.
pub fn limit_accel(current: Vector, desired: Vector, max_accel: f64, dt: f64) -> Vector {
    let dv = desired - current;
    let max = max_accel * dt;
    if dv.norm() > max {
        current + dv * (max / dv.norm())
    } else {
        desired
    }
}

/// Turn-rate command toward `target` heading, saturated at `max_rate`.
pub fn heading_rate(theta: f64, target: f64, gain: f64, max_rate: f64) -> f64 {
    (gain * wrap_angle(target - theta)).clamp(-max_rate, max_rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curvature_limit_respects_turn_rate() {
        let v = curvature_speed_limit(4.0, Some(2.0), 1.0);
        assert!((v - 0.5).abs() < 1e-12);
        assert!(curvature_speed_limit(0.0, Some(2.0), 1.0).is_infinite());
    }

    #[test]
    fn braking_limit_reaches_target() {
        assert!((braking_speed_limit(0.0, 0.125, 1.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn accel_limit_clamps() {
        let v = limit_accel(Vector::zeros(), Vector::new(1.0, 0.0), 1.0, 0.01);
        assert!((v.x - 0.01).abs() < 1e-15);
    }

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }
}
