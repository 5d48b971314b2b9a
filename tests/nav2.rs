//! Nav2 parameter files (issue 26): `--robot FILE.yaml` reads the footprint and the
//! Regulated Pure Pursuit settings where Nav2 keeps them. The oracle is the files
//! themselves: navigation2's own `nav2_bringup/params/nav2_params.yaml` and the RPP
//! README's documented defaults (`tests/fixtures/nav2/SOURCE.md`), whose published
//! values each mapped parameter must come out as; and the layouts Nav2 accepts
//! (namespaces, `/**`, a rotation shim) written out here.

mod common;

use std::path::{Path, PathBuf};

use smoothpath::footprint::Footprint;
use smoothpath::geom::Point;
use smoothpath::nav2::{Nav2Error, Nav2Params, RPP_PLUGIN};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/nav2")
        .join(name)
}

fn parse(text: &str) -> Result<Nav2Params, Nav2Error> {
    Nav2Params::parse(text, Path::new("test.yaml"))
}

#[test]
fn nav2_bringup_params_give_its_round_base_and_the_smoothers_limits() {
    let p = Nav2Params::read(&fixture("nav2_params.yaml")).unwrap();
    // local_costmap.local_costmap.ros__parameters.robot_radius: 0.22 (footprint unset).
    assert_eq!(p.footprint, Some(Footprint::circle(0.22)));
    assert_eq!(
        p.sources["footprint"],
        "local_costmap.local_costmap.ros__parameters.robot_radius"
    );
    // velocity_smoother: max_velocity [0.5, 0.0, 2.0], max_accel [3.0, 0.0, 3.5].
    assert_eq!(p.max_speed, Some(0.5));
    assert_eq!(p.max_turn_rate, Some(2.0));
    assert_eq!(p.max_accel, Some(3.0));
    // The smoother's angular limit, max_accel[2] (MPPI's own limits are not read).
    assert_eq!(p.max_angular_accel, Some(3.5));
    assert_eq!(
        p.sources["max_angular_accel"],
        "velocity_smoother.ros__parameters.max_accel[2]"
    );
    // general_goal_checker.xy_goal_tolerance: 0.25.
    assert_eq!(p.goal_tolerance, Some(0.25));
    assert_eq!(
        p.sources["goal_tolerance"],
        "controller_server.ros__parameters.general_goal_checker.xy_goal_tolerance"
    );
    // The bringup drives with MPPI: named, and none of RPP's settings invented.
    assert_eq!(
        p.controller_plugin,
        Some((
            "FollowPath".to_string(),
            "nav2_mppi_controller::MPPIController".to_string()
        ))
    );
    assert_eq!(p.lookahead, None);
    assert_eq!(p.use_velocity_scaled_lookahead_dist, None);
    assert!(
        p.notes
            .iter()
            .any(|n| n.contains("not Regulated Pure Pursuit")),
        "{:?}",
        p.notes
    );
    assert!(
        p.notes.iter().any(|n| n.contains("max_velocity[1] is 0")),
        "{:?}",
        p.notes
    );
}

#[test]
fn the_rpp_readme_defaults_come_out_as_documented() {
    let p = Nav2Params::read(&fixture("rpp_readme_params.yaml")).unwrap();
    assert_eq!(
        p.controller_plugin,
        Some(("FollowPath".to_string(), RPP_PLUGIN.to_string()))
    );
    // The README's values, one per mapped key.
    assert_eq!(p.max_speed, Some(0.5)); // max_linear_vel
    assert_eq!(p.lookahead, Some(0.6)); // lookahead_dist
    assert_eq!(p.min_lookahead_dist, Some(0.3));
    assert_eq!(p.max_lookahead_dist, Some(0.9));
    assert_eq!(p.velocity_lookahead_time, Some(1.5)); // lookahead_time
    assert_eq!(p.use_velocity_scaled_lookahead_dist, Some(false));
    assert_eq!(p.min_approach_linear_velocity, Some(0.05));
    assert_eq!(p.approach_velocity_scaling_dist, Some(1.0));
    assert_eq!(p.regulated_linear_scaling_min_radius, Some(0.9));
    assert_eq!(p.regulated_linear_scaling_min_speed, Some(0.25));
    assert_eq!(p.max_angular_accel, Some(3.2));
    assert_eq!(
        p.sources["max_angular_accel"],
        "controller_server.ros__parameters.FollowPath.max_angular_accel"
    );
    // goal_checker_plugins: "goal_checker" (one name as a string), xy 0.25.
    assert_eq!(p.goal_tolerance, Some(0.25));
    // No costmap and no smoother in this file: nothing said of them.
    assert_eq!(p.footprint, None);
    assert_eq!(p.max_accel, None);
    assert_eq!(
        p.sources["lookahead"],
        "controller_server.ros__parameters.FollowPath.lookahead_dist"
    );
    assert!(p.notes.is_empty(), "{:?}", p.notes);
}

/// A Nav2 file in the layouts Nav2 accepts: the polygon of the local costmap wins over
/// the global one's radius; `[]` means unset.
const LAYOUT: &str = r#"
tb3:
  controller_server:
    ros__parameters:
      controller_plugins: ["Shim"]
      Shim:
        plugin: "nav2_rotation_shim_controller::RotationShimController"
        primary_controller: "nav2_regulated_pure_pursuit_controller::RegulatedPurePursuitController"
        desired_linear_vel: 0.8
        lookahead_dist: 0.45
        use_velocity_scaled_lookahead_dist: true
  local_costmap:
    local_costmap:
      ros__parameters:
        footprint: "[[0.3, 0.2], [0.3, -0.2], [-0.25, -0.2], [-0.25, 0.2]]"
        robot_radius: 0.5
global_costmap:
  global_costmap:
    ros__parameters:
      footprint: "[]"
      robot_radius: 0.3
velocity_smoother:
  ros__parameters:
    max_velocity: [0.6, 0.6, 1.5]
    max_accel: [1.5, 1.5, 3.2]
"#;

#[test]
fn namespaces_a_rotation_shim_and_the_stricter_speed() {
    let p = parse(LAYOUT).unwrap();
    let poly = Footprint::polygon(&[
        Point::new(0.3, 0.2),
        Point::new(0.3, -0.2),
        Point::new(-0.25, -0.2),
        Point::new(-0.25, 0.2),
    ])
    .unwrap();
    assert_eq!(p.footprint, Some(poly));
    assert_eq!(
        p.sources["footprint"],
        "tb3.local_costmap.local_costmap.ros__parameters.footprint"
    );
    assert_eq!(p.lookahead, Some(0.45));
    assert_eq!(p.use_velocity_scaled_lookahead_dist, Some(true));
    // desired_linear_vel (RPP's old name) 0.8, capped by the smoother's 0.6.
    assert_eq!(p.max_speed, Some(0.6));
    assert_eq!(
        p.sources["max_speed"],
        "tb3.controller_server.ros__parameters.Shim.desired_linear_vel and \
         velocity_smoother.ros__parameters.max_velocity[0]"
    );
    assert_eq!(p.max_turn_rate, Some(1.5));
    // The shim's RPP leaves max_angular_accel out (Nav2's 3.2); the smoother says 3.2.
    assert_eq!(p.max_angular_accel, Some(3.2));
    assert!(
        p.sources["max_angular_accel"].contains("(absent: Nav2's default)"),
        "{}",
        p.sources["max_angular_accel"]
    );
    // A holonomic smoother: no note about a base that cannot move sideways.
    assert!(p.notes.is_empty(), "{:?}", p.notes);

    // An unset local footprint ([]) and no local radius: the global costmap's radius.
    let global_only = LAYOUT.replace(
        "footprint: \"[[0.3, 0.2], [0.3, -0.2], [-0.25, -0.2], [-0.25, 0.2]]\"\n        robot_radius: 0.5",
        "footprint: \"[]\"",
    );
    let p = parse(&global_only).unwrap();
    assert_eq!(p.footprint, Some(Footprint::circle(0.3)));
    assert_eq!(
        p.sources["footprint"],
        "global_costmap.global_costmap.ros__parameters.robot_radius"
    );
}

#[test]
fn the_wildcard_node_answers_for_every_node() {
    let p = parse("/**:\n  ros__parameters:\n    robot_radius: 0.17\n").unwrap();
    assert_eq!(p.footprint, Some(Footprint::circle(0.17)));
    assert_eq!(p.sources["footprint"], "/**.ros__parameters.robot_radius");
}

/// Refusals: the message names the file, the dotted key and the value.
#[test]
fn bad_values_are_refused_naming_the_key() {
    let rpp = |line: &str| {
        format!(
            "controller_server:\n  ros__parameters:\n    FollowPath:\n      plugin: \"{RPP_PLUGIN}\"\n      {line}\n"
        )
    };
    let cases = [
        (
            rpp("lookahead_dist: \"far\""),
            "test.yaml: controller_server.ros__parameters.FollowPath.lookahead_dist must be a number, got \"far\"",
        ),
        (
            rpp("lookahead_dist: -0.5"),
            "test.yaml: controller_server.ros__parameters.FollowPath.lookahead_dist must be a positive finite number, got -0.5",
        ),
        (
            rpp("use_velocity_scaled_lookahead_dist: 3"),
            "test.yaml: controller_server.ros__parameters.FollowPath.use_velocity_scaled_lookahead_dist must be true or false, got 3",
        ),
        (
            rpp("max_lookahead_dist: 0.05"),
            "test.yaml: controller_server.ros__parameters.FollowPath.max_lookahead_dist must be at least min_lookahead_dist, got 0.05",
        ),
        (
            "local_costmap:\n  local_costmap:\n    ros__parameters:\n      robot_radius: 0.0\n".into(),
            "test.yaml: local_costmap.local_costmap.ros__parameters.robot_radius",
        ),
        (
            "local_costmap:\n  local_costmap:\n    ros__parameters:\n      footprint: \"[[0.3, 0.2], [0.3, -0.2]]\"\n".into(),
            "test.yaml: local_costmap.local_costmap.ros__parameters.footprint",
        ),
        (
            "local_costmap:\n  local_costmap:\n    ros__parameters:\n      footprint: \"[[0.3, 0.2], [0.3, x]]\"\n".into(),
            "vertex 1: `x` is not a number",
        ),
        (
            "velocity_smoother:\n  ros__parameters:\n    max_accel: 2.0\n".into(),
            "test.yaml: velocity_smoother.ros__parameters.max_accel must be a list of numbers",
        ),
        ("- just\n- a list\n".into(), "test.yaml: not a Nav2 parameter file"),
        ("a: [unclosed\n".into(), "test.yaml: not a Nav2 parameter file"),
    ];
    for (text, want) in cases {
        let e = parse(&text).expect_err(&text).to_string();
        assert!(e.contains(want), "{text}\n→ {e}\nwanted {want}");
    }
}

#[test]
fn simulate_drives_the_bringup_robot_and_flags_override_the_file() {
    let dir = common::fresh_dir("nav2-cli");
    let json = dir.join("run.json");
    let file = fixture("nav2_params.yaml");
    let out = common::smoothpath(&[
        "simulate",
        "--robot",
        file.to_str().unwrap(),
        "--max-accel",
        "0.8",
        "--start",
        "1,3",
        "--goal",
        "8,8",
        "--safety",
        "0.05",
        "--require-clearance",
        "0.05",
        "--max-contacts",
        "0",
        "--json",
        json.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("not Regulated Pure Pursuit"), "{err}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let robot = &doc["robot"];
    assert_eq!(robot["robot_radius"], 0.22, "{robot}");
    assert_eq!(robot["max_speed"], 0.5);
    assert_eq!(robot["max_turn_rate"], 2.0);
    // The flag beats the file's 3.0.
    assert_eq!(robot["max_accel"], 0.8);
    assert_eq!(robot["max_angular_accel"], 3.5);
    assert_eq!(doc["controller"]["goal_tolerance"], 0.25);
    for run in doc["runs"].as_array().unwrap() {
        assert_eq!(run["contacts"], 0, "{run}");
        assert!(run["min_clearance"].as_f64().unwrap() >= 0.05, "{run}");
    }

    let bad = dir.join("bad.yaml");
    std::fs::write(
        &bad,
        "local_costmap:\n  local_costmap:\n    ros__parameters:\n      robot_radius: -1\n",
    )
    .unwrap();
    // `plan --robot FILE` refused: exit 1, the message.
    let refused = |file: &std::path::Path| {
        let out = common::smoothpath(&[
            "plan",
            "--robot",
            file.to_str().unwrap(),
            "--start",
            "1,3",
            "--goal",
            "8,8",
        ]);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(out.status.code(), Some(1), "{err}");
        err
    };
    let err = refused(&bad);
    assert!(
        err.contains("--robot")
            && err.contains("bad.yaml: local_costmap.local_costmap.ros__parameters.robot_radius"),
        "{err}"
    );
    let err = refused(&dir.join("none.yaml"));
    assert!(err.contains("none.yaml"), "{err}");
}
