//! `smoothpath bench`: per-stage timings (medians, p90, minima), never timed tests.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};

use smoothpath::bench;
use smoothpath::experiment::read_pairs;
use smoothpath::sim::Simulation;
use smoothpath::verify::DriveModel;
use smoothpath::world::World;

use super::args::{load_world, write_output, BudgetDefaults, PipelineArgs, SimArgs};

/// Benchmarks.
#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    what: BenchCommand,
}

#[derive(Subcommand, Debug)]
enum BenchCommand {
    /// Plan every pair of a pairs file (pair k with seed k): plan, prune, smooth, total.
    Plan(BenchPlanArgs),
    /// Every other stage: inflation, distance transform, collider build, simulation step,
    /// whole trial.
    Stages(BenchStagesArgs),
    /// Scaling: time against map size (the same 10 m office at 500² to 4000² px), plan time
    /// against start–goal distance, and per-stage shares. Prints Markdown.
    Scaling(BenchScalingArgs),
}

/// Flags of `bench scaling`.
#[derive(Args, Debug)]
pub struct BenchScalingArgs {
    /// Trials per map size.
    #[arg(long, default_value_t = 100)]
    trials: usize,
    /// Largest map side in pixels (500, 1000, 2000, 4000 up to this).
    #[arg(long, default_value_t = 4000)]
    max_size: usize,
    /// Also write the Markdown here.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
    #[command(flatten)]
    sim: SimArgs,
}

/// Flags of `bench plan`.
#[derive(Args, Debug)]
pub struct BenchPlanArgs {
    /// World: a built-in name or a ROS map_server YAML file.
    #[arg(long, default_value = "paper_office")]
    world: String,
    /// Pairs file, the format `experiment --pairs` reads.
    #[arg(long)]
    pairs: PathBuf,
    /// Repetitions of the whole pair list.
    #[arg(long, default_value_t = 5)]
    repeat: usize,
    /// Also write the figures as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

/// Flags of `bench stages`.
#[derive(Args, Debug)]
pub struct BenchStagesArgs {
    /// Repetitions per measurement.
    #[arg(long, default_value_t = 20)]
    repeat: usize,
    /// Also write the figures as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
    #[command(flatten)]
    sim: SimArgs,
}

/// The robot, tracker and harness of the flags, as a simulation the benchmarks copy.
fn prototype(sim: &SimArgs, pipeline: &PipelineArgs) -> Result<Simulation> {
    let (robot, controller, harness) = sim.to_config(pipeline)?;
    Ok(Simulation::new(&World::paper_office(), robot, controller).with_harness(harness))
}

/// Runs `bench`.
pub fn run(a: BenchArgs) -> Result<()> {
    match a.what {
        BenchCommand::Plan(mut a) => {
            a.pipeline.budget = BudgetDefaults::reproducible(&a.world);
            let world = load_world(&a.world)?;
            let pairs =
                read_pairs(&a.pairs).with_context(|| format!("--pairs {}", a.pairs.display()))?;
            let prepared = a
                .pipeline
                .prepare(&world, DriveModel::new(a.pipeline.robot()))?;
            let (text, v) = bench::plan(&prepared, &pairs, a.repeat)
                .with_context(|| format!("--pairs {}", a.pairs.display()))?;
            print!("{text}");
            if let Some(path) = &a.json {
                write_output(path, format!("{v:#}\n").as_bytes())?;
            }
        }
        BenchCommand::Stages(mut a) => {
            a.pipeline.budget = BudgetDefaults::reproducible("paper_office");
            let params = a.pipeline.to_params()?;
            let sim = prototype(&a.sim, &a.pipeline)?;
            let (text, v) = bench::stages(params, &sim, a.repeat)?;
            print!("{text}");
            if let Some(path) = &a.json {
                write_output(path, format!("{v:#}\n").as_bytes())?;
            }
        }
        BenchCommand::Scaling(mut a) => {
            a.pipeline.budget = BudgetDefaults::reproducible("paper_office");
            let params = a.pipeline.to_params()?;
            let sim = prototype(&a.sim, &a.pipeline)?;
            let md = bench::scaling(params, &sim, a.trials, a.max_size)?;
            print!("{md}");
            if let Some(out) = &a.out {
                write_output(out, md.as_bytes())?;
            }
        }
    }
    Ok(())
}
