//! Occupancy maps and the planning grid: the only place where cells meet metres.
//!
//! Frame (ROS map_server / Nav2): metres, origin at the lower-left corner of the
//! lower-left pixel, x right, y up. Image row 0 is the top of the map, so images are
//! flipped on load and cell row 0 is the bottom row.

mod components;
mod distance;
mod generate;
mod grid;
mod hash;
mod io;
mod morph;
mod movingai;

pub use components::Components;
pub use distance::DistanceField;
pub use generate::{
    builtin, clutter, generated, large_office, maze, office_grid, paper_office, BUILTIN,
};
pub use grid::{Cell, Grid, OccupancyMap, Rect};
pub use hash::{fnv1a, world_hash};
pub use io::{
    cell_of, grid_pgm, load_world, load_world_with, occupancy, parse_world, write_world,
    LoadOptions, MapError, MapMeta, Unknown, MAX_CELLS, MAX_ORIGIN, MOVINGAI_RESOLUTION,
    RESOLUTION_RANGE,
};
pub use io::{origin_ok, resolution_ok};
pub use morph::{dilate_disc, dilate_square, squared_distance_cells};
pub use movingai::{
    load_movingai, load_movingai_with, load_scen, load_scen_with, parse_movingai,
    parse_movingai_with, parse_scen, ScenProblem,
};
