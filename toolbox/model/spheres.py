"""Collision spheres fitted to a link's mesh, the coverage they achieve, and the self-collision
pairs worth checking (robot onboarding: a URDF with mesh geometry to the planner's spheres).

The planner's collision model holds spheres and boxes only (``toolbox.kinematics.collision``); a
robot whose URDF has mesh geometry gets a few spheres per link from :func:`fit_link_spheres`.
Pure numpy / scipy / trimesh: no CasADi, no Pinocchio, no PyBullet (a caller computes the forward
kinematics :func:`self_collision_pairs` needs). Lengths in [m], volumes in [m^3].
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from pathlib import Path

import numpy as np

from toolbox.errors import ModelFileError, ToolboxError, UnknownNameError

__all__ = [
    "Sphere",
    "adjacent_links",
    "coverage",
    "coverage_table",
    "fit_link_spheres",
    "fit_spheres",
    "format_coverage_table",
    "spheres_file",
    "unmodelled_links",
    "link_mesh",
    "self_collision_pairs",
]

Sphere = tuple[np.ndarray, float]  # (centre (3,) [m], radius [m])

_COVER_TOL = 1e-9  # [m] a point this close outside a sphere counts as inside it


# --------------------------------------------------------------------------- the fit


def _as_points(vertices, what: str = "vertices") -> np.ndarray:
    pts = np.asarray(vertices, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0:
        raise ToolboxError(f"{what}: expected an (N, 3) array of points [m] with N >= 1, "
                           f"got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ToolboxError(f"{what}: expected finite coordinates, got NaN or inf")
    return pts


def _min_ball(points: np.ndarray) -> Sphere:
    """The smallest ball holding ``points`` (M, 3): its centre by SLSQP (min t s.t. |p - c|^2 <= t)
    on a working set of the points farthest from the current centre, grown by the farthest
    outsiders until the ball holds them all; its radius the largest distance from that centre (so
    it holds every point whatever the solver's accuracy)."""
    from scipy.optimize import minimize

    pts = points
    c0 = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    dist = np.linalg.norm(pts - c0, axis=1)
    r0 = float(dist.max())
    if len(pts) < 2 or r0 == 0.0:
        return c0, r0
    best = (c0, r0)
    scale = r0  # work in units of r0 so that SLSQP's tolerances are relative
    q_all = (pts - c0) / scale
    active = np.argsort(-dist, kind="stable")[:16]
    x = np.array([0.0, 0.0, 0.0, 1.0])
    for _ in range(40):
        q = q_all[active]

        def g(x, q=q):
            return x[3] - np.sum((q - x[:3]) ** 2, axis=1)

        def dg(x, q=q):
            return np.hstack([2.0 * (q - x[:3]), np.ones((len(q), 1))])

        res = minimize(lambda x: x[3], x, jac=lambda x: np.array([0.0, 0.0, 0.0, 1.0]),
                       method="SLSQP", constraints=[{"type": "ineq", "fun": g, "jac": dg}],
                       options={"maxiter": 100, "ftol": 1e-12})
        if not np.all(np.isfinite(res.x)):
            break
        x = res.x
        c = c0 + scale * x[:3]
        dist = np.linalg.norm(pts - c, axis=1)
        r = float(dist.max())
        if r < best[1]:
            best = (c, r)
        outside = np.flatnonzero(dist > float(dist[active].max()) + 1e-12 * scale)
        outside = np.setdiff1d(outside, active)
        if len(outside) == 0:
            break
        active = np.concatenate([active, outside[np.argsort(-dist[outside], kind="stable")[:16]]])
    return best


def _farthest_point_init(x: np.ndarray, k: int) -> np.ndarray:
    """Indices of k seeds: the point farthest from the centroid, then each next the point farthest
    from the seeds so far (ties: the lowest index)."""
    seeds = [int(np.argmax(np.linalg.norm(x - x.mean(axis=0), axis=1)))]
    d = np.linalg.norm(x - x[seeds[0]], axis=1)
    for _ in range(1, k):
        seeds.append(int(np.argmax(d)))
        d = np.minimum(d, np.linalg.norm(x - x[seeds[-1]], axis=1))
    return np.array(seeds)


def _axis_seeds(x: np.ndarray, w: np.ndarray, k: int) -> np.ndarray:
    """k seed centres along the principal axis of x: the weighted means of k slices of equal weight
    in the order of the projections on that axis (a limb's natural split)."""
    mean = (w[:, None] * x).sum(axis=0) / w.sum()
    _, _, vt = np.linalg.svd((x - mean) * np.sqrt(w)[:, None], full_matrices=False)
    order = np.argsort((x - mean) @ vt[0], kind="stable")
    cum = np.cumsum(w[order]) / w.sum()
    part = np.minimum((cum * k).astype(int), k - 1)  # slice of each unit, in axis order
    centres = np.empty((k, 3))
    for j in range(k):
        m = order[part == j] if np.any(part == j) else order[[min(j * len(order) // k, len(order) - 1)]]
        centres[j] = (w[m, None] * x[m]).sum(axis=0) / w[m].sum()
    return centres


def _kmeans(x: np.ndarray, w: np.ndarray, centres: np.ndarray, max_iter: int) -> np.ndarray:
    """Weighted Lloyd k-means from the seed ``centres`` (k, 3); the label of each row of x."""
    centres = np.array(centres, dtype=float)
    labels = None
    for _ in range(max_iter):
        d2 = ((x[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2)
        new = np.argmin(d2, axis=1)
        if labels is not None and np.array_equal(new, labels):
            break
        labels = new
        for j in range(len(centres)):
            m = labels == j
            if np.any(m):  # an empty cluster keeps its centre
                centres[j] = (w[m, None] * x[m]).sum(axis=0) / w[m].sum()
    return labels


def _ball_of(vertices: np.ndarray, centre: np.ndarray) -> Sphere:
    return centre, float(np.max(np.linalg.norm(vertices - centre, axis=1)))


def _volume(spheres: Sequence[Sphere]) -> float:
    return float(sum(4.0 / 3.0 * np.pi * r ** 3 for _, r in spheres))


class _Units:
    """What the fit clusters: unit positions (N, 3), weights (N,), and each unit's vertex indices
    into ``pts`` (N, 1 or 3)."""

    def __init__(self, pts, pos, weight, verts):
        self.pts, self.pos, self.weight, self.verts = pts, pos, weight, verts

    def vertices(self, mask) -> np.ndarray:
        return self.pts[np.unique(self.verts[mask])]

    def balls(self, labels, tight: bool) -> tuple[np.ndarray, list[Sphere]]:
        """One sphere per non-empty cluster (labels renumbered 0..S-1): centred at the cluster's
        weighted mean, or (tight) the smaller of that and the smallest ball of its vertices."""
        used = np.unique(labels)
        spheres = []
        for j in used:
            m = labels == j
            v = self.vertices(m)
            mean = (self.weight[m, None] * self.pos[m]).sum(axis=0) / self.weight[m].sum()
            ball = _ball_of(v, mean)
            if tight:
                small = _min_ball(v)
                ball = small if small[1] <= ball[1] else ball
            spheres.append(ball)
        return np.searchsorted(used, labels), spheres

    def refine(self, labels, spheres: list[Sphere], max_iter: int) -> list[Sphere]:
        """Move each unit to the sphere it lies deepest in, shrink each sphere to its units; repeat
        until no unit moves. No radius grows (a sphere's new units are ones it already held)."""
        rows = np.arange(len(labels))
        for _ in range(max_iter):
            centres = np.array([c for c, _ in spheres])
            radii = np.array([r for _, r in spheres])
            slack = np.linalg.norm(self.pts[:, None, :] - centres[None], axis=2) - radii  # (V, S)
            depth = slack[self.verts].max(axis=1)  # (units, S): <= 0 where the sphere holds the unit
            best = np.argmin(depth, axis=1)
            new = np.where(depth[rows, best] < depth[rows, labels], best, labels)
            if np.array_equal(new, labels):
                break
            kept: list[Sphere] = []
            for j, (c_old, _) in enumerate(spheres):
                m = new == j
                if not np.any(m):
                    continue  # the others hold all its units: dropped
                if np.array_equal(m, labels == j):  # the same units: the same sphere
                    kept.append(spheres[j])
                    continue
                v = self.vertices(m)
                old = _ball_of(v, c_old)  # the old centre holds the subset within the old radius
                small = _min_ball(v)
                kept.append(small if small[1] < old[1] else old)
            labels = np.searchsorted(np.unique(new), new)
            spheres = kept
        return spheres


def fit_spheres(vertices, n_spheres: int, faces=None, *, max_edge: float | None = None,
                refine: bool = True, max_iter: int = 100) -> list[Sphere]:
    """At most ``n_spheres`` spheres [(centre (3,) [m], radius [m])] covering ``vertices`` (N, 3) [m].

    Deterministic: no randomness at all; the same input gives bit-identical output.

    Units of the fit: each vertex, or, with ``faces`` (F, 3) vertex indices, each triangle. With
    faces the mesh is first subdivided until no edge is longer than ``max_edge`` [m] (default: 1/40
    of the bounding box's diagonal), and every triangle is covered by ONE sphere (all three of its
    vertices inside it); a ball is convex, so the spheres then cover the whole surface, every point
    of every triangle, not just sampled points.

    1. k-means: seeds by farthest point (the unit farthest from the centroid, then each next the
       unit farthest from the seeds so far); Lloyd iterations on the units' positions (triangle
       centroids weighted by area, or the vertices) until the labels stop changing.
    2. ``refine=False`` (the plain scheme): each cluster's sphere centred at its mean, the radius
       the largest distance to a vertex of the cluster.
    3. ``refine=True`` (the default): each cluster's sphere is the smaller of that and the smallest
       ball of its vertices (centre by SLSQP, min t s.t. |v - c|^2 <= t, on a working set of the
       farthest vertices); then re-assignment until no unit moves: each unit moves to the sphere
       it lies deepest in (smallest max over its vertices of |v - c| - r; it lies in its own, so it
       only moves to a sphere that already holds it) and each sphere shrinks to the smallest ball
       of its units. A sphere's new units are ones it already held, so no radius grows and every
       unit stays covered; a sphere left with no unit is dropped (the others hold everything).
       Steps 1 and 3 run twice, from the farthest-point seeds and from k slices of equal area
       along the principal axis (a limb's natural split); the smaller total volume is kept. The
       total volume is never more than the plain scheme's.

    Fewer spheres than asked come back when there are fewer distinct units than ``n_spheres``.
    """
    pts = _as_points(vertices)
    if isinstance(n_spheres, bool) or not isinstance(n_spheres, (int, np.integer)) or n_spheres < 1:
        raise ToolboxError(f"n_spheres: expected an integer >= 1, got {n_spheres!r}")
    if faces is not None:
        tri = np.asarray(faces)
        if tri.ndim != 2 or tri.shape[1] != 3 or len(tri) == 0 or not np.issubdtype(tri.dtype, np.integer):
            raise ToolboxError(f"faces: expected an (F, 3) integer array of vertex indices, got "
                               f"shape {tri.shape} dtype {tri.dtype}")
        if tri.min() < 0 or tri.max() >= len(pts):
            raise ToolboxError(f"faces: vertex indices must lie in [0, {len(pts) - 1}], got "
                               f"[{tri.min()}, {tri.max()}]")
        if max_edge is None:
            max_edge = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))) / 40.0
        if not max_edge > 0:
            raise ToolboxError(f"max_edge: expected a length > 0 [m], got {max_edge!r}")
        from trimesh.remesh import subdivide_to_size

        pts, tri = subdivide_to_size(pts, tri, max_edge=max_edge, max_iter=30)
        corners = pts[tri]  # (F, 3 vertices, 3)
        unit_pos = corners.mean(axis=1)
        weight = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                               corners[:, 2] - corners[:, 0]), axis=1)
        weight = weight + 1e-12 * max(float(weight.max()), 1e-300)  # a zero-area triangle still counts
        unit_verts = tri
    else:
        pts = np.unique(pts, axis=0)
        unit_pos = pts
        weight = np.ones(len(pts))
        unit_verts = np.arange(len(pts))[:, None]
    units = _Units(pts, unit_pos, weight, unit_verts)
    k = min(int(n_spheres), len(np.unique(unit_pos, axis=0)))
    seeds = [unit_pos[_farthest_point_init(unit_pos, k)]]
    if not refine:
        _, spheres = units.balls(_kmeans(unit_pos, weight, seeds[0], max_iter), tight=False)
        return [(np.asarray(c, float), float(r)) for c, r in spheres]
    if k > 1:
        seeds.append(_axis_seeds(unit_pos, weight, k))
    best: list[Sphere] | None = None
    for centres in seeds:
        labels, spheres = units.balls(_kmeans(unit_pos, weight, centres, max_iter), tight=True)
        spheres = units.refine(labels, spheres, max_iter)
        if best is None or _volume(spheres) < _volume(best):
            best = spheres
    return [(np.asarray(c, float), float(r)) for c, r in best]


# --------------------------------------------------------------------------- coverage


def _sphere_arrays(spheres: Sequence[Sphere], what: str = "spheres") -> tuple[np.ndarray, np.ndarray]:
    centres = np.array([np.asarray(c, float).reshape(3) for c, _ in spheres]).reshape(-1, 3)
    radii = np.array([float(r) for _, r in spheres])
    if np.any(radii < 0) or not np.all(np.isfinite(radii)) or not np.all(np.isfinite(centres)):
        raise ToolboxError(f"{what}: expected finite centres [m] and radii >= 0 [m]")
    return centres, radii


def coverage(vertices, spheres: Sequence[Sphere]) -> dict:
    """How well ``spheres`` cover the points ``vertices`` (N, 3) [m].

    Returns ``fraction`` (of the points inside at least one sphere, within 1e-9 m),
    ``max_gap_m`` (the largest distance from an uncovered point to the nearest sphere surface
    [m], 0 when all are covered, inf with no sphere), ``n_points``, ``sphere_volume_m3`` (the
    spheres' summed volume, overlaps counted twice), ``hull_volume_m3`` (the points' convex hull)
    and ``volume_ratio`` (sphere / hull volume).
    """
    from scipy.spatial import ConvexHull, QhullError

    pts = _as_points(vertices)
    centres, radii = _sphere_arrays(spheres)
    if len(radii):
        gap = (np.linalg.norm(pts[:, None, :] - centres[None], axis=2) - radii).min(axis=1)
    else:
        gap = np.full(len(pts), np.inf)
    covered = gap <= _COVER_TOL
    try:
        hull = float(ConvexHull(pts).volume)
    except (QhullError, ValueError):  # flat or fewer than 4 points
        hull = 0.0
    vol = float(np.sum(4.0 / 3.0 * np.pi * radii ** 3))
    return {
        "fraction": float(np.mean(covered)),
        "max_gap_m": 0.0 if np.all(covered) else float(gap[~covered].max()),
        "n_points": len(pts),
        "sphere_volume_m3": vol,
        "hull_volume_m3": hull,
        "volume_ratio": vol / hull if hull > 0 else float("inf"),
    }


# --------------------------------------------------------------------------- URDF links


def _link(urdf, link_name: str):
    robot = urdf.robot
    for link in robot.links:
        if link.name == link_name:
            return link
    raise UnknownNameError(link_name, [lk.name for lk in robot.links],
                           where=f"the links of robot '{robot.name}'")


def _mesh_path(urdf, filename: str) -> str:
    handler = getattr(urdf, "_filename_handler", None)  # yourdfpy's own resolution of mesh names
    return handler(fname=filename) if handler is not None else filename


def _geometry_mesh(urdf, link_name: str, geometry):
    """One URDF <geometry> as a trimesh.Trimesh in its element's frame (origin not applied)."""
    import trimesh
    import trimesh.creation

    if geometry.box is not None:
        return trimesh.creation.box(extents=np.asarray(geometry.box.size, float))
    if geometry.cylinder is not None:
        return trimesh.creation.cylinder(radius=float(geometry.cylinder.radius),
                                         height=float(geometry.cylinder.length), sections=48)
    if geometry.sphere is not None:
        return trimesh.creation.icosphere(subdivisions=3, radius=float(geometry.sphere.radius))
    if geometry.mesh is not None:
        from pathlib import Path

        path = Path(_mesh_path(urdf, geometry.mesh.filename))
        if not path.is_file():
            raise ModelFileError(path, f"mesh file of link '{link_name}' not found (the URDF names "
                                       f"'{geometry.mesh.filename}')")
        try:
            mesh = trimesh.load(str(path), force="mesh")
        except Exception as exc:  # noqa: BLE001 (trimesh raises many types on unreadable files)
            raise ModelFileError(path, f"mesh file of link '{link_name}' does not load: {exc}") from None
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            raise ModelFileError(path, f"mesh file of link '{link_name}' holds no triangles")
        scale = geometry.mesh.scale
        if scale is not None:
            s = np.broadcast_to(np.asarray(scale, float).ravel(), (3,)) if np.size(scale) in (1, 3) else None
            if s is None:
                raise ModelFileError(path, f"link '{link_name}': mesh scale must be 1 or 3 numbers, "
                                           f"got {scale!r}")
            mesh.apply_transform(np.diag([*s, 1.0]))
        return mesh
    return None


def link_mesh(urdf, link_name: str, use: str = "collision"):
    """The link's ``use`` ("collision" or "visual") geometry as one trimesh.Trimesh in the LINK
    frame [m]: meshes with their origin and scale, boxes, cylinders and spheres made into meshes
    (trimesh.creation); None if the link has none. ``urdf`` is a yourdfpy.URDF; mesh file names
    resolve as yourdfpy resolves them (relative to the URDF file, ``package://`` stripped)."""
    import trimesh

    if use not in ("collision", "visual"):
        raise ToolboxError(f"use: expected 'collision' or 'visual', got {use!r}")
    link = _link(urdf, link_name)
    elements = link.collisions if use == "collision" else link.visuals
    parts = []
    for element in elements or ():
        mesh = _geometry_mesh(urdf, link_name, element.geometry)
        if mesh is None:
            continue
        if element.origin is not None:
            mesh.apply_transform(np.asarray(element.origin, float))
        parts.append(mesh)
    if not parts:
        return None
    return parts[0] if len(parts) == 1 else trimesh.util.concatenate(parts)


def fit_link_spheres(urdf, link_name: str, n_spheres: int, use: str = "collision",
                     **options) -> list[Sphere]:
    """At most ``n_spheres`` spheres [(centre (3,) in the LINK frame [m], radius [m])] covering
    the whole surface of the link's ``use`` geometry (:func:`link_mesh`, fitted by triangles with
    :func:`fit_spheres`; ``options`` go to it); [] for a link without geometry.

    Raises UnknownNameError for a link the URDF lacks (listing its links) and ModelFileError for a
    mesh file that is missing or unreadable (naming the file and the link)."""
    mesh = link_mesh(urdf, link_name, use)
    if mesh is None:
        return []
    return fit_spheres(mesh.vertices, n_spheres, faces=mesh.faces, **options)


def adjacent_links(urdf) -> set[frozenset]:
    """Pairs of links that need no collision check for being joined: the two links of every joint,
    and links welded together by a run of fixed joints (they never move relative to each other),
    with the links of the joints next to that run."""
    robot = urdf.robot
    body = {lk.name: lk.name for lk in robot.links}  # union-find over fixed joints

    def root(n):
        while body[n] != n:
            body[n] = body[body[n]]
            n = body[n]
        return n

    for j in robot.joints:
        if j.type == "fixed":
            body[root(j.child)] = root(j.parent)
    members: dict[str, list[str]] = {}
    for name in body:
        members.setdefault(root(name), []).append(name)
    pairs: set[frozenset] = set()
    for group in members.values():
        pairs.update(frozenset((a, b)) for i, a in enumerate(group) for b in group[i + 1:])
    for j in robot.joints:
        for a in members[root(j.parent)]:
            for b in members[root(j.child)]:
                if a != b:
                    pairs.add(frozenset((a, b)))
    return pairs


# --------------------------------------------------------------------------- self-collision pairs


def self_collision_pairs(spheres_by_link: Mapping[str, Sequence[Sphere]],
                         adjacent: Iterable[frozenset],
                         world_spheres_at_home: Mapping[str, np.ndarray],
                         min_gap_m: float = 0.01) -> list[tuple[str, str]]:
    """The pairs of links whose spheres a self-collision check should keep apart, in the order of
    ``spheres_by_link`` (link -> [(centre in the link frame, radius)], the radii used here).

    A pair is dropped when it is one link, when the links are ``adjacent`` (frozensets of two link
    names, e.g. :func:`adjacent_links`), when a link has no sphere, or when at the home posture the
    two links' spheres overlap or come closer than ``min_gap_m`` [m] (such a pair is permanently
    touching, or checking it would make the home posture infeasible). ``world_spheres_at_home``:
    link -> (M, 3) world-frame sphere centres [m] at home, in the order of that link's spheres (a
    caller computes them with forward kinematics). The gap of two links is the smallest
    |c_a - c_b| - r_a - r_b over their sphere pairs.
    """
    if not np.isfinite(min_gap_m):
        raise ToolboxError(f"min_gap_m: expected a finite length [m], got {min_gap_m!r}")
    adjacent = {frozenset(p) for p in adjacent}
    world: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for link, spheres in spheres_by_link.items():
        if not spheres:
            continue
        if link not in world_spheres_at_home:
            raise UnknownNameError(link, list(world_spheres_at_home), where="world_spheres_at_home")
        _, radii = _sphere_arrays(spheres, what=f"spheres of link '{link}'")
        centres = np.asarray(world_spheres_at_home[link], float).reshape(-1, 3) \
            if np.size(world_spheres_at_home[link]) % 3 == 0 else None
        if centres is None or len(centres) != len(radii):
            raise ToolboxError(f"world_spheres_at_home['{link}']: expected {len(radii)} centres "
                               f"(M, 3) [m], one per sphere of the link, got shape "
                               f"{np.shape(world_spheres_at_home[link])}")
        world[link] = centres, radii
    links = list(world)
    pairs = []
    for i, a in enumerate(links):
        ca, ra = world[a]
        for b in links[i + 1:]:
            if frozenset((a, b)) in adjacent:
                continue
            cb, rb = world[b]
            gap = np.linalg.norm(ca[:, None, :] - cb[None], axis=2) - ra[:, None] - rb[None, :]
            if float(gap.min()) > min_gap_m:
                pairs.append((a, b))
    return pairs


def coverage_table(urdf_path, counts: Sequence[int], links: Sequence[str] | None = None, use: str = "collision",
                   samples: int = 20000, seed: int = 1) -> list[dict]:
    """Per link with ``use`` mesh geometry (or the ``links`` named) and per sphere count in
    ``counts``: the fit (:func:`fit_link_spheres`) and its :func:`coverage` on ``samples`` surface
    points drawn with ``seed`` (fresh points, not the fitted ones), and the plain k-means fit's
    volume ratio for comparison; rows {link, mesh, spheres, fraction, max_gap_m, volume_ratio,
    plain_volume_ratio}. ``urdf_path``: a URDF file (its meshes resolved as yourdfpy does)."""
    import yourdfpy

    from toolbox.model.urdf import read_urdf

    read_urdf(urdf_path)
    urdf = yourdfpy.URDF.load(str(urdf_path), load_meshes=False, build_scene_graph=False)
    names = list(links) if links else unmodelled_links(urdf, use)
    rows = []
    for name in names:
        mesh = link_mesh(urdf, name, use)
        if mesh is None:
            continue
        elements = _link(urdf, name).collisions if use == "collision" else _link(urdf, name).visuals
        files = [Path(e.geometry.mesh.filename).name for e in elements if e.geometry.mesh is not None]
        pts = mesh.sample(samples, seed=seed) if hasattr(mesh, "sample") else mesh.vertices
        for n in counts:
            got = coverage(pts, fit_spheres(mesh.vertices, n, faces=mesh.faces))
            plain = coverage(pts, fit_spheres(mesh.vertices, n, faces=mesh.faces, refine=False))
            rows.append({"link": name, "mesh": ", ".join(files) or "primitives", "spheres": int(n),
                         "fraction": got["fraction"], "max_gap_m": got["max_gap_m"],
                         "volume_ratio": got["volume_ratio"], "plain_volume_ratio": plain["volume_ratio"]})
    return rows


def unmodelled_links(urdf, use: str = "collision") -> list[str]:
    """The links with ``use`` geometry the planner's collision model cannot take as it is (a mesh
    or a cylinder: :func:`toolbox.kinematics.collision.collision_model` reads spheres and boxes)."""
    return [lk.name for lk in urdf.robot.links
            if any(e.geometry.mesh is not None or e.geometry.cylinder is not None
                   for e in (lk.collisions if use == "collision" else lk.visuals) or ())]


def spheres_file(urdf_path, n_spheres: int, use: str = "collision", samples: int = 20000, seed: int = 1,
                 command: str = "", name: str | None = None) -> str:
    """The YAML text of a robot's ``collision_spheres`` file: ``n_spheres`` fitted to each of
    :func:`unmodelled_links` (centres in the link frame [m], radii [m]), each link's coverage on
    fresh samples in a comment, and the ``command`` that wrote it (``name``: the URDF's name in
    the header, default its file name)."""
    import yourdfpy

    urdf = yourdfpy.URDF.load(str(urdf_path), load_meshes=False, build_scene_graph=False)
    lines = [f"# Collision spheres fitted to {name or Path(urdf_path).name}'s {use} geometry (toolbox.model.spheres):",
             f"# generated by `{command}`; do not edit, regenerate." if command else "# generated; do not edit.",
             "# per link: covered share of 20000 fresh surface samples, largest gap, volume / convex hull",
             "links:"]
    for name in unmodelled_links(urdf, use):
        mesh = link_mesh(urdf, name, use)
        fit = fit_spheres(mesh.vertices, n_spheres, faces=mesh.faces)
        got = coverage(mesh.sample(samples, seed=seed), fit)
        lines.append(f"  {name}:  # covered {got['fraction']:.4f}, gap {1e3 * got['max_gap_m']:.1f} mm, "
                     f"volume / hull {got['volume_ratio']:.2f}")
        lines += [f"    - {{xyz: [{c[0]:.5f}, {c[1]:.5f}, {c[2]:.5f}], radius: {r:.5f}}}" for c, r in fit]
    return "\n".join(lines) + "\n"


def format_coverage_table(rows: list[dict]) -> str:
    """:func:`coverage_table`'s rows as a markdown table."""
    lines = ["| link (mesh) | spheres | covered | largest gap [mm] | volume / hull (plain k-means) |",
             "| --- | --- | --- | --- | --- |"]
    lines += [f"| {r['link']} ({r['mesh']}) | {r['spheres']} | {r['fraction']:.4f} | {1e3 * r['max_gap_m']:.1f} | "
              f"{r['volume_ratio']:.2f} ({r['plain_volume_ratio']:.2f}) |" for r in rows]
    return "\n".join(lines)
