//! One CDR message as a bag holds it: the first byte picks the type
//! (0: `nav_msgs/msg/OccupancyGrid` into a world, else `nav_msgs/msg/Path`), the rest is
//! the encapsulation header and body.
#![no_main]
use libfuzzer_sys::fuzz_target;
use smoothpath::map::LoadOptions;
use smoothpath::ros;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, msg)) = data.split_first() else {
        return;
    };
    if kind == 0 {
        let opts = LoadOptions {
            max_cells: 1 << 20,
            ..LoadOptions::default()
        };
        if let Ok(w) = ros::world_from_grid_cdr(std::path::Path::new("fuzz"), msg, &opts) {
            assert!(w.map.cells.len() <= 1 << 20);
        }
    } else if let Ok(p) = ros::path_from_cdr(msg) {
        assert!(!p.points.is_empty() && p.points.len() == p.headings.len());
    }
});
