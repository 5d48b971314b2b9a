//! One query end to end: inflate → RRT-Connect → (shortcut) → prune → smooth → repair.
//!
//! Each stage takes the previous stage's typed value and returns its own
//! ([`RawPath`] → [`Pruned`] → [`Repaired`]), gathered in a [`Plan`]; the JSON report
//! ([`PlanReport`]) is built from the plan at the edge. The paper's mode and the safety
//! mode run the same code with a different [`Checker`](crate::validity::Checker) plugged in.
//!
//! Here: the parameters, the prepared world and the plan; `standard` runs the paper's
//! pipeline and the safety rounds (re-plans, the verdict, the SE(2) fallback);
//! `optimise` the `--optimise` mode's seeds (any-angle, taut band) and their geometry;
//! `timing` the stage times summed over attempts and the retry loop.

mod optimise;
mod report;
mod standard;
mod timing;

pub use report::{
    ControlReport, FailureReport, Outcome, ParamsReport, PathReport, PlanReport, SmoothedReport,
    Timing,
};
use timing::micros;
pub use timing::retry;

use std::time::Instant;

use crate::collision::FootprintChecker;
use crate::geom::Point;
use crate::inflate::{inflate, InflateParams, InflateReport, Shape};
use crate::map::Grid;
use crate::params::ParamError;
use crate::plan::{PlanError, RawPath, RrtParams};
use crate::prune::{PruneParams, Pruned};
use crate::robot::Robot;
use crate::safety::{SafetyParams, SafetyReport};
use crate::smooth::{RepairParams, Repaired, SmoothParams};
use crate::track::Route;

use crate::verify::DriveModel;
use crate::world::World;
use std::sync::Arc;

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
        p.inflate.width = robot.footprint.inflation_width();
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

/// One planning query inside the pipeline: the ends (metres, map frame) and the planner
/// seed, passed as one value through the rounds and passes that all need the three.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Query {
    pub start: Point,
    pub goal: Point,
    pub seed: u64,
}

/// A world a [`Prepared`] can be built on: shared (`Arc<World>`, `&Arc<World>`: no copy),
/// moved in (`World`) or copied once (`&World`, for a caller that keeps its own).
pub trait SharedWorld {
    /// The world as a shared handle.
    fn shared(self) -> Arc<World>;
}

impl SharedWorld for Arc<World> {
    fn shared(self) -> Arc<World> {
        self
    }
}

impl SharedWorld for &Arc<World> {
    fn shared(self) -> Arc<World> {
        Arc::clone(self)
    }
}

impl SharedWorld for World {
    fn shared(self) -> Arc<World> {
        Arc::new(self)
    }
}

impl SharedWorld for &World {
    fn shared(self) -> Arc<World> {
        Arc::new(self.clone())
    }
}

/// A world with its obstacles inflated once, ready for many queries. It shares its
/// world (`Arc`), so it is `'static + Send + Sync`: a long-lived service, a thread pool or
/// a Python object can hold it with no borrow to keep alive.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The world.
    pub world: Arc<World>,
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

impl Prepared {
    /// Inflates the world's obstacles once (the paper's pipeline).
    ///
    /// `world` is shared, not copied, when given as an `Arc<World>` (or moved in as a
    /// `World`); a `&World` is copied once (see [`SharedWorld`]).
    pub fn new(world: impl SharedWorld, params: PipelineParams) -> Result<Self, ParamError> {
        let world = world.shared();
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
            world_hash: crate::map::world_hash(&world.map),
            world,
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
        world: impl SharedWorld,
        params: PipelineParams,
        model: DriveModel,
        safety: SafetyParams,
    ) -> Result<Self, ParamError> {
        Self::with_safety(world, params, model.robot.clone(), safety)?.verify_with(model)
    }

    /// [`Prepared::for_drive`] with the default controller and harness
    /// ([`DriveModel::new`]`(robot)`): regulated pure pursuit, as `simulate` drives by
    /// default. The search inflation is derived from the robot and D_s, so a disc element
    /// chosen in `params` is rejected rather than silently replaced.
    pub fn with_safety(
        world: impl SharedWorld,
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
            let extra = (robot.footprint.circumscribed_radius()
                - robot.footprint.inscribed_radius())
                / prepared.world.resolution();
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
            checker: FootprintChecker::new(
                &prepared.world.obstacles,
                robot.clone(),
                safety.check(),
            ),
            drive: DriveModel::new(robot.clone()),
            robot,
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
                model.robot.footprint.extent().0,
                "the driving robot must be the one the safety checks use",
            ));
        }
        // The footprint checks hold every tangent heading within `heading_window` of a
        // point; a tracker previewing farther turns to headings no check looked at.
        if model.controller.heading_preview > s.params.heading_window {
            return Err(ParamError::new(
                "heading_preview",
                model.controller.heading_preview,
                "must be at most the safety checks' heading_window, which covers every heading the tracker previews",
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

    #[cfg(feature = "sim")]
    /// The physics simulation that drives this pipeline's plans: in the safety pipeline
    /// with the very robot, controller and harness the verdict predicted (configured once,
    /// so the run checked is the run driven); in the paper pipeline with the defaults.
    pub fn simulation(&self) -> crate::sim::Simulation {
        let model = self
            .safety
            .as_ref()
            .map_or(DriveModel::new(Robot::default()), |s| s.drive.clone());
        crate::sim::Simulation::new(&self.world, model.robot, model.controller)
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_prepared_world_is_owned_shared_and_sendable() {
        fn service_ready<T: Send + Sync + 'static>(_: &T) {}
        let world = Arc::new(World::paper_office());
        let p = Prepared::new(&world, PipelineParams::default()).unwrap();
        service_ready(&p);
        // Shared, not copied: the map lives once however many pipelines hold it.
        assert!(Arc::ptr_eq(&p.world, &world));
        let q = Prepared::new(Arc::clone(&world), PipelineParams::default()).unwrap();
        assert_eq!(Arc::strong_count(&world), 3);
        // Planned from another thread, with the world dropped here first.
        drop(world);
        let plan = std::thread::spawn(move || {
            q.plan(
                crate::geom::Point::new(1.0, 3.0),
                crate::geom::Point::new(8.0, 8.0),
                5,
            )
        })
        .join()
        .unwrap()
        .unwrap();
        assert!(plan.collision_free);
    }

    #[test]
    fn a_tracker_previewing_beyond_the_checked_window_is_refused() {
        let world = World::paper_office();
        let robot = Robot::default();
        let safety = SafetyParams::default();
        let make = |preview: f64| {
            let mut model = DriveModel::new(robot.clone());
            model.controller.heading_preview = preview;
            Prepared::for_drive(&world, PipelineParams::default(), model, safety).map(|_| ())
        };
        assert_eq!(make(safety.heading_window), Ok(()));
        let e = make(safety.heading_window + 0.01).unwrap_err();
        assert_eq!(e.name, "heading_preview");
        let wider = SafetyParams {
            heading_window: 0.2,
            ..safety
        };
        let mut model = DriveModel::new(robot);
        model.controller.heading_preview = 0.15;
        assert!(Prepared::for_drive(&world, PipelineParams::default(), model, wider).is_ok());
    }
}
