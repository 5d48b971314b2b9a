//! Every JSON document the tool writes says which tool and version wrote it and which
//! contract it follows (`tool`, `version`, `schema`), and every record made on a map
//! names the map by content (`world_hash`) and, for a file, by path (`map.path`).

mod common;

use std::path::Path;

use common::{fresh_dir, smoothpath};
use serde_json::Value;

fn read(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn assert_header(v: &Value, kind: &str, what: &str) {
    let version = env!("CARGO_PKG_VERSION");
    assert_eq!(v["tool"], format!("smoothpath {version}"), "{what}: tool");
    assert_eq!(v["version"], version, "{what}: version");
    assert_eq!(
        v["schema"],
        format!("smoothpath/{kind}/v1"),
        "{what}: schema"
    );
}

/// A 4 × 3 m map_server map with a wall, written as PGM + YAML.
fn map_file(dir: &Path) -> std::path::PathBuf {
    let (w, h) = (80usize, 60usize);
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    for r in 0..h {
        for c in 0..w {
            pgm.push(if (38..42).contains(&c) && r < 40 {
                0
            } else {
                254
            });
        }
    }
    std::fs::write(dir.join("m.pgm"), pgm).unwrap();
    let yaml = dir.join("m.yaml");
    std::fs::write(
        &yaml,
        "image: m.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    yaml
}

#[test]
fn every_json_document_has_its_header() {
    let d = fresh_dir("json-headers");
    let yaml = map_file(&d);
    let y = yaml.to_str().unwrap();
    let file = |n: &str| d.join(n).to_str().unwrap().to_string();

    // plan, solved and failed.
    let (ok, bad) = (file("plan.json"), file("fail.json"));
    let r = smoothpath(&[
        "plan", "--world", y, "--start", "0.5,0.5", "--goal", "3.5,0.5", "--json", &ok,
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let plan = read(Path::new(&ok));
    assert_header(&plan, "plan", "plan --json");
    assert_eq!(plan["map"]["path"], y);
    assert_eq!(plan["world_hash"].as_str().unwrap().len(), 16);
    let r = smoothpath(&[
        "plan", "--world", y, "--start", "2.0,2.0", "--goal", "3.5,0.5", "--json", &bad,
    ]);
    assert_eq!(r.status.code(), Some(1));
    let fail = read(Path::new(&bad));
    assert_header(&fail, "plan", "failed plan --json");
    assert_eq!(fail["map"]["path"], y);
    assert_eq!(fail["world_hash"], plan["world_hash"]);

    // simulate with its telemetry as JSON.
    let (sim, tel) = (file("sim.json"), file("tel.json"));
    let r = smoothpath(&[
        "simulate",
        "--world",
        y,
        "--start",
        "0.5,0.5",
        "--goal",
        "3.5,0.5",
        "--json",
        &sim,
        "--telemetry",
        &tel,
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s = read(Path::new(&sim));
    assert_header(&s, "simulate", "simulate --json");
    assert_eq!(s["map"]["path"], y);
    assert_eq!(s["world_hash"], plan["world_hash"]);
    assert_header(&read(Path::new(&tel)), "telemetry", "--telemetry .json");

    // experiment: the document, each record, the pairs.
    let out = d.join("exp");
    let r = smoothpath(&[
        "experiment",
        "--world",
        y,
        "--trials",
        "2",
        "--min-distance",
        "1",
        "--no-sim",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let e = read(&out.join("experiment.json"));
    assert_header(&e, "experiment", "experiment.json");
    assert_eq!(e["map"]["path"], y);
    assert_eq!(e["world_hash"], plan["world_hash"]);
    for line in std::fs::read_to_string(out.join("trials.jsonl"))
        .unwrap()
        .lines()
    {
        let t: Value = serde_json::from_str(line).unwrap();
        assert_header(&t, "trial", "trials.jsonl record");
        assert_eq!(t["map"]["path"], y);
        assert_eq!(t["world_hash"], plan["world_hash"]);
    }
    assert_header(&read(&out.join("pairs.json")), "pairs", "pairs.json");

    // bench plan --json.
    let b = file("bench.json");
    let pairs = out.join("pairs.json");
    let r = smoothpath(&[
        "bench",
        "plan",
        "--world",
        y,
        "--pairs",
        pairs.to_str().unwrap(),
        "--repeat",
        "1",
        "--json",
        &b,
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_header(&read(Path::new(&b)), "bench", "bench plan --json");
}
