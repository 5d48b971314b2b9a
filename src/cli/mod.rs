//! Subcommands and their flags.

mod args;
mod bench;
mod diagnose;
mod experiment;
mod hook;
mod io;
mod map;
mod merge;
mod plan;
mod progress;
mod scenario;
mod setting;
mod simulate;
mod summary;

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

/// The subcommands. Their flags are built only for the one invoked (`Command::defer`):
/// the whole tree costs about 1.5 M instructions, three quarters of `smoothpath --version`.
#[derive(Debug)]
enum Command {
    Plan(plan::PlanArgs),
    Experiment(experiment::ExperimentArgs),
    Simulate(simulate::SimulateArgs),
    Merge(experiment::MergeArgs),
    Bench(bench::BenchArgs),
    Scenario(scenario::ScenarioArgs),
    Map(map::MapArgs),
    Worlds(WorldsArgs),
}

/// Name and one-line help of each subcommand, in `--help` order.
const SUBCOMMANDS: [(&str, &str); 8] = [
    ("plan", "Plan one query: inflate, RRT-Connect, prune, smooth, repair"),
    ("experiment", "Reproduce the paper's Tables 2 and 3 over seeded trials"),
    ("simulate", "Drive raw, pruned and smoothed paths with a rigid-body robot in rapier2d"),
    ("merge", "Merge `experiment --shard` JSON Lines into one set of tables (sorted, no gaps or duplicates)"),
    ("bench", "Benchmarks per stage (medians, p90, minima)"),
    ("scenario", "Run a MovingAI `.scen` benchmark: each problem planned (and driven), lengths against the octile optimum and the any-angle length"),
    ("map", "Show a world before planning: its extent, resolution and origin, and with --png where a start or goal may lie (obstacles, unknown, the planner's margin, and with --safety where the footprint keeps D at some heading)"),
    ("worlds", "Regenerate the built-in worlds (YAML + PNG) into a folder"),
];

/// The flags of each subcommand, added when clap builds it.
fn flags_of(name: &str) -> fn(clap::Command) -> clap::Command {
    match name {
        "plan" => deferred::<plan::PlanArgs>,
        "experiment" => deferred::<experiment::ExperimentArgs>,
        "simulate" => deferred::<simulate::SimulateArgs>,
        "merge" => deferred::<experiment::MergeArgs>,
        "bench" => deferred::<bench::BenchArgs>,
        "scenario" => deferred::<scenario::ScenarioArgs>,
        "map" => deferred::<map::MapArgs>,
        _ => deferred::<WorldsArgs>,
    }
}

/// `A`'s flags on its subcommand, whose help line stays the subcommand's own (the flag
/// struct's doc would replace it).
fn deferred<A: clap::Args>(cmd: clap::Command) -> clap::Command {
    let about = SUBCOMMANDS
        .iter()
        .find(|(n, _)| *n == cmd.get_name())
        .map_or("", |(_, a)| a);
    A::augment_args(cmd).about(about)
}

impl Subcommand for Command {
    fn augment_subcommands(cmd: clap::Command) -> clap::Command {
        SUBCOMMANDS.iter().fold(cmd, |cmd, &(name, about)| {
            cmd.subcommand(clap::Command::new(name).about(about).defer(flags_of(name)))
        })
    }

    fn augment_subcommands_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_subcommands(cmd)
    }

    fn has_subcommand(name: &str) -> bool {
        SUBCOMMANDS.iter().any(|(n, _)| *n == name)
    }
}

impl clap::FromArgMatches for Command {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        use clap::FromArgMatches as F;
        let Some((name, sub)) = m.subcommand() else {
            return Err(clap::Error::new(clap::error::ErrorKind::MissingSubcommand));
        };
        args::record_given(sub);
        Ok(match name {
            "plan" => Command::Plan(F::from_arg_matches(sub)?),
            "experiment" => Command::Experiment(F::from_arg_matches(sub)?),
            "simulate" => Command::Simulate(F::from_arg_matches(sub)?),
            "merge" => Command::Merge(F::from_arg_matches(sub)?),
            "bench" => Command::Bench(F::from_arg_matches(sub)?),
            "scenario" => Command::Scenario(F::from_arg_matches(sub)?),
            "map" => Command::Map(F::from_arg_matches(sub)?),
            "worlds" => Command::Worlds(F::from_arg_matches(sub)?),
            _ => return Err(clap::Error::new(clap::error::ErrorKind::InvalidSubcommand)),
        })
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// Flags of `worlds`.
#[derive(clap::Args, Debug)]
struct WorldsArgs {
    /// Output folder.
    #[arg(long, default_value = "worlds")]
    out: std::path::PathBuf,
    /// Instead of the built-in worlds, `clutter` and `maze` drawn from these world seeds
    /// (comma-separated), named `clutter_seed<S>` / `maze_seed<S>`: held-out worlds the
    /// planners were not tuned on.
    #[arg(long, value_delimiter = ',')]
    seeds: Vec<u64>,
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
pub fn run(cli: Cli) -> anyhow::Result<()> {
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
        Command::Merge(a) => merge::merge(a),
        Command::Map(a) => map::run(a, inputs),
        Command::Worlds(a) => {
            let maps: Vec<_> = if a.seeds.is_empty() {
                smoothpath::map::BUILTIN
                    .iter()
                    .filter_map(|name| smoothpath::map::builtin(name))
                    .collect()
            } else {
                a.seeds
                    .iter()
                    .flat_map(|&s| ["clutter", "maze"].map(|k| smoothpath::map::generated(k, s)))
                    .flatten()
                    .collect()
            };
            for map in maps {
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
