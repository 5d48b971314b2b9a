//! `smoothpath plan`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use smoothpath::figure::plan_figure;
use smoothpath::geom::Point;
use smoothpath::pipeline::PlanReport;

use super::args::{load_world, parse_point, write_output, Outputs, PipelineArgs, SimArgs};

/// Flags of `plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// World: a built-in name (paper_office, clutter, maze, large_office) or a ROS
    /// map_server YAML file.
    #[arg(long, default_value = "paper_office")]
    pub world: String,
    /// Start X,Y in metres (world frame).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub start: Point,
    /// Goal X,Y in metres (world frame).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub goal: Point,
    /// Planner seed (u64).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the plan JSON here (`-` for stdout).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Draw map, inflation, trees and the three paths into this PNG.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Draw the whole map in the PNG instead of cropping it to the paths.
    #[arg(long)]
    pub whole_map: bool,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    /// The controller a --safety plan is verified for.
    #[command(flatten)]
    pub sim: SimArgs,
}

/// One-paragraph human summary of a plan.
pub fn summary_text(r: &PlanReport) -> String {
    format!(
        "{}: {} iterations, raw {:.2} m ({} pts), pruned {:.2} m ({} pts), smoothed {:.2} m ({} control pts), \
collision_free={}, repair rounds {}, fallback {:?}, total {:.0} us",
        r.world,
        r.iterations,
        r.raw.length,
        r.raw.waypoints,
        r.pruned.length,
        r.pruned.waypoints,
        r.smoothed.length,
        r.control.count,
        r.smoothed.collision_free,
        r.smoothed.repair_rounds,
        r.smoothed.fallback,
        r.timing_us.total
    )
}

/// Runs `plan`.
pub fn run(a: PlanArgs) -> Result<()> {
    a.pipeline.to_params()?;
    a.pipeline.safety_params()?;
    let world = load_world(&a.world)?;
    let prepared = a
        .pipeline
        .prepare(&world, a.sim.drive_model(&a.pipeline)?)?;
    let frame = world.frame;
    let plan = match prepared.plan(frame.to_map(a.start), frame.to_map(a.goal), a.seed) {
        Ok(plan) => plan,
        Err(e) => {
            // A failed query still gets its record, saying which budget ran out.
            if let Some(json) = &a.json {
                let mut v = serde_json::json!({
                    "world": world.name(),
                    "map": world.semantics,
                    "world_hash": prepared.world_hash,
                    "seed": a.seed,
                    "start": [a.start.x, a.start.y],
                    "goal": [a.goal.x, a.goal.y],
                    "solved": false,
                    "termination": e.termination(),
                    "error": e.to_string(),
                    "failure": e,
                });
                smoothpath::output::stamp_doc(&mut v, "plan");
                write_output(json, format!("{v:#}\n").as_bytes())?;
            }
            return Err(e).with_context(|| {
                format!(
                    "planning on {} from {:?} to {:?}",
                    world.name(),
                    a.start,
                    a.goal
                )
            });
        }
    };
    let to_stdout = a.json.as_deref().is_some_and(|p| p.as_os_str() == "-");
    let report = PlanReport::new(&plan, &prepared).into_world(&frame);
    let text = summary_text(&report);
    if to_stdout {
        eprintln!("{text}");
    } else {
        println!("{text}");
    }
    let mut outs = Outputs::default();
    if let Some(png) = &a.png {
        let title = format!("{}: plan, seed {}", world.name(), a.seed);
        let fig = plan_figure(&world.map, &prepared.inflated, &plan, title).whole_map(a.whole_map);
        outs.add(png, fig.png_bytes()?);
    }
    if let Some(json) = &a.json {
        let mut bytes = serde_json::to_vec_pretty(&report)?;
        bytes.push(b'\n');
        outs.add(json, bytes);
    }
    outs.commit()
}
