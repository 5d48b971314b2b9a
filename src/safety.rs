//! Beyond the paper: paths that keep a safety distance for the real footprint.
//!
//! A pose (x, y, θ) is valid when the oriented robot rectangle keeps at least the required
//! distance from the true (uninflated) obstacles. The check is exact (f64 geometry against
//! the obstacle rectangles) behind a conservative distance-field shortcut: a pose whose
//! centre is farther than the circumscribed radius plus the requirement from every
//! obstacle is valid at any heading without the exact query.
//!
//! The safety pipeline (see [`crate::pipeline::Prepared::with_safety`]) searches on a disc
//! inflation of the inscribed radius + D_s + tracking tolerance, checks the footprint along
//! every tree edge at the edge's heading, and after smoothing checks every sample's
//! footprint at the headings the tracker will hold there (the incoming and outgoing sample
//! legs, and the headings in between where they differ).

use serde::{Deserialize, Serialize};

use crate::footprint::ObstacleIndex;
use crate::geom::{Point, Vector};
use crate::map::{DistanceField, Grid};
use crate::sim::{obstacle_rects, Robot};
use crate::validity::{collisions, Validity};
use crate::world::World;

/// Safety parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SafetyParams {
    /// Safety distance D_s the footprint must keep from obstacles, metres (`--safety`;
    /// 0 = may not touch; suggested 0.05).
    pub clearance: f64,
    /// Tracking tolerance of the controller, metres: planned paths keep D_s plus this, so
    /// the driven footprint keeps at least D_s minus this. Default 0.02 (the default
    /// controller's contact-free tracking error stays near 1 cm on the built-in worlds).
    pub tracking_tolerance: f64,
    /// Spacing of footprint checks along edges and between samples, metres. Default 0.02.
    pub check_step: f64,
    /// Heading step when the heading changes between two legs, radians. Default 0.05.
    pub heading_step: f64,
    /// Whole-path re-plans (new seed streams) when repair cannot meet the requirement.
    /// Default 3.
    pub replans: usize,
    /// Arc length behind and ahead whose tangent headings the tracker may hold at a point,
    /// metres (its heading preview plus lag). Default 0.1, the controller's preview cap.
    pub heading_window: f64,
}

impl Default for SafetyParams {
    fn default() -> Self {
        SafetyParams {
            clearance: 0.05,
            tracking_tolerance: 0.02,
            check_step: 0.02,
            heading_step: 0.05,
            replans: 3,
            heading_window: 0.1,
        }
    }
}

impl SafetyParams {
    /// Clearance every planned pose must keep: D_s + tracking tolerance.
    pub fn required(&self) -> f64 {
        self.clearance + self.tracking_tolerance
    }

    /// Disc inflation radius for the search: inscribed radius + D_s + tracking tolerance.
    pub fn search_radius(&self, robot: &Robot) -> f64 {
        robot.inscribed_radius() + self.required()
    }
}

/// Footprint clearance queries against a world's true obstacles.
#[derive(Clone, Debug)]
pub struct FootprintChecker {
    index: ObstacleIndex,
    field: DistanceField,
    robot: Robot,
    required: f64,
    params: SafetyParams,
}

fn heading(v: Vector) -> f64 {
    v.y.atan2(v.x)
}

impl FootprintChecker {
    /// A checker for `robot` in `world` requiring `params.required()` clearance.
    pub fn new(world: &World, robot: Robot, params: SafetyParams) -> Self {
        FootprintChecker {
            index: ObstacleIndex::new(obstacle_rects(&world.obstacles), 0.5),
            field: DistanceField::new(&world.obstacles),
            robot,
            required: params.required(),
            params,
        }
    }

    /// Exact signed clearance of the footprint at (p, θ), metres.
    pub fn clearance(&self, p: &Point, theta: f64) -> f64 {
        self.index.clearance(&self.robot.corners(p.x, p.y, theta))
    }

    /// Whether the footprint at (p, θ) keeps the required clearance.
    pub fn pose_ok(&self, p: &Point, theta: f64) -> bool {
        if self.field.lower_bound(p) >= self.robot.circumscribed_radius() + self.required {
            return true;
        }
        self.clearance(p, theta) >= self.required
    }

    /// Whether the footprint, heading along `a → b`, keeps the clearance all along.
    pub fn segment_ok(&self, a: &Point, b: &Point) -> bool {
        let d = b - a;
        let len = d.norm();
        if len == 0.0 {
            return true;
        }
        self.leg_min(a, b, (heading(d), 0.0, 0.0), Some(self.required)) >= self.required
    }

    /// Headings the tracker may hold on each leg of a sampled path: the leg's own heading
    /// and every leg heading within `heading_window` of arc length behind or ahead, as an
    /// interval of offsets from the leg's heading (shorter way round). Zero-length legs
    /// are `None`.
    fn heading_ranges(&self, samples: &[Point]) -> Vec<Option<(f64, f64, f64)>> {
        let n = samples.len();
        let mut cum = vec![0.0; n];
        let mut th = vec![f64::NAN; n];
        for k in 1..n {
            let d = samples[k] - samples[k - 1];
            cum[k] = cum[k - 1] + d.norm();
            if d.norm() >= 1e-12 {
                th[k] = heading(d);
            }
        }
        let w = self.params.heading_window;
        let (mut lo_idx, mut hi_idx) = (1usize, 1usize);
        (0..n)
            .map(|k| {
                if k == 0 || th[k].is_nan() {
                    return None;
                }
                while lo_idx < k && cum[lo_idx] < cum[k - 1] - w {
                    lo_idx += 1;
                }
                while hi_idx + 1 < n && cum[hi_idx] < cum[k] + w {
                    hi_idx += 1;
                }
                let (mut lo, mut hi) = (0.0f64, 0.0f64);
                for &t in &th[lo_idx..=hi_idx.max(k)] {
                    if !t.is_nan() {
                        let d = crate::sim::wrap_angle(t - th[k]);
                        lo = lo.min(d);
                        hi = hi.max(d);
                    }
                }
                Some((th[k], lo, hi))
            })
            .collect()
    }

    /// Branch and bound over a leg's poses: positions along `a → b` times the headings of
    /// `range`. Clearance is 1-Lipschitz in translation and R-Lipschitz in rotation (R the
    /// circumscribed radius), so one exact query at a region's centre bounds the whole
    /// region; regions are split until they are proven, or down to `check_step` ×
    /// `heading_step`, whose corners are then checked exactly.
    ///
    /// With `target`: returns the smallest clearance found, stopping as soon as a pose is
    /// below `target` (so `>= target` means the whole leg is safe). Without: the minimum.
    fn leg_min(&self, a: &Point, b: &Point, range: (f64, f64, f64), target: Option<f64>) -> f64 {
        let (th, lo, hi) = range;
        let d = b - a;
        let len = d.norm();
        let reach = self.robot.circumscribed_radius();
        let pose = |s: f64, h: f64| (a + d * s, th + h);
        let mut best = f64::INFINITY;
        let mut stack = vec![(0.0f64, 1.0f64, lo, hi)];
        while let Some((s0, s1, h0, h1)) = stack.pop() {
            let bar = target.unwrap_or(best);
            let (sm, hm) = (0.5 * (s0 + s1), 0.5 * (h0 + h1));
            let (p, t) = pose(sm, hm);
            let shift = 0.5 * len * (s1 - s0);
            if self.field.lower_bound(&p) - reach - shift >= bar {
                continue;
            }
            let c = self.clearance(&p, t);
            best = best.min(c);
            if target.is_some_and(|req| best < req) {
                return best;
            }
            if c - shift - reach * 0.5 * (h1 - h0) >= target.unwrap_or(best) {
                continue;
            }
            let (fine_s, fine_h) = (
                len * (s1 - s0) <= self.params.check_step,
                h1 - h0 <= self.params.heading_step,
            );
            if fine_s && fine_h {
                for (s, h) in [(s0, h0), (s0, h1), (s1, h0), (s1, h1)] {
                    let (p, t) = pose(s, h);
                    best = best.min(self.clearance(&p, t));
                }
                if target.is_some_and(|req| best < req) {
                    return best;
                }
            } else if !fine_s
                && (fine_h
                    || len * (s1 - s0) / self.params.check_step
                        >= (h1 - h0) / self.params.heading_step)
            {
                stack.push((s0, sm, h0, h1));
                stack.push((sm, s1, h0, h1));
            } else {
                stack.push((s0, s1, h0, hm));
                stack.push((s0, s1, hm, h1));
            }
        }
        best
    }

    /// Indices of the samples whose leg fails the footprint check anywhere, at any heading
    /// the tracker may hold there.
    pub fn failing_samples(&self, samples: &[Point]) -> Vec<usize> {
        let ranges = self.heading_ranges(samples);
        (1..samples.len())
            .filter(|&k| {
                ranges[k].is_some_and(|r| {
                    self.leg_min(&samples[k - 1], &samples[k], r, Some(self.required))
                        < self.required
                })
            })
            .collect()
    }

    /// Minimum exact clearance over the poses of every leg at the headings the tracker may
    /// hold, on the `check_step` × `heading_step` grid, metres.
    pub fn min_clearance(&self, samples: &[Point]) -> f64 {
        let ranges = self.heading_ranges(samples);
        let reach = self.robot.circumscribed_radius();
        let mut best = f64::INFINITY;
        for k in 1..samples.len() {
            let Some((th, lo, hi)) = ranges[k] else {
                continue;
            };
            let (a, d) = (samples[k - 1], samples[k] - samples[k - 1]);
            let n = ((d.norm() / self.params.check_step).ceil() as usize).max(1);
            let m = (((hi - lo) / self.params.heading_step).ceil() as usize).max(1);
            for i in 0..=n {
                let p = a + d * (i as f64 / n as f64);
                // The footprint keeps at least lower_bound − reach: skip positions that
                // cannot beat the current minimum.
                if self.field.lower_bound(&p) - reach >= best.min(1.0) {
                    continue;
                }
                for j in 0..=m {
                    best = best.min(self.clearance(&p, th + lo + (hi - lo) * j as f64 / m as f64));
                }
            }
        }
        best
    }
}

/// The validity the safety pipeline plans with: free on the disc-inflated grid, and the
/// footprint keeps its clearance along every motion at the motion's heading.
pub struct SafeValidity<'a> {
    /// Disc-inflated planning grid.
    pub grid: &'a Grid,
    /// Footprint checker.
    pub footprint: &'a FootprintChecker,
}

impl Validity for SafeValidity<'_> {
    fn point_free(&self, p: &Point) -> bool {
        !self.grid.point_blocked(p)
    }
    fn segment_free(&self, a: &Point, b: &Point) -> bool {
        self.grid.segment_free(a, b) && self.footprint.segment_ok(a, b)
    }
    fn bounds(&self) -> (Point, Point) {
        (self.grid.origin(), self.grid.max_corner())
    }
}

/// Samples failing the grid check or the footprint check (sorted, unique).
pub fn safety_failures(grid: &Grid, footprint: &FootprintChecker, samples: &[Point]) -> Vec<usize> {
    let mut bad = collisions(grid, samples);
    bad.extend(footprint.failing_samples(samples));
    bad.sort_unstable();
    bad.dedup();
    bad
}

/// What the safety stage achieved.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SafetyReport {
    /// D_s, metres.
    pub clearance: f64,
    /// Tracking tolerance, metres.
    pub tracking_tolerance: f64,
    /// D_s + tracking tolerance: what every planned pose had to keep, metres.
    pub required_clearance: f64,
    /// Smallest footprint clearance over the final smoothed path, metres.
    pub min_planned_clearance: f64,
    /// Whether the final path keeps the required clearance everywhere.
    pub met: bool,
    /// Whole-path re-plans used.
    pub replans: usize,
    /// Disc inflation radius of the search, metres.
    pub search_radius: f64,
}
