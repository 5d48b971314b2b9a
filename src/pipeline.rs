//! The paper's pipeline, end to end: inflate → RRT-Connect → prune → smooth → repair.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::geom::{from_pairs, path_length, to_pairs, Point};
use crate::inflate::{inflate, InflateParams, InflateReport, Shape};
use crate::map::Grid;
use crate::plan::{PlanError, Planner, RrtConnect, RrtParams, Tree};
use crate::prune::{prune, PruneParams};
use crate::rng::Rng;
use crate::safety::{safety_failures, FootprintChecker, SafeValidity, SafetyParams, SafetyReport};
use crate::shortcut::shortcut;
use crate::sim::Robot;
use crate::smooth::{repair_with, Fallback, MidpointRule, RepairParams, SmoothParams};
use crate::validity::{collisions, Validity};
use crate::world::World;

/// Every parameter of the pipeline; `Default` is the paper's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PipelineParams {
    /// Obstacle inflation (Section 2A).
    pub inflate: InflateParams,
    /// RRT-Connect (Table 1).
    pub rrt: RrtParams,
    /// Pruning (Section 2C).
    pub prune: PruneParams,
    /// Smoothing (Section 2C).
    pub smooth: SmoothParams,
    /// Repair (Section 2D).
    pub repair: RepairParams,
    /// Random shortcut rounds of the optional shortcut stage before pruning (None = off,
    /// the paper's pipeline).
    pub shortcut: Option<usize>,
}

/// A world with its obstacles inflated once, ready for many queries.
#[derive(Clone, Debug)]
pub struct Prepared<'w> {
    /// The world.
    pub world: &'w World,
    /// Parameters.
    pub params: PipelineParams,
    /// Inflated obstacle grid (the planning grid).
    pub inflated: Grid,
    /// What the inflation did.
    pub inflation: InflateReport,
    /// Inflation time, µs.
    pub inflate_us: f64,
    /// The safety pipeline's footprint checker, when it is on.
    pub safety: Option<Safety>,
}

/// Safety settings of a prepared world.
#[derive(Clone, Debug)]
pub struct Safety {
    /// Parameters.
    pub params: SafetyParams,
    /// The robot whose footprint must keep the clearance.
    pub robot: Robot,
    /// Footprint checker on the true obstacles.
    pub checker: FootprintChecker,
}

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
}

impl PathReport {
    fn new(points: &[Point], resolution: f64) -> Self {
        let length = path_length(points);
        PathReport {
            points: to_pairs(points),
            length,
            length_px: length / resolution,
            waypoints: points.len(),
        }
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
}

/// The plan JSON contract.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlanReport {
    /// World name.
    pub world: String,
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

/// A plan with the trees kept for drawing.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The report.
    pub report: PlanReport,
    /// Trees rooted at start and goal.
    pub trees: [Tree; 2],
}

fn add_timing(t: &mut Timing, more: &Timing) {
    t.plan += more.plan;
    t.prune += more.prune;
    t.smooth += more.smooth;
    t.shortcut += more.shortcut;
    t.total += more.total;
}

fn micros(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e6
}

impl<'w> Prepared<'w> {
    /// Inflates the world's obstacles once.
    pub fn new(world: &'w World, params: PipelineParams) -> Self {
        let t = Instant::now();
        let (inflated, inflation) = inflate(&world.obstacles, &params.inflate);
        Prepared {
            world,
            params,
            inflated,
            inflation,
            inflate_us: micros(t),
            safety: None,
        }
    }

    /// The safety pipeline: search on a disc inflation of the inscribed radius + D_s +
    /// tracking tolerance (replacing `params.inflate`), footprint checks on every edge,
    /// and smoothed paths whose footprint keeps D_s + tolerance at every sample.
    pub fn with_safety(
        world: &'w World,
        mut params: PipelineParams,
        robot: Robot,
        safety: SafetyParams,
    ) -> Self {
        params.inflate = InflateParams {
            shape: Shape::Disc,
            radius: safety.search_radius(&robot),
            ..params.inflate
        };
        let mut prepared = Self::new(world, params);
        prepared.safety = Some(Safety {
            params: safety,
            robot,
            checker: FootprintChecker::new(world, robot, safety),
        });
        prepared
    }

    /// Runs the pipeline for one query with planner seed `seed`.
    pub fn plan(&self, start: Point, goal: Point, seed: u64) -> Result<Plan, PlanError> {
        match &self.safety {
            None => self.plan_with(
                &self.inflated,
                &|s: &[Point]| collisions(&self.inflated, s),
                start,
                goal,
                seed,
                0,
            ),
            Some(safety) => {
                let v = SafeValidity {
                    grid: &self.inflated,
                    footprint: &safety.checker,
                };
                let check = |s: &[Point]| safety_failures(&self.inflated, &safety.checker, s);
                let mut best = self.plan_with(&v, &check, start, goal, seed, 0)?;
                let mut timing = best.report.timing_us.clone();
                let mut replans = 0;
                // Re-plan the whole path on fresh seed streams while the requirement fails.
                while !best.report.smoothed.collision_free && replans < safety.params.replans {
                    replans += 1;
                    let Ok(next) = self.plan_with(&v, &check, start, goal, seed, replans as u64)
                    else {
                        continue;
                    };
                    add_timing(&mut timing, &next.report.timing_us);
                    best = next;
                }
                best.report.timing_us = timing;
                let samples = from_pairs(&best.report.smoothed.points);
                let min = safety.checker.min_clearance(&samples);
                best.report.smoothed.collision_free =
                    collisions(&self.inflated, &samples).is_empty();
                best.report.safety = Some(SafetyReport {
                    clearance: safety.params.clearance,
                    tracking_tolerance: safety.params.tracking_tolerance,
                    required_clearance: safety.params.required(),
                    min_planned_clearance: min,
                    met: safety.checker.failing_samples(&samples).is_empty()
                        && min >= safety.params.required() - 1e-9,
                    replans,
                    search_radius: safety.params.search_radius(&safety.robot),
                });
                Ok(best)
            }
        }
    }

    /// One pass of the pipeline with a given validity and sample check; `attempt` selects
    /// the planner's seed stream (0 for the first attempt).
    fn plan_with<V: Validity + ?Sized>(
        &self,
        v: &V,
        check: &dyn Fn(&[Point]) -> Vec<usize>,
        start: Point,
        goal: Point,
        seed: u64,
        attempt: u64,
    ) -> Result<Plan, PlanError> {
        let p = &self.params;
        let res = self.world.resolution();
        let t0 = Instant::now();
        let mut rng = Rng::new(seed, if attempt == 0 { 0 } else { 100 + attempt });
        let planned = RrtConnect::new(p.rrt).plan(v, start, goal, &mut rng)?;
        let plan_us = micros(t0);
        let ts = Instant::now();
        let shortcut = p.shortcut.map(|rounds| {
            let mut rng = Rng::new(seed, 2 + 1000 * attempt);
            shortcut(v, &planned.path, rounds, &mut rng)
        });
        let shortcut_us = if shortcut.is_some() { micros(ts) } else { 0.0 };
        let base = shortcut.as_deref().unwrap_or(&planned.path);
        let t1 = Instant::now();
        let pruned = prune(base, &p.prune, Some(v));
        let prune_us = micros(t1);
        let t2 = Instant::now();
        let rep = repair_with(
            check,
            base,
            &pruned.points,
            &pruned.indices,
            &p.smooth,
            &p.repair,
        );
        let smooth_us = micros(t2);
        let times = p.smooth.times();
        let max_curvature = times
            .iter()
            .map(|&t| rep.spline.curvature(t).abs())
            .fold(0.0, f64::max);
        let smoothed = PathReport::new(&rep.samples, res);
        let report = PlanReport {
            world: self.world.name().to_string(),
            resolution: res,
            seed,
            start: [start.x, start.y],
            goal: [goal.x, goal.y],
            params: ParamsReport {
                inflation: self.inflation.clone(),
                step: p.rrt.step,
                threshold: p.rrt.threshold,
                max_iterations: p.rrt.max_iterations,
                rdp_tolerance: p.prune.tolerance,
                collision_aware_prune: p.prune.collision_aware,
                t_interval: [p.smooth.t_start, p.smooth.t_end],
                samples: p.smooth.samples,
                repair_rule: p.repair.rule,
                max_repair_rounds: p.repair.max_rounds,
                max_control_points: p.repair.max_control_points,
            },
            iterations: planned.iterations,
            tree_nodes: planned.start_tree.nodes.len() + planned.goal_tree.nodes.len(),
            raw: PathReport::new(&planned.path, res),
            shortcut: shortcut.as_deref().map(|pts| PathReport::new(pts, res)),
            safety: None,
            pruned: PathReport::new(&pruned.points, res),
            control: ControlReport {
                points: to_pairs(rep.spline.control()),
                count: rep.spline.control().len(),
            },
            smoothed: SmoothedReport {
                points: smoothed.points,
                length: smoothed.length,
                length_px: smoothed.length_px,
                collision_free: rep.collision_free,
                initial_collision: rep.initial_collision,
                repair_rounds: rep.rounds,
                fallback: rep.fallback,
                max_curvature,
            },
            timing_us: Timing {
                inflate: self.inflate_us,
                plan: plan_us,
                prune: prune_us,
                smooth: smooth_us,
                total: plan_us + shortcut_us + prune_us + smooth_us,
                shortcut: shortcut_us,
            },
        };
        Ok(Plan {
            report,
            trees: [planned.start_tree, planned.goal_tree],
        })
    }
}
