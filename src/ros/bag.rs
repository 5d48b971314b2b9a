//! Writing a rosbag2 bag in memory: one MCAP file (profile `ros2`, `ros2msg` schemas,
//! `cdr` messages, zstd chunks) and the `metadata.yaml` rosbag2 reads beside it (version
//! 5, which Humble and Jazzy both read). The caller writes the two files, so a bag lands
//! whole or not at all, like every other output.

use std::collections::BTreeMap;
use std::io::Cursor;

use serde::Serialize;

use super::{cdr, msg, BagError};
use crate::geom::Point;
use crate::robot::Robot;
use crate::sim::SimReport;
use crate::world::World;

/// A finished bag: its files, relative to the bag folder, with their bytes.
#[derive(Debug)]
pub struct Bag {
    /// `metadata.yaml` and `NAME_0.mcap`.
    pub files: Vec<(String, Vec<u8>)>,
}

/// QoS of a latched topic (`/map`): keep last 1, reliable, transient local — a subscriber
/// that joins after the message still gets it, as from map_server.
const QOS_LATCHED: &str = "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false";
/// QoS of every other topic: keep last 10, reliable, volatile (rclcpp's default).
const QOS_DEFAULT: &str = "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false";

struct Topic {
    id: u16,
    msg_type: &'static str,
    qos: &'static str,
    count: u64,
}

/// Adds messages topic by topic, then [`BagWriter::finish`]es into a [`Bag`].
pub struct BagWriter {
    name: String,
    mcap: mcap::Writer<Cursor<Vec<u8>>>,
    schemas: BTreeMap<&'static str, u16>,
    topics: BTreeMap<String, Topic>,
    first: u64,
    last: u64,
}

fn werr(e: mcap::McapError) -> BagError {
    BagError::Write(e.to_string())
}

impl BagWriter {
    /// A bag whose MCAP file will be `NAME_0.mcap` (rosbag2's naming).
    pub fn new(name: &str) -> Result<Self, BagError> {
        let opts = mcap::WriteOptions::new()
            .profile("ros2")
            .library(format!("smoothpath {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd));
        let mcap = opts.create(Cursor::new(Vec::new())).map_err(werr)?;
        Ok(BagWriter {
            name: name.to_string(),
            mcap,
            schemas: BTreeMap::new(),
            topics: BTreeMap::new(),
            first: u64::MAX,
            last: 0,
        })
    }

    fn topic(
        &mut self,
        topic: &str,
        msg_type: &'static str,
        latched: bool,
    ) -> Result<&mut Topic, BagError> {
        if !self.topics.contains_key(topic) {
            let schema = match self.schemas.get(msg_type) {
                Some(&id) => id,
                None => {
                    let text = msg::schema(msg_type);
                    let id = self
                        .mcap
                        .add_schema(msg_type, "ros2msg", text.as_bytes())
                        .map_err(werr)?;
                    self.schemas.insert(msg_type, id);
                    id
                }
            };
            let qos = if latched { QOS_LATCHED } else { QOS_DEFAULT };
            let meta = BTreeMap::from([("offered_qos_profiles".to_string(), qos.to_string())]);
            let id = self
                .mcap
                .add_channel(schema, topic, "cdr", &meta)
                .map_err(werr)?;
            self.topics.insert(
                topic.to_string(),
                Topic {
                    id,
                    msg_type,
                    qos,
                    count: 0,
                },
            );
        }
        let t = self.topics.get_mut(topic).expect("just added");
        if t.msg_type != msg_type {
            return Err(BagError::Write(format!(
                "topic {topic} carries {}, not {msg_type}",
                t.msg_type
            )));
        }
        Ok(t)
    }

    /// Writes `m` of type `msg_type` on `topic` at `time_ns` (simulated time); `latched`
    /// gives the topic transient-local QoS (when first written).
    pub fn write<T: Serialize>(
        &mut self,
        topic: &str,
        msg_type: &'static str,
        latched: bool,
        time_ns: u64,
        m: &T,
    ) -> Result<(), BagError> {
        self.write_cdr(topic, msg_type, latched, time_ns, &cdr::encode(m))
    }

    /// Writes an already serialized message (the 4-byte CDR header and body) as is: for
    /// passing messages through, and for tests that need a malformed one.
    pub fn write_cdr(
        &mut self,
        topic: &str,
        msg_type: &'static str,
        latched: bool,
        time_ns: u64,
        data: &[u8],
    ) -> Result<(), BagError> {
        let t = self.topic(topic, msg_type, latched)?;
        let header = mcap::records::MessageHeader {
            channel_id: t.id,
            sequence: t.count as u32,
            log_time: time_ns,
            publish_time: time_ns,
        };
        t.count += 1;
        self.first = self.first.min(time_ns);
        self.last = self.last.max(time_ns);
        self.mcap
            .write_to_known_channel(&header, data)
            .map_err(werr)
    }

    /// The MCAP file and its `metadata.yaml`.
    pub fn finish(mut self) -> Result<Bag, BagError> {
        self.mcap.finish().map_err(werr)?;
        let file = format!("{}_0.mcap", self.name);
        let yaml = self.metadata(&file);
        let bytes = self.mcap.into_inner().into_inner();
        Ok(Bag {
            files: vec![("metadata.yaml".into(), yaml.into_bytes()), (file, bytes)],
        })
    }

    /// rosbag2's `metadata.yaml`, version 5 (the QoS profiles as a YAML string, as
    /// versions before 9 write them).
    fn metadata(&self, file: &str) -> String {
        let count: u64 = self.topics.values().map(|t| t.count).sum();
        let (start, duration) = if count == 0 {
            (0, 0)
        } else {
            (self.first, self.last - self.first)
        };
        let q = |s: &str| serde_json::to_string(s).expect("a string");
        let mut y = String::from(
            "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n",
        );
        y += &format!("  duration:\n    nanoseconds: {duration}\n");
        y += &format!("  starting_time:\n    nanoseconds_since_epoch: {start}\n");
        y += &format!("  message_count: {count}\n  topics_with_message_count:\n");
        for (name, t) in &self.topics {
            y += &format!(
                "    - topic_metadata:\n        name: {}\n        type: {}\n        serialization_format: cdr\n        offered_qos_profiles: {}\n      message_count: {}\n",
                q(name),
                t.msg_type,
                q(t.qos),
                t.count
            );
        }
        y += "  compression_format: \"\"\n  compression_mode: \"\"\n";
        y += &format!("  relative_file_paths:\n    - {}\n", q(file));
        y += &format!(
            "  files:\n    - path: {}\n      starting_time:\n        nanoseconds_since_epoch: {start}\n      duration:\n        nanoseconds: {duration}\n      message_count: {count}\n",
            q(file)
        );
        y
    }
}

/// Nanoseconds of `t` seconds of simulated time.
fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// A topic-safe name of a run (`raw`, `plan_3`): letters, digits and `_`, not starting
/// with a digit.
pub fn topic_name(run: &str) -> String {
    let mut s: String = run
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    s = s.trim_matches('_').to_string();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "run_");
    }
    s
}

fn header(frame: &str, t_ns: u64) -> msg::Header {
    msg::Header {
        stamp: msg::Time::from_nanos(t_ns),
        frame_id: frame.to_string(),
    }
}

/// A `nav_msgs/msg/Path` of world-frame points (headings when given, else each leg's
/// direction).
pub fn path_msg(frame: &str, points: &[Point], headings: Option<&[f64]>, t_ns: u64) -> msg::Path {
    let poses = points
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let yaw = match headings {
                Some(h) if h.len() == points.len() => h[k],
                _ => {
                    let (a, b) = if k + 1 < points.len() {
                        (*p, points[k + 1])
                    } else if k > 0 {
                        (points[k - 1], *p)
                    } else {
                        (*p, *p)
                    };
                    (b.y - a.y).atan2(b.x - a.x)
                }
            };
            msg::PoseStamped {
                header: header(frame, t_ns),
                pose: msg::Pose::planar(p.x, p.y, yaw),
            }
        })
        .collect();
    msg::Path {
        header: header(frame, t_ns),
        poses,
    }
}

/// A path a run followed, for the bag: its name and world-frame points and headings.
pub struct PlannedPath<'a> {
    /// `raw`, `pruned`, `smoothed`, `file`, …
    pub name: &'a str,
    /// World frame, metres.
    pub points: Vec<Point>,
    /// Planned headings, world frame, radians.
    pub headings: Option<Vec<f64>>,
}

impl<'a> PlannedPath<'a> {
    /// A map-frame path of `world` (as planned or driven), turned into the world frame.
    pub fn from_map_frame(
        name: &'a str,
        world: &World,
        points: &[Point],
        headings: Option<&[f64]>,
    ) -> Self {
        let f = world.frame;
        PlannedPath {
            name,
            points: points.iter().map(|p| f.to_world(*p)).collect(),
            headings: headings.map(|h| h.iter().map(|t| f.heading_to_world(*t)).collect()),
        }
    }

    /// The raw, pruned and smoothed paths of a plan made on `world` (the smoothed one as
    /// its samples, the path the tracker follows).
    pub fn of_plan(world: &World, plan: &crate::pipeline::Plan) -> Vec<PlannedPath<'static>> {
        let pruned_headings = plan
            .raw
            .headings
            .as_deref()
            .filter(|h| h.len() == plan.pruned.points.len());
        vec![
            PlannedPath::from_map_frame(
                "raw",
                world,
                &plan.raw.points,
                plan.raw.headings.as_deref(),
            ),
            PlannedPath::from_map_frame("pruned", world, &plan.pruned.points, pruned_headings),
            PlannedPath::from_map_frame(
                "smoothed",
                world,
                &plan.smoothed.samples,
                plan.smoothed.headings.as_deref(),
            ),
        ]
    }
}

/// The bag of a simulation: `/map` (latched), `/plan/NAME` per path, `/clock`, and per
/// step of each run `/tf` (`map` → `NAME/base_link`), `/NAME/odom`, `/NAME/footprint`,
/// `/NAME/clearance` and, at each contact start, `/NAME/contacts` (the footprint outline
/// in red). Runs start together at simulated time 0; `runs` are in the world frame
/// (after [`SimReport::turn_to_world`]).
pub fn simulation_bag(
    name: &str,
    world: &World,
    robot: &Robot,
    paths: &[PlannedPath<'_>],
    runs: &[SimReport],
) -> Result<Bag, BagError> {
    let frame = super::map_frame(world).to_string();
    let mut w = BagWriter::new(name)?;
    w.write(
        "/map",
        super::OCCUPANCY_GRID,
        true,
        0,
        &super::occupancy_grid(world, msg::Time::default()),
    )?;
    for p in paths {
        let m = path_msg(&frame, &p.points, p.headings.as_deref(), 0);
        w.write(
            &format!("/plan/{}", topic_name(p.name)),
            super::PATH,
            true,
            0,
            &m,
        )?;
    }
    let steps = runs
        .iter()
        .map(|r| r.trajectory.as_ref().map_or(0, Vec::len))
        .max()
        .unwrap_or(0);
    let dt = runs.first().map_or(0.01, |r| r.dt);
    for k in 0..steps {
        let t = nanos(k as f64 * dt);
        let clock = msg::Clock {
            clock: msg::Time::from_nanos(t),
        };
        w.write("/clock", "rosgraph_msgs/msg/Clock", false, t, &clock)?;
        for r in runs {
            write_step(&mut w, &frame, robot, r, k)?;
        }
    }
    w.finish()
}

/// The odometry of a pose at heading `th` moving at world-frame velocity `v` and turn
/// rate `omega`: the twist in the body frame (REP 105: the child frame).
fn odometry(
    header: msg::Header,
    child_frame_id: String,
    pose: msg::Pose,
    th: f64,
    v: (f64, f64),
    omega: f64,
) -> msg::Odometry {
    let (sn, cs) = th.sin_cos();
    msg::Odometry {
        header,
        child_frame_id,
        pose: msg::PoseWithCovariance {
            pose,
            covariance: msg::Covariance::default(),
        },
        twist: msg::TwistWithCovariance {
            twist: msg::Twist {
                linear: msg::Point3 {
                    x: cs * v.0 + sn * v.1,
                    y: -sn * v.0 + cs * v.1,
                    z: 0.0,
                },
                angular: msg::Point3 {
                    x: 0.0,
                    y: 0.0,
                    z: omega,
                },
            },
            covariance: msg::Covariance::default(),
        },
    }
}

/// A footprint outline as a `geometry_msgs/Polygon` (f32 points, as the message has).
fn polygon(outline: &[Point]) -> msg::Polygon {
    msg::Polygon {
        points: outline
            .iter()
            .map(|c| msg::Point32 {
                x: c.x as f32,
                y: c.y as f32,
                z: 0.0,
            })
            .collect(),
    }
}

/// One run's messages at step `k` (none once the run has ended).
fn write_step(
    w: &mut BagWriter,
    frame: &str,
    robot: &Robot,
    r: &SimReport,
    k: usize,
) -> Result<(), BagError> {
    let Some(&[t, x, y, th]) = r.trajectory.as_ref().and_then(|tr| tr.get(k)) else {
        return Ok(());
    };
    let ns = topic_name(&r.path);
    let t_ns = nanos(t);
    let base = format!("{ns}/base_link");
    let pose = msg::Pose::planar(x, y, th);
    let tf = msg::TfMessage {
        transforms: vec![msg::TransformStamped {
            header: header(frame, t_ns),
            child_frame_id: base.clone(),
            transform: msg::Transform {
                translation: pose.position,
                rotation: pose.orientation,
            },
        }],
    };
    w.write("/tf", "tf2_msgs/msg/TFMessage", false, t_ns, &tf)?;
    let s = r.telemetry.get(k).copied().unwrap_or_default();
    let omega = match k {
        0 => 0.0,
        _ => {
            let prev = r.trajectory.as_ref().map_or(th, |tr| tr[k - 1][3]);
            crate::geom::wrap_angle(th - prev) / r.dt
        }
    };
    let odom = odometry(header(frame, t_ns), base, pose, th, (s.vx, s.vy), omega);
    w.write(
        &format!("/{ns}/odom"),
        "nav_msgs/msg/Odometry",
        false,
        t_ns,
        &odom,
    )?;
    let corners = robot.footprint.outline(x, y, th);
    let footprint = msg::PolygonStamped {
        header: header(frame, t_ns),
        polygon: polygon(&corners),
    };
    w.write(
        &format!("/{ns}/footprint"),
        "geometry_msgs/msg/PolygonStamped",
        false,
        t_ns,
        &footprint,
    )?;
    let clearance = msg::Float64 { data: s.clearance };
    w.write(
        &format!("/{ns}/clearance"),
        "std_msgs/msg/Float64",
        false,
        t_ns,
        &clearance,
    )?;
    let touching = |i: usize| r.contact_flags.get(i).copied().unwrap_or(false);
    if touching(k) && (k == 0 || !touching(k - 1)) {
        let id = (0..k)
            .filter(|&i| touching(i) && (i == 0 || !touching(i - 1)))
            .count();
        let m = contact_marker(frame, &ns, id as i32, &corners, t_ns);
        w.write(
            &format!("/{ns}/contacts"),
            "visualization_msgs/msg/MarkerArray",
            false,
            t_ns,
            &msg::MarkerArray { markers: vec![m] },
        )?;
    }
    Ok(())
}

/// The footprint's outline where a contact began: a red line strip, kept for the rest
/// of the replay.
fn contact_marker(frame: &str, ns: &str, id: i32, corners: &[Point], t_ns: u64) -> msg::Marker {
    let mut points: Vec<msg::Point3> = corners
        .iter()
        .map(|c| msg::Point3 {
            x: c.x,
            y: c.y,
            z: 0.0,
        })
        .collect();
    points.push(points[0]);
    msg::Marker {
        header: header(frame, t_ns),
        ns: format!("{ns}/contacts"),
        id,
        kind: msg::LINE_STRIP,
        action: 0,
        pose: msg::Pose::default(),
        scale: msg::Point3 {
            x: 0.02,
            y: 0.0,
            z: 0.0,
        },
        color: msg::ColorRgba {
            r: 0.9,
            g: 0.1,
            b: 0.1,
            a: 1.0,
        },
        points,
        ..msg::Marker::default()
    }
}
