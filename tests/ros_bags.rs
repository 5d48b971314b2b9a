//! ROS 2 bags in and out, against readers and writers that are not ours.
//!
//! - Bags `simulate --bag` writes are decoded message by message by the Python `rosbags`
//!   package and by `mcap` + `mcap-ros2-support` (`tests/fixtures/ros/check_bag.py`) and
//!   compared with the run's JSON, its telemetry and the PGM the map came from.
//! - Bags `rosbags` wrote (`tests/fixtures/ros/make_bag.py`; one committed in
//!   `tests/fixtures/ros/room`, fresh ones for Humble and Jazzy and a turned map) are read
//!   as the same map given as YAML + PGM and the same paths given as CSV.
//! - Malformed bags give errors naming the file, topic and message.
//!
//! CI installs the Python packages and sets `SMOOTHPATH_REQUIRE_ROSBAGS=1`; without them
//! the Python checks SKIP visibly and the committed fixture's checks still run.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use smoothpath::ros::{bag::BagWriter, msg};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ros")
}

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_smoothpath"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

/// `run` of a command line split at spaces (file names here have none; relative to `dir`).
fn cmd(dir: &Path, line: &str) -> Output {
    run(dir, &line.split_whitespace().collect::<Vec<_>>())
}

fn ok(o: Output) -> Output {
    assert!(
        o.status.success(),
        "exit {:?}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// Whether the Python readers and writer are importable; fails instead of skipping under
/// `SMOOTHPATH_REQUIRE_ROSBAGS=1`.
fn python_bags() -> bool {
    let o = Command::new("python3")
        .args(["-c", "import rosbags, mcap, mcap_ros2, numpy"])
        .output();
    let have = o.is_ok_and(|o| o.status.success());
    if !have {
        assert!(
            std::env::var_os("SMOOTHPATH_REQUIRE_ROSBAGS").is_none(),
            "SMOOTHPATH_REQUIRE_ROSBAGS is set but `import rosbags, mcap, mcap_ros2, numpy` fails"
        );
        common::skip("the Python packages rosbags, mcap and mcap-ros2-support are not installed");
    }
    have
}

fn python(args: &[&str]) -> String {
    let o = Command::new("python3").args(args).output().unwrap();
    assert!(
        o.status.success(),
        "python3 {args:?}:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A fresh copy of the fixture room made by rosbags (`make_bag.py OUT ARGS`).
fn make_room(name: &str, args: &[&str]) -> PathBuf {
    let d = common::fresh_dir(name);
    let script = fixtures().join("make_bag.py");
    let mut a = vec![script.to_str().unwrap(), d.to_str().unwrap()];
    a.extend_from_slice(args);
    python(&a);
    d
}

/// Copies the committed fixture into a fresh folder (tests may damage their copy).
fn committed_room(name: &str) -> PathBuf {
    let d = common::fresh_dir(name);
    let src = fixtures().join("room");
    std::fs::create_dir_all(d.join("bag")).unwrap();
    for f in ["room.yaml", "room.pgm", "plan_0.csv", "plan_1.csv"] {
        std::fs::copy(src.join(f), d.join(f)).unwrap();
    }
    for f in ["metadata.yaml", "bag.mcap"] {
        std::fs::copy(src.join("bag").join(f), d.join("bag").join(f)).unwrap();
    }
    d
}

/// `plan` on the bag's map and on the YAML + PGM give the same world and the same plan;
/// `simulate` of each bag path equals `simulate` of its CSV, step for step; `--message
/// all` drives both messages with their stamps.
fn bag_reads_as_yaml_and_csv(d: &Path) {
    let q = "--start 0,1.5 --goal 4.2,1.5 --safety 0.05";
    ok(cmd(d, &format!("plan --world bag --json a.json {q}")));
    ok(cmd(d, &format!("plan --world room.yaml --json b.json {q}")));
    let (a, b) = (d.join("a.json"), d.join("b.json"));
    let (a, b) = (json(&a), json(&b));
    assert_eq!(a["world_hash"], b["world_hash"], "the same cells");
    assert_eq!(a["resolution"], b["resolution"]);
    for k in ["raw", "pruned", "smoothed"] {
        assert_eq!(a[k]["points"], b[k]["points"], "{k}");
    }
    assert_eq!(a["safety"]["met"], Value::Bool(true));
    assert_eq!(a["map"]["frame_id"], "map");
    assert_eq!(a["map"]["mode"], "occupancy_grid");

    for i in ["0", "1"] {
        ok(cmd(
            d,
            &format!("simulate --world bag --path-file bag --message {i} --json s{i}.json"),
        ));
        ok(cmd(
            d,
            &format!("simulate --world room.yaml --path-file plan_{i}.csv --json c{i}.json"),
        ));
        let (s, c) = (d.join(format!("s{i}.json")), d.join(format!("c{i}.json")));
        let (s, c) = (json(&s), json(&c));
        let (rs, rc) = (&s["runs"][0], &c["runs"][0]);
        assert_eq!(rs["path"], "plan");
        assert!(rs["trajectory"].as_array().unwrap().len() > 100);
        for k in [
            "trajectory",
            "min_clearance",
            "contacts",
            "reached_goal",
            "duration",
        ] {
            assert_eq!(rs[k], rc[k], "message {i}: {k}");
        }
        assert_eq!(
            rs["stamp"].as_f64().unwrap(),
            10.25 + i.parse::<f64>().unwrap()
        );
        assert_eq!(rs["reached_goal"], Value::Bool(true));
    }
    let o = ok(cmd(
        d,
        "simulate --world bag --path-file bag --message all --json all.json",
    ));
    let all = d.join("all.json");
    let runs = json(&all)["runs"].as_array().unwrap().clone();
    let names: Vec<_> = runs.iter().map(|r| r["path"].as_str().unwrap()).collect();
    assert_eq!(names, ["plan_0", "plan_1"]);
    let stamps: Vec<_> = runs.iter().map(|r| r["stamp"].as_f64().unwrap()).collect();
    assert_eq!(stamps, [10.25, 11.25]);
    assert!(
        stderr(&o).contains("/plan message 1 of 2 (stamp 11.250 s): 5 poses"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn committed_rosbags_fixture_reads_as_its_yaml_and_csv() {
    bag_reads_as_yaml_and_csv(&committed_room("ros-committed"));
}

#[test]
fn fresh_rosbags_bags_read_as_yaml_and_csv_for_humble_jazzy_and_a_turned_map() {
    if !python_bags() {
        return;
    }
    bag_reads_as_yaml_and_csv(&make_room("ros-humble", &["--distro", "humble"]));
    bag_reads_as_yaml_and_csv(&make_room("ros-jazzy", &["--distro", "jazzy"]));
    bag_reads_as_yaml_and_csv(&make_room("ros-yaw", &["--yaw", "0.3"]));
}

/// `simulate --bag` of `args` on the room, checked by both Python readers against the
/// run's JSON, telemetry and the PGM (lethal threshold `lethal`).
fn check_written(d: &Path, name: &str, lethal: &str, args: &[&str]) -> Value {
    let j = d.join(format!("{name}.json"));
    let t = d.join(format!("{name}.csv"));
    let mut a = vec![
        "--lethal-threshold",
        lethal,
        "simulate",
        "--world",
        "room.yaml",
        "--bag",
        name,
        "--json",
        j.to_str().unwrap(),
        "--telemetry",
        t.to_str().unwrap(),
    ];
    a.extend_from_slice(args);
    let o = run(d, &a);
    assert!(
        o.status.code().is_some_and(|c| c == 0 || c == 3),
        "{}",
        stderr(&o)
    );
    let bag = d.join(name);
    let script = fixtures().join("check_bag.py");
    let out = python(&[
        script.to_str().unwrap(),
        bag.to_str().unwrap(),
        j.to_str().unwrap(),
        t.to_str().unwrap(),
        d.join("room.pgm").to_str().unwrap(),
        lethal,
    ]);
    eprintln!("{name}: {out}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn bags_we_write_decode_in_rosbags_and_mcap_as_the_runs_json() {
    if !python_bags() {
        return;
    }
    let d = make_room("ros-write", &[]);
    // A planned run with safety: /map, three /plan paths, three runs without contact.
    let v = check_written(
        &d,
        "planned",
        "50",
        &["--start", "0,1.5", "--goal", "4.2,1.5", "--safety", "0.05"],
    );
    for r in v.as_array().unwrap() {
        assert_eq!(r["topics"], 15, "{r}");
        assert!(r["max_pose_diff"].as_f64().unwrap() <= 1e-6);
        assert_eq!(r["smoothed_contacts"], 0);
    }
    // A straight line through the wall: the contact is marked.
    std::fs::write(d.join("wall.csv"), "x,y\n0,1.5\n4.2,1.5\n").unwrap();
    let v = check_written(&d, "wall", "100", &["--path-file", "wall.csv"]);
    for r in v.as_array().unwrap() {
        assert!(r["file_contacts"].as_u64().unwrap() >= 1, "{r}");
    }
    // The bag's trajectory is the JSON's to 1e-6 (the JSON rounds to 1e-6).
    assert!(v[0]["max_pose_diff"].as_f64().unwrap() <= 1e-6);
}

#[test]
fn a_bag_we_write_reads_back_as_the_map_and_paths_we_drove() {
    let d = committed_room("ros-roundtrip");
    ok(cmd(
        &d,
        "simulate --world bag --path-file plan_0.csv --bag out --json p.json",
    ));
    // Our bag as a world is the same map (the PGM's hash), and its /plan/file the path.
    ok(cmd(
        &d,
        "simulate --world out --path-file out --topic /plan/file --json q.json",
    ));
    let (j, p) = (d.join("p.json"), d.join("q.json"));
    let (a, b) = (json(&j), json(&p));
    assert_eq!(a["world_hash"], b["world_hash"]);
    assert_eq!(a["runs"][0]["trajectory"], b["runs"][0]["trajectory"]);
    // Same input, same bytes: the bag written again into another folder.
    ok(cmd(
        &d,
        "simulate --world bag --path-file plan_0.csv --bag again",
    ));
    assert_eq!(
        std::fs::read(d.join("out/out_0.mcap")).unwrap(),
        std::fs::read(d.join("again/again_0.mcap")).unwrap()
    );
}

fn err_of(d: &Path, args: &[&str]) -> String {
    let o = run(d, args);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(!e.contains("panicked"), "{e}");
    e
}

#[test]
fn malformed_bags_are_refused_naming_file_topic_and_message() {
    let d = committed_room("ros-bad");
    let plan = ["plan", "--start", "0,1.5", "--goal", "4.2,1.5", "--world"];
    // A topic that is not there, and one of another type.
    let e = err_of(&d, &[&plan[..], &["bag", "--map-topic", "/nope"]].concat());
    assert_eq!(
        e,
        "error: --world bag (--map-topic /nope): bag: no topic `/nope` in the bag; it has /map (nav_msgs/msg/OccupancyGrid), /plan (nav_msgs/msg/Path), /chatter (std_msgs/msg/String)\n"
    );
    let e = err_of(&d, &[&plan[..], &["bag", "--map-topic", "/plan"]].concat());
    assert!(
        e.contains("bag: topic `/plan` carries nav_msgs/msg/Path, not nav_msgs/msg/OccupancyGrid"),
        "{e}"
    );
    // A message beyond the last.
    let e = err_of(
        &d,
        &[
            "simulate",
            "--world",
            "bag",
            "--path-file",
            "bag",
            "--message",
            "5",
        ],
    );
    assert!(
        e.contains("bag: topic `/plan` has 2 message(s); message 5 asked for (0 is the first)"),
        "{e}"
    );
    // A record over the cap.
    let e = err_of(
        &d,
        &[&["--max-file-bytes", "4000"][..], &plan[..], &["bag"]].concat(),
    );
    assert!(e.contains("not a readable MCAP file"), "{e}");
    // A record longer than its chunk (what fuzz/bag_mcap found mcap's own chunk reader
    // overflowing on; the committed file is that fuzzer input).
    let overflow = fixtures().join("chunk_record_overflow.mcap");
    let e = err_of(&d, &[&plan[..], &[overflow.to_str().unwrap()]].concat());
    assert!(
        e.ends_with("not a readable MCAP file: a record of 13828 bytes is longer than the 8399 bytes left in its chunk\n"),
        "{e}"
    );
    // A chunk whose compression string claims 1.7 GB (the fuzzer input on which mcap's
    // record parser allocated it): refused by its length, nothing allocated.
    let claim = fixtures().join("string_length_claim.mcap");
    let e = err_of(&d, &[&plan[..], &[claim.to_str().unwrap()]].concat());
    assert!(
        e.ends_with("not a readable MCAP file: chunk compression: 1717986918 bytes stated, 10557 left in the record\n"),
        "{e}"
    );
    // Truncated inside a chunk.
    let full = std::fs::read(d.join("bag/bag.mcap")).unwrap();
    std::fs::write(d.join("bag/bag.mcap"), &full[..full.len() / 2]).unwrap();
    let e = err_of(&d, &[&plan[..], &["bag"]].concat());
    assert!(e.contains("bag/bag.mcap: not a readable MCAP file"), "{e}");
    // Not MCAP storage.
    std::fs::write(
        d.join("bag/metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  relative_file_paths: [bag_0.db3]\n",
    )
    .unwrap();
    let e = err_of(&d, &[&plan[..], &["bag"]].concat());
    assert!(
        e.contains("storage_identifier `sqlite3`: only MCAP bags are read"),
        "{e}"
    );
}

/// A bag of our writer holding `data` (already CDR) on `/map` and a path in `frame`.
fn odd_bag(d: &Path, name: &str, map: &[u8], frame: &str) {
    let mut w = BagWriter::new(name).unwrap();
    w.write_cdr("/map", smoothpath::ros::OCCUPANCY_GRID, true, 0, map)
        .unwrap();
    let path = smoothpath::ros::bag::path_msg(
        frame,
        &[
            smoothpath::geom::Point::new(0.0, 1.5),
            smoothpath::geom::Point::new(4.2, 1.5),
        ],
        None,
        0,
    );
    w.write("/plan", smoothpath::ros::PATH, false, 0, &path)
        .unwrap();
    let dir = d.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    for (f, bytes) in w.finish().unwrap().files {
        std::fs::write(dir.join(f), bytes).unwrap();
    }
}

#[test]
fn bad_messages_are_refused_naming_the_field() {
    let d = common::fresh_dir("ros-msg");
    // A header whose frame_id claims 4 GB: decoded against the record, never allocated.
    let mut map = vec![0, 1, 0, 0];
    map.extend_from_slice(&3i32.to_le_bytes());
    map.extend_from_slice(&0u32.to_le_bytes());
    map.extend_from_slice(&0xffff_fff0u32.to_le_bytes());
    map.extend_from_slice(b"map\0");
    odd_bag(&d, "long_string", &map, "map");
    let e = err_of(&d, &["map", "--world", "long_string"]);
    assert!(
        e.contains("long_string: topic `/map` message 0: the message ends before its fields do (truncated, or a length longer than the record)"),
        "{e}"
    );
    // A grid whose data does not fill it, one with an occupancy of 101, one tilted.
    let grid = |data: Vec<i8>, q: msg::Quaternion| msg::OccupancyGrid {
        header: msg::Header {
            stamp: msg::Time::default(),
            frame_id: "map".into(),
        },
        info: msg::MapMetaData {
            resolution: 0.05,
            width: 100,
            height: 40,
            origin: msg::Pose {
                position: msg::Point3::default(),
                orientation: q,
            },
            ..Default::default()
        },
        data,
    };
    let level = msg::Quaternion::from_yaw(0.0);
    let short = grid(vec![0; 10], level);
    let mut big = vec![0i8; 4000];
    big[1234] = 101;
    let out_of_range = grid(big, level);
    let tilted = grid(
        vec![0; 4000],
        msg::Quaternion {
            x: 0.2,
            y: 0.0,
            z: 0.0,
            w: 0.98,
        },
    );
    for (name, g, want) in [
        (
            "short",
            short,
            "info is 100 × 40 cells but data holds 10 values",
        ),
        (
            "range",
            out_of_range,
            "data[1234] = 101: an occupancy is −1 (unknown) or 0–100",
        ),
        (
            "tilted",
            tilted,
            "info.origin.orientation [0.2, 0.0, 0.0, 0.98]: not a unit rotation about z",
        ),
    ] {
        let mut w = BagWriter::new(name).unwrap();
        w.write("/map", smoothpath::ros::OCCUPANCY_GRID, true, 0, &g)
            .unwrap();
        let dir = d.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        for (f, bytes) in w.finish().unwrap().files {
            std::fs::write(dir.join(f), bytes).unwrap();
        }
        let e = err_of(&d, &["map", "--world", name]);
        assert!(
            e.contains(&format!("{name}: topic `/map` message 0: {want}")),
            "{e}"
        );
    }
}

#[test]
fn a_path_in_another_frame_is_refused() {
    let d = committed_room("ros-frame");
    // The committed room's map, through our writer, beside a path in `odom`.
    let world = smoothpath::ros::load_map(
        &d.join("bag"),
        "/map",
        &smoothpath::map::LoadOptions::default(),
    )
    .unwrap();
    let g = smoothpath::ros::occupancy_grid(&world, msg::Time::default());
    odd_bag(&d, "odom_path", &smoothpath::ros::cdr::encode(&g), "odom");
    let e = err_of(
        &d,
        &[
            "simulate",
            "--world",
            "odom_path",
            "--path-file",
            "odom_path",
        ],
    );
    assert!(
        e.contains("message 0: the path is in frame `odom` but the map is in `map`; smoothpath does not transform between frames"),
        "{e}"
    );
}

/// What `rosbags` reads from a bag (`tests/fixtures/ros/summary.py`).
fn summary(bag: &Path) -> Value {
    let script = fixtures().join("summary.py");
    serde_json::from_str(&python(&[script.to_str().unwrap(), bag.to_str().unwrap()])).unwrap()
}

#[test]
fn plan_and_experiment_write_bags_rosbags_reads_as_their_records() {
    if !python_bags() {
        return;
    }
    let d = committed_room("ros-plan-exp");
    // plan --bag: the map and the three paths, as the plan JSON states them.
    let j = d.join("plan.json");
    ok(run(
        &d,
        &[
            "plan",
            "--world",
            "room.yaml",
            "--start",
            "0,1.5",
            "--goal",
            "4.2,1.5",
            "--safety",
            "0.05",
            "--bag",
            "pb",
            "--json",
            j.to_str().unwrap(),
        ],
    ));
    let (plan, s) = (json(&j), summary(&d.join("pb")));
    assert_eq!(s["counts"]["/map"], 1);
    for k in ["raw", "pruned", "smoothed"] {
        let got = &s["paths"][format!("/plan/{k}")][0];
        let want = plan[k]["points"].as_array().unwrap();
        assert_eq!(got.as_array().unwrap().len(), want.len(), "{k}");
        for (g, w) in got.as_array().unwrap().iter().zip(want) {
            for i in 0..2 {
                assert!((g[i].as_f64().unwrap() - w[i].as_f64().unwrap()).abs() < 1e-12);
            }
        }
    }
    // experiment --bag: the shown trial (the first whose smoothing needed repair, else the
    // first planned), one /tf per physics step of each of its runs, a marker per contact.
    let out = d.join("ex");
    ok(run(
        &d,
        &[
            "experiment",
            "--world",
            "room.yaml",
            "--trials",
            "4",
            "--out",
            out.to_str().unwrap(),
            "--bag",
            "eb",
        ],
    ));
    let trials: Vec<Value> = std::fs::read_to_string(out.join("trials.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let repaired = trials.iter().find(|t| {
        t["smoothed"]["repair_rounds"]
            .as_u64()
            .is_some_and(|r| r > 0)
    });
    let shown = repaired
        .or_else(|| trials.iter().find(|t| t["solved"] == Value::Bool(true)))
        .unwrap();
    let s = summary(&d.join("eb"));
    for r in shown["runs"].as_array().unwrap() {
        let name = r["path"].as_str().unwrap();
        assert_eq!(
            s["tf"][format!("{name}/base_link")].as_u64().unwrap(),
            r["steps"].as_u64().unwrap() + 1,
            "{name}"
        );
        let markers = s["markers"][format!("/{name}/contacts")]
            .as_u64()
            .unwrap_or(0);
        assert_eq!(markers, r["contacts"].as_u64().unwrap(), "{name}");
    }
    let raw = &s["paths"]["/plan/raw"][0];
    let want = shown["raw"]["points"].as_array().unwrap();
    assert_eq!(raw.as_array().unwrap().len(), want.len());
}
