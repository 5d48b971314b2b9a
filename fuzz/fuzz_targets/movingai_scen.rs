//! A MovingAI `.scen` problem list.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(problems) = smoothpath::map::parse_scen(std::path::Path::new("fuzz.scen"), text) {
        for p in &problems {
            let (s, g) = p.endpoints(0.05);
            assert!(s.x.is_finite() && s.y.is_finite() && g.x.is_finite() && g.y.is_finite());
        }
    }
});
