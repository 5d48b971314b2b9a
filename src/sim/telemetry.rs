//! Per-step telemetry of runs, as a table to plot: one row per step and run.
//!
//! The physics engine keeps poses in f32, so positions carry about 1e-6 m of float noise
//! at 10 m and 4e-6 m at 50 m; every value is rounded to 1e-6 (metres, radians, seconds,
//! m/s) rather than printed with digits it does not have.

use serde_json::{json, Value};

use super::SimReport;
use crate::geom::wrap_angle;

/// The columns, in order (`in_contact` is 0 or 1).
pub const COLUMNS: [&str; 13] = [
    "path",
    "t",
    "x",
    "y",
    "theta",
    "vx",
    "vy",
    "omega",
    "speed",
    "cross_track",
    "clearance",
    "in_contact",
    "progress",
];

use super::metrics::round6;

/// The numeric columns of one run (all but `path`), one row per step. `omega` is the
/// heading's change over the step before (0 at the start).
pub fn rows(run: &SimReport) -> Vec<[f64; 12]> {
    let traj = run.trajectory.as_deref().unwrap_or(&[]);
    traj.iter()
        .enumerate()
        .map(|(k, p)| {
            let s = run.telemetry.get(k).copied().unwrap_or_default();
            let omega = if k == 0 {
                0.0
            } else {
                wrap_angle(p[3] - traj[k - 1][3]) / run.dt
            };
            let contact = run.contact_flags.get(k).copied().unwrap_or(false);
            [
                p[0],
                p[1],
                p[2],
                p[3],
                s.vx,
                s.vy,
                omega,
                s.vx.hypot(s.vy),
                s.cross_track,
                s.clearance,
                contact as u8 as f64,
                s.progress,
            ]
            .map(round6)
        })
        .collect()
}

/// CSV with a header row, runs one after another.
pub fn csv(runs: &[SimReport]) -> String {
    let mut out = COLUMNS.join(",");
    out.push('\n');
    for run in runs {
        for r in rows(run) {
            out.push_str(&run.path);
            for v in r {
                out.push(',');
                out.push_str(&v.to_string());
            }
            out.push('\n');
        }
    }
    out
}

/// JSON: `{"columns": [...], "runs": [{"path": …, "<column>": [values…], …}]}`.
pub fn json(runs: &[SimReport]) -> Value {
    let runs: Vec<Value> = runs
        .iter()
        .map(|run| {
            let rows = rows(run);
            let mut m = serde_json::Map::new();
            m.insert("path".into(), json!(run.path));
            for (c, name) in COLUMNS[1..].iter().enumerate() {
                let col: Vec<f64> = rows.iter().map(|r| r[c]).collect();
                m.insert((*name).into(), json!(col));
            }
            Value::Object(m)
        })
        .collect();
    json!({ "columns": COLUMNS, "runs": runs })
}
