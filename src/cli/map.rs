//! `smoothpath map`: a world as the planner sees it, to pick a start and goal before
//! planning — its extent, resolution and origin, and (with `--png`) every cell drawn by
//! what it is for an end of a query.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use smoothpath::ends::{EndClass, Ends};
use smoothpath::figure::{end_colour, Figure};
use smoothpath::human::coord;
use smoothpath::plan::Se2Params;
use smoothpath::track::HeadingMode;

use super::args::{Inputs, Outputs, PipelineArgs, SimArgs};

/// Flags of `map`.
#[derive(Args, Debug)]
pub struct MapArgs {
    /// World: a built-in name (paper_office, clutter, maze, large_office), a ROS
    /// map_server YAML file, a MovingAI `.map` or a ROS 2 bag (its map on --map-topic).
    #[arg(long, default_value = "paper_office")]
    pub world: String,
    /// Draw the map with metre axes and grid: obstacles, unknown, the inflation margin the
    /// planner keeps and, with --safety, where the footprint keeps D_s + tolerance at some
    /// heading (the ends the SE(2) search takes).
    #[arg(long)]
    pub png: Option<PathBuf>,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    /// The controller of a --safety pipeline (its heading mode decides whether the SE(2)
    /// search, which turns in place, may take an end).
    #[command(flatten)]
    pub sim: SimArgs,
}

/// Runs `map`.
pub fn run(a: MapArgs, inputs: &Inputs) -> Result<()> {
    let config = a.pipeline.config(&a.sim)?;
    let world = inputs.load_world(&a.world)?;
    let prepared = config.prepare(&world)?;
    let drive = config.drive;
    let m = &world.map;
    let pivot = world.frame.pivot;
    println!(
        "{}: {} × {} cells at {} m/cell; extent x {} to {} m, y {} to {} m (map frame); origin ({}, {}, yaw {} rad)",
        world.name(),
        m.width,
        m.height,
        coord(m.resolution),
        coord(m.origin.x),
        coord(m.origin.x + m.width as f64 * m.resolution),
        coord(m.origin.y),
        coord(m.origin.y + m.height as f64 * m.resolution),
        coord(pivot.x),
        coord(pivot.y),
        coord(world.frame.yaw),
    );
    let mut ends = Ends::new(m, &prepared.inflated);
    let c = &drive.controller;
    if let Some(s) = &prepared.safety {
        match (c.heading, c.fixed_heading) {
            (HeadingMode::Fixed, Some(h)) => ends = ends.with_footprint_at(&s.checker, h),
            // Each query's heading is its own start → goal direction: no one census.
            (HeadingMode::Fixed, None) => eprintln!(
                "note: --heading fixed without --fixed-heading: each query holds its start → goal direction, so the census is the planning grid's (give --fixed-heading RAD for the footprint's at one heading)"
            ),
            _ => ends = ends.with_footprint(&s.checker, Se2Params::default().headings),
        }
    }
    let census = ends.census();
    let cells = (m.width * m.height).max(1) as f64;
    let shares: Vec<String> = census
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(c, n)| format!("{} {:.1} %", c.describe(), 100.0 * *n as f64 / cells))
        .collect();
    println!("  {} ({})", shares.join(", "), prepared.describe());
    if let Some(png) = &a.png {
        let title = format!(
            "{}: {}, where a start or goal may lie",
            world.name(),
            prepared.describe()
        );
        let mut fig = Figure::new(m, Some(&prepared.inflated), title).with_ends(&ends);
        for (c, n) in &census {
            if *n > 0 && *c != EndClass::Outside {
                fig.swatch(end_colour(*c), c.describe());
            }
        }
        let mut outs = Outputs::default();
        outs.add(png, fig.png_bytes()?);
        outs.commit()?;
        eprintln!("wrote {}", png.display());
    }
    Ok(())
}
