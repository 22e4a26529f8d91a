"""The pytest plugin users point at their own scenarios."""
import pytest

from conftest import REPO


@pytest.mark.slow  # a whole scenario through the plugin
def test_climb_check_fixture_passes_a_good_scenario(climb_check):
    """The whole check of a small scenario: postures, the motion (stand -> both hands on the
    table), statics at every knot, the PyBullet holds and the execution."""
    result = climb_check(REPO / "scenarios" / "hands_on_table.yaml")
    assert result["plan"].success and result["check"]["passed"]
    assert result["plan"].motion_plan["success"] and result["check"]["execution"]["executed"]


def test_check_scenario_reports_a_failing_one(tmp_path):
    import pytest

    from toolbox.pytest_plugin import check_scenario

    bad = tmp_path / "bad.yaml"
    bad.write_text((REPO / "scenarios" / "hands_on_table.yaml").read_text()
                   .replace("robot: ../robots/coman", f"robot: {REPO / 'robots' / 'coman'}")
                   .replace("surface: table, reference: [0.45, 0.15, 0.30]", "surface: table.bottom, reference: null"))
    with pytest.raises(AssertionError, match="scenario .*bad.yaml failed:\n  planning: stance 'hands_on_table'"):
        check_scenario(bad, tmp_path / "out", pybullet=False)


def test_the_plugin_limits_blas_to_one_thread_before_numpy_loads(tmp_path):
    """A pytest process with the toolbox installed plans as the climb command does: one BLAS
    thread (OpenBLAS starts its threads when numpy loads, so the count of the process's threads
    shows it took effect), unless CLIMB_THREADS asks for more."""
    import os
    import subprocess
    import sys

    (tmp_path / "test_probe.py").write_text(
        "import os\n\ndef test_probe():\n    import numpy  # noqa: F401\n"
        "    print('PROBE', os.environ.get('OPENBLAS_NUM_THREADS'), len(os.listdir('/proc/self/task')))\n")
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "CLIMB_THREADS")}

    def probe(**extra):
        out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-s", "-p", "no:cacheprovider", str(tmp_path)],
                             env={**env, **extra}, capture_output=True, text=True, cwd=tmp_path, check=True).stdout
        line = next(x for x in out.splitlines() if x.startswith("PROBE"))
        return line.split()[1], int(line.split()[2])

    assert probe() == ("1", 1)
    assert probe(CLIMB_THREADS="2")[0] == "2"
