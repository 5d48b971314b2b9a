//! `smoothpath experiment` and `smoothpath merge`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use rayon::prelude::*;
use serde_json::{json, Value};

use smoothpath::experiment::{
    comparison_md, pipeline_stats, read_pairs, read_records, run_trial, sim_summary, sim_table_csv,
    sim_table_md, simulate_plan, summary, table2_csv, table2_md, table3_csv, table3_md,
    trial_record, Evaluator, ExperimentConfig, PipelineStats, SimStats, Trial,
};
use smoothpath::figure::{colour, plan_figure, sim_figure};
use smoothpath::geom::from_pairs;
use smoothpath::map::Components;
use smoothpath::pipeline::Prepared;
use smoothpath::safety::{FootprintChecker, SafetyParams};
use smoothpath::sim::{Robot, Simulation};
use smoothpath::world::World;

use super::args::{load_world, write_output, PipelineArgs, SimArgs};

/// Flags of `experiment`.
#[derive(Args, Debug)]
pub struct ExperimentArgs {
    /// World: a built-in name or a ROS map_server YAML file.
    #[arg(long, default_value = "paper_office")]
    pub world: String,
    /// Number of random trials (the paper runs 10).
    #[arg(long, default_value_t = 10)]
    pub trials: usize,
    /// Experiment seed; trial k uses a seed mixed from (seed, k).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Start/goal pairs file `{"pairs": [{"start": [x, y], "goal": [x, y]}, …]}`.
    #[arg(long)]
    pub pairs: Option<PathBuf>,
    /// Minimum start–goal distance of random pairs, metres.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub min_distance: f64,
    /// Output folder.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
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
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    #[command(flatten)]
    pub sim: SimArgs,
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

/// Markdown table of the physics statistics.
fn sim_stats_md(stats: &[SimStats]) -> String {
    let mut s = String::from("| Path | Runs | Reached | Stalled | Touched (runs with contact) | Mean contacts | Min clearance: min / p5 / median / mean (m) | Mean time to goal (s) | Start overlaps | Free start: touched | Free start: min clearance min / p5 / median (m) |\n|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---|\n");
    for st in stats {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} ({:.1} %) | {:.2} | {:.4} / {:.4} / {:.4} / {:.4} | {:.2} | {} | {} of {} ({:.1} %) | {:.4} / {:.4} / {:.4} |\n",
            st.path,
            st.runs,
            st.reached,
            st.stalled,
            st.touched,
            100.0 * st.touched as f64 / st.runs.max(1) as f64,
            st.mean_contacts,
            st.min_clearance_min,
            st.min_clearance_p5,
            st.min_clearance_median,
            st.min_clearance_mean,
            st.mean_time_to_goal,
            st.start_overlaps,
            st.free_start_touched,
            st.free_start_runs,
            100.0 * st.free_start_touched as f64 / st.free_start_runs.max(1) as f64,
            st.free_start_min_clearance_min,
            st.free_start_min_clearance_p5,
            st.free_start_min_clearance_median
        ));
    }
    s.push_str("\nStart overlaps: runs whose 0.5 m × 0.3 m footprint, placed at the start point with the heading of the first leg, already overlaps an obstacle (the paper's inflation only keeps the point 0.14 m away). The free-start columns leave those runs out.\n");
    s
}

/// Runs the trials of the (optional) shard in parallel, in index order.
fn run_trials(
    main: &Prepared,
    baseline: Option<&Prepared>,
    components: &Components,
    cfg: &ExperimentConfig,
    eval: &Evaluator,
    indices: &[usize],
    threads: usize,
) -> Result<Vec<Trial>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(indices.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let trials = pool.install(|| {
        indices
            .par_iter()
            .map(|&k| {
                let mut t = run_trial(main, components, cfg, k, eval)?;
                if let Some(b) = baseline {
                    t.baseline = Some(Box::new(run_trial(b, components, cfg, k, eval)?));
                }
                bar.inc(1);
                Ok(t)
            })
            .collect::<Result<Vec<_>, smoothpath::experiment::ExperimentError>>()
    })?;
    bar.finish_and_clear();
    Ok(trials)
}

/// Runs `experiment`.
pub fn run(a: ExperimentArgs) -> Result<()> {
    let params = a.pipeline.to_params()?;
    let safety = a.pipeline.safety_params()?;
    let (robot, controller) = a.sim.to_config(&a.pipeline)?;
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
    let paper = Prepared::new(&world, params);
    let components = Components::new(&paper.inflated);
    let safe = safety.map(|sp| Prepared::with_safety(&world, params, robot, sp));
    let eval = Evaluator {
        sim: (!a.no_sim).then(|| Simulation::new(&world, robot, controller)),
        checker: Some(FootprintChecker::new(
            &world,
            robot,
            safety.unwrap_or(SafetyParams {
                clearance: 0.0,
                tracking_tolerance: 0.0,
                ..SafetyParams::default()
            }),
        )),
    };
    let main = safe.as_ref().unwrap_or(&paper);
    let baseline = safe.as_ref().map(|_| &paper);
    let indices: Vec<usize> = match a.shard {
        Some((i, n)) => (0..cfg.count()).filter(|k| k % n == i).collect(),
        None => (0..cfg.count()).collect(),
    };
    let trials = run_trials(
        main,
        baseline,
        &components,
        &cfg,
        &eval,
        &indices,
        a.threads,
    )?;
    if let Some((i, n)) = a.shard {
        let path = a.out.join(format!("trials-shard-{i}-of-{n}.jsonl"));
        write_output(&path, &jsonl(&trials))?;
        eprintln!(
            "wrote {} ({} trials of shard {i}/{n})",
            path.display(),
            trials.len()
        );
        return Ok(());
    }
    let meta = json!({"world": world.name(), "seed": a.seed, "command": command_line(),
        "robot": robot, "controller": controller, "safety": safety});
    write_results(&a.out, &meta, &trials)?;
    write_figures(&a.out, &world, main, eval.sim.as_ref(), &robot, &trials)?;
    Ok(())
}

/// Runs `merge`.
pub fn merge(a: MergeArgs) -> Result<()> {
    let trials = read_records(&a.files)?;
    let world = trials
        .iter()
        .find_map(|t| t.plan.as_ref().ok().map(|p| p.world.clone()))
        .unwrap_or_default();
    let meta = json!({"world": world, "command": command_line(), "merged_from": a.files});
    write_results(&a.out, &meta, &trials)?;
    Ok(())
}

fn jsonl(trials: &[Trial]) -> Vec<u8> {
    let mut out = Vec::new();
    for t in trials {
        out.extend_from_slice(trial_record(t).to_string().as_bytes());
        out.push(b'\n');
    }
    out
}

/// The comparison rows (paper vs safety) when the trials carry a baseline.
fn comparison(trials: &[Trial]) -> Option<(Vec<PipelineStats>, f64, f64)> {
    let safety = trials
        .iter()
        .find_map(|t| t.plan.as_ref().ok().and_then(|p| p.safety.clone()))?;
    let base: Vec<Trial> = trials
        .iter()
        .filter_map(|t| t.baseline.as_deref().cloned())
        .collect();
    let (d, tol) = (safety.clearance, safety.tracking_tolerance);
    Some((
        vec![
            pipeline_stats("paper", &base, d, tol),
            pipeline_stats("safety", trials, d, tol),
        ],
        d,
        tol,
    ))
}

/// Writes every table, the JSON and the JSON Lines of `trials` into `out`.
fn write_results(out: &Path, meta: &Value, trials: &[Trial]) -> Result<()> {
    let s = summary(trials);
    let has_runs = trials.iter().any(|t| !t.runs.is_empty());
    let stats = sim_summary(trials);
    let cmp = comparison(trials);
    let mut md = format!(
        "# Experiment on `{}`\n\nCommand: `{}`\n\n",
        meta["world"].as_str().unwrap_or(""),
        meta["command"].as_str().unwrap_or("")
    );
    if let Some((rows, d, tol)) = &cmp {
        md.push_str(&format!(
            "## Paper pipeline vs safety pipeline (D_s = {d} m, tracking tolerance {tol} m)\n\n{}\nSuccess: planned and collision-free on the inflated grid (paper), planned and every footprint pose keeping D_s + tolerance (safety). Clearances are the 0.5 m × 0.3 m footprint's distance to the true obstacles; planned = at the headings the tracker holds, physics = driven in rapier2d. The remaining tables are the safety pipeline's.\n\n",
            comparison_md(rows, *d, *tol)
        ));
    }
    md.push_str(&format!(
        "## Table 2: path length before and after optimization\n\n{}\n## Table 3: effect of path pruning\n\n{}\n## Summary\n\n{} trials, {} planned, {} collision-free, {} repaired; after/before length ratio mean {:.3} (min {:.3}, max {:.3}).\n",
        table2_md(trials), table3_md(trials), s.trials, s.planned, s.collision_free, s.repaired, s.mean_ratio, s.min_ratio, s.max_ratio
    ));
    if has_runs {
        md.push_str(&format!(
            "\n## Physics: raw and smoothed paths driven by the robot in rapier2d\n\n{}\n{}",
            sim_stats_md(&stats),
            sim_table_md(trials)
        ));
    }
    let mut json = meta.clone();
    json["trials"] = Value::Array(trials.iter().map(trial_record).collect());
    json["summary"] = serde_json::to_value(&s)?;
    if has_runs {
        json["sim_summary"] = serde_json::to_value(&stats)?;
    }
    if let Some((rows, _, _)) = &cmp {
        json["comparison"] = serde_json::to_value(rows)?;
    }
    let mut bytes = serde_json::to_vec(&json)?;
    bytes.push(b'\n');
    let pairs = json!({"pairs": trials.iter().map(|t| json!({"trial": t.index, "seed": t.seed, "start": [t.start.x, t.start.y], "goal": [t.goal.x, t.goal.y]})).collect::<Vec<_>>()});
    let mut files: Vec<(&str, Vec<u8>)> = vec![
        ("tables.md", md.clone().into_bytes()),
        ("table2.md", table2_md(trials).into_bytes()),
        ("table2.csv", table2_csv(trials).into_bytes()),
        ("table3.md", table3_md(trials).into_bytes()),
        ("table3.csv", table3_csv(trials).into_bytes()),
        ("experiment.json", bytes),
        ("trials.jsonl", jsonl(trials)),
        ("pairs.json", format!("{pairs}\n").into_bytes()),
    ];
    if has_runs {
        files.push(("physics.md", sim_table_md(trials).into_bytes()));
        files.push(("physics.csv", sim_table_csv(trials).into_bytes()));
    }
    if let Some((rows, d, tol)) = &cmp {
        files.push(("comparison.md", comparison_md(rows, *d, *tol).into_bytes()));
    }
    for (name, bytes) in &files {
        write_output(&out.join(name), bytes)?;
    }
    print!("{md}");
    eprintln!("wrote {}", out.display());
    Ok(())
}

/// Figure 3 (a trial that needed repair, else the first planned) and its physics run.
fn write_figures(
    out: &Path,
    world: &World,
    prepared: &Prepared,
    sim: Option<&Simulation>,
    robot: &Robot,
    trials: &[Trial],
) -> Result<()> {
    let pick = trials
        .iter()
        .find(|t| t.plan.as_ref().is_ok_and(|p| p.smoothed.initial_collision))
        .or_else(|| trials.iter().find(|t| t.plan.is_ok()));
    let Some(t) = pick else { return Ok(()) };
    let plan = prepared.plan(t.start, t.goal, t.seed)?;
    plan_figure(
        &world.map,
        &prepared.inflated,
        &plan,
        &prepared.params.smooth,
    )
    .save(&out.join("figure3.png"))
    .context("writing figure3.png")?;
    if let Some(sim) = sim {
        let runs = simulate_plan(sim, &plan.report, true);
        let (raw, smoothed) = (
            from_pairs(&plan.report.raw.points),
            from_pairs(&plan.report.smoothed.points),
        );
        let paths = [
            (raw.as_slice(), colour::RAW),
            (smoothed.as_slice(), colour::PRUNED),
        ];
        sim_figure(
            &world.map,
            robot,
            &paths,
            &runs.iter().collect::<Vec<_>>(),
            1.0,
        )
        .save(&out.join("physics.png"))
        .context("writing physics.png")?;
    }
    Ok(())
}
