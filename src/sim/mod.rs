//! Physics validation: a rigid-body robot follows a path in rapier2d while contacts and
//! the footprint's clearance are measured every step.
//!
//! ```
//! use smoothpath::{geom::Point, sim::{Controller, Robot, Simulation}, world::World};
//!
//! let world = World::paper_office();
//! let path = [Point::new(1.0, 3.0), Point::new(2.2, 3.0)];
//! let report = Simulation::new(&world, Robot::default(), Controller::default()).follow(&path).unwrap();
//! assert!(report.reached_goal);
//! assert_eq!(report.contacts, 0);
//! assert!(report.min_clearance > 0.05);
//! ```

mod metrics;
mod pure_pursuit;
mod robot;
mod world;

pub use metrics::{SimReport, TrajectoryPoint};
pub use pure_pursuit::{
    braking_speed_limit, curvature_speed_limit, heading_rate, heading_speed_scale, limit_accel,
    lookahead_distance, turn_curvature, wrap_angle, Controller, Steering, TrackPath,
};
pub use robot::{HeadingMode, Robot};
pub use world::{obstacle_rects, BodyState, PhysicsScene};

use crate::geom::{Point, Vector};
use crate::map::Rect;
use crate::world::World;

/// Arc length over which the tracker takes the direction of travel, metres (one sample
/// spacing of a typical smoothed path; within the safety check's heading window).
const TANGENT_SPAN: f64 = 0.02;

/// Why a simulation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The path has no points.
    #[error("the path to follow is empty")]
    EmptyPath,
    /// A robot or controller parameter is out of range.
    #[error("invalid simulation parameter {name}: {value}")]
    Param {
        /// Parameter.
        name: &'static str,
        /// Value.
        value: f64,
    },
}

/// A world, a robot and a controller, ready to follow paths.
#[derive(Clone, Debug)]
pub struct Simulation {
    obstacles: Vec<Rect>,
    /// The robot.
    pub robot: Robot,
    /// The controller.
    pub controller: Controller,
}

impl Simulation {
    /// Prepares the obstacle rectangles of `world` (uninflated: occupied and unknown cells,
    /// plus walls along the map edge).
    pub fn new(world: &World, robot: Robot, controller: Controller) -> Self {
        Simulation {
            obstacles: obstacle_rects(&world.obstacles),
            robot,
            controller,
        }
    }

    /// Number of obstacle colliders the scene will hold.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    fn validate(&self) -> Result<(), SimError> {
        let r = &self.robot;
        let c = &self.controller;
        for (name, value) in [
            ("length", r.length),
            ("width", r.width),
            ("max_speed", r.max_speed),
            ("max_accel", r.max_accel),
            ("max_turn_rate", r.max_turn_rate),
            ("lookahead", c.lookahead),
            ("goal_tolerance", c.goal_tolerance),
            ("dt", c.dt),
            ("stall_time", c.stall_time),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimError::Param { name, value });
            }
        }
        Ok(())
    }

    /// Drives the robot along `path` from its first point until it reaches the last, stalls
    /// or runs out of time, measuring contacts and clearance at every step.
    pub fn follow(&self, path: &[Point]) -> Result<SimReport, SimError> {
        self.validate()?;
        if path.is_empty() {
            return Err(SimError::EmptyPath);
        }
        let track = TrackPath::new(path);
        let (r, c) = (&self.robot, &self.controller);
        let start = track.points()[0];
        let goal = *track.points().last().unwrap_or(&start);
        let theta0 = if track.points().len() > 1 {
            let t = track.tangent_at(0.0);
            t.y.atan2(t.x)
        } else {
            0.0
        };
        let mut scene = PhysicsScene::new(self.obstacles.clone(), r, start, theta0, c.dt);
        let time_limit = c.time_factor * track.length() / r.max_speed + c.time_margin;
        let max_steps = (time_limit / c.dt).ceil() as usize;
        let mut m = metrics::Recorder::new(c.dt);
        m.record(0, &scene.state(), scene.clearance(), 0.0);
        let (mut s, mut best_s, mut best_t) = (0.0f64, 0.0f64, 0.0f64);
        let mut best_theta = theta0;
        let mut outcome = metrics::Outcome::TimeLimit;
        for step in 1..=max_steps {
            let st = scene.state();
            let t = (step - 1) as f64 * c.dt;
            let window =
                lookahead_distance(c, st.velocity.norm()) + 2.0 * r.max_speed * c.dt + 0.25;
            let (s_new, _) = track.project(&st.position, s, s + window);
            s = s.max(s_new);
            // Progress: 1 cm along the path, or 0.05 rad of turning (in place at a corner).
            if s > best_s + 0.01 || wrap_angle(st.theta - best_theta).abs() > 0.05 {
                best_s = s;
                best_t = t;
                best_theta = st.theta;
            }
            if (goal - st.position).norm() <= c.goal_tolerance && track.length() - s <= c.lookahead
            {
                outcome = metrics::Outcome::Reached(t);
                break;
            }
            if t - best_t > c.stall_time {
                outcome = metrics::Outcome::Stalled;
                break;
            }
            let (v, omega) = self.command(&track, &st, s, theta0);
            scene.step(v.x, v.y, omega);
            m.set_contact(step - 1, scene.in_contact());
            let after = scene.state();
            let err = track
                .project(&after.position, (s - 0.5).max(0.0), s + window)
                .1;
            m.record(step, &after, scene.clearance(), err);
        }
        let last = m.len() - 1;
        scene.refresh_contacts();
        m.set_contact(last, scene.in_contact());
        Ok(m.finish(outcome, start, goal, scene.obstacle_count()))
    }

    /// One control decision: world-frame velocity and turn rate.
    fn command(&self, track: &TrackPath, st: &BodyState, s: f64, theta0: f64) -> (Vector, f64) {
        let (r, c) = (&self.robot, &self.controller);
        let speed = st.velocity.norm();
        let goal = *track.points().last().unwrap_or(&st.position);
        let remaining = (track.length() - s).max((goal - st.position).norm());
        let turn_limit = (r.heading == HeadingMode::Tangent).then_some(r.max_turn_rate);
        // Speed: the limit, the goal, and every curvature within braking reach ahead.
        let mut v_lim = r.max_speed.min(braking_speed_limit(
            0.0,
            remaining - c.goal_tolerance * 0.5,
            r.max_accel,
        ));
        let reach = r.max_speed * r.max_speed / (2.0 * r.max_accel) + lookahead_distance(c, speed);
        for (sk, kappa) in track.curvatures(s, s + reach) {
            // A creep floor: a corner with (numerically) infinite curvature must still be
            // passed; the heading alignment stops translation while the body turns there.
            let v_k = curvature_speed_limit(kappa, turn_limit, r.max_accel).max(c.creep_speed);
            v_lim = v_lim.min(braking_speed_limit(v_k, sk - s, r.max_accel));
        }
        let target_heading = match r.heading {
            HeadingMode::Fixed => theta0,
            HeadingMode::Tangent => {
                // Preview by v / k: on a constant curvature this makes the proportional
                // law k·(θ(s + v/k) − θ) equal κ·v plus the correction, i.e. feed-forward
                // of the turn rate, so the heading does not lag behind the tangent. The
                // preview is capped at `heading_preview`, the window the safety checks cover.
                let t = track.direction_over(
                    s + (speed / c.heading_gain).min(c.heading_preview),
                    TANGENT_SPAN,
                );
                t.y.atan2(t.x)
            }
        };
        // Turn (nearly) in place when the heading is far off, so the body never travels
        // rotated much away from the tangent (e.g. leaving a cusp).
        if r.heading == HeadingMode::Tangent {
            v_lim *= heading_speed_scale(
                wrap_angle(target_heading - st.theta).abs(),
                c.align_start,
                c.align_stop,
            );
        }
        let here = track.point_at(s);
        let desired = match c.steering {
            Steering::Tangent => {
                // At the end of the path the tangent term vanishes with the speed limit and
                // the lateral term pulls onto the goal itself.
                let target = if s >= track.length() - 1e-9 {
                    goal
                } else {
                    here
                };
                let v = track.direction_over(s, TANGENT_SPAN) * v_lim
                    + (target - st.position) * c.lateral_gain;
                if v.norm() > r.max_speed {
                    v * (r.max_speed / v.norm())
                } else {
                    v
                }
            }
            Steering::PurePursuit => {
                let target = track.point_at(s + lookahead_distance(c, speed));
                let d = target - st.position;
                if d.norm() > 1e-9 {
                    d * (v_lim.min(d.norm() / c.dt) / d.norm())
                } else {
                    Vector::zeros()
                }
            }
        };
        let v = limit_accel(st.velocity, desired, r.max_accel, c.dt);
        let omega = heading_rate(st.theta, target_heading, c.heading_gain, r.max_turn_rate);
        (v, omega)
    }
}
