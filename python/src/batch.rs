//! `smoothpath.experiment`: seeded trials on a thread pool, as `smoothpath experiment`
//! runs them (the same records), with a progress callback and an optional result set.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use smoothpath::collision::FootprintChecker;
use smoothpath::experiment::{
    run_batch, setup_hash, shard_indices, stamp, Batch, Evaluator, ExperimentConfig,
    ExperimentError, ExperimentMeta, Identity, ResultsWriter, Stamp, Trial, TrialRecord,
};
use smoothpath::geom::Point;
use smoothpath::map::Components;
use smoothpath::pipeline::Prepared;
use smoothpath::safety::SafetyParams;
use smoothpath::sim::Simulation;

use crate::errors;
use crate::planner::{Budget, Config};
use crate::robot::{PyController, PyRobot};
use crate::world::PyWorld;

/// The `experiment` records of `trials` seeded trials (or one per pair of `pairs`, a
/// list of `((x, y), (x, y))`, metres) on `world`: each trial's start and goal are drawn
/// (at least `min_distance` metres apart) and planned from `(seed, trial)`, so records
/// do not depend on `threads` (0: every core). Without `safety` the paper's pipeline;
/// with `safety=D` the safety pipeline (and, unless `baseline=False`, the paper's on the
/// same pairs). With `simulate` (the default) the raw and smoothed paths are driven in
/// physics. `progress(done, total)` is called after each trial; `out` (a folder) gets the
/// result set: `trials.jsonl`, the tables and `experiment.json`. Budgets are
/// `experiment`'s (the paper's k on the built-in worlds, no time limit).
#[pyfunction]
#[pyo3(signature = (world, **options))]
pub fn experiment(
    py: Python<'_>,
    world: &PyWorld,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<Py<PyAny>>> {
    // The keywords are taken by name (the stub lists them with their types); what is
    // left are the pipeline's parameters, which `Config` checks.
    let kw = match options {
        Some(d) => d.copy()?,
        None => PyDict::new(py),
    };
    let o = Options::take(py, &kw)?;
    run(py, world, o, Some(&kw))
}

/// Start–goal pairs as given: `((x, y), (x, y))`, metres.
type Pairs = Vec<((f64, f64), (f64, f64))>;

/// The keywords of `experiment` beside the pipeline's.
struct Options {
    trials: usize,
    seed: u64,
    safety: Option<f64>,
    robot: Option<PyRobot>,
    controller: Option<PyController>,
    optimise: bool,
    threads: usize,
    simulate: bool,
    baseline: bool,
    pairs: Option<Pairs>,
    min_distance: f64,
    trajectories: bool,
    out: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
}

/// Removes `key` from `kw` and converts it (absent or None: `default`).
fn take<'py, T: for<'a> FromPyObject<'a, 'py>>(
    py: Python<'py>,
    kw: &Bound<'py, PyDict>,
    key: &str,
    default: T,
) -> PyResult<T> {
    let Some(v) = kw.get_item(key)? else {
        return Ok(default);
    };
    kw.del_item(key)?;
    if v.is_none() {
        return Ok(default);
    }
    v.extract::<T>().map_err(|_| {
        errors::param_msg(
            py,
            key,
            v.repr().map(|r| r.to_string()).unwrap_or_default(),
            "has the wrong type",
        )
    })
}

impl Options {
    fn take(py: Python<'_>, kw: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Options {
            trials: take(py, kw, "trials", 10)?,
            seed: take(py, kw, "seed", 1)?,
            safety: take(py, kw, "safety", None)?,
            robot: take(py, kw, "robot", None)?,
            controller: take(py, kw, "controller", None)?,
            optimise: take(py, kw, "optimise", false)?,
            threads: take(py, kw, "threads", 0)?,
            simulate: take(py, kw, "simulate", true)?,
            baseline: take(py, kw, "baseline", true)?,
            pairs: take(py, kw, "pairs", None)?,
            min_distance: take(py, kw, "min_distance", 3.0)?,
            trajectories: take(py, kw, "trajectories", false)?,
            out: take(py, kw, "out", None)?,
            progress: take(py, kw, "progress", None)?,
        })
    }
}

/// Everything a batch needs, prepared and checked before any trial runs.
struct Setup {
    paper: Prepared,
    safe: Option<Prepared>,
    components: Components,
    cfg: ExperimentConfig,
    eval: Evaluator,
    baseline: bool,
    identity: Identity,
    /// The journal's `setup` (robot, controller, safety): what `merge` puts back into the
    /// tables' header.
    setup: smoothpath::experiment::Setup,
}

impl Setup {
    fn batch(&self) -> Batch<'_> {
        Batch {
            main: self.safe.as_ref().unwrap_or(&self.paper),
            baseline: self
                .safe
                .as_ref()
                .filter(|_| self.baseline)
                .map(|_| &self.paper),
            components: &self.components,
            cfg: &self.cfg,
            eval: &self.eval,
        }
    }

    /// What `experiment` journals with every record: the identity, the shard and the setup.
    fn stamp(&self) -> Stamp {
        stamp(&self.identity, (0, 1), &self.setup)
    }
}

/// The pipelines, pairs and measurements of `o` on `world`, as `experiment` builds them.
fn setup(
    py: Python<'_>,
    world: &PyWorld,
    o: &Options,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Setup> {
    let budget = Budget::reproducible(&world.world);
    let c = Config::new(
        py,
        o.robot.as_ref(),
        o.controller.as_ref(),
        o.safety,
        o.optimise,
        params,
        budget,
    )?;
    if !(o.min_distance.is_finite() && o.min_distance >= 0.0) {
        return Err(errors::param_msg(
            py,
            "min_distance",
            o.min_distance,
            "must be a non-negative number of metres",
        ));
    }
    let w = &world.world;
    let frame = w.frame;
    let to_map = |p: (f64, f64)| frame.to_map(Point::new(p.0, p.1));
    let cfg = ExperimentConfig {
        trials: o.trials,
        seed: o.seed,
        pairs: o
            .pairs
            .as_ref()
            .map(|ps| ps.iter().map(|&(s, g)| (to_map(s), to_map(g))).collect()),
        min_distance: o.min_distance,
        trajectories: o.trajectories,
        ..ExperimentConfig::default()
    };
    let (robot, drive) = (c.drive.robot.clone(), c.drive.clone());
    let paper = Prepared::new(w.clone(), c.params).map_err(|e| errors::param(py, &e))?;
    let safe = match c.safety {
        Some(sp) => Some(
            Prepared::with_safety(w.clone(), c.params, robot.clone(), sp)
                .and_then(|p| p.verify_with(drive.clone()))
                .map_err(|e| errors::param(py, &e))?,
        ),
        None => None,
    };
    let check = c.safety.unwrap_or(SafetyParams {
        clearance: 0.0,
        tracking_tolerance: 0.0,
        ..SafetyParams::default()
    });
    let eval = Evaluator {
        sim: o.simulate.then(|| {
            Simulation::new(w, robot.clone(), drive.controller).with_harness(drive.harness)
        }),
        checker: Some(FootprintChecker::new(
            &w.obstacles,
            robot.clone(),
            check.check(),
        )),
    };
    let identity = identity(w, o, &c, &cfg);
    let setup =
        smoothpath::experiment::Setup::new(&robot, &drive.controller, &drive.harness, c.safety);
    Ok(Setup {
        components: Components::new(&paper.inflated),
        paper,
        safe,
        cfg,
        eval,
        baseline: o.baseline,
        identity,
        setup,
    })
}

/// The experiment's identity, as `experiment` stamps it on every record.
fn identity(
    w: &smoothpath::world::World,
    o: &Options,
    c: &Config,
    cfg: &ExperimentConfig,
) -> Identity {
    let drive = &c.drive;
    Identity {
        tool: smoothpath::output::tool(),
        world: w
            .semantics
            .path
            .clone()
            .unwrap_or_else(|| w.name().to_string()),
        world_hash: smoothpath::map::world_hash(&w.map),
        seed: o.seed,
        trials: cfg.count(),
        params_hash: setup_hash(&c.params, &c.safety, drive, cfg),
        pipeline: if c.safety.is_some() {
            "safety"
        } else {
            "paper"
        }
        .into(),
        baseline: c.safety.is_some() && o.baseline,
        physics: o.simulate,
    }
}

/// The first error a progress callback raised, or the signal that stopped the batch.
type Stop = Mutex<Option<PyErr>>;

fn keep_first(slot: &Stop, e: PyErr) {
    if let Ok(mut s) = slot.lock() {
        s.get_or_insert(e);
    }
}

/// Runs the trials without the GIL: their stamped records (JSON lines) and, with `keep`,
/// the compacted trials the tables are written from. Ctrl-C or a raising `progress`
/// stops the batch between chunks and is raised here.
fn run_trials(
    py: Python<'_>,
    s: &Setup,
    threads: usize,
    progress: Option<&Py<PyAny>>,
    keep: bool,
) -> PyResult<(Vec<String>, Vec<Trial>)> {
    let stamp = s.stamp();
    let total = s.cfg.count();
    let done = AtomicUsize::new(0);
    let stop: Stop = Mutex::new(None);
    let tick = || {
        let n = done.fetch_add(1, Ordering::SeqCst) + 1;
        if let Some(cb) = progress {
            Python::attach(|py| {
                if let Err(e) = cb.call1(py, (n, total)) {
                    keep_first(&stop, e);
                }
            });
        }
    };
    let (mut lines, mut kept) = (Vec::with_capacity(total), Vec::new());
    let mut sink = |chunk: &[Trial]| -> Result<(), ExperimentError> {
        for t in chunk {
            lines.push(TrialRecord::new(t, Some(&stamp)).to_line());
            if keep {
                let mut t = t.clone();
                t.compact();
                kept.push(t);
            }
        }
        let stopped = Python::attach(|py| match py.check_signals() {
            Err(e) => {
                keep_first(&stop, e);
                true
            }
            Ok(()) => stop.lock().is_ok_and(|s| s.is_some()),
        });
        match stopped {
            true => Err(ExperimentError::Config {
                name: "interrupted",
                reason: "stopped by a signal or a raising progress callback".into(),
            }),
            false => Ok(()),
        }
    };
    let indices = shard_indices(total, None);
    let batch = s.batch();
    let ran = errors::detached(py, "experiment", || {
        run_batch(&batch, &indices, threads, &tick, &mut sink)
    })?;
    if let Some(e) = stop.lock().ok().and_then(|mut s| s.take()) {
        return Err(e);
    }
    ran.map_err(|e| match e {
        ExperimentError::Config {
            name: "threads", ..
        } => errors::param_msg(py, "threads", threads, &e.to_string()),
        e => errors::batch(py, e),
    })?;
    Ok((lines, kept))
}

/// Writes the result set into `dir`: `trials.jsonl`, the tables and `experiment.json`.
fn write_set(
    py: Python<'_>,
    dir: &std::path::Path,
    world: &PyWorld,
    s: &Setup,
    lines: &[String],
    kept: &[Trial],
) -> PyResult<()> {
    let fail = |e: String| errors::batch(py, format!("out {}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    let mut w = ResultsWriter::begin(dir).map_err(|e| errors::batch(py, e))?;
    for t in kept {
        w.push(t).map_err(|e| errors::batch(py, e))?;
    }
    let mut text = lines.join("\n");
    text.push('\n');
    smoothpath::output::write_atomic(&dir.join("trials.jsonl"), text.as_bytes())
        .map_err(|e| fail(e.to_string()))?;
    let world = &world.world;
    let mut meta = ExperimentMeta::new(
        world.name().into(),
        "smoothpath.experiment (Python)".into(),
        &s.identity,
        Some(s.setup.clone()),
    );
    meta.map = Some(world.semantics.clone());
    w.finish(&meta).map_err(|e| errors::batch(py, e))?;
    Ok(())
}

fn run(
    py: Python<'_>,
    world: &PyWorld,
    o: Options,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<Py<PyAny>>> {
    let s = setup(py, world, &o, params)?;
    let (lines, kept) = run_trials(py, &s, o.threads, o.progress.as_ref(), o.out.is_some())?;
    if let Some(dir) = &o.out {
        write_set(py, dir, world, &s, &lines, &kept)?;
    }
    let json = py.import("json")?;
    lines
        .iter()
        .map(|l| json.call_method1("loads", (l,)).map(Bound::unbind))
        .collect()
}
