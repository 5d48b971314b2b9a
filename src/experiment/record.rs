//! Trials as JSON records (one per line in `trials.jsonl`), and reading them back so that
//! shards run anywhere can be merged into one set of tables.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use serde_json::{json, Value};

use super::{Identity, Metrics, Setup, Trial};
use crate::geom::Point;
use crate::pipeline::{Outcome, PlanReport};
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

/// What every journaled record carries beside the trial: the experiment's identity, the
/// shard that ran it, and the setup (robot, controller, safety) `merge` puts back into
/// the tables' header.
#[derive(Clone, Debug, Serialize)]
pub struct Stamp {
    /// The experiment's identity (`experiment`).
    pub experiment: Identity,
    /// The shard `[i, n]` (`[0, 1]` for a whole run).
    pub shard: [usize; 2],
    /// Robot, controller and safety (`setup`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub setup: Option<Setup>,
}

/// A trial's record as written (one line of `trials.jsonl`): its plan in the `plan
/// --json` contract or the failure shape ([`crate::pipeline::FailureReport`]), then the trial's own keys,
/// and, in a journal, the [`Stamp`]. Written through `serde_json`'s map, which sorts the
/// keys, so records keep the bytes they have always had.
#[derive(Clone, Debug, Serialize)]
pub struct TrialRecord<'a> {
    /// The plan or why there is none.
    #[serde(flatten)]
    pub outcome: Outcome<'a>,
    /// Trial index.
    pub trial: usize,
    /// MATLAB `plannerBenchmark` / `pathmetrics` names.
    pub metrics: Metrics,
    /// `smoothpath/trial/vN`.
    pub schema: String,
    /// Whether planning succeeded.
    pub ok: bool,
    /// Planner seed.
    pub seed: u64,
    /// Start, metres.
    pub start: [f64; 2],
    /// Goal, metres.
    pub goal: [f64; 2],
    /// Physics runs.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    pub runs: &'a [SimReport],
    /// Smallest footprint clearance of the smoothed path as planned, metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub footprint_clearance: Option<f64>,
    /// The same trial through the paper's pipeline, when compared.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper: Option<Box<TrialRecord<'a>>>,
    /// Physics runs that could not run.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    pub sim_errors: &'a [String],
    /// Any-angle length on the planning grid, metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub any_angle: Option<f64>,
    /// The journal's stamp.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub stamp: Option<&'a Stamp>,
}

impl<'a> TrialRecord<'a> {
    /// The record of `t`, stamped with `stamp` when journaled.
    pub fn new(t: &'a Trial, stamp: Option<&'a Stamp>) -> Self {
        TrialRecord {
            outcome: Outcome::of(&t.plan),
            trial: t.index,
            metrics: t.metrics(),
            schema: crate::output::schema("trial"),
            ok: t.plan.is_ok(),
            seed: t.seed,
            start: [t.start.x, t.start.y],
            goal: [t.goal.x, t.goal.y],
            runs: &t.runs,
            footprint_clearance: t.footprint_clearance,
            paper: t
                .baseline
                .as_deref()
                .map(|b| Box::new(TrialRecord::new(b, None))),
            sim_errors: &t.sim_errors,
            any_angle: t.any_angle,
            stamp,
        }
    }

    /// The record as one line of JSON, keys sorted (the bytes records have always had).
    pub fn to_line(&self) -> String {
        serde_json::to_value(self)
            .unwrap_or(Value::Null)
            .to_string()
    }
}

/// A trial record as read back: the trial's own keys typed; the plan is read from the
/// same text as a [`PlanReport`] when `ok`, and a compared `paper` record likewise.
#[derive(Deserialize)]
struct TrialIn<'a> {
    trial: usize,
    seed: u64,
    start: [f64; 2],
    goal: [f64; 2],
    ok: bool,
    #[serde(default)]
    failure: Option<PlanError>,
    #[serde(default)]
    runs: Vec<SimReport>,
    #[serde(default)]
    footprint_clearance: Option<f64>,
    #[serde(default, borrow)]
    paper: Option<&'a RawValue>,
    #[serde(default)]
    sim_errors: Vec<String>,
    #[serde(default)]
    any_angle: Option<f64>,
}

/// The stamp of a record as read back.
#[derive(Deserialize)]
struct StampIn {
    #[serde(default)]
    experiment: Option<Identity>,
    shard: Option<[usize; 2]>,
}

/// Reads a trial back from the text of its record.
pub fn parse_trial(text: &str) -> Result<Trial, String> {
    let r: TrialIn = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let plan = if r.ok {
        Ok(serde_json::from_str::<PlanReport>(text).map_err(|e| format!("plan: {e}"))?)
    } else {
        Err(r
            .failure
            .ok_or("failure: no `failure` in a failed trial's record")?)
    };
    let baseline = match r.paper {
        Some(p) => Some(Box::new(
            parse_trial(p.get()).map_err(|e| format!("paper: {e}"))?,
        )),
        None => None,
    };
    Ok(Trial {
        index: r.trial,
        seed: r.seed,
        start: Point::new(r.start[0], r.start[1]),
        goal: Point::new(r.goal[0], r.goal[1]),
        plan,
        runs: r.runs,
        footprint_clearance: r.footprint_clearance,
        baseline,
        sim_errors: r.sim_errors,
        any_angle: r.any_angle,
    })
}

/// Parses one JSON Lines record (`path` and the 1-based `line` name it in errors).
pub fn parse_line(path: &Path, line: usize, text: &str) -> Result<Stamped, RecordError> {
    let bad = |message: String| RecordError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let st: StampIn = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let Some(identity) = st.experiment else {
        return Err(RecordError::NoIdentity {
            path: path.to_path_buf(),
            line,
        });
    };
    let shard = st.shard.ok_or_else(|| bad("shard: no `shard`".into()))?;
    if shard[1] == 0 || shard[0] >= shard[1] {
        return Err(bad(format!("shard {:?} is not I/N with I < N", shard)));
    }
    let trial = parse_trial(text).map_err(bad)?;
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
