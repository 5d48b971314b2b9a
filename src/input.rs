//! Reading untrusted input files with bounds: only regular files are opened (a FIFO
//! would block the open, a device such as `/dev/zero` never ends), whole-file reads stop
//! at a size cap, and JSON Lines are read a line at a time with a line-length cap, so no
//! input can make a command hang or allocate without bound.

use std::fs::File;
use std::io::{BufRead, Read};
use std::path::Path;

/// Default cap of a whole-file text input (path files, pairs, map YAML, `.scen`):
/// 64 MiB, about 1.5 million points of a path. Raised with the CLI's `--max-file-bytes`.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Cap of one JSON Lines record (a journal or shard line): 64 MiB — a trial with
/// `--trajectories` is tens of kB per thousand steps.
pub const MAX_RECORD_BYTES: usize = 64 << 20;

/// The error of a refused input; the caller's error names the file, so the message
/// says only what is wrong with it.
fn refused(what: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, what)
}

/// What a file that is not a regular file is, for the message.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

/// Opens `path` for reading if it is a regular file (links followed); anything else is
/// refused before it is opened, so a FIFO cannot block and a device cannot stream.
/// Errors say what is wrong, not which file: the caller names it.
pub fn open_regular(path: &Path) -> std::io::Result<File> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(refused(format!(
            "not a regular file but {}; give a regular file",
            kind(&meta)
        )));
    }
    let f = File::open(path)?;
    // The same check on what was opened: the path may have changed in between.
    let meta = f.metadata()?;
    if !meta.is_file() {
        return Err(refused(format!(
            "not a regular file but {}; give a regular file",
            kind(&meta)
        )));
    }
    Ok(f)
}

/// Reads a whole regular file of at most `cap` bytes; a larger one is refused before it
/// is read (and a file growing while read stops at the cap).
pub fn read_capped(path: &Path, cap: u64, flag: &str) -> std::io::Result<Vec<u8>> {
    let f = open_regular(path)?;
    let len = f.metadata()?.len();
    let too_big = |n: u64| {
        refused(format!(
            "{n} bytes, more than the cap of {cap} bytes (raise it with {flag})"
        ))
    };
    if len > cap {
        return Err(too_big(len));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    f.take(cap + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// [`read_capped`] as UTF-8 text.
pub fn read_text_capped(path: &Path, cap: u64, flag: &str) -> std::io::Result<String> {
    let bytes = read_capped(path, cap, flag)?;
    String::from_utf8(bytes).map_err(|e| {
        refused(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// Reads one line (up to and including `\n`) into `buf`, at most `cap` bytes; returns its
/// length (0 at the end). A longer line is an error naming the line, so a
/// file without newlines (a sparse file, a device) is never read whole into memory.
pub fn read_line_capped(
    reader: &mut impl BufRead,
    buf: &mut Vec<u8>,
    cap: usize,
    line: usize,
) -> std::io::Result<usize> {
    buf.clear();
    let n = reader.take(cap as u64 + 1).read_until(b'\n', buf)?;
    if n > cap {
        return Err(refused(format!(
            "line {line} is longer than {cap} bytes: not a record of ours"
        )));
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("smoothpath-input-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d.join(name)
    }

    #[test]
    fn devices_folders_and_fifos_are_refused_before_reading() {
        let e = read_capped(Path::new("/dev/zero"), 10, "--x").unwrap_err();
        assert!(
            e.to_string().contains("not a regular file but a device"),
            "{e}"
        );
        let e = read_capped(Path::new("/"), 10, "--x").unwrap_err();
        assert!(e.to_string().contains("but a folder"), "{e}");
        #[cfg(target_os = "linux")]
        {
            let fifo = scratch("fifo");
            let _ = std::fs::remove_file(&fifo);
            rustix::fs::mknodat(
                rustix::fs::CWD,
                &fifo,
                rustix::fs::FileType::Fifo,
                rustix::fs::Mode::from_raw_mode(0o600),
                0,
            )
            .unwrap();
            // Opening a FIFO for reading would block until a writer comes: refused first.
            let e = read_capped(&fifo, 10, "--x").unwrap_err();
            assert!(e.to_string().contains("but a FIFO"), "{e}");
            let _ = std::fs::remove_file(&fifo);
        }
    }

    #[test]
    fn the_cap_is_checked_before_and_while_reading() {
        let p = scratch("big");
        std::fs::write(&p, vec![b'a'; 101]).unwrap();
        let e = read_capped(&p, 100, "--max-file-bytes").unwrap_err();
        assert!(
            e.to_string()
                .contains("101 bytes, more than the cap of 100"),
            "{e}"
        );
        assert_eq!(read_capped(&p, 101, "--x").unwrap().len(), 101);
    }

    #[test]
    fn a_line_longer_than_the_cap_is_an_error_not_an_allocation() {
        let mut r = std::io::Cursor::new(vec![0u8; 1000]);
        let mut buf = Vec::new();
        let e = read_line_capped(&mut r, &mut buf, 100, 1).unwrap_err();
        assert!(
            e.to_string().contains("line 1 is longer than 100 bytes"),
            "{e}"
        );
        assert!(buf.len() <= 101);
        let mut r = std::io::Cursor::new(b"{}\n{}".to_vec());
        assert_eq!(read_line_capped(&mut r, &mut buf, 100, 1).unwrap(), 3);
        assert_eq!(read_line_capped(&mut r, &mut buf, 100, 2).unwrap(), 2);
        assert_eq!(read_line_capped(&mut r, &mut buf, 100, 3).unwrap(), 0);
    }
}
