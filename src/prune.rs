//! Path pruning (Section 2C): Ramer–Douglas–Peucker with MATLAB `reducepoly` semantics,
//! plus a collision-aware split so the pruned polyline stays free.

use crate::geom::{line_distance, Point};
use crate::params::{within, ParamError};
use crate::validity::Validity;

/// Pruning parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PruneParams {
    /// reducepoly tolerance in [0, 1]: the distance threshold is this fraction of the
    /// diagonal of the path's bounding box. Default 0.03 (Section 3).
    pub tolerance: f64,
    /// Also split any chord that crosses an inflated obstacle. Default true; false is
    /// plain reducepoly.
    pub collision_aware: bool,
}

impl Default for PruneParams {
    fn default() -> Self {
        PruneParams {
            tolerance: 0.03,
            collision_aware: true,
        }
    }
}

impl PruneParams {
    /// Rejects a tolerance outside [0, 1].
    pub fn validate(&self) -> Result<(), ParamError> {
        within("rdp_tolerance", self.tolerance, 0.0, 1.0)
    }
}

/// What pruning kept.
#[derive(Clone, Debug, PartialEq)]
pub struct Pruned {
    /// Kept points, a subsequence of the input including both end points.
    pub points: Vec<Point>,
    /// Index of each kept point in the input.
    pub indices: Vec<usize>,
    /// Distance threshold used, metres.
    pub threshold: f64,
    /// Chords split only because they crossed an obstacle.
    pub collision_splits: usize,
}

/// reducepoly's distance threshold: tolerance × bounding-box diagonal.
pub fn rdp_threshold(points: &[Point], tolerance: f64) -> f64 {
    let (mut lo, mut hi) = (
        Point::new(f64::INFINITY, f64::INFINITY),
        Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for p in points {
        lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    if points.is_empty() {
        return 0.0;
    }
    tolerance * (hi - lo).norm()
}

/// Prunes `points`; with `validity`, chords that cross an obstacle are split too.
pub fn prune<V: Validity + ?Sized>(
    points: &[Point],
    params: &PruneParams,
    validity: Option<&V>,
) -> Pruned {
    let threshold = rdp_threshold(points, params.tolerance);
    let n = points.len();
    if n <= 2 {
        return Pruned {
            points: points.to_vec(),
            indices: (0..n).collect(),
            threshold,
            collision_splits: 0,
        };
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut splits = 0;
    // Explicit stack instead of recursion: long raw paths cannot overflow it.
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (mut k, mut dmax) = (a + 1, -1.0);
        for i in a + 1..b {
            let d = line_distance(&points[i], &points[a], &points[b]);
            if d > dmax {
                dmax = d;
                k = i;
            }
        }
        let split = if dmax > threshold {
            true
        } else if params.collision_aware {
            let blocked = validity.is_some_and(|v| !v.segment_free(&points[a], &points[b]));
            splits += blocked as usize;
            blocked
        } else {
            false
        };
        if split {
            keep[k] = true;
            stack.push((k, b));
            stack.push((a, k));
        }
    }
    let indices: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
    Pruned {
        points: indices.iter().map(|&i| points[i]).collect(),
        indices,
        threshold,
        collision_splits: splits,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::Grid;

    #[test]
    fn collinear_points_collapse() {
        let pts: Vec<Point> = (0..10).map(|i| Point::new(i as f64, 0.0)).collect();
        let p = prune::<Grid>(&pts, &PruneParams::default(), None);
        assert_eq!(p.indices, vec![0, 9]);
    }

    #[test]
    fn corner_is_kept() {
        let pts = vec![
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(2.0, 2.0),
        ];
        let p = prune::<Grid>(&pts, &PruneParams::default(), None);
        assert_eq!(p.indices, vec![0, 2, 3]);
    }

    #[test]
    fn threshold_is_fraction_of_diagonal() {
        let pts = vec![Point::new(0.0, 0.0), Point::new(3.0, 4.0)];
        assert!((rdp_threshold(&pts, 0.03) - 0.15).abs() < 1e-12);
    }
}
