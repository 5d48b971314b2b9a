//! `smoothpath plan`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use smoothpath::figure::plan_figure;
use smoothpath::geom::Point;
use smoothpath::pipeline::{PlanReport, Prepared};
use smoothpath::plan::PlanError;
use smoothpath::smooth::Fallback;
use smoothpath::world::World;

use super::args::{parse_point, write_output, Inputs, Outputs, PipelineArgs, SimArgs};

/// Flags of `plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// World: a built-in name (paper_office, clutter, maze, large_office), a ROS
    /// map_server YAML file, a MovingAI `.map` or a ROS 2 bag (its map on --map-topic).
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
    /// Write the map and the raw, pruned and smoothed paths as a ROS 2 bag into this
    /// folder (/map, /plan/raw, /plan/pruned, /plan/smoothed), for RViz and Foxglove.
    #[arg(long)]
    pub bag: Option<PathBuf>,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    /// The controller a --safety plan is verified for.
    #[command(flatten)]
    pub sim: SimArgs,
}

/// The human summary of a plan: what was planned and, with `--safety`, the verdict
/// against D_s in one line a person reads first (`SAFE` / `UNSAFE`), every clearance in
/// millimetres and every time in milliseconds.
pub fn summary_text(r: &PlanReport) -> String {
    let pipeline = match &r.safety {
        Some(s) => format!(
            "safety pipeline, D_s {} mm",
            smoothpath::sim::millimetres(s.clearance)
        ),
        None => "paper pipeline".to_string(),
    };
    let fallback = match r.smoothed.fallback {
        Fallback::None => String::new(),
        f => format!(", fallback {}", name(serde_json::to_value(f))),
    };
    let mut text = format!(
        "{} ({pipeline}, planner {}): {} iterations; raw {:.2} m ({} points), pruned {:.2} m ({} points), smoothed {:.2} m ({} control points); {} on the planning grid, {} repair rounds{fallback}; {:.1} ms",
        r.world,
        name(serde_json::to_value(r.planner)),
        r.iterations,
        r.raw.length,
        r.raw.waypoints,
        r.pruned.length,
        r.pruned.waypoints,
        r.smoothed.length,
        r.control.count,
        if r.smoothed.collision_free { "collision-free" } else { "COLLIDING" },
        r.smoothed.repair_rounds,
        r.timing_us.total / 1000.0
    );
    if let Some(s) = &r.safety {
        text.push('\n');
        text.push_str(&verdict_line(s));
    }
    text
}

/// A unit enum by its contract name (`rrt-connect`, `tripled_polyline`), not Rust's.
fn name(v: serde_json::Result<serde_json::Value>) -> String {
    v.ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// `SAFE: …` / `UNSAFE: …` with the planned, proven and predicted clearances against what
/// each must keep.
pub(super) fn verdict_line(s: &smoothpath::safety::SafetyReport) -> String {
    let mm = |m: f64| format!("{} mm", smoothpath::sim::millimetres(m));
    let mut line = format!(
        "{}: planned footprint clearance {} (needs {}: D_s + {} tracking tolerance)",
        if s.met { "SAFE" } else { "UNSAFE" },
        mm(s.min_planned_clearance),
        mm(s.required_clearance),
        mm(s.tracking_tolerance)
    );
    if let Some(p) = &s.prediction {
        line.push_str(&format!(
            "; driven by {} (heading {}): proven {}, predicted {} (needs {}: D_s + {} margin)",
            name(serde_json::to_value(p.controller)),
            name(serde_json::to_value(p.heading)),
            mm(p.verdict.proven_clearance),
            mm(p.verdict.predicted_min_clearance),
            mm(p.required_clearance),
            mm(p.margin)
        ));
    } else {
        line.push_str("; no driving controller was predicted");
    }
    line
}

/// A refused query: its record still written with `--json` (the failure shape, saying
/// which budget ran out), why on the terminal, the ends drawn with `--png`; the error the
/// command exits with.
fn refused(a: &PlanArgs, world: &World, prepared: &Prepared, e: PlanError) -> anyhow::Error {
    match refused_outputs(a, world, prepared, &e) {
        Ok(()) => planning_error(a, world, e),
        Err(write) => write,
    }
}

/// What a refused query still writes and says.
fn refused_outputs(a: &PlanArgs, world: &World, prepared: &Prepared, e: &PlanError) -> Result<()> {
    let frame = world.frame;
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
    if let Some(why) = super::diagnose::of_error(world, &prepared.inflated, e) {
        eprintln!("{why}");
    }
    // The picture a person needs most now: where the ends are, and which was refused.
    if let Some(png) = &a.png {
        let ends = (frame.to_map(a.start), frame.to_map(a.goal));
        super::diagnose::write_failure_png(png, a.whole_map, (world, prepared), ends, e)?;
    }
    Ok(())
}

/// The error a refused query exits with: the planner's cause, with where it was asked.
fn planning_error(a: &PlanArgs, world: &World, e: PlanError) -> anyhow::Error {
    let verdict = if a.pipeline.safety.is_some() {
        "NO SAFE PATH: "
    } else {
        ""
    };
    anyhow::Error::new(e).context(format!(
        "{verdict}planning on {} from ({:.3}, {:.3}) to ({:.3}, {:.3})",
        world.name(),
        a.start.x,
        a.start.y,
        a.goal.x,
        a.goal.y
    ))
}

/// Runs `plan`.
pub fn run(a: PlanArgs, inputs: &Inputs) -> Result<()> {
    if a.bag.as_deref().is_some_and(|p| p.as_os_str() == "-") {
        anyhow::bail!("--bag -: a bag is a folder (metadata.yaml and an MCAP file); give its path");
    }
    let config = a.pipeline.config(&a.sim)?;
    let world = inputs.load_world(&a.world)?;
    let prepared = config.prepare(&world)?;
    let frame = world.frame;
    let plan = match prepared.plan(frame.to_map(a.start), frame.to_map(a.goal), a.seed) {
        Ok(plan) => plan,
        Err(e) => return Err(refused(&a, &world, &prepared, e)),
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
        let title = format!(
            "{}: {}, plan, seed {}",
            world.name(),
            prepared.describe(),
            a.seed
        );
        let fig = plan_figure(&world.map, &prepared.inflated, &plan, title).whole_map(a.whole_map);
        outs.add(png, fig.png_bytes()?);
    }
    if let Some(json) = &a.json {
        let mut bytes = serde_json::to_vec_pretty(&report)?;
        bytes.push(b'\n');
        outs.add(json, bytes);
    }
    if let Some(dir) = &a.bag {
        let paths = smoothpath::ros::bag::PlannedPath::of_plan(&world, &plan);
        let name = super::args::bag_name(dir);
        let bag =
            smoothpath::ros::bag::simulation_bag(&name, &world, &config.drive.robot, &paths, &[])?;
        super::args::add_bag(&mut outs, dir, bag);
    }
    outs.commit()
}
