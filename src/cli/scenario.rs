//! `smoothpath scenario`: a MovingAI `.scen` file through the pipeline.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use rayon::prelude::*;

use smoothpath::map::load_scen_with;
use smoothpath::map::ScenProblem;
use smoothpath::plan::PlanError;
use smoothpath::scenario::{
    check_sizes, map_beside, run_problem, summary, ScenarioError, ScenarioRecord,
};
use smoothpath::sim::Simulation;

use super::args::{Inputs, LimitArgs, Outputs, PipelineArgs, SimArgs};
use super::LimitsBroken;

/// The robot a scenario plans for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RobotKind {
    /// The benchmark's own agent: one cell wide, no inflation (and a one-cell square in
    /// physics).
    Point,
    /// The robot of the pipeline flags (0.5 m × 0.3 m by default), at `--resolution`.
    Flags,
}

/// Flags of `scenario`.
#[derive(Args, Debug)]
pub struct ScenarioArgs {
    /// The MovingAI `.scen` problem file.
    #[arg(long)]
    pub scen: PathBuf,
    /// The `.map` file (default: the map the problems name, found beside the `.scen`).
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Buckets to run, `A..B` inclusive (default: all).
    #[arg(long, value_parser = parse_buckets)]
    pub buckets: Option<(u32, u32)>,
    /// At most this many problems per bucket (the first ones of the file).
    #[arg(long)]
    pub per_bucket: Option<usize>,
    /// Output folder for scenario.jsonl and scenario.md.
    #[arg(long, default_value = "scenario")]
    pub out: PathBuf,
    /// The robot: `point` (the benchmark's agent) or `flags` (--robot-length ×
    /// --robot-width, inflated as the pipeline flags say).
    #[arg(long, value_enum, default_value_t = RobotKind::Point)]
    pub robot: RobotKind,
    /// Seed; problem k plans with a seed mixed from (seed, k).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Plan only: no physics runs.
    #[arg(long)]
    pub no_sim: bool,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
}

fn parse_buckets(s: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("expected A..B (two bucket numbers, A ≤ B), got `{s}`");
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let (a, b): (u32, u32) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a > b {
        return Err(bad());
    }
    Ok((a, b))
}

/// The problems in `--buckets`, at most `--per-bucket` of each, in file order (with
/// their 0-based index among all problems).
fn pick<'p>(
    a: &ScenarioArgs,
    problems: &'p [ScenProblem],
) -> Result<Vec<(usize, &'p ScenProblem)>> {
    let (lo, hi) = a.buckets.unwrap_or((0, u32::MAX));
    let mut picked = Vec::new();
    let mut per: std::collections::HashMap<u32, usize> = Default::default();
    for (k, p) in problems.iter().enumerate() {
        let n = per.entry(p.bucket).or_default();
        if (lo..=hi).contains(&p.bucket) && a.per_bucket.is_none_or(|m| *n < m) {
            *n += 1;
            picked.push((k, p));
        }
    }
    if picked.is_empty() {
        return Err(ScenarioError::Empty {
            scen: a.scen.clone(),
            lo,
            hi,
        }
        .into());
    }
    Ok(picked)
}

/// Runs `scenario`.
pub fn run(mut a: ScenarioArgs, inputs: &Inputs) -> Result<()> {
    let scen_arg = format!("--scen {}", a.scen.display());
    let problems = load_scen_with(&a.scen, &inputs.options)
        .map_err(ScenarioError::from)
        .context(scen_arg.clone())?;
    let map_path = match &a.map {
        Some(m) => m.clone(),
        None => map_beside(&a.scen, &problems)?,
    };
    let flag = if a.map.is_some() {
        "--map"
    } else {
        "--scen's map"
    };
    let map_str = map_path.to_string_lossy().into_owned();
    if !map_str.ends_with(".map") {
        bail!("{flag} {map_str}: expected a MovingAI .map file");
    }
    let world = inputs.load_world_as(&map_str, flag)?;
    check_sizes(
        &a.scen,
        &map_path,
        &problems,
        [world.map.width, world.map.height],
    )?;
    let res = world.resolution();
    if a.robot == RobotKind::Point {
        // One cell: the square element of one cell inflates nothing.
        a.pipeline.robot_width = res;
        a.pipeline.robot_length = res;
    }
    let picked = pick(&a, &problems)?;
    let config = a.pipeline.config(&a.sim)?;
    let prepared = config.prepare(&world)?;
    let drive = config.drive;
    let sim = (!a.no_sim).then(|| {
        Simulation::new(&world, drive.robot, drive.controller).with_harness(drive.harness)
    });
    let records: Vec<ScenarioRecord> = picked
        .par_iter()
        .map(|&(k, p)| run_problem(&prepared, sim.as_ref(), p, k, a.seed))
        .collect();
    let mut jsonl = Vec::new();
    for r in &records {
        jsonl.extend_from_slice(r.to_line().as_bytes());
        jsonl.push(b'\n');
    }
    let robot = match a.robot {
        RobotKind::Point => "robot point (one cell)".to_string(),
        RobotKind::Flags => match a.pipeline.shape()? {
            smoothpath::footprint::Footprint::Circle { radius } => {
                format!("robot radius {} m", smoothpath::human::coord(radius))
            }
            f @ (smoothpath::footprint::Footprint::Polygon(_)
            | smoothpath::footprint::Footprint::Compound(_)) => {
                format!("robot footprint {}", f.nav2_string().unwrap_or_default())
            }
            _ => format!(
                "robot {} m × {} m",
                smoothpath::human::coord(a.pipeline.robot_length),
                smoothpath::human::coord(a.pipeline.robot_width)
            ),
        },
    };
    let title = format!(
        "{} at {} m/cell, {} problems, {robot}",
        world.name(),
        smoothpath::human::coord(res),
        records.len(),
    );
    let md = summary(&records, &title);
    print!("{md}");
    std::fs::create_dir_all(&a.out).with_context(|| format!("--out {}", a.out.display()))?;
    let mut outs = Outputs::default();
    outs.add(&a.out.join("scenario.jsonl"), jsonl);
    outs.add(&a.out.join("scenario.md"), md.into_bytes());
    outs.commit()?;
    verdict(&records, &a.limits.limits()?)
}

/// The scenario's end: counts on screen, and a failure exit when problems were not
/// solved (1) or driven runs touched — exit 3 when `--require-clearance` /
/// `--max-contacts` say what is allowed and a run broke them, else 1 for any contact.
fn verdict(records: &[ScenarioRecord], limits: &smoothpath::sim::Limits) -> Result<()> {
    let failed: Vec<(usize, &PlanError)> = records
        .iter()
        .filter_map(|r| Some((r.problem, r.plan.as_ref().err()?)))
        .collect();
    let runs: Vec<(usize, &smoothpath::sim::SimReport)> = records
        .iter()
        .flat_map(|r| {
            let runs = r.runs.iter().flatten();
            runs.filter(|run| run.path == "smoothed")
                .map(|run| (r.problem, run))
        })
        .collect();
    let touched = runs.iter().filter(|(_, r)| r.contacts > 0).count();
    let contacts: usize = runs.iter().map(|(_, r)| r.contacts).sum();
    let least = runs
        .iter()
        .map(|(_, r)| r.min_clearance)
        .fold(f64::INFINITY, f64::min);
    let mut line = format!(
        "scenario: {} of {} problems solved",
        records.len() - failed.len(),
        records.len()
    );
    if !runs.is_empty() {
        line.push_str(&format!(
            "; {touched} of {} driven runs touched ({contacts} contacts), least clearance {} mm",
            runs.len(),
            smoothpath::human::mm(least)
        ));
    }
    eprintln!("{line}");
    if let Some((problem, error)) = failed.first() {
        bail!(
            "{} of {} problems were not solved (first: problem {problem}: {error})",
            failed.len(),
            records.len(),
        );
    }
    if limits.min_clearance.is_some() || limits.max_contacts.is_some() {
        let broken: Vec<String> = runs
            .iter()
            .filter_map(|(k, r)| r.check(limits).err().map(|v| format!("problem {k}: {v}")))
            .collect();
        if !broken.is_empty() {
            return Err(LimitsBroken(broken).into());
        }
    } else if touched > 0 {
        bail!(
            "{touched} of {} driven runs touched an obstacle ({contacts} contacts); pass --max-contacts N to accept contacts",
            runs.len()
        );
    }
    Ok(())
}
