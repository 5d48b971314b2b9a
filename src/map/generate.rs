//! Deterministic generators of the built-in worlds (drawn in metres, stored in cells).

use super::grid::{Cell, OccupancyMap};
use crate::geom::Point;
use crate::rng::Rng;

/// A blank map being drawn on, in metres.
struct Canvas {
    map: OccupancyMap,
}

impl Canvas {
    fn new(name: &str, width_m: f64, height_m: f64, resolution: f64) -> Self {
        let width = (width_m / resolution).round() as usize;
        let height = (height_m / resolution).round() as usize;
        Canvas {
            map: OccupancyMap {
                name: name.to_string(),
                width,
                height,
                resolution,
                origin: Point::origin(),
                cells: vec![Cell::Free; width * height],
            },
        }
    }

    /// Cell index range covering [a, b) metres along one axis of `n` cells.
    fn range(&self, a: f64, b: f64, n: usize) -> std::ops::Range<usize> {
        let r = self.map.resolution;
        let lo = ((a / r).round().max(0.0) as usize).min(n);
        let hi = ((b / r).round().max(0.0) as usize).min(n);
        lo..hi
    }

    fn set(&mut self, i: usize, j: usize, c: Cell) {
        let w = self.map.width;
        self.map.cells[j * w + i] = c;
    }

    /// Fills the axis-aligned rectangle [x0, x1) × [y0, y1), metres.
    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Cell) {
        for j in self.range(y0, y1, self.map.height) {
            for i in self.range(x0, x1, self.map.width) {
                self.set(i, j, c);
            }
        }
    }

    /// Fills cells whose centre lies within `r` metres of (cx, cy).
    fn disc(&mut self, cx: f64, cy: f64, r: f64) {
        let res = self.map.resolution;
        for j in self.range(cy - r - res, cy + r + res, self.map.height) {
            for i in self.range(cx - r - res, cx + r + res, self.map.width) {
                let (x, y) = ((i as f64 + 0.5) * res, (j as f64 + 0.5) * res);
                if (x - cx).powi(2) + (y - cy).powi(2) <= r * r {
                    self.set(i, j, Cell::Occupied);
                }
            }
        }
    }

    /// Outer walls of thickness `t` metres.
    fn border(&mut self, t: f64) {
        let (w, h) = (
            self.map.width as f64 * self.map.resolution,
            self.map.height as f64 * self.map.resolution,
        );
        self.rect(0.0, 0.0, w, t, Cell::Occupied);
        self.rect(0.0, h - t, w, h, Cell::Occupied);
        self.rect(0.0, 0.0, t, h, Cell::Occupied);
        self.rect(w - t, 0.0, w, h, Cell::Occupied);
    }
}

const WALL: f64 = 0.1;

/// Draws one 10 m × 10 m office tile with its lower-left corner at (ox, oy).
fn office_tile(c: &mut Canvas, ox: f64, oy: f64) {
    let o = Cell::Occupied;
    let f = Cell::Free;
    let mut r =
        |x0: f64, y0: f64, x1: f64, y1: f64, cell| c.rect(ox + x0, oy + y0, ox + x1, oy + y1, cell);
    // Corridor wall across the map at y = 6 with two 0.9 m doorways.
    r(0.0, 6.0, 10.0, 6.0 + WALL, o);
    r(1.5, 6.0, 2.4, 6.0 + WALL, f);
    r(6.6, 6.0, 7.5, 6.0 + WALL, f);
    // Upper rooms split at x = 4 with a 0.9 m doorway.
    r(4.0, 6.0, 4.0 + WALL, 10.0, o);
    r(4.0, 7.8, 4.0 + WALL, 8.7, f);
    // Lower-right room: wall at x = 6.5 up to y = 3.8, with a 0.9 m doorway.
    r(6.5, 0.0, 6.5 + WALL, 3.8, o);
    r(6.5, 1.2, 6.5 + WALL, 2.1, f);
    r(6.5, 3.8, 8.3, 3.8 + WALL, o);
    // Furniture.
    r(1.0, 7.2, 2.6, 8.2, o); // meeting table
    r(8.2, 8.6, 9.6, 9.6, o); // cabinet
    r(5.2, 9.3, 7.4, 9.9, o); // shelf along the wall
    r(1.0, 1.0, 2.2, 1.8, o); // desk
    r(3.0, 2.6, 4.2, 3.4, o); // desk
    r(0.1, 4.2, 0.8, 5.4, o); // cupboard
    r(7.8, 0.8, 9.2, 1.6, o); // lab bench
    r(8.4, 4.6, 9.4, 5.4, o); // printer
    c.disc(ox + 5.0, oy + 4.5, 0.4); // round table
    c.disc(ox + 2.5, oy + 4.2, 0.25); // pillar
}

/// `paper_office`: 10 m × 10 m at 0.02 m/px (500 × 500 px), an indoor map in the spirit
/// of the paper's Figure 2: outer walls, rooms, 0.9 m doorways and furniture.
pub fn paper_office() -> OccupancyMap {
    office_grid("paper_office", 1, 0.02)
}

/// `n × n` office tiles (10 m each) joined by 1 m openings, at `resolution` m/px.
/// `office_grid(name, 4, 0.02)` is the 2000 × 2000 px scale world.
pub fn office_grid(name: &str, n: usize, resolution: f64) -> OccupancyMap {
    let size = 10.0 * n as f64;
    let mut c = Canvas::new(name, size, size, resolution);
    for ty in 0..n {
        for tx in 0..n {
            let (ox, oy) = (tx as f64 * 10.0, ty as f64 * 10.0);
            office_tile(&mut c, ox, oy);
            // Walls between tiles, with a 1 m opening in the middle of each.
            if tx + 1 < n {
                c.rect(
                    ox + 10.0 - WALL / 2.0,
                    oy,
                    ox + 10.0 + WALL / 2.0,
                    oy + 10.0,
                    Cell::Occupied,
                );
                c.rect(
                    ox + 9.9 - WALL,
                    oy + 4.5,
                    ox + 10.1 + WALL,
                    oy + 5.5,
                    Cell::Free,
                );
            }
            if ty + 1 < n {
                c.rect(
                    ox,
                    oy + 10.0 - WALL / 2.0,
                    ox + 10.0,
                    oy + 10.0 + WALL / 2.0,
                    Cell::Occupied,
                );
                c.rect(
                    ox + 2.5,
                    oy + 9.9 - WALL,
                    ox + 3.5,
                    oy + 10.1 + WALL,
                    Cell::Free,
                );
            }
        }
    }
    c.border(WALL);
    c.map
}

/// `clutter`: 10 m × 10 m at 0.02 m/px with random rectangles and discs (fixed seed).
pub fn clutter() -> OccupancyMap {
    clutter_seeded("clutter", CLUTTER_SEED)
}

/// The world seeds of the built-in `clutter` and `maze`.
const CLUTTER_SEED: u64 = 2024;
const MAZE_SEED: u64 = 31337;

/// A world of the built-in kind `kind` (`clutter` or `maze`) drawn from another world
/// seed, named `<kind>_seed<seed>`: held-out worlds for checking that what was tuned on
/// the built-in ones carries over. `None` for any other kind. The built-in seed gives
/// the built-in world's cells.
pub fn generated(kind: &str, seed: u64) -> Option<OccupancyMap> {
    let name = format!("{kind}_seed{seed}");
    match kind {
        "clutter" => Some(clutter_seeded(&name, seed)),
        "maze" => Some(maze_seeded(&name, seed)),
        _ => None,
    }
}

fn clutter_seeded(name: &str, seed: u64) -> OccupancyMap {
    let mut c = Canvas::new(name, 10.0, 10.0, 0.02);
    let mut rng = Rng::new(seed, crate::rng::stream::WORLD);
    for _ in 0..22 {
        let (w, h) = (rng.uniform(0.2, 1.1), rng.uniform(0.2, 1.1));
        let (x, y) = (rng.uniform(0.3, 9.7 - w), rng.uniform(0.3, 9.7 - h));
        c.rect(x, y, x + w, y + h, Cell::Occupied);
    }
    for _ in 0..18 {
        let r = rng.uniform(0.1, 0.4);
        c.disc(rng.uniform(0.6, 9.4), rng.uniform(0.6, 9.4), r);
    }
    c.border(WALL);
    c.map
}

/// `maze`: 10 m × 10 m at 0.02 m/px, an 8 × 8 corridor maze (1.25 m cells, fixed seed).
pub fn maze() -> OccupancyMap {
    maze_seeded("maze", MAZE_SEED)
}

fn maze_seeded(name: &str, seed: u64) -> OccupancyMap {
    let n = 8usize;
    let cell = 10.0 / n as f64;
    let mut c = Canvas::new(name, 10.0, 10.0, 0.02);
    // Walls: east of (i, j) and north of (i, j); carve with a depth-first backtracker.
    let mut east = vec![true; n * n];
    let mut north = vec![true; n * n];
    let mut seen = vec![false; n * n];
    let mut rng = Rng::new(seed, crate::rng::stream::WORLD);
    let mut stack = vec![(0usize, 0usize)];
    seen[0] = true;
    while let Some(&(i, j)) = stack.last() {
        let mut nbrs = Vec::new();
        if i + 1 < n && !seen[j * n + i + 1] {
            nbrs.push((i + 1, j));
        }
        if i > 0 && !seen[j * n + i - 1] {
            nbrs.push((i - 1, j));
        }
        if j + 1 < n && !seen[(j + 1) * n + i] {
            nbrs.push((i, j + 1));
        }
        if j > 0 && !seen[(j - 1) * n + i] {
            nbrs.push((i, j - 1));
        }
        if nbrs.is_empty() {
            stack.pop();
            continue;
        }
        let (ni, nj) = nbrs[rng.below(nbrs.len() as u64) as usize];
        match (ni as isize - i as isize, nj as isize - j as isize) {
            (1, 0) => east[j * n + i] = false,
            (-1, 0) => east[j * n + ni] = false,
            (0, 1) => north[j * n + i] = false,
            _ => north[nj * n + i] = false,
        }
        seen[nj * n + ni] = true;
        stack.push((ni, nj));
    }
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 * cell, j as f64 * cell);
            if east[j * n + i] && i + 1 < n {
                c.rect(
                    x + cell - WALL / 2.0,
                    y - WALL / 2.0,
                    x + cell + WALL / 2.0,
                    y + cell + WALL / 2.0,
                    Cell::Occupied,
                );
            }
            if north[j * n + i] && j + 1 < n {
                c.rect(
                    x - WALL / 2.0,
                    y + cell - WALL / 2.0,
                    x + cell + WALL / 2.0,
                    y + cell + WALL / 2.0,
                    Cell::Occupied,
                );
            }
        }
    }
    c.border(WALL);
    c.map
}

/// `large_office`: 4 × 4 office tiles, 40 m × 40 m at 0.02 m/px (2000 × 2000 px).
pub fn large_office() -> OccupancyMap {
    office_grid("large_office", 4, 0.02)
}

/// Names of the generated worlds, in the order `worlds` writes them.
pub const BUILTIN: [&str; 4] = ["paper_office", "clutter", "maze", "large_office"];

/// Generates a built-in world by name.
pub fn builtin(name: &str) -> Option<OccupancyMap> {
    match name {
        "paper_office" => Some(paper_office()),
        "clutter" => Some(clutter()),
        "maze" => Some(maze()),
        "large_office" => Some(large_office()),
        _ => None,
    }
}

#[cfg(test)]
mod seeded_tests {
    use super::*;

    /// The built-in seeds give the built-in worlds' cells, and another seed other cells.
    #[test]
    fn generated_worlds_are_the_built_in_ones_at_their_seeds() {
        for (kind, seed, built_in) in [
            ("clutter", CLUTTER_SEED, clutter()),
            ("maze", MAZE_SEED, maze()),
        ] {
            let same = generated(kind, seed).unwrap();
            assert_eq!(same.cells, built_in.cells, "{kind}");
            let other = generated(kind, seed + 1).unwrap();
            assert_ne!(other.cells, built_in.cells, "{kind}");
            assert_eq!(other.name, format!("{kind}_seed{}", seed + 1));
        }
        assert!(generated("paper_office", 1).is_none());
    }
}
