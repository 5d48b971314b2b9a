//! Exact Euclidean distance field of a grid's obstacles, for fast conservative queries.

use super::grid::Grid;
use crate::geom::Point;

/// Distance (metres, centre to centre) from every cell to the nearest blocked cell, from
/// an exact Euclidean distance transform (Felzenszwalb–Huttenlocher).
#[derive(Clone, Debug)]
pub struct DistanceField {
    frame: Grid,
    dist: Vec<f32>,
}

impl DistanceField {
    /// The field of `grid`'s blocked cells (the outside counts as blocked).
    pub fn new(grid: &Grid) -> Self {
        let res = grid.resolution();
        let dist = super::morph::squared_distance_cells(grid)
            .into_iter()
            .map(|d2| (d2.sqrt() * res) as f32)
            .collect();
        DistanceField {
            frame: Grid::empty(grid.width(), grid.height(), res, grid.origin()),
            dist,
        }
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.frame.resolution()
    }

    /// A lower bound on the distance from `p` to any blocked cell, metres: the cell-centre
    /// distance less one cell diagonal (half for `p`'s offset in its cell, half for the
    /// obstacle cell's extent). Never larger than the true distance.
    pub fn lower_bound(&self, p: &Point) -> f64 {
        let (i, j) = self.frame.cell_of(p);
        if i < 0 || j < 0 || i >= self.frame.width() as i64 || j >= self.frame.height() as i64 {
            return 0.0;
        }
        let d = self.dist[j as usize * self.frame.width() + i as usize] as f64;
        (d - self.frame.resolution() * std::f64::consts::SQRT_2 - 1e-6).max(0.0)
    }
}
