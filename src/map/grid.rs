//! Tri-state occupancy map and the binary planning grid with its frame conversions.

use crate::geom::{floor_i64, Point};

/// State of one map cell, as map_server classifies it. One byte each (free 0, occupied 1,
/// unknown 2, the bytes the world hash is defined on), so a map's cells are read eight
/// at a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Cell {
    /// p < free_thresh.
    Free = 0,
    /// p > occupied_thresh.
    Occupied = 1,
    /// Neither; treated as an obstacle everywhere in this crate.
    Unknown = 2,
}

/// Eight cells as the little-endian word of their bytes (cell `k` → byte `k`).
#[inline]
pub(crate) fn cell_word(c: &[Cell; 8]) -> u64 {
    u64::from_le_bytes(c.map(|c| c as u8))
}

/// A map as loaded: tri-state cells plus the frame. Row 0 is the bottom row.
#[derive(Clone, Debug)]
pub struct OccupancyMap {
    /// World name (file stem of the YAML, or the built-in name).
    pub name: String,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Metres per cell.
    pub resolution: f64,
    /// World position of the lower-left corner of the lower-left cell, metres.
    pub origin: Point,
    /// Row-major cells, row 0 at the bottom.
    pub cells: Vec<Cell>,
}

impl OccupancyMap {
    /// The cell containing the point `p` (metres, the map's frame); `None` outside the
    /// map or for a point that is not finite.
    pub fn cell_at(&self, p: &Point) -> Option<Cell> {
        self.index_of(p).and_then(|k| self.cells.get(k).copied())
    }

    /// The row-major index (`j · width + i`) of the cell containing `p`; `None` outside
    /// the map or for a point that is not finite.
    pub fn index_of(&self, p: &Point) -> Option<usize> {
        let i = ((p.x - self.origin.x) / self.resolution).floor();
        let j = ((p.y - self.origin.y) / self.resolution).floor();
        let inside = i >= 0.0 && j >= 0.0 && i < self.width as f64 && j < self.height as f64;
        inside.then(|| j as usize * self.width + i as usize)
    }

    /// The cell in column `i`, row `j` (row 0 at the bottom); `None` outside the map.
    pub fn cell(&self, i: usize, j: usize) -> Option<Cell> {
        (i < self.width && j < self.height).then(|| self.cells[j * self.width + i])
    }

    /// The obstacle grid: occupied and unknown cells are blocked. Eight cells a word:
    /// a cell's byte is 0 exactly when it is free, so `b | b >> 1` has bit 0 set
    /// exactly for the blocked ones (a cold `plan` spent 0.2 ms here one cell at a time).
    pub fn obstacles(&self) -> Grid {
        assert_eq!(
            Some(self.cells.len()),
            self.width.checked_mul(self.height),
            "grid size mismatch"
        );
        let w = self.width;
        let mut g = Grid::empty(w, self.height, self.resolution, self.origin);
        for j in 0..self.height {
            let row = &self.cells[j * w..(j + 1) * w];
            for (word, chunk) in g.row_mut(j).iter_mut().zip(row.chunks(64)) {
                let mut bits = 0u64;
                let mut groups = chunk.chunks_exact(8);
                for (k, group) in groups.by_ref().enumerate() {
                    let x = cell_word(group.try_into().expect("eight cells"));
                    bits |= gather8((x | x >> 1) & 0x0101_0101_0101_0101) << (8 * k);
                }
                let done = chunk.len() / 8 * 8;
                for (k, c) in groups.remainder().iter().enumerate() {
                    bits |= ((*c != Cell::Free) as u64) << (done + k);
                }
                *word = bits;
            }
        }
        g
    }

    /// Counts of (free, occupied, unknown) cells.
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for cell in &self.cells {
            match cell {
                Cell::Free => c.0 += 1,
                Cell::Occupied => c.1 += 1,
                Cell::Unknown => c.2 += 1,
            }
        }
        c
    }
}

/// A binary grid (blocked or free) in the world frame. Everything outside is blocked.
///
/// Rows are bit-packed (64 cells a word, bit `i % 64` of word `i / 64`; padding bits of
/// the last word stay 0), so the grid transforms work on whole words.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    width: usize,
    height: usize,
    resolution: f64,
    origin: Point,
    stride: usize,
    bits: Vec<u64>,
}

impl Grid {
    /// Builds a grid from row-major cells, row 0 at the bottom.
    ///
    /// # Panics
    /// When `blocked.len() != width * height` or the resolution is not positive:
    /// callers construct these from checked inputs.
    pub fn from_parts(
        width: usize,
        height: usize,
        resolution: f64,
        origin: Point,
        blocked: Vec<bool>,
    ) -> Self {
        Self::from_cells(width, height, resolution, origin, &blocked, |b| *b)
    }

    /// The grid of the cells `obstacle` says are blocked (one pass, no `Vec<bool>` between).
    pub(crate) fn from_cells<T>(
        width: usize,
        height: usize,
        resolution: f64,
        origin: Point,
        cells: &[T],
        obstacle: impl Fn(&T) -> bool,
    ) -> Self {
        assert_eq!(
            Some(cells.len()),
            width.checked_mul(height),
            "grid size mismatch"
        );
        let mut g = Self::empty(width, height, resolution, origin);
        for j in 0..height {
            let row = &cells[j * width..(j + 1) * width];
            // A word from each 64 cells at once (no per-cell index into the row): start-up
            // builds two grids of every map cell.
            for (word, chunk) in g.row_mut(j).iter_mut().zip(row.chunks(64)) {
                *word = pack_with(chunk, &obstacle);
            }
        }
        g
    }

    /// The same cells with another origin (the map's own frame for the physics scene).
    pub fn with_origin(&self, origin: Point) -> Grid {
        Grid {
            origin,
            ..self.clone()
        }
    }

    /// An all-free grid of the given size.
    ///
    /// # Panics
    /// When the resolution is not positive or `width / 64 × height` overflows (maps come
    /// from checked loaders, capped at [`crate::map::LoadOptions::max_cells`]).
    pub fn empty(width: usize, height: usize, resolution: f64, origin: Point) -> Self {
        assert!(resolution > 0.0, "resolution must be positive");
        let stride = width.div_ceil(64);
        let words = stride
            .checked_mul(height)
            .expect("grid size overflows usize");
        Grid {
            width,
            height,
            resolution,
            origin,
            stride,
            bits: vec![0; words],
        }
    }

    /// Columns.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Rows.
    pub fn height(&self) -> usize {
        self.height
    }
    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    /// Lower-left corner of the map, metres.
    pub fn origin(&self) -> Point {
        self.origin
    }
    /// Upper-right corner of the map, metres.
    pub fn max_corner(&self) -> Point {
        Point::new(
            self.origin.x + self.width as f64 * self.resolution,
            self.origin.y + self.height as f64 * self.resolution,
        )
    }
    /// Words per packed row.
    pub fn stride(&self) -> usize {
        self.stride
    }
    /// Packed bits of row `j`.
    pub fn row(&self, j: usize) -> &[u64] {
        &self.bits[j * self.stride..(j + 1) * self.stride]
    }
    /// Mutable packed bits of row `j` (padding bits must stay 0).
    pub(crate) fn row_mut(&mut self, j: usize) -> &mut [u64] {
        &mut self.bits[j * self.stride..(j + 1) * self.stride]
    }
    /// All packed rows.
    pub(crate) fn bits_mut(&mut self) -> &mut [u64] {
        &mut self.bits
    }
    /// Clears the padding bits past the last column of every row.
    pub(crate) fn clear_padding(&mut self) {
        let rem = self.width % 64;
        if rem == 0 {
            return;
        }
        let mask = (1u64 << rem) - 1;
        for j in 0..self.height {
            let k = (j + 1) * self.stride - 1;
            self.bits[k] &= mask;
        }
    }
    /// Row-major blocked flags, row 0 at the bottom (unpacked copy).
    pub fn to_bools(&self) -> Vec<bool> {
        let mut out = Vec::with_capacity(self.width * self.height);
        for j in 0..self.height {
            let row = self.row(j);
            out.extend((0..self.width).map(|i| (row[i >> 6] >> (i & 63)) & 1 == 1));
        }
        out
    }

    /// Whether the cell of row-major index `k` (inside the map) is blocked.
    #[inline]
    pub fn is_blocked_index(&self, k: usize) -> bool {
        let (i, j) = (k % self.width, k / self.width);
        (self.bits[j * self.stride + (i >> 6)] >> (i & 63)) & 1 == 1
    }

    /// Whether cell (column `i`, row `j`) is blocked; outside the map is blocked.
    #[inline]
    pub fn blocked_at(&self, i: i64, j: i64) -> bool {
        if i < 0 || j < 0 || i >= self.width as i64 || j >= self.height as i64 {
            return true;
        }
        let (i, j) = (i as usize, j as usize);
        (self.bits[j * self.stride + (i >> 6)] >> (i & 63)) & 1 == 1
    }

    /// Sets a cell inside the map (ignored outside).
    pub fn set(&mut self, i: i64, j: i64, value: bool) {
        if i >= 0 && j >= 0 && (i as usize) < self.width && (j as usize) < self.height {
            let (i, j) = (i as usize, j as usize);
            let w = &mut self.bits[j * self.stride + (i >> 6)];
            if value {
                *w |= 1 << (i & 63);
            } else {
                *w &= !(1 << (i & 63));
            }
        }
    }

    /// Continuous cell coordinates of a world point (cell (i, j) spans [i, i+1) × [j, j+1)).
    #[inline]
    pub fn to_cell_coords(&self, p: &Point) -> (f64, f64) {
        (
            (p.x - self.origin.x) / self.resolution,
            (p.y - self.origin.y) / self.resolution,
        )
    }

    /// Integer cell containing a world point (may lie outside the map).
    #[inline]
    pub fn cell_of(&self, p: &Point) -> (i64, i64) {
        let (u, v) = self.to_cell_coords(p);
        (floor_i64(u), floor_i64(v))
    }

    /// World position of the centre of cell (i, j).
    pub fn cell_center(&self, i: i64, j: i64) -> Point {
        Point::new(
            self.origin.x + (i as f64 + 0.5) * self.resolution,
            self.origin.y + (j as f64 + 0.5) * self.resolution,
        )
    }

    /// Whether the world point lies inside the map rectangle.
    pub fn contains(&self, p: &Point) -> bool {
        let (u, v) = self.to_cell_coords(p);
        u >= 0.0 && v >= 0.0 && u < self.width as f64 && v < self.height as f64
    }

    /// Whether the cell containing `p` is blocked (outside counts as blocked, and so
    /// does a point that is not finite: NaN is never free).
    #[inline]
    pub fn point_blocked(&self, p: &Point) -> bool {
        if !finite(p) {
            return true;
        }
        let (i, j) = self.cell_of(p);
        self.blocked_at(i, j)
    }

    /// Whether every cell the segment `a`–`b` passes through is free.
    ///
    /// A supercover traversal (Amanatides–Woo, with both side cells taken where the
    /// segment crosses a cell corner exactly), so no corner can be clipped.
    ///
    /// A segment with an end that is not finite is not free.
    pub fn segment_free(&self, a: &Point, b: &Point) -> bool {
        if !(finite(a) && finite(b)) {
            return false;
        }
        let (ia, ja) = self.cell_of(a);
        let (ib, jb) = self.cell_of(b);
        // Same or edge-adjacent cells: the segment touches exactly these two.
        if (ia - ib).abs() + (ja - jb).abs() <= 1 {
            return !self.blocked_at(ia, ja) && !self.blocked_at(ib, jb);
        }
        self.first_blocked_on_segment(a, b).is_none()
    }

    /// The first blocked cell along `a`–`b` (as its centre), if any.
    ///
    /// A segment with an end that is not finite is blocked there.
    pub fn first_blocked_on_segment(&self, a: &Point, b: &Point) -> Option<Point> {
        if let Some(p) = [a, b].into_iter().find(|p| !finite(p)) {
            return Some(*p);
        }
        let mut hit = None;
        self.supercover(a, b, |i, j| {
            if self.blocked_at(i, j) {
                hit = Some(self.cell_center(i, j));
                false
            } else {
                true
            }
        });
        hit
    }

    /// Visits every cell the segment touches, in order, until `visit` returns false.
    pub(crate) fn supercover(&self, a: &Point, b: &Point, mut visit: impl FnMut(i64, i64) -> bool) {
        let (u0, v0) = self.to_cell_coords(a);
        let (u1, v1) = self.to_cell_coords(b);
        let (mut i, mut j) = (floor_i64(u0), floor_i64(v0));
        let (ie, je) = (floor_i64(u1), floor_i64(v1));
        if !visit(i, j) {
            return;
        }
        let (du, dv) = (u1 - u0, v1 - v0);
        let sx: i64 = if du > 0.0 { 1 } else { -1 };
        let sy: i64 = if dv > 0.0 { 1 } else { -1 };
        let dtx = if du != 0.0 {
            1.0 / du.abs()
        } else {
            f64::INFINITY
        };
        let dty = if dv != 0.0 {
            1.0 / dv.abs()
        } else {
            f64::INFINITY
        };
        let mut tx = if du > 0.0 {
            (i as f64 + 1.0 - u0) * dtx
        } else if du < 0.0 {
            (u0 - i as f64) * dtx
        } else {
            f64::INFINITY
        };
        let mut ty = if dv > 0.0 {
            (j as f64 + 1.0 - v0) * dty
        } else if dv < 0.0 {
            (v0 - j as f64) * dty
        } else {
            f64::INFINITY
        };
        let max_steps = (ie - i).abs() + (je - j).abs() + 2;
        let mut steps = 0;
        while (i != ie || j != je) && steps < max_steps {
            steps += 1;
            let tmin = tx.min(ty);
            if tmin > 1.0 {
                break;
            }
            if (tx - ty).abs() <= 1e-12 * tmin.max(1.0) {
                // Exactly through a corner: both side cells count.
                if !visit(i + sx, j) || !visit(i, j + sy) {
                    return;
                }
                i += sx;
                j += sy;
                tx += dtx;
                ty += dty;
                steps += 1;
            } else if tx < ty {
                i += sx;
                tx += dtx;
            } else {
                j += sy;
                ty += dty;
            }
            if !visit(i, j) {
                return;
            }
        }
    }

    /// Number of blocked cells.
    pub fn blocked_count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }
}

/// Up to 64 cells as the bits of one word, cell `k` at bit `k` set where `obstacle`
/// says so: eight at a time, their 0/1 bytes gathered into one byte by a multiply
/// (byte `k` of the product's top byte is bit `k`; no carries, as every term lands on
/// its own bit), instead of a shift and an or for every cell.
#[inline]
fn pack_with<T>(cells: &[T], obstacle: &impl Fn(&T) -> bool) -> u64 {
    let mut w = 0u64;
    for (g, group) in cells.chunks(8).enumerate() {
        let mut bytes = [0u8; 8];
        for (b, c) in bytes.iter_mut().zip(group) {
            *b = obstacle(c) as u8;
        }
        w |= gather8(u64::from_le_bytes(bytes)) << (8 * g);
    }
    w
}

/// Eight bytes that are each 0 or 1 as the eight bits of one byte (byte `k` → bit `k`).
#[inline]
fn gather8(x: u64) -> u64 {
    x.wrapping_mul(0x0102_0408_1020_4080) >> 56
}

/// Whether both coordinates of `p` are finite.
#[inline]
fn finite(p: &Point) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_with(blocked: &[(i64, i64)]) -> Grid {
        let mut g = Grid::empty(10, 10, 0.1, Point::new(-0.5, -0.5));
        for &(i, j) in blocked {
            g.set(i, j, true);
        }
        g
    }

    #[test]
    fn frame_lower_left_corner() {
        let g = grid_with(&[]);
        assert_eq!(g.cell_of(&Point::new(-0.5, -0.5)), (0, 0));
        assert_eq!(g.cell_of(&Point::new(-0.45, 0.41)), (0, 9));
        assert!(g.point_blocked(&Point::new(0.51, 0.0)));
        assert!(g.point_blocked(&Point::new(-0.51, 0.0)));
    }

    #[test]
    fn diagonal_through_corner_sees_side_cells() {
        // A diagonal from cell (0,0) centre to (2,2) centre passes exactly through the
        // corners at (1,1) and (2,2); blocking a side cell must be seen.
        let g = grid_with(&[(1, 0)]);
        let a = g.cell_center(0, 0);
        let b = g.cell_center(2, 2);
        assert!(!g.segment_free(&a, &b));
        let free = grid_with(&[(2, 0)]);
        assert!(free.segment_free(&a, &b));
    }

    #[test]
    fn shallow_segment_touches_every_crossed_cell() {
        let g = grid_with(&[(5, 1)]);
        // From (0.05, 0.05) cells to (0.95, 0.15) cells: crosses row 1 around column 5.
        let a = Point::new(-0.5 + 0.05, -0.5 + 0.05);
        let b = Point::new(-0.5 + 0.95, -0.5 + 0.17);
        assert!(!g.segment_free(&a, &b));
    }
}

/// An axis-aligned rectangle in the world frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Lower-left corner.
    pub min: Point,
    /// Upper-right corner.
    pub max: Point,
}

impl Grid {
    /// Covers the blocked cells exactly with few rectangles: runs of blocked cells in each
    /// row, merged with the identical runs of the rows above. O(cells).
    pub fn rectangles(&self) -> Vec<Rect> {
        let (w, h, r) = (self.width, self.height, self.resolution);
        let mut done = Vec::new();
        // Open rectangles keyed by their column run: (i0, i1, first row).
        let mut open: Vec<(usize, usize, usize)> = Vec::new();
        let mut next: Vec<(usize, usize, usize)> = Vec::new();
        let close = |(i0, i1, j0): (usize, usize, usize), j1: usize| Rect {
            min: Point::new(self.origin.x + i0 as f64 * r, self.origin.y + j0 as f64 * r),
            max: Point::new(self.origin.x + i1 as f64 * r, self.origin.y + j1 as f64 * r),
        };
        for j in 0..=h {
            next.clear();
            let mut k = 0; // open is sorted by i0; walk it alongside this row's runs
            let mut i = 0;
            while j < h && i < w {
                if !self.blocked_at(i as i64, j as i64) {
                    i += 1;
                    continue;
                }
                let i0 = i;
                while i < w && self.blocked_at(i as i64, j as i64) {
                    i += 1;
                }
                while k < open.len() && open[k].0 < i0 {
                    done.push(close(open[k], j));
                    k += 1;
                }
                if k < open.len() && open[k].0 == i0 && open[k].1 == i {
                    next.push(open[k]);
                    k += 1;
                } else {
                    next.push((i0, i, j));
                }
            }
            for rect in &open[k..] {
                done.push(close(*rect, j));
            }
            std::mem::swap(&mut open, &mut next);
        }
        done
    }
}

#[cfg(test)]
mod rect_tests {
    use super::*;

    #[test]
    fn rectangles_cover_blocked_cells_exactly() {
        let mut g = Grid::empty(30, 20, 0.1, Point::new(-1.0, 2.0));
        let mut rng = crate::rng::Rng::new(5, 0);
        for _ in 0..200 {
            g.set(rng.below(30) as i64, rng.below(20) as i64, true);
        }
        for j in 3..9 {
            for i in 4..12 {
                g.set(i, j, true);
            }
        }
        let rects = g.rectangles();
        let mut covered = Grid::empty(30, 20, 0.1, Point::new(-1.0, 2.0));
        for r in &rects {
            let (i0, j0) = g.cell_of(&(r.min + crate::geom::Vector::repeat(0.05)));
            let (i1, j1) = g.cell_of(&(r.max - crate::geom::Vector::repeat(0.05)));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    assert!(!covered.blocked_at(i, j), "overlap at ({i},{j})");
                    covered.set(i, j, true);
                }
            }
        }
        assert_eq!(covered, g);
        assert!(rects.len() < g.blocked_count());
    }
}

#[cfg(test)]
mod pack_tests {
    use super::*;

    /// Every one of the 256 byte patterns gathers to its bits.
    #[test]
    fn gather8_is_exact_for_every_pattern() {
        for bits in 0u64..256 {
            let bytes: [u8; 8] = std::array::from_fn(|k| ((bits >> k) & 1) as u8);
            assert_eq!(gather8(u64::from_le_bytes(bytes)), bits);
        }
    }

    /// A map's obstacle grid against cell-by-cell `set`: occupied and unknown blocked,
    /// free not (widths around word and byte-group boundaries).
    #[test]
    fn the_obstacle_grid_blocks_exactly_the_cells_not_free() {
        let mut rng = crate::rng::Rng::new(10, 0);
        for width in [1, 3, 7, 8, 9, 63, 64, 65, 71, 130] {
            let height = 5;
            let cells: Vec<Cell> = (0..width * height)
                .map(|_| [Cell::Free, Cell::Occupied, Cell::Unknown][rng.below(3) as usize])
                .collect();
            let map = OccupancyMap {
                name: "t".into(),
                width,
                height,
                resolution: 0.1,
                origin: Point::new(1.0, -2.0),
                cells: cells.clone(),
            };
            let mut want = Grid::empty(width, height, 0.1, Point::new(1.0, -2.0));
            for (k, c) in cells.iter().enumerate() {
                want.set((k % width) as i64, (k / width) as i64, *c != Cell::Free);
            }
            assert_eq!(map.obstacles(), want, "width {width}");
        }
    }

    /// The packed grids against cell-by-cell `set` (widths around word boundaries).
    #[test]
    fn packed_grids_hold_exactly_the_cells_given() {
        let mut rng = crate::rng::Rng::new(9, 0);
        for width in [1, 5, 63, 64, 65, 127, 128, 130, 200] {
            let height = 7;
            let blocked: Vec<bool> = (0..width * height).map(|_| rng.below(3) == 0).collect();
            let mut want = Grid::empty(width, height, 0.1, Point::new(1.0, -2.0));
            for (k, &b) in blocked.iter().enumerate() {
                want.set((k % width) as i64, (k / width) as i64, b);
            }
            let parts =
                Grid::from_parts(width, height, 0.1, Point::new(1.0, -2.0), blocked.clone());
            let cells =
                Grid::from_cells(width, height, 0.1, Point::new(1.0, -2.0), &blocked, |b| *b);
            for j in 0..height as i64 {
                for i in -1..width as i64 + 1 {
                    assert_eq!(
                        parts.blocked_at(i, j),
                        want.blocked_at(i, j),
                        "{width}: ({i}, {j})"
                    );
                    assert_eq!(
                        cells.blocked_at(i, j),
                        want.blocked_at(i, j),
                        "{width}: ({i}, {j})"
                    );
                }
            }
            assert_eq!(parts.bits, want.bits);
            assert_eq!(cells.bits, want.bits);
        }
    }
}
