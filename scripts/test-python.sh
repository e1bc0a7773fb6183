#!/usr/bin/env bash
# The Python package's tests: a venv in target/py-venv (made once, with python3's venv module),
# the build and test tools from PyPI, the package built from crates/python by pip (maturin, in
# the release profile and the workspace's target/, so the dependencies `cargo run --release`
# and `cargo test --release` built are reused: only pyo3 and the binding compile), then pytest.
# Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."

venv=target/py-venv
python=${PYTHON:-python3}
if ! command -v "$python" >/dev/null 2>&1; then
  echo "scripts/test-python.sh: the Python tests need $python (3.9 or newer) with its venv module" >&2
  exit 2
fi
step() { echo "== python: $1" >&2; SECONDS=0; }
took() { echo "   (${SECONDS} s)" >&2; }

step "venv and tools"
[ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
"$venv/bin/python" -m pip install -q --disable-pip-version-check \
  "maturin>=1.7,<2" "gymnasium>=1.0,<2" "numpy>=1.21" "pytest>=7" "pandas>=2"
took

step "build and install ur5cell (crates/python)"
# maturin runs cargo: the venv's bin first, so the build finds maturin and the venv's python.
PATH="$PWD/$venv/bin:$PATH" "$venv/bin/python" -m pip install -q --disable-pip-version-check \
  --no-build-isolation --no-deps --force-reinstall ./crates/python
took

step "pytest"
"$venv/bin/python" -m pytest -q crates/python/tests "$@"
took
