//! Footprint checks: does the oriented robot rectangle keep a required distance from the
//! true obstacles, at a pose, along a motion, over the headings a tracker may hold?
//!
//! Exact f64 rectangle distances behind a conservative distance-field shortcut: a centre
//! farther than the circumscribed radius plus the requirement from every obstacle is
//! valid at any heading without the exact query.

use super::rects::{obstacle_rects, ObstacleIndex};
use crate::geom::{wrap_angle, Point, Vector};
use crate::map::{DistanceField, Grid};
use crate::params::{distance, ParamError};
use crate::robot::Robot;

/// What a footprint check requires and how finely it searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootprintCheck {
    /// Clearance every checked pose must keep, metres.
    pub required: f64,
    /// Spacing of checks along a motion, metres (branch-and-bound leaf size).
    pub check_step: f64,
    /// Heading step of the checks, radians (leaf size).
    pub heading_step: f64,
    /// Arc length behind and ahead whose tangent headings the tracker may hold, metres.
    pub heading_window: f64,
}

/// Finest check spacing, metres, and heading step, radians (0.1 mm, 10⁻⁴ rad): a finer
/// one would only multiply the work of every check.
pub const MIN_CHECK_STEP: f64 = 1e-4;

impl FootprintCheck {
    /// Checks the requirement (a distance of at most 10 km), the spacings (at least
    /// [`MIN_CHECK_STEP`], a check step of at most 10 km and a heading step of at most π)
    /// and the heading window.
    pub fn validate(&self) -> Result<(), ParamError> {
        distance("required_clearance", self.required)?;
        let step = |name, v: f64, hi: f64| {
            if v.is_finite() && (MIN_CHECK_STEP..=hi).contains(&v) {
                Ok(())
            } else {
                Err(ParamError::new(
                    name,
                    v,
                    "must be at least 1e-4 (0.1 mm, or rad) and finite",
                ))
            }
        };
        step("check_step", self.check_step, crate::params::MAX_SIZE)?;
        step("heading_step", self.heading_step, std::f64::consts::PI)?;
        distance("heading_window", self.heading_window)
    }
}

/// Footprint clearance queries against a world's true obstacles.
#[derive(Clone, Debug)]
pub struct FootprintChecker {
    index: ObstacleIndex,
    field: DistanceField,
    robot: Robot,
    /// The footprint's circumscribed radius about the rotation centre: how far a point
    /// of it moves per radian of turn, and the disc that holds it at any heading.
    reach: f64,
    required: f64,
    params: FootprintCheck,
}

/// Whether a pose is finite (a NaN or infinite one is never free).
fn finite_pose(p: &Point, theta: f64) -> bool {
    p.x.is_finite() && p.y.is_finite() && theta.is_finite()
}

/// Whether a motion's end poses and clearance bounds are all finite or +∞ bounds.
fn finite_motion(a: &[f64; 3], b: &[f64; 3], ca: f64, cb: f64) -> bool {
    a.iter().chain(b).all(|v| v.is_finite()) && !ca.is_nan() && !cb.is_nan()
}

fn heading(v: Vector) -> f64 {
    v.y.atan2(v.x)
}

impl FootprintChecker {
    /// A checker for `robot` against the true obstacles of `grid` (occupied and unknown
    /// cells, walls past the map edge).
    ///
    /// Spacings below [`MIN_CHECK_STEP`] (or not finite) are raised to it, so every check
    /// ends; [`FootprintCheck::validate`] refuses them with a typed error first.
    pub fn new(grid: &Grid, robot: Robot, mut params: FootprintCheck) -> Self {
        let floor = |v: f64| {
            if v >= MIN_CHECK_STEP {
                v
            } else {
                MIN_CHECK_STEP
            }
        };
        params.check_step = floor(params.check_step);
        params.heading_step = floor(params.heading_step);
        FootprintChecker {
            index: ObstacleIndex::build(obstacle_rects(grid)),
            field: DistanceField::new(grid),
            reach: robot.footprint.circumscribed_radius(),
            robot,
            required: params.required,
            params,
        }
    }

    /// The robot whose footprint is checked.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The clearance every checked pose must keep, metres.
    pub fn required(&self) -> f64 {
        self.required
    }

    /// The obstacle index (exact rectangle distances).
    pub fn index(&self) -> &ObstacleIndex {
        &self.index
    }

    /// The distance field (conservative lower bounds).
    pub fn field(&self) -> &DistanceField {
        &self.field
    }

    /// Exact signed clearance of the footprint at (p, θ), metres.
    ///
    /// A pose that is not finite has no clearance: −∞ (never free, and it stays the
    /// minimum of any set of clearances it joins).
    pub fn clearance(&self, p: &Point, theta: f64) -> f64 {
        if !finite_pose(p, theta) {
            return f64::NEG_INFINITY;
        }
        self.index
            .clearance(&self.robot.footprint.place(p.x, p.y, theta))
    }

    /// `min(clearance, cap)` at pose (p, θ): exact below `cap` (see
    /// [`ObstacleIndex::clearance_capped`]).
    fn clearance_capped(&self, p: &Point, theta: f64, cap: f64) -> f64 {
        self.index
            .clearance_capped(&self.robot.footprint.place(p.x, p.y, theta), cap)
    }

    /// `min(best, clearance at (p, θ))`. Below the minimum so far the capped value is the
    /// exact one, and above it the minimum itself: the same minimum, from a search of the
    /// footprint's neighbourhood only (the first one, with nothing to cap by, is exact).
    fn lower_min(&self, best: f64, p: &Point, theta: f64) -> f64 {
        if best.is_finite() && finite_pose(p, theta) {
            best.min(self.clearance_capped(p, theta, best))
        } else {
            best.min(self.clearance(p, theta))
        }
    }

    /// Whether the footprint at (p, θ) keeps the required clearance.
    pub fn pose_ok(&self, p: &Point, theta: f64) -> bool {
        if !finite_pose(p, theta) {
            return false;
        }
        if self.field.lower_bound(p) >= self.reach + self.required {
            return true;
        }
        // min(clearance, required) reaches `required` exactly when the clearance does, and
        // the capped query searches only the footprint's neighbourhood.
        self.clearance_capped(p, theta, self.required) >= self.required
    }

    /// A lower bound of the footprint's clearance at pose `[x, y, θ]`: the distance
    /// field's when it already reaches `skip_above` (no exact query needed), else the exact
    /// value (returned with `true`).
    pub fn pose_bound(&self, pose: &[f64; 3], skip_above: f64) -> (f64, bool) {
        let p = Point::new(pose[0], pose[1]);
        if !finite_pose(&p, pose[2]) {
            return (f64::NEG_INFINITY, true);
        }
        let lb = self.field.lower_bound(&p) - self.reach;
        if lb >= skip_above {
            (lb, false)
        } else {
            (self.clearance(&p, pose[2]), true)
        }
    }

    /// The motion a → b's Lipschitz reach (length + R·|Δθ|, the shorter turn) and its
    /// mid-pose.
    fn reach_and_mid(&self, a: &[f64; 3], b: &[f64; 3]) -> (f64, [f64; 3]) {
        let dth = wrap_angle(b[2] - a[2]);
        let reach = (b[0] - a[0]).hypot(b[1] - a[1]) + self.reach * dth.abs();
        let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), a[2] + 0.5 * dth];
        (reach, mid)
    }

    /// Proven lower bound of the clearance over the straight, uniformly rotating motion
    /// from pose `a` (clearance bound `ca`) to `b` (`cb`). The signed clearance is
    /// 1-Lipschitz in translation and R-Lipschitz in rotation (R the circumscribed radius),
    /// so a motion of length d and turn Δθ keeps min(ca, cb) − (d + R·|Δθ|) / 2; motions
    /// whose bound falls short of `target` are bisected with exact queries until proven or
    /// below 0.1 mm of motion.
    pub fn prove_motion(&self, a: &[f64; 3], b: &[f64; 3], ca: f64, cb: f64, target: f64) -> f64 {
        if !finite_motion(a, b, ca, cb) {
            return f64::NEG_INFINITY;
        }
        let (reach, m) = self.reach_and_mid(a, b);
        let bound = ca.min(cb) - 0.5 * reach;
        if bound >= target || reach < 1e-4 {
            return bound;
        }
        let (cm, _) = self.pose_bound(&m, target + 0.05);
        self.prove_motion(a, &m, ca, cm, target)
            .min(self.prove_motion(&m, b, cm, cb, target))
    }

    /// Whether the motion of [`prove_motion`](Self::prove_motion) provably keeps `target`;
    /// stops at the first pose found below it.
    pub fn motion_ok(&self, a: &[f64; 3], b: &[f64; 3], ca: f64, cb: f64, target: f64) -> bool {
        if !(finite_motion(a, b, ca, cb) && ca >= target && cb >= target) {
            return false;
        }
        let (reach, m) = self.reach_and_mid(a, b);
        if ca.min(cb) - 0.5 * reach >= target {
            return true;
        }
        if reach < 1e-4 {
            return false;
        }
        let (cm, _) = self.pose_bound(&m, target + 0.05);
        self.motion_ok(a, &m, ca, cm, target) && self.motion_ok(&m, b, cm, cb, target)
    }

    /// Whether the footprint, heading along `a → b`, keeps the clearance all along.
    pub fn segment_ok(&self, a: &Point, b: &Point) -> bool {
        if !(finite_pose(a, 0.0) && finite_pose(b, 0.0)) {
            return false;
        }
        let d = b - a;
        let len = d.norm();
        if len == 0.0 {
            return true;
        }
        self.leg_min(a, b, (heading(d), 0.0, 0.0), self.required) >= self.required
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
        let mut extremes = WindowExtremes::new(&th);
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
                let window = lo_idx..=hi_idx.max(k);
                let (tmin, tmax) = extremes.slide(window.clone());
                // Rounded subtraction is monotone, so when neither extreme wraps no heading
                // between them does, and the offsets' extremes are the extremes' offsets:
                // the same numbers as the loop below, without it.
                let (dmin, dmax) = (tmin - th[k], tmax - th[k]);
                if dmin > -std::f64::consts::PI && dmax <= std::f64::consts::PI {
                    return Some((th[k], dmin.min(0.0), dmax.max(0.0)));
                }
                let (mut lo, mut hi) = (0.0f64, 0.0f64);
                for &t in &th[window] {
                    if !t.is_nan() {
                        let d = wrap_angle(t - th[k]);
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
    /// Returns the smallest clearance found, stopping as soon as a pose is below `target`
    /// (so `>= target` means the whole leg is safe; values above it are only bounds).
    fn leg_min(&self, a: &Point, b: &Point, range: (f64, f64, f64), target: f64) -> f64 {
        let (th, lo, hi) = range;
        let d = b - a;
        let len = d.norm();
        let reach = self.reach;
        let pose = |s: f64, h: f64| (a + d * s, th + h);
        let mut best = f64::INFINITY;
        let mut stack = vec![(0.0f64, 1.0f64, lo, hi)];
        while let Some((s0, s1, h0, h1)) = stack.pop() {
            let (sm, hm) = (0.5 * (s0 + s1), 0.5 * (h0 + h1));
            let (p, t) = pose(sm, hm);
            let shift = 0.5 * len * (s1 - s0);
            if self.field.lower_bound(&p) - reach - shift >= target {
                continue;
            }
            // A value past the pruning threshold below is as good as exact.
            let c = self.clearance_capped(&p, t, target + shift + reach * 0.5 * (h1 - h0) + 1e-9);
            best = best.min(c);
            if best < target {
                return best;
            }
            if c - shift - reach * 0.5 * (h1 - h0) >= target {
                continue;
            }
            let (fine_s, fine_h) = (
                len * (s1 - s0) <= self.params.check_step,
                h1 - h0 <= self.params.heading_step,
            );
            if fine_s && fine_h {
                for (s, h) in [(s0, h0), (s0, h1), (s1, h0), (s1, h1)] {
                    let (p, t) = pose(s, h);
                    best = best.min(self.clearance_capped(&p, t, target));
                }
                if best < target {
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
    /// A sample that is not finite fails, with the legs on both sides of it.
    pub fn failing_samples(&self, samples: &[Point]) -> Vec<usize> {
        let ranges = self.heading_ranges(samples);
        let bad = |k: usize| !finite_pose(&samples[k], 0.0);
        (1..samples.len())
            .filter(|&k| {
                bad(k - 1)
                    || bad(k)
                    || ranges[k].is_some_and(|r| {
                        self.leg_min(&samples[k - 1], &samples[k], r, self.required) < self.required
                    })
            })
            .collect()
    }

    /// Minimum exact clearance of a path planned with headings (`headings[k]` that of the
    /// leg leaving sample `k`): every sample at the heading it is reached with and the one
    /// it leaves with, and `check_step` apart along each leg, metres.
    /// A sample or heading that is not finite gives −∞.
    pub fn min_clearance_planned(&self, samples: &[Point], headings: &[f64]) -> f64 {
        let finite = samples.iter().all(|p| finite_pose(p, 0.0));
        if !(finite && headings.iter().all(|h| h.is_finite())) {
            return f64::NEG_INFINITY;
        }
        let mut best = f64::INFINITY;
        for k in 1..samples.len().min(headings.len()) {
            let (a, d) = (samples[k - 1], samples[k] - samples[k - 1]);
            let n = ((d.norm() / self.params.check_step).ceil() as usize).max(1);
            for i in 0..=n {
                best = self.lower_min(best, &(a + d * (i as f64 / n as f64)), headings[k - 1]);
            }
            best = self.lower_min(best, &samples[k], headings[k]);
        }
        best
    }

    /// Minimum exact clearance over the poses of every leg at the headings the tracker may
    /// hold, on the `check_step` × `heading_step` grid, metres.
    /// A sample that is not finite gives −∞.
    pub fn min_clearance(&self, samples: &[Point]) -> f64 {
        if !samples.iter().all(|p| finite_pose(p, 0.0)) {
            return f64::NEG_INFINITY;
        }
        let ranges = self.heading_ranges(samples);
        let reach = self.reach;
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
                // cannot beat the current minimum (the first is always measured, so the
                // result is finite and exact even on a path far from everything).
                if self.field.lower_bound(&p) - reach >= best {
                    continue;
                }
                for j in 0..=m {
                    best = self.lower_min(best, &p, th + lo + (hi - lo) * j as f64 / m as f64);
                }
            }
        }
        best
    }
}

/// The smallest and largest of the finite values in a window that only ever slides
/// forward (both ends non-decreasing), in amortised constant time: the candidates for
/// either extreme kept in a queue, in index order.
struct WindowExtremes<'a> {
    values: &'a [f64],
    next: usize,
    mins: std::collections::VecDeque<usize>,
    maxs: std::collections::VecDeque<usize>,
}

impl<'a> WindowExtremes<'a> {
    fn new(values: &'a [f64]) -> Self {
        WindowExtremes {
            values,
            next: 0,
            mins: Default::default(),
            maxs: Default::default(),
        }
    }

    /// (min, max) over the finite values at `window`, which must start and end no earlier
    /// than the previous window; (+∞, −∞) when there are none.
    fn slide(&mut self, window: std::ops::RangeInclusive<usize>) -> (f64, f64) {
        let v = self.values;
        while self.next <= *window.end() {
            let (i, x) = (self.next, v[self.next]);
            self.next += 1;
            if x.is_nan() {
                continue;
            }
            while self.mins.back().is_some_and(|&j| v[j] >= x) {
                self.mins.pop_back();
            }
            self.mins.push_back(i);
            while self.maxs.back().is_some_and(|&j| v[j] <= x) {
                self.maxs.pop_back();
            }
            self.maxs.push_back(i);
        }
        for q in [&mut self.mins, &mut self.maxs] {
            while q.front().is_some_and(|&j| j < *window.start()) {
                q.pop_front();
            }
        }
        let pick =
            |q: &std::collections::VecDeque<usize>, none: f64| q.front().map_or(none, |&j| v[j]);
        (
            pick(&self.mins, f64::INFINITY),
            pick(&self.maxs, f64::NEG_INFINITY),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default robot's checker on an empty `cells` × `cells` map of 2 cm cells (walls
    /// outside its edges only), 2 cm / 0.05 rad steps and a 0.3 m heading window.
    fn empty_checker(cells: usize, required: f64) -> FootprintChecker {
        let grid = Grid::empty(cells, cells, 0.02, Point::origin());
        let params = FootprintCheck {
            required,
            check_step: 0.02,
            heading_step: 0.05,
            heading_window: 0.3,
        };
        FootprintChecker::new(&grid, Robot::default(), params)
    }

    #[test]
    fn min_clearance_is_finite_far_from_everything() {
        // An empty 10 m × 10 m map (walls outside its edges only) and a short straight
        // leg in the middle: every position is metres from a wall, none may be skipped
        // into an infinite minimum. Geometry: at (4, 5) heading 0 the 0.5 m × 0.3 m
        // footprint spans x 3.75–4.25, so the left edge is 3.75 m away.
        let checker = empty_checker(500, 0.07);
        let c = checker.min_clearance(&[Point::new(4.0, 5.0), Point::new(6.0, 5.0)]);
        assert!((c - 3.75).abs() < 1e-9, "{c}");
    }

    /// The heading ranges against the plain scan of every heading in each window, on
    /// paths that wind through ±π and that hold repeated samples (zero-length legs).
    #[test]
    fn heading_ranges_equal_the_plain_scan() {
        let checker = empty_checker(50, 0.0);
        let mut rng = crate::rng::Rng::new(5, 0);
        let mut next = || rng.next_f64();
        let (mut wrapped, mut total) = (0, 0);
        for path in 0..40 {
            let (mut p, mut h) = (Point::new(0.5, 0.5), next() * 6.0 - 3.0);
            let mut samples = vec![p];
            for _ in 0..400 {
                h += (next() - 0.5) * if path % 2 == 0 { 0.3 } else { 1.5 };
                let step = if next() < 0.05 { 0.0 } else { next() * 0.04 };
                p += Vector::new(h.cos(), h.sin()) * step;
                samples.push(p);
            }
            let got = checker.heading_ranges(&samples);
            let n = samples.len();
            let (mut cum, mut th) = (vec![0.0; n], vec![f64::NAN; n]);
            for k in 1..n {
                let d = samples[k] - samples[k - 1];
                cum[k] = cum[k - 1] + d.norm();
                if d.norm() >= 1e-12 {
                    th[k] = heading(d);
                }
            }
            for k in 0..n {
                if k == 0 || th[k].is_nan() {
                    assert_eq!(got[k], None);
                    continue;
                }
                // Every leg whose span comes within the window of this leg's span.
                let near = |j: usize| cum[j] >= cum[k - 1] - 0.3 && cum[j - 1] <= cum[k] + 0.3;
                let (mut lo, mut hi) = (0.0f64, 0.0f64);
                for j in (1..n).filter(|&j| near(j) && !th[j].is_nan()) {
                    let d = wrap_angle(th[j] - th[k]);
                    wrapped += usize::from((th[j] - th[k]).abs() > std::f64::consts::PI);
                    lo = lo.min(d);
                    hi = hi.max(d);
                }
                total += 1;
                assert_eq!(got[k], Some((th[k], lo, hi)), "path {path}, leg {k}");
            }
        }
        assert!(
            wrapped > 100 && total > 10_000,
            "{wrapped} wrapped of {total}"
        );
    }
}
