//! An output named by a path that is not a regular file — a FIFO, a device such as
//! `/dev/null` — is written into, never replaced: a staged file renamed over it would
//! destroy it (run as root, `--json /dev/null` once left a regular file in place of the
//! device). The oracle is the file system's own file type and the bytes a reader of the
//! FIFO receives, parsed as JSON.

mod common;

use std::os::unix::fs::FileTypeExt;
use std::process::Command;

fn is_fifo(p: &std::path::Path) -> bool {
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_fifo())
}

#[test]
fn a_fifo_target_receives_the_output_and_stays_a_fifo() {
    let dir = common::fresh_dir("stream-targets");
    let fifo = dir.join("out.fifo");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    for args in [
        vec!["plan", "--start", "1,3", "--goal", "8,8", "--json"],
        vec!["simulate", "--start", "1,3", "--goal", "8,8", "--json"],
    ] {
        // The reader opens the FIFO as the command writes it, and reads to its end.
        let path = fifo.clone();
        let reader = std::thread::spawn(move || std::fs::read_to_string(path).unwrap());
        let mut full: Vec<&str> = args.clone();
        full.push(fifo.to_str().unwrap());
        let out = common::smoothpath(&full);
        assert!(
            out.status.success(),
            "{full:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        // Checked before the reader is joined: a FIFO renamed away leaves it waiting.
        assert!(is_fifo(&fifo), "{full:?} replaced the FIFO");
        let text = reader.join().unwrap();
        let doc: serde_json::Value = serde_json::from_str(&text).expect("the FIFO got JSON");
        let schema = doc["schema"].as_str().unwrap_or_default();
        assert!(schema.starts_with("smoothpath/"), "{full:?}: {schema}");
        // Nothing staged is left beside it.
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 1, "{left:?}");
    }
}
