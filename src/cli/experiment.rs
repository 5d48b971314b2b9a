//! `smoothpath experiment`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;
use serde_json::{json, Value};

use smoothpath::experiment::{
    read_pairs, run_trial, sim_summary, sim_table_csv, sim_table_md, simulate_plan, summary,
    table2_csv, table2_md, table3_csv, table3_md, ExperimentConfig, SimStats, Trial,
};
use smoothpath::figure::{colour, plan_figure, sim_figure};
use smoothpath::geom::from_pairs;
use smoothpath::map::Components;
use smoothpath::pipeline::Prepared;
use smoothpath::sim::Simulation;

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
    #[arg(long, default_value_t = 3.0)]
    pub min_distance: f64,
    /// Output folder.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Plan only: skip the physics runs.
    #[arg(long)]
    pub no_sim: bool,
    /// Keep every physics step's pose in experiment.json (large for many trials).
    #[arg(long)]
    pub trajectories: bool,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    #[command(flatten)]
    pub sim: SimArgs,
}

fn trial_json(t: &Trial) -> Result<Value> {
    let mut v = match &t.plan {
        Ok(p) => serde_json::to_value(p)?,
        Err(e) => {
            json!({"start": [t.start.x, t.start.y], "goal": [t.goal.x, t.goal.y], "seed": t.seed, "error": e})
        }
    };
    if let Value::Object(m) = &mut v {
        m.insert("trial".into(), json!(t.index));
        m.insert("ok".into(), json!(t.plan.is_ok()));
        if !t.runs.is_empty() {
            m.insert("runs".into(), serde_json::to_value(&t.runs)?);
        }
    }
    Ok(v)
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

/// Runs `experiment`.
pub fn run(a: ExperimentArgs) -> Result<()> {
    let params = a.pipeline.to_params()?;
    let (robot, controller) = a.sim.to_config(a.pipeline.robot_width)?;
    let world = load_world(&a.world)?;
    let pairs = match &a.pairs {
        Some(p) => Some(read_pairs(p).with_context(|| format!("--pairs {}", p.display()))?),
        None => None,
    };
    if !(a.min_distance.is_finite() && a.min_distance >= 0.0) {
        anyhow::bail!(
            "--min-distance must be a non-negative number of metres, got {}",
            a.min_distance
        );
    }
    let cfg = ExperimentConfig {
        trials: a.trials,
        seed: a.seed,
        pairs,
        min_distance: a.min_distance,
        trajectories: a.trajectories,
        ..ExperimentConfig::default()
    };
    let prepared = Prepared::new(&world, params);
    let components = Components::new(&prepared.inflated);
    let sim = (!a.no_sim).then(|| Simulation::new(&world, robot, controller));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()?;
    let trials: Vec<Trial> = pool.install(|| {
        (0..cfg.count())
            .into_par_iter()
            .map(|k| run_trial(&prepared, &components, &cfg, k, sim.as_ref()))
            .collect::<Result<Vec<_>, _>>()
    })?;
    let s = summary(&trials);
    let stats = sim_summary(&trials);
    let physics = if sim.is_some() {
        format!("\n## Physics: raw and smoothed paths driven by the 0.5 m × 0.3 m robot in rapier2d\n\n{}\n{}", sim_stats_md(&stats), sim_table_md(&trials))
    } else {
        String::new()
    };
    let md = format!(
        "# Experiment on `{}`\n\nCommand: `{}`\n\n## Table 2: path length before and after optimization\n\n{}\n## Table 3: effect of path pruning\n\n{}\n## Summary\n\n{} trials, {} planned, {} collision-free, {} repaired; after/before length ratio mean {:.3} (min {:.3}, max {:.3}).\n{}",
        world.name(), command_line(), table2_md(&trials), table3_md(&trials),
        s.trials, s.planned, s.collision_free, s.repaired, s.mean_ratio, s.min_ratio, s.max_ratio, physics
    );
    let mut json = json!({
        "world": world.name(),
        "seed": a.seed,
        "command": command_line(),
        "trials": trials.iter().map(trial_json).collect::<Result<Vec<_>>>()?,
        "summary": s,
    });
    if sim.is_some() {
        json["robot"] = serde_json::to_value(robot)?;
        json["controller"] = serde_json::to_value(controller)?;
        json["sim_summary"] = serde_json::to_value(&stats)?;
    }
    let out = &a.out;
    let mut bytes = serde_json::to_vec(&json)?;
    bytes.push(b'\n');
    let pairs_json = json!({"pairs": trials.iter().map(|t| json!({"trial": t.index, "seed": t.seed, "start": [t.start.x, t.start.y], "goal": [t.goal.x, t.goal.y]})).collect::<Vec<_>>()});
    let mut files: Vec<(&str, Vec<u8>)> = vec![
        ("pairs.json", format!("{pairs_json}\n").into_bytes()),
        ("tables.md", md.clone().into_bytes()),
        ("table2.md", table2_md(&trials).into_bytes()),
        ("table2.csv", table2_csv(&trials).into_bytes()),
        ("table3.md", table3_md(&trials).into_bytes()),
        ("table3.csv", table3_csv(&trials).into_bytes()),
        ("experiment.json", bytes),
    ];
    if sim.is_some() {
        files.push(("physics.md", sim_table_md(&trials).into_bytes()));
        files.push(("physics.csv", sim_table_csv(&trials).into_bytes()));
    }
    for (name, bytes) in &files {
        write_output(&out.join(name), bytes)?;
    }
    // Figure 3: the first trial that needed repair, else the first planned trial.
    let pick = trials
        .iter()
        .find(|t| t.plan.as_ref().is_ok_and(|p| p.smoothed.initial_collision))
        .or_else(|| trials.iter().find(|t| t.plan.is_ok()));
    if let Some(t) = pick {
        let plan = prepared.plan(t.start, t.goal, t.seed)?;
        plan_figure(
            &world.map,
            &prepared.inflated,
            &plan,
            &prepared.params.smooth,
        )
        .save(&out.join("figure3.png"))
        .context("writing figure3.png")?;
        if let Some(sim) = &sim {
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
                &robot,
                &paths,
                &runs.iter().collect::<Vec<_>>(),
                1.0,
            )
            .save(&out.join("physics.png"))
            .context("writing physics.png")?;
        }
    }
    print!("{md}");
    eprintln!("wrote {}", out.display());
    Ok(())
}
