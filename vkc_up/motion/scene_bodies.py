"""The world bodies of one VKC scene, made from the chain's kinematic trees.

:class:`SceneBodies` keeps a :class:`~vkc_up.motion.world.World` showing what the
:class:`~vkc_up.kinematics.vkc.VirtualKinematicChain` holds: one body :data:`VKC_BODY` for the chain
(robot on its virtual base plus the attached objects), one body per object not attached, and the
static obstacles. A body is made in memory from its tree (:mod:`~vkc_up.motion.tree_body`) when
that gives the very body ``loadURDF`` makes of the tree's URDF (the collision shapes the motion layer
was tuned on); any other tree is written to a URDF file and loaded: an object's or obstacle's file
once per world (an object is loaded again after a detach), a chain's as a scratch file at its
first load. A chain body that leaves the scene is parked under its attachment stack and taken back
when the chain returns to that stack (the robot alone after a place), so a place makes no chain.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.kinematics.tree import KinematicTree, Mimic
from vkc_up.motion.acm import LinkRef
from vkc_up.motion.tree_body import unsupported
from vkc_up.motion.world import Body, World

VKC_BODY = "vkc"
#: chain bodies kept parked for reuse (the robot alone, and the chains a nested pick returns to)
PARKED_CHAINS = 4


def tree_mimic(tree: KinematicTree) -> dict[str, Mimic]:
    """``{joint: Mimic}`` of the tree's mimic joints, as :func:`~vkc_up.kinematics.urdf_io.read_mimic`
    reads them back from the tree's URDF (the world is given them instead of reading the file)."""
    out = {}
    for n in tree.mimic_joint_names:
        m = tree.joints[n].mimic
        out[n] = Mimic(m.joint, float(m.multiplier), float(m.offset))
    return out


def matrix_pose(T: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``(xyz, quaternion xyzw)`` of a 4x4 transform, as plain floats."""
    from vkc_up.kinematics import se3

    xyz, quat = se3.matrix_to_pose(T)
    return tuple(map(float, xyz)), tuple(map(float, quat))


class SceneBodies:
    """The chain, object and obstacle bodies of ``world``, with their URDF files in ``workdir``.

    Attributes:
        joint_map: the :class:`~vkc_up.kinematics.joint_map.JointMap` of the chain body now loaded.
    """

    def __init__(self, world: World, workdir: Path) -> None:
        self.world = world
        self.workdir = workdir
        self.joint_map = None
        self._gen = 0
        #: parked chain bodies by their attachment stack's ids (see :meth:`load_chain`)
        self._parked: dict[tuple[int, ...], tuple[Body, tuple]] = {}
        self._current: tuple[tuple[int, ...], tuple] = ((), ())
        #: the URDF files of the objects and obstacles not made in memory, by file stem
        self._files: dict[str, Path] = {}

    def add_obstacle(self, name: str, tree: KinematicTree, xyz, quat) -> None:
        """A static obstacle from its model's tree (a generator or a URDF file, meshes resolved from
        its folder), where the spec puts it."""
        self._load(name, tree, f"obstacle_{name}", position=xyz, orientation=quat, owner=name)

    def load_chain(self, vkc) -> Body:
        """Make the world's chain body the chain as it is now, at the chain's values.

        A chain is the robot plus its stack of attachments, so the stack (the very
        :class:`~vkc_up.kinematics.vkc.Attachment` objects, each frozen at its pick) identifies the
        body: a parked body of the same stack (the robot alone after the last place, the robot with
        the stick after the cube held through it is put down) is taken back; only a stack not seen
        before makes a new body (see :meth:`_load`).

        Raises:
            MotionError: PyBullet's body lacks a joint of the chain.
        """
        stack = tuple(vkc.attachment(n) for n in vkc.attached)
        key = tuple(map(id, stack))  # the parked entry holds the stack, so no id is reused meanwhile
        if VKC_BODY in self.world.bodies:
            self._park_chain()
        jm = vkc.joint_map()
        parked = self._parked.pop(key, None)
        if parked is not None:
            body = self.world.unpark(parked[0], VKC_BODY)
        else:
            body = self._load_new_chain(vkc, jm)
        self.joint_map = jm
        self._current = (key, stack)
        self.world.set_q(body, vkc.q)
        self.world.rebuild_kinematic_pairs()
        return body

    def _load_new_chain(self, vkc, jm) -> Body:
        """Make the chain's body (see :meth:`_load`; its URDF is a scratch file PyBullet reads at once)."""
        owners = {link: LinkRef(e.owner, e.source or link) for link, e in jm.links.items()}
        body = self._load(VKC_BODY, vkc.tree, None, link_owners=owners, self_collision=True)
        missing = [n for n in jm.joint_names if n not in body.joints]
        if missing:
            raise MotionError(f"exported VKC lacks joints {missing} in PyBullet")
        return body

    def load_object(self, vkc, name: str) -> None:
        """Make object ``name``'s body what the chain holds: none while attached, else at its pose
        and joint values (an object's model never changes: see :meth:`_load`)."""
        if name in self.world.bodies:
            self.world.remove(name)
        if name in vkc.attached:
            return
        tree = vkc.object_tree(name)
        xyz, quat = matrix_pose(vkc.object_pose(name))
        body = self._load(name, tree, f"object_{name}", position=xyz, orientation=quat, owner=name)
        q = vkc.object_joint_values(name)
        if q:
            self.world.set_q(body, q)
        self.world.add_kinematic_pairs(body)

    def _park_chain(self) -> None:
        """Park the chain body under its attachment stack (the oldest parked one is removed when
        :data:`PARKED_CHAINS` are kept)."""
        key, stack = self._current
        self._parked[key] = (self.world.park(VKC_BODY), stack)
        while len(self._parked) > PARKED_CHAINS:
            self.world.discard_parked(self._parked.pop(next(iter(self._parked)))[0])

    def _load(self, name: str, tree: KinematicTree, stem: str | None, **kwargs) -> Body:
        """Body ``name`` of ``tree``: made in memory when :func:`~vkc_up.motion.tree_body.unsupported`
        finds nothing against it, else loaded from its URDF, the file ``stem`` written once per world
        (``stem`` None: a chain's scratch file, written at each load)."""
        if unsupported(tree) is None:
            return self.world.add_tree(name, tree, mimic=tree_mimic(tree), **kwargs)
        path = self._files.get(stem)
        if path is None:
            self._gen += 1
            if stem is None:
                from vkc_up.kinematics.urdf_io import to_urdf_string

                path = self.workdir / f"vkc_{self._gen}.urdf"
                path.write_text(to_urdf_string(tree, mesh_dir=str(self.workdir.resolve())))
            else:
                from vkc_up.kinematics.urdf_io import write_urdf

                path = self._files[stem] = write_urdf(tree, self.workdir / f"{stem}_{self._gen}.urdf")
        return self.world.add_urdf(name, path, mimic=tree_mimic(tree), **kwargs)
