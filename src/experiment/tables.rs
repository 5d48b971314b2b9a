//! The paper's Table 2 (lengths) and Table 3 (waypoints), as Markdown and CSV.

use std::fmt::Write;

use serde::Serialize;

use super::Trial;

/// Aggregate figures over the successful trials.
#[derive(Clone, Debug, Serialize, PartialEq)]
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
        planned: ok.len(),
        collision_free: ok.iter().filter(|p| p.smoothed.collision_free).count(),
        repaired: ok.iter().filter(|p| p.smoothed.initial_collision).count(),
        mean_ratio: ratios.iter().sum::<f64>() / n,
        min_ratio: ratios.iter().copied().fold(f64::INFINITY, f64::min),
        max_ratio: ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max),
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
                    bold((t.index + 1).to_string()),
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
                let _ = writeln!(s, "| {} | failed: {e} | | | | |", t.index + 1);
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
        String::from("trial,seed,before_px,after_px,ratio,collision_status,repaired,error\n");
    for t in trials {
        match &t.plan {
            Ok(p) => {
                let _ = writeln!(
                    s,
                    "{},{},{:.4},{:.4},{:.6},{},{},",
                    t.index + 1,
                    t.seed,
                    p.raw.length_px,
                    p.smoothed.length_px,
                    p.smoothed.length / p.raw.length,
                    (!p.smoothed.collision_free) as u8,
                    p.smoothed.initial_collision as u8
                );
            }
            Err(e) => {
                let _ = writeln!(
                    s,
                    "{},{},,,,,,\"{}\"",
                    t.index + 1,
                    t.seed,
                    e.replace('"', "'")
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
                bold((t.index + 1).to_string()),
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
                t.index + 1,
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
