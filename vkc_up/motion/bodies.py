"""One PyBullet body's tables (links, joints, limits, mimic followers) and what is computed from them.

:class:`Body` keeps PyBullet indices inside itself: the rest of the motion layer names links and
joints. :func:`index_body` reads the tables of a loaded body, :func:`reset_joints` moves joints with
their mimic followers, :func:`link_frame` reads a link's URDF frame and :func:`joint_levers` bounds how
far a joint can move any point (the continuous check's resolution, see
:meth:`~vkc_up.motion.world.World.motion_steps`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import pybullet as pb

from vkc_up.errors import MotionError
from vkc_up.kinematics import adjacency
from vkc_up.kinematics.tree import Mimic
from vkc_up.motion.acm import LinkRef

FIXED = pb.JOINT_FIXED
REVOLUTE = pb.JOINT_REVOLUTE
PRISMATIC = pb.JOINT_PRISMATIC


@dataclass
class Body:
    """A body loaded into the world, with its link and joint tables (indices stay inside this class).

    Attributes:
        name: body name in the world.
        uid: PyBullet body unique id.
        link_refs: PyBullet link index (-1 = base) -> :class:`LinkRef`.
        link_index: link name in this body's URDF -> PyBullet index.
        joints: movable joint name -> PyBullet joint index, in URDF order.
        joint_type: movable joint name -> ``"revolute"`` or ``"prismatic"``.
        limits: movable joint name -> (lower, upper).
        parent: link index -> parent link index (-1 = base; the base has no entry).
        lever: movable joint name -> bound on the distance from its axis of any point it moves (m);
            1.0 for prismatic joints (displacement per metre of travel).
        self_collision: whether links of this body are checked against each other.
        mimic: mimic joint name -> (PyBullet joint index, :class:`~vkc_up.kinematics.tree.Mimic`);
            PyBullet loads a mimic joint as an independent one, so :meth:`World.set_q` and
            :meth:`World.set_q_array` move it with its driver; it is not in ``joints``.
        joint_names: PyBullet joint index -> joint name (every joint, fixed and mimic ones too).
        ranges: PyBullet joint index -> (lower, upper) as the model gives them (lower > upper for a
            continuous or fixed joint), mimic joints included.
    """

    name: str
    uid: int
    link_refs: dict[int, LinkRef]
    link_index: dict[str, int]
    joints: dict[str, int]
    joint_type: dict[str, str]
    limits: dict[str, tuple[float, float]]
    parent: dict[int, int]
    child_joint_type: dict[int, int] = field(default_factory=dict)
    lever: dict[str, float] = field(default_factory=dict)
    self_collision: bool = False
    dof_order: list[str] = field(default_factory=list)
    mimic: dict[str, tuple[int, Mimic]] = field(default_factory=dict)
    joint_names: dict[int, str] = field(default_factory=dict)
    ranges: dict[int, tuple[float, float]] = field(default_factory=dict)
    _index_cache: dict = field(default_factory=dict, repr=False)

    def followers(self, names: Sequence[str]) -> list[tuple[int, int, Mimic]]:
        """``(PyBullet index, position in names, mimic)`` of the mimic joints driven by ``names``."""
        pos = {n: i for i, n in enumerate(names)}
        return [(idx, pos[m.joint], m) for idx, m in self.mimic.values() if m.joint in pos]

    def indices(self, names: Sequence[str]) -> tuple[list[int], list[tuple[int, int, Mimic]]]:
        """PyBullet indices of ``names`` and their :meth:`followers`, cached per name tuple
        (planners set the same joints thousands of times)."""
        key = tuple(names)
        cached = self._index_cache.get(key)
        if cached is None:
            cached = self._index_cache[key] = ([self.joints[n] for n in key], self.followers(key))
        return cached

    def rigid_group(self, link: int) -> set[int]:
        """Links joined to ``link`` by fixed joints only (including ``link``)."""
        return set(adjacency.rigid_groups(self.tree_joints(), [link])[link])

    def tree_joints(self) -> dict[int, tuple[int, bool]]:
        """``{child link: (parent link, fixed)}``, the tree as :mod:`vkc_up.kinematics.adjacency` takes it."""
        return {child: (par, self.child_joint_type[child] == FIXED) for child, par in self.parent.items()}


#: one PyBullet joint as :func:`index_body` reads it: (joint name, PyBullet type, lower, upper,
#: child link name, parent link index)
JointRow = tuple[str, int, float, float, str, int]


def loaded_rows(cid: int, uid: int) -> list[JointRow]:
    """The :data:`JointRow` of every joint of loaded body ``uid``, from ``getJointInfo`` (a body
    loaded from URDF carries its names and limits)."""
    rows = []
    for j in range(pb.getNumJoints(uid, physicsClientId=cid)):
        info = pb.getJointInfo(uid, j, physicsClientId=cid)
        rows.append((info[1].decode(), info[2], info[8], info[9], info[12].decode(), info[16]))
    return rows


def index_body(cid: int, name: str, uid: int, owner: str, link_owners: Mapping[str, LinkRef],
               self_collision: bool, base_name: str | None = None,
               mimic: Mapping[str, Mimic] | None = None, rows: Sequence[JointRow] | None = None) -> Body:
    """The :class:`Body` tables of loaded body ``uid`` (levers not yet computed), from ``rows``
    (default: :func:`loaded_rows`; a body made in memory has PyBullet's placeholder names).

    Raises:
        MotionError: a joint type other than fixed, revolute or prismatic.
    """
    base = base_name or pb.getBodyInfo(uid, physicsClientId=cid)[0].decode()
    refs = {-1: link_owners.get(base, LinkRef(owner, base))}
    link_index = {base: -1}
    joints: dict[str, int] = {}
    jtype: dict[str, str] = {}
    limits: dict[str, tuple[float, float]] = {}
    parent: dict[int, int] = {}
    cjt: dict[int, int] = {}
    followers: dict[str, tuple[int, Mimic]] = {}
    names: dict[int, str] = {}
    ranges: dict[int, tuple[float, float]] = {}
    for j, (jname, t, lo, hi, lname, par) in enumerate(loaded_rows(cid, uid) if rows is None else rows):
        refs[j] = link_owners.get(lname, LinkRef(owner, lname))
        link_index[lname] = j
        parent[j] = par
        cjt[j] = t
        names[j] = jname
        ranges[j] = (float(lo), float(hi))
        if jname in (mimic or {}) and t in (REVOLUTE, PRISMATIC):
            followers[jname] = (j, mimic[jname])
        elif t in (REVOLUTE, PRISMATIC):
            joints[jname] = j
            jtype[jname] = "revolute" if t == REVOLUTE else "prismatic"
            if hi < lo:  # continuous joints come with lower > upper in PyBullet
                lo, hi = -math.pi, math.pi
            limits[jname] = (float(lo), float(hi))
        elif t != FIXED:
            raise MotionError(
                f"world: body {name!r} joint {jname!r} has an unsupported type {t} "
                "(only fixed, revolute, prismatic)")
    return Body(name, uid, refs, link_index, joints, jtype, limits, parent, cjt,
                self_collision=self_collision, dof_order=list(joints), mimic=followers,
                joint_names=names, ranges=ranges)


def reset_joints(cid: int, body: Body, names: Sequence[str], values: Sequence[float]) -> None:
    """Set the movable joints ``names`` (valid names) to ``values``, their mimic followers with them."""
    if not len(names):
        return
    idx, followers = body.indices(names)
    vals = [[float(v)] for v in values]
    if followers:
        idx = idx + [i for i, _, _ in followers]
        vals += [[float(m.value(float(values[k])))] for _, k, m in followers]
    pb.resetJointStatesMultiDof(body.uid, idx, vals, physicsClientId=cid)


def joint_values(cid: int, body: Body, names: Sequence[str]) -> dict[str, float]:
    """Values of the movable joints ``names`` (valid names)."""
    if not names:
        return {}
    states = pb.getJointStates(body.uid, [body.joints[n] for n in names], physicsClientId=cid)
    return {n: st[0] for n, st in zip(names, states)}


def link_frame(cid: int, uid: int, idx: int) -> tuple[np.ndarray, np.ndarray]:
    """World pose (position, quaternion xyzw) of link ``idx``'s URDF frame (-1 = the base)."""
    if idx == -1:
        pos, orn = pb.getBasePositionAndOrientation(uid, physicsClientId=cid)
        dyn = pb.getDynamicsInfo(uid, -1, physicsClientId=cid)
        ipos, iorn = pb.invertTransform(dyn[3], dyn[4])
        pos, orn = pb.multiplyTransforms(pos, orn, ipos, iorn)
    else:
        st = pb.getLinkState(uid, idx, computeForwardKinematics=True, physicsClientId=cid)
        pos, orn = st[4], st[5]
    return np.asarray(pos, float), np.asarray(orn, float)


def joint_levers(cid: int, b: Body) -> dict[str, float]:
    """Per movable joint: bound on the distance from its axis of any point of the links it moves.

    The bound is config-independent: the sum of link-frame offsets along the tree below the joint
    (prismatic travel added), plus each link's geometry radius about its frame. The body's joint
    values are restored afterwards.
    """
    saved = joint_values(cid, b, list(b.joints))
    start = {n: min(max(0.0, lo), hi) for n, (lo, hi) in b.limits.items()}
    reset_joints(cid, b, list(start), list(start.values()))
    frames = {i: link_frame(cid, b.uid, i)[0] for i in b.link_refs}
    radius = {i: _radius(cid, b.uid, i, frames[i]) for i in b.link_refs}
    children: dict[int, list[int]] = {}
    for ch, par in b.parent.items():
        children.setdefault(par, []).append(ch)
    travel = {}
    for ch in b.parent:
        if b.child_joint_type[ch] == PRISMATIC:  # a mimic joint's travel from its own URDF limits
            lo, hi = b.ranges[ch]
            travel[ch] = max(abs(lo), abs(hi))
        else:
            travel[ch] = 0.0

    def reach(i: int) -> float:
        best = radius[i]
        for ch in children.get(i, []):
            off = float(np.linalg.norm(frames[ch] - frames[i])) + travel[ch]
            best = max(best, off + reach(ch))
        return best

    def lever(j: int) -> float:
        return 1.0 if b.child_joint_type[j] == PRISMATIC else reach(j) + 1e-3

    levers = {n: lever(j) for n, j in b.joints.items()}
    for j, m in b.mimic.values():  # a driver also moves its followers, scaled
        levers[m.joint] += abs(m.multiplier) * lever(j)
    reset_joints(cid, b, list(saved), list(saved.values()))
    return levers


def _radius(cid: int, uid: int, link: int, frame: np.ndarray) -> float:
    """Largest distance from ``frame`` of a corner of the link's bounding box (0 without geometry)."""
    lo, hi = pb.getAABB(uid, link, physicsClientId=cid)
    lo, hi = np.asarray(lo), np.asarray(hi)
    if not (np.all(hi >= lo) and np.all(np.isfinite(lo))):
        return 0.0
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    return float(np.max(np.linalg.norm(corners - frame, axis=1)))
