//! Writing files without leaving half-written output behind.

use std::io::Write;
use std::path::{Path, PathBuf};

mod lock;
mod staged;

pub use lock::{lock_path, Access, LockError, OutLock};
pub use staged::{check_target, Committed, Staged};

/// The version of the JSON contracts the README spells out; it grows when a key changes
/// meaning (keys are only ever added, so readers of an older schema keep working).
pub const SCHEMA_VERSION: u32 = 1;

/// The schema name of a document kind (`plan`, `trial`, `simulate`, …): `smoothpath/plan/v1`.
pub fn schema(kind: &str) -> String {
    format!("smoothpath/{kind}/v{SCHEMA_VERSION}")
}

/// The tool name and version every document and identity records (`smoothpath 0.1.0`).
pub fn tool() -> String {
    format!("smoothpath {}", env!("CARGO_PKG_VERSION"))
}

/// Adds `tool`, `version` and `schema` to a JSON object, so any file says which tool
/// wrote it and which contract it follows.
pub fn stamp_doc(v: &mut serde_json::Value, kind: &str) {
    if let Some(m) = v.as_object_mut() {
        m.insert("tool".into(), tool().into());
        m.insert("version".into(), env!("CARGO_PKG_VERSION").into());
        m.insert("schema".into(), schema(kind).into());
    }
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], but the content is streamed by `fill` (a large JSON need not
/// be held in memory as bytes).
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = stage_with(path, fill)?;
    place(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// Whether `path` names something that exists and is neither a regular file nor a
/// folder: a device such as `/dev/null` or `/dev/stdout`, a FIFO, a socket. Renaming a
/// file over it would destroy it (run as root, `--json /dev/null` replaced the device
/// with a regular file), so it is written in place instead.
pub fn is_stream(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// Puts the staged `tmp` in place of `target`: renamed over it, or, for a stream
/// target ([`is_stream`]), copied into it and removed.
pub(crate) fn place(tmp: &Path, target: &Path) -> std::io::Result<()> {
    if !is_stream(target) {
        return std::fs::rename(tmp, target);
    }
    let mut to = std::fs::OpenOptions::new().write(true).open(target)?;
    std::io::copy(&mut std::fs::File::open(tmp)?, &mut to)?;
    to.flush()?;
    std::fs::remove_file(tmp)
}

/// Writes and syncs the temporary file beside `path` (`.NAME.tmpPID`, its folder created;
/// in the temporary folder for a stream target) and returns it, for the caller to put in
/// place of `path` once every output is staged. Nothing is left behind on failure.
pub fn stage_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<PathBuf> {
    check_target(path)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    // A stream target's folder (`/dev`) is no place for a temporary file.
    let tmp = if is_stream(path) {
        std::env::temp_dir().join(format!(".smoothpath-{name}.tmp{}", std::process::id()))
    } else {
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
        if let Some(d) = dir {
            std::fs::create_dir_all(d)?;
        }
        dir.unwrap_or_else(|| Path::new("."))
            .join(format!(".{name}.tmp{}", std::process::id()))
    };
    let result = (|| {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()
    })();
    match result {
        Ok(()) => Ok(tmp),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// A folder of outputs that appears all at once: files are written into a staging
/// folder beside `out`, and [`ResultSet::commit`] swaps it with `out` in one atomic
/// `renameat2(RENAME_EXCHANGE)` (Linux), so a reader — or a run killed at any moment —
/// sees the old set or the new one, never a mix. Files in `out` that are not among
/// `names` (shards, notes) are carried into the new set by hard links. Dropped without a
/// commit, the staging folder is removed; staging folders of killed runs are removed by
/// the next [`ResultSet::begin`] on the same `out`.
#[derive(Debug)]
pub struct ResultSet {
    out: PathBuf,
    stage: PathBuf,
    names: &'static [&'static str],
    committed: bool,
}

impl ResultSet {
    /// Prepares a staging folder for `out`, whose result files are `names`. Refuses an
    /// `out` that is a file or holds sub-folders (they could not be carried atomically).
    pub fn begin(out: &Path, names: &'static [&'static str]) -> std::io::Result<Self> {
        let parent = parent_of(out);
        std::fs::create_dir_all(&parent)?;
        let base = base_name(out);
        remove_stale(&parent, &base);
        if out.exists() {
            for e in std::fs::read_dir(out)? {
                let e = e?;
                if e.file_type()?.is_dir() {
                    return Err(std::io::Error::other(format!(
                        "{} holds the folder {}; an output folder may hold only files",
                        out.display(),
                        e.file_name().to_string_lossy()
                    )));
                }
            }
        }
        let stage = parent.join(format!(".{base}.staging-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&stage);
        std::fs::create_dir(&stage)?;
        Ok(Self {
            out: out.to_path_buf(),
            stage,
            names,
            committed: false,
        })
    }

    /// The staging folder to write the new files into.
    pub fn dir(&self) -> &Path {
        &self.stage
    }

    /// Makes the staged files the result set in one step.
    pub fn commit(mut self) -> std::io::Result<()> {
        self.carry_foreign()?;
        sync_dir(&self.stage)?;
        if self.out.exists() {
            exchange(&self.stage, &self.out)?;
            // The staging path now holds the previous set.
            let _ = std::fs::remove_dir_all(&self.stage);
        } else {
            std::fs::rename(&self.stage, &self.out)?;
        }
        self.committed = true;
        sync_dir(&parent_of(&self.out))
    }

    /// Hard-links every file of `out` that is not a result file into the staging folder.
    fn carry_foreign(&self) -> std::io::Result<()> {
        if !self.out.exists() {
            return Ok(());
        }
        for e in std::fs::read_dir(&self.out)? {
            let e = e?;
            let name = e.file_name();
            let n = name.to_string_lossy();
            let stale_tmp = n.starts_with('.') && n.contains(".tmp");
            if self.names.contains(&n.as_ref()) || stale_tmp || !e.file_type()?.is_file() {
                continue;
            }
            let dst = self.stage.join(&name);
            if !dst.exists() {
                std::fs::hard_link(e.path(), dst)?;
            }
        }
        Ok(())
    }
}

impl Drop for ResultSet {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}

/// The folder a result set for `out` is written to: `out` itself, or the folder a
/// symbolic link `out` points to (the new set is staged beside that folder, on its file
/// system, so the swap is one rename and the link is kept). Refuses an `out` that is a
/// file, a dangling link, or a mount point (the staging folder beside it would be on
/// another file system, and the swap impossible) — before any work is done.
pub fn resolve_out(out: &Path) -> std::io::Result<PathBuf> {
    let err = |m: String| Err(std::io::Error::other(m));
    let meta = match std::fs::symlink_metadata(out) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out.to_path_buf()),
        Err(e) => return Err(e),
    };
    let real = if meta.file_type().is_symlink() {
        match std::fs::canonicalize(out) {
            Ok(r) => r,
            Err(_) => {
                let to = std::fs::read_link(out).unwrap_or_default();
                return err(format!(
                    "{} is a symbolic link to {}, which does not exist; create that folder or give another --out",
                    out.display(),
                    to.display()
                ));
            }
        }
    } else {
        out.to_path_buf()
    };
    let m = std::fs::metadata(&real)?;
    if !m.is_dir() {
        return err(format!(
            "{} is a file; an output folder must be a folder",
            real.display()
        ));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let parent = std::fs::metadata(parent_of(&real))?;
        if parent.dev() != m.dev() {
            return err(format!(
                "{} is a mount point: its result set could not be swapped in atomically from beside it; give a folder inside it (e.g. {})",
                real.display(),
                real.join("results").display()
            ));
        }
    }
    Ok(real)
}

fn parent_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn base_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into())
}

/// Removes staging folders of `base` left by runs that no longer exist.
fn remove_stale(parent: &Path, base: &str) {
    let prefix = format!(".{base}.staging-");
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name.strip_prefix(&prefix) else {
            continue;
        };
        if !process_alive(pid) {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// Whether the process `pid` is running (a live run's staging folder is left alone).
fn process_alive(pid: &str) -> bool {
    if pid == std::process::id().to_string() {
        return false;
    }
    cfg!(target_os = "linux") && Path::new("/proc").join(pid).exists()
}

#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(std::io::Error::from)
}

/// Without an atomic exchange, two renames: a kill between them leaves `b` missing
/// (its previous content beside it as `.old`), never a mix.
#[cfg(not(target_os = "linux"))]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    let old = parent_of(b).join(format!(".{}.old-{}", base_name(b), std::process::id()));
    std::fs::rename(b, &old)?;
    std::fs::rename(a, b)?;
    std::fs::rename(&old, a)
}

fn sync_dir(d: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    std::fs::File::open(d)?.sync_all()?;
    #[cfg(not(unix))]
    let _ = d;
    Ok(())
}
