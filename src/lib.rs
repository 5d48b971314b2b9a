//! # smoothpath
//!
//! Smooth, collision-free path planning for a holonomic mobile robot, reproducing
//! *"Smooth and collision-free path planning for holonomic mobile robot based
//! RRT-Connect"*, and validating the result in rigid-body physics.
//!
//! The pipeline, one module a stage, data flowing one way:
//!
//! 1. [`map`] / [`world`]: ROS map_server worlds (YAML + PGM/PNG), metres, y up; the only
//!    place where cells meet metres (morphology included);
//! 2. [`inflate`]: square (paper) or disc dilation of the obstacles;
//! 3. [`validity`]: exact supercover segment checks; the [`validity::Checker`] the
//!    pipeline is generic over;
//! 4. [`plan`]: RRT-Connect (Algorithm 1, Table 1) → [`plan::RawPath`];
//! 5. [`prune`]: Ramer–Douglas–Peucker with MATLAB `reducepoly` semantics → [`prune::Pruned`];
//! 6. [`smooth`]: clamped uniform cubic B-spline (`bsplinepolytraj`) and mid-point repair
//!    → [`smooth::Repaired`];
//! 7. [`pipeline`]: all of the above for one query → [`pipeline::Plan`], and its JSON report;
//! 8. [`safety`]: beyond the paper, paths whose footprint keeps a safety distance
//!    (with the optional [`shortcut`] stage), on the footprint checks of [`collision`];
//! 9. [`track`]: the path tracker as a pure unit, and a kinematic model to run it on;
//! 10. [`sim`]: the rapier2d harness: the tracker drives a rigid body; contacts and the
//!     footprint's exact clearance are measured every step;
//! 11. [`experiment`]: seeded, parallel, shardable trials; Tables 2 and 3, physics and
//!     comparison tables; [`figure`] and [`bench`](mod@bench) on top.
//!
//! Plan a path whose footprint keeps 5 cm from every obstacle when the default
//! controller (regulated pure pursuit) drives it, drive it in physics, and assert what a
//! test suite asserts — the controller is configured once, in the [`verify::DriveModel`],
//! and the simulation drives with that same one:
//!
//! ```
//! use smoothpath::prelude::*;
//!
//! let world = World::paper_office();
//! let robot = Robot::default(); // 0.5 m × 0.3 m
//! let safety = SafetyParams { clearance: 0.05, ..SafetyParams::default() };
//! let prepared =
//!     Prepared::for_drive(&world, PipelineParams::default(), DriveModel::new(robot), safety)
//!         .unwrap();
//! let plan = prepared.plan(Point::new(1.0, 3.0), Point::new(8.0, 8.0), 5).unwrap();
//! let verdict = plan.safety.as_ref().unwrap();
//! assert!(verdict.met); // proven for the driving controller, or `plan` returns an error
//!
//! let run = prepared.simulation().follow(&plan).unwrap(); // the plan, with its headings
//! assert!(run.reached_goal);
//! assert_eq!(run.contacts, 0);
//! assert!(run.min_clearance >= 0.05);
//! run.check(&Limits { min_clearance: Some(0.05), max_contacts: Some(0) }).unwrap();
//! ```
//!
//! The paper's pipeline alone:
//!
//! ```
//! use smoothpath::prelude::*;
//!
//! let world = World::paper_office();
//! let prepared = Prepared::new(&world, PipelineParams::default()).unwrap();
//! let plan = prepared.plan(Point::new(1.0, 3.0), Point::new(8.0, 8.0), 42).unwrap();
//! assert!(plan.collision_free);
//! assert!(path_length(plan.smoothed_points()) <= path_length(&plan.raw.points));
//! ```
#![warn(missing_docs)]

pub mod band;
#[cfg(feature = "batch")]
pub mod bench;
pub mod collision;
pub mod ends;
#[cfg(feature = "batch")]
pub mod experiment;
#[cfg(feature = "figures")]
pub mod figure;
pub mod footprint;
pub mod geom;
pub mod human;
pub mod inflate;
pub mod input;
pub mod map;
pub mod nav2;
pub mod output;
pub mod params;
pub mod pathfile;
pub mod pipeline;
pub mod plan;
pub mod prune;
pub mod rng;
pub mod robot;
#[cfg(feature = "ros")]
pub mod ros;
pub mod safety;
#[cfg(feature = "batch")]
pub mod scenario;
pub mod shortcut;
pub mod sim;
pub mod smooth;
pub mod stats;
pub mod track;
pub mod validity;
pub mod verify;
pub mod world;

/// The types most programs need.
pub mod prelude {
    pub use crate::footprint::Footprint;
    pub use crate::geom::{path_length, Point};
    pub use crate::params::ParamError;
    pub use crate::pipeline::{PipelineParams, Plan, PlanReport, Prepared};
    pub use crate::plan::PlanError;
    pub use crate::robot::Robot;
    pub use crate::safety::SafetyParams;
    pub use crate::safety::SafetyReport;
    #[cfg(feature = "sim")]
    pub use crate::sim::Simulation;
    pub use crate::sim::{Limits, SimError, SimReport, Violation};
    pub use crate::track::{Controller, Harness, HeadingMode, Route, Steering, Tracker};
    pub use crate::verify::DriveModel;
    pub use crate::world::World;
}
