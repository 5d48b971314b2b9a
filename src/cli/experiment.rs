//! `smoothpath experiment` and `smoothpath merge`.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use serde_json::json;

use smoothpath::collision::FootprintChecker;
use smoothpath::experiment::{
    controller_record, params_hash, read_pairs, read_records, robot_record, run_batch,
    shard_indices, stamp, tool, world_hash, write_figures, write_jsonl, write_results, Batch,
    Evaluator, ExperimentConfig, Identity, RESULT_FILES,
};
use smoothpath::map::Components;
use smoothpath::output::ResultSet;
use smoothpath::pipeline::Prepared;
use smoothpath::safety::SafetyParams;
use smoothpath::sim::{Limits, Simulation};

use super::args::{flag_error, load_world, BudgetDefaults, LimitArgs, PipelineArgs, SimArgs};
use super::LimitsBroken;

/// Flags of `experiment`.
#[derive(Args, Debug)]
pub struct ExperimentArgs {
    /// World: a built-in name or a ROS map_server YAML file.
    #[arg(long, default_value = "paper_office")]
    pub world: String,
    /// Number of random trials (the paper runs 10; 1 to 10 000 000).
    #[arg(long, default_value_t = ExperimentConfig::default().trials, value_parser = parse_trials)]
    pub trials: usize,
    /// Experiment seed; trial k uses a seed mixed from (seed, k).
    #[arg(long, default_value_t = ExperimentConfig::default().seed)]
    pub seed: u64,
    /// Start/goal pairs file `{"pairs": [{"start": [x, y], "goal": [x, y]}, …]}`.
    #[arg(long)]
    pub pairs: Option<PathBuf>,
    /// Minimum start–goal distance of random pairs, metres.
    #[arg(long, default_value_t = ExperimentConfig::default().min_distance, allow_negative_numbers = true)]
    pub min_distance: f64,
    /// Output folder.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
    /// Worker threads (0 = all cores; at most 4 × the cores).
    #[arg(long, default_value_t = 0, value_parser = parse_threads)]
    pub threads: usize,
    /// Run only shard I of N (0-based; trial k belongs to shard k mod N) and write its
    /// trials as JSON Lines; `smoothpath merge` builds the tables from the pieces.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Plan only: skip the physics runs.
    #[arg(long)]
    pub no_sim: bool,
    /// Keep every physics step's pose in the trial records (large for many trials).
    #[arg(long)]
    pub trajectories: bool,
    /// With --safety: skip the paper pipeline's side-by-side run of every trial (about
    /// half the time; the tables then show the safety pipeline alone).
    #[arg(long, requires = "safety")]
    pub no_baseline: bool,
    /// Exit 0 even when some physics runs could not run (they are counted in the
    /// tables and each trial's `sim_errors`); without it such a batch fails.
    #[arg(long)]
    pub keep_going: bool,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// Flags of `merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Output folder for the tables.
    #[arg(long)]
    pub out: PathBuf,
    /// JSON Lines files written by `experiment --shard`.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// Most trials one command runs: every trial's record is kept until the tables are
/// written (about 120 KB each without physics).
const MAX_TRIALS: usize = 10_000_000;

fn parse_trials(s: &str) -> std::result::Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("expected a whole number of trials, got `{s}`"))?;
    if !(1..=MAX_TRIALS).contains(&n) {
        return Err(format!("must be 1 to {MAX_TRIALS}, got {n}"));
    }
    Ok(n)
}

/// Threads beyond a few per core only cost memory and switching.
fn parse_threads(s: &str) -> std::result::Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("expected a whole number of threads, got `{s}`"))?;
    let max = smoothpath::experiment::max_threads();
    if n > max {
        let per = smoothpath::experiment::MAX_THREADS_PER_CORE;
        return Err(format!(
            "at most {per} × the {} cores = {max}, got {n}",
            max / per
        ));
    }
    Ok(n)
}

fn parse_shard(s: &str) -> std::result::Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected I/N, got `{s}`"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("bad shard index in `{s}`"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("bad shard count in `{s}`"))?;
    if n == 0 || i >= n {
        return Err(format!("shard `{s}`: need 0 <= I < N"));
    }
    Ok((i, n))
}

/// The command line as typed, for the record in the outputs.
fn command_line() -> String {
    let args: Vec<String> = std::env::args().skip(1).collect();
    format!("smoothpath {}", args.join(" "))
}

/// Runs `experiment`.
pub fn run(mut a: ExperimentArgs) -> Result<()> {
    a.pipeline.budget = BudgetDefaults::reproducible(&a.world);
    let params = a.pipeline.to_params()?;
    let safety = a.pipeline.safety_params()?;
    let (robot, controller, harness) = a.sim.to_config(&a.pipeline)?;
    let drive = a.sim.drive_model(&a.pipeline)?;
    let limits = a.limits.limits()?;
    if !(a.min_distance.is_finite() && a.min_distance >= 0.0) {
        bail!(
            "--min-distance must be a non-negative number of metres, got {}",
            a.min_distance
        );
    }
    let world = load_world(&a.world)?;
    let pairs = match &a.pairs {
        Some(p) => Some(read_pairs(p).with_context(|| format!("--pairs {}", p.display()))?),
        None => None,
    };
    let cfg = ExperimentConfig {
        trials: a.trials,
        seed: a.seed,
        pairs,
        min_distance: a.min_distance,
        trajectories: a.trajectories,
        ..ExperimentConfig::default()
    };
    // Pairs always come from the paper's planning grid, so both pipelines see the same.
    let paper = Prepared::new(&world, params).map_err(flag_error)?;
    let components = Components::new(&paper.inflated);
    let safe = match safety {
        Some(sp) => Some(
            Prepared::with_safety(&world, params, robot, sp)
                .and_then(|p| p.verify_with(drive))
                .map_err(flag_error)?,
        ),
        None => None,
    };
    let eval = Evaluator {
        sim: (!a.no_sim).then(|| Simulation::new(&world, robot, controller).with_harness(harness)),
        checker: Some(FootprintChecker::new(
            &world.obstacles,
            robot,
            safety
                .unwrap_or(SafetyParams {
                    clearance: 0.0,
                    tracking_tolerance: 0.0,
                    ..SafetyParams::default()
                })
                .check(),
        )),
    };
    let main = safe.as_ref().unwrap_or(&paper);
    let batch = Batch {
        main,
        baseline: safe.as_ref().filter(|_| !a.no_baseline).map(|_| &paper),
        components: &components,
        cfg: &cfg,
        eval: &eval,
    };
    let identity = Identity {
        tool: tool(),
        world: a.world.clone(),
        world_hash: world_hash(&world.map),
        seed: a.seed,
        trials: cfg.count(),
        params_hash: params_hash(&[
            &params,
            &safety,
            &robot,
            &controller,
            &harness,
            &drive,
            &cfg.min_distance,
            &cfg.pair_retries,
            &cfg.trajectories,
            &cfg.pairs,
        ]),
        pipeline: if safety.is_some() { "safety" } else { "paper" }.into(),
        baseline: batch.baseline.is_some(),
        physics: !a.no_sim,
    };
    let id_value = serde_json::to_value(&identity)?;
    let indices = shard_indices(cfg.count(), a.shard);
    let set = match a.shard {
        None => Some(begin_set(&a.out)?),
        Some(_) => None,
    };
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(indices.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let result = run_batch(&batch, &indices, a.threads, &|| bar.inc(1))?;
    bar.finish_and_clear();
    if let Some((i, n)) = a.shard {
        let path = a.out.join(format!("trials-shard-{i}-of-{n}.jsonl"));
        let stamp = stamp(Some(&id_value), (i, n));
        smoothpath::output::write_atomic_with(&path, |w| write_jsonl(w, &result.trials, &stamp))
            .with_context(|| format!("writing {}", path.display()))?;
        eprintln!(
            "wrote {} ({} trials of shard {i}/{n})",
            path.display(),
            result.trials.len()
        );
        return Ok(());
    }
    let meta = json!({"world": world.name(), "seed": a.seed, "command": command_line(),
        "robot": robot_record(&robot, &controller),
        "controller": controller_record(&controller, &harness), "safety": safety,
        "experiment": id_value});
    let set = set.expect("a result set is staged unless sharded");
    let md = write_results(set.dir(), &meta, &result.trials)?;
    if let Some(shown) = &result.shown {
        write_figures(set.dir(), main, &robot, shown)?;
    }
    set.commit()
        .with_context(|| format!("--out {}: committing the result set", a.out.display()))?;
    print!("{md}");
    eprintln!("wrote {}", a.out.display());
    check_sim_errors(&result.trials, a.keep_going)?;
    check_limits(&result.trials, &limits)
}

/// The smoothed runs of the trials the main pipeline reports as successes must respect
/// the limits (raw runs are the comparison, not the product).
fn check_limits(trials: &[smoothpath::experiment::Trial], limits: &Limits) -> Result<()> {
    let broken: Vec<String> = trials
        .iter()
        .filter(|t| {
            t.plan.as_ref().is_ok_and(|p| {
                p.safety
                    .as_ref()
                    .map_or(p.smoothed.collision_free, |s| s.met)
            })
        })
        .flat_map(|t| {
            t.runs
                .iter()
                .filter(|r| r.path == "smoothed")
                .flat_map(move |r| {
                    let mut r = r.clone();
                    r.path = format!("trial {} smoothed", t.index + 1);
                    r.violations(limits)
                })
        })
        .map(|v| v.to_string())
        .collect();
    if broken.is_empty() {
        Ok(())
    } else {
        Err(LimitsBroken(broken).into())
    }
}

/// A physics run that could not run fails the command (after the results are written)
/// unless `--keep-going` was given.
fn check_sim_errors(trials: &[smoothpath::experiment::Trial], keep_going: bool) -> Result<()> {
    let failed: Vec<String> = trials
        .iter()
        .flat_map(|t| {
            t.sim_errors
                .iter()
                .map(move |e| format!("trial {}: {e}", t.index + 1))
        })
        .collect();
    if failed.is_empty() || keep_going {
        return Ok(());
    }
    bail!(
        "{} physics runs could not run (first: {}); the results were written; pass --keep-going to accept them",
        failed.len(),
        failed[0]
    )
}

/// Stages the result set of `out` (before the batch runs, so a bad `--out` fails fast).
fn begin_set(out: &std::path::Path) -> Result<ResultSet> {
    ResultSet::begin(out, RESULT_FILES).with_context(|| format!("--out {}", out.display()))
}

/// Runs `merge`.
pub fn merge(a: MergeArgs) -> Result<()> {
    let (trials, identity) = read_records(&a.files)?;
    let world = trials
        .iter()
        .find_map(|t| t.plan.as_ref().ok().map(|p| p.world.clone()))
        .unwrap_or_default();
    let meta = json!({"world": world, "seed": identity.seed, "command": command_line(),
        "merged_from": a.files, "experiment": identity});
    let set = begin_set(&a.out)?;
    let md = write_results(set.dir(), &meta, &trials)?;
    set.commit()
        .with_context(|| format!("--out {}: committing the result set", a.out.display()))?;
    print!("{md}");
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
