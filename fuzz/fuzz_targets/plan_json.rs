//! A plan JSON as `simulate --path-file` reads it (the `plan --json` contract's paths).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let stages = ["raw", "pruned", "smoothed"];
    if let Ok(paths) = smoothpath::pathfile::parse_plan_json(text, &stages) {
        assert_eq!(paths.len(), 3);
        for (_, f) in paths {
            assert!(!f.points.is_empty() && f.points.len() <= smoothpath::pathfile::MAX_POINTS);
            assert!(f.points.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
            let max = smoothpath::track::MAX_HEADING;
            if let Some(h) = f.headings {
                assert!(h.iter().all(|v| v.is_finite() && v.abs() <= max));
            }
        }
    }
});
