//! `simulate --plot`: what MATLAB's `pathmetrics.show` and PythonRobotics plot beside the
//! map — footprint clearance over time (with D_s), the speed profile and the path's
//! curvature along its length — one line per run, so raw and smoothed sit side by side.

use image::RgbImage;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::{colour, font, rgb, style, SS};
use crate::geom::Point;
use crate::sim::SimReport;
use crate::track::turn_curvature;

/// Curvature of a polyline at each interior vertex against the arc length there.
fn curvature_profile(pts: &[Point]) -> Vec<(f64, f64)> {
    let mut s = 0.0;
    let mut out = Vec::new();
    for w in pts.windows(3) {
        s += (w[1] - w[0]).norm();
        out.push((s, turn_curvature(&w[0], &w[1], &w[2])));
    }
    out
}

type Series = (String, colour::Rgb, Vec<(f64, f64)>);

/// Height of the title band, output pixels.
const TITLE_BAND: u32 = 40;

/// The lowest y of `series`, or 0 when none is lower.
fn lowest(series: &[Series]) -> f64 {
    series
        .iter()
        .flat_map(|s| s.2.iter().map(|p| p.1))
        .fold(0.0, f64::min)
}

/// How one panel is drawn: its names, an optional dashed horizontal reference line, an
/// optional cap of the y axis, and stems for sparse polylines.
struct Panel<'a> {
    title: &'a str,
    x_desc: &'a str,
    y_desc: &'a str,
    reference: Option<(f64, &'a str)>,
    y_cap: Option<f64>,
    /// A fixed y range: lines leave the panel where they leave the range.
    y_range: Option<(f64, f64)>,
    stems: bool,
    legend: bool,
}

/// The clearance a plot marks: D_s of the safety pipeline (`--safety`) or the limit the
/// runs are asserted against (`--require-clearance`), metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Requirement {
    /// `--safety D`.
    Safety(f64),
    /// `--require-clearance D`.
    Required(f64),
}

impl Requirement {
    fn metres(self) -> f64 {
        match self {
            Requirement::Safety(d) | Requirement::Required(d) => d,
        }
    }

    fn label(self) -> String {
        match self {
            Requirement::Safety(d) => format!("D_s = {} mm (--safety)", crate::human::mm(d)),
            Requirement::Required(d) => {
                format!("required {} mm (--require-clearance)", crate::human::mm(d))
            }
        }
    }
}

/// Colour of the requirement line (a red no run uses).
const REQUIREMENT: colour::Rgb = (200, 0, 0);

/// The pieces of `pts` inside `lo..=hi`, cut where the line crosses a bound (at the
/// crossing point), so a zoomed panel shows where a run leaves the band.
fn inside(pts: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let within = |y: f64| y >= lo && y <= hi;
    for (k, &(x, y)) in pts.iter().enumerate() {
        if k > 0 {
            let (px, py) = pts[k - 1];
            if within(py) != within(y) {
                let bound = if within(py) {
                    if y > hi {
                        hi
                    } else {
                        lo
                    }
                } else if py > hi {
                    hi
                } else {
                    lo
                };
                let t = (bound - py) / (y - py);
                cur.push((px + t * (x - px), bound));
                if within(py) {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
        if within(y) {
            cur.push((x, y));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// A panel's extent: the last time (or arc length) and the y range drawn — the data's
/// with the reference line, capped, padded by 8 %, unless the panel fixes its range.
fn extent(series: &[Series], p: &Panel) -> (f64, f64, f64) {
    let all = || series.iter().flat_map(|s| s.2.iter());
    let x1 = all().map(|p| p.0).fold(0.0, f64::max).max(1e-3);
    let mut y0 = all().map(|p| p.1).fold(0.0, f64::min);
    let mut y1 = all().map(|p| p.1).fold(0.0, f64::max);
    if let Some((r, _)) = p.reference {
        y0 = y0.min(r);
        y1 = y1.max(r);
    }
    if let Some(cap) = p.y_cap {
        y1 = y1.min(cap);
    }
    let pad = 0.08 * (y1 - y0).max(1e-3);
    let (lo, hi) = p.y_range.unwrap_or((y0 - pad, y1 + pad));
    (x1, lo, hi)
}

/// The chart of one panel: f64 on both axes.
type PanelChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The reference line at `r` (the requirement, or contact), dashed across the panel
/// (`x1` wide, `span` tall) and labelled on the line itself too, at its left end.
fn draw_reference(
    chart: &mut PanelChart,
    r: f64,
    label: &str,
    x1: f64,
    span: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let st = style(REQUIREMENT, 2);
    chart
        .draw_series(std::iter::once(DashedPathElement::new(
            vec![(0.0, r), (x1, r)],
            6 * SS,
            4 * SS,
            st,
        )))?
        .label(label.to_string())
        .legend(move |(x, y)| {
            DashedPathElement::new(vec![(x, y), (x + 24 * SS as i32, y)], 4 * SS, 3 * SS, st)
        });
    chart.draw_series(std::iter::once(Text::new(
        label.to_string(),
        (0.01 * x1, r + 0.04 * span),
        ("sans-serif", 12 * SS).into_font().color(&rgb(REQUIREMENT)),
    )))?;
    Ok(())
}

/// One panel of `series`.
fn panel(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    p: &Panel,
    series: &[Series],
) -> Result<(), Box<dyn std::error::Error>> {
    let Panel {
        title,
        x_desc,
        y_desc,
        reference,
        y_cap: _,
        y_range,
        stems,
        legend,
    } = *p;
    let (x1, lo, hi) = extent(series, p);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15 * SS))
        .margin(10 * SS)
        .set_label_area_size(LabelAreaPosition::Left, 62 * SS)
        .set_label_area_size(LabelAreaPosition::Bottom, 40 * SS)
        .build_cartesian_2d(0.0..x1, lo..hi)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 12 * SS))
        .axis_desc_style(("sans-serif", 13 * SS))
        .draw()?;
    let cap = hi;
    let n = series.len() as u32;
    for (k, (label, c, pts)) in series.iter().enumerate() {
        let clipped: Vec<(f64, f64)> = pts.iter().map(|&(x, y)| (x, y.min(cap))).collect();
        // Earlier runs wider, so a run that a later one retraces still shows.
        let st = style(*c, 2 + n.saturating_sub(1 + k as u32));
        let drawn = if y_range.is_some() {
            let pieces = inside(pts, lo, hi);
            let mut drawn = chart.draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?;
            for piece in pieces {
                drawn = chart.draw_series(std::iter::once(PathElement::new(piece, st)))?;
            }
            drawn
        } else if stems && clipped.len() < 60 {
            // A polyline's curvature lives at its corners: stems, not a line between them.
            chart.draw_series(
                clipped
                    .iter()
                    .map(move |&(x, y)| Circle::new((x, y), 3 * SS, st.filled())),
            )?;
            chart.draw_series(
                clipped
                    .iter()
                    .map(move |&(x, y)| PathElement::new(vec![(x, 0.0), (x, y)], st)),
            )?
        } else {
            chart.draw_series(std::iter::once(PathElement::new(clipped, st)))?
        };
        drawn
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24 * SS as i32, y)], st));
    }
    if let Some((r, label)) = reference {
        draw_reference(&mut chart, r, label, x1, hi - lo)?;
    }
    if !legend {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .legend_area_size(30 * SS)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(120, 120, 120))
        .label_font(("sans-serif", 12 * SS))
        .draw()?;
    Ok(())
}

/// The plotted series of `runs`: clearance (mm) and speed over time, and the curvature
/// of the path each followed (`paths[k]` for `runs[k]`).
fn plot_series(runs: &[&SimReport], paths: &[&[Point]]) -> (Vec<Series>, Vec<Series>, Vec<Series>) {
    let colour_of = |k: usize| colour::RUNS[k % colour::RUNS.len()];
    let per_run = |f: &dyn Fn(&SimReport) -> Vec<(f64, f64)>| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(k, r)| (r.path.clone(), colour_of(k), f(r)))
            .collect()
    };
    let times = |r: &SimReport| -> Vec<f64> {
        r.trajectory
            .as_deref()
            .unwrap_or(&[])
            .iter()
            .map(|s| s[0])
            .collect()
    };
    let clear = per_run(&|r| {
        times(r)
            .into_iter()
            .zip(&r.telemetry)
            .map(|(t, s)| (t, 1e3 * s.clearance))
            .collect()
    });
    let speed = per_run(&|r| {
        times(r)
            .into_iter()
            .zip(&r.telemetry)
            .map(|(t, s)| (t, s.vx.hypot(s.vy)))
            .collect()
    });
    let curv: Vec<Series> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let pts = paths.get(k).copied().unwrap_or(&[]);
            (r.path.clone(), colour_of(k), curvature_profile(pts))
        })
        .collect();
    (clear, speed, curv)
}

/// The clearance row: the band that matters (from the deepest penetration, or 0, to four
/// times the requirement) with the requirement drawn and labelled, and beside it the full
/// range.
fn clearance_panels(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    sw: u32,
    clear: &[Series],
    requirement: Option<Requirement>,
) -> Result<(), Box<dyn std::error::Error>> {
    let (r, label) = match requirement {
        Some(q) => (1e3 * q.metres(), q.label()),
        None => (0.0, "contact (0 mm)".to_string()),
    };
    let lowest = lowest(clear);
    let top = if r > 0.0 {
        (4.0 * r).max(r + 20.0)
    } else {
        200.0
    };
    let bottom = lowest.clamp(-top, 0.0);
    let pad = 0.05 * (top - bottom);
    let (zoom, full) = area.split_horizontally(sw * 68 / 100);
    let zoom_title = format!(
        "Footprint clearance, the band that matters ({} to {} mm)",
        crate::human::fixed(bottom, 0),
        crate::human::fixed(top, 0)
    );
    panel(
        &zoom,
        &Panel {
            title: &zoom_title,
            x_desc: "t (s)",
            y_desc: "clearance (mm)",
            reference: Some((r, &label)),
            y_cap: None,
            y_range: Some((bottom - pad, top)),
            stems: false,
            legend: true,
        },
        clear,
    )?;
    panel(
        &full,
        &Panel {
            title: "Full range",
            x_desc: "t (s)",
            y_desc: "clearance (mm)",
            reference: Some((r, "")),
            y_cap: None,
            y_range: None,
            stems: false,
            legend: false,
        },
        clear,
    )?;
    Ok(())
}

/// Draws the panels for `runs`: footprint clearance (in mm) zoomed on the band that
/// matters — from the deepest penetration (or 0) to four times the requirement — with
/// the requirement drawn and labelled, and beside it the full range; the speed profile;
/// the curvature of the followed paths. A polyline's curvature (under 60 vertices) is
/// drawn as stems at its corners over the paths they followed (`paths[k]` for
/// `runs[k]`), capped at 8 1/m: a polyline's corners are arbitrarily sharp. Without a
/// requirement the marked line is contact (0 mm).
pub fn run_plots(
    runs: &[&SimReport],
    paths: &[&[Point]],
    requirement: Option<Requirement>,
    title: &str,
) -> std::io::Result<RgbImage> {
    font();
    let (w, h) = (900u32, 1090u32);
    let (sw, sh) = (w * SS, h * SS);
    let mut buf = vec![255u8; (sw * sh * 3) as usize];
    let (clear, speed, curv) = plot_series(runs, paths);
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::with_buffer(&mut buf, (sw, sh)).into_drawing_area();
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(TITLE_BAND * SS);
        super::title(&head, title, 12 * SS)?;
        let areas = body.split_evenly((3, 1));
        clearance_panels(&areas[0], sw, &clear, requirement)?;
        panel(
            &areas[1],
            &Panel {
                title: "Speed profile",
                x_desc: "t (s)",
                y_desc: "speed (m/s)",
                reference: None,
                y_cap: None,
                y_range: None,
                stems: false,
                legend: true,
            },
            &speed,
        )?;
        panel(
            &areas[2],
            &Panel {
                title: "Curvature of the followed path",
                x_desc: "arc length (m)",
                y_desc: "curvature (1/m)",
                reference: None,
                y_cap: Some(8.0),
                y_range: None,
                stems: true,
                legend: true,
            },
            &curv,
        )?;
        root.present()?;
        Ok(())
    })();
    result.map_err(|e| std::io::Error::other(e.to_string()))?;
    let big =
        RgbImage::from_raw(sw, sh, buf).ok_or_else(|| std::io::Error::other("plot buffer size"))?;
    Ok(super::resample::downsample(&big, w, h))
}
