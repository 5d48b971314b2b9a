//! Figures and plots carry what a reader needs: one colour per run (each present in the
//! picture), contacts and the minimum-clearance pose marked, a crop that follows the
//! paths (or the whole map), and `simulate --plot` with one line per run.

mod common;

use common::{fresh_dir, smoothpath, TRIAL0_SIMULATE as QUERY};

/// The run colours of `smoothpath::figure::colour::RUNS`, and the contact and
/// minimum-clearance colours, as drawn (contacts filled at 55 % over white).
const RUNS: [[u8; 3]; 3] = [[0, 114, 178], [213, 94, 0], [0, 158, 115]];
/// The requirement line of `--plot` (a red no run uses).
const REQUIREMENT: [u8; 3] = [200, 0, 0];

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
    if touched {
        // Contact footprints: red at 55 % over the map.
        assert!(
            count(&fig, [229, 115, 115], 30) > 100,
            "no contact footprint"
        );
    }

    let plot = image::open(&plot).unwrap().to_rgb8();
    assert_eq!(plot.dimensions(), (900, 1090));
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

fn close(p: &image::Rgb<u8>, c: [u8; 3], tol: i32) -> bool {
    (0..3).all(|k| (p.0[k] as i32 - c[k] as i32).abs() <= tol)
}

/// Rows of `img` within columns `x0..x1` holding at least `min` pixels of colour `c`.
fn rows_of(img: &image::RgbImage, c: [u8; 3], (x0, x1): (u32, u32), min: usize) -> Vec<u32> {
    (0..img.height())
        .filter(|&y| {
            (x0..x1)
                .filter(|&x| close(img.get_pixel(x, y), c, 30))
                .count()
                >= min
        })
        .collect()
}

/// The clearance panel is zoomed on the band that matters: the requirement line sits well
/// up its panel (in the full-range panel beside it, it lies near the bottom), it is
/// labelled, whichever flag gives it, and the title is whole inside its band.
#[test]
fn the_clearance_plot_is_zoomed_on_the_requirement_and_labels_it() {
    let d = fresh_dir("plot-zoom");
    for (name, flags) in [
        ("safety", ["--safety", "0.05"]),
        ("limit", ["--require-clearance", "0.05"]),
    ] {
        let plot = d.join(format!("{name}.png"));
        let r = smoothpath(&[
            "simulate",
            "--start",
            "1,3",
            "--goal",
            "8,8",
            "--seed",
            "2",
            flags[0],
            flags[1],
            "--plot",
            plot.to_str().unwrap(),
        ]);
        assert!(r.status.code() == Some(0) || r.status.code() == Some(3));
        let img = image::open(&plot).unwrap().to_rgb8();
        let (w, h) = img.dimensions();
        // The clearance row spans from the title band (40 px) to a third of the rest.
        let (top, bottom) = (40, 40 + (h - 40) / 3);
        let split = w * 68 / 100;
        let line = |x0, x1| -> u32 {
            let rows: Vec<u32> = rows_of(&img, REQUIREMENT, (x0, x1), 60)
                .into_iter()
                .filter(|&y| y > top && y < bottom)
                .collect();
            assert!(
                !rows.is_empty(),
                "{name}: no requirement line in columns {x0}..{x1}"
            );
            rows[rows.len() / 2]
        };
        let (zoomed, full) = (line(0, split), line(split, w));
        let height = (bottom - top) as f64;
        // Observed: the 50 mm line a quarter of the way up the 0–200 mm band; at the
        // bottom of the 0–1100 mm full range.
        assert!(
            ((bottom - zoomed) as f64) > 0.25 * height,
            "{name}: the line at row {zoomed} is squashed onto the bottom ({bottom})"
        );
        assert!(
            zoomed + 40 < full,
            "{name}: zoomed {zoomed}, full range {full}"
        );
        // Its label: red text just above the line's left end (the legend's red sample is
        // at the panel's upper right).
        let label = (zoomed.saturating_sub(25)..zoomed.saturating_sub(3))
            .flat_map(|y| (0..split / 2).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                // Anti-aliased red text: red well above green and blue.
                let [r, g, b] = img.get_pixel(x, y).0;
                r as i32 > g as i32 + 60 && r as i32 > b as i32 + 60
            })
            .count();
        assert!(label > 100, "{name}: the line is not labelled ({label} px)");
        // The title is whole: nothing drawn on the top rows, text below them.
        let dark = |y: u32| (0..w).filter(|&x| img.get_pixel(x, y).0[0] < 128).count();
        assert!(
            (0..4).all(|y| dark(y) == 0),
            "{name}: the title touches the top edge"
        );
        assert!((4..36).map(dark).sum::<usize>() > 200, "{name}: no title");
    }
}

/// The scale bar never covers the map: on a map that is all obstacle, the map panel is
/// black throughout, and the bar — in the legend column — is as long as its label says
/// at the panel's own scale (metres per pixel read off the black panel).
#[test]
fn the_scale_bar_is_beside_the_map_never_on_it() {
    let world = common::world_where("wall", 6.0, 4.0, |_, _| true);
    let img = smoothpath::figure::Figure::new(&world.map, None, "all obstacle")
        .render()
        .unwrap();
    let black = |x: u32, y: u32| img.get_pixel(x, y).0.iter().all(|&v| v < 40);
    let (w, h) = img.dimensions();
    // The panel: the black rectangle around the middle of the map column (the legend
    // column is the right 280 px), found by walking out from there.
    let (cx, cy) = ((w - 280) / 2, h / 2);
    assert!(black(cx, cy));
    let walk = |mut x: u32, mut y: u32, dx: i32, dy: i32| {
        while black((x as i32 + dx) as u32, (y as i32 + dy) as u32) {
            x = (x as i32 + dx) as u32;
            y = (y as i32 + dy) as u32;
        }
        (x, y)
    };
    let (x0, x1) = (walk(cx, cy, -1, 0).0, walk(cx, cy, 1, 0).0);
    let (y0, y1) = (walk(cx, cy, 0, -1).1, walk(cx, cy, 0, 1).1);
    // (Inside its one-pixel anti-aliased rim.)
    let inner = (x0 + 1..x1)
        .flat_map(|x| (y0 + 1..y1).map(move |y| (x, y)))
        .filter(|&(x, y)| !black(x, y))
        .count();
    assert_eq!(inner, 0, "{inner} px inside the map panel are not the map");
    assert!(x1 - x0 > 500, "panel {x0}..{x1}");
    let per_metre = (x1 - x0 + 1) as f64 / 6.0;
    // The bar: the longest run of black pixels in a row right of the panel.
    let (mut longest, mut at) = (0, 0);
    for y in 0..h {
        let mut run = 0;
        for x in x1 + 5..w {
            run = if black(x, y) { run + 1 } else { 0 };
            if run > longest {
                (longest, at) = (run, y);
            }
        }
    }
    // 6 m across: a 1 m bar (a fifth of the span, rounded down to 1, 2 or 5 × 10ᵏ).
    assert!(
        (longest as f64 - per_metre).abs() <= 3.0,
        "bar of {longest} px at row {at}, {per_metre:.1} px a metre"
    );
}

/// `physics.png`'s runs each keep their colour in their footprints and their
/// minimum-clearance marker, and the legend names each run's marker with its value.
#[test]
fn each_run_keeps_its_colour_and_its_own_labels() {
    use smoothpath::prelude::*;
    let world = World::paper_office();
    let prepared = Prepared::new(&world, PipelineParams::default()).unwrap();
    let plan = prepared
        .plan(Point::new(1.0, 3.0), Point::new(8.0, 8.0), 2)
        .unwrap();
    let sim = prepared.simulation();
    let mut runs = Vec::new();
    for (name, pts) in [
        ("raw", &plan.raw.points),
        ("smoothed", &plan.smoothed.samples),
    ] {
        let mut r = sim.follow(pts).unwrap();
        r.path = name.to_string();
        runs.push(r);
    }
    let refs: Vec<&SimReport> = runs.iter().collect();
    let fig = smoothpath::figure::sim_figure(&world.map, &Robot::default(), &[], &refs, 1.0, "t");
    let labels = fig.labels();
    for r in &runs {
        let mm = format!("{:.1}", r.min_clearance * 1e3);
        let want = format!(
            "{}: min clearance {} mm here",
            r.path,
            mm.trim_start_matches('-')
        );
        assert!(
            labels
                .iter()
                .any(|l| l.starts_with(&format!("{}: min clearance ", r.path))
                    && (l.contains(&mm) || *l == want)),
            "{want} not in {labels:?}"
        );
        assert!(labels.contains(&format!("{}: footprint every 1 s", r.path).as_str()));
    }
    let img = fig.render().unwrap();
    for c in &RUNS[..2] {
        assert!(count(&img, *c, 6) > 300, "run colour {c:?} missing");
    }
}

/// Figure 3's trees are drawn dark enough to see: each tree's colour covers a visible
/// number of pixels.
#[test]
fn figure3_trees_are_visible() {
    use smoothpath::figure::colour::{GOAL_TREE, START_TREE};
    use smoothpath::prelude::*;
    let world = World::paper_office();
    let prepared = Prepared::new(&world, PipelineParams::default()).unwrap();
    let plan = prepared
        .plan(Point::new(1.0, 3.0), Point::new(8.0, 8.0), 5)
        .unwrap();
    let img = smoothpath::figure::plan_figure(&world.map, &prepared.inflated, &plan, "t")
        .render()
        .unwrap();
    for (name, c) in [("start", START_TREE), ("goal", GOAL_TREE)] {
        let px = count(&img, [c.0, c.1, c.2], 40);
        // Observed about 900 px each; a tree of white-ish lines counts few.
        assert!(px > 300, "{name} tree: {px} px");
        // Dark enough to stand out from white: each channel's gap to 255.
        assert!(255 * 3 - (c.0 as u32 + c.1 as u32 + c.2 as u32) > 150);
    }
}
