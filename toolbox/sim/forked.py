"""Run work in a forked child process on the machine's other core.

The simulations of a check (posture holds, the filmed execution's renderer) are independent and
single-threaded; a forked child inherits the robot and the plan, so nothing is pickled on the
way in, and only the result comes back through a pipe. A process that may not have children
(a sweep's daemonic worker) runs the work in place: :func:`may_fork`.
"""
from __future__ import annotations

import multiprocessing

from toolbox.errors import ToolboxError

__all__ = ["Forked", "may_fork"]


def may_fork() -> bool:
    """Whether this process may start children (not inside a daemonic worker) and has a second core."""
    import os

    return not multiprocessing.current_process().daemon and (os.cpu_count() or 1) > 1


class Forked:
    """``fn(*args)`` started in a forked child; :meth:`result` waits for its return value (it must
    pickle). An exception in the child is raised in the parent as a ToolboxError naming ``what``,
    with the child's exception type and message; a child that dies without answering, too."""

    def __init__(self, what: str, fn, *args):
        self.what = what
        self._conn, child = multiprocessing.Pipe(duplex=False)
        self._proc = multiprocessing.get_context("fork").Process(target=_answer, args=(child, fn, args), daemon=True)
        self._proc.start()
        child.close()  # the child's end: a child that dies is then an EOFError in result(), not a hang

    def result(self):
        try:
            status, value = self._conn.recv()
        except EOFError:
            status, value = "error", f"the child process ended without answering (exit code {self._proc.exitcode})"
        finally:
            self._conn.close()
            self._proc.join(timeout=30)
            if self._proc.is_alive():
                self._proc.kill()
        if status != "done":
            raise ToolboxError(f"{self.what}: {value}")
        return value


def _answer(conn, fn, args) -> None:
    try:
        answer = ("done", fn(*args))
    except Exception as e:  # noqa: BLE001 - raised in the parent, by name
        answer = ("error", f"{type(e).__name__}: {e}")
    conn.send(answer)
    conn.close()
