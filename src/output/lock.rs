//! One writer per result set: an advisory lock beside the output folder.
//!
//! The lock file sits *beside* `--out` (`PARENT/.NAME.lock`), not inside it, because a
//! result set is swapped in by exchanging whole folders: a lock file inside would move
//! out with the old set while its holder still runs, and the next run would lock a new
//! file. The file is never removed (removing a lock file races with a process that has
//! just opened it); it holds the PID of the last exclusive holder, which a refused run
//! names.
//!
//! `experiment`, `--resume` and `merge` take the folder's lock exclusively. A shard run
//! (`--shard I/N`) takes it shared — shards of one sweep run side by side on one folder —
//! and its own shard's lock exclusively, so a whole-set writer never swaps the folder
//! while a shard is still writing its piece into it, and two runs of one shard never mix.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use super::{base_name, parent_of};

/// Why the lock of an output folder could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another run holds it.
    #[error("{folder} is in use by another smoothpath run ({holder}); wait for it to finish or choose another folder (lock file {lock})")]
    Held {
        /// The output folder.
        folder: PathBuf,
        /// Who holds it, as far as the lock files tell (`PID 1234`, `shard runs`).
        holder: String,
        /// The lock file.
        lock: PathBuf,
    },
    /// The lock file could not be created or locked.
    #[error("{lock}: cannot lock the output folder: {source}")]
    Io {
        /// The lock file.
        lock: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}

/// How a run writes into its output folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// The whole result set (`experiment`, `merge`).
    Whole,
    /// Shard `I` of `N`: its own piece of the folder only.
    Shard(usize, usize),
}

/// A held lock on an output folder; released when dropped (or when the process dies,
/// however it dies: the kernel drops `flock` locks with the descriptor).
#[derive(Debug)]
pub struct OutLock {
    _files: Vec<File>,
}

/// The lock file of `out` (`.NAME.lock` beside it), or of one of its shards.
pub fn lock_path(out: &Path, shard: Option<(usize, usize)>) -> PathBuf {
    let base = base_name(out);
    let name = match shard {
        None => format!(".{base}.lock"),
        Some((i, n)) => format!(".{base}.shard-{i}-of-{n}.lock"),
    };
    parent_of(out).join(name)
}

impl OutLock {
    /// Takes the lock of `out` for `access`, at once or not at all (never waits: a
    /// second run fails fast and says who holds the folder).
    pub fn acquire(out: &Path, access: Access) -> Result<OutLock, LockError> {
        let main = lock_path(out, None);
        match access {
            Access::Whole => {
                let f = take(&main, true, out)?;
                Ok(OutLock { _files: vec![f] })
            }
            Access::Shard(i, n) => {
                let shared = take(&main, false, out)?;
                let own = take(&lock_path(out, Some((i, n))), true, out)?;
                Ok(OutLock {
                    _files: vec![shared, own],
                })
            }
        }
    }
}

/// Opens `lock` and locks it (exclusively: writes this PID into it).
fn take(lock: &Path, exclusive: bool, out: &Path) -> Result<File, LockError> {
    let io = |source| LockError::Io {
        lock: lock.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(parent_of(lock)).map_err(io)?;
    let mut f = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(lock)
        .map_err(io)?;
    let got = if exclusive {
        f.try_lock()
    } else {
        f.try_lock_shared()
    };
    match got {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            return Err(LockError::Held {
                folder: out.to_path_buf(),
                holder: holder(&mut f, out),
                lock: lock.to_path_buf(),
            })
        }
        Err(TryLockError::Error(e)) => return Err(io(e)),
    }
    if exclusive {
        f.set_len(0).map_err(io)?;
        f.rewind().map_err(io)?;
        writeln!(f, "{}", std::process::id()).map_err(io)?;
        f.flush().map_err(io)?;
    }
    Ok(f)
}

/// Who holds the lock `f`: the PID it names when that process is alive, else the live
/// shard runs that name themselves in their own lock files.
fn holder(f: &mut File, out: &Path) -> String {
    let mut text = String::new();
    let _ = f.take(64).read_to_string(&mut text);
    let alive = |pid: &str| Path::new("/proc").join(pid).exists();
    let pid = text.trim();
    if !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()) && alive(pid) {
        return format!("PID {pid}");
    }
    let prefix = format!(".{}.shard-", base_name(out));
    let mut shards: Vec<String> = std::fs::read_dir(parent_of(out))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .filter_map(|e| std::fs::read_to_string(e.path()).ok())
        .map(|t| t.trim().to_string())
        .filter(|p| !p.is_empty() && alive(p))
        .map(|p| format!("PID {p}"))
        .collect();
    shards.sort();
    shards.dedup();
    if shards.is_empty() {
        "a run whose PID is not recorded".into()
    } else {
        format!("shard runs {}", shards.join(", "))
    }
}
