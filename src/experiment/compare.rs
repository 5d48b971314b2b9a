//! The paper's pipeline and the safety pipeline side by side over the same trials.

use serde::{Deserialize, Serialize};

use super::source::{Next, Trials};
use super::{ExperimentError, Trial};
use crate::stats::{empty_sum, Spill};

/// Aggregates of one pipeline over a set of trials.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PipelineStats {
    /// `paper` or `safety`.
    pub pipeline: String,
    /// Trials run.
    pub trials: usize,
    /// Trials reporting success: planned and collision-free (paper), planned and D_s met
    /// (safety).
    pub successes: usize,
    /// successes / trials.
    pub success_rate: f64,
    /// Mean smoothed / raw length over the successes.
    pub mean_length_ratio: f64,
    /// Median of the per-trial maximum curvature, 1/m.
    pub median_max_curvature: f64,
    /// Largest curvature over all successes, 1/m.
    pub max_curvature: f64,
    /// Minimum planned footprint clearance over the successes, metres.
    pub planned_clearance_min: f64,
    /// Median planned footprint clearance, metres.
    pub planned_clearance_median: f64,
    /// Minimum physics clearance over the successes' smoothed runs, metres.
    pub physics_clearance_min: f64,
    /// 5th percentile of the physics clearance, metres.
    pub physics_clearance_p5: f64,
    /// Median physics clearance, metres.
    pub physics_clearance_median: f64,
    /// Successful trials whose smoothed run touched an obstacle.
    pub touched: usize,
    /// Contact starts over the successes' smoothed runs.
    pub contacts: usize,
    /// Successes whose run touched or came closer than D_s − tracking tolerance.
    pub violations: usize,
    /// Successful runs that reached the goal.
    pub reached: usize,
    /// Median planning time (all stages), µs.
    pub median_plan_us: f64,
    /// 90th percentile planning time, µs.
    pub p90_plan_us: f64,
    /// Smallest predicted clearance of the driving controller's run over the successes,
    /// metres (NaN when plans are not verified against a prediction).
    pub predicted_clearance_min: f64,
    /// Largest |physics min clearance − predicted min clearance| over the successes, metres.
    pub max_prediction_gap: f64,
    /// Largest tracking error of the successes' smoothed runs in physics, metres.
    pub max_tracking_error: f64,
}

/// Running [`PipelineStats`] of one pipeline: counts and sums in trial order, the
/// quantiles' values in [`Spill`]s, so any number of trials fits in bounded memory.
#[derive(Debug)]
pub struct PipelineAcc {
    name: String,
    trials: usize,
    successes: usize,
    ratio_sum: f64,
    curv: Spill,
    max_curvature: f64,
    planned: Spill,
    physics: Spill,
    /// The physics clearances of the runs without contact: the violations are the runs
    /// with contact plus those of these below D_s − tolerance (known at the end).
    untouched: Spill,
    times: Spill,
    touched: usize,
    contacts: usize,
    reached: usize,
    predicted_min: f64,
    max_gap: f64,
    max_tracking_error: f64,
}

impl PipelineAcc {
    /// A pipeline named `name`.
    pub fn new(name: &str) -> Self {
        PipelineAcc {
            name: name.to_string(),
            trials: 0,
            successes: 0,
            ratio_sum: empty_sum(),
            curv: Spill::new(),
            max_curvature: f64::NAN,
            planned: Spill::new(),
            physics: Spill::new(),
            untouched: Spill::new(),
            times: Spill::new(),
            touched: 0,
            contacts: 0,
            reached: 0,
            predicted_min: f64::NAN,
            max_gap: f64::NAN,
            max_tracking_error: f64::NAN,
        }
    }

    /// Trials pushed so far.
    pub fn trials(&self) -> usize {
        self.trials
    }

    /// Adds one trial of this pipeline.
    pub fn push(&mut self, t: &Trial) -> Result<(), ExperimentError> {
        self.trials += 1;
        let Ok(p) = &t.plan else {
            return Ok(());
        };
        if !p
            .safety
            .as_ref()
            .map_or(p.smoothed.collision_free, |s| s.met)
        {
            return Ok(());
        }
        let spill = ExperimentError::Spill;
        self.successes += 1;
        self.ratio_sum += p.smoothed.length / p.raw.length;
        self.curv.push(p.smoothed.max_curvature).map_err(spill)?;
        self.max_curvature = self.max_curvature.max(p.smoothed.max_curvature);
        if let Some(c) = t.footprint_clearance {
            self.planned.push(c).map_err(spill)?;
        }
        self.times.push(p.timing_us.total).map_err(spill)?;
        let run = t.runs.iter().find(|r| r.path == "smoothed");
        if let Some(r) = run {
            self.physics.push(r.min_clearance).map_err(spill)?;
            self.touched += (r.contacts > 0) as usize;
            self.contacts += r.contacts;
            if r.contacts == 0 {
                self.untouched.push(r.min_clearance).map_err(spill)?;
            }
            self.reached += r.reached_goal as usize;
            self.max_tracking_error = self.max_tracking_error.max(r.max_tracking_error);
        }
        if let Some(pr) = p.safety.as_ref().and_then(|s| s.prediction.as_ref()) {
            let pred = pr.verdict.predicted_min_clearance;
            self.predicted_min = self.predicted_min.min(pred);
            if let Some(r) = run {
                self.max_gap = self.max_gap.max((r.min_clearance - pred).abs());
            }
        }
        Ok(())
    }

    /// The statistics of the trials pushed, judged against D_s = `clearance` with
    /// `tolerance`.
    pub fn finish(
        &mut self,
        clearance: f64,
        tolerance: f64,
    ) -> Result<PipelineStats, ExperimentError> {
        let spill = ExperimentError::Spill;
        let close = self
            .untouched
            .count_below(clearance - tolerance)
            .map_err(spill)?;
        let n = self.successes;
        let curv = self.curv.summarise(&[0.5]).map_err(spill)?;
        let planned = self.planned.summarise(&[0.0, 0.5]).map_err(spill)?;
        let physics = self.physics.summarise(&[0.0, 0.05, 0.5]).map_err(spill)?;
        let times = self.times.summarise(&[0.5, 0.9]).map_err(spill)?;
        Ok(PipelineStats {
            pipeline: self.name.clone(),
            trials: self.trials,
            successes: n,
            success_rate: n as f64 / self.trials.max(1) as f64,
            mean_length_ratio: self.ratio_sum / n.max(1) as f64,
            median_max_curvature: curv.quantiles[0],
            max_curvature: self.max_curvature,
            planned_clearance_min: planned.quantiles[0],
            planned_clearance_median: planned.quantiles[1],
            physics_clearance_min: physics.quantiles[0],
            physics_clearance_p5: physics.quantiles[1],
            physics_clearance_median: physics.quantiles[2],
            touched: self.touched,
            contacts: self.contacts,
            violations: self.touched + close,
            reached: self.reached,
            median_plan_us: times.quantiles[0],
            p90_plan_us: times.quantiles[1],
            predicted_clearance_min: self.predicted_min,
            max_prediction_gap: self.max_gap,
            max_tracking_error: self.max_tracking_error,
        })
    }
}

/// Statistics of `trials` (a pipeline's) judged against D_s = `clearance` with tolerance
/// `tolerance`; planned clearances are the trials' recorded footprint clearances.
pub fn pipeline_stats(
    name: &str,
    trials: &(impl Trials + ?Sized),
    clearance: f64,
    tolerance: f64,
) -> Result<PipelineStats, ExperimentError> {
    let mut acc = PipelineAcc::new(name);
    trials.each(&mut |t| acc.push(t).map(|()| Next::More))?;
    acc.finish(clearance, tolerance)
}

/// The comparison as a Markdown table, one row per pipeline: clearances in mm, times in
/// ms, a value not measured as "—" (each explained below the table).
pub fn comparison_md(stats: &[PipelineStats], clearance: f64, tolerance: f64) -> String {
    use crate::human::{fixed, mm};
    let mut s = format!(
        "| Pipeline | Trials | Success | Length / raw | Max curvature median / max (1/m) | Planned clearance min / median (mm) | Physics clearance min / p5 / median (mm) | Runs touching | Contacts | Violations (< D_s − tol = {} mm or contact) | Reached | Plan time median / p90 (ms) | Predicted clearance min (mm) | Max \\|physics − predicted\\| (mm) | Max tracking error (mm) |\n|---|---:|---:|---:|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|\n",
        mm(clearance - tolerance)
    );
    for st in stats {
        s.push_str(&format!(
            "| {} | {} | {} ({:.1} %) | {} | {} / {} | {} / {} | {} / {} / {} | {} | {} | {} | {} | {} / {} | {} | {} | {} |\n",
            st.pipeline,
            st.trials,
            st.successes,
            100.0 * st.success_rate,
            fixed(st.mean_length_ratio, 3),
            fixed(st.median_max_curvature, 2),
            fixed(st.max_curvature, 2),
            mm(st.planned_clearance_min),
            mm(st.planned_clearance_median),
            mm(st.physics_clearance_min),
            mm(st.physics_clearance_p5),
            mm(st.physics_clearance_median),
            st.touched,
            st.contacts,
            st.violations,
            st.reached,
            fixed(st.median_plan_us / 1e3, 2),
            fixed(st.p90_plan_us / 1e3, 2),
            mm(st.predicted_clearance_min),
            fixed(st.max_prediction_gap * 1e3, 2),
            mm(st.max_tracking_error)
        ));
    }
    s.push_str(COMPARISON_NOTES);
    s
}

/// What the comparison's less obvious cells mean.
const COMPARISON_NOTES: &str = "\n— : not measured (the paper pipeline's plans are not verified against a predicted run; no successful trial).\n\
Max curvature is the smoothed spline's largest curvature over its samples (1 / radius). Values in the hundreds or thousands (a radius below 1 cm) are near-cusps where repair or pruning put control points almost on top of each other: the spline nearly stops there and turns, which the holonomic robot drives as a slow turn, not a tight arc at speed.\n";
