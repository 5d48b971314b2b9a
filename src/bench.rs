//! Benchmarks per stage (medians, p90, minima), never timed tests: `smoothpath bench`
//! calls these and prints or writes what they return.

use std::fmt::Write as _;
use std::time::Instant;

use serde_json::{json, Value};

use crate::geom::Point;
use crate::map::{dilate_disc, dilate_square, office_grid, squared_distance_cells, Components};
use crate::pipeline::{PipelineParams, Prepared};
use crate::sim::Simulation;
use crate::stats::quantile;
use crate::track::{Command, State, TrackContext, TrackPath, Tracker};
use crate::world::World;

/// Why a benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// No pair of the pairs file could be planned.
    #[error("no pair could be planned")]
    NothingPlanned,
    /// Bad parameters.
    #[error(transparent)]
    Param(#[from] crate::params::ParamError),
    /// A trial failed.
    #[error(transparent)]
    Experiment(#[from] crate::experiment::ExperimentError),
    /// A simulation failed.
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    /// A world could not be written or read.
    #[error(transparent)]
    Map(#[from] crate::map::MapError),
}

/// Median, p90, minimum and maximum of a sample, µs.
#[derive(Clone, Copy, Debug, serde::Serialize)]
struct Stats {
    median_us: f64,
    p90_us: f64,
    min_us: f64,
    max_us: f64,
    n: usize,
}

fn stats(mut v: Vec<f64>) -> Stats {
    Stats {
        median_us: quantile(&mut v, 0.5),
        p90_us: quantile(&mut v, 0.9),
        min_us: quantile(&mut v, 0.0),
        max_us: quantile(&mut v, 1.0),
        n: v.len(),
    }
}

fn time_us(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64() * 1e6
}

/// `bench plan`: plans every pair (pair k with seed k) `repeat` times; the text table
/// and the JSON.
pub fn plan(
    prepared: &Prepared,
    pairs: &[(Point, Point)],
    repeat: usize,
) -> Result<(String, Value), BenchError> {
    let world: &World = &prepared.world;
    let mut text = String::new();
    let (mut plan, mut prune, mut smooth, mut total) = (vec![], vec![], vec![], vec![]);
    let (mut post, mut verify) = (vec![], vec![]);
    let mut failures = 0;
    for _ in 0..repeat.max(1) {
        for (k, (s, g)) in pairs.iter().enumerate() {
            match prepared.plan(*s, *g, k as u64) {
                Ok(p) => {
                    let t = &p.timing;
                    plan.push(t.plan);
                    prune.push(t.prune);
                    smooth.push(t.smooth);
                    post.push(t.prune + t.smooth);
                    verify.push(t.verify);
                    total.push(t.total);
                }
                Err(_) => failures += 1,
            }
        }
    }
    if plan.is_empty() {
        return Err(BenchError::NothingPlanned);
    }
    let st = [
        ("plan", stats(plan)),
        ("prune", stats(prune)),
        ("smooth", stats(smooth)),
        ("prune_smooth_repair", stats(post)),
        // The safety verdict's prediction and proof (0 outside safety mode).
        ("verify", stats(verify)),
        ("total", stats(total)),
    ];
    let _ = writeln!(
        text,
        "{} pairs x {} repeats on {} ({} failed)",
        pairs.len(),
        repeat,
        world.name(),
        failures
    );
    let _ = writeln!(
        text,
        "{:<20} {:>12} {:>12} {:>12} {:>12}",
        "stage", "median_us", "p90_us", "min_us", "max_us"
    );
    for (name, s) in &st {
        let _ = writeln!(
            text,
            "{:<20} {:>12.1} {:>12.1} {:>12.1} {:>12.1}",
            name, s.median_us, s.p90_us, s.min_us, s.max_us
        );
    }
    let stages: serde_json::Map<String, Value> = st
        .iter()
        .map(|(n, s)| (n.to_string(), serde_json::to_value(s).unwrap_or_default()))
        .collect();
    let v = json!({"world": world.name(), "stages": stages, "pairs": pairs.len(), "repeat": repeat, "failures": failures});
    Ok((text, v))
}

/// The rows of `bench stages` as they are measured: the printed table and the stats.
struct StageRows {
    text: String,
    rows: Vec<(String, Stats)>,
}

impl StageRows {
    fn new() -> Self {
        let mut text = String::new();
        let _ = writeln!(
            text,
            "{:<44} {:>12} {:>12} {:>12}",
            "stage", "median_us", "p90_us", "min_us"
        );
        StageRows {
            text,
            rows: Vec::new(),
        }
    }

    fn add(&mut self, name: String, s: Stats) {
        let _ = writeln!(
            self.text,
            "{:<44} {:>12.1} {:>12.1} {:>12.1}",
            name, s.median_us, s.p90_us, s.min_us
        );
        self.rows.push((name, s));
    }
}

/// `bench stages`: map load, inflation, EDT, obstacle rectangles on 500² and 2000²
/// offices; collider build, simulation step and whole trial on paper_office.
///
/// With `maps_out`, the two obstacle grids are also written there as `office_500.pgm` and
/// `office_2000.pgm` ([`crate::map::grid_pgm`]) so a peer can time the same cells.
pub fn stages(
    params: PipelineParams,
    sim_proto: &Simulation,
    repeat: usize,
    maps_out: Option<&std::path::Path>,
) -> Result<(String, Value), BenchError> {
    let n = repeat.max(1);
    let mut rows = StageRows::new();
    map_stages(&mut rows, sim_proto, n, maps_out)?;
    let (rtf, ours, floor_median) = physics_stages(&mut rows, params, sim_proto, n)?;
    let StageRows { mut text, rows } = rows;
    let _ = writeln!(
        text,
        "real-time factor (smoothed runs): {rtf:.0}x, {:.0} steps/s",
        rtf / sim_proto.harness.dt
    );
    let _ = writeln!(
        text,
        "physics step / rapier floor: {:.2}x ({ours:.2} vs {floor_median:.2} us per step)",
        ours / floor_median.max(1e-12)
    );
    let stages: serde_json::Map<String, Value> = rows
        .iter()
        .map(|(n, s)| (n.clone(), serde_json::to_value(s).unwrap_or_default()))
        .collect();
    Ok((
        text,
        json!({"stages": stages, "real_time_factor": rtf, "floor_ratio": ours / floor_median.max(1e-12)}),
    ))
}

/// The map stages on generated offices of 500² and 2000² cells: load, inflation by
/// squares and discs, the exact EDT, the obstacle rectangles.
fn map_stages(
    rows: &mut StageRows,
    sim_proto: &Simulation,
    n: usize,
    maps_out: Option<&std::path::Path>,
) -> Result<(), BenchError> {
    let timed = |f: &dyn Fn()| stats((0..n).map(|_| time_us(f)).collect());
    let tmp = std::env::temp_dir().join(format!("smoothpath-bench-{}", std::process::id()));
    for (tiles, label, file) in [
        (1usize, "500x500", "office_500.pgm"),
        (4, "2000x2000", "office_2000.pgm"),
    ] {
        let world = World::from_map(office_grid("bench", tiles, 0.02));
        if let Some(dir) = maps_out {
            let path = dir.join(file);
            crate::output::write_atomic(&path, &crate::map::grid_pgm(&world.obstacles))
                .map_err(|source| crate::map::MapError::Io { path, source })?;
        }
        let yaml = crate::map::write_world(&world.map, &tmp)?;
        let s = timed(&|| drop(std::hint::black_box(World::load(&yaml))));
        rows.add(format!("map load (YAML + PNG), {label}"), s);
        let g = &world.obstacles;
        for w in [15usize, 31, 51] {
            let s = timed(&|| drop(std::hint::black_box(dilate_square(g, (w - 1) / 2))));
            rows.add(format!("inflate square {w} px, {label}"), s);
        }
        for w in [15usize, 31, 51] {
            // The disc of the same diameter: radius w / 2 cells.
            let r = w as f64 / 2.0;
            let s = timed(&|| drop(std::hint::black_box(dilate_disc(g, r))));
            rows.add(format!("inflate disc {w} px, {label}"), s);
        }
        let s = timed(&|| drop(std::hint::black_box(squared_distance_cells(g))));
        rows.add(format!("exact EDT, {label}"), s);
        let s = timed(&|| {
            let sim = Simulation::new(&world, sim_proto.robot.clone(), sim_proto.controller);
            drop(std::hint::black_box(sim.with_harness(sim_proto.harness)))
        });
        rows.add(format!("obstacle rectangles, {label}"), s);
    }
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(())
}

/// The physics stages on paper_office: collider build, the simulation step beside
/// rapier's floor (the same scene and body at the commands the controller gave), and
/// whole trials. Returns the real-time factor and the step's and floor's medians (µs).
fn physics_stages(
    rows: &mut StageRows,
    params: PipelineParams,
    sim_proto: &Simulation,
    n: usize,
) -> Result<(f64, f64, f64), BenchError> {
    let (robot, controller) = (&sim_proto.robot, sim_proto.controller);
    let world = World::paper_office();
    let prepared = Prepared::new(&world, params)?;
    let sim = Simulation::new(&world, robot.clone(), controller).with_harness(sim_proto.harness);
    let rects = crate::collision::obstacle_rects(&world.obstacles);
    let s = stats(
        (0..n)
            .map(|_| {
                time_us(|| {
                    drop(std::hint::black_box(crate::sim::PhysicsScene::new(
                        rects.clone(),
                        robot,
                        Point::new(1.0, 3.0),
                        0.0,
                        sim_proto.harness.dt,
                    )))
                })
            })
            .collect(),
    );
    rows.add(
        format!("collider build ({} colliders), paper_office", rects.len()),
        s,
    );
    let comps = Components::new(&prepared.inflated);
    let eval = crate::experiment::Evaluator {
        sim: Some(sim.clone()),
        checker: None,
    };
    let cfg = crate::experiment::ExperimentConfig::default();
    let (mut step_us, mut floor_us, mut trial_us) = (Vec::new(), Vec::new(), Vec::new());
    let (mut sim_seconds, mut wall) = (0.0, 0.0);
    for k in 0..n {
        let t0 = Instant::now();
        let (_, kept) = crate::experiment::run_trial(&prepared, &comps, &cfg, k, &eval)?;
        trial_us.push(t0.elapsed().as_secs_f64() * 1e6);
        if let Some((p, _)) = &kept {
            let t1 = Instant::now();
            let run = sim.follow_route(&p.route())?;
            let el = t1.elapsed().as_secs_f64();
            step_us.push(el * 1e6 / run.steps.max(1) as f64);
            sim_seconds += run.duration;
            wall += el;
            // The floor: the same scene and body at the commands this run gave.
            let rec = Recording::new(&controller);
            sim.follow_route_with(&p.route(), &rec)?;
            let commands = rec.commands.into_inner();
            let t2 = Instant::now();
            std::hint::black_box(sim.replay_floor(&p.route(), &controller, &commands));
            floor_us.push(t2.elapsed().as_secs_f64() * 1e6 / commands.len().max(1) as f64);
        }
    }
    let (step, floor) = (stats(step_us), stats(floor_us));
    let (ours, floor_median) = (step.median_us, floor.median_us);
    rows.add("simulation step incl. clearance (per step)".into(), step);
    rows.add("rapier floor, recorded commands (per step)".into(), floor);
    rows.add(
        "whole trial: plan + raw & smoothed physics".into(),
        stats(trial_us),
    );
    Ok((sim_seconds / wall.max(1e-12), ours, floor_median))
}

/// A tracker that gives its inner tracker's commands and keeps them, so a run's physics
/// can be replayed without it ([`Simulation::replay_floor`]).
struct Recording<'a, T: Tracker + ?Sized> {
    inner: &'a T,
    commands: std::cell::RefCell<Vec<Command>>,
}

impl<'a, T: Tracker + ?Sized> Recording<'a, T> {
    fn new(inner: &'a T) -> Self {
        Recording {
            inner,
            commands: Default::default(),
        }
    }
}

impl<T: Tracker + ?Sized> Tracker for Recording<'_, T> {
    fn command(&self, track: &TrackPath, st: &State, s: f64, ctx: &TrackContext) -> Command {
        let cmd = self.inner.command(track, st, s, ctx);
        self.commands.borrow_mut().push(cmd);
        cmd
    }
    fn goal_tolerance(&self) -> f64 {
        self.inner.goal_tolerance()
    }
    fn lookahead(&self, v: f64) -> f64 {
        self.inner.lookahead(v)
    }
    fn finish_distance(&self) -> f64 {
        self.inner.finish_distance()
    }
    fn start_heading(&self, track: &TrackPath) -> f64 {
        self.inner.start_heading(track)
    }
    fn progress_cap(&self, track: &TrackPath, s: f64) -> f64 {
        self.inner.progress_cap(track, s)
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    quantile(&mut v, 0.5)
}

/// `bench scaling`: time against map size, plan time against distance, and the share of
/// each stage; Markdown.
pub fn scaling(
    params: PipelineParams,
    sim_proto: &Simulation,
    trials: usize,
    max_size: usize,
) -> Result<String, BenchError> {
    let cfg = crate::experiment::ExperimentConfig {
        trials,
        ..Default::default()
    };
    let mut md = String::from("## Time against map size (the same 10 m × 10 m office, finer resolution)\n\n| Map (px) | m/px | Inflation (µs) | RRT-Connect median (µs) | Prune+smooth+repair median (µs) | Whole trial median (ms) | Solved |\n|---:|---:|---:|---:|---:|---:|---:|\n");
    let mut shares = String::new();
    for n in [500usize, 1000, 2000, 4000]
        .into_iter()
        .filter(|&n| n <= max_size)
    {
        let world = World::from_map(office_grid("scaled_office", 1, 10.0 / n as f64));
        let prepared = Prepared::new(&world, params)?;
        let comps = Components::new(&prepared.inflated);
        let eval = crate::experiment::Evaluator {
            sim: Some(
                Simulation::new(&world, sim_proto.robot.clone(), sim_proto.controller)
                    .with_harness(sim_proto.harness),
            ),
            checker: None,
        };
        let (mut plan, mut post, mut trial, mut simt) = (vec![], vec![], vec![], vec![]);
        let mut solved = 0;
        for k in 0..trials {
            let t0 = Instant::now();
            let (t, _) = crate::experiment::run_trial(&prepared, &comps, &cfg, k, &eval)?;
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
            trials
        ));
        if n == 500 {
            let sum = |v: &[f64]| v.iter().sum::<f64>();
            let total = sum(&trial);
            shares = format!(
                "## Where the cost goes (500², {} trials: plan, then raw and smoothed paths in physics)\n\n| Stage | Share of trial time |\n|---|---:|\n| RRT-Connect | {:.1} % |\n| Prune + smooth + repair | {:.1} % |\n| Physics (two runs, clearance every step) | {:.1} % |\n",
                trials, 100.0 * sum(&plan) / total, 100.0 * sum(&post) / total, 100.0 * sum(&simt) / total
            );
        }
    }
    md.push_str(&distance_table(params, trials)?);
    md.push('\n');
    md.push_str(&shares);
    Ok(md)
}

/// The scaling table of RRT-Connect's time against the straight-line start–goal
/// distance on paper_office (2 m buckets, `trials` × 10 pairs).
fn distance_table(params: PipelineParams, trials: usize) -> Result<String, BenchError> {
    let world = World::paper_office();
    let prepared = Prepared::new(&world, params)?;
    let comps = Components::new(&prepared.inflated);
    let cfg = crate::experiment::ExperimentConfig {
        min_distance: 0.5,
        ..Default::default()
    };
    let mut buckets: Vec<Vec<f64>> = vec![Vec::new(); 6];
    for k in 0..(trials * 10) {
        let (t, _) = crate::experiment::run_trial(&prepared, &comps, &cfg, k, &Default::default())?;
        if let Ok(p) = &t.plan {
            let d = (t.goal - t.start).norm();
            buckets[((d / 2.0) as usize).min(5)].push(p.timing_us.plan);
        }
    }
    let mut md = String::from("\n## RRT-Connect time against straight-line start–goal distance (paper_office)\n\n| Distance (m) | Plans | Median (µs) | p90 (µs) |\n|---|---:|---:|---:|\n",
    );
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
    Ok(md)
}

/// One pipeline variant of [`optimum`]: a name and its prepared world.
pub type Variant = (&'static str, Prepared);

/// Path quality against the any-angle length: every variant plans the same `pairs`
/// (pair k with seed k); a variant's smoothed length is divided by Theta* on its own
/// planning grid. Markdown (one row per variant: solved, smoothed ÷ any-angle median /
/// p90 / max, how many fell below 1, plan time median / p90 / max) and JSON (the same
/// figures and every pair's source, ratio and plan time, or its error).
pub fn optimum(variants: &[Variant], pairs: &[(Point, Point)]) -> (String, Value) {
    let mut md = String::from(
        "| variant | solved | any-angle seed | smoothed ÷ any-angle (median / p90 / max) | below 1 | plan ms (median / p90 / max) |\n|---|---|---|---|---|---|\n",
    );
    let mut rows = Vec::new();
    for (name, prepared) in variants {
        let any: Vec<Option<f64>> = pairs
            .iter()
            .map(|(s, g)| {
                crate::plan::anyangle::theta_star(&prepared.inflated, *s, *g).map(|a| a.length)
            })
            .collect();
        let (mut ratios, mut times) = (Vec::new(), Vec::new());
        let (mut solved, mut seeded) = (0, 0);
        let mut per_pair = Vec::with_capacity(pairs.len());
        for (k, (s, g)) in pairs.iter().enumerate() {
            let mut row = json!({"pair": k, "start": [s.x, s.y], "goal": [g.x, g.y],
                "any_angle": any[k], "solved": false});
            match prepared.plan(*s, *g, k as u64) {
                Ok(p) => {
                    solved += 1;
                    seeded += matches!(
                        p.source,
                        crate::pipeline::Source::AnyAngle | crate::pipeline::Source::TautBand
                    ) as usize;
                    times.push(p.timing.total / 1000.0);
                    let length = crate::geom::path_length(&p.smoothed.samples);
                    let ratio = any[k].filter(|&a| a > 0.0).map(|a| length / a);
                    ratios.extend(ratio);
                    row["solved"] = json!(true);
                    row["source"] = json!(p.source);
                    row["length"] = json!(length);
                    row["ratio"] = json!(ratio);
                    row["plan_ms"] = json!(p.timing.total / 1000.0);
                }
                Err(e) => row["error"] = json!(e.to_string()),
            }
            per_pair.push(row);
        }
        let below = ratios.iter().filter(|&&r| r < 1.0).count();
        let q = |v: &mut Vec<f64>, x| crate::stats::quantile(v, x);
        let (rm, rp, rx) = (
            q(&mut ratios, 0.5),
            q(&mut ratios, 0.9),
            q(&mut ratios, 1.0),
        );
        let (tm, tp, tx) = (q(&mut times, 0.5), q(&mut times, 0.9), q(&mut times, 1.0));
        let _ = writeln!(
            md,
            "| {name} | {solved}/{} | {seeded} | {rm:.4} / {rp:.4} / {rx:.4} | {below} | {tm:.2} / {tp:.2} / {tx:.1} |",
            pairs.len()
        );
        rows.push(
            json!({"variant": name, "pairs": pairs.len(), "solved": solved, "seeded": seeded,
            "ratio_median": rm, "ratio_p90": rp, "ratio_max": rx, "below_one": below,
            "plan_ms_median": tm, "plan_ms_p90": tp, "plan_ms_max": tx, "per_pair": per_pair}),
        );
    }
    (md, json!({ "variants": rows }))
}

/// Nearest-neighbour search: the linear scan against the tree's index (scan below
/// [`crate::plan::nearest::LINEAR_MAX`] nodes, bucket grid above) at growing tree sizes,
/// uniform nodes and queries on a 50 m × 50 m map with the RRT's 0.4 m step. Markdown.
pub fn nearest(sizes: &[usize], queries: usize) -> String {
    use crate::plan::nearest::{linear, Index};
    let (lo, hi) = (Point::new(0.0, 0.0), Point::new(50.0, 50.0));
    let mut rng = crate::rng::Rng::new(5, 0);
    let mut md = String::from(
        "| nodes | linear scan µs/query | index µs/query | scan ÷ index | same answers |\n|---:|---:|---:|---:|---|\n",
    );
    for &n in sizes {
        let mut index = Index::new(lo, hi, 0.4);
        let mut nodes = Vec::with_capacity(n);
        for _ in 0..n {
            nodes.push(Point::new(rng.uniform(0.0, 50.0), rng.uniform(0.0, 50.0)));
            index.added(&nodes);
        }
        let qs: Vec<Point> = (0..queries)
            .map(|_| Point::new(rng.uniform(0.0, 50.0), rng.uniform(0.0, 50.0)))
            .collect();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let t_lin = time_us(|| a = qs.iter().map(|q| linear(&nodes, q)).collect());
        let t_idx = time_us(|| b = qs.iter().map(|q| index.nearest(&nodes, q)).collect());
        let _ = writeln!(
            md,
            "| {n} | {:.3} | {:.3} | {:.1} | {} |",
            t_lin / queries as f64,
            t_idx / queries as f64,
            t_lin / t_idx,
            a == b
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The floor replays the very run it is the floor of: the commands a controller gave,
    /// replayed on a fresh scene without it, end at the run's last pose (rapier is
    /// deterministic), over the paper_office trials the benchmark uses.
    #[test]
    fn the_floor_replays_the_run() {
        let world = World::paper_office();
        let prepared = Prepared::new(&world, PipelineParams::default()).unwrap();
        let comps = Components::new(&prepared.inflated);
        let cfg = crate::experiment::ExperimentConfig::default();
        let controller = crate::track::Controller::default();
        let sim = Simulation::new(&world, crate::robot::Robot::default(), controller);
        let mut replayed = 0;
        for k in 0..3 {
            let eval = crate::experiment::Evaluator {
                sim: None,
                checker: None,
            };
            let (_, kept) =
                crate::experiment::run_trial(&prepared, &comps, &cfg, k, &eval).unwrap();
            let Some((plan, _)) = kept else { continue };
            let rec = Recording::new(&controller);
            let run = sim.follow_route_with(&plan.route(), &rec).unwrap();
            let commands = rec.commands.into_inner();
            assert_eq!(commands.len(), run.steps);
            let end = sim.replay_floor(&plan.route(), &controller, &commands);
            let last = run.trajectory.as_ref().unwrap().last().copied().unwrap();
            assert_eq!(
                [end.position.x, end.position.y, end.theta],
                [last[1], last[2], last[3]]
            );
            replayed += 1;
        }
        assert!(replayed >= 2, "{replayed} trials planned");
    }
}
