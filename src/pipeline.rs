//! The paper's pipeline, end to end: inflate → RRT-Connect → prune → smooth → repair.

use std::time::Instant;

use serde::Serialize;

use crate::geom::{path_length, to_pairs, Point};
use crate::inflate::{inflate, InflateParams, InflateReport};
use crate::map::Grid;
use crate::plan::{PlanError, Planner, RrtConnect, RrtParams, Tree};
use crate::prune::{prune, PruneParams};
use crate::rng::Rng;
use crate::smooth::{repair, Fallback, MidpointRule, RepairParams, SmoothParams};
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
}

/// Parameters as the plan JSON records them.
#[derive(Clone, Debug, Serialize, PartialEq)]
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
#[derive(Clone, Debug, Serialize, PartialEq)]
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
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ControlReport {
    /// Control points, metres.
    pub points: Vec<[f64; 2]>,
    /// Their number (Table 3, post-collision).
    pub count: usize,
}

/// The smoothed path.
#[derive(Clone, Debug, Serialize, PartialEq)]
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
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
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
}

/// The plan JSON contract.
#[derive(Clone, Debug, Serialize, PartialEq)]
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
    /// After pruning.
    pub pruned: PathReport,
    /// Final control points.
    pub control: ControlReport,
    /// Smoothed and repaired.
    pub smoothed: SmoothedReport,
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
        }
    }

    /// Runs the pipeline for one query with planner seed `seed`.
    pub fn plan(&self, start: Point, goal: Point, seed: u64) -> Result<Plan, PlanError> {
        let p = &self.params;
        let res = self.world.resolution();
        let t0 = Instant::now();
        let mut rng = Rng::new(seed, 0);
        let planned = RrtConnect::new(p.rrt).plan(&self.inflated, start, goal, &mut rng)?;
        let plan_us = micros(t0);
        let t1 = Instant::now();
        let pruned = prune(&planned.path, &p.prune, Some(&self.inflated));
        let prune_us = micros(t1);
        let t2 = Instant::now();
        let rep = repair(
            &self.inflated,
            &planned.path,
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
                total: plan_us + prune_us + smooth_us,
            },
        };
        Ok(Plan {
            report,
            trees: [planned.start_tree, planned.goal_tree],
        })
    }
}
