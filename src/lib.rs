//! # smoothpath
//!
//! Smooth, collision-free path planning for a holonomic mobile robot, reproducing
//! *"Smooth and collision-free path planning for holonomic mobile robot based
//! RRT-Connect"*, and validating the result in rigid-body physics.
//!
//! The pipeline, one module a stage, data flowing one way:
//!
//! 1. [`map`] / [`world`]: ROS map_server worlds (YAML + PGM/PNG), metres, y up;
//! 2. [`inflate`]: square (paper) or disc dilation of the obstacles;
//! 3. [`validity`]: exact supercover segment checks on the inflated grid;
//! 4. [`plan`]: RRT-Connect (Algorithm 1, Table 1);
//! 5. [`prune`]: Ramer–Douglas–Peucker with MATLAB `reducepoly` semantics;
//! 6. [`smooth`]: clamped uniform cubic B-spline (`bsplinepolytraj`) and mid-point repair;
//! 7. [`pipeline`]: all of the above for one query, with the plan report;
//! 8. [`sim`]: a rigid-body robot drives the path in rapier2d; contacts and the footprint's
//!    exact clearance ([`footprint`]) are measured every step;
//! 9. [`safety`]: beyond the paper, paths whose footprint keeps a safety distance
//!    (with the optional [`shortcut`] stage);
//! 10. [`experiment`]: seeded, parallel, shardable trials; Tables 2 and 3, physics and
//!     comparison tables.
//!
//! ```
//! use smoothpath::{geom::Point, pipeline::{PipelineParams, Prepared}, world::World};
//!
//! let world = World::paper_office();
//! let prepared = Prepared::new(&world, PipelineParams::default());
//! let plan = prepared.plan(Point::new(1.0, 3.0), Point::new(8.0, 8.0), 42).unwrap();
//! assert!(plan.report.smoothed.collision_free);
//! assert!(plan.report.smoothed.length <= plan.report.raw.length);
//! ```
#![warn(missing_docs)]

pub mod experiment;
pub mod figure;
pub mod footprint;
pub mod geom;
pub mod inflate;
pub mod map;
pub mod output;
pub mod pipeline;
pub mod plan;
pub mod prune;
pub mod rng;
pub mod safety;
pub mod shortcut;
pub mod sim;
pub mod smooth;
pub mod stats;
pub mod validity;
pub mod world;
