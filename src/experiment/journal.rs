//! The JSON Lines journal a batch streams its trial records into as they finish, in
//! trial order, so a killed run leaves every finished trial on disk and `--resume` runs
//! only the rest.

use std::fs::{File, OpenOptions};
use std::io::{BufReader, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::record::{parse_line, RecordError, Stamp, TrialRecord};
use super::{Identity, Setup, Trial};

/// An open journal: records already in it (read back on resume) and those appended.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: BufWriter<File>,
    stamp: Stamp,
}

/// What resuming found in a journal.
#[derive(Debug, Default)]
pub struct Resumed {
    /// How many of the batch's trials are already done (the first ones, in order; their
    /// records stay on disk and are read again for the tables, never held).
    pub done: usize,
    /// Bytes of a torn last line (a kill mid-write) that were dropped.
    pub torn: usize,
}

impl Journal {
    /// Opens the journal at `path` for the batch `indices` of the experiment `identity`
    /// and shard `shard`. With `resume`, its records (or, when it does not exist, those of
    /// `finished` — the file a completed run left) are read back: each must carry this
    /// identity and shard, and together they must be the first of `indices`; a torn last
    /// line is dropped. Without `resume` the journal starts empty. Every record appended
    /// carries the identity, the shard and `setup` (robot, controller, safety: what
    /// `merge` puts back into the tables' header) under `setup`.
    pub fn open(
        path: &Path,
        finished: Option<&Path>,
        identity: &Identity,
        shard: (usize, usize),
        setup: &Setup,
        indices: &[usize],
        resume: bool,
    ) -> Result<(Journal, Resumed), RecordError> {
        let io = |p: &Path| {
            let p = p.to_path_buf();
            move |source| RecordError::Io { path: p, source }
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
        }
        let mut resumed = Resumed::default();
        // A finished record file has no torn line to forgive: read back strictly.
        let mut strict = false;
        if resume && !path.exists() {
            if let Some(done) = finished.filter(|f| f.exists()) {
                crate::input::open_regular(done).map_err(io(done))?;
                std::fs::copy(done, path).map_err(io(done))?;
                strict = true;
            }
        }
        let stamp = super::stamp(identity, shard, setup);
        let keep = if resume && path.exists() {
            let (done, keep, torn) = read_back(path, identity, shard, indices, strict)?;
            resumed = Resumed { done, torn };
            keep
        } else {
            0
        };
        let mut file = OpenOptions::new()
            .create(true)
            .write(true)
            .truncate(false)
            .open(path)
            .map_err(io(path))?;
        file.set_len(keep).map_err(io(path))?;
        file.seek(SeekFrom::End(0)).map_err(io(path))?;
        Ok((
            Journal {
                path: path.to_path_buf(),
                file: BufWriter::new(file),
                stamp,
            },
            resumed,
        ))
    }

    /// Appends one trial's record (call in trial order).
    pub fn append(&mut self, t: &Trial) -> std::io::Result<()> {
        let line = TrialRecord::new(t, Some(&self.stamp)).to_line();
        self.file.write_all(line.as_bytes())?;
        self.file.write_all(b"\n")
    }

    /// Puts what was appended on disk (a kill after this loses none of it).
    pub fn sync(&mut self) -> std::io::Result<()> {
        self.file.flush()?;
        self.file.get_ref().sync_data()
    }

    /// Syncs and renames the journal to `to` (the finished record file; a shard's, in
    /// the same folder).
    pub fn finish(mut self, to: &Path) -> std::io::Result<()> {
        self.sync()?;
        drop(self.file);
        std::fs::rename(&self.path, to)
    }

    /// Syncs the journal and puts a copy of it at `to` (a hard link, or a byte copy where
    /// links fail), leaving the journal itself in place: it stays the durable copy of the
    /// finished trials until the result set holding `to` has been swapped in, so a kill
    /// or a full disk while the set is written loses none of them (`--resume` reads the
    /// journal back).
    pub fn seal(mut self, to: &Path) -> std::io::Result<()> {
        self.sync()?;
        drop(self.file);
        if std::fs::hard_link(&self.path, to).is_ok() {
            return Ok(());
        }
        let copied = std::fs::copy(&self.path, to)
            .and_then(|_| std::fs::File::open(to))
            .and_then(|f| f.sync_all());
        copied.inspect_err(|_| {
            let _ = std::fs::remove_file(to);
        })
    }
}

/// Reads a journal's complete lines back; returns how many trials, the byte length of the
/// complete lines and the bytes of a torn last line. A torn line is forgiven only where a
/// kill mid-write leaves one — the end of a journal (not of a finished file: `strict`),
/// holding the start of a record — and anything else that is not a record is refused.
fn read_back(
    path: &Path,
    identity: &Identity,
    shard: (usize, usize),
    indices: &[usize],
    strict: bool,
) -> Result<(usize, u64, usize), RecordError> {
    let io = |source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut reader = BufReader::new(crate::input::open_regular(path).map_err(io)?);
    read_journal(&mut reader, path, identity, shard, indices, strict)
}

/// Reads a journal's records from `reader` (`path` names it in errors) as `--resume`
/// does: each line a record of experiment `identity` and `shard`, its seed recomputed,
/// the trials `indices` in order, lines at most [`crate::input::MAX_RECORD_BYTES`]; a
/// torn last line is forgiven only when it looks like a record cut short (never with
/// `strict`). Returns how many trials it holds, the byte length of the records kept and
/// the bytes of a torn last line.
pub fn read_journal(
    reader: &mut impl std::io::BufRead,
    path: &Path,
    identity: &Identity,
    shard: (usize, usize),
    indices: &[usize],
    strict: bool,
) -> Result<(usize, u64, usize), RecordError> {
    let io = |source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    };
    let (mut done, mut keep, mut line) = (0usize, 0u64, Vec::new());
    for n in 1.. {
        let cap = crate::input::MAX_RECORD_BYTES;
        let len = crate::input::read_line_capped(reader, &mut line, cap, n).map_err(io)?;
        if len == 0 {
            break;
        }
        if line.last() != Some(&b'\n') {
            check_torn(path, keep, &line, strict)?;
            return Ok((done, keep, len));
        }
        let text = std::str::from_utf8(&line).map_err(|e| RecordError::Garbage {
            path: path.to_path_buf(),
            offset: keep,
            len,
            what: format!("not UTF-8 text: {e}"),
        })?;
        if text.contains('\0') {
            return Err(RecordError::Garbage {
                path: path.to_path_buf(),
                offset: keep,
                len,
                what: "NUL bytes".into(),
            });
        }
        let st = parse_line(path, n, text)?;
        let mismatch = |field: &str, expected: String, found: String| RecordError::Mismatch {
            path: path.to_path_buf(),
            line: n,
            field: field.into(),
            expected,
            found,
        };
        if let Some((field, found, expected)) = st.identity.differences(identity).pop() {
            return Err(mismatch(&field, expected, found));
        }
        if st.shard != [shard.0, shard.1] {
            return Err(mismatch(
                "shard",
                format!("{}/{}", shard.0, shard.1),
                format!("{}/{}", st.shard[0], st.shard[1]),
            ));
        }
        let want = indices.get(done).copied();
        if want != Some(st.trial.index) {
            return Err(RecordError::Order {
                path: path.to_path_buf(),
                line: n,
                expected: want.map_or("none (the batch is complete)".into(), |w| w.to_string()),
                found: st.trial.index,
            });
        }
        done += 1;
        keep += len as u64;
    }
    Ok((done, keep, 0))
}

/// A torn last line must look like the start of a record that a kill cut short.
fn check_torn(path: &Path, offset: u64, tail: &[u8], strict: bool) -> Result<(), RecordError> {
    let what = if strict {
        Some("the finished record file ends without a newline".to_string())
    } else if tail.contains(&0) {
        Some("NUL bytes".into())
    } else if !tail.starts_with(b"{") {
        Some("not the start of a JSON record".into())
    } else {
        std::str::from_utf8(tail)
            .err()
            // A kill can cut a multi-byte character: only an error before the end counts.
            .filter(|e| e.error_len().is_some())
            .map(|e| format!("not UTF-8 text: {e}"))
    };
    match what {
        Some(what) => Err(RecordError::Garbage {
            path: path.to_path_buf(),
            offset,
            len: tail.len(),
            what,
        }),
        None => Ok(()),
    }
}
