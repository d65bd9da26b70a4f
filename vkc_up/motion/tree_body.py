"""A PyBullet body made in memory from a :class:`~vkc_up.kinematics.tree.KinematicTree`.

:func:`create_tree_body` gives the body ``loadURDF`` makes of the tree's exported URDF (``urdf_io``),
without the text: ``createMultiBody`` goes through the same importer code in Bullet (URDF2Bullet), so
the body is the same when it is handed the same numbers. They are made as the URDF route makes them:

* frames (joint, inertial, collision and visual origins) are the URDF's ``xyz`` and ``rpy`` as the
  exporter writes them (:func:`urdf_frame`: trimesh's ``euler_from_matrix``, printed exactly) turned
  into the quaternion Bullet's URDF parser computes from ``rpy``, so link frames agree bit for bit;
* links come in the order Bullet's URDF importer numbers them (depth first from the root, children
  in the file's joint order), so link indices agree;
* the base is fixed (mass 0); a link without ``<inertial>`` gets mass 1 (``world``: 0) at its frame;
* collision: a box, a sphere, a mesh (its convex hull, scaled) made by the same calls; a cylinder
  as the 64-point convex hull loadURDF builds without ``URDF_USE_IMPLICIT_CYLINDER`` (not Bullet's
  implicit cylinder, which ``createCollisionShape(GEOM_CYLINDER)`` would give);
* visuals with their material colour (named materials looked up in the tree's ``<material>`` list).

What cannot be made so through PyBullet's API (:func:`unsupported` says which, naming the link),
so that the caller loads such a tree from its URDF:

* a link whose collider is a compound of the body's own (no collision element, several, or one off
  the link's inertial frame) other than the root: loadURDF gives that compound a 1 mm margin, which
  widens the link's bounding box (read by the joint levers, footprints and trajectory optimisation);
  ``createMultiBody`` leaves it at 0, and ``changeDynamics(collisionMargin=...)`` reaches the root
  link only (``b3ChangeDynamicsInfoSetCollisionMargin`` resets the link index to -1), setting the
  margins of the root compound's shapes with it, which moves a box by a rounding step now and then;
* a cylinder beside another collision element: ``createCollisionShapeArray`` takes no vertex list
  for its hull, and Bullet's implicit cylinder is up to 0.5 % of the radius wider;
* a mesh: loadURDF nests an OBJ's hulls in a compound of their own (a second margin), which
  ``createCollisionShape`` adds to the link's compound, and builds an STL's hull from its points in
  another order (the same geometry, its bounding box a rounding step apart).

Every chain has frame links without collision (the virtual base's), so chains are loaded from URDF;
the cube and the tables are made in memory. Shapes are cached per client (:class:`TreeShapes`).

PyBullet names a ``createMultiBody`` body's links and joints ``link<i>`` / ``joint<i>`` and gives it
no joint limits: :func:`tree_rows` gives the tables :func:`~vkc_up.motion.bodies.index_body` reads
from a loaded body, from the tree.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pybullet as pb

from vkc_up.kinematics.tree import KinematicTree

#: joint type -> PyBullet joint type (continuous joints are revolute joints without limits)
_JOINT_TYPES = {"revolute": pb.JOINT_REVOLUTE, "continuous": pb.JOINT_REVOLUTE,
                "prismatic": pb.JOINT_PRISMATIC, "fixed": pb.JOINT_FIXED}
#: the vertices loadURDF puts on a cylinder's rim (BulletUrdfImporter: 32 steps, both caps)
_CYLINDER_STEPS = 32
_IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
#: the collision margin loadURDF gives every shape it makes, and Bullet's default for convex shapes
_MARGIN = 0.001
_DEFAULT_MARGIN = 0.04

Frame = tuple[tuple[float, float, float], tuple[float, float, float, float]]


def urdf_frame(T: np.ndarray | None) -> Frame:
    """``(xyz, quaternion xyzw)`` of a 4x4 origin as loadURDF reads it from the exported URDF.

    The exporter writes ``xyz`` and trimesh's ``euler_from_matrix`` angles exactly (shortest
    round-trip decimals); Bullet's parser makes the quaternion from the angles' halves and
    normalises it by multiplying with the inverse length, in that order of operations.
    """
    if T is None:
        return _IDENTITY
    import trimesh.transformations as tra

    T = np.asarray(T, dtype=float)
    roll, pitch, yaw = (float(a) for a in tra.euler_from_matrix(T))
    phi, the, psi = roll / 2.0, pitch / 2.0, yaw / 2.0
    sp, cp, st, ct, ss, cs = (math.sin(phi), math.cos(phi), math.sin(the), math.cos(the),
                              math.sin(psi), math.cos(psi))
    q = (sp * ct * cs - cp * st * ss, cp * st * cs + sp * ct * ss,
         cp * ct * ss - sp * st * cs, cp * ct * cs + sp * st * ss)
    inv = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return tuple(float(v) for v in T[:3, 3]), tuple(v * inv for v in q)


def link_order(tree: KinematicTree) -> list[str]:
    """The tree's links in PyBullet's order (index ``i - 1`` for the ``i``-th; the root is -1)."""
    rank = {j.name: k for k, j in enumerate(tree.joint_order)}
    out: list[str] = []
    stack = [tree.root]
    while stack:
        link = stack.pop()
        out.append(link)
        children = sorted(tree.child_joints[link], key=lambda j: rank[j.name])
        stack.extend(j.child for j in reversed(children))
    return out


def tree_rows(tree: KinematicTree) -> list[tuple[str, int, float, float, str, int]]:
    """Per PyBullet joint: ``(joint name, PyBullet type, lower, upper, child link, parent index)``,
    the fields of ``getJointInfo`` that :func:`~vkc_up.motion.bodies.index_body` reads (a
    continuous joint with lower > upper, as loadURDF reports it)."""
    order = link_order(tree)
    index = {name: i - 1 for i, name in enumerate(order)}
    rows = []
    for link in order[1:]:
        j = tree.parent_joint[link]
        lo, hi = (j.lower, j.upper) if j.type in ("revolute", "prismatic") else (0.0, -1.0)
        rows.append((j.name, _JOINT_TYPES[j.type], float(lo), float(hi), link, index[j.parent]))
    return rows


def unsupported(tree: KinematicTree) -> str | None:
    """Why the tree cannot be made in memory as loadURDF makes it (see the module docstring), or None."""
    for link in tree.links.values():
        kinds = [_geometry(c.geometry)[0] for c in link.collisions]
        if len(kinds) > 1 and "cylinder" in kinds:
            return (f"link {link.name!r} has a cylinder among {len(kinds)} collision elements "
                    "(createCollisionShapeArray takes no vertex list for the cylinder's hull)")
        for c in link.collisions:
            if c.geometry.mesh is not None:
                return (f"link {link.name!r} has the collision mesh {c.geometry.mesh.filename!r} (loadURDF "
                        "nests an OBJ's hulls in a compound of their own, whose margin widens the link's "
                        "bounding box, and builds an STL's hull from its points in another order)")
    for link in tree.links.values():  # geometry first, then how it is put together
        if link.name != tree.root and _compound(link):
            return (f"link {link.name!r} is a compound of collision shapes (none, several, or one off its "
                    "inertial frame): loadURDF gives such a compound a 1 mm margin, createMultiBody none, and "
                    "changeDynamics sets the margin of the root link only")
    base = tree.links[tree.root]
    if _compound(base) and any(not _survives_margin(_geometry(c.geometry)) for c in base.collisions):
        return (f"root link {base.name!r}: its collision compound's margin can only be set together with "
                "its boxes' margins, which would move one of them by a rounding step")
    return None


def _compound(link) -> bool:
    """Whether the link's collider is a compound of the body's own (not one shape at its inertial
    frame, which Bullet's importer uses bare), so that its bounding box carries the compound's margin."""
    inertial = link.inertial.origin if link.inertial is not None else None
    at_frame = all(T is None or np.array_equal(T, np.eye(4)) for T in
                   [inertial, *(c.origin for c in link.collisions)])
    return not (len(link.collisions) == 1 and at_frame)


def _survives_margin(geom: tuple) -> bool:
    """Whether setting a box's margin to :data:`_MARGIN` a second time leaves it as it is (btBoxShape
    keeps its dimensions net of the margin: built with Bullet's default margin, set to 1 mm once)."""
    if geom[0] != "box":
        return True
    for h in geom[1]:
        once = ((h - _DEFAULT_MARGIN) + _DEFAULT_MARGIN) - _MARGIN
        if (once + _MARGIN) - _MARGIN != once:
            return False
    return True


def _set_root_margin(cid: int, uid: int) -> None:
    """Give the root link's compound the 1 mm margin loadURDF gives it (``createMultiBody`` leaves a
    compound at Bullet's default of 0; PyBullet's ``changeDynamics`` sets it, and those of the
    compound's shapes, for the root link only)."""
    if pb.getDynamicsInfo(uid, -1, physicsClientId=cid)[11] == 0.0:
        pb.changeDynamics(uid, -1, collisionMargin=_MARGIN, physicsClientId=cid)


def _scale(mesh) -> list[float]:
    s = np.asarray(1.0 if mesh.scale is None else mesh.scale, dtype=float).reshape(-1)
    return [float(v) for v in (np.repeat(s, 3) if s.size == 1 else s)]


def _cylinder_hull(radius: float, length: float) -> list[tuple[float, float, float]]:
    """loadURDF's cylinder: 32 rim points at each cap (x = r sin, y = r cos), as it computes them."""
    half = 0.5 * length
    pts = []
    for i in range(_CYLINDER_STEPS):
        a = 2.0 * math.pi * (i / _CYLINDER_STEPS)
        x, y = radius * math.sin(a), radius * math.cos(a)
        pts += [(x, y, half), (x, y, -half)]
    return pts


def _geometry(g) -> tuple:
    """A hashable description of a yourdfpy geometry: ``(kind, sizes...)``."""
    if g.box is not None:
        return ("box", tuple(float(v) * 0.5 for v in np.asarray(g.box.size, float).reshape(3)))
    if g.cylinder is not None:
        return ("cylinder", float(g.cylinder.radius), float(g.cylinder.length))
    if g.sphere is not None:
        return ("sphere", float(g.sphere.radius))
    return ("mesh", str(g.mesh.filename), tuple(_scale(g.mesh)))


class TreeShapes:
    """Collision and visual shapes of one PyBullet client, made once per distinct link description."""

    def __init__(self, cid: int) -> None:
        self.cid = cid
        self._collision: dict[tuple, int] = {}
        self._visual: dict[tuple, int] = {}

    def collision(self, link) -> int:
        """The collision shape of a yourdfpy link (-1 without collision elements)."""
        parts = tuple((_geometry(c.geometry), urdf_frame(c.origin)) for c in link.collisions)
        if not parts:
            return -1
        if parts not in self._collision:
            self._collision[parts] = self._make_collision(parts)
        return self._collision[parts]

    def _make_collision(self, parts) -> int:
        c = self.cid
        if len(parts) == 1:
            (geom, (xyz, quat)), = parts
            kw = dict(collisionFramePosition=xyz, collisionFrameOrientation=quat, physicsClientId=c)
            if geom[0] == "cylinder":
                return pb.createCollisionShape(pb.GEOM_MESH, vertices=_cylinder_hull(*geom[1:]), **kw)
            return pb.createCollisionShape(**_shape_args(geom, pb.GEOM_MESH), **kw)
        args = [_shape_args(geom, pb.GEOM_MESH) for geom, _ in parts]
        return pb.createCollisionShapeArray(
            shapeTypes=[a["shapeType"] for a in args], radii=[a.get("radius", 0.5) for a in args],
            halfExtents=[a.get("halfExtents", [1, 1, 1]) for a in args],
            lengths=[a.get("height", 1.0) for a in args], fileNames=[a.get("fileName", "") for a in args],
            meshScales=[a.get("meshScale", [1, 1, 1]) for a in args],
            collisionFramePositions=[f[0] for _, f in parts],
            collisionFrameOrientations=[f[1] for _, f in parts], physicsClientId=c)

    def visual(self, link, colours: dict[str, tuple]) -> int:
        """The visual shape of a yourdfpy link, coloured by its materials (-1 without visuals)."""
        parts = tuple((_geometry(v.geometry), urdf_frame(v.origin), _colour(v.material, colours))
                      for v in link.visuals)
        if not parts:
            return -1
        if parts not in self._visual:
            args = [_shape_args(geom, pb.GEOM_MESH, visual=True) for geom, _, _ in parts]
            self._visual[parts] = pb.createVisualShapeArray(
                shapeTypes=[a["shapeType"] for a in args], radii=[a.get("radius", 0.5) for a in args],
                halfExtents=[a.get("halfExtents", [1, 1, 1]) for a in args],
                lengths=[a.get("length", 1.0) for a in args],
                fileNames=[a.get("fileName", "") for a in args],
                meshScales=[a.get("meshScale", [1, 1, 1]) for a in args],
                rgbaColors=[rgba for _, _, rgba in parts],
                visualFramePositions=[f[0] for _, f, _ in parts],
                visualFrameOrientations=[f[1] for _, f, _ in parts], physicsClientId=self.cid)
        return self._visual[parts]


def _shape_args(geom: tuple, mesh_type: int, visual: bool = False) -> dict:
    kind = geom[0]
    if kind == "box":
        return {"shapeType": pb.GEOM_BOX, "halfExtents": list(geom[1])}
    if kind == "sphere":
        return {"shapeType": pb.GEOM_SPHERE, "radius": geom[1]}
    if kind == "cylinder":
        key = "length" if visual else "height"
        return {"shapeType": pb.GEOM_CYLINDER, "radius": geom[1], key: geom[2]}
    return {"shapeType": mesh_type, "fileName": geom[1], "meshScale": list(geom[2])}


def _colour(material, colours: dict[str, tuple]) -> tuple:
    """A visual's colour: its own ``<color>``, else its named material's, else white."""
    if material is not None and material.color is not None:
        return tuple(float(v) for v in material.color.rgba)
    if material is not None and material.name in colours:
        return colours[material.name]
    return (1.0, 1.0, 1.0, 1.0)


def _inertial(link, is_base: bool) -> tuple[float, Frame]:
    """Mass and inertial frame as loadURDF takes them (fixed base: mass 0; none: 1 kg at the frame)."""
    inertial = link.inertial
    if inertial is None:
        return (0.0 if is_base or link.name == "world" else 1.0), _IDENTITY
    return (0.0 if is_base else float(inertial.mass)), urdf_frame(inertial.origin)


def create_tree_body(cid: int, tree: KinematicTree, shapes: TreeShapes, *,
                     position: Sequence[float] = (0, 0, 0), orientation: Sequence[float] = (0, 0, 0, 1),
                     self_collision: bool = False) -> int:
    """The fixed-base PyBullet body of ``tree`` at ``position`` / ``orientation`` (see the module
    docstring); its unique id. Check :func:`unsupported` first."""
    colours = {m.name: tuple(float(v) for v in m.color.rgba) for m in tree.materials
               if m.name is not None and m.color is not None}
    order = link_order(tree)
    links = [tree.links[n] for n in order]
    base_mass, base_inertial = _inertial(links[0], True)
    rows = tree_rows(tree)
    per_link = [(_inertial(link, False), urdf_frame(tree.parent_joint[link.name].origin),
                 tree.parent_joint[link.name]) for link in links[1:]]
    uid = pb.createMultiBody(
        baseMass=base_mass, baseCollisionShapeIndex=shapes.collision(links[0]),
        baseVisualShapeIndex=shapes.visual(links[0], colours), basePosition=list(position),
        baseOrientation=list(orientation), baseInertialFramePosition=base_inertial[0],
        baseInertialFrameOrientation=base_inertial[1],
        linkMasses=[m for (m, _), _, _ in per_link],
        linkCollisionShapeIndices=[shapes.collision(link) for link in links[1:]],
        linkVisualShapeIndices=[shapes.visual(link, colours) for link in links[1:]],
        linkPositions=[f[0] for _, f, _ in per_link], linkOrientations=[f[1] for _, f, _ in per_link],
        linkInertialFramePositions=[i[0] for (_, i), _, _ in per_link],
        linkInertialFrameOrientations=[i[1] for (_, i), _, _ in per_link],
        linkParentIndices=[r[5] + 1 for r in rows], linkJointTypes=[r[1] for r in rows],
        linkJointAxis=[[float(v) for v in j.axis] if j.movable else [0.0, 0.0, 0.0] for _, _, j in per_link],
        flags=pb.URDF_USE_SELF_COLLISION if self_collision else 0, physicsClientId=cid)
    _set_root_margin(cid, uid)
    return uid
