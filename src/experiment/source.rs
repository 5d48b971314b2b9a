//! Trials read one at a time, as often as a table needs them: from memory (a slice) or
//! from a batch's records file, so the tables of a batch of any size are written in
//! bounded memory — the records are read again instead of being kept.

use std::path::{Path, PathBuf};

use super::record::parse_line;
use super::{ExperimentError, RecordError, Trial};

/// Whether a pass over the trials goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// The next trial, please.
    More,
    /// Enough: the pass ends here.
    Stop,
}

/// The callback of a pass: each trial in turn.
pub type Visit<'a> = dyn FnMut(&Trial) -> Result<Next, ExperimentError> + 'a;

/// A source of trials in index order that can be read more than once.
pub trait Trials {
    /// Calls `f` with every trial, in index order, until it says [`Next::Stop`] or fails.
    fn each(&self, f: &mut Visit) -> Result<(), ExperimentError>;
}

impl Trials for [Trial] {
    fn each(&self, f: &mut Visit) -> Result<(), ExperimentError> {
        for t in self {
            if f(t)? == Next::Stop {
                break;
            }
        }
        Ok(())
    }
}

impl Trials for Vec<Trial> {
    fn each(&self, f: &mut Visit) -> Result<(), ExperimentError> {
        self.as_slice().each(f)
    }
}

/// The trials of a JSON Lines records file written by a batch (`trials.jsonl`), read a
/// record at a time and compacted.
#[derive(Clone, Debug)]
pub struct RecordFile {
    path: PathBuf,
}

impl RecordFile {
    /// The records at `path`.
    pub fn new(path: &Path) -> Self {
        RecordFile {
            path: path.to_path_buf(),
        }
    }
}

impl Trials for RecordFile {
    fn each(&self, f: &mut Visit) -> Result<(), ExperimentError> {
        let io = |source| {
            ExperimentError::Records(RecordError::Io {
                path: self.path.clone(),
                source,
            })
        };
        let file = crate::input::open_regular(&self.path).map_err(io)?;
        let mut reader = std::io::BufReader::new(file);
        let mut line = Vec::new();
        for n in 1.. {
            let cap = crate::input::MAX_RECORD_BYTES;
            if crate::input::read_line_capped(&mut reader, &mut line, cap, n).map_err(io)? == 0 {
                return Ok(());
            }
            let text = std::str::from_utf8(&line).map_err(|e| {
                ExperimentError::Records(RecordError::Parse {
                    path: self.path.clone(),
                    line: n,
                    message: e.to_string(),
                })
            })?;
            let mut t = parse_line(&self.path, n, text)
                .map_err(ExperimentError::Records)?
                .trial;
            t.compact();
            if f(&t)? == Next::Stop {
                return Ok(());
            }
        }
        Ok(())
    }
}

/// The first trial `f` maps to something, and that.
pub fn find_map<T>(
    trials: &(impl Trials + ?Sized),
    mut f: impl FnMut(&Trial) -> Option<T>,
) -> Result<Option<T>, ExperimentError> {
    let mut found = None;
    trials.each(&mut |t| {
        found = f(t);
        Ok(if found.is_some() {
            Next::Stop
        } else {
            Next::More
        })
    })?;
    Ok(found)
}
