//! `smoothpath bench`: per-stage timings (medians, p90, minima), never timed tests.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use serde_json::json;

use smoothpath::experiment::read_pairs;
use smoothpath::geom::Point;
use smoothpath::inflate::{dilate_square, squared_distance_cells};
use smoothpath::map::{office_grid, Components};
use smoothpath::pipeline::Prepared;
use smoothpath::sim::Simulation;
use smoothpath::stats::quantile;
use smoothpath::world::World;

use super::args::{load_world, write_output, PipelineArgs, SimArgs};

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

/// Median, p90 and minimum of a sample, µs.
#[derive(Clone, Copy, Debug, serde::Serialize)]
struct Stats {
    median_us: f64,
    p90_us: f64,
    min_us: f64,
    n: usize,
}

fn stats(mut v: Vec<f64>) -> Stats {
    Stats {
        median_us: quantile(&mut v, 0.5),
        p90_us: quantile(&mut v, 0.9),
        min_us: quantile(&mut v, 0.0),
        n: v.len(),
    }
}

fn time_us(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64() * 1e6
}

/// Runs `bench`.
pub fn run(a: BenchArgs) -> Result<()> {
    match a.what {
        BenchCommand::Plan(a) => plan(a),
        BenchCommand::Stages(a) => stages(a),
        BenchCommand::Scaling(a) => scaling(a),
    }
}

fn plan(a: BenchPlanArgs) -> Result<()> {
    a.pipeline.to_params()?;
    let world = load_world(&a.world)?;
    let pairs = read_pairs(&a.pairs).with_context(|| format!("--pairs {}", a.pairs.display()))?;
    let prepared = a.pipeline.prepare(&world)?;
    let (mut plan, mut prune, mut smooth, mut total) = (vec![], vec![], vec![], vec![]);
    let mut post = vec![];
    let mut failures = 0;
    for _ in 0..a.repeat.max(1) {
        for (k, (s, g)) in pairs.iter().enumerate() {
            match prepared.plan(*s, *g, k as u64) {
                Ok(p) => {
                    let t = &p.report.timing_us;
                    plan.push(t.plan);
                    prune.push(t.prune);
                    smooth.push(t.smooth);
                    post.push(t.prune + t.smooth);
                    total.push(t.total);
                }
                Err(_) => failures += 1,
            }
        }
    }
    if plan.is_empty() {
        anyhow::bail!("--pairs {}: no pair could be planned", a.pairs.display());
    }
    let st = [
        ("plan", stats(plan)),
        ("prune", stats(prune)),
        ("smooth", stats(smooth)),
        ("prune_smooth_repair", stats(post)),
        ("total", stats(total)),
    ];
    println!(
        "{} pairs x {} repeats on {} ({} failed)",
        pairs.len(),
        a.repeat,
        world.name(),
        failures
    );
    println!(
        "{:<20} {:>12} {:>12} {:>12}",
        "stage", "median_us", "p90_us", "min_us"
    );
    for (name, s) in &st {
        println!(
            "{:<20} {:>12.1} {:>12.1} {:>12.1}",
            name, s.median_us, s.p90_us, s.min_us
        );
    }
    if let Some(path) = &a.json {
        let stages: serde_json::Map<String, serde_json::Value> = st
            .iter()
            .map(|(n, s)| (n.to_string(), serde_json::to_value(s).unwrap_or_default()))
            .collect();
        let v = json!({"world": world.name(), "stages": stages, "pairs": pairs.len(), "repeat": a.repeat, "failures": failures});
        write_output(path, format!("{v:#}\n").as_bytes())?;
    }
    Ok(())
}

fn stages(a: BenchStagesArgs) -> Result<()> {
    let params = a.pipeline.to_params()?;
    let (robot, controller) = a.sim.to_config(&a.pipeline)?;
    let n = a.repeat.max(1);
    let mut rows: Vec<(String, Stats)> = Vec::new();
    let mut add = |name: String, s: Stats| {
        println!(
            "{:<44} {:>12.1} {:>12.1} {:>12.1}",
            name, s.median_us, s.p90_us, s.min_us
        );
        rows.push((name, s));
    };
    println!(
        "{:<44} {:>12} {:>12} {:>12}",
        "stage", "median_us", "p90_us", "min_us"
    );
    let tmp = std::env::temp_dir().join(format!("smoothpath-bench-{}", std::process::id()));
    for (tiles, label) in [(1usize, "500x500"), (4, "2000x2000")] {
        let world = World::from_map(office_grid("bench", tiles, 0.02));
        let yaml = smoothpath::map::write_world(&world.map, &tmp)?;
        let s = stats(
            (0..n)
                .map(|_| time_us(|| drop(std::hint::black_box(World::load(&yaml)))))
                .collect(),
        );
        add(format!("map load (YAML + PNG), {label}"), s);
        let g = &world.obstacles;
        for w in [15usize, 31, 51] {
            let s = stats(
                (0..n)
                    .map(|_| time_us(|| drop(std::hint::black_box(dilate_square(g, (w - 1) / 2)))))
                    .collect(),
            );
            add(format!("inflate square {w} px, {label}"), s);
        }
        let s = stats(
            (0..n)
                .map(|_| time_us(|| drop(std::hint::black_box(squared_distance_cells(g)))))
                .collect(),
        );
        add(format!("exact EDT, {label}"), s);
        let s = stats(
            (0..n)
                .map(|_| {
                    time_us(|| {
                        drop(std::hint::black_box(Simulation::new(
                            &world, robot, controller,
                        )))
                    })
                })
                .collect(),
        );
        add(format!("obstacle rectangles, {label}"), s);
    }
    let _ = std::fs::remove_dir_all(&tmp);
    // Collider build, simulation step and whole trial on paper_office.
    let world = World::paper_office();
    let prepared = Prepared::new(&world, params);
    let sim = Simulation::new(&world, robot, controller);
    let rects = smoothpath::sim::obstacle_rects(&world.obstacles);
    let s = stats(
        (0..n)
            .map(|_| {
                time_us(|| {
                    drop(std::hint::black_box(smoothpath::sim::PhysicsScene::new(
                        rects.clone(),
                        &robot,
                        Point::new(1.0, 3.0),
                        0.0,
                        0.01,
                    )))
                })
            })
            .collect(),
    );
    add(
        format!("collider build ({} colliders), paper_office", rects.len()),
        s,
    );
    let comps = Components::new(&prepared.inflated);
    let eval = smoothpath::experiment::Evaluator {
        sim: Some(sim.clone()),
        checker: None,
    };
    let cfg = smoothpath::experiment::ExperimentConfig::default();
    let mut step_us = Vec::new();
    let mut trial_us = Vec::new();
    let mut sim_seconds = 0.0;
    let mut wall = 0.0;
    for k in 0..n {
        let t0 = Instant::now();
        let trial = smoothpath::experiment::run_trial(&prepared, &comps, &cfg, k, &eval)?;
        let us = t0.elapsed().as_secs_f64() * 1e6;
        trial_us.push(us);
        if let Ok(p) = &trial.plan {
            let path = smoothpath::geom::from_pairs(&p.smoothed.points);
            let t1 = Instant::now();
            let run = sim.follow(&path)?;
            let el = t1.elapsed().as_secs_f64();
            step_us.push(el * 1e6 / run.steps.max(1) as f64);
            sim_seconds += run.duration;
            wall += el;
        }
    }
    add(
        "simulation step incl. clearance (per step)".into(),
        stats(step_us),
    );
    add(
        "whole trial: plan + raw & smoothed physics".into(),
        stats(trial_us),
    );
    let rtf = sim_seconds / wall.max(1e-12);
    println!(
        "real-time factor (smoothed runs): {rtf:.0}x, {:.0} steps/s",
        sim_seconds / controller.dt / wall.max(1e-12)
    );
    if let Some(path) = &a.json {
        let stages: serde_json::Map<String, serde_json::Value> = rows
            .iter()
            .map(|(n, s)| (n.clone(), serde_json::to_value(s).unwrap_or_default()))
            .collect();
        let v = json!({"stages": stages, "real_time_factor": rtf});
        write_output(path, format!("{v:#}\n").as_bytes())?;
    }
    Ok(())
}

fn median(mut v: Vec<f64>) -> f64 {
    quantile(&mut v, 0.5)
}

fn scaling(a: BenchScalingArgs) -> Result<()> {
    let params = a.pipeline.to_params()?;
    let (robot, controller) = a.sim.to_config(&a.pipeline)?;
    let cfg = smoothpath::experiment::ExperimentConfig {
        trials: a.trials,
        ..Default::default()
    };
    let mut md = String::from("## Time against map size (the same 10 m × 10 m office, finer resolution)\n\n| Map (px) | m/px | Inflation (µs) | RRT-Connect median (µs) | Prune+smooth+repair median (µs) | Whole trial median (ms) | Solved |\n|---:|---:|---:|---:|---:|---:|---:|\n");
    let mut shares = String::new();
    for n in [500usize, 1000, 2000, 4000]
        .into_iter()
        .filter(|&n| n <= a.max_size)
    {
        let world = World::from_map(office_grid("scaled_office", 1, 10.0 / n as f64));
        let prepared = Prepared::new(&world, params);
        let comps = Components::new(&prepared.inflated);
        let eval = smoothpath::experiment::Evaluator {
            sim: Some(Simulation::new(&world, robot, controller)),
            checker: None,
        };
        let (mut plan, mut post, mut trial, mut simt) = (vec![], vec![], vec![], vec![]);
        let mut solved = 0;
        for k in 0..a.trials {
            let t0 = Instant::now();
            let t = smoothpath::experiment::run_trial(&prepared, &comps, &cfg, k, &eval)?;
            let whole = t0.elapsed().as_secs_f64() * 1e6;
            if let Ok(p) = &t.plan {
                solved += 1;
                plan.push(p.timing_us.plan);
                post.push(p.timing_us.prune + p.timing_us.smooth);
                simt.push(whole - p.timing_us.total);
                trial.push(whole);
            }
        }
        md.push_str(&format!(
            "| {n}² | {:.4} | {:.0} | {:.1} | {:.1} | {:.2} | {solved}/{} |\n",
            10.0 / n as f64,
            prepared.inflate_us,
            median(plan.clone()),
            median(post.clone()),
            median(trial.clone()) / 1e3,
            a.trials
        ));
        if n == 500 {
            let sum = |v: &[f64]| v.iter().sum::<f64>();
            let total = sum(&trial);
            shares = format!(
                "## Where the cost goes (500², {} trials: plan, then raw and smoothed paths in physics)\n\n| Stage | Share of trial time |\n|---|---:|\n| RRT-Connect | {:.1} % |\n| Prune + smooth + repair | {:.1} % |\n| Physics (two runs, clearance every step) | {:.1} % |\n",
                a.trials, 100.0 * sum(&plan) / total, 100.0 * sum(&post) / total, 100.0 * sum(&simt) / total
            );
        }
    }
    // Plan time against straight-line distance on the paper world.
    let world = World::paper_office();
    let prepared = Prepared::new(&world, params);
    let comps = Components::new(&prepared.inflated);
    let cfg = smoothpath::experiment::ExperimentConfig {
        min_distance: 0.5,
        ..Default::default()
    };
    let mut buckets: Vec<Vec<f64>> = vec![Vec::new(); 6];
    for k in 0..(a.trials * 10) {
        let t = smoothpath::experiment::run_trial(&prepared, &comps, &cfg, k, &Default::default())?;
        if let Ok(p) = &t.plan {
            let d = (t.goal - t.start).norm();
            buckets[((d / 2.0) as usize).min(5)].push(p.timing_us.plan);
        }
    }
    md.push_str("\n## RRT-Connect time against straight-line start–goal distance (paper_office)\n\n| Distance (m) | Plans | Median (µs) | p90 (µs) |\n|---|---:|---:|---:|\n");
    for (b, v) in buckets.into_iter().enumerate() {
        if v.is_empty() {
            continue;
        }
        let s = stats(v);
        let label = if b == 5 {
            "≥ 10".to_string()
        } else {
            format!("{}–{}", 2 * b, 2 * b + 2)
        };
        md.push_str(&format!(
            "| {label} | {} | {:.1} | {:.1} |\n",
            s.n, s.median_us, s.p90_us
        ));
    }
    md.push('\n');
    md.push_str(&shares);
    print!("{md}");
    if let Some(out) = &a.out {
        write_output(out, md.as_bytes())?;
    }
    Ok(())
}
