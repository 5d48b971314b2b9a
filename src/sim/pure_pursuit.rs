//! Path tracking for a holonomic base: monotonic progress, a lookahead point, tangent
//! feed-forward with lateral correction, and speed regulation by curvature, braking
//! distance and distance to goal. The rules are small pure functions (as in Nav2's
//! regulated pure pursuit); the controller *returns* a command, it never moves the body.

use serde::{Deserialize, Serialize};

use crate::geom::{Point, Vector};

/// Steering law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Steering {
    /// Follow the path tangent at the progress point plus a lateral correction toward
    /// the path (default; tracks tightly, no corner cutting).
    Tangent,
    /// Classic pure pursuit: head for the lookahead point (cuts corners by about L² / 8R).
    PurePursuit,
}

/// Controller parameters; `Default` holds the documented defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Steering law. Default tangent.
    pub steering: Steering,
    /// Lookahead distance L, metres. Default 0.5.
    pub lookahead: f64,
    /// Extra lookahead per m/s of speed, seconds (0 = fixed L). Default 0.
    pub lookahead_time: f64,
    /// Lateral correction gain, 1/s. Default 4.
    pub lateral_gain: f64,
    /// Heading gain, 1/s. Default 6.
    pub heading_gain: f64,
    /// Cap on the heading preview distance v / heading_gain, metres. Default 0.1 (above
    /// 0.5 m/s / 6 per s, so inactive at the default limits; the safety checks cover
    /// headings up to this far ahead and behind).
    pub heading_preview: f64,
    /// Heading error (rad) above which the speed is scaled down (tangent mode). Default 0.05.
    pub align_start: f64,
    /// Heading error (rad) at which translation stops and the robot turns in place.
    /// Default 0.2.
    pub align_stop: f64,
    /// Goal tolerance, metres. Default 0.05.
    pub goal_tolerance: f64,
    /// Lowest speed the curvature limit may ask for, m/s. Default 0.02.
    pub creep_speed: f64,
    /// Time step, seconds. Default 0.01.
    pub dt: f64,
    /// A run making less than 1 cm of progress for this long ends as stalled, s. Default 2.
    pub stall_time: f64,
    /// Time limit = this × path length / max speed + `time_margin`. Default 2.
    pub time_factor: f64,
    /// See `time_factor`, seconds. Default 10.
    pub time_margin: f64,
}

impl Default for Controller {
    fn default() -> Self {
        Controller {
            steering: Steering::Tangent,
            lookahead: 0.5,
            lookahead_time: 0.0,
            lateral_gain: 4.0,
            heading_gain: 6.0,
            heading_preview: 0.1,
            align_start: 0.05,
            align_stop: 0.2,
            goal_tolerance: 0.05,
            creep_speed: 0.02,
            dt: 0.01,
            stall_time: 2.0,
            time_factor: 2.0,
            time_margin: 10.0,
        }
    }
}

/// A polyline with arc length and discrete curvature, for tracking.
#[derive(Clone, Debug)]
pub struct TrackPath {
    pts: Vec<Point>,
    s: Vec<f64>,
    kappa: Vec<f64>,
}

impl TrackPath {
    /// Builds the tracking path; consecutive duplicate points are dropped.
    pub fn new(points: &[Point]) -> Self {
        let mut pts: Vec<Point> = Vec::with_capacity(points.len());
        for p in points {
            if pts.last().is_none_or(|q| (p - q).norm() > 1e-9) {
                pts.push(*p);
            }
        }
        let mut s = vec![0.0; pts.len()];
        for k in 1..pts.len() {
            s[k] = s[k - 1] + (pts[k] - pts[k - 1]).norm();
        }
        let mut kappa = vec![0.0; pts.len()];
        for k in 1..pts.len().saturating_sub(1) {
            kappa[k] = turn_curvature(&pts[k - 1], &pts[k], &pts[k + 1]);
        }
        TrackPath { pts, s, kappa }
    }

    /// Total length, metres.
    pub fn length(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    /// Points.
    pub fn points(&self) -> &[Point] {
        &self.pts
    }

    fn segment_at(&self, s: f64) -> usize {
        let k = self.s.partition_point(|&x| x <= s);
        k.saturating_sub(1).min(self.pts.len().saturating_sub(2))
    }

    /// Point at arc length `s` (clamped).
    pub fn point_at(&self, s: f64) -> Point {
        if self.pts.len() == 1 {
            return self.pts[0];
        }
        let s = s.clamp(0.0, self.length());
        let k = self.segment_at(s);
        let len = self.s[k + 1] - self.s[k];
        let f = if len > 0.0 {
            (s - self.s[k]) / len
        } else {
            0.0
        };
        self.pts[k] + (self.pts[k + 1] - self.pts[k]) * f
    }

    /// Unit tangent at arc length `s`.
    pub fn tangent_at(&self, s: f64) -> Vector {
        if self.pts.len() < 2 {
            return Vector::x();
        }
        let k = self.segment_at(s.clamp(0.0, self.length()));
        (self.pts[k + 1] - self.pts[k]).normalize()
    }

    /// Direction of travel over the stretch [s, s + ds]: robust to the tiny legs that
    /// clustered control points leave behind (the segment tangent when the chord vanishes).
    /// It lies within the range of the leg headings of that stretch.
    pub fn direction_over(&self, s: f64, ds: f64) -> Vector {
        let chord = self.point_at(s + ds) - self.point_at(s);
        if chord.norm() > 0.25 * ds {
            chord.normalize()
        } else {
            self.tangent_at(s)
        }
    }

    /// Closest point to `p` with arc length in [s0, s1]: (arc length, distance).
    pub fn project(&self, p: &Point, s0: f64, s1: f64) -> (f64, f64) {
        if self.pts.len() < 2 {
            return (0.0, (p - self.pts[0]).norm());
        }
        let (k0, k1) = (self.segment_at(s0), self.segment_at(s1));
        let mut best = (s0, f64::INFINITY);
        for k in k0..=k1 {
            let (d, f) = crate::geom::segment_distance(p, &self.pts[k], &self.pts[k + 1]);
            let s = (self.s[k] + f * (self.s[k + 1] - self.s[k])).clamp(s0, s1);
            let d = if s == self.s[k] + f * (self.s[k + 1] - self.s[k]) {
                d
            } else {
                (p - self.point_at(s)).norm()
            };
            if d < best.1 {
                best = (s, d);
            }
        }
        best
    }

    /// Vertices with arc length in [s0, s1] as (arc length, curvature).
    pub fn curvatures(&self, s0: f64, s1: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let k0 = self.s.partition_point(|&x| x < s0);
        self.s[k0..]
            .iter()
            .zip(&self.kappa[k0..])
            .take_while(move |(s, _)| **s <= s1)
            .map(|(s, k)| (*s, *k))
    }
}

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

/// Lookahead distance at speed `v`.
pub fn lookahead_distance(c: &Controller, v: f64) -> f64 {
    c.lookahead + c.lookahead_time * v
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
    fn projection_is_windowed() {
        // A hairpin: the window keeps progress on the first leg.
        let p = TrackPath::new(&[
            Point::new(0.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(2.0, 0.2),
            Point::new(0.0, 0.2),
        ]);
        let (s, _) = p.project(&Point::new(0.5, 0.15), 0.0, 1.0);
        assert!((s - 0.5).abs() < 1e-12);
        let (s, _) = p.project(&Point::new(0.5, 0.15), 0.0, p.length());
        assert!(s > 2.0);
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
