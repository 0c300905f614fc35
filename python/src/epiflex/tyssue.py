"""A state as a periodic planar tyssue ``Sheet``, and back.

The mapping (the model document's energy, tyssue's effectors):

* vertices: basal b_i (``surface`` "basal") and apical a_i ("apical"), ``index`` i;
* face i is the quad (b_i, b_{i+1}, a_{i+1}, a_i), counter-clockwise, with
  ``prefered_area`` = a and ``area_elasticity`` = 2 kappa_A (tyssue's
  ``FaceAreaElasticity`` costs 1/2 area_elasticity (A - A0)^2; ours kappa_A (A - a)^2);
* half-edges: tyssue's ``LineTension`` costs line_tension * length / 2 per
  half-edge, so the apical border half-edge has line_tension Gamma + Delta, the
  basal Gamma - Delta (one half-edge each, ``segment`` "apical" / "basal") and
  each lateral edge is two half-edges at line_tension 1 (``segment`` "lateral");
* the periodic box: ``settings["boundaries"] = {"x": [x0, x0 + Lx]}``;
* a ring (apical inside or outside): the same faces and half-edges closed on
  themselves, no boundaries, vertices and edges with ``segment`` as tyssue's
  ``generate_ring`` gives them; its lumen pressure, environment and BM travel
  in ``settings["epiflex"]``. tyssue's ``LumenAreaElasticity`` is a quadratic
  penalty on the lumen's area, not a pressure: it does not compare with
  -P A_lumen, and is not used.

tyssue has no basement-membrane bending nor stroma: with B = K = 0 the energy
of :func:`energy` (LineTension + FaceAreaElasticity) equals epiflex's; otherwise
it equals epiflex's cell terms (area, apical, basal, lateral) and the BM and
stroma parameters travel in ``settings["epiflex"]`` for :func:`from_sheet`.

tyssue itself is imported only when these functions are called (its wheel
declares no dependencies: it needs numpy, pandas, scipy, scikit-image,
matplotlib and quantities; ``tyssue.generation`` needs CGAL, which is not used).

>>> import epiflex, epiflex.tyssue                         # doctest: +SKIP
>>> r = epiflex.relax(epiflex.Params(delta=0.5), strain=0.05)  # doctest: +SKIP
>>> sheet = epiflex.tyssue.to_sheet(r.state)               # doctest: +SKIP
>>> epiflex.tyssue.energy(sheet) - r.energy                # doctest: +SKIP
0.0
"""

from __future__ import annotations

from typing import Any

from . import _epiflex


def _wrap(dx, period):
    """dx taken to the periodic image nearest zero."""
    import numpy as np

    return dx - period * np.round(dx / period)


def _ring_of(state: Any):
    """A ring's state file dict (a RingRelaxResult's ``state``, or the dict
    itself), or None for a strip's State."""
    if isinstance(state, dict) and state.get("geometry") == "ring":
        return state
    ring = getattr(state, "state", None)
    if isinstance(ring, dict) and ring.get("geometry") == "ring":
        return ring
    return None


def _quads(n: int, gb: float, ga: float):
    """The half-edges of N quad faces (b_i, b_{i+1}, a_{i+1}, a_i), counter-
    clockwise, vertex i basal and N + i apical: (srce, trgt, face, tension, segment)."""
    srce, trgt, face, tension, segment = [], [], [], [], []
    for i in range(n):
        j = (i + 1) % n
        bi, bj, ai, aj = i, j, n + i, n + j
        for s, t, tens, seg in (
            (bi, bj, gb, "basal"),
            (bj, aj, 1.0, "lateral"),
            (aj, ai, ga, "apical"),
            (ai, bi, 1.0, "lateral"),
        ):
            srce.append(s)
            trgt.append(t)
            face.append(i)
            tension.append(tens)
            segment.append(seg)
    return srce, trgt, face, tension, segment


def _frames(n: int, gb: float, ga: float, area_modulus: float, cell_area: float):
    """The edge and face tables of N quad cells (the module's mapping)."""
    import pandas as pd

    srce, trgt, face, tension, segment = _quads(n, gb, ga)
    edge = pd.DataFrame(
        {
            "srce": srce,
            "trgt": trgt,
            "face": face,
            "line_tension": tension,
            "is_active": 1,
            "segment": segment,
        }
    )
    edge.index.name = "edge"
    cells = pd.DataFrame(
        {
            "x": 0.0,
            "y": 0.0,
            "area_elasticity": 2.0 * area_modulus,
            "prefered_area": cell_area,
            "is_alive": 1,
        },
        index=pd.RangeIndex(n, name="face"),
    )
    return edge, cells


def _ring_sheet(ring: dict, name: str) -> Any:
    """A ring's state file as tyssue's closed annular sheet: what
    ``tyssue.generation.shapes.generate_ring`` builds (a planar Sheet whose
    vertices and edges carry ``segment`` = apical / basal / lateral), built
    here because that module does not import from tyssue 1.1's wheel (its
    ``_mesh_generation`` extension is missing)."""
    import numpy as np
    import pandas as pd
    from tyssue import PlanarGeometry, Sheet

    p = ring["params"]
    b = np.asarray(ring["basal"], dtype=np.float64)
    a = np.asarray(ring["apical"], dtype=np.float64)
    n = len(b)
    xy = np.vstack([b, a])
    vert = pd.DataFrame(
        {
            "x": xy[:, 0],
            "y": xy[:, 1],
            "segment": ["basal"] * n + ["apical"] * n,
            "surface": ["basal"] * n + ["apical"] * n,
            "index": np.r_[np.arange(n), np.arange(n)],
        }
    )
    vert.index.name = "vert"
    g, d = p["gamma"], p["delta"]
    edge, cells = _frames(n, g - d, g + d, p["area_modulus"], p.get("cell_area", 1.0))
    sheet = Sheet(name, {"vert": vert, "edge": edge, "face": cells}, coords=["x", "y"])
    # what tyssue has no effector for (the BM, the lumen's pressure, the
    # environment) travels with the sheet
    sheet.settings["epiflex"] = {"geometry": "ring", "params": dict(p)}
    PlanarGeometry.update_all(sheet)
    PlanarGeometry.update_all(sheet)
    return sheet


def to_sheet(state: Any, name: str = "epiflex") -> Any:
    """The state as a tyssue ``Sheet`` with ``PlanarGeometry`` updated and the
    effectors' columns set (see the module's mapping). A ring (a
    :class:`~epiflex.RingRelaxResult` or its ``state`` dict) becomes tyssue's
    closed annular sheet: the same faces and half-edges, no boundaries."""
    import numpy as np
    import pandas as pd
    from tyssue import PlanarGeometry, Sheet

    ring = _ring_of(state)
    if ring is not None:
        return _ring_sheet(ring, name)

    p = state.params
    n = state.n_cells
    lx = state.box_length
    b, a = state.basal, state.apical
    x0 = float(min(b[:, 0].min(), a[:, 0].min())) - 0.5 * lx / n
    xy = np.vstack([b, a])
    # each vertex in tyssue's box (x0, x0 + Lx]
    xy[:, 0] = x0 + lx - np.mod(x0 + lx - xy[:, 0], lx)
    vert = pd.DataFrame(
        {
            "x": xy[:, 0],
            "y": xy[:, 1],
            "surface": ["basal"] * n + ["apical"] * n,
            "index": np.r_[np.arange(n), np.arange(n)],
        }
    )
    vert.index.name = "vert"
    edge, cells = _frames(n, p.gamma - p.delta, p.gamma + p.delta, p.area_modulus, p.cell_area)
    sheet = Sheet(name, {"vert": vert, "edge": edge, "face": cells}, coords=["x", "y"])
    sheet.settings["boundaries"] = {"x": [x0, x0 + lx]}
    sheet.settings["epiflex"] = {
        "bm_rigidity": p.bm_rigidity,
        "stroma_modulus": p.stroma_modulus,
        "strain_reference": p.strain_reference,
        "stroma_model": p.stroma_model,
        "stroma_depth": p.stroma_depth,
        "stroma_poisson": p.stroma_poisson,
        "gamma": p.gamma,
        "delta": p.delta,
        "area_modulus": p.area_modulus,
        "cell_area": p.cell_area,
    }
    # twice: PlanarGeometry.update_all computes the unit vectors before the
    # lengths, so after one call on a new sheet they (and LineTension's
    # gradient) use stale lengths; the energy is right after one call
    PlanarGeometry.update_all(sheet)
    PlanarGeometry.update_all(sheet)
    return sheet


def energy(sheet: Any) -> float:
    """tyssue's energy of the sheet: ``LineTension`` + ``FaceAreaElasticity``
    (the geometry updated first)."""
    from tyssue import PlanarGeometry
    from tyssue.dynamics import effectors, model_factory

    PlanarGeometry.update_all(sheet)
    model = model_factory([effectors.LineTension, effectors.FaceAreaElasticity])
    return float(model.compute_energy(sheet))


def from_sheet(sheet: Any) -> Any:
    """The epiflex state of a sheet made by :func:`to_sheet` (vertices may have
    moved; the topology must be the same): the material from the sheet's
    tensions and area terms where they are uniform, B and K from
    ``settings["epiflex"]``, the box from ``settings["boundaries"]``. A ring's
    sheet gives back its state file dict (the parameters it was made with)."""
    import numpy as np

    from . import Params, State

    extra = sheet.settings.get("epiflex", {})
    if extra.get("geometry") == "ring":
        return _ring_from_sheet(sheet, extra)
    b, a = _surfaces(sheet)
    n = len(b)
    box = sheet.settings.get("boundaries", {}).get("x")
    if box is None:
        raise _epiflex.ParameterError("sheet: settings['boundaries']['x'] missing (not periodic)")
    lx = float(box[1] - box[0])
    # a continuous chain: each vertex from the previous by the nearest image
    for i in range(1, n):
        b[i, 0] = b[i - 1, 0] + _wrap(b[i, 0] - b[i - 1, 0], lx)
    a[:, 0] = b[:, 0] + _wrap(a[:, 0] - b[:, 0], lx)

    def uniform(values, what):
        values = np.asarray(values, dtype=np.float64)
        if values.size == 0 or np.ptp(values) > 1e-12 * max(1.0, abs(values[0])):
            raise _epiflex.ParameterError(
                f"sheet: {what} is not uniform (epiflex's tissue is homogeneous)"
            )
        return float(values[0])

    e = sheet.edge_df
    ta = uniform(e.loc[e["segment"] == "apical", "line_tension"], "the apical line_tension")
    tb = uniform(e.loc[e["segment"] == "basal", "line_tension"], "the basal line_tension")
    tl = uniform(e.loc[e["segment"] == "lateral", "line_tension"], "the lateral line_tension")
    if abs(tl - 1.0) > 1e-12:
        raise _epiflex.ParameterError(
            f"sheet: lateral line_tension = {tl} must be 1 (the unit of tension, Gamma_l)"
        )
    f = sheet.face_df
    layer = {}
    if extra.get("stroma_model") == "layer":
        layer = {"stroma_depth": extra["stroma_depth"], "stroma_poisson": extra["stroma_poisson"]}
    gamma, delta = (ta + tb) / 2.0, (ta - tb) / 2.0
    g0, d0 = extra.get("gamma"), extra.get("delta")
    if g0 is not None and (ta, tb) == (g0 + d0, g0 - d0):
        gamma, delta = g0, d0  # unchanged: the exact values, not (ta +- tb) / 2 rounded
    p = Params(
        gamma=gamma,
        delta=delta,
        bm_rigidity=float(extra.get("bm_rigidity", 0.0)),
        stroma_modulus=float(extra.get("stroma_modulus", 0.0)),
        area_modulus=uniform(f["area_elasticity"], "area_elasticity") / 2.0,  # exact: a power of 2
        cell_area=uniform(f["prefered_area"], "prefered_area"),
        n_cells=n,
        strain_reference=extra.get("strain_reference", "stress-free"),
        stroma_model=extra.get("stroma_model", "winkler"),
        **layer,
    )
    return State(p, np.ascontiguousarray(b), np.ascontiguousarray(a), lx)


def _surfaces(sheet: Any):
    """The basal and apical vertices of a sheet made by :func:`to_sheet`, (N, 2)
    float64 arrays in index order; an error where its topology changed."""
    import numpy as np

    need = {"surface", "index"}
    if not need <= set(sheet.vert_df.columns) or "segment" not in sheet.edge_df.columns:
        raise _epiflex.ParameterError(
            "sheet: not made by epiflex.tyssue.to_sheet (vert_df needs columns "
            "'surface' and 'index', edge_df 'segment')"
        )
    v = sheet.vert_df
    n = int((v["surface"] == "basal").sum())

    def surface(name):
        s = v[v["surface"] == name].sort_values("index")
        if list(s["index"]) != list(range(n)):
            raise _epiflex.ParameterError(
                f"sheet: the {name} vertices are not indexed 0..{n - 1} (topology changed?)"
            )
        return s[["x", "y"]].to_numpy(dtype=np.float64)

    return surface("basal"), surface("apical")


def _ring_from_sheet(sheet: Any, extra: dict) -> dict:
    """A ring's state file dict from a sheet made by :func:`to_sheet` of a ring
    (vertices may have moved): ``relax --geometry ring --from-state`` reads it."""
    b, a = _surfaces(sheet)
    return {
        "geometry": "ring",
        "params": dict(extra["params"]),
        "basal": b.tolist(),
        "apical": a.tolist(),
    }

