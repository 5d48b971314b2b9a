//! Nav2 parameter files (`nav2_params.yaml`): the robot's footprint and the Regulated
//! Pure Pursuit settings a Nav2 user already keeps, read where Nav2 reads them.
//!
//! Nav2 keeps each node's parameters under `<node>.ros__parameters` (a node may sit
//! under a namespace, `/tb3/controller_server`, or the wildcard `/**`). From that layout
//! this reads:
//! - the footprint of the local costmap (`local_costmap.local_costmap.ros__parameters`),
//!   else of the global one: `footprint` when it is set (Nav2's string
//!   `"[[x, y], …]"`), otherwise `robot_radius`, as the costmap itself chooses;
//! - the controller plugin of `controller_server` (the first of `controller_plugins`
//!   that is Regulated Pure Pursuit, directly or as a rotation shim's primary
//!   controller; else the first) and, when it is RPP, its parameters under their Nav2
//!   names;
//! - the goal checker's `xy_goal_tolerance`;
//! - the velocity smoother's limits (`max_velocity`, `max_accel`), which cap what any
//!   controller commands.
//!
//! Unknown keys are ignored; a known key with a value of the wrong type or out of range
//! is refused naming the key. [`MAPPING`] is the table of Nav2 key → our parameter.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::footprint::{parse_nav2, Footprint};
use crate::params::ParamError;
use crate::robot::Robot;
use crate::track::Controller;

/// Largest parameter file read, bytes (nav2_bringup's is 16 kB; Nav2 files with every
/// plugin configured stay well under 1 MB).
pub const MAX_PARAMS_BYTES: u64 = 4 << 20;

/// Deepest nesting searched for a node (namespaces over namespaces).
const MAX_DEPTH: usize = 8;

/// Nav2's plugin class of Regulated Pure Pursuit.
pub const RPP_PLUGIN: &str =
    "nav2_regulated_pure_pursuit_controller::RegulatedPurePursuitController";

/// A Nav2 parameter file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Nav2Error {
    /// The file cannot be read (missing, not a regular file, over the size cap).
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not YAML, or its top level is not a mapping.
    #[error("{path}: not a Nav2 parameter file: {message}")]
    Yaml {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A known key holds a value of the wrong type or out of range.
    #[error("{path}: {key} {reason}, got {value}")]
    Value {
        /// The file.
        path: PathBuf,
        /// The key, dotted from the top level (`controller_server.ros__parameters.FollowPath.lookahead_dist`).
        key: String,
        /// The value as written.
        value: String,
        /// What the value must be.
        reason: String,
    },
}

/// What a Nav2 key sets: our parameter, by its library name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mapping {
    /// The node whose `ros__parameters` hold the key (`controller_server` keys of the
    /// controller plugin are named `FollowPath.<key>` here, whatever the plugin's name).
    pub node: &'static str,
    /// The key under it.
    pub key: &'static str,
    /// Our parameter: a field of [`Robot`] or [`Controller`].
    pub param: &'static str,
}

const fn m(node: &'static str, key: &'static str, param: &'static str) -> Mapping {
    Mapping { node, key, param }
}

/// Nav2 RPP's `max_angular_accel` when a file leaves it out, rad/s².
pub const NAV2_MAX_ANGULAR_ACCEL: f64 = 3.2;

/// Every Nav2 key read, and the parameter it sets. The plugin's keys are read only when
/// the controller plugin is Regulated Pure Pursuit. Where two keys set one parameter the
/// stricter value is kept: the speed is the lesser of RPP's and the smoother's.
pub const MAPPING: &[Mapping] = &[
    m("local_costmap / global_costmap", "footprint", "footprint"),
    m(
        "local_costmap / global_costmap",
        "robot_radius",
        "footprint",
    ),
    m(
        "controller_server",
        "FollowPath.max_linear_vel",
        "max_speed",
    ),
    m(
        "controller_server",
        "FollowPath.desired_linear_vel",
        "max_speed",
    ),
    m("velocity_smoother", "max_velocity[0]", "max_speed"),
    m("velocity_smoother", "max_accel[0]", "max_accel"),
    m("velocity_smoother", "max_velocity[2]", "max_turn_rate"),
    m(
        "controller_server",
        "FollowPath.max_angular_accel",
        "max_angular_accel",
    ),
    m("velocity_smoother", "max_accel[2]", "max_angular_accel"),
    m(
        "controller_server",
        "FollowPath.lookahead_dist",
        "lookahead",
    ),
    m(
        "controller_server",
        "FollowPath.lookahead_time",
        "velocity_lookahead_time",
    ),
    m(
        "controller_server",
        "FollowPath.min_lookahead_dist",
        "min_lookahead_dist",
    ),
    m(
        "controller_server",
        "FollowPath.max_lookahead_dist",
        "max_lookahead_dist",
    ),
    m(
        "controller_server",
        "FollowPath.use_velocity_scaled_lookahead_dist",
        "use_velocity_scaled_lookahead_dist",
    ),
    m(
        "controller_server",
        "FollowPath.regulated_linear_scaling_min_radius",
        "regulated_linear_scaling_min_radius",
    ),
    m(
        "controller_server",
        "FollowPath.regulated_linear_scaling_min_speed",
        "regulated_linear_scaling_min_speed",
    ),
    m(
        "controller_server",
        "FollowPath.approach_velocity_scaling_dist",
        "approach_velocity_scaling_dist",
    ),
    m(
        "controller_server",
        "FollowPath.min_approach_linear_velocity",
        "min_approach_linear_velocity",
    ),
    m(
        "controller_server",
        "<goal checker>.xy_goal_tolerance",
        "goal_tolerance",
    ),
];

/// The settings a Nav2 parameter file gives: each `Some` where the file sets it.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct Nav2Params {
    /// The costmap's footprint (polygon) or `robot_radius` (circle).
    pub footprint: Option<Footprint>,
    /// [`Robot::max_speed`].
    pub max_speed: Option<f64>,
    /// [`Robot::max_accel`].
    pub max_accel: Option<f64>,
    /// [`Robot::max_turn_rate`].
    pub max_turn_rate: Option<f64>,
    /// [`Robot::max_angular_accel`]: the lesser of RPP's `max_angular_accel` (Nav2's
    /// default 3.2 when an RPP controller leaves it out) and the smoother's `max_accel[2]`.
    pub max_angular_accel: Option<f64>,
    /// [`Controller::lookahead`].
    pub lookahead: Option<f64>,
    /// [`Controller::velocity_lookahead_time`].
    pub velocity_lookahead_time: Option<f64>,
    /// [`Controller::min_lookahead_dist`].
    pub min_lookahead_dist: Option<f64>,
    /// [`Controller::max_lookahead_dist`].
    pub max_lookahead_dist: Option<f64>,
    /// [`Controller::use_velocity_scaled_lookahead_dist`].
    pub use_velocity_scaled_lookahead_dist: Option<bool>,
    /// [`Controller::regulated_linear_scaling_min_radius`].
    pub regulated_linear_scaling_min_radius: Option<f64>,
    /// [`Controller::regulated_linear_scaling_min_speed`].
    pub regulated_linear_scaling_min_speed: Option<f64>,
    /// [`Controller::approach_velocity_scaling_dist`].
    pub approach_velocity_scaling_dist: Option<f64>,
    /// [`Controller::min_approach_linear_velocity`].
    pub min_approach_linear_velocity: Option<f64>,
    /// [`Controller::goal_tolerance`].
    pub goal_tolerance: Option<f64>,
    /// The controller plugin's name and class (`FollowPath`,
    /// `nav2_mppi_controller::MPPIController`), when the file names one.
    pub controller_plugin: Option<(String, String)>,
    /// Our parameter → the dotted key (or keys) it was read from.
    pub sources: BTreeMap<&'static str, String>,
    /// What a user should know about the file that is not an error: a controller that
    /// is not RPP (its parameters not read), a base that cannot move sideways.
    pub notes: Vec<String>,
}

impl Nav2Params {
    /// Reads and checks a Nav2 parameter file.
    pub fn read(path: &Path) -> Result<Self, Nav2Error> {
        let text = crate::input::read_text_capped(path, MAX_PARAMS_BYTES, "a smaller file")
            .map_err(|source| Nav2Error::Io {
                path: path.to_path_buf(),
                source,
            })?;
        Self::parse(&text, path)
    }

    /// Parses and checks a Nav2 parameter file's text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, Nav2Error> {
        let root: Value = serde_saphyr::from_str(text).map_err(|e| Nav2Error::Yaml {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let Value::Object(root) = root else {
            return Err(Nav2Error::Yaml {
                path: path.to_path_buf(),
                message: "the top level is not a mapping of node names".into(),
            });
        };
        let mut reader = Reader {
            path,
            out: Nav2Params::default(),
        };
        reader.footprint(&root)?;
        reader.controller(&root)?;
        reader.smoother(&root)?;
        let out = reader.out;
        out.check().map_err(|e| out.value_error(path, e))?;
        Ok(out)
    }

    /// Writes every setting the file gives into `robot` and `controller`, except those
    /// `keep` names (our parameter names: the command line keeps the flags it was
    /// given).
    pub fn apply(
        &self,
        robot: &mut Robot,
        controller: &mut Controller,
        keep: impl Fn(&'static str) -> bool,
    ) {
        let set = |name: &'static str, v: Option<f64>, into: &mut f64| {
            if let (Some(v), false) = (v, keep(name)) {
                *into = v;
            }
        };
        if let (Some(f), false) = (&self.footprint, keep("footprint")) {
            robot.footprint = f.clone();
        }
        set("max_speed", self.max_speed, &mut robot.max_speed);
        set("max_accel", self.max_accel, &mut robot.max_accel);
        set(
            "max_turn_rate",
            self.max_turn_rate,
            &mut robot.max_turn_rate,
        );
        if let (Some(a), false) = (self.max_angular_accel, keep("max_angular_accel")) {
            robot.max_angular_accel = Some(a);
        }
        let c = controller;
        set("lookahead", self.lookahead, &mut c.lookahead);
        set(
            "velocity_lookahead_time",
            self.velocity_lookahead_time,
            &mut c.velocity_lookahead_time,
        );
        set(
            "min_lookahead_dist",
            self.min_lookahead_dist,
            &mut c.min_lookahead_dist,
        );
        set(
            "max_lookahead_dist",
            self.max_lookahead_dist,
            &mut c.max_lookahead_dist,
        );
        if let (Some(b), false) = (
            self.use_velocity_scaled_lookahead_dist,
            keep("use_velocity_scaled_lookahead_dist"),
        ) {
            c.use_velocity_scaled_lookahead_dist = b;
        }
        set(
            "regulated_linear_scaling_min_radius",
            self.regulated_linear_scaling_min_radius,
            &mut c.regulated_linear_scaling_min_radius,
        );
        set(
            "regulated_linear_scaling_min_speed",
            self.regulated_linear_scaling_min_speed,
            &mut c.regulated_linear_scaling_min_speed,
        );
        set(
            "approach_velocity_scaling_dist",
            self.approach_velocity_scaling_dist,
            &mut c.approach_velocity_scaling_dist,
        );
        set(
            "min_approach_linear_velocity",
            self.min_approach_linear_velocity,
            &mut c.min_approach_linear_velocity,
        );
        set("goal_tolerance", self.goal_tolerance, &mut c.goal_tolerance);
    }

    /// The library's own checks of what the file sets, over the defaults.
    fn check(&self) -> Result<(), ParamError> {
        let (mut robot, mut controller) = (Robot::default(), Controller::default());
        self.apply(&mut robot, &mut controller, |_| false);
        robot.validate()?;
        controller.validate()
    }

    /// A library check's failure named by the Nav2 key the value came from.
    fn value_error(&self, path: &Path, e: ParamError) -> Nav2Error {
        let key = self
            .sources
            .get(e.name)
            .cloned()
            .unwrap_or_else(|| format!("(our {}, from the file and our defaults)", e.name));
        Nav2Error::Value {
            path: path.to_path_buf(),
            key,
            value: e.value,
            reason: e.reason.to_string(),
        }
    }
}

/// A node's parameters and the dotted key they sit under.
struct Node<'a> {
    params: &'a Map<String, Value>,
    key: String,
}

/// Finds `<node>.ros__parameters` anywhere within [`MAX_DEPTH`] (a namespace may hold
/// it); the wildcard node `/**` answers for every node when no node of that name exists.
fn find_node<'a>(root: &'a Map<String, Value>, node: &str) -> Option<Node<'a>> {
    search(root, node, "", 0).or_else(|| {
        let p = root.get("/**")?.get("ros__parameters")?.as_object()?;
        Some(Node {
            params: p,
            key: "/**.ros__parameters".into(),
        })
    })
}

fn search<'a>(map: &'a Map<String, Value>, node: &str, at: &str, depth: usize) -> Option<Node<'a>> {
    if depth > MAX_DEPTH {
        return None;
    }
    for (k, v) in map {
        let Value::Object(inner) = v else { continue };
        let key = if at.is_empty() {
            k.clone()
        } else {
            format!("{at}.{k}")
        };
        let name = k.rsplit('/').next().unwrap_or(k);
        if name == node {
            if let Some(Value::Object(p)) = inner.get("ros__parameters") {
                return Some(Node {
                    params: p,
                    key: format!("{key}.ros__parameters"),
                });
            }
        }
        if k != "ros__parameters" {
            if let Some(found) = search(inner, node, &key, depth + 1) {
                return Some(found);
            }
        }
    }
    None
}

/// The reading of one file: its name for errors, and what has been read.
struct Reader<'p> {
    path: &'p Path,
    out: Nav2Params,
}

impl Reader<'_> {
    fn bad(&self, key: &str, value: &Value, reason: &str) -> Nav2Error {
        Nav2Error::Value {
            path: self.path.to_path_buf(),
            key: key.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A number at `key`, if present.
    fn number(
        &self,
        map: &Map<String, Value>,
        at: &str,
        key: &str,
    ) -> Result<Option<f64>, Nav2Error> {
        match map.get(key) {
            None => Ok(None),
            Some(Value::Number(n)) => Ok(n.as_f64()),
            Some(v) => Err(self.bad(&format!("{at}.{key}"), v, "must be a number")),
        }
    }

    /// Element `i` of the number list at `key`, if present.
    fn number_at(
        &self,
        map: &Map<String, Value>,
        at: &str,
        key: &str,
        i: usize,
    ) -> Result<Option<f64>, Nav2Error> {
        let Some(v) = map.get(key) else {
            return Ok(None);
        };
        let item = v.as_array().and_then(|a| a.get(i));
        match item {
            Some(Value::Number(n)) => Ok(n.as_f64()),
            _ => Err(self.bad(
                &format!("{at}.{key}"),
                v,
                "must be a list of numbers [x, y, θ]",
            )),
        }
    }

    fn boolean(
        &self,
        map: &Map<String, Value>,
        at: &str,
        key: &str,
    ) -> Result<Option<bool>, Nav2Error> {
        match map.get(key) {
            None => Ok(None),
            Some(Value::Bool(b)) => Ok(Some(*b)),
            Some(v) => Err(self.bad(&format!("{at}.{key}"), v, "must be true or false")),
        }
    }

    fn source(&mut self, param: &'static str, key: String) {
        self.out
            .sources
            .entry(param)
            .and_modify(|s| {
                s.push_str(" and ");
                s.push_str(&key);
            })
            .or_insert(key);
    }

    /// The local costmap's footprint, else the global one's: `footprint` when set and
    /// not `[]` (Nav2's "unset"), else `robot_radius`.
    fn footprint(&mut self, root: &Map<String, Value>) -> Result<(), Nav2Error> {
        for costmap in ["local_costmap", "global_costmap"] {
            let Some(node) = find_node(root, costmap) else {
                continue;
            };
            let key = format!("{}.footprint", node.key);
            if let Some(v) = node.params.get("footprint") {
                if let Some(f) = self.polygon(v, &key)? {
                    self.out.footprint = Some(f);
                    self.source("footprint", key);
                    return Ok(());
                }
            }
            if let Some(r) = self.number(node.params, &node.key, "robot_radius")? {
                let key = format!("{}.robot_radius", node.key);
                let f = Footprint::circle(r);
                f.validate()
                    .map_err(|e| self.bad(&key, &Value::from(r), e.reason))?;
                self.out.footprint = Some(f);
                self.source("footprint", key);
                return Ok(());
            }
        }
        Ok(())
    }

    /// A `footprint` value: Nav2's string (or the same list written as YAML); `None`
    /// for the unset `"[]"` / `""`.
    fn polygon(&self, v: &Value, key: &str) -> Result<Option<Footprint>, Nav2Error> {
        let text = match v {
            Value::String(s) => s.clone(),
            Value::Array(_) => v.to_string(),
            _ => return Err(self.bad(key, v, "must be a string \"[[x, y], …]\"")),
        };
        let t: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        if t.is_empty() || t == "[]" {
            return Ok(None);
        }
        let pts = parse_nav2(&text).map_err(|e| self.bad(key, v, &e))?;
        Footprint::polygon(&pts)
            .map(Some)
            .map_err(|e| self.bad(key, v, &format!("{} ({} = {})", e.reason, e.name, e.value)))
    }

    /// The controller plugin and, when it is RPP, its settings; the goal checker's
    /// tolerance.
    fn controller(&mut self, root: &Map<String, Value>) -> Result<(), Nav2Error> {
        let Some(node) = find_node(root, "controller_server") else {
            return Ok(());
        };
        let names = self.names(node.params, &node.key, "controller_plugins", "FollowPath")?;
        let class_of = |name: &str| {
            let p = node.params.get(name)?;
            let class = p.get("plugin")?.as_str()?.to_string();
            let primary = p.get("primary_controller").and_then(Value::as_str);
            Some((class, primary == Some(RPP_PLUGIN)))
        };
        let chosen = names
            .iter()
            .find(|n| matches!(class_of(n), Some((c, shim)) if c == RPP_PLUGIN || shim))
            .or(names.first())
            .cloned();
        if let Some(name) = chosen {
            match class_of(&name) {
                Some((class, shim)) => {
                    let rpp = class == RPP_PLUGIN || shim;
                    self.out.controller_plugin = Some((name.clone(), class.clone()));
                    if rpp {
                        self.rpp(node.params, &node.key, &name)?;
                    } else {
                        self.out.notes.push(format!(
                            "{}.{name} is {class}, not Regulated Pure Pursuit: its parameters \
                             are not read, and smoothpath drives with its own pure pursuit",
                            node.key
                        ));
                    }
                }
                None if node.params.get(&name).is_some() => {
                    self.rpp(node.params, &node.key, &name)?;
                }
                None => {}
            }
        }
        self.goal_checker(&node)
    }

    /// A plugin list (`["FollowPath"]`, or one name as a string), or Nav2's default.
    fn names(
        &self,
        map: &Map<String, Value>,
        at: &str,
        key: &str,
        default: &str,
    ) -> Result<Vec<String>, Nav2Error> {
        match map.get(key) {
            None => Ok(vec![default.to_string()]),
            Some(Value::String(s)) => Ok(vec![s.clone()]),
            Some(Value::Array(a)) => a
                .iter()
                .map(|v| v.as_str().map(str::to_string))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| {
                    self.bad(&format!("{at}.{key}"), &map[key], "must be a list of names")
                }),
            Some(v) => Err(self.bad(&format!("{at}.{key}"), v, "must be a list of names")),
        }
    }

    /// Regulated Pure Pursuit's parameters under `<at>.<plugin>`.
    fn rpp(
        &mut self,
        params: &Map<String, Value>,
        at: &str,
        plugin: &str,
    ) -> Result<(), Nav2Error> {
        let Some(Value::Object(p)) = params.get(plugin) else {
            return Ok(());
        };
        let at = format!("{at}.{plugin}");
        // `desired_linear_vel` is the name before Nav2 renamed it `max_linear_vel`;
        // Nav2 still reads it when the new name is absent.
        for key in ["max_linear_vel", "desired_linear_vel"] {
            if let Some(v) = self.number(p, &at, key)? {
                self.out.max_speed = Some(v);
                self.source("max_speed", format!("{at}.{key}"));
                break;
            }
        }
        let numbers: [(&str, &'static str); 8] = [
            ("lookahead_dist", "lookahead"),
            ("lookahead_time", "velocity_lookahead_time"),
            ("min_lookahead_dist", "min_lookahead_dist"),
            ("max_lookahead_dist", "max_lookahead_dist"),
            (
                "regulated_linear_scaling_min_radius",
                "regulated_linear_scaling_min_radius",
            ),
            (
                "regulated_linear_scaling_min_speed",
                "regulated_linear_scaling_min_speed",
            ),
            (
                "approach_velocity_scaling_dist",
                "approach_velocity_scaling_dist",
            ),
            (
                "min_approach_linear_velocity",
                "min_approach_linear_velocity",
            ),
        ];
        for (key, param) in numbers {
            if let Some(v) = self.number(p, &at, key)? {
                *self.slot(param) = Some(v);
                self.source(param, format!("{at}.{key}"));
            }
        }
        match self.number(p, &at, "max_angular_accel")? {
            Some(v) => {
                self.lesser_angular_accel(v);
                self.source("max_angular_accel", format!("{at}.max_angular_accel"));
            }
            None => {
                self.lesser_angular_accel(NAV2_MAX_ANGULAR_ACCEL);
                self.source(
                    "max_angular_accel",
                    format!("{at}.max_angular_accel (absent: Nav2's default)"),
                );
            }
        }
        let key = "use_velocity_scaled_lookahead_dist";
        if let Some(b) = self.boolean(p, &at, key)? {
            self.out.use_velocity_scaled_lookahead_dist = Some(b);
            self.source(key, format!("{at}.{key}"));
        }
        Ok(())
    }

    /// Keeps the stricter of two angular acceleration limits.
    fn lesser_angular_accel(&mut self, v: f64) {
        let a = &mut self.out.max_angular_accel;
        *a = Some(a.map_or(v, |x| x.min(v)));
    }

    /// The field of a numeric controller parameter.
    fn slot(&mut self, param: &str) -> &mut Option<f64> {
        let o = &mut self.out;
        match param {
            "lookahead" => &mut o.lookahead,
            "velocity_lookahead_time" => &mut o.velocity_lookahead_time,
            "min_lookahead_dist" => &mut o.min_lookahead_dist,
            "max_lookahead_dist" => &mut o.max_lookahead_dist,
            "regulated_linear_scaling_min_radius" => &mut o.regulated_linear_scaling_min_radius,
            "regulated_linear_scaling_min_speed" => &mut o.regulated_linear_scaling_min_speed,
            "approach_velocity_scaling_dist" => &mut o.approach_velocity_scaling_dist,
            _ => &mut o.min_approach_linear_velocity,
        }
    }

    /// The first goal checker's `xy_goal_tolerance` (Nav2's default checker name is
    /// `goal_checker`).
    fn goal_checker(&mut self, node: &Node<'_>) -> Result<(), Nav2Error> {
        let names = self.names(
            node.params,
            &node.key,
            "goal_checker_plugins",
            "goal_checker",
        )?;
        let Some(name) = names.first() else {
            return Ok(());
        };
        let Some(Value::Object(p)) = node.params.get(name) else {
            return Ok(());
        };
        let at = format!("{}.{name}", node.key);
        if let Some(v) = self.number(p, &at, "xy_goal_tolerance")? {
            self.out.goal_tolerance = Some(v);
            self.source("goal_tolerance", format!("{at}.xy_goal_tolerance"));
        }
        Ok(())
    }

    /// The velocity smoother's caps: `[x, y, θ]` lists. The speed is the lesser of the
    /// controller's and the smoother's (the smoother clips what the controller sends).
    fn smoother(&mut self, root: &Map<String, Value>) -> Result<(), Nav2Error> {
        let Some(node) = find_node(root, "velocity_smoother") else {
            return Ok(());
        };
        let (p, at) = (node.params, node.key.as_str());
        if let Some(v) = self.number_at(p, at, "max_velocity", 0)? {
            self.out.max_speed = Some(self.out.max_speed.map_or(v, |s| s.min(v)));
            self.source("max_speed", format!("{at}.max_velocity[0]"));
        }
        if let Some(v) = self.number_at(p, at, "max_velocity", 2)? {
            self.out.max_turn_rate = Some(v);
            self.source("max_turn_rate", format!("{at}.max_velocity[2]"));
        }
        if let Some(v) = self.number_at(p, at, "max_accel", 2)? {
            self.lesser_angular_accel(v);
            self.source("max_angular_accel", format!("{at}.max_accel[2]"));
        }
        if let Some(v) = self.number_at(p, at, "max_accel", 0)? {
            self.out.max_accel = Some(v);
            self.source("max_accel", format!("{at}.max_accel[0]"));
        }
        if self.number_at(p, at, "max_velocity", 1)? == Some(0.0) {
            self.out.notes.push(format!(
                "{at}.max_velocity[1] is 0: the file describes a base that cannot move \
                 sideways; smoothpath drives a holonomic base"
            ));
        }
        Ok(())
    }
}
