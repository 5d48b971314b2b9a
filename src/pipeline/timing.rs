//! Stage times of a query summed over every attempt that led to its plan, and the retry
//! loop the safety rounds run in.

use super::{Plan, Timing};
use std::time::Instant;

/// `p` with the time since `t` that its own timing does not hold (the searches set
/// aside) added to its planning time.
pub(super) fn charged(mut p: Plan, t: Instant) -> Plan {
    let spent = (micros(t) - p.timing.total).max(0.0);
    p.timing.plan += spent;
    p.timing.total += spent;
    p
}

pub(super) fn micros(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e6
}

pub(super) fn add_timing(t: &mut Timing, more: &Timing) {
    t.plan += more.plan;
    t.prune += more.prune;
    t.smooth += more.smooth;
    t.shortcut += more.shortcut;
    t.total += more.total;
    t.verify += more.verify;
}

/// Adds `more` to the running total `acc` (the first addition sets it).
pub(super) fn accumulate(acc: &mut Option<Timing>, more: &Timing) {
    match acc {
        None => *acc = Some(more.clone()),
        Some(t) => add_timing(t, more),
    }
}

/// `plan` with the stage times of every attempt that led to it.
pub(super) fn with_timing(mut plan: Plan, timing: Option<Timing>) -> Plan {
    plan.timing = timing.unwrap_or_default();
    plan
}

/// Runs `attempt(0)` and, while `accept` rejects the latest success, `attempt(1)` …
/// `attempt(retries)`; `on_success` sees every success. The first attempt's error is
/// returned; later errors are skipped. Returns the last success and the retries made.
pub fn retry<T, E>(
    retries: usize,
    mut attempt: impl FnMut(u64) -> Result<T, E>,
    accept: impl Fn(&T) -> bool,
    mut on_success: impl FnMut(&T),
) -> Result<(T, usize), E> {
    let mut best = attempt(0)?;
    on_success(&best);
    let mut used = 0;
    while !accept(&best) && used < retries {
        used += 1;
        if let Ok(next) = attempt(used as u64) {
            on_success(&next);
            best = next;
        }
    }
    Ok((best, used))
}
