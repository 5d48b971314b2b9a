//! Reading and writing ROS map_server worlds (YAML + PGM/PNG) and MovingAI `.map` grids.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::grid::{Cell, Grid, OccupancyMap};
use crate::geom::Point;

/// Errors while loading or writing a map; each names the file and the offending value.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// File concerned.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The YAML is malformed or lacks a required key.
    #[error("{path}: invalid map YAML: {message}")]
    Yaml {
        /// YAML file.
        path: PathBuf,
        /// Parser message.
        message: String,
    },
    /// A YAML value is out of range.
    #[error("{path}: invalid `{field}`: {value}")]
    Field {
        /// YAML file.
        path: PathBuf,
        /// Key name.
        field: &'static str,
        /// What was found.
        value: String,
    },
    /// The image could not be decoded.
    #[error("{path}: cannot decode image: {message}")]
    Image {
        /// Image file.
        path: PathBuf,
        /// Decoder message.
        message: String,
    },
    /// A MovingAI map is malformed.
    #[error("{path}: line {line}: {message}")]
    MovingAi {
        /// Map file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// `negate` may be written as 0/1 or as a boolean.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(untagged)]
enum Flag {
    Bool(bool),
    Int(i64),
}

impl Flag {
    fn is_set(self) -> bool {
        match self {
            Flag::Bool(b) => b,
            Flag::Int(i) => i != 0,
        }
    }
}

/// The map_server YAML keys this crate reads.
#[derive(Deserialize, Debug)]
struct RawMeta {
    image: String,
    resolution: f64,
    origin: Vec<f64>,
    #[serde(default)]
    negate: Option<Flag>,
    occupied_thresh: f64,
    free_thresh: f64,
    #[serde(default)]
    mode: Option<String>,
}

/// Checked map metadata (map_server semantics).
#[derive(Clone, Debug, PartialEq)]
pub struct MapMeta {
    /// Image file, relative to the YAML's folder.
    pub image: String,
    /// Metres per pixel.
    pub resolution: f64,
    /// Lower-left corner of the lower-left pixel, metres.
    pub origin: Point,
    /// Rotation of the image about `origin`, radians (map_server's origin yaw): the world
    /// position of map-frame point q is origin + R(yaw)·(q − origin).
    pub yaw: f64,
    /// Whether dark means free.
    pub negate: bool,
    /// p above this is occupied.
    pub occupied_thresh: f64,
    /// p below this is free.
    pub free_thresh: f64,
    /// `trinary`, `scale` or `raw`.
    pub mode: String,
}

fn check_meta(raw: RawMeta, path: &Path) -> Result<MapMeta, MapError> {
    let field = |field: &'static str, value: String| MapError::Field {
        path: path.to_path_buf(),
        field,
        value,
    };
    if !resolution_ok(raw.resolution) {
        return Err(field("resolution", format!("{:?}", raw.resolution)));
    }
    if raw.origin.len() != 3 || !origin_ok(&raw.origin) {
        return Err(field("origin", format!("{:?}", raw.origin)));
    }
    if !(0.0..=1.0).contains(&raw.occupied_thresh) {
        return Err(field("occupied_thresh", raw.occupied_thresh.to_string()));
    }
    if !(0.0..=1.0).contains(&raw.free_thresh) || raw.free_thresh > raw.occupied_thresh {
        return Err(field("free_thresh", raw.free_thresh.to_string()));
    }
    let mode = raw.mode.unwrap_or_else(|| "trinary".to_string());
    if !matches!(mode.as_str(), "trinary" | "scale" | "raw") {
        return Err(field("mode", mode));
    }
    Ok(MapMeta {
        image: raw.image,
        resolution: raw.resolution,
        origin: Point::new(raw.origin[0], raw.origin[1]),
        yaw: raw.origin[2],
        negate: raw.negate.is_some_and(Flag::is_set),
        occupied_thresh: raw.occupied_thresh,
        free_thresh: raw.free_thresh,
        mode,
    })
}

/// What unknown cells (occupancy −1) are to the planner and the physics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unknown {
    /// Obstacles (the default: nothing is known to be free there).
    #[default]
    Blocked,
    /// Free space (Nav2's planners' `allow_unknown: true`; for SLAM maps whose unexplored
    /// space the user knows to be free).
    Free,
}

crate::params::named_enum!(Unknown {
    "blocked" => Unknown::Blocked,
    "free" => Unknown::Free,
});

/// How occupancy values become the two states the planner sees: a value of at least
/// `lethal_threshold` (0–100) is an obstacle, a lower one is free (the planner has no
/// cost term: Nav2's static layer with `trinary_costmap: true` does the same), an unknown
/// one is what `unknown` says.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadOptions {
    /// Unknown cells. Default blocked.
    pub unknown: Unknown,
    /// Lowest occupancy value (1–100) that blocks. Default 100 (Nav2's
    /// `lethal_cost_threshold`): in `scale` and `raw` maps the values between are free.
    pub lethal_threshold: u8,
    /// Metres per cell of a MovingAI `.map`, which states no scale (YAML maps state
    /// their own). Default [`MOVINGAI_RESOLUTION`]; the plan JSON's `resolution` records it.
    #[serde(skip, default = "movingai_resolution")]
    pub movingai_resolution: f64,
    /// Largest map accepted, in cells, checked against image and MovingAI headers before
    /// anything is allocated. Default [`MAX_CELLS`] (the CLI's `--max-cells`).
    #[serde(skip, default = "default_max_cells")]
    pub max_cells: usize,
    /// Largest text file read whole (map YAML, MovingAI `.map` beyond its cells, `.scen`),
    /// in bytes. Default [`crate::input::MAX_FILE_BYTES`] (the CLI's `--max-file-bytes`).
    #[serde(skip, default = "default_max_file_bytes")]
    pub max_file_bytes: u64,
}

fn default_max_cells() -> usize {
    MAX_CELLS
}

fn default_max_file_bytes() -> u64 {
    crate::input::MAX_FILE_BYTES
}

impl LoadOptions {
    /// The most bytes a map image may have: room for `max_cells` pixels in the widest
    /// encoding map_server reads (16-bit RGBA PNG stored uncompressed, ASCII PGM), plus
    /// headers.
    pub fn max_image_bytes(&self) -> u64 {
        (self.max_cells as u64)
            .saturating_mul(8)
            .saturating_add(1 << 20)
    }
}

/// The default scale of a MovingAI `.map`: 0.05 m per cell, the resolution of the
/// usual ROS SLAM map.
pub const MOVINGAI_RESOLUTION: f64 = 0.05;

fn movingai_resolution() -> f64 {
    MOVINGAI_RESOLUTION
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            unknown: Unknown::Blocked,
            lethal_threshold: 100,
            movingai_resolution: MOVINGAI_RESOLUTION,
            max_cells: MAX_CELLS,
            max_file_bytes: crate::input::MAX_FILE_BYTES,
        }
    }
}

/// The occupancy value (0–100, or `None` for unknown, map_server's −1) of a pixel of
/// grey value `v` and opacity `alpha`, as ROS 2's nav2_map_server computes it:
/// p = (255 − v) / 255 (v / 255 with `negate`); `trinary`: p > occupied_thresh → 100,
/// p < free_thresh → 0, else unknown; `scale`: a pixel that is not opaque is unknown,
/// otherwise as trinary with the band between mapped linearly to
/// round(100 · (p − free_thresh) / (occupied_thresh − free_thresh)); `raw`: v itself when
/// it is 0–100, else unknown (no thresholds, no negation).
pub fn occupancy(v: u8, alpha: u8, meta: &MapMeta) -> Option<u8> {
    if meta.mode == "raw" {
        return (v <= 100).then_some(v);
    }
    if meta.mode == "scale" && alpha < 255 {
        return None;
    }
    let p = if meta.negate {
        v as f64 / 255.0
    } else {
        (255.0 - v as f64) / 255.0
    };
    if p > meta.occupied_thresh {
        Some(100)
    } else if p < meta.free_thresh {
        Some(0)
    } else if meta.mode == "scale" {
        let band = meta.occupied_thresh - meta.free_thresh;
        // A band of zero width holds only p = the threshold: counted occupied.
        let f = if band > 0.0 {
            (p - meta.free_thresh) / band
        } else {
            1.0
        };
        Some((100.0 * f).round().clamp(0.0, 100.0) as u8)
    } else {
        None
    }
}

/// The cell of occupancy value `o` under `opts`.
pub fn cell_of(o: Option<u8>, opts: &LoadOptions) -> Cell {
    match (o, opts.unknown) {
        (None, Unknown::Blocked) => Cell::Unknown,
        (None, Unknown::Free) => Cell::Free,
        (Some(v), _) if v >= opts.lethal_threshold => Cell::Occupied,
        (Some(_), _) => Cell::Free,
    }
}

/// Classifies one opaque pixel value with the default options.
#[cfg(test)]
fn classify(v: u8, meta: &MapMeta) -> Cell {
    cell_of(occupancy(v, 255, meta), &LoadOptions::default())
}

/// Loads a map_server world from its YAML file; the image is read beside it.
pub fn load_world(yaml_path: &Path) -> Result<OccupancyMap, MapError> {
    load_world_with(yaml_path, &LoadOptions::default()).map(|(m, _)| m)
}

/// [`load_world`] with `opts`; also returns the YAML's checked metadata.
pub fn load_world_with(
    yaml_path: &Path,
    opts: &LoadOptions,
) -> Result<(OccupancyMap, MapMeta), MapError> {
    let yaml = crate::input::read_text_capped(yaml_path, opts.max_file_bytes, "--max-file-bytes")
        .map_err(|source| MapError::Io {
        path: yaml_path.to_path_buf(),
        source,
    })?;
    let meta = parse_meta(&yaml, yaml_path)?;
    let dir = yaml_path.parent().unwrap_or_else(|| Path::new("."));
    let image_path = dir.join(&meta.image);
    let bytes = crate::input::read_capped(&image_path, opts.max_image_bytes(), "--max-cells")
        .map_err(|source| MapError::Io {
            path: image_path.clone(),
            source,
        })?;
    let name = yaml_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "world".into());
    let map = decode(&name, &meta, opts, &bytes, &image_path)?;
    Ok((map, meta))
}

/// Parses a world from in-memory YAML text and image bytes (used for the built-in world).
pub fn parse_world(name: &str, yaml: &str, image: &[u8]) -> Result<OccupancyMap, MapError> {
    let path = PathBuf::from(format!("{name}.yaml"));
    let meta = parse_meta(yaml, &path)?;
    decode(
        name,
        &meta,
        &LoadOptions::default(),
        image,
        Path::new(&meta.image),
    )
}

fn parse_meta(yaml: &str, path: &Path) -> Result<MapMeta, MapError> {
    let raw: RawMeta = serde_saphyr::from_str(yaml).map_err(|e| MapError::Yaml {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    check_meta(raw, path)
}

fn decode(
    name: &str,
    meta: &MapMeta,
    opts: &LoadOptions,
    bytes: &[u8],
    image_path: &Path,
) -> Result<OccupancyMap, MapError> {
    let bad = |e: image::ImageError| MapError::Image {
        path: image_path.to_path_buf(),
        message: e.to_string(),
    };
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| bad(e.into()))
    };
    // The header's size is checked against the cell cap before any pixel is decoded.
    let (w, h) = reader()?.into_dimensions().map_err(bad)?;
    if (w as usize).saturating_mul(h as usize) > opts.max_cells {
        return Err(MapError::Image {
            path: image_path.to_path_buf(),
            message: format!(
                "{w} × {h} pixels is more than the limit of {} cells (--max-cells)",
                opts.max_cells
            ),
        });
    }
    let img = reader()?.decode().map_err(bad)?;
    let (width, height) = (img.width() as usize, img.height() as usize);
    if width == 0 || height == 0 {
        return Err(MapError::Image {
            path: image_path.to_path_buf(),
            message: "empty image".into(),
        });
    }
    if width.saturating_mul(height) > opts.max_cells {
        return Err(MapError::Image {
            path: image_path.to_path_buf(),
            message: format!(
                "{width} × {height} pixels is more than the limit of {} cells (--max-cells)",
                opts.max_cells
            ),
        });
    }
    // map_server averages the colour channels (grey images pass through unchanged) and
    // reads the alpha channel (opaque where the image has none; scale mode uses it).
    let (values, alpha): (Vec<u8>, Vec<u8>) = if img.color().has_color() {
        img.to_rgba8()
            .pixels()
            .map(|p| (((p[0] as u16 + p[1] as u16 + p[2] as u16) / 3) as u8, p[3]))
            .unzip()
    } else {
        img.to_luma_alpha8().pixels().map(|p| (p[0], p[1])).unzip()
    };
    let mut cells = vec![Cell::Unknown; width * height];
    for r in 0..height {
        let j = height - 1 - r; // image row 0 is the top
        for i in 0..width {
            let k = r * width + i;
            cells[j * width + i] = cell_of(occupancy(values[k], alpha[k], meta), opts);
        }
    }
    Ok(OccupancyMap {
        name: name.to_string(),
        width,
        height,
        resolution: meta.resolution,
        origin: meta.origin,
        cells,
    })
}

/// The most cells a map may have (10⁸: a 500 m × 500 m map at 5 cm), checked before
/// anything is allocated.
pub const MAX_CELLS: usize = 100_000_000;

/// Cell sizes outside this range (metres) are refused: below 0.1 mm a robot footprint
/// spans billions of cells, above 1 km a single cell swallows any robot.
pub const RESOLUTION_RANGE: std::ops::RangeInclusive<f64> = 1e-4..=1e3;

/// Map origins farther than this (metres, each axis) are refused; UTM-style origins
/// (≈ 10⁷ m) stay well inside, while values whose f64 spacing reaches a cell are out.
pub const MAX_ORIGIN: f64 = 1e9;

/// Whether `resolution` is a usable cell size (finite and inside [`RESOLUTION_RANGE`]).
pub fn resolution_ok(resolution: f64) -> bool {
    RESOLUTION_RANGE.contains(&resolution)
}

/// Whether every origin coordinate is finite and within [`MAX_ORIGIN`].
pub fn origin_ok(origin: &[f64]) -> bool {
    origin
        .iter()
        .all(|v| v.is_finite() && v.abs() <= MAX_ORIGIN)
}

/// A grid as binary PGM (P5): 0 = blocked, 255 = free, image row 0 at the top (the map
/// frame's convention), with a comment line `# resolution R origin X Y` in metres. For
/// peers that plan or measure on exactly our cells (the benchmark scripts read it).
pub fn grid_pgm(grid: &Grid) -> Vec<u8> {
    let (w, h) = (grid.width(), grid.height());
    let o = grid.origin();
    let mut out = format!(
        "P5\n# resolution {} origin {} {}\n{w} {h}\n255\n",
        grid.resolution(),
        o.x,
        o.y
    )
    .into_bytes();
    out.reserve(w * h);
    for r in 0..h {
        let j = (h - 1 - r) as i64;
        out.extend((0..w as i64).map(|i| if grid.blocked_at(i, j) { 0u8 } else { 255 }));
    }
    out
}

/// Writes a map as `<dir>/<name>.yaml` + `<dir>/<name>.png` (free 254, occupied 0),
/// each through a temporary file and a rename so no half-written file is left.
pub fn write_world(map: &OccupancyMap, dir: &Path) -> Result<PathBuf, MapError> {
    let png_name = format!("{}.png", map.name);
    let mut img = image::GrayImage::new(map.width as u32, map.height as u32);
    for j in 0..map.height {
        let r = map.height - 1 - j;
        for i in 0..map.width {
            let v = match map.cells[j * map.width + i] {
                Cell::Free => 254,
                Cell::Occupied => 0,
                Cell::Unknown => 205,
            };
            img.put_pixel(i as u32, r as u32, image::Luma([v]));
        }
    }
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| MapError::Image {
            path: dir.join(&png_name),
            message: e.to_string(),
        })?;
    let yaml = format!(
        "image: {png_name}\nmode: trinary\nresolution: {}\norigin: [{}, {}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        map.resolution, map.origin.x, map.origin.y
    );
    let io = |path: PathBuf| move |source| MapError::Io { path, source };
    crate::output::write_atomic(&dir.join(&png_name), &png).map_err(io(dir.join(&png_name)))?;
    let yaml_path = dir.join(format!("{}.yaml", map.name));
    crate::output::write_atomic(&yaml_path, yaml.as_bytes()).map_err(io(yaml_path.clone()))?;
    Ok(yaml_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta(negate: bool) -> MapMeta {
        MapMeta {
            image: "x.png".into(),
            resolution: 0.05,
            origin: Point::origin(),
            yaw: 0.0,
            negate,
            occupied_thresh: 0.65,
            free_thresh: 0.196,
            mode: "trinary".into(),
        }
    }

    #[test]
    fn map_server_thresholds() {
        let m = meta(false);
        assert_eq!(classify(254, &m), Cell::Free);
        assert_eq!(classify(205, &m), Cell::Unknown);
        assert_eq!(classify(0, &m), Cell::Occupied);
        // p = (255 - 89) / 255 = 0.651 > 0.65
        assert_eq!(classify(89, &m), Cell::Occupied);
        assert_eq!(classify(90, &m), Cell::Unknown);
        assert_eq!(classify(0, &meta(true)), Cell::Free);
    }

    #[test]
    fn origin_yaw_is_kept() {
        let yaml = "image: a.png\nresolution: 0.05\norigin: [1, 2, 0.5]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let meta = parse_meta(yaml, Path::new("w.yaml")).unwrap();
        assert_eq!((meta.origin, meta.yaw), (Point::new(1.0, 2.0), 0.5));
    }

    #[test]
    fn image_is_flipped_on_load() {
        let mut img = image::GrayImage::from_pixel(3, 2, image::Luma([254]));
        img.put_pixel(0, 0, image::Luma([0])); // top-left pixel
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        let yaml = "image: a.png\nresolution: 0.5\norigin: [-1.0, 2.0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let map = parse_world("w", yaml, &png).unwrap();
        let g = map.obstacles();
        // The top-left pixel is cell (0, 1): world x in [-1, -0.5), y in [2.5, 3).
        assert!(g.point_blocked(&Point::new(-0.9, 2.9)));
        assert!(!g.point_blocked(&Point::new(-0.9, 2.1)));
    }
}
