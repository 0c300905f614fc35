"""Sweeps on a ``dask.distributed`` cluster.

:func:`sweep` cuts the points of a sweep into chunks, runs each chunk on a
worker with the Rust core (the same code as ``epiflex sweep``), and gathers the
rows back sorted by ``point``: the same rows as the CLI's CSV. A point that
fails is a row with ``status`` "failed" and its ``message``, as in the CLI.

>>> from dask.distributed import Client, LocalCluster       # doctest: +SKIP
>>> with LocalCluster(n_workers=2, processes=True) as c, Client(c) as client:
...     df = epiflex.dask.sweep("figures/2c.toml", client=client)  # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any, Optional

from . import _config_text, _epiflex, _frame, _progress, _Progress


def _chunk(text: str, source: str, points: list):
    """One task: the rows of some points (run on a worker)."""
    return _epiflex.sweep_rows(text, points, source)[1]


def sweep(config: Any, client: Optional[Any] = None, chunk: int = 16, progress: Any = None):
    """Runs a sweep (a TOML path, TOML text or a dict with its structure) on a
    ``dask.distributed`` client (the default client when None), ``chunk`` points
    per task; returns the rows sorted by ``point``, as :func:`epiflex.sweep`
    (a pandas DataFrame when pandas is installed, else a dict of numpy arrays).

    Each task runs its chunk's points in parallel on the worker's cores (the
    Rust core's thread pool, RAYON_NUM_THREADS to cap it): one worker process
    per machine with ``threads_per_worker=1`` uses a cluster best. The numbers
    do not depend on the chunking nor on the threads. ``progress`` as in
    :func:`epiflex.sweep`, counted by chunks as they come back.
    """
    from dask.distributed import default_client

    if not (isinstance(chunk, int) and chunk >= 1):
        raise _epiflex.ParameterError(
            f"parameter chunk = {chunk!r} is out of range: allowed an integer >= 1"
        )
    client = client or default_client()
    text, source = _config_text(config)
    header, n = _epiflex.sweep_plan(text, source)  # checked here, before any task
    chunks = [list(range(i, min(i + chunk, n))) for i in range(0, n, chunk)]
    futures = client.map(
        _chunk, [text] * len(chunks), [source] * len(chunks), chunks, pure=False
    )
    show = _progress(progress, "dask sweep")
    if show is None:
        parts = client.gather(futures)
    else:
        from dask.distributed import as_completed

        done = {}
        try:
            show(0, n)
            for f in as_completed(futures):
                done[f.key] = f.result()
                show(sum(len(p) for p in done.values()), n)
        finally:
            if isinstance(show, _Progress):
                show.finish()
        parts = [done[f.key] for f in futures]
    rows = [r for part in parts for r in part]
    rows.sort(key=lambda r: int(r[0]))
    return _frame(header, rows)
