//! ROS 2 bags in and out: the map a Nav2 stack recorded on `/map`
//! (`nav_msgs/msg/OccupancyGrid`), the paths its planner published on `/plan`
//! (`nav_msgs/msg/Path`), and every simulated run written back as a rosbag2 folder
//! (`metadata.yaml` + one MCAP file, rosbag2's default storage) that `ros2 bag play`
//! replays into RViz and Foxglove opens directly.
//!
//! The container is Foxglove's `mcap` crate, the message bodies `cdr-encoding`'s serde
//! CDR; the message layouts and their schema texts are in [`msg`], stated once.

pub mod bag;
pub mod cdr;
pub mod msg;
mod read;
mod records;

use std::path::{Path, PathBuf};

use crate::geom::Point;
use crate::map::{self, Cell, LoadOptions, OccupancyMap};
use crate::world::{MapSemantics, World};

pub use bag::{Bag, BagWriter};
pub use read::ChannelInfo;

/// The occupancy grid's message type.
pub const OCCUPANCY_GRID: &str = "nav_msgs/msg/OccupancyGrid";
/// The path's message type.
pub const PATH: &str = "nav_msgs/msg/Path";
/// The frame a map_server YAML map is published in (map_server's `frame_id` default),
/// against which a bag's path is checked when the map did not come from a bag.
pub const DEFAULT_MAP_FRAME: &str = "map";

/// Errors reading or writing a bag; each names the file, the topic and the message.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// A file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// `metadata.yaml` is malformed or describes a bag this reader cannot read.
    #[error("{path}: {message}")]
    Metadata {
        /// The metadata file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The MCAP container is malformed (bad magic, a truncated chunk, a record over the
    /// cap, a CRC mismatch).
    #[error("{path}: not a readable MCAP file: {message}")]
    Mcap {
        /// The MCAP file.
        path: PathBuf,
        /// The container's error.
        message: String,
    },
    /// The topic is not in the bag.
    #[error("{path}: no topic `{topic}` in the bag; it has {available}")]
    NoTopic {
        /// The bag.
        path: PathBuf,
        /// The topic asked for.
        topic: String,
        /// The topics there are, with their types.
        available: String,
    },
    /// The topic carries another message type.
    #[error("{path}: topic `{topic}` carries {found}, not {expected}")]
    WrongType {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its type in the bag.
        found: String,
        /// The type needed.
        expected: &'static str,
    },
    /// A message could not be decoded, or holds a value out of range.
    #[error("{path}: topic `{topic}` message {index}: {message}")]
    Message {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The message's place on its topic, 0 first.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// `--message N` beyond the messages there are.
    #[error("{path}: topic `{topic}` has {count} message(s); message {index} asked for (0 is the first)")]
    NoMessage {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The index asked for.
        index: usize,
        /// Messages on the topic.
        count: usize,
    },
    /// Writing the MCAP file failed.
    #[error("writing the bag: {0}")]
    Write(String),
}

/// Whether `path` names a bag: a folder holding `metadata.yaml`, or a `.mcap` file.
pub fn is_bag(path: &Path) -> bool {
    if path.is_dir() {
        return path.join("metadata.yaml").is_file();
    }
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
}

/// The name of the world a bag's map becomes: the folder's or the file's stem.
fn bag_name(path: &Path) -> String {
    path.file_stem()
        .or_else(|| path.file_name())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "bag".into())
}

/// The messages of type `expected` on `topic`, visited in order with their index and
/// receive time. The topic must exist and carry that type.
fn visit_topic(
    bag: &Path,
    mcap_bytes: Option<&[u8]>,
    topic: &str,
    expected: &'static str,
    max_bytes: u64,
    mut visit: impl FnMut(usize, u64, &[u8]) -> Result<(), BagError>,
) -> Result<usize, BagError> {
    let files = match mcap_bytes {
        Some(b) => vec![read::Input::Bytes(bag, b)],
        None => read::bag_files(bag, max_bytes)?
            .into_iter()
            .map(read::Input::File)
            .collect(),
    };
    let cap = usize::try_from(max_bytes).unwrap_or(usize::MAX);
    let mut seen = Vec::new();
    let mut count = 0;
    read::for_each_message(
        &files,
        cap,
        |m| {
            if m.channel.topic != topic {
                return Ok(());
            }
            if m.channel.msg_type != expected {
                return Err(wrong_type(bag, topic, &m.channel.msg_type, expected));
            }
            if m.channel.encoding != "cdr" {
                return Err(BagError::Message {
                    path: bag.to_path_buf(),
                    topic: topic.into(),
                    index: count,
                    message: format!("message encoding `{}`, not cdr", m.channel.encoding),
                });
            }
            visit(count, m.log_time, m.data)?;
            count += 1;
            Ok(())
        },
        &mut seen,
    )?;
    match seen.iter().find(|c| c.topic == topic) {
        None => Err(BagError::NoTopic {
            path: bag.to_path_buf(),
            topic: topic.into(),
            available: if seen.is_empty() {
                "no topics".into()
            } else {
                seen.iter()
                    .map(|c| format!("{} ({})", c.topic, c.msg_type))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        }),
        Some(c) if c.msg_type != expected => Err(wrong_type(bag, topic, &c.msg_type, expected)),
        Some(_) => Ok(count),
    }
}

fn wrong_type(bag: &Path, topic: &str, found: &str, expected: &'static str) -> BagError {
    BagError::WrongType {
        path: bag.to_path_buf(),
        topic: topic.into(),
        found: if found.is_empty() {
            "no schema".into()
        } else {
            found.into()
        },
        expected,
    }
}

/// Loads the world from the last `nav_msgs/msg/OccupancyGrid` on `topic` (a map is
/// latched: the last is the one in force), with `opts`' unknown cells, lethal threshold
/// and caps: −1 is unknown, 0–100 an occupancy, as in a map_server map.
///
/// The message's float32 resolution becomes the shortest decimal that float32 holds
/// (`0.05f32` → 0.05), the value map_server read from its YAML, so a bag's map and the
/// YAML it came from give the same world.
pub fn load_map(bag: &Path, topic: &str, opts: &LoadOptions) -> Result<World, BagError> {
    map_of(bag, None, topic, opts)
}

/// [`load_map`] of one MCAP file's bytes in memory, `name` standing for the file in
/// errors and as the world's name.
pub fn map_from_mcap(
    name: &Path,
    bytes: &[u8],
    topic: &str,
    opts: &LoadOptions,
) -> Result<World, BagError> {
    map_of(name, Some(bytes), topic, opts)
}

fn map_of(
    bag: &Path,
    bytes: Option<&[u8]>,
    topic: &str,
    opts: &LoadOptions,
) -> Result<World, BagError> {
    let mut last: Option<(usize, Vec<u8>)> = None;
    visit_topic(
        bag,
        bytes,
        topic,
        OCCUPANCY_GRID,
        opts.max_file_bytes,
        |i, _, data| {
            last = Some((i, data.to_vec()));
            Ok(())
        },
    )?;
    let Some((index, data)) = last else {
        return Err(BagError::NoMessage {
            path: bag.to_path_buf(),
            topic: topic.into(),
            index: 0,
            count: 0,
        });
    };
    let err = |message: String| BagError::Message {
        path: bag.to_path_buf(),
        topic: topic.into(),
        index,
        message,
    };
    let grid: msg::OccupancyGrid = cdr::decode(&data).map_err(err)?;
    grid_world(grid, bag, opts).map_err(err)
}

/// The world of one serialized `nav_msgs/msg/OccupancyGrid` (CDR with its 4-byte
/// header, as a bag or a subscription delivers it), named after `name`.
pub fn world_from_grid_cdr(name: &Path, data: &[u8], opts: &LoadOptions) -> Result<World, String> {
    grid_world(cdr::decode(data)?, name, opts)
}

/// The path of one serialized `nav_msgs/msg/Path` (CDR with its 4-byte header).
pub fn path_from_cdr(data: &[u8]) -> Result<BagPath, String> {
    decode_path(data, 0, 0)
}

fn grid_world(grid: msg::OccupancyGrid, bag: &Path, opts: &LoadOptions) -> Result<World, String> {
    let (w, h) = (grid.info.width as usize, grid.info.height as usize);
    let cells = w.saturating_mul(h);
    if cells > opts.max_cells {
        return Err(format!(
            "{w} × {h} cells is more than the limit of {} (--max-cells)",
            opts.max_cells
        ));
    }
    if cells == 0 || grid.data.len() != cells {
        return Err(format!(
            "info is {w} × {h} cells but data holds {} values",
            grid.data.len()
        ));
    }
    let resolution: f64 = format!("{}", grid.info.resolution)
        .parse()
        .unwrap_or(f64::NAN);
    if !map::resolution_ok(resolution) {
        return Err(format!(
            "info.resolution {}: must be a cell size within 0.1 mm to 1 km",
            grid.info.resolution
        ));
    }
    let o = grid.info.origin;
    let yaw = o.orientation.yaw().ok_or_else(|| {
        format!(
            "info.origin.orientation {:?}: not a unit rotation about z",
            [
                o.orientation.x,
                o.orientation.y,
                o.orientation.z,
                o.orientation.w
            ]
        )
    })?;
    if !map::origin_ok(&[o.position.x, o.position.y]) {
        return Err(format!(
            "info.origin.position ({}, {}): must be finite and within 10⁹ m",
            o.position.x, o.position.y
        ));
    }
    let mut out = Vec::with_capacity(cells);
    for (k, &v) in grid.data.iter().enumerate() {
        let value = match v {
            -1 => None,
            0..=100 => Some(v as u8),
            _ => {
                return Err(format!(
                    "data[{k}] = {v}: an occupancy is −1 (unknown) or 0–100"
                ))
            }
        };
        out.push(map::cell_of(value, opts));
    }
    let omap = OccupancyMap {
        name: bag_name(bag),
        width: w,
        height: h,
        resolution,
        origin: Point::new(o.position.x, o.position.y),
        cells: out,
    };
    let mut world = World::try_from_map(omap).map_err(|e| e.to_string())?;
    world.frame.yaw = yaw;
    world.semantics = MapSemantics {
        mode: "occupancy_grid".into(),
        options: *opts,
        path: Some(bag.display().to_string()),
        origin_yaw: yaw,
        frame_id: Some(grid.header.frame_id),
    };
    Ok(world)
}

/// Which messages of a topic to take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Select {
    /// The message at this place on the topic, 0 first.
    Index(usize),
    /// The last one (a planner's latest plan).
    Last,
    /// Every one.
    All,
}

impl std::str::FromStr for Select {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "last" => Ok(Select::Last),
            "all" => Ok(Select::All),
            n => n.parse().map(Select::Index).map_err(|_| {
                format!("`{s}`: expected a message index (0 is the first), `last` or `all`")
            }),
        }
    }
}

/// A path recorded in a bag.
#[derive(Clone, Debug, PartialEq)]
pub struct BagPath {
    /// Its place on the topic, 0 first.
    pub index: usize,
    /// Receive time, nanoseconds.
    pub log_time: u64,
    /// The message's own stamp.
    pub stamp: msg::Time,
    /// The frame its poses are in.
    pub frame_id: String,
    /// Positions, metres, in `frame_id`.
    pub points: Vec<Point>,
    /// The poses' yaws, radians: the planned heading at each point.
    pub headings: Vec<f64>,
}

/// The `nav_msgs/msg/Path` messages `select` picks from `topic`, and how many the topic
/// has. Each pose must be finite with a unit rotation about z; a path has at most
/// [`crate::pathfile::MAX_POINTS`] poses.
pub fn load_paths(
    bag: &Path,
    topic: &str,
    select: Select,
    max_bytes: u64,
) -> Result<(Vec<BagPath>, usize), BagError> {
    paths_of(bag, None, topic, select, max_bytes)
}

/// [`load_paths`] of one MCAP file's bytes in memory, `name` standing for the file in
/// errors.
pub fn paths_from_mcap(
    name: &Path,
    bytes: &[u8],
    topic: &str,
    select: Select,
    max_bytes: u64,
) -> Result<(Vec<BagPath>, usize), BagError> {
    paths_of(name, Some(bytes), topic, select, max_bytes)
}

fn paths_of(
    bag: &Path,
    bytes: Option<&[u8]>,
    topic: &str,
    select: Select,
    max_bytes: u64,
) -> Result<(Vec<BagPath>, usize), BagError> {
    let mut picked: Vec<(usize, u64, Vec<u8>)> = Vec::new();
    let count = visit_topic(bag, bytes, topic, PATH, max_bytes, |i, t, data| {
        match select {
            Select::Index(n) if n != i => return Ok(()),
            Select::Last => picked.clear(),
            _ => {}
        }
        picked.push((i, t, data.to_vec()));
        Ok(())
    })?;
    if picked.is_empty() {
        return Err(BagError::NoMessage {
            path: bag.to_path_buf(),
            topic: topic.into(),
            index: match select {
                Select::Index(n) => n,
                _ => 0,
            },
            count,
        });
    }
    let paths = picked
        .into_iter()
        .map(|(index, log_time, data)| {
            decode_path(&data, index, log_time).map_err(|message| BagError::Message {
                path: bag.to_path_buf(),
                topic: topic.into(),
                index,
                message,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((paths, count))
}

fn decode_path(data: &[u8], index: usize, log_time: u64) -> Result<BagPath, String> {
    let path: msg::Path = cdr::decode(data)?;
    if path.poses.is_empty() {
        return Err("the path has no poses".into());
    }
    if path.poses.len() > crate::pathfile::MAX_POINTS {
        return Err(format!(
            "{} poses is more than the limit of {}",
            path.poses.len(),
            crate::pathfile::MAX_POINTS
        ));
    }
    let mut points = Vec::with_capacity(path.poses.len());
    let mut headings = Vec::with_capacity(path.poses.len());
    for (k, p) in path.poses.iter().enumerate() {
        let (x, y) = (p.pose.position.x, p.pose.position.y);
        if !(x.is_finite() && y.is_finite()) {
            return Err(format!("poses[{k}].pose.position ({x}, {y}) is not finite"));
        }
        let q = p.pose.orientation;
        let yaw = q.yaw().ok_or_else(|| {
            format!(
                "poses[{k}].pose.orientation {:?} is not a unit rotation about z",
                [q.x, q.y, q.z, q.w]
            )
        })?;
        points.push(Point::new(x, y));
        headings.push(yaw);
    }
    Ok(BagPath {
        index,
        log_time,
        stamp: path.header.stamp,
        frame_id: path.header.frame_id,
        points,
        headings,
    })
}

/// The occupancy grid of a world, as map_server would publish it in the world frame:
/// 100 occupied, 0 free, −1 unknown (a world read with `--unknown free` has no unknown
/// cells left to publish).
pub fn occupancy_grid(world: &World, stamp: msg::Time) -> msg::OccupancyGrid {
    let m = &world.map;
    let origin = world.frame.to_world(m.origin);
    msg::OccupancyGrid {
        header: msg::Header {
            stamp,
            frame_id: map_frame(world).into(),
        },
        info: msg::MapMetaData {
            map_load_time: stamp,
            resolution: m.resolution as f32,
            width: m.width as u32,
            height: m.height as u32,
            origin: msg::Pose::planar(origin.x, origin.y, world.frame.yaw),
        },
        data: m
            .cells
            .iter()
            .map(|c| match c {
                Cell::Free => 0,
                Cell::Occupied => 100,
                Cell::Unknown => -1,
            })
            .collect(),
    }
}

/// The frame a world's map is in: the bag map's own `frame_id`, else `map`.
pub fn map_frame(world: &World) -> &str {
    world
        .semantics
        .frame_id
        .as_deref()
        .unwrap_or(DEFAULT_MAP_FRAME)
}
