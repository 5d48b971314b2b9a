//! Subcommands and their flags.

mod args;
mod bench;
mod diagnose;
mod experiment;
mod hook;
mod map;
mod plan;
mod progress;
mod scenario;
mod simulate;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// Smooth, collision-free RRT-Connect path planning, validated in rigid-body physics.
#[derive(Parser, Debug)]
#[command(name = "smoothpath", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Largest map accepted, in cells (checked before anything is allocated).
    #[arg(long, global = true, default_value_t = smoothpath::map::MAX_CELLS, value_parser = clap::value_parser!(usize))]
    max_cells: usize,
    /// Largest text input read whole, in bytes: path files, pairs, map YAML, `.scen`
    /// (checked before reading; journals and shards are read a line at a time instead).
    #[arg(long, global = true, default_value_t = smoothpath::input::MAX_FILE_BYTES, value_parser = clap::value_parser!(u64).range(1..))]
    max_file_bytes: u64,
    /// Unknown map cells (occupancy −1): `blocked` (obstacles) or `free` (Nav2 planners'
    /// `allow_unknown`).
    #[arg(long, global = true, default_value_t = smoothpath::map::Unknown::Blocked)]
    unknown: smoothpath::map::Unknown,
    /// Lowest occupancy value (1–100) that blocks; lower values (`scale` / `raw` maps) are
    /// free to the planner, which has no cost term (Nav2's `lethal_cost_threshold`).
    #[arg(long, global = true, default_value_t = 100, value_parser = clap::value_parser!(u8).range(1..=100))]
    lethal_threshold: u8,
    /// Metres per cell of MovingAI `.map` files, which state no scale (default 0.05;
    /// a YAML map states its own, and the flag is refused with one).
    #[arg(long, global = true, allow_negative_numbers = true)]
    resolution: Option<f64>,
    /// The topic of a `--world` ROS 2 bag (a folder with `metadata.yaml`, or a `.mcap`
    /// file) that holds the map, as `nav_msgs/msg/OccupancyGrid` (the last message is used).
    #[arg(long, global = true, default_value = "/map")]
    map_topic: String,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Plan one query: inflate, RRT-Connect, prune, smooth, repair.
    Plan(plan::PlanArgs),
    /// Reproduce the paper's Tables 2 and 3 over seeded trials.
    Experiment(experiment::ExperimentArgs),
    /// Drive raw, pruned and smoothed paths with a rigid-body robot in rapier2d.
    Simulate(simulate::SimulateArgs),
    /// Merge `experiment --shard` JSON Lines into one set of tables (sorted, no gaps or
    /// duplicates).
    Merge(experiment::MergeArgs),
    /// Benchmarks per stage (medians, p90, minima).
    Bench(bench::BenchArgs),
    /// Run a MovingAI `.scen` benchmark: each problem planned (and driven), lengths
    /// against the octile optimum and the any-angle length.
    Scenario(scenario::ScenarioArgs),
    /// Show a world before planning: its extent, resolution and origin, and with --png
    /// where a start or goal may lie (obstacles, unknown, the planner's margin, and with
    /// --safety where the footprint keeps D at some heading).
    Map(map::MapArgs),
    /// Regenerate the built-in worlds (YAML + PNG) into a folder.
    Worlds(WorldsArgs),
}

/// Flags of `worlds`.
#[derive(clap::Args, Debug)]
struct WorldsArgs {
    /// Output folder.
    #[arg(long, default_value = "worlds")]
    out: std::path::PathBuf,
}

/// Runs that broke `--require-clearance` / `--max-contacts`: the command exits with 3.
#[derive(Debug)]
pub struct LimitsBroken(pub Vec<String>);

impl std::fmt::Display for LimitsBroken {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} run(s) broke the limits", self.0.len())
    }
}

impl std::error::Error for LimitsBroken {}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    let options = smoothpath::map::LoadOptions {
        unknown: cli.unknown,
        lethal_threshold: cli.lethal_threshold,
        movingai_resolution: cli
            .resolution
            .unwrap_or(smoothpath::map::MOVINGAI_RESOLUTION),
        max_cells: cli.max_cells,
        max_file_bytes: cli.max_file_bytes,
    };
    let inputs = &args::Inputs::new(options, cli.resolution, cli.map_topic);
    match cli.command {
        Command::Plan(a) => plan::run(a, inputs),
        Command::Experiment(a) => experiment::run(a, inputs),
        Command::Simulate(a) => simulate::run(a, inputs),
        Command::Bench(a) => bench::run(a, inputs),
        Command::Scenario(a) => scenario::run(a, inputs),
        Command::Merge(a) => experiment::merge(a),
        Command::Map(a) => map::run(a, inputs),
        Command::Worlds(a) => {
            for name in smoothpath::map::BUILTIN {
                let map = smoothpath::map::builtin(name).expect("built-in world");
                let path = smoothpath::map::write_world(&map, &a.out)?;
                eprintln!(
                    "wrote {} ({} x {} px)",
                    path.display(),
                    map.width,
                    map.height
                );
            }
            Ok(())
        }
    }
}
