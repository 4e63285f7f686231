"""The spawned helper (aris_ctl.core.helper) gives the result the task gives here; a missing,
broken or dismissed helper costs time, not the result; and ``simulate`` draws the same PNG
with its helper as without (byte for byte), leaving no process behind."""

import os
import time

import pytest

from aris_ctl.core import helper as H


def _square(x):
    return x * x, os.getpid()


def _fail(message):
    raise ValueError(message)


def test_beside_without_helper_runs_here():
    assert H.Beside(None, _square, (7,)).result() == (49, os.getpid())
    assert not H.Beside(None, _square, (7,)).handed_off


def test_beside_runs_in_the_helper_and_raises_its_errors_here():
    pool = H.start_helper()
    assert pool is not None
    try:
        task = H.Beside(pool, _square, (9,))
        assert task.handed_off
        value, pid = task.result()
        assert value == 81 and pid != os.getpid()
        with pytest.raises(ValueError, match="from the helper"):
            H.Beside(pool, _fail, ("from the helper",)).result()
    finally:
        pool.shutdown()


def test_a_dead_or_shut_down_helper_leaves_the_task_here():
    pool = H.start_helper()
    try:
        pool.submit(os._exit, 3)   # the worker dies: every later task of the pool breaks
        time.sleep(0.5)
        value, pid = H.Beside(pool, _square, (4,)).result()
        assert value == 16 and pid == os.getpid()
    finally:
        pool.shutdown()
    value, pid = H.Beside(pool, _square, (5,)).result()   # shut down: submit refuses
    assert value == 25 and pid == os.getpid()


def test_no_helper_where_too_few_cpus():
    assert H.start_helper(min_cpus=H.usable_cpus() + 1) is None


def test_dismiss_ends_the_worker_after_its_tasks():
    pool = H.start_helper()
    task = pool.submit(_square, 3)
    workers = list(pool._processes.values())   # (to watch them end; not used by the code)
    H.dismiss(pool)
    assert task.result()[0] == 9          # the queued task still ran
    for process in workers:
        process.join(timeout=10)
        assert process.exitcode == 0      # left by os._exit(0), not killed
    H.dismiss(pool)                       # twice is harmless


def test_simulate_png_with_and_without_helper_identical(tmp_path):
    """The MIM impulse scenario (linear and nonlinear) written twice: the PNG drawn by the
    helper and here; every file byte for byte the same."""
    from aris_ctl.app import simulate as S

    def write(out, use_helper):
        with S.FigureHelper() as helper:
            cfg, scenario, runs = S.simulate("configs/mim.yaml", "impulse_force",
                                             duration="5 s", out_dir=out,
                                             helper=helper if use_helper else None)
            if use_helper:
                assert helper.pool is not None or H.usable_cpus() < 2
            return S.write_simulation(out, cfg, scenario, runs,
                                      helper=helper if use_helper else None)

    here = write(tmp_path / "here", False)
    there = write(tmp_path / "there", True)
    names = sorted(p.name for p in (tmp_path / "here").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "there").iterdir())
    for a, b in zip(here["files"], there["files"], strict=True):
        assert open(a, "rb").read() == open(b, "rb").read(), a


def test_a_linear_run_alone_starts_no_helper(tmp_path):
    """Without the nonlinear model the run ends before a helper would be up: none starts."""
    from aris_ctl.app import simulate as S

    with S.FigureHelper() as helper:
        S.simulate("configs/mim.yaml", "impulse_force", nonlinear=False, duration="5 s",
                   out_dir=tmp_path, helper=helper)
        assert helper.pool is None
