"""Threads of the numerical libraries in solver processes.

NumPy's OpenBLAS and CasADi's own OpenBLAS (used by MUMPS inside Ipopt) start one thread per
core by default. The stage NLPs are small (tens of variables, a few hundred rows): a second BLAS
thread only spins, and on a 2-core machine it halves what a sweep's two workers can do (system
time 8.1 s of 23.5 s CPU for the default plan, docs/performance.md). So the ``climb`` command and
every sweep worker run with single-threaded BLAS unless told otherwise: ``--threads N`` on the
command line, or ``CLIMB_THREADS=N`` in the environment.

The libraries read these variables once, when they load, so :func:`limit_threads` must run
before ``numpy`` or ``casadi`` is imported (``toolbox.cli.main`` calls it before it builds its
parser, which loads them).
"""
from __future__ import annotations

import os
import sys
from typing import MutableMapping

from toolbox.errors import ToolboxError

__all__ = ["THREAD_VARIABLES", "ThreadsError", "thread_count", "thread_environment", "limit_threads"]

#: The variables that fix the thread count of OpenBLAS, OpenMP (libgomp) and MKL.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


class ThreadsError(ToolboxError):
    """A thread count that is not a positive integer (``source`` says where it came from)."""

    def __init__(self, source: str, value):
        self.source, self.value = source, value
        super().__init__(f"{source}: expected a positive integer thread count, got {value!r}")


def thread_count(value=None, environ: MutableMapping[str, str] | None = None) -> int:
    """The thread count asked for: ``value`` (e.g. ``--threads``), else ``$CLIMB_THREADS``, else 1."""
    environ = os.environ if environ is None else environ
    source = "--threads"
    if value is None:
        value, source = environ.get("CLIMB_THREADS"), "CLIMB_THREADS"
        if value is None or value == "":
            return 1
    try:
        n = int(value)
    except (TypeError, ValueError):
        raise ThreadsError(source, value) from None
    if n < 1 or isinstance(value, bool) or (isinstance(value, float) and value != n):
        raise ThreadsError(source, value)
    return n


def thread_environment(n: int) -> dict[str, str]:
    """{variable: str(n)} for every variable of :data:`THREAD_VARIABLES`."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ThreadsError("thread_environment", n)
    return {k: str(n) for k in THREAD_VARIABLES}


def limit_threads(value=None, environ: MutableMapping[str, str] | None = None) -> dict[str, str]:
    """Set the thread variables in ``environ`` (default ``os.environ``) to :func:`thread_count`.

    An explicit count (``value`` or ``$CLIMB_THREADS``) overrides whatever the variables say;
    without one, a variable the user already set is kept and the others are set to 1. Returns the
    variables as set. Has no effect on a library already loaded in this process (for an explicit
    count a warning says which), so call it first."""
    environ = os.environ if environ is None else environ
    explicit = value is not None or bool(environ.get("CLIMB_THREADS"))
    n = thread_count(value, environ)
    changed = False
    for k, v in thread_environment(n).items():
        if (explicit or not environ.get(k)) and environ.get(k) != v:
            environ[k], changed = v, True
    if environ is os.environ and changed and explicit:
        loaded = [m for m in ("numpy", "casadi") if m in sys.modules]
        if loaded:
            import warnings

            warnings.warn(f"threads: {', '.join(loaded)} already loaded; the thread count {n} applies to "
                          f"libraries loaded from now on and to child processes", stacklevel=2)
    return {k: environ[k] for k in THREAD_VARIABLES}
