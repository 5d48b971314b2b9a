//! The Python package (issue 29): `python/test.sh` builds it in a fresh virtual
//! environment and runs its pytest suite, the examples, `mypy --strict` and stubtest.
//! Without Python's venv module or PyPI the test says SKIP, and fails instead under
//! `SMOOTHPATH_REQUIRE_PYTHON=1` (set by `.ci/run`).

mod common;

use std::process::Command;

#[test]
fn the_python_package_builds_and_passes_its_tests() {
    let root = env!("CARGO_MANIFEST_DIR");
    let venv = format!("{root}/target/python-venv");
    let out = Command::new("bash")
        .arg(format!("{root}/python/test.sh"))
        .arg(&venv)
        .current_dir(root)
        // The suite compares with this very binary's records.
        .env("SMOOTHPATH_BIN", env!("CARGO_BIN_EXE_smoothpath"))
        .output()
        .expect("bash runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.code() == Some(77) && std::env::var_os("SMOOTHPATH_REQUIRE_PYTHON").is_none() {
        common::skip(&format!(
            "the Python environment could not be set up: {}",
            text.trim()
        ));
        return;
    }
    assert!(out.status.success(), "python/test.sh failed:\n{text}");
    // Every stage ran, and pytest ran tests (a collection of none would pass silently).
    assert!(text.contains("passed"), "{text}");
    assert!(
        text.contains("python package: tests, examples, mypy --strict and stubtest passed"),
        "{text}"
    );
    eprintln!(
        "{}",
        text.lines()
            .filter(|l| l.contains("passed") || l.starts_with("smoothpath "))
            .collect::<Vec<_>>()
            .join("\n")
    );
}
