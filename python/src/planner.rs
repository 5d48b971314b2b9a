//! `smoothpath.Planner` and `smoothpath.Plan`: the paper's pipeline or the safety
//! pipeline prepared once on a world, planning queries with the GIL released.

use std::sync::{Arc, OnceLock};

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use serde::{Deserialize, Serialize};

use smoothpath::geom::Point;
use smoothpath::inflate::Shape;
use smoothpath::pipeline::{PipelineParams, Plan, PlanReport, Prepared};
use smoothpath::safety::SafetyParams;
use smoothpath::smooth::MidpointRule;
use smoothpath::verify::DriveModel;

use crate::arrays;
use crate::errors;
use crate::robot::{PyController, PyRobot};
use crate::world::PyWorld;

/// Iterations of one RRT-Connect call when `max_iterations` is not given: `plan`'s
/// budget (every feasible query of the shared ROS maps needs under 10⁵).
const FIELD_MAX_ITERATIONS: usize = 1_000_000;

/// `plan`'s time limit of one RRT-Connect call, seconds.
const INTERACTIVE_TIME_LIMIT: f64 = 30.0;

/// The pipeline keywords, as the CLI's flags without `--` (and `-` → `_`).
pub const PIPELINE_KEYS: [&str; 18] = [
    "inflation",
    "inflation_radius",
    "step",
    "threshold",
    "max_iterations",
    "time_limit",
    "max_nodes",
    "rdp_tolerance",
    "plain_rdp",
    "t_end",
    "t_step",
    "repair_rule",
    "max_repair_rounds",
    "max_control_points",
    "shortcut",
    "shortcut_rounds",
    "tracking_tolerance",
    "se2_max_expansions",
];

/// Budget defaults: `plan`'s (`Planner`) or the reproducible ones (`experiment`).
#[derive(Clone, Copy)]
pub struct Budget {
    pub max_iterations: usize,
    pub time_limit: Option<f64>,
}

impl Budget {
    pub fn interactive() -> Self {
        Budget {
            max_iterations: FIELD_MAX_ITERATIONS,
            time_limit: Some(INTERACTIVE_TIME_LIMIT),
        }
    }

    /// `experiment`'s: the paper's k on the built-in worlds, the field's on map files; no
    /// time limit, so results depend on the seed alone.
    pub fn reproducible(world: &smoothpath::world::World) -> Self {
        let builtin =
            world.semantics.path.is_none() && smoothpath::map::BUILTIN.contains(&world.name());
        Budget {
            max_iterations: if builtin {
                smoothpath::plan::RrtParams::default().max_iterations
            } else {
                FIELD_MAX_ITERATIONS
            },
            time_limit: None,
        }
    }
}

/// The checked pipeline configuration of a `Planner` or an `experiment` call.
#[derive(Clone)]
pub struct Config {
    pub params: PipelineParams,
    pub safety: Option<SafetyParams>,
    pub drive: DriveModel,
}

fn get<'py, T: for<'a> FromPyObject<'a, 'py>>(
    py: Python<'py>,
    kw: Option<&Bound<'py, PyDict>>,
    key: &str,
) -> PyResult<Option<T>> {
    let Some(kw) = kw else { return Ok(None) };
    match kw.get_item(key)? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => v.extract::<T>().map(Some).map_err(|_| {
            errors::param_msg(
                py,
                key,
                v.repr().map(|r| r.to_string()).unwrap_or_default(),
                "has the wrong type",
            )
        }),
    }
}

/// Refuses a keyword that is not a pipeline parameter, naming it and the ones there are.
fn check_keys(py: Python<'_>, kw: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    let Some(kw) = kw else { return Ok(()) };
    for k in kw.keys() {
        let k: String = k.extract()?;
        if !PIPELINE_KEYS.contains(&k.as_str()) {
            let known = format!(
                "not a pipeline parameter; they are {}",
                PIPELINE_KEYS.join(", ")
            );
            return Err(errors::param_msg(py, &k, "given", &known));
        }
    }
    Ok(())
}

/// `inflation` and `inflation_radius`.
fn set_inflation(
    py: Python<'_>,
    kw: Option<&Bound<'_, PyDict>>,
    p: &mut PipelineParams,
) -> PyResult<()> {
    if let Some(s) = get::<String>(py, kw, "inflation")? {
        p.inflate.shape = s.parse::<Shape>().map_err(|_| {
            errors::param_msg(py, "inflation", &s, "must be \"square\" or \"disc\"")
        })?;
    }
    if let Some(r) = get(py, kw, "inflation_radius")? {
        p.inflate.radius = r;
    }
    Ok(())
}

/// RRT-Connect's `step`, `threshold`, budgets (`budget` where not given; `time_limit`
/// 0 means none) and `max_nodes`, and the shortcut stage.
fn set_rrt(
    py: Python<'_>,
    kw: Option<&Bound<'_, PyDict>>,
    p: &mut PipelineParams,
    budget: Budget,
) -> PyResult<()> {
    if let Some(v) = get(py, kw, "step")? {
        p.rrt.step = v;
    }
    if let Some(v) = get(py, kw, "threshold")? {
        p.rrt.threshold = v;
    }
    p.rrt.max_iterations = get(py, kw, "max_iterations")?.unwrap_or(budget.max_iterations);
    p.rrt.time_limit = match get::<f64>(py, kw, "time_limit")? {
        Some(0.0) => None,
        Some(t) => Some(t),
        None => budget.time_limit,
    };
    if let Some(v) = get(py, kw, "max_nodes")? {
        p.rrt.max_nodes = v;
    }
    let rounds =
        get(py, kw, "shortcut_rounds")?.unwrap_or(smoothpath::pipeline::DEFAULT_SHORTCUT_ROUNDS);
    p.shortcut = get::<bool>(py, kw, "shortcut")?
        .unwrap_or(false)
        .then_some(rounds);
    Ok(())
}

/// Pruning, the spline's sampling (`t_end`, `t_step`, as the CLI converts them) and the
/// repair.
fn set_smoothing(
    py: Python<'_>,
    kw: Option<&Bound<'_, PyDict>>,
    p: &mut PipelineParams,
) -> PyResult<()> {
    if let Some(v) = get(py, kw, "rdp_tolerance")? {
        p.prune.tolerance = v;
    }
    if let Some(v) = get::<bool>(py, kw, "plain_rdp")? {
        p.prune.collision_aware = !v;
    }
    let t_end = get(py, kw, "t_end")?.unwrap_or(p.smooth.t_end);
    let t_step: f64 = match get(py, kw, "t_step")? {
        Some(s) => s,
        None => (p.smooth.t_end - p.smooth.t_start) / (p.smooth.samples - 1) as f64,
    };
    if !(t_step.is_finite() && t_step > 0.0) {
        return Err(errors::param_msg(
            py,
            "t_step",
            t_step,
            "must be a positive number",
        ));
    }
    let samples = (t_end / t_step).round();
    p.smooth.t_end = t_end;
    p.smooth.samples = if samples.is_finite() && samples < 1e12 {
        samples as usize + 1
    } else {
        usize::MAX
    };
    if let Some(s) = get::<String>(py, kw, "repair_rule")? {
        p.repair.rule = s.parse::<MidpointRule>().map_err(|_| {
            errors::param_msg(py, "repair_rule", &s, "must be \"neighbours\" or \"eq4\"")
        })?;
    }
    if let Some(v) = get(py, kw, "max_repair_rounds")? {
        p.repair.max_rounds = v;
    }
    if let Some(v) = get(py, kw, "max_control_points")? {
        p.repair.max_control_points = v;
    }
    Ok(())
}

impl Config {
    /// The pipeline of `robot`, `controller`, `safety` (D_s, metres, or None for the
    /// paper's pipeline), `optimise` and the pipeline keywords, checked once.
    pub fn new(
        py: Python<'_>,
        robot: Option<&PyRobot>,
        controller: Option<&PyController>,
        safety: Option<f64>,
        optimise: bool,
        kw: Option<&Bound<'_, PyDict>>,
        budget: Budget,
    ) -> PyResult<Self> {
        check_keys(py, kw)?;
        let robot = robot.map_or_else(Default::default, |r| r.robot.clone());
        let drive = controller
            .cloned()
            .unwrap_or_default()
            .model(py, robot.clone())?;
        let mut p = PipelineParams::for_robot(&robot);
        set_inflation(py, kw, &mut p)?;
        set_rrt(py, kw, &mut p, budget)?;
        set_smoothing(py, kw, &mut p)?;
        p.optimise = optimise;
        p.validate().map_err(|e| errors::param(py, &e))?;
        let mut sp = SafetyParams {
            clearance: safety.unwrap_or_default(),
            ..SafetyParams::default()
        };
        if let Some(t) = get(py, kw, "tracking_tolerance")? {
            sp.tracking_tolerance = t;
        }
        if let Some(n) = get(py, kw, "se2_max_expansions")? {
            sp.se2_max_expansions = Some(n);
        }
        if safety.is_some() {
            sp.validate().map_err(|e| errors::param(py, &e))?;
        }
        Ok(Config {
            params: p,
            safety: safety.map(|_| sp),
            drive,
        })
    }

    /// The world prepared for this pipeline (inflation done once, without the GIL).
    pub fn prepare(&self, py: Python<'_>, world: &PyWorld) -> PyResult<Prepared> {
        let w = world.world.clone();
        let c = self.clone();
        let r = errors::detached(py, "Planner", move || match c.safety {
            Some(sp) => Prepared::for_drive(w, c.params, c.drive, sp),
            None => Prepared::new(w, c.params),
        })?;
        r.map_err(|e| errors::param(py, &e))
    }
}

/// A pipeline prepared on a world, ready for many queries.
///
/// `Planner(world, robot=Robot(), safety=None, controller=PurePursuit(), optimise=False,
/// **params)`: without `safety` the paper's pipeline (RRT-Connect, Ramer–Douglas–Peucker,
/// cubic B-spline, mid-point repair); with `safety=D` (metres) the safety pipeline, whose
/// plans are returned only when the controller's predicted run provably keeps D from
/// every obstacle. `params` are the CLI's pipeline flags by name (`max_iterations`,
/// `time_limit` in seconds (0: none), `step`, `threshold`, `rdp_tolerance`, `shortcut`,
/// `tracking_tolerance`, `se2_max_expansions`, …), with `plan`'s defaults.
#[pyclass(module = "smoothpath", name = "Planner", frozen)]
pub struct PyPlanner {
    prepared: Arc<Prepared>,
    robot: PyRobot,
    controller: PyController,
}

#[pymethods]
impl PyPlanner {
    #[new]
    #[pyo3(signature = (world, *, robot = None, safety = None, controller = None, optimise = false, **params))]
    fn new(
        py: Python<'_>,
        world: &PyWorld,
        robot: Option<PyRobot>,
        safety: Option<f64>,
        controller: Option<PyController>,
        optimise: bool,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let cfg = Config::new(
            py,
            robot.as_ref(),
            controller.as_ref(),
            safety,
            optimise,
            params,
            Budget::interactive(),
        )?;
        let prepared = cfg.prepare(py, world)?;
        Ok(PyPlanner {
            prepared: Arc::new(prepared),
            robot: PyRobot {
                robot: cfg.drive.robot,
            },
            controller: controller.unwrap_or_default(),
        })
    }

    /// Plans from `start` to `goal` (`(x, y)`, metres, world frame) with planner seed
    /// `seed` (the same seed gives the same plan). Raises a `PlanError` subclass when no
    /// plan is found or (safety pipeline) none is proven safe. The GIL is released while
    /// planning.
    #[pyo3(signature = (start, goal, seed = 0))]
    fn plan(
        &self,
        py: Python<'_>,
        start: (f64, f64),
        goal: (f64, f64),
        seed: u64,
    ) -> PyResult<PyPlan> {
        let frame = self.prepared.world.frame;
        let (s, g) = (
            frame.to_map(Point::new(start.0, start.1)),
            frame.to_map(Point::new(goal.0, goal.1)),
        );
        let prepared = &self.prepared;
        let done = errors::detached(py, "Planner.plan", || prepared.plan(s, g, seed))?;
        let plan = done.map_err(|e| errors::plan(py, &e))?;
        Ok(PyPlan {
            route: Route::of(&plan),
            report: Report::Lazy(Box::new(plan), Arc::clone(&self.prepared), OnceLock::new()),
        })
    }

    /// The physics simulation that drives this planner's plans with the very robot and
    /// controller its verdict predicted.
    fn simulation(&self) -> crate::sim::PySimulation {
        crate::sim::PySimulation::of(
            self.prepared.simulation(),
            self.prepared.world.clone(),
            self.robot.clone(),
        )
    }

    /// The world planned on.
    #[getter]
    fn world(&self) -> PyWorld {
        PyWorld {
            world: self.prepared.world.clone(),
        }
    }

    /// The robot.
    #[getter]
    fn robot(&self) -> PyRobot {
        self.robot.clone()
    }

    /// The controller plans are verified for (safety pipeline) and driven with.
    #[getter]
    fn controller(&self) -> PyController {
        self.controller.clone()
    }

    /// D_s, metres (None: the paper's pipeline).
    #[getter]
    fn safety(&self) -> Option<f64> {
        self.prepared.safety.as_ref().map(|s| s.params.clearance)
    }

    fn __repr__(&self) -> String {
        format!(
            "Planner({:?}, {})",
            self.prepared.world.name(),
            self.prepared.describe()
        )
    }
}

/// A plan's route in the map frame (what the simulation drives) and its report in the
/// world frame (what the user reads): the two together are a `Plan`, and its pickle.
#[derive(Clone, Serialize, Deserialize)]
struct Route {
    points: Vec<[f64; 2]>,
    headings: Option<Vec<f64>>,
}

impl Route {
    fn of(plan: &Plan) -> Self {
        let route = plan.route();
        Route {
            points: route.points.iter().map(|p| [p.x, p.y]).collect(),
            headings: route.headings.map(<[f64]>::to_vec),
        }
    }
}

/// A plan's report: built on first use from the plan and its pipeline (a caller that
/// only drives the plan does not pay for it: ~30 µs on a 501-sample plan, a fifth of a
/// 150-µs plan), or as unpickled.
enum Report {
    Lazy(Box<Plan>, Arc<Prepared>, OnceLock<PlanReport>),
    Ready(PlanReport),
}

#[derive(Serialize, Deserialize)]
struct PlanState {
    report: PlanReport,
    route: Route,
}

/// One plan: the raw, pruned and smoothed paths as `(N, 2)` arrays (metres, world
/// frame), the planned headings, the safety verdict and the stage times. `to_dict()` is
/// the `smoothpath plan --json` record.
#[pyclass(module = "smoothpath", name = "Plan", frozen)]
pub struct PyPlan {
    report: Report,
    route: Route,
}

impl PyPlan {
    fn report(&self) -> &PlanReport {
        match &self.report {
            Report::Lazy(plan, prepared, cell) => cell
                .get_or_init(|| PlanReport::new(plan, prepared).into_world(&prepared.world.frame)),
            Report::Ready(r) => r,
        }
    }

    /// The smoothed samples and their planned headings in the map frame.
    pub fn route(&self) -> (Vec<Point>, Option<Vec<f64>>) {
        (
            self.route
                .points
                .iter()
                .map(|p| Point::new(p[0], p[1]))
                .collect(),
            self.route.headings.clone(),
        )
    }
}

#[pymethods]
impl PyPlan {
    /// The planner's path (RRT-Connect, or the SE(2) search's), `(N, 2)`, metres.
    #[getter]
    fn raw<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::pairs(py, &self.report().raw.points)
    }
    /// After the optional shortcut stage (None when it did not run), `(N, 2)`, metres.
    #[getter]
    fn shortcut<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.report()
            .shortcut
            .as_ref()
            .map(|s| arrays::pairs(py, &s.points))
    }
    /// After pruning, `(N, 2)`, metres.
    #[getter]
    fn pruned<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::pairs(py, &self.report().pruned.points)
    }
    /// The smoothed (and repaired) samples, `(N, 2)`, metres.
    #[getter]
    fn smoothed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::pairs(py, &self.report().smoothed.points)
    }
    /// The spline's final control points, `(N, 2)`, metres.
    #[getter]
    fn control<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::pairs(py, &self.report().control.points)
    }
    /// Planned heading of the leg leaving each smoothed sample, radians (an SE(2) plan
    /// for the planned-heading tracker), or None.
    #[getter]
    fn headings<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray1<f64>>> {
        self.report()
            .smoothed
            .headings
            .as_ref()
            .map(|h| numpy::PyArray1::from_slice(py, h))
    }
    /// The safety verdict (the record's `safety`: D_s, planned, proven and predicted
    /// clearances in metres, `met`), or None in the paper's pipeline.
    #[getter]
    fn safety(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.report()
            .safety
            .as_ref()
            .map(|s| errors::to_py(py, s))
            .transpose()
    }
    /// Stage times in seconds (`inflate`, `plan`, `prune`, `smooth`, `shortcut`,
    /// `verify`, `total`).
    #[getter]
    fn timing(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let t = &self.report().timing_us;
        let d = PyDict::new(py);
        for (k, v) in [
            ("inflate", t.inflate),
            ("plan", t.plan),
            ("prune", t.prune),
            ("smooth", t.smooth),
            ("shortcut", t.shortcut),
            ("verify", t.verify),
            ("total", t.total),
        ] {
            d.set_item(k, v * 1e-6)?;
        }
        Ok(d.into_any().unbind())
    }
    /// Smoothed length, metres.
    #[getter]
    fn length(&self) -> f64 {
        self.report().smoothed.length
    }
    /// Every smoothed sample and leg is free on the planning grid.
    #[getter]
    fn collision_free(&self) -> bool {
        self.report().smoothed.collision_free
    }
    /// The planner seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.report().seed
    }
    /// Start `(x, y)`, metres.
    #[getter]
    fn start(&self) -> (f64, f64) {
        (self.report().start[0], self.report().start[1])
    }
    /// Goal `(x, y)`, metres.
    #[getter]
    fn goal(&self) -> (f64, f64) {
        (self.report().goal[0], self.report().goal[1])
    }
    /// `rrt-connect`, `se2-search` or another planner's contract name.
    #[getter]
    fn planner(&self) -> String {
        serde_json::to_value(self.report().planner)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default()
    }
    /// RRT-Connect iterations (or SE(2) expansions).
    #[getter]
    fn iterations(&self) -> usize {
        self.report().iterations
    }

    /// The `smoothpath plan --json` record as a dict.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        errors::to_py(py, self.report())
    }

    /// The `smoothpath plan --json` record, byte for byte (pretty-printed, newline-ended).
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        let mut s =
            serde_json::to_string_pretty(self.report()).map_err(|e| errors::batch(py, e))?;
        s.push('\n');
        Ok(s)
    }

    fn __repr__(&self) -> String {
        let r = self.report();
        format!(
            "Plan({} → {} on {:?}, {:.3} m, {} smoothed samples{})",
            crate::fmt_point(r.start),
            crate::fmt_point(r.goal),
            r.world,
            r.smoothed.length,
            r.smoothed.points.len(),
            r.safety.as_ref().map_or(String::new(), |s| format!(
                ", {}",
                if s.met { "safe" } else { "unsafe" }
            ))
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let state = PlanState {
            report: me.report().clone(),
            route: me.route.clone(),
        };
        let text = serde_json::to_string(&state).map_err(|e| errors::batch(py, e))?;
        let ctor = py.get_type::<PyPlan>().getattr("_from_state")?;
        PyTuple::new(py, [ctor.into_any(), PyTuple::new(py, [text])?.into_any()])
    }

    #[staticmethod]
    fn _from_state(py: Python<'_>, text: &str) -> PyResult<Self> {
        let s: PlanState = serde_json::from_str(text)
            .map_err(|e| errors::batch(py, format!("a pickled Plan: {e}")))?;
        Ok(PyPlan {
            report: Report::Ready(s.report),
            route: s.route,
        })
    }
}
