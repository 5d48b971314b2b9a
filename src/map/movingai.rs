//! MovingAI grid benchmark files (Sturtevant, "Benchmarks for Grid-Based Pathfinding",
//! 2012): `.map` grids and `.scen` problem lists. Columns and rows count from the
//! top-left; here they become world metres like every other map.

use std::path::Path;

use super::grid::{Cell, OccupancyMap};
use super::io::{resolution_ok, LoadOptions, MapError, MAX_CELLS};
use crate::geom::Point;

/// Loads a MovingAI `.map` grid: `.`, `G` and `S` are free; everything else is blocked.
/// MovingAI maps carry no scale, so the resolution is given; the origin is (0, 0).
pub fn load_movingai(path: &Path, resolution: f64) -> Result<OccupancyMap, MapError> {
    let opts = LoadOptions {
        movingai_resolution: resolution,
        ..LoadOptions::default()
    };
    load_movingai_with(path, &opts)
}

/// [`load_movingai`] at `opts.movingai_resolution`, with its caps: the file may hold the
/// cells of `opts.max_cells` with a newline a cell, plus `opts.max_file_bytes`.
pub fn load_movingai_with(path: &Path, opts: &LoadOptions) -> Result<OccupancyMap, MapError> {
    let cap = (opts.max_cells as u64)
        .saturating_mul(2)
        .saturating_add(opts.max_file_bytes);
    let text = crate::input::read_text_capped(path, cap, "--max-cells").map_err(|source| {
        MapError::Io {
            path: path.to_path_buf(),
            source,
        }
    })?;
    parse_movingai_with(path, &text, opts.movingai_resolution, opts.max_cells)
}

/// Parses the text of a MovingAI `.map` (`path` names it in errors and gives the map
/// its name), at most [`MAX_CELLS`] cells.
pub fn parse_movingai(path: &Path, text: &str, resolution: f64) -> Result<OccupancyMap, MapError> {
    parse_movingai_with(path, text, resolution, MAX_CELLS)
}

/// The `.map` header up to its `map` line: width and height (non-zero).
fn read_header<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    bad: &dyn Fn(usize, String) -> MapError,
) -> Result<(usize, usize), MapError> {
    let (mut width, mut height) = (0usize, 0usize);
    for (n, line) in lines {
        let line = line.trim_end_matches('\r');
        let mut parts = line.split_whitespace();
        match (parts.next(), parts.next()) {
            (Some("width"), Some(v)) => width = v.parse().map_err(|_| bad(n + 1, line.into()))?,
            (Some("height"), Some(v)) => height = v.parse().map_err(|_| bad(n + 1, line.into()))?,
            (Some("map"), None) => break,
            _ => {}
        }
    }
    if width == 0 || height == 0 {
        return Err(bad(1, "missing width/height header".into()));
    }
    Ok((width, height))
}

/// [`parse_movingai`] with a cell cap of `max_cells`.
pub fn parse_movingai_with(
    path: &Path,
    text: &str,
    resolution: f64,
    max_cells: usize,
) -> Result<OccupancyMap, MapError> {
    if !resolution_ok(resolution) {
        return Err(MapError::Field {
            path: path.to_path_buf(),
            field: "resolution",
            value: format!("{resolution:?}"),
        });
    }
    let bad = |line: usize, message: String| MapError::MovingAi {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    let (width, height) = read_header(&mut lines, &bad)?;
    // Checked before allocating: the rows must be in the file, one byte per cell at least.
    let cells_n = width
        .checked_mul(height)
        .filter(|&n| n <= max_cells)
        .ok_or_else(|| {
            bad(
                1,
                format!(
                    "{width} × {height} cells is more than the limit of {max_cells} (--max-cells)"
                ),
            )
        })?;
    if cells_n > text.len() {
        return Err(bad(
            1,
            format!(
                "the header declares {width} × {height} cells but the file holds only {} bytes",
                text.len()
            ),
        ));
    }
    let mut cells = vec![Cell::Occupied; cells_n];
    let mut r = 0;
    for (n, line) in lines {
        let line = line.trim_end_matches('\r');
        if line.is_empty() {
            continue;
        }
        if r >= height || line.len() != width {
            return Err(bad(
                n + 1,
                format!("row {r} has {} columns, expected {width}", line.len()),
            ));
        }
        let j = height - 1 - r;
        for (i, ch) in line.bytes().enumerate() {
            if matches!(ch, b'.' | b'G' | b'S') {
                cells[j * width + i] = Cell::Free;
            }
        }
        r += 1;
    }
    if r != height {
        return Err(bad(0, format!("{r} rows, expected {height}")));
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(OccupancyMap {
        name,
        width,
        height,
        resolution,
        origin: Point::origin(),
        cells,
    })
}

/// One problem of a MovingAI `.scen` file, as written there (cells, top-left origin).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ScenProblem {
    /// Difficulty bucket (optimal length ÷ 4, by the benchmark's convention).
    pub bucket: u32,
    /// The map file the problem is for, as named in the `.scen`.
    pub map: String,
    /// Map width and height the problem was made for, cells.
    pub size: [usize; 2],
    /// Start column and row, counted from the top-left.
    pub start: [usize; 2],
    /// Goal column and row, counted from the top-left.
    pub goal: [usize; 2],
    /// Optimal octile length, cells.
    pub optimal: f64,
}

impl ScenProblem {
    /// Start and goal in the world frame of the map read by [`parse_movingai`] at
    /// `resolution` (cell centres; row 0 of the file is the top of the map).
    pub fn endpoints(&self, resolution: f64) -> (Point, Point) {
        let h = self.size[1] as f64;
        let at = |[c, r]: [usize; 2]| {
            Point::new(
                (c as f64 + 0.5) * resolution,
                (h - r as f64 - 0.5) * resolution,
            )
        };
        (at(self.start), at(self.goal))
    }
}

/// Reads a MovingAI `.scen` file.
pub fn load_scen(path: &Path) -> Result<Vec<ScenProblem>, MapError> {
    load_scen_with(path, &LoadOptions::default())
}

/// [`load_scen`] with its size cap, `opts.max_file_bytes`.
pub fn load_scen_with(path: &Path, opts: &LoadOptions) -> Result<Vec<ScenProblem>, MapError> {
    let text = crate::input::read_text_capped(path, opts.max_file_bytes, "--max-file-bytes")
        .map_err(|source| MapError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    parse_scen(path, &text)
}

/// Parses a `.scen`: an optional `version` line, then one problem per line — bucket,
/// map, map width, map height, start column, start row, goal column, goal row, optimal
/// length — separated by tabs (spaces accepted). Endpoints must lie on the stated map
/// size; `path` names the file in errors.
pub fn parse_scen(path: &Path, text: &str) -> Result<Vec<ScenProblem>, MapError> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || (n == 0 && line.starts_with("version")) {
            continue;
        }
        let bad = |message: String| MapError::MovingAi {
            path: path.to_path_buf(),
            line: n + 1,
            message,
        };
        out.push(scen_line(line).map_err(bad)?);
    }
    if out.is_empty() {
        return Err(MapError::MovingAi {
            path: path.to_path_buf(),
            line: 0,
            message: "no problems".into(),
        });
    }
    Ok(out)
}

fn scen_line(line: &str) -> Result<ScenProblem, String> {
    let f: Vec<&str> = if line.contains('\t') {
        line.split('\t').map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    };
    if f.len() != 9 {
        return Err(format!("expected 9 fields, got {}: `{line}`", f.len()));
    }
    let int = |k: usize, what: &str| -> Result<usize, String> {
        f[k].parse()
            .map_err(|_| format!("bad {what} `{}` in `{line}`", f[k]))
    };
    let p = ScenProblem {
        bucket: f[0]
            .parse()
            .map_err(|_| format!("bad bucket `{}` in `{line}`", f[0]))?,
        map: f[1].to_string(),
        size: [int(2, "width")?, int(3, "height")?],
        start: [int(4, "start column")?, int(5, "start row")?],
        goal: [int(6, "goal column")?, int(7, "goal row")?],
        optimal: f[8]
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| format!("bad optimal length `{}` in `{line}`", f[8]))?,
    };
    for (name, [c, r]) in [("start", p.start), ("goal", p.goal)] {
        if c >= p.size[0] || r >= p.size[1] {
            return Err(format!(
                "{name} ({c}, {r}) is outside the {} × {} map",
                p.size[0], p.size[1]
            ));
        }
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scen_lines_and_frames() {
        let text = "version 1\n0\tmaps/a.map\t4\t3\t0\t0\t3\t2\t3.41421356\n";
        let p = parse_scen(Path::new("a.scen"), text).unwrap();
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].start, [0, 0]);
        assert_eq!(p[0].goal, [3, 2]);
        // Column 0, row 0 is the top-left cell: centre (0.05, 0.25) on a 3-row map at
        // 0.1 m; column 3, row 2 the bottom-right (0.35, 0.05).
        let (s, g) = p[0].endpoints(0.1);
        assert!((s.x - 0.05).abs() < 1e-12 && (s.y - 0.25).abs() < 1e-12);
        assert!((g.x - 0.35).abs() < 1e-12 && (g.y - 0.05).abs() < 1e-12);
        for bad in [
            "0\ta.map\t4\t3\t4\t0\t3\t2\t1\n",
            "0\ta.map\t4\t3\t0\t0\t3\t2\tnan\n",
            "0\ta.map\t4\t3\t0\t0\t3\n",
            "version 1\n",
        ] {
            assert!(parse_scen(Path::new("b.scen"), bad).is_err(), "{bad}");
        }
    }
}
