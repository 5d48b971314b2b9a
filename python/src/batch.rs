//! `smoothpath.experiment`: seeded trials on a thread pool, as `smoothpath experiment`
//! runs them (the same records), with a progress callback and an optional result set.

use std::path::PathBuf;
use std::sync::Mutex;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{json, Value};

use smoothpath::collision::FootprintChecker;
use smoothpath::experiment::{
    controller_record, params_hash, robot_record, run_batch, shard_indices, stamp, trial_record,
    Batch, Evaluator, ExperimentConfig, ExperimentError, Identity, ResultsWriter, Trial,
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

fn run(
    py: Python<'_>,
    world: &PyWorld,
    o: Options,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<Py<PyAny>>> {
    let Options {
        trials,
        seed,
        safety,
        robot,
        controller,
        optimise,
        threads,
        simulate,
        baseline,
        pairs,
        min_distance,
        trajectories,
        out,
        progress,
    } = o;
    let budget = Budget::reproducible(&world.world);
    let c = Config::new(
        py,
        robot.as_ref(),
        controller.as_ref(),
        safety,
        optimise,
        params,
        budget,
    )?;
    if !(min_distance.is_finite() && min_distance >= 0.0) {
        return Err(errors::param_msg(
            py,
            "min_distance",
            min_distance,
            "must be a non-negative number of metres",
        ));
    }
    let w = &world.world;
    let frame = w.frame;
    let cfg = ExperimentConfig {
        trials,
        seed,
        pairs: pairs.map(|ps| {
            ps.into_iter()
                .map(|(s, g)| {
                    (
                        frame.to_map(Point::new(s.0, s.1)),
                        frame.to_map(Point::new(g.0, g.1)),
                    )
                })
                .collect()
        }),
        min_distance,
        trajectories,
        ..ExperimentConfig::default()
    };
    let (robot, drive) = (c.drive.robot, c.drive);
    let paper = Prepared::new(w.clone(), c.params).map_err(|e| errors::param(py, &e))?;
    let components = Components::new(&paper.inflated);
    let safe = match c.safety {
        Some(sp) => Some(
            Prepared::with_safety(w.clone(), c.params, robot, sp)
                .and_then(|p| p.verify_with(drive))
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
        sim: simulate
            .then(|| Simulation::new(w, robot, drive.controller).with_harness(drive.harness)),
        checker: Some(FootprintChecker::new(&w.obstacles, robot, check.check())),
    };
    let main = safe.as_ref().unwrap_or(&paper);
    let batch = Batch {
        main,
        baseline: safe.as_ref().filter(|_| baseline).map(|_| &paper),
        components: &components,
        cfg: &cfg,
        eval: &eval,
    };
    let identity = Identity {
        tool: smoothpath::output::tool(),
        world: w
            .semantics
            .path
            .clone()
            .unwrap_or_else(|| w.name().to_string()),
        world_hash: smoothpath::map::world_hash(&w.map),
        seed,
        trials: cfg.count(),
        params_hash: params_hash(&[
            &c.params,
            &c.safety,
            &robot,
            &drive.controller,
            &drive.harness,
            &drive,
            &cfg.min_distance,
            &cfg.pair_retries,
            &cfg.trajectories,
            &cfg.pairs,
        ]),
        pipeline: if c.safety.is_some() {
            "safety"
        } else {
            "paper"
        }
        .into(),
        baseline: batch.baseline.is_some(),
        physics: simulate,
    };
    let id_value = serde_json::to_value(&identity).map_err(|e| errors::batch(py, e))?;
    // What `experiment` journals with every record: the identity, the shard and the
    // setup `merge` puts back into the tables' header.
    let setup = json!({"robot": robot_record(&robot, &drive.controller),
        "controller": controller_record(&drive.controller, &drive.harness), "safety": c.safety});
    let mut stamp = stamp(Some(&id_value), (0, 1));
    stamp.insert("setup".into(), setup.clone());
    let total = cfg.count();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let callback_error: Mutex<Option<PyErr>> = Mutex::new(None);
    let tick = || {
        let n = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        if let Some(cb) = &progress {
            Python::attach(|py| {
                if let Err(e) = cb.call1(py, (n, total)) {
                    if let Ok(mut slot) = callback_error.lock() {
                        slot.get_or_insert(e);
                    }
                }
            });
        }
    };
    let mut lines: Vec<String> = Vec::with_capacity(total);
    // The compacted trials the tables are written from (`out`), after the batch.
    let mut kept: Vec<Trial> = Vec::new();
    let keep = out.is_some();
    let mut sink = |chunk: &[Trial]| -> Result<(), ExperimentError> {
        for t in chunk {
            let mut v = trial_record(t);
            if let Value::Object(m) = &mut v {
                m.extend(stamp.clone());
            }
            lines.push(v.to_string());
            if keep {
                let mut t = t.clone();
                t.compact();
                kept.push(t);
            }
        }
        // Ctrl-C (or a failing progress callback) stops the batch between chunks.
        let stopped = Python::attach(|py| match py.check_signals() {
            Err(e) => {
                if let Ok(mut slot) = callback_error.lock() {
                    slot.get_or_insert(e);
                }
                true
            }
            Ok(()) => callback_error.lock().is_ok_and(|s| s.is_some()),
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
    let ran = errors::detached(py, "experiment", || {
        run_batch(&batch, &indices, threads, &tick, &mut sink)
    })?;
    if let Some(e) = callback_error.lock().ok().and_then(|mut s| s.take()) {
        return Err(e);
    }
    ran.map_err(|e| match e {
        ExperimentError::Config {
            name: "threads", ..
        } => errors::param_msg(py, "threads", threads, &e.to_string()),
        e => errors::batch(py, e),
    })?;
    if let Some(dir) = &out {
        std::fs::create_dir_all(dir)
            .map_err(|e| errors::batch(py, format!("out {}: {e}", dir.display())))?;
        let mut w = ResultsWriter::begin(dir).map_err(|e| errors::batch(py, e))?;
        for t in &kept {
            w.push(t).map_err(|e| errors::batch(py, e))?;
        }
        let records = dir.join("trials.jsonl");
        let mut text = lines.join("\n");
        text.push('\n');
        smoothpath::output::write_atomic(&records, text.as_bytes())
            .map_err(|e| errors::batch(py, format!("{}: {e}", records.display())))?;
        let mut meta = json!({"world": w_name(&world.world), "seed": seed, "command": "smoothpath.experiment (Python)",
            "world_hash": identity.world_hash, "map": world.world.semantics, "experiment": identity});
        smoothpath::output::stamp_doc(&mut meta, "experiment");
        if let (Value::Object(m), Value::Object(s)) = (&mut meta, setup) {
            m.extend(s);
        }
        w.finish(&meta).map_err(|e| errors::batch(py, e))?;
    }
    let json = py.import("json")?;
    lines
        .iter()
        .map(|l| json.call_method1("loads", (l,)).map(Bound::unbind))
        .collect()
}

fn w_name(w: &smoothpath::world::World) -> String {
    w.name().to_string()
}
