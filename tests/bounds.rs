//! Issue 24's second round of hostile input: every number bounded where it enters, NaN
//! never free, every read bounded (no FIFO, device or oversized file is read), and
//! `--resume` verifying what it keeps. Each case ends with a typed error or a clear
//! message and exit 1 (2 for usage), never a panic, hang or success on garbage.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use smoothpath::collision::{obstacle_rects, FootprintCheck, FootprintChecker, ObstacleIndex};
use smoothpath::footprint::Footprint;
use smoothpath::geom::{densify, Point};
use smoothpath::map::{LoadOptions, Rect};
use smoothpath::robot::Robot;
use smoothpath::safety::SafetyParams;
use smoothpath::sim::{SimError, Simulation};
use smoothpath::track::{Controller, Harness, Route};
use smoothpath::world::World;

use common::{fresh_dir, parry_signed_distance};

fn smoothpath(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_smoothpath"))
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit code `code` and a message holding every one of `parts`.
fn refused(o: &Output, code: i32, parts: &[&str]) {
    let e = err(o);
    assert_eq!(o.status.code(), Some(code), "{e}");
    for p in parts {
        assert!(e.contains(p), "`{p}` not in: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const NAN: f64 = f64::NAN;

#[test]
fn nan_is_never_free_for_any_geometric_predicate() {
    let world = World::paper_office();
    let check = SafetyParams::default().check();
    let c = FootprintChecker::new(&world.obstacles, Robot::default(), check);
    let free = Point::new(1.0, 3.0);
    assert!(c.pose_ok(&free, 0.0), "the oracle point must be free");
    assert!(!c.segment_ok(&free, &Point::new(NAN, 3.0)));
    assert!(!c.segment_ok(&Point::new(f64::INFINITY, 3.0), &free));
    assert!(!c.pose_ok(&free, NAN));
    assert!(!c.pose_ok(&Point::new(NAN, NAN), 0.0));
    assert_eq!(c.clearance(&Point::new(NAN, 3.0), 0.0), f64::NEG_INFINITY);
    assert_eq!(
        c.pose_bound(&[1.0, 3.0, NAN], 0.0),
        (f64::NEG_INFINITY, true)
    );
    assert!(c.min_clearance(&[free, Point::new(NAN, 3.0)]) < 0.0);
    let g = &world.obstacles;
    assert!(g.segment_free(&free, &Point::new(1.5, 3.0)));
    assert!(!g.segment_free(&free, &Point::new(NAN, 3.0)));
    assert!(g.point_blocked(&Point::new(NAN, 1.0)));
    assert!(g
        .first_blocked_on_segment(&free, &Point::new(1.0, NAN))
        .is_some());
}

#[test]
fn step_like_parameters_are_checked_with_typed_errors() {
    // densify: nothing to densify is nothing; a zero, NaN or too fine spacing is refused.
    assert_eq!(densify(&[], 1.0).unwrap(), Vec::<Point>::new());
    let pts = [Point::new(0.0, 0.0), Point::new(10.0, 0.0)];
    for bad in [0.0, -1.0, NAN, f64::INFINITY, 1e-9] {
        let e = densify(&pts, bad).unwrap_err();
        assert_eq!(e.name, "densify_spacing", "{bad}");
    }
    assert!(densify(&[Point::new(NAN, 0.0)], 1.0).is_err());
    assert_eq!(densify(&pts, 2.5).unwrap().len(), 5);
    // The obstacle index: a bucket that is not a size is refused; a tiny one is widened
    // to a bounded bucket count, with the same exact answers (parry2d as the oracle).
    let rects = vec![Rect {
        min: Point::new(2.0, 2.0),
        max: Point::new(3.0, 2.5),
    }];
    for bad in [0.0, -0.5, NAN] {
        assert_eq!(
            ObstacleIndex::new(rects.clone(), bad).unwrap_err().name,
            "bucket"
        );
    }
    let fine = ObstacleIndex::new(rects.clone(), 1e-6).unwrap();
    let robot = Robot::default();
    for (x, y, th) in [(0.5, 0.5, 0.3), (2.5, 3.4, 1.2), (4.0, 2.2, -0.7)] {
        let got = fine.clearance(&robot.footprint.place(x, y, th));
        let want = parry_signed_distance(&robot, x, y, th, &rects[0]);
        assert!(
            (got - want).abs() < 1e-5,
            "({x}, {y}, {th}): {got} vs parry2d {want}"
        );
    }
    // Control periods and check resolutions that would never end.
    for dt in [1e-9, 0.0, 0.5, NAN] {
        let h = Harness {
            dt,
            ..Harness::default()
        };
        assert_eq!(h.validate().unwrap_err().name, "dt", "{dt}");
    }
    let sp = |f: fn(&mut SafetyParams)| {
        let mut p = SafetyParams::default();
        f(&mut p);
        p.validate().unwrap_err().name
    };
    assert_eq!(sp(|p| p.check_step = 1e-9), "check_step");
    assert_eq!(sp(|p| p.heading_step = 1e-12), "heading_step");
    assert_eq!(sp(|p| p.heading_step = 7.0), "heading_step");
    assert_eq!(sp(|p| p.clearance = 1e308), "safety");
    assert_eq!(sp(|p| p.replans = 10), "replans");
    // A checker built with such a step anyway (no validate) still ends: the step is raised.
    let world = World::paper_office();
    let c = FootprintChecker::new(
        &world.obstacles,
        Robot::default(),
        FootprintCheck {
            check_step: 1e-9,
            heading_step: 1e-12,
            ..SafetyParams::default().check()
        },
    );
    assert!(c.segment_ok(&Point::new(1.0, 3.0), &Point::new(1.05, 3.0)));
    // Robot sizes: at most 10 km.
    for (l, w) in [(1e308, 0.3), (0.5, 1e5), (1.8e19, 0.3)] {
        let r = Robot::with_footprint(Footprint::rectangle(l, w));
        let e = r.validate().unwrap_err();
        assert!(e.reason.contains("10 km"), "{e}");
    }
}

#[test]
fn headings_beyond_an_angle_are_refused_where_they_enter() {
    let world = World::paper_office();
    let sim = Simulation::new(&world, Robot::default(), Controller::default());
    let pts = [Point::new(1.0, 3.0), Point::new(2.0, 3.0)];
    for bad in [1e39, 1e300, NAN, f64::NEG_INFINITY] {
        let h = [0.0, bad];
        let e = sim
            .follow_route(&Route::with_headings(&pts, &h))
            .unwrap_err();
        assert!(
            matches!(e, SimError::BadHeading { index: 1, .. }),
            "{bad}: {e}"
        );
    }
    let dir = fresh_dir("headings");
    let csv = dir.join("p.csv");
    std::fs::write(&csv, "x,y,theta\n1,3,0\n2,3,1e39\n").unwrap();
    let o = smoothpath(&["simulate", "--path-file", s(&csv), "--columns", "x,y,theta"]);
    refused(&o, 1, &["line 3: heading 1e39 is not a heading in radians"]);
    let json = dir.join("p.json");
    std::fs::write(
        &json,
        r#"{"smoothed": {"points": [[1, 3], [2, 3]], "headings": [0, 1e300]}}"#,
    )
    .unwrap();
    let o = smoothpath(&["simulate", "--path-file", s(&json), "--paths", "smoothed"]);
    refused(
        &o,
        1,
        &["smoothed.headings[1]: heading 1e300 is not a heading"],
    );
    // A point of three numbers says so (it said "trailing characters").
    std::fs::write(&json, r#"{"smoothed": {"points": [[1, 3], [2, 3, 4]]}}"#).unwrap();
    let o = smoothpath(&["simulate", "--path-file", s(&json), "--paths", "smoothed"]);
    refused(
        &o,
        1,
        &["smoothed.points[1]: has 3 numbers; a point is [x, y] in metres"],
    );
}

#[test]
fn numbers_on_the_command_line_are_bounded_where_they_enter() {
    let q = ["--start", "1,3", "--goal", "8,8"];
    let with = |extra: &[&str]| {
        let mut v = vec!["plan"];
        v.extend(q);
        v.extend(extra);
        smoothpath(&v)
    };
    refused(
        &with(&["--safety", "0.05", "--robot-length", "1e308"]),
        1,
        &[
            "--robot-length must be a positive size of at most 10 km",
            "1e308",
        ],
    );
    refused(
        &with(&["--safety", "0.05", "--robot-length", "1.8e19"]),
        1,
        &["--robot-length"],
    );
    refused(
        &with(&["--safety", "0.05", "--dt", "1e-6"]),
        1,
        &["--dt must be 1e-4 to 0.1 s"],
    );
    let o = smoothpath(&[
        "simulate", "--start", "1,3", "--goal", "8,8", "--dt", "1e-9",
    ]);
    refused(&o, 1, &["--dt must be 1e-4 to 0.1 s"]);
    // --max-cells below a built-in world's size: an error naming both, for every one.
    for w in ["paper_office", "clutter", "maze", "large_office"] {
        let o = smoothpath(&[
            "plan",
            "--world",
            w,
            "--max-cells",
            "1000",
            "--start",
            "1,3",
            "--goal",
            "8,8",
        ]);
        refused(&o, 1, &["more than the limit of 1000 (--max-cells)", w]);
    }
    let dir = fresh_dir("progress");
    let o = smoothpath(&[
        "experiment",
        "--progress-every",
        "1e20",
        "--out",
        s(&dir.join("o")),
    ]);
    refused(&o, 2, &["--progress-every", "expected 0 to 86400 seconds"]);
    // The library has no global cap any more: a value passed with the load options.
    let opts = LoadOptions {
        max_cells: 10,
        ..LoadOptions::default()
    };
    assert!(World::resolve_with("paper_office", &opts).is_err());
    assert!(World::resolve_with("paper_office", &LoadOptions::default()).is_ok());
}

/// A FIFO at `path` (no writer ever comes: opening it for reading would block).
fn fifo(path: &Path) {
    let st = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(st.success());
}

#[test]
fn fifos_devices_and_oversized_files_are_refused_before_reading() {
    let dir = fresh_dir("reads");
    let f = dir.join("pipe");
    fifo(&f);
    let yaml_to_zero = dir.join("zero.yaml");
    std::fs::write(
        &yaml_to_zero,
        "image: /dev/zero\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    let yaml_to_fifo = dir.join("fifo.yaml");
    std::fs::write(
        &yaml_to_fifo,
        format!("image: {}\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n", f.display()),
    )
    .unwrap();
    let q = ["--start", "1,1", "--goal", "2,2"];
    for (world, what) in [
        ("/dev/zero", "a device"),
        (s(&f), "a FIFO"),
        (s(&yaml_to_zero), "a device"),
        (s(&yaml_to_fifo), "a FIFO"),
        (s(&dir), "a folder"),
    ] {
        let mut a = vec!["plan", "--world", world];
        a.extend(q);
        refused(
            &smoothpath(&a),
            1,
            &[&format!("not a regular file but {what}")],
        );
    }
    let out = dir.join("out");
    for (args, what) in [
        (vec!["simulate", "--path-file", "/dev/zero"], "a device"),
        (vec!["simulate", "--path-file", s(&f)], "a FIFO"),
        (
            vec!["experiment", "--pairs", "/dev/zero", "--out", s(&out)],
            "a device",
        ),
        (
            vec!["experiment", "--pairs", s(&f), "--out", s(&out)],
            "a FIFO",
        ),
        (vec!["merge", "--out", s(&out), "/dev/zero"], "a device"),
        (vec!["merge", "--out", s(&out), s(&f)], "a FIFO"),
    ] {
        refused(
            &smoothpath(&args),
            1,
            &[&format!("not a regular file but {what}")],
        );
    }
    // Over the cap: refused naming the flag that raises it; raised, the same file reads.
    let csv = dir.join("p.csv");
    std::fs::write(&csv, "x,y\n1,3\n2,3\n3,3\n").unwrap();
    let o = smoothpath(&["--max-file-bytes", "10", "simulate", "--path-file", s(&csv)]);
    refused(
        &o,
        1,
        &["more than the cap of 10 bytes (raise it with --max-file-bytes)"],
    );
    let o = smoothpath(&[
        "--max-file-bytes",
        "1000",
        "simulate",
        "--path-file",
        s(&csv),
    ]);
    assert!(o.status.success(), "{}", err(&o));
    // A 1 GB sparse file as a shard: refused at its first 64 MiB line, not read whole.
    let sparse = dir.join("sparse.jsonl");
    std::fs::File::create(&sparse)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    let o = smoothpath(&["merge", "--out", s(&out), s(&sparse)]);
    refused(&o, 1, &["line 1 is longer than 67108864 bytes"]);
}

#[test]
fn a_path_of_more_than_a_million_points_is_refused_before_it_is_followed() {
    let dir = fresh_dir("points");
    let csv = dir.join("many.csv");
    let mut text = String::from("x,y\n");
    for k in 0..=smoothpath::pathfile::MAX_POINTS {
        text.push_str(&format!("{},3\n", 1.0 + (k % 1000) as f64 * 1e-3));
    }
    std::fs::write(&csv, text).unwrap();
    let o = smoothpath(&["simulate", "--path-file", s(&csv)]);
    refused(&o, 1, &["more than the limit of 1000000 points a path"]);
}

/// A finished 6-trial result set in a fresh folder, and its records.
fn finished(name: &str) -> (PathBuf, PathBuf, String) {
    let dir = fresh_dir(name);
    let out = dir.join("set");
    let o = smoothpath(&["experiment", "--trials", "6", "--no-sim", "--out", s(&out)]);
    assert!(o.status.success(), "{}", err(&o));
    let records = out.join("trials.jsonl");
    let text = std::fs::read_to_string(&records).unwrap();
    (out, records, text)
}

fn resume(out: &Path) -> Output {
    smoothpath(&[
        "experiment",
        "--trials",
        "6",
        "--no-sim",
        "--resume",
        "--out",
        s(out),
    ])
}

#[test]
fn resume_verifies_every_record_it_keeps() {
    // An edited per-trial seed.
    let (out, records, text) = finished("resume-seed");
    let mut lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let seed = lines[2]["seed"].as_u64().unwrap();
    lines[2]["seed"] = (seed ^ 1).into();
    let edited: String = lines.iter().map(|v| format!("{v}\n")).collect();
    std::fs::write(&records, edited).unwrap();
    refused(
        &resume(&out),
        1,
        &[
            "line 3",
            "trial 2 has seed",
            "the record was edited or is corrupt",
        ],
    );
    // A finished file overwritten with NUL bytes: refused, never dropped as a torn line.
    let (out, records, text) = finished("resume-nul");
    std::fs::write(&records, vec![0u8; text.len()]).unwrap();
    refused(&resume(&out), 1, &["are not trial records", "--resume"]);
    // NUL bytes after complete records of a journal are not a torn line either.
    let (out, records, text) = finished("resume-journal-nul");
    let journal = out.join("trials.partial.jsonl");
    let first_two: String = text.lines().take(2).map(|l| format!("{l}\n")).collect();
    let mut bytes = first_two.into_bytes();
    bytes.extend(vec![0u8; 300]);
    std::fs::write(&journal, bytes).unwrap();
    refused(&resume(&out), 1, &["300 bytes at offset", "NUL bytes"]);
    // A true torn tail (the start of a record) is still forgiven.
    let cut = &text[..text.lines().next().unwrap().len() + 40];
    std::fs::write(&journal, cut).unwrap();
    let o = resume(&out);
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        err(&o).contains("resuming: 1 of 6 trials already in"),
        "{}",
        err(&o)
    );
    assert!(
        err(&o).contains("a torn last line of 39 bytes dropped"),
        "{}",
        err(&o)
    );
    let _ = records;
    // Records out of order say so (they said "another experiment").
    let (out, records, text) = finished("resume-order");
    let mut l: Vec<&str> = text.lines().collect();
    l.swap(1, 2);
    std::fs::write(
        &records,
        l.iter().map(|x| format!("{x}\n")).collect::<String>(),
    )
    .unwrap();
    refused(
        &resume(&out),
        1,
        &["trial 2 where trial 1 was expected", "out of order"],
    );
}

#[test]
fn obstacle_rects_of_an_empty_world_index_without_panicking() {
    let world = World::paper_office();
    let mut rects = obstacle_rects(&world.obstacles);
    rects.truncate(0);
    let idx = ObstacleIndex::new(rects, 0.5).unwrap();
    assert!(idx.rects().is_empty());
}
