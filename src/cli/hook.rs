//! Named moments of a run where a test can stop or hold it, so that tests of kills and
//! of concurrent runs are deterministic instead of timed. Off unless the environment
//! variable `SMOOTHPATH_TEST_HOOK` names the moment:
//!
//! - `POINT:abort` — the process aborts there (no destructor runs, no buffer is flushed:
//!   what a `kill -9` at that moment leaves);
//! - `POINT:pause=FILE` — the process writes its PID to `FILE.reached` and waits until
//!   `FILE` exists (at most two minutes), so a test can act while it holds that point;
//! - `POINT:fail` — the step ending there fails with an I/O error, as a full disk would.

/// Stops, holds or fails the run at `point` when the test hook names it.
pub fn point(point: &str) -> std::io::Result<()> {
    let Ok(spec) = std::env::var("SMOOTHPATH_TEST_HOOK") else {
        return Ok(());
    };
    let Some(action) = spec
        .strip_prefix(point)
        .and_then(|rest| rest.strip_prefix(':'))
    else {
        return Ok(());
    };
    if action == "abort" {
        std::process::abort();
    }
    if action == "fail" {
        return Err(std::io::Error::other(format!(
            "failed at {point} (SMOOTHPATH_TEST_HOOK)"
        )));
    }
    if let Some(file) = action.strip_prefix("pause=") {
        let release = std::path::Path::new(file);
        let _ = std::fs::write(format!("{file}.reached"), std::process::id().to_string());
        let t0 = std::time::Instant::now();
        while !release.exists() && t0.elapsed() < std::time::Duration::from_secs(120) {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }
    Ok(())
}
