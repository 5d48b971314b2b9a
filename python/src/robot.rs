//! `smoothpath.Robot` and `smoothpath.Controller` (with `PurePursuit` and `Tangent` as
//! its two steering laws): the robot's footprint and limits, and how it is driven.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use serde_json::{Map, Value};

use smoothpath::footprint::Footprint;
use smoothpath::robot::Robot;
use smoothpath::track::{Controller, Harness};
use smoothpath::verify::DriveModel;

use crate::errors;

/// The robot: a centred rectangle `length` × `width` metres (0.5 × 0.3, the paper's), or
/// a `footprint` polygon (Nav2's: `(x, y)` vertices in the robot frame about the rotation
/// centre, convex or not), or a round base of `robot_radius`; with its limits:
/// `max_speed` m/s, `max_accel` m/s², `max_turn_rate` rad/s and `max_angular_accel`
/// rad/s² (Nav2 RPP's, default its 3.2; `None` is no limit).
#[pyclass(module = "smoothpath", name = "Robot", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyRobot {
    pub robot: Robot,
}

#[pymethods]
impl PyRobot {
    #[new]
    #[pyo3(signature = (length = 0.5, width = 0.3, max_speed = 0.5, max_accel = 1.0, max_turn_rate = 2.0, footprint = None, robot_radius = None, max_angular_accel = Some(smoothpath::nav2::NAV2_MAX_ANGULAR_ACCEL)))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        length: f64,
        width: f64,
        max_speed: f64,
        max_accel: f64,
        max_turn_rate: f64,
        footprint: Option<Vec<Vec<f64>>>,
        robot_radius: Option<f64>,
        max_angular_accel: Option<f64>,
    ) -> PyResult<Self> {
        // The token is taken here, not as an argument: the keywords are already seven.
        Python::attach(|py| {
            let robot = Robot {
                footprint: shape(py, (length, width), footprint, robot_radius)?,
                max_speed,
                max_accel,
                max_turn_rate,
                max_angular_accel,
            };
            robot.validate().map_err(|e| errors::param(py, &e))?;
            Ok(PyRobot { robot })
        })
    }

    /// Length along the heading, metres.
    #[getter]
    fn length(&self) -> f64 {
        self.robot.footprint.extent().0
    }
    /// Width across the heading, metres.
    #[getter]
    fn width(&self) -> f64 {
        self.robot.footprint.extent().1
    }
    /// Speed limit, m/s.
    #[getter]
    fn max_speed(&self) -> f64 {
        self.robot.max_speed
    }
    /// Acceleration limit, m/s².
    #[getter]
    fn max_accel(&self) -> f64 {
        self.robot.max_accel
    }
    /// Turn-rate limit, rad/s.
    #[getter]
    fn max_turn_rate(&self) -> f64 {
        self.robot.max_turn_rate
    }
    /// Angular acceleration limit, rad/s², or `None` (no limit).
    #[getter]
    fn max_angular_accel(&self) -> Option<f64> {
        self.robot.max_angular_accel
    }
    /// The polygon footprint's vertices, robot frame, counter-clockwise, as an `(N, 2)`
    /// array; `None` for the rectangle and the circle.
    #[getter]
    fn footprint<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray2<f64>>> {
        let v = vertices(&self.robot.footprint)?;
        Some(crate::arrays::rows2(
            py,
            v.into_iter().flatten().collect(),
            2,
        ))
    }
    /// The round base's radius, metres; `None` for a polygon.
    #[getter]
    fn robot_radius(&self) -> Option<f64> {
        match self.robot.footprint {
            Footprint::Circle { radius } => Some(radius),
            _ => None,
        }
    }
    /// Radius of the inscribed circle, metres.
    #[getter]
    fn inscribed_radius(&self) -> f64 {
        self.robot.footprint.inscribed_radius()
    }
    /// Radius of the circumscribed circle, metres.
    #[getter]
    fn circumscribed_radius(&self) -> f64 {
        self.robot.footprint.circumscribed_radius()
    }

    /// The footprint's outline at pose `(x, y, theta)` (metres, radians) as an `(N, 2)`
    /// array, counter-clockwise: the rectangle's 4 corners, a polygon's vertices, a
    /// circle as 16.
    #[pyo3(signature = (x = 0.0, y = 0.0, theta = 0.0))]
    fn corners<'py>(
        &self,
        py: Python<'py>,
        x: f64,
        y: f64,
        theta: f64,
    ) -> Bound<'py, numpy::PyArray2<f64>> {
        let c = self.robot.footprint.outline(x, y, theta);
        let flat: Vec<f64> = c.iter().flat_map(|p| [p.x, p.y]).collect();
        crate::arrays::rows2(py, flat, 2)
    }

    /// The robot as the records' `robot` object.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        errors::to_py(py, &self.robot)
    }

    fn __repr__(&self) -> String {
        let r = &self.robot;
        let (length, width) = r.footprint.extent();
        let shape = match (&r.footprint, vertices(&r.footprint)) {
            (Footprint::Circle { radius }, _) => format!(", robot_radius={radius}"),
            (_, Some(v)) => format!(", footprint={v:?}"),
            _ => String::new(),
        };
        let shape = match r.max_angular_accel {
            Some(a) => format!("{shape}, max_angular_accel={a}"),
            None => shape,
        };
        format!(
            "Robot(length={}, width={}, max_speed={}, max_accel={}, max_turn_rate={}{shape})",
            length, width, r.max_speed, r.max_accel, r.max_turn_rate
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let r = &slf.get().robot;
        let (length, width) = r.footprint.extent();
        let radius = match r.footprint {
            Footprint::Circle { radius } => Some(radius),
            _ => None,
        };
        let args = (
            length,
            width,
            r.max_speed,
            r.max_accel,
            r.max_turn_rate,
            vertices(&r.footprint),
            radius,
            r.max_angular_accel,
        );
        PyTuple::new(
            py,
            [
                py.get_type::<PyRobot>().into_any(),
                args.into_pyobject(py)?.into_any(),
            ],
        )
    }
}

/// A polygon footprint's vertices (robot frame), `None` for the rectangle and the circle.
fn vertices(f: &Footprint) -> Option<Vec<[f64; 2]>> {
    let pts = match f {
        Footprint::Polygon(v) => &v[..],
        Footprint::Compound(c) => c.outline(),
        _ => return None,
    };
    Some(pts.iter().map(|p| [p.x, p.y]).collect())
}

/// The footprint the keywords describe: `footprint` (vertices), `robot_radius`, or the
/// `length` × `width` rectangle; a polygon is checked (and cut into convex parts when it
/// is not convex) by the library.
fn shape(
    py: Python<'_>,
    (length, width): (f64, f64),
    footprint: Option<Vec<Vec<f64>>>,
    robot_radius: Option<f64>,
) -> PyResult<Footprint> {
    match (footprint, robot_radius) {
        (Some(_), Some(r)) => Err(errors::param_msg(
            py,
            "robot_radius",
            r,
            "give footprint or robot_radius, not both",
        )),
        (Some(rows), None) => {
            if rows.len() > smoothpath::footprint::MAX_VERTICES {
                return Err(errors::param_msg(
                    py,
                    "footprint",
                    format!("{} vertices", rows.len()),
                    "needs 3 to 64 vertices",
                ));
            }
            let mut pts = Vec::with_capacity(rows.len());
            for (k, row) in rows.iter().enumerate() {
                let [x, y] = row[..] else {
                    return Err(errors::param_msg(
                        py,
                        "footprint",
                        format!("vertex {k} {row:?}"),
                        "each vertex is (x, y)",
                    ));
                };
                pts.push(smoothpath::geom::Point::new(x, y));
            }
            Footprint::polygon(&pts).map_err(|e| errors::param(py, &e))
        }
        (None, Some(r)) => Ok(Footprint::circle(r)),
        (None, None) => Ok(Footprint::rectangle(length, width)),
    }
}

/// `smoothpath.read_nav2(path)`: the robot and the controller a Nav2 parameter file
/// describes (the costmap's footprint or robot_radius, Regulated Pure Pursuit's
/// parameters, the goal checker's tolerance and the velocity smoother's limits), over
/// the defaults, as `--robot FILE.yaml` reads it; its notes as `UserWarning`s.
#[pyfunction]
pub fn read_nav2(py: Python<'_>, path: std::path::PathBuf) -> PyResult<(PyRobot, PyController)> {
    let file = errors::detached(py, "read_nav2", || {
        smoothpath::nav2::Nav2Params::read(&path)
    })?
    .map_err(|e| match &e {
        smoothpath::nav2::Nav2Error::Value {
            key, value, reason, ..
        } => errors::param_msg(py, key, value, reason),
        other => errors::param_msg(py, "robot_file", path.display(), &other.to_string()),
    })?;
    // What the CLI prints as `note:` (a controller that is not RPP, a base that cannot
    // move sideways) reaches Python as a UserWarning.
    let warnings = py.import("warnings")?;
    for note in &file.notes {
        warnings.call_method1("warn", (format!("{}: {note}", path.display()),))?;
    }
    let (mut robot, mut ctrl) = (Robot::default(), PyController::default());
    file.apply(&mut robot, &mut ctrl.controller, |_| false);
    Ok((PyRobot { robot }, ctrl))
}

/// Keyword arguments of the harness (step and time limit) and the verdict's margin,
/// beside the tracker's own fields.
const HARNESS_KEYS: [&str; 5] = [
    "dt",
    "stall_time",
    "time_factor",
    "time_margin",
    "prediction_margin",
];

/// How the robot is driven: the tracker (steering law, heading mode and the regulated
/// pure pursuit parameters under their Nav2 names), the control step and time limits,
/// and the margin the safety verdict must prove beyond D_s.
#[pyclass(module = "smoothpath", name = "Controller", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyController {
    pub controller: Controller,
    pub harness: Harness,
    pub margin: f64,
}

impl Default for PyController {
    fn default() -> Self {
        let m = DriveModel::new(Robot::default());
        PyController {
            controller: m.controller,
            harness: m.harness,
            margin: m.margin,
        }
    }
}

impl PyController {
    /// The drive model of this controller on `robot`, checked.
    pub fn model(&self, py: Python<'_>, robot: Robot) -> PyResult<DriveModel> {
        let m = DriveModel {
            robot,
            controller: self.controller,
            harness: self.harness,
            margin: self.margin,
        };
        m.validate().map_err(|e| errors::param(py, &e))?;
        Ok(m)
    }

    /// A named (enum) field's contract name: `pure-pursuit`, `planned`, ….
    fn name_of(&self, key: &str) -> Option<String> {
        self.fields()
            .get(key)
            .and_then(Value::as_str)
            .map(str::to_string)
    }

    fn fields(&self) -> Map<String, Value> {
        let mut m = match serde_json::to_value(self.controller) {
            Ok(Value::Object(m)) => m,
            _ => Map::new(),
        };
        // Unset, the record leaves it out; a constructor argument must still be known.
        m.entry("fixed_heading").or_insert(Value::Null);
        m.entry("speed_smoothing_time").or_insert(Value::Null);
        let h = &self.harness;
        for (k, v) in HARNESS_KEYS.iter().zip([
            h.dt,
            h.stall_time,
            h.time_factor,
            h.time_margin,
            self.margin,
        ]) {
            m.insert(k.to_string(), Value::from(v));
        }
        m
    }

    /// A controller from the defaults with `kwargs` replacing fields by name; an unknown
    /// name or a value of the wrong kind is a `ParamError` naming it.
    pub fn from_kwargs(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let base = PyController::default();
        let mut fields = base.fields();
        if let Some(kw) = kwargs {
            let json = py.import("json")?;
            for (k, v) in kw.iter() {
                let key: String = k.extract()?;
                if !fields.contains_key(&key) {
                    let mut known: Vec<&String> = fields.keys().collect();
                    known.sort();
                    let known = known
                        .iter()
                        .map(|s| s.as_str())
                        .collect::<Vec<_>>()
                        .join(", ");
                    return Err(errors::param_msg(
                        py,
                        &key,
                        "given",
                        &format!("not a controller parameter; they are {known}"),
                    ));
                }
                let text: String = json
                    .call_method1("dumps", (&v,))
                    .and_then(|t| t.extract())
                    .map_err(|_| {
                        errors::param_msg(
                            py,
                            &key,
                            v.repr().map(|r| r.to_string()).unwrap_or_default(),
                            "must be a number, a bool or a name",
                        )
                    })?;
                let value: Value = serde_json::from_str(&text)
                    .map_err(|e| errors::param_msg(py, &key, &text, &e.to_string()))?;
                fields.insert(key, value);
            }
        }
        let num = |k: &str| fields.get(k).and_then(Value::as_f64);
        let mut harness = Harness::default();
        let mut margin = base.margin;
        for (k, slot) in HARNESS_KEYS.iter().zip([
            &mut harness.dt,
            &mut harness.stall_time,
            &mut harness.time_factor,
            &mut harness.time_margin,
            &mut margin,
        ]) {
            *slot = num(k).ok_or_else(|| {
                errors::param_msg(
                    py,
                    k,
                    fields.get(*k).map(Value::to_string).unwrap_or_default(),
                    "must be a number",
                )
            })?;
        }
        let mut tracker = fields.clone();
        for k in HARNESS_KEYS {
            tracker.remove(k);
        }
        let controller: Controller = serde_json::from_value(Value::Object(tracker)).map_err(|e| {
            errors::param_msg(py, "controller", e.to_string(), "a parameter has a value of the wrong kind (steering: \"pure-pursuit\" | \"tangent\"; heading: \"planned\" | \"tangent\" | \"fixed\")")
        })?;
        controller.validate().map_err(|e| errors::param(py, &e))?;
        harness.validate().map_err(|e| errors::param(py, &e))?;
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(errors::param_msg(
                py,
                "prediction_margin",
                margin,
                "must be a finite distance ≥ 0",
            ));
        }
        Ok(PyController {
            controller,
            harness,
            margin,
        })
    }
}

#[pymethods]
impl PyController {
    /// `Controller(**params)`: the default regulated pure pursuit with any field replaced
    /// by name (`lookahead_dist` is `lookahead`; `heading="tangent"`, `steering="tangent"`,
    /// `min_lookahead_dist=0.2`, `dt=0.02`, …; `Controller().to_dict()` lists them all).
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::from_kwargs(py, kwargs)
    }

    /// Steering law: `"pure-pursuit"` or `"tangent"`.
    #[getter]
    fn steering(&self) -> PyResult<String> {
        Ok(self.name_of("steering").unwrap_or_default())
    }

    /// Heading mode: `"planned"`, `"tangent"` or `"fixed"`.
    #[getter]
    fn heading(&self) -> PyResult<String> {
        Ok(self.name_of("heading").unwrap_or_default())
    }

    /// Every parameter by name (what the constructor takes).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        errors::to_py(py, &Value::Object(self.fields()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(steering={:?}, heading={:?}, dt={})",
            self.name_of("steering").unwrap_or_default(),
            self.name_of("heading").unwrap_or_default(),
            self.harness.dt
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let text = serde_json::to_string(&Value::Object(slf.get().fields()))
            .map_err(|e| errors::param_msg(py, "controller", e, "cannot be written"))?;
        let ctor = py.get_type::<PyController>().getattr("_from_json")?;
        PyTuple::new(py, [ctor.into_any(), PyTuple::new(py, [text])?.into_any()])
    }

    #[staticmethod]
    fn _from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        let kw: Bound<'_, PyDict> = py
            .import("json")?
            .call_method1("loads", (text,))?
            .cast_into()?;
        Self::from_kwargs(py, Some(&kw))
    }
}
