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
#[serde(into = "RobotRecord", try_from = "RobotRecord")]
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
    /// Angular acceleration limit, rad/s² (Nav2 RPP's `max_angular_accel`): the turn
    /// rate changes by at most this × dt a step, in the tracker, the prediction and
    /// physics alike. Default Nav2's 3.2, since a real base cannot jump its turn rate;
    /// `None` is no limit (the behaviour before the limit existed, and what a record
    /// without the key means).
    pub max_angular_accel: Option<f64>,
}

impl Default for Robot {
    fn default() -> Self {
        Robot {
            footprint: Footprint::default(),
            max_speed: 0.5,
            max_accel: 1.0,
            max_turn_rate: 2.0,
            max_angular_accel: Some(crate::nav2::NAV2_MAX_ANGULAR_ACCEL),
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
        crate::params::positive_at_most(
            "max_angular_accel",
            self.max_angular_accel,
            MAX_ANGULAR_ACCEL,
            "must be at most 1e4 rad/s² (None, or --no-max-angular-accel, for no limit)",
        )?;
        positive("max_turn_rate", self.max_turn_rate)
    }

    /// The turn rate `omega` a base turning at `current` can reach in one period `dt`:
    /// within the turn-rate limit and, when set, the angular acceleration limit. The
    /// tracker asks for it and the step loop enforces it, so the prediction and physics
    /// apply the very same numbers.
    pub fn reachable_turn_rate(&self, current: f64, omega: f64, dt: f64) -> f64 {
        let w = omega.clamp(-self.max_turn_rate, self.max_turn_rate);
        match self.max_angular_accel {
            Some(a) => w.clamp(current - a * dt, current + a * dt),
            None => w,
        }
    }
}

/// Largest angular acceleration limit accepted, rad/s² (a step of 0.1 s then changes
/// the turn rate by 10³ rad/s: beyond it the limit is no limit).
pub const MAX_ANGULAR_ACCEL: f64 = 1e4;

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
            other => {
                d.field("footprint", other);
            }
        }
        d.field("max_speed", &self.max_speed)
            .field("max_accel", &self.max_accel)
            .field("max_turn_rate", &self.max_turn_rate);
        // Only when set: identities hashed before the limit existed stay as they were.
        if let Some(a) = &self.max_angular_accel {
            d.field("max_angular_accel", a);
        }
        d.finish()
    }
}

/// The robot as records write it: the footprint's extent along and across the heading
/// beside the limits (the keys records have always had), and for a footprint other than
/// the centred rectangle its vertices (`footprint`, robot frame, metres) or its radius
/// (`robot_radius`), Nav2's names.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct RobotRecord {
    length: f64,
    width: f64,
    max_speed: f64,
    max_accel: f64,
    max_turn_rate: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_angular_accel: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    footprint: Option<Vec<[f64; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    robot_radius: Option<f64>,
}

impl From<Robot> for RobotRecord {
    fn from(r: Robot) -> Self {
        let (length, width) = r.footprint.extent();
        let (footprint, robot_radius) = match &r.footprint {
            Footprint::Rectangle { .. } => (None, None),
            Footprint::Polygon(v) => (Some(v.iter().map(|p| [p.x, p.y]).collect()), None),
            Footprint::Compound(c) => {
                (Some(c.outline().iter().map(|p| [p.x, p.y]).collect()), None)
            }
            Footprint::Circle { radius } => (None, Some(*radius)),
        };
        RobotRecord {
            length,
            width,
            max_speed: r.max_speed,
            max_accel: r.max_accel,
            max_turn_rate: r.max_turn_rate,
            max_angular_accel: r.max_angular_accel,
            footprint,
            robot_radius,
        }
    }
}

impl TryFrom<RobotRecord> for Robot {
    type Error = ParamError;

    fn try_from(r: RobotRecord) -> Result<Self, ParamError> {
        let footprint = match (r.footprint, r.robot_radius) {
            (Some(v), _) => {
                let pts: Vec<crate::geom::Point> = v
                    .iter()
                    .map(|p| crate::geom::Point::new(p[0], p[1]))
                    .collect();
                Footprint::polygon(&pts)?
            }
            (None, Some(radius)) => Footprint::circle(radius),
            (None, None) => Footprint::rectangle(r.length, r.width),
        };
        Ok(Robot {
            footprint,
            max_speed: r.max_speed,
            max_accel: r.max_accel,
            max_turn_rate: r.max_turn_rate,
            max_angular_accel: r.max_angular_accel,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rectangle_robot_reads_and_prints_as_it_always_has() {
        // Without the angular limit: the text identities hashed before the limit existed.
        let r = Robot {
            max_angular_accel: None,
            ..Robot::default()
        };
        assert_eq!(
            format!("{r:?}"),
            "Robot { length: 0.5, width: 0.3, max_speed: 0.5, max_accel: 1.0, max_turn_rate: 2.0 }"
        );
        let json =
            r#"{"length":0.5,"width":0.3,"max_speed":0.5,"max_accel":1.0,"max_turn_rate":2.0}"#;
        assert_eq!(serde_json::to_string(&r).unwrap(), json);
        // A record written before the limit existed was driven without one.
        assert_eq!(serde_json::from_str::<Robot>(json).unwrap(), r);
        // The default carries Nav2's limit, in its identity and its record.
        let d = Robot::default();
        assert!(format!("{d:?}").ends_with("max_turn_rate: 2.0, max_angular_accel: 3.2 }"));
        let json = serde_json::to_string(&d).unwrap();
        assert!(
            json.ends_with(r#""max_turn_rate":2.0,"max_angular_accel":3.2}"#),
            "{json}"
        );
        assert_eq!(serde_json::from_str::<Robot>(&json).unwrap(), d);
    }

    #[test]
    fn other_shapes_add_their_nav2_keys_and_read_back() {
        use crate::geom::Point;
        let v = [[0.4, 0.2], [-0.2, 0.2], [-0.2, -0.2], [0.4, -0.2]];
        let pts: Vec<Point> = v.iter().map(|p| Point::new(p[0], p[1])).collect();
        let poly = Robot::with_footprint(Footprint::polygon(&pts).unwrap());
        let json = serde_json::to_value(&poly).unwrap();
        assert_eq!(json["footprint"], serde_json::json!(v));
        assert!((json["length"].as_f64().unwrap() - 0.6).abs() < 1e-15);
        assert_eq!(json["width"], 0.4);
        assert_eq!(serde_json::from_value::<Robot>(json).unwrap(), poly);
        let round = Robot::with_footprint(Footprint::circle(0.22));
        let json = serde_json::to_value(&round).unwrap();
        assert_eq!(json["robot_radius"], 0.22);
        assert_eq!(serde_json::from_value::<Robot>(json).unwrap(), round);
        // A record whose polygon is bad is refused on reading, naming the vertex.
        let bad = r#"{"length":1,"width":1,"max_speed":0.5,"max_accel":1,"max_turn_rate":2,"footprint":[[0,0],[1,0],[0,0]]}"#;
        let e = serde_json::from_str::<Robot>(bad).unwrap_err().to_string();
        assert!(e.contains("vertex 2"), "{e}");
        assert!(format!("{poly:?}").contains("Polygon"));
    }
}
