//! CSV path files as people export them: columns chosen by header name (`--columns`),
//! quoted fields, extra columns, and a heading column driven as planned headings.

mod common;

use common::{fresh_dir, smoothpath};
use serde_json::Value;

#[test]
fn columns_by_name_drive_the_file_with_its_headings() {
    let dir = fresh_dir("columns");
    let csv = dir.join("bag.csv");
    // A ROS-bag-like export: a stamp, the pose under other names, a quoted note with a
    // comma. The robot turns in place to face +y at (2.2, 3) and drives on sideways-free.
    std::fs::write(
        &csv,
        "stamp,px,py,yaw,note\n0,1,3,0,\"start, here\"\n1,2.2,3,1.5707963,turn\n2,2.2,3.6,1.5707963,end\n",
    )
    .unwrap();
    let json = dir.join("run.json");
    let out = smoothpath(&[
        "simulate",
        "--path-file",
        csv.to_str().unwrap(),
        "--columns",
        "px,py,yaw",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let run = &v["runs"][0];
    assert_eq!(run["reached_goal"], true);
    assert_eq!(run["contacts"], 0);
    let last = run["trajectory"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    let (x, y, th) = (
        last[1].as_f64().unwrap(),
        last[2].as_f64().unwrap(),
        last[3].as_f64().unwrap(),
    );
    // Ends at the file's last point (goal tolerance 0.05 m), facing the file's heading.
    assert!((x - 2.2).hypot(y - 3.6) < 0.06, "{x}, {y}");
    assert!((th - std::f64::consts::FRAC_PI_2).abs() < 0.01, "{th}");

    // Without --columns the header has no x and y: an error naming the line and the flag.
    let out = smoothpath(&["simulate", "--path-file", csv.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 1") && err.contains("--columns"), "{err}");
    // One name is not a path.
    let out = smoothpath(&[
        "simulate",
        "--path-file",
        csv.to_str().unwrap(),
        "--columns",
        "px",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--columns px"));
}
