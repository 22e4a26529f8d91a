"""Collision spheres fitted to meshes (toolbox.model.spheres): determinism, coverage of a denser
resampling than the one fitted, COMAN's own primitives recovered, COMAN's upstream meshes, bad
input, and the self-collision pairs.

The bounds are the numbers measured when the tests were written (stated per test), with a small
margin; coverage is judged on 20000 surface samples drawn with seed 1, never on the fitted points.
"""
from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from conftest import REFERENCE_COMAN, REPO

from toolbox.errors import ModelFileError, ToolboxError, UnknownNameError
from toolbox.model import spheres as S

PROJECT_COMAN = REPO / "robots" / "coman" / "coman.urdf"


def _load(path):
    import yourdfpy

    return yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                              load_collision_meshes=False)


@cache
def _project():
    return _load(PROJECT_COMAN)


@cache
def _upstream():
    return _load(REFERENCE_COMAN)


def _fit(which: str, link: str, n: int, use: str = "collision", refine: bool = True):
    """A fit of the project's ("project") or the upstream ("upstream") COMAN URDF, computed once."""
    return _fit_once(which, link, n, use, refine)


@cache
def _fit_once(which, link, n, use, refine):
    urdf = _project() if which == "project" else _upstream()
    return tuple(S.fit_link_spheres(urdf, link, n, use, refine=refine))


@cache
def _dense(link: str, use: str = "collision"):
    import trimesh

    points, _ = trimesh.sample.sample_surface(S.link_mesh(_upstream(), link, use), 20000, seed=1)
    return points


@pytest.fixture
def upstream():
    if not REFERENCE_COMAN.is_file():
        pytest.skip(f"COMAN's upstream description not found at {REFERENCE_COMAN.parent}")
    return _upstream()


def _volume(spheres) -> float:
    return float(sum(4.0 / 3.0 * np.pi * r ** 3 for _, r in spheres))


# --------------------------------------------------------------------------- fit_spheres, coverage


def test_coverage_of_hand_made_points():
    spheres = [(np.zeros(3), 1.0), (np.array([3.0, 0.0, 0.0]), 0.5)]
    pts = np.array([[0, 0, 0.5], [0, 0, 1 + 1e-10], [0, 0, 2.0], [3.0, 0.0, 0.4], [3.0, 0.0, 0.8]])
    c = S.coverage(pts, spheres)
    assert c["fraction"] == pytest.approx(3 / 5)
    assert c["max_gap_m"] == pytest.approx(1.0)  # (0, 0, 2) is 1 m outside the unit sphere
    assert c["sphere_volume_m3"] == pytest.approx(4 / 3 * np.pi * (1 + 0.125))
    assert S.coverage(pts[:2], spheres)["max_gap_m"] == 0.0
    assert S.coverage(pts, [])["max_gap_m"] == np.inf


def test_box_corners_one_sphere_is_the_circumsphere():
    """The smallest ball of a box's corners is its circumsphere: the fit finds it to 1e-9 m."""
    corners = np.array([[x, y, z] for x in (-0.1, 0.1) for y in (-0.05, 0.05) for z in (0.0, 0.04)])
    [(centre, radius)] = S.fit_spheres(corners, 1)
    assert np.allclose(centre, [0, 0, 0.02], atol=1e-9)
    assert radius == pytest.approx(np.sqrt(0.1 ** 2 + 0.05 ** 2 + 0.02 ** 2), abs=1e-9)


def test_fit_is_deterministic(upstream):
    mesh = S.link_mesh(upstream, "RLowLeg")
    a = S.fit_spheres(mesh.vertices, 3, faces=mesh.faces)
    b = S.fit_spheres(mesh.vertices.copy(), 3, faces=mesh.faces.copy())
    assert len(a) == len(b) == 3
    for (ca, ra), (cb, rb) in zip(a, b):
        assert np.array_equal(ca, cb) and ra == rb  # bit-identical
    assert [(c.tobytes(), r) for c, r in a] == [(c.tobytes(), r) for c, r in _fit("upstream", "RLowLeg", 3)]


def test_denser_resampling_is_covered(upstream):
    """Measured on COMAN's RLowLeg collision mesh (521 vertices), 3 spheres, 20000 samples:
    fitted by triangles every sample is inside (fraction 1.0, gap 0: each subdivided triangle lies
    in one sphere); fitted to the vertices alone 78.7 % are inside and the farthest is 17.9 mm out
    (faces between vertices of different spheres bulge out)."""
    mesh = S.link_mesh(upstream, "RLowLeg")
    dense = _dense("RLowLeg")
    tri = S.coverage(dense, _fit("upstream", "RLowLeg", 3))
    assert tri["fraction"] == 1.0 and tri["max_gap_m"] == 0.0
    verts = S.coverage(dense, S.fit_spheres(mesh.vertices, 3))
    assert S.coverage(mesh.vertices, S.fit_spheres(mesh.vertices, 3))["fraction"] == 1.0
    assert 0.77 <= verts["fraction"] < 1.0
    assert verts["max_gap_m"] <= 0.019


@pytest.mark.parametrize("link, n, measured", [("RLowLeg", 3, 0.817), ("RThighUpLeg", 3, 0.646)])
def test_refined_fit_has_less_volume_than_plain_kmeans(upstream, link, n, measured):
    """The refined fit (smallest balls, re-assignment, two seedings) against plain k-means
    (centroid, radius to the farthest vertex), both covering every sample. Volume ratio measured
    on COMAN's collision meshes: RLowLeg 0.817, RThighUpLeg 0.646."""
    dense = _dense(link)
    refined, plain = _fit("upstream", link, n), _fit("upstream", link, n, refine=False)
    assert S.coverage(dense, plain)["fraction"] == 1.0
    assert S.coverage(dense, refined)["fraction"] == 1.0
    assert _volume(refined) / _volume(plain) <= measured + 0.02


def test_bad_fit_input():
    with pytest.raises(ToolboxError, match=r"\(N, 3\)"):
        S.fit_spheres(np.zeros((4, 2)), 1)
    with pytest.raises(ToolboxError, match="n_spheres"):
        S.fit_spheres(np.zeros((4, 3)), 0)
    with pytest.raises(ToolboxError, match="faces"):
        S.fit_spheres(np.eye(3), 1, faces=[[0, 1, 5]])
    assert len(S.fit_spheres(np.ones((5, 3)), 3)) == 1  # one distinct point: one sphere of radius 0


# --------------------------------------------------------------------------- COMAN's primitives


def _primitives(link: str):
    """(kind, 4x4 origin, radius or box size) of the project URDF's collision primitives."""
    out = []
    for link_ in _project().robot.links:
        if link_.name != link:
            continue
        for c in link_.collisions:
            T = np.eye(4) if c.origin is None else np.asarray(c.origin, float)
            g = c.geometry
            out.append(("sphere", T, float(g.sphere.radius)) if g.sphere is not None
                       else ("box", T, np.asarray(g.box.size, float)))
    return out


def _inside(points, prim) -> np.ndarray:
    kind, T, a = prim
    local = (points - T[:3, 3]) @ T[:3, :3]
    if kind == "sphere":
        return np.linalg.norm(local, axis=1) < a - 1e-12
    return np.all(np.abs(local) < a / 2 - 1e-12, axis=1)


def _union_surface(prims, n: int = 20000, seed: int = 1) -> np.ndarray:
    """Samples of the primitives' exact surfaces (analytic spheres, boxes) that no other primitive
    holds: the surface of their union."""
    import trimesh

    rng = np.random.default_rng(seed)
    parts = []
    for i, (kind, T, a) in enumerate(prims):
        if kind == "sphere":
            d = rng.normal(size=(n, 3))
            p = T[:3, 3] + a * d / np.linalg.norm(d, axis=1)[:, None]
        else:
            p, _ = trimesh.sample.sample_surface(trimesh.creation.box(extents=a, transform=T), n,
                                                 seed=seed + i)
        keep = np.ones(len(p), bool)
        for j, other in enumerate(prims):
            if j != i:
                keep &= ~_inside(p, other)
        parts.append(p[keep])
    return np.vstack(parts)


@pytest.mark.parametrize("link, n, min_fraction, max_gap, volume_factor", [
    ("RThighLowLeg", 2, 1.0, 0.0, (0.999, 1.005)),
    ("Waist", 2, 1.0, 0.0, (0.999, 1.005)),
    ("RLowLeg", 3, 1.0, 0.0, (1.0, 1.75)),
    ("DWYTorso", 5, 0.999, 1e-4, (1.0, 1.65)),
    ("RFoot", 1, 1.0, 0.0, (7.66, 7.68)),
    ("RFoot", 2, 1.0, 0.0, (4.14, 4.17)),
    ("RSoftHand", 1, 1.0, 0.0, (4.13, 4.15)),
])
def test_fit_of_coman_primitives(link, n, min_fraction, max_gap, volume_factor):
    """A link's sphere/box primitives (project URDF) made into meshes and fitted with n spheres;
    judged on 20000 samples per primitive of the EXACT union surface, and on the fitted volume
    over the primitives' summed volume. Measured: RThighLowLeg (2 spheres) and Waist (2) give the
    primitives back (fraction 1.0, volume 1.000); RLowLeg (3 overlapping spheres) 1.0, 1.683 (a
    local optimum: the fit's spheres are 51/45/53 mm against 45/40/40 mm); DWYTorso (5) 0.99974,
    largest gap 0.043 mm (the icosphere is inscribed in the true sphere), 1.633 with one BLAS thread
    (the climb command's and, since 2026-12-24, the pytest plugin's; 1.536 with two: the fit's local
    optimum depends on the rounding); the sole box
    0.20 x 0.10 x 0.04 m with 1 sphere 7.672 and 2 spheres 4.155, the palm box 4.138: the
    circumspheres, the best spheres can do for flat boxes."""
    prims = _primitives(link)
    assert len(prims) >= 1
    spheres = _fit("project", link, n)
    assert len(spheres) == n
    c = S.coverage(_union_surface(prims), spheres)
    assert c["fraction"] >= min_fraction
    assert c["max_gap_m"] <= max_gap
    own = sum(4 / 3 * np.pi * a ** 3 if kind == "sphere" else float(np.prod(a)) for kind, _, a in prims)
    lo, hi = volume_factor
    assert lo <= c["sphere_volume_m3"] / own <= hi


# --------------------------------------------------------------------------- COMAN's upstream meshes


@pytest.mark.parametrize("link, use, n, max_ratio", [
    ("RLowLeg", "collision", 3, 2.20),
    ("RLowLeg", "visual", 4, 3.05),
    ("RThighUpLeg", "collision", 3, 2.62),
])
def test_fit_of_upstream_leg_meshes(upstream, link, use, n, max_ratio):
    """COMAN's upstream STL meshes (read from ../shared/reference/coman, with the URDF's origin and
    0.03937 scale), n spheres, 20000 samples: every sample covered; summed sphere volume over the
    mesh's convex hull measured 2.137 (RLowLeg simple, 3), 2.952 (RLowLeg full, 2128 vertices, 4),
    2.546 (RThighUpLeg simple, 3)."""
    dense = _dense(link, use)
    spheres = _fit("upstream", link, n, use)
    assert 1 <= len(spheres) <= n
    c = S.coverage(dense, spheres)
    assert c["fraction"] == 1.0 and c["max_gap_m"] == 0.0
    assert 1.0 < c["volume_ratio"] <= max_ratio
    # in the link frame, where the mesh is once its origin and scale are applied (the shin from
    # z = 0.042 down to -0.221 m): every centre inside the mesh's bounding box
    lo, hi = S.link_mesh(upstream, link, use).bounds
    assert all(np.all(lo <= cc) and np.all(cc <= hi) for cc, _ in spheres)


# --------------------------------------------------------------------------- URDF input


def _write_urdf(tmp_path, body: str):
    path = tmp_path / "tiny.urdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="tiny">\n{body}\n</robot>\n')
    return _load(path)


TINY = """
  <link name="base"/>
  <link name="torso">
    <collision><origin xyz="0 0 -0.5"/>
      <geometry><mesh filename="meshes/cube.stl" scale="0.1 0.2 0.3"/></geometry></collision>
    <visual><geometry><cylinder radius="0.05" length="0.4"/></geometry></visual>
  </link>
  <link name="arm">
    <collision><geometry><mesh filename="meshes/missing.stl"/></geometry></collision>
  </link>
  <joint name="weld" type="fixed"><parent link="base"/><child link="torso"/></joint>
  <joint name="shoulder" type="revolute"><parent link="torso"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
"""


def test_link_geometry_in_link_frame(tmp_path):
    import trimesh

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box(extents=[1.0, 1.0, 1.0]).export(str(tmp_path / "meshes" / "cube.stl"))
    urdf = _write_urdf(tmp_path, TINY)
    mesh = S.link_mesh(urdf, "torso")
    assert np.allclose(mesh.bounds, [[-0.05, -0.1, -0.65], [0.05, 0.1, -0.35]])
    [(centre, radius)] = S.fit_link_spheres(urdf, "torso", 1)
    assert np.allclose(centre, [0, 0, -0.5], atol=1e-9)
    assert radius == pytest.approx(np.sqrt(0.05 ** 2 + 0.1 ** 2 + 0.15 ** 2), abs=1e-9)
    cyl = S.fit_link_spheres(urdf, "torso", 2, use="visual")
    assert len(cyl) == 2 and all(r < 0.12 for _, r in cyl)
    assert S.coverage(S.link_mesh(urdf, "torso", "visual").vertices, cyl)["fraction"] == 1.0
    assert S.fit_link_spheres(urdf, "base", 3) == []


def test_unknown_link_names_the_link(tmp_path):
    urdf = _write_urdf(tmp_path, TINY)
    with pytest.raises(UnknownNameError, match="'tors'.*torso") as err:
        S.fit_link_spheres(urdf, "tors", 2)
    assert err.value.name == "tors" and "arm" in str(err.value)
    with pytest.raises(ToolboxError, match="use"):
        S.fit_link_spheres(urdf, "torso", 2, use="inertial")


def test_missing_mesh_names_file_and_link(tmp_path):
    urdf = _write_urdf(tmp_path, TINY)
    with pytest.raises(ModelFileError, match="missing.stl") as err:
        S.fit_link_spheres(urdf, "arm", 2)
    assert "'arm'" in str(err.value)


def test_adjacent_links(tmp_path):
    urdf = _write_urdf(tmp_path, TINY)
    assert S.adjacent_links(urdf) == {frozenset(p) for p in [("base", "torso"), ("torso", "arm"),
                                                            ("base", "arm")]}


# --------------------------------------------------------------------------- self-collision pairs


def test_self_collision_pairs_hand_made():
    """A chain A-B-C down the z-axis, a far link D, a link E that overlaps C at home (not joined to
    it) and a link F without spheres."""
    r = 0.05
    home = {"A": [[0, 0, 0]], "B": [[0, 0, -0.1]], "C": [[0, 0, -0.2]], "D": [[1.0, 0, 0]],
            "E": [[0.095, 0, -0.2]]}
    spheres = {k: [(np.zeros(3), r)] for k in home}
    spheres["F"] = []
    adjacent = {frozenset(("A", "B")), frozenset(("B", "C"))}
    pairs = S.self_collision_pairs(spheres, adjacent, home)
    assert pairs == [("A", "C"), ("A", "D"), ("A", "E"), ("B", "D"), ("B", "E"), ("C", "D"),
                     ("D", "E")]
    # B-E are 0.138 - 0.1 = 0.038 m apart at home: dropped once the margin is larger
    wide = S.self_collision_pairs(spheres, adjacent, home, min_gap_m=0.05)
    assert ("B", "E") not in wide and ("A", "C") in wide
    with pytest.raises(ToolboxError, match="'C'.*1 centres"):
        S.self_collision_pairs(spheres, adjacent, {**home, "C": [[0, 0, 0], [0, 0, 1]]})
    with pytest.raises(UnknownNameError, match="'E'"):
        S.self_collision_pairs(spheres, adjacent, {k: v for k, v in home.items() if k != "E"})
