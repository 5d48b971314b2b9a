//! One MCAP file of a bag, as `--world BAG` and `--path-file BAG` read it: the container
//! (chunks, compression, CRCs, record lengths) under a small record cap, then the map and
//! the paths on their topics.
#![no_main]
use libfuzzer_sys::fuzz_target;
use smoothpath::map::LoadOptions;
use smoothpath::ros::{self, Select};

fuzz_target!(|data: &[u8]| {
    let name = std::path::Path::new("fuzz.mcap");
    let opts = LoadOptions {
        max_cells: 1 << 20,
        max_file_bytes: 1 << 20,
        ..LoadOptions::default()
    };
    if let Ok(world) = ros::map_from_mcap(name, data, "/map", &opts) {
        assert_eq!(world.map.cells.len(), world.map.width * world.map.height);
    }
    for select in [Select::Last, Select::All, Select::Index(1)] {
        if let Ok((paths, count)) = ros::paths_from_mcap(name, data, "/plan", select, 1 << 20) {
            assert!(!paths.is_empty() && paths.len() <= count);
            for p in paths {
                assert_eq!(p.points.len(), p.headings.len());
                assert!(p.points.iter().all(|q| q.x.is_finite() && q.y.is_finite()));
            }
        }
    }
});
