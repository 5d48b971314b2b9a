//! The path tracker for a holonomic base: monotonic progress, speed regulation by
//! curvature, braking distance, goal distance and heading error, and two steering laws.
//! It *returns* a world-frame velocity and turn rate; it never moves a body.

use std::f64::consts::{FRAC_PI_2, TAU};

use serde::{Deserialize, Serialize};

use super::path::TrackPath;
use super::regulation::{braking_speed_limit, heading_speed_scale, limit_accel};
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
    /// the path (tracks tightly, no corner cutting; kept for comparison).
    Tangent,
    /// Regulated pure pursuit for a holonomic base (Nav2's rules), the default: the
    /// velocity points at the lookahead (carrot) point; it cuts a curve of radius R by
    /// about L² / 2R, which the safety verdict predicts and checks.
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
    /// The headings the path was planned with, where it carries them (an SE(2) plan that
    /// may translate sideways): the robot stops at each vertex where the heading or the
    /// direction changes and turns in place there. On a path without headings, exactly
    /// `Tangent`. The default.
    Planned,
    /// The long axis turns toward the path tangent, rate-limited. A path that carries
    /// planned headings (the SE(2) fallback's in this mode, whose headings are its legs'
    /// directions) is driven as `Planned` drives it, leg by leg with a turn in place at
    /// each vertex (as Nav2's rotate-to-heading turns at a sharp corner), never cutting
    /// the corner; and a turn there goes the way the path turns (see
    /// [`TrackPath::stop_turn`](super::TrackPath::stop_turn)).
    Tangent,
    /// The heading stays at its start value: `Controller::fixed_heading` when given, else
    /// the path's planned heading where it carries one, else the direction from the
    /// path's start to its end. The robot stops at a planned path's vertices, as in
    /// `Planned`.
    Fixed,
}

crate::params::named_enum!(HeadingMode {
    "planned" => HeadingMode::Planned,
    "tangent" => HeadingMode::Tangent,
    "fixed" => HeadingMode::Fixed,
});

/// Largest speed-filter time constant accepted, seconds.
pub const MAX_SMOOTHING_TIME: f64 = 10.0;

/// The speed filter's default time constant, seconds: long enough that the command
/// stops toggling between the acceleration limits (`results/command_smoothness.md`),
/// short beside the 0.5 s a 0.5 m/s base takes to reach its speed.
pub const DEFAULT_SMOOTHING_TIME: f64 = 0.1;

/// How far before a stop of a planned-heading path the robot turns to the next leg's
/// heading, metres: progress only comes within a hair of a vertex.
const PLANNED_LEAD: f64 = 0.003;

/// Tracker parameters; `Default` holds the documented defaults. Pure-pursuit names follow
/// Nav2's Regulated Pure Pursuit; the values suit a 0.5 m/s base (Nav2's are for 0.5 m/s
/// too, but with a 1.5 s lookahead time that cuts indoor corners by decimetres).
#[derive(Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Steering law. Default pure pursuit.
    pub steering: Steering,
    /// Heading mode. Default planned.
    pub heading: HeadingMode,
    /// Lookahead distance L when it is not velocity-scaled (Nav2 `lookahead_dist`), and
    /// the progress window of the tangent law, metres. Default 0.5.
    pub lookahead: f64,
    /// Extra lookahead per m/s of speed, seconds, added to L (the flag's meaning before
    /// pure pursuit had Nav2's velocity scaling: L + v·t, not Nav2's clamp(v·t)). Default 0.
    pub lookahead_time: f64,
    /// Scale the lookahead with speed: L = clamp(v · velocity_lookahead_time, min, max)
    /// (Nav2 `use_velocity_scaled_lookahead_dist`). Default true.
    pub use_velocity_scaled_lookahead_dist: bool,
    /// Nav2 `lookahead_time`: seconds of travel the scaled lookahead covers. Default 0.5.
    pub velocity_lookahead_time: f64,
    /// Nav2 `min_lookahead_dist`, metres. Default 0.1.
    pub min_lookahead_dist: f64,
    /// Nav2 `max_lookahead_dist`, metres. Default 0.9.
    pub max_lookahead_dist: f64,
    /// Nav2 `regulated_linear_scaling_min_radius`: below this pursuit-arc radius the speed
    /// scales with radius / this, metres. Default 0.9.
    pub regulated_linear_scaling_min_radius: f64,
    /// Nav2 `regulated_linear_scaling_min_speed`: the curvature regulation's floor, m/s.
    /// Default 0.25.
    pub regulated_linear_scaling_min_speed: f64,
    /// Nav2 `approach_velocity_scaling_dist`: within this of the goal the speed scales
    /// with the remaining distance, metres. Default 0.6.
    pub approach_velocity_scaling_dist: f64,
    /// Nav2 `min_approach_linear_velocity`: the approach regulation's floor, m/s.
    /// Default 0.05.
    pub min_approach_linear_velocity: f64,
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
    /// With the `fixed` heading mode: the heading the safety pipeline plans for, radians
    /// (map frame). The path then carries it, so the tracker holds it from the start.
    /// Default `None`: the direction from start to goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed_heading: Option<f64>,
    /// Time constant of the speed command's filter, seconds. The commanded speed moves
    /// toward the regulated target at (target − speed) / this per second, its
    /// acceleration changing by at most a_max·dt / this a step (a jerk of a_max / this).
    /// Braking is a constant deceleration to each speed limit ahead (goal, stop,
    /// curvature), started once it needs half the acceleration limit, under the
    /// step-by-step law's limit as a hard cap. The target is then followed
    /// continuously: the step-by-step law toggles between the full acceleration and the
    /// full deceleration wherever a regulation depends on the speed it commands.
    /// Default [`DEFAULT_SMOOTHING_TIME`]; `None` is the step-by-step law (the behaviour
    /// before the filter existed, and what a record without the key means).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_smoothing_time: Option<f64>,
}

impl Default for Controller {
    fn default() -> Self {
        Controller {
            steering: Steering::PurePursuit,
            heading: HeadingMode::Planned,
            lookahead: 0.5,
            lookahead_time: 0.0,
            use_velocity_scaled_lookahead_dist: true,
            velocity_lookahead_time: 0.5,
            min_lookahead_dist: 0.1,
            max_lookahead_dist: 0.9,
            regulated_linear_scaling_min_radius: 0.9,
            regulated_linear_scaling_min_speed: 0.25,
            approach_velocity_scaling_dist: 0.6,
            min_approach_linear_velocity: 0.05,
            lateral_gain: 4.0,
            heading_gain: 6.0,
            heading_preview: 0.1,
            align_start: 0.05,
            align_stop: 0.2,
            goal_tolerance: 0.05,
            creep_speed: 0.02,
            fixed_heading: None,
            speed_smoothing_time: Some(DEFAULT_SMOOTHING_TIME),
        }
    }
}

/// Written as it was before `fixed_heading` (which appears only when set): an
/// experiment's identity hashes this text (`experiment::params_hash`), so journals and
/// results written before it keep their identity.
impl std::fmt::Debug for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("Controller");
        d.field("steering", &self.steering)
            .field("heading", &self.heading)
            .field("lookahead", &self.lookahead)
            .field("lookahead_time", &self.lookahead_time)
            .field(
                "use_velocity_scaled_lookahead_dist",
                &self.use_velocity_scaled_lookahead_dist,
            )
            .field("velocity_lookahead_time", &self.velocity_lookahead_time)
            .field("min_lookahead_dist", &self.min_lookahead_dist)
            .field("max_lookahead_dist", &self.max_lookahead_dist)
            .field(
                "regulated_linear_scaling_min_radius",
                &self.regulated_linear_scaling_min_radius,
            )
            .field(
                "regulated_linear_scaling_min_speed",
                &self.regulated_linear_scaling_min_speed,
            )
            .field(
                "approach_velocity_scaling_dist",
                &self.approach_velocity_scaling_dist,
            )
            .field(
                "min_approach_linear_velocity",
                &self.min_approach_linear_velocity,
            )
            .field("lateral_gain", &self.lateral_gain)
            .field("heading_gain", &self.heading_gain)
            .field("heading_preview", &self.heading_preview)
            .field("align_start", &self.align_start)
            .field("align_stop", &self.align_stop)
            .field("goal_tolerance", &self.goal_tolerance)
            .field("creep_speed", &self.creep_speed);
        if let Some(h) = &self.fixed_heading {
            d.field("fixed_heading", h);
        }
        if let Some(t) = &self.speed_smoothing_time {
            d.field("speed_smoothing_time", t);
        }
        d.finish()
    }
}

impl Controller {
    /// The controller in words, for titles and summaries (`pure-pursuit, heading planned`).
    pub fn describe(&self) -> String {
        match self.fixed_heading {
            Some(h) if self.heading == HeadingMode::Fixed => {
                format!("{}, heading fixed at {h} rad", self.steering)
            }
            _ => format!("{}, heading {}", self.steering, self.heading),
        }
    }

    /// The heading a fixed-heading plan from `start` to `goal` holds: the one given, else
    /// the direction from start to goal (0 when they coincide).
    pub fn fixed_heading_for(&self, start: &crate::geom::Point, goal: &crate::geom::Point) -> f64 {
        self.fixed_heading.unwrap_or_else(|| {
            let d = goal - start;
            if d.norm() > 0.0 {
                d.y.atan2(d.x)
            } else {
                0.0
            }
        })
    }

    /// Rejects non-positive gains and distances and an empty alignment band.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("lookahead", self.lookahead)?;
        if let Some(h) = self.fixed_heading {
            if !h.is_finite() {
                return Err(ParamError::new(
                    "fixed_heading",
                    h,
                    "must be a finite angle in radians",
                ));
            }
            if self.heading != HeadingMode::Fixed {
                return Err(ParamError::new(
                    "fixed_heading",
                    h,
                    "is the fixed heading mode's heading: it needs heading fixed",
                ));
            }
        }
        non_negative("lookahead_time", self.lookahead_time)?;
        crate::params::positive_at_most(
            "speed_smoothing_time",
            self.speed_smoothing_time,
            MAX_SMOOTHING_TIME,
            "must be at most 10 s (a slower filter never reaches its target)",
        )?;
        positive("lateral_gain", self.lateral_gain)?;
        positive("heading_gain", self.heading_gain)?;
        positive("heading_preview", self.heading_preview)?;
        positive("goal_tolerance", self.goal_tolerance)?;
        non_negative("creep_speed", self.creep_speed)?;
        non_negative("align_start", self.align_start)?;
        positive("velocity_lookahead_time", self.velocity_lookahead_time)?;
        positive("min_lookahead_dist", self.min_lookahead_dist)?;
        if !(self.max_lookahead_dist.is_finite()
            && self.max_lookahead_dist >= self.min_lookahead_dist)
        {
            return Err(ParamError::new(
                "max_lookahead_dist",
                self.max_lookahead_dist,
                "must be at least min_lookahead_dist",
            ));
        }
        positive(
            "regulated_linear_scaling_min_radius",
            self.regulated_linear_scaling_min_radius,
        )?;
        non_negative(
            "regulated_linear_scaling_min_speed",
            self.regulated_linear_scaling_min_speed,
        )?;
        positive(
            "approach_velocity_scaling_dist",
            self.approach_velocity_scaling_dist,
        )?;
        non_negative(
            "min_approach_linear_velocity",
            self.min_approach_linear_velocity,
        )?;
        if !(self.align_stop.is_finite() && self.align_stop > self.align_start) {
            return Err(ParamError::new(
                "align_stop",
                self.align_stop,
                "must be larger than align_start",
            ));
        }
        Ok(())
    }

    /// Lookahead distance at speed `v`, metres: for pure pursuit Nav2's velocity-scaled
    /// clamp(v · t, min, max) (or the fixed L), plus the legacy `lookahead_time` · v; for
    /// the tangent law L + `lookahead_time` · v.
    pub fn lookahead_distance(&self, v: f64) -> f64 {
        let base =
            if self.steering == Steering::PurePursuit && self.use_velocity_scaled_lookahead_dist {
                (v * self.velocity_lookahead_time)
                    .clamp(self.min_lookahead_dist, self.max_lookahead_dist)
            } else {
                self.lookahead
            };
        base + self.lookahead_time * v
    }

    /// Whether the heading follows the tangent of `track` continuously (the tangent and
    /// the planned modes on a path without planned headings).
    fn follows_tangent(&self, track: &TrackPath) -> bool {
        self.heading != HeadingMode::Fixed && !track.has_headings()
    }

    /// Whether the robot drives `track` leg by leg, stopping at each vertex where the
    /// heading or the direction changes and turning in place there: a path with planned
    /// headings in the planned and the tangent modes. (In the tangent mode such a path
    /// is the SE(2) fallback's, which drives along its heading: that search proved its
    /// legs with turns in place at the vertices, so cutting a corner there is unproven.)
    fn drives_legs(&self, track: &TrackPath) -> bool {
        self.heading != HeadingMode::Fixed && track.has_headings()
    }

    /// The next stop of a planned-heading path ahead of progress `s` (a path without
    /// headings has none), in every mode.
    fn planned_stop(&self, track: &TrackPath, s: f64) -> Option<f64> {
        track.next_stop(s + PLANNED_LEAD)
    }

    /// Speed limit at progress `s` and, with the smoothed law (time constant `tau`), its
    /// braking deceleration (see [`Braking`]; infinite without it). The speed
    /// limit: the robot's limit, the goal, the next stop of a planned-heading path, and
    /// every curvature within braking reach ahead, each as its braking limit (the
    /// curvatures' through the least of v_k² + 2a·d_k, one root, not one per point, the
    /// same number as [`TrackPath::curvature_braking_min`]). Both read the same curvature
    /// caps, so they are taken in one pass over them.
    fn speed_limits(
        &self,
        track: &TrackPath,
        st: &State,
        s: f64,
        ctx: &TrackContext,
    ) -> (f64, f64) {
        let r = ctx.robot;
        let mut v_lim = r.max_speed;
        let mut brake = self
            .speed_smoothing_time
            .map(|tau| Braking::new(st, tau, ctx));
        self.stop_targets(track, st, s, |v_k, d| {
            v_lim = v_lim.min(braking_speed_limit(v_k, d, r.max_accel));
            if let Some(b) = brake.as_mut() {
                b.target(v_k, d);
            }
        });
        let reach = s + self.braking_reach(st, ctx);
        let turn = self.follows_tangent(track).then_some(r.max_turn_rate);
        let a = r.max_accel;
        let mut x = f64::INFINITY;
        for (sk, v2) in track.curvature_caps(s, reach, turn, a, self.creep_speed) {
            x = x.min(v2 + 2.0 * a * (sk - s).max(0.0));
            if let Some(b) = brake.as_mut() {
                // √(v_k²) is v_k to the bit (a correctly rounded root of a rounded square).
                b.target(v2.sqrt(), sk - s);
            }
        }
        (
            v_lim.min(x.sqrt()),
            brake.map_or(f64::INFINITY, |b| b.accel()),
        )
    }

    /// How far ahead a curvature can still need braking for, metres: the braking
    /// distance from full speed, plus the lookahead.
    fn braking_reach(&self, st: &State, ctx: &TrackContext) -> f64 {
        let r = ctx.robot;
        r.max_speed * r.max_speed / (2.0 * r.max_accel)
            + self.lookahead_distance(st.velocity.norm())
    }

    /// The speeds the robot must be down to at a distance ahead that are not
    /// curvatures, as `(speed, distance)`: 0 at the goal (less half the tolerance) and
    /// the creep speed at the next stop of a planned-heading path.
    fn stop_targets(&self, track: &TrackPath, st: &State, s: f64, mut each: impl FnMut(f64, f64)) {
        let goal = *track.points().last().unwrap_or(&st.position);
        let remaining = (track.length() - s).max((goal - st.position).norm());
        each(0.0, remaining - self.goal_tolerance * 0.5);
        if let Some(stop) = self.planned_stop(track, s) {
            each(self.creep_speed, stop - PLANNED_LEAD - s);
        }
    }

    /// The smoothed speed law. The command's speed moves from the current speed toward
    /// the `desired` velocity's speed (the regulations without the braking limits) as a
    /// first-order filter of time constant `tau`, and brakes at `brake` when that is
    /// stronger (see [`Braking`]); its acceleration changes by at most
    /// a_max·dt/τ a step (a jerk of a_max/τ) and stays within ±a_max; and the speed never
    /// exceeds `hard`, the step-by-step law's limit. The direction stays the desired one
    /// (the current one when the target is a stop).
    fn smooth_speed(
        &self,
        desired: Vector,
        st: &State,
        (tau, brake, hard): (f64, f64, f64),
        ctx: &TrackContext,
    ) -> Vector {
        let (target, now) = (desired.norm(), st.velocity.norm());
        let (a_max, dt) = (ctx.robot.max_accel, ctx.dt);
        let last = (now - st.previous_velocity.norm()) / dt;
        let jerk = a_max * dt / tau;
        let filter = (target - now) * (dt / tau).min(1.0) / dt;
        let accel = filter
            .min(brake)
            .clamp(last - jerk, last + jerk)
            .clamp(-a_max, a_max);
        let speed = (now + accel * dt).min(hard).max(0.0);
        if target > 1e-12 {
            desired * (speed / target)
        } else if now > 1e-12 {
            st.velocity * (speed / now)
        } else {
            Vector::zeros()
        }
    }

    /// The turn rate toward `target` heading: the proportional law within the turn-rate
    /// limit and, with an angular acceleration limit α, also within √(α·|error|) (so it
    /// can stop turning at the target decelerating at α/2, not overshoot it) and within
    /// α·dt of the current turn rate.
    ///
    /// `error` is the heading error to turn through (see [`Self::heading_error`]).
    fn turn_rate(&self, st: &State, error: f64, ctx: &TrackContext) -> f64 {
        let r = ctx.robot;
        let w = (self.heading_gain * error).clamp(-r.max_turn_rate, r.max_turn_rate);
        match r.max_angular_accel {
            Some(a) => {
                let cap = (a * error.abs()).sqrt();
                r.reachable_turn_rate(st.omega, w.clamp(-cap, cap), ctx.dt)
            }
            None => w,
        }
    }

    /// The signed heading error from the robot's heading to `target`: the shorter way
    /// round, except after a stop of a path driven leg by leg in the tangent mode, where
    /// the robot turns the way the path's headings turn there (the way the SE(2) search
    /// proved) while more than a quarter turn remains. Near a half turn the shorter way
    /// depends on the last milliradian of tracking error, and the other way may sweep the
    /// footprint through an obstacle. (The planned mode keeps its measured behaviour.)
    fn heading_error(&self, track: &TrackPath, st: &State, s: f64, target: f64) -> f64 {
        let e = wrap_angle(target - st.theta);
        if self.heading != HeadingMode::Tangent || !self.drives_legs(track) {
            return e;
        }
        match track.stop_turn(s + PLANNED_LEAD) {
            Some(turn) if e.abs() > FRAC_PI_2 && e * turn < 0.0 => e - e.signum() * TAU,
            _ => e,
        }
    }

    /// The heading the long axis turns toward.
    fn target_heading(&self, track: &TrackPath, st: &State, s: f64, ctx: &TrackContext) -> f64 {
        if self.drives_legs(track) {
            if let Some(h) = track.heading_at(s + PLANNED_LEAD) {
                return h;
            }
        }
        match self.heading {
            HeadingMode::Fixed => ctx.theta0,
            HeadingMode::Tangent | HeadingMode::Planned => {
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
                let (mut carrot, at) =
                    track.carrot(&st.position, s, self.lookahead_distance(st.velocity.norm()));
                // Nav2 cuts the lookahead at a cusp; a planned path's stops are cusps.
                if let Some(stop) = self.planned_stop(track, s).filter(|&x| at > x) {
                    carrot = track.point_at(stop);
                }
                let d = carrot - st.position;
                if d.norm() <= 1e-9 {
                    return Vector::zeros();
                }
                let v = v_lim.min(self.regulated_speed(track, st, s, d, v_lim, goal));
                d * (v.min(d.norm() / ctx.dt) / d.norm())
            }
        }
    }
}

/// The smoothed law's braking: the constant deceleration (m/s², negative) that brings
/// the speed down to each target exactly at its distance, the strongest of them, once it
/// reaches half the acceleration limit (before that the robot need not brake yet;
/// braking then starts at a_max/2, not at a_max on the braking curve); infinite when no
/// target needs braking yet. Each distance is shortened by what the robot covers while
/// its acceleration ramps (at the jerk limit a_max/`tau`) from the present one down to
/// −a_max/2, so braking starts early enough to stay under the step-by-step law's curve.
/// The targets are the goal, a planned stop and each curvature's limit within braking
/// reach (a creep floor under it: a corner with numerically infinite curvature must
/// still be passed; the heading alignment stops translation while the body turns there).
struct Braking {
    v: f64,
    a_max: f64,
    ramp: f64,
    need: f64,
}

impl Braking {
    fn new(st: &State, tau: f64, ctx: &TrackContext) -> Self {
        let (v, a_max) = (st.velocity.norm(), ctx.robot.max_accel);
        let last = (v - st.previous_velocity.norm()) / ctx.dt;
        Braking {
            v,
            a_max,
            ramp: v * tau * (last.max(0.0) / a_max + 0.5),
            need: 0.0,
        }
    }

    /// A speed `v_k` to be down to `d` metres ahead.
    fn target(&mut self, v_k: f64, d: f64) {
        let v = self.v;
        if v > v_k {
            let d = d - self.ramp;
            let a = if d > 1e-9 {
                (v_k * v_k - v * v) / (2.0 * d)
            } else {
                -self.a_max
            };
            self.need = self.need.min(a);
        }
    }

    /// The deceleration, or infinity while no target needs half the limit yet.
    fn accel(&self) -> f64 {
        if self.need <= -0.5 * self.a_max {
            self.need
        } else {
            f64::INFINITY
        }
    }
}

impl Controller {
    /// Nav2's regulation of the pure-pursuit speed: the curvature of the pursuit arc (from
    /// the direction of travel through the carrot at `d`) and the approach to the goal,
    /// each with its floor; never above `v_lim` (the braking, curvature and heading limits).
    fn regulated_speed(
        &self,
        track: &TrackPath,
        st: &State,
        s: f64,
        d: Vector,
        v_lim: f64,
        goal: crate::geom::Point,
    ) -> f64 {
        let travel = if st.velocity.norm() > 1e-3 {
            st.velocity.normalize()
        } else {
            track.tangent_at(s)
        };
        let kappa = pursuit_curvature(travel, d);
        let mut v = v_lim;
        let radius = 1.0 / kappa.abs().max(1e-12);
        if radius < self.regulated_linear_scaling_min_radius {
            v = (v * radius / self.regulated_linear_scaling_min_radius)
                .max(self.regulated_linear_scaling_min_speed);
        }
        let remaining = (goal - st.position).norm();
        if remaining < self.approach_velocity_scaling_dist {
            v = (v * remaining / self.approach_velocity_scaling_dist)
                .max(self.min_approach_linear_velocity);
        }
        v.min(v_lim)
    }
}

/// Curvature of the pure-pursuit arc leaving along unit direction `travel` and passing
/// through the carrot at offset `d`: κ = 2 sin α / |d| (α the angle between them).
pub fn pursuit_curvature(travel: Vector, d: Vector) -> f64 {
    let l = d.norm();
    if l <= 1e-12 {
        return 0.0;
    }
    2.0 * (travel.x * d.y - travel.y * d.x) / (l * l)
}

impl Tracker for Controller {
    fn command(&self, track: &TrackPath, st: &State, s: f64, ctx: &TrackContext) -> Command {
        let r = ctx.robot;
        let (v_lim, brake) = self.speed_limits(track, st, s, ctx);
        // The smoothed law leaves braking to its own deceleration, under the step-by-step
        // law's limit as a hard cap; the filter's target is the robot's speed limit under
        // the heading and steering regulations.
        let hard = v_lim;
        let mut v_target = match self.speed_smoothing_time {
            Some(_) => r.max_speed,
            None => v_lim,
        };
        let target_heading = self.target_heading(track, st, s, ctx);
        // Turn (nearly) in place when the heading is far off, so the body never travels
        // rotated much away from the tangent (e.g. leaving a cusp); on a planned-heading
        // path, translate only once the planned heading is (almost) reached.
        let turn = self.heading_error(track, st, s, target_heading);
        let error = turn.abs();
        let scale = if self.follows_tangent(track) {
            heading_speed_scale(error, self.align_start, self.align_stop)
        } else if self.heading != HeadingMode::Fixed {
            heading_speed_scale(error, 0.2 * self.align_start, self.align_start)
        } else {
            1.0
        };
        if self.heading != HeadingMode::Fixed {
            v_target *= scale;
        }
        let mut desired = self.steer(track, st, s, v_target, ctx);
        if let Some(tau) = self.speed_smoothing_time {
            desired = self.smooth_speed(desired, st, (tau, brake, hard), ctx);
        }
        Command {
            velocity: limit_accel(st.velocity, desired, r.max_accel, ctx.dt),
            omega: self.turn_rate(st, turn, ctx),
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

    /// A fixed heading: the one given, else the path's planned heading where it carries
    /// one, else the direction from its start to its end (the heading the safety pipeline
    /// plans a fixed-heading query at). The other modes start as [`super::start_heading`].
    /// A fixed heading cannot turn the footprint to fit a cut corner: progress waits at
    /// each stop of a planned path. (The planned-heading mode turns at its stops and is
    /// left as its results were measured.)
    fn progress_cap(&self, track: &TrackPath, s: f64) -> f64 {
        match self.heading {
            HeadingMode::Fixed => track.next_stop(s + PLANNED_LEAD).unwrap_or(f64::INFINITY),
            HeadingMode::Planned | HeadingMode::Tangent => f64::INFINITY,
        }
    }

    fn start_heading(&self, track: &TrackPath) -> f64 {
        if self.heading != HeadingMode::Fixed {
            return super::start_heading(track);
        }
        let pts = track.points();
        let (start, end) = (pts[0], *pts.last().unwrap_or(&pts[0]));
        match (self.fixed_heading, track.heading_at(0.0)) {
            (Some(h), _) | (None, Some(h)) => h,
            (None, None) => self.fixed_heading_for(&start, &end),
        }
    }
}
