//! Physics validation: a rigid-body robot follows a path in rapier2d while contacts and
//! the footprint's clearance are measured every step. The tracker is the pure unit of
//! [`crate::track`]; this module is the harness: observe → command → step → record.
//!
//! ```
//! use smoothpath::{geom::Point, robot::Robot, sim::Simulation, track::Controller, world::World};
//!
//! let world = World::paper_office();
//! let path = [Point::new(1.0, 3.0), Point::new(2.2, 3.0)];
//! let report = Simulation::new(&world, Robot::default(), Controller::default()).follow(&path).unwrap();
//! assert!(report.reached_goal);
//! assert_eq!(report.contacts, 0);
//! assert!(report.min_clearance > 0.05);
//! ```

#[cfg(feature = "sim")]
mod follow;
mod metrics;
#[cfg(feature = "sim")]
mod scene;
pub mod telemetry;

#[cfg(feature = "sim")]
pub use follow::Simulation;
pub use metrics::{millimetres, Limits, SimReport, StepTelemetry, TrajectoryPoint, Violation};
#[cfg(feature = "sim")]
pub use scene::{BodyState, PhysicsScene, CONTACT_TOLERANCE};

pub use crate::collision::obstacle_rects;
pub use crate::robot::Robot;
pub use crate::track::{Controller, Harness, HeadingMode, Route, Steering};

use crate::params::ParamError;

/// Why a simulation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The path has no points.
    #[error("the path to follow is empty")]
    EmptyPath,
    /// A path point is NaN or infinite.
    #[error("path point {index} is not finite: ({x}, {y})")]
    NonFinite {
        /// Index of the point.
        index: usize,
        /// Its x, metres.
        x: f64,
        /// Its y, metres.
        y: f64,
    },
    /// A path point lies outside the map, where nothing is known (and no physics run
    /// would mean anything).
    #[error("path point {index} ({x}, {y}) is outside the map [{}, {}] × [{}, {}]", .lo[0], .hi[0], .lo[1], .hi[1])]
    OffMap {
        /// Index of the point.
        index: usize,
        /// Its x, metres.
        x: f64,
        /// Its y, metres.
        y: f64,
        /// Lower-left map corner, metres.
        lo: [f64; 2],
        /// Upper-right map corner, metres.
        hi: [f64; 2],
    },
    /// The planned headings do not match the points one for one, or one is not finite.
    #[error("planned heading {index} is missing, not finite or beyond ±10⁴ rad ({headings} headings for {points} points)")]
    BadHeading {
        /// Index of the first bad heading.
        index: usize,
        /// Points of the path.
        points: usize,
        /// Headings given.
        headings: usize,
    },
    /// A robot, tracker or harness parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
}
