"""epiflex.tyssue: a state as a periodic planar tyssue Sheet and back; tyssue's
energy (LineTension + FaceAreaElasticity) equals epiflex's to 1e-15."""
import json

import numpy as np
import pytest

import epiflex

tyssue = pytest.importorskip("tyssue")
from epiflex import tyssue as et  # noqa: E402
from conftest import cli  # noqa: E402


def cell_terms(state):
    t = epiflex.energy(state).terms
    return t["area"] + t["apical"] + t["basal"] + t["lateral"]


@pytest.mark.parametrize(
    "params, strain",
    [
        (epiflex.Params(), 0.0),
        (epiflex.Params(delta=0.5), 0.05),  # buckled
        (epiflex.Params(delta=-1.0, n_cells=12, area_modulus=10.0, cell_area=2.0), 0.08),
        (epiflex.Params(delta=1.6, n_cells=40), 0.02),  # wrinkles
        (epiflex.Params(delta=0.3, n_cells=300), 0.01),  # large N
        (epiflex.Params(delta=0.5, n_cells=20), 0.25),  # far past threshold
    ],
)
def test_energies_agree_and_the_state_comes_back(params, strain):
    r = epiflex.relax(params, strain)
    sheet = et.to_sheet(r.state)
    e = et.energy(sheet)
    assert abs(e - r.energy) <= 1e-15 * abs(r.energy) + 1e-15 * params.n_cells
    assert sheet.Nf == params.n_cells and sheet.Nv == 2 * params.n_cells
    assert sheet.Ne == 4 * params.n_cells
    assert np.allclose(sheet.face_df["area"], sheet.face_df["area"].mean(), rtol=0.2)
    back = et.from_sheet(sheet)
    assert back.params == r.state.params
    assert np.abs(back.basal - r.state.basal).max() < 1e-12
    assert np.abs(back.apical - r.state.apical).max() < 1e-12
    assert back.box_length == r.state.box_length
    assert abs(epiflex.energy(back).energy - r.energy) < 1e-12 * r.energy


def test_bm_and_stroma_are_not_in_tyssue_but_travel_with_the_sheet():
    p = epiflex.Params(delta=0.5, bm_rigidity=0.1, stroma_modulus=0.05)
    r = epiflex.relax(p, 0.06)
    sheet = et.to_sheet(r.state)
    e = et.energy(sheet)
    assert abs(e - cell_terms(r.state)) <= 1e-15 * abs(e) + 1e-15 * p.n_cells
    assert epiflex.energy(r.state).terms["bending"] > 0
    assert et.from_sheet(sheet).params == p


def test_a_moved_sheet_comes_back_with_its_energy():
    r = epiflex.relax(epiflex.Params(delta=0.5), 0.05)
    sheet = et.to_sheet(r.state)
    rng = np.random.default_rng(1)
    sheet.vert_df[["x", "y"]] += 1e-3 * rng.standard_normal((sheet.Nv, 2))
    e = et.energy(sheet)
    back = et.from_sheet(sheet)
    assert abs(epiflex.energy(back).energy - e) <= 1e-14 * e
    # tyssue's gradient is epiflex's (the same energy): a relaxed state has no force
    sheet = et.to_sheet(r.state)
    from tyssue.dynamics import effectors, model_factory

    model = model_factory([effectors.LineTension, effectors.FaceAreaElasticity])
    g = model.compute_gradient(sheet)
    assert np.abs(g.to_numpy()).max() < 1e-9


def test_sheets_not_from_epiflex_are_refused():
    r = epiflex.relax(epiflex.Params(), 0.02)
    sheet = et.to_sheet(r.state)
    sheet.edge_df.loc[0, "line_tension"] = 3.0
    with pytest.raises(epiflex.ParameterError, match="basal line_tension is not uniform"):
        et.from_sheet(sheet)
    sheet = et.to_sheet(r.state)
    del sheet.settings["boundaries"]
    with pytest.raises(epiflex.ParameterError, match="boundaries"):
        et.from_sheet(sheet)


def ring_cell_terms(r):
    t = r.terms
    return t["area"] + t["apical"] + t["basal"] + t["lateral"]


@pytest.mark.parametrize(
    "params, options",
    [
        (epiflex.Params(geometry="ring", n_cells=40, delta=0.5), {"noise": 0.02}),  # a circle
        (epiflex.Params(geometry="ring", apical="outside", n_cells=30, delta=0.4, lumen_pressure=0.01), {}),
        # held below its critical lumen area: buckled into an ellipse
        (epiflex.Params(geometry="ring", n_cells=20, lumen_area=0.85), {"harmonic": 2, "perturb": 0.02}),
        # confined past its threshold by an environment: folded
        (
            epiflex.Params(geometry="ring", n_cells=160, delta=0.8, environment_stiffness=0.01),
            {"strain": 0.09, "harmonic": 6, "perturb": 0.3},
        ),
    ],
)
def test_a_ring_is_tyssue_s_annular_sheet_with_the_same_energy(params, options, tmp_path):
    r = epiflex.relax(params, **options)
    sheet = et.to_sheet(r)
    n = params.n_cells
    assert (sheet.Nf, sheet.Nv, sheet.Ne) == (n, 2 * n, 4 * n)
    assert set(sheet.edge_df["segment"]) == {"apical", "basal", "lateral"}
    assert set(sheet.vert_df["segment"]) == {"apical", "basal"}
    assert (sheet.face_df["area"] > 0).all()
    e, cells = et.energy(sheet), ring_cell_terms(r)
    assert abs(e - cells) <= 1e-15 * abs(cells) + 1e-15 * n, (e, cells)
    back = et.from_sheet(sheet)
    assert back["params"] == r.state["params"]
    assert np.abs(np.asarray(back["basal"]) - r.basal).max() == 0.0
    # the CLI takes the sheet's ring back: its own minimum, the same energy
    path = tmp_path / "ring.json"
    path.write_text(json.dumps(back))
    again = cli("relax", "--geometry", "ring", "--from-state", path)
    assert abs(again["energy"] - r.energy) <= 1e-10 * abs(r.energy)
