//! The paper's pipeline and the safety pipeline side by side over the same trials.

use serde::{Deserialize, Serialize};

use super::Trial;
use crate::stats::quantile;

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

/// Statistics of `trials` (a pipeline's) judged against D_s = `clearance` with tolerance
/// `tolerance`; planned clearances are the trials' recorded footprint clearances.
pub fn pipeline_stats(
    name: &str,
    trials: &[Trial],
    clearance: f64,
    tolerance: f64,
) -> PipelineStats {
    let ok: Vec<&Trial> = trials
        .iter()
        .filter(|t| match &t.plan {
            Ok(p) => p
                .safety
                .as_ref()
                .map_or(p.smoothed.collision_free, |s| s.met),
            Err(_) => false,
        })
        .collect();
    let plans: Vec<_> = ok.iter().filter_map(|t| t.plan.as_ref().ok()).collect();
    let ratios: Vec<f64> = plans
        .iter()
        .map(|p| p.smoothed.length / p.raw.length)
        .collect();
    let mut curv: Vec<f64> = plans.iter().map(|p| p.smoothed.max_curvature).collect();
    let mut planned: Vec<f64> = ok.iter().filter_map(|t| t.footprint_clearance).collect();
    let runs: Vec<_> = ok
        .iter()
        .filter_map(|t| t.runs.iter().find(|r| r.path == "smoothed"))
        .collect();
    let mut physics: Vec<f64> = runs.iter().map(|r| r.min_clearance).collect();
    let mut times: Vec<f64> = plans.iter().map(|p| p.timing_us.total).collect();
    let n = ok.len();
    let predicted: Vec<(f64, Option<f64>)> = ok
        .iter()
        .filter_map(|t| {
            let p = t.plan.as_ref().ok()?.safety.as_ref()?.prediction.as_ref()?;
            let run = t.runs.iter().find(|r| r.path == "smoothed");
            Some((
                p.verdict.predicted_min_clearance,
                run.map(|r| r.min_clearance),
            ))
        })
        .collect();
    PipelineStats {
        pipeline: name.to_string(),
        trials: trials.len(),
        successes: n,
        success_rate: n as f64 / trials.len().max(1) as f64,
        mean_length_ratio: ratios.iter().sum::<f64>() / n.max(1) as f64,
        median_max_curvature: quantile(&mut curv, 0.5),
        max_curvature: curv.iter().copied().fold(f64::NAN, f64::max),
        planned_clearance_min: quantile(&mut planned, 0.0),
        planned_clearance_median: quantile(&mut planned, 0.5),
        physics_clearance_min: quantile(&mut physics, 0.0),
        physics_clearance_p5: quantile(&mut physics, 0.05),
        physics_clearance_median: quantile(&mut physics, 0.5),
        touched: runs.iter().filter(|r| r.contacts > 0).count(),
        contacts: runs.iter().map(|r| r.contacts).sum(),
        violations: runs
            .iter()
            .filter(|r| r.contacts > 0 || r.min_clearance < clearance - tolerance)
            .count(),
        reached: runs.iter().filter(|r| r.reached_goal).count(),
        median_plan_us: quantile(&mut times, 0.5),
        p90_plan_us: quantile(&mut times, 0.9),
        predicted_clearance_min: predicted.iter().map(|p| p.0).fold(f64::NAN, f64::min),
        max_prediction_gap: predicted
            .iter()
            .filter_map(|&(pred, phys)| phys.map(|c| (c - pred).abs()))
            .fold(f64::NAN, f64::max),
        max_tracking_error: runs
            .iter()
            .map(|r| r.max_tracking_error)
            .fold(f64::NAN, f64::max),
    }
}

/// The comparison as a Markdown table, one row per pipeline.
pub fn comparison_md(stats: &[PipelineStats], clearance: f64, tolerance: f64) -> String {
    let mut s = format!(
        "| Pipeline | Trials | Success | Length / raw | Max curvature median / max (1/m) | Planned clearance min / median (m) | Physics clearance min / p5 / median (m) | Runs touching | Contacts | Violations (< D_s − tol = {:.3} m or contact) | Reached | Plan time median / p90 (µs) | Predicted clearance min (m) | Max \\|physics − predicted\\| (m) | Max tracking error (m) |\n|---|---:|---:|---:|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|\n",
        clearance - tolerance
    );
    for st in stats {
        s.push_str(&format!(
            "| {} | {} | {} ({:.1} %) | {:.3} | {:.2} / {:.2} | {:.4} / {:.4} | {:.4} / {:.4} / {:.4} | {} | {} | {} | {} | {:.0} / {:.0} | {:.4} | {:.5} | {:.4} |\n",
            st.pipeline,
            st.trials,
            st.successes,
            100.0 * st.success_rate,
            st.mean_length_ratio,
            st.median_max_curvature,
            st.max_curvature,
            st.planned_clearance_min,
            st.planned_clearance_median,
            st.physics_clearance_min,
            st.physics_clearance_p5,
            st.physics_clearance_median,
            st.touched,
            st.contacts,
            st.violations,
            st.reached,
            st.median_plan_us,
            st.p90_plan_us,
            st.predicted_clearance_min,
            st.max_prediction_gap,
            st.max_tracking_error
        ));
    }
    s
}
