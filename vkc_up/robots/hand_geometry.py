"""The open hand's collision geometry in its tool frame: how far it reaches past the TCP.

Grasp candidates (:mod:`vkc_up.motion.grasp_candidates`) need the hand's size: a top grasp of a
6 cm cube with its TCP at the cube's centre puts TIAGo's Hey5 fingertips 7 cm into the table; a
side grasp whose hand is thicker than the cube is tall puts the palm into it. :func:`hand_extent`
gives the box around the hand's contact links (palm and fingers, held open) in the canonical tool
frame (x approach, y closing, z their cross product, origin at the TCP), from the URDF's collision
geometry: boxes, cylinders and spheres exactly (their bounding boxes), meshes by their vertices.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from vkc_up.kinematics import se3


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
    def half_thickness(self) -> float:
        """Half the extent across both the approach and the closing axis (the palm's thickness)."""
        return float(max(-self.lo[2], self.hi[2]))


@lru_cache(maxsize=64)
def _mesh_vertices(filename: str) -> np.ndarray:
    import trimesh  # a dependency of yourdfpy, loaded only for hands with mesh geometry

    mesh = trimesh.load(filename, force="mesh")
    return np.asarray(mesh.vertices, dtype=float)


def _geometry_points(geom) -> np.ndarray:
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
    world_T_tool = poses[robot.ee_link] @ tool.tcp @ se3.inverse(tool.canonical_to_tcp())
    tool_T_world = se3.inverse(world_T_tool)
    pts = []
    for name in hand.contact_links:
        for c in tree.links[name].collisions:
            local = _geometry_points(c.geometry)
            if not len(local):
                continue
            T = tool_T_world @ poses[name] @ (np.eye(4) if c.origin is None else c.origin)
            pts.append(local @ T[:3, :3].T + T[:3, 3])
    if not pts:
        return None
    allp = np.vstack(pts)
    return HandExtent(tuple(map(float, allp.min(axis=0))), tuple(map(float, allp.max(axis=0))))
