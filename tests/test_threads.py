"""Solver processes run single-threaded BLAS unless told otherwise (toolbox.solve.threads)."""
from __future__ import annotations

import subprocess
import sys

import pytest

from toolbox.solve.threads import THREAD_VARIABLES, ThreadsError, limit_threads, thread_count, thread_environment

from conftest import REPO


def test_thread_count_sources():
    assert thread_count(None, {}) == 1
    assert thread_count(None, {"CLIMB_THREADS": "2"}) == 2
    assert thread_count(3, {"CLIMB_THREADS": "2"}) == 3  # --threads wins
    with pytest.raises(ThreadsError, match="CLIMB_THREADS: expected a positive integer thread count, got 'many'"):
        thread_count(None, {"CLIMB_THREADS": "many"})
    with pytest.raises(ThreadsError, match="--threads"):
        thread_count(0, {})


def test_limit_threads_keeps_user_settings_unless_told():
    env = {"OMP_NUM_THREADS": "4"}
    assert limit_threads(None, env) == {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "4", "MKL_NUM_THREADS": "1"}
    env = {"OMP_NUM_THREADS": "4", "CLIMB_THREADS": "2"}
    assert limit_threads(None, env) == thread_environment(2)
    assert set(thread_environment(1)) == set(THREAD_VARIABLES)


def _run(code: str, **env) -> str:
    import os

    e = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES and k != "CLIMB_THREADS"}
    e.update(env, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e, check=True,
                          cwd=str(REPO)).stdout.strip()


def test_the_cli_sets_the_threads_before_numpy_loads():
    # importing the CLI loads neither numpy nor casadi, so main() can still set the variables
    assert _run("import sys, toolbox.cli; print('numpy' in sys.modules or 'casadi' in sys.modules)") == "False"
    code = ("import os, toolbox.cli as c; c.main(['--threads', '3', 'scenarios']); "
            "print(os.environ['OPENBLAS_NUM_THREADS'], os.environ['OMP_NUM_THREADS'])")
    assert _run(code).splitlines()[-1] == "3 3"
    code = "import os, toolbox.cli as c; c.main(['scenarios']); print(os.environ['OPENBLAS_NUM_THREADS'])"
    assert _run(code).splitlines()[-1] == "1"


def test_a_bad_thread_count_is_an_error(capsys):
    from toolbox.cli import main

    assert main(["--threads", "zero", "scenarios"]) == 2
    assert "--threads: expected a positive integer thread count, got 'zero'" in capsys.readouterr().err
