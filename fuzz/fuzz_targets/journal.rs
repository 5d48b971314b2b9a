//! An experiment's journal as `--resume` reads it back. The expected identity is taken
//! from the first line when it has one, so mutations of a real journal (the seed corpus)
//! reach the record, seed, order and torn-line checks.
#![no_main]
use libfuzzer_sys::fuzz_target;
use smoothpath::experiment::{read_journal, Identity};

fuzz_target!(|data: &[u8]| {
    let first = data.split(|&b| b == b'\n').next().unwrap_or_default();
    let identity = serde_json::from_slice::<serde_json::Value>(first)
        .ok()
        .and_then(|v| serde_json::from_value::<Identity>(v.get("experiment")?.clone()).ok());
    let Some(identity) = identity else {
        return;
    };
    // At most a few thousand trials: the indices are allocated here, not by the reader.
    let indices: Vec<usize> = (0..identity.trials.min(4096)).collect();
    let path = std::path::Path::new("fuzz.partial.jsonl");
    for strict in [false, true] {
        let mut reader = std::io::Cursor::new(data);
        if let Ok((done, keep, torn)) =
            read_journal(&mut reader, path, &identity, (0, 1), &indices, strict)
        {
            assert!(done <= indices.len());
            assert!(keep as usize + torn <= data.len());
            assert!(!strict || torn == 0);
        }
    }
});
