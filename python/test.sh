#!/usr/bin/env bash
# The Python package's whole check (issue 29), run by tests/python.rs under `cargo test`:
# a fresh virtual environment, `pip install ./python` (maturin builds the binding crate),
# the pytest suite, the examples (the user's pytest, the process-pool sweep, the Dask
# LocalCluster sweep), `mypy --strict` over the examples and stubtest over the stubs.
#
#   bash python/test.sh [VENV]     # VENV default target/python-venv
#
# Exit 77: the environment could not be set up (no venv module, PyPI unreachable);
# any other failure is the package's.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=$(realpath -m "${1:-target/python-venv}")
py=${PYTHON:-python3}
if [ ! -x "$venv/bin/python" ]; then
  "$py" -m venv "$venv" || { echo "cannot make a virtual environment with $py" >&2; exit 77; }
fi
pip=("$venv/bin/python" -m pip --disable-pip-version-check -q)
"${pip[@]}" install "maturin>=1.9,<2" "numpy>=1.21" pytest shapely mypy matplotlib "dask[distributed]" ||
  { echo "cannot install the test dependencies from PyPI" >&2; exit 77; }
# The binding crate builds in its own target folder: this runs inside `cargo test`, which
# holds the workspace's.
export CARGO_TARGET_DIR="$PWD/target/python-build"
"${pip[@]}" install --force-reinstall --no-deps ./python
cd "$(mktemp -d)"  # import the installed package, never python/smoothpath/ itself
root=$OLDPWD
"$venv/bin/python" -c "import smoothpath, sys; print('smoothpath', smoothpath.__version__, 'from', smoothpath.__file__, 'on', sys.version.split()[0])"
"$venv/bin/python" -m pytest -q -p no:cacheprovider "$root/python/tests" "$root/examples/python/test_my_path.py"
(cd "$root/examples/python" && "$venv/bin/python" sweep.py --trials 6 --out "$OLDPWD/sweep.png" &&
  "$venv/bin/python" sweep_dask.py --trials 6 --out "$OLDPWD/sweep_dask.png")
"$venv/bin/python" -m mypy --strict --config-file "$root/examples/python/mypy.ini" --cache-dir "$PWD/.mypy" "$root/examples/python"
"$venv/bin/python" -m mypy.stubtest smoothpath._smoothpath --allowlist "$root/python/stubtest-allowlist.txt" --mypy-config-file "$root/examples/python/mypy.ini"
echo "python package: tests, examples, mypy --strict and stubtest passed"
