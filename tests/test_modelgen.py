
import pytest

from toolbox.errors import ModelFileError, RobotConfigError
from toolbox.model.modelgen import load_table, urdf_xml

from conftest import REPO

TABLE = REPO / "robots" / "coman" / "model.yaml"


def test_committed_urdf_is_current():
    committed = (REPO / "robots" / "coman" / "coman.urdf").read_text()
    assert urdf_xml(load_table(TABLE)) == committed, "run: climb urdf robots/coman/model.yaml"


def test_every_link_has_an_inertial():
    import yourdfpy

    urdf = yourdfpy.URDF.load(str(REPO / "robots" / "coman" / "coman.urdf"), build_scene_graph=False, load_meshes=False)
    assert all(link.inertial is not None for link in urdf.robot.links)
    assert not any(g.geometry.mesh for link in urdf.robot.links for g in link.collisions)


def test_sole_and_palm_boxes_match_their_corners():
    table = load_table(TABLE)
    for side in "LR":
        (sole,) = table["collision"][f"{side}Foot"]
        assert sole["box"][:2] == [0.2, 0.1]
        # upstream corners in the foot frame: sole at z = -0.09, x in [-0.07, 0.13], y in [-0.05, 0.05]
        cx, cy, cz = sole["xyz"]
        assert cx - 0.1 == pytest.approx(-0.07) and cx + 0.1 == pytest.approx(0.13)
        assert cy == 0.0 and cz - sole["box"][2] / 2 == pytest.approx(-0.09)
        (palm,) = table["collision"][f"{side}SoftHand"]
        assert palm["box"][0] == pytest.approx(0.08) and palm["box"][2] == pytest.approx(0.06)


def test_table_errors_name_the_key(tmp_path):
    bad = tmp_path / "model.yaml"
    bad.write_text("name: x\nroot: a\nlinks:\n  a: {mass: 1.0, com: [0, 0], inertia: [1, 0, 0, 1, 0, 1]}\n")
    with pytest.raises(RobotConfigError, match=r"links\.a\.com.*expected 3 finite numbers"):
        urdf_xml(load_table(bad))
    bad.write_text("name: x\nroot: a\njoints:\n  - {name: j, type: hinge, parent: a, child: b}\n")
    with pytest.raises(RobotConfigError, match=r"joints\[0\]\.type.*expected one of revolute"):
        urdf_xml(load_table(bad))
    with pytest.raises(ModelFileError, match="model table not found"):
        load_table(tmp_path / "missing.yaml")
