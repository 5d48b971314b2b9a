//! Smoothing (Section 2C) and post-smoothing collision repair (Section 2D, Eq. 4).

mod bspline;
mod repair;

pub use bspline::{pad_control_points, BSpline, SmoothParams};
pub use repair::{follow_polyline, repair, Fallback, MidpointRule, RepairParams, Repaired};
