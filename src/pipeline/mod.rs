//! One query end to end: inflate → RRT-Connect → (shortcut) → prune → smooth → repair.
//!
//! Each stage takes the previous stage's typed value and returns its own
//! ([`RawPath`] → [`Pruned`] → [`Repaired`]), gathered in a [`Plan`]; the JSON report
//! ([`PlanReport`]) is built from the plan at the edge. The paper's mode and the safety
//! mode run the same code with a different [`Checker`] plugged in.

mod report;

pub use report::{ControlReport, ParamsReport, PathReport, PlanReport, SmoothedReport, Timing};

use std::time::Instant;

use crate::collision::FootprintChecker;
use crate::geom::{Point, Vector};
use crate::inflate::{inflate, InflateParams, InflateReport, Shape};
use crate::map::Grid;
use crate::params::ParamError;
use crate::plan::anyangle::{nudged, theta_star, AnyAngle};
use crate::plan::{plan_se2, PlanError, Planner, RawPath, RrtConnect, RrtParams, Se2Params, Tree};
use crate::prune::{prune, PruneParams, Pruned};
use crate::rng::Rng;
use crate::robot::Robot;
use crate::safety::{unmet_reason, PredictionReport, SafeValidity, SafetyParams, SafetyReport};
use crate::shortcut::shortcut;
use crate::smooth::{follow_polyline, repair, RepairParams, Repaired, SmoothParams};
use crate::track::{HeadingMode, Route};
use crate::validity::{collisions, Checker};
use crate::verify::{verify_route, DriveModel};
use crate::world::World;

/// Every parameter of the pipeline; `Default` is the paper's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PipelineParams {
    /// Obstacle inflation (Section 2A).
    pub inflate: InflateParams,
    /// RRT-Connect (Table 1).
    pub rrt: RrtParams,
    /// Pruning (Section 2C).
    pub prune: PruneParams,
    /// Smoothing (Section 2C).
    pub smooth: SmoothParams,
    /// Repair (Section 2D).
    pub repair: RepairParams,
    /// Random shortcut rounds of the optional shortcut stage before pruning (None = off,
    /// the paper's pipeline; [`DEFAULT_SHORTCUT_ROUNDS`] when switched on).
    pub shortcut: Option<usize>,
    /// Near-optimal mode (beyond the paper): seed the spline with an any-angle path
    /// (Theta* on the planning grid grown by [`OPTIMISE_MARGIN_CELLS`], so the spline has
    /// room to round its corners) and fall back to RRT-Connect when it does not pass.
    pub optimise: bool,
}

/// Extra cells around the planning grid's obstacles for the optimisation mode's seed
/// path: the B-spline cuts inside the seed's corners by up to about this much.
pub const OPTIMISE_MARGIN_CELLS: usize = 2;

/// Smoothed length over the planning grid's any-angle length above which the
/// optimisation mode also runs RRT-Connect (with shortcuts) and, with `--safety`, the SE(2)
/// search, and keeps the shortest plan.
pub const DETOUR_RATIO: f64 = 1.02;

/// Random shortcut attempts of the shortcut stage when it is switched on.
pub const DEFAULT_SHORTCUT_ROUNDS: usize = 200;

impl PipelineParams {
    /// The paper's parameters for `robot`: the square element is the robot's width (Eq. 3).
    pub fn for_robot(robot: &Robot) -> Self {
        let mut p = PipelineParams::default();
        p.inflate.width = robot.width;
        p
    }

    /// Checks every stage's parameters.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.inflate.validate()?;
        self.rrt.validate()?;
        self.prune.validate()?;
        self.smooth.validate()?;
        self.repair.validate()
    }
}

/// A world with its obstacles inflated once, ready for many queries.
#[derive(Clone, Debug)]
pub struct Prepared<'w> {
    /// The world.
    pub world: &'w World,
    /// Content hash of the world's map (`map::world_hash`), once per preparation.
    pub world_hash: String,
    /// Parameters.
    pub params: PipelineParams,
    /// Inflated obstacle grid (the planning grid).
    pub inflated: Grid,
    /// What the inflation did.
    pub inflation: InflateReport,
    /// Inflation time, µs.
    pub inflate_us: f64,
    /// The safety pipeline's footprint checker, when it is on.
    pub safety: Option<Safety>,
    /// The optimisation mode's seed grids, tried in order: in the safety mode the planning
    /// grid grown by one cell (on a 5 cm map the margin is 10 cm, and the footprint check,
    /// not the margin, keeps the corners clear), then grown by the margin, in the safety
    /// mode then grown by half, all and twice the difference between
    /// the robot's circumscribed and inscribed radii (distinct growths, at least one cell
    /// apart), and last the planning grid itself. In the safety mode each seed's failing
    /// spans are re-planned locally (37 of 38 paper_office plans seeded, 31 without).
    /// Empty when off.
    pub seed_grids: Vec<Grid>,
}

/// Safety settings of a prepared world.
#[derive(Clone, Debug)]
pub struct Safety {
    /// Parameters.
    pub params: SafetyParams,
    /// The robot whose footprint must keep the clearance.
    pub robot: Robot,
    /// Footprint checker on the true obstacles.
    pub checker: FootprintChecker,
    /// The controller whose predicted run must keep D_s + margin: always there, so a
    /// safety plan is never accepted on the planned path alone.
    pub drive: DriveModel,
}

/// Where a plan's raw path came from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Source {
    /// RRT-Connect on the planning grid (the paper's planner).
    #[default]
    RrtConnect,
    /// The safety pipeline's fallback: the SE(2) hybrid A* search with exact footprints.
    Se2Search,
    /// The optimisation mode's seed: Theta* on the margin-grown planning grid.
    AnyAngle,
    /// The optimisation mode's safety seed: Theta* on the planning grid pulled taut at a
    /// distance from the true obstacles that leaves the footprint room at corners.
    TautBand,
}

crate::params::named_enum!(Source {
    "rrt-connect" => Source::RrtConnect,
    "se2-search" => Source::Se2Search,
    "any-angle" => Source::AnyAngle,
    "taut-band" => Source::TautBand,
});

/// Whole-pipeline re-plans (each with the safety stage's own re-plans) when the predicted
/// run of the driving controller does not keep the requirement.
pub const VERIFY_REPLANS: usize = 3;

/// A planned query: every stage's value, in metres.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Planner seed.
    pub seed: u64,
    /// Start, metres.
    pub start: Point,
    /// Goal, metres.
    pub goal: Point,
    /// The planner that found the raw path.
    pub source: Source,
    /// RRT-Connect's path and trees (the SE(2) search's path, with bare trees, for the
    /// SE(2) fallback).
    pub raw: RawPath,
    /// After the optional shortcut stage (pruning starts from here).
    pub shortcut: Option<Vec<Point>>,
    /// After pruning.
    pub pruned: Pruned,
    /// Smoothed and repaired.
    pub smoothed: Repaired,
    /// Largest |curvature| over the sample times, 1/m.
    pub max_curvature: f64,
    /// Every sample and every leg between samples is free on the planning grid (the
    /// same meaning in both modes; the safety verdict is in `safety`).
    pub collision_free: bool,
    /// The safety stage's verdict (safety pipeline only).
    pub safety: Option<SafetyReport>,
    /// Stage times, µs (all attempts of a re-planned query added up).
    pub timing: Timing,
}

impl<'a> From<&'a Plan> for Route<'a> {
    /// The plan as the tracker follows it ([`Plan::route`]).
    fn from(plan: &'a Plan) -> Self {
        plan.route()
    }
}

impl Plan {
    /// The smoothed path's samples, metres. To drive the plan, give the plan itself
    /// (`sim.follow(&plan)`): these points alone drop the planned SE(2) headings.
    pub fn smoothed_points(&self) -> &[Point] {
        &self.smoothed.samples
    }

    /// The smoothed path as the tracker follows it: with its planned headings, if any.
    pub fn route(&self) -> Route<'_> {
        Route {
            points: &self.smoothed.samples,
            headings: self.smoothed.headings.as_deref(),
        }
    }
}

/// `p` with the time since `t` that its own timing does not hold (the searches set
/// aside) added to its planning time.
fn charged(mut p: Plan, t: Instant) -> Plan {
    let spent = (micros(t) - p.timing.total).max(0.0);
    p.timing.plan += spent;
    p.timing.total += spent;
    p
}

fn micros(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e6
}

fn add_timing(t: &mut Timing, more: &Timing) {
    t.plan += more.plan;
    t.prune += more.prune;
    t.smooth += more.smooth;
    t.shortcut += more.shortcut;
    t.total += more.total;
    t.verify += more.verify;
}

/// Adds `more` to the running total `acc` (the first addition sets it).
fn accumulate(acc: &mut Option<Timing>, more: &Timing) {
    match acc {
        None => *acc = Some(more.clone()),
        Some(t) => add_timing(t, more),
    }
}

/// `plan` with the stage times of every attempt that led to it.
fn with_timing(mut plan: Plan, timing: Option<Timing>) -> Plan {
    plan.timing = timing.unwrap_or_default();
    plan
}

/// Runs `attempt(0)` and, while `accept` rejects the latest success, `attempt(1)` …
/// `attempt(retries)`; `on_success` sees every success. The first attempt's error is
/// returned; later errors are skipped. Returns the last success and the retries made.
pub fn retry<T, E>(
    retries: usize,
    mut attempt: impl FnMut(u64) -> Result<T, E>,
    accept: impl Fn(&T) -> bool,
    mut on_success: impl FnMut(&T),
) -> Result<(T, usize), E> {
    let mut best = attempt(0)?;
    on_success(&best);
    let mut used = 0;
    while !accept(&best) && used < retries {
        used += 1;
        if let Ok(next) = attempt(used as u64) {
            on_success(&next);
            best = next;
        }
    }
    Ok((best, used))
}

impl<'w> Prepared<'w> {
    /// Inflates the world's obstacles once (the paper's pipeline).
    pub fn new(world: &'w World, params: PipelineParams) -> Result<Self, ParamError> {
        params.validate()?;
        // A step far below the cell size only multiplies CONNECT's collision checks (a
        // 1e-300 m step never advances at all).
        let min_step = world.resolution() / 10.0;
        if params.rrt.step < min_step {
            return Err(ParamError::new(
                "step",
                format!("{:?}", params.rrt.step),
                "must be at least a tenth of the map's cell size",
            ));
        }
        if params.rrt.threshold < min_step {
            return Err(ParamError::new(
                "threshold",
                format!("{:?}", params.rrt.threshold),
                "must be at least a tenth of the map's cell size",
            ));
        }
        let t = Instant::now();
        let (inflated, inflation) = inflate(&world.obstacles, &params.inflate);
        let seed_grids = match params.optimise {
            // Last the planning grid itself: it always has a seed when the goal is
            // reachable (through passages the margin closes), which the repair's
            // polyline fallback can follow.
            true => vec![
                crate::map::dilate_square(&inflated, OPTIMISE_MARGIN_CELLS),
                inflated.clone(),
            ],
            false => Vec::new(),
        };
        Ok(Prepared {
            world,
            world_hash: crate::map::world_hash(&world.map),
            params,
            inflated,
            inflation,
            inflate_us: micros(t),
            safety: None,
            seed_grids,
        })
    }

    /// The safety pipeline for `model`'s robot and controller, configured once: search on
    /// a disc inflation of the inscribed radius + D_s + tracking tolerance, footprint
    /// checks on every edge, smoothed paths whose footprint keeps D_s + tolerance at every
    /// sample, and a plan accepted only when `model`'s predicted run reaches the goal and
    /// provably keeps D_s + margin. Drive the plan with [`Prepared::simulation`], which
    /// uses the same robot, controller and harness.
    pub fn for_drive(
        world: &'w World,
        params: PipelineParams,
        model: DriveModel,
        safety: SafetyParams,
    ) -> Result<Self, ParamError> {
        Self::with_safety(world, params, model.robot, safety)?.verify_with(model)
    }

    /// [`Prepared::for_drive`] with the default controller and harness
    /// ([`DriveModel::new`]`(robot)`): regulated pure pursuit, as `simulate` drives by
    /// default. The search inflation is derived from the robot and D_s, so a disc element
    /// chosen in `params` is rejected rather than silently replaced.
    pub fn with_safety(
        world: &'w World,
        mut params: PipelineParams,
        robot: Robot,
        safety: SafetyParams,
    ) -> Result<Self, ParamError> {
        robot.validate()?;
        safety.validate()?;
        if params.inflate.shape != Shape::Square {
            return Err(ParamError::new(
                "inflation",
                params.inflate.shape,
                "the safety pipeline plans on its own disc (inscribed radius + D_s + tolerance); leave the paper's square",
            ));
        }
        params.inflate = InflateParams {
            shape: Shape::Disc,
            radius: safety.search_radius(&robot),
            ..params.inflate
        };
        let mut prepared = Self::new(world, params)?;
        if params.optimise {
            // Wider margins next: the rectangle turning at a corner of the seed reaches out
            // to its circumscribed radius, beyond the inscribed disc of the planning grid.
            let extra =
                (robot.circumscribed_radius() - robot.inscribed_radius()) / world.resolution();
            let mut m = OPTIMISE_MARGIN_CELLS;
            for cells in [extra / 2.0, extra, 2.0 * extra] {
                // Distinct growths only: on a fine grid the halves round to the same cell.
                m = (cells.ceil() as usize).max(m + 1);
                let grown = crate::map::dilate_square(&prepared.inflated, m);
                let last = prepared.seed_grids.len() - 1;
                prepared.seed_grids.insert(last, grown);
            }
            // Tightest first: on a coarse map the margin alone pushes every seed 10 cm off.
            prepared
                .seed_grids
                .insert(0, crate::map::dilate_square(&prepared.inflated, 1));
        }
        prepared.safety = Some(Safety {
            params: safety,
            robot,
            checker: FootprintChecker::new(&world.obstacles, robot, safety.check()),
            drive: DriveModel::new(robot),
        });
        Ok(prepared)
    }

    /// Judges safety plans by the predicted run of `model`'s controller instead of the
    /// default one: a plan is accepted only when that run reaches the goal and provably
    /// keeps D_s + margin. `model`'s robot must be the one the safety checks use, and the
    /// pipeline must be the safety pipeline (a paper pipeline has no verdict to give).
    pub fn verify_with(mut self, model: DriveModel) -> Result<Self, ParamError> {
        model.validate()?;
        let Some(s) = &mut self.safety else {
            return Err(ParamError::new(
                "verify_with",
                "the paper pipeline",
                "needs the safety pipeline (Prepared::with_safety or Prepared::for_drive)",
            ));
        };
        if model.robot != s.robot {
            return Err(ParamError::new(
                "robot_length",
                model.robot.length,
                "the driving robot must be the one the safety checks use",
            ));
        }
        s.drive = model;
        Ok(self)
    }

    /// The pipeline in words, for titles and summaries (`paper pipeline`, `safety
    /// pipeline, D_s 50.0 mm`).
    pub fn describe(&self) -> String {
        match &self.safety {
            None => "paper pipeline".to_string(),
            Some(s) => format!(
                "safety pipeline, D_s {} mm",
                crate::human::mm(s.params.clearance)
            ),
        }
    }

    /// The physics simulation that drives this pipeline's plans: in the safety pipeline
    /// with the very robot, controller and harness the verdict predicted (configured once,
    /// so the run checked is the run driven); in the paper pipeline with the defaults.
    pub fn simulation(&self) -> crate::sim::Simulation {
        let model = self
            .safety
            .as_ref()
            .map_or(DriveModel::new(Robot::default()), |s| s.drive);
        crate::sim::Simulation::new(self.world, model.robot, model.controller)
            .with_harness(model.harness)
    }

    /// Runs the pipeline for one query with planner seed `seed`. In the safety mode a
    /// plan is returned only when its verdict holds; otherwise `PlanError::Unsafe`.
    pub fn plan(&self, start: Point, goal: Point, seed: u64) -> Result<Plan, PlanError> {
        if !self.seed_grids.is_empty() {
            return self.plan_optimised(start, goal, seed);
        }
        self.plan_standard(start, goal, seed)
    }

    /// The optimisation mode: in the safety mode first the taut band (kept when it passes
    /// within [`DETOUR_RATIO`]), then the any-angle seeds, then, when none passes or the best
    /// is more than [`DETOUR_RATIO`] times the planning grid's any-angle length (a margin
    /// closed the short way, or the corners needed room), RRT-Connect with shortcuts and
    /// in the safety mode the taut SE(2) search; the shortest passing plan wins. Its time
    /// is the whole search's.
    fn plan_optimised(&self, start: Point, goal: Point, seed: u64) -> Result<Plan, PlanError> {
        let t = Instant::now();
        let len = |p: &Plan| crate::geom::path_length(&p.smoothed.samples);
        let met = |p: &Plan| p.safety.as_ref().is_some_and(|s| s.met);
        let mut passing: Vec<Plan> = Vec::new();
        // The planning grid's Theta* path, searched once: the band's seed and the reference
        // length, searched only when there is a band to pull or a plan to judge.
        let shortest = std::cell::OnceCell::new();
        let shortest = || shortest.get_or_init(|| theta_star(&self.inflated, start, goal));
        if let Some(safety) = &self.safety {
            for k in 0..BAND_EXTRA.len() as u64 {
                let Some(path) = shortest() else { break };
                let band = Source::TautBand;
                let r = self.safety_round(safety, start, goal, seed, k, band, Some(path));
                if let Some(p) = r.ok().filter(met) {
                    passing.push(p);
                    break;
                }
            }
        }
        let far = |b: Option<&Plan>| match b {
            None => true,
            Some(p) => shortest()
                .as_ref()
                .is_some_and(|r| len(p) > DETOUR_RATIO * r.length),
        };
        // A band within the detour ratio is kept: a seed is rarely shorter, and the band
        // is smooth where the seeds are repaired polylines.
        if !passing.is_empty() && !far(passing.first()) {
            return Ok(charged(passing.swap_remove(0), t));
        }
        // `attempt` k selects seed grid k. The first passing seed within 2 % of the
        // shortest passing one wins: a margin can close a gap and force a detour, while
        // the last seed (the planning grid itself) is often followed as a polyline.
        for k in 0..self.seed_grids.len() as u64 {
            let seeded = match &self.safety {
                None => self
                    .plan_once(&self.inflated, start, goal, seed, k, Source::AnyAngle, None)
                    .ok()
                    .filter(|p| p.collision_free),
                Some(safety) => self
                    .safety_round(safety, start, goal, seed, k, Source::AnyAngle, None)
                    .ok()
                    .filter(met),
            };
            passing.extend(seeded);
        }
        let shortest = passing.iter().map(len).fold(f64::INFINITY, f64::min);
        let mut best = passing.into_iter().find(|p| len(p) <= 1.02 * shortest);
        let mut err = None;
        if far(best.as_ref()) {
            match self.plan_standard(start, goal, seed) {
                Ok(q) if best.as_ref().is_none_or(|p| len(&q) < len(p)) => best = Some(q),
                Ok(_) => {}
                Err(e) => err = Some(e),
            }
        }
        if let Some(safety) = &self.safety {
            let turns = safety.drive.controller.heading != HeadingMode::Fixed;
            let searched = best.as_ref().is_some_and(|p| p.source == Source::Se2Search);
            if turns && !searched && far(best.as_ref()) {
                if let Ok(q) = self.se2_fallback(safety, start, goal, seed, &mut None) {
                    if met(&q) && best.as_ref().is_none_or(|p| len(&q) < len(p)) {
                        best = Some(q);
                    }
                }
            }
        }
        match best {
            Some(p) => Ok(charged(p, t)),
            None => Err(err.unwrap_or(PlanError::NoPath(0))),
        }
    }

    /// [`Self::plan`] without the optimisation mode's seed.
    fn plan_standard(&self, start: Point, goal: Point, seed: u64) -> Result<Plan, PlanError> {
        let Some(safety) = &self.safety else {
            return self.plan_once(
                &self.inflated,
                start,
                goal,
                seed,
                0,
                Source::RrtConnect,
                None,
            );
        };
        let outer = VERIFY_REPLANS;
        let mut timing: Option<Timing> = None;
        let primary = retry(
            outer,
            |round| {
                let r =
                    self.safety_round(safety, start, goal, seed, round, Source::RrtConnect, None);
                if let Ok(p) = &r {
                    accumulate(&mut timing, &p.timing);
                }
                r
            },
            |p: &Plan| p.safety.as_ref().is_some_and(|s| s.met),
            |_| {},
        );
        let primary_err = match primary {
            Ok((best, _)) if best.safety.as_ref().is_some_and(|s| s.met) => {
                return Ok(with_timing(best, timing));
            }
            Ok((best, _)) => PlanError::Unsafe {
                reason: unmet_reason(best.safety.as_ref().expect("safety report")),
            },
            Err(e) => e,
        };
        // The SE(2) search's paths turn in place: a fixed-heading tracker cannot follow
        // them. For the planned-heading tracker it may also translate sideways.
        let turns = safety.drive.controller.heading != HeadingMode::Fixed;
        if !turns
            || !matches!(
                primary_err,
                PlanError::NoPath(_)
                    | PlanError::TimeLimit { .. }
                    | PlanError::NodeBudget(_)
                    | PlanError::Unsafe { .. }
                    | PlanError::StartBlocked(_)
                    | PlanError::GoalBlocked(_)
            )
        {
            return Err(primary_err);
        }
        // The disc search or the spline could not meet the requirement: search with the
        // heading, then smooth and verify that path the same way.
        let fallback = self.se2_fallback(safety, start, goal, seed, &mut timing);
        match fallback {
            Ok(p) => {
                accumulate(&mut timing, &p.timing);
                let s = p.safety.as_ref().expect("safety report");
                if s.met {
                    return Ok(with_timing(p, timing));
                }
                Err(PlanError::Unsafe {
                    reason: format!(
                        "{}; the SE(2) fallback's path: {}",
                        bare(&primary_err),
                        unmet_reason(s)
                    ),
                })
            }
            Err(e @ PlanError::Se2Exhausted(_)) | Err(e @ PlanError::Se2Budget(_))
                if matches!(
                    primary_err,
                    PlanError::NoPath(_) | PlanError::TimeLimit { .. }
                ) =>
            {
                Err(e)
            }
            // The footprint fits at no heading at an end: that is why no path exists
            // (unless the end is already refused by the planning grid, which says more).
            Err(e @ (PlanError::StartNoPose { .. } | PlanError::GoalNoPose { .. }))
                if !matches!(
                    primary_err,
                    PlanError::StartBlocked(_) | PlanError::GoalBlocked(_)
                ) =>
            {
                Err(e)
            }
            Err(e @ PlanError::Se2Budget(_)) => Err(PlanError::Unsafe {
                reason: format!("{}; the SE(2) fallback: {e}", bare(&primary_err)),
            }),
            Err(_) => Err(primary_err),
        }
    }

    /// The SE(2) fallback: the default search, then a coarser one when the first runs out
    /// of expansions or its plan fails the check (`round` names the stage, see
    /// `se2_stage`). A search that is set aside adds its time to `timing`.
    fn se2_fallback(
        &self,
        safety: &Safety,
        start: Point,
        goal: Point,
        seed: u64,
        timing: &mut Option<Timing>,
    ) -> Result<Plan, PlanError> {
        let t_fine = Instant::now();
        let mut fallback = self.safety_round(safety, start, goal, seed, 0, Source::Se2Search, None);
        let fine_us = micros(t_fine);
        let unmet = |r: &Result<Plan, PlanError>| match r {
            Ok(p) => !p.safety.as_ref().is_some_and(|s| s.met),
            Err(e) => matches!(e, PlanError::Se2Budget(_)),
        };
        if unmet(&fallback) {
            let coarse = self.safety_round(safety, start, goal, seed, 1, Source::Se2Search, None);
            // The coarse lattice finding nothing proves nothing: then the fine search's
            // "gave up" stands.
            let coarse_exhausted = matches!(coarse, Err(PlanError::Se2Exhausted(_)));
            if coarse.is_ok() || (fallback.is_err() && !coarse_exhausted) {
                match &fallback {
                    Ok(p) => accumulate(timing, &p.timing),
                    // The search that gave up still took its time.
                    Err(_) => accumulate(
                        timing,
                        &Timing {
                            plan: fine_us,
                            total: fine_us,
                            ..Timing::default()
                        },
                    ),
                }
                fallback = coarse;
            }
        }
        fallback
    }

    /// One round of the safety pipeline: its re-plans until the planned path keeps
    /// D_s + tolerance, then the verdict (and, with a drive model, the predicted run).
    ///
    /// `path` is the planning grid's Theta* path, which the taut band starts from.
    #[allow(clippy::too_many_arguments)]
    fn safety_round(
        &self,
        safety: &Safety,
        start: Point,
        goal: Point,
        seed: u64,
        round: u64,
        source: Source,
        path: Option<&AnyAngle>,
    ) -> Result<Plan, PlanError> {
        let v = SafeValidity {
            grid: &self.inflated,
            footprint: &safety.checker,
        };
        let mut timing: Option<Timing> = None;
        // The any-angle seed has no re-plans: its attempt number names the seed grid.
        let base = if matches!(source, Source::AnyAngle | Source::TautBand) {
            round
        } else {
            crate::safety::ATTEMPTS_PER_ROUND as u64 * round
        };
        // Re-plan the whole path on fresh seed streams while the requirement fails.
        // The SE(2) search is deterministic: re-running it would give the same path.
        let replans = match source {
            Source::RrtConnect => safety.params.replans,
            Source::Se2Search | Source::AnyAngle | Source::TautBand => 0,
        };
        let (mut best, replans) = retry(
            replans,
            |attempt| self.plan_once(&v, start, goal, seed, base + attempt, source, path),
            |p: &Plan| p.smoothed.collision_free,
            |p: &Plan| accumulate(&mut timing, &p.timing),
        )?;
        best.timing = timing.unwrap_or_default();
        let t_check = Instant::now();
        let samples = &best.smoothed.samples;
        let min = match &best.smoothed.headings {
            Some(h) => safety.checker.min_clearance_planned(samples, h),
            None => safety.checker.min_clearance(samples),
        };
        // The SE(2) search proved its own path driven with turns in place; the heading
        // window (a tracker that turns early or late) is left to the predicted run.
        let planned_ok = source == Source::Se2Search
            || (safety.checker.failing_samples(samples).is_empty()
                && min >= safety.params.required() - 1e-9);
        let check_us = micros(t_check);
        best.timing.smooth += check_us;
        best.timing.total += check_us;
        let mut report = SafetyReport {
            clearance: safety.params.clearance,
            tracking_tolerance: safety.params.tracking_tolerance,
            required_clearance: safety.params.required(),
            min_planned_clearance: min,
            met: planned_ok,
            replans,
            search_radius: safety.params.search_radius(&safety.robot),
            prediction: None,
        };
        if planned_ok {
            let model = &safety.drive;
            let required = safety.params.clearance + model.margin;
            let t_verify = Instant::now();
            let verdict =
                verify_route(&safety.checker, model, &best.route(), required).map_err(|e| {
                    PlanError::Unsafe {
                        reason: e.to_string(),
                    }
                })?;
            best.timing.verify = micros(t_verify);
            best.timing.total += best.timing.verify;
            report.met = verdict.holds(required);
            report.prediction = Some(PredictionReport {
                controller: model.controller.steering,
                heading: model.controller.heading,
                margin: model.margin,
                required_clearance: required,
                verdict,
                round: round as usize,
            });
        }
        best.safety = Some(report);
        Ok(best)
    }

    /// The optimisation mode's raw path: Theta* on the seed grid, both ends free there.
    fn any_angle_seed<C: Checker + ?Sized>(
        &self,
        c: &C,
        start: Point,
        goal: Point,
        k: usize,
        seed: u64,
    ) -> Result<RawPath, PlanError> {
        let grown = self.seed_grids.get(k).ok_or(PlanError::NoPath(0))?;
        check_free(&self.inflated, start, goal)?;
        // An end within the margin of an obstacle: the margin is lifted around it (within
        // the margin + 1 cells, where the planning grid is free) so the seed can leave.
        let mut carved;
        let grid = if grown.point_blocked(&start) || grown.point_blocked(&goal) {
            carved = grown.clone();
            let r = OPTIMISE_MARGIN_CELLS as i64 + 1;
            for p in [start, goal] {
                let (ci, cj) = self.inflated.cell_of(&p);
                for j in cj - r..=cj + r {
                    for i in ci - r..=ci + r {
                        if !self.inflated.blocked_at(i, j) {
                            carved.set(i, j, false);
                        }
                    }
                }
            }
            &carved
        } else {
            grown
        };
        let a = theta_star(grid, start, goal).ok_or(PlanError::NoPath(0))?;
        let points = nudged(grid, &a.points);
        let points = crate::geom::densify(&points, SEED_SPACING_CELLS * grid.resolution())?;
        let mut rng = Rng::new(seed, 500 + k as u64);
        Ok(RawPath {
            points: splice_failing(c, points, &self.params.rrt, &mut rng)?,
            trees: [Tree::new(start), Tree::new(goal)],
            iterations: a.expansions,
            headings: None,
        })
    }

    /// One pass of the pipeline with checker `c`; `attempt` selects the planner's seed
    /// stream (0 for the first attempt); `path` is the taut band's Theta* path.
    #[allow(clippy::too_many_arguments)]
    fn plan_once<C: Checker + ?Sized>(
        &self,
        c: &C,
        start: Point,
        goal: Point,
        seed: u64,
        attempt: u64,
        source: Source,
        path: Option<&AnyAngle>,
    ) -> Result<Plan, PlanError> {
        let p = &self.params;
        let t0 = Instant::now();
        let raw = match (source, &self.safety) {
            (Source::Se2Search, Some(s)) => plan_se2(
                &s.checker,
                &Se2Params {
                    sideways: s.drive.controller.heading == HeadingMode::Planned,
                    taut: p.optimise,
                    ..se2_stage(attempt / 10)
                },
                s.params.required(),
                start,
                goal,
                c.bounds(),
            )?,
            (Source::AnyAngle, _) => self.any_angle_seed(c, start, goal, attempt as usize, seed)?,
            (Source::TautBand, Some(s)) => {
                let path = path.ok_or(PlanError::NoPath(0))?;
                band_seed(&self.inflated, s, start, goal, attempt, path)?
            }
            _ => {
                let mut rng = Rng::new(seed, if attempt == 0 { 0 } else { 100 + attempt });
                RrtConnect::new(p.rrt).plan(c, start, goal, &mut rng)?
            }
        };
        let plan_us = micros(t0);
        let ts = Instant::now();
        // A shortcut would drop the planned headings' vertices. The optimisation mode
        // shortcuts its RRT-Connect fallback whether or not the stage was asked for.
        let shortcut = p
            .shortcut
            .or(p.optimise.then_some(DEFAULT_SHORTCUT_ROUNDS))
            .filter(|_| raw.headings.is_none() && matches!(source, Source::RrtConnect))
            .map(|rounds| {
                let mut rng = Rng::new(seed, 2 + 1000 * attempt);
                shortcut(c, &raw.points, rounds, &mut rng)
            });
        let shortcut_us = if shortcut.is_some() { micros(ts) } else { 0.0 };
        let base = shortcut.as_deref().unwrap_or(&raw.points);
        let t1 = Instant::now();
        // The SE(2) path's vertices are where it turns in place, each proven: keep them all.
        let pruned = match source {
            Source::Se2Search | Source::TautBand => Pruned {
                points: base.to_vec(),
                indices: (0..base.len()).collect(),
                threshold: 0.0,
                collision_splits: 0,
            },
            Source::RrtConnect | Source::AnyAngle => prune(base, &p.prune, Some(c)),
        };
        let prune_us = micros(t1);
        let t2 = Instant::now();
        // A path planned with headings is followed as planned (its legs and turns are
        // proven); a spline would lose the headings.
        let smoothed = match &raw.headings {
            Some(h) => follow_polyline(c, &pruned.points, Some(h), &p.smooth, 0.01, None),
            None => {
                let first = repair(
                    c,
                    base,
                    &pruned.points,
                    &pruned.indices,
                    &p.smooth,
                    &p.repair,
                );
                // Proven polylines (the SE(2) search's, the any-angle seed's) are followed as
                // they are when no spline of them passes.
                if source != Source::RrtConnect && !first.collision_free {
                    follow_polyline(c, &pruned.points, None, &p.smooth, 0.01, Some(first))
                } else {
                    first
                }
            }
        };
        let smooth_us = micros(t2);
        let max_curvature = p
            .smooth
            .times()
            .iter()
            .map(|&t| smoothed.spline.curvature(t).abs())
            .fold(0.0, f64::max);
        let collision_free = collisions(&self.inflated, &smoothed.samples).is_empty();
        Ok(Plan {
            seed,
            start,
            goal,
            source,
            raw,
            shortcut,
            pruned,
            smoothed,
            max_curvature,
            collision_free,
            safety: None,
            timing: Timing {
                inflate: self.inflate_us,
                plan: plan_us,
                prune: prune_us,
                smooth: smooth_us,
                total: plan_us + shortcut_us + prune_us + smooth_us,
                shortcut: shortcut_us,
                verify: 0.0,
            },
        })
    }
}

/// An error's message without the "no path keeps the safety distance" lead when it is
/// one, so that a wrapped reason does not say it twice.
fn bare(e: &PlanError) -> String {
    match e {
        PlanError::Unsafe { reason } => reason.clone(),
        other => other.to_string(),
    }
}

/// The SE(2) fallback's searches in order: the default, then [`Se2Params::coarse`].
fn se2_stage(stage: u64) -> Se2Params {
    if stage == 0 {
        Se2Params::default()
    } else {
        Se2Params::coarse()
    }
}

/// Spacing of the optimisation mode's seed points, cells: RDP prunes them back to the
/// corners, while the repair's raw-waypoint fallback gets a dense polyline to hug.
const SEED_SPACING_CELLS: f64 = 5.0;

/// Seed vertices kept clear of a failing span on each side before it is re-planned.
const SPLICE_PAD: usize = 2;

/// Iterations of one local re-plan of a seed span (bounded: a span is short).
const SPLICE_ITERATIONS: usize = 20_000;

/// The seed with every run of failing legs (the footprint of the safety mode, which the
/// grid search cannot see: a rectangle leaving a wall at the wrong heading, a corner
/// taken too tight) re-planned by RRT-Connect under `c` between free vertices a little
/// before and after it. Local, so the seed's homotopy class and length are kept.
fn splice_failing<C: Checker + ?Sized>(
    c: &C,
    points: Vec<Point>,
    rrt: &RrtParams,
    rng: &mut Rng,
) -> Result<Vec<Point>, PlanError> {
    let bad = collisions(c, &points);
    if bad.is_empty() || bad[0] == 0 {
        // A start that fails its own check cannot be fixed here; the checks after say so.
        return Ok(points);
    }
    let last = points.len() - 1;
    // Spans [a, b] of vertices to replace, padded and merged.
    let mut spans: Vec<(usize, usize)> = Vec::new();
    for &k in &bad {
        let mut a = (k - 1).saturating_sub(SPLICE_PAD);
        while a > 0 && !c.point_free(&points[a]) {
            a -= 1;
        }
        let mut b = (k + SPLICE_PAD).min(last);
        while b < last && !c.point_free(&points[b]) {
            b += 1;
        }
        match spans.last_mut() {
            Some(s) if a <= s.1 => s.1 = s.1.max(b),
            _ => spans.push((a, b)),
        }
    }
    let local = RrtConnect::new(RrtParams {
        max_iterations: rrt.max_iterations.min(SPLICE_ITERATIONS),
        ..*rrt
    });
    let mut out = Vec::with_capacity(points.len());
    let mut next = 0;
    for (a, b) in spans {
        out.extend_from_slice(&points[next..a]);
        let part = local.plan(c, points[a], points[b], rng)?;
        out.extend_from_slice(&part.points[..part.points.len() - 1]);
        next = b;
    }
    out.extend_from_slice(&points[next..]);
    Ok(out)
}

/// Distances beyond the planning grid's search radius at which the taut-band seed is
/// tried, metres, tightest first: at a corner the band runs on an arc this much wider
/// than the disc the search plans for, which the tracker's heading window and pure
/// pursuit's corner cut (about L² / 2R) need. Round a 10 cm wall end the heading window
/// (±0.1 m of arc) turns the rectangle's side onto the end face and needs about 4 cm; the
/// steps are fine because each costs length on every corner (maze median 1.031 with 2.5 /
/// 5 / 10 cm, 1.017 with these).
const BAND_EXTRA: [f64; 6] = [0.025, 0.032, 0.04, 0.05, 0.065, 0.1];

/// The taut-band seed: `a`, Theta* on the planning grid, pulled taut at the search
/// radius plus `BAND_EXTRA[attempt]` from the true obstacles.
fn band_seed(
    grid: &Grid,
    safety: &Safety,
    start: Point,
    goal: Point,
    attempt: u64,
    a: &AnyAngle,
) -> Result<RawPath, PlanError> {
    let extra = *BAND_EXTRA
        .get(attempt as usize)
        .ok_or(PlanError::NoPath(0))?;
    check_free(grid, start, goal)?;
    let target = safety.params.search_radius(&safety.robot) + extra;
    let checker = &safety.checker;
    let (index, field) = (checker.index(), checker.field());
    let ramp = Some(crate::band::EndRamp {
        base: safety.params.search_radius(&safety.robot),
        rate: END_RAMP_RATE,
    });
    let free = crate::band::taut_band(index, field, &a.points, target, (0.0, 0.0), ramp);
    // The tracker starts along the first leg and arrives along the last: an end near a
    // wall leaves (and arrives) straight along the nearest direction its footprint takes,
    // far enough that the turn onto the band keeps the clearance too.
    let n = free.len();
    let dirs = [
        departure(grid, checker, start, free[1] - free[0]),
        departure(grid, checker, goal, free[n - 2] - free[n - 1]),
    ];
    let mut points = free;
    if dirs.iter().any(Option::is_some) {
        for length in DEPART {
            // Each departure straight and clear over its whole length.
            let fits = |end: Point, u: Option<Vector>| {
                u.is_none_or(|u| {
                    let q = end + u * length;
                    grid.segment_free(&end, &q) && checker.segment_ok(&end, &q)
                })
            };
            if !(fits(start, dirs[0]) && fits(goal, dirs[1])) {
                break;
            }
            let mut anchored = a.points.clone();
            if let Some(u) = dirs[0] {
                anchored.insert(1, start + u * length);
            }
            if let Some(u) = dirs[1] {
                anchored.insert(anchored.len() - 1, goal + u * length);
            }
            let fixed = (
                if dirs[0].is_some() { length } else { 0.0 },
                if dirs[1].is_some() { length } else { 0.0 },
            );
            points = crate::band::taut_band(index, field, &anchored, target, fixed, ramp);
            if ends_clear(checker, &points, length + DEPART_CHECK) {
                break;
            }
        }
    }
    Ok(RawPath {
        points,
        trees: [Tree::new(start), Tree::new(goal)],
        iterations: a.expansions,
        headings: None,
    })
}

/// Lengths of the straight departure from (and arrival at) an end whose band direction
/// the footprint cannot take, metres, shortest first: past the heading window at least,
/// and longer when the turn onto the band still swings a corner into the wall.
const DEPART: [f64; 3] = [0.3, 0.6, 1.0];

/// Growth rate of the band's clearance above the search radius away from an end beside
/// a wall, 1/m: the rectangle's half length (0.25 m) lets it turn away at 4 × the slack
/// per metre, and the heading window (0.1 m ahead) takes a third of that.
const END_RAMP_RATE: f64 = 2.5;

/// Arc length past a departure over which the band's footprint is checked, metres.
const DEPART_CHECK: f64 = 0.5;

/// Headings tried for a departure besides those along the nearest wall (every 2°).
const DEPART_HEADINGS: usize = 180;

/// `None` when the footprint moves `DEPART[0]` metres from `end` along `dir` keeping the
/// clearance; else the nearest direction within 90° (then along the nearest wall, then
/// any) for which it does, free on `grid` too (`None` when there is none: the checks after judge the band
/// as it is).
fn departure(grid: &Grid, checker: &FootprintChecker, end: Point, dir: Vector) -> Option<Vector> {
    let ok = |u: Vector| {
        let q = end + u * DEPART[0];
        grid.segment_free(&end, &q) && checker.segment_ok(&end, &q)
    };
    let u0 = dir.try_normalize(1e-12)?;
    if ok(u0) {
        return None;
    }
    let th0 = u0.y.atan2(u0.x);
    let step = std::f64::consts::TAU / DEPART_HEADINGS as f64;
    // Along the nearest wall: the directions that keep the distance to it.
    let along = checker
        .index()
        .nearest_point(&end, 1.0)
        .and_then(|(_, q)| (end - q).try_normalize(1e-12))
        .map(|v| {
            let mut t = [Vector::new(-v.y, v.x), Vector::new(v.y, -v.x)];
            t.sort_by(|a, b| b.dot(&u0).total_cmp(&a.dot(&u0)));
            t
        });
    // Nearest the band's direction first: a departure tilted away from the wall gains
    // the room to turn onto the band; along the wall only when no tilt fits.
    let ladder = |range: std::ops::RangeInclusive<usize>| {
        range
            .flat_map(move |k| [th0 + k as f64 * step, th0 - k as f64 * step])
            .map(|t| Vector::new(t.cos(), t.sin()))
    };
    ladder(1..=DEPART_HEADINGS / 4)
        .chain(along.into_iter().flatten())
        .chain(ladder(DEPART_HEADINGS / 4 + 1..=DEPART_HEADINGS / 2))
        .find(|&u| ok(u))
}

/// Whether the footprint keeps the clearance over the first and last `span` metres of
/// `points` (at the headings the tracker may hold).
fn ends_clear(checker: &FootprintChecker, points: &[Point], span: f64) -> bool {
    let within = |pts: &[Point]| {
        let mut s = 0.0;
        let mut k = 1;
        while k < pts.len() && s < span {
            s += (pts[k] - pts[k - 1]).norm();
            k += 1;
        }
        k
    };
    let head = within(points);
    let rev: Vec<Point> = points.iter().rev().copied().collect();
    let tail = within(&rev);
    checker.failing_samples(&points[..head]).is_empty()
        && checker.failing_samples(&rev[..tail]).is_empty()
}

/// Both ends in free cells of `grid` (the seed grid is stricter than the planning grid).
fn check_free(grid: &Grid, start: Point, goal: Point) -> Result<(), PlanError> {
    if grid.point_blocked(&start) {
        return Err(PlanError::StartBlocked(start));
    }
    if grid.point_blocked(&goal) {
        return Err(PlanError::GoalBlocked(goal));
    }
    Ok(())
}
