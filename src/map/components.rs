//! 4-connected free components of a grid, for drawing start/goal pairs that connect.

use super::grid::Grid;
use crate::geom::Point;
use crate::rng::Rng;

/// Free-cell components (4-connected) of a grid.
#[derive(Clone, Debug)]
pub struct Components {
    /// Component label per cell (`u32::MAX` for blocked cells).
    labels: Vec<u32>,
    /// Cells of each component (row-major indices).
    members: Vec<Vec<u32>>,
    /// All free cells.
    free: Vec<u32>,
    width: usize,
}

impl Components {
    /// Labels the free cells of `grid`.
    pub fn new(grid: &Grid) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let cells = grid.to_bools();
        let mut labels = vec![u32::MAX; w * h];
        let mut members = Vec::new();
        let mut free = Vec::new();
        let mut queue = Vec::new();
        for seed in 0..w * h {
            if cells[seed] {
                continue;
            }
            free.push(seed as u32);
            if labels[seed] != u32::MAX {
                continue;
            }
            let label = members.len() as u32;
            let mut comp = Vec::new();
            labels[seed] = label;
            queue.push(seed);
            while let Some(c) = queue.pop() {
                comp.push(c as u32);
                let (i, j) = (c % w, c / w);
                let mut visit = |n: usize| {
                    if !cells[n] && labels[n] == u32::MAX {
                        labels[n] = label;
                        queue.push(n);
                    }
                };
                if i > 0 {
                    visit(c - 1);
                }
                if i + 1 < w {
                    visit(c + 1);
                }
                if j > 0 {
                    visit(c - w);
                }
                if j + 1 < h {
                    visit(c + w);
                }
            }
            comp.sort_unstable();
            members.push(comp);
        }
        Components {
            labels,
            members,
            free,
            width: w,
        }
    }

    /// Number of components.
    pub fn count(&self) -> usize {
        self.members.len()
    }

    /// Whether two points lie in the same free component.
    pub fn connected(&self, grid: &Grid, a: &Point, b: &Point) -> bool {
        let label = |p: &Point| {
            let (i, j) = grid.cell_of(p);
            if grid.blocked_at(i, j) {
                None
            } else {
                Some(self.labels[j as usize * self.width + i as usize])
            }
        };
        matches!((label(a), label(b)), (Some(x), Some(y)) if x == y)
    }

    /// A random point in a random free cell of the grid (uniform over free cells).
    fn random_point(&self, grid: &Grid, cells: &[u32], rng: &mut Rng) -> Point {
        let c = cells[rng.below(cells.len() as u64) as usize] as usize;
        let (i, j) = (c % self.width, c / self.width);
        let lo = grid.cell_center(i as i64, j as i64)
            - crate::geom::Vector::repeat(grid.resolution() / 2.0);
        Point::new(
            lo.x + rng.next_f64() * grid.resolution(),
            lo.y + rng.next_f64() * grid.resolution(),
        )
    }

    /// A start/goal pair in one free component at least `min_distance` metres apart,
    /// within `retries` draws; `None` if no such pair was drawn.
    pub fn sample_pair(
        &self,
        grid: &Grid,
        rng: &mut Rng,
        min_distance: f64,
        retries: usize,
    ) -> Option<(Point, Point)> {
        if self.free.is_empty() {
            return None;
        }
        for _ in 0..retries {
            let start = self.random_point(grid, &self.free, rng);
            let (i, j) = grid.cell_of(&start);
            let label = self.labels[j as usize * self.width + i as usize] as usize;
            let goal = self.random_point(grid, &self.members[label], rng);
            if (goal - start).norm() >= min_distance {
                return Some((start, goal));
            }
        }
        None
    }
}
