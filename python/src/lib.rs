//! The `smoothpath` Python package's native module (`smoothpath._smoothpath`): worlds,
//! robots and controllers, the planner and its plans, the physics and its runs, and
//! batches of seeded trials, over the `smoothpath` crate. Every call into the library
//! releases the GIL and is guarded, so a Rust panic becomes `smoothpath.InternalError`
//! instead of unwinding into the interpreter.

use pyo3::prelude::*;

mod arrays;
mod batch;
mod errors;
mod planner;
mod robot;
mod sim;
mod world;

/// `(x, y)` as people read it in a repr.
fn fmt_point(p: [f64; 2]) -> String {
    format!("({:.3}, {:.3})", p[0], p[1])
}

/// Panics inside the guard every call into the library runs in: the test suite's proof
/// that a Rust panic reaches Python as `smoothpath.InternalError`, never as an abort.
#[pyfunction]
fn _panic_for_test(py: Python<'_>, detach: bool) -> PyResult<()> {
    if detach {
        errors::detached(py, "_panic_for_test", || {
            panic!("a test panic without the GIL")
        })
    } else {
        errors::guard(py, "_panic_for_test", || panic!("a test panic"))
    }
}

#[pymodule]
fn _smoothpath(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<world::PyWorld>()?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<robot::PyController>()?;
    m.add_class::<planner::PyPlanner>()?;
    m.add_class::<planner::PyPlan>()?;
    m.add_class::<sim::PySimulation>()?;
    m.add_class::<sim::PyRun>()?;
    m.add_function(wrap_pyfunction!(batch::experiment, m)?)?;
    m.add_function(wrap_pyfunction!(robot::read_nav2, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PIPELINE_PARAMS", planner::PIPELINE_KEYS.to_vec())?;
    Ok(())
}
