"""environment.boxes: a validated list of boxes, each with its own surfaces."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from toolbox.scene.environment import Environment, EnvironmentConfigError, boxes_from_config

STEPS = [{"name": "step1", "center": [0.3, 0.0, 0.135], "size": [0.12, 0.5, 0.27]},
         {"name": "step2", "center": [0.45, 0.0, 0.505], "size": [0.12, 0.5, 0.03], "friction": 0.8},
         {"name": "rail", "center": [0.6, 0.3, 0.9], "size": [0.1, 0.05, 0.04], "yaw": 0}]


def test_boxes_and_their_surfaces():
    boxes = boxes_from_config(STEPS, "s.yaml", default_friction=0.4)
    assert [b.name for b in boxes] == ["step1", "step2", "rail"]
    assert [b.friction for b in boxes] == [0.4, 0.8, 0.4]
    env = Environment(0.0, 0.4, boxes)
    surfaces = env.surfaces()
    for b in ("step1", "step2", "rail"):
        for face in ("", ".front", ".back", ".left", ".right", ".bottom"):
            assert b + face in surfaces
    top = env.surface("step2")
    assert top.point == pytest.approx([0.45, 0.0, 0.52]) and top.normal == pytest.approx([0, 0, 1])
    assert top.half_extent == pytest.approx([0.06, 0.25])
    assert env.surface("step1.front").point == pytest.approx([0.24, 0.0, 0.135])
    assert boxes[0].signed_distance([0.3, 0.0, 0.37]) == pytest.approx(0.1)


@pytest.mark.parametrize("items, key, message", [
    ({"name": "a"}, "environment.boxes", "expected a list of {name, center, size, yaw, friction}, got dict"),
    (["a"], r"environment.boxes\[0\]", "expected a mapping"),
    ([{"name": "a", "center": [0, 0, 0]}], r"environment.boxes\[0\].size", "missing: \\[depth x"),
    ([{"name": "a", "center": [0, 0, 0], "size": [1, 1, 1], "colour": "red"}], r"environment.boxes\[0\].colour",
     "unknown key"),
    ([{"name": "a", "centre": [0, 0, 0], "size": [1, 1, 1]}], r"environment.boxes\[0\].centre",
     "unknown key \\(did you mean 'center'\\?\\)"),
    ([{"name": "floor", "center": [0, 0, 0], "size": [1, 1, 1]}], r"environment.boxes\[0\].name",
     "expected a non-empty name without '.', not 'floor'; got 'floor'"),
    ([{"name": "a.b", "center": [0, 0, 0], "size": [1, 1, 1]}], r"environment.boxes\[0\].name",
     "expected a non-empty name without '.', not 'floor'; got 'a.b'"),
    ([STEPS[0], dict(STEPS[1], name="step1")], r"environment.boxes\[1\].name", "duplicate box name 'step1'"),
    ([{"name": "a", "center": [0, 0], "size": [1, 1, 1]}], r"environment.boxes\[0\].center",
     r"expected three numbers \[m\], got \[0, 0\]"),
    ([{"name": "a", "center": [0, 0, 0], "size": [1, -1, 1]}], r"environment.boxes\[0\].size",
     "expected three positive lengths"),
    ([{"name": "a", "center": [0, 0, 0], "size": [1, 1, 1], "yaw": 0.3}], r"environment.boxes\[0\].yaw",
     "rotated boxes are not supported \\(got 0.3 rad\\)"),
    ([{"name": "a", "center": [0, 0, 0], "size": [1, 1, 1], "friction": 0}], r"environment.boxes\[0\].friction",
     "expected a positive friction coefficient, got 0"),
])
def test_bad_box_lists(items, key, message):
    with pytest.raises(EnvironmentConfigError, match=f"^s.yaml: {key}: {message}"):
        boxes_from_config(items, "s.yaml")


def test_overlap_warns_with_both_names():
    a = {"name": "a", "center": [0, 0, 0.5], "size": [1, 1, 1]}
    b = {"name": "b", "center": [0.5, 0, 0.5], "size": [1, 1, 1]}
    with pytest.warns(UserWarning, match=r"s.yaml: environment.boxes\[1\]: box 'b' overlaps box 'a'"):
        boxes_from_config([a, b], "s.yaml")
    c = {"name": "c", "center": [1.0, 0, 0.5], "size": [1, 1, 1]}  # touching a face is not overlapping
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(boxes_from_config([a, c], "s.yaml")) == 2
    assert np.allclose(boxes_from_config([a], "s.yaml")[0].upper, [0.5, 0.5, 1.0])
