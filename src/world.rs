//! A world: the loaded map and its obstacle grid, from a file or built in.

use std::path::Path;

use crate::geom::Frame;
use crate::map::{self, Grid, LoadOptions, MapError, OccupancyMap};
use crate::params::ParamError;

/// A planning and simulation world.
#[derive(Clone, Debug)]
pub struct World {
    /// The map as loaded (tri-state).
    pub map: OccupancyMap,
    /// True obstacles (occupied and unknown cells), uninflated.
    pub obstacles: Grid,
    /// How the map's values became cells: the map_server mode and the load options.
    pub semantics: MapSemantics,
    /// The map frame in the world (identity unless the YAML's origin yaw is not 0). The
    /// map, grids, plans and simulations of this world are in the map frame.
    pub frame: Frame,
}

/// How a world's cells were read, as records state it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapSemantics {
    /// `trinary`, `scale`, `raw` (map_server YAML), `movingai`, or `cells` (built in or
    /// made by hand).
    pub mode: String,
    /// Unknown cells and the lethal threshold.
    #[serde(flatten)]
    pub options: LoadOptions,
    /// The map file as given (absent for a built-in or hand-made world): with
    /// `world_hash`, which file a record was made from and what it held.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// The YAML's origin yaw, radians (written when not 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub origin_yaw: f64,
    /// The frame the map was published in (`header.frame_id` of a bag's
    /// `nav_msgs/msg/OccupancyGrid`; absent for a file or built-in map, which is `map`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_id: Option<String>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for MapSemantics {
    fn default() -> Self {
        MapSemantics {
            mode: "cells".into(),
            options: LoadOptions::default(),
            path: None,
            origin_yaw: 0.0,
            frame_id: None,
        }
    }
}

impl World {
    /// Wraps a loaded map.
    ///
    /// # Panics
    /// When the map is inconsistent (see [`World::try_from_map`], which returns the error
    /// instead): the loaders never build such a map, a hand-made one may.
    pub fn from_map(map: OccupancyMap) -> Self {
        match Self::try_from_map(map) {
            Ok(w) => w,
            Err(e) => panic!("{e}"),
        }
    }

    /// Wraps a hand-made map after checking it: a cell per column × row (a map already
    /// in memory is not capped; loaders check [`LoadOptions::max_cells`] before
    /// allocating), a finite positive resolution and a finite origin.
    pub fn try_from_map(map: OccupancyMap) -> Result<Self, ParamError> {
        let n = map.width.checked_mul(map.height).filter(|&n| n > 0);
        if n != Some(map.cells.len()) {
            return Err(ParamError::new(
                "cells",
                map.cells.len(),
                "must be width × height (at least 1)",
            ));
        }
        if !map::resolution_ok(map.resolution) {
            return Err(ParamError::new(
                "resolution",
                map.resolution,
                "must be within map::RESOLUTION_RANGE (0.1 mm to 1 km)",
            ));
        }
        if !map::origin_ok(&[map.origin.x, map.origin.y]) {
            return Err(ParamError::new(
                "origin",
                format!("[{}, {}]", map.origin.x, map.origin.y),
                "must be finite and within map::MAX_ORIGIN (10⁹ m)",
            ));
        }
        let obstacles = map.obstacles();
        let pivot = map.origin;
        Ok(World {
            map,
            obstacles,
            semantics: MapSemantics::default(),
            frame: Frame { pivot, yaw: 0.0 },
        })
    }

    /// Loads a ROS map_server YAML world, or a MovingAI `.map` at 0.05 m/cell, with the
    /// default [`LoadOptions`].
    ///
    /// A map file end to end: load, plan with a 5 cm safety distance for the default
    /// 0.5 m × 0.3 m robot, drive the plan with the default pure-pursuit controller in
    /// physics, and check what the run measured.
    ///
    /// ```
    /// use smoothpath::prelude::*;
    ///
    /// // A 6 m × 3 m room at 5 cm/px with a wall across it, a door at its bottom end.
    /// let dir = std::env::temp_dir().join(format!("smoothpath-doc-{}", std::process::id()));
    /// std::fs::create_dir_all(&dir).unwrap();
    /// let img = image::GrayImage::from_fn(120, 60, |c, r| {
    ///     let wall = (58..62).contains(&c) && r < 36;
    ///     image::Luma([if wall { 0 } else { 254 }])
    /// });
    /// img.save(dir.join("room.pgm")).unwrap();
    /// std::fs::write(
    ///     dir.join("room.yaml"),
    ///     "image: room.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n\
    ///      occupied_thresh: 0.65\nfree_thresh: 0.196\n",
    /// )
    /// .unwrap();
    ///
    /// let world = World::load(dir.join("room.yaml")).unwrap();
    /// let safety = SafetyParams { clearance: 0.05, ..SafetyParams::default() };
    /// let model = DriveModel::new(Robot::default());
    /// let prepared =
    ///     Prepared::for_drive(&world, PipelineParams::default(), model, safety).unwrap();
    /// let plan = prepared.plan(Point::new(1.0, 2.0), Point::new(5.0, 2.0), 7).unwrap();
    /// assert!(plan.safety.as_ref().unwrap().met);
    ///
    /// let run = prepared.simulation().follow(&plan).unwrap();
    /// assert!(run.reached_goal);
    /// assert_eq!(run.contacts, 0);
    /// assert!(run.min_clearance >= 0.05);
    /// ```
    pub fn load(path: impl AsRef<Path>) -> Result<Self, MapError> {
        Self::load_with(path, &LoadOptions::default())
    }

    /// [`World::load`] with `opts` (unknown cells and the lethal threshold; a MovingAI
    /// map has no unknown cells and no values between free and blocked).
    pub fn load_with(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Self, MapError> {
        let path = path.as_ref();
        let (map, mode, yaw) = if path.extension().is_some_and(|e| e == "map") {
            (
                map::load_movingai_with(path, opts)?,
                "movingai".to_string(),
                0.0,
            )
        } else {
            let (map, meta) = map::load_world_with(path, opts)?;
            (map, meta.mode, meta.yaw)
        };
        let mut w = Self::from_map(map);
        w.frame.yaw = yaw;
        w.semantics = MapSemantics {
            mode,
            options: *opts,
            path: Some(path.display().to_string()),
            origin_yaw: yaw,
            frame_id: None,
        };
        Ok(w)
    }

    /// A world generated by the crate's own code (`paper_office`, `clutter`, `maze`,
    /// `large_office`): available from any directory.
    pub fn builtin(name: &str) -> Option<Self> {
        map::builtin(name).map(Self::from_map)
    }

    /// The paper's world.
    pub fn paper_office() -> Self {
        Self::from_map(map::paper_office())
    }

    /// Resolves a `--world` argument: a built-in name, or a file path.
    pub fn resolve(arg: &str) -> Result<Self, MapError> {
        Self::resolve_with(arg, &LoadOptions::default())
    }

    /// [`World::resolve`] with `opts` for a file (built-in worlds have no unknown or
    /// intermediate cells, so the options change nothing there). A path that exists is
    /// read, except a folder that is no ROS 2 bag (no `metadata.yaml`), which no world
    /// could be read from: so a folder left by `experiment --out maze` does not hide the
    /// built-in `maze`.
    pub fn resolve_with(arg: &str, opts: &LoadOptions) -> Result<Self, MapError> {
        if let Some(mut w) = Self::builtin(arg) {
            let path = Path::new(arg);
            let not_a_bag = path.is_dir() && !path.join("metadata.yaml").exists();
            if !path.exists() || not_a_bag {
                let cells = w.map.cells.len();
                if cells > opts.max_cells {
                    return Err(MapError::Field {
                        path: arg.into(),
                        field: "cells",
                        value: format!(
                            "the built-in world has {} × {} = {cells} cells, more than the limit of {} (--max-cells)",
                            w.map.width, w.map.height, opts.max_cells
                        ),
                    });
                }
                w.semantics.options = *opts;
                return Ok(w);
            }
        }
        Self::load_with(Path::new(arg), opts)
    }

    /// World name.
    pub fn name(&self) -> &str {
        &self.map.name
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.map.resolution
    }
}
