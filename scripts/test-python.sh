#!/usr/bin/env bash
# The Python package's tests, run by `cargo test --release` (tests/python.rs):
# the package built and installed into a venv (target/python-venv, reused) with
# what its tests need (python/requirements-test.txt), then its tests (the API
# against the CLI, errors, threads, Ctrl-C, Dask, tyssue, the docstrings'
# examples, the quickstart notebook). Needs a Python >= 3.9 (Debian's is
# installed where there is none) and EPIFLEX_EXE, the CLI to compare against.
set -euo pipefail
cd "$(dirname "$0")/.."
: "${EPIFLEX_EXE:?the CLI to compare against (tests/python.rs sets it)}"

py=${PYTHON:-python3}
if ! command -v "$py" >/dev/null 2>&1; then
  echo "scripts/test-python.sh: no $py; installing Debian's python3" >&2
  apt-get update -qq && apt-get install -y -qq python3 python3-venv python3-pip >/dev/null
fi
"$py" -c 'import sys; assert sys.version_info >= (3, 9), sys.version' ||
  { echo "scripts/test-python.sh: the Python package needs Python >= 3.9" >&2; exit 1; }
venv=$(realpath -m "${EPIFLEX_VENV:-target/python-venv}")
if [[ ! -x "$venv/bin/python" ]]; then
  "$py" -m venv "$venv" || {
    echo "scripts/test-python.sh: cannot create a venv; installing python3-venv" >&2
    apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
    "$py" -m venv "$venv"
  }
fi
vpy="$venv/bin/python"
"$vpy" -m pip install -q --disable-pip-version-check -r python/requirements-test.txt
# the package exactly as a user installs it (maturin builds the abi3 wheel), in
# a target folder of its own: the cargo running this test holds target/'s lock
CARGO_TARGET_DIR=$(realpath -m target/python-build) \
  "$vpy" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps ./python
# from outside the source tree: the installed package, not python/src
(cd python/tests && "$vpy" -m pytest -q -p no:cacheprovider .)
