//! Beyond the paper: paths that keep a safety distance for the real footprint.
//!
//! A pose (x, y, θ) is valid when the oriented robot rectangle keeps at least the required
//! distance from the true (uninflated) obstacles. The check is exact (f64 geometry against
//! the obstacle rectangles) behind a conservative distance-field shortcut: a pose whose
//! centre is farther than the circumscribed radius plus the requirement from every
//! obstacle is valid at any heading without the exact query.
//!
//! The footprint checker itself lives in [`crate::collision`]; this module holds the
//! safety parameters, the validity the safety search plans with, and its report.
//!
//! The safety pipeline (see [`crate::pipeline::Prepared::with_safety`]) searches on a disc
//! inflation of the inscribed radius + D_s + tracking tolerance, checks the footprint along
//! every tree edge at the edge's heading, and after smoothing checks every sample's
//! footprint at the headings the tracker will hold there (the incoming and outgoing sample
//! legs, and the headings in between where they differ).

use serde::{Deserialize, Serialize};

use crate::collision::{FootprintCheck, FootprintChecker};
use crate::geom::Point;
use crate::map::Grid;
use crate::params::{distance, ParamError};
use crate::robot::Robot;
use crate::track::{HeadingMode, Steering};
use crate::validity::{collisions, Checker, Validity};
use crate::verify::Verdict;

/// Safety parameters.
#[derive(Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SafetyParams {
    /// Safety distance D_s the footprint must keep from obstacles, metres (`--safety`;
    /// 0 = may not touch; suggested 0.05).
    pub clearance: f64,
    /// Tracking tolerance of the controller, metres: planned paths keep D_s plus this, so
    /// the driven footprint keeps at least D_s minus this. Default 0.02 (the default
    /// controller's contact-free tracking error stays near 1 cm on the built-in worlds).
    pub tracking_tolerance: f64,
    /// Spacing of footprint checks along edges and between samples, metres. Default 0.02.
    pub check_step: f64,
    /// Heading step when the heading changes between two legs, radians. Default 0.05.
    pub heading_step: f64,
    /// Whole-path re-plans (new seed streams) when repair cannot meet the requirement.
    /// Default 3.
    pub replans: usize,
    /// Arc length behind and ahead whose tangent headings the tracker may hold at a point,
    /// metres (its heading preview plus lag). Default 0.1, the controller's preview cap.
    pub heading_window: f64,
    /// Expansions the SE(2) fallback's fine search may spend (its coarse search twice
    /// as many), at most [`MAX_SE2_EXPANSIONS`]. Default `None`: 500 000 and 10⁶.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub se2_max_expansions: Option<usize>,
    /// Whether the SE(2) fallback searches an end that keeps the requirement at none of
    /// the lattice's headings for the heading windows between them
    /// ([`Se2Params::end_windows`](crate::plan::Se2Params::end_windows)), so an end is
    /// refused only when no heading keeps the requirement. Default true (`--no-end-windows`
    /// is the search before it; a record without the key was made without it).
    #[serde(default, skip_serializing_if = "is_false")]
    pub end_windows: bool,
}

/// Records leave out an `end_windows` that is off, as they were written before it.
fn is_false(b: &bool) -> bool {
    !b
}

/// The largest `se2_max_expansions`: its coarse search then keeps up to about 10⁸ poses
/// (a few GB), the most a run should hold.
pub const MAX_SE2_EXPANSIONS: usize = 5_000_000;

/// Written as it was before `se2_max_expansions` and `end_windows` (which appear only
/// when set): an experiment's identity hashes this text (`experiment::params_hash`), so
/// journals and results written before them keep their identity.
impl std::fmt::Debug for SafetyParams {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("SafetyParams");
        d.field("clearance", &self.clearance)
            .field("tracking_tolerance", &self.tracking_tolerance)
            .field("check_step", &self.check_step)
            .field("heading_step", &self.heading_step)
            .field("replans", &self.replans)
            .field("heading_window", &self.heading_window);
        if let Some(n) = &self.se2_max_expansions {
            d.field("se2_max_expansions", n);
        }
        if self.end_windows {
            d.field("end_windows", &true);
        }
        d.finish()
    }
}

/// Random streams each safety round owns (its plan and re-plans draw streams
/// `10 · round + attempt`), so [`SafetyParams::replans`] is at most 9 and rounds never
/// share a stream.
pub const ATTEMPTS_PER_ROUND: usize = 10;

impl Default for SafetyParams {
    fn default() -> Self {
        SafetyParams {
            clearance: 0.05,
            tracking_tolerance: 0.02,
            check_step: 0.02,
            heading_step: 0.05,
            replans: 3,
            heading_window: 0.1,
            se2_max_expansions: None,
            end_windows: true,
        }
    }
}

impl SafetyParams {
    /// Clearance every planned pose must keep: D_s + tracking tolerance.
    pub fn required(&self) -> f64 {
        self.clearance + self.tracking_tolerance
    }

    /// Disc inflation radius for the search: inscribed radius + D_s + tracking tolerance.
    pub fn search_radius(&self, robot: &Robot) -> f64 {
        robot.footprint.inscribed_radius() + self.required()
    }

    /// Rejects negative distances and non-positive check resolutions.
    pub fn validate(&self) -> Result<(), ParamError> {
        distance("safety", self.clearance)?;
        distance("tracking_tolerance", self.tracking_tolerance)?;
        self.check().validate()?;
        if let Some(n) = self.se2_max_expansions {
            if !(1..=MAX_SE2_EXPANSIONS).contains(&n) {
                return Err(ParamError::new(
                    "se2_max_expansions",
                    n,
                    "must be between 1 and 5000000",
                ));
            }
        }
        if self.replans >= ATTEMPTS_PER_ROUND {
            return Err(ParamError::new(
                "replans",
                self.replans,
                "must be at most 9 (each round draws its own ten random streams)",
            ));
        }
        Ok(())
    }

    /// The footprint check these parameters ask for: D_s + tolerance everywhere.
    pub fn check(&self) -> FootprintCheck {
        FootprintCheck {
            required: self.required(),
            check_step: self.check_step,
            heading_step: self.heading_step,
            heading_window: self.heading_window,
        }
    }
}

/// The validity the safety pipeline plans with: free on the disc-inflated grid, and the
/// footprint keeps its clearance along every motion at the motion's heading.
pub struct SafeValidity<'a> {
    /// Disc-inflated planning grid.
    pub grid: &'a Grid,
    /// Footprint checker.
    pub footprint: &'a FootprintChecker,
}

impl Validity for SafeValidity<'_> {
    fn point_free(&self, p: &Point) -> bool {
        !self.grid.point_blocked(p)
    }
    fn segment_free(&self, a: &Point, b: &Point) -> bool {
        self.grid.segment_free(a, b) && self.footprint.segment_ok(a, b)
    }
    fn bounds(&self) -> (Point, Point) {
        (self.grid.origin(), self.grid.max_corner())
    }
}

impl Checker for SafeValidity<'_> {
    /// Samples failing the grid check or the footprint check (sorted, unique).
    fn failing_samples(&self, samples: &[Point]) -> Vec<usize> {
        let mut bad = collisions(self.grid, samples);
        bad.extend(self.footprint.failing_samples(samples));
        bad.sort_unstable();
        bad.dedup();
        bad
    }
}

/// The validity the safety pipeline plans a fixed-heading path with: the configuration
/// space of the footprint at one heading. A point is free when the footprint placed there
/// at `heading` keeps the checker's requirement (exactly; the distance field only skips
/// poses far from everything), a straight translation when the Lipschitz bisection of
/// [`FootprintChecker::motion_ok`] proves it keeps the requirement all along. No disc
/// stands in for the footprint: every query where the footprint can translate at that
/// heading is open to the planner.
pub struct FixedHeadingValidity<'a> {
    /// Footprint checker (its requirement is the one kept).
    pub footprint: &'a FootprintChecker,
    /// The heading held, radians.
    pub heading: f64,
    /// Sampling bounds (the planning grid's), metres.
    pub bounds: (Point, Point),
}

impl FixedHeadingValidity<'_> {
    /// The pose at `p` and a lower bound of its clearance (exact near the requirement).
    fn pose(&self, p: &Point) -> ([f64; 3], f64) {
        let q = [p.x, p.y, self.heading];
        let r = self.footprint.required();
        (q, self.footprint.pose_bound(&q, r + 0.05).0)
    }
}

impl Validity for FixedHeadingValidity<'_> {
    fn point_free(&self, p: &Point) -> bool {
        self.footprint.pose_ok(p, self.heading)
    }
    fn segment_free(&self, a: &Point, b: &Point) -> bool {
        let ((qa, ca), (qb, cb)) = (self.pose(a), self.pose(b));
        self.footprint
            .motion_ok(&qa, &qb, ca, cb, self.footprint.required())
    }
    fn bounds(&self) -> (Point, Point) {
        self.bounds
    }
}

impl Checker for FixedHeadingValidity<'_> {}

/// What the safety stage achieved.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SafetyReport {
    /// D_s, metres.
    pub clearance: f64,
    /// Tracking tolerance, metres.
    pub tracking_tolerance: f64,
    /// D_s + tracking tolerance: what every planned pose had to keep, metres.
    pub required_clearance: f64,
    /// Smallest footprint clearance over the final smoothed path, metres.
    pub min_planned_clearance: f64,
    /// Whether the final path keeps the required clearance everywhere.
    pub met: bool,
    /// Whole-path re-plans used.
    pub replans: usize,
    /// Disc inflation radius of the search, metres.
    pub search_radius: f64,
    /// The driving controller's predicted run (when plans are verified for it).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub prediction: Option<PredictionReport>,
}

/// The verdict for the controller that drives, as the plan JSON's `safety` records it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PredictionReport {
    /// Steering law of the predicted controller.
    pub controller: Steering,
    /// Its heading mode.
    pub heading: HeadingMode,
    /// Margin beyond D_s the prediction must prove, metres.
    pub margin: f64,
    /// D_s + margin, metres.
    #[serde(rename = "predicted_required")]
    pub required_clearance: f64,
    /// What the prediction showed.
    #[serde(flatten)]
    pub verdict: Verdict,
    /// Verification round that produced the accepted plan (0 = first).
    #[serde(rename = "verify_round")]
    pub round: usize,
}

/// Why a safety report's verdict does not hold, in words and numbers.
pub fn unmet_reason(s: &SafetyReport) -> String {
    match &s.prediction {
        Some(p) if !p.verdict.predicted_reached_goal => {
            format!("the predicted {} run does not reach the goal", p.controller)
        }
        Some(p) => format!(
            "the predicted {} run keeps {} mm < D_s + margin = {} mm",
            p.controller,
            crate::human::mm(p.verdict.proven_clearance),
            crate::human::mm(p.required_clearance)
        ),
        None => format!(
            "the planned path keeps {} mm < D_s + tolerance = {} mm after {} re-plans",
            crate::human::mm(s.min_planned_clearance),
            crate::human::mm(s.required_clearance),
            s.replans
        ),
    }
}
