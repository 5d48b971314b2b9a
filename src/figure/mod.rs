//! Figures a reader understands without the README: the map cropped to what is drawn,
//! metre axes and a scale bar, a title, a legend, one colour per path and per driven run,
//! lines a few pixels wide, anti-aliased (drawn at twice the size with plotters and the
//! bundled DejaVu Sans, then reduced).

mod figures;
pub use figures::{plan_figure, sim_figure, Drawn};
mod plot;
mod resample;

pub use plot::{run_plots, Requirement};

use std::path::Path;

use image::RgbImage;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::geom::Point;
use crate::map::{Cell, Grid, OccupancyMap};
use crate::pipeline::Plan;
use crate::plan::Tree;

/// Colours of the figures (Okabe–Ito, distinguishable with colour-blindness).
pub mod colour {
    /// An RGB colour.
    pub type Rgb = (u8, u8, u8);
    /// Raw RRT-Connect path.
    pub const RAW: Rgb = (213, 94, 0);
    /// Pruned path.
    pub const PRUNED: Rgb = (0, 114, 178);
    /// Smoothed path.
    pub const SMOOTHED: Rgb = (0, 158, 115);
    /// The first smoothing, before repair.
    pub const FIRST_SMOOTHING: Rgb = (230, 159, 0);
    /// Start tree (light enough to stay behind the paths, dark enough to see on white).
    pub const START_TREE: Rgb = (232, 150, 90);
    /// Goal tree.
    pub const GOAL_TREE: Rgb = (110, 165, 225);
    /// Contacts.
    pub const CONTACT: Rgb = (220, 0, 0);
    /// Robot footprints.
    pub const FOOTPRINT: Rgb = (110, 110, 110);
    /// Minimum-clearance pose.
    pub const MIN_CLEARANCE: Rgb = (204, 0, 204);
    /// One colour per driven run, in run order.
    pub const RUNS: [Rgb; 6] = [
        (0, 114, 178),
        (213, 94, 0),
        (0, 158, 115),
        (204, 121, 167),
        (230, 159, 0),
        (86, 180, 233),
    ];
}

/// Drawn at this multiple of the output size, then reduced: anti-aliasing for lines.
const SS: u32 = 2;
/// Longest side of the map panel in output pixels.
const PANEL: f64 = 760.0;
/// Width of the legend column in output pixels.
const LEGEND_W: u32 = 280;

static FONT: std::sync::Once = std::sync::Once::new();

/// Registers the bundled font as plotters' `sans-serif` (once per process).
fn font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn rgb(c: colour::Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// What a legend line shows.
#[derive(Clone, Debug)]
enum Key {
    Line(colour::Rgb, u32),
    Dashed(colour::Rgb, u32),
    Dot(colour::Rgb),
    Box(colour::Rgb, bool),
    Thick(colour::Rgb),
    Swatch(colour::Rgb),
}

/// One element to draw, in world coordinates (the map's frame).
#[derive(Clone, Debug)]
enum Mark {
    Line(Vec<Point>, colour::Rgb, u32),
    Dashed(Vec<Point>, colour::Rgb, u32),
    Segments(Vec<[Point; 2]>, colour::Rgb),
    Outline(Vec<Point>, colour::Rgb, u32),
    Filled(Vec<Point>, colour::Rgb),
    Dot(Point, colour::Rgb, u32),
}

/// A figure being composed: the map, what is drawn on it and its legend.
pub struct Figure<'a> {
    map: &'a OccupancyMap,
    inflated: Option<&'a Grid>,
    title: String,
    marks: Vec<Mark>,
    legend: Vec<(String, Key)>,
    /// Points that the crop must contain (paths, footprints), not trees.
    extent: Vec<Point>,
    full: bool,
    /// Draw each cell by its class as an end of a query (the `map` command) instead of
    /// by its occupancy.
    ends: Option<&'a crate::ends::Ends<'a>>,
    /// Thin grid lines at round metre intervals over the map.
    grid: bool,
}

/// The colour of each class of [`crate::ends::EndClass`].
pub fn end_colour(c: crate::ends::EndClass) -> colour::Rgb {
    use crate::ends::EndClass;
    match c {
        EndClass::Obstacle => (0, 0, 0),
        EndClass::Unknown | EndClass::Outside => (150, 150, 150),
        EndClass::Margin => (250, 222, 185),
        EndClass::FootprintOnly => (196, 228, 178),
        EndClass::NoHeading => (240, 175, 205),
        EndClass::Valid => (255, 255, 255),
    }
}

/// Width of a final path or driven track, output pixels.
const WIDTH: u32 = 3;

impl<'a> Figure<'a> {
    /// A figure of `map` (free white, obstacles black, unknown grey) with, if given, the
    /// inflation margin in light orange.
    pub fn new(
        map: &'a OccupancyMap,
        inflated: Option<&'a Grid>,
        title: impl Into<String>,
    ) -> Self {
        Figure {
            map,
            inflated,
            title: title.into(),
            marks: Vec::new(),
            legend: Vec::new(),
            extent: Vec::new(),
            full: false,
            ends: None,
            grid: false,
        }
    }

    /// Draws every cell by its class as a start or goal (sampled at the cell centre), with
    /// a legend entry per class present, the whole map and grid lines.
    pub fn with_ends(mut self, ends: &'a crate::ends::Ends<'a>) -> Self {
        self.ends = Some(ends);
        self.full = true;
        self.grid = true;
        self
    }

    /// Shows the whole map instead of cropping to the drawing.
    pub fn whole_map(mut self, full: bool) -> Self {
        self.full = full;
        self
    }

    fn key(&mut self, label: &str, key: Key) {
        if !self.legend.iter().any(|(l, _)| l == label) {
            self.legend.push((label.to_string(), key));
        }
    }

    /// A path, in the legend as `label`.
    pub fn path(&mut self, pts: &[Point], c: colour::Rgb, w: u32, label: &str) {
        if pts.len() < 2 {
            return;
        }
        self.extent.extend_from_slice(pts);
        self.marks.push(Mark::Line(pts.to_vec(), c, w));
        self.key(label, Key::Line(c, w));
    }

    /// A dashed path (what was planned, under what was driven).
    pub fn dashed(&mut self, pts: &[Point], c: colour::Rgb, label: &str) {
        if pts.len() < 2 {
            return;
        }
        self.extent.extend_from_slice(pts);
        self.marks.push(Mark::Dashed(pts.to_vec(), c, 2));
        self.key(label, Key::Dashed(c, 2));
    }

    /// Every edge of a tree, thin.
    pub fn tree(&mut self, t: &Tree, c: colour::Rgb, label: &str) {
        let edges: Vec<[Point; 2]> = t
            .nodes
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, n)| [t.nodes[t.parents[k] as usize], *n])
            .collect();
        if !edges.is_empty() {
            self.marks.push(Mark::Segments(edges, c));
            self.key(label, Key::Line(c, 1));
        }
    }

    /// A footprint outline (or filled, for contacts).
    pub fn footprint(&mut self, outline: Vec<Point>, c: colour::Rgb, filled: bool, label: &str) {
        self.extent.extend_from_slice(&outline);
        if filled {
            self.marks.push(Mark::Filled(outline, c));
        } else {
            self.marks.push(Mark::Outline(outline, c, 1));
        }
        self.key(label, Key::Box(c, filled));
    }

    /// A highlighted footprint (the minimum-clearance pose): three times as thick.
    pub fn pose(&mut self, outline: Vec<Point>, c: colour::Rgb, label: &str) {
        self.extent.extend_from_slice(&outline);
        self.marks.push(Mark::Outline(outline, c, 3));
        self.key(label, Key::Thick(c));
    }

    /// The legend's labels, in order (what a reader can look up).
    pub fn labels(&self) -> Vec<&str> {
        self.legend.iter().map(|(l, _)| l.as_str()).collect()
    }

    /// A legend entry of its own: a filled box of colour `c`.
    pub fn swatch(&mut self, c: colour::Rgb, label: &str) {
        self.key(label, Key::Swatch(c));
    }

    /// A cross marking a refused point (a rejected start or goal).
    pub fn cross(&mut self, p: Point, c: colour::Rgb, size: f64, label: &str) {
        self.extent.push(p);
        let (a, b) = (
            Point::new(p.x - size, p.y - size),
            Point::new(p.x + size, p.y + size),
        );
        let (d, e) = (
            Point::new(p.x - size, p.y + size),
            Point::new(p.x + size, p.y - size),
        );
        self.marks.push(Mark::Line(vec![a, b], c, 3));
        self.marks.push(Mark::Line(vec![d, e], c, 3));
        self.key(label, Key::Line(c, 3));
    }

    /// A round marker.
    pub fn dot(&mut self, p: Point, c: colour::Rgb, r: u32, label: &str) {
        self.extent.push(p);
        self.marks.push(Mark::Dot(p, c, r));
        self.key(label, Key::Dot(c));
    }

    /// The drawn region, metres: the extent of what is drawn with a margin, at least
    /// 3 m across, within the map (or the whole map).
    fn region(&self) -> (f64, f64, f64, f64) {
        let m = self.map;
        let (mx0, my0) = (m.origin.x, m.origin.y);
        let (mx1, my1) = (
            mx0 + m.width as f64 * m.resolution,
            my0 + m.height as f64 * m.resolution,
        );
        if self.full || self.extent.is_empty() {
            return (mx0, mx1, my0, my1);
        }
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in &self.extent {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        let pad = (0.08 * (x1 - x0).max(y1 - y0)).max(0.75);
        let grow = |a: f64, b: f64, lo: f64, hi: f64| {
            let (a, b) = (a - pad, b + pad);
            let short = (3.0 - (b - a)).max(0.0) / 2.0;
            ((a - short).max(lo), (b + short).min(hi))
        };
        let (x0, x1) = grow(x0, x1, mx0, mx1);
        let (y0, y1) = grow(y0, y1, my0, my1);
        (x0, x1, y0, y1)
    }

    /// The map cells of the region, resampled to `w × h` pixels (RGB).
    fn raster(&self, (x0, x1, y0, y1): (f64, f64, f64, f64), w: u32, h: u32) -> Vec<u8> {
        let m = self.map;
        if let Some(ends) = self.ends {
            return ends_raster(ends, (x0, x1, y0, y1), w, h);
        }
        let mut buf = Vec::with_capacity((w * h * 3) as usize);
        for v in 0..h {
            let y = y1 - (v as f64 + 0.5) / h as f64 * (y1 - y0);
            let j = ((y - m.origin.y) / m.resolution).floor() as i64;
            for u in 0..w {
                let x = x0 + (u as f64 + 0.5) / w as f64 * (x1 - x0);
                let i = ((x - m.origin.x) / m.resolution).floor() as i64;
                let cell = if i < 0 || j < 0 {
                    None
                } else {
                    m.cell(i as usize, j as usize)
                };
                let c = match cell {
                    Some(Cell::Occupied) => [0, 0, 0],
                    Some(Cell::Unknown) | None => [150, 150, 150],
                    Some(Cell::Free) if self.inflated.is_some_and(|g| g.blocked_at(i, j)) => {
                        [250, 222, 185]
                    }
                    Some(Cell::Free) => [255, 255, 255],
                };
                buf.extend_from_slice(&c);
            }
        }
        buf
    }

    /// Renders the figure.
    pub fn render(&self) -> std::io::Result<RgbImage> {
        self.render_with_panel().map(|(img, _, _)| img)
    }

    /// Renders the figure, with where the map panel lies in it: output pixels
    /// `[left, top, right, bottom]` (right and bottom exclusive) showing the region
    /// `[x0, x1] × [y0, y1]` metres, for callers that annotate or read the picture.
    #[allow(clippy::type_complexity)]
    pub fn render_with_panel(&self) -> std::io::Result<(RgbImage, [u32; 4], [f64; 4])> {
        font();
        let region = self.region();
        let (x0, x1, y0, y1) = region;
        let aspect = (x1 - x0) / (y1 - y0).max(1e-9);
        let (pw, ph) = if aspect >= 1.0 {
            (PANEL, (PANEL / aspect).max(220.0))
        } else {
            ((PANEL * aspect).max(220.0), PANEL)
        };
        let (left, bottom, top, margin) = (62u32, 48u32, 40u32, 12u32);
        let w = pw as u32 + left + 2 * margin + LEGEND_W;
        let h = ph as u32 + bottom + top + 2 * margin;
        let (sw, sh) = (w * SS, h * SS);
        let mut buf = vec![255u8; (sw * sh * 3) as usize];
        let panel = self
            .draw(&mut buf, (sw, sh), region, (left, bottom, top, margin))
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        let big = RgbImage::from_raw(sw, sh, buf)
            .ok_or_else(|| std::io::Error::other("figure buffer size"))?;
        let img = resample::downsample(&big, w, h);
        Ok((img, panel, [x0, x1, y0, y1]))
    }

    fn draw(
        &self,
        buf: &mut [u8],
        size: (u32, u32),
        region: (f64, f64, f64, f64),
        (left, bottom, top, margin): (u32, u32, u32, u32),
    ) -> Result<[u32; 4], Box<dyn std::error::Error>> {
        let (x0, x1, y0, y1) = region;
        let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
        root.fill(&WHITE)?;
        // The title has a band of its own across the whole width (map and legend), so a
        // narrow map neither clips it nor runs it into the legend.
        let (head, body) = root.split_vertically(top * SS);
        title(&head, &self.title, margin * SS)?;
        let (main, side) = body.split_horizontally(size.0 - LEGEND_W * SS);
        let mut chart = ChartBuilder::on(&main)
            .margin(margin * SS)
            .set_label_area_size(LabelAreaPosition::Left, left * SS)
            .set_label_area_size(LabelAreaPosition::Bottom, bottom * SS)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 12 * SS))
            .axis_desc_style(("sans-serif", 13 * SS))
            .draw()?;
        let (w, h) = chart.plotting_area().dim_in_pixel();
        if let Some(map) =
            BitMapElement::with_owned_buffer((x0, y1), (w, h), self.raster(region, w, h))
        {
            chart.draw_series(std::iter::once(map))?;
        }
        if self.grid {
            grid_lines(&mut chart, region)?;
        }
        for m in &self.marks {
            draw_mark(&mut chart, m)?;
        }
        // The scale bar sits in the legend column, so it never covers the map.
        let per_metre = w as f64 / (x1 - x0);
        legend(&side, &self.legend, (x1 - x0, per_metre))?;
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        root.present()?;
        let out = |v: i32| (v.max(0) as u32) / SS;
        Ok([out(xs.start), out(ys.start), out(xs.end), out(ys.end)])
    }

    /// The figure encoded as PNG.
    pub fn png_bytes(&self) -> std::io::Result<Vec<u8>> {
        let img = self.render()?;
        let mut buf = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut buf), image::ImageFormat::Png)
            .map_err(std::io::Error::other)?;
        Ok(buf)
    }

    /// Writes the PNG through a temporary file.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        crate::output::write_atomic(path, &self.png_bytes()?)
    }
}

/// The end classes of the region's cells (each judged at its centre), resampled to
/// `w × h` pixels like the map.
fn ends_raster(
    ends: &crate::ends::Ends,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    w: u32,
    h: u32,
) -> Vec<u8> {
    let mut buf = Vec::with_capacity((w * h * 3) as usize);
    for v in 0..h {
        let y = y1 - (v as f64 + 0.5) / h as f64 * (y1 - y0);
        for u in 0..w {
            let x = x0 + (u as f64 + 0.5) / w as f64 * (x1 - x0);
            let c = end_colour(ends.cell_class_at(Point::new(x, y)));
            buf.extend_from_slice(&[c.0, c.1, c.2]);
        }
    }
    buf
}

/// Thin grey lines at a round metre interval (about eight across the region).
fn grid_lines(
    chart: &mut Chart,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Result<(), Box<dyn std::error::Error>> {
    let step = nice_length((x1 - x0).max(y1 - y0) * 5.0 / 8.0);
    let st = style((170, 170, 200), 1);
    let ticks = |lo: f64, hi: f64| {
        let first = (lo / step).ceil() as i64;
        (first..)
            .map(move |k| k as f64 * step)
            .take_while(move |v| *v <= hi)
    };
    let vertical = ticks(x0, x1).map(|x| vec![(x, y0), (x, y1)]);
    let horizontal = ticks(y0, y1).map(|y| vec![(x0, y), (x1, y)]);
    chart.draw_series(vertical.chain(horizontal).map(|l| PathElement::new(l, st)))?;
    Ok(())
}

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn style(c: colour::Rgb, w: u32) -> ShapeStyle {
    ShapeStyle {
        color: rgb(c).to_rgba(),
        filled: false,
        stroke_width: w * SS,
    }
}

fn xy(pts: &[Point]) -> Vec<(f64, f64)> {
    pts.iter().map(|p| (p.x, p.y)).collect()
}

fn draw_mark(chart: &mut Chart, m: &Mark) -> Result<(), Box<dyn std::error::Error>> {
    match m {
        Mark::Line(pts, c, w) => {
            chart.draw_series(std::iter::once(PathElement::new(xy(pts), style(*c, *w))))?;
        }
        Mark::Dashed(pts, c, w) => {
            chart.draw_series(std::iter::once(DashedPathElement::new(
                xy(pts),
                6 * SS,
                4 * SS,
                style(*c, *w),
            )))?;
        }
        Mark::Segments(edges, c) => {
            chart.draw_series(edges.iter().map(|e| PathElement::new(xy(e), style(*c, 1))))?;
        }
        Mark::Outline(pts, c, w) => {
            let mut ring = xy(pts);
            ring.push(ring[0]);
            chart.draw_series(std::iter::once(PathElement::new(ring, style(*c, *w))))?;
        }
        Mark::Filled(pts, c) => {
            chart.draw_series(std::iter::once(Polygon::new(
                xy(pts),
                rgb(*c).mix(0.55).filled(),
            )))?;
        }
        Mark::Dot(p, c, r) => {
            chart.draw_series(std::iter::once(Circle::new(
                (p.x, p.y),
                r * SS,
                rgb(*c).filled(),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(
                (p.x, p.y),
                r * SS,
                style((0, 0, 0), 1),
            )))?;
        }
    }
    Ok(())
}

/// A round length of about a fifth of `span` (1, 2 or 5 × 10ᵏ metres).
fn nice_length(span: f64) -> f64 {
    let target = span / 5.0;
    let k = 10f64.powf(target.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * k)
        .find(|l| *l <= target)
        .unwrap_or(k)
}

/// The title centred in its band, at 17 px or smaller until it fits between the margins.
pub(crate) fn title(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    text: &str,
    margin: u32,
) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = area.dim_in_pixel();
    let room = w.saturating_sub(2 * margin).max(1);
    let mut size = 17 * SS;
    let (mut tw, mut th) =
        area.estimate_text_size(text, &("sans-serif", size).into_text_style(area))?;
    while tw > room && size > 9 * SS {
        size -= SS;
        (tw, th) = area.estimate_text_size(text, &("sans-serif", size).into_text_style(area))?;
    }
    let at = (
        (w.saturating_sub(tw) / 2) as i32,
        (h.saturating_sub(th) / 2) as i32,
    );
    area.draw(&Text::new(text, at, ("sans-serif", size)))?;
    Ok(())
}

/// A black bar of a round length (1, 2 or 5 × 10ᵏ m, at most `room` pixels at
/// `per_metre` drawn pixels a metre) at `(x, y)` of `area`, labelled in metres.
fn scale_bar(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    (x, y): (i32, i32),
    (span, per_metre): (f64, f64),
    room: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut len = nice_length(span);
    // The next smaller round length (5 → 2 → 1 → 0.5 …) until the bar fits its room.
    while len * per_metre > room && len > 1e-3 {
        let k = 10f64.powf(len.log10().floor());
        let lead = (len / k).round();
        len = if lead > 2.5 {
            2.0 * k
        } else if lead > 1.5 {
            k
        } else {
            0.5 * k
        };
    }
    let px = (len * per_metre).round() as i32;
    area.draw(&PathElement::new(
        vec![(x, y), (x + px, y)],
        style((0, 0, 0), 3),
    ))?;
    for end in [x, x + px] {
        area.draw(&PathElement::new(
            vec![(end, y - 5 * SS as i32), (end, y + 5 * SS as i32)],
            style((0, 0, 0), 1),
        ))?;
    }
    let label = if len >= 1.0 {
        format!("scale: {len} m")
    } else {
        format!("scale: {} cm", len * 100.0)
    };
    area.draw(&Text::new(
        label,
        (x, y - 22 * SS as i32),
        ("sans-serif", 12 * SS),
    ))?;
    Ok(())
}

/// A legend label's font size: 12 px, or smaller (down to 8) until it fits the column.
fn label_size(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    label: &str,
) -> Result<u32, Box<dyn std::error::Error>> {
    let room = (LEGEND_W - 46) * SS;
    let mut size = 12 * SS;
    while size > 8 * SS
        && area
            .estimate_text_size(label, &("sans-serif", size).into_text_style(area))?
            .0
            > room
    {
        size -= SS;
    }
    Ok(size)
}

/// The legend column: a sample of each entry's line or marker and its label, then the
/// scale bar for the map's `(span, per_metre)`.
fn legend(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    entries: &[(String, Key)],
    scale: (f64, f64),
) -> Result<(), Box<dyn std::error::Error>> {
    let (x, mut y) = (8 * SS as i32, 52 * SS as i32);
    area.draw(&Text::new(
        "Legend",
        (x, y - 24 * SS as i32),
        ("sans-serif", 14 * SS),
    ))?;
    for (label, key) in entries {
        let (a, b) = ((x, y), (x + 30 * SS as i32, y));
        match key {
            Key::Line(c, w) => area.draw(&PathElement::new(vec![a, b], style(*c, *w)))?,
            Key::Dashed(c, w) => area.draw(&DashedPathElement::new(
                vec![a, b],
                6 * SS,
                4 * SS,
                style(*c, *w),
            ))?,
            Key::Dot(c) => {
                area.draw(&Circle::new(
                    (x + 15 * SS as i32, y),
                    5 * SS,
                    rgb(*c).filled(),
                ))?;
                area.draw(&Circle::new(
                    (x + 15 * SS as i32, y),
                    5 * SS,
                    style((0, 0, 0), 1),
                ))?;
            }
            Key::Swatch(c) => {
                let r = [
                    (x + 6 * SS as i32, y - 6 * SS as i32),
                    (x + 24 * SS as i32, y + 6 * SS as i32),
                ];
                area.draw(&Rectangle::new(r, rgb(*c).filled()))?;
                area.draw(&Rectangle::new(r, style((90, 90, 90), 1)))?;
            }
            Key::Thick(c) => {
                let r = [
                    (x + 6 * SS as i32, y - 6 * SS as i32),
                    (x + 24 * SS as i32, y + 6 * SS as i32),
                ];
                area.draw(&Rectangle::new(r, style(*c, 3)))?;
            }
            Key::Box(c, filled) => {
                let r = [
                    (x + 6 * SS as i32, y - 6 * SS as i32),
                    (x + 24 * SS as i32, y + 6 * SS as i32),
                ];
                if *filled {
                    area.draw(&Rectangle::new(r, rgb(*c).mix(0.55).filled()))?;
                } else {
                    area.draw(&Rectangle::new(r, style(*c, 1)))?;
                }
            }
        }
        let size = label_size(area, label)?;
        area.draw(&Text::new(
            label.clone(),
            (x + 38 * SS as i32, y - 7 * SS as i32),
            ("sans-serif", size),
        ))?;
        y += 22 * SS as i32;
    }
    let room = (LEGEND_W - 40) as f64 * SS as f64;
    scale_bar(area, (x + 6 * SS as i32, y + 30 * SS as i32), scale, room)?;
    Ok(())
}
