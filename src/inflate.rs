//! Obstacle inflation (Section 2A, Eq. 1–3): morphological dilation of the obstacles.
//!
//! Both elements cost O(cells) whatever their size: the square is two separable 1-D
//! passes driven by the distance to the nearest obstacle along the row or column, and
//! the disc thresholds an exact Euclidean distance transform (Felzenszwalb–Huttenlocher).
//! Outside the map counts as obstacle, so the map edge inflates too.

use serde::{Deserialize, Serialize};

use crate::map::{dilate_disc, dilate_square, Grid};
use crate::params::{positive, ParamError};

/// Structuring element shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// Square of side `width` (the paper's choice).
    Square,
    /// Disc of radius `radius`.
    Disc,
}

crate::params::named_enum!(Shape { "square" => Shape::Square, "disc" => Shape::Disc });

/// Inflation parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InflateParams {
    /// Element shape. Default: square (paper).
    pub shape: Shape,
    /// Square side, metres; rounded up to an odd number of cells. Default 0.3 m = the
    /// robot width = 15 px at 50 px/m (Eq. 3).
    pub width: f64,
    /// Disc radius, metres. Default 0.15 m (half the robot width).
    pub radius: f64,
}

impl Default for InflateParams {
    fn default() -> Self {
        InflateParams {
            shape: Shape::Square,
            width: 0.3,
            radius: 0.15,
        }
    }
}

impl InflateParams {
    /// Rejects non-positive sizes and elements wider than the largest supported map.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("robot_width", self.width)?;
        positive("inflation_radius", self.radius)?;
        if self.width > 1e4 || self.radius > 1e4 {
            return Err(ParamError::new(
                "robot_width",
                self.width.max(self.radius),
                "must be at most 10 km",
            ));
        }
        Ok(())
    }
}

/// What the inflation did, in the units the output contract records.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InflateReport {
    /// Element shape.
    pub shape: Shape,
    /// Element width in cells (odd).
    pub width_cells: usize,
    /// Reach past an obstacle in cells: (width_cells − 1) / 2 for the square.
    pub reach_cells: f64,
    /// Reach past an obstacle in metres.
    pub reach: f64,
    /// Requested square width or disc diameter, metres.
    pub width: f64,
    /// Disc radius in metres (disc only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// Square element width in cells: `width / resolution` rounded up to the next odd number.
pub fn width_cells(width: f64, resolution: f64) -> usize {
    let w = (width / resolution - 1e-9).ceil().max(1.0) as usize;
    if w.is_multiple_of(2) {
        w + 1
    } else {
        w
    }
}

/// Dilates the obstacles of `grid` with the element of `params`.
pub fn inflate(grid: &Grid, params: &InflateParams) -> (Grid, InflateReport) {
    let res = grid.resolution();
    match params.shape {
        Shape::Square => {
            let w = width_cells(params.width, res);
            let r = (w - 1) / 2;
            let out = dilate_square(grid, r);
            let report = InflateReport {
                shape: Shape::Square,
                width_cells: w,
                reach_cells: r as f64,
                reach: r as f64 * res,
                width: params.width,
                radius: None,
            };
            (out, report)
        }
        Shape::Disc => {
            let rc = params.radius / res;
            let out = dilate_disc(grid, rc);
            let report = InflateReport {
                shape: Shape::Disc,
                width_cells: 2 * (rc + 1e-9).floor() as usize + 1,
                reach_cells: rc,
                reach: params.radius,
                width: 2.0 * params.radius,
                radius: Some(params.radius),
            };
            (out, report)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn width_rounds_up_to_odd() {
        assert_eq!(width_cells(0.3, 0.02), 15);
        assert_eq!(width_cells(0.3, 0.05), 7);
        assert_eq!(width_cells(0.3, 0.1), 3);
    }
}
