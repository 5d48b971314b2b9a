//! A ROS map_server YAML and its image: the first two bytes give the YAML's length.
#![no_main]
use libfuzzer_sys::fuzz_target;
use smoothpath::world::World;

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let n = (u16::from_le_bytes([data[0], data[1]]) as usize).min(data.len() - 2);
    let (yaml, image) = data[2..].split_at(n);
    let yaml = String::from_utf8_lossy(yaml);
    if let Ok(map) = smoothpath::map::parse_world("fuzz", &yaml, image) {
        // A map that loads must also build a world (rectangles, obstacle grid).
        let _ = World::try_from_map(map);
    }
});
