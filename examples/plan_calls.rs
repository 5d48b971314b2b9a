//! Times repeated library calls of one query, the Rust side of the Python binding's
//! per-call overhead benchmark (`scripts/python_bench.py`):
//! `cargo run --release --example plan_calls -- WORLD SX,SY GX,GY SEED CALLS [D_S]`.
//!
//! The pipeline is the one `smoothpath.Planner(world, safety=D_S)` builds (`plan`'s
//! budget: 10⁶ iterations, 30 s). Prints one JSON object: the median and minimum of
//! `Prepared::plan` alone and of `plan` + the report the binding returns, microseconds.

use std::time::Instant;

use smoothpath::pipeline::PlanReport;
use smoothpath::prelude::*;

fn point(s: &str) -> Result<Point, Box<dyn std::error::Error>> {
    let (x, y) = s.split_once(',').ok_or("a point is X,Y")?;
    Ok(Point::new(x.parse()?, y.parse()?))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [world, start, goal, seed, calls, rest @ ..] = args.as_slice() else {
        return Err("usage: plan_calls WORLD SX,SY GX,GY SEED CALLS [D_S]".into());
    };
    let world = World::builtin(world).ok_or("not a built-in world")?;
    let (start, goal, seed, calls) = (
        point(start)?,
        point(goal)?,
        seed.parse()?,
        calls.parse::<usize>()?,
    );
    let robot = Robot::default();
    let mut params = PipelineParams::for_robot(&robot);
    params.rrt.max_iterations = 1_000_000;
    params.rrt.time_limit = Some(30.0);
    let prepared = match rest.first() {
        Some(d) => {
            let safety = SafetyParams {
                clearance: d.parse()?,
                ..SafetyParams::default()
            };
            Prepared::for_drive(&world, params, DriveModel::new(robot), safety)?
        }
        None => Prepared::new(&world, params)?,
    };
    let (mut alone, mut reported) = (Vec::new(), Vec::new());
    for _ in 0..calls {
        let t = Instant::now();
        std::hint::black_box(prepared.plan(start, goal, seed)?);
        alone.push(t.elapsed().as_secs_f64() * 1e6);
        let t = Instant::now();
        let plan = prepared.plan(start, goal, seed)?;
        let report = PlanReport::new(&plan, &prepared).into_world(&world.frame);
        std::hint::black_box(report);
        reported.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let (min_a, min_r) = (
        alone.iter().copied().fold(f64::INFINITY, f64::min),
        reported.iter().copied().fold(f64::INFINITY, f64::min),
    );
    println!(
        "{{\"calls\": {calls}, \"plan_median_us\": {}, \"plan_min_us\": {min_a}, \"plan_report_median_us\": {}, \"plan_report_min_us\": {min_r}}}",
        median(alone),
        median(reported)
    );
    Ok(())
}
