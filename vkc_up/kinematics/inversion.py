"""Kinematic inversion of an object's chain (paper Section II, Eq. 1): re-root a tree at its attach link.

Along the path ``L0 -J1(T1)-> L1 -> ... -Jn(Tn)-> Ln`` from the object's root ``L0`` to the attach link
``Ln``, every joint's parent and child swap. Eq. 1 gives the inverted transform,

.. math::

    {}^{\\ \\,i}_{i-1}T_\\mathrm{inv} = {}^{\\ \\ \\,i}_{i+1}T^{-1}
      = \\begin{bmatrix} R^T & -R^T p \\\\ 0 & 1 \\end{bmatrix},

i.e. the new joint from ``Lk`` to ``L(k-1)`` carries ``(Tk M_k(q_k))^{-1} = M_k(-q_k) Tk^{-1}``.

Conventions (the authors' sign convention, with every link frame preserved):

* the inverted joint keeps its **name, type and axis**; its value is ``q' = -q`` and its limits
  become ``[-upper, -lower]`` (velocity, effort, damping unchanged);
* a URDF joint applies its motion *after* its origin, so ``M(-q) Tk^{-1}`` fits one joint only when
  ``Tk`` is the identity. Otherwise a massless frame link ``<joint>__inv_frame`` is inserted: the
  inverted joint (origin identity: the old joint frame *is* ``Lk``'s frame) moves that frame, and a
  fixed joint ``<joint>__inv_offset`` with origin ``Tk^{-1}`` carries ``L(k-1)``. The authors instead
  move ``L(k-1)``'s frame onto the joint frame and re-express its visual / collision / inertial
  origins by ``Tk^{-1}`` (and the off-path branches likewise); preserving the frames gives the same
  world geometry for all joint values, leaves every link's frame (and so its pose, geometry and
  inertia) exactly where it was, and lets off-path branches keep their joints untouched;
* fixed joints on the path are simply reversed with origin ``Tk^{-1}``;
* inverting an inverted chain merges the frame links back, giving the original joints.

The object's **current** joint values are honoured (the authors' code composes raw joint origins, so an
object whose scene starts with non-zero joints would be placed wrongly): the new root's world pose is
computed at the given values, and the inverted values are returned.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from vkc_up.errors import KinematicsError
from vkc_up.kinematics.tree import Joint, KinematicTree, frame_link

#: Suffixes of the names the inversion introduces (frame link, fixed offset joint).
FRAME_LINK_SUFFIX = "__inv_frame"
OFFSET_JOINT_SUFFIX = "__inv_offset"


@dataclass
class InvertedChain:
    """Result of :func:`invert_chain`.

    Attributes:
        tree: the re-rooted tree (root = the attach link); ``tree.frame_links`` lists inserted frame links.
        root_pose: world pose of the new root at the given joint values and base pose.
        joint_values: values of the inverted tree's movable joints reproducing the given configuration.
        sign: ``{joint: -1 or +1}``: ``q_new = sign * q_old`` (-1 on the inverted path, +1 elsewhere).
        path: names of the original joints on the path, root side first.
        original_root: the original root link (now a leaf of the path).
    """

    tree: KinematicTree
    root_pose: np.ndarray
    joint_values: dict[str, float]
    sign: dict[str, int] = field(default_factory=dict)
    path: list[str] = field(default_factory=list)
    original_root: str = ""


def _is_identity(T: np.ndarray, tol: float = 1e-12) -> bool:
    return bool(np.abs(np.asarray(T) - np.eye(4)).max() <= tol)


def _inv(T: np.ndarray) -> np.ndarray:
    from vkc_up.kinematics.se3 import inverse

    return inverse(T)


def invert_chain(
    tree: KinematicTree,
    new_root: str,
    q: Mapping[str, float] | None = None,
    base: np.ndarray | None = None,
) -> InvertedChain:
    """Re-root ``tree`` at ``new_root`` (Eq. 1), keeping every link where it is.

    Args:
        tree: the object's tree (not modified).
        new_root: the attach link, which becomes the root.
        q: the object's current joint values (missing -> 0).
        base: world pose of the object's current root (identity if ``None``).

    Returns:
        The :class:`InvertedChain`. For all joint values ``q``, ``inverted.tree.fk(q', root_pose)``
        equals ``tree.fk(q, base)`` link by link, with ``q'[j] = sign[j] * q[j]``.

    Raises:
        KinematicsError: ``new_root`` is not a link of ``tree``.
    """
    if new_root not in tree.links:
        raise KinematicsError(
            f"attach link {new_root!r} is not in the tree of {tree.name!r} ({tree.source}); "
            f"links: {', '.join(tree.link_names)}"
        )
    q = dict(q or {})
    root_pose = tree.fk(q, base)[new_root]
    path = tree.path_from_root(new_root)
    on_path = {j.name for j in path}
    frame_links = set(tree.frame_links)
    links = {name: link for name, link in tree.links.items()}
    joints: list[Joint] = [j.copy() for j in tree.joint_order if j.name not in on_path]
    taken_links = set(links)
    taken_joints = set(tree.joints)
    sign: dict[str, int] = {n: 1 for n in tree.movable_joint_names}
    new_values: dict[str, float] = {n: float(q.get(n, 0.0)) for n in tree.movable_joint_names}
    for j in path:
        old_parent, old_child = j.parent, j.child
        if not j.movable:
            r = j.copy()
            r.parent, r.child, r.origin = old_child, old_parent, _inv(j.origin)
            joints.append(r)
            continue
        r = j.copy()
        if j.type != "continuous":
            r.lower, r.upper = -j.upper, -j.lower
        sign[j.name] = -1
        new_values[j.name] = -float(q.get(j.name, 0.0))
        r.parent = old_child
        r.origin = np.eye(4)
        if _is_identity(j.origin):
            r.child = old_parent
            joints.append(r)
            continue
        frame = j.name + FRAME_LINK_SUFFIX
        offset = j.name + OFFSET_JOINT_SUFFIX
        if frame in taken_links or offset in taken_joints:
            raise KinematicsError(
                f"cannot invert joint {j.name!r} of {tree.name!r}: names {frame!r}/{offset!r} already exist"
            )
        links[frame] = frame_link(frame)
        frame_links.add(frame)
        taken_links.add(frame)
        taken_joints.add(offset)
        r.child = frame
        joints.append(r)
        joints.append(Joint(name=offset, type="fixed", parent=frame, child=old_parent, origin=_inv(j.origin)))
    joints, links, frame_links = _merge_frame_links(joints, links, frame_links)
    out = KinematicTree(links.values(), joints, name=tree.name, source=tree.source)
    out.frame_links = frame_links
    out.materials = list(tree.materials)
    return InvertedChain(
        tree=out,
        root_pose=root_pose,
        joint_values={n: new_values[n] for n in out.movable_joint_names},
        sign={n: sign[n] for n in out.movable_joint_names},
        path=[j.name for j in path],
        original_root=tree.root,
    )


def _merge_frame_links(joints: list[Joint], links: dict, frame_links: set[str]):
    """Remove inserted frame links whose parent joint is fixed and which have one child joint.

    ``P -fixed(A)-> F -J(B)-> C`` becomes ``P -J(A @ B)-> C``: the configuration a double inversion
    leaves behind, so inverting twice gives back the original joints.
    """
    changed = True
    while changed:
        changed = False
        by_child = {j.child: j for j in joints}
        by_parent: dict[str, list[Joint]] = {}
        for j in joints:
            by_parent.setdefault(j.parent, []).append(j)
        for frame in sorted(frame_links):
            up = by_child.get(frame)
            down = by_parent.get(frame, [])
            link = links.get(frame)
            if up is None or up.type != "fixed" or len(down) != 1 or link is None:
                continue
            if link.visuals or link.collisions:
                continue
            d = down[0]
            d.parent = up.parent
            d.origin = up.origin @ d.origin
            joints = [j for j in joints if j is not up]
            del links[frame]
            frame_links = frame_links - {frame}
            changed = True
            break
    return joints, links, frame_links
