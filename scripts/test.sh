#!/usr/bin/env bash
# The whole test suite, from a fresh clone with only the Rust toolchain and a
# Python 3 (>= 3.9): the Rust tests, then the Python package built and
# installed into a venv (target/python-venv, reused) with what its tests need,
# then its tests (the API against the CLI, errors, threads, Ctrl-C, Dask,
# tyssue, the docstrings' examples, the quickstart notebook).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --release
cargo build --release --bin epiflex  # the CLI the Python tests compare against

py=${PYTHON:-python3}
if ! command -v "$py" >/dev/null 2>&1; then
  echo "scripts/test.sh: no $py; installing Debian's python3" >&2
  apt-get update -qq && apt-get install -y -qq python3 python3-venv python3-pip >/dev/null
fi
"$py" -c 'import sys; assert sys.version_info >= (3, 9), sys.version' ||
  { echo "scripts/test.sh: the Python package needs Python >= 3.9" >&2; exit 1; }
venv=$(realpath -m "${EPIFLEX_VENV:-target/python-venv}")
if [[ ! -x "$venv/bin/python" ]]; then
  "$py" -m venv "$venv" || {
    echo "scripts/test.sh: cannot create a venv; installing python3-venv" >&2
    apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
    "$py" -m venv "$venv"
  }
fi
vpy="$venv/bin/python"
"$vpy" -m pip install -q --disable-pip-version-check -r python/requirements-test.txt
# the package exactly as a user installs it (maturin builds the abi3 wheel)
"$vpy" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps ./python
# from outside the source tree: the installed package, not python/src
(cd python/tests && EPIFLEX_EXE="$PWD/../../target/release/epiflex" "$vpy" -m pytest -q -p no:cacheprovider .)
