"""The open hand's collision geometry in its tool frame: how far it reaches past the TCP.

Grasp candidates (:mod:`vkc_up.motion.grasp_candidates`) need the hand's size: a top grasp of a
6 cm cube with its TCP at the cube's centre puts TIAGo's Hey5 fingertips 7 cm into the table; a
side grasp whose hand is thicker than the cube is tall puts the palm into it. :func:`hand_extent`
gives the box around the hand's contact links (palm and fingers, held open) in the canonical tool
frame (x approach, y closing, z their cross product, origin at the TCP), from the URDF's collision
geometry: boxes, cylinders and spheres exactly (their bounding boxes), meshes by their vertices.

:func:`finger_gap` measures the hand's opening from the same geometry: the free width along the
closing axis between the contact links on either side of the TCP, within :data:`PAD_SLAB` of it along
the approach (where the pads close on what the hand holds). The frames of the finger links need not
sit on their pads: the PR2's fingertip frames are at the tips' joints, 8.3 cm apart at the open hand,
while its pads are 5.2 cm apart, so a 6 cm cube would be in its fingers before they closed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from vkc_up.kinematics import se3

#: Half-width (m) along the approach, about the TCP, of the slab in which :func:`finger_gap` measures
#: the opening between the pads.
PAD_SLAB = 0.01


@dataclass(frozen=True)
class HandExtent:
    """The box around the open hand's contact links in the canonical tool frame (m).

    Attributes:
        lo: (x, y, z) lower corner: ``-lo[0]`` is how far the hand extends back from the TCP.
        hi: upper corner: ``hi[0]`` is how far the fingers reach past the TCP along the approach.
    """

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    @property
    def forward(self) -> float:
        """Reach past the TCP along the approach axis."""
        return float(self.hi[0])

    @property
    def corners(self) -> np.ndarray:
        """The box's 8 corners (8 x 3), in the canonical tool frame."""
        (x0, y0, z0), (x1, y1, z1) = self.lo, self.hi
        return np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)], dtype=float)

    @property
    def half_thickness(self) -> float:
        """Half the extent across both the approach and the closing axis (the palm's thickness)."""
        return float(max(-self.lo[2], self.hi[2]))


@lru_cache(maxsize=64)
def _mesh(filename: str):
    import trimesh  # a dependency of yourdfpy, loaded only to measure a hand

    return trimesh.load(filename, force="mesh")


def _mesh_vertices(filename: str) -> np.ndarray:
    return np.asarray(_mesh(filename).vertices, dtype=float)


def _geometry_mesh(geom):
    """One collision geometry as a triangle mesh in its own frame (None without geometry)."""
    import trimesh

    if geom.box is not None:
        return trimesh.creation.box(extents=np.asarray(geom.box.size, dtype=float))
    if geom.cylinder is not None:
        return trimesh.creation.cylinder(radius=geom.cylinder.radius, height=geom.cylinder.length)
    if geom.sphere is not None:
        return trimesh.creation.icosphere(subdivisions=2, radius=geom.sphere.radius)
    if geom.mesh is not None:
        m = _mesh(str(geom.mesh.filename)).copy()
        m.apply_scale(np.asarray(geom.mesh.scale if geom.mesh.scale is not None else (1.0, 1.0, 1.0), dtype=float))
        return m
    return None


def _in_slab(mesh, half: float) -> np.ndarray:
    """The vertices of ``mesh`` (in the tool frame) clipped to ``|x| <= half`` (none if it misses)."""
    for origin, normal in (((half, 0.0, 0.0), (-1.0, 0.0, 0.0)), ((-half, 0.0, 0.0), (1.0, 0.0, 0.0))):
        if mesh is None or len(mesh.vertices) == 0:
            return np.zeros((0, 3))
        mesh = mesh.slice_plane(origin, normal)
    return np.zeros((0, 3)) if mesh is None else np.asarray(mesh.vertices, dtype=float)


def finger_gap(tree, tool, ee_link: str, q, links) -> float | None:
    """The opening (m, to the millimetre) of the hand at ``q``: along the closing axis, the free
    width between the collision geometry of the ``links`` on its positive side and on its negative
    side (a piece's side is where the mean of its clipped vertices lies), within :data:`PAD_SLAB`
    of the TCP along the approach; None when one side has no geometry there. To the millimetre:
    meshes put a flat pad's vertices tenths of a millimetre off its plane (pybullet_data's Panda
    fingers are 79.7 mm apart, the published 80 mm)."""
    poses = tree.fk(dict(q))
    tool_T_world = se3.inverse(tool.tool_pose(poses[ee_link]))
    inner_pos, inner_neg = math.inf, -math.inf
    for name in links:
        for c in tree.links[name].collisions:
            mesh = _geometry_mesh(c.geometry)
            if mesh is None:
                continue
            mesh.apply_transform(tool_T_world @ poses[name] @ (np.eye(4) if c.origin is None else c.origin))
            y = _in_slab(mesh, PAD_SLAB)[:, 1]
            if not len(y):
                continue
            if y.mean() > 0.0:
                inner_pos = min(inner_pos, float(y.min()))
            else:
                inner_neg = max(inner_neg, float(y.max()))
    if not (math.isfinite(inner_pos) and math.isfinite(inner_neg)):
        return None
    return round(max(0.0, inner_pos - inner_neg), 3)


def geometry_points(geom) -> np.ndarray:
    """Points whose hull bounds one collision geometry, in its own frame."""
    if geom.box is not None:
        h = np.asarray(geom.box.size, dtype=float) / 2.0
    elif geom.cylinder is not None:
        h = np.array([geom.cylinder.radius, geom.cylinder.radius, geom.cylinder.length / 2.0])
    elif geom.sphere is not None:
        h = np.full(3, float(geom.sphere.radius))
    elif geom.mesh is not None:
        scale = geom.mesh.scale if geom.mesh.scale is not None else (1.0, 1.0, 1.0)
        return _mesh_vertices(str(geom.mesh.filename)) * np.asarray(scale, dtype=float)
    else:
        return np.zeros((0, 3))
    return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h


def hand_extent(robot) -> HandExtent | None:
    """The :class:`HandExtent` of ``robot``'s hand held open, or None if it describes no hand (or
    its contact links have no geometry)."""
    hand = robot.hand
    if hand is None:
        return None
    tree = robot.tree
    poses = tree.fk({**robot.home, **robot.held, **hand.open})
    tool = robot.tool
    world_T_tool = tool.tool_pose(poses[robot.ee_link])
    tool_T_world = se3.inverse(world_T_tool)
    pts = []
    for name in hand.contact_links:
        for c in tree.links[name].collisions:
            local = geometry_points(c.geometry)
            if not len(local):
                continue
            T = tool_T_world @ poses[name] @ (np.eye(4) if c.origin is None else c.origin)
            pts.append(local @ T[:3, :3].T + T[:3, 3])
    if not pts:
        return None
    allp = np.vstack(pts)
    return HandExtent(tuple(map(float, allp.min(axis=0))), tuple(map(float, allp.max(axis=0))))
