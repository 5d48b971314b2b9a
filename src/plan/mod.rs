//! Path planners: they see only a [`Validity`] checker,
//! a start, a goal and an explicit random generator.

pub mod anyangle;
pub mod nearest;
mod rrt_connect;
mod se2;

pub use rrt_connect::{RrtConnect, RrtParams};
pub use se2::{plan_se2, Se2Params};

use serde::{Deserialize, Serialize};

use crate::geom::Point;
use crate::params::ParamError;
use crate::rng::Rng;
use crate::validity::Validity;

/// Result of growing a tree one step (Kuffner & LaValle 2000).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Growth {
    /// The motion was blocked; the tree did not grow.
    Trapped,
    /// The tree grew by one step towards the target.
    Advanced,
    /// The tree reached the target.
    Reached,
}

/// A search tree: nodes and the index of each node's parent (the root is its own parent).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tree {
    /// Node positions, metres; node 0 is the root.
    pub nodes: Vec<Point>,
    /// Parent index of each node.
    pub parents: Vec<u32>,
}

impl Tree {
    /// A tree holding only its root.
    pub fn new(root: Point) -> Self {
        Tree {
            nodes: vec![root],
            parents: vec![0],
        }
    }

    /// Adds a node under `parent` and returns its index.
    pub fn add(&mut self, p: Point, parent: usize) -> usize {
        self.nodes.push(p);
        self.parents.push(parent as u32);
        self.nodes.len() - 1
    }

    /// Index of the node nearest to `q` (the lowest among ties) and its squared
    /// distance, by a linear scan; the planner keeps a [`nearest::Index`] beside its trees.
    pub fn nearest(&self, q: &Point) -> (usize, f64) {
        nearest::linear(&self.nodes, q)
    }

    /// Points from node `k` up to the root.
    pub fn branch(&self, mut k: usize) -> Vec<Point> {
        let mut out = vec![self.nodes[k]];
        while k != 0 {
            k = self.parents[k] as usize;
            out.push(self.nodes[k]);
        }
        out
    }
}

/// What a planner returns: the raw path and how it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct RawPath {
    /// The path from start to goal, metres.
    pub points: Vec<Point>,
    /// The trees rooted at the start and at the goal.
    pub trees: [Tree; 2],
    /// Iterations used (each samples one random configuration).
    pub iterations: usize,
    /// The planned heading of the leg leaving each point, radians, when the planner chose
    /// headings (the SE(2) search: for a base that may translate sideways, or its legs'
    /// directions for one that drives along its heading); `None` when the heading is left
    /// to the tracker.
    pub headings: Option<Vec<f64>>,
}

impl RawPath {
    /// Nodes in both trees.
    pub fn tree_nodes(&self) -> usize {
        self.trees[0].nodes.len() + self.trees[1].nodes.len()
    }
}

/// Why planning failed. Serializable, so a trial record keeps the typed cause.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[serde(tag = "kind", content = "detail", rename_all = "snake_case")]
pub enum PlanError {
    /// The start lies outside the map.
    #[error("start {} is outside the map", crate::human::point(.0.x, .0.y))]
    StartOutside(Point),
    /// The goal lies outside the map.
    #[error("goal {} is outside the map", crate::human::point(.0.x, .0.y))]
    GoalOutside(Point),
    /// The start lies in an (inflated) obstacle.
    #[error("start {} is inside an inflated obstacle", crate::human::point(.0.x, .0.y))]
    StartBlocked(Point),
    /// The goal lies in an (inflated) obstacle.
    #[error("goal {} is inside an inflated obstacle", crate::human::point(.0.x, .0.y))]
    GoalBlocked(Point),
    /// No path was found within the iteration budget.
    #[error("no path found within {0} iterations (raise --max-iterations)")]
    NoPath(usize),
    /// No path was found within the time budget (`RrtParams::time_limit`).
    #[error("no path found within the time limit of {seconds} s ({iterations} iterations; raise --time-limit)")]
    TimeLimit {
        /// The budget, seconds.
        seconds: f64,
        /// Iterations run before it ran out.
        iterations: usize,
    },
    /// A tree reached the node cap (`RrtParams::max_nodes`, `--max-nodes`) before the
    /// trees joined.
    #[error(
        "no path found before a tree reached {0} nodes (raise --max-nodes, or use a larger --step)"
    )]
    NodeBudget(usize),
    /// The optimiser's any-angle seed found no path: Theta* searched the whole seed grid
    /// `grid` (the planning grid, its obstacles grown by that grid's margin) and the start
    /// and goal are not connected there. Not a budget: raising one changes nothing.
    #[error("no seed path: Theta* found the start and goal unconnected on seed grid {grid} (the planning grid with a margin)")]
    NoSeedPath {
        /// Index of the seed grid (`Prepared::seed_grids`).
        grid: usize,
    },
    /// The SE(2) search (the safety fallback) ran out of expansions.
    #[error("no path found: the SE(2) search (the safety fallback) gave up after {0} expansions (raise --se2-max-expansions)")]
    Se2Budget(usize),
    /// The SE(2) search explored every pose it could reach without finding the goal: no
    /// motion *on its lattice* keeps the clearance (not a proof that no motion does: a
    /// way narrower than its steps or between its headings may exist).
    #[error("no path found on the SE(2) search's lattice: it exhausted all {0} poses it reaches keeping the safety distance (a motion between its steps or headings may still exist)")]
    Se2Exhausted(usize),
    /// The start is free for the planner, but at none of the searched headings does the
    /// footprint placed there keep the required clearance (the safety pipeline).
    #[error("start {} is blocked for the footprint: {} the required {} mm (the best keeps {} mm)", crate::human::point(.point.x, .point.y), searched_headings(*.headings), crate::human::mm(*.required), crate::human::mm(*.best))]
    StartNoPose {
        /// The start, metres (map frame).
        point: Point,
        /// The clearance every pose must keep, metres.
        required: f64,
        /// The largest clearance of a searched heading, metres.
        best: f64,
        /// Headings searched; 0 when every heading was (the lattice's and the windows
        /// between them, [`Se2Params::end_windows`](crate::plan::Se2Params::end_windows)).
        headings: u16,
    },
    /// The goal is free for the planner, but no searched heading of the footprint keeps
    /// the required clearance there.
    #[error("goal {} is blocked for the footprint: {} the required {} mm (the best keeps {} mm)", crate::human::point(.point.x, .point.y), searched_headings(*.headings), crate::human::mm(*.required), crate::human::mm(*.best))]
    GoalNoPose {
        /// The goal, metres (map frame).
        point: Point,
        /// The clearance every pose must keep, metres.
        required: f64,
        /// The largest clearance of a searched heading, metres.
        best: f64,
        /// Headings searched; 0 when every heading was (the lattice's and the windows
        /// between them, [`Se2Params::end_windows`](crate::plan::Se2Params::end_windows)).
        headings: u16,
    },
    /// A parameter is out of range.
    #[error("invalid parameter {name}: {value} ({reason})")]
    Param {
        /// Parameter name.
        name: String,
        /// Value given.
        value: String,
        /// What it must be.
        reason: String,
    },
    /// The safety requirement could not be met: the start or goal pose cannot keep it,
    /// or no path found within the re-plans keeps it everywhere.
    #[error("no path keeps the safety distance: {reason}")]
    Unsafe {
        /// Which requirement failed, and by how much (both causes, in words).
        reason: String,
        /// Why the disc-based rounds failed, when the SE(2) fallback was tried after
        /// them: the primary cause, as its own error.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[source]
        primary: Option<Box<PlanError>>,
        /// Why the SE(2) fallback failed, when it failed with an error of its own (its
        /// path falling short of the requirement is said in `reason`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        fallback: Option<Box<PlanError>>,
    },
}

/// How a planning call ended, in the words of OMPL's planner termination: the JSON's
/// `termination`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// A path was found.
    Solved,
    /// The iteration budget (`--max-iterations`) ran out.
    Iterations,
    /// The time budget (`--time-limit`) ran out.
    Time,
    /// A tree reached the node cap (`--max-nodes`).
    Nodes,
    /// The SE(2) fallback ran out of expansions.
    Expansions,
    /// The query was rejected or proven unsolvable before or without a budget running out.
    Failed,
}

impl PlanError {
    /// Which budget, if any, ended the search.
    pub fn termination(&self) -> Termination {
        match self {
            PlanError::NoPath(_) => Termination::Iterations,
            PlanError::TimeLimit { .. } => Termination::Time,
            PlanError::NodeBudget(_) => Termination::Nodes,
            PlanError::Se2Budget(_) => Termination::Expansions,
            _ => Termination::Failed,
        }
    }
}

/// How an end-pose refusal names the headings it searched: a fixed heading is one.
fn searched_headings(n: u16) -> String {
    if n == 1 {
        "at the fixed heading it does not keep".into()
    } else if n == 0 {
        "at no heading (the windows between the lattice's searched to 0.0001 rad) does it keep"
            .into()
    } else {
        format!("at none of the {n} headings searched does it keep")
    }
}

impl From<ParamError> for PlanError {
    fn from(e: ParamError) -> Self {
        PlanError::Param {
            name: e.name.to_string(),
            value: e.value,
            reason: e.reason.to_string(),
        }
    }
}

/// A single-query planner.
pub trait Planner {
    /// Plans from `start` to `goal`, drawing every random choice from `rng`.
    fn plan<V: Validity + ?Sized>(
        &self,
        validity: &V,
        start: Point,
        goal: Point,
        rng: &mut Rng,
    ) -> Result<RawPath, PlanError>;
}

/// Rejects a start or goal outside the bounds or in an obstacle.
pub(crate) fn check_endpoints<V: Validity + ?Sized>(
    v: &V,
    start: Point,
    goal: Point,
) -> Result<(), PlanError> {
    let (lo, hi) = v.bounds();
    let inside = |p: &Point| p.x >= lo.x && p.y >= lo.y && p.x < hi.x && p.y < hi.y;
    if !inside(&start) {
        return Err(PlanError::StartOutside(start));
    }
    if !inside(&goal) {
        return Err(PlanError::GoalOutside(goal));
    }
    if !v.point_free(&start) {
        return Err(PlanError::StartBlocked(start));
    }
    if !v.point_free(&goal) {
        return Err(PlanError::GoalBlocked(goal));
    }
    Ok(())
}

#[cfg(test)]
mod failure_tests {
    use super::*;

    #[test]
    fn an_unsafe_record_without_causes_still_reads() {
        // Journals written before the causes were kept (only `reason`).
        let old: PlanError =
            serde_json::from_str(r#"{"kind":"unsafe","detail":{"reason":"r"}}"#).unwrap();
        let want = PlanError::Unsafe {
            reason: "r".into(),
            primary: None,
            fallback: None,
        };
        assert_eq!(old, want);
        assert!(std::error::Error::source(&old).is_none());
        // And no cause is written when there is none: the record is as it was.
        assert_eq!(
            serde_json::to_string(&want).unwrap(),
            r#"{"kind":"unsafe","detail":{"reason":"r"}}"#
        );
    }
}
