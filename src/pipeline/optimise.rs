//! The optimisation mode (`--optimise`): any-angle and taut-band seeds, their failing
//! spans re-planned locally, ends that leave a wall straight; the shortest passing plan.

use super::standard::check_free;
use super::timing::charged;
use super::{Plan, Prepared, Query, Safety, Source, DETOUR_RATIO, OPTIMISE_MARGIN_CELLS};
use std::time::Instant;

use crate::collision::FootprintChecker;
use crate::geom::{Point, Vector};
use crate::map::Grid;
use crate::plan::anyangle::{nudged, theta_star, AnyAngle};
use crate::plan::{PlanError, Planner, RawPath, RrtConnect, RrtParams, Tree};
use crate::rng::{stream, Rng};
use crate::validity::{collisions, Checker};

impl Prepared {
    /// The optimisation mode: in the safety mode first the taut band (kept when it passes
    /// within [`DETOUR_RATIO`]), then the any-angle seeds, then, when none passes or the best
    /// is more than [`DETOUR_RATIO`] times the planning grid's any-angle length (a margin
    /// closed the short way, or the corners needed room), RRT-Connect with shortcuts and
    /// in the safety mode the taut SE(2) search; the shortest passing plan wins. Its time
    /// is the whole search's.
    pub(super) fn plan_optimised(
        &self,
        start: Point,
        goal: Point,
        seed: u64,
    ) -> Result<Plan, PlanError> {
        let q = Query { start, goal, seed };
        let t = Instant::now();
        let len = |p: &Plan| crate::geom::path_length(&p.smoothed.samples);
        let met = |p: &Plan| p.safety.as_ref().is_some_and(|s| s.met);
        let mut passing: Vec<Plan> = Vec::new();
        // The planning grid's Theta* path, searched once: the band's seed and the reference
        // length, searched only when there is a band to pull or a plan to judge.
        let shortest = std::cell::OnceCell::new();
        let shortest = || shortest.get_or_init(|| theta_star(&self.inflated, start, goal));
        if self.safety.is_some() {
            if let Some(path) = shortest() {
                passing.extend(self.band_plan(q, path));
            }
        }
        let far = |b: Option<&Plan>| match b {
            None => true,
            Some(p) => shortest()
                .as_ref()
                .is_some_and(|r| len(p) > DETOUR_RATIO * r.length),
        };
        // A band within the detour ratio is kept: a seed is rarely shorter, and the band
        // is smooth where the seeds are repaired polylines.
        if !passing.is_empty() && !far(passing.first()) {
            return Ok(charged(passing.swap_remove(0), t));
        }
        // The first passing seed within 2 % of the
        // shortest passing one wins: a margin can close a gap and force a detour, while
        // the last seed (the planning grid itself) is often followed as a polyline.
        passing.extend(self.seed_plans(q));
        let shortest = passing.iter().map(len).fold(f64::INFINITY, f64::min);
        let mut best = passing
            .into_iter()
            .find(|p| len(p) <= SEED_TIE_RATIO * shortest);
        let mut err = None;
        if far(best.as_ref()) {
            match self.plan_standard(start, goal, seed) {
                Ok(q) if best.as_ref().is_none_or(|p| len(&q) < len(p)) => best = Some(q),
                Ok(_) => {}
                Err(e) => err = Some(e),
            }
        }
        if let Some(safety) = &self.safety {
            // At a fixed heading the search only translates, at the query's heading.
            let searched = best.as_ref().is_some_and(|p| p.source == Source::Se2Search);
            if !searched && far(best.as_ref()) {
                if let Ok(q) = self.se2_fallback(safety, start, goal, seed, &mut None) {
                    if met(&q) && best.as_ref().is_none_or(|p| len(&q) < len(p)) {
                        best = Some(q);
                    }
                }
            }
        }
        match best {
            Some(p) => Ok(charged(p, t)),
            // No plan means RRT-Connect ran (nothing was near enough to skip it) and
            // failed, so `err` holds its cause; the seeds' own failures are not kept.
            None => Err(err.unwrap_or(PlanError::NoSeedPath {
                grid: self.seed_grids.len(),
            })),
        }
    }

    /// The taut band's plan: the first band width (`BAND_EXTRA`) whose plan keeps the
    /// requirement, pulled from the planning grid's Theta* `path`.
    fn band_plan(&self, q: Query, path: &AnyAngle) -> Option<Plan> {
        let safety = self.safety.as_ref()?;
        (0..BAND_EXTRA.len() as u64).find_map(|k| {
            let r = self.safety_round(safety, q, k, Source::TautBand, Some(path));
            r.ok().filter(|p| p.safety.as_ref().is_some_and(|s| s.met))
        })
    }

    /// The passing plans of the any-angle seeds, seed grid by seed grid (`attempt` k
    /// selects seed grid k): collision-free on the planning grid in the paper mode,
    /// keeping the requirement in the safety mode.
    fn seed_plans(&self, q: Query) -> Vec<Plan> {
        (0..self.seed_grids.len() as u64)
            .filter_map(|k| match &self.safety {
                None => self
                    .plan_once(&self.inflated, q, k, Source::AnyAngle, None)
                    .ok()
                    .filter(|p| p.collision_free),
                Some(safety) => self
                    .safety_round(safety, q, k, Source::AnyAngle, None)
                    .ok()
                    .filter(|p| p.safety.as_ref().is_some_and(|s| s.met)),
            })
            .collect()
    }

    /// The optimisation mode's raw path: Theta* on the seed grid, both ends free there.
    pub(super) fn any_angle_seed<C: Checker + ?Sized>(
        &self,
        c: &C,
        start: Point,
        goal: Point,
        k: usize,
        seed: u64,
    ) -> Result<RawPath, PlanError> {
        let grown = self.seed_grids.get(k).ok_or_else(|| PlanError::Param {
            name: "attempt".into(),
            value: k.to_string(),
            reason: format!("selects a seed grid; there are {}", self.seed_grids.len()),
        })?;
        check_free(&self.inflated, start, goal)?;
        // An end within the margin of an obstacle: the margin is lifted around it (within
        // the margin + 1 cells, where the planning grid is free) so the seed can leave.
        let mut carved;
        let grid = if grown.point_blocked(&start) || grown.point_blocked(&goal) {
            carved = grown.clone();
            let r = OPTIMISE_MARGIN_CELLS as i64 + 1;
            for p in [start, goal] {
                let (ci, cj) = self.inflated.cell_of(&p);
                for j in cj - r..=cj + r {
                    for i in ci - r..=ci + r {
                        if !self.inflated.blocked_at(i, j) {
                            carved.set(i, j, false);
                        }
                    }
                }
            }
            &carved
        } else {
            grown
        };
        let a = theta_star(grid, start, goal).ok_or(PlanError::NoSeedPath { grid: k })?;
        let points = nudged(grid, &a.points);
        let points = crate::geom::densify(&points, SEED_SPACING_CELLS * grid.resolution())?;
        let mut rng = Rng::new(seed, stream::seed_shortcut(k as u64));
        Ok(RawPath {
            points: splice_failing(c, points, &self.params.rrt, &mut rng)?,
            trees: [Tree::new(start), Tree::new(goal)],
            iterations: a.expansions,
            headings: None,
        })
    }
}

/// Passing seeds within this ratio of the shortest count as equally short, and the first
/// of them in the order of [`Prepared::seed_grids`] wins (a few centimetres of length buy
/// a grown margin). The same 2 % as [`DETOUR_RATIO`], a different comparison: seed against
/// seed, not plan against the any-angle length.
const SEED_TIE_RATIO: f64 = 1.02;

/// Spacing of the optimisation mode's seed points, cells: RDP prunes them back to the
/// corners, while the repair's raw-waypoint fallback gets a dense polyline to hug.
pub(super) const SEED_SPACING_CELLS: f64 = 5.0;

/// Seed vertices kept clear of a failing span on each side before it is re-planned.
pub(super) const SPLICE_PAD: usize = 2;

/// Iterations of one local re-plan of a seed span (bounded: a span is short).
pub(super) const SPLICE_ITERATIONS: usize = 20_000;

/// The seed with every run of failing legs (the footprint of the safety mode, which the
/// grid search cannot see: a rectangle leaving a wall at the wrong heading, a corner
/// taken too tight) re-planned by RRT-Connect under `c` between free vertices a little
/// before and after it. Local, so the seed's homotopy class and length are kept.
pub(super) fn splice_failing<C: Checker + ?Sized>(
    c: &C,
    points: Vec<Point>,
    rrt: &RrtParams,
    rng: &mut Rng,
) -> Result<Vec<Point>, PlanError> {
    let bad = collisions(c, &points);
    if bad.is_empty() || bad[0] == 0 {
        // A start that fails its own check cannot be fixed here; the checks after say so.
        return Ok(points);
    }
    let last = points.len() - 1;
    // Spans [a, b] of vertices to replace, padded and merged.
    let mut spans: Vec<(usize, usize)> = Vec::new();
    for &k in &bad {
        let mut a = (k - 1).saturating_sub(SPLICE_PAD);
        while a > 0 && !c.point_free(&points[a]) {
            a -= 1;
        }
        let mut b = (k + SPLICE_PAD).min(last);
        while b < last && !c.point_free(&points[b]) {
            b += 1;
        }
        match spans.last_mut() {
            Some(s) if a <= s.1 => s.1 = s.1.max(b),
            _ => spans.push((a, b)),
        }
    }
    let local = RrtConnect::new(RrtParams {
        max_iterations: rrt.max_iterations.min(SPLICE_ITERATIONS),
        ..*rrt
    });
    let mut out = Vec::with_capacity(points.len());
    let mut next = 0;
    for (a, b) in spans {
        out.extend_from_slice(&points[next..a]);
        let part = local.plan(c, points[a], points[b], rng)?;
        out.extend_from_slice(&part.points[..part.points.len() - 1]);
        next = b;
    }
    out.extend_from_slice(&points[next..]);
    Ok(out)
}

/// Distances beyond the planning grid's search radius at which the taut-band seed is
/// tried, metres, tightest first: at a corner the band runs on an arc this much wider
/// than the disc the search plans for, which the tracker's heading window and pure
/// pursuit's corner cut (about L² / 2R) need. Round a 10 cm wall end the heading window
/// (±0.1 m of arc) turns the rectangle's side onto the end face and needs about 4 cm; the
/// steps are fine because each costs length on every corner (maze median 1.031 with 2.5 /
/// 5 / 10 cm, 1.017 with these).
pub(super) const BAND_EXTRA: [f64; 6] = [0.025, 0.032, 0.04, 0.05, 0.065, 0.1];

/// The taut-band seed: `a`, Theta* on the planning grid, pulled taut at the search
/// radius plus `BAND_EXTRA[attempt]` from the true obstacles.
pub(super) fn band_seed(
    grid: &Grid,
    safety: &Safety,
    start: Point,
    goal: Point,
    attempt: u64,
    a: &AnyAngle,
) -> Result<RawPath, PlanError> {
    let extra = *BAND_EXTRA
        .get(attempt as usize)
        .ok_or_else(|| PlanError::Param {
            name: "attempt".into(),
            value: attempt.to_string(),
            reason: format!("selects a band margin; there are {}", BAND_EXTRA.len()),
        })?;
    check_free(grid, start, goal)?;
    let target = safety.params.search_radius(&safety.robot) + extra;
    let checker = &safety.checker;
    let (index, field) = (checker.index(), checker.field());
    let ramp = Some(crate::band::EndRamp {
        base: safety.params.search_radius(&safety.robot),
        rate: END_RAMP_RATE,
    });
    let free = crate::band::taut_band(index, field, &a.points, target, (0.0, 0.0), ramp);
    // The tracker starts along the first leg and arrives along the last: an end near a
    // wall leaves (and arrives) straight along the nearest direction its footprint takes,
    // far enough that the turn onto the band keeps the clearance too.
    let n = free.len();
    let dirs = [
        departure(grid, checker, start, free[1] - free[0]),
        departure(grid, checker, goal, free[n - 2] - free[n - 1]),
    ];
    let mut points = free;
    if dirs.iter().any(Option::is_some) {
        for length in DEPART {
            // Each departure straight and clear over its whole length.
            let fits = |end: Point, u: Option<Vector>| {
                u.is_none_or(|u| {
                    let q = end + u * length;
                    grid.segment_free(&end, &q) && checker.segment_ok(&end, &q)
                })
            };
            if !(fits(start, dirs[0]) && fits(goal, dirs[1])) {
                break;
            }
            let mut anchored = a.points.clone();
            if let Some(u) = dirs[0] {
                anchored.insert(1, start + u * length);
            }
            if let Some(u) = dirs[1] {
                anchored.insert(anchored.len() - 1, goal + u * length);
            }
            let fixed = (
                if dirs[0].is_some() { length } else { 0.0 },
                if dirs[1].is_some() { length } else { 0.0 },
            );
            points = crate::band::taut_band(index, field, &anchored, target, fixed, ramp);
            if ends_clear(checker, &points, length + DEPART_CHECK) {
                break;
            }
        }
    }
    Ok(RawPath {
        points,
        trees: [Tree::new(start), Tree::new(goal)],
        iterations: a.expansions,
        headings: None,
    })
}

/// Lengths of the straight departure from (and arrival at) an end whose band direction
/// the footprint cannot take, metres, shortest first: past the heading window at least,
/// and longer when the turn onto the band still swings a corner into the wall.
pub(super) const DEPART: [f64; 3] = [0.3, 0.6, 1.0];

/// Growth rate of the band's clearance above the search radius away from an end beside
/// a wall, 1/m: the rectangle's half length (0.25 m) lets it turn away at 4 × the slack
/// per metre, and the heading window (0.1 m ahead) takes a third of that.
pub(super) const END_RAMP_RATE: f64 = 2.5;

/// Arc length past a departure over which the band's footprint is checked, metres.
pub(super) const DEPART_CHECK: f64 = 0.5;

/// Headings tried for a departure besides those along the nearest wall (every 2°).
pub(super) const DEPART_HEADINGS: usize = 180;

/// `None` when the footprint moves `DEPART[0]` metres from `end` along `dir` keeping the
/// clearance; else the nearest direction within 90° (then along the nearest wall, then
/// any) for which it does, free on `grid` too (`None` when there is none: the checks after judge the band
/// as it is).
pub(super) fn departure(
    grid: &Grid,
    checker: &FootprintChecker,
    end: Point,
    dir: Vector,
) -> Option<Vector> {
    let ok = |u: Vector| {
        let q = end + u * DEPART[0];
        grid.segment_free(&end, &q) && checker.segment_ok(&end, &q)
    };
    let u0 = dir.try_normalize(1e-12)?;
    if ok(u0) {
        return None;
    }
    let th0 = u0.y.atan2(u0.x);
    let step = std::f64::consts::TAU / DEPART_HEADINGS as f64;
    // Along the nearest wall: the directions that keep the distance to it.
    let along = checker
        .index()
        .nearest_point(&end, 1.0)
        .and_then(|(_, q)| (end - q).try_normalize(1e-12))
        .map(|v| {
            let mut t = [Vector::new(-v.y, v.x), Vector::new(v.y, -v.x)];
            t.sort_by(|a, b| b.dot(&u0).total_cmp(&a.dot(&u0)));
            t
        });
    // Nearest the band's direction first: a departure tilted away from the wall gains
    // the room to turn onto the band; along the wall only when no tilt fits.
    let ladder = |range: std::ops::RangeInclusive<usize>| {
        range
            .flat_map(move |k| [th0 + k as f64 * step, th0 - k as f64 * step])
            .map(|t| Vector::new(t.cos(), t.sin()))
    };
    ladder(1..=DEPART_HEADINGS / 4)
        .chain(along.into_iter().flatten())
        .chain(ladder(DEPART_HEADINGS / 4 + 1..=DEPART_HEADINGS / 2))
        .find(|&u| ok(u))
}

/// Whether the footprint keeps the clearance over the first and last `span` metres of
/// `points` (at the headings the tracker may hold).
pub(super) fn ends_clear(checker: &FootprintChecker, points: &[Point], span: f64) -> bool {
    let within = |pts: &[Point]| {
        let mut s = 0.0;
        let mut k = 1;
        while k < pts.len() && s < span {
            s += (pts[k] - pts[k - 1]).norm();
            k += 1;
        }
        k
    };
    let head = within(points);
    let rev: Vec<Point> = points.iter().rev().copied().collect();
    let tail = within(&rev);
    checker.failing_samples(&points[..head]).is_empty()
        && checker.failing_samples(&rev[..tail]).is_empty()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{Cell, OccupancyMap};
    use crate::pipeline::PipelineParams;
    use crate::world::World;

    /// 4 m × 2 m at 0.05 m/cell, a wall at x = 2 m with a gap of `gap` metres (0: none).
    fn walled(gap: f64) -> World {
        let (w, h, res) = (80, 40, 0.05);
        let cells = (0..w * h)
            .map(|c| {
                let (i, j) = (c % w, c / w);
                let y = (j as f64 + 0.5) * res;
                let in_gap = (y - 1.0).abs() < gap / 2.0;
                if (39..41).contains(&i) && !in_gap {
                    Cell::Occupied
                } else {
                    Cell::Free
                }
            })
            .collect();
        World::from_map(OccupancyMap {
            name: "walled".into(),
            width: w,
            height: h,
            resolution: res,
            origin: Point::origin(),
            cells,
        })
    }

    fn optimising(world: &World) -> Prepared {
        let params = PipelineParams {
            optimise: true,
            ..PipelineParams::default()
        };
        Prepared::new(world, params).unwrap()
    }

    #[test]
    fn unconnected_ends_are_no_seed_path_not_a_budget() {
        let world = walled(0.0);
        let p = optimising(&world);
        let (a, b) = (Point::new(0.5, 1.0), Point::new(3.5, 1.0));
        for k in 0..p.seed_grids.len() {
            let e = p.any_angle_seed(&p.inflated, a, b, k, 1).unwrap_err();
            assert_eq!(e, PlanError::NoSeedPath { grid: k });
            assert_eq!(e.termination(), crate::plan::Termination::Failed);
        }
        let past = p.seed_grids.len();
        let e = p.any_angle_seed(&p.inflated, a, b, past, 1).unwrap_err();
        assert!(
            matches!(e, PlanError::Param { ref name, .. } if name == "attempt"),
            "{e}"
        );
    }

    #[test]
    fn a_gap_wider_than_the_margins_gives_a_seed_through_it() {
        let world = walled(1.0);
        let p = optimising(&world);
        let (a, b) = (Point::new(0.5, 0.3), Point::new(3.5, 0.3));
        let raw = p.any_angle_seed(&p.inflated, a, b, 0, 1).unwrap();
        let (first, last) = (raw.points[0], *raw.points.last().unwrap());
        assert!((first - a).norm() < 1e-9 && (last - b).norm() < 1e-9);
        // It crosses the wall inside the gap (0.5 m to 1.5 m).
        let crossing = raw
            .points
            .windows(2)
            .find(|w| (w[0].x - 2.0) * (w[1].x - 2.0) <= 0.0)
            .unwrap();
        let f = (2.0 - crossing[0].x) / (crossing[1].x - crossing[0].x);
        let y = crossing[0].y + f * (crossing[1].y - crossing[0].y);
        assert!((0.5..1.5).contains(&y), "crosses x = 2 m at y = {y}");
    }
}
