//! The typed head of an experiment's results: the setup every journaled record carries
//! (`setup`) and the document `experiment.json` opens with. The tables read these fields
//! by name; the JSON is made from them only where it is written.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::Identity;
use crate::robot::Robot;
use crate::safety::SafetyParams;
use crate::track::{Controller, Harness, HeadingMode};
use crate::world::MapSemantics;

/// The `robot` object: the robot plus the heading mode it drives with (the key the
/// contract has always had).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotSetup {
    /// Footprint and limits (`length`, `width`, `max_speed`, …).
    #[serde(flatten)]
    pub robot: Robot,
    /// How the base turns while it drives.
    pub heading: HeadingMode,
}

/// The `controller` object: the tracker's parameters and the harness settings in one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerSetup {
    /// The tracker.
    #[serde(flatten)]
    pub controller: Controller,
    /// Step, stall detection and time limit.
    #[serde(flatten)]
    pub harness: Harness,
}

/// What an experiment drove: robot, controller and the safety requirement (`null` for
/// the paper's pipeline). Journaled with every record under `setup`, so `merge` can put
/// it back into the tables' header.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Setup {
    /// The robot and its heading mode.
    pub robot: RobotSetup,
    /// The controller and harness.
    pub controller: ControllerSetup,
    /// The safety pipeline's parameters, when it ran.
    pub safety: Option<SafetyParams>,
}

impl Setup {
    /// The setup of a run of `controller` (with `harness`) on `robot`.
    pub fn new(
        robot: &Robot,
        controller: &Controller,
        harness: &Harness,
        safety: Option<SafetyParams>,
    ) -> Self {
        Setup {
            robot: RobotSetup {
                robot: robot.clone(),
                heading: controller.heading,
            },
            controller: ControllerSetup {
                controller: *controller,
                harness: *harness,
            },
            safety,
        }
    }
}

/// The head of `experiment.json` (its `trials`, `summary`, `sim_summary` and
/// `comparison` are added when the tables are written).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExperimentMeta {
    /// The world's name.
    pub world: String,
    /// The experiment's seed.
    pub seed: u64,
    /// The command that made the results.
    pub command: String,
    /// Content hash of the world's map.
    pub world_hash: String,
    /// How the map's cells were read (absent in a merge, which has no map).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<MapSemantics>,
    /// The experiment's identity.
    pub experiment: Identity,
    /// The shard files a merge read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub merged_from: Option<Vec<PathBuf>>,
    /// `smoothpath X.Y.Z`.
    pub tool: String,
    /// The crate version.
    pub version: String,
    /// `smoothpath/experiment/vN`.
    pub schema: String,
    /// Robot, controller and safety (absent when merged records carry none).
    #[serde(flatten)]
    pub setup: Option<Setup>,
}

impl ExperimentMeta {
    /// The head of an experiment on `world` (named `world`) by `command`, with `setup`.
    pub fn new(world: String, command: String, identity: &Identity, setup: Option<Setup>) -> Self {
        ExperimentMeta {
            world,
            seed: identity.seed,
            command,
            world_hash: identity.world_hash.clone(),
            map: None,
            experiment: identity.clone(),
            merged_from: None,
            tool: crate::output::tool(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            schema: crate::output::schema("experiment"),
            setup,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_setup_keeps_the_keys_records_have_always_had() {
        // Without the angular limit (new since): the keys of every older record.
        let robot = Robot {
            max_angular_accel: None,
            ..Robot::default()
        };
        let s = Setup::new(&robot, &Controller::default(), &Harness::default(), None);
        let v = serde_json::to_value(&s).unwrap();
        let keys = |o: &serde_json::Value| -> Vec<String> {
            o.as_object().unwrap().keys().cloned().collect()
        };
        assert_eq!(keys(&v), ["controller", "robot", "safety"]);
        assert_eq!(
            keys(&v["robot"]),
            [
                "heading",
                "length",
                "max_accel",
                "max_speed",
                "max_turn_rate",
                "width"
            ]
        );
        // The controller's keys and the harness's, side by side.
        let mut want = keys(&serde_json::to_value(Controller::default()).unwrap());
        want.extend(keys(&serde_json::to_value(Harness::default()).unwrap()));
        want.sort();
        assert_eq!(keys(&v["controller"]), want);
        let back: Setup = serde_json::from_value(v).unwrap();
        assert_eq!(back, s);
    }
}
