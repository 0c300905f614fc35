#!/usr/bin/env bash
# The Python package's tests, run by `cargo test --release` (cli/tests/it/bindings.rs)
# against the extension and the CLI that same build made: a venv
# (target/python-venv, reused) with what the tests need
# (python/requirements-test.txt, installed by uv), the package laid out as its
# wheel lays it out (target/python-pkg: python/src/epiflex and the extension),
# then its tests (the API against the CLI, errors, threads, Ctrl-C, Dask, tyssue,
# the docstrings' examples, the quickstart notebook). Needs a Python >= 3.9
# (Debian's is installed where there is none), EPIFLEX_EXE (the CLI to compare
# against) and EPIFLEX_EXTENSION (the built lib_epiflex.so).
set -euo pipefail
cd "$(dirname "$0")/.."
: "${EPIFLEX_EXE:?the CLI to compare against (cli/tests/it/bindings.rs sets it)}"
: "${EPIFLEX_EXTENSION:?the built extension, lib_epiflex.so (cli/tests/it/bindings.rs sets it)}"

py=${PYTHON:-python3}
if ! command -v "$py" >/dev/null 2>&1; then
  echo "scripts/test-python.sh: no $py; installing Debian's python3" >&2
  apt-get update -qq && apt-get install -y -qq python3 python3-pip >/dev/null
fi
"$py" -c 'import sys; assert sys.version_info >= (3, 9), sys.version' ||
  { echo "scripts/test-python.sh: the Python package needs Python >= 3.9" >&2; exit 1; }

# uv installs the test requirements in seconds where pip takes a minute and a
# half (it unpacks in parallel and compiles no bytecode up front)
tools=$(realpath -m target/python-tools)
uv="$tools/bin/uv"
if [[ ! -x "$uv" ]]; then
  "$py" -m pip install -q --disable-pip-version-check --target "$tools" uv==0.13.15 2>/dev/null || {
    echo "scripts/test-python.sh: no pip for $py; installing Debian's python3-pip" >&2
    apt-get update -qq && apt-get install -y -qq python3-pip >/dev/null
    "$py" -m pip install -q --disable-pip-version-check --target "$tools" uv==0.13.15
  }
fi

venv=$(realpath -m "${EPIFLEX_VENV:-target/python-venv}")
[[ -x "$venv/bin/python" ]] || "$uv" venv -q --python "$py" "$venv"
vpy="$venv/bin/python"
"$uv" pip install -q --python "$vpy" -r python/requirements-test.txt

# the package as maturin lays out its wheel (python/pyproject.toml: python-source
# "src", module-name "epiflex._epiflex"): the Python sources beside the
# extension this build compiled, on the venv's path
module=$(sed -n 's/^module-name = "\(.*\)"$/\1/p' python/pyproject.toml)
[[ "$module" == "epiflex._epiflex" ]] ||
  { echo "scripts/test-python.sh: pyproject.toml's module-name is '$module', this script lays out epiflex._epiflex" >&2; exit 1; }
pkg=$(realpath -m target/python-pkg)
rm -rf "$pkg" && mkdir -p "$pkg"
cp -r python/src/epiflex "$pkg/"
cp "$EPIFLEX_EXTENSION" "$pkg/epiflex/_epiflex.abi3.so"
site=$("$vpy" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
echo "$pkg" > "$site/epiflex-under-test.pth"
# bytecode written as modules are first imported (an environment that says
# not to would recompile numpy, pandas and dask in every process the tests
# start: the Dask workers, the notebook's kernel)
unset PYTHONDONTWRITEBYTECODE
# from outside the source tree: the laid-out package, not python/src
(cd python/tests && "$vpy" -m pytest -q -p no:cacheprovider .)
