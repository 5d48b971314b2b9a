//! `smoothpath.Simulation` and `smoothpath.Run`: a plan or a path driven by the
//! controller as a rapier2d rigid body, contacts and exact footprint clearance measured
//! every step.

use std::sync::Arc;

use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use serde::{Deserialize, Serialize};

use smoothpath::sim::{Limits, SimReport, Simulation, StepTelemetry};
use smoothpath::track::Route;
use smoothpath::world::World;

use crate::arrays;
use crate::errors;
use crate::planner::PyPlan;
use crate::robot::{PyController, PyRobot};
use crate::world::PyWorld;

/// A world, a robot and a controller, ready to drive paths in physics.
///
/// `Simulation(world, robot=Robot(), controller=PurePursuit())`; `Planner.simulation()`
/// gives the one a safety plan was verified for.
#[pyclass(module = "smoothpath", name = "Simulation", frozen)]
pub struct PySimulation {
    sim: Simulation,
    world: Arc<World>,
    robot: PyRobot,
}

impl PySimulation {
    pub fn of(sim: Simulation, world: Arc<World>, robot: PyRobot) -> Self {
        PySimulation { sim, world, robot }
    }
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (world, robot = None, controller = None))]
    fn new(
        py: Python<'_>,
        world: &PyWorld,
        robot: Option<PyRobot>,
        controller: Option<PyController>,
    ) -> PyResult<Self> {
        let robot = robot.unwrap_or(PyRobot {
            robot: Default::default(),
        });
        let model = controller
            .unwrap_or_default()
            .model(py, robot.robot.clone())?;
        let sim = Simulation::new(&world.world, model.robot, model.controller)
            .with_harness(model.harness);
        Ok(PySimulation {
            sim,
            world: world.world.clone(),
            robot,
        })
    }

    /// Drives `path` from its first point to its last: a `Plan` (its smoothed samples
    /// with their planned headings) or an `(N, 2)` array of x, y / `(N, 3)` of x, y,
    /// heading (metres, radians, world frame). Returns the `Run`; raises `SimError` for
    /// a path it cannot drive (empty, not finite, off the map). The GIL is released.
    fn follow(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<PyRun> {
        let frame = self.world.frame;
        let (points, headings, name) = if let Ok(plan) = path.cast::<PyPlan>() {
            let (p, h) = plan.get().route();
            (p, h, "smoothed")
        } else {
            let a: PyArrayLike2<'_, f64, AllowTypeChange> = path.extract().map_err(|_| {
                errors::param_msg(
                    py,
                    "path",
                    path.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default(),
                    "must be a Plan or an (N, 2) / (N, 3) array of floats",
                )
            })?;
            let (p, h) = arrays::path_in(py, a)?;
            let p = p.into_iter().map(|q| frame.to_map(q)).collect();
            let h = h.map(|h| h.into_iter().map(|t| frame.heading_to_map(t)).collect());
            (p, h, "array")
        };
        let sim = &self.sim;
        let run = errors::detached(py, "Simulation.follow", || {
            let route = match &headings {
                Some(h) => Route::with_headings(&points, h),
                None => Route::new(&points),
            };
            sim.follow_route(&route)
        })?;
        let mut run = run.map_err(|e| errors::sim(py, &e))?;
        run.path = name.to_string();
        run.turn_to_world(&frame);
        Ok(PyRun { run })
    }

    /// The robot driven.
    #[getter]
    fn robot(&self) -> PyRobot {
        self.robot.clone()
    }

    /// Obstacle colliders in the rapier scene.
    #[getter]
    fn obstacle_count(&self) -> usize {
        self.sim.obstacle_count()
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({:?}, {} obstacle colliders)",
            self.world.name(),
            self.sim.obstacle_count()
        )
    }
}

/// What a `Run` pickles: the report, and the per-step data its JSON rounds or leaves out.
#[derive(Serialize, Deserialize)]
struct RunState {
    report: SimReport,
    trajectory: Option<Vec<[f64; 4]>>,
    contact_flags: Vec<bool>,
    telemetry: Vec<[f64; 5]>,
    /// The JSON rounds it to 1e-6.
    min_clearance_pose: [f64; 3],
}

/// One physics run: contacts, minimum footprint clearance (metres), whether the goal was
/// reached, the trajectory `(N, 4)` of t, x, y, theta (s, m, m, rad), and the
/// `--telemetry` columns as arrays. `to_dict()` is the `simulate --json` run record.
#[pyclass(module = "smoothpath", name = "Run", frozen)]
pub struct PyRun {
    run: SimReport,
}

#[pymethods]
impl PyRun {
    /// Contact starts (no contact → some contact) of the robot with any obstacle.
    #[getter]
    fn contacts(&self) -> usize {
        self.run.contacts
    }
    /// Smallest signed distance of the footprint to the obstacles and the map edge over
    /// the run, metres (negative: penetration).
    #[getter]
    fn min_clearance(&self) -> f64 {
        self.run.min_clearance
    }
    /// The robot stopped within the goal tolerance.
    #[getter]
    fn reached_goal(&self) -> bool {
        self.run.reached_goal
    }
    /// The run stopped making progress.
    #[getter]
    fn stalled(&self) -> bool {
        self.run.stalled
    }
    /// The run hit its time limit.
    #[getter]
    fn timed_out(&self) -> bool {
        self.run.timed_out
    }
    /// Simulated time, seconds.
    #[getter]
    fn duration(&self) -> f64 {
        self.run.duration
    }
    /// Time to the goal, seconds (None unless reached).
    #[getter]
    fn time_to_goal(&self) -> Option<f64> {
        self.run.time_to_goal
    }
    /// Largest distance of the robot's centre from the path, metres.
    #[getter]
    fn max_tracking_error(&self) -> f64 {
        self.run.max_tracking_error
    }
    /// `[t, x, y, theta]` per step (s, m, m, rad; world frame), `(N, 4)`.
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let t = self.run.trajectory.as_deref().unwrap_or(&[]);
        arrays::rows2(py, t.iter().flatten().copied().collect(), 4)
    }
    /// The `simulate --telemetry` columns as a dict of arrays, one value per step: `t`,
    /// `x`, `y`, `theta`, `vx`, `vy`, `omega`, `speed`, `cross_track`, `clearance`,
    /// `in_contact`, `progress` (SI units; rounded to 1e-6 as the CSV is).
    #[getter]
    fn telemetry(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let rows = smoothpath::sim::telemetry::rows(&self.run);
        let d = PyDict::new(py);
        for (c, name) in smoothpath::sim::telemetry::COLUMNS[1..].iter().enumerate() {
            let col: Vec<f64> = rows.iter().map(|r| r[c]).collect();
            d.set_item(*name, PyArray1::from_vec(py, col))?;
        }
        Ok(d.into_any().unbind())
    }

    /// How smooth the run's commands were, measured on the body's recorded headings and
    /// velocities (`track::smoothness::measure`): a dict of `duration` (s),
    /// `accel_reversals` (sign changes of the speed's acceleration above 0.05 m/s²),
    /// `reversals_per_second`, `peak_jerk` (m/s³) and `peak_angular_accel` (rad/s²).
    fn smoothness(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let poses = self.run.trajectory.as_deref().unwrap_or(&[]);
        let v: Vec<(f64, f64)> = self.run.telemetry.iter().map(|s| (s.vx, s.vy)).collect();
        let m = smoothpath::track::smoothness::measure(poses, &v, self.run.dt);
        let d = PyDict::new(py);
        d.set_item("duration", m.duration)?;
        d.set_item("accel_reversals", m.accel_reversals)?;
        d.set_item("reversals_per_second", m.reversals_per_second())?;
        d.set_item("peak_jerk", m.peak_jerk)?;
        d.set_item("peak_angular_accel", m.peak_angular_accel)?;
        Ok(d.into_any().unbind())
    }

    /// Raises `LimitsBroken` (listing every broken limit) when the run's minimum
    /// clearance is below `min_clearance` metres or it has more than `max_contacts`
    /// contacts; returns None otherwise. A NaN clearance breaks any clearance limit.
    #[pyo3(signature = (min_clearance = None, max_contacts = None))]
    fn check(
        &self,
        py: Python<'_>,
        min_clearance: Option<f64>,
        max_contacts: Option<usize>,
    ) -> PyResult<()> {
        if min_clearance.is_some_and(|d| !d.is_finite()) {
            return Err(errors::param_msg(
                py,
                "min_clearance",
                min_clearance.unwrap_or_default(),
                "must be a finite distance",
            ));
        }
        let broken = self.run.violations(&Limits {
            min_clearance,
            max_contacts,
        });
        if broken.is_empty() {
            Ok(())
        } else {
            Err(errors::limits(py, &broken))
        }
    }

    /// The `simulate --json` run record as a dict (trajectory rounded to 1e-6).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        errors::to_py(py, &self.run)
    }

    fn __repr__(&self) -> String {
        let r = &self.run;
        format!(
            "Run({}, {} contacts, min clearance {} mm, {:.2} s)",
            if r.reached_goal {
                "reached goal"
            } else if r.stalled {
                "stalled"
            } else {
                "timed out"
            },
            r.contacts,
            smoothpath::sim::millimetres(r.min_clearance),
            r.duration
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let r = &slf.get().run;
        let mut report = r.clone();
        report.trajectory = None;
        report.contact_flags = Vec::new();
        report.telemetry = Vec::new();
        let state = RunState {
            report,
            trajectory: r.trajectory.clone(),
            contact_flags: r.contact_flags.clone(),
            telemetry: r
                .telemetry
                .iter()
                .map(|s| [s.vx, s.vy, s.clearance, s.cross_track, s.progress])
                .collect(),
            min_clearance_pose: r.min_clearance_pose,
        };
        let text = serde_json::to_string(&state).map_err(|e| errors::batch(py, e))?;
        let ctor = py.get_type::<PyRun>().getattr("_from_state")?;
        PyTuple::new(py, [ctor.into_any(), PyTuple::new(py, [text])?.into_any()])
    }

    #[staticmethod]
    fn _from_state(py: Python<'_>, text: &str) -> PyResult<Self> {
        let s: RunState = serde_json::from_str(text)
            .map_err(|e| errors::batch(py, format!("a pickled Run: {e}")))?;
        let mut run = s.report;
        run.trajectory = s.trajectory;
        run.contact_flags = s.contact_flags;
        run.min_clearance_pose = s.min_clearance_pose;
        run.telemetry = s
            .telemetry
            .into_iter()
            .map(|[vx, vy, clearance, cross_track, progress]| StepTelemetry {
                vx,
                vy,
                clearance,
                cross_track,
                progress,
            })
            .collect();
        Ok(PyRun { run })
    }
}
