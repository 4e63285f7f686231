"""The batch engine: points of a study in chunks on ``dask.distributed``, streamed to Parquet.

A *study* is an object with ``key`` (a hash of everything that decides its results: config,
controller, sampling), ``n_points`` and ``run_point(index) -> dict`` (one row; picklable, the
same object is sent once to every worker). :func:`run_study`

* starts a ``LocalCluster`` (``n_workers`` processes, one thread and one BLAS thread each) or
  connects to ``scheduler`` (an existing cluster: dask-jobqueue, Kubernetes, ``dask
  scheduler``);
* skips the points already in ``DIR/results.parquet/`` under the same study key (resume);
* submits the rest in chunks of ``chunk_size`` points (default: about 8 chunks per worker, at
  most 50 points: per-task scheduling costs ~1-5 ms against 0.05-1 s per point);
* writes one part file per finished chunk (to a temporary name, then renamed: a killed run
  leaves whole part files only), with a rich progress bar (rate, ETA);
* records a point that raises as a row with its ``error`` (the study goes on).

``n_workers=0`` runs the points in this process, in order, without Dask (the serial reference).
"""

from __future__ import annotations

import json
import math
import os
import time
import traceback
import uuid
import warnings
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..core.errors import ConfigError

BLAS_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
TABLE = "results.parquet"


def versions() -> dict:
    """Versions of the packages that decide a point's numbers."""
    import importlib.metadata as md

    out = {}
    for pkg in ("aris-ctl", "control", "numpy", "scipy", "slycot", "dask", "pyarrow"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return out


def safe_point(study, index: int) -> dict:
    """``study.run_point(index)`` with its wall time; an exception becomes the row's ``error``."""
    t0 = time.perf_counter()
    try:
        row = study.run_point(index)
        error = None
    except Exception as exc:  # a failing point never kills the study
        row = study.failed_row(index) if hasattr(study, "failed_row") else {}
        last = traceback.extract_tb(exc.__traceback__)[-1]
        error = f"{type(exc).__name__}: {exc} ({Path(last.filename).name}:{last.lineno})"
        row["passed"] = False
    row.update(index=int(index), study_key=study.key, error=error,
               seconds=time.perf_counter() - t0)
    return row


def run_chunk(study, indices: list[int]) -> list[dict]:
    """The rows of ``indices`` (the unit of work sent to a worker)."""
    return [safe_point(study, i) for i in indices]


def table_dir(out_dir) -> Path:
    return Path(out_dir) / TABLE


def _parts(path: Path) -> list[Path]:
    return sorted(path.glob("part-*.parquet")) if path.is_dir() else []


def part_files(out_dir) -> list[Path]:
    """The part files of the study table of ``DIR`` (what its manifest records)."""
    return _parts(table_dir(out_dir))


def _read_part(p: Path) -> pa.Table:
    try:
        return pq.read_table(p)
    except (pa.ArrowException, OSError) as exc:
        raise ConfigError("-o", f"{p} is not a readable part of a study table "
                          f"({type(exc).__name__}); remove it or choose another folder") from None


def _read_parts(path: Path) -> list[pa.Table]:
    return [_read_part(p) for p in _parts(path)]


def unify_parts(out_dir) -> None:
    """Give every part file of the table one schema (the union, types promoted: a part of
    failed rows has fewer columns and an ``error`` of text where the others have nulls), so
    that ``pyarrow.parquet.read_table(DIR/results.parquet)`` -- which takes the first part's
    schema -- reads every column of every row. Each part is rewritten whole (temporary name,
    then rename), only when its schema differs."""
    path = table_dir(out_dir)
    parts = _parts(path)
    tables = [_read_part(p) for p in parts]
    if len(tables) < 2:
        return
    schema = pa.unify_schemas([t.schema for t in tables], promote_options="permissive")
    for part, table in zip(parts, tables, strict=True):
        if table.schema.equals(schema):
            continue
        full = pa.table({f.name: (table[f.name].cast(f.type) if f.name in table.column_names
                                  else pa.nulls(table.num_rows, f.type)) for f in schema})
        tmp = path / f".{part.name}.tmp"
        pq.write_table(full, tmp)
        os.replace(tmp, part)


def read_results(out_dir, key: str | None = None) -> pa.Table | None:
    """The study table of ``DIR`` (rows of ``key`` only, when given), sorted by index."""
    tables = _read_parts(table_dir(out_dir))
    if not tables:
        return None
    table = pa.concat_tables(tables, promote_options="default")
    if key is not None:
        table = table.filter(pa.compute.equal(table["study_key"], key))
    return table.sort_by("index")


def done_indices(out_dir, key: str) -> set[int]:
    """Indices already recorded under ``key`` (what a rerun skips)."""
    done = set()
    for t in _read_parts(table_dir(out_dir)):
        keys = t.column("study_key").to_pylist()
        done.update(i for i, k in zip(t.column("index").to_pylist(), keys, strict=True)
                    if k == key)
    return done


def write_part(out_dir, rows: list[dict], meta: dict) -> Path:
    """Write one chunk's rows as a part file (temporary name, then rename)."""
    path = table_dir(out_dir)
    path.mkdir(parents=True, exist_ok=True)
    rows = sorted(rows, key=lambda r: r["index"])
    rows = [{**meta, **r} for r in rows]
    names = list(dict.fromkeys(k for r in rows for k in r))  # a failed row has fewer columns
    table = pa.Table.from_pydict({k: [r.get(k) for r in rows] for k in names})
    name = f"part-{rows[0]['index']:07d}-{rows[-1]['index']:07d}-{uuid.uuid4().hex[:8]}.parquet"
    tmp = path / f".{name}.tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, path / name)
    return path / name


def chunks(indices: list[int], size: int) -> list[list[int]]:
    return [indices[i:i + size] for i in range(0, len(indices), size)]


def default_chunk_size(n: int, workers: int) -> int:
    """About 8 chunks per worker (load balance, resume granularity), 1..50 points each."""
    return max(1, min(50, math.ceil(n / (8 * max(workers, 1)))))


def _progress(total: int, done: int, enabled: bool):
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    console = Console(stderr=True)
    progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                        TextColumn("{task.fields[rate]}"), TimeElapsedColumn(),
                        TextColumn("ETA"), TimeRemainingColumn(), console=console,
                        disable=not (enabled and console.is_terminal))
    task = progress.add_task("points", total=total, completed=done, rate="")
    return progress, task


# the most points one study may hold: at ~0.2 s a point (light checks on ARIS) a million is
# ~55 h of one core; beyond it the point list, the seeds and the table outgrow one machine's
# bookkeeping (--samples 100000000 hung in setting it up)
MAX_POINTS = 1_000_000


def check_points(label: str, n: int) -> None:
    """Refuse a study of fewer than 1 or more than MAX_POINTS points (``label``: the option).

    Raises
    ------
    ConfigError
        Naming the option, the count and the range.
    """
    if not 1 <= n <= MAX_POINTS:
        raise ConfigError(label, f"expected 1 to {MAX_POINTS} points (split a larger study "
                          "into several)", n)


def check_seed(seed: int) -> None:
    """Refuse a negative ``--seed`` (numpy's seed sequences take non-negative integers).

    Raises
    ------
    ConfigError
        Naming ``--seed`` and the value.
    """
    if seed < 0:
        raise ConfigError("--seed", "expected a non-negative integer", seed)


def max_local_workers() -> int:
    """The most LocalCluster processes accepted: 4 per core. Each runs one BLAS thread, so
    more than the cores buys no speed, and every one holds its own interpreter and imports
    (~0.2 GB before any work): 999 of them exhausted a 24 GB machine. Larger runs go to a
    Dask cluster (``--scheduler``)."""
    return 4 * (os.cpu_count() or 1)


def check_workers(n_workers: int) -> None:
    """Refuse a ``--workers`` below 0 or above :func:`max_local_workers`.

    Raises
    ------
    ConfigError
        Naming ``--workers``, the value and the range.
    """
    top = max_local_workers()
    if not 0 <= n_workers <= top:
        raise ConfigError("--workers", f"expected 0 (serial) to {top} local processes (4 "
                          f"per core here); for more, give --scheduler of a Dask cluster",
                          n_workers)


def make_client(n_workers: int, scheduler: str | None):
    """A ``distributed.Client``: on ``scheduler`` or on a new ``LocalCluster``."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ConfigError("--scheduler", f"cannot connect to the Dask scheduler ({exc})",
                              scheduler) from None
    if n_workers < 1:
        raise ConfigError("--workers", "expected a positive number of workers", n_workers)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "port 8787 in use": not ours to show
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, env=dict(BLAS_ENV),
                               silence_logs=50)
    return Client(cluster)


def close_client(client) -> None:
    cluster = client.cluster
    client.close()
    if cluster is not None:
        cluster.close()


def run_study(study, out_dir, n_workers: int = 2, scheduler: str | None = None,
              chunk_size: int | None = None, progress: bool = True, client=None,
              meta: dict | None = None) -> dict:
    """Run every point of ``study`` not yet in ``DIR/results.parquet``; return run statistics.

    Parameters
    ----------
    study : object
        ``key``, ``n_points``, ``run_point(index)`` (see the module docstring).
    out_dir : path
        The study folder; the table is ``out_dir/results.parquet/`` (a Parquet dataset: one
        part file per finished chunk; ``pyarrow.parquet.read_table`` reads it as one table).
    n_workers : int
        ``LocalCluster`` workers (processes); 0 runs serially in this process.
    scheduler : str, optional
        Address of an existing scheduler (``tcp://host:8786``); ``n_workers`` is then unused.
    client : distributed.Client, optional
        An open client to use (left open).
    meta : dict, optional
        Constant columns of every row (versions, config hash).

    Returns
    -------
    dict
        ``points`` (run now), ``skipped`` (already done), ``chunks``, ``chunk_size``,
        ``wall_seconds``, ``point_seconds`` (sum of the per-point times), ``workers``.
    """
    check_workers(n_workers)
    if chunk_size is not None and chunk_size < 1:
        raise ConfigError("--chunk-size", "expected a positive number of points", chunk_size)
    meta = {"versions": json.dumps(versions(), sort_keys=True), **(meta or {})}
    done = done_indices(out_dir, study.key)
    todo = [i for i in range(study.n_points) if i not in done]
    stats = {"points": len(todo), "skipped": len(done & set(range(study.n_points))),
             "chunks": 0, "wall_seconds": 0.0, "point_seconds": 0.0, "workers": n_workers}
    t0 = time.perf_counter()
    bar, task = _progress(study.n_points, stats["skipped"], progress)
    if not todo:
        return stats
    own = client is None and (n_workers > 0 or scheduler)
    if own:   # no more local processes than points to run (each one costs its imports)
        client = make_client(min(n_workers, len(todo)), scheduler)
    workers = len(client.scheduler_info()["workers"]) if client is not None else 1
    size = chunk_size or default_chunk_size(len(todo), workers)
    batches = chunks(todo, size)
    stats.update(chunks=len(batches), chunk_size=size, workers=workers if client else 0)
    n_done = 0
    try:
        with bar:
            for rows in _results(client, study, batches):
                write_part(out_dir, rows, meta)
                stats["point_seconds"] += sum(r["seconds"] for r in rows)
                n_done += len(rows)
                rate = n_done / (time.perf_counter() - t0)
                bar.update(task, advance=len(rows), rate=f"{rate:.2f} pt/s")
    finally:
        if own:
            close_client(client)
    unify_parts(out_dir)
    stats["wall_seconds"] = time.perf_counter() - t0
    return stats


def _results(client, study, batches):
    """Yield the rows of each chunk as it finishes (serial without a client)."""
    if client is None:
        for b in batches:
            yield run_chunk(study, b)
        return
    from distributed import as_completed

    [remote] = client.scatter([study], broadcast=True)
    futures = [client.submit(run_chunk, remote, b, pure=False) for b in batches]
    for fut in as_completed(futures):
        yield fut.result()
        fut.release()


def to_numpy(table: pa.Table, column: str) -> np.ndarray:
    """One column as a float array (nulls: NaN)."""
    return np.asarray(table.column(column).to_numpy(zero_copy_only=False), dtype=float)
