"""epiflex.dask.sweep on a LocalCluster of 2 worker processes on loopback
equals the CLI's sweep, failed points included."""
import csv
import os

import pandas as pd
import pytest

import epiflex
from conftest import ROOT, run

distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=None,
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def cli_rows(cfg, tmp_path):
    out = tmp_path / "cli.csv"
    code, _, err = run("sweep", cfg, "--out", out)
    assert code == 0, err
    rows = list(csv.reader(open(out)))
    return epiflex._frame(rows[0], rows[1:])


def test_dask_sweep_equals_the_cli_sweep(client, tmp_path):
    cfg = os.path.join(ROOT, "figures", "2c.toml")
    seen = []
    got = epiflex.dask.sweep(cfg, client=client, chunk=3, progress=lambda d, t: seen.append(d))
    pd.testing.assert_frame_equal(got, cli_rows(cfg, tmp_path))
    assert seen[0] == 0 and seen[-1] == len(got) and seen == sorted(seen)


def test_failed_points_are_recorded_as_in_the_cli(client, tmp_path):
    cfg = tmp_path / "f.toml"
    cfg.write_text('task = "threshold"\n[params]\nn_cells = 20\n[sweep]\n'
                   'delta = [0.0, 0.5, 5.0, 1.0]\nbm_rigidity = [0.0, 0.1]\n')
    got = epiflex.dask.sweep(cfg, client=client, chunk=3)
    want = cli_rows(cfg, tmp_path)
    pd.testing.assert_frame_equal(got, want)
    failed = got[got["status"] == "failed"]
    assert len(failed) == 2 and failed["message"].str.contains("parameter delta = 5").all()
    # the default client, and a dict config
    with client.as_current():
        as_dict = {"task": "threshold", "params": {"n_cells": 20},
                   "sweep": {"delta": [0.0, 0.5, 5.0, 1.0], "bm_rigidity": [0.0, 0.1]}}
        pd.testing.assert_frame_equal(epiflex.dask.sweep(as_dict), want)


def test_a_bad_config_fails_before_any_task(client):
    with pytest.raises(epiflex.ParameterError, match="task"):
        epiflex.dask.sweep({"task": "nothing"}, client=client)
    with pytest.raises(epiflex.ParameterError, match="chunk"):
        epiflex.dask.sweep({"task": "threshold"}, client=client, chunk=0)
