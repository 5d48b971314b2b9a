//! Path tracking as a pure unit: a [`Tracker`] maps (state, progress) to a velocity
//! command, and [`drive`] runs the loop observe → command → step → record on any
//! [`Plant`] — the rapier2d body of [`crate::sim`] or the [`kinematic`] model, so the
//! same tracker code drives physics and a fast prediction.
//!
//! ```
//! use smoothpath::geom::Point;
//! use smoothpath::robot::Robot;
//! use smoothpath::track::{kinematic, Controller, Harness};
//!
//! let path = [Point::new(0.0, 0.0), Point::new(2.0, 0.0)];
//! let run = kinematic::predict(&path, &Robot::default(), &Controller::default(), &Harness::default()).unwrap();
//! assert!(run.reached_goal());
//! ```

mod controller;
pub mod kinematic;
mod path;
mod regulation;
pub mod smoothness;

pub use controller::{
    pursuit_curvature, Controller, HeadingMode, Steering, DEFAULT_SMOOTHING_TIME,
    MAX_SMOOTHING_TIME,
};
pub use path::TrackPath;
pub use regulation::{
    braking_speed_limit, curvature_speed_limit, heading_rate, heading_speed_scale, limit_accel,
    turn_curvature,
};

pub use crate::geom::wrap_angle;

use serde::{Deserialize, Serialize};

use crate::geom::{Point, Vector};
use crate::params::{positive, ParamError};
use crate::robot::Robot;

/// Largest planned heading accepted, in radians (±10⁴, about 1 600 turns): a heading
/// is an angle, and beyond this the f32 physics would round it to noise or infinity.
pub const MAX_HEADING: f64 = 1e4;

/// A path to follow: its points and, optionally, the planned heading of the leg leaving
/// each point (an SE(2) plan; see [`HeadingMode::Planned`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Route<'a> {
    /// Points, metres.
    pub points: &'a [Point],
    /// One heading per point, radians, or `None` (the heading follows the tangent).
    pub headings: Option<&'a [f64]>,
}

impl<'a> From<&'a [Point]> for Route<'a> {
    fn from(points: &'a [Point]) -> Self {
        Route::new(points)
    }
}

impl<'a> From<&'a Vec<Point>> for Route<'a> {
    fn from(points: &'a Vec<Point>) -> Self {
        Route::new(points)
    }
}

impl<'a, const N: usize> From<&'a [Point; N]> for Route<'a> {
    fn from(points: &'a [Point; N]) -> Self {
        Route::new(points)
    }
}

impl<'a> From<&Route<'a>> for Route<'a> {
    fn from(route: &Route<'a>) -> Self {
        *route
    }
}

impl<'a> Route<'a> {
    /// A route without planned headings.
    pub fn new(points: &'a [Point]) -> Self {
        Route {
            points,
            headings: None,
        }
    }

    /// A route with planned headings.
    pub fn with_headings(points: &'a [Point], headings: &'a [f64]) -> Self {
        Route {
            points,
            headings: Some(headings),
        }
    }

    /// Index of the first heading that is missing or not finite, if any: a route's
    /// headings must match its points one for one.
    pub fn bad_heading(&self) -> Option<usize> {
        let h = self.headings?;
        if h.len() != self.points.len() {
            return Some(h.len().min(self.points.len()));
        }
        h.iter()
            .position(|x| !(x.is_finite() && x.abs() <= MAX_HEADING))
    }

    /// The route as the tracker sees it.
    pub fn track(&self) -> TrackPath {
        match self.headings {
            Some(h) => TrackPath::with_headings(self.points, h),
            None => TrackPath::new(self.points),
        }
    }
}

/// The robot's pose and velocity as observed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Position, metres.
    pub position: Point,
    /// Heading of the long axis, radians.
    pub theta: f64,
    /// Linear velocity (world frame), m/s.
    pub velocity: Vector,
    /// Turn rate, rad/s (what an angular acceleration limit starts from).
    pub omega: f64,
    /// Linear velocity one control period before (world frame, m/s; zero at the start):
    /// with the velocity, the acceleration a jerk limit starts from.
    pub previous_velocity: Vector,
}

/// A velocity command: world-frame linear velocity and turn rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Linear velocity, m/s.
    pub velocity: Vector,
    /// Turn rate, rad/s.
    pub omega: f64,
}

/// What a tracker needs besides the state: the robot's limits, the step and the start
/// heading (for fixed-heading mode).
#[derive(Clone, Copy, Debug)]
pub struct TrackContext<'a> {
    /// The robot (limits).
    pub robot: &'a Robot,
    /// Control period, seconds.
    pub dt: f64,
    /// Heading at the start, radians.
    pub theta0: f64,
}

/// A path tracker: returns a command, never moves a body.
pub trait Tracker {
    /// The command for state `st` at progress `s` (arc length) along `track`.
    fn command(&self, track: &TrackPath, st: &State, s: f64, ctx: &TrackContext) -> Command;
    /// Distance to the goal at which the run counts as arrived, metres.
    fn goal_tolerance(&self) -> f64;
    /// Lookahead at speed `v`, metres (the progress search window grows with it).
    fn lookahead(&self, v: f64) -> f64;
    /// Progress must be within this of the path's end for the goal to count, metres.
    fn finish_distance(&self) -> f64;
    /// The heading the robot starts `track` with, radians: [`start_heading`] unless the
    /// tracker holds a heading of its own.
    fn start_heading(&self, track: &TrackPath) -> f64 {
        start_heading(track)
    }
    /// How far along `track` progress may go from `s`, metres: a tracker that stops at
    /// the path's vertices keeps progress from jumping past the next one (at an acute
    /// corner the nearest point of the path is on the next leg before the robot arrives).
    fn progress_cap(&self, _track: &TrackPath, _s: f64) -> f64 {
        f64::INFINITY
    }
}

/// Something the tracker can drive: it reports its state and executes one command for
/// one control period.
pub trait Plant {
    /// The current state.
    fn state(&self) -> State;
    /// Applies `cmd` and advances one period.
    fn step(&mut self, cmd: &Command);
}

/// Loop settings, apart from the tracker: step, stall detection and time limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Harness {
    /// Time step, seconds. Default 0.01.
    pub dt: f64,
    /// A run making less than 1 cm of progress for this long ends as stalled, s. Default 2.
    pub stall_time: f64,
    /// Time limit = this × (path length / max speed + the time for the stops of a
    /// planned-heading path) + `time_margin`. Default 2.
    pub time_factor: f64,
    /// See `time_factor`, seconds. Default 10.
    pub time_margin: f64,
}

impl Default for Harness {
    fn default() -> Self {
        Harness {
            dt: 0.01,
            stall_time: 2.0,
            time_factor: 2.0,
            time_margin: 10.0,
        }
    }
}

/// Smallest control period, seconds (0.1 ms: 10 kHz, beyond any base's controller).
pub const MIN_DT: f64 = 1e-4;

/// Largest control period, seconds (0.1 s: 10 Hz, the slowest a tracker is run at).
pub const MAX_DT: f64 = 0.1;

impl Harness {
    /// Rejects non-positive settings and steps outside [`MIN_DT`]–[`MAX_DT`].
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.dt.is_finite() && (MIN_DT..=MAX_DT).contains(&self.dt)) {
            return Err(ParamError::new(
                "dt",
                self.dt,
                "must be 1e-4 to 0.1 s (a finer step only multiplies the steps of every run)",
            ));
        }
        positive("stall_time", self.stall_time)?;
        positive("time_factor", self.time_factor)?;
        positive("time_margin", self.time_margin)
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Within the goal tolerance at this time, seconds.
    Reached(f64),
    /// No progress for the stall time.
    Stalled,
    /// The time limit ran out.
    TimeLimit,
}

/// Start heading: the planned heading at the start, else the direction of the first leg.
pub fn start_heading(track: &TrackPath) -> f64 {
    if let Some(h) = track.heading_at(0.0) {
        h
    } else if track.points().len() > 1 {
        let t = track.tangent_at(0.0);
        t.y.atan2(t.x)
    } else {
        0.0
    }
}

/// Drives `plant` along `track` until it reaches the goal, stalls or runs out of time.
/// `record(plant, step, state, tracking_error)` is called for the start pose (step 0)
/// and after every step.
pub fn drive<P: Plant, T: Tracker + ?Sized>(
    plant: &mut P,
    tracker: &T,
    robot: &Robot,
    harness: &Harness,
    track: &TrackPath,
    record: impl FnMut(&P, usize, &State, f64),
) -> Outcome {
    drive_with(plant, tracker, robot, harness, track, Errors::Exact, record)
}

/// What a caller of [`drive_with`] needs of the per-step tracking error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Errors {
    /// Every step's exact value (telemetry).
    Exact,
    /// Only the running maximum: a step whose error is provably no larger than the
    /// largest passed so far may be given an upper bound of it instead, which leaves
    /// the maximum unchanged, to the bit (the prediction, which keeps the maximum only).
    MaxOnly,
}

/// [`drive`], with what the caller needs of the tracking error.
pub(crate) fn drive_with<P: Plant, T: Tracker + ?Sized>(
    plant: &mut P,
    tracker: &T,
    robot: &Robot,
    harness: &Harness,
    track: &TrackPath,
    errors: Errors,
    mut record: impl FnMut(&P, usize, &State, f64),
) -> Outcome {
    let dt = harness.dt;
    let goal = *track.points().last().unwrap_or(&track.points()[0]);
    let ctx = TrackContext {
        robot,
        dt,
        theta0: tracker.start_heading(track),
    };
    // Each stop of a planned-heading path costs up to a brake, half a turn and a start.
    let mut per_stop =
        2.0 * robot.max_speed / robot.max_accel + std::f64::consts::PI / robot.max_turn_rate + 1.0;
    if let Some(a) = robot.max_angular_accel {
        // Reaching the turn rate and giving it up again.
        per_stop += 2.0 * robot.max_turn_rate / a;
    }
    let time_limit = harness.time_factor * track.length() / robot.max_speed
        + harness.time_margin
        + harness.time_factor * per_stop * track.stop_count() as f64;
    let max_steps = (time_limit / dt).ceil() as usize;
    record(plant, 0, &plant.state(), 0.0);
    let (mut s, mut best_s, mut best_t) = (0.0f64, 0.0f64, 0.0f64);
    let mut best_theta = ctx.theta0;
    // The largest tracking error passed to `record` (see `Errors::MaxOnly`).
    let mut max_err = 0.0f64;
    for step in 1..=max_steps {
        let st = plant.state();
        let t = (step - 1) as f64 * dt;
        let window = tracker.lookahead(st.velocity.norm()) + 2.0 * robot.max_speed * dt + 0.25;
        let hi = (s + window).min(tracker.progress_cap(track, s)).max(s);
        let (s_new, _) = track.project(&st.position, s, hi);
        s = s.max(s_new);
        // Progress: 1 cm along the path, or 0.05 rad of turning (in place at a corner).
        if s > best_s + 0.01 || wrap_angle(st.theta - best_theta).abs() > 0.05 {
            best_s = s;
            best_t = t;
            best_theta = st.theta;
        }
        if (goal - st.position).norm() <= tracker.goal_tolerance()
            && track.length() - s <= tracker.finish_distance()
        {
            return Outcome::Reached(t);
        }
        if t - best_t > harness.stall_time {
            return Outcome::Stalled;
        }
        let mut cmd = tracker.command(track, &st, s, &ctx);
        // The base's angular acceleration limit holds for any tracker, in the prediction
        // and in physics alike (the default tracker already asks within it).
        if robot.max_angular_accel.is_some() {
            cmd.omega = robot.reachable_turn_rate(st.omega, cmd.omega, dt);
        }
        plant.step(&cmd);
        let after = plant.state();
        // The robot is near its progress: measured there first, the 0.5 m behind it
        // is skipped by the projection's bound.
        let (lo, hi) = ((s - 0.5).max(0.0), s + window);
        // The exact error is the least of candidates that starts with the one at `s`
        // (`near_distance`), so that candidate bounds it from above, bit for bit: when
        // it cannot raise the maximum, the search for the exact value is skipped.
        let err = match errors {
            Errors::MaxOnly => {
                let bound = track.near_distance(&after.position, lo, hi, s);
                if bound <= max_err {
                    bound
                } else {
                    track.project_near(&after.position, lo, hi, s).1
                }
            }
            Errors::Exact => track.project_near(&after.position, lo, hi, s).1,
        };
        max_err = max_err.max(err);
        record(plant, step, &after, err);
    }
    Outcome::TimeLimit
}
