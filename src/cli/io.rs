//! How a command reads its inputs (the global flags, converted once) and writes its
//! outputs (all or none, stdout checked).

use std::sync::Arc;

use anyhow::{bail, Context, Result};

use smoothpath::world::World;

/// How this invocation reads its inputs: the global flags `--unknown`,
/// `--lethal-threshold`, `--resolution`, `--max-cells`, `--max-file-bytes` and
/// `--map-topic`, converted once and handed to the subcommand as a value (no process-wide
/// state: two invocations in one process cannot see each other's flags).
#[derive(Clone, Debug)]
pub struct Inputs {
    /// The map-reading options and input caps.
    pub options: smoothpath::map::LoadOptions,
    /// `--resolution` when given: refused for maps that state their own scale.
    resolution: Option<f64>,
    /// Where a bag given as a world keeps its occupancy grid.
    map_topic: String,
}

impl Inputs {
    /// The inputs of `options`, the `--resolution` given (if any) and `--map-topic`.
    pub fn new(
        options: smoothpath::map::LoadOptions,
        resolution: Option<f64>,
        map_topic: String,
    ) -> Self {
        Inputs {
            options,
            resolution,
            map_topic,
        }
    }

    /// The cap on a text input read whole (`--max-file-bytes`).
    pub fn max_file_bytes(&self) -> u64 {
        self.options.max_file_bytes
    }

    /// Loads `--world` (a built-in name, a YAML / MovingAI path or a ROS 2 bag), shared:
    /// every pipeline prepared on it holds the one copy.
    pub fn load_world(&self, arg: &str) -> Result<Arc<World>> {
        self.load_world_as(arg, "--world")
    }

    /// [`Inputs::load_world`] for a map named by `flag`. `--resolution` is refused unless
    /// the map is a MovingAI `.map` (the others state their own scale).
    pub fn load_world_as(&self, arg: &str, flag: &str) -> Result<Arc<World>> {
        let opts = self.options;
        if let Some(r) = self.resolution {
            if !arg.ends_with(".map") {
                bail!("--resolution {r} applies to MovingAI .map files; {flag} {arg} states its own scale");
            }
        }
        let path = std::path::Path::new(arg);
        if smoothpath::ros::is_bag(path) {
            let topic = self.map_topic.as_str();
            let world = smoothpath::ros::load_map(path, topic, &opts)
                .with_context(|| format!("{flag} {arg} (--map-topic {topic})"))?;
            warn_rotated(&world, flag, arg);
            return Ok(Arc::new(world));
        }
        let is_builtin = smoothpath::map::BUILTIN.contains(&arg);
        if !is_builtin && std::fs::symlink_metadata(arg).is_err() {
            bail!("{flag} {arg}: {}", unknown_world(arg));
        }
        let world = World::resolve_with(arg, &opts).with_context(|| format!("{flag} {arg}"))?;
        warn_rotated(&world, flag, arg);
        Ok(Arc::new(world))
    }
}

/// Says, on stderr, that a rotated map is planned in its own frame.
fn warn_rotated(world: &World, flag: &str, arg: &str) {
    if !world.frame.is_identity() {
        eprintln!(
            "warning: {flag} {arg}: origin yaw {} rad: planned and simulated in the map's own \
frame (the image turned about its origin); plan and simulate read and write world-frame \
coordinates, experiment and bench write map-frame ones (records carry map.origin_yaw)",
            world.frame.yaw
        );
    }
}

/// What to say of a `--world` that is neither a built-in name nor a file: the built-ins,
/// and the closest of them when the name looks like a typo of one.
fn unknown_world(arg: &str) -> String {
    let names = smoothpath::map::BUILTIN;
    let closest = names
        .iter()
        .map(|n| (edit_distance(arg, n), *n))
        .min()
        .filter(|(d, n)| *d <= 2.max(n.len() / 4));
    let hint = closest.map_or(String::new(), |(_, n)| format!("did you mean `{n}`? "));
    format!(
        "no such file, and not a built-in world; {hint}the built-in worlds are {} (or give a map_server YAML, a MovingAI .map file or a ROS 2 bag)",
        names.join(", ")
    )
}

/// Levenshtein distance between two short names.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + (ca != *cb) as usize).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Writes `bytes` to `target`, or to stdout when it is `-`.
pub fn write_output(target: &std::path::Path, bytes: &[u8]) -> Result<()> {
    let mut outs = Outputs::default();
    outs.add(target, bytes.to_vec());
    outs.commit()
}

/// The outputs of one command, written all or none: files are staged as temporary
/// files and renamed into place, then stdout is written. A failure at any step removes
/// the staged files and undoes the renames, so no output of a failed command is left
/// behind and every file it would have replaced is as it was.
#[derive(Default)]
pub struct Outputs(Vec<(std::path::PathBuf, Vec<u8>)>);

impl Outputs {
    /// Adds one output (`-` is stdout).
    pub fn add(&mut self, target: &std::path::Path, bytes: Vec<u8>) {
        self.0.push((target.to_path_buf(), bytes));
    }

    /// Writes every output, or none: a file that cannot be staged or renamed into place
    /// leaves every target as it was (see `smoothpath::output::Staged`).
    pub fn commit(self) -> Result<()> {
        let mut staged = smoothpath::output::Staged::new();
        for (target, bytes) in self.0.iter().filter(|(t, _)| t.as_os_str() != "-") {
            staged
                .add(target, bytes)
                .with_context(|| format!("writing {}", target.display()))?;
        }
        let done = staged
            .commit_keeping()
            .context("writing the outputs (none was written)")?;
        for (_, bytes) in self.0.iter().filter(|(t, _)| t.as_os_str() == "-") {
            if let Err(e) = write_stdout(bytes) {
                done.undo();
                return Err(e).context("writing to stdout (no file was written)");
            }
        }
        done.finish();
        Ok(())
    }
}

/// The name of the bag written into `dir`: the folder's own name (rosbag2 names its
/// MCAP file `NAME_0.mcap`).
pub fn bag_name(dir: &std::path::Path) -> String {
    dir.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty() && s != "." && s != "..")
        .unwrap_or_else(|| "bag".into())
}

/// Adds a bag's files (inside `dir`) to the outputs, written with the others or not at all.
pub fn add_bag(outs: &mut Outputs, dir: &std::path::Path, bag: smoothpath::ros::Bag) {
    for (name, bytes) in bag.files {
        outs.add(&dir.join(name), bytes);
    }
}

/// Whether the process started with stdout closed: Rust's runtime then reopens it as
/// `/dev/null` read-write (a shell's `> /dev/null` opens it write-only), so output would
/// vanish while the command reports success.
#[cfg(unix)]
fn stdout_was_closed(f: &std::fs::File) -> bool {
    use std::os::unix::fs::{FileTypeExt, MetadataExt};
    let (Ok(meta), Ok(null)) = (f.metadata(), std::fs::metadata("/dev/null")) else {
        return false;
    };
    let is_null = meta.file_type().is_char_device() && meta.rdev() == null.rdev();
    is_null && opened_read_write(f)
}

#[cfg(target_os = "linux")]
fn opened_read_write(f: &std::fs::File) -> bool {
    use rustix::fs::{fcntl_getfl, OFlags};
    fcntl_getfl(f).is_ok_and(|fl| fl & OFlags::RWMODE == OFlags::RDWR)
}

#[cfg(all(unix, not(target_os = "linux")))]
fn opened_read_write(_: &std::fs::File) -> bool {
    false
}

/// Writes to stdout through a duplicate of its descriptor: Rust's `Stdout` silently
/// drops writes to a closed descriptor (EBADF), which would make `--json -` with stdout
/// closed a silent success.
fn write_stdout(bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        let fd = std::io::stdout().as_fd().try_clone_to_owned()?;
        let mut f = std::fs::File::from(fd);
        if stdout_was_closed(&f) {
            return Err(std::io::Error::other("stdout is closed"));
        }
        f.write_all(bytes)?;
        f.flush()
    }
    #[cfg(not(unix))]
    {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes)?;
        out.flush()
    }
}
