"""One spawned helper process, for work a command can hand off to the machine's other core.

:func:`start_helper` starts a one-worker :class:`~concurrent.futures.ProcessPoolExecutor`
(spawned: no fork of a process that holds BLAS threads or matplotlib state) and submits a
warm-up at once, so that the helper's imports overlap the caller's own work.
:class:`Beside` hands one task to it and gives its result; a helper that is missing (one CPU,
no processes here, a daemonic process) or dies costs time, not the result: the task then
runs in this process. An ordinary exception of the task is raised here, as it would have
been had the task run here.

``report`` uses it to draw pages beside the analysis (:mod:`aris_ctl.report.pages`),
``simulate`` to draw its figure while the runs are integrated and the tables written.

Examples
--------
>>> Beside(None, sum, ([1, 2, 3],)).result()   # no helper: run here
6
"""

from __future__ import annotations

import os


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity where the OS says, else the count)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def start_helper(warm_up=None, min_cpus: int = 1):
    """A one-worker spawned executor with ``warm_up`` (a module-level function) submitted,
    or None where fewer than ``min_cpus`` CPUs are usable or no process can start."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if usable_cpus() < min_cpus:
        return None
    pool = None
    try:
        pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
        if warm_up is not None:
            pool.submit(warm_up)   # the process starts here
        return pool
    # OSError: no processes (a sandbox, a full process table); AssertionError: this is a
    # daemonic process (a multiprocessing worker), which may not have children
    except (OSError, AssertionError):
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
        return None


def dismiss(pool) -> None:
    """Let the helper ``pool`` end without waiting for it: once the tasks it has are done
    (none is cancelled), it leaves at once, by ``os._exit``.

    Its interpreter's own teardown (modules, matplotlib: ~0.2-0.4 s) would otherwise be
    waited for at this process's exit, where :mod:`concurrent.futures` joins its workers.
    The one worker runs its tasks in order, so the exit comes after every task submitted
    before it has returned (and closed the files it wrote).
    """
    from concurrent.futures.process import BrokenProcessPool

    try:
        pool.submit(os._exit, 0)
    except (BrokenProcessPool, RuntimeError):   # broken or shut down already
        pass
    pool.shutdown(wait=False)


class Beside:
    """``fn(*args)`` handed to ``helper`` (an executor or None) at construction;
    :meth:`result` waits for it, or runs it here when there is no helper or it died."""

    def __init__(self, helper, fn, args: tuple = ()):
        from concurrent.futures.process import BrokenProcessPool

        self._fn, self._args, self._future = fn, tuple(args), None
        if helper is not None:
            try:
                self._future = helper.submit(fn, *self._args)
            except (BrokenProcessPool, RuntimeError):   # broken, or shut down: run here
                self._future = None

    @property
    def handed_off(self) -> bool:
        """Whether the task went to the helper (it may still die there)."""
        return self._future is not None

    def result(self):
        from concurrent.futures.process import BrokenProcessPool

        if self._future is not None:
            try:
                return self._future.result()
            except BrokenProcessPool:   # the helper died: the task is done here
                self._future = None
        return self._fn(*self._args)


__all__ = ["Beside", "dismiss", "start_helper", "usable_cpus"]
