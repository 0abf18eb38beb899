"""``vdcgen.sweep``: many closed-loop runs of one model, on threads here or as Dask tasks.

The sweep is ``vdcgen sweep``'s (docs/sweep.md): the same file (or the same structure as a
dict), the same runs, the same rows. Dask is imported only when a client is given.
"""

from __future__ import annotations

import json
import os

from . import _native


def _source(sweep):
    """The sweep's text, its name in messages and the folder its motion files are relative to."""
    if isinstance(sweep, dict):
        # JSON is YAML: the dict is read by the same parser as a sweep file.
        return json.dumps(sweep), "the sweep dict", os.getcwd()
    path = os.path.abspath(os.fspath(sweep))
    with open(path, encoding="utf-8") as f:
        return f.read(), os.fspath(sweep), os.path.dirname(path)


def _run(model, text, name, folder, index):
    """One run of a sweep: what a Dask worker computes."""
    return _native._sweep_run(model, text, name, folder, index)


def sweep(model, sweep, *, jobs=None, client=None):
    """The rows of a sweep of ``model`` (a model file's path), one dict per run in run order.

    ``sweep`` is a sweep file's path or a dict of the same structure (motion files relative to
    the file's folder, or to the working directory for a dict). Without ``client`` the runs go
    on ``jobs`` threads here (default: every core); with a ``dask.distributed`` client each
    run is a task on its workers (which need vdcgen installed and the files at the same
    paths). The keys are the CSV columns of ``vdcgen sweep``: ``run``, the varied quantities,
    ``status``, the summary of ``vdcgen simulate --json`` and ``error`` (``None`` unless the
    run failed). A failed run is a row, not an exception; a bad sweep raises ``ConfigError``.
    """
    model = os.path.abspath(os.fspath(model))
    text, name, folder = _source(sweep)
    if client is None:
        return _native._sweep(model, text, name, folder, jobs or os.cpu_count() or 1)
    n = _native._sweep_size(model, text, name, folder)
    futures = client.map(_run, [model] * n, [text] * n, [name] * n, [folder] * n, range(n), pure=False)
    return client.gather(futures)
