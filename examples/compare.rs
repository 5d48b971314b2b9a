//! Plans one query on `paper_office`, drives the raw, pruned and smoothed paths in physics
//! and prints one row each: `cargo run --release --example compare [SEED]`.

use smoothpath::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(7);
    let world = World::paper_office();
    let plan = Prepared::new(&world, PipelineParams::default())?.plan(
        Point::new(1.0, 3.0),
        Point::new(8.0, 8.0),
        seed,
    )?;
    let sim = Simulation::new(&world, Robot::default(), Controller::default());
    println!(
        "{:<9} {:>8} {:>8} {:>9} {:>12} {:>10}",
        "path", "length", "reached", "contacts", "min_clear_m", "time_s"
    );
    for (name, pts) in [
        ("raw", &plan.raw.points),
        ("pruned", &plan.pruned.points),
        ("smoothed", &plan.smoothed.samples),
    ] {
        let run = sim.follow(pts)?;
        println!(
            "{:<9} {:>8.2} {:>8} {:>9} {:>12.4} {:>10.2}",
            name,
            path_length(pts),
            run.reached_goal,
            run.contacts,
            run.min_clearance,
            run.duration
        );
    }
    Ok(())
}
