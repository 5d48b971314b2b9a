//! `smoothpath experiment`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;
use serde_json::{json, Value};

use smoothpath::experiment::{
    read_pairs, run_trial, summary, table2_csv, table2_md, table3_csv, table3_md, ExperimentConfig,
    Trial,
};
use smoothpath::figure::plan_figure;
use smoothpath::map::Components;
use smoothpath::pipeline::Prepared;

use super::args::{load_world, write_output, PipelineArgs};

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
    #[command(flatten)]
    pub pipeline: PipelineArgs,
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
    }
    Ok(v)
}

/// Runs `experiment`.
pub fn run(a: ExperimentArgs) -> Result<()> {
    let params = a.pipeline.to_params()?;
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
        ..ExperimentConfig::default()
    };
    let prepared = Prepared::new(&world, params);
    let components = Components::new(&prepared.inflated);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()?;
    let trials: Vec<Trial> = pool.install(|| {
        (0..cfg.count())
            .into_par_iter()
            .map(|k| run_trial(&prepared, &components, &cfg, k))
            .collect::<Result<Vec<_>, _>>()
    })?;
    let s = summary(&trials);
    let out = &a.out;
    let md = format!(
        "# Experiment on `{}`\n\nCommand: `smoothpath experiment --world {} --trials {} --seed {}`\n\n## Table 2: path length before and after optimization\n\n{}\n## Table 3: effect of path pruning\n\n{}\n## Summary\n\n{} trials, {} planned, {} collision-free, {} repaired; after/before length ratio mean {:.3} (min {:.3}, max {:.3}).\n",
        world.name(), a.world, cfg.count(), a.seed, table2_md(&trials), table3_md(&trials),
        s.trials, s.planned, s.collision_free, s.repaired, s.mean_ratio, s.min_ratio, s.max_ratio
    );
    let json = json!({
        "world": world.name(),
        "seed": a.seed,
        "trials": trials.iter().map(trial_json).collect::<Result<Vec<_>>>()?,
        "summary": s,
    });
    write_output(&out.join("tables.md"), md.as_bytes())?;
    write_output(&out.join("table2.md"), table2_md(&trials).as_bytes())?;
    write_output(&out.join("table2.csv"), table2_csv(&trials).as_bytes())?;
    write_output(&out.join("table3.md"), table3_md(&trials).as_bytes())?;
    write_output(&out.join("table3.csv"), table3_csv(&trials).as_bytes())?;
    let mut bytes = serde_json::to_vec(&json)?;
    bytes.push(b'\n');
    write_output(&out.join("experiment.json"), &bytes)?;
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
    }
    print!("{md}");
    eprintln!("wrote {}", out.display());
    Ok(())
}
