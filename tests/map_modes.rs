//! map_server's modes on small hand-made images. The expected cells are written here from
//! the ROS 2 nav2_map_server rules (p = (255 − v) / 255, or v / 255 with `negate`;
//! trinary: p > occupied_thresh occupied, p < free_thresh free, else unknown; scale: not
//! opaque → unknown, the band between → round(100 (p − free) / (occ − free)); raw: v
//! itself for 0–100, else unknown), then the lethal threshold and the unknown policy.

mod common;

use std::path::PathBuf;

use smoothpath::map::{load_world_with, Cell, LoadOptions, Unknown};

use Cell::{Free as F, Occupied as O, Unknown as U};

/// One image row of grey values `v` (and opacities `a`, if given) with its YAML.
fn write_map(name: &str, mode: &str, negate: u8, v: &[u8], a: Option<&[u8]>) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smoothpath-modes-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let image = match a {
        None => {
            let img = image::GrayImage::from_raw(v.len() as u32, 1, v.to_vec()).unwrap();
            let p = dir.join("map.pgm");
            img.save(&p).unwrap();
            "map.pgm"
        }
        Some(a) => {
            let raw: Vec<u8> = v.iter().zip(a).flat_map(|(v, a)| [*v, *a]).collect();
            let img = image::GrayAlphaImage::from_raw(v.len() as u32, 1, raw).unwrap();
            img.save(dir.join("map.png")).unwrap();
            "map.png"
        }
    };
    let yaml = dir.join("map.yaml");
    std::fs::write(
        &yaml,
        format!("image: {image}\nmode: {mode}\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"),
    )
    .unwrap();
    yaml
}

fn cells(yaml: &std::path::Path, opts: LoadOptions) -> Vec<Cell> {
    load_world_with(yaml, &opts).unwrap().0.cells
}

fn lethal(t: u8) -> LoadOptions {
    LoadOptions {
        lethal_threshold: t,
        ..LoadOptions::default()
    }
}

/// Grey values around the thresholds: 255 (p 0), 206 (p 0.192 < 0.196), 205 (p 0.196078,
/// just above free_thresh), 128 (p 0.498), 90 (p 0.647 ≤ 0.65), 89 (p 0.651), 0 (p 1).
const GREYS: [u8; 7] = [255, 206, 205, 128, 90, 89, 0];

#[test]
fn trinary_thresholds_and_negate_follow_map_server() {
    let y = write_map("trinary", "trinary", 0, &GREYS, None);
    assert_eq!(cells(&y, LoadOptions::default()), [F, F, U, U, U, O, O]);
    // The lethal threshold cannot matter: trinary values are 0, 100 or unknown.
    assert_eq!(cells(&y, lethal(1)), [F, F, U, U, U, O, O]);
    let free = LoadOptions {
        unknown: Unknown::Free,
        ..LoadOptions::default()
    };
    assert_eq!(cells(&y, free), [F, F, F, F, F, O, O]);
    // negate: p = v / 255, so white is occupied: 255 (1), 206 (0.808), 205 (0.804),
    // 128 (0.502), 90 (0.353), 89 (0.349), 0 (0).
    let y = write_map("negate", "trinary", 1, &GREYS, None);
    assert_eq!(cells(&y, LoadOptions::default()), [O, O, O, U, U, U, F]);
}

#[test]
fn scale_maps_the_band_to_costs_and_transparency_to_unknown() {
    // Occupancy values: 0, 0, round(100 · 0.000078 / 0.454) = 0, round(66.5) = 67,
    // round(99.35) = 99, 100, 100.
    let y = write_map("scale", "scale", 0, &GREYS, None);
    assert_eq!(cells(&y, LoadOptions::default()), [F, F, F, F, F, O, O]);
    assert_eq!(cells(&y, lethal(99)), [F, F, F, F, O, O, O]);
    assert_eq!(cells(&y, lethal(67)), [F, F, F, O, O, O, O]);
    assert_eq!(cells(&y, lethal(68)), [F, F, F, F, O, O, O]);
    // A pixel that is not opaque is unknown in scale mode, whatever its grey.
    let alpha = [255, 0, 255, 254, 255, 0, 255];
    let y = write_map("scale-alpha", "scale", 0, &GREYS, Some(&alpha));
    assert_eq!(cells(&y, LoadOptions::default()), [F, U, F, U, F, U, O]);
    // Trinary ignores the alpha channel.
    let y = write_map("trinary-alpha", "trinary", 0, &GREYS, Some(&alpha));
    assert_eq!(cells(&y, LoadOptions::default()), [F, F, U, U, U, O, O]);
}

#[test]
fn raw_values_are_the_occupancy_itself() {
    let v = [0, 1, 50, 99, 100, 101, 255];
    let y = write_map("raw", "raw", 0, &v, None);
    assert_eq!(cells(&y, LoadOptions::default()), [F, F, F, F, O, U, U]);
    assert_eq!(cells(&y, lethal(50)), [F, F, O, O, O, U, U]);
    // No negation in raw mode.
    let y = write_map("raw-negate", "raw", 1, &v, None);
    assert_eq!(cells(&y, LoadOptions::default()), [F, F, F, F, O, U, U]);
}

#[test]
fn the_cli_plans_through_unknown_cells_only_when_told_and_records_it() {
    // 5 m × 2 m, free but for a wall of unknown grey (205) at x = 2.4–2.6 m.
    let v: Vec<u8> = (0..40 * 100)
        .map(|k| {
            if (48..52).contains(&(k % 100)) {
                205
            } else {
                255
            }
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("smoothpath-modes-{}-cli", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    image::GrayImage::from_raw(100, 40, v)
        .unwrap()
        .save(dir.join("wall.pgm"))
        .unwrap();
    let yaml = dir.join("wall.yaml");
    std::fs::write(&yaml, "image: wall.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
    let plan = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_smoothpath"))
            .args([
                "plan",
                "--world",
                yaml.to_str().unwrap(),
                "--start",
                "1,1",
                "--goal",
                "4,1",
                "--json",
                "-",
            ])
            .args(extra)
            .output()
            .unwrap()
    };
    let blocked = plan(&[]);
    assert_eq!(blocked.status.code(), Some(1));
    let free = plan(&["--unknown", "free"]);
    assert!(
        free.status.success(),
        "{}",
        String::from_utf8_lossy(&free.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&free.stdout).unwrap();
    assert_eq!(v["map"]["mode"], "trinary");
    assert_eq!(v["map"]["unknown"], "free");
    assert_eq!(v["map"]["lethal_threshold"], 100);
    // Every plan names the tool and its map by content: the same cells under another
    // file name hash the same, other cells do not.
    assert!(v["tool"].as_str().unwrap().starts_with("smoothpath "));
    let hash = v["world_hash"].as_str().unwrap().to_string();
    assert_eq!(hash.len(), 16);
    std::fs::copy(dir.join("wall.pgm"), dir.join("copy.pgm")).unwrap();
    std::fs::write(
        dir.join("copy.yaml"),
        std::fs::read_to_string(&yaml)
            .unwrap()
            .replace("wall.pgm", "copy.pgm"),
    )
    .unwrap();
    let hash_of = |y: &std::path::Path, extra: &[&str]| -> String {
        let mut args = vec!["plan", "--world", y.to_str().unwrap(), "--start", "1,1"];
        args.extend(["--goal", "4,1", "--json", "-"]);
        args.extend(extra);
        let out = common::smoothpath(&args);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["world_hash"].as_str().unwrap().to_string()
    };
    assert_eq!(
        hash_of(&dir.join("copy.yaml"), &["--unknown", "free"]),
        hash
    );
    assert_ne!(hash_of(std::path::Path::new("paper_office"), &[]), hash);
    let bad = plan(&["--lethal-threshold", "0"]);
    assert_eq!(bad.status.code(), Some(2));
}
