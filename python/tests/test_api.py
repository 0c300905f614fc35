"""The Python API against the CLI's --json on the same input (equal to the
last printed digit: the same JSON numbers), arrays, errors, threads, Ctrl-C."""
import _thread
import re
import json
import os
import pickle
import signal
import threading
import time

import numpy as np
import pytest

import epiflex
from conftest import ROOT, cli, cli_error, run


def test_params_behave_as_a_dataclass():
    p = epiflex.Params(delta=0.5, n_cells=30)
    assert p == epiflex.Params(gamma=4.0, delta=0.5, n_cells=30)
    assert p != epiflex.Params(delta=0.4, n_cells=30)
    assert repr(p).startswith("Params(gamma=4.0, delta=0.5, bm_rigidity=0.0,")
    assert eval(repr(p), {"Params": epiflex.Params}) == p
    layer = epiflex.Params(stroma_modulus=0.1, stroma_model="layer", stroma_depth=3.0)
    assert eval(repr(layer), {"Params": epiflex.Params}) == layer
    assert layer.stroma_poisson == 0.45
    assert pickle.loads(pickle.dumps(layer)) == layer
    with pytest.raises(AttributeError):
        p.gamma = 3.0  # frozen
    assert epiflex.Params(**p.to_dict()) == p and epiflex.Params(**layer.to_dict()) == layer
    q = p.replace(delta=0.8, stroma_modulus=0.01)
    assert q == epiflex.Params(delta=0.8, stroma_modulus=0.01, n_cells=30) and p.delta == 0.5
    with pytest.raises(epiflex.ParameterError, match="delta = 9"):
        p.replace(delta=9.0)
    with pytest.raises(TypeError):
        p.replace(colour=1)


def test_bulk_elasticity_is_a_parameter_like_the_others():
    p = epiflex.Params(young_modulus=50.0, poisson_ratio=0.25, n_cells=40)
    assert (p.young_modulus, p.poisson_ratio) == (50.0, 0.25)
    assert "young_modulus=50.0, poisson_ratio=0.25" in repr(p)
    assert eval(repr(p), {"Params": epiflex.Params}) == p and epiflex.Params(**p.to_dict()) == p
    assert pickle.loads(pickle.dumps(p)) == p and epiflex.Params().young_modulus == 0.0
    t = epiflex.threshold(p)
    assert t.to_dict() == cli("threshold", "--young-modulus", 50, "--poisson-ratio", 0.25, "--n-cells", 40)
    # stiffer cells buckle later
    assert t.eps_c > epiflex.threshold(epiflex.Params(n_cells=40)).eps_c
    with pytest.raises(epiflex.ParameterError, match="poisson_ratio = 0.5"):
        p.replace(poisson_ratio=0.5)
    with pytest.raises(epiflex.ParameterError, match="young_modulus = -1"):
        p.replace(young_modulus=-1.0)
    with pytest.raises(epiflex.ParameterError, match="young_modulus"):
        epiflex.Params(young_modulus=1.0, geometry="ring", n_cells=12)


def test_threshold_optimum_theory_equal_the_cli():
    p = epiflex.Params(delta=0.3, n_cells=40)
    t = epiflex.threshold(p)
    assert t.to_dict() == cli("threshold", "--delta", 0.3, "--n-cells", 40)
    assert t.eps_c == t["eps_c"] == t.to_dict()["eps_c"]
    m2 = epiflex.threshold(epiflex.Params(), n_cells=24, mode=2)
    assert m2.to_dict() == cli("threshold", "--n-cells", 24, "--mode", 2)
    allm = epiflex.threshold(epiflex.Params(stroma_modulus=0.1, stroma_model="half-space"), n_cells=60, all_modes=True)
    assert allm.to_dict() == cli(
        "threshold", "--stroma-modulus", 0.1, "--stroma-model", "half-space", "--n-cells", 60, "--all-modes"
    )
    k = epiflex.Params(stroma_modulus=0.01)
    assert epiflex.optimum(k).to_dict() == cli("optimum", "--stroma-modulus", 0.01)
    assert epiflex.optimum(k, n_min=10, n_max=40, box_cells=80).to_dict() == cli(
        "optimum", "--stroma-modulus", 0.01, "--n-min", 10, "--n-max", 40, "--box-cells", 80
    )
    b = epiflex.Params(bm_rigidity=0.1, delta=0.5, n_cells=30)
    assert epiflex.theory(b).to_dict() == cli("theory", "--bm-rigidity", 0.1, "--delta", 0.5, "--n-cells", 30)
    b20 = epiflex.Params(bm_rigidity=0.1, delta=0.5)
    assert epiflex.theory(b20, length=50.0).to_dict() == cli(
        "theory", "--bm-rigidity", 0.1, "--delta", 0.5, "--length", 50
    )
    r = repr(t)
    assert r.startswith("ThresholdResult(eps_c=") and "phase=" in r
    # the threshold alone: the same root, without the first mode and the slope
    bare = epiflex.threshold(p, threshold_only=True)
    assert bare.to_dict() == cli("threshold", "--delta", 0.3, "--n-cells", 40, "--threshold-only")
    assert bare.eps_c == t.eps_c and bare.tau == t.tau
    assert "amplitude_slope" not in bare.to_dict() and "first_unstable_mode" not in bare.to_dict()
    with pytest.raises(epiflex.ParameterError, match="threshold_only"):
        epiflex.threshold(p, threshold_only=True, method="relax")


def test_rings_relax_and_find_their_threshold_as_the_cli():
    p = epiflex.Params(geometry="ring", apical="outside", n_cells=30, delta=0.4, lumen_pressure=0.01)
    assert epiflex.Params(**p.to_dict()) == p and pickle.loads(pickle.dumps(p)) == p
    assert p.geometry == "ring" and p.apical == "outside" and "geometry='ring'" in repr(p)
    flags = ("--geometry", "ring", "--apical", "outside", "--n-cells", 30, "--delta", 0.4, "--lumen-pressure", 0.01)
    r = epiflex.relax(p, noise=0.02, seed=3)
    assert isinstance(r, epiflex.RingRelaxResult)
    assert r.to_dict() == cli("relax", *flags, "--noise", 0.02, "--seed", 3)
    assert r.certificate["certified"] and r.radii["roundness"] < 1e-9
    t = epiflex.threshold(p)
    assert isinstance(t, epiflex.RingThresholdResult) and t.to_dict() == cli("threshold", *flags)
    env = epiflex.Params(geometry="ring", n_cells=320, environment_stiffness=0.01)
    e = epiflex.threshold(env)
    assert e.eps_c > 0 and e.mode > 2 and e.to_dict() == cli(
        "threshold", "--geometry", "ring", "--n-cells", 320, "--environment-stiffness", 0.01
    )
    # from the circle with its default mode (a noisy start of 320 cells can stall
    # at a force of 1e-10 to 1e-9 that the energy's round-off cannot resolve:
    # seed-dependent, a known limit of the Newton steps there)
    squeezed = epiflex.relax(env, strain=0.5 * e.eps_c)
    assert squeezed.terms["environment"] > 0
    # an elastic continuum around the ring (the strip's half-space on a disc)
    gel = epiflex.Params(geometry="ring", n_cells=60, environment_stiffness=0.5,
                         environment_model="elastic", environment_poisson=0.3)
    assert epiflex.Params(**gel.to_dict()) == gel and 'environment_model="elastic"' in repr(gel)
    assert gel.environment_model == "elastic" and gel.environment_poisson == 0.3
    g = epiflex.threshold(gel)
    assert g.mode == 4 and g.to_dict() == cli(
        "threshold", "--geometry", "ring", "--n-cells", 60, "--environment-stiffness", 0.5,
        "--environment-model", "elastic", "--environment-poisson", 0.3
    )
    with pytest.raises(epiflex.ParameterError, match="environment_poisson"):
        epiflex.Params(geometry="ring", environment_stiffness=0.5, environment_poisson=0.3)
    # held at the area of the pressure's circle, the multiplier is that pressure
    held = epiflex.Params(**{**p.to_dict(), "lumen_pressure": 0.0, "lumen_area": r.lumen_area})
    assert held.lumen_area == r.lumen_area and "lumen_area=" in repr(held)
    h = epiflex.relax(held, noise=0.02, seed=3)
    assert abs(h.lumen_pressure - 0.01) < 1e-7 and abs(h.lumen_area_residual) < 1e-10
    with pytest.raises(epiflex.ParameterError, match="give one of the two"):
        epiflex.Params(geometry="ring", lumen_pressure=0.1, lumen_area=3.0)
    # what a ring cannot be, and what does not take one yet, is said
    with pytest.raises(epiflex.ParameterError, match="only with geometry"):
        epiflex.Params(apical="inside")
    with pytest.raises(epiflex.ParameterError, match="no positive inner radius"):
        epiflex.Params(geometry="ring", n_cells=8)
    with pytest.raises(epiflex.ParameterError, match="strip here"):
        epiflex.optimum(p)
    with pytest.raises(epiflex.ParameterError, match="control"):
        epiflex.threshold(epiflex.Params(), control="pressure")


def test_a_ring_s_state_gives_its_energy_and_starts_a_relaxation_as_the_cli(tmp_path):
    p = epiflex.Params(geometry="ring", n_cells=30, delta=0.3, lumen_pressure=0.01)
    r = epiflex.relax(p, noise=0.02, seed=1)
    path = tmp_path / "ring.json"
    r.save(str(path))
    e = epiflex.energy(r.state)
    assert e.to_dict() == cli("energy", "--state", str(path))
    assert abs(e.energy - r.energy) < 1e-12 and e.max_force < 1e-9
    again = epiflex.relax(from_state=r.state)
    assert again.to_dict() == cli("relax", "--geometry", "ring", "--from-state", str(path))
    assert abs(again.energy - r.energy) < 1e-12
    # other parameters of the same ring: inflated further
    more = epiflex.relax(from_state=r.state, params=p.replace(lumen_pressure=0.05))
    assert more.lumen_area > r.lumen_area and more.certificate["certified"]
    with pytest.raises(epiflex.ParameterError, match="apical"):
        epiflex.relax(from_state=r.state, params=p.replace(apical="outside"))
    with pytest.raises(epiflex.ParameterError, match="strain"):
        epiflex.relax(from_state=r.state, strain=0.1)
    broken = dict(r.state, basal=r.state["basal"][:-1])
    with pytest.raises(epiflex.ParameterError, match="state"):
        epiflex.energy(broken)


def test_a_ring_s_branch_is_the_cli_s_with_its_states():
    p = epiflex.Params(geometry="ring", n_cells=24)
    b = epiflex.ring_branch(p, -0.12, points=3)
    assert isinstance(b, epiflex.RingBranchResult)
    c = cli("branch", "--geometry", "ring", "--n-cells", 24, "--to", -0.12, "--points", 3)
    assert c.pop("written") == [] and b.to_dict() == c
    assert b.complete and b.mode == 2 and len(b.states) == 3
    assert b.states[-1]["geometry"] == "ring" and b.states[-1]["params"]["lumen_pressure"] == -0.12
    assert pickle.loads(pickle.dumps(b)).states == b.states
    with pytest.raises(epiflex.ParameterError, match="past the threshold"):
        epiflex.ring_branch(p, 0.0)
    with pytest.raises(epiflex.ParameterError, match="ring here"):
        epiflex.ring_branch(epiflex.Params(), -0.1)


def test_a_ring_s_closed_contours_are_measured_as_the_cli_does():
    path = os.path.join(ROOT, "examples", "ring-contours.csv")
    m = epiflex.measure(path, n_cells=160, units="um")
    assert isinstance(m, epiflex.RingMeasureResult)
    assert m.to_dict() == cli("measure", path, "--n-cells", 160, "--units", "um")
    assert m.folds == 6 and m.apical == "inside" and m.tau["sigma"] > 0
    # the same from arrays: each surface closes on itself
    t = np.linspace(0.0, 2.0 * np.pi, 201)
    ring = lambda r0, a: np.c_[(r0 + a * np.cos(2 * t)) * np.cos(t), (r0 + a * np.cos(2 * t)) * np.sin(t)]
    e = epiflex.measure({"apical": ring(6.0, 0.2), "basal": ring(8.0, 0.5)}, cell_area=1.0)
    assert e.folds == 2 and e.phase == "in"
    open_ring = ring(8.0, 0.5)[:-1]
    with pytest.raises(epiflex.ParameterError, match="does not close"):
        epiflex.measure({"apical": ring(6.0, 0.2), "basal": open_ring}, cell_area=1.0)


def test_relax_returns_arrays_and_takes_a_state_back(tmp_path):
    r = epiflex.relax(epiflex.Params(delta=0.5), 0.05)
    c = cli("relax", "--delta", 0.5, "--strain", 0.05)
    assert r.to_dict() == c == r.summary
    assert r.energy == c["energy"] and r.max_force <= 1e-10 and r.min_eigenvalue > 0
    s = r.state
    for a in (s.basal, s.apical):
        assert a.shape == (20, 2) and a.dtype == np.float64 and a.flags["C_CONTIGUOUS"]
    assert s.n_cells == 20 and abs(s.strain - 0.05) < 1e-12
    # each cell's thickness normal to the mid-line, what the CLI's pictures colour
    th = s.thickness
    assert th.shape == (20,) and th.dtype == np.float64 and np.all(th > 0)
    assert epiflex.THICKNESS_LABEL == "thickness normal to mid-line / sqrt(A0)"
    flat = epiflex.relax(epiflex.Params(delta=0.5), 0.001).state  # below threshold
    lateral = np.linalg.norm(flat.apical - flat.basal, axis=1)
    assert np.allclose(flat.thickness, lateral, rtol=1e-9)
    # wrinkled, the tilted lateral edges are longer than the thickness they span
    assert np.all(th <= np.linalg.norm(s.apical - s.basal, axis=1).max() + 1e-12)
    # the state file, and the state back in energy and relax
    path = tmp_path / "state.json"
    s.save(path)
    assert epiflex.State.load(path) == s
    assert pickle.loads(pickle.dumps(s)) == s
    e = epiflex.energy(epiflex.State.load(path))
    assert e.to_dict() == cli("energy", "--state", path)
    assert epiflex.energy(s).energy == e.energy == r.energy and e.max_force < 1e-10
    again = epiflex.relax(from_state=s)
    assert again.to_dict() == cli("relax", "--from-state", path)
    # another material on the same box
    k = epiflex.relax(epiflex.Params(delta=0.5, stroma_modulus=0.05), from_state=s)
    assert k.to_dict() == cli("relax", "--from-state", path, "--delta", 0.5, "--stroma-modulus", 0.05)
    # a state built from arrays is the same state
    built = epiflex.State(epiflex.Params(delta=0.5), s.basal, s.apical, s.box_length)
    assert built == s
    # options as the CLI's flags
    h = epiflex.relax(epiflex.Params(stroma_modulus=0.1, stroma_model="half-space"), 0.04, n_cells=24,
                      harmonic=2, noise=1e-3, seed=7, method="newton")
    assert h.to_dict() == cli("relax", "--stroma-modulus", 0.1, "--stroma-model", "half-space", "--strain", 0.04,
                              "--n-cells", 24, "--harmonic", 2, "--noise", 1e-3, "--seed", 7)


def test_branch_returns_its_table(capsys):
    seen = []
    b = epiflex.branch(epiflex.Params(), 0.03, n_cells=16, progress=lambda e, m, k: seen.append((e, m, k)))
    assert seen[-1][1:] == (0.03, len(b.states)) and seen[-1][0] == b.table["strain"].iloc[-1]
    assert capsys.readouterr().err == ""
    epiflex.branch(epiflex.Params(), 0.03, n_cells=16, progress=True)
    err = capsys.readouterr().err
    assert f"{len(b.states)} points" in err and err.endswith("\n")
    c = cli("branch", "--strain-max", 0.03, "--n-cells", 16)
    assert c.pop("written") == []
    assert b.to_dict() == c
    t = b.table
    assert list(t.columns)[:4] == ["strain", "load", "energy", "energy_gain"]
    assert len(t) == len(c["points"]) == len(b.states)
    assert list(t["strain"]) == pytest.approx([q["strain"] for q in c["points"]], rel=1e-12)
    assert t["strain"].dtype == np.float64
    last = b.states[-1]
    assert last.basal.shape == (16, 2) and abs(last.strain - t["strain"].iloc[-1]) < 1e-12
    assert abs(epiflex.energy(last).energy - t["energy"].iloc[-1]) < 1e-9


def _contours(tmp_path):
    """Noiseless contours of a wrinkled state over two periods, and their CSV."""
    p = epiflex.Params(delta=1.6, n_cells=12)
    s = epiflex.relax(p, 1.5 * epiflex.threshold(p).eps_c).state
    b = np.vstack([s.basal, s.basal + [s.box_length, 0.0], s.basal[:1] + [2 * s.box_length, 0.0]])
    a = np.vstack([s.apical, s.apical + [s.box_length, 0.0], s.apical[:1] + [2 * s.box_length, 0.0]])
    path = tmp_path / "contours.csv"
    with open(path, "w") as f:
        f.write("surface,x,y\n")
        for name, pts in (("apical", a), ("basal", b)):
            for x, y in pts:
                f.write(f"{name},{float(x)!r},{float(y)!r}\n")
    return a, b, path


def test_measure_equals_the_cli(tmp_path):
    a, b, path = _contours(tmp_path)
    m = epiflex.measure(path, n_cells=24, units="um")
    assert m.to_dict() == cli("measure", path, "--n-cells", 24)
    assert epiflex.measure({"apical": a, "basal": b}, n_cells=24).to_dict() == m.to_dict()
    import pandas as pd

    assert epiflex.measure(pd.read_csv(path), n_cells=24).to_dict() == m.to_dict()
    # the measurements file, as measure --out writes it
    out = tmp_path / "meas.toml"
    assert run("measure", path, "--n-cells", 24, "--units", "um", "--out", out)[0] == 0
    assert m.to_toml() == out.read_text()
    m.save(tmp_path / "again.toml")
    assert (tmp_path / "again.toml").read_text() == out.read_text()
    # with [fit] added: the linear model cannot fit these noiseless shapes (its
    # optimum is not the box of 12 cells); Python raises the CLI's message
    fit = {"gamma": [2.0, 8.0], "delta": [1.0, 3.0]}
    with open(out, "a") as f:
        f.write('\n[fit]\ngamma = [2.0, 8.0]\ndelta = [1.0, 3.0]\n[options]\nmodel = "linear"\n')
    code, message = cli_error("infer", out)
    assert code == 1
    with pytest.raises(epiflex.ConvergenceError) as e:
        epiflex.infer(m, fit=fit, options={"model": "linear"})
    assert str(e.value) == message


def test_infer_equals_the_cli(tmp_path):
    # the linear model's own predictions, with 1 % errors
    o = epiflex.optimum(epiflex.Params(delta=1.6))
    lam = 2 * np.pi / o.q0_continuous
    text = (
        "[measured]\n"
        f"wavelength = {{ value = {lam!r}, sigma = {0.01 * lam!r} }}\n"
        f"tau = {{ value = {o.tau_continuous!r}, sigma = {0.01 * abs(o.tau_continuous)!r} }}\n"
        "thickness = { value = 2.0, sigma = 0.02 }\n"
        "[fit]\ngamma = [2.0, 8.0]\ndelta = [1.0, 3.0]\n"
        '[options]\nmodel = "linear"\n'
    )
    path = tmp_path / "m.toml"
    path.write_text(text)
    i = epiflex.infer(path)
    assert i.to_dict() == cli("infer", path)
    assert abs(i.estimates["delta"]["value"] - 1.6) < 3 * i.estimates["delta"]["std_error"]
    assert epiflex.infer(text).to_dict() == i.to_dict()
    as_dict = {
        "measured": {
            "wavelength": {"value": lam, "sigma": 0.01 * lam},
            "tau": {"value": o.tau_continuous, "sigma": 0.01 * abs(o.tau_continuous)},
            "thickness": {"value": 2.0, "sigma": 0.02},
        },
        "fit": {"gamma": [2.0, 8.0], "delta": [1.0, 3.0]},
        "options": {"model": "linear"},
    }
    assert epiflex.infer(as_dict).to_dict() == i.to_dict()
    # sections replaced by the keywords
    narrower = epiflex.infer(as_dict, fit={"delta": [1.0, 3.0]}, fixed={"gamma": 4.0})
    assert list(narrower.estimates) == ["delta"]


def test_sweep_equals_the_cli(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text('task = "optimum"\n[params]\ngamma = 4.0\n[sweep]\ndelta = [0.0, 0.5, 5.0]\n'
                   'stroma_modulus = { logspace = [1e-3, 1e-1, 3] }\n')
    out = tmp_path / "s.csv"
    assert run("sweep", cfg, "--out", out)[0] == 0
    import csv

    rows = list(csv.reader(open(out)))
    want = epiflex._frame(rows[0], rows[1:])
    got = epiflex.sweep(cfg)
    import pandas as pd

    pd.testing.assert_frame_equal(got, want)
    assert (got["status"] == "failed").sum() == 3  # Delta = 5 > Gamma, recorded
    assert got.loc[got["status"] == "failed", "message"].str.contains("parameter delta = 5").all()
    as_dict = {"task": "optimum", "params": {"gamma": 4.0},
               "sweep": {"delta": [0.0, 0.5, 5.0], "stroma_modulus": {"logspace": [1e-3, 1e-1, 3]}}}
    pd.testing.assert_frame_equal(epiflex.sweep(as_dict), want)
    pd.testing.assert_frame_equal(epiflex.sweep(cfg.read_text()), want)
    part = epiflex.sweep(cfg, points=[4, 1])
    assert list(part["point"]) == [4, 1]


def test_an_n_opt_at_its_range_s_end_is_no_optimum():
    # Gamma = 4 alone buckles: eps_c(N) falls to the scan's end, N = 120
    o = epiflex.optimum(epiflex.Params(gamma=4.0))
    assert o.regime == "buckling" and o.n_opt_at_range_end and o.n_opt == o.range[1]
    assert o.tau == 0.0 and o.phase == "none"  # round-off (1e-14) is not a value
    w = epiflex.optimum(epiflex.Params(gamma=4.0, stroma_modulus=0.01))
    assert w.regime == "wrinkling" and not w.n_opt_at_range_end
    df = epiflex.sweep({"task": "optimum", "params": {"gamma": 4.0},
                        "sweep": {"stroma_modulus": [0.0, 0.01]}})
    assert np.isnan(df["n_opt"][0]) and df["n_opt"][1] == w.n_opt
    assert list(df["n_opt_at_range_end"]) == [True, False] or list(df["n_opt_at_range_end"].astype(str)) == ["true", "false"]


def test_sweep_shows_progress(capsys):
    cfg = {"task": "relax", "params": {"n_cells": 20}, "sweep": {"strain": {"linspace": [0.01, 0.05, 24]}}}
    seen = []
    df = epiflex.sweep(cfg, progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (24, 24) and all(t == 24 for _, t in seen)
    assert [d for d, _ in seen] == sorted(set(d for d, _ in seen))  # increasing, no repeats
    assert capsys.readouterr().err == ""  # stderr is not a terminal here: no line by default
    again = epiflex.sweep(cfg, progress=True)
    err = capsys.readouterr().err
    assert "sweep 24/24 points" in err and err.endswith("\n")
    import pandas as pd

    pd.testing.assert_frame_equal(df, again)
    with pytest.raises(epiflex.ParameterError, match="progress"):
        epiflex.sweep(cfg, progress="yes")


def test_sweep_without_pandas_gives_arrays(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_pandas(name, *a, **k):
        if name == "pandas":
            raise ImportError("no pandas")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    d = epiflex.sweep({"task": "threshold", "sweep": {"delta": [0.0, 0.5]}})
    assert isinstance(d, dict) and d["point"].dtype == np.int64 and d["eps_c"].dtype == np.float64


@pytest.mark.parametrize(
    "call, flags",
    [
        (lambda: epiflex.Params(delta=5), ["threshold", "--delta", 5]),
        (lambda: epiflex.Params(gamma=-1), ["threshold", "--gamma", -1]),
        (lambda: epiflex.Params(area_modulus=0), ["threshold", "--area-modulus", 0]),
        (lambda: epiflex.Params(n_cells=2), ["threshold", "--n-cells", 2]),
        (lambda: epiflex.Params(stroma_model="layer"), ["threshold", "--stroma-model", "layer"]),
        (lambda: epiflex.threshold(epiflex.Params(), n_cells=20, mode=20), ["threshold", "--mode", 20]),
        (lambda: epiflex.relax(epiflex.Params(), 1.5), ["relax", "--strain", 1.5]),
        (lambda: epiflex.relax(epiflex.Params(), 0.02, harmonic=11), ["relax", "--strain", 0.02, "--harmonic", 11]),
        (lambda: epiflex.branch(epiflex.Params(), 0.001), ["branch", "--strain-max", 0.001]),
    ],
)
def test_bad_input_raises_parameter_error_with_the_librarys_message(call, flags):
    code, message = cli_error(*flags)
    assert code == 2
    # the CLI names its flags (--stroma-depth) where the library names the parameter
    message = re.sub(r"--([a-z][a-z-]*)", lambda m: m.group(1).replace("-", "_"), message)
    with pytest.raises(epiflex.ParameterError) as e:
        call()
    assert isinstance(e.value, ValueError)
    assert str(e.value) == message


def test_other_bad_input_names_the_parameter(tmp_path):
    for call, text in [
        (lambda: epiflex.relax(epiflex.Params(), 0.02, method="lbfgs"), "method = lbfgs"),
        (lambda: epiflex.theory(epiflex.Params(), length=-1.0), "parameter length = -1 is out of range"),
        (lambda: epiflex.relax(epiflex.Params(), 0.02, tol=0.0), "tol = 0"),
        (lambda: epiflex.relax(epiflex.Params(), 0.02, harmonic=-1), "harmonic = -1"),
        (lambda: epiflex.relax(epiflex.Params(), 0.02, seed=-3), "seed = -3"),
        (lambda: epiflex.relax(epiflex.Params(), 0.02, max_iter=0), "max_iter = 0"),
        (lambda: epiflex.branch(epiflex.Params(), 0.05, max_points=-1), "max_points = -1"),
        (lambda: epiflex.optimum(epiflex.Params(), n_min=-5), "n_min = -5"),
        (lambda: epiflex.threshold(epiflex.Params(), n_cells=-4), "n_cells = -4"),
        (lambda: epiflex.sweep({"task": "threshold", "sweep": {"delta": [0.0]}}, points=[-1]), "points = -1"),
        (lambda: epiflex.sweep({"task": "threshold", "sweep": {"delta": [0.0]}}, points=[5]), "points = 5"),
        (lambda: epiflex.relax(epiflex.Params(), float("nan")), "strain = NaN"),
        (lambda: epiflex.threshold(epiflex.Params(), method="guess"), "method = guess"),
        (lambda: epiflex.Params(strain_reference="box"), "strain_reference = box"),
        (lambda: epiflex.State(epiflex.Params(), np.zeros((5, 3)), np.zeros((5, 2)), 5.0), "basal"),
        (lambda: epiflex.State(epiflex.Params(), np.zeros((5, 2)), np.ones((4, 2)), 5.0), "apical"),
        (lambda: epiflex.measure({"apical": np.zeros((3, 2))}, n_cells=4), "contours"),
        (lambda: epiflex.measure({"apical": np.zeros((30, 2)), "basal": np.zeros((30, 2))}), "n_cells"),
        (lambda: epiflex.sweep({"task": "nothing"}), "task"),
        (lambda: epiflex.sweep(str(tmp_path / "missing.toml")), "cannot read .*missing.toml"),
        (lambda: epiflex.infer(tmp_path / "missing.toml"), "cannot read .*missing.toml"),
        (lambda: epiflex.sweep('task = "threshold"\n[sweep\n'), "config:2:.*sweep"),
        (lambda: epiflex.infer({"measured": {}}), "fit"),
    ]:
        with pytest.raises(epiflex.ParameterError, match=text.replace("(", r"\(")):
            call()
    # a broken state file: the CLI's message
    bad = tmp_path / "bad.json"
    bad.write_text('{"params": {"gamma": 4}}')
    code, message = cli_error("energy", "--state", bad)
    with pytest.raises(epiflex.ParameterError) as e:
        epiflex.State.load(bad)
    assert str(e.value) == message
    # a broken contours file: the CLI's message
    c = tmp_path / "c.csv"
    c.write_text("surface,x,y\napical,0,1\n")
    code, message = cli_error("measure", c, "--n-cells", 3)
    with pytest.raises(epiflex.ParameterError) as e:
        epiflex.measure(c, n_cells=3)
    assert str(e.value) == message


def test_failures_raise_convergence_error_with_the_librarys_message():
    code, message = cli_error("relax", "--strain", 0.05, "--method", "fire", "--max-iter", 3)
    assert code == 1
    with pytest.raises(epiflex.ConvergenceError) as e:
        epiflex.relax(epiflex.Params(), 0.05, method="fire", max_iter=3)
    assert isinstance(e.value, RuntimeError) and str(e.value) == message
    # infer that cannot fit (the CLI's test of it: exit 1)
    with pytest.raises(epiflex.ConvergenceError, match="cannot produce"):
        epiflex.infer({"measured": {"thickness": {"value": 9.0, "sigma": 0.01}}},
                      fit={"gamma": [1.0, 9.0]}, fixed={"stroma_modulus": 0.01})


def test_results_pickle_as_dask_sends_them():
    p = epiflex.Params(n_cells=16)
    for r in (epiflex.relax(p, 0.02), epiflex.threshold(p), epiflex.optimum(epiflex.Params(stroma_modulus=0.01))):
        q = pickle.loads(pickle.dumps(r))
        assert type(q) is type(r) and q.to_dict() == r.to_dict()
    b = epiflex.branch(p, 0.03)
    q = pickle.loads(pickle.dumps(b))
    assert q.to_dict() == b.to_dict() and q.states == b.states and q.table.equals(b.table)
    r = epiflex.relax(p, 0.02)
    assert pickle.loads(pickle.dumps(r)).state == r.state


def test_two_threads_agree_with_serial_calls():
    p = epiflex.Params(delta=0.5, n_cells=30)
    serial = [epiflex.relax(p, e).to_dict() for e in (0.04, 0.05)]
    out = {}

    def go(k, e):
        out[k] = epiflex.relax(p, e).to_dict()

    ts = [threading.Thread(target=go, args=(k, e)) for k, e in enumerate((0.04, 0.05))]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert [out[0], out[1]] == serial


def _workers():
    """The extension's worker threads of this process (Linux: /proc/self/task)."""
    import glob

    names = []
    for comm in glob.glob("/proc/self/task/*/comm"):
        try:
            names.append(open(comm).read().strip())
        except OSError:  # a thread that ended meanwhile
            pass
    return names.count("epiflex-worker")


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="Linux's /proc")
def test_long_calls_reuse_their_worker_threads():
    # a thread started per call cost 170 us of a 0.8 ms relaxation: workers are kept
    p = epiflex.Params()
    before = _workers()
    for e in (0.013, 0.014, 0.015, 0.016):
        epiflex.relax(p, e)
    after = _workers()
    assert after >= 1 and after <= max(before, 1), (before, after)
    # calls from two Python threads at once each get one, and keep them
    ts = [threading.Thread(target=epiflex.relax, args=(p, 0.02)) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert 1 <= _workers() <= max(before, 2)


def test_calls_release_the_gil():
    # a Python thread keeps counting while a relaxation runs
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1
            time.sleep(0.001)

    t = threading.Thread(target=spin)
    t.start()
    t0 = time.perf_counter()
    epiflex.relax(epiflex.Params(), 0.02, n_cells=200)
    dt = time.perf_counter() - t0
    stop.set()
    t.join()
    assert count[0] > 0.1 * dt / 0.001  # it ran (while a call holding the GIL would stop it)


def _interrupt_after(seconds):
    # A shell that starts a job in the background (CI under nohup, `cmd &`)
    # ignores SIGINT, and interrupt_main then does nothing: handle it here.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    threading.Timer(seconds, _thread.interrupt_main).start()


@pytest.mark.parametrize(
    "call",
    [
        lambda: epiflex.relax(epiflex.Params(), 0.05, method="gd"),  # ~minutes to converge
        lambda: epiflex.sweep({"task": "relax", "params": {"n_cells": 40},
                               "sweep": {"strain": {"linspace": [0.01, 0.1, 5000]}}},  # ~9 s
                              progress=True),
    ],
)
def test_ctrl_c_interrupts_a_long_call(call, capsys):
    _interrupt_after(0.5)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        call()
    assert time.perf_counter() - t0 < 5.0
    err = capsys.readouterr().err
    assert err == "" or (err.startswith("\rsweep ") and err.endswith("\n"))  # the line ended
    # and the next call runs normally
    assert epiflex.relax(epiflex.Params(), 0.02).max_force <= 1e-10


def test_help_explains():
    for f in (epiflex.threshold, epiflex.relax, epiflex.sweep, epiflex.measure, epiflex.infer,
              epiflex.branch, epiflex.energy, epiflex.optimum, epiflex.theory, epiflex.dask.sweep,
              epiflex.tyssue.to_sheet, epiflex.tyssue.from_sheet):
        assert f.__doc__ and len(f.__doc__) > 80, f
    assert "validated" in epiflex.Params.__doc__
    stubs = os.path.join(os.path.dirname(epiflex.__file__), "_epiflex.pyi")
    assert os.path.exists(stubs) and os.path.exists(os.path.join(os.path.dirname(stubs), "py.typed"))
    assert run("--version")[1].split()[-1] == epiflex.__version__


def test_an_organoid_image_is_measured_and_inferred_as_the_cli_does(tmp_path):
    path = os.path.join(ROOT, "examples", "organoid-contours.csv")
    m = epiflex.measure(path, n_cells=48, units="um")
    assert isinstance(m, epiflex.RingMeasureResult) and m.folds == 3
    assert pickle.loads(pickle.dumps(m)).to_toml() == m.to_toml()
    fit = {"gamma": [2.0, 8.0], "delta": [-1.5, 1.5]}
    fixed = {"bm_rigidity": 0.2, "environment_stiffness": 0.5, "environment_poisson": 0.3}
    options = {"model": "nonlinear", "environment_model": "elastic"}
    r = epiflex.infer(m, fit=fit, fixed=fixed, options=options)
    # the image was made at Gamma = 4, Delta = 0.3 (scripts/organoid-example.py)
    for name, truth in (("gamma", 4.0), ("delta", 0.3)):
        e = r.estimates[name]
        assert abs(e["value"] - truth) < 3 * e["std_error"], (name, e)
    assert r.folds == {"measured": 3, "predicted": 3}
    text = m.to_toml() + "\n[fit]\ngamma = [2.0, 8.0]\ndelta = [-1.5, 1.5]\n"
    text += "[fixed]\nbm_rigidity = 0.2\nenvironment_stiffness = 0.5\nenvironment_poisson = 0.3\n"
    text += '[options]\nmodel = "nonlinear"\nenvironment_model = "elastic"\n'
    (tmp_path / "m.toml").write_text(text)
    c = cli("infer", str(tmp_path / "m.toml"))
    assert c["estimates"] == r.to_dict()["estimates"]
