"""Batch studies on Dask: Monte Carlo over the ``uncertainty:`` section and design sweeps.

:mod:`.engine` runs the points of a study on a ``dask.distributed`` cluster and streams them to
a Parquet dataset; :mod:`.montecarlo` and :mod:`.sweep` define the points; :mod:`.metrics` is
the per-point gate (full or light).
"""
