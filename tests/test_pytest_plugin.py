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
