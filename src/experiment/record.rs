//! Trials as JSON records (one per line in `trials.jsonl`), and reading them back so that
//! shards run anywhere can be merged into one set of tables.

use std::path::PathBuf;

use serde_json::{json, Value};

use super::Trial;
use crate::geom::Point;
use crate::pipeline::PlanReport;
use crate::plan::PlanError;
use crate::sim::SimReport;

/// Why trial records could not be read or merged.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A line is not a trial record.
    #[error("{path}: line {line}: {message}")]
    Parse {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The same trial index appears twice.
    #[error("trial {0} appears more than once")]
    Duplicate(usize),
    /// A trial index is missing.
    #[error("trial {0} is missing (trials must run from 0 without gaps)")]
    Gap(usize),
    /// Nothing to merge.
    #[error("no trial records found")]
    Empty,
}

/// A trial as one JSON object: its plan in the `plan --json` contract (or `error`), plus
/// `trial`, `ok`, `seed`, (on failure `error` and the typed `failure`), `start`, `goal`, `runs`, `footprint_clearance` and, when
/// compared, the paper pipeline's record under `paper`.
pub fn trial_record(t: &Trial) -> Value {
    let mut v = match &t.plan {
        Ok(p) => serde_json::to_value(p).unwrap_or(Value::Null),
        Err(e) => json!({"error": e.to_string(), "failure": e}),
    };
    if let Value::Object(m) = &mut v {
        m.insert("trial".into(), json!(t.index));
        m.insert("ok".into(), json!(t.plan.is_ok()));
        m.insert("seed".into(), json!(t.seed));
        m.insert("start".into(), json!([t.start.x, t.start.y]));
        m.insert("goal".into(), json!([t.goal.x, t.goal.y]));
        if !t.runs.is_empty() {
            m.insert(
                "runs".into(),
                serde_json::to_value(&t.runs).unwrap_or(Value::Null),
            );
        }
        if let Some(c) = t.footprint_clearance {
            m.insert("footprint_clearance".into(), json!(c));
        }
        if let Some(b) = &t.baseline {
            m.insert("paper".into(), trial_record(b));
        }
    }
    v
}

fn point(v: &Value) -> Option<Point> {
    Some(Point::new(v.get(0)?.as_f64()?, v.get(1)?.as_f64()?))
}

/// Reads a trial back from its record.
pub fn parse_record(v: &Value) -> Result<Trial, String> {
    let index = v["trial"].as_u64().ok_or("no `trial` index")? as usize;
    let seed = v["seed"].as_u64().ok_or("no `seed`")?;
    let start = point(&v["start"]).ok_or("no `start`")?;
    let goal = point(&v["goal"]).ok_or("no `goal`")?;
    let plan = if v["ok"].as_bool() == Some(true) {
        Ok(serde_json::from_value::<PlanReport>(v.clone()).map_err(|e| format!("plan: {e}"))?)
    } else {
        Err(serde_json::from_value::<PlanError>(v["failure"].clone())
            .map_err(|e| format!("failure: {e}"))?)
    };
    let runs: Vec<SimReport> = match v.get("runs") {
        Some(r) => serde_json::from_value(r.clone()).map_err(|e| format!("runs: {e}"))?,
        None => Vec::new(),
    };
    let baseline = match v.get("paper") {
        Some(p) => Some(Box::new(
            parse_record(p).map_err(|e| format!("paper: {e}"))?,
        )),
        None => None,
    };
    Ok(Trial {
        index,
        seed,
        start,
        goal,
        plan,
        runs,
        footprint_clearance: v["footprint_clearance"].as_f64(),
        baseline,
    })
}

/// Reads JSON Lines trial records from several files, sorted by trial index; rejects
/// duplicates and gaps so that a merged table never silently misses a shard.
pub fn read_records(paths: &[PathBuf]) -> Result<Vec<Trial>, RecordError> {
    let mut trials = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(path).map_err(|source| RecordError::Io {
            path: path.clone(),
            source,
        })?;
        for (n, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let bad = |message: String| RecordError::Parse {
                path: path.clone(),
                line: n + 1,
                message,
            };
            let v: Value = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
            trials.push(parse_record(&v).map_err(bad)?);
        }
    }
    check_complete(&mut trials)?;
    Ok(trials)
}

fn check_complete(trials: &mut [Trial]) -> Result<(), RecordError> {
    if trials.is_empty() {
        return Err(RecordError::Empty);
    }
    trials.sort_by_key(|t| t.index);
    for (k, w) in trials.windows(2).enumerate() {
        if w[0].index == w[1].index {
            return Err(RecordError::Duplicate(w[0].index));
        }
        if w[1].index != w[0].index + 1 {
            return Err(RecordError::Gap(k + 1));
        }
    }
    if trials[0].index != 0 {
        return Err(RecordError::Gap(0));
    }
    Ok(())
}
