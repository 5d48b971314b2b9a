//! Morphology on grids: square dilation (bit-parallel, cost independent of the element)
//! and the exact Euclidean distance transform. Here, inside `map`, because both work on
//! the packed cells; `inflate` and the distance field call them with metres converted.

use super::grid::Grid;

/// Square dilation by `r` cells each side (element width 2r + 1).
///
/// Bit-parallel and separable: along rows, a window of 2r + 1 bits is the OR of two
/// overlapping power-of-two windows built by doubling shifts (van Herk / Gil-Werman in
/// log₂ steps); along columns the same doubling ORs whole packed rows. Cost
/// O(cells / 64 · log r). The outside counts as obstacle, so a band of r cells along the
/// map edge is blocked.
pub fn dilate_square(grid: &Grid, r: usize) -> Grid {
    let (w, h) = (grid.width(), grid.height());
    let mut out = grid.clone();
    if r == 0 || w == 0 || h == 0 {
        return out;
    }
    // A half-width past the map's size blocks every cell (the edge band covers it), so
    // clamping changes nothing and keeps `2r + 1` and the doubling loops from overflowing.
    let r = r.min(w.max(h));
    let len = 2 * r + 1;
    let stride = grid.stride();
    let mut a = vec![0u64; stride];
    for j in 0..h {
        window_row(grid.row(j), len, &mut a);
        // Centre the window: cell i takes the window that starts at i - r.
        shift_up(&a, r, out.row_mut(j));
    }
    out.clear_padding();
    window_columns(&mut out, len, r);
    block_edges(&mut out, r);
    out
}

/// `dst[i] = src[i - k]` on a packed bit row (bits shifted toward higher indices).
fn shift_up(src: &[u64], k: usize, dst: &mut [u64]) {
    let (words, bits) = (k / 64, k % 64);
    for t in (0..dst.len()).rev() {
        let hi = if t >= words { src[t - words] } else { 0 };
        let lo = if t > words { src[t - words - 1] } else { 0 };
        dst[t] = if bits == 0 {
            hi
        } else {
            (hi << bits) | (lo >> (64 - bits))
        };
    }
}

/// `row[i] |= row[i + k]` in place on a packed bit row (bits shifted toward lower
/// indices). Ascending words read only words not yet written, so no copy is needed.
fn or_shift_down(row: &mut [u64], k: usize) {
    let (words, bits) = (k / 64, k % 64);
    let n = row.len();
    if words >= n {
        return;
    }
    for t in 0..n - words {
        let lo = row[t + words];
        let hi = if t + words + 1 < n {
            row[t + words + 1]
        } else {
            0
        };
        row[t] |= if bits == 0 {
            lo
        } else {
            (lo >> bits) | (hi << (64 - bits))
        };
    }
}

/// `a[i] = OR of row[i .. i + len]` by doubling windows.
fn window_row(row: &[u64], len: usize, a: &mut [u64]) {
    a.copy_from_slice(row);
    let mut m = 1;
    while m * 2 <= len {
        or_shift_down(a, m);
        m *= 2;
    }
    if m < len {
        or_shift_down(a, len - m);
    }
}

/// Column pass: row j becomes the OR of rows j − r ..= j + r (rows past the edges empty).
fn window_columns(g: &mut Grid, len: usize, r: usize) {
    let (h, stride) = (g.height(), g.stride());
    let bits = g.bits_mut();
    // After the doubling, row j holds the OR of rows j .. j + m. In place: ascending rows
    // read only rows below them in the loop, not yet written.
    let or_rows = |bits: &mut [u64], k: usize| {
        for j in 0..h.saturating_sub(k) {
            let (d, s) = bits[j * stride..].split_at_mut(k * stride);
            for (x, y) in d[..stride].iter_mut().zip(&s[..stride]) {
                *x |= *y;
            }
        }
    };
    let mut m = 1;
    while m * 2 <= len {
        or_rows(bits, m);
        m *= 2;
    }
    if m < len {
        or_rows(bits, len - m);
    }
    // Centre: row j takes the window starting at row j − r.
    for j in (0..h).rev() {
        if j >= r {
            bits.copy_within((j - r) * stride..(j - r + 1) * stride, j * stride);
        }
    }
}

/// Blocks every cell within `r` of the map edge (the outside is obstacle).
fn block_edges(g: &mut Grid, r: usize) {
    let (w, h) = (g.width(), g.height());
    let set_cols = |g: &mut Grid, j: usize, cols: std::ops::Range<usize>| {
        for i in cols {
            g.set(i as i64, j as i64, true);
        }
    };
    for j in 0..h {
        if j < r || j + r >= h {
            set_cols(g, j, 0..w);
        } else {
            // Only the two side bands; the interior of the row is untouched.
            set_cols(g, j, 0..r.min(w));
            set_cols(g, j, w.saturating_sub(r)..w);
        }
    }
}

/// Disc dilation: cells whose centre lies within `r_cells` of an obstacle cell centre
/// (or of the ring of cells just outside the map).
///
/// The disc is a stack of horizontal runs: row offset dy reaches ⌊√(r² − dy²)⌋ cells
/// each side, so the result is the OR, over dy, of the rows dy away dilated along the row
/// by that half-width (bit-parallel windows as in [`dilate_square`]). Cost
/// O(cells / 64 · r · log r) — no distance transform needed.
pub fn dilate_disc(grid: &Grid, r_cells: f64) -> Grid {
    let (w, h) = (grid.width(), grid.height());
    let mut out = Grid::empty(w, h, grid.resolution(), grid.origin());
    if w == 0 || h == 0 {
        return out;
    }
    // The same tolerance as a squared-distance test d² ≤ r² + 1e-9 on whole cells.
    let r2 = r_cells * r_cells + 1e-9;
    // Past the map's size every cell is within reach of the outside ring anyway.
    let reach = |x: f64| {
        let mut k = x.max(0.0).sqrt().floor() as usize;
        while ((k + 1) * (k + 1)) as f64 <= x {
            k += 1;
        }
        while k > 0 && (k * k) as f64 > x {
            k -= 1;
        }
        k
    };
    let rmax = reach(r2).min(w.max(h) + 1);
    let stride = grid.stride();
    let mut runs = vec![0u64; h * stride];
    let mut a = vec![0u64; stride];
    let mut built = usize::MAX;
    for dy in 0..=rmax {
        let hw = reach(r2 - (dy * dy) as f64).min(w);
        if hw != built {
            for j in 0..h {
                let run = &mut runs[j * stride..(j + 1) * stride];
                window_row(grid.row(j), 2 * hw + 1, &mut a);
                shift_up(&a, hw, run);
                // The outside columns −1 and w reach hw cells into the row.
                set_bits(run, 0..hw);
                set_bits(run, w - hw..w);
            }
            built = hw;
        }
        for j in 0..h {
            for src in [j + dy, j.wrapping_sub(dy)] {
                if src < h {
                    let row = out.row_mut(j);
                    for (x, y) in row.iter_mut().zip(&runs[src * stride..(src + 1) * stride]) {
                        *x |= *y;
                    }
                }
            }
        }
    }
    // The outside rows −1 and h cover every column within rmax rows of the edge.
    let full = |j: usize, out: &mut Grid| set_bits(out.row_mut(j), 0..w);
    for j in 0..rmax.min(h) {
        full(j, &mut out);
        full(h - 1 - j, &mut out);
    }
    out.clear_padding();
    out
}

/// Sets bits `range` of a packed row.
fn set_bits(row: &mut [u64], range: std::ops::Range<usize>) {
    for i in range {
        row[i >> 6] |= 1 << (i & 63);
    }
}

/// Exact squared Euclidean distance (in cells, centre to centre) from every cell to the
/// nearest blocked cell, the ring of cells just outside the map counting as blocked.
///
/// Meijster-style: the column phase is two sequential row sweeps (cache-friendly, no
/// parabolas needed for a binary image); the row phase is Felzenszwalb–Huttenlocher's
/// lower envelope of parabolas on each row, padded with the outside cells.
pub fn squared_distance_cells(grid: &Grid) -> Vec<f64> {
    let (w, h) = (grid.width(), grid.height());
    let mut out = vec![0.0; w * h];
    if w == 0 || h == 0 {
        return out;
    }
    // Column phase, in blocks of columns (independent, so spread over the thread pool with
    // the `parallel` feature; the same numbers either way).
    let starts: Vec<usize> = (0..w).step_by(COLUMN_BLOCK).collect();
    #[cfg(feature = "parallel")]
    let blocks: Vec<Vec<u32>> = {
        use rayon::prelude::*;
        starts
            .par_iter()
            .map(|&i0| column_block(grid, i0))
            .collect()
    };
    #[cfg(not(feature = "parallel"))]
    let blocks: Vec<Vec<u32>> = starts.iter().map(|&i0| column_block(grid, i0)).collect();
    // Row phase on padded rows: index 0 and w + 1 are the outside (distance 0). Rows are
    // independent too; each has its own scratch.
    let row = |(f, buf): &mut (Vec<i64>, Edt1d), (j, o): (usize, &mut [f64])| {
        for (b, g) in blocks.iter().enumerate() {
            let i0 = b * COLUMN_BLOCK;
            let bw = g.len() / h;
            for (x, &d) in f[i0 + 1..i0 + 1 + bw]
                .iter_mut()
                .zip(&g[j * bw..(j + 1) * bw])
            {
                *x = d as i64 * d as i64;
            }
        }
        buf.transform(f, o);
    };
    let scratch = || (vec![0i64; w + 2], Edt1d::new(w + 2));
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        out.par_chunks_mut(w)
            .enumerate()
            .with_min_len(64)
            .for_each_init(scratch, row);
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut s = scratch();
        out.chunks_mut(w).enumerate().for_each(|r| row(&mut s, r));
    }
    out
}

/// Columns per block of the distance transform's column phase.
const COLUMN_BLOCK: usize = 256;

/// Vertical distance to the nearest blocked cell (rows −1 and h blocked) for the columns
/// `i0 ..` of one block, row-major within the block: two sequential row sweeps.
fn column_block(grid: &Grid, i0: usize) -> Vec<u32> {
    let (w, h) = (grid.width(), grid.height());
    let bw = COLUMN_BLOCK.min(w - i0);
    let mut g = vec![0u32; bw * h];
    for j in 0..h {
        let row = grid.row(j);
        for c in 0..bw {
            let i = i0 + c;
            let blocked = (row[i >> 6] >> (i & 63)) & 1 == 1;
            g[j * bw + c] = if blocked {
                0
            } else if j == 0 {
                1
            } else {
                g[(j - 1) * bw + c] + 1
            };
        }
    }
    // The last row: the outside row h is blocked.
    for v in &mut g[(h - 1) * bw..] {
        *v = (*v).min(1);
    }
    for j in (0..h.saturating_sub(1)).rev() {
        let (cur, below) = g[j * bw..(j + 2) * bw].split_at_mut(bw);
        for (v, &b) in cur.iter_mut().zip(below.iter()) {
            *v = (*v).min(b + 1);
        }
    }
    g
}

/// Scratch space for the 1-D lower-envelope transform of Felzenszwalb & Huttenlocher, in
/// integers: the envelope's breakpoints are kept as fractions and compared by cross
/// multiplication, so there is no division and no rounding.
struct Edt1d {
    v: Vec<usize>,
    /// Breakpoint k is zn[k] / zd[k] (zd > 0); breakpoint 0 is −∞.
    zn: Vec<i64>,
    zd: Vec<i64>,
}

impl Edt1d {
    fn new(n: usize) -> Self {
        Edt1d {
            v: vec![0; n],
            zn: vec![0; n],
            zd: vec![1; n],
        }
    }

    /// `out[q − 1] = min over p of (q − p)² + f[p]` for q = 1 ..= n − 2 (the padded
    /// ends are the outside and are not written).
    fn transform(&mut self, f: &[i64], out: &mut [f64]) {
        let n = f.len();
        let (v, zn, zd) = (&mut self.v, &mut self.zn, &mut self.zd);
        let mut k = 0usize;
        v[0] = 0;
        for q in 1..n {
            let fq = f[q] + (q * q) as i64;
            loop {
                let p = v[k];
                // The parabolas of p and q cross at num / den.
                let num = fq - (f[p] + (p * p) as i64);
                let den = 2 * (q - p) as i64;
                if k > 0 && (num as i128) * (zd[k] as i128) <= (zn[k] as i128) * (den as i128) {
                    k -= 1;
                } else {
                    k += 1;
                    v[k] = q;
                    zn[k] = num;
                    zd[k] = den;
                    break;
                }
            }
        }
        let last = k;
        k = 0;
        for (q, o) in (1..n - 1).zip(out.iter_mut()) {
            while k < last && (zn[k + 1] as i128) < (q as i128) * (zd[k + 1] as i128) {
                k += 1;
            }
            let p = v[k];
            let dx = q as i64 - p as i64;
            *o = (dx * dx + f[p]) as f64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point;

    fn dot_grid() -> Grid {
        let mut g = Grid::empty(41, 41, 0.02, Point::origin());
        g.set(20, 20, true);
        g
    }

    #[test]
    fn square_matches_brute_force() {
        let g = dot_grid();
        let out = dilate_square(&g, 7);
        for j in 0..41i64 {
            for i in 0..41i64 {
                let near_dot = (i - 20).abs() <= 7 && (j - 20).abs() <= 7;
                let near_edge = i < 7 || j < 7 || i > 33 || j > 33;
                assert_eq!(out.blocked_at(i, j), near_dot || near_edge, "({i},{j})");
            }
        }
    }

    #[test]
    fn square_matches_brute_force_across_words() {
        let (w, h) = (150usize, 70usize);
        let mut g = Grid::empty(w, h, 0.02, Point::origin());
        let mut rng = crate::rng::Rng::new(8, 0);
        for _ in 0..40 {
            g.set(rng.below(w as u64) as i64, rng.below(h as u64) as i64, true);
        }
        for r in [0usize, 1, 7, 25, 64, 70] {
            let out = dilate_square(&g, r);
            for j in 0..h as i64 {
                for i in 0..w as i64 {
                    let r = r as i64;
                    let mut expect = false;
                    for jj in j - r..=j + r {
                        for ii in i - r..=i + r {
                            expect |= g.blocked_at(ii, jj);
                        }
                    }
                    assert_eq!(out.blocked_at(i, j), expect, "r {r} at ({i},{j})");
                }
            }
            assert_eq!(
                out,
                Grid::from_parts(w, h, 0.02, Point::origin(), out.to_bools()),
                "padding bits stay clear"
            );
        }
    }

    #[test]
    fn edt_matches_brute_force() {
        let mut g = Grid::empty(30, 20, 0.1, Point::origin());
        for &(i, j) in &[(3, 4), (17, 11), (25, 2), (10, 15)] {
            g.set(i, j, true);
        }
        let d2 = squared_distance_cells(&g);
        for j in 0..20i64 {
            for i in 0..30i64 {
                let mut best = f64::INFINITY;
                for jj in -1..=20i64 {
                    for ii in -1..=30i64 {
                        if g.blocked_at(ii, jj) {
                            let d = ((ii - i).pow(2) + (jj - j).pow(2)) as f64;
                            best = best.min(d);
                        }
                    }
                }
                assert_eq!(d2[(j * 30 + i) as usize], best, "({i},{j})");
            }
        }
    }

    #[test]
    fn disc_is_round() {
        let g = dot_grid();
        let out = dilate_disc(&g, 5.0);
        assert!(out.blocked_at(25, 20));
        assert!(out.blocked_at(23, 24)); // 3² + 4² = 25
        assert!(!out.blocked_at(24, 24)); // 32 > 25
    }
    #[test]
    fn disc_matches_brute_force() {
        // Scattered obstacles over several 64-cell words; radii with and without whole
        // half-widths, one past the map's size. Oracle: the definition, cell by cell.
        let (w, h) = (150usize, 41usize);
        let mut g = Grid::empty(w, h, 0.1, Point::origin());
        let mut x = 12345u64;
        for _ in 0..40 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            g.set(
                ((x >> 33) % w as u64) as i64,
                ((x >> 13) % h as u64) as i64,
                true,
            );
        }
        for r in [0.0, 1.0, 2.5, 5.0, 7.3, 12.0, 200.0] {
            let out = dilate_disc(&g, r);
            for j in 0..h as i64 {
                for i in 0..w as i64 {
                    let mut hit = false;
                    for jj in -1..=h as i64 {
                        for ii in -1..=w as i64 {
                            if g.blocked_at(ii, jj)
                                && (((ii - i).pow(2) + (jj - j).pow(2)) as f64) <= r * r + 1e-9
                            {
                                hit = true;
                            }
                        }
                    }
                    assert_eq!(out.blocked_at(i, j), hit, "r {r} at ({i},{j})");
                }
            }
            for j in 0..h {
                assert_eq!(out.row(j)[w / 64] >> (w % 64), 0, "padding bits stay clear");
            }
        }
    }
    #[test]
    fn edt_matches_brute_force_across_column_blocks() {
        // Wider than one column block, obstacles on both sides of the block seams.
        let (w, h) = (2 * COLUMN_BLOCK + 37, 23usize);
        let mut g = Grid::empty(w, h, 0.1, Point::origin());
        let cells: Vec<(i64, i64)> = [(3, 4), (255, 11), (256, 2), (300, 20), (511, 0), (530, 17)]
            .into_iter()
            .collect();
        for &(i, j) in &cells {
            g.set(i, j, true);
        }
        let d2 = squared_distance_cells(&g);
        for j in 0..h as i64 {
            for i in 0..w as i64 {
                // The outside ring is as near as the nearest edge.
                let edge = (i + 1)
                    .min(w as i64 - i)
                    .min(j + 1)
                    .min(h as i64 - j)
                    .pow(2);
                let best = cells
                    .iter()
                    .map(|&(a, b)| (a - i).pow(2) + (b - j).pow(2))
                    .fold(edge, i64::min);
                assert_eq!(d2[j as usize * w + i as usize], best as f64, "({i},{j})");
            }
        }
    }
}
