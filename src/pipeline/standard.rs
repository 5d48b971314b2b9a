//! The paper's pipeline and the safety rounds: one pass of inflate → plan → prune →
//! smooth → repair (`plan_once`), re-planned until the verdict holds, with the SE(2)
//! search as the fallback.

use super::optimise::band_seed;
use super::timing::{accumulate, micros, with_timing};
use super::{
    retry, Plan, Prepared, Query, Safety, Source, Timing, DEFAULT_SHORTCUT_ROUNDS, VERIFY_REPLANS,
};
use std::time::Instant;

use crate::geom::Point;
use crate::map::Grid;
use crate::plan::anyangle::AnyAngle;
use crate::plan::{plan_se2, PlanError, Planner, RawPath, RrtConnect, Se2Params};
use crate::prune::{prune, Pruned};
use crate::rng::{stream, Rng};
use crate::safety::{
    unmet_reason, FixedHeadingValidity, PredictionReport, SafeValidity, SafetyReport,
};
use crate::shortcut::shortcut;
use crate::smooth::{follow_polyline, repair, Repaired};
use crate::track::HeadingMode;
use crate::validity::{collisions, Checker, Validity};
use crate::verify::verify_route;

impl Prepared {
    /// [`Self::plan`] without the optimisation mode's seed.
    pub(super) fn plan_standard(
        &self,
        start: Point,
        goal: Point,
        seed: u64,
    ) -> Result<Plan, PlanError> {
        let q = Query { start, goal, seed };
        let Some(safety) = &self.safety else {
            return self.plan_once(&self.inflated, q, 0, Source::RrtConnect, None);
        };
        let outer = VERIFY_REPLANS;
        let mut timing: Option<Timing> = None;
        let primary = retry(
            outer,
            |round| {
                let r = self.safety_round(safety, q, round, Source::RrtConnect, None);
                if let Ok(p) = &r {
                    accumulate(&mut timing, &p.timing);
                }
                r
            },
            |p: &Plan| p.safety.as_ref().is_some_and(|s| s.met),
            |_| {},
        );
        let primary_err = match primary {
            Ok((best, _)) if best.safety.as_ref().is_some_and(|s| s.met) => {
                return Ok(with_timing(best, timing));
            }
            Ok((best, _)) => PlanError::Unsafe {
                reason: unmet_reason(best.safety.as_ref().expect("safety report")),
                primary: None,
                fallback: None,
            },
            Err(e) => e,
        };
        // The SE(2) search: for the planned-heading tracker it may also translate
        // sideways; for a fixed heading it only translates, at that heading.
        if !matches!(
            primary_err,
            PlanError::NoPath(_)
                | PlanError::TimeLimit { .. }
                | PlanError::NodeBudget(_)
                | PlanError::Unsafe { .. }
                | PlanError::StartBlocked(_)
                | PlanError::GoalBlocked(_)
        ) {
            return Err(primary_err);
        }
        // The disc search or the spline could not meet the requirement: search with the
        // heading, then smooth and verify that path the same way.
        let fallback = self.se2_fallback(safety, start, goal, seed, &mut timing);
        if let Ok(p) = &fallback {
            accumulate(&mut timing, &p.timing);
        }
        // At a fixed heading no grid judged the ends: the search's refusal is the one.
        let grid_ends = safety.drive.controller.heading != HeadingMode::Fixed;
        settle_fallback(primary_err, fallback, grid_ends).map(|p| with_timing(p, timing))
    }

    /// The SE(2) fallback: the default search, then a coarser one when the first runs out
    /// of expansions or its plan fails the check (`round` names the stage, see
    /// `se2_stage`). A search that is set aside adds its time to `timing`.
    pub(super) fn se2_fallback(
        &self,
        safety: &Safety,
        start: Point,
        goal: Point,
        seed: u64,
        timing: &mut Option<Timing>,
    ) -> Result<Plan, PlanError> {
        let q = Query { start, goal, seed };
        let t_fine = Instant::now();
        let mut fallback = self.safety_round(safety, q, 0, Source::Se2Search, None);
        let fine_us = micros(t_fine);
        // A lattice that holds no way proves nothing about a finer motion: at a fixed
        // heading (one heading, so the fine search ends fast) the coarse lattice, anchored
        // the same but stepping 15 cm, is tried after an exhausted fine one too. (The other
        // modes keep their measured behaviour; issue 26 item 4.)
        let fixed = safety.drive.controller.heading == HeadingMode::Fixed;
        let unmet = |r: &Result<Plan, PlanError>| match r {
            Ok(p) => !p.safety.as_ref().is_some_and(|s| s.met),
            Err(PlanError::Se2Exhausted(_)) => fixed,
            Err(e) => matches!(e, PlanError::Se2Budget(_)),
        };
        if unmet(&fallback) {
            let coarse = self.safety_round(safety, q, 1, Source::Se2Search, None);
            // The coarse lattice finding nothing proves nothing: then the fine search's
            // "gave up" stands.
            let coarse_exhausted = matches!(coarse, Err(PlanError::Se2Exhausted(_)));
            if coarse.is_ok() || (fallback.is_err() && !coarse_exhausted) {
                match &fallback {
                    Ok(p) => accumulate(timing, &p.timing),
                    // The search that gave up still took its time.
                    Err(_) => accumulate(
                        timing,
                        &Timing {
                            plan: fine_us,
                            total: fine_us,
                            ..Timing::default()
                        },
                    ),
                }
                fallback = coarse;
            }
        }
        fallback
    }

    /// One round of the safety pipeline: its re-plans until the planned path keeps
    /// D_s + tolerance, then the verdict (and, with a drive model, the predicted run).
    ///
    /// `path` is the planning grid's Theta* path, which the taut band starts from.
    pub(super) fn safety_round(
        &self,
        safety: &Safety,
        q: Query,
        round: u64,
        source: Source,
        path: Option<&AnyAngle>,
    ) -> Result<Plan, PlanError> {
        let fixed = fixed_heading(safety, q);
        let (sv, fv);
        let v: &dyn Checker = match fixed {
            Some(heading) => {
                fv = FixedHeadingValidity {
                    footprint: &safety.checker,
                    heading,
                    bounds: self.inflated.bounds(),
                };
                &fv
            }
            None => {
                sv = SafeValidity {
                    grid: &self.inflated,
                    footprint: &safety.checker,
                };
                &sv
            }
        };
        let mut timing: Option<Timing> = None;
        // The any-angle seed has no re-plans: its attempt number names the seed grid.
        let base = if matches!(source, Source::AnyAngle | Source::TautBand) {
            round
        } else {
            crate::safety::ATTEMPTS_PER_ROUND as u64 * round
        };
        // Re-plan the whole path on fresh seed streams while the requirement fails.
        // The SE(2) search is deterministic: re-running it would give the same path.
        let replans = match source {
            Source::RrtConnect => safety.params.replans,
            Source::Se2Search | Source::AnyAngle | Source::TautBand => 0,
        };
        let (mut best, replans) = retry(
            replans,
            |attempt| self.plan_once(v, q, base + attempt, source, path),
            |p: &Plan| p.smoothed.collision_free,
            |p: &Plan| accumulate(&mut timing, &p.timing),
        )?;
        best.timing = timing.unwrap_or_default();
        let planned = fixed.map(|h| (h, v));
        best.safety = Some(self.safety_report(safety, &mut best, round, source, replans, planned)?);
        Ok(best)
    }

    /// The safety stage of a round's plan: the planned footprint clearance (D_s +
    /// tolerance at the tracker's headings), then, when it holds, the verdict of the
    /// driving controller's predicted run. Both add their time to the plan's.
    ///
    /// `fixed` is a fixed-heading path's heading and the checker it was planned with
    /// (its samples' legs are proven with it); `None` for the other modes.
    fn safety_report(
        &self,
        safety: &Safety,
        best: &mut Plan,
        round: u64,
        source: Source,
        replans: usize,
        fixed: Option<(f64, &dyn Checker)>,
    ) -> Result<SafetyReport, PlanError> {
        let t_check = Instant::now();
        let samples = &best.smoothed.samples;
        let min = match (&best.smoothed.headings, fixed) {
            (Some(h), _) => safety.checker.min_clearance_planned(samples, h),
            (None, Some((h, _))) => safety
                .checker
                .min_clearance_planned(samples, &vec![h; samples.len()]),
            (None, None) => safety.checker.min_clearance(samples),
        };
        // The SE(2) search proved its own path driven with turns in place; the heading
        // window (a tracker that turns early or late) is left to the predicted run.
        let kept = min >= safety.params.required() - 1e-9;
        let planned_ok = match fixed {
            Some((_, c)) => c.failing_samples(samples).is_empty() && kept,
            None => {
                source == Source::Se2Search
                    || (safety.checker.failing_samples(samples).is_empty() && kept)
            }
        };
        let check_us = micros(t_check);
        best.timing.smooth += check_us;
        best.timing.total += check_us;
        let mut report = SafetyReport {
            clearance: safety.params.clearance,
            tracking_tolerance: safety.params.tracking_tolerance,
            required_clearance: safety.params.required(),
            min_planned_clearance: min,
            met: planned_ok,
            replans,
            search_radius: safety.params.search_radius(&safety.robot),
            prediction: None,
        };
        if planned_ok {
            let model = &safety.drive;
            let required = safety.params.clearance + model.margin;
            let t_verify = Instant::now();
            let verdict =
                verify_route(&safety.checker, model, &best.route(), required).map_err(|e| {
                    PlanError::Unsafe {
                        reason: e.to_string(),
                        primary: None,
                        fallback: None,
                    }
                })?;
            best.timing.verify = micros(t_verify);
            best.timing.total += best.timing.verify;
            report.met = verdict.holds(required);
            report.prediction = Some(PredictionReport {
                controller: model.controller.steering,
                heading: model.controller.heading,
                margin: model.margin,
                required_clearance: required,
                verdict,
                round: round as usize,
            });
        }
        Ok(report)
    }

    /// One pass of the pipeline with checker `c`; `attempt` selects the planner's seed
    /// stream (0 for the first attempt); `path` is the taut band's Theta* path. The
    /// stages in order: the raw path from `source`, the optional shortcut, the prune, the
    /// smoothing with its repair; each takes the previous stage's value.
    pub(super) fn plan_once<C: Checker + ?Sized>(
        &self,
        c: &C,
        q: Query,
        attempt: u64,
        source: Source,
        path: Option<&AnyAngle>,
    ) -> Result<Plan, PlanError> {
        let t0 = Instant::now();
        let raw = self.raw_path(c, q, attempt, source, path)?;
        let plan_us = micros(t0);
        let ts = Instant::now();
        let shortcut = self.shortcut_stage(c, &raw, q.seed, attempt, source);
        let shortcut_us = if shortcut.is_some() { micros(ts) } else { 0.0 };
        let base = shortcut.as_deref().unwrap_or(&raw.points);
        let t1 = Instant::now();
        let pruned = self.prune_stage(c, base, source);
        let prune_us = micros(t1);
        let t2 = Instant::now();
        let smoothed = self.smooth_stage(c, &raw, base, &pruned, source);
        let smooth_us = micros(t2);
        let max_curvature = self
            .params
            .smooth
            .times()
            .iter()
            .map(|&t| smoothed.spline.curvature(t).abs())
            .fold(0.0, f64::max);
        let collision_free = collisions(&self.inflated, &smoothed.samples).is_empty();
        Ok(Plan {
            seed: q.seed,
            start: q.start,
            goal: q.goal,
            source,
            raw,
            shortcut,
            pruned,
            smoothed,
            max_curvature,
            collision_free,
            safety: None,
            timing: Timing {
                inflate: self.inflate_us,
                plan: plan_us,
                prune: prune_us,
                smooth: smooth_us,
                total: plan_us + shortcut_us + prune_us + smooth_us,
                shortcut: shortcut_us,
                verify: 0.0,
            },
        })
    }

    /// The raw path of one attempt from `source`.
    fn raw_path<C: Checker + ?Sized>(
        &self,
        c: &C,
        q: Query,
        attempt: u64,
        source: Source,
        path: Option<&AnyAngle>,
    ) -> Result<RawPath, PlanError> {
        let Query { start, goal, seed } = q;
        let needs = |reason: &str| PlanError::Param {
            name: "source".into(),
            value: source.to_string(),
            reason: reason.into(),
        };
        match (source, &self.safety) {
            (Source::Se2Search, Some(s)) => plan_se2(
                &s.checker,
                &Se2Params {
                    sideways: s.drive.controller.heading == HeadingMode::Planned,
                    taut: self.params.optimise,
                    // Its legs carry the one heading: a fixed-heading tracker stops at
                    // each vertex as the planned-heading one does, so no corner is cut.
                    fixed_heading: fixed_heading(s, q),
                    ..se2_stage(attempt / 10, &s.params)
                },
                s.params.required(),
                start,
                goal,
                c.bounds(),
            ),
            (Source::AnyAngle, _) => self.any_angle_seed(c, start, goal, attempt as usize, seed),
            (Source::TautBand, Some(s)) => {
                let path = path.ok_or_else(|| needs("needs the any-angle path it pulls taut"))?;
                band_seed(&self.inflated, s, start, goal, attempt, path)
            }
            // The footprint sources need the safety pipeline's checker: asked of a paper
            // pipeline they are a caller's mistake, said as such, never a silent RRT-Connect.
            (Source::Se2Search | Source::TautBand, None) => Err(needs("needs the safety pipeline")),
            (Source::RrtConnect, _) => {
                let mut rng = Rng::new(seed, stream::rrt(attempt));
                RrtConnect::new(self.params.rrt).plan(c, start, goal, &mut rng)
            }
        }
    }

    /// The shortcut stage, when asked for (or in the optimisation mode's RRT-Connect
    /// fallback). A shortcut would drop the planned headings' vertices, so a path with
    /// headings, or from any planner but RRT-Connect, is not shortcut.
    fn shortcut_stage<C: Checker + ?Sized>(
        &self,
        c: &C,
        raw: &RawPath,
        seed: u64,
        attempt: u64,
        source: Source,
    ) -> Option<Vec<Point>> {
        let p = &self.params;
        p.shortcut
            .or(p.optimise.then_some(DEFAULT_SHORTCUT_ROUNDS))
            .filter(|_| raw.headings.is_none() && matches!(source, Source::RrtConnect))
            .map(|rounds| {
                let mut rng = Rng::new(seed, stream::shortcut(attempt));
                shortcut(c, &raw.points, rounds, &mut rng)
            })
    }

    /// The prune stage. The SE(2) path's and the taut band's vertices are where they turn
    /// or bend, each proven: they are all kept.
    fn prune_stage<C: Checker + ?Sized>(&self, c: &C, base: &[Point], source: Source) -> Pruned {
        match source {
            Source::Se2Search | Source::TautBand => Pruned {
                points: base.to_vec(),
                indices: (0..base.len()).collect(),
                threshold: 0.0,
                collision_splits: 0,
            },
            Source::RrtConnect | Source::AnyAngle => prune(base, &self.params.prune, Some(c)),
        }
    }

    /// The smoothing stage with its repair. A path planned with headings is followed as
    /// planned (its legs and turns are proven); a spline would lose the headings. Proven
    /// polylines (the SE(2) search's, the any-angle seed's) are followed as they are when
    /// no spline of them passes.
    fn smooth_stage<C: Checker + ?Sized>(
        &self,
        c: &C,
        raw: &RawPath,
        base: &[Point],
        pruned: &Pruned,
        source: Source,
    ) -> Repaired {
        let p = &self.params;
        if let Some(h) = &raw.headings {
            return follow_polyline(c, &pruned.points, Some(h), &p.smooth, 0.01, None);
        }
        let first = repair(
            c,
            base,
            &pruned.points,
            &pruned.indices,
            &p.smooth,
            &p.repair,
        );
        if source != Source::RrtConnect && !first.collision_free {
            follow_polyline(c, &pruned.points, None, &p.smooth, 0.01, Some(first))
        } else {
            first
        }
    }
}

/// The answer once the SE(2) fallback ran after the disc-based rounds failed with
/// `primary_err`: its plan when it keeps the requirement; otherwise the error that says
/// most — the fallback's own when it proves or budgets what the primary could not, the
/// primary's with the fallback's cause beside it, or the primary's alone. With
/// `grid_ends`, an end the planning grid refused stays refused as such.
fn settle_fallback(
    primary_err: PlanError,
    fallback: Result<Plan, PlanError>,
    grid_ends: bool,
) -> Result<Plan, PlanError> {
    match fallback {
        Ok(p) => {
            let s = p.safety.as_ref().expect("safety report");
            if s.met {
                return Ok(p);
            }
            Err(PlanError::Unsafe {
                reason: format!(
                    "{}; the SE(2) fallback's path: {}",
                    bare(&primary_err),
                    unmet_reason(s)
                ),
                primary: Some(Box::new(primary_err)),
                fallback: None,
            })
        }
        Err(e @ PlanError::Se2Exhausted(_)) | Err(e @ PlanError::Se2Budget(_))
            if matches!(
                primary_err,
                PlanError::NoPath(_) | PlanError::TimeLimit { .. }
            ) =>
        {
            Err(e)
        }
        // The footprint fits at no heading at an end: that is why no path exists
        // (unless the end is already refused by the planning grid, which says more).
        Err(e @ (PlanError::StartNoPose { .. } | PlanError::GoalNoPose { .. }))
            if !grid_ends
                || !matches!(
                    primary_err,
                    PlanError::StartBlocked(_) | PlanError::GoalBlocked(_)
                ) =>
        {
            Err(e)
        }
        Err(e @ PlanError::Se2Budget(_)) => Err(PlanError::Unsafe {
            reason: format!("{}; the SE(2) fallback: {e}", bare(&primary_err)),
            primary: Some(Box::new(primary_err)),
            fallback: Some(Box::new(e)),
        }),
        // The disc rounds' path failed its verdict and the search found no other: both
        // said, so a refusal never hides that the fallback ran.
        Err(e @ PlanError::Se2Exhausted(_)) if matches!(primary_err, PlanError::Unsafe { .. }) => {
            Err(PlanError::Unsafe {
                reason: format!("{}; the SE(2) fallback: {e}", bare(&primary_err)),
                primary: Some(Box::new(primary_err)),
                fallback: Some(Box::new(e)),
            })
        }
        Err(_) => Err(primary_err),
    }
}

/// An error's message without the "no path keeps the safety distance" lead when it is
/// one, so that a wrapped reason does not say it twice.
pub(super) fn bare(e: &PlanError) -> String {
    match e {
        PlanError::Unsafe { reason, .. } => reason.clone(),
        other => other.to_string(),
    }
}

/// The heading a fixed-heading query is planned at (`None` for the other heading modes).
fn fixed_heading(safety: &Safety, q: Query) -> Option<f64> {
    let c = &safety.drive.controller;
    (c.heading == HeadingMode::Fixed).then(|| c.fixed_heading_for(&q.start, &q.goal))
}

/// The SE(2) fallback's searches in order: the default, then [`Se2Params::coarse`]; with
/// [`SafetyParams::se2_max_expansions`](crate::safety::SafetyParams::se2_max_expansions)
/// the first may spend that many expansions and the second twice as many.
pub(super) fn se2_stage(stage: u64, sp: &crate::safety::SafetyParams) -> Se2Params {
    let (mut p, factor) = if stage == 0 {
        (Se2Params::default(), 1)
    } else {
        (Se2Params::coarse(), 2)
    };
    if let Some(n) = sp.se2_max_expansions {
        p.max_expansions = n * factor;
    }
    p.end_windows = sp.end_windows;
    p
}

/// Both ends in free cells of `grid` (the seed grid is stricter than the planning grid).
pub(super) fn check_free(grid: &Grid, start: Point, goal: Point) -> Result<(), PlanError> {
    if grid.point_blocked(&start) {
        return Err(PlanError::StartBlocked(start));
    }
    if grid.point_blocked(&goal) {
        return Err(PlanError::GoalBlocked(goal));
    }
    Ok(())
}
