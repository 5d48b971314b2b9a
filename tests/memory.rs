//! A batch's memory does not grow with its trial count: the trials stream through the
//! journal into the table files as they finish and are never held (issue 24: 1.3 KB a
//! trial were kept, 13 GB at 10⁷ trials). Measured as the peak resident set (`VmHWM`)
//! of the process, read while it is held at the end of its run by the test hook.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::fresh_dir;

/// Peak resident memory, kB, of `experiment --no-sim --trials N` once it has written and
/// committed its whole result set.
fn peak_kb(trials: usize, dir: &Path) -> u64 {
    let out = dir.join(format!("set-{trials}"));
    let release = dir.join(format!("release-{trials}"));
    let reached = dir.join(format!("release-{trials}.reached"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_smoothpath"))
        .args(["experiment", "--no-sim", "--threads", "2", "--trials"])
        .arg(trials.to_string())
        .arg("--out")
        .arg(&out)
        .env(
            "SMOOTHPATH_TEST_HOOK",
            format!("committed:pause={}", release.display()),
        )
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !reached.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(
            t0.elapsed() < Duration::from_secs(600),
            "never reached the end"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    let hwm = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/PID/status");
    std::fs::write(&release, "").unwrap();
    assert!(child.wait().unwrap().success());
    // The whole set was written: one record and one Table 2 row per trial.
    let rows = std::fs::read_to_string(out.join("table2.csv")).unwrap();
    assert_eq!(rows.lines().count(), trials + 1);
    hwm
}

#[test]
fn ten_times_the_trials_take_no_more_memory() {
    if !Path::new("/proc/self/status").exists() {
        common::skip("no /proc on this system to read the peak memory from");
        return;
    }
    let dir = fresh_dir("memory");
    let small = peak_kb(600, &dir);
    let large = peak_kb(6000, &dir);
    eprintln!("peak resident memory: 600 trials {small} kB, 6000 trials {large} kB");
    // Holding the compacted trials grew the peak by about 2 kB a trial: 10 MB here.
    assert!(
        large < small + 3000,
        "6000 trials peak at {large} kB against {small} kB for 600: memory grows with the count"
    );
    assert!(
        large < 100_000,
        "peak {large} kB is over the stated 100 MB bound"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
