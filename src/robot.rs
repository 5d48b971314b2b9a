//! The robot: its footprint (one [`Footprint`] for inflation, the safety checks,
//! physics and drawings) and its motion limits.

use serde::{Deserialize, Serialize};

use crate::footprint::Footprint;
use crate::params::{positive, ParamError};

/// Robot geometry and limits. Defaults: the paper's 0.5 m × 0.3 m robot.
///
/// In records a rectangle is written as its `length` and `width` (metres), beside the
/// limits.
#[derive(Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "RobotRecord", from = "RobotRecord")]
pub struct Robot {
    /// The outline about the rotation centre. Default the 0.5 m × 0.3 m rectangle
    /// (Section 3; its width is the paper's inflation width).
    pub footprint: Footprint,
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
            footprint: Footprint::default(),
            max_speed: 0.5,
            max_accel: 1.0,
            max_turn_rate: 2.0,
        }
    }
}

impl Robot {
    /// The default limits with `footprint`.
    pub fn with_footprint(footprint: Footprint) -> Self {
        Robot {
            footprint,
            ..Robot::default()
        }
    }

    /// Rejects a bad footprint and non-positive or non-finite limits.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.footprint.validate()?;
        positive("max_speed", self.max_speed)?;
        positive("max_accel", self.max_accel)?;
        positive("max_turn_rate", self.max_turn_rate)
    }
}

/// Written as it was when the robot was only a rectangle (`Robot { length, width, … }`):
/// an experiment's identity hashes this text (`experiment::params_hash`), so journals and
/// results written before the footprint type keep their identity.
impl std::fmt::Debug for Robot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("Robot");
        match &self.footprint {
            Footprint::Rectangle { length, width } => {
                d.field("length", length).field("width", width);
            }
        }
        d.field("max_speed", &self.max_speed)
            .field("max_accel", &self.max_accel)
            .field("max_turn_rate", &self.max_turn_rate)
            .finish()
    }
}

/// The robot as records write it: the rectangle's sizes beside the limits (the keys
/// records have always had).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct RobotRecord {
    length: f64,
    width: f64,
    max_speed: f64,
    max_accel: f64,
    max_turn_rate: f64,
}

impl From<Robot> for RobotRecord {
    fn from(r: Robot) -> Self {
        let (length, width) = r.footprint.extent();
        RobotRecord {
            length,
            width,
            max_speed: r.max_speed,
            max_accel: r.max_accel,
            max_turn_rate: r.max_turn_rate,
        }
    }
}

impl From<RobotRecord> for Robot {
    fn from(r: RobotRecord) -> Self {
        Robot {
            footprint: Footprint::rectangle(r.length, r.width),
            max_speed: r.max_speed,
            max_accel: r.max_accel,
            max_turn_rate: r.max_turn_rate,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rectangle_robot_reads_and_prints_as_it_always_has() {
        let r = Robot::default();
        // The text experiment identities are hashed from, before the footprint type.
        assert_eq!(
            format!("{r:?}"),
            "Robot { length: 0.5, width: 0.3, max_speed: 0.5, max_accel: 1.0, max_turn_rate: 2.0 }"
        );
        let json =
            r#"{"length":0.5,"width":0.3,"max_speed":0.5,"max_accel":1.0,"max_turn_rate":2.0}"#;
        assert_eq!(serde_json::to_string(&r).unwrap(), json);
        assert_eq!(serde_json::from_str::<Robot>(json).unwrap(), r);
    }
}
