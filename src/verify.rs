//! The safety verdict for the controller that drives: the tracker's run along a planned
//! path is predicted on the kinematic model (the same tracker code, limits, step and stop
//! rules as physics), and the footprint's clearance along that predicted motion is
//! *proven* to stay above the requirement, continuously between the predicted poses.
//!
//! Why the bound holds between poses: within one control period the body moves with a
//! constant velocity and turn rate, so its pose is the linear interpolation of the two
//! end poses. The footprint's signed clearance is 1-Lipschitz in translation and
//! R-Lipschitz in rotation (R the circumscribed radius), so over a step of length d and
//! rotation Δθ it is at least min(c₀, c₁) − (d + R·|Δθ|) / 2. Steps whose bound falls
//! short are bisected with exact queries until proven or below 0.1 mm of motion. The end
//! values are exact f64 rectangle distances, or the distance field's lower bound minus R
//! where that already clears the requirement by 5 cm.
//!
//! What it does not cover: the gap between the kinematic model and rapier (f32, the
//! solver); that gap is measured in every experiment (`prediction_gap`) and covered by
//! `margin`.

use serde::{Deserialize, Serialize};

use crate::collision::FootprintChecker;
use crate::geom::Point;
use crate::params::{non_negative, ParamError};
use crate::robot::Robot;
use crate::track::kinematic::{predict_route, PredictError};
use crate::track::{Controller, Harness, Route};

/// The controller whose run a safety plan must survive, and the margin left for the gap
/// between its kinematic prediction and physics.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveModel {
    /// The robot (limits and footprint).
    pub robot: Robot,
    /// The tracker that will drive.
    pub controller: Controller,
    /// Step, stall and time-limit settings.
    pub harness: Harness,
    /// Extra clearance the prediction must prove beyond D_s, metres. Default 0.005 (the
    /// largest |physics − prediction| clearance gap measured is below 1 mm; see README).
    pub margin: f64,
}

impl DriveModel {
    /// The default tracker and harness for `robot`, with the default margin.
    pub fn new(robot: Robot) -> Self {
        DriveModel {
            robot,
            controller: Controller::default(),
            harness: Harness::default(),
            margin: 0.005,
        }
    }

    /// Checks every part.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.robot.validate()?;
        self.controller.validate()?;
        self.harness.validate()?;
        non_negative("prediction_margin", self.margin)
    }
}

/// What the prediction of one path showed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Smallest footprint clearance at the predicted poses, metres (exact).
    pub predicted_min_clearance: f64,
    /// Proven lower bound of the clearance over the whole predicted motion, metres.
    pub proven_clearance: f64,
    /// Pose `[x, y, θ]` of the smallest predicted clearance.
    pub predicted_min_pose: [f64; 3],
    /// Largest predicted distance from the robot's centre to the path, metres.
    pub predicted_max_tracking_error: f64,
    /// The predicted run reached the goal.
    pub predicted_reached_goal: bool,
    /// Predicted steps.
    pub predicted_steps: usize,
}

impl Verdict {
    /// Whether the run reaches the goal and is proven to keep `required`.
    pub fn holds(&self, required: f64) -> bool {
        self.predicted_reached_goal && self.proven_clearance >= required
    }
}

/// Predicts `model`'s run along `path` and bounds the footprint's clearance over it.
pub fn verify_path(
    checker: &FootprintChecker,
    model: &DriveModel,
    path: &[Point],
    target: f64,
) -> Result<Verdict, PredictError> {
    verify_route(checker, model, &Route::new(path), target)
}

/// [`verify_path`] along a route that may carry planned headings.
pub fn verify_route(
    checker: &FootprintChecker,
    model: &DriveModel,
    route: &Route,
    target: f64,
) -> Result<Verdict, PredictError> {
    let run = predict_route(route, &model.robot, &model.controller, &model.harness)?;
    let mut min = (f64::INFINITY, [0.0; 3]);
    let mut proven = f64::INFINITY;
    let mut prev: Option<([f64; 3], f64)> = None;
    for q in &run.poses {
        let pose = [q[1], q[2], q[3]];
        // Exact wherever the pose could be the run's minimum or near the requirement.
        let skip = min.0;
        let (cb, exact) = checker.pose_bound(&pose, skip);
        if exact && cb < min.0 {
            min = (cb, pose);
        }
        proven = match prev {
            None => proven.min(cb),
            Some((pa, ca)) => proven.min(checker.prove_motion(&pa, &pose, ca, cb, target)),
        };
        prev = Some((pose, cb));
    }
    Ok(Verdict {
        predicted_min_clearance: min.0,
        proven_clearance: proven,
        predicted_min_pose: min.1,
        predicted_max_tracking_error: run.max_tracking_error,
        predicted_reached_goal: run.reached_goal(),
        predicted_steps: run.poses.len().saturating_sub(1),
    })
}
