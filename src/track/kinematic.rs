//! A kinematic model of the holonomic base: the commanded velocity and turn rate are
//! integrated exactly for one period (what rapier does to an unobstructed body whose
//! velocities are set each step), in f64. The tracker runs on it without physics.

use super::{drive, start_heading, Command, Controller, Harness, Outcome, Plant, State, TrackPath};
use crate::geom::{Point, Vector};
use crate::robot::Robot;

/// The integrator's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematic {
    state: State,
    dt: f64,
}

impl Kinematic {
    /// At rest at `position` with heading `theta`.
    pub fn new(position: Point, theta: f64, dt: f64) -> Self {
        Kinematic {
            state: State {
                position,
                theta,
                velocity: Vector::zeros(),
            },
            dt,
        }
    }
}

impl Plant for Kinematic {
    fn state(&self) -> State {
        self.state
    }

    fn step(&mut self, cmd: &Command) {
        self.state.position += cmd.velocity * self.dt;
        self.state.theta = super::wrap_angle(self.state.theta + cmd.omega * self.dt);
        self.state.velocity = cmd.velocity;
    }
}

/// A predicted run: every pose and the outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// `[t, x, y, θ]` at every step, the start included.
    pub poses: Vec<[f64; 4]>,
    /// Commanded turn rate and velocity of every step (`[vx, vy, ω]`).
    pub commands: Vec<[f64; 3]>,
    /// Largest distance from the centre to the path, metres.
    pub max_tracking_error: f64,
    /// How the run ended.
    pub outcome: Outcome,
}

impl Prediction {
    /// Whether the goal was reached.
    pub fn reached_goal(&self) -> bool {
        matches!(self.outcome, Outcome::Reached(_))
    }
}

/// Why a prediction could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PredictError {
    /// The path has no points or a non-finite one.
    #[error("the path to follow is empty or has a non-finite point")]
    BadPath,
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] crate::params::ParamError),
}

/// Predicts the run of `controller` along `path` on the kinematic model.
pub fn predict(
    path: &[Point],
    robot: &Robot,
    controller: &Controller,
    harness: &Harness,
) -> Result<Prediction, PredictError> {
    robot.validate()?;
    controller.validate()?;
    harness.validate()?;
    if path.is_empty() || path.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
        return Err(PredictError::BadPath);
    }
    let track = TrackPath::new(path);
    let mut plant = Kinematic::new(track.points()[0], start_heading(&track), harness.dt);
    let mut poses = Vec::new();
    let mut max_err = 0.0f64;
    let dt = harness.dt;
    let outcome = drive(
        &mut plant,
        controller,
        robot,
        harness,
        &track,
        |_, k, st, err| {
            poses.push([k as f64 * dt, st.position.x, st.position.y, st.theta]);
            max_err = max_err.max(err);
        },
    );
    let commands = poses
        .windows(2)
        .map(|w| {
            [
                (w[1][1] - w[0][1]) / dt,
                (w[1][2] - w[0][2]) / dt,
                super::wrap_angle(w[1][3] - w[0][3]) / dt,
            ]
        })
        .collect();
    Ok(Prediction {
        poses,
        commands,
        max_tracking_error: max_err,
        outcome,
    })
}
