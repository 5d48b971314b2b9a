//! The plan JSON contract, built once from a [`Plan`] at the edge and never read back
//! by the stages.

use serde::{Deserialize, Serialize};

use super::{Plan, Prepared, Source};
use crate::geom::{path_length, to_pairs, Frame, Point};
use crate::inflate::InflateReport;
use crate::plan::Termination;
use crate::safety::SafetyReport;
use crate::smooth::{Fallback, MidpointRule};

/// Parameters as the plan JSON records them.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ParamsReport {
    /// Inflation element.
    pub inflation: InflateReport,
    /// EXTEND step, m.
    pub step: f64,
    /// Connection threshold, m.
    pub threshold: f64,
    /// Iteration budget.
    pub max_iterations: usize,
    /// The optimisation mode (`--optimise`; absent when off).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub optimise: bool,
    /// Time budget of one RRT-Connect call, seconds (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_limit: Option<f64>,
    /// Node cap of each tree (absent in records written before it existed).
    #[serde(default = "default_max_nodes")]
    pub max_nodes: usize,
    /// reducepoly tolerance.
    pub rdp_tolerance: f64,
    /// Whether pruning splits chords that cross obstacles.
    pub collision_aware_prune: bool,
    /// Spline parameter interval.
    pub t_interval: [f64; 2],
    /// Samples over the interval.
    pub samples: usize,
    /// Mid-point rule of the repair.
    pub repair_rule: MidpointRule,
    /// Mid-point rounds before the fallbacks.
    pub max_repair_rounds: usize,
    /// Control-point cap of the mid-point stage.
    pub max_control_points: usize,
}

/// A polyline stage of the output.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PathReport {
    /// Points, metres.
    pub points: Vec<[f64; 2]>,
    /// Length (Eq. 5), metres.
    pub length: f64,
    /// Length in pixels (metres / resolution).
    pub length_px: f64,
    /// Number of points.
    pub waypoints: usize,
    /// OMPL's / MATLAB's smoothness of the polyline ([`crate::geom::smoothness`]).
    #[serde(default)]
    pub smoothness: f64,
    /// Planned heading of the leg leaving each point, radians (SE(2) plans for the
    /// planned-heading tracker only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub headings: Option<Vec<f64>>,
}

impl PathReport {
    /// The report of a polyline on a map of `resolution` metres per cell.
    pub fn new(points: &[Point], resolution: f64) -> Self {
        let length = path_length(points);
        PathReport {
            points: to_pairs(points),
            length,
            length_px: length / resolution,
            waypoints: points.len(),
            smoothness: crate::geom::smoothness(points),
            headings: None,
        }
    }

    /// The same with planned headings.
    pub fn with_headings(mut self, headings: Option<&[f64]>) -> Self {
        self.headings = headings.map(<[f64]>::to_vec);
        self
    }
}

/// The control points the final spline was built from.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ControlReport {
    /// Control points, metres.
    pub points: Vec<[f64; 2]>,
    /// Their number (Table 3, post-collision).
    pub count: usize,
}

/// The smoothed path.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SmoothedReport {
    /// Samples, metres.
    pub points: Vec<[f64; 2]>,
    /// Length, metres.
    pub length: f64,
    /// Length, pixels.
    pub length_px: f64,
    /// Every sample and every leg between samples is free on the planning grid.
    pub collision_free: bool,
    /// The first smoothing collided (the paper's bold rows).
    pub initial_collision: bool,
    /// Repair rounds.
    pub repair_rounds: usize,
    /// Fallback used by the repair.
    pub fallback: Fallback,
    /// Largest |curvature| over the samples, 1/m.
    pub max_curvature: f64,
    /// OMPL's / MATLAB's smoothness of the samples ([`crate::geom::smoothness`]).
    #[serde(default)]
    pub smoothness: f64,
    /// Planned heading of the leg leaving each sample, radians (an SE(2) plan followed
    /// as planned, for the planned-heading tracker).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub headings: Option<Vec<f64>>,
}

/// Time per stage, µs.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Timing {
    /// Inflation (once per world).
    pub inflate: f64,
    /// RRT-Connect.
    pub plan: f64,
    /// Pruning.
    pub prune: f64,
    /// Smoothing, checking and repair.
    pub smooth: f64,
    /// Plan + prune + smooth (inflation excluded: it is shared by all queries).
    pub total: f64,
    /// The optional shortcut stage (included in `total`).
    pub shortcut: f64,
    /// Predicting and proving the driving controller's run (safety mode; in `total`).
    #[serde(default)]
    pub verify: f64,
}

/// The plan JSON contract.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlanReport {
    /// The tool and its version (`smoothpath 0.1.0`).
    #[serde(default)]
    pub tool: String,
    /// The tool's version alone (`0.1.0`).
    #[serde(default)]
    pub version: String,
    /// The contract this record follows (`smoothpath/plan/v1`; `…/trial/v1` in batch records).
    #[serde(default)]
    pub schema: String,
    /// World name.
    pub world: String,
    /// Content hash of the world's map (FNV-1a 64 of its size, scale, origin and cells,
    /// hex): which map a record was made on, whatever its file was called.
    #[serde(default)]
    pub world_hash: String,
    /// How the map's values became cells (`mode`, `unknown`, `lethal_threshold`).
    #[serde(default)]
    pub map: crate::world::MapSemantics,
    /// Metres per cell.
    pub resolution: f64,
    /// Seed of the planner.
    pub seed: u64,
    /// Start, metres.
    pub start: [f64; 2],
    /// Goal, metres.
    pub goal: [f64; 2],
    /// Parameters.
    pub params: ParamsReport,
    /// The planner that found the raw path: `rrt-connect`, or `se2-search` when the
    /// safety pipeline fell back to its SE(2) search (then `iterations` counts its
    /// expansions).
    #[serde(default)]
    pub planner: Source,
    /// How planning ended: always `solved` in a plan (a failed query's JSON, written by
    /// `plan --json`, says which budget ran out: `iterations`, `time`, `nodes`, …).
    #[serde(default = "solved")]
    pub termination: Termination,
    /// Always true in a plan; `false` in a failed query's record.
    #[serde(default = "yes")]
    pub solved: bool,
    /// RRT-Connect iterations used.
    pub iterations: usize,
    /// Nodes in the two trees.
    pub tree_nodes: usize,
    /// The planner's path.
    pub raw: PathReport,
    /// After the optional shortcut stage (pruning then starts from here).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shortcut: Option<PathReport>,
    /// After pruning.
    pub pruned: PathReport,
    /// Final control points.
    pub control: ControlReport,
    /// Smoothed and repaired.
    pub smoothed: SmoothedReport,
    /// The safety stage (safety pipeline only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety: Option<SafetyReport>,
    /// Stage times.
    pub timing_us: Timing,
}

impl PlanReport {
    /// The report without its point lists (counts, lengths and verdicts stay).
    pub fn compact(&mut self) {
        for r in [&mut self.raw, &mut self.pruned]
            .into_iter()
            .chain(self.shortcut.as_mut())
        {
            r.points = Vec::new();
            r.headings = None;
        }
        self.control.points = Vec::new();
        self.smoothed.points = Vec::new();
        self.smoothed.headings = None;
    }

    /// The report of `plan`, made on `prepared`.
    pub fn new(plan: &Plan, prepared: &Prepared) -> Self {
        let p = &prepared.params;
        let res = prepared.world.resolution();
        let smoothed = PathReport::new(&plan.smoothed.samples, res);
        let rep = &plan.smoothed;
        PlanReport {
            tool: crate::output::tool(),
            version: env!("CARGO_PKG_VERSION").into(),
            schema: crate::output::schema("plan"),
            world: prepared.world.name().to_string(),
            world_hash: prepared.world_hash.clone(),
            map: prepared.world.semantics.clone(),
            resolution: res,
            seed: plan.seed,
            start: [plan.start.x, plan.start.y],
            goal: [plan.goal.x, plan.goal.y],
            planner: plan.source,
            termination: Termination::Solved,
            solved: true,
            params: ParamsReport {
                inflation: prepared.inflation.clone(),
                step: p.rrt.step,
                threshold: p.rrt.threshold,
                max_iterations: p.rrt.max_iterations,
                time_limit: p.rrt.time_limit,
                optimise: p.optimise,
                max_nodes: p.rrt.max_nodes,
                rdp_tolerance: p.prune.tolerance,
                collision_aware_prune: p.prune.collision_aware,
                t_interval: [p.smooth.t_start, p.smooth.t_end],
                samples: p.smooth.samples,
                repair_rule: p.repair.rule,
                max_repair_rounds: p.repair.max_rounds,
                max_control_points: p.repair.max_control_points,
            },
            iterations: plan.raw.iterations,
            tree_nodes: plan.raw.tree_nodes(),
            raw: PathReport::new(&plan.raw.points, res).with_headings(plan.raw.headings.as_deref()),
            shortcut: plan
                .shortcut
                .as_deref()
                .map(|pts| PathReport::new(pts, res)),
            pruned: PathReport::new(&plan.pruned.points, res),
            control: ControlReport {
                points: to_pairs(rep.spline.control()),
                count: rep.spline.control().len(),
            },
            smoothed: SmoothedReport {
                points: smoothed.points,
                length: smoothed.length,
                length_px: smoothed.length_px,
                collision_free: plan.collision_free,
                initial_collision: rep.initial_collision,
                repair_rounds: rep.rounds,
                fallback: rep.fallback,
                max_curvature: plan.max_curvature,
                smoothness: crate::geom::smoothness(&plan.smoothed.samples),
                headings: rep.headings.clone(),
            },
            safety: plan.safety.clone(),
            timing_us: plan.timing.clone(),
        }
    }
}

impl PathReport {
    fn turn_to_world(&mut self, f: &Frame) {
        f.pairs_to_world(&mut self.points);
        if let Some(h) = &mut self.headings {
            h.iter_mut().for_each(|a| *a = f.heading_to_world(*a));
        }
    }
}

impl PlanReport {
    /// The report with every point and heading turned from the map frame into the world
    /// frame `f` (lengths and clearances do not change). Identity frames change nothing.
    pub fn into_world(mut self, f: &Frame) -> Self {
        if f.is_identity() {
            return self;
        }
        let mut ends = [self.start, self.goal];
        f.pairs_to_world(&mut ends);
        [self.start, self.goal] = ends;
        self.raw.turn_to_world(f);
        if let Some(s) = &mut self.shortcut {
            s.turn_to_world(f);
        }
        self.pruned.turn_to_world(f);
        f.pairs_to_world(&mut self.control.points);
        f.pairs_to_world(&mut self.smoothed.points);
        if let Some(h) = &mut self.smoothed.headings {
            h.iter_mut().for_each(|a| *a = f.heading_to_world(*a));
        }
        self
    }
}

fn default_max_nodes() -> usize {
    crate::plan::RrtParams::default().max_nodes
}

fn solved() -> Termination {
    Termination::Solved
}

fn yes() -> bool {
    true
}
/// The failure shape every record shares — `plan --json`, scenario and trial records:
/// `solved: false`, the OMPL-style `termination`, the message in `error` and the typed
/// cause in `failure`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureReport {
    /// Always `false`: the query has no plan.
    pub solved: bool,
    /// Which budget ran out, or `failed` for a rejected or proven-unsolvable query.
    pub termination: Termination,
    /// The message, as the CLI prints it.
    pub error: String,
    /// The typed cause (`kind` and `detail`).
    pub failure: crate::plan::PlanError,
}

impl FailureReport {
    /// The report of `e`.
    pub fn new(e: &crate::plan::PlanError) -> Self {
        FailureReport {
            solved: false,
            termination: e.termination(),
            error: e.to_string(),
            failure: e.clone(),
        }
    }
}

/// A query's outcome as a record embeds it (flattened): the plan's contract, or the
/// failure shape.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Outcome<'a> {
    /// The plan (`solved: true`, paths, parameters, timing, …).
    Solved(&'a PlanReport),
    /// Why there is none.
    Failed(FailureReport),
}

impl<'a> Outcome<'a> {
    /// The outcome of a planning call whose report is `plan`.
    pub fn of(plan: &'a Result<PlanReport, crate::plan::PlanError>) -> Self {
        match plan {
            Ok(p) => Outcome::Solved(p),
            Err(e) => Outcome::Failed(FailureReport::new(e)),
        }
    }
}
