//! Obstacle inflation (Section 2A, Eq. 1–3): morphological dilation of the obstacles.
//!
//! Both elements cost O(cells) whatever their size: the square is two separable 1-D
//! passes driven by the distance to the nearest obstacle along the row or column, and
//! the disc thresholds an exact Euclidean distance transform (Felzenszwalb–Huttenlocher).
//! Outside the map counts as obstacle, so the map edge inflates too.

use serde::{Deserialize, Serialize};

use crate::map::Grid;

/// Structuring element shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// Square of side `width` (the paper's choice).
    Square,
    /// Disc of radius `radius`.
    Disc,
}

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

/// Square dilation by `r` cells each side (element width 2r + 1).
pub fn dilate_square(grid: &Grid, r: usize) -> Grid {
    let (w, h) = (grid.width(), grid.height());
    let mut tmp = vec![false; w * h];
    let mut line = Vec::with_capacity(w.max(h));
    let mut out_line = vec![false; w.max(h)];
    for j in 0..h {
        line.clear();
        line.extend_from_slice(&grid.cells()[j * w..(j + 1) * w]);
        dilate_line(&line, r, &mut out_line[..w]);
        tmp[j * w..(j + 1) * w].copy_from_slice(&out_line[..w]);
    }
    let mut out = grid.clone();
    let cells = out.cells_mut();
    for i in 0..w {
        line.clear();
        line.extend((0..h).map(|j| tmp[j * w + i]));
        dilate_line(&line, r, &mut out_line[..h]);
        for j in 0..h {
            cells[j * w + i] = out_line[j];
        }
    }
    out
}

/// 1-D dilation with outside-blocked ends: a cell is set when an obstacle lies within `r`.
fn dilate_line(src: &[bool], r: usize, dst: &mut [bool]) {
    let n = src.len();
    // Distance to the nearest obstacle on the left (the outside sits at index -1).
    let mut last: isize = -1;
    for i in 0..n {
        if src[i] {
            last = i as isize;
        }
        dst[i] = (i as isize - last) as usize <= r;
    }
    let mut next = n;
    for i in (0..n).rev() {
        if src[i] {
            next = i;
        }
        dst[i] |= next - i <= r;
    }
}

/// Disc dilation: cells whose centre lies within `r_cells` of an obstacle cell centre
/// (or of the outside border).
pub fn dilate_disc(grid: &Grid, r_cells: f64) -> Grid {
    let d2 = squared_distance_cells(grid);
    let lim = r_cells * r_cells + 1e-9;
    let mut out = grid.clone();
    for (c, d) in out.cells_mut().iter_mut().zip(d2) {
        *c = d <= lim;
    }
    out
}

/// Exact squared Euclidean distance (in cells, centre to centre) from every cell to the
/// nearest blocked cell, the ring of cells just outside the map counting as blocked.
pub fn squared_distance_cells(grid: &Grid) -> Vec<f64> {
    let (w, h) = (grid.width(), grid.height());
    let (pw, ph) = (w + 2, h + 2);
    // A finite "infinity" larger than any real squared distance keeps the arithmetic exact.
    let inf = ((pw + ph) * (pw + ph)) as f64 * 4.0;
    let mut f = vec![inf; pw * ph];
    for j in 0..ph {
        for i in 0..pw {
            let border = i == 0 || j == 0 || i == pw - 1 || j == ph - 1;
            if border || grid.cells()[(j - 1) * w + (i - 1)] {
                f[j * pw + i] = 0.0;
            }
        }
    }
    let n = pw.max(ph);
    let mut buf = Edt1d::new(n);
    let mut col = vec![0.0; ph];
    for i in 0..pw {
        for j in 0..ph {
            col[j] = f[j * pw + i];
        }
        buf.transform(&mut col);
        for j in 0..ph {
            f[j * pw + i] = col[j];
        }
    }
    for j in 0..ph {
        buf.transform(&mut f[j * pw..(j + 1) * pw]);
    }
    let mut out = Vec::with_capacity(w * h);
    for j in 1..=h {
        out.extend_from_slice(&f[j * pw + 1..j * pw + 1 + w]);
    }
    out
}

/// Scratch space for the 1-D lower-envelope transform of Felzenszwalb & Huttenlocher.
struct Edt1d {
    v: Vec<usize>,
    z: Vec<f64>,
    d: Vec<f64>,
}

impl Edt1d {
    fn new(n: usize) -> Self {
        Edt1d {
            v: vec![0; n],
            z: vec![0.0; n + 1],
            d: vec![0.0; n],
        }
    }

    fn transform(&mut self, f: &mut [f64]) {
        let n = f.len();
        let (v, z, d) = (&mut self.v, &mut self.z, &mut self.d);
        let mut k = 0usize;
        v[0] = 0;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in 1..n {
            loop {
                let p = v[k];
                let s =
                    ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
                if s <= z[k] && k > 0 {
                    k -= 1;
                } else {
                    k += 1;
                    v[k] = q;
                    z[k] = s;
                    z[k + 1] = f64::INFINITY;
                    break;
                }
            }
        }
        k = 0;
        for (q, dq) in d.iter_mut().enumerate().take(n) {
            while z[k + 1] < q as f64 {
                k += 1;
            }
            let p = v[k];
            let dx = q as f64 - p as f64;
            *dq = dx * dx + f[p];
        }
        f.copy_from_slice(&d[..n]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point;

    fn dot_grid() -> Grid {
        let mut g = Grid::empty(41, 41, 0.02, Point::origin());
        g.set(20, 20, true);
        g
    }

    #[test]
    fn width_rounds_up_to_odd() {
        assert_eq!(width_cells(0.3, 0.02), 15);
        assert_eq!(width_cells(0.3, 0.05), 7);
        assert_eq!(width_cells(0.3, 0.1), 3);
    }

    #[test]
    fn square_matches_brute_force() {
        let g = dot_grid();
        let out = dilate_square(&g, 7);
        for j in 0..41i64 {
            for i in 0..41i64 {
                let near_dot = (i - 20).abs() <= 7 && (j - 20).abs() <= 7;
                let near_edge = i < 7 || j < 7 || i > 33 || j > 33;
                assert_eq!(out.blocked_at(i, j), near_dot || near_edge, "({i},{j})");
            }
        }
    }

    #[test]
    fn edt_matches_brute_force() {
        let mut g = Grid::empty(30, 20, 0.1, Point::origin());
        for &(i, j) in &[(3, 4), (17, 11), (25, 2), (10, 15)] {
            g.set(i, j, true);
        }
        let d2 = squared_distance_cells(&g);
        for j in 0..20i64 {
            for i in 0..30i64 {
                let mut best = f64::INFINITY;
                for jj in -1..=20i64 {
                    for ii in -1..=30i64 {
                        if g.blocked_at(ii, jj) {
                            let d = ((ii - i).pow(2) + (jj - j).pow(2)) as f64;
                            best = best.min(d);
                        }
                    }
                }
                assert_eq!(d2[(j * 30 + i) as usize], best, "({i},{j})");
            }
        }
    }

    #[test]
    fn disc_is_round() {
        let g = dot_grid();
        let out = dilate_disc(&g, 5.0);
        assert!(out.blocked_at(25, 20));
        assert!(out.blocked_at(23, 24)); // 3² + 4² = 25
        assert!(!out.blocked_at(24, 24)); // 32 > 25
    }
}
