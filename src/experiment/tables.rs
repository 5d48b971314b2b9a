//! The paper's Table 2 (lengths) and Table 3 (waypoints), as Markdown and CSV.

use std::fmt::Write;

use serde::{Deserialize, Serialize};

use super::source::{Next, Trials};
use super::{ExperimentError, Trial};
use crate::stats::{empty_sum, Spill};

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

/// Running totals of [`Summary`]: trials pushed in index order give exactly the figures
/// of the whole set (sums in the same order).
#[derive(Clone, Debug)]
pub struct SummaryAcc {
    trials: usize,
    sim_errors: usize,
    planned: usize,
    collision_free: usize,
    repaired: usize,
    ratio_sum: f64,
    min_ratio: f64,
    max_ratio: f64,
}

impl Default for SummaryAcc {
    fn default() -> Self {
        SummaryAcc {
            trials: 0,
            sim_errors: 0,
            planned: 0,
            collision_free: 0,
            repaired: 0,
            ratio_sum: empty_sum(),
            min_ratio: f64::NAN,
            max_ratio: f64::NAN,
        }
    }
}

impl SummaryAcc {
    /// Adds one trial.
    pub fn push(&mut self, t: &Trial) {
        self.trials += 1;
        self.sim_errors += t.sim_errors.len();
        if let Ok(p) = &t.plan {
            self.planned += 1;
            self.collision_free += p.smoothed.collision_free as usize;
            self.repaired += p.smoothed.initial_collision as usize;
            let r = p.smoothed.length / p.raw.length;
            self.ratio_sum += r;
            self.min_ratio = self.min_ratio.min(r);
            self.max_ratio = self.max_ratio.max(r);
        }
    }

    /// The summary of the trials pushed.
    pub fn finish(&self) -> Summary {
        Summary {
            trials: self.trials,
            sim_errors: self.sim_errors,
            planned: self.planned,
            collision_free: self.collision_free,
            repaired: self.repaired,
            mean_ratio: if self.planned == 0 {
                f64::NAN
            } else {
                self.ratio_sum / self.planned as f64
            },
            // NaN (JSON null) when nothing was planned, never ±inf.
            min_ratio: self.min_ratio,
            max_ratio: self.max_ratio,
        }
    }
}

/// Summary of a set of trials.
pub fn summary(trials: &(impl Trials + ?Sized)) -> Result<Summary, ExperimentError> {
    let mut acc = SummaryAcc::default();
    trials.each(&mut |t| {
        acc.push(t);
        Ok(Next::More)
    })?;
    Ok(acc.finish())
}

/// A table written a row at a time: its head, one row per trial (or none), its foot.
pub trait Table {
    /// The header line(s).
    fn head(&self) -> &'static str;
    /// The row(s) of one trial.
    fn row(&self, w: &mut String, t: &Trial);
    /// What follows the rows; `footprint` names the robot's
    /// ([`crate::footprint::Footprint::describe`]).
    fn foot(&self, footprint: &str) -> String {
        let _ = footprint;
        String::new()
    }
    /// Whether the table is of physics runs (a result set without any leaves it out).
    fn physics(&self) -> bool {
        false
    }
}

/// `table` over `trials` as one string (the tables of a batch in memory; a large one
/// is written a row at a time by `write_results`).
pub fn render(
    table: &dyn Table,
    trials: &(impl Trials + ?Sized),
) -> Result<String, ExperimentError> {
    let mut s = String::from(table.head());
    trials.each(&mut |t| {
        table.row(&mut s, t);
        Ok(Next::More)
    })?;
    s.push_str(&table.foot(&crate::footprint::Footprint::default().describe()));
    Ok(s)
}

/// Table 2 (lengths before and after optimisation) as Markdown.
pub struct Table2Md;
/// Table 2 as CSV.
pub struct Table2Csv;
/// Table 3 (waypoints) as Markdown.
pub struct Table3Md;
/// Table 3 as CSV.
pub struct Table3Csv;
/// The physics table as Markdown.
pub struct SimTableMd;
/// The physics table as CSV.
pub struct SimTableCsv;

impl Table for Table2Md {
    fn head(&self) -> &'static str {
        "| Trial | Before optimization (px) | After optimization (px) | After / before | Collision status | Repaired |\n|---:|---:|---:|---:|---:|:---:|\n"
    }
    fn row(&self, s: &mut String, t: &Trial) {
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
    fn foot(&self, _: &str) -> String {
        "\nCollision status 0 = the final path is collision-free on the inflated grid (every sample and every leg between samples). \
Bold rows collided after the first smoothing and were repaired by mid-point insertion. \
The paper prints 0.18, 0.20 and 0.02 px \"after optimization\" for its bold rows, which cannot be path lengths; \
this table gives the real lengths of the repaired paths.\n".into()
    }
}

/// Table 2 as Markdown, with the note on the paper's bold rows.
pub fn table2_md(trials: &[Trial]) -> String {
    render(&Table2Md, trials).unwrap_or_default()
}

impl Table for Table2Csv {
    fn head(&self) -> &'static str {
        "trial,seed,before_px,after_px,ratio,collision_status,repaired,error,pathLength,isPathValid,clearance,smoothness\n"
    }
    fn row(&self, s: &mut String, t: &Trial) {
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
}

/// Table 2 as CSV.
pub fn table2_csv(trials: &[Trial]) -> String {
    render(&Table2Csv, trials).unwrap_or_default()
}

impl Table for Table3Md {
    fn head(&self) -> &'static str {
        "| Trial | Initial path | Pruned path | Post-collision control points | Repair rounds |\n|---:|---:|---:|---:|---:|\n"
    }
    fn row(&self, s: &mut String, t: &Trial) {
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
    fn foot(&self, _: &str) -> String {
        "\nPost-collision control points are those the final spline was built from (pruned points padded to at least 4, plus inserted mid-points).\n".into()
    }
}

/// Table 3 as Markdown.
pub fn table3_md(trials: &[Trial]) -> String {
    render(&Table3Md, trials).unwrap_or_default()
}

impl Table for Table3Csv {
    fn head(&self) -> &'static str {
        "trial,seed,initial,pruned,post_collision,repair_rounds\n"
    }
    fn row(&self, s: &mut String, t: &Trial) {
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
}

/// Table 3 as CSV.
pub fn table3_csv(trials: &[Trial]) -> String {
    render(&Table3Csv, trials).unwrap_or_default()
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

/// Running totals of one path kind's [`SimStats`] (clearances kept in a [`Spill`]).
#[derive(Debug)]
struct KindAcc {
    kind: &'static str,
    runs: usize,
    reached: usize,
    stalled: usize,
    touched: usize,
    contacts: f64,
    clear: Spill,
    times: f64,
    timed: usize,
    free: usize,
    free_touched: usize,
    free_clear: Spill,
}

impl KindAcc {
    fn new(kind: &'static str) -> Self {
        KindAcc {
            kind,
            runs: 0,
            reached: 0,
            stalled: 0,
            touched: 0,
            contacts: empty_sum(),
            clear: Spill::new(),
            times: empty_sum(),
            timed: 0,
            free: 0,
            free_touched: 0,
            free_clear: Spill::new(),
        }
    }

    fn push(&mut self, r: &crate::sim::SimReport) -> std::io::Result<()> {
        self.runs += 1;
        self.reached += r.reached_goal as usize;
        self.stalled += r.stalled as usize;
        self.touched += (r.contacts > 0) as usize;
        self.contacts += r.contacts as f64;
        self.clear.push(r.min_clearance)?;
        if let Some(t) = r.time_to_goal {
            self.times += t;
            self.timed += 1;
        }
        if r.start_clearance >= 0.0 {
            self.free += 1;
            self.free_touched += (r.contacts > 0) as usize;
            self.free_clear.push(r.min_clearance)?;
        }
        Ok(())
    }

    fn finish(&mut self) -> std::io::Result<SimStats> {
        let c = self.clear.summarise(&[0.05, 0.5])?;
        let f = self.free_clear.summarise(&[0.05, 0.5])?;
        let n = self.runs.max(1) as f64;
        Ok(SimStats {
            start_overlaps: self.runs - self.free,
            free_start_runs: self.free,
            free_start_touched: self.free_touched,
            free_start_min_clearance_min: f.first,
            free_start_min_clearance_p5: f.quantiles[0],
            free_start_min_clearance_median: f.quantiles[1],
            path: self.kind.to_string(),
            runs: self.runs,
            reached: self.reached,
            stalled: self.stalled,
            touched: self.touched,
            mean_contacts: self.contacts / n,
            min_clearance_min: c.first,
            min_clearance_p5: c.quantiles[0],
            min_clearance_median: c.quantiles[1],
            min_clearance_mean: c.sum / n,
            mean_time_to_goal: self.times / self.timed.max(1) as f64,
        })
    }
}

/// Running [`SimStats`] of the raw and smoothed runs, in bounded memory.
#[derive(Debug)]
pub struct SimAcc {
    kinds: [KindAcc; 2],
}

impl Default for SimAcc {
    fn default() -> Self {
        SimAcc {
            kinds: [KindAcc::new("raw"), KindAcc::new("smoothed")],
        }
    }
}

impl SimAcc {
    /// Adds one trial's runs.
    pub fn push(&mut self, t: &Trial) -> Result<(), ExperimentError> {
        for k in &mut self.kinds {
            let kind = k.kind;
            for r in t.runs.iter().filter(|r| r.path == kind) {
                k.push(r).map_err(ExperimentError::Spill)?;
            }
        }
        Ok(())
    }

    /// The statistics per path kind.
    pub fn finish(&mut self) -> Result<Vec<SimStats>, ExperimentError> {
        self.kinds
            .iter_mut()
            .map(|k| k.finish().map_err(ExperimentError::Spill))
            .collect()
    }
}

/// Physics statistics per path kind.
pub fn sim_summary(trials: &(impl Trials + ?Sized)) -> Result<Vec<SimStats>, ExperimentError> {
    let mut acc = SimAcc::default();
    trials.each(&mut |t| acc.push(t).map(|()| Next::More))?;
    acc.finish()
}

fn run_cells(t: &Trial, kind: &str) -> String {
    match t.runs.iter().find(|r| r.path == kind) {
        Some(r) => format!(
            "{} | {} | {} | {}",
            r.contacts,
            crate::human::mm(r.min_clearance),
            if r.reached_goal {
                "yes"
            } else if r.stalled {
                "stalled"
            } else {
                "no"
            },
            r.time_to_goal
                .map_or(crate::human::MISSING.to_string(), |t| format!("{t:.2}"))
        ),
        None => ["—"; 4].join(" | "),
    }
}

impl Table for SimTableMd {
    fn physics(&self) -> bool {
        true
    }
    fn head(&self) -> &'static str {
        "| Trial | Raw contacts | Raw min clearance (mm) | Raw reached | Raw time to goal (s) | Smoothed contacts | Smoothed min clearance (mm) | Smoothed reached | Smoothed time to goal (s) |\n|---:|---:|---:|:---:|---:|---:|---:|:---:|---:|\n"
    }
    fn row(&self, s: &mut String, t: &Trial) {
        if !t.runs.is_empty() {
            let _ = writeln!(
                s,
                "| {} | {} | {} |",
                t.index,
                run_cells(t, "raw"),
                run_cells(t, "smoothed")
            );
        }
    }
    fn foot(&self, footprint: &str) -> String {
        format!("\nMinimum clearance is the exact distance from the {footprint} footprint to the true (uninflated) obstacles and the map edge over the whole run, negative when penetrating; a contact is a start of touching (a narrow-phase contact point at distance ≤ 0.1 mm).\n")
    }
}

/// The physics table: contacts, minimum clearance, reached and time to goal for the raw
/// and smoothed path of every trial.
pub fn sim_table_md(trials: &[Trial]) -> String {
    render(&SimTableMd, trials).unwrap_or_default()
}

impl Table for SimTableCsv {
    fn physics(&self) -> bool {
        true
    }
    fn head(&self) -> &'static str {
        "trial,seed,path,reached_goal,stalled,contacts,contact_steps,max_penetration,min_clearance,time_to_goal,duration,max_tracking_error,distance_driven\n"
    }
    fn row(&self, s: &mut String, t: &Trial) {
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
}

/// The physics table as CSV.
pub fn sim_table_csv(trials: &[Trial]) -> String {
    render(&SimTableCsv, trials).unwrap_or_default()
}
