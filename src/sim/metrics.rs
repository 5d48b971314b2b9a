//! Per-step measurements and the run report (the `simulate --json` run contract).

use serde::{Deserialize, Serialize};

use crate::geom::Point;
#[cfg(feature = "sim")]
use crate::track::{Outcome, State as BodyState};

/// One trajectory sample: `[t, x, y, theta]`.
pub type TrajectoryPoint = [f64; 4];

/// What one run measured.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SimReport {
    /// Which path was followed (`raw`, `pruned`, `smoothed`, `file`); set by the caller.
    pub path: String,
    /// The `header.stamp` of the ROS 2 bag message whose path this run drove, seconds
    /// (absent for any other path); set by the caller.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stamp: Option<f64>,
    /// Start, metres.
    pub start: [f64; 2],
    /// Goal, metres.
    pub goal: [f64; 2],
    /// The run ended because progress stopped for the stall time.
    pub stalled: bool,
    /// The robot stopped within the goal tolerance.
    pub reached_goal: bool,
    /// The run hit the time limit.
    pub timed_out: bool,
    /// Contact starts (no contact → some contact), for the robot as a whole.
    pub contacts: usize,
    /// Steps that ended in contact.
    pub contact_steps: usize,
    /// Total contact time, seconds.
    pub contact_time: f64,
    /// Largest penetration depth, metres (0 if none).
    pub max_penetration: f64,
    /// Minimum signed distance footprint ↔ true obstacles and map edge, metres.
    pub min_clearance: f64,
    /// Clearance of the footprint at the start pose, metres (negative: the robot starts
    /// overlapping an obstacle, which a point-robot planner does not rule out).
    pub start_clearance: f64,
    /// When the minimum clearance happened, seconds.
    pub min_clearance_time: f64,
    /// Pose `[x, y, theta]` at the minimum clearance (written rounded to 1e-6, as the
    /// trajectory).
    #[serde(serialize_with = "round_pose")]
    pub min_clearance_pose: [f64; 3],
    /// Simulated time, seconds.
    pub duration: f64,
    /// Time to goal, seconds (None unless reached).
    pub time_to_goal: Option<f64>,
    /// Time step, seconds.
    pub dt: f64,
    /// Steps simulated.
    pub steps: usize,
    /// Largest distance from the robot's centre to the path, metres.
    pub max_tracking_error: f64,
    /// Mean distance from the robot's centre to the path, metres.
    pub mean_tracking_error: f64,
    /// Distance actually driven, metres.
    pub distance_driven: f64,
    /// Obstacle colliders in the scene.
    pub obstacle_colliders: usize,
    /// `[t, x, y, theta]` every step (may be dropped by the caller). The physics pose is
    /// f32, so the JSON rounds every value to 1e-6 rather than print digits it does not
    /// have (`4.928280830383301` → `4.928281`); in memory the values stay as simulated.
    #[serde(
        skip_serializing_if = "Option::is_none",
        serialize_with = "round_trajectory"
    )]
    pub trajectory: Option<Vec<TrajectoryPoint>>,
    /// Whether each trajectory step was in contact (for drawing; not serialized).
    #[serde(skip)]
    pub contact_flags: Vec<bool>,
    /// What each trajectory step measured beyond the pose (`simulate --telemetry`; not
    /// serialized, so the records stay small).
    #[serde(skip)]
    pub telemetry: Vec<StepTelemetry>,
}

/// `v` to 1e-6: what an f32 pose carries at map scale (about 1e-6 m at 10 m).
pub(crate) fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

fn round_pose<S: serde::Serializer>(p: &[f64; 3], s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&p.map(round6), s)
}

fn round_trajectory<S: serde::Serializer>(
    t: &Option<Vec<TrajectoryPoint>>,
    s: S,
) -> Result<S::Ok, S::Error> {
    let rounded: Option<Vec<TrajectoryPoint>> = t
        .as_ref()
        .map(|t| t.iter().map(|p| p.map(round6)).collect());
    serde::Serialize::serialize(&rounded, s)
}

/// One step's measurements beside the pose of [`SimReport::trajectory`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTelemetry {
    /// Linear velocity, world frame, m/s.
    pub vx: f64,
    /// Linear velocity, world frame, m/s.
    pub vy: f64,
    /// Exact footprint clearance to the obstacles and the map edge, metres.
    pub clearance: f64,
    /// Distance from the robot's centre to the path, metres.
    pub cross_track: f64,
    /// Arc length along the path of the centre's projection, metres.
    pub progress: f64,
}

#[cfg(feature = "sim")]
pub(crate) struct Recorder {
    dt: f64,
    traj: Vec<TrajectoryPoint>,
    flags: Vec<bool>,
    steps: Vec<StepTelemetry>,
    contacts: usize,
    contact_steps: usize,
    was_in_contact: bool,
    min_clearance: f64,
    start_clearance: f64,
    min_at: (f64, [f64; 3]),
    max_err: f64,
    sum_err: f64,
    driven: f64,
}

#[cfg(feature = "sim")]
impl Recorder {
    pub(crate) fn new(dt: f64) -> Self {
        Recorder {
            dt,
            traj: Vec::new(),
            flags: Vec::new(),
            steps: Vec::new(),
            contacts: 0,
            contact_steps: 0,
            was_in_contact: false,
            min_clearance: f64::INFINITY,
            start_clearance: f64::NAN,
            min_at: (0.0, [0.0; 3]),
            max_err: 0.0,
            sum_err: 0.0,
            driven: 0.0,
        }
    }

    /// Records the pose after `step` and where along the path it is (`progress`, metres);
    /// its contact state comes later (see `set_contact`).
    pub(crate) fn record(
        &mut self,
        step: usize,
        st: &BodyState,
        clearance: f64,
        err: f64,
        progress: f64,
    ) {
        let t = step as f64 * self.dt;
        let (x, y) = (st.position.x, st.position.y);
        if let Some(last) = self.traj.last() {
            self.driven += (x - last[1]).hypot(y - last[2]);
        }
        self.traj.push([t, x, y, st.theta]);
        self.flags.push(false);
        self.steps.push(StepTelemetry {
            vx: st.velocity.x,
            vy: st.velocity.y,
            clearance,
            cross_track: err,
            progress,
        });
        if step == 0 {
            self.start_clearance = clearance;
        }
        if clearance < self.min_clearance {
            self.min_clearance = clearance;
            self.min_at = (t, [x, y, st.theta]);
        }
        self.max_err = self.max_err.max(err);
        self.sum_err += err;
    }

    /// Number of recorded poses.
    pub(crate) fn len(&self) -> usize {
        self.traj.len()
    }

    /// Sets the contact state of the most recent pose whose state is not yet known. Rapier
    /// runs its narrow phase at the start of a step, so the manifolds read after step k
    /// describe the pose recorded after step k − 1.
    pub(crate) fn set_contact(&mut self, index: usize, contact: bool) {
        if let Some(f) = self.flags.get_mut(index) {
            *f = contact;
        }
    }

    pub(crate) fn finish(
        mut self,
        outcome: Outcome,
        start: Point,
        goal: Point,
        colliders: usize,
    ) -> SimReport {
        let steps = self.traj.len() - 1;
        for k in 0..self.flags.len() {
            let contact = self.flags[k];
            if contact && !self.was_in_contact {
                self.contacts += 1;
            }
            self.contact_steps += contact as usize;
            self.was_in_contact = contact;
        }
        SimReport {
            path: String::new(),
            start: [start.x, start.y],
            goal: [goal.x, goal.y],
            stalled: outcome == Outcome::Stalled,
            reached_goal: matches!(outcome, Outcome::Reached(_)),
            timed_out: outcome == Outcome::TimeLimit,
            contacts: self.contacts,
            contact_steps: self.contact_steps,
            contact_time: self.contact_steps as f64 * self.dt,
            max_penetration: (-self.min_clearance).max(0.0),
            min_clearance: self.min_clearance,
            start_clearance: self.start_clearance,
            min_clearance_time: self.min_at.0,
            min_clearance_pose: self.min_at.1,
            duration: steps as f64 * self.dt,
            time_to_goal: match outcome {
                Outcome::Reached(t) => Some(t),
                _ => None,
            },
            dt: self.dt,
            steps,
            max_tracking_error: self.max_err,
            mean_tracking_error: self.sum_err / steps.max(1) as f64,
            distance_driven: self.driven,
            obstacle_colliders: colliders,
            trajectory: Some(self.traj),
            contact_flags: self.flags,
            telemetry: self.steps,
            stamp: None,
        }
    }
}

/// Limits a run must respect, for assertions in tests and CI (`--require-clearance`,
/// `--max-contacts`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Limits {
    /// Smallest allowed minimum clearance, metres.
    pub min_clearance: Option<f64>,
    /// Largest allowed number of contact starts.
    pub max_contacts: Option<usize>,
}

/// Metres as millimetres to 0.1 mm, never `-0.0` (a touching run's clearance is a few
/// µm below zero): how clearances are shown to people.
pub fn millimetres(m: f64) -> String {
    crate::human::mm(m)
}

/// A run that broke a limit.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Violation {
    /// The footprint came closer than allowed.
    #[error("run `{path}`: min clearance {} mm < required {} mm", millimetres(*.value), millimetres(*.limit))]
    Clearance {
        /// The run (`raw`, `smoothed`, `file`, or `trial K smoothed`).
        path: String,
        /// Its minimum clearance, metres.
        value: f64,
        /// The limit, metres.
        limit: f64,
    },
    /// More contacts than allowed.
    #[error("run `{path}`: {value} contacts > allowed {limit}")]
    Contacts {
        /// The run.
        path: String,
        /// Its contact starts.
        value: usize,
        /// The limit.
        limit: usize,
    },
}

impl SimReport {
    /// Moves every position of the report by (dx, dy) (from the map frame the physics ran
    /// in to the world frame).
    pub fn translate(&mut self, dx: f64, dy: f64) {
        for p in [&mut self.start, &mut self.goal] {
            p[0] += dx;
            p[1] += dy;
        }
        self.min_clearance_pose[0] += dx;
        self.min_clearance_pose[1] += dy;
        for t in self.trajectory.iter_mut().flatten() {
            t[1] += dx;
            t[2] += dy;
        }
    }

    /// Turns every position and heading of the report from the map frame into the world
    /// frame `f` (a rotated map; identity frames change nothing).
    pub fn turn_to_world(&mut self, f: &crate::geom::Frame) {
        if f.is_identity() {
            return;
        }
        let turn = |x: &mut f64, y: &mut f64| {
            let w = f.to_world(Point::new(*x, *y));
            (*x, *y) = (w.x, w.y);
        };
        for p in [&mut self.start, &mut self.goal] {
            let [x, y] = p;
            turn(x, y);
        }
        let [x, y, th] = &mut self.min_clearance_pose;
        turn(x, y);
        *th = f.heading_to_world(*th);
        for t in self.trajectory.iter_mut().flatten() {
            let [_, x, y, th] = t;
            turn(x, y);
            *th = f.heading_to_world(*th);
        }
        let (sn, cs) = f.yaw.sin_cos();
        for s in &mut self.telemetry {
            (s.vx, s.vy) = (cs * s.vx - sn * s.vy, sn * s.vx + cs * s.vy);
        }
    }

    /// Every limit this run breaks (empty when it respects them all). A NaN clearance
    /// breaks any clearance limit.
    pub fn violations(&self, limits: &Limits) -> Vec<Violation> {
        let mut out = Vec::new();
        if let Some(limit) = limits.min_clearance {
            if self.min_clearance.is_nan() || self.min_clearance < limit {
                out.push(Violation::Clearance {
                    path: self.path.clone(),
                    value: self.min_clearance,
                    limit,
                });
            }
        }
        if let Some(limit) = limits.max_contacts {
            if self.contacts > limit {
                out.push(Violation::Contacts {
                    path: self.path.clone(),
                    value: self.contacts,
                    limit,
                });
            }
        }
        out
    }

    /// `Ok` if the run respects `limits`, else the first violation.
    pub fn check(&self, limits: &Limits) -> Result<(), Violation> {
        match self.violations(limits).into_iter().next() {
            None => Ok(()),
            Some(v) => Err(v),
        }
    }
}
