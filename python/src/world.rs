//! `smoothpath.World`: a map (ROS map_server YAML, MovingAI `.map`, ROS 2 bag, built-in
//! or a numpy occupancy array) with its obstacle grid, shared by every planner built on it.

use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, PyArray2, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};

use smoothpath::geom::Point;
use smoothpath::map::{self, Cell, LoadOptions, OccupancyMap, Unknown};
use smoothpath::world::{MapSemantics, World};

use crate::errors;

/// A planning and simulation world (metres; the map_server / REP 103 frames).
///
/// Build one with `World.load(path)`, `World.builtin(name)` or
/// `World.from_array(occupancy, resolution, origin)`. Worlds are immutable and pickle
/// (cells, scale, origin and how the cells were read).
#[pyclass(module = "smoothpath", name = "World", frozen)]
pub struct PyWorld {
    pub world: Arc<World>,
}

/// Load options from the keyword arguments (`unknown`: `"blocked"` or `"free"`;
/// `lethal_threshold`: 1–100; `resolution`: metres per cell of a MovingAI map).
fn options(
    py: Python<'_>,
    unknown: &str,
    lethal_threshold: i64,
    resolution: Option<f64>,
) -> PyResult<LoadOptions> {
    let unknown = unknown.parse::<Unknown>().map_err(|_| {
        errors::param_msg(py, "unknown", unknown, "must be \"blocked\" or \"free\"")
    })?;
    let lethal_threshold = u8::try_from(lethal_threshold)
        .ok()
        .filter(|t| (1..=100).contains(t))
        .ok_or_else(|| {
            errors::param_msg(py, "lethal_threshold", lethal_threshold, "must be 1–100")
        })?;
    let mut o = LoadOptions {
        unknown,
        lethal_threshold,
        ..LoadOptions::default()
    };
    if let Some(r) = resolution {
        if !map::resolution_ok(r) {
            return Err(errors::param_msg(
                py,
                "resolution",
                r,
                "must be a cell size within 0.1 mm to 1 km",
            ));
        }
        o.movingai_resolution = r;
    }
    Ok(o)
}

impl PyWorld {
    pub fn wrap(world: World) -> Self {
        PyWorld {
            world: Arc::new(world),
        }
    }
}

/// nav_msgs/OccupancyGrid's values of a cell.
fn occupancy(c: &Cell) -> i8 {
    match c {
        Cell::Free => 0,
        Cell::Occupied => 100,
        Cell::Unknown => -1,
    }
}

#[pymethods]
impl PyWorld {
    /// Loads a ROS map_server YAML (+ PGM/PNG), a MovingAI `.map` (at `resolution`
    /// metres per cell, 0.05 by default) or a ROS 2 bag (its last
    /// nav_msgs/msg/OccupancyGrid on `map_topic`). `unknown` says what unknown cells are
    /// (`"blocked"`, the default, or `"free"`); `lethal_threshold` (1–100) the lowest
    /// occupancy that blocks. Raises `MapError` naming the file.
    #[staticmethod]
    #[pyo3(signature = (path, *, unknown = "blocked", lethal_threshold = 100, resolution = None, map_topic = "/map"))]
    fn load(
        py: Python<'_>,
        path: std::path::PathBuf,
        unknown: &str,
        lethal_threshold: i64,
        resolution: Option<f64>,
        map_topic: &str,
    ) -> PyResult<Self> {
        let opts = options(py, unknown, lethal_threshold, resolution)?;
        let shown = path.display().to_string();
        if resolution.is_some() && path.extension().is_none_or(|e| e != "map") {
            return Err(errors::param_msg(
                py,
                "resolution",
                shown,
                "applies to MovingAI .map files; the others state their own scale",
            ));
        }
        let loaded = errors::detached(py, "World.load", || {
            if smoothpath::ros::is_bag(&path) {
                smoothpath::ros::load_map(&path, map_topic, &opts).map_err(|e| e.to_string())
            } else if !path.exists() {
                Err(format!("{shown}: no such file"))
            } else {
                World::load_with(&path, &opts).map_err(|e| e.to_string())
            }
        })?;
        loaded.map(Self::wrap).map_err(|e| errors::map(py, e))
    }

    /// One of the worlds the crate generates: `paper_office` (the paper's), `clutter`,
    /// `maze`, `large_office`.
    #[staticmethod]
    fn builtin(py: Python<'_>, name: &str) -> PyResult<Self> {
        World::builtin(name).map(Self::wrap).ok_or_else(|| {
            errors::map(
                py,
                format!(
                    "{name}: not a built-in world; the built-in worlds are {}",
                    map::BUILTIN.join(", ")
                ),
            )
        })
    }

    /// A world from an occupancy array `(height, width)` in nav_msgs/OccupancyGrid's
    /// layout and values: row 0 at the bottom (the origin's side), column 0 at the
    /// origin's side, values −1 (unknown) or 0–100 (a value ≥ `lethal_threshold` blocks;
    /// a boolean array: True blocks). `resolution` is metres per cell; `origin` the
    /// lower-left corner of cell (0, 0) and the map's yaw: `(x, y, yaw)` in metres and
    /// radians, as a map_server YAML's.
    #[staticmethod]
    #[pyo3(signature = (occupancy, resolution, origin = (0.0, 0.0, 0.0), *, name = "array", unknown = "blocked", lethal_threshold = 100))]
    fn from_array(
        py: Python<'_>,
        occupancy: &Bound<'_, PyAny>,
        resolution: f64,
        origin: (f64, f64, f64),
        name: &str,
        unknown: &str,
        lethal_threshold: i64,
    ) -> PyResult<Self> {
        let opts = options(py, unknown, lethal_threshold, None)?;
        // A boolean array blocks where True (1 would be below any lethal threshold).
        let is_bool = occupancy
            .getattr("dtype")
            .and_then(|d| d.getattr("kind"))
            .is_ok_and(|k| k.extract::<String>().is_ok_and(|k| k == "b"));
        let ints: PyArrayLike2<'_, i64, AllowTypeChange> = occupancy.extract().map_err(|_| {
            errors::param_msg(
                py,
                "occupancy",
                "the array given",
                "must be a 2-D array of integers −1–100 or of booleans",
            )
        })?;
        let a = ints
            .as_array()
            .mapv(|v| if is_bool && v != 0 { 100 } else { v });
        let (h, w) = a.dim();
        let mut cells = Vec::with_capacity(h * w);
        for ((j, i), &v) in a.indexed_iter() {
            let value = match v {
                -1 => None,
                0..=100 => Some(v as u8),
                _ => {
                    return Err(errors::param_msg(
                        py,
                        "occupancy",
                        format!("[{j}, {i}] = {v}"),
                        "an occupancy is −1 (unknown) or 0–100",
                    ))
                }
            };
            cells.push(map::cell_of(value, &opts));
        }
        if !origin.2.is_finite() || origin.2.abs() > 1e4 {
            return Err(errors::param_msg(
                py,
                "origin",
                format!("{origin:?}"),
                "the yaw must be finite radians",
            ));
        }
        let omap = OccupancyMap {
            name: name.to_string(),
            width: w,
            height: h,
            resolution,
            origin: Point::new(origin.0, origin.1),
            cells,
        };
        let mut world = World::try_from_map(omap).map_err(|e| errors::param(py, &e))?;
        world.frame.yaw = origin.2;
        world.semantics = MapSemantics {
            mode: "occupancy_grid".into(),
            options: opts,
            path: None,
            origin_yaw: origin.2,
            frame_id: None,
        };
        Ok(Self::wrap(world))
    }

    /// The cells as an int8 array `(height, width)`: 0 free, 100 occupied, −1 unknown
    /// (as read: unknown cells read as free with `unknown="free"` are 0), row 0 at the
    /// bottom, as `from_array` takes it.
    fn to_array<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i8>>> {
        let m = &self.world.map;
        let data: Vec<i8> = m.cells.iter().map(occupancy).collect();
        let a = Array2::from_shape_vec((m.height, m.width), data)
            .map_err(|e| errors::map(py, e.to_string()))?;
        Ok(PyArray2::from_owned_array(py, a))
    }

    /// The world's name (the map file's stem, or the built-in name).
    #[getter]
    fn name(&self) -> String {
        self.world.name().to_string()
    }

    /// Metres per cell.
    #[getter]
    fn resolution(&self) -> f64 {
        self.world.resolution()
    }

    /// Columns.
    #[getter]
    fn width(&self) -> usize {
        self.world.map.width
    }

    /// Rows.
    #[getter]
    fn height(&self) -> usize {
        self.world.map.height
    }

    /// `(x, y, yaw)`: the lower-left corner of cell (0, 0) in the world frame, metres,
    /// and the map's yaw, radians.
    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        let o = self.world.frame.to_world(self.world.map.origin);
        (o.x, o.y, self.world.frame.yaw)
    }

    /// Content hash of the map (the records' `world_hash`).
    #[getter]
    fn world_hash(&self) -> String {
        map::world_hash(&self.world.map)
    }

    /// How the map's values became cells (the records' `map`), as a dict.
    #[getter]
    fn semantics(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        errors::to_py(py, &self.world.semantics)
    }

    fn __repr__(&self) -> String {
        let m = &self.world.map;
        format!(
            "World({:?}, {} × {} cells at {} m)",
            m.name, m.width, m.height, m.resolution
        )
    }

    /// Pickles as the cells, the scale, the origin and the reading semantics.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let w = &slf.get().world;
        let m = &w.map;
        let cells: Vec<u8> = m.cells.iter().map(|c| occupancy(c) as u8).collect();
        let semantics =
            serde_json::to_string(&w.semantics).map_err(|e| errors::map(py, e.to_string()))?;
        let state = (
            m.name.clone(),
            m.width,
            m.height,
            m.resolution,
            (
                m.origin.x,
                m.origin.y,
                w.frame.pivot.x,
                w.frame.pivot.y,
                w.frame.yaw,
            ),
            PyBytes::new(py, &cells),
            semantics,
        );
        let ctor = py.get_type::<PyWorld>().getattr("_from_state")?;
        PyTuple::new(
            py,
            [
                ctor.into_any(),
                PyTuple::new(py, [state.into_pyobject(py)?.into_any()])?.into_any(),
            ],
        )
    }

    #[staticmethod]
    #[allow(clippy::type_complexity)]
    fn _from_state(
        py: Python<'_>,
        state: (
            String,
            usize,
            usize,
            f64,
            (f64, f64, f64, f64, f64),
            Vec<u8>,
            String,
        ),
    ) -> PyResult<Self> {
        let (name, width, height, resolution, o, cells, semantics) = state;
        let cells = cells
            .iter()
            .map(|&b| match b as i8 {
                0 => Cell::Free,
                100 => Cell::Occupied,
                _ => Cell::Unknown,
            })
            .collect();
        let omap = OccupancyMap {
            name,
            width,
            height,
            resolution,
            origin: Point::new(o.0, o.1),
            cells,
        };
        let mut world = World::try_from_map(omap).map_err(|e| errors::param(py, &e))?;
        world.frame.pivot = Point::new(o.2, o.3);
        world.frame.yaw = o.4;
        world.semantics = serde_json::from_str(&semantics)
            .map_err(|e| errors::map(py, format!("a pickled World's semantics: {e}")))?;
        Ok(Self::wrap(world))
    }
}
