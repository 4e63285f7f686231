"""SIGTERM as an exception, and SIGINT/SIGTERM held back while a commit runs.

Kept apart from :mod:`aris_ctl.core.io` (and free of numpy) so that the CLI can install the
handlers without paying for the numerical stack (``aris-ctl --help``).
"""

from __future__ import annotations

import os
import signal
from contextlib import contextmanager

from .errors import Terminated


def _raise_terminated(signum, frame):
    raise Terminated()


@contextmanager
def sigterm_raises():
    """While the block runs, SIGTERM raises :class:`~aris_ctl.core.errors.Terminated`.

    Python's default for SIGTERM ends the process at once, without ``finally`` clean-up;
    as an exception it unwinds like Ctrl-C. Only a default handler is replaced (a caller's
    own handler stays), and only in the main thread (elsewhere signals cannot be set).
    """
    try:
        if signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
            yield
            return
        previous = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextmanager
def held_signals():
    """SIGINT and SIGTERM held back until the block ends: a commit or clean-up runs whole.

    The Python-level handlers are swapped for one that only records the signal (a signal
    mask would not do: the process's other threads, e.g. BLAS workers, still take the
    signal and Python then runs its handler in the main thread anyway). On exit the old
    handlers return and a held signal is acted on as it would have been.
    """
    held: list[int] = []

    def hold(signum, frame):
        held.append(signum)

    try:
        previous = {sig: signal.signal(sig, hold) for sig in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread: signals cannot be handled here anyway
        yield
        return
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if held:
            _deliver(held[0], previous[held[0]])


def _deliver(signum: int, handler) -> None:
    """Act on a held signal as its handler would have (default: the default action)."""
    if callable(handler):
        handler(signum, None)
    elif handler == signal.SIG_DFL:
        os.kill(os.getpid(), signum)
