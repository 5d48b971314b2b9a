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
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PIPELINE_PARAMS", planner::PIPELINE_KEYS.to_vec())?;
    Ok(())
}
