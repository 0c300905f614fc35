"""Shared helpers: the CLI built by cargo (EPIFLEX_EXE, else target/release)."""
import json
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.environ.get("EPIFLEX_EXE", os.path.join(ROOT, "target", "release", "epiflex"))


def run(*args):
    """The CLI's result: (exit code, stdout, stderr)."""
    out = subprocess.run([EXE, *map(str, args)], capture_output=True, text=True)
    return out.returncode, out.stdout, out.stderr


def cli(*args):
    """The CLI's --json, parsed (the command must succeed)."""
    code, out, err = run(*args, "--json")
    assert code == 0, err
    return json.loads(out)


def cli_error(*args):
    """The CLI's error message (the command must fail): stderr without 'error: '."""
    code, _, err = run(*args)
    assert code != 0
    return code, err.strip().removeprefix("error: ").splitlines()[0]


@pytest.fixture(scope="session", autouse=True)
def _the_cli_is_built():
    if not os.path.exists(EXE):
        pytest.fail(f"the CLI is not built at {EXE}: run cargo build --release first")
