//! `smoothpath bench`: per-stage timings (medians, p90, minima), never timed tests.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};

use smoothpath::bench;
use smoothpath::experiment::read_pairs_capped;
use smoothpath::sim::Simulation;
use smoothpath::verify::DriveModel;
use smoothpath::world::World;

use super::args::{write_output, BudgetDefaults, Inputs, PipelineArgs, SimArgs};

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
    /// Path quality: smoothed length ÷ the any-angle length (Theta*) for the paper's
    /// pipeline, --shortcut and --optimise on the same random pairs (with --safety, all
    /// three in the safety pipeline). Prints Markdown.
    Optimum(BenchOptimumArgs),
    /// Nearest-neighbour search of the RRT trees: linear scan against the index at 10 to
    /// 10⁵ nodes. Prints Markdown.
    Nearest(BenchNearestArgs),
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

/// Flags of `bench nearest`.
#[derive(Args, Debug)]
pub struct BenchNearestArgs {
    /// Queries per tree size.
    #[arg(long, default_value_t = 2000)]
    queries: usize,
    /// Also write the Markdown here.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Flags of `bench optimum`.
#[derive(Args, Debug)]
pub struct BenchOptimumArgs {
    /// World: a built-in name or a map file.
    #[arg(long, default_value = "paper_office")]
    world: String,
    /// Random pairs (the experiment's sampler: one free component, ≥ 3 m apart).
    #[arg(long, default_value_t = 200)]
    trials: usize,
    /// Seed of the pairs; pair k plans with seed k.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Also write the Markdown here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Which variants to run, comma-separated: paper, shortcut, optimise.
    #[arg(long, value_delimiter = ',', default_value = "paper,shortcut,optimise")]
    variants: Vec<String>,
    /// Also write the figures as JSON here, with every pair's source, ratio and plan time.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
    #[command(flatten)]
    sim: SimArgs,
}

/// Flags of `bench plan`.
#[derive(Args, Debug)]
pub struct BenchPlanArgs {
    /// World: a built-in name, a ROS map_server YAML file, a MovingAI `.map` or a ROS 2
    /// bag (its map on --map-topic).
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
    /// Also write the inflated planning grid as binary PGM (0 = blocked, row 0 at the
    /// top, `# resolution R origin X Y`): the cells a peer planner must plan on.
    #[arg(long)]
    grid_out: Option<PathBuf>,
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
    /// Also write the 500² and 2000² obstacle grids timed here into this folder
    /// (`office_500.pgm`, `office_2000.pgm`), for a peer to time on the same cells.
    #[arg(long)]
    maps_out: Option<PathBuf>,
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
pub fn run(a: BenchArgs, inputs: &Inputs) -> Result<()> {
    match a.what {
        BenchCommand::Plan(a) => bench_plan(a, inputs),
        BenchCommand::Stages(a) => bench_stages(a),
        BenchCommand::Nearest(a) => {
            let md = bench::nearest(&[10, 50, 96, 200, 1000, 10_000, 100_000], a.queries.max(1));
            print!("{md}");
            if let Some(out) = &a.out {
                write_output(out, md.as_bytes())?;
            }
            Ok(())
        }
        BenchCommand::Optimum(a) => bench_optimum(a, inputs),
        BenchCommand::Scaling(mut a) => {
            a.pipeline.budget = BudgetDefaults::reproducible("paper_office");
            let params = a.pipeline.to_params()?;
            let sim = prototype(&a.sim, &a.pipeline)?;
            let md = bench::scaling(params, &sim, a.trials, a.max_size)?;
            print!("{md}");
            if let Some(out) = &a.out {
                write_output(out, md.as_bytes())?;
            }
            Ok(())
        }
    }
}

/// `bench plan`: every pair of a pairs file planned on the prepared world.
fn bench_plan(mut a: BenchPlanArgs, inputs: &Inputs) -> Result<()> {
    a.pipeline.budget = BudgetDefaults::reproducible(&a.world);
    let world = inputs.load_world(&a.world)?;
    let pairs = read_pairs_capped(&a.pairs, inputs.max_file_bytes())
        .with_context(|| format!("--pairs {}", a.pairs.display()))?;
    let prepared = a
        .pipeline
        .prepare(&world, DriveModel::new(a.pipeline.robot()?))?;
    if let Some(path) = &a.grid_out {
        write_output(path, &smoothpath::map::grid_pgm(&prepared.inflated))?;
    }
    let (text, v) = bench::plan(&prepared, &pairs, a.repeat)
        .with_context(|| format!("--pairs {}", a.pairs.display()))?;
    print!("{text}");
    write_json(&a.json, v)
}

/// `bench stages`: the per-stage table, with rapier's floor.
fn bench_stages(mut a: BenchStagesArgs) -> Result<()> {
    a.pipeline.budget = BudgetDefaults::reproducible("paper_office");
    let params = a.pipeline.to_params()?;
    let sim = prototype(&a.sim, &a.pipeline)?;
    if let Some(dir) = &a.maps_out {
        std::fs::create_dir_all(dir).with_context(|| format!("--maps-out {}", dir.display()))?;
    }
    let (text, v) = bench::stages(params, &sim, a.repeat, a.maps_out.as_deref())?;
    print!("{text}");
    write_json(&a.json, v)
}

/// `bench optimum`: path quality of the paper pipeline, --shortcut and --optimise on the same pairs.
fn bench_optimum(mut a: BenchOptimumArgs, inputs: &Inputs) -> Result<()> {
    a.pipeline.budget = BudgetDefaults::reproducible(&a.world);
    let world = inputs.load_world(&a.world)?;
    let drive = a.sim.drive_model(&a.pipeline)?;
    let mut variants = Vec::new();
    for v in &a.variants {
        if !matches!(v.as_str(), "paper" | "shortcut" | "optimise") {
            bail!("--variants: unknown variant `{v}` (expected paper, shortcut, optimise)");
        }
    }
    for (name, shortcut, optimise) in [
        ("paper", false, false),
        ("shortcut", true, false),
        ("optimise", false, true),
    ] {
        if !a.variants.iter().any(|v| v == name) {
            continue;
        }
        let mut p = a.pipeline.clone();
        p.shortcut = shortcut;
        p.optimise = optimise;
        variants.push((name, p.prepare(&world, drive.clone())?));
    }
    let components = smoothpath::map::Components::new(&variants[0].1.inflated);
    let cfg = smoothpath::experiment::ExperimentConfig {
        trials: a.trials,
        seed: a.seed,
        ..Default::default()
    };
    let pairs = (0..a.trials)
        .map(|k| smoothpath::experiment::trial_pair(&variants[0].1, &components, &cfg, k))
        .collect::<Result<Vec<_>, _>>()?;
    let (md, v) = bench::optimum(&variants, &pairs);
    let head = format!(
        "`smoothpath bench optimum --world {} --trials {} --seed {}{}{}` on {}\n\n",
        a.world,
        a.trials,
        a.seed,
        if a.variants.len() == 3 {
            String::new()
        } else {
            format!(" --variants {}", a.variants.join(","))
        },
        a.pipeline
            .safety
            .map(|d| format!(" --safety {d}"))
            .unwrap_or_default(),
        world.name()
    );
    print!("{head}{md}");
    if let Some(out) = &a.out {
        write_output(out, format!("{head}{md}").as_bytes())?;
    }
    write_json(&a.json, v)
}

/// Writes a benchmark's JSON (stamped) to `path`, when asked for.
fn write_json(path: &Option<PathBuf>, v: serde_json::Value) -> Result<()> {
    if let Some(path) = path {
        let mut v = v;
        smoothpath::output::stamp_doc(&mut v, "bench");
        write_output(path, format!("{v:#}\n").as_bytes())?;
    }
    Ok(())
}
