//! A CSV path file (`simulate --path-file`), with and without a heading column.
#![no_main]
use libfuzzer_sys::fuzz_target;
use smoothpath::pathfile::{parse_columns, parse_csv, Columns, MAX_POINTS};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(points) = parse_csv(text) {
        assert!(!points.is_empty() && points.len() <= MAX_POINTS);
        assert!(points.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
    }
    let cols = Columns {
        theta: Some("theta".into()),
        ..Columns::default()
    };
    if let Ok(f) = parse_columns(text, &cols, true) {
        let h = f.headings.expect("a theta column was chosen");
        assert_eq!(h.len(), f.points.len());
        let max = smoothpath::track::MAX_HEADING;
        assert!(h.iter().all(|v| v.is_finite() && v.abs() <= max));
    }
});
