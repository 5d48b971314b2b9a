//! How smooth the commands of the default safety pipeline's runs are, with and without
//! the base's limits: the step-by-step speed law and no angular acceleration limit (the
//! tracker before the limits, `--no-max-angular-accel --step-speed-law`) beside Nav2's
//! `max_angular_accel` (3.2 rad/s²) alone and with the filtered speed law (0.1 s), the
//! defaults.
//!
//! `cargo run --release --example command_smoothness [TRIALS] [WORLD…]` replays
//! `experiment --safety 0.05`'s trials 0..TRIALS (same seeds and pairs) on each world
//! under each setting: the pipeline plans for the setting's controller (its verdict
//! predicts with that controller), every solved plan is driven in physics, and the
//! table (Markdown, stdout) gives the safety result and the command smoothness of the
//! driven runs (speed-acceleration reversals per second, peak jerk, peak angular
//! acceleration), all measured from the physics body's recorded poses and velocities.

use smoothpath::experiment::{run_trial, Evaluator, ExperimentConfig};
use smoothpath::map::Components;
use smoothpath::prelude::*;
use smoothpath::stats::quantile;
use smoothpath::track::smoothness::{measure, Smoothness};
use smoothpath::verify::DriveModel;

/// One setting: its name, the angular acceleration limit and the speed filter.
struct Setting {
    name: &'static str,
    max_angular_accel: Option<f64>,
    speed_smoothing_time: Option<f64>,
}

const SETTINGS: [Setting; 3] = [
    Setting {
        name: "before (no angular limit, step-by-step speed)",
        max_angular_accel: None,
        speed_smoothing_time: None,
    },
    Setting {
        name: "max_angular_accel 3.2",
        max_angular_accel: Some(3.2),
        speed_smoothing_time: None,
    },
    Setting {
        name: "default: max_angular_accel 3.2 + speed smoothing 0.1 s",
        max_angular_accel: Some(3.2),
        speed_smoothing_time: Some(0.1),
    },
];

/// What one world under one setting measured.
#[derive(Default)]
struct Tally {
    solved: usize,
    clean: usize,
    driven: usize,
    min_clearance: f64,
    runs: Vec<Smoothness>,
    time_to_goal: Vec<f64>,
}

fn run(
    world_name: &str,
    setting: &Setting,
    trials: usize,
) -> Result<Tally, Box<dyn std::error::Error>> {
    let world = World::resolve(world_name)?;
    let robot = Robot {
        max_angular_accel: setting.max_angular_accel,
        ..Robot::default()
    };
    let mut model = DriveModel::new(robot.clone());
    model.controller.speed_smoothing_time = setting.speed_smoothing_time;
    let sp = SafetyParams::default();
    let params = PipelineParams::default();
    let paper = Prepared::new(&world, params)?;
    let safe = Prepared::with_safety(&world, params, robot, sp)?.verify_with(model)?;
    let comps = Components::new(&paper.inflated);
    let cfg = ExperimentConfig {
        trials,
        ..Default::default()
    };
    let sim = safe.simulation();
    let mut t = Tally {
        min_clearance: f64::INFINITY,
        ..Tally::default()
    };
    for k in 0..trials {
        let (trial, kept) = run_trial(&safe, &comps, &cfg, k, &Evaluator::default())?;
        let Some((plan, _)) = kept else { continue };
        t.solved += trial.plan.is_ok() as usize;
        let r = sim.follow(&plan)?;
        t.driven += 1;
        if r.reached_goal && r.contacts == 0 && r.min_clearance >= sp.clearance {
            t.clean += 1;
        }
        t.min_clearance = t.min_clearance.min(r.min_clearance);
        if let Some(tg) = r.time_to_goal {
            t.time_to_goal.push(tg);
        }
        let poses = r.trajectory.as_deref().unwrap_or(&[]);
        let v: Vec<(f64, f64)> = r.telemetry.iter().map(|s| (s.vx, s.vy)).collect();
        t.runs.push(measure(poses, &v, r.dt));
    }
    Ok(t)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let trials: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1000);
    let mut worlds: Vec<String> = args.collect();
    if worlds.is_empty() {
        worlds = ["paper_office", "clutter", "maze", "large_office"]
            .map(String::from)
            .to_vec();
    }
    println!("| World | Setting | Solved | Driven clean (reached, 0 contacts, ≥ 0.05 m) | Least physics clearance, m | Reversals per s: median / p90 / max | Peak jerk, m/s³: median / p90 / max | Peak angular accel, rad/s²: median / max | Time to goal, s: median |");
    println!("|---|---|---:|---:|---:|---|---|---|---:|");
    for w in &worlds {
        for s in &SETTINGS {
            let t = run(w, s, trials)?;
            let col = |f: &dyn Fn(&Smoothness) -> f64| -> Vec<f64> {
                let mut v: Vec<f64> = t.runs.iter().map(f).collect();
                v.sort_by(f64::total_cmp);
                v
            };
            let percentile = |v: &[f64], p: f64| quantile(&mut v.to_vec(), p / 100.0);
            let rev = col(&|m| m.reversals_per_second());
            let jerk = col(&|m| m.peak_jerk);
            let ang = col(&|m| m.peak_angular_accel);
            let mut tg = t.time_to_goal.clone();
            tg.sort_by(f64::total_cmp);
            let last = |v: &[f64]| v.last().copied().unwrap_or(f64::NAN);
            println!(
                "| {w} | {} | {}/{trials} | {}/{} | {:.4} | {:.1} / {:.1} / {:.1} | {:.0} / {:.0} / {:.0} | {:.1} / {:.1} | {:.2} |",
                s.name,
                t.solved,
                t.clean,
                t.driven,
                t.min_clearance,
                percentile(&rev, 50.0),
                percentile(&rev, 90.0),
                last(&rev),
                percentile(&jerk, 50.0),
                percentile(&jerk, 90.0),
                last(&jerk),
                percentile(&ang, 50.0),
                last(&ang),
                percentile(&tg, 50.0),
            );
        }
    }
    Ok(())
}
