//! The ROS 2 messages a bag carries here, as serde structs in the field order of their
//! `.msg` definitions (CDR is that order, aligned), and each type's definition text as
//! rosbag2 stores it in an MCAP schema (`ros2msg`: the type's fields, then every nested
//! type after a line of 80 `=` and `MSG: pkg/Type`).
//!
//! The layouts are those of ROS 2 Humble and Jazzy, which agree for every type here
//! (`visualization_msgs/Marker` gained its texture and mesh-file fields in both). The
//! definitions are stated once: [`schema`] assembles a type's text from the [`DEFS`]
//! table, so the CDR structs and the schema a reader sees cannot drift apart unnoticed
//! (the tests decode our bags with two Python readers that parse these texts).

use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time` (and `Duration`, the same layout with a signed meaning).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, 0 ≤ nanosec < 10⁹.
    pub nanosec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after zero (saturating at `i32::MAX` seconds).
    pub fn from_nanos(ns: u64) -> Self {
        Time {
            sec: (ns / 1_000_000_000).min(i32::MAX as u64) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Time,
    /// The frame the data is in.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Point` (and `Vector3`, the same layout).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point3 {
    /// Metres (or m/s, rad/s for a velocity).
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres.
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion::from_yaw(0.0)
    }
}

impl Quaternion {
    /// The rotation by `yaw` radians about z (REP 103: counter-clockwise seen from above).
    pub fn from_yaw(yaw: f64) -> Self {
        let (s, c) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }

    /// The yaw of a rotation about z, radians in (−π, π]; `None` when the quaternion is
    /// not finite, not of unit length (to 1e-3) or tilts the plane (an x or y part above
    /// 1e-6 relative): a planar robot's pose has neither.
    pub fn yaw(&self) -> Option<f64> {
        let q = [self.x, self.y, self.z, self.w];
        if !q.iter().all(|v| v.is_finite()) {
            return None;
        }
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (n - 1.0).abs() > 1e-3 || self.x.abs() > 1e-6 * n || self.y.abs() > 1e-6 * n {
            return None;
        }
        Some(crate::geom::wrap_angle(2.0 * self.z.atan2(self.w)))
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position, metres.
    pub position: Point3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// The planar pose (x, y, yaw).
    pub fn planar(x: f64, y: f64, yaw: f64) -> Self {
        Pose {
            position: Point3 { x, y, z: 0.0 },
            orientation: Quaternion::from_yaw(yaw),
        }
    }
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

/// `nav_msgs/msg/Path`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and frame of the path.
    pub header: Header,
    /// The poses, start first.
    pub poses: Vec<PoseStamped>,
}

/// `nav_msgs/msg/MapMetaData`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapMetaData {
    /// When the map was loaded.
    pub map_load_time: Time,
    /// Metres per cell (float32 on the wire).
    pub resolution: f32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// The pose of cell (0, 0)'s lower-left corner in the map frame.
    pub origin: Pose,
}

/// `nav_msgs/msg/OccupancyGrid`: row-major, row 0 at the origin, −1 unknown, 0–100.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Stamp and frame.
    pub header: Header,
    /// Size, resolution and origin.
    pub info: MapMetaData,
    /// Occupancy per cell.
    pub data: Vec<i8>,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Metres.
    pub translation: Point3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// The frame this transform places.
    pub child_frame_id: String,
    /// Child in parent.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

/// A 6 × 6 row-major covariance (`float64[36]`: a fixed array, no length on the wire).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Covariance([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64 values")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<Covariance, A::Error> {
                let mut c = [0.0; 36];
                for (k, slot) in c.iter_mut().enumerate() {
                    *slot = a
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(k, &self))?;
                }
                Ok(Covariance(c))
            }
        }
        d.deserialize_tuple(36, V)
    }
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Its covariance (x, y, z, roll, pitch, yaw).
    pub covariance: Covariance,
}

/// `geometry_msgs/msg/Twist`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// m/s.
    pub linear: Point3,
    /// rad/s.
    pub angular: Point3,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `nav_msgs/msg/Odometry`: the pose in `header.frame_id`, the twist in `child_frame_id`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and pose frame.
    pub header: Header,
    /// The body frame (the twist's frame).
    pub child_frame_id: String,
    /// Pose.
    pub pose: PoseWithCovariance,
    /// Velocity in the body frame.
    pub twist: TwistWithCovariance,
}

/// `geometry_msgs/msg/Point32`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point32 {
    /// Metres.
    pub x: f32,
    /// Metres.
    pub y: f32,
    /// Metres.
    pub z: f32,
}

/// `geometry_msgs/msg/Polygon`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    /// Vertices in order.
    pub points: Vec<Point32>,
}

/// `geometry_msgs/msg/PolygonStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PolygonStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The polygon.
    pub polygon: Polygon,
}

/// `std_msgs/msg/Float64`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64 {
    /// The value.
    pub data: f64,
}

/// `rosgraph_msgs/msg/Clock`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// The simulated time.
    pub clock: Time,
}

/// `std_msgs/msg/ColorRGBA`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRgba {
    /// Red, 0–1.
    pub r: f32,
    /// Green, 0–1.
    pub g: f32,
    /// Blue, 0–1.
    pub b: f32,
    /// Opacity, 0–1.
    pub a: f32,
}

/// `sensor_msgs/msg/CompressedImage` (empty in our markers).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Stamp and frame.
    pub header: Header,
    /// Image format.
    pub format: String,
    /// Image bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/msg/UVCoordinate`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UvCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

/// `visualization_msgs/msg/MeshFile` (empty in our markers).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name.
    pub filename: String,
    /// File bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/msg/Marker`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and frame.
    pub header: Header,
    /// Namespace.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// Shape (`LINE_STRIP` = 4, …).
    #[serde(rename = "type")]
    pub kind: i32,
    /// `ADD` = 0, `DELETE` = 2, `DELETEALL` = 3.
    pub action: i32,
    /// Pose of the marker's frame.
    pub pose: Pose,
    /// Size (a line strip's width in x).
    pub scale: Point3,
    /// Colour.
    pub color: ColorRgba,
    /// How long it shows (zero: forever).
    pub lifetime: Time,
    /// Whether it follows its frame.
    pub frame_locked: bool,
    /// Vertices (line strips, lists).
    pub points: Vec<Point3>,
    /// Per-vertex colours.
    pub colors: Vec<ColorRgba>,
    /// Texture (unused).
    pub texture_resource: String,
    /// Texture (unused).
    pub texture: CompressedImage,
    /// Texture coordinates (unused).
    pub uv_coordinates: Vec<UvCoordinate>,
    /// Text (`TEXT_VIEW_FACING`).
    pub text: String,
    /// Mesh (unused).
    pub mesh_resource: String,
    /// Mesh (unused).
    pub mesh_file: MeshFile,
    /// Mesh materials (unused).
    pub mesh_use_embedded_materials: bool,
}

/// A `LINE_STRIP` marker.
pub const LINE_STRIP: i32 = 4;

/// `visualization_msgs/msg/MarkerArray`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}

/// Each type's own fields, as its `.msg` file declares them (comments and constants
/// left out: they are not part of the wire format). Nested types are named in full
/// (`pkg/Type`), as rosbag2 writes them.
pub const DEFS: &[(&str, &str)] = &[
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
    ("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n"),
    (
        "std_msgs/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
    ),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/Point32", "float32 x\nfloat32 y\nfloat32 z\n"),
    (
        "geometry_msgs/Quaternion",
        "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    ),
    (
        "geometry_msgs/Pose",
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    ),
    (
        "geometry_msgs/PoseStamped",
        "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
    ),
    (
        "nav_msgs/Path",
        "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
    ),
    (
        "nav_msgs/MapMetaData",
        "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\ngeometry_msgs/Pose origin\n",
    ),
    (
        "nav_msgs/OccupancyGrid",
        "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data\n",
    ),
    (
        "geometry_msgs/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    ),
    (
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    ),
    (
        "tf2_msgs/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n",
    ),
    (
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
    ),
    (
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
    ),
    (
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist twist\nfloat64[36] covariance\n",
    ),
    (
        "nav_msgs/Odometry",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
    ),
    ("geometry_msgs/Polygon", "geometry_msgs/Point32[] points\n"),
    (
        "geometry_msgs/PolygonStamped",
        "std_msgs/Header header\ngeometry_msgs/Polygon polygon\n",
    ),
    ("std_msgs/Float64", "float64 data\n"),
    ("rosgraph_msgs/Clock", "builtin_interfaces/Time clock\n"),
    (
        "std_msgs/ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    ),
    (
        "sensor_msgs/CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data\n",
    ),
    ("visualization_msgs/UVCoordinate", "float32 u\nfloat32 v\n"),
    (
        "visualization_msgs/MeshFile",
        "string filename\nuint8[] data\n",
    ),
    (
        "visualization_msgs/Marker",
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n\
geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n\
builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n\
std_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\n\
visualization_msgs/UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\n\
visualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials\n",
    ),
    (
        "visualization_msgs/MarkerArray",
        "visualization_msgs/Marker[] markers\n",
    ),
];

/// The fields of `name` (`pkg/Type`, without `/msg/`).
fn fields(name: &str) -> &'static str {
    DEFS.iter()
        .find(|(n, _)| *n == name)
        .map(|(_, d)| *d)
        .unwrap_or_else(|| panic!("message type {name} is not in msg::DEFS"))
}

/// The nested types a definition names, in order of first appearance.
fn nested(def: &str) -> Vec<&str> {
    def.lines()
        .filter_map(|l| {
            let t = l.split_whitespace().next()?;
            let t = t.split('[').next()?;
            t.contains('/').then_some(t)
        })
        .collect()
}

/// The `ros2msg` schema text of a message type (`nav_msgs/msg/Path`): its fields, then
/// each nested type once (depth first, in order of appearance) after the separator.
pub fn schema(msg_type: &str) -> String {
    let name = msg_type.replace("/msg/", "/");
    let mut text = fields(&name).to_string();
    let mut seen = vec![name.clone()];
    let mut stack: Vec<String> = nested(fields(&name))
        .into_iter()
        .rev()
        .map(String::from)
        .collect();
    while let Some(t) = stack.pop() {
        if seen.contains(&t) {
            continue;
        }
        let def = fields(&t);
        text.push_str(&format!("{}\nMSG: {t}\n{def}", "=".repeat(80)));
        stack.extend(nested(def).into_iter().rev().map(String::from));
        seen.push(t);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_nested_type_is_defined_once() {
        let s = schema("visualization_msgs/msg/MarkerArray");
        for t in [
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "visualization_msgs/MeshFile",
        ] {
            assert_eq!(s.matches(&format!("MSG: {t}\n")).count(), 1, "{t} in\n{s}");
        }
        assert!(s.starts_with("visualization_msgs/Marker[] markers\n"));
    }

    #[test]
    fn yaw_round_trips_and_tilt_is_refused() {
        for yaw in [-3.0, -0.5, 0.0, 1.0, 3.1] {
            let y = Quaternion::from_yaw(yaw).yaw().unwrap();
            assert!((y - yaw).abs() < 1e-12, "{yaw} → {y}");
        }
        let tilted = Quaternion {
            x: 0.1,
            y: 0.0,
            z: 0.0,
            w: 0.995,
        };
        assert_eq!(tilted.yaw(), None);
        assert_eq!(
            Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 0.0
            }
            .yaw(),
            None
        );
    }
}
