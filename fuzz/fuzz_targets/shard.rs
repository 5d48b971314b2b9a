//! A shard of trial records (`merge` input, JSON Lines).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = smoothpath::experiment::parse_records(std::path::Path::new("fuzz.jsonl"), text);
});
