//! An independent feasibility oracle for the safety pipeline: does *any* motion of the
//! holonomic robot (the paper's 0.5 m × 0.3 m, or the footprint given) keep D_s + tolerance from the obstacles between a trial's
//! start and goal? A* over an SE(2) lattice anchored at the exact start (5 cm cells, 32
//! headings; moves: translate to one of the 8 neighbouring cells at a fixed heading — a
//! holonomic base may move sideways — or turn in place by one heading step), each pose
//! checked exactly and each move proven by Lipschitz bisection, the exact goal joined by
//! one short translation from its lattice cell. It shares nothing with the pipeline's RRT,
//! disc inflation, spline, repair or SE(2) fallback (a continuous-position hybrid A* with
//! merge bins, a weighted heuristic and a clearance cost; under the default planned
//! heading it also translates sideways) but the exact footprint distance.
//!
//! `cargo run --release --example feasibility [TRIALS] [ORACLE_TRIALS] [WORLD…]
//! [--steering tangent] [--heading MODE [--fixed-heading RAD]] [--footprint "[[x, y], …]" | --robot-radius R]`
//! (with `--heading fixed` the oracle's lattice holds the query's one heading, the one the
//! pipeline plans it at, and only translates; with `--heading tangent`, whose tracker
//! drives along its heading, the lattice's headings are the 16 directions of its moves to
//! the 8 neighbouring and the 8 knight's-move cells, the base drives one move along its
//! heading or turns in place to a neighbouring direction, never sideways, and joins the
//! exact goal from its cell or a neighbouring one by a turn to face it and a straight move)
//! (any footprint: the oracle's poses are checked by the exact clearance of that shape,
//! its moves bounded by its circumscribed radius) reads
//! nothing: it replays `experiment --safety 0.05`'s trials 0..TRIALS (same seeds and pairs),
//! runs the pipeline on each (and drives every solved plan's route in physics, as
//! `simulate --safety` does) and the oracle on the first ORACLE_TRIALS, and prints the
//! completeness table (Markdown) to stdout, the misses to stderr.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::time::Instant;

use smoothpath::collision::{FootprintCheck, FootprintChecker};
use smoothpath::experiment::{run_trial, trial_pair, Evaluator, ExperimentConfig};
use smoothpath::geom::{wrap_angle, Point};
use smoothpath::inflate::{inflate, InflateParams, Shape};
use smoothpath::map::Components;
use smoothpath::prelude::*;
use smoothpath::sim::Simulation;
use smoothpath::track::HeadingMode;
use smoothpath::verify::DriveModel;

const CELL: f64 = 0.05;
const HEADINGS: i64 = 32;
const MAX_EXPANSIONS: usize = 2_000_000;

struct Oracle<'a> {
    c: &'a FootprintChecker,
    required: f64,
    /// The exact start: lattice cell (i, j) is centred at anchor + (i, j)·CELL.
    anchor: Point,
    lo: Point,
    hi: Point,
    clearance: HashMap<(i64, i64, i64), f64>,
    /// The fixed heading mode's heading of this query: one heading, no turns.
    fixed: Option<f64>,
    /// The tangent heading mode: the base drives along its heading only (it cannot
    /// translate sideways), on the 16 directions of the lattice's moves to its 8
    /// neighbouring cells and its 8 knight's-move cells, and turns in place between
    /// neighbouring directions.
    forward: bool,
}

/// The moves of the forward lattice, by angle: each is also a heading.
const FORWARD: [(i64, i64); 16] = [
    (1, 0),
    (2, 1),
    (1, 1),
    (1, 2),
    (0, 1),
    (-1, 2),
    (-1, 1),
    (-2, 1),
    (-1, 0),
    (-2, -1),
    (-1, -1),
    (-1, -2),
    (0, -1),
    (1, -2),
    (1, -1),
    (2, -1),
];

impl Oracle<'_> {
    fn pose(&self, s: (i64, i64, i64)) -> (Point, f64) {
        let p = Point::new(
            self.anchor.x + s.0 as f64 * CELL,
            self.anchor.y + s.1 as f64 * CELL,
        );
        (p, self.heading(s.2))
    }

    /// Heading `k` of the lattice (the fixed heading, when there is one).
    fn heading(&self, k: i64) -> f64 {
        if self.forward {
            let (i, j) = FORWARD[k as usize];
            return (j as f64).atan2(i as f64);
        }
        self.fixed
            .unwrap_or(k as f64 * std::f64::consts::TAU / HEADINGS as f64)
    }

    /// Headings of the lattice: one at a fixed heading, the 16 move directions forward.
    fn headings(&self) -> i64 {
        if self.forward {
            FORWARD.len() as i64
        } else if self.fixed.is_some() {
            1
        } else {
            HEADINGS
        }
    }

    /// The moves from lattice pose `st`: a turn in place to each neighbouring heading
    /// (none at a fixed heading), then a translation to each of the 8 neighbouring cells
    /// at the heading held, or, forward, the one move along the heading.
    fn moves(&self, st: (i64, i64, i64)) -> Vec<(i64, i64, i64)> {
        let n = self.headings();
        let mut next = if self.fixed.is_some() {
            Vec::new()
        } else {
            vec![
                (st.0, st.1, (st.2 + 1).rem_euclid(n)),
                (st.0, st.1, (st.2 - 1).rem_euclid(n)),
            ]
        };
        if self.forward {
            let (di, dj) = FORWARD[st.2 as usize];
            next.push((st.0 + di, st.1 + dj, st.2));
            return next;
        }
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
        next
    }

    /// Whether lattice pose `st` joins the exact goal: holding its heading, one straight
    /// move from the goal's cell; forward, from the goal's cell or a neighbouring one, a
    /// turn in place to face the goal and the straight move to it.
    fn joins(&mut self, st: (i64, i64, i64), g: (i64, i64), goal: Point) -> bool {
        let near = if self.forward {
            (st.0 - g.0).abs() <= 1 && (st.1 - g.1).abs() <= 1
        } else {
            (st.0, st.1) == g
        };
        if !near {
            return false;
        }
        let (p, th) = self.pose(st);
        let cs = self.clr(st);
        if !self.forward {
            let cg = self.c.clearance(&goal, th);
            return cg >= self.required && self.motion_ok((p, th), (goal, th), cs, cg);
        }
        let d = goal - p;
        if d.norm() < 1e-9 {
            return true;
        }
        let phi = d.y.atan2(d.x);
        let (cp, cg) = (self.c.clearance(&p, phi), self.c.clearance(&goal, phi));
        cp >= self.required
            && cg >= self.required
            && self.motion_ok((p, th), (p, phi), cs, cp)
            && self.motion_ok((p, phi), (goal, phi), cp, cg)
    }

    /// Exact clearance of a lattice pose (cached); off the map counts as blocked.
    fn clr(&mut self, s: (i64, i64, i64)) -> f64 {
        let (p, _) = self.pose(s);
        if p.x < self.lo.x || p.y < self.lo.y || p.x > self.hi.x || p.y > self.hi.y {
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
        let r = self.c.robot().footprint.circumscribed_radius();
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

    /// Whether some lattice motion joins the exact start and the exact goal (any heading
    /// at either end). The lattice is anchored at the start; the goal is reached by one
    /// straight move (≤ 3.6 cm, heading held) from a pose of the goal's lattice cell.
    fn feasible(&mut self, start: Point, goal: Point) -> Option<bool> {
        self.anchor = start;
        self.clearance.clear();
        let gc = (
            ((goal.x - start.x) / CELL).round() as i64,
            ((goal.y - start.y) / CELL).round() as i64,
        );
        // Forward, the goal is reached at whatever heading its last move has.
        let goal_fits = self.forward
            || (0..self.headings())
                .any(|k| self.c.clearance(&goal, self.heading(k)) >= self.required);
        if !goal_fits {
            return Some(false);
        }
        let g = gc;
        let h = |a: (i64, i64, i64)| (((a.0 - g.0).pow(2) + (a.1 - g.1).pow(2)) as f64).sqrt();
        let mut open = BinaryHeap::new();
        let mut seen: HashMap<(i64, i64, i64), ()> = HashMap::new();
        for k in 0..self.headings() {
            let st = (0, 0, k);
            if self.ok(st) {
                open.push(Reverse(((h(st) * 1000.0) as i64, st)));
            }
        }
        let mut expansions = 0;
        while let Some(Reverse((_, st))) = open.pop() {
            if seen.insert(st, ()).is_some() {
                continue;
            }
            if self.joins(st, g, goal) {
                return Some(true);
            }
            expansions += 1;
            if expansions > MAX_EXPANSIONS {
                return None;
            }
            for n in self.moves(st) {
                if !seen.contains_key(&n) && self.edge_ok(st, n) {
                    open.push(Reverse(((h(n) * 1000.0) as i64, n)));
                }
            }
        }
        Some(false)
    }
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// The options: `--steering tangent`, `--heading MODE`, `--footprint "[[x, y], …]"`,
/// `--robot-radius R` (anywhere), and the positional TRIALS ORACLE_TRIALS WORLD….
struct Options {
    model: DriveModel,
    trials: usize,
    oracle_trials: usize,
    worlds: Vec<String>,
}

fn options() -> Result<Options, Box<dyn std::error::Error>> {
    let all: Vec<String> = std::env::args().skip(1).collect();
    let mut robot = Robot::default();
    let mut controller = smoothpath::track::Controller::default();
    let mut positional = Vec::new();
    let mut it = all.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--steering" => controller.steering = value()?.parse()?,
            "--heading" => controller.heading = value()?.parse()?,
            "--fixed-heading" => controller.fixed_heading = Some(value()?.parse()?),
            "--footprint" => {
                let pts = smoothpath::footprint::parse_nav2(value()?)?;
                robot.footprint = smoothpath::footprint::Footprint::polygon(&pts)?;
            }
            "--robot-radius" => {
                robot.footprint = smoothpath::footprint::Footprint::circle(value()?.parse()?);
            }
            _ => positional.push(a.clone()),
        }
    }
    robot.validate()?;
    let mut model = DriveModel::new(robot);
    model.controller = controller;
    let mut args = positional.into_iter();
    let trials: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(100);
    // The oracle is slow (about 1 s a query): it judges the first ORACLE_TRIALS only.
    let oracle_trials: usize = args
        .next()
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(trials);
    let mut worlds: Vec<String> = args.collect();
    if worlds.is_empty() {
        worlds = ["paper_office", "clutter", "maze", "large_office"]
            .map(String::from)
            .to_vec();
    }
    Ok(Options {
        model,
        trials,
        oracle_trials,
        worlds,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Options {
        model,
        trials,
        oracle_trials,
        worlds,
    } = options()?;
    let sp = SafetyParams::default();
    println!("| World | Trials (oracle on) | Pipeline solved | Solved and driven clean (physics: reached, 0 contacts, clearance ≥ {:.2} m) | Oracle feasible | Solved of feasible | Wide pairs (both ends ≥ r_c + {:.2} m, one region) | Solved of wide | Pipeline solved, oracle not (lattice too coarse) | Oracle gave up (budget) | Plan time of solved, ms: median / p90 / max |", sp.clearance, sp.required());
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|");
    for name in &worlds {
        let world = World::resolve(name)?;
        let robot = model.robot.clone();
        // The CLI's budgets: the paper's k on the built-in worlds, 10⁶ on map files; the
        // paper grid's square is the footprint's width, as `experiment --footprint` draws
        // its pairs.
        let mut params = PipelineParams::default();
        params.inflate.width = robot.footprint.inflation_width();
        if World::builtin(name).is_none() {
            params.rrt.max_iterations = 1_000_000;
        }
        let paper = Prepared::new(&world, params)?;
        let safe =
            Prepared::with_safety(&world, params, robot.clone(), sp)?.verify_with(model.clone())?;
        let comps = Components::new(&paper.inflated);
        // Pairs that need no cleverness: a disc of the circumscribed radius + requirement
        // joins them, so the robot may turn freely all the way.
        let wide_params = InflateParams {
            shape: Shape::Disc,
            radius: robot.footprint.circumscribed_radius() + sp.required(),
            ..InflateParams::default()
        };
        let (wide_grid, _) = inflate(&world.obstacles, &wide_params);
        let wide = Components::new(&wide_grid);
        // The grid's cells are coarser than the ends: an end in a free cell of that grid
        // may still be up to half a cell diagonal nearer than the radius, so each end is
        // also measured exactly, as a disc of that radius.
        let disc = FootprintChecker::new(
            &world.obstacles,
            Robot::with_footprint(smoothpath::footprint::Footprint::circle(
                robot.footprint.circumscribed_radius(),
            )),
            FootprintCheck {
                required: sp.required(),
                ..sp.check()
            },
        );
        let wide_end = |p: &Point| disc.clearance(p, 0.0) >= sp.required();
        let cfg = ExperimentConfig {
            trials,
            ..Default::default()
        };
        let checker = FootprintChecker::new(
            &world.obstacles,
            robot.clone(),
            FootprintCheck {
                required: sp.required(),
                ..sp.check()
            },
        );
        let (lo, hi) = (world.obstacles.origin(), world.obstacles.max_corner());
        let mut oracle = Oracle {
            c: &checker,
            required: sp.required(),
            anchor: lo,
            lo,
            hi,
            clearance: HashMap::new(),
            fixed: None,
            forward: model.controller.heading == HeadingMode::Tangent,
        };
        let (mut solved, mut feasible, mut both, mut extra, mut gave_up) = (0, 0, 0, 0, 0);
        let (mut n_wide, mut wide_solved, mut clean) = (0, 0, 0);
        let sim = Simulation::new(&world, robot, model.controller).with_harness(model.harness);
        let mut times = Vec::new();
        let mut missed: Vec<String> = Vec::new();
        for k in 0..trials {
            let (start, goal) = trial_pair(&paper, &comps, &cfg, k)?;
            let t0 = Instant::now();
            let (t, kept) = run_trial(&safe, &comps, &cfg, k, &Evaluator::default())?;
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            let ok = t.plan.is_ok();
            solved += ok as usize;
            if ok {
                times.push(ms);
            }
            // What `simulate --safety` then does: drive the smoothed route in physics.
            if let Some((plan, _)) = &kept {
                let r = sim.follow_route(&plan.route())?;
                if r.reached_goal && r.contacts == 0 && r.min_clearance >= sp.clearance {
                    clean += 1;
                } else {
                    missed.push(format!(
                        "trial {}: driven: reached {} contacts {} clearance {:.4}",
                        k + 1,
                        r.reached_goal,
                        r.contacts,
                        r.min_clearance
                    ));
                }
            }
            if wide.connected(&wide_grid, &start, &goal) && wide_end(&start) && wide_end(&goal) {
                n_wide += 1;
                wide_solved += ok as usize;
                if let Err(e) = &t.plan {
                    missed.push(format!("trial {} (wide pair): {e}", k + 1));
                }
            }
            if k >= oracle_trials {
                continue;
            }
            // A fixed heading: the one the pipeline plans this query at.
            oracle.fixed = (model.controller.heading == HeadingMode::Fixed)
                .then(|| model.controller.fixed_heading_for(&start, &goal));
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
        let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
        println!(
            "| {} | {trials} ({oracle_trials}) | {solved} | {clean} | {feasible} | {both} ({:.1} %) | {n_wide} | {wide_solved} ({:.1} %) | {extra} | {gave_up} | {:.0} / {:.0} / {:.0} |",
            world.name(),
            pct(both, feasible),
            pct(wide_solved, n_wide),
            quantile(&mut times, 0.5),
            quantile(&mut times, 0.9),
            quantile(&mut times, 1.0),
        );
        for m in missed {
            eprintln!("{name}: feasible but not solved: {m}");
        }
    }
    Ok(())
}
