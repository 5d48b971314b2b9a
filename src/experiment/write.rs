//! Writing an experiment's result set: tables (Markdown, CSV), the JSON and JSON Lines
//! records, the pairs, and the figures of the shown trial.

use std::path::Path;

use serde_json::{json, Value};

use super::{
    comparison_md, pipeline_stats, sim_summary, sim_table_csv, sim_table_md, summary, table2_csv,
    table2_md, table3_csv, table3_md, trial_record, ExperimentError, PipelineStats, Shown,
    SimStats, Trial,
};
use crate::figure::{plan_figure, sim_figure, Drawn};
use crate::output::{write_atomic, write_atomic_with};
use crate::pipeline::Prepared;
use crate::robot::Robot;
use crate::track::{Controller, Harness};

fn json_err(e: serde_json::Error) -> ExperimentError {
    ExperimentError::Config {
        name: "json",
        reason: e.to_string(),
    }
}

/// The `robot` JSON object: the robot plus the heading mode it drives with (the key
/// the contract has always had).
pub fn robot_record(robot: &Robot, controller: &Controller) -> Value {
    let mut v = serde_json::to_value(robot).unwrap_or(Value::Null);
    v["heading"] = json!(controller.heading);
    v
}

/// The `controller` JSON object: tracker parameters and harness settings in one.
pub fn controller_record(controller: &Controller, harness: &Harness) -> Value {
    let mut v = serde_json::to_value(controller).unwrap_or(Value::Null);
    if let (Value::Object(m), Ok(Value::Object(h))) = (&mut v, serde_json::to_value(harness)) {
        m.extend(h);
    }
    v
}

/// Markdown table of the physics statistics.
pub fn sim_stats_md(stats: &[SimStats]) -> String {
    let mut s = String::from("| Path | Runs | Reached | Stalled | Touched (runs with contact) | Mean contacts | Min clearance: min / p5 / median / mean (m) | Mean time to goal (s) | Start overlaps | Free start: touched | Free start: min clearance min / p5 / median (m) |\n|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---|\n");
    for st in stats {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} ({:.1} %) | {:.2} | {:.4} / {:.4} / {:.4} / {:.4} | {:.2} | {} | {} of {} ({:.1} %) | {:.4} / {:.4} / {:.4} |\n",
            st.path,
            st.runs,
            st.reached,
            st.stalled,
            st.touched,
            100.0 * st.touched as f64 / st.runs.max(1) as f64,
            st.mean_contacts,
            st.min_clearance_min,
            st.min_clearance_p5,
            st.min_clearance_median,
            st.min_clearance_mean,
            st.mean_time_to_goal,
            st.start_overlaps,
            st.free_start_touched,
            st.free_start_runs,
            100.0 * st.free_start_touched as f64 / st.free_start_runs.max(1) as f64,
            st.free_start_min_clearance_min,
            st.free_start_min_clearance_p5,
            st.free_start_min_clearance_median
        ));
    }
    s.push_str("\nStart overlaps: runs whose 0.5 m × 0.3 m footprint, placed at the start point with the heading of the first leg, already overlaps an obstacle (the paper's inflation only keeps the point 0.14 m away). The free-start columns leave those runs out.\n");
    s
}

/// The comparison rows (paper vs safety, or safety alone without a baseline) of a safety
/// experiment.
fn comparison(trials: &[Trial]) -> Option<(Vec<PipelineStats>, f64, f64)> {
    let safety = trials
        .iter()
        .find_map(|t| t.plan.as_ref().ok().and_then(|p| p.safety.clone()))?;
    let base: Vec<Trial> = trials
        .iter()
        .filter_map(|t| t.baseline.as_deref().cloned())
        .collect();
    let (d, tol) = (safety.clearance, safety.tracking_tolerance);
    // Without a baseline (`--no-baseline`) the table has the safety row alone.
    let mut rows = Vec::new();
    if !base.is_empty() {
        rows.push(pipeline_stats("paper", &base, d, tol));
    }
    rows.push(pipeline_stats("safety", trials, d, tol));
    Some((rows, d, tol))
}

/// The journal an unsharded run streams its records into inside `--out`, renamed to
/// `trials.jsonl` of the new result set when the batch completes.
pub const JOURNAL: &str = "trials.partial.jsonl";

/// Every file an experiment's result set may hold (what [`write_results`] and
/// [`write_figures`] write); anything else in the output folder belongs to the user.
pub const RESULT_FILES: &[&str] = &[
    "tables.md",
    "table2.md",
    "table2.csv",
    "table3.md",
    "table3.csv",
    "experiment.json",
    "trials.jsonl",
    // The journal of a run in progress (or killed: `--resume` continues it).
    JOURNAL,
    "pairs.json",
    "physics.md",
    "physics.csv",
    "comparison.md",
    "figure3.png",
    "physics.png",
];

/// Streams `meta` (an object) with the records of `records` (a JSON Lines file, one
/// trial a line) as its `trials` array, keys in the order `serde_json` sorts them, one
/// line at a time: a batch of 20 000 trials writes a 440 MB JSON without holding it.
fn write_experiment_json(
    w: &mut dyn std::io::Write,
    meta: &serde_json::Map<String, Value>,
    records: &Path,
) -> std::io::Result<()> {
    use std::io::BufRead;
    let mut keys: Vec<&String> = meta.keys().collect();
    let trials_key = "trials".to_string();
    keys.push(&trials_key);
    keys.sort();
    w.write_all(b"{")?;
    for (k, key) in keys.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        serde_json::to_writer(&mut *w, key)?;
        w.write_all(b":")?;
        if **key == trials_key {
            w.write_all(b"[")?;
            let lines = std::io::BufReader::new(std::fs::File::open(records)?).lines();
            for (n, line) in lines.enumerate() {
                if n > 0 {
                    w.write_all(b",")?;
                }
                w.write_all(line?.as_bytes())?;
            }
            w.write_all(b"]")?;
        } else {
            serde_json::to_writer(&mut *w, &meta[key.as_str()])?;
        }
    }
    w.write_all(b"}\n")
}

/// The experiment identity and shard that every record carries, for `merge`.
pub fn stamp(identity: Option<&Value>, shard: (usize, usize)) -> serde_json::Map<String, Value> {
    let mut m = serde_json::Map::new();
    if let Some(id) = identity {
        m.insert("experiment".into(), id.clone());
    }
    m.insert("shard".into(), json!([shard.0, shard.1]));
    m
}

/// A trial's record with the `stamp` keys added.
pub(super) fn stamped(t: &Trial, stamp: &serde_json::Map<String, Value>) -> Value {
    let mut v = trial_record(t);
    if let Value::Object(m) = &mut v {
        m.extend(stamp.clone());
    }
    v
}

/// Writes every table and the JSON of `trials` into `out`, whose `trials.jsonl` (the
/// trials' full records, in order) is already in place; `trials` may be compacted.
pub fn write_results(
    out: &Path,
    meta: &Value,
    trials: &[Trial],
) -> Result<String, ExperimentError> {
    let s = summary(trials);
    let has_runs = trials.iter().any(|t| !t.runs.is_empty());
    let stats = sim_summary(trials);
    let cmp = comparison(trials);
    let mut md = format!(
        "# Experiment on `{}`\n\nCommand: `{}`\n\n",
        meta["world"].as_str().unwrap_or(""),
        meta["command"].as_str().unwrap_or("")
    );
    if let Some(c) = meta.get("controller") {
        md.push_str(&format!(
            "Controller: steering `{}`, heading `{}`.\n\n",
            c["steering"].as_str().unwrap_or("?"),
            c["heading"].as_str().unwrap_or("?")
        ));
    }
    if let Some((rows, d, tol)) = &cmp {
        let title = if rows.len() > 1 {
            "Paper pipeline vs safety pipeline"
        } else {
            "Safety pipeline"
        };
        md.push_str(&format!(
            "## {title} (D_s = {d} m, tracking tolerance {tol} m)\n\n{}\nSuccess: planned and collision-free on the inflated grid (paper), planned and every footprint pose keeping D_s + tolerance (safety). Clearances are the 0.5 m × 0.3 m footprint's distance to the true obstacles; planned = at the headings the tracker holds, physics = driven in rapier2d. The remaining tables are the safety pipeline's.\n\n",
            comparison_md(rows, *d, *tol)
        ));
    }
    md.push_str(&format!(
        "## Table 2: path length before and after optimization\n\n{}\n## Table 3: effect of path pruning\n\n{}\n## Summary\n\n{} trials, {} planned, {} collision-free, {} repaired; after/before length ratio mean {:.3} (min {:.3}, max {:.3}).\n",
        table2_md(trials), table3_md(trials), s.trials, s.planned, s.collision_free, s.repaired, s.mean_ratio, s.min_ratio, s.max_ratio
    ));
    let optimum: Vec<f64> = trials
        .iter()
        .filter_map(|t| Some(t.plan.as_ref().ok()?.smoothed.length / t.any_angle?))
        .collect();
    if !optimum.is_empty() {
        let mut v = optimum;
        let q = |v: &mut Vec<f64>, x| crate::stats::quantile(v, x);
        md.push_str(&format!(
            "\nSmoothed length ÷ any-angle length (Theta* on the planning grid, `--optimise`): median {:.4}, p90 {:.4}, max {:.4} over {} trials.\n",
            q(&mut v, 0.5), q(&mut v, 0.9), q(&mut v, 1.0), v.len()
        ));
    }
    if s.sim_errors > 0 {
        md.push_str(&format!(
            "\n**{} physics runs could not run** (each trial's `sim_errors` in the JSON records says why).\n",
            s.sim_errors
        ));
    }
    if has_runs {
        md.push_str(&format!(
            "\n## Physics: raw and smoothed paths driven by the robot in rapier2d\n\n{}\n{}",
            sim_stats_md(&stats),
            sim_table_md(trials)
        ));
    }
    let mut json = meta.clone();
    json["summary"] = serde_json::to_value(&s).map_err(json_err)?;
    if has_runs {
        json["sim_summary"] = serde_json::to_value(&stats).map_err(json_err)?;
    }
    if let Some((rows, _, _)) = &cmp {
        json["comparison"] = serde_json::to_value(rows).map_err(json_err)?;
    }
    let Value::Object(json) = json else {
        return Err(json_err(serde::ser::Error::custom("meta is not an object")));
    };
    let mut pairs = json!({"pairs": trials.iter().map(|t| json!({"trial": t.index, "seed": t.seed, "start": [t.start.x, t.start.y], "goal": [t.goal.x, t.goal.y]})).collect::<Vec<_>>()});
    crate::output::stamp_doc(&mut pairs, "pairs");
    let mut files: Vec<(&str, Vec<u8>)> = vec![
        ("tables.md", md.clone().into_bytes()),
        ("table2.md", table2_md(trials).into_bytes()),
        ("table2.csv", table2_csv(trials).into_bytes()),
        ("table3.md", table3_md(trials).into_bytes()),
        ("table3.csv", table3_csv(trials).into_bytes()),
        ("pairs.json", format!("{pairs}\n").into_bytes()),
    ];
    if has_runs {
        files.push(("physics.md", sim_table_md(trials).into_bytes()));
        files.push(("physics.csv", sim_table_csv(trials).into_bytes()));
    }
    if let Some((rows, d, tol)) = &cmp {
        files.push(("comparison.md", comparison_md(rows, *d, *tol).into_bytes()));
    }
    for (name, bytes) in &files {
        let path = out.join(name);
        write_atomic(&path, bytes).map_err(|source| ExperimentError::Write { path, source })?;
    }
    let path = out.join("experiment.json");
    let records = out.join("trials.jsonl");
    write_atomic_with(&path, |w| write_experiment_json(w, &json, &records))
        .map_err(|source| ExperimentError::Write { path, source })?;
    Ok(md)
}

/// Figure 3 (the shown trial's plan) and its physics runs into `out`.
pub fn write_figures(
    out: &Path,
    prepared: &Prepared,
    robot: &Robot,
    shown: &Shown,
    seed: u64,
) -> Result<(), ExperimentError> {
    let save = |name: &str, fig: crate::figure::Figure| {
        let path = out.join(name);
        fig.save(&path)
            .map_err(|source| ExperimentError::Write { path, source })
    };
    let world = prepared.world;
    let title = format!(
        "{}: trial {} (seed {})",
        world.name(),
        shown.index,
        crate::rng::trial_seed(seed, shown.index as u64)
    );
    save(
        "figure3.png",
        plan_figure(&world.map, &prepared.inflated, &shown.plan, &title),
    )?;
    if !shown.runs.is_empty() {
        let paths = [
            Drawn {
                points: &shown.plan.raw.points,
                label: "raw path (planned)".into(),
            },
            Drawn {
                points: &shown.plan.smoothed.samples,
                label: "smoothed path (planned)".into(),
            },
        ];
        let runs: Vec<_> = shown.runs.iter().collect();
        save(
            "physics.png",
            sim_figure(
                &world.map,
                robot,
                &paths,
                &runs,
                1.0,
                format!("{title}, driven in rapier2d"),
            ),
        )?;
    }
    Ok(())
}
