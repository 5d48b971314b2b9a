//! Figures and plots carry what a reader needs: one colour per run (each present in the
//! picture), contacts and the minimum-clearance pose marked, a crop that follows the
//! paths (or the whole map), and `simulate --plot` with one line per run.

mod common;

use common::{fresh_dir, smoothpath, TRIAL0_SIMULATE as QUERY};

/// The run colours of `smoothpath::figure::colour::RUNS`, and the contact and
/// minimum-clearance colours, as drawn (contacts filled at 55 % over white).
const RUNS: [[u8; 3]; 3] = [[0, 114, 178], [213, 94, 0], [0, 158, 115]];
const MIN_CLEARANCE: [u8; 3] = [204, 0, 204];

fn count(img: &image::RgbImage, c: [u8; 3], tol: i32) -> usize {
    img.pixels()
        .filter(|p| (0..3).all(|k| (p.0[k] as i32 - c[k] as i32).abs() <= tol))
        .count()
}

#[test]
fn simulate_figure_and_plot_show_every_run() {
    let d = fresh_dir("figures");
    let (png, plot, json) = (d.join("sim.png"), d.join("plot.png"), d.join("sim.json"));
    let mut args = QUERY.to_vec();
    args.extend([
        "--png",
        png.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    let r = smoothpath(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    let touched = runs.iter().any(|r| r["contacts"].as_u64().unwrap() > 0);

    let fig = image::open(&png).unwrap().to_rgb8();
    for (k, c) in RUNS.iter().enumerate() {
        // Each run's track (and its dashed plan) in its own colour, a few px wide.
        assert!(
            count(&fig, *c, 6) > 200,
            "run {k}'s colour {c:?} is missing"
        );
    }
    assert!(
        count(&fig, MIN_CLEARANCE, 40) > 50,
        "no minimum-clearance pose"
    );
    if touched {
        // Contact footprints: red at 55 % over the map.
        assert!(
            count(&fig, [229, 115, 115], 30) > 100,
            "no contact footprint"
        );
    }

    let plot = image::open(&plot).unwrap().to_rgb8();
    assert_eq!(plot.dimensions(), (900, 1050));
    for (k, c) in RUNS.iter().enumerate() {
        assert!(
            count(&plot, *c, 6) > 500,
            "run {k}'s line is missing in the plot"
        );
    }
}

#[test]
fn plan_figure_is_cropped_unless_the_whole_map_is_asked_for() {
    let d = fresh_dir("figures-crop");
    let (crop, full) = (d.join("crop.png"), d.join("full.png"));
    // A short query in a corner of the 50 m large_office world.
    let base = [
        "plan",
        "--world",
        "large_office",
        "--start",
        "2,2",
        "--goal",
        "5,3",
    ];
    let mut a = base.to_vec();
    a.extend(["--png", crop.to_str().unwrap()]);
    let r = smoothpath(&a);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let mut a = base.to_vec();
    a.extend(["--png", full.to_str().unwrap(), "--whole-map"]);
    assert!(smoothpath(&a).status.success());
    let (c, f) = (
        image::open(&crop).unwrap().to_rgb8(),
        image::open(&full).unwrap().to_rgb8(),
    );
    // The smoothed path's green in the map panel (the legend column, 280 px on the right,
    // has a green sample in both): large when cropped to the 3 m query, a sliver of the
    // whole 50 m map.
    let green = [0, 158, 115];
    let panel = |img: &image::RgbImage| {
        image::imageops::crop_imm(img, 0, 0, img.width() - 280, img.height()).to_image()
    };
    let (gc, gf) = (count(&panel(&c), green, 6), count(&panel(&f), green, 6));
    assert!(
        // Observed 6.3× (the crop keeps a margin around the 3.2 m path); an uncropped
        // figure gives 1×.
        gc > 5 * gf.max(1),
        "crop {gc} px of path vs whole map {gf} px"
    );
}
