//! Taut band (beyond the paper): pulls a dense polyline toward the shortest path whose
//! points keep a target distance from the true obstacles.
//!
//! Each interior point moves to the mid-point of its neighbours (which shortens the band)
//! and is pushed straight away from its nearest obstacle point back to the target when
//! that move came too near. At rest the band is straight in the open and runs on an arc
//! of the target radius around each convex corner: the path a disc of that radius would
//! take, which a tangent-heading rectangle follows with its short side to the corner.
//! Where the target does not fit (a door narrower than twice it) a point never loses the
//! clearance it started with, so the band stays as good as its seed there.

use crate::collision::{DistanceField, ObstacleIndex};
use crate::geom::{arc_lengths, densify, Point};

/// Point spacings of the band's levels, metres: each level starts from the previous one
/// with mid-points inserted, so the fine level only settles what the coarse ones shaped.
const LEVELS: [f64; 3] = [0.16, 0.08, 0.04];

/// Sweeps of one level at most; a level stops earlier once no point moves 0.1 mm.
const SWEEPS: usize = 400;

/// Movement below which a level has settled, metres.
const SETTLED: f64 = 1e-4;

/// How the target grows away from an end that starts nearer than it (an end beside a
/// wall): from the end's clearance above `base` by the factor e^(rate · s) at arc length
/// s. A tangent-heading rectangle along a wall may only turn away as fast as it gains
/// clearance (its end swings toward the wall by half its length times the turn), so the
/// band leaves a wall on such a curve instead of jumping to the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndRamp {
    /// Clearance the ramp grows from, metres (the search radius).
    pub base: f64,
    /// Growth rate of the clearance above `base`, 1/m.
    pub rate: f64,
}

/// The band of `points` (its ends kept) pulled taut at distance `target` from the
/// obstacles of `index` (`field` answers "far from everything" without exact queries).
/// The first `head` and last `tail` metres stay where they are (a departure along a
/// heading the footprint can take); with `ramp`, the target near each end grows from
/// that end's clearance.
pub fn taut_band(
    index: &ObstacleIndex,
    field: &DistanceField,
    points: &[Point],
    target: f64,
    (head, tail): (f64, f64),
    ramp: Option<EndRamp>,
) -> Vec<Point> {
    // A vertex where each held part ends, so that mid-points inserted later inside it lie
    // on its legs.
    let total = crate::geom::path_length(points);
    let mut band = split_at(&split_at(points, head), total - tail);
    for spacing in LEVELS {
        // Theta* paths are finite, and a map of at most 10⁸ cells is far from 10⁷ points
        // at these spacings; were it refused, the band stays at the coarser level.
        band = densify(&band, spacing).unwrap_or(band);
        let cum = arc_lengths(&band);
        let fixed = fixed_ends(&cum, head, tail);
        let targets = targets(index, &band, &cum, (head, tail), target, ramp);
        settle(index, field, &mut band, &fixed, &targets);
    }
    band
}

/// `points` with a vertex at arc length `s` (unchanged when one is within 1 nm, or `s`
/// is outside the path).
fn split_at(points: &[Point], s: f64) -> Vec<Point> {
    let mut out = vec![points[0]];
    let mut at = 0.0;
    for w in points.windows(2) {
        let len = (w[1] - w[0]).norm();
        if s > at + 1e-9 && s < at + len - 1e-9 {
            out.push(w[0] + (w[1] - w[0]) * ((s - at) / len));
        }
        out.push(w[1]);
        at += len;
    }
    out
}

/// Which points lie within `head` metres of the start or `tail` of the end, by arc length.
fn fixed_ends(cum: &[f64], head: f64, tail: f64) -> Vec<bool> {
    let total = cum[cum.len() - 1];
    let eps = 1e-9;
    cum.iter()
        .map(|&c| c <= head + eps || c >= total - tail - eps)
        .collect()
}

/// Each point's target: `target`, or the end ramp's value where that is lower.
fn targets(
    index: &ObstacleIndex,
    band: &[Point],
    cum: &[f64],
    (head, tail): (f64, f64),
    target: f64,
    ramp: Option<EndRamp>,
) -> Vec<f64> {
    let total = cum[cum.len() - 1];
    let Some(r) = ramp else {
        return vec![target; band.len()];
    };
    // The clearance of the last fixed point at each end (the end itself when none is).
    let at = |s: f64| {
        let k = cum.partition_point(|&c| c < s).min(band.len() - 1);
        nearest(index, &band[k], 2.0 * target).0
    };
    let slack = |d: f64| (d - r.base).max(MIN_SLACK);
    let (s0, s1) = (slack(at(head)), slack(at(total - tail)));
    cum.iter()
        .map(|&c| {
            let from_start = r.base + s0 * (r.rate * (c - head).max(0.0)).exp();
            let from_end = r.base + s1 * (r.rate * (total - tail - c).max(0.0)).exp();
            target.min(from_start).min(from_end)
        })
        .collect()
}

/// Slack above the ramp's base an end is given when it has less, metres.
const MIN_SLACK: f64 = 0.002;

/// Exact distance from `p` to the nearest obstacle (capped at `cap`) and that point.
fn nearest(index: &ObstacleIndex, p: &Point, cap: f64) -> (f64, Option<Point>) {
    match index.nearest_point(p, cap) {
        Some((d, q)) => (d, Some(q)),
        None => (cap, None),
    }
}

/// Gauss–Seidel sweeps of the mid-point move with the push-back, until settled.
fn settle(
    index: &ObstacleIndex,
    field: &DistanceField,
    band: &mut [Point],
    fixed: &[bool],
    targets: &[f64],
) {
    let n = band.len();
    if n < 3 {
        return;
    }
    let top = targets.iter().copied().fold(0.0, f64::max);
    let cap = 2.0 * top;
    // What each point may not go below: its target, or the clearance it started with.
    let floor: Vec<f64> = band
        .iter()
        .zip(targets)
        .map(|(p, &t)| nearest(index, p, cap).0.min(t))
        .collect();
    let clear = |p: &Point| -> (f64, Option<Point>) {
        if field.lower_bound(p) >= top {
            (top, None)
        } else {
            nearest(index, p, cap)
        }
    };
    for _ in 0..SWEEPS {
        let mut moved: f64 = 0.0;
        for i in (1..n - 1).filter(|&i| !fixed[i]) {
            let target = targets[i];
            let mid = Point::from((band[i - 1].coords + band[i + 1].coords) * 0.5);
            let (d, q) = clear(&mid);
            let next = if d >= target {
                Some(mid)
            } else {
                // Straight away from the nearest obstacle point, back to the target; kept
                // only when it does not end nearer to another obstacle than allowed.
                let pushed = q
                    .filter(|_| d > 1e-9)
                    .map(|q| q + (mid - q) * (target / d))
                    .filter(|p| clear(p).0 >= floor[i] - 1e-12);
                pushed.or((d >= floor[i]).then_some(mid))
            };
            if let Some(p) = next {
                moved = moved.max((p - band[i]).norm());
                band[i] = p;
            }
        }
        if moved < SETTLED {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::obstacle_rects;
    use crate::map::Grid;

    /// A band pulled around one square block: at rest it is the disc path, an arc of the
    /// target radius around the corner it wraps and tangent lines either side.
    #[test]
    fn wraps_a_corner_at_the_target_radius() {
        let res = 0.02;
        let mut g = Grid::empty(200, 200, res, Point::origin());
        // Block [1.6, 2.4] × [0, 2.0]: the band from (1, 1) to (3, 1) goes over its top.
        for j in 0..100 {
            for i in 80..120 {
                g.set(i as i64, j as i64, true);
            }
        }
        let index = ObstacleIndex::build(obstacle_rects(&g));
        let field = DistanceField::new(&g);
        let seed = [
            Point::new(1.0, 1.0),
            Point::new(1.0, 2.6),
            Point::new(3.0, 2.6),
            Point::new(3.0, 1.0),
        ];
        let target = 0.25;
        let band = taut_band(&index, &field, &seed, target, (0.0, 0.0), None);
        let mut min = f64::INFINITY;
        for p in &band {
            min = min.min(index.nearest_point(p, 1.0).map_or(1.0, |(d, _)| d));
        }
        assert!(min >= target - 1e-9, "band came to {min}");
        // Oracle: the disc of radius 0.25 round the corner (1.6, 2.0) from (1, 1): the
        // tangent, the arc up to the top point, then across at y = 2.25 and the mirror.
        let c = Point::new(1.6, 2.0);
        let v = Point::new(1.0, 1.0) - c;
        let tangent = (v.norm_squared() - target * target).sqrt();
        let polar = v.y.atan2(v.x).rem_euclid(std::f64::consts::TAU);
        let arc = polar - (target / v.norm()).acos() - std::f64::consts::FRAC_PI_2;
        let oracle = 2.0 * (tangent + target * arc) + 0.8;
        let length = crate::geom::path_length(&band);
        assert!(
            (length - oracle).abs() < 0.01,
            "band {length:.4} m, disc path {oracle:.4} m"
        );
    }

    /// In a gap narrower than twice the target a point keeps what it started with.
    #[test]
    fn never_loses_clearance_in_a_narrow_gap() {
        let res = 0.02;
        let mut g = Grid::empty(200, 100, res, Point::origin());
        // Two walls with a 0.4 m gap at x ∈ [1.8, 2.2].
        for j in 0..100 {
            for i in (0..90).chain(110..200) {
                if !(40..60).contains(&j) {
                    continue;
                }
                g.set(i as i64, j as i64, true);
            }
        }
        let index = ObstacleIndex::build(obstacle_rects(&g));
        let field = DistanceField::new(&g);
        let seed = [Point::new(2.0, 0.3), Point::new(2.0, 1.7)];
        let band = taut_band(&index, &field, &seed, 0.25, (0.0, 0.0), None);
        for p in &band {
            let d = index.nearest_point(p, 1.0).map_or(1.0, |(d, _)| d);
            assert!(d >= 0.2 - 1e-9, "point {p:?} at {d}");
        }
    }

    /// A band from an end 0.23 m beside a wall leaves it on the ramp: the first 0.3 m
    /// stay held when fixed, the next points gain clearance gradually (no jump to the
    /// target), the middle reaches the target, and no point goes below where it started.
    #[test]
    fn leaves_a_wall_on_the_ramp() {
        let res = 0.02;
        let mut g = Grid::empty(250, 100, res, Point::origin());
        for i in 0..250 {
            for j in 0..10 {
                g.set(i, j, true); // the wall: y < 0.2
            }
        }
        let index = ObstacleIndex::build(obstacle_rects(&g));
        let field = DistanceField::new(&g);
        let clear = |p: &Point| index.nearest_point(p, 2.0).map_or(2.0, |(d, _)| d);
        let seed = [Point::new(0.5, 0.43), Point::new(4.5, 0.43)];
        let ramp = EndRamp {
            base: 0.22,
            rate: 2.5,
        };
        let band = taut_band(&index, &field, &seed, 0.3, (0.3, 0.0), Some(ramp));
        let cum = arc_lengths(&band);
        for (p, s) in band.iter().zip(&cum) {
            let d = clear(p);
            assert!(d >= 0.23 - 1e-9, "point at s = {s} fell to {d}");
            if *s <= 0.3 {
                assert!((p.y - 0.43).abs() < 1e-12, "fixed point at s = {s} moved");
            }
            if (0.3..0.34).contains(s) {
                assert!(d < 0.245, "jumped to {d} at s = {s}");
            }
        }
        let mid = band[band.len() / 2];
        assert!(
            (clear(&mid) - 0.3).abs() < 1e-3,
            "middle at {}",
            clear(&mid)
        );
    }
}
