//! An independent feasibility oracle for the safety pipeline: does *any* motion of the
//! 0.5 m × 0.3 m holonomic robot keep D_s + tolerance from the obstacles between a trial's
//! start and goal? A* over an SE(2) lattice (5 cm cells, 32 headings; moves: translate to
//! one of the 8 neighbouring cells at a fixed heading, or turn in place by one heading step),
//! each pose checked exactly and each move proven by Lipschitz bisection — nothing of the
//! pipeline's RRT, disc inflation, spline or repair is used.
//!
//! `cargo run --release --example feasibility [TRIALS] [WORLD…]` reads nothing: it replays
//! `experiment --safety 0.05`'s trials 0..TRIALS (same seeds and pairs), runs the pipeline and
//! the oracle on each, and prints the completeness table (Markdown) to stdout.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use smoothpath::collision::{FootprintCheck, FootprintChecker};
use smoothpath::experiment::{run_trial, trial_pair, Evaluator, ExperimentConfig};
use smoothpath::geom::{wrap_angle, Point};
use smoothpath::map::Components;
use smoothpath::prelude::*;
use smoothpath::verify::DriveModel;

const CELL: f64 = 0.05;
const HEADINGS: i64 = 32;
const MAX_EXPANSIONS: usize = 400_000;

struct Oracle<'a> {
    c: &'a FootprintChecker,
    required: f64,
    lo: Point,
    nx: i64,
    ny: i64,
    clearance: HashMap<(i64, i64, i64), f64>,
}

impl Oracle<'_> {
    fn pose(&self, s: (i64, i64, i64)) -> (Point, f64) {
        let p = Point::new(
            self.lo.x + (s.0 as f64 + 0.5) * CELL,
            self.lo.y + (s.1 as f64 + 0.5) * CELL,
        );
        (p, s.2 as f64 * std::f64::consts::TAU / HEADINGS as f64)
    }

    /// Exact clearance of a lattice pose (cached); off the map counts as blocked.
    fn clr(&mut self, s: (i64, i64, i64)) -> f64 {
        if s.0 < 0 || s.1 < 0 || s.0 >= self.nx || s.1 >= self.ny {
            return f64::NEG_INFINITY;
        }
        if let Some(&v) = self.clearance.get(&s) {
            return v;
        }
        let (p, th) = self.pose(s);
        let v = self.c.clearance(&p, th);
        self.clearance.insert(s, v);
        v
    }

    fn ok(&mut self, s: (i64, i64, i64)) -> bool {
        self.clr(s) >= self.required
    }

    /// The straight, uniformly rotating motion a → b keeps the requirement (bisection on
    /// the Lipschitz bound; exact clearances at the ends).
    fn motion_ok(&self, a: (Point, f64), b: (Point, f64), ca: f64, cb: f64) -> bool {
        let r = self.c.robot().circumscribed_radius();
        let dth = wrap_angle(b.1 - a.1);
        let reach = (b.0 - a.0).norm() + r * dth.abs();
        if ca.min(cb) - 0.5 * reach >= self.required {
            return true;
        }
        if reach < 1e-3 {
            return ca.min(cb) >= self.required;
        }
        let m = (
            Point::from((a.0.coords + b.0.coords) * 0.5),
            a.1 + 0.5 * dth,
        );
        let cm = self.c.clearance(&m.0, m.1);
        cm >= self.required && self.motion_ok(a, m, ca, cm) && self.motion_ok(m, b, cm, cb)
    }

    fn edge_ok(&mut self, a: (i64, i64, i64), b: (i64, i64, i64)) -> bool {
        if !self.ok(b) {
            return false;
        }
        let (ca, cb) = (self.clr(a), self.clr(b));
        self.motion_ok(self.pose(a), self.pose(b), ca, cb)
    }

    /// Whether some lattice motion joins start and goal (any heading at either end).
    fn feasible(&mut self, start: Point, goal: Point) -> Option<bool> {
        let cell = |p: Point| {
            (
                ((p.x - self.lo.x) / CELL).floor() as i64,
                ((p.y - self.lo.y) / CELL).floor() as i64,
            )
        };
        let (s, g) = (cell(start), cell(goal));
        let h = |a: (i64, i64, i64)| (((a.0 - g.0).pow(2) + (a.1 - g.1).pow(2)) as f64).sqrt();
        let mut open = BinaryHeap::new();
        let mut seen: HashMap<(i64, i64, i64), ()> = HashMap::new();
        for k in 0..HEADINGS {
            let st = (s.0, s.1, k);
            if self.ok(st) {
                open.push(Reverse(((h(st) * 1000.0) as i64, st)));
            }
        }
        let mut expansions = 0;
        while let Some(Reverse((_, st))) = open.pop() {
            if seen.insert(st, ()).is_some() {
                continue;
            }
            if (st.0, st.1) == g {
                return Some(true);
            }
            expansions += 1;
            if expansions > MAX_EXPANSIONS {
                return None;
            }
            let mut next = vec![
                (st.0, st.1, (st.2 + 1).rem_euclid(HEADINGS)),
                (st.0, st.1, (st.2 - 1).rem_euclid(HEADINGS)),
            ];
            for (di, dj) in [
                (1, 0),
                (-1, 0),
                (0, 1),
                (0, -1),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ] {
                next.push((st.0 + di, st.1 + dj, st.2));
            }
            for n in next {
                if !seen.contains_key(&n) && self.edge_ok(st, n) {
                    open.push(Reverse(((h(n) * 1000.0) as i64, n)));
                }
            }
        }
        Some(false)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let trials: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(100);
    let mut worlds: Vec<String> = args.collect();
    if worlds.is_empty() {
        worlds = ["paper_office", "clutter", "maze"]
            .map(String::from)
            .to_vec();
    }
    let sp = SafetyParams::default();
    println!("| World | Trials | Pipeline solved | Oracle feasible | Solved of feasible | Pipeline solved, oracle not (lattice too coarse) | Oracle gave up (budget) |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for name in &worlds {
        let world = World::builtin(name).ok_or("unknown world")?;
        let robot = Robot::default();
        let paper = Prepared::new(&world, PipelineParams::default())?;
        let safe = Prepared::with_safety(&world, PipelineParams::default(), robot, sp)?
            .verify_with(DriveModel::new(robot))?;
        let comps = Components::new(&paper.inflated);
        let cfg = ExperimentConfig {
            trials,
            ..Default::default()
        };
        let checker = FootprintChecker::new(
            &world.obstacles,
            robot,
            FootprintCheck {
                required: sp.required(),
                ..sp.check()
            },
        );
        let (lo, hi) = (world.obstacles.origin(), world.obstacles.max_corner());
        let mut oracle = Oracle {
            c: &checker,
            required: sp.required(),
            lo,
            nx: ((hi.x - lo.x) / CELL).floor() as i64,
            ny: ((hi.y - lo.y) / CELL).floor() as i64,
            clearance: HashMap::new(),
        };
        let (mut solved, mut feasible, mut both, mut extra, mut gave_up) = (0, 0, 0, 0, 0);
        let mut missed: Vec<String> = Vec::new();
        for k in 0..trials {
            let (start, goal) = trial_pair(&paper, &comps, &cfg, k)?;
            let (t, _) = run_trial(&safe, &comps, &cfg, k, &Evaluator::default())?;
            let ok = t.plan.is_ok();
            solved += ok as usize;
            match oracle.feasible(start, goal) {
                Some(true) => {
                    feasible += 1;
                    both += ok as usize;
                    if let Err(e) = &t.plan {
                        missed.push(format!("trial {}: {e}", k + 1));
                    }
                }
                Some(false) => extra += ok as usize,
                None => gave_up += 1,
            }
        }
        println!(
            "| {name} | {trials} | {solved} | {feasible} | {both} ({:.1} %) | {extra} | {gave_up} |",
            100.0 * both as f64 / feasible.max(1) as f64
        );
        for m in missed {
            eprintln!("{name}: feasible but not solved: {m}");
        }
    }
    Ok(())
}
