//! State and motion validity, as the planner and the post-processing stages see them.
//!
//! Planners only ask these questions (OMPL's state validity checker and motion
//! validator), so the checker can change without touching the planner.

use crate::geom::Point;
use crate::map::Grid;

/// Answers whether points and straight motions are free.
pub trait Validity {
    /// Whether the point is free.
    fn point_free(&self, p: &Point) -> bool;
    /// Whether the straight segment `a`–`b` is free everywhere, its end points included.
    fn segment_free(&self, a: &Point, b: &Point) -> bool;
    /// Sampling bounds (lower-left, upper-right), metres.
    fn bounds(&self) -> (Point, Point);
}

impl Validity for Grid {
    fn point_free(&self, p: &Point) -> bool {
        !self.point_blocked(p)
    }
    fn segment_free(&self, a: &Point, b: &Point) -> bool {
        Grid::segment_free(self, a, b)
    }
    fn bounds(&self) -> (Point, Point) {
        (self.origin(), self.max_corner())
    }
}

/// A validity that also judges sampled curves: the indices of the samples whose own
/// position, or the leg arriving at them, fails. The pipeline and the repair are generic
/// over it, so the paper's mode and the safety mode differ only by the checker plugged in.
pub trait Checker: Validity {
    /// Indices of the failing samples (sorted, unique).
    fn failing_samples(&self, samples: &[Point]) -> Vec<usize> {
        collisions(self, samples)
    }
}

impl Checker for Grid {}

/// Whether every point of a polyline and every leg between consecutive points is free.
pub fn polyline_free<V: Validity + ?Sized>(v: &V, points: &[Point]) -> bool {
    points.iter().all(|p| v.point_free(p))
        && points.windows(2).all(|w| v.segment_free(&w[0], &w[1]))
}

/// Index of the first point `k` whose own cell or whose leg from point `k − 1` is not free.
pub fn first_collision<V: Validity + ?Sized>(v: &V, points: &[Point]) -> Option<usize> {
    collisions(v, points).into_iter().next()
}

/// Indices of all points whose own cell, or the leg arriving at them, is not free.
pub fn collisions<V: Validity + ?Sized>(v: &V, points: &[Point]) -> Vec<usize> {
    let mut out = Vec::new();
    for (k, p) in points.iter().enumerate() {
        // A leg's check covers both of its end cells, so points after the first need no
        // separate check.
        let bad = if k == 0 {
            !v.point_free(p)
        } else {
            !v.segment_free(&points[k - 1], p)
        };
        if bad {
            out.push(k);
        }
    }
    out
}
