//! Several output files that appear together or not at all.
//!
//! Each file is written to a temporary file beside its target first. Committing checks
//! every target, keeps a hard-linked backup of each target that exists, then renames the
//! temporary files into place; when one rename fails, the ones before it are undone
//! (the backup put back, or the new file removed), so a failed command leaves none of its
//! outputs and every file it would have replaced as it was.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::{is_stream, parent_of, place, stage_with};

/// Staged output files, renamed into place by [`Staged::commit`]; dropped without a
/// commit, the temporary files are removed.
#[derive(Debug, Default)]
pub struct Staged {
    files: Vec<(PathBuf, PathBuf)>,
}

/// Files renamed into place whose previous contents are still kept: [`Committed::undo`]
/// puts them back, [`Committed::finish`] (or dropping it) discards them.
#[derive(Debug)]
pub struct Committed {
    done: Vec<(PathBuf, Option<PathBuf>)>,
}

/// Refuses a target that cannot be a file: a folder, or one whose parent is a file.
pub fn check_target(target: &Path) -> std::io::Result<()> {
    let what = |m: String| Err(std::io::Error::other(m));
    if target.is_dir() {
        return what(format!("{} is a folder, not a file", target.display()));
    }
    let mut p = parent_of(target);
    // The nearest existing ancestor must be a folder (create_dir_all makes the rest).
    loop {
        match std::fs::metadata(&p) {
            Ok(m) if m.is_dir() => return Ok(()),
            Ok(_) => {
                return what(format!(
                    "{} is a file, so {} cannot be written inside it",
                    p.display(),
                    target.display()
                ))
            }
            Err(_) => match p.parent().filter(|q| !q.as_os_str().is_empty()) {
                Some(q) => p = q.to_path_buf(),
                None => return Ok(()),
            },
        }
    }
}

impl Staged {
    /// No files yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes `bytes` to a temporary file beside `target`.
    pub fn add(&mut self, target: &Path, bytes: &[u8]) -> std::io::Result<()> {
        self.add_with(target, |w| w.write_all(bytes))
    }

    /// Streams a file's content through `fill` into a temporary file beside `target`.
    pub fn add_with(
        &mut self,
        target: &Path,
        fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        check_target(target)?;
        let tmp = stage_with(target, fill)?;
        self.files.push((tmp, target.to_path_buf()));
        Ok(())
    }

    /// Renames every staged file into place, or none (see the module doc), and discards
    /// the backups.
    pub fn commit(self) -> std::io::Result<()> {
        self.commit_keeping().map(Committed::finish)
    }

    /// Like [`Staged::commit`], but keeps the replaced files' backups so that a later step
    /// that fails (another result set's swap) can undo this commit too.
    pub fn commit_keeping(mut self) -> std::io::Result<Committed> {
        let files = std::mem::take(&mut self.files);
        for (_, target) in &files {
            if let Err(e) = check_target(target) {
                remove_all(&files);
                return Err(e);
            }
        }
        let mut done = Committed { done: Vec::new() };
        for (k, (tmp, target)) in files.iter().enumerate() {
            // A device or a FIFO is written in place: it keeps no backup, and a later
            // failure cannot unwrite it (the files around it are still undone).
            let step = if is_stream(target) {
                place(tmp, target).map(|()| None)
            } else {
                backup(target).and_then(|b| {
                    std::fs::rename(tmp, target)
                        .map(|()| Some(b.clone()))
                        .inspect_err(|_| {
                            // The target is untouched; only the backup goes.
                            if let Some(b) = &b {
                                let _ = std::fs::remove_file(b);
                            }
                        })
                })
            };
            match step {
                Ok(Some(b)) => done.done.push((target.clone(), b)),
                Ok(None) => {}
                Err(e) => {
                    remove_all(&files[k..]);
                    done.undo();
                    return Err(std::io::Error::new(
                        e.kind(),
                        format!("{}: {e}", target.display()),
                    ));
                }
            }
        }
        Ok(done)
    }
}

impl Committed {
    /// Puts every replaced file back and removes the new ones that replaced nothing.
    pub fn undo(mut self) {
        while let Some((target, b)) = self.done.pop() {
            restore(&target, b.as_deref());
        }
    }

    /// Discards the backups: the commit stands.
    pub fn finish(mut self) {
        for (_, b) in self.done.drain(..) {
            if let Some(b) = b {
                let _ = std::fs::remove_file(b);
            }
        }
    }
}

impl Drop for Committed {
    fn drop(&mut self) {
        for (_, b) in self.done.drain(..) {
            if let Some(b) = b {
                let _ = std::fs::remove_file(b);
            }
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        remove_all(&self.files);
    }
}

fn remove_all(files: &[(PathBuf, PathBuf)]) {
    for (tmp, _) in files {
        let _ = std::fs::remove_file(tmp);
    }
}

/// A hard link (or, where links fail, a copy) of `target` beside it, when it exists.
fn backup(target: &Path) -> std::io::Result<Option<PathBuf>> {
    if std::fs::symlink_metadata(target).is_err() {
        return Ok(None);
    }
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let b = parent_of(target).join(format!(".{name}.bak{}", std::process::id()));
    let _ = std::fs::remove_file(&b);
    if std::fs::hard_link(target, &b).is_err() {
        std::fs::copy(target, &b)?;
    }
    Ok(Some(b))
}

/// Puts `backup` back over `target`, or removes `target` when it replaced nothing.
fn restore(target: &Path, backup: Option<&Path>) {
    match backup {
        Some(b) => {
            let _ = std::fs::rename(b, target);
        }
        None => {
            let _ = std::fs::remove_file(target);
        }
    }
}
