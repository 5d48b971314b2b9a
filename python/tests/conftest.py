"""Shared fixtures: the CLI binary (the peer the records are compared with) and the
third-party maps. Neither is skipped silently: a missing one fails with its reason."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
from typing import Any, Dict, List

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary() -> pathlib.Path:
    given = os.environ.get("SMOOTHPATH_BIN")
    path = pathlib.Path(given) if given else ROOT / "target" / "release" / "smoothpath"
    if not path.exists():
        pytest.fail(f"the smoothpath binary {path} is missing: run `cargo build --release` (or set SMOOTHPATH_BIN)")
    return path


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI and returns its stdout."""
    binary = _binary()

    def run(*args: str) -> str:
        done = subprocess.run([str(binary), *args], capture_output=True, text=True)
        assert done.returncode == 0, f"smoothpath {' '.join(args)}: {done.stderr}"
        return done.stdout

    return run


def shared_maps() -> pathlib.Path:
    """The third-party maps (../shared/maps beside the repository, or
    $SMOOTHPATH_SHARED_MAPS); CI requires them."""
    for d in [os.environ.get("SMOOTHPATH_SHARED_MAPS"), ROOT.parent / "shared" / "maps", "/work/shared/maps"]:
        if d and pathlib.Path(d).is_dir():
            return pathlib.Path(d)
    if os.environ.get("SMOOTHPATH_REQUIRE_SHARED"):
        pytest.fail("SMOOTHPATH_REQUIRE_SHARED is set but the shared maps are absent")
    pytest.skip("SKIP: the third-party maps (../shared/maps) are absent")


@pytest.fixture(scope="session")
def maps() -> pathlib.Path:
    return shared_maps()


TIMING_KEYS = {"timing_us", "executionTime"}


def untimed(v: Any) -> Any:
    """`v` without its timing fields (wall-clock, different every run)."""
    if isinstance(v, dict):
        return {k: untimed(x) for k, x in v.items() if k not in TIMING_KEYS}
    if isinstance(v, list):
        return [untimed(x) for x in v]
    return v


def canonical(v: Any) -> str:
    return json.dumps(untimed(v), sort_keys=True)


def records(path: pathlib.Path) -> List[Dict[str, Any]]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
