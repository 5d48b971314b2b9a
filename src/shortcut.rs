//! Optional collision-checked shortcutting of the raw path before pruning (beyond the
//! paper): greedy string pulling over the waypoints, then random shortcuts between points
//! anywhere on the path, drawn from the trial's seed.

use crate::geom::{path_length, Point};
use crate::rng::Rng;
use crate::validity::Validity;

/// Greedy string pulling: from each kept point, jump to the farthest later waypoint that
/// is reachable by a free straight motion.
pub fn pull_string<V: Validity + ?Sized>(v: &V, pts: &[Point]) -> Vec<Point> {
    if pts.len() < 3 {
        return pts.to_vec();
    }
    let mut out = vec![pts[0]];
    let mut i = 0;
    while i < pts.len() - 1 {
        let mut j = pts.len() - 1;
        while j > i + 1 && !v.segment_free(&pts[i], &pts[j]) {
            j -= 1;
        }
        out.push(pts[j]);
        i = j;
    }
    out
}

/// Point at arc length `s` along a polyline, and the index of its leg.
fn point_at(pts: &[Point], cum: &[f64], s: f64) -> (Point, usize) {
    let k = cum.partition_point(|&c| c <= s).clamp(1, pts.len() - 1) - 1;
    let len = cum[k + 1] - cum[k];
    let f = if len > 0.0 { (s - cum[k]) / len } else { 0.0 };
    (pts[k] + (pts[k + 1] - pts[k]) * f, k)
}

/// Random shortcuts: `rounds` times, join two random points of the path by a straight
/// motion when it is free and shorter.
pub fn random_shortcuts<V: Validity + ?Sized>(
    v: &V,
    pts: &[Point],
    rounds: usize,
    rng: &mut Rng,
) -> Vec<Point> {
    let mut path = pts.to_vec();
    for _ in 0..rounds {
        if path.len() < 3 {
            break;
        }
        let cum = crate::geom::arc_lengths(&path);
        let total = cum[path.len() - 1];
        let (mut s0, mut s1) = (rng.uniform(0.0, total), rng.uniform(0.0, total));
        if s0 > s1 {
            std::mem::swap(&mut s0, &mut s1);
        }
        let (a, ka) = point_at(&path, &cum, s0);
        let (b, kb) = point_at(&path, &cum, s1);
        if kb <= ka || (b - a).norm() >= s1 - s0 - 1e-9 || !v.segment_free(&a, &b) {
            continue;
        }
        let mut next = path[..=ka].to_vec();
        if (a - path[ka]).norm() > 1e-9 {
            next.push(a);
        }
        if (b - path[kb + 1]).norm() > 1e-9 {
            next.push(b);
        }
        next.extend_from_slice(&path[kb + 1..]);
        debug_assert!(path_length(&next) <= path_length(&path) + 1e-9);
        path = next;
    }
    path
}

/// String pulling followed by `rounds` random shortcuts.
pub fn shortcut<V: Validity + ?Sized>(
    v: &V,
    pts: &[Point],
    rounds: usize,
    rng: &mut Rng,
) -> Vec<Point> {
    let pulled = pull_string(v, pts);
    let refined = random_shortcuts(v, &pulled, rounds, rng);
    // A second pull removes the waypoints the random pass made redundant.
    pull_string(v, &refined)
}
