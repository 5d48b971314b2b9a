//! Post-smoothing collision check and repair by mid-point insertion (Section 2D, Eq. 4).
//!
//! Only spans that collide get new control points, the control-point count is capped,
//! and the legs between consecutive samples are checked too, so sparse samples cannot
//! hide a collision. Repair always terminates: after `max_rounds` it inserts the raw
//! waypoints of the colliding stretches, and as the last resort it triples every point of
//! the (collision-free) pruned polyline so the spline runs along that polyline.

use serde::{Deserialize, Serialize};

use super::bspline::{pad_control_points, BSpline, SmoothParams};
use crate::geom::{segment_distance, Point};
use crate::params::ParamError;
use crate::validity::Checker;

/// Which mid-points a colliding span gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MidpointRule {
    /// Section 2D: mid-points of P(i−1)P(i) and P(i)P(i+1) (default).
    Neighbours,
    /// Eq. 4 as printed: the one point (P(i−1) + P(i+1)) / 2, inserted beside P(i) on the
    /// side of the collision.
    Eq4,
}

crate::params::named_enum!(MidpointRule {
    "neighbours" => MidpointRule::Neighbours,
    "eq4" => MidpointRule::Eq4,
});

/// Repair parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepairParams {
    /// Mid-point rule. Default: Section 2D (two mid-points).
    pub rule: MidpointRule,
    /// Mid-point rounds before the raw-waypoint fallback. Default 20.
    pub max_rounds: usize,
    /// Control-point cap for mid-point insertion. Default 100.
    pub max_control_points: usize,
}

impl Default for RepairParams {
    fn default() -> Self {
        RepairParams {
            rule: MidpointRule::Neighbours,
            max_rounds: 20,
            max_control_points: 100,
        }
    }
}

impl RepairParams {
    /// Rejects a control-point cap below the 4 points of one cubic span.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.max_control_points < 4 {
            return Err(ParamError::new(
                "max_control_points",
                self.max_control_points,
                "must be at least 4",
            ));
        }
        Ok(())
    }
}

/// Which fallback produced the final spline, if any.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// Mid-point insertion sufficed (or no repair was needed).
    None,
    /// Raw waypoints of the colliding stretches were inserted.
    RawWaypoints,
    /// Every pruned point was tripled: the curve follows the pruned polyline.
    TripledPolyline,
}

/// The smoothed, checked and (if needed) repaired path.
#[derive(Clone, Debug, PartialEq)]
pub struct Repaired {
    /// The final spline; its control points are exactly what it was built from.
    pub spline: BSpline,
    /// Samples of the final spline.
    pub samples: Vec<Point>,
    /// Samples of the first smoothing, before any repair (the paper's Figure 3 draws it).
    pub first_samples: Vec<Point>,
    /// Whether every sample and every leg between samples passes the check.
    pub collision_free: bool,
    /// Whether the first smoothing collided.
    pub initial_collision: bool,
    /// Repair rounds run (all stages).
    pub rounds: usize,
    /// Fallback used.
    pub fallback: Fallback,
    /// Planned heading of the leg leaving each sample, radians, for a polyline planned
    /// with headings ([`follow_polyline`]); `None` for a spline.
    pub headings: Option<Vec<f64>>,
}

struct Attempt {
    spline: BSpline,
    samples: Vec<Point>,
    bad: Vec<usize>,
}

fn attempt<C: Checker + ?Sized>(
    check: &C,
    control: &[Point],
    sp: &SmoothParams,
    times: &[f64],
) -> Attempt {
    let spline = BSpline::new(control, sp.t_start, sp.t_end);
    let samples = spline.sample(times);
    let bad = check.failing_samples(&samples);
    Attempt {
        spline,
        samples,
        bad,
    }
}

fn done(a: Attempt, first: &[Point], initial: bool, rounds: usize, fallback: Fallback) -> Repaired {
    Repaired {
        first_samples: first.to_vec(),
        collision_free: a.bad.is_empty(),
        spline: a.spline,
        samples: a.samples,
        initial_collision: initial,
        rounds,
        fallback,
        headings: None,
    }
}

/// Smooths `pruned` (a subsequence of `raw` at `indices`) and repairs what `check`
/// rejects: every sample and every leg between samples must pass. The paper's mode plugs
/// the inflated grid in, the safety mode the footprint checker.
///
/// # Panics
/// When `pruned` is empty or the smoothing interval is empty (`t_end <= t_start`); the
/// pipeline never calls it so (its planners return at least the start and the goal, and
/// [`SmoothParams::validate`] rejects the interval).
pub fn repair<C: Checker + ?Sized>(
    check: &C,
    raw: &[Point],
    pruned: &[Point],
    indices: &[usize],
    sp: &SmoothParams,
    rp: &RepairParams,
) -> Repaired {
    let times = sp.times();
    let mut control = pad_control_points(pruned);
    let mut a = attempt(check, &control, sp, &times);
    let initial = !a.bad.is_empty();
    let first = a.samples.clone();
    let mut rounds = 0;
    while !a.bad.is_empty() && rounds < rp.max_rounds && control.len() < rp.max_control_points {
        rounds += 1;
        control = insert_midpoints(&a, &times, rp.rule);
        a = attempt(check, &control, sp, &times);
    }
    if a.bad.is_empty() {
        return done(a, &first, initial, rounds, Fallback::None);
    }
    // Fallback 1: raw waypoints of the pruned legs nearest to each collision.
    let mut keep: Vec<bool> = vec![false; raw.len()];
    for &i in indices {
        keep[i] = true;
    }
    loop {
        let chosen: Vec<Point> = (0..raw.len())
            .filter(|&i| keep[i])
            .map(|i| raw[i])
            .collect();
        a = attempt(check, &chosen, sp, &times);
        rounds += 1;
        if a.bad.is_empty() {
            return done(a, &first, initial, rounds, Fallback::RawWaypoints);
        }
        if !add_raw_waypoints(&a, raw, indices, &mut keep) {
            break;
        }
    }
    // Fallback 2: triple every pruned point; the clamped spline then runs on the polyline.
    let tripled: Vec<Point> = pruned.iter().flat_map(|p| [*p, *p, *p]).collect();
    rounds += 1;
    done(
        attempt(check, &tripled, sp, &times),
        &first,
        initial,
        rounds,
        Fallback::TripledPolyline,
    )
}

/// The polyline itself as the path, for a polyline whose legs and vertices are already
/// proven (the SE(2) search's): the spline of its tripled points (which runs on it), but
/// sampled at every vertex and at most `spacing` metres apart along each leg, so that no
/// chord between samples cuts a corner. `headings` (one per point, that of the leg
/// leaving it) are carried to the samples. `before` is the repair that did not pass, if
/// one was tried (a path with planned headings is never splined).
pub fn follow_polyline<C: Checker + ?Sized>(
    check: &C,
    points: &[Point],
    headings: Option<&[f64]>,
    sp: &SmoothParams,
    spacing: f64,
    before: Option<Repaired>,
) -> Repaired {
    let tripled: Vec<Point> = points.iter().flat_map(|p| [*p, *p, *p]).collect();
    let mut samples = vec![points[0]];
    let mut sample_headings = headings.map(|h| vec![h[0]]);
    for (i, w) in points.windows(2).enumerate() {
        let n = ((w[1] - w[0]).norm() / spacing).ceil().max(1.0) as usize;
        samples.extend((1..=n).map(|k| w[0] + (w[1] - w[0]) * (k as f64 / n as f64)));
        if let (Some(sh), Some(h)) = (&mut sample_headings, headings) {
            // Inside leg i its heading; its end vertex starts leg i + 1.
            sh.extend((1..n).map(|_| h[i]));
            sh.push(h[(i + 1).min(h.len() - 1)]);
        }
    }
    let bad = check.failing_samples(&samples);
    Repaired {
        spline: BSpline::new(&tripled, sp.t_start, sp.t_end),
        collision_free: bad.is_empty(),
        first_samples: before
            .as_ref()
            .map_or_else(|| samples.clone(), |b| b.first_samples.clone()),
        initial_collision: before.as_ref().is_some_and(|b| b.initial_collision),
        rounds: before.as_ref().map_or(0, |b| b.rounds + 1),
        samples,
        fallback: Fallback::TripledPolyline,
        headings: sample_headings,
    }
}

/// New control points with mid-points around every colliding span (no duplicates).
fn insert_midpoints(a: &Attempt, times: &[f64], rule: MidpointRule) -> Vec<Point> {
    let ctrl = a.spline.control();
    let n = ctrl.len();
    // after[j]: insert a point right after control point j.
    let mut after: Vec<Option<Point>> = vec![None; n];
    let mid = |p: &Point, q: &Point| Point::from((p.coords + q.coords) * 0.5);
    for &k in &a.bad {
        for s in [k.saturating_sub(1), k] {
            let sample = a.samples[s];
            let span = a.spline.span_of(times[s]);
            let (p1, p2) = (span + 1, span + 2);
            let i = if (ctrl[p1] - sample).norm() <= (ctrl[p2] - sample).norm() {
                p1
            } else {
                p2
            };
            match rule {
                MidpointRule::Neighbours => {
                    after[i - 1] = Some(mid(&ctrl[i - 1], &ctrl[i]));
                    after[i] = Some(mid(&ctrl[i], &ctrl[i + 1]));
                }
                MidpointRule::Eq4 => {
                    let m = mid(&ctrl[i - 1], &ctrl[i + 1]);
                    let before = (ctrl[i - 1] - sample).norm() < (ctrl[i + 1] - sample).norm();
                    after[if before { i - 1 } else { i }] = Some(m);
                }
            }
        }
    }
    let mut out = Vec::with_capacity(n * 2);
    for j in 0..n {
        out.push(ctrl[j]);
        if let Some(m) = after[j] {
            out.push(m);
        }
    }
    out
}

/// Marks the raw waypoints of the pruned leg nearest each collision; false if none new.
fn add_raw_waypoints(a: &Attempt, raw: &[Point], indices: &[usize], keep: &mut [bool]) -> bool {
    if indices.len() < 2 {
        return false;
    }
    let mut added = false;
    for &k in &a.bad {
        let p = a.samples[k];
        let leg = (0..indices.len() - 1)
            .min_by(|&x, &y| {
                let dx = segment_distance(&p, &raw[indices[x]], &raw[indices[x + 1]]).0;
                let dy = segment_distance(&p, &raw[indices[y]], &raw[indices[y + 1]]).0;
                dx.total_cmp(&dy)
            })
            .unwrap_or(0);
        for flag in &mut keep[indices[leg]..=indices[leg + 1]] {
            added |= !*flag;
            *flag = true;
        }
    }
    if !added {
        // The nearest legs are already complete: take every raw waypoint once.
        for flag in keep.iter_mut() {
            added |= !*flag;
            *flag = true;
        }
    }
    added
}
