//! Trials as JSON records (one per line in `trials.jsonl`), and reading them back so that
//! shards run anywhere can be merged into one set of tables.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::{Identity, Trial};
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
    /// More trials than the experiment has.
    #[error("more trials than the experiment's {0}")]
    Extra(usize),
    /// Nothing to merge.
    #[error("no trial records found")]
    Empty,
    /// A journal's records are not the batch's trials in order.
    #[error("{path}: line {line}: trial {found} where trial {expected} was expected: the journal's records are out of order (edited, or written by another run); move the file away, or run without --resume to start over")]
    Order {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The trial the batch expected next.
        expected: String,
        /// The trial the line holds.
        found: usize,
    },
    /// Bytes that are not records (not a torn last line of a record being written).
    #[error("{path}: {len} bytes at offset {offset} are not trial records ({what}); move the file away, or run without --resume to start over")]
    Garbage {
        /// File.
        path: PathBuf,
        /// Byte offset where they start.
        offset: u64,
        /// How many.
        len: usize,
        /// What they look like.
        what: String,
    },
    /// A record carries no experiment identity (not written by `experiment`, or by a
    /// version before identities).
    #[error("{path}: line {line}: no `experiment` identity; re-run the shard with this version")]
    NoIdentity {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
    },
    /// A record belongs to another experiment than the first record read.
    #[error("{path}: line {line}: another experiment: `{field}` is {found}, the first record's is {expected}")]
    Mismatch {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The identity field that differs (`seed`, `world_hash`, `shard`, …).
        field: String,
        /// The first record's value.
        expected: String,
        /// This record's value.
        found: String,
    },
}

/// One record read back with what places it: its experiment and its shard `[i, n]`.
#[derive(Debug)]
pub struct Stamped {
    /// The trial.
    pub trial: Trial,
    /// Its experiment's identity.
    pub identity: Identity,
    /// The shard that ran it, `[i, n]` (`[0, 1]` for a whole run).
    pub shard: [usize; 2],
    /// Its 1-based line in the file.
    pub line: usize,
}

/// A trial as one JSON object: its plan in the `plan --json` contract (or `error`), plus
/// `trial`, `ok`, `seed`, (on failure `solved: false`, `termination`, `error` and the typed
/// `failure`, as `plan --json` writes them), `start`, `goal`, `runs`, `footprint_clearance` and, when
/// compared, the paper pipeline's record under `paper`.
pub fn trial_record(t: &Trial) -> Value {
    let mut v = match &t.plan {
        Ok(p) => serde_json::to_value(p).unwrap_or(Value::Null),
        // The failure shape of `plan --json` and scenario records: one for all three.
        Err(e) => json!({"solved": false, "termination": e.termination(),
                         "error": e.to_string(), "failure": e}),
    };
    if let Value::Object(m) = &mut v {
        m.insert("trial".into(), json!(t.index));
        m.insert("metrics".into(), json!(t.metrics()));
        m.insert("schema".into(), json!(crate::output::schema("trial")));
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
        if !t.sim_errors.is_empty() {
            m.insert("sim_errors".into(), json!(t.sim_errors));
        }
        if let Some(a) = t.any_angle {
            m.insert("any_angle".into(), json!(a));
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
        sim_errors: match v.get("sim_errors") {
            Some(e) => serde_json::from_value(e.clone()).map_err(|e| format!("sim_errors: {e}"))?,
            None => Vec::new(),
        },
        any_angle: v["any_angle"].as_f64(),
    })
}

/// Parses one JSON Lines record (`path` and the 1-based `line` name it in errors).
pub fn parse_line(path: &Path, line: usize, text: &str) -> Result<Stamped, RecordError> {
    let bad = |message: String| RecordError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let v: Value = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let identity = match v.get("experiment") {
        Some(e) => serde_json::from_value::<Identity>(e.clone())
            .map_err(|e| bad(format!("experiment: {e}")))?,
        None => {
            return Err(RecordError::NoIdentity {
                path: path.to_path_buf(),
                line,
            })
        }
    };
    let shard: [usize; 2] =
        serde_json::from_value(v["shard"].clone()).map_err(|e| bad(format!("shard: {e}")))?;
    if shard[1] == 0 || shard[0] >= shard[1] {
        return Err(bad(format!("shard {:?} is not I/N with I < N", shard)));
    }
    let trial = parse_record(&v).map_err(bad)?;
    // The per-trial seed is recomputed, so an edited or corrupted record is refused
    // instead of silently changing the tables.
    let want = crate::rng::trial_seed(identity.seed, trial.index as u64);
    if trial.seed != want {
        return Err(bad(format!(
            "trial {} has seed {}, but the experiment's seed {} gives it {want}: the record was edited or is corrupt",
            trial.index, trial.seed, identity.seed
        )));
    }
    if trial.index % shard[1] != shard[0] {
        return Err(bad(format!(
            "trial {} does not belong to shard {}/{}",
            trial.index, shard[0], shard[1]
        )));
    }
    Ok(Stamped {
        trial,
        identity,
        shard,
        line,
    })
}

/// Parses the JSON Lines records of one file (`path` names it in errors).
pub fn parse_records(path: &Path, text: &str) -> Result<Vec<Stamped>, RecordError> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| parse_line(path, n + 1, l))
        .collect()
}

/// Where a record is: its file (index into the paths read), byte offset and length.
pub type RecordAt = (usize, u64, usize);

/// Reads JSON Lines trial records from several files, one line at a time, sorted by
/// trial index and compacted (tables need no points), with where each record is (for
/// [`copy_records`]). Every record must carry the first record's experiment identity
/// and shard count, and the trials must be exactly 0 .. the experiment's count: a
/// merged table never mixes experiments or silently misses a shard, a line or the
/// last trials.
pub fn read_records(
    paths: &[PathBuf],
) -> Result<(Vec<Trial>, Vec<RecordAt>, Identity), RecordError> {
    let mut first: Option<(Identity, usize)> = None;
    let mut found = Vec::new();
    for (f, path) in paths.iter().enumerate() {
        let io = |source| RecordError::Io {
            path: path.clone(),
            source,
        };
        let file = crate::input::open_regular(path).map_err(io)?;
        let mut reader = std::io::BufReader::new(file);
        let (mut offset, mut bytes) = (0u64, Vec::new());
        for line in 1.. {
            let cap = crate::input::MAX_RECORD_BYTES;
            let len =
                crate::input::read_line_capped(&mut reader, &mut bytes, cap, line).map_err(io)?;
            if len == 0 {
                break;
            }
            let buf = std::str::from_utf8(&bytes).map_err(|e| RecordError::Parse {
                path: path.clone(),
                line,
                message: format!("not UTF-8 text: {e}"),
            })?;
            let at = (f, offset, len);
            offset += len as u64;
            if buf.trim().is_empty() {
                continue;
            }
            let st = parse_line(path, line, buf.trim_end_matches(['\n', '\r']))?;
            let (id, n) = first.get_or_insert_with(|| (st.identity.clone(), st.shard[1]));
            let mismatch = |field: String, expected: String, found: String| RecordError::Mismatch {
                path: path.clone(),
                line,
                field,
                expected,
                found,
            };
            // Field by field (through JSON) only once a record is known to differ.
            if *id != st.identity {
                if let Some((field, expected, found)) =
                    id.differences(&st.identity).into_iter().next()
                {
                    return Err(mismatch(field, expected, found));
                }
            }
            if st.shard[1] != *n {
                return Err(mismatch(
                    "shard".into(),
                    format!("of {n}"),
                    format!("{}/{}", st.shard[0], st.shard[1]),
                ));
            }
            let mut t = st.trial;
            t.compact();
            found.push((t, at));
        }
    }
    let (identity, _) = first.ok_or(RecordError::Empty)?;
    found.sort_by_key(|(t, _)| t.index);
    let (mut trials, at): (Vec<Trial>, Vec<RecordAt>) = found.into_iter().unzip();
    check_complete(&mut trials, identity.trials)?;
    Ok((trials, at, identity))
}

/// Writes the records at `at` (in that order) from `paths` to `w`, each with its `shard`
/// set to `shard`: the merged shards as one whole run's JSON Lines, a record at a time.
pub fn copy_records(
    paths: &[PathBuf],
    at: &[RecordAt],
    shard: (usize, usize),
    w: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    use std::io::{Read, Seek, SeekFrom};
    let mut files = paths
        .iter()
        .map(|p| crate::input::open_regular(p))
        .collect::<std::io::Result<Vec<_>>>()?;
    let mut buf = Vec::new();
    for &(f, offset, len) in at {
        buf.resize(len, 0);
        files[f].seek(SeekFrom::Start(offset))?;
        files[f].read_exact(&mut buf)?;
        let mut v: Value = serde_json::from_slice(&buf)?;
        v["shard"] = json!([shard.0, shard.1]);
        serde_json::to_writer(&mut *w, &v)?;
        w.write_all(b"\n")?;
    }
    Ok(())
}

fn check_complete(trials: &mut [Trial], count: usize) -> Result<(), RecordError> {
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
    if trials.len() > count {
        return Err(RecordError::Extra(count));
    }
    if trials.len() < count {
        // Indices run from 0 without gaps, so the missing ones are at the end.
        return Err(RecordError::Gap(trials.len()));
    }
    Ok(())
}
