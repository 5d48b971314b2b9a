//! Geometry and collision, below both planning and simulation: the obstacle rectangles
//! of a grid, the exact f64 footprint ↔ rectangle signed distance with its bucket index,
//! the distance field, and the footprint checker built on them.
//!
//! Planning (`safety`) and physics (`sim`) both use this layer; neither imports the
//! other.

mod checker;
mod rects;

pub use checker::{FootprintCheck, FootprintChecker, MIN_CHECK_STEP};
pub use rects::{
    obstacle_rects, rect_distance, ObstacleIndex, DEFAULT_BUCKET, EDGE_WALL, MAX_BUCKETS,
};

pub use crate::map::DistanceField;
