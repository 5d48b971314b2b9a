//! The paper's Table 2 (lengths) and Table 3 (waypoints), as Markdown and CSV.

use std::fmt::Write;

use serde::{Deserialize, Serialize};

use super::Trial;
use crate::stats::quantile;

/// Aggregate figures over the successful trials.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    /// Trials run.
    pub trials: usize,
    /// Trials the planner solved.
    pub planned: usize,
    /// Planned trials whose final path is collision-free.
    pub collision_free: usize,
    /// Trials whose first smoothing collided (the paper's bold rows).
    pub repaired: usize,
    /// Mean of after/before length ratio.
    pub mean_ratio: f64,
    /// Smallest ratio.
    pub min_ratio: f64,
    /// Largest ratio.
    pub max_ratio: f64,
    /// Physics runs that could not run (see `Trial::sim_errors`).
    pub sim_errors: usize,
}

/// Summary of a set of trials.
pub fn summary(trials: &[Trial]) -> Summary {
    let ok: Vec<_> = trials.iter().filter_map(|t| t.plan.as_ref().ok()).collect();
    let ratios: Vec<f64> = ok
        .iter()
        .map(|p| p.smoothed.length / p.raw.length)
        .collect();
    let n = ratios.len().max(1) as f64;
    Summary {
        trials: trials.len(),
        sim_errors: trials.iter().map(|t| t.sim_errors.len()).sum(),
        planned: ok.len(),
        collision_free: ok.iter().filter(|p| p.smoothed.collision_free).count(),
        repaired: ok.iter().filter(|p| p.smoothed.initial_collision).count(),
        mean_ratio: if ratios.is_empty() {
            f64::NAN
        } else {
            ratios.iter().sum::<f64>() / n
        },
        // NaN (JSON null) when nothing was planned, never ±inf.
        min_ratio: ratios.iter().copied().fold(f64::NAN, f64::min),
        max_ratio: ratios.iter().copied().fold(f64::NAN, f64::max),
    }
}

/// Table 2 as Markdown, with the note on the paper's bold rows.
pub fn table2_md(trials: &[Trial]) -> String {
    let mut s = String::from(
        "| Trial | Before optimization (px) | After optimization (px) | After / before | Collision status | Repaired |\n|---:|---:|---:|---:|---:|:---:|\n",
    );
    for t in trials {
        match &t.plan {
            Ok(p) => {
                let bold = |x: String| {
                    if p.smoothed.initial_collision {
                        format!("**{x}**")
                    } else {
                        x
                    }
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {:.3} | {} | {} |",
                    bold(t.index.to_string()),
                    bold(format!("{:.2}", p.raw.length_px)),
                    bold(format!("{:.2}", p.smoothed.length_px)),
                    p.smoothed.length / p.raw.length,
                    (!p.smoothed.collision_free) as u8,
                    if p.smoothed.initial_collision {
                        "yes"
                    } else {
                        "no"
                    },
                );
            }
            Err(e) => {
                let _ = writeln!(s, "| {} | failed: {e} | | | | |", t.index);
            }
        }
    }
    s.push_str(
        "\nCollision status 0 = the final path is collision-free on the inflated grid (every sample and every leg between samples). \
Bold rows collided after the first smoothing and were repaired by mid-point insertion. \
The paper prints 0.18, 0.20 and 0.02 px \"after optimization\" for its bold rows, which cannot be path lengths; \
this table gives the real lengths of the repaired paths.\n",
    );
    s
}

/// Table 2 as CSV.
pub fn table2_csv(trials: &[Trial]) -> String {
    let mut s =
        String::from("trial,seed,before_px,after_px,ratio,collision_status,repaired,error,pathLength,isPathValid,clearance,smoothness\n");
    for t in trials {
        let m = t.metrics();
        match &t.plan {
            Ok(p) => {
                let _ = writeln!(
                    s,
                    "{},{},{:.4},{:.4},{:.6},{},{},,{:.6},{},{},{:.6}",
                    t.index,
                    t.seed,
                    p.raw.length_px,
                    p.smoothed.length_px,
                    p.smoothed.length / p.raw.length,
                    (!p.smoothed.collision_free) as u8,
                    p.smoothed.initial_collision as u8,
                    m.path_length.unwrap_or(f64::NAN),
                    m.is_path_valid as u8,
                    m.clearance.map_or(String::new(), |c| format!("{c:.6}")),
                    m.smoothness.unwrap_or(f64::NAN),
                );
            }
            Err(e) => {
                let _ = writeln!(
                    s,
                    "{},{},,,,,,\"{}\",,0,,",
                    t.index,
                    t.seed,
                    e.to_string().replace('"', "'")
                );
            }
        }
    }
    s
}

/// Table 3 as Markdown.
pub fn table3_md(trials: &[Trial]) -> String {
    let mut s = String::from(
        "| Trial | Initial path | Pruned path | Post-collision control points | Repair rounds |\n|---:|---:|---:|---:|---:|\n",
    );
    for t in trials {
        if let Ok(p) = &t.plan {
            let bold = |x: String| {
                if p.smoothed.initial_collision {
                    format!("**{x}**")
                } else {
                    x
                }
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                bold(t.index.to_string()),
                bold(p.raw.waypoints.to_string()),
                bold(p.pruned.waypoints.to_string()),
                bold(p.control.count.to_string()),
                p.smoothed.repair_rounds
            );
        }
    }
    s.push_str("\nPost-collision control points are those the final spline was built from (pruned points padded to at least 4, plus inserted mid-points).\n");
    s
}

/// Table 3 as CSV.
pub fn table3_csv(trials: &[Trial]) -> String {
    let mut s = String::from("trial,seed,initial,pruned,post_collision,repair_rounds\n");
    for t in trials {
        if let Ok(p) = &t.plan {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{}",
                t.index,
                t.seed,
                p.raw.waypoints,
                p.pruned.waypoints,
                p.control.count,
                p.smoothed.repair_rounds
            );
        }
    }
    s
}

/// Physics statistics of one path kind over the trials that were simulated.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SimStats {
    /// `raw` or `smoothed`.
    pub path: String,
    /// Runs.
    pub runs: usize,
    /// Runs that reached the goal.
    pub reached: usize,
    /// Runs that stalled.
    pub stalled: usize,
    /// Runs with at least one contact.
    pub touched: usize,
    /// Mean contact starts per run.
    pub mean_contacts: f64,
    /// Minimum clearance over all runs, metres.
    pub min_clearance_min: f64,
    /// 5th percentile of the runs' minimum clearance, metres.
    pub min_clearance_p5: f64,
    /// Median of the runs' minimum clearance, metres.
    pub min_clearance_median: f64,
    /// Mean of the runs' minimum clearance, metres.
    pub min_clearance_mean: f64,
    /// Mean time to goal over the runs that reached it, seconds.
    pub mean_time_to_goal: f64,
    /// Runs whose footprint already overlaps an obstacle at the start pose.
    pub start_overlaps: usize,
    /// Runs whose start pose is free.
    pub free_start_runs: usize,
    /// Of those, runs with at least one contact.
    pub free_start_touched: usize,
    /// Of those, the smallest minimum clearance, metres.
    pub free_start_min_clearance_min: f64,
    /// Of those, the 5th percentile of the minimum clearance, metres.
    pub free_start_min_clearance_p5: f64,
    /// Of those, the median minimum clearance, metres.
    pub free_start_min_clearance_median: f64,
}

/// Physics statistics per path kind.
pub fn sim_summary(trials: &[Trial]) -> Vec<SimStats> {
    ["raw", "smoothed"]
        .iter()
        .map(|kind| {
            let runs: Vec<_> = trials
                .iter()
                .flat_map(|t| t.runs.iter())
                .filter(|r| r.path == *kind)
                .collect();
            let mut clear: Vec<f64> = runs.iter().map(|r| r.min_clearance).collect();
            clear.sort_by(f64::total_cmp);
            let n = runs.len().max(1) as f64;
            let times: Vec<f64> = runs.iter().filter_map(|r| r.time_to_goal).collect();
            let free: Vec<_> = runs.iter().filter(|r| r.start_clearance >= 0.0).collect();
            let mut free_clear: Vec<f64> = free.iter().map(|r| r.min_clearance).collect();
            free_clear.sort_by(f64::total_cmp);
            SimStats {
                start_overlaps: runs.len() - free.len(),
                free_start_runs: free.len(),
                free_start_touched: free.iter().filter(|r| r.contacts > 0).count(),
                free_start_min_clearance_min: free_clear.first().copied().unwrap_or(f64::NAN),
                free_start_min_clearance_p5: quantile(&mut free_clear, 0.05),
                free_start_min_clearance_median: quantile(&mut free_clear, 0.5),
                path: kind.to_string(),
                runs: runs.len(),
                reached: runs.iter().filter(|r| r.reached_goal).count(),
                stalled: runs.iter().filter(|r| r.stalled).count(),
                touched: runs.iter().filter(|r| r.contacts > 0).count(),
                mean_contacts: runs.iter().map(|r| r.contacts as f64).sum::<f64>() / n,
                min_clearance_min: clear.first().copied().unwrap_or(f64::NAN),
                min_clearance_p5: quantile(&mut clear, 0.05),
                min_clearance_median: quantile(&mut clear, 0.5),
                min_clearance_mean: clear.iter().sum::<f64>() / n,
                mean_time_to_goal: times.iter().sum::<f64>() / times.len().max(1) as f64,
            }
        })
        .collect()
}

fn run_cells(t: &Trial, kind: &str) -> String {
    match t.runs.iter().find(|r| r.path == kind) {
        Some(r) => format!(
            "{} | {:.4} | {} | {}",
            r.contacts,
            r.min_clearance,
            if r.reached_goal {
                "yes"
            } else if r.stalled {
                "stalled"
            } else {
                "no"
            },
            r.time_to_goal
                .map_or("–".to_string(), |t| format!("{t:.2}"))
        ),
        None => "– | – | – | –".to_string(),
    }
}

/// The physics table: contacts, minimum clearance, reached and time to goal for the raw
/// and smoothed path of every trial.
pub fn sim_table_md(trials: &[Trial]) -> String {
    let mut s = String::from(
        "| Trial | Raw contacts | Raw min clearance (m) | Raw reached | Raw time to goal (s) | Smoothed contacts | Smoothed min clearance (m) | Smoothed reached | Smoothed time to goal (s) |\n|---:|---:|---:|:---:|---:|---:|---:|:---:|---:|\n",
    );
    for t in trials.iter().filter(|t| !t.runs.is_empty()) {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            t.index,
            run_cells(t, "raw"),
            run_cells(t, "smoothed")
        );
    }
    s.push_str("\nMinimum clearance is the exact distance from the 0.5 m × 0.3 m footprint to the true (uninflated) obstacles and the map edge over the whole run, negative when penetrating; a contact is a start of touching (a narrow-phase contact point at distance ≤ 0.1 mm).\n");
    s
}

/// The physics table as CSV.
pub fn sim_table_csv(trials: &[Trial]) -> String {
    let mut s = String::from(
        "trial,seed,path,reached_goal,stalled,contacts,contact_steps,max_penetration,min_clearance,time_to_goal,duration,max_tracking_error,distance_driven\n",
    );
    for t in trials {
        for r in &t.runs {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{:.6},{:.6},{},{:.2},{:.6},{:.4}",
                t.index,
                t.seed,
                r.path,
                r.reached_goal as u8,
                r.stalled as u8,
                r.contacts,
                r.contact_steps,
                r.max_penetration,
                r.min_clearance,
                r.time_to_goal.map_or(String::new(), |x| format!("{x:.2}")),
                r.duration,
                r.max_tracking_error,
                r.distance_driven
            );
        }
    }
    s
}
