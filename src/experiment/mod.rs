//! Seeded trials over random (or given) start/goal pairs, and the paper's tables.
//!
//! Trial `k` of an experiment seeded with `seed` uses `trial_seed(seed, k)` for both its
//! start/goal pair (stream 1) and its planner (stream 0, as `plan --seed`), so every
//! trial can be repeated alone and results do not depend on the thread count.

mod compare;
mod identity;
mod journal;
mod meta;
mod ompl;
mod record;
mod run;
mod source;
mod tables;
mod write;

pub use run::{max_threads, run_batch, shard_indices, Batch, Shown, CHUNK, MAX_THREADS_PER_CORE};
pub use write::{
    sim_stats_md, sim_stats_md_for, stamp, write_figures, write_results, ResultsWriter, Written,
    JOURNAL, RESULT_FILES,
};

pub use identity::{fnv1a, params_hash, setup_hash, tool, world_hash, Identity};
pub use journal::{read_journal, Journal, Resumed};
pub use meta::{ControllerSetup, ExperimentMeta, RobotSetup, Setup};
pub use ompl::{utc_date, write_ompl_log, OmplHeader};
pub use record::{
    copy_records, parse_line, parse_records, parse_trial, read_records, RecordAt, RecordError,
    Stamp, Stamped, TrialRecord,
};

pub use compare::{comparison_md, pipeline_stats, PipelineStats};
pub use source::{find_map, Next, RecordFile, Trials, Visit};

pub use tables::{
    sim_summary, sim_table_csv, sim_table_md, summary, table2_csv, table2_md, table3_csv,
    table3_md, SimStats, Summary,
};

use std::path::Path;

use serde::Deserialize;

use crate::collision::FootprintChecker;
use crate::geom::Point;
use crate::map::Components;
use crate::pipeline::{Plan, PlanReport, Prepared};
use crate::plan::PlanError;
use crate::rng::{trial_seed, Rng};
use crate::sim::{Route, SimReport, Simulation};

/// Why an experiment could not run.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// The pairs file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: std::path::PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The pairs file is malformed.
    #[error("{path}: invalid pairs JSON: {message}")]
    Pairs {
        /// File.
        path: std::path::PathBuf,
        /// Parser message.
        message: String,
    },
    /// An output could not be written.
    #[error("writing {path}: {source}")]
    Write {
        /// File.
        path: std::path::PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Threads(String),
    /// The experiment settings are inconsistent.
    #[error("invalid experiment setting {name}: {reason}")]
    Config {
        /// Setting.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A records file could not be read back.
    #[error(transparent)]
    Records(#[from] RecordError),
    /// A temporary file of the tables' order statistics could not be written or read.
    #[error("the tables' temporary files: {0}")]
    Spill(std::io::Error),
    /// No start/goal pair could be drawn.
    #[error("trial {trial}: no start/goal pair at least {min_distance} m apart in one free component after {retries} draws")]
    NoPair {
        /// Trial index.
        trial: usize,
        /// Required separation, m.
        min_distance: f64,
        /// Draws made.
        retries: usize,
    },
}

/// Experiment settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentConfig {
    /// Number of trials (ignored when `pairs` is given). Default 10 (the paper's).
    pub trials: usize,
    /// Experiment seed. Default 1.
    pub seed: u64,
    /// Given start/goal pairs instead of random ones.
    pub pairs: Option<Vec<(Point, Point)>>,
    /// Minimum start–goal distance of random pairs, metres. Default 3.
    pub min_distance: f64,
    /// Draws before giving up on a random pair. Default 10000.
    pub pair_retries: usize,
    /// Keep every simulation step's pose in the trial records. Default false.
    pub trajectories: bool,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            trials: 10,
            seed: 1,
            pairs: None,
            min_distance: 3.0,
            pair_retries: 10_000,
            trajectories: false,
        }
    }
}

impl ExperimentConfig {
    /// Number of trials that will run.
    pub fn count(&self) -> usize {
        self.pairs.as_ref().map_or(self.trials, Vec::len)
    }
}

/// One trial's outcome.
#[derive(Clone, Debug)]
pub struct Trial {
    /// Trial index.
    pub index: usize,
    /// Planner seed (`plan --seed` repeats the trial).
    pub seed: u64,
    /// Start, metres.
    pub start: Point,
    /// Goal, metres.
    pub goal: Point,
    /// The plan's report, or why planning failed.
    pub plan: Result<PlanReport, PlanError>,
    /// Physics runs of the raw and smoothed paths (empty without simulation).
    pub runs: Vec<SimReport>,
    /// Smallest footprint clearance of the smoothed path as planned (the tracker's
    /// headings), metres; None without an evaluator's checker.
    pub footprint_clearance: Option<f64>,
    /// The same trial through the paper's pipeline, when another pipeline is compared.
    pub baseline: Option<Box<Trial>>,
    /// Physics runs that could not run, as `path: error` (counted, reported, and a
    /// failure of the command unless the user keeps going).
    pub sim_errors: Vec<String>,
    /// The any-angle length on the planning grid (Theta*), metres: measured with
    /// `--optimise`, whose tables report smoothed ÷ any-angle.
    pub any_angle: Option<f64>,
}

/// A trial in MATLAB `plannerBenchmark` / `pathmetrics` terms (the names their users'
/// scripts read), beside our own keys in the records.
#[derive(Clone, Debug, serde::Serialize, PartialEq)]
#[serde(rename_all = "camelCase")]
pub struct Metrics {
    /// Smoothed path length, metres (None when planning failed).
    pub path_length: Option<f64>,
    /// Planning time (all stages, inflation excluded), seconds.
    pub execution_time: Option<f64>,
    /// The reported success: collision-free on the planning grid (paper pipeline), every
    /// footprint pose keeping D_s + tolerance (safety pipeline).
    pub is_path_valid: bool,
    /// Smallest distance of the 0.5 m × 0.3 m footprint to the true obstacles along the
    /// smoothed path at the tracker's headings, metres (MATLAB's `clearance` is the
    /// point's; ours is the robot's).
    pub clearance: Option<f64>,
    /// OMPL's / MATLAB's smoothness of the smoothed samples.
    pub smoothness: Option<f64>,
}

impl Trial {
    /// The trial's MATLAB-named metrics.
    pub fn metrics(&self) -> Metrics {
        let p = self.plan.as_ref().ok();
        Metrics {
            path_length: p.map(|p| p.smoothed.length),
            execution_time: p.map(|p| p.timing_us.total * 1e-6),
            is_path_valid: p.is_some_and(|p| {
                p.safety
                    .as_ref()
                    .map_or(p.smoothed.collision_free, |s| s.met)
            }),
            clearance: p.and(self.footprint_clearance),
            smoothness: p.map(|p| p.smoothed.smoothness),
        }
    }

    /// Drops the points, samples and per-step data the tables never read (the records on
    /// disk keep them), so a batch's memory stays bounded by its count of scalars.
    pub fn compact(&mut self) {
        if let Ok(p) = &mut self.plan {
            p.compact();
        }
        self.runs = std::mem::take(&mut self.runs)
            .into_iter()
            .map(strip_trajectory)
            .collect();
        if let Some(b) = &mut self.baseline {
            b.compact();
        }
    }
}

/// What is measured on each trial besides planning.
#[derive(Clone, Debug, Default)]
pub struct Evaluator {
    /// Drive the raw and smoothed paths in physics.
    pub sim: Option<Simulation>,
    /// Measure the planned footprint clearance.
    pub checker: Option<FootprintChecker>,
}

/// A trial's typed plan and its physics runs with trajectories (what figures draw).
pub type Kept = (Plan, Vec<SimReport>);

/// Drives the raw and smoothed paths of a plan (trajectories kept).
pub fn simulate_plan(sim: &Simulation, plan: &Plan) -> (Vec<SimReport>, Vec<String>) {
    let mut runs = Vec::new();
    let mut errors = Vec::new();
    let raw = Route {
        points: &plan.raw.points,
        headings: plan.raw.headings.as_deref(),
    };
    for (name, route) in [("raw", raw), ("smoothed", plan.route())] {
        match sim.follow_route(&route) {
            Ok(mut run) => {
                run.path = name.to_string();
                runs.push(run);
            }
            Err(e) => errors.push(format!("{name}: {e}")),
        }
    }
    (runs, errors)
}

/// A run without its per-step data, as trial records keep it by default.
pub fn strip_trajectory(mut run: SimReport) -> SimReport {
    run.trajectory = None;
    run.contact_flags = Vec::new();
    run.telemetry = Vec::new();
    run
}

#[derive(Deserialize)]
struct PairsFile {
    pairs: Vec<PairEntry>,
}

#[derive(Deserialize)]
struct PairEntry {
    start: [f64; 2],
    goal: [f64; 2],
}

/// Reads `{"pairs": [{"start": [x, y], "goal": [x, y]}, …]}` (other keys ignored).
pub fn read_pairs(path: &Path) -> Result<Vec<(Point, Point)>, ExperimentError> {
    read_pairs_capped(path, crate::input::MAX_FILE_BYTES)
}

/// [`read_pairs`] of a file of at most `cap` bytes (checked before reading; a FIFO or
/// device is refused).
pub fn read_pairs_capped(path: &Path, cap: u64) -> Result<Vec<(Point, Point)>, ExperimentError> {
    let text = crate::input::read_text_capped(path, cap, "--max-file-bytes").map_err(|source| {
        ExperimentError::Io {
            path: path.to_path_buf(),
            source,
        }
    })?;
    let file: PairsFile = serde_json::from_str(&text).map_err(|e| ExperimentError::Pairs {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(file
        .pairs
        .iter()
        .map(|p| {
            (
                Point::new(p.start[0], p.start[1]),
                Point::new(p.goal[0], p.goal[1]),
            )
        })
        .collect())
}

/// Start/goal pair of trial `k` (random pairs are drawn on stream 1 of its seed).
pub fn trial_pair(
    prepared: &Prepared,
    components: &Components,
    cfg: &ExperimentConfig,
    k: usize,
) -> Result<(Point, Point), ExperimentError> {
    if let Some(pairs) = &cfg.pairs {
        return pairs.get(k).copied().ok_or(ExperimentError::Config {
            name: "pairs",
            reason: format!("trial {k} has no pair ({} given)", pairs.len()),
        });
    }
    let mut rng = Rng::new(trial_seed(cfg.seed, k as u64), crate::rng::stream::PAIRS);
    components
        .sample_pair(
            &prepared.inflated,
            &mut rng,
            cfg.min_distance,
            cfg.pair_retries,
        )
        .ok_or(ExperimentError::NoPair {
            trial: k,
            min_distance: cfg.min_distance,
            retries: cfg.pair_retries,
        })
}

/// Runs trial `k`; the evaluator's simulation drives its raw and smoothed paths. Returns
/// the trial and, when planning succeeded, the typed plan with its full physics runs
/// (for drawing).
pub fn run_trial(
    prepared: &Prepared,
    components: &Components,
    cfg: &ExperimentConfig,
    k: usize,
    eval: &Evaluator,
) -> Result<(Trial, Option<Kept>), ExperimentError> {
    let (start, goal) = trial_pair(prepared, components, cfg, k)?;
    let seed = trial_seed(cfg.seed, k as u64);
    let planned = prepared.plan(start, goal, seed);
    let (full_runs, sim_errors) = match (&planned, &eval.sim) {
        (Ok(p), Some(sim)) => simulate_plan(sim, p),
        _ => (Vec::new(), Vec::new()),
    };
    let footprint_clearance = match (&planned, &eval.checker) {
        (Ok(p), _) if p.safety.is_some() => p.safety.as_ref().map(|s| s.min_planned_clearance),
        (Ok(p), Some(c)) => Some(c.min_clearance(&p.smoothed.samples)),
        _ => None,
    };
    let runs = full_runs
        .iter()
        .cloned()
        .map(|r| {
            if cfg.trajectories {
                r
            } else {
                strip_trajectory(r)
            }
        })
        .collect();
    let (report, kept) = match planned {
        Ok(p) => (Ok(PlanReport::new(&p, prepared)), Some((p, full_runs))),
        Err(e) => (Err(e), None),
    };
    Ok((
        Trial {
            index: k,
            seed,
            start,
            goal,
            plan: report,
            runs,
            footprint_clearance,
            baseline: None,
            sim_errors,
            any_angle: prepared
                .params
                .optimise
                .then(|| crate::plan::anyangle::theta_star(&prepared.inflated, start, goal))
                .flatten()
                .map(|a| a.length),
        },
        kept,
    ))
}
