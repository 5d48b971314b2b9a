//! A CSV path file (`simulate --path-file`).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(points) = smoothpath::pathfile::parse_csv(text) {
        assert!(!points.is_empty());
        assert!(points.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
    }
});
