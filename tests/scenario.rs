//! `smoothpath scenario` on the shared MovingAI maps: the record contract, the frame and
//! scale of the problems (read here from the `.scen` text itself), and bad input.

mod common;

use serde_json::Value;

use common::smoothpath;

fn tmp(name: &str) -> std::path::PathBuf {
    common::fresh_dir(&format!("scen-{name}"))
}

fn records(dir: &std::path::Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("scenario.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The problems of `scen` as the benchmark writes them: (bucket, columns, rows, start,
/// goal, optimal), parsed here independently of the library.
fn scen_lines(scen: &std::path::Path) -> Vec<(u64, f64, f64, [f64; 4], f64)> {
    std::fs::read_to_string(scen)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("version") && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let n = |k: usize| f[k].trim().parse::<f64>().unwrap();
            (n(0) as u64, n(2), n(3), [n(4), n(5), n(6), n(7)], n(8))
        })
        .collect()
}

/// Every shared map: the first problem of buckets 0–3 is solved by the default (point
/// agent) pipeline; start and goal are the cell centres of the `.scen` columns and rows
/// counted from the top-left at 0.05 m/cell; `optimal` is the octile length × 0.05; the
/// any-angle length is at most the octile optimum and at least the straight line, and so
/// is every smoothed path's length at least the straight line.
#[test]
fn six_maps_run_with_the_scenario_contract() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    for name in [
        "arena",
        "lak303d",
        "Berlin_0_256",
        "8room_000",
        "brc202d",
        "maze512-1-0",
    ] {
        let scen = dir.join(format!("movingai/{name}.map.scen"));
        let out = tmp(name);
        let o = smoothpath(&[
            "scenario",
            "--scen",
            scen.to_str().unwrap(),
            "--buckets",
            "0..3",
            "--per-bucket",
            "1",
            "--no-sim",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let lines = scen_lines(&scen);
        let rs = records(&out);
        assert!(rs.len() >= 3, "{name}: {} records", rs.len());
        for r in &rs {
            let k = r["problem"].as_u64().unwrap() as usize;
            let (bucket, _w, h, se, opt) = lines[k];
            assert_eq!(r["bucket"].as_u64().unwrap(), bucket);
            let at = |c: f64, row: f64| [(c + 0.5) * 0.05, (h - row - 0.5) * 0.05];
            let (s, g) = (at(se[0], se[1]), at(se[2], se[3]));
            for (key, want) in [("start", s), ("goal", g)] {
                let got = [r[key][0].as_f64().unwrap(), r[key][1].as_f64().unwrap()];
                assert!(
                    (got[0] - want[0]).abs() < 1e-9 && (got[1] - want[1]).abs() < 1e-9,
                    "{name} {key}"
                );
            }
            let optimal = r["optimal"].as_f64().unwrap();
            assert!(
                (optimal - opt * 0.05).abs() < 1e-9,
                "{name}: optimal {optimal}"
            );
            let line = ((g[0] - s[0]).powi(2) + (g[1] - s[1]).powi(2)).sqrt();
            let any = r["any_angle"].as_f64().unwrap();
            assert!(
                any <= optimal + 1e-6 && any >= line - 1e-9,
                "{name}: any-angle {any}"
            );
            assert_eq!(r["solved"], true, "{name}: {}", r["error"]);
            assert_eq!(r["termination"], "solved");
            assert!(r["smoothed"]["length"].as_f64().unwrap() >= line - 1e-9);
            assert!(r["raw"]["points"].is_array() && r["timing_us"]["total"].is_number());
        }
        let md = std::fs::read_to_string(out.join("scenario.md")).unwrap();
        for b in 0..=3 {
            if rs.iter().any(|r| r["bucket"] == b) {
                assert!(
                    md.contains(&format!("\n| {b} | ")),
                    "{name}: bucket {b} row missing"
                );
            }
        }
    }
}

/// `--resolution` scales the problems; it is refused for a YAML map; a map of another
/// size and a bad bucket range are errors naming the flag.
#[test]
fn resolution_and_bad_input() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let scen = dir.join("movingai/arena.map.scen");
    let out = tmp("res");
    let o = smoothpath(&[
        "scenario",
        "--scen",
        scen.to_str().unwrap(),
        "--buckets",
        "2..2",
        "--per-bucket",
        "1",
        "--no-sim",
        "--resolution",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = &records(&out)[0];
    let k = r["problem"].as_u64().unwrap() as usize;
    let opt = scen_lines(&scen)[k].4;
    assert!((r["optimal"].as_f64().unwrap() - opt * 0.1).abs() < 1e-9);
    assert_eq!(r["resolution"], 0.1);

    let yaml = dir.join("ros/hospital.yaml");
    let o = smoothpath(&[
        "plan",
        "--world",
        yaml.to_str().unwrap(),
        "--start",
        "1,1",
        "--goal",
        "2,2",
        "--resolution",
        "0.1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resolution 0.1 applies to MovingAI"));

    let other = dir.join("movingai/lak303d.map");
    let o = smoothpath(&[
        "scenario",
        "--scen",
        scen.to_str().unwrap(),
        "--map",
        other.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("is for a 49 × 49 map") && err.contains("194 × 194"),
        "{err}"
    );

    let o = smoothpath(&[
        "scenario",
        "--scen",
        scen.to_str().unwrap(),
        "--buckets",
        "5..2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--buckets"));
}

/// `scenario` is honest about failure: the point agent's physics runs touch (a one-cell
/// square scraping walls), so the command exits 1 with the counts on screen, exactly as
/// the records say; `--max-contacts` accepts them (exit 0) and `--require-clearance`
/// turns them into broken limits (exit 3). Problems that cannot be solved exit 1 too.
#[test]
fn scenario_exits_with_failure_when_problems_fail_or_touch() {
    let Some(dir) = common::shared_maps() else {
        return;
    };
    let scen = dir.join("movingai/arena.map.scen");
    let run = |name: &str, extra: &[&str]| {
        let out = tmp(name);
        let mut args = vec![
            "scenario",
            "--scen",
            scen.to_str().unwrap(),
            "--buckets",
            "0..3",
            "--per-bucket",
            "1",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        (smoothpath(&args), out)
    };
    let (o, out) = run("touch", &[]);
    let rs = records(&out);
    let smoothed: Vec<&Value> = rs
        .iter()
        .flat_map(|r| r["runs"].as_array().unwrap())
        .filter(|r| r["path"] == "smoothed")
        .collect();
    let touched = smoothed.iter().filter(|r| r["contacts"] != 0).count();
    let contacts: u64 = smoothed
        .iter()
        .map(|r| r["contacts"].as_u64().unwrap())
        .sum();
    let least = smoothed
        .iter()
        .map(|r| r["min_clearance"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(touched > 0, "the point agent touches on arena");
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let mm = format!("{:.1}", least * 1e3);
    assert_eq!(
        err,
        format!(
            "scenario: {n} of {n} problems solved; {touched} of {n} driven runs touched ({contacts} contacts), least clearance {} mm\n\
error: {touched} of {n} driven runs touched an obstacle ({contacts} contacts); pass --max-contacts N to accept contacts\n",
            if mm == "-0.0" { "0.0" } else { &mm },
            n = rs.len()
        )
    );
    let md = std::fs::read_to_string(out.join("scenario.md")).unwrap();
    assert!(md.starts_with(&format!(
        "# arena at 0.05 m/cell, {} problems, robot point (one cell)\n",
        rs.len()
    )));
    assert!(!md.contains("Point") && !md.contains("NaN"), "{md}");
    let (o, _) = run("accept", &["--max-contacts", "1000"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (o, _) = run("limit", &["--require-clearance", "0.05"]);
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("limit broken: problem "));
    // The robot of the flags with D_s on arena's 0.05 m cells: no problem solvable here,
    // and each end refused for what it is.
    let (o, out) = run(
        "flags",
        &["--robot", "flags", "--safety", "0.05", "--no-sim"],
    );
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let rs = records(&out);
    let solved = rs.iter().filter(|r| r["solved"] == true).count();
    assert!(
        err.starts_with(&format!(
            "scenario: {solved} of {} problems solved\nerror: {} of {} problems were not solved (first: problem ",
            rs.len(),
            rs.len() - solved,
            rs.len()
        )),
        "{err}"
    );
    for r in rs.iter().filter(|r| r["solved"] != true) {
        assert!(
            !r["error"].as_str().unwrap().contains("exhausted all 0"),
            "{}",
            r["error"]
        );
    }
}
