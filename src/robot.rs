//! The robot: one description of the rectangular footprint and the motion limits, used
//! by inflation (its width), the safety checks (its footprint) and physics (both).

use serde::{Deserialize, Serialize};

use crate::geom::Point;
use crate::params::{positive, size, ParamError};

/// Robot geometry and limits. Defaults: the paper's 0.5 m × 0.3 m robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Robot {
    /// Length along the heading, metres. Default 0.5 (Section 3).
    pub length: f64,
    /// Width across the heading, metres. Default 0.3 (Section 3, the inflation width).
    pub width: f64,
    /// Speed limit, m/s. Default 0.5.
    pub max_speed: f64,
    /// Acceleration limit (linear, any direction), m/s². Default 1.
    pub max_accel: f64,
    /// Turn-rate limit, rad/s. Default 2.
    pub max_turn_rate: f64,
}

impl Default for Robot {
    fn default() -> Self {
        Robot {
            length: 0.5,
            width: 0.3,
            max_speed: 0.5,
            max_accel: 1.0,
            max_turn_rate: 2.0,
        }
    }
}

impl Robot {
    /// Rejects non-positive or non-finite sizes and limits.
    pub fn validate(&self) -> Result<(), ParamError> {
        size("robot_length", self.length)?;
        size("robot_width", self.width)?;
        positive("max_speed", self.max_speed)?;
        positive("max_accel", self.max_accel)?;
        positive("max_turn_rate", self.max_turn_rate)
    }

    /// Half extents (along, across) the heading, metres.
    pub fn half_extents(&self) -> (f64, f64) {
        (self.length / 2.0, self.width / 2.0)
    }

    /// Radius of the inscribed circle (half the shorter side), metres.
    pub fn inscribed_radius(&self) -> f64 {
        self.length.min(self.width) / 2.0
    }

    /// Radius of the circumscribed circle, metres.
    pub fn circumscribed_radius(&self) -> f64 {
        0.5 * self.length.hypot(self.width)
    }

    /// Corners of the footprint at pose (x, y, θ), counter-clockwise.
    pub fn corners(&self, x: f64, y: f64, theta: f64) -> [Point; 4] {
        let (hx, hy) = self.half_extents();
        let (s, c) = theta.sin_cos();
        let at = |u: f64, v: f64| Point::new(x + c * u - s * v, y + s * u + c * v);
        [at(hx, hy), at(-hx, hy), at(-hx, -hy), at(hx, -hy)]
    }
}
