//! `smoothpath simulate`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use clap::Args;
use serde_json::Value;

use smoothpath::experiment::Setup;
use smoothpath::figure::{run_plots, sim_figure, Drawn, Requirement};
use smoothpath::geom::Point;
use smoothpath::pathfile::{parse_columns, Columns, PathFile};
use smoothpath::pipeline::PlanReport;
use smoothpath::ros::bag::PlannedPath;
use smoothpath::sim::{telemetry, Route, SimReport, Simulation};
use smoothpath::verify::DriveModel;
use smoothpath::world::World;

use super::args::{parse_point, Inputs, LimitArgs, Outputs, PipelineArgs, PipelineConfig, SimArgs};
use super::LimitsBroken;

/// Flags of `simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// World: a built-in name, a ROS map_server YAML file, a MovingAI `.map` or a ROS 2
    /// bag (its map on --map-topic).
    #[arg(long, default_value = "paper_office")]
    pub world: String,
    /// Start X,Y in metres (plan first, then simulate).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, requires = "goal", conflicts_with = "path_file")]
    pub start: Option<Point>,
    /// Goal X,Y in metres.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, requires = "start")]
    pub goal: Option<Point>,
    /// Planner seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Follow this path instead of planning: CSV (`x,y` per line, metres, optional header),
    /// a plan JSON (its paths are chosen with --paths), or a ROS 2 bag (a folder with
    /// `metadata.yaml`, or a `.mcap` file) whose `nav_msgs/msg/Path` on --topic is driven.
    #[arg(long, required_unless_present = "start")]
    pub path_file: Option<PathBuf>,
    /// The path topic of a bag --path-file (`nav_msgs/msg/Path`, e.g. Nav2's `/plan`).
    #[arg(long, default_value = "/plan")]
    pub topic: String,
    /// Which message of --topic to drive: its index (0 is the first), `last`, or `all`
    /// (each message its own run, named TOPIC_INDEX, with its header stamp).
    #[arg(long, default_value = "last")]
    pub message: smoothpath::ros::Select,
    /// Write the runs as a ROS 2 bag into this folder (`metadata.yaml` + one MCAP file,
    /// for `ros2 bag play` and Foxglove): /map, /plan/NAME, /clock, /tf (map →
    /// NAME/base_link) and per run /NAME/odom, /NAME/footprint, /NAME/clearance,
    /// /NAME/contacts.
    #[arg(long)]
    pub bag: Option<PathBuf>,
    /// Columns of a CSV path file, by header name: X,Y or X,Y,THETA (THETA: the planned
    /// heading of the leg leaving each point, radians). Default: `x`,`y` by header, or the
    /// first two columns of a file without one.
    #[arg(long, value_delimiter = ',', num_args = 1)]
    pub columns: Option<Vec<String>>,
    /// Which paths of the plan to drive, comma-separated: raw, pruned, smoothed.
    #[arg(long, value_delimiter = ',', default_value = "raw,pruned,smoothed")]
    pub paths: Vec<String>,
    /// Write the JSON here (`-` for stdout).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Draw the driven trajectories into this PNG.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Draw the whole map in the PNG instead of cropping it to the runs.
    #[arg(long)]
    pub whole_map: bool,
    /// Plot clearance over time (with D_s), speed over time and the path's curvature
    /// along its length, one line per run, into this PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write per-step telemetry here, one row per step and run: CSV (JSON columns when
    /// the name ends in `.json`; `-` for CSV on stdout). Columns: path, t, x, y, theta,
    /// vx, vy, omega, speed, cross_track, clearance, in_contact, progress.
    #[arg(long)]
    pub telemetry: Option<PathBuf>,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// The columns of `--columns` (two or three names).
fn columns(names: &Option<Vec<String>>) -> Result<Option<Columns>> {
    let Some(n) = names else { return Ok(None) };
    match n.as_slice() {
        [x, y] => Ok(Some(Columns {
            x: x.clone(),
            y: y.clone(),
            theta: None,
        })),
        [x, y, t] => Ok(Some(Columns {
            x: x.clone(),
            y: y.clone(),
            theta: Some(t.clone()),
        })),
        _ => bail!(
            "--columns {}: expected X,Y or X,Y,THETA (header names)",
            n.join(",")
        ),
    }
}

/// Reads a CSV path file through the library's parser, naming the file in errors.
fn read_csv(path: &Path, text: &str, cols: Option<&Columns>) -> Result<PathFile> {
    let parsed = match cols {
        Some(c) => parse_columns(text, c, true),
        None => match header_headings(text) {
            Some((name, parsed)) => {
                eprintln!(
                    "{}: planned headings from its `{name}` column (radians, the heading of the leg leaving each point; --columns x,y drives without them)",
                    path.display()
                );
                parsed
            }
            None => parse_columns(text, &Columns::default(), false),
        },
    };
    parsed.map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// A header naming x, y and a heading column (`theta`, `yaw` or `heading`): the file read
/// with those headings. None when the file has no such header.
fn header_headings(
    text: &str,
) -> Option<(
    &'static str,
    std::result::Result<PathFile, smoothpath::pathfile::PathFileError>,
)> {
    use smoothpath::pathfile::PathFileError;
    ["theta", "yaw", "heading"].into_iter().find_map(|name| {
        let c = Columns {
            theta: Some(name.into()),
            ..Columns::default()
        };
        match parse_columns(text, &c, true) {
            Err(PathFileError::Header { .. } | PathFileError::NoHeader { .. }) => None,
            parsed => Some((name, parsed)),
        }
    })
}

/// The `simulate --json` document, keys in the README's order (`tool`, `version`,
/// `schema` first), pretty-printed like every other document.
#[derive(serde::Serialize)]
struct SimulateDoc<'a> {
    tool: String,
    version: &'static str,
    schema: String,
    world: &'a str,
    world_hash: String,
    map: &'a smoothpath::world::MapSemantics,
    robot: Value,
    controller: Value,
    #[serde(skip_serializing_if = "Option::is_none")]
    plan: Option<PlanDoc>,
    runs: &'a [SimReport],
}

/// The plan a run followed: planned here (the `plan --json` contract, in its order) or
/// read from a `--path-file` plan JSON (as it was given).
#[derive(serde::Serialize)]
#[serde(untagged)]
enum PlanDoc {
    Report(Box<PlanReport>),
    File(Value),
}

/// A path to simulate: its name, points and planned headings (if any).
type NamedPath = (String, Vec<Point>, Option<Vec<f64>>);

fn plan_paths(text: &str, kinds: &[String], path: &Path) -> Result<Vec<NamedPath>> {
    let kinds: Vec<&str> = kinds.iter().map(String::as_str).collect();
    let paths = smoothpath::pathfile::parse_plan_json(text, &kinds)
        .with_context(|| format!("--path-file {}", path.display()))?;
    Ok(paths
        .into_iter()
        .map(|(k, f)| (k, f.points, f.headings))
        .collect())
}

fn check_kinds(kinds: &[String]) -> Result<()> {
    for k in kinds {
        if !matches!(k.as_str(), "raw" | "pruned" | "smoothed") {
            bail!("--paths: unknown path `{k}` (expected raw, pruned, smoothed)");
        }
    }
    Ok(())
}

/// The paths of a bag `--path-file`: the messages `select` picks on `topic`, each in the
/// map's frame (checked), named after the topic (`plan`, or `plan_3` with `all`); `cap`
/// bounds what is read whole (`--max-file-bytes`).
fn bag_paths(
    f: &Path,
    topic: &str,
    select: smoothpath::ros::Select,
    world: &smoothpath::world::World,
    stamps: &mut HashMap<String, f64>,
    cap: u64,
) -> Result<Vec<NamedPath>> {
    let (found, count) = smoothpath::ros::load_paths(f, topic, select, cap)
        .with_context(|| format!("--path-file {} (--topic {topic})", f.display()))?;
    let frame = smoothpath::ros::map_frame(world);
    let base = smoothpath::ros::bag::topic_name(topic);
    let mut out = Vec::new();
    for p in found {
        if p.frame_id != frame {
            bail!(
                "--path-file {} --topic {topic} message {}: the path is in frame `{}` but the map is in `{frame}`; smoothpath does not transform between frames (record the path in the map's frame, or give the map it was planned on)",
                f.display(),
                p.index,
                p.frame_id
            );
        }
        let name = match select {
            smoothpath::ros::Select::All => format!("{base}_{}", p.index),
            _ => base.clone(),
        };
        let stamp = p.stamp.sec as f64 + p.stamp.nanosec as f64 * 1e-9;
        eprintln!(
            "{}: {topic} message {} of {count} (stamp {stamp:.3} s): {} poses, their orientations as planned headings",
            f.display(),
            p.index,
            p.points.len()
        );
        stamps.insert(name.clone(), stamp);
        out.push((name, p.points, Some(p.headings)));
    }
    Ok(out)
}

/// Whether an output flag names stdout.
fn dash(p: &Option<PathBuf>) -> bool {
    p.as_deref().is_some_and(|p| p.as_os_str() == "-")
}

/// Runs `simulate`: the paths to drive (a path file, a bag or a fresh plan), one physics
/// run each, the table, the figures and records asked for, then the limits.
pub fn run(a: SimulateArgs, inputs: &Inputs) -> Result<()> {
    let config = a.pipeline.config(&a.sim)?;
    let limits = a.limits.limits()?;
    let cols = check_args(&a)?;
    let world = inputs.load_world(&a.world)?;
    // The header stamps (seconds) of the bag messages driven, by run name.
    let mut stamps: HashMap<String, f64> = HashMap::new();
    let (plan_json, mut paths, what) = match (&a.path_file, a.start, a.goal) {
        (Some(f), _, _) => {
            let (doc, paths) = file_paths(&a, f, inputs, &world, cols.as_ref(), &mut stamps)?;
            // Path files are in the world frame; the physics runs in the map's.
            (doc, paths, format!("path file {}", f.display()))
        }
        (None, Some(start), Some(goal)) => {
            let (doc, paths, what) = planned_paths(&a, &config, &world, start, goal)?;
            (Some(doc), paths, what)
        }
        _ => bail!("give --start and --goal, or --path-file"),
    };
    if a.path_file.is_some() {
        to_map_frame(&world, &mut paths);
    }
    let drive = &config.drive;
    let sim =
        Simulation::new(&world, drive.robot.clone(), drive.controller).with_harness(drive.harness);
    let mut runs = drive_paths(&sim, &paths, &stamps)?;
    let required = a
        .limits
        .require_clearance
        .or(config.safety.map(|s| s.clearance));
    let table = summary_table(&world, &runs, required, plan_json.as_ref(), &what, drive);
    if dash(&a.json) || dash(&a.telemetry) {
        eprint!("{table}");
    } else {
        print!("{table}");
    }
    let mut outs = Outputs::default();
    let title = format!("{}: {what}", world.name());
    add_figures(&a, &mut outs, &world, drive, &title, &paths, &runs)?;
    // The figure is drawn in the image's (map) frame; the records are in the world's.
    runs.iter_mut().for_each(|r| r.turn_to_world(&world.frame));
    add_records(&a, &mut outs, &world, drive, plan_json, &paths, &runs)?;
    outs.commit()?;
    let broken: Vec<String> = runs
        .iter()
        .flat_map(|r| r.violations(&limits))
        .map(|v| v.to_string())
        .collect();
    if !broken.is_empty() {
        return Err(LimitsBroken(broken).into());
    }
    Ok(())
}

/// Checks the flags that only make sense together (before any file is read); the CSV
/// columns asked for.
fn check_args(a: &SimulateArgs) -> Result<Option<Columns>> {
    check_kinds(&a.paths)?;
    let cols = columns(&a.columns)?;
    if cols.is_some() && a.path_file.is_none() {
        bail!("--columns applies to a CSV --path-file");
    }
    if dash(&a.bag) {
        bail!("--bag -: a bag is a folder (metadata.yaml and an MCAP file); give its path");
    }
    if dash(&a.json) && dash(&a.telemetry) {
        bail!("--json - and --telemetry -: only one of them can go to stdout");
    }
    Ok(cols)
}

/// The paths of `--path-file f`: a bag's recorded plans, a plan JSON's paths (with the
/// document, echoed in the record) or a CSV's points (world frame).
fn file_paths(
    a: &SimulateArgs,
    f: &Path,
    inputs: &Inputs,
    world: &World,
    cols: Option<&Columns>,
    stamps: &mut HashMap<String, f64>,
) -> Result<(Option<PlanDoc>, Vec<NamedPath>)> {
    let cap = inputs.max_file_bytes();
    if smoothpath::ros::is_bag(f) {
        if cols.is_some() {
            bail!(
                "--columns applies to a CSV --path-file; {} is a bag",
                f.display()
            );
        }
        let paths = bag_paths(f, &a.topic, a.message, world, stamps, cap)?;
        return Ok((None, paths));
    }
    let text = smoothpath::input::read_text_capped(f, cap, "--max-file-bytes")
        .with_context(|| format!("--path-file {}", f.display()))?;
    if !text.trim_start().starts_with('{') {
        let file = read_csv(f, &text, cols)?;
        return Ok((None, vec![("file".to_string(), file.points, file.headings)]));
    }
    if cols.is_some() {
        bail!(
            "--columns applies to a CSV --path-file; {} is a plan JSON",
            f.display()
        );
    }
    // Typed and bounded first; the whole document only once it is a plan.
    let paths = plan_paths(&text, &a.paths, f)?;
    let v: Value = serde_json::from_str(&text)
        .with_context(|| format!("--path-file {}: invalid JSON", f.display()))?;
    Ok((Some(PlanDoc::File(v)), paths))
}

/// Plans from `start` to `goal` (world frame): the plan's record, the `--paths` asked
/// for and what was driven, for the figures' titles. A failed query says why, and with
/// `--png` draws where the ends are.
fn planned_paths(
    a: &SimulateArgs,
    config: &PipelineConfig,
    world: &Arc<World>,
    start: Point,
    goal: Point,
) -> Result<(PlanDoc, Vec<NamedPath>, String)> {
    let prepared = config.prepare(world)?;
    let f = world.frame;
    let ends = (f.to_map(start), f.to_map(goal));
    let planned = prepared.plan(ends.0, ends.1, a.seed);
    if let Err(e) = &planned {
        if let Some(why) = super::diagnose::of_error(world, &prepared.inflated, e) {
            eprintln!("{why}");
        }
        if let Some(png) = &a.png {
            let on = (&**world, &prepared);
            super::diagnose::write_failure_png(png, a.whole_map, on, ends, e)?;
        }
    }
    let plan = planned.with_context(|| {
        format!(
            "{}planning on {} from ({:.3}, {:.3}) to ({:.3}, {:.3})",
            if a.pipeline.safety.is_some() {
                "NO SAFE PATH: "
            } else {
                ""
            },
            world.name(),
            start.x,
            start.y,
            goal.x,
            goal.y
        )
    })?;
    let paths = a.paths.iter().map(|k| kind_path(&plan, k)).collect();
    let report = PlanReport::new(&plan, &prepared).into_world(&world.frame);
    let what = format!("{}, seed {}", prepared.describe(), a.seed);
    Ok((PlanDoc::Report(Box::new(report)), paths, what))
}

/// The path of kind `k` (`raw`, `pruned` or `smoothed`) of `plan`, with its headings.
fn kind_path(plan: &smoothpath::pipeline::Plan, k: &str) -> NamedPath {
    match k {
        "raw" => (
            k.to_string(),
            plan.raw.points.clone(),
            plan.raw.headings.clone(),
        ),
        // The pruned path of an SE(2) plan is its raw polyline.
        "pruned" => (
            k.to_string(),
            plan.pruned.points.clone(),
            plan.raw
                .headings
                .clone()
                .filter(|h| h.len() == plan.pruned.points.len()),
        ),
        _ => (
            k.to_string(),
            plan.smoothed.samples.clone(),
            plan.smoothed.headings.clone(),
        ),
    }
}

/// Path files' points and headings, world frame → the map's frame physics runs in.
fn to_map_frame(world: &World, paths: &mut [NamedPath]) {
    let f = world.frame;
    for (_, pts, headings) in paths.iter_mut() {
        pts.iter_mut().for_each(|p| *p = f.to_map(*p));
        for h in headings.iter_mut().flatten() {
            *h = f.heading_to_map(*h);
        }
    }
}

/// One physics run per path, named after it (with its bag stamp when it has one).
fn drive_paths(
    sim: &Simulation,
    paths: &[NamedPath],
    stamps: &HashMap<String, f64>,
) -> Result<Vec<SimReport>> {
    let mut runs: Vec<SimReport> = Vec::new();
    for (name, pts, headings) in paths {
        let route = Route {
            points: pts,
            headings: headings.as_deref(),
        };
        let mut r = sim
            .follow_route(&route)
            .with_context(|| format!("simulating the {name} path"))?;
        r.path = name.clone();
        r.stamp = stamps.get(name).copied();
        runs.push(r);
    }
    Ok(runs)
}

/// The table printed: a row per run, the verdicts against `required`, the plan's own
/// verdict (proven and predicted for the driving controller), then what was driven, by
/// whom, against what.
fn summary_table(
    world: &World,
    runs: &[SimReport],
    required: Option<f64>,
    plan_json: Option<&PlanDoc>,
    what: &str,
    drive: &DriveModel,
) -> String {
    let mut table = rows(runs) + &verdicts(runs, required);
    if let Some(PlanDoc::Report(r)) = plan_json {
        if let Some(s) = &r.safety {
            table.push_str(&format!("plan: {}\n", super::plan::verdict_line(s)));
        }
    }
    table.push_str(&format!(
        "{}: {what}; driven in rapier2d by {}{}\n",
        world.name(),
        drive.controller.describe(),
        required.map_or(String::new(), |d| format!(
            "; required clearance {} mm",
            smoothpath::sim::millimetres(d)
        ))
    ));
    table
}

/// `--png` (the runs over the map) and `--plot` (clearance, speed and turn rate).
fn add_figures(
    a: &SimulateArgs,
    outs: &mut Outputs,
    world: &World,
    drive: &DriveModel,
    title: &str,
    paths: &[NamedPath],
    runs: &[SimReport],
) -> Result<()> {
    let who = drive.controller.describe();
    if let Some(png) = &a.png {
        let drawn: Vec<Drawn> = paths
            .iter()
            .map(|(name, p, _)| Drawn {
                points: p,
                label: format!("{name} path (planned)"),
            })
            .collect();
        let fig = sim_figure(
            &world.map,
            &drive.robot,
            &drawn,
            &runs.iter().collect::<Vec<_>>(),
            1.0,
            format!("{title}, driven in rapier2d by {who}"),
        )
        .whole_map(a.whole_map);
        outs.add(png, fig.png_bytes()?);
    }
    if let Some(plot) = &a.plot {
        let pts: Vec<&[Point]> = paths.iter().map(|(_, p, _)| p.as_slice()).collect();
        let requirement = match (a.limits.require_clearance, a.pipeline.safety) {
            (Some(d), _) => Some(Requirement::Required(d)),
            (None, Some(d)) => Some(Requirement::Safety(d)),
            (None, None) => None,
        };
        let title = format!("{title}, driven by {who}");
        let img = run_plots(&runs.iter().collect::<Vec<_>>(), &pts, requirement, &title)?;
        let mut bytes = Vec::new();
        img.write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )?;
        outs.add(plot, bytes);
    }
    Ok(())
}

/// `--telemetry` (JSON or CSV), `--bag` and `--json`, from the runs in the world frame.
fn add_records(
    a: &SimulateArgs,
    outs: &mut Outputs,
    world: &World,
    drive: &DriveModel,
    plan_json: Option<PlanDoc>,
    paths: &[NamedPath],
    runs: &[SimReport],
) -> Result<()> {
    if let Some(t) = &a.telemetry {
        let bytes = if t.extension().is_some_and(|e| e == "json") {
            let mut t = telemetry::json(runs);
            smoothpath::output::stamp_doc(&mut t, "telemetry");
            let mut b = serde_json::to_vec(&t)?;
            b.push(b'\n');
            b
        } else {
            telemetry::csv(runs).into_bytes()
        };
        outs.add(t, bytes);
    }
    if let Some(dir) = &a.bag {
        let world_paths: Vec<PlannedPath> = paths
            .iter()
            .map(|(name, p, h)| PlannedPath {
                name,
                points: p.iter().map(|q| world.frame.to_world(*q)).collect(),
                headings: h
                    .as_ref()
                    .map(|h| h.iter().map(|t| world.frame.heading_to_world(*t)).collect()),
            })
            .collect();
        let name = super::args::bag_name(dir);
        let bag =
            smoothpath::ros::bag::simulation_bag(&name, world, &drive.robot, &world_paths, runs)?;
        super::args::add_bag(outs, dir, bag);
    }
    if let Some(json_path) = &a.json {
        let setup = Setup::new(&drive.robot, &drive.controller, &drive.harness, None);
        let doc = SimulateDoc {
            tool: format!("smoothpath {}", env!("CARGO_PKG_VERSION")),
            version: env!("CARGO_PKG_VERSION"),
            schema: smoothpath::output::schema("simulate"),
            world: world.name(),
            world_hash: smoothpath::map::world_hash(&world.map),
            map: &world.semantics,
            // Through `serde_json`'s map: keys sorted, as the document has always had them.
            robot: serde_json::to_value(&setup.robot)?,
            controller: serde_json::to_value(&setup.controller)?,
            plan: plan_json,
            runs,
        };
        let mut bytes = serde_json::to_vec_pretty(&doc)?;
        bytes.push(b'\n');
        outs.add(json_path, bytes);
    }
    Ok(())
}

/// One human-readable row per run (clearances in mm, never `-0.0`).
fn rows(runs: &[SimReport]) -> String {
    let mm = smoothpath::sim::millimetres;
    let mut s = format!(
        "{:<9} {:>8} {:>8} {:>9} {:>16} {:>16} {:>10} {:>15}\n",
        "path",
        "reached",
        "stalled",
        "contacts",
        "contact_time (s)",
        "clearance (mm)",
        "time (s)",
        "max_track (mm)"
    );
    for r in runs {
        s.push_str(&format!(
            "{:<9} {:>8} {:>8} {:>9} {:>16.2} {:>16} {:>10.2} {:>15}\n",
            r.path,
            r.reached_goal,
            r.stalled,
            r.contacts,
            r.contact_time,
            mm(r.min_clearance),
            r.duration,
            mm(r.max_tracking_error)
        ));
    }
    s
}

/// With a clearance requirement (`--require-clearance`, else `--safety`'s D_s), one
/// `SAFE` / `UNSAFE` line per run: its least clearance against it, contacts and arrival.
fn verdicts(runs: &[SimReport], required: Option<f64>) -> String {
    let Some(d) = required else {
        return String::new();
    };
    let mm = smoothpath::sim::millimetres;
    let mut s = String::new();
    for r in runs {
        let ok = r.min_clearance >= d && r.contacts == 0 && r.reached_goal;
        let arrival = if r.reached_goal {
            "reached the goal".to_string()
        } else if r.stalled {
            "stalled".to_string()
        } else {
            "did not reach the goal".to_string()
        };
        s.push_str(&format!(
            "{}: {} — least clearance {} mm {} {} mm required, {} contacts, {arrival}\n",
            r.path,
            if ok { "SAFE" } else { "UNSAFE" },
            mm(r.min_clearance),
            if r.min_clearance >= d { ">=" } else { "<" },
            mm(d),
            r.contacts
        ));
    }
    s
}
