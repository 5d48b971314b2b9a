//! A MovingAI `.map` file.
#![no_main]
use libfuzzer_sys::fuzz_target;
use smoothpath::world::World;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new("fuzz.map");
    if let Ok(map) = smoothpath::map::parse_movingai(path, text, 0.05) {
        let _ = World::try_from_map(map);
    }
});
