//! A map_server map whose origin yaw is not 0. The expectations come from map_server's
//! frame rule, written here: the world position of image column c, row r (row 0 at the
//! top) of an H-row map is origin + R(yaw)·((c + ½, H − r − ½)·resolution), so a world
//! point p lies in the image cell of q = R(−yaw)(p − origin) / resolution.

mod common;

use common::{fresh_dir, smoothpath};
use serde_json::Value;

const RES: f64 = 0.05;
const W: usize = 120;
const H: usize = 40;
const ORIGIN: [f64; 2] = [10.0, 20.0];
const YAW: f64 = 0.7;
/// The wall, in the map's own metres: x 2.9–3.1, y 0.9–2.0 (a gap below it).
const WALL: [f64; 4] = [2.9, 0.9, 3.1, 2.0];

fn world_of(local: [f64; 2]) -> [f64; 2] {
    let (s, c) = YAW.sin_cos();
    [
        ORIGIN[0] + c * local[0] - s * local[1],
        ORIGIN[1] + s * local[0] + c * local[1],
    ]
}

fn local_of(p: &Value) -> [f64; 2] {
    let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
    let (s, c) = YAW.sin_cos();
    let (dx, dy) = (x - ORIGIN[0], y - ORIGIN[1]);
    [c * dx + s * dy, -s * dx + c * dy]
}

/// Distance of a map-frame point to the wall rectangle.
fn wall_distance(q: [f64; 2]) -> f64 {
    let dx = (WALL[0] - q[0]).max(q[0] - WALL[2]).max(0.0);
    let dy = (WALL[1] - q[1]).max(q[1] - WALL[3]).max(0.0);
    dx.hypot(dy)
}

fn write_map() -> std::path::PathBuf {
    let dir = fresh_dir("rotated");
    let img = image::GrayImage::from_fn(W as u32, H as u32, |c, r| {
        let x = (c as f64 + 0.5) * RES;
        let y = (H as f64 - r as f64 - 0.5) * RES;
        let wall = x > WALL[0] && x < WALL[2] && y > WALL[1] && y < WALL[3];
        image::Luma([if wall { 0 } else { 254 }])
    });
    img.save(dir.join("rot.pgm")).unwrap();
    let yaml = dir.join("rot.yaml");
    std::fs::write(
        &yaml,
        format!(
            "image: rot.pgm\nresolution: {RES}\norigin: [{}, {}, {YAW}]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
            ORIGIN[0], ORIGIN[1]
        ),
    )
    .unwrap();
    yaml
}

#[test]
fn a_rotated_map_is_planned_and_driven_in_world_coordinates() {
    let yaml = write_map();
    let (start, goal) = (world_of([1.0, 1.0]), world_of([5.0, 1.0]));
    // Read without the yaw, the goal would be off the 6 m × 2 m image: (3.18, 3.99) m
    // from the origin.
    let unrotated_goal_y = goal[1] - ORIGIN[1];
    assert!(unrotated_goal_y > H as f64 * RES, "{unrotated_goal_y}");
    let dir = yaml.parent().unwrap().to_path_buf();
    let json = dir.join("sim.json");
    let arg = |p: [f64; 2]| format!("{},{}", p[0], p[1]);
    let out = smoothpath(&[
        "simulate",
        "--world",
        yaml.to_str().unwrap(),
        "--start",
        &arg(start),
        "--goal",
        &arg(goal),
        "--paths",
        "smoothed",
        "--safety",
        "0.05",
        "--json",
        json.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning") && stderr.contains("origin yaw 0.7"),
        "{stderr}"
    );
    let v: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let plan = &v["plan"];
    assert_eq!(plan["map"]["origin_yaw"], YAW);
    for (key, want) in [("start", start), ("goal", goal)] {
        let got = [
            plan[key][0].as_f64().unwrap(),
            plan[key][1].as_f64().unwrap(),
        ];
        assert!(
            (got[0] - want[0]).hypot(got[1] - want[1]) < 1e-9,
            "{key} {got:?}"
        );
    }
    // Every smoothed sample, read by the map_server rule, is inside the image, clear of
    // the wall by at least the robot's inflation minus one cell, and the path passes the
    // wall through the gap below it.
    let inflation = plan["params"]["inflation"]["reach"].as_f64().unwrap();
    let mut passed_gap = false;
    for p in plan["smoothed"]["points"].as_array().unwrap() {
        let q = local_of(p);
        assert!(
            (0.0..W as f64 * RES).contains(&q[0]) && (0.0..H as f64 * RES).contains(&q[1]),
            "{q:?} off the image"
        );
        let d = wall_distance(q);
        assert!(d >= inflation - RES, "{q:?} is {d} m from the wall");
        passed_gap |= (WALL[0]..WALL[2]).contains(&q[0]) && q[1] < WALL[1];
    }
    assert!(passed_gap, "the path never crossed below the wall");
    let run = &v["runs"][0];
    let said = format!(
        "reached {} contacts {} clearance {}",
        run["reached_goal"], run["contacts"], run["min_clearance"]
    );
    assert_eq!(run["reached_goal"], true, "{said}");
    assert_eq!(run["contacts"], 0, "{said}");
    assert!(
        run["min_clearance"].as_f64().unwrap() >= 0.05 - 0.005,
        "{said}"
    );
    let pose = &run["min_clearance_pose"];
    let q = local_of(pose);
    // The closest pose is near the wall or the corridor's sides, in the map.
    assert!(
        (0.0..6.0).contains(&q[0]) && (0.0..2.0).contains(&q[1]),
        "{q:?}"
    );
    let rstart = local_of(&run["start"]);
    assert!(
        (rstart[0] - 1.0).hypot(rstart[1] - 1.0) < 1e-9,
        "{rstart:?}"
    );

    // The same path handed back as a world-frame CSV drives the same way (no contact: a
    // map-frame reading would put it off the map).
    let csv: String = plan["smoothed"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| format!("{},{}\n", p[0], p[1]))
        .collect();
    let csv_path = dir.join("path.csv");
    std::fs::write(&csv_path, csv).unwrap();
    let again = dir.join("again.json");
    let out = smoothpath(&[
        "simulate",
        "--world",
        yaml.to_str().unwrap(),
        "--path-file",
        csv_path.to_str().unwrap(),
        "--json",
        again.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let w: Value = serde_json::from_slice(&std::fs::read(&again).unwrap()).unwrap();
    assert_eq!(w["runs"][0]["reached_goal"], true);
    assert_eq!(w["runs"][0]["contacts"], 0);
}
