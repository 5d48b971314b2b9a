//! Beyond the paper: a search over position *and heading* for the safety pipeline's
//! fallback, when the disc search cannot find a way that the real footprint fits.
//!
//! Hybrid A* (Dolgov et al. 2008). By default for a base that drives along its heading, as
//! the tangent-heading tracker does: from a pose the robot either drives `step` metres
//! straight ahead or turns in place by one heading step (2π / `headings`). Positions stay
//! continuous (the start is exact); poses are merged by bins of `bin` metres × one heading
//! step. Every pose is checked by the exact footprint clearance and every motion is
//! *proven* by Lipschitz bisection ([`FootprintChecker::motion_ok`]), so the returned
//! polyline, driven leg by leg with turns in place at its vertices, keeps the requirement.
//! The goal is joined by one straight move of at most `step` from a pose near it. The path
//! carries its legs' headings ([`RawPath::headings`]), so the tracker stops at every vertex
//! and turns in place there rather than cutting the corner it was not proven to cut.
//!
//! With [`Se2Params::sideways`] the base may also translate in seven more directions of
//! its own frame (sideways, diagonally, backwards) without turning, as a holonomic base
//! can; the headings are then the planned ones, not the legs' directions.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::f64::consts::TAU;

use super::{PlanError, RawPath, Tree};
use crate::collision::FootprintChecker;
use crate::geom::Point;
use crate::params::{positive, ParamError};

mod heuristic;
mod windows;
use heuristic::Heuristic;

/// SE(2) search parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se2Params {
    /// Drive step, metres. Default 0.05.
    pub step: f64,
    /// Position bin of the closed set, metres (below `step` / √2 so one step leaves its
    /// bin). Default 0.03.
    pub bin: f64,
    /// Headings per turn. Default 64 (5.6° steps).
    pub headings: u16,
    /// Cost of a turn in place per radian, in metres of driving (turning is slow and
    /// sweeps the footprint's corners). Default 0.3, about the circumscribed radius.
    pub turn_cost: f64,
    /// Expansions before the search gives up. Default 500 000 (about 2 s).
    pub max_expansions: usize,
    /// Heuristic weight (1 = A*; above 1 trades length for speed). Default 2.5.
    pub weight: f64,
    /// Clearance above the requirement the search prefers, metres: a drive step whose
    /// clearance falls short of requirement + this costs up to `1 + clearance_cost` times
    /// its length, so the path keeps to the middle of passages where it can and a tracker
    /// that cuts corners has room. Default 0.15.
    pub preferred_margin: f64,
    /// Weight of the clearance term. Default 4.
    pub clearance_cost: f64,
    /// Translate in any of eight directions of the body frame, not only straight ahead,
    /// and return the planned headings. Default false (drive along the heading).
    pub sideways: bool,
    /// With `sideways`: pull the returned path taut, replacing runs of legs by one proven
    /// translation at one heading (the optimisation mode; the search's clearance cost
    /// keeps its path in the middle of passages, which costs length). Default false.
    pub taut: bool,
    /// Search the configuration space of the footprint at this one heading, radians: the
    /// base translates in the eight directions of the map frame and never turns, as the
    /// fixed-heading tracker drives (`headings`, `turn_cost` and `taut` are then unused).
    /// Default `None` (search every heading).
    pub fixed_heading: Option<f64>,
    /// Search an end that keeps the requirement at none of the lattice's headings for the
    /// heading windows between them (exactly, to 10⁻⁴ rad, by branch and bound on the
    /// clearance's Lipschitz bound in the heading): the start is then also a pose at each
    /// window's middle, and the goal is reached at one (turned to it in place and
    /// translated there, or, driving along the heading, by a last leg along it). An end
    /// is then refused only when no heading keeps the requirement. Default true (the
    /// safety pipeline sets it from
    /// [`SafetyParams::end_windows`](crate::safety::SafetyParams::end_windows)).
    pub end_windows: bool,
}

impl Default for Se2Params {
    fn default() -> Self {
        Se2Params {
            step: 0.05,
            bin: 0.03,
            headings: 64,
            turn_cost: 0.3,
            max_expansions: 500_000,
            weight: 2.5,
            preferred_margin: 0.15,
            clearance_cost: 4.0,
            sideways: false,
            taut: false,
            fixed_heading: None,
            end_windows: true,
        }
    }
}

impl Se2Params {
    /// The second, coarser search the safety fallback runs when the default one runs out
    /// of expansions: 15 cm steps, 10 cm bins, 32 headings. About eleven times fewer
    /// bins per square metre, so it empties a large dead end (a region the disc heuristic
    /// leads into but the rectangle cannot leave toward the goal) before its budget does;
    /// every motion is still proven, only gaps that need finer moves are lost.
    pub fn coarse() -> Self {
        Se2Params {
            step: 0.15,
            bin: 0.1,
            headings: 32,
            max_expansions: 1_000_000,
            ..Se2Params::default()
        }
    }

    /// Rejects non-positive sizes, a bin a step cannot leave, and weights below 1.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("se2_step", self.step)?;
        positive("se2_bin", self.bin)?;
        positive("se2_turn_cost", self.turn_cost)?;
        crate::params::non_negative("se2_preferred_margin", self.preferred_margin)?;
        crate::params::non_negative("se2_clearance_cost", self.clearance_cost)?;
        if self.bin * std::f64::consts::SQRT_2 >= self.step {
            return Err(ParamError::new(
                "se2_bin",
                self.bin,
                "must be below step / √2 so that a drive step leaves its bin",
            ));
        }
        if self.headings < 4 {
            return Err(ParamError::new(
                "se2_headings",
                self.headings,
                "must be at least 4",
            ));
        }
        if !(self.weight >= 1.0 && self.weight.is_finite()) {
            return Err(ParamError::new(
                "se2_weight",
                self.weight,
                "must be finite and at least 1",
            ));
        }
        if let Some(h) = self.fixed_heading {
            if !h.is_finite() {
                return Err(ParamError::new("fixed_heading", h, "must be finite"));
            }
        }
        if self.max_expansions == 0 {
            return Err(ParamError::new(
                "se2_max_expansions",
                0,
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

/// A reached pose: continuous position, heading index, cost, clearance bound, parent,
/// and the move that reached it (body-frame direction index, or [`TURN`]).
struct Node {
    q: [f64; 3],
    k: u16,
    g: f64,
    clr: f64,
    parent: u32,
    mv: u8,
}

/// The move of a turn in place (and of the start poses).
const TURN: u8 = u8::MAX;

type Bin = (i32, i32, u16);

struct Search<'a> {
    c: &'a FootprintChecker,
    p: Se2Params,
    required: f64,
    start: Point,
    lo: Point,
    hi: Point,
    /// Headings of the start's windows between lattice headings ([`Se2Params::end_windows`]);
    /// heading index `headings + i` is the i-th.
    start_windows: Vec<f64>,
    /// Headings of the goal's windows between lattice headings.
    goal_windows: Vec<f64>,
}

impl Search<'_> {
    fn bin(&self, q: &[f64; 3], k: u16) -> Bin {
        (
            ((q[0] - self.start.x) / self.p.bin).round() as i32,
            ((q[1] - self.start.y) / self.p.bin).round() as i32,
            k,
        )
    }

    fn theta(&self, k: u16) -> f64 {
        match self.p.fixed_heading {
            Some(h) => h,
            None if k >= self.p.headings => self.start_windows[(k - self.p.headings) as usize],
            None => k as f64 * TAU / self.p.headings as f64,
        }
    }

    /// The heading windows of the footprint at `p` between lattice headings.
    fn windows_at(&self, p: Point) -> Vec<f64> {
        let r = self.c.robot().footprint.circumscribed_radius();
        windows::heading_windows(
            |t| self.clr(&[p.x, p.y, t]),
            self.p.headings,
            self.required,
            r,
        )
    }

    /// Headings searched: one at a fixed heading.
    fn heading_count(&self) -> u16 {
        if self.p.fixed_heading.is_some() {
            1
        } else {
            self.p.headings
        }
    }

    /// Whether the base translates in eight directions of its frame (sideways, or at a
    /// fixed heading, where it cannot turn).
    fn translates(&self) -> bool {
        self.p.sideways || self.p.fixed_heading.is_some()
    }

    /// Clearance bound of a pose; off the map counts as blocked.
    fn clr(&self, q: &[f64; 3]) -> f64 {
        if q[0] < self.lo.x || q[1] < self.lo.y || q[0] > self.hi.x || q[1] > self.hi.y {
            return f64::NEG_INFINITY;
        }
        self.c
            .pose_bound(q, self.required + self.p.preferred_margin)
            .0
    }

    /// Cost of a motion of `length` ending at clearance `c`: longer where it is tight.
    fn cost(&self, length: f64, c: f64) -> f64 {
        let m = self.p.preferred_margin;
        let short = if m > 0.0 {
            ((self.required + m - c) / m).clamp(0.0, 1.0)
        } else {
            0.0
        };
        length * (1.0 + self.p.clearance_cost * short)
    }
}

impl Search<'_> {
    /// The start at every lattice heading that keeps the requirement: the first nodes.
    fn start_nodes(&self) -> Vec<Node> {
        let windows = (0..self.start_windows.len()).map(|i| self.p.headings + i as u16);
        (0..self.heading_count())
            .chain(windows)
            .filter_map(|k| {
                let q = [self.start.x, self.start.y, self.theta(k)];
                let clr = self.clr(&q);
                (clr >= self.required).then_some(Node {
                    q,
                    k,
                    g: 0.0,
                    clr,
                    parent: u32::MAX,
                    mv: TURN,
                })
            })
            .collect()
    }

    /// Refuses an end no heading can take as such, not as a search that found nothing:
    /// the start when no start pose was kept (`no_start`), the goal when none of its
    /// headings keeps the requirement. The best clearance is finite (`f64::MIN` at worst),
    /// so the error survives a JSON record and is read back.
    fn refuse_ends(&self, no_start: bool, goal: Point) -> Result<(), PlanError> {
        // With the windows searched, a refusal covers every heading.
        let headings = if self.p.end_windows && self.p.fixed_heading.is_none() {
            0
        } else {
            self.heading_count()
        };
        let best_at = |p: Point| {
            (0..self.heading_count())
                .map(|k| self.clr(&[p.x, p.y, self.theta(k)]))
                .fold(f64::MIN, f64::max)
        };
        if no_start {
            return Err(PlanError::StartNoPose {
                point: self.start,
                required: self.required,
                best: best_at(self.start),
                headings,
            });
        }
        let goal_best = best_at(goal);
        if goal_best < self.required && self.goal_windows.is_empty() {
            return Err(PlanError::GoalNoPose {
                point: goal,
                required: self.required,
                best: goal_best,
                headings,
            });
        }
        Ok(())
    }

    /// The analytic expansion from node `id` (as hybrid A* shoots Reeds–Shepp curves):
    /// turn in place toward the goal and drive straight to it (or, sideways, drive at the
    /// heading held); the finished path when that motion keeps the requirement.
    fn shoot(&self, nodes: &[Node], id: u32, goal: Point, expansions: usize) -> Option<RawPath> {
        let n = &nodes[id as usize];
        let direct = if self.translates() {
            shot_sideways(self, &n.q, n.clr, goal)
                .and_then(|h| finish_sideways(self, nodes, id, &[(goal, h)], expansions))
        } else if shot(self, &n.q, n.clr, goal) {
            finish(self, nodes, id, self.start, &[goal], expansions)
        } else {
            None
        };
        direct.or_else(|| {
            self.goal_windows
                .iter()
                .find_map(|&h| self.shoot_window(nodes, id, goal, h, expansions))
        })
    }

    /// The analytic expansion into a goal that keeps the requirement only in a heading
    /// window: arrive at the window's heading `h`. Translating, turn to `h` in place and
    /// translate to the goal, or else translate to a point behind the goal on the line at
    /// `h` (2, 4, 8 or 16 steps back: room to turn), turn to `h` there and translate
    /// straight in; driving along the heading, drive to such a point and from there
    /// straight in.
    fn shoot_window(
        &self,
        nodes: &[Node],
        id: u32,
        goal: Point,
        h: f64,
        expansions: usize,
    ) -> Option<RawPath> {
        let n = &nodes[id as usize];
        if self.translates() {
            let turned = [n.q[0], n.q[1], n.q[2] + crate::geom::wrap_angle(h - n.q[2])];
            let end = [goal.x, goal.y, turned[2]];
            let (ct, ce) = (self.clr(&turned), self.clr(&end));
            let r = self.required;
            let ok = self.c.motion_ok(&n.q, &turned, n.clr, ct, r)
                && self.c.motion_ok(&turned, &end, ct, ce, r);
            if let Some(raw) = ok
                .then(|| finish_sideways(self, nodes, id, &[(goal, turned[2])], expansions))
                .flatten()
            {
                return Some(raw);
            }
        }
        let back = crate::geom::Vector::new(h.cos(), h.sin());
        [2.0, 4.0, 8.0, 16.0].iter().find_map(|&k| {
            let behind = goal - back * (k * self.p.step);
            // The last legs first (cheap), the whole path only when they hold.
            if !self.behind_ok(&n.q, n.clr, behind, goal, h) {
                return None;
            }
            if self.translates() {
                let tail = [(behind, n.q[2]), (goal, h)];
                finish_sideways(self, nodes, id, &tail, expansions)
            } else {
                finish(self, nodes, id, self.start, &[behind, goal], expansions)
            }
        })
    }

    /// Whether from pose `q` the robot can reach `behind` (translating at its heading, or
    /// turning to face it and driving), turn there to `h` and go straight to `goal`.
    fn behind_ok(&self, q: &[f64; 3], cq: f64, behind: Point, goal: Point, h: f64) -> bool {
        let r = self.required;
        let at_behind = if self.translates() {
            let b = [behind.x, behind.y, q[2]];
            let cb = self.clr(&b);
            self.c.motion_ok(q, &b, cq, cb, r).then_some((b, cb))
        } else if shot(self, q, cq, behind) {
            let phi = (behind.y - q[1]).atan2(behind.x - q[0]);
            let b = [
                behind.x,
                behind.y,
                q[2] + crate::geom::wrap_angle(phi - q[2]),
            ];
            Some((b, self.clr(&b)))
        } else {
            None
        };
        let Some((b, cb)) = at_behind else {
            return false;
        };
        let turned = [b[0], b[1], b[2] + crate::geom::wrap_angle(h - b[2])];
        let end = [goal.x, goal.y, turned[2]];
        let (ct, ce) = (self.clr(&turned), self.clr(&end));
        self.c.motion_ok(&b, &turned, cb, ct, r) && self.c.motion_ok(&turned, &end, ct, ce, r)
    }

    /// The moves from pose `q` at heading index `k`: a step forward (with `sideways`, in
    /// each of eight directions about the heading), and a turn in place to each
    /// neighbouring heading. Each with its new heading index, length and move code.
    fn successors(&self, q: &[f64; 3], k: u16) -> Vec<([f64; 3], u16, f64, u8)> {
        let p = &self.p;
        let dth = TAU / p.headings as f64;
        let directions = if self.translates() { 8 } else { 1 };
        // At a fixed heading the eight directions are the map's, not the body's: a
        // corridor along a map axis that the footprint barely fits is then searched
        // along its length, whatever the heading.
        let base = if p.fixed_heading.is_some() { 0.0 } else { q[2] };
        let mut succ: Vec<([f64; 3], u16, f64, u8)> = (0..directions)
            .map(|d| {
                let phi = base + d as f64 * TAU / 8.0;
                let to = [q[0] + p.step * phi.cos(), q[1] + p.step * phi.sin(), q[2]];
                (to, k, p.step, d)
            })
            .collect();
        if p.fixed_heading.is_some() {
            return succ;
        }
        if k >= p.headings {
            // A window's heading: turns to the lattice headings on either side of it.
            let below = ((q[2].rem_euclid(TAU) / dth).floor() as u16) % p.headings;
            for kn in [below, (below + 1) % p.headings] {
                let to = q[2] + crate::geom::wrap_angle(self.theta(kn) - q[2]);
                let cost = p.turn_cost * (to - q[2]).abs();
                succ.push(([q[0], q[1], to], kn, cost, TURN));
            }
            return succ;
        }
        for kn in [(k + 1) % p.headings, (k + p.headings - 1) % p.headings] {
            succ.push(([q[0], q[1], self.theta(kn)], kn, p.turn_cost * dth, TURN));
        }
        succ
    }
}

/// Plans from `start` to `goal`, every motion keeping `required` clearance for
/// `checker`'s footprint, inside `bounds`. The raw path is the polyline of the drive legs
/// (vertices where the heading changes); `iterations` counts expansions.
pub fn plan_se2(
    checker: &FootprintChecker,
    params: &Se2Params,
    required: f64,
    start: Point,
    goal: Point,
    bounds: (Point, Point),
) -> Result<RawPath, PlanError> {
    params.validate()?;
    let mut s = Search {
        c: checker,
        p: *params,
        required,
        start,
        lo: bounds.0,
        hi: bounds.1,
        start_windows: Vec::new(),
        goal_windows: Vec::new(),
    };
    if params.end_windows && params.fixed_heading.is_none() {
        if s.start_nodes().is_empty() {
            s.start_windows = s.windows_at(start);
        }
        let lattice_keeps =
            |p: Point| (0..s.p.headings).any(|k| s.clr(&[p.x, p.y, s.theta(k)]) >= required);
        if !lattice_keeps(goal) {
            s.goal_windows = s.windows_at(goal);
        }
    }
    let s = s;
    let heur = Heuristic::new(checker, required, goal, bounds, params.step);
    let h = |q: &[f64; 3]| heur.at(q, goal) * params.weight;
    let key = |f: f64| (f * 1e6) as i64;
    let mut nodes = s.start_nodes();
    let mut best: HashMap<Bin, f64> = HashMap::new();
    let mut closed: HashMap<Bin, ()> = HashMap::new();
    let mut open: BinaryHeap<Reverse<(i64, u32)>> = BinaryHeap::new();
    for (id, n) in nodes.iter().enumerate() {
        open.push(Reverse((key(h(&n.q)), id as u32)));
        best.insert(s.bin(&n.q, n.k), 0.0);
    }
    s.refuse_ends(nodes.is_empty(), goal)?;
    let mut expansions = 0;
    while let Some(Reverse((_, id))) = open.pop() {
        let (q, k, g0, c0) = {
            let n = &nodes[id as usize];
            (n.q, n.k, n.g, n.clr)
        };
        if closed.insert(s.bin(&q, k), ()).is_some() {
            continue;
        }
        // Analytic expansion (as hybrid A* shoots Reeds–Shepp curves): turn in place
        // toward the goal and drive straight to it; always tried next to the goal.
        let near = (q[0] - goal.x).hypot(q[1] - goal.y) <= params.step;
        if near || expansions % SHOT_EVERY == 0 {
            if let Some(raw) = s.shoot(&nodes, id, goal, expansions) {
                return Ok(raw);
            }
        }
        expansions += 1;
        if expansions > params.max_expansions {
            return Err(PlanError::Se2Budget(params.max_expansions));
        }
        for (qn, kn, step, mv) in s.successors(&q, k) {
            let b = s.bin(&qn, kn);
            if closed.contains_key(&b) {
                continue;
            }
            let cn = s.clr(&qn);
            let gn = g0 + s.cost(step, cn);
            if best.get(&b).is_some_and(|&c| c <= gn) {
                continue;
            }
            if cn < required || !checker.motion_ok(&q, &qn, c0, cn, required) {
                continue;
            }
            best.insert(b, gn);
            open.push(Reverse((key(gn + h(&qn)), nodes.len() as u32)));
            nodes.push(Node {
                q: qn,
                k: kn,
                g: gn,
                clr: cn,
                parent: id,
                mv,
            });
        }
    }
    Err(PlanError::Se2Exhausted(expansions))
}

/// Expansions between two analytic shots at the goal.
const SHOT_EVERY: usize = 8;

/// Whether the robot at `q` can turn in place toward `goal` and drive straight to it,
/// keeping the requirement all the way.
fn shot(s: &Search, q: &[f64; 3], cq: f64, goal: Point) -> bool {
    let d = (goal.x - q[0]).hypot(goal.y - q[1]);
    if d < 1e-9 {
        return true;
    }
    let phi = (goal.y - q[1]).atan2(goal.x - q[0]);
    let turned = [q[0], q[1], q[2] + crate::geom::wrap_angle(phi - q[2])];
    let ct = s.clr(&turned);
    let end = [goal.x, goal.y, turned[2]];
    let ce = s.clr(&end);
    let r = s.required;
    s.c.motion_ok(q, &turned, cq, ct, r) && s.c.motion_ok(&turned, &end, ct, ce, r)
}

/// The polyline of the drive legs from the start to node `last`, then the exact goal;
/// `None` if, driven as a tracker drives it (each leg at its own heading, the shorter
/// turn in place at each vertex), it does not provably keep the requirement (the search
/// may have turned the long way round an obstacle).
fn finish(
    s: &Search,
    nodes: &[Node],
    last: u32,
    start: Point,
    tail: &[Point],
    expansions: usize,
) -> Option<RawPath> {
    let goal = *tail.last().expect("the goal ends the tail");
    let chain = chain_to(nodes, last);
    let mut points = vec![start];
    let mut push = |p: Point| {
        if (p - *points.last().expect("start")).norm() > 1e-12 {
            points.push(p);
        }
    };
    for w in chain.windows(2) {
        let (a, b) = (&nodes[w[0] as usize], &nodes[w[1] as usize]);
        // A turn in place: a vertex of the polyline.
        if a.k != b.k {
            push(Point::new(a.q[0], a.q[1]));
        }
    }
    let q = nodes[last as usize].q;
    push(Point::new(q[0], q[1]));
    for p in tail {
        push(*p);
    }
    let legs: Vec<f64> = points
        .windows(2)
        .map(|w| (w[1].y - w[0].y).atan2(w[1].x - w[0].x))
        .collect();
    if !legs_ok(s, &points, &legs) {
        return None;
    }
    // Each vertex carries the heading of the leg leaving it (the last the arrival's): the
    // tracker then drives the legs as proven, turning in place at the vertices.
    let mut headings = legs;
    headings.push(
        headings
            .last()
            .copied()
            .unwrap_or(nodes[chain[0] as usize].q[2]),
    );
    Some(RawPath {
        points,
        trees: [Tree::new(start), Tree::new(goal)],
        iterations: expansions,
        headings: Some(headings),
    })
}

/// Node ids from a start pose to `last`.
fn chain_to(nodes: &[Node], last: u32) -> Vec<u32> {
    let mut chain = vec![last];
    let mut k = last;
    while nodes[k as usize].parent != u32::MAX {
        k = nodes[k as usize].parent;
        chain.push(k);
    }
    chain.reverse();
    chain
}

/// Whether the robot at `q` can translate straight to `goal` at its heading, or else
/// turn in place to face it and drive there: the heading of that last leg.
fn shot_sideways(s: &Search, q: &[f64; 3], cq: f64, goal: Point) -> Option<f64> {
    let end = [goal.x, goal.y, q[2]];
    let ce = s.clr(&end);
    if s.c.motion_ok(q, &end, cq, ce, s.required) {
        return Some(q[2]);
    }
    if s.p.fixed_heading.is_some() {
        return None;
    }
    let phi = (goal.y - q[1]).atan2(goal.x - q[0]);
    shot(s, q, cq, goal).then(|| q[2] + crate::geom::wrap_angle(phi - q[2]))
}

/// The legs (straight translations at one heading) from the start to node `last`, then
/// the `tail`'s legs (to each point at its heading; the last point is the exact goal), as
/// points with the planned heading of the leg leaving each; `None` unless the legs,
/// driven one by one with the shorter turn in place at each vertex, provably keep the
/// requirement.
fn finish_sideways(
    s: &Search,
    nodes: &[Node],
    last: u32,
    tail: &[(Point, f64)],
    expansions: usize,
) -> Option<RawPath> {
    let goal = tail.last().expect("the goal ends the tail").0;
    let chain = chain_to(nodes, last);
    let first = &nodes[chain[0] as usize];
    let start = Point::new(first.q[0], first.q[1]);
    // Legs as (from, to, heading, move); a move repeated at the same heading extends a leg.
    let mut legs: Vec<(Point, Point, f64, u8)> = Vec::new();
    for w in chain.windows(2) {
        let (a, b) = (&nodes[w[0] as usize], &nodes[w[1] as usize]);
        if b.mv == TURN {
            continue;
        }
        let (pa, pb) = (Point::new(a.q[0], a.q[1]), Point::new(b.q[0], b.q[1]));
        match legs.last_mut() {
            Some(l) if l.3 == b.mv && l.2 == b.q[2] && l.1 == pa => l.1 = pb,
            _ => legs.push((pa, pb, b.q[2], b.mv)),
        }
    }
    let end = nodes[last as usize].q;
    let mut end = Point::new(end[0], end[1]);
    for &(to, h) in tail {
        if (to - end).norm() > 1e-12 {
            legs.push((end, to, h, TURN));
            end = to;
        }
    }
    let mut points = vec![start];
    points.extend(legs.iter().map(|l| l.1));
    let mut headings: Vec<f64> = legs.iter().map(|l| l.2).collect();
    let last_heading = headings.last().copied().unwrap_or(first.q[2]);
    headings.push(last_heading);
    if points.len() == 1 {
        points.push(goal);
        headings.push(last_heading);
    }
    if !legs_ok(s, &points, &headings[..points.len() - 1]) {
        return None;
    }
    let (points, headings) = straighten(s, &points, &headings);
    let (points, headings) = if s.p.taut && s.p.fixed_heading.is_none() {
        let (dense, dense_h) = densify_legs(&points, &headings, TAUT_SPACING);
        pull_taut(s, &dense, &dense_h)
    } else {
        (points, headings)
    };
    Some(RawPath {
        points,
        trees: [Tree::new(start), Tree::new(goal)],
        iterations: expansions,
        headings: Some(headings),
    })
}

/// Replaces each run of legs at one heading by the fewest straight legs that are still
/// proven (greedy: from a vertex, the farthest vertex of the run reachable in one
/// translation). The lattice's zig-zags become straight lines, and the tracker, which
/// stops at every vertex, stops far less often.
fn straighten(s: &Search, points: &[Point], headings: &[f64]) -> (Vec<Point>, Vec<f64>) {
    let n = points.len();
    let pose = |k: usize, h: f64| [points[k].x, points[k].y, h];
    let (mut out, mut out_h) = (vec![points[0]], Vec::new());
    let mut i = 0;
    while i + 1 < n {
        let h = headings[i];
        let mut j = i + 1;
        let a = pose(i, h);
        let ca = s.clr(&a);
        let mut k = i + 2;
        while k < n && headings[k - 1] == h {
            let b = pose(k, h);
            if s.c.motion_ok(&a, &b, ca, s.clr(&b), s.required) {
                j = k;
            }
            k += 1;
        }
        out.push(points[j]);
        out_h.push(h);
        i = j;
    }
    out_h.push(headings[n - 1]);
    (out, out_h)
}

/// Spacing of the points inserted along legs before [`pull_taut`], metres: shortcuts
/// may then start and end inside legs, not only at the search's turns.
const TAUT_SPACING: f64 = 0.1;

/// Points every `spacing` along each leg, each leaving at its leg's heading.
fn densify_legs(points: &[Point], headings: &[f64], spacing: f64) -> (Vec<Point>, Vec<f64>) {
    let (mut out, mut out_h) = (vec![points[0]], Vec::new());
    for (k, w) in points.windows(2).enumerate() {
        let pieces = ((w[1] - w[0]).norm() / spacing).ceil().max(1.0) as usize;
        for m in 1..pieces {
            out.push(w[0] + (w[1] - w[0]) * (m as f64 / pieces as f64));
            out_h.push(headings[k]);
        }
        // The vertex itself exactly (the goal must stay bit for bit).
        out.push(w[1]);
        out_h.push(headings[k]);
    }
    out_h.push(headings[points.len() - 1]);
    (out, out_h)
}

/// Greedy shortcuts across headings: from each kept vertex, the farthest later vertex
/// reachable by turning in place to one heading, translating straight there and turning
/// to the heading that leaves it, every motion proven. The headings tried are the travel
/// direction (nose first), the heading already held and the heading arriving there.
fn pull_taut(s: &Search, points: &[Point], headings: &[f64]) -> (Vec<Point>, Vec<f64>) {
    let n = points.len();
    if n < 3 {
        return (points.to_vec(), headings.to_vec());
    }
    let (mut out, mut out_h) = (vec![points[0]], Vec::new());
    // The heading the robot holds on arriving at the current vertex.
    let mut held = headings[0];
    let mut i = 0;
    while i + 1 < n {
        let mut next = (i + 1, headings[i]);
        for j in (i + 2..n).rev() {
            let d = points[j] - points[i];
            let leave = if j + 1 < n { Some(headings[j]) } else { None };
            let tried = [d.y.atan2(d.x), held, headings[j - 1]];
            if let Some(&h) = tried
                .iter()
                .find(|&&h| leg_proven(s, points[i], held, h, points[j], leave))
            {
                next = (j, h);
                break;
            }
        }
        out.push(points[next.0]);
        out_h.push(next.1);
        held = next.1;
        i = next.0;
    }
    out_h.push(*out_h.last().expect("at least one leg"));
    (out, out_h)
}

/// Whether turning at `a` from `held` to `h`, translating to `b` at `h` and turning there
/// to `leave` (the shorter way each time) keeps the requirement.
fn leg_proven(s: &Search, a: Point, held: f64, h: f64, b: Point, leave: Option<f64>) -> bool {
    let r = s.required;
    let turn = |p: Point, from: f64, to: f64| {
        let (q0, q1) = (
            [p.x, p.y, from],
            [p.x, p.y, from + crate::geom::wrap_angle(to - from)],
        );
        s.c.motion_ok(&q0, &q1, s.clr(&q0), s.clr(&q1), r)
    };
    let (qa, qb) = ([a.x, a.y, h], [b.x, b.y, h]);
    turn(a, held, h)
        && s.c.motion_ok(&qa, &qb, s.clr(&qa), s.clr(&qb), r)
        && leave.is_none_or(|l| turn(b, h, l))
}

/// Proves the polyline driven leg by leg, leg `k` at heading `legs[k]`, with the shorter
/// turn in place at each vertex.
fn legs_ok(s: &Search, points: &[Point], legs: &[f64]) -> bool {
    let r = s.required;
    for (k, w) in points.windows(2).enumerate() {
        let th = legs[k];
        let a = [w[0].x, w[0].y, th];
        let b = [w[1].x, w[1].y, th];
        let (ca, cb) = (s.clr(&a), s.clr(&b));
        if !s.c.motion_ok(&a, &b, ca, cb, r) {
            return false;
        }
        if k + 1 < legs.len() {
            let t = [
                w[1].x,
                w[1].y,
                th + crate::geom::wrap_angle(legs[k + 1] - th),
            ];
            let ct = s.clr(&t);
            if !s.c.motion_ok(&b, &t, cb, ct, r) {
                return false;
            }
        }
    }
    true
}
