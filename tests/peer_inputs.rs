//! The grids handed to the peers of `scripts/peers.py` (`bench plan --grid-out`, `bench
//! stages --maps-out`) are the cells we plan on, in the orientation the peers read.

mod common;

use common::{fresh_dir, smoothpath};

/// Parses a binary PGM with our comment line: (width, height, resolution, origin, pixels).
fn read_pgm(bytes: &[u8]) -> (usize, usize, f64, [f64; 2], Vec<u8>) {
    let mut lines = Vec::new();
    let mut at = 0;
    while lines.len() < 4 {
        let end = at + bytes[at..].iter().position(|&b| b == b'\n').unwrap();
        lines.push(String::from_utf8(bytes[at..end].to_vec()).unwrap());
        at = end + 1;
    }
    assert_eq!(lines[0], "P5");
    let c: Vec<&str> = lines[1].split_whitespace().collect();
    assert_eq!(
        (c[0], c[1], c[3]),
        ("#", "resolution", "origin"),
        "{}",
        lines[1]
    );
    let wh: Vec<usize> = lines[2].split(' ').map(|v| v.parse().unwrap()).collect();
    assert_eq!(lines[3], "255");
    let px = bytes[at..].to_vec();
    assert_eq!(px.len(), wh[0] * wh[1]);
    (
        wh[0],
        wh[1],
        c[2].parse().unwrap(),
        [c[4].parse().unwrap(), c[5].parse().unwrap()],
        px,
    )
}

#[test]
fn grid_out_is_the_inflated_grid_row_zero_on_top() {
    // A 4 m × 3 m map at 0.05 m/px, origin (10, 20), one obstacle block of cells
    // i 30..40, j 10..16 (rows counted from the bottom) and nothing else.
    let d = fresh_dir("peer-inputs");
    let (w, h) = (80usize, 60usize);
    let blocked = |i: usize, j: usize| (30..40).contains(&i) && (10..16).contains(&j);
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    for r in 0..h {
        let j = h - 1 - r;
        pgm.extend((0..w).map(|i| if blocked(i, j) { 0u8 } else { 254 }));
    }
    std::fs::write(d.join("m.pgm"), pgm).unwrap();
    std::fs::write(
        d.join("m.yaml"),
        "image: m.pgm\nresolution: 0.05\norigin: [10.0, 20.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    std::fs::write(
        d.join("pairs.json"),
        r#"{"pairs": [{"start": [10.6, 20.6], "goal": [13.3, 22.4]}]}"#,
    )
    .unwrap();
    let out = d.join("grid.pgm");
    let r = smoothpath(&[
        "bench",
        "plan",
        "--world",
        d.join("m.yaml").to_str().unwrap(),
        "--pairs",
        d.join("pairs.json").to_str().unwrap(),
        "--repeat",
        "1",
        "--grid-out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (gw, gh, res, origin, px) = read_pgm(&std::fs::read(&out).unwrap());
    assert_eq!((gw, gh, res, origin), (w, h, 0.05, [10.0, 20.0]));
    // Oracle: the paper's square element of side 0.3 m is 7 cells wide at 0.05 m/px
    // (rounded up to odd), so 3 cells each side of the block and of the map edge.
    let k = 3usize;
    for r in 0..h {
        let j = h - 1 - r;
        for i in 0..w {
            let near_block = (30 - k..40 + k).contains(&i) && (10 - k..16 + k).contains(&j);
            let near_edge = i < k || j < k || i >= w - k || j >= h - k;
            let want = if near_block || near_edge { 0 } else { 255 };
            assert_eq!(px[r * w + i], want, "cell ({i}, {j}) at image row {r}");
        }
    }
}

#[test]
fn maps_out_writes_the_timed_obstacle_grids() {
    let d = fresh_dir("peer-maps");
    let r = smoothpath(&[
        "bench",
        "stages",
        "--repeat",
        "1",
        "--maps-out",
        d.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for (file, side) in [("office_500.pgm", 500), ("office_2000.pgm", 2000)] {
        let (w, h, res, _, px) = read_pgm(&std::fs::read(d.join(file)).unwrap());
        assert_eq!((w, h, res), (side, side, 0.02), "{file}");
        // An office: walls and free floor, both present.
        let blocked = px.iter().filter(|&&v| v == 0).count();
        assert!(
            blocked > 0 && blocked < w * h / 2,
            "{file}: {blocked} blocked"
        );
        assert!(px.iter().all(|&v| v == 0 || v == 255));
    }
}
