"""Whole datasets on a Dask `distributed` cluster: the rows of `keypose batch`'s summary.

    >>> from distributed import Client
    >>> import keypose.dask
    >>> rows = keypose.dask.batch(["../shared/data/cmu"], client=Client("tcp://scheduler:8786"))

The files go out as a few tasks per worker thread (each reads and extracts its files in turn, in
that worker's process); the rows come back in the batch's sorted order, with the columns of
summary.json (docs/batch.md). Nothing is
written: the rows are returned. docs/scale.md says how to point this at a real cluster, and why on
one machine a LocalCluster of threads (processes=False) is the quickest: read and extract release
the GIL, and threads start without a second `import distributed` per worker.
"""

from __future__ import annotations

from typing import Iterable, Optional

import keypose
from keypose import _keypose

__all__ = ["batch", "extract_row"]


def extract_row(path: str, name: str, extract_options: dict) -> dict:
    """One summary row of `keypose batch` for one file: read + extract, or the file's error.

    The row is the library's per-file job (run_batch_file, keypose/batch.h) with no output folder:
    the CLI's row from the same code. Runs on a worker; returns plain data (picklable) only.
    """
    options = keypose._check_extract_options(extract_options)
    return _keypose.batch_file(path, name, options, keypose._workspace())


#: Tasks per worker thread: enough for the scheduler to even out files of different lengths
#: (and to steal work from a slow worker), few enough that its round trips per task stay a small
#: share of a batch (docs/python.md, "Measured").
TASKS_PER_THREAD = 4


def _extract_rows(paths: list, names: list, extract_options: dict) -> list:
    """One task: the rows of several files, extract_row on each in turn."""
    return [extract_row(p, n, extract_options) for p, n in zip(paths, names)]


def _task_groups(files: int, threads: int) -> list:
    """The files' indices per task: files i, i + tasks, i + 2 tasks, ... in task i, so that every
    task gets a share of the long and the short takes of a sorted folder."""
    tasks = max(1, min(files, threads * TASKS_PER_THREAD))
    return [list(range(t, files, tasks)) for t in range(tasks)]


def batch(paths: Iterable[str], client=None, **extract_options) -> list:
    """Maps keypose.extract over the motion files under paths on a distributed cluster.

    Args:
        paths: files and folders, as `keypose batch INPUTS...` takes them (keypose.discover).
            Every worker must see the files at the same paths (a shared file system).
        client: a distributed.Client; None: the current default client (distributed.get_client()),
            which raises ValueError when there is none.
        **extract_options: keyword arguments of keypose.extract (method, alpha, keys, ratio, ...),
            checked here once before any task is sent.

    Returns:
        A list of dicts, one per file in the batch's order, with the summary.json row keys: file,
        result, status ("ok" or "error"), frames, keys, ratio_pct, paper_E, position_mean_cm,
        position_max_cm, slide_cm_per_s, max_contact_error_cm, time_ms, error.
    """
    from distributed import get_client

    if client is None:
        client = get_client()
    if isinstance(paths, str):
        paths = [paths]
    inputs = keypose.discover(list(paths))
    # Fail on a bad option here, not in every task: extract's own checks and the library's.
    try:
        keypose._check_extract_options(extract_options)
    except TypeError as e:
        raise TypeError(f"batch: {e}") from None
    except ValueError as e:  # keypose.Error is a ValueError too
        raise type(e)(f"batch: {e}") from None
    if not inputs:
        return []
    threads = sum(client.nthreads().values()) or 1
    groups = _task_groups(len(inputs), threads)
    futures = client.map(_extract_rows, [[inputs[i][0] for i in g] for g in groups],
                         [[inputs[i][1] for i in g] for g in groups], [extract_options] * len(groups), pure=False)
    rows = [None] * len(inputs)
    for group, group_rows in zip(groups, client.gather(futures)):
        for i, row in zip(group, group_rows):
            rows[i] = row
    return rows

