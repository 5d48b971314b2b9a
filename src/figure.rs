//! Figure-3-style PNG drawings: map, inflation margin, trees and paths.

use std::path::Path;

use image::{Rgb, RgbImage};

use crate::geom::Point;
use crate::map::{Cell, Grid, OccupancyMap};
use crate::pipeline::Plan;
use crate::plan::Tree;

/// Colours used in the figures.
pub mod colour {
    use image::Rgb;
    /// Raw RRT-Connect path.
    pub const RAW: Rgb<u8> = Rgb([220, 40, 40]);
    /// Pruned path.
    pub const PRUNED: Rgb<u8> = Rgb([40, 90, 220]);
    /// Smoothed path.
    pub const SMOOTHED: Rgb<u8> = Rgb([20, 160, 60]);
    /// Start tree.
    pub const START_TREE: Rgb<u8> = Rgb([250, 190, 120]);
    /// Goal tree.
    pub const GOAL_TREE: Rgb<u8> = Rgb([170, 200, 250]);
    /// Contacts and collisions.
    pub const CONTACT: Rgb<u8> = Rgb([255, 0, 0]);
    /// Robot footprints.
    pub const FOOTPRINT: Rgb<u8> = Rgb([120, 120, 120]);
    /// The first smoothing, before repair.
    pub const FIRST_SMOOTHING: Rgb<u8> = Rgb([250, 130, 0]);
    /// Minimum-clearance pose.
    pub const MIN_CLEARANCE: Rgb<u8> = Rgb([200, 0, 200]);
}

/// An image of a world being drawn on, in world coordinates.
pub struct Figure {
    img: RgbImage,
    scale: f64,
    origin: Point,
    resolution: f64,
    height_px: u32,
}

impl Figure {
    /// Draws the map (free white, obstacles black, unknown grey) and, if given, the
    /// inflation margin (light orange). Small maps are scaled up to about 800 px.
    pub fn new(map: &OccupancyMap, inflated: Option<&Grid>) -> Self {
        let scale = (800 / map.width.max(map.height)).max(1) as u32;
        let (w, h) = (map.width as u32 * scale, map.height as u32 * scale);
        let mut img = RgbImage::new(w, h);
        for j in 0..map.height {
            for i in 0..map.width {
                let cell = map.cell(i, j).unwrap_or(Cell::Unknown);
                let c = match cell {
                    Cell::Occupied => Rgb([0, 0, 0]),
                    Cell::Unknown => Rgb([128, 128, 128]),
                    Cell::Free if inflated.is_some_and(|g| g.blocked_at(i as i64, j as i64)) => {
                        Rgb([250, 220, 180])
                    }
                    Cell::Free => Rgb([255, 255, 255]),
                };
                let r = (map.height - 1 - j) as u32;
                for dy in 0..scale {
                    for dx in 0..scale {
                        img.put_pixel(i as u32 * scale + dx, r * scale + dy, c);
                    }
                }
            }
        }
        Figure {
            img,
            scale: scale as f64,
            origin: map.origin,
            resolution: map.resolution,
            height_px: h,
        }
    }

    fn to_px(&self, p: &Point) -> (f64, f64) {
        let u = (p.x - self.origin.x) / self.resolution * self.scale;
        let v = (p.y - self.origin.y) / self.resolution * self.scale;
        (u, self.height_px as f64 - v)
    }

    fn dot(&mut self, x: i64, y: i64, c: Rgb<u8>, r: i64) {
        for dy in -r..=r {
            for dx in -r..=r {
                let (px, py) = (x + dx, y + dy);
                if px >= 0
                    && py >= 0
                    && (px as u32) < self.img.width()
                    && (py as u32) < self.img.height()
                {
                    self.img.put_pixel(px as u32, py as u32, c);
                }
            }
        }
    }

    /// A line segment, `r` pixels of half-thickness.
    pub fn line(&mut self, a: &Point, b: &Point, c: Rgb<u8>, r: i64) {
        let (x0, y0) = self.to_px(a);
        let (x1, y1) = self.to_px(b);
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let s = k as f64 / n as f64;
            self.dot(
                (x0 + (x1 - x0) * s) as i64,
                (y0 + (y1 - y0) * s) as i64,
                c,
                r,
            );
        }
    }

    /// A polyline.
    pub fn polyline(&mut self, pts: &[Point], c: Rgb<u8>, r: i64) {
        for w in pts.windows(2) {
            self.line(&w[0], &w[1], c, r);
        }
    }

    /// A closed polygon outline.
    pub fn polygon(&mut self, pts: &[Point], c: Rgb<u8>) {
        for k in 0..pts.len() {
            self.line(&pts[k], &pts[(k + 1) % pts.len()], c, 0);
        }
    }

    /// A square marker.
    pub fn marker(&mut self, p: &Point, c: Rgb<u8>, r: i64) {
        let (x, y) = self.to_px(p);
        self.dot(x as i64, y as i64, c, r);
    }

    /// Every edge of a tree.
    pub fn tree(&mut self, t: &Tree, c: Rgb<u8>) {
        for (k, n) in t.nodes.iter().enumerate().skip(1) {
            let parent = t.nodes[t.parents[k] as usize];
            self.line(&parent, n, c, 0);
        }
    }

    /// The figure encoded as PNG.
    pub fn png_bytes(&self) -> std::io::Result<Vec<u8>> {
        let mut buf = Vec::new();
        self.img
            .write_to(&mut std::io::Cursor::new(&mut buf), image::ImageFormat::Png)
            .map_err(std::io::Error::other)?;
        Ok(buf)
    }

    /// Writes the PNG through a temporary file.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        crate::output::write_atomic(path, &self.png_bytes()?)
    }
}

/// Draws a plan the way the paper's Figure 3 does: trees, raw, pruned, the first
/// smoothing (orange, drawn only when it differs from the final one) and the final path.
pub fn plan_figure(map: &OccupancyMap, inflated: &Grid, plan: &Plan) -> Figure {
    let raw = &plan.raw.points;
    let mut f = Figure::new(map, Some(inflated));
    f.tree(&plan.raw.trees[0], colour::START_TREE);
    f.tree(&plan.raw.trees[1], colour::GOAL_TREE);
    f.polyline(raw, colour::RAW, 0);
    f.polyline(&plan.pruned.points, colour::PRUNED, 1);
    if plan.smoothed.initial_collision {
        f.polyline(&plan.smoothed.first_samples, colour::FIRST_SMOOTHING, 0);
    }
    f.polyline(&plan.smoothed.samples, colour::SMOOTHED, 1);
    if let (Some(s), Some(g)) = (raw.first(), raw.last()) {
        f.marker(s, colour::RAW, 4);
        f.marker(g, colour::SMOOTHED, 4);
    }
    f
}

/// Draws physics runs: the driven trajectory, footprint outlines every `every` seconds,
/// footprints in contact in red, and the pose of minimum clearance in magenta.
pub fn sim_figure(
    map: &OccupancyMap,
    robot: &crate::robot::Robot,
    paths: &[(&[Point], Rgb<u8>)],
    runs: &[&crate::sim::SimReport],
    every: f64,
) -> Figure {
    let mut f = Figure::new(map, None);
    for (pts, c) in paths {
        f.polyline(pts, *c, 0);
    }
    for run in runs {
        let Some(traj) = &run.trajectory else {
            continue;
        };
        let stride = ((every / run.dt).round() as usize).max(1);
        for (k, s) in traj.iter().enumerate() {
            let in_contact = run.contact_flags.get(k).copied().unwrap_or(false);
            if in_contact {
                f.polygon(&robot.corners(s[1], s[2], s[3]), colour::CONTACT);
            } else if k % stride == 0 {
                f.polygon(&robot.corners(s[1], s[2], s[3]), colour::FOOTPRINT);
            }
        }
        let centres: Vec<Point> = traj.iter().map(|s| Point::new(s[1], s[2])).collect();
        f.polyline(&centres, colour::SMOOTHED, 0);
        let p = run.min_clearance_pose;
        f.polygon(&robot.corners(p[0], p[1], p[2]), colour::MIN_CLEARANCE);
        f.marker(&Point::new(p[0], p[1]), colour::MIN_CLEARANCE, 2);
    }
    f
}
