//! The path tracker for a holonomic base: monotonic progress, speed regulation by
//! curvature, braking distance, goal distance and heading error, and two steering laws.
//! It *returns* a world-frame velocity and turn rate; it never moves a body.

use serde::{Deserialize, Serialize};

use super::path::TrackPath;
use super::regulation::{
    braking_speed_limit, curvature_speed_limit, heading_rate, heading_speed_scale, limit_accel,
};
use super::{Command, State, TrackContext, Tracker};
use crate::geom::{wrap_angle, Vector};
use crate::params::{non_negative, positive, ParamError};

/// Arc length over which the tracker takes the direction of travel, metres (one sample
/// spacing of a typical smoothed path; within the safety check's heading window).
const TANGENT_SPAN: f64 = 0.02;

/// Steering law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Steering {
    /// Follow the path tangent at the progress point plus a lateral correction toward
    /// the path (tracks tightly, no corner cutting).
    Tangent,
    /// Classic pure pursuit: head for the lookahead point (cuts corners by about L² / 8R).
    PurePursuit,
}

crate::params::named_enum!(Steering {
    "tangent" => Steering::Tangent,
    "pure-pursuit" => Steering::PurePursuit,
});

/// How the robot's long axis is steered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HeadingMode {
    /// The long axis turns toward the path tangent, rate-limited (default).
    Tangent,
    /// The heading stays at its start value (the direction of the first leg).
    Fixed,
}

crate::params::named_enum!(HeadingMode {
    "tangent" => HeadingMode::Tangent,
    "fixed" => HeadingMode::Fixed,
});

/// Tracker parameters; `Default` holds the documented defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Steering law. Default tangent.
    pub steering: Steering,
    /// Heading mode. Default tangent.
    pub heading: HeadingMode,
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
}

impl Default for Controller {
    fn default() -> Self {
        Controller {
            steering: Steering::Tangent,
            heading: HeadingMode::Tangent,
            lookahead: 0.5,
            lookahead_time: 0.0,
            lateral_gain: 4.0,
            heading_gain: 6.0,
            heading_preview: 0.1,
            align_start: 0.05,
            align_stop: 0.2,
            goal_tolerance: 0.05,
            creep_speed: 0.02,
        }
    }
}

impl Controller {
    /// Rejects non-positive gains and distances and an empty alignment band.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("lookahead", self.lookahead)?;
        non_negative("lookahead_time", self.lookahead_time)?;
        positive("lateral_gain", self.lateral_gain)?;
        positive("heading_gain", self.heading_gain)?;
        positive("heading_preview", self.heading_preview)?;
        positive("goal_tolerance", self.goal_tolerance)?;
        non_negative("creep_speed", self.creep_speed)?;
        non_negative("align_start", self.align_start)?;
        if !(self.align_stop.is_finite() && self.align_stop > self.align_start) {
            return Err(ParamError::new(
                "align_stop",
                self.align_stop,
                "must be larger than align_start",
            ));
        }
        Ok(())
    }

    /// Lookahead distance at speed `v`, metres.
    pub fn lookahead_distance(&self, v: f64) -> f64 {
        self.lookahead + self.lookahead_time * v
    }

    /// Speed limit at progress `s`: the robot's limit, the goal, and every curvature
    /// within braking reach ahead.
    fn speed_limit(&self, track: &TrackPath, st: &State, s: f64, ctx: &TrackContext) -> f64 {
        let r = ctx.robot;
        let goal = *track.points().last().unwrap_or(&st.position);
        let remaining = (track.length() - s).max((goal - st.position).norm());
        let turn_limit = (self.heading == HeadingMode::Tangent).then_some(r.max_turn_rate);
        let mut v_lim = r.max_speed.min(braking_speed_limit(
            0.0,
            remaining - self.goal_tolerance * 0.5,
            r.max_accel,
        ));
        let reach = r.max_speed * r.max_speed / (2.0 * r.max_accel)
            + self.lookahead_distance(st.velocity.norm());
        for (sk, kappa) in track.curvatures(s, s + reach) {
            // A creep floor: a corner with (numerically) infinite curvature must still be
            // passed; the heading alignment stops translation while the body turns there.
            let v_k = curvature_speed_limit(kappa, turn_limit, r.max_accel).max(self.creep_speed);
            v_lim = v_lim.min(braking_speed_limit(v_k, sk - s, r.max_accel));
        }
        v_lim
    }

    /// The heading the long axis turns toward.
    fn target_heading(&self, track: &TrackPath, st: &State, s: f64, ctx: &TrackContext) -> f64 {
        match self.heading {
            HeadingMode::Fixed => ctx.theta0,
            HeadingMode::Tangent => {
                // Preview by v / k: on a constant curvature this makes the proportional
                // law k·(θ(s + v/k) − θ) equal κ·v plus the correction, i.e. feed-forward
                // of the turn rate, so the heading does not lag behind the tangent. The
                // preview is capped at `heading_preview`, the window the safety checks cover.
                let speed = st.velocity.norm();
                let t = track.direction_over(
                    s + (speed / self.heading_gain).min(self.heading_preview),
                    TANGENT_SPAN,
                );
                t.y.atan2(t.x)
            }
        }
    }

    /// The desired world-frame velocity for speed limit `v_lim`.
    fn steer(
        &self,
        track: &TrackPath,
        st: &State,
        s: f64,
        v_lim: f64,
        ctx: &TrackContext,
    ) -> Vector {
        let goal = *track.points().last().unwrap_or(&st.position);
        match self.steering {
            Steering::Tangent => {
                // At the end of the path the tangent term vanishes with the speed limit and
                // the lateral term pulls onto the goal itself.
                let target = if s >= track.length() - 1e-9 {
                    goal
                } else {
                    track.point_at(s)
                };
                let v = track.direction_over(s, TANGENT_SPAN) * v_lim
                    + (target - st.position) * self.lateral_gain;
                let max = ctx.robot.max_speed;
                if v.norm() > max {
                    v * (max / v.norm())
                } else {
                    v
                }
            }
            Steering::PurePursuit => {
                let target = track.point_at(s + self.lookahead_distance(st.velocity.norm()));
                let d = target - st.position;
                if d.norm() > 1e-9 {
                    d * (v_lim.min(d.norm() / ctx.dt) / d.norm())
                } else {
                    Vector::zeros()
                }
            }
        }
    }
}

impl Tracker for Controller {
    fn command(&self, track: &TrackPath, st: &State, s: f64, ctx: &TrackContext) -> Command {
        let r = ctx.robot;
        let mut v_lim = self.speed_limit(track, st, s, ctx);
        let target_heading = self.target_heading(track, st, s, ctx);
        // Turn (nearly) in place when the heading is far off, so the body never travels
        // rotated much away from the tangent (e.g. leaving a cusp).
        if self.heading == HeadingMode::Tangent {
            v_lim *= heading_speed_scale(
                wrap_angle(target_heading - st.theta).abs(),
                self.align_start,
                self.align_stop,
            );
        }
        let desired = self.steer(track, st, s, v_lim, ctx);
        Command {
            velocity: limit_accel(st.velocity, desired, r.max_accel, ctx.dt),
            omega: heading_rate(st.theta, target_heading, self.heading_gain, r.max_turn_rate),
        }
    }

    fn goal_tolerance(&self) -> f64 {
        self.goal_tolerance
    }

    fn lookahead(&self, speed: f64) -> f64 {
        self.lookahead_distance(speed)
    }

    fn finish_distance(&self) -> f64 {
        self.lookahead
    }
}
