//! The library's typed errors as the Python exception classes of `smoothpath.errors`,
//! and the guard that keeps a Rust panic from reaching the interpreter.
//!
//! The classes are defined in Python (`smoothpath/errors.py`) so that users, stubs and
//! `help()` see ordinary classes; this module only instantiates them with the library's
//! message and its numbers as attributes.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use smoothpath::params::ParamError;
use smoothpath::plan::PlanError;
use smoothpath::sim::{SimError, Violation};

/// An instance of `smoothpath.errors.<class>` with message `msg` and `attrs` set on it.
fn raise(py: Python<'_>, class: &str, msg: String, attrs: &[(&str, Py<PyAny>)]) -> PyErr {
    let make = || -> PyResult<PyErr> {
        let cls = py.import("smoothpath.errors")?.getattr(class)?;
        let exc = cls.call1((msg.clone(),))?;
        for (k, v) in attrs {
            exc.setattr(*k, v)?;
        }
        Ok(PyErr::from_value(exc))
    };
    // The package is importable whenever this module is (it is its parent), so this
    // fallback only covers a broken install; it still names the library's error.
    make().unwrap_or_else(|e| PyRuntimeError::new_err(format!("{class}: {msg} ({e})")))
}

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> Py<PyAny> {
    use pyo3::IntoPyObjectExt;
    v.into_py_any(py).unwrap_or_else(|_| py.None())
}

/// A serde value as the Python object `json.loads` would give (dicts, lists, numbers).
pub fn to_py<T: serde::Serialize>(py: Python<'_>, v: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// `smoothpath.errors.ParamError`: a parameter named by its keyword.
pub fn param(py: Python<'_>, e: &ParamError) -> PyErr {
    raise(
        py,
        "ParamError",
        e.to_string(),
        &[
            ("name", obj(py, e.name)),
            ("value", obj(py, e.value.clone())),
            ("reason", obj(py, e.reason)),
        ],
    )
}

/// A `ParamError` this binding finds itself (a keyword, a shape, a type).
pub fn param_msg(py: Python<'_>, name: &str, value: impl std::fmt::Display, reason: &str) -> PyErr {
    let msg = format!("invalid parameter {name}: {value} ({reason})");
    raise(
        py,
        "ParamError",
        msg,
        &[
            ("name", obj(py, name)),
            ("value", obj(py, value.to_string())),
            ("reason", obj(py, reason)),
        ],
    )
}

/// `smoothpath.errors.MapError`.
pub fn map(py: Python<'_>, e: impl std::fmt::Display) -> PyErr {
    raise(py, "MapError", e.to_string(), &[])
}

/// `smoothpath.errors.SimError`.
pub fn sim(py: Python<'_>, e: &SimError) -> PyErr {
    raise(py, "SimError", e.to_string(), &[])
}

/// `smoothpath.errors.BatchError`: an experiment that could not run.
pub fn batch(py: Python<'_>, e: impl std::fmt::Display) -> PyErr {
    raise(py, "BatchError", e.to_string(), &[])
}

/// `smoothpath.errors.LimitsBroken` with every broken limit as a dict.
pub fn limits(py: Python<'_>, broken: &[Violation]) -> PyErr {
    let msg = broken
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ");
    let list: Vec<Py<PyAny>> = broken.iter().map(|v| violation(py, v)).collect();
    raise(py, "LimitsBroken", msg, &[("violations", obj(py, list))])
}

fn violation(py: Python<'_>, v: &Violation) -> Py<PyAny> {
    let d = PyDict::new(py);
    let _ = match v {
        Violation::Clearance { path, value, limit } => d
            .set_item("limit", "min_clearance")
            .and_then(|_| d.set_item("path", path))
            .and_then(|_| d.set_item("value", value))
            .and_then(|_| d.set_item("required", limit)),
        Violation::Contacts { path, value, limit } => d
            .set_item("limit", "max_contacts")
            .and_then(|_| d.set_item("path", path))
            .and_then(|_| d.set_item("value", value))
            .and_then(|_| d.set_item("required", limit)),
    };
    d.into_any().unbind()
}

/// The class of a planning failure: ends that cannot be used, a search that found no
/// path (with the budget that ran out, when one did), or no path keeping the distance.
fn plan_class(e: &PlanError) -> &'static str {
    match e {
        PlanError::StartOutside(_)
        | PlanError::GoalOutside(_)
        | PlanError::StartBlocked(_)
        | PlanError::GoalBlocked(_)
        | PlanError::StartNoPose { .. }
        | PlanError::GoalNoPose { .. } => "BlockedEnd",
        PlanError::NoPath(_)
        | PlanError::TimeLimit { .. }
        | PlanError::NodeBudget(_)
        | PlanError::Se2Budget(_) => "BudgetExhausted",
        PlanError::NoSeedPath { .. } | PlanError::Se2Exhausted(_) => "NoPath",
        PlanError::Unsafe { .. } => "Unsafe",
        PlanError::Param { .. } => "ParamError",
    }
}

/// The numbers a budget failure carries, by name.
fn budget_attrs(py: Python<'_>, e: &PlanError) -> Vec<(&'static str, Py<PyAny>)> {
    match e {
        PlanError::NoPath(n) => vec![
            ("budget", obj(py, "iterations")),
            ("iterations", obj(py, *n)),
        ],
        PlanError::TimeLimit {
            seconds,
            iterations,
        } => vec![
            ("budget", obj(py, "time")),
            ("seconds", obj(py, *seconds)),
            ("iterations", obj(py, *iterations)),
        ],
        PlanError::NodeBudget(n) => vec![("budget", obj(py, "nodes")), ("nodes", obj(py, *n))],
        PlanError::Se2Budget(n) => {
            vec![
                ("budget", obj(py, "expansions")),
                ("expansions", obj(py, *n)),
            ]
        }
        _ => Vec::new(),
    }
}

/// The Python exception of a planning failure: its class by kind, the library's message,
/// `termination` and `failure` (the `plan --json` record's keys), the budget's numbers,
/// and for `Unsafe` its `reason` and the `primary` / `fallback` causes as exceptions.
pub fn plan(py: Python<'_>, e: &PlanError) -> PyErr {
    let class = plan_class(e);
    let mut attrs = vec![
        (
            "termination",
            to_py(py, &e.termination()).unwrap_or(py.None()),
        ),
        ("failure", to_py(py, e).unwrap_or(py.None())),
    ];
    attrs.extend(budget_attrs(py, e));
    if let PlanError::Unsafe {
        reason,
        primary,
        fallback,
    } = e
    {
        attrs.push(("reason", obj(py, reason.clone())));
        let cause = |c: &Option<Box<PlanError>>| match c {
            Some(c) => plan(py, c).into_value(py).into_any(),
            None => py.None(),
        };
        attrs.push(("primary", cause(primary)));
        attrs.push(("fallback", cause(fallback)));
    }
    if let PlanError::Param {
        name,
        value,
        reason,
    } = e
    {
        attrs.push(("name", obj(py, name.clone())));
        attrs.push(("value", obj(py, value.clone())));
        attrs.push(("reason", obj(py, reason.clone())));
    }
    raise(py, class, keywords(&e.to_string()), &attrs)
}

/// The library's messages name the CLI's flags (`raise --max-iterations`); in Python
/// the same settings are keywords (`raise max_iterations`).
fn keywords(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut rest = msg;
    while let Some(at) = rest.find("--") {
        out.push_str(&rest[..at]);
        let flag = &rest[at + 2..];
        let end = flag
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .unwrap_or(flag.len());
        out.push_str(&flag[..end].replace('-', "_"));
        rest = &flag[end..];
    }
    out.push_str(rest);
    out
}

/// Runs `f`, turning a Rust panic into `smoothpath.errors.InternalError` (an `Error`)
/// instead of letting it unwind into the interpreter.
pub fn guard<T>(py: Python<'_>, what: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let text = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(raise(
                py,
                "InternalError",
                format!("{what}: internal error (a bug in smoothpath; please report it): {text}"),
                &[],
            ))
        }
    }
}

/// Runs `f` without the GIL (other Python threads run meanwhile) and inside [`guard`].
pub fn detached<T: Send>(py: Python<'_>, what: &str, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    let r = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    guard(py, what, || match r {
        Ok(v) => Ok(v),
        Err(p) => std::panic::resume_unwind(p),
    })
}
