//! `merge`: shards' record files into one result set.

use anyhow::{Context, Result};

use smoothpath::experiment::{copy_records, read_records, write_results, ExperimentMeta, Setup};
use smoothpath::output::{resolve_out, Access, OutLock};

use super::experiment::{begin_set, command_line, MergeArgs};

/// The `setup` (robot, controller, safety) of the first record of `file` (every record
/// of one experiment has the same: its parameters are in the identity's hash).
fn first_setup(file: &std::path::Path) -> Result<Option<Setup>> {
    let mut line = Vec::new();
    let mut reader = std::io::BufReader::new(smoothpath::input::open_regular(file)?);
    let cap = smoothpath::input::MAX_RECORD_BYTES;
    smoothpath::input::read_line_capped(&mut reader, &mut line, cap, 1)?;
    /// The one key read here.
    #[derive(serde::Deserialize)]
    struct WithSetup {
        #[serde(default)]
        setup: Option<Setup>,
    }
    let r: WithSetup = serde_json::from_slice(&line)
        .with_context(|| format!("{}: line 1: setup", file.display()))?;
    Ok(r.setup)
}

/// Runs `merge`.
pub(super) fn merge(a: MergeArgs) -> Result<()> {
    let out = resolve_out(&a.out).with_context(|| format!("--out {}", a.out.display()))?;
    let _lock = OutLock::acquire(&out, Access::Whole)
        .with_context(|| format!("--out {}", a.out.display()))?;
    let (trials, at, identity) = read_records(&a.files)?;
    let world = trials
        .iter()
        .find_map(|t| t.plan.as_ref().ok().map(|p| p.world.clone()))
        .unwrap_or_default();
    let mut meta = ExperimentMeta::new(world, command_line(), &identity, first_setup(&a.files[0])?);
    meta.merged_from = Some(a.files.clone());
    let set = begin_set(&out, &a.out)?;
    let records = set.dir().join("trials.jsonl");
    smoothpath::output::write_atomic_with(&records, |w| copy_records(&a.files, &at, (0, 1), w))
        .with_context(|| format!("--out {}: writing trials.jsonl", a.out.display()))?;
    let written = write_results(set.dir(), &meta, &trials)?;
    set.commit()
        .with_context(|| format!("--out {}: committing the result set", a.out.display()))?;
    print!("{}", super::summary::summary_text(&meta, &written, &a.out));
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
