//! The image of a map (PGM or PNG, as map_server reads them) under a valid YAML.
#![no_main]
use libfuzzer_sys::fuzz_target;
use smoothpath::world::World;

const YAML: [&str; 2] = [
    "image: m.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    "image: m.png\nmode: raw\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, image)) = data.split_first() else {
        return;
    };
    if let Ok(map) = smoothpath::map::parse_world("fuzz", YAML[pick as usize % 2], image) {
        let _ = World::try_from_map(map);
    }
});
