"""The geometric side of one task: the VKC, the PyBullet world built from a task spec, and its state.

A :class:`MotionSession` owns

* a :class:`~vkc_up.kinematics.vkc.VirtualKinematicChain` (robot on its virtual base; every task
  object registered with its pose and joint values) - the source of truth for joint values;
* a :class:`~vkc_up.motion.world.World` with one body ``"vkc"`` (the chain exported as one URDF:
  robot plus attached objects), one body per object not attached, and the static obstacles;
* the allowed-collision list derived once from the scene at its start state (static touching
  pairs, always-colliding robot pairs) plus the kinematic pairs recomputed whenever the chain
  changes (attach / detach), plus the *grasp* pairs (gripper vs the attach link's rigid group of the
  object being picked, kept after release so the robot may leave the handle).

It knows nothing of PDDL: :mod:`vkc_up.motion.actions` maps plan actions onto it.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import Mapping

import numpy as np

from vkc_up.errors import KinematicsError, MotionError, UrdfError
from vkc_up.motion.acm import LinkRef
from vkc_up.motion.results import RobotState
from vkc_up.motion.self_collision import disable_robot_pairs
from vkc_up.motion.world import Body, World, WorldOptions

VKC_BODY = "vkc"
#: chain bodies kept parked for reuse (see MotionSession._load_vkc_body)
PARKED_CHAINS = 4


def _task_robot(task):
    """The task's :class:`~vkc_up.robots.RobotDescription` (a shipped name or a robot file path)."""
    from vkc_up.errors import RobotError
    from vkc_up.robots import task_robot

    try:
        return task_robot(task.robot.model, task.robot.params)
    except RobotError as err:
        raise MotionError(f"task {task.name!r}: robot: {err}") from None


def _pose_tuple(pose) -> tuple[tuple[float, ...], tuple[float, ...]]:
    return tuple(map(float, pose.xyz)), tuple(map(float, pose.quat))


def _matrix_pose(T: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
    from vkc_up.kinematics import se3

    xyz, quat = se3.matrix_to_pose(T)
    return tuple(map(float, xyz)), tuple(map(float, quat))


class MotionSession:
    """World + VKC of one task spec (see the module docstring).

    Args:
        task: the :class:`~vkc_up.scene.TaskSpec`.
        world_options: options of the PyBullet world.
        base: override of the robot's start base pose ``(x, y, yaw)``.
        arm: override of the start arm joint values (default: the spec's, else the robot's home).
        workdir: folder for the exported URDFs (default: a temporary folder removed by :meth:`close`).
        rng: generator for the derivation of always-colliding pairs.

    Raises:
        MotionError: an object model or obstacle cannot be built or loaded.
    """

    def __init__(self, task, *, world_options: WorldOptions | None = None,
                 base: tuple[float, float, float] | None = None,
                 arm: Mapping[str, float] | None = None, workdir: str | Path | None = None,
                 rng: np.random.Generator | None = None) -> None:
        from vkc_up.kinematics.vkc import VIRTUAL_BASE_JOINTS

        self.task = task
        self._own_dir = False  # the temporary folder is made after the checks, so none can leak it
        self._gen = 0
        self._parked: dict[str, Body] = {}  # URDF text -> parked VKC body
        self._vkc_text = ""
        self._object_files: dict[str, Path] = {}
        self.robot = _task_robot(task)
        self.ee_link = self.robot.ee_link
        self.arm_joints = list(self.robot.group)
        self.base_joints = list(VIRTUAL_BASE_JOINTS)
        b = base if base is not None else (task.robot.base.x, task.robot.base.y, task.robot.base.yaw)
        q_arm = {**self.robot.home, **task.robot.arm, **dict(arm or {})}
        for n in q_arm:
            if n not in self.arm_joints:
                raise MotionError(f"task {task.name!r}: robot start names unknown arm joint {n!r} (not in "
                                  f"the planning group of robot {self.robot.name!r})")
        try:
            self.vkc = self.robot.vkc(base_pose=b, q=q_arm)
        except KinematicsError as err:
            raise MotionError(f"task {task.name!r}: robot: {err}") from None
        self._own_dir = workdir is None
        self.workdir = Path(tempfile.mkdtemp(prefix="vkc_motion_")) if workdir is None else Path(workdir)
        self.grasp_group: dict[str, list[LinkRef]] = {}
        try:
            self.workdir.mkdir(parents=True, exist_ok=True)
            self.world = World(world_options)
            for obj in task.objects:
                self._register_object(obj)
            for ob in task.obstacles:
                self._add_obstacle(ob)
            self._load_vkc_body()
            for obj in task.objects:
                self._load_object_body(obj.name)
            disable_robot_pairs(self.world, VKC_BODY, self.robot)
            self.world.derive_acm(robot=VKC_BODY, rng=rng or np.random.default_rng(0))
            for obj in task.objects:
                if obj.kind == "articulated" and obj.joint:
                    self._sweep_tolerances(obj)
        except (KinematicsError, UrdfError) as err:
            self.close()
            raise MotionError(f"task {task.name!r}: cannot build the motion scene: {err}") from None
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ building
    def _object_tree(self, obj):
        from vkc_up.kinematics.models import scene_tree

        if obj.model is None:
            raise MotionError(f"object {obj.name!r} has no model (needed for motion planning)")
        return scene_tree(obj.model, obj.name, obj.params)  # names as the spec holds them: namespaced

    def _register_object(self, obj) -> None:
        tree = self._object_tree(obj)
        init = self.task.initial.get(obj.name)
        q = None
        if obj.kind == "articulated":
            if obj.pose is None:
                raise MotionError(f"articulated object {obj.name!r} has no base pose")
            pose = _pose_tuple(obj.pose)
            if obj.joint and init is not None:
                q = {obj.joint: obj.state(init).value}
        else:
            if init is None:
                raise MotionError(f"object {obj.name!r} has no initial place")
            pose = _pose_tuple(self.task.place(init).pose)
        self.vkc.add_object(obj.name, tree, pose=pose, q=q)

    def _add_obstacle(self, ob) -> None:
        xyz, quat = _pose_tuple(ob.pose)
        if ob.box is not None:
            self.world.add_box(ob.name, [v / 2 for v in ob.box], xyz, quat)
            return
        from vkc_up.kinematics.models import scene_tree

        # a generator or a URDF file (meshes resolved from its folder), static where the spec puts it
        path = self._write(scene_tree(ob.model, ob.name, ob.params), f"obstacle_{ob.name}")
        self.world.add_urdf(ob.name, path, position=xyz, orientation=quat, owner=ob.name)

    def _sweep_tolerances(self, obj, steps: int = 60) -> None:
        """Contacts the object makes with the static scene when it moves *alone* along its joint.

        The task says the object moves along its joint; where its model rubs the surrounding static
        geometry on the way (a door's hinge edge against the wall it is set in), that is a property
        of the models, not something the robot can avoid. Such pairs get a tolerance equal to the
        deepest penetration seen in the sweep (minus ``touch_tolerance``), never more.
        """
        import pybullet as pb

        w = self.world
        body = w.body(obj.name)
        lo, hi = body.limits[obj.joint]
        saved = w.get_q(body)
        others = [b for n, b in w.bodies.items() if n not in (VKC_BODY, obj.name)]
        worst: dict[tuple[LinkRef, LinkRef], float] = {}
        moving = {i for i in body.link_refs
                  if i != -1 and i not in body.rigid_group(-1)}
        try:
            for v in np.linspace(lo, hi, steps):
                w.set_q(body, {obj.joint: float(v)})
                for ob in others:
                    for cp in pb.getClosestPoints(body.uid, ob.uid, 0.0, physicsClientId=w.cid):
                        if cp[3] not in moving or cp[8] >= w.options.margin:
                            continue
                        k = (body.link_refs[cp[3]], ob.link_refs[cp[4]])
                        worst[k] = min(worst.get(k, 0.0), cp[8])
        finally:
            w.set_q(body, saved)
        for (a, b), d in worst.items():
            w.acm.tolerate(a, b, d - w.options.touch_tolerance)

    def _write(self, tree, stem: str) -> Path:
        from vkc_up.kinematics.urdf_io import write_urdf

        self._gen += 1
        path = self.workdir / f"{stem}_{self._gen}.urdf"
        write_urdf(tree, path)
        return path

    def _load_vkc_body(self) -> None:
        """Make the world's VKC body the chain as it is now.

        The body it replaces is parked, keyed by its URDF text; a chain whose text a parked body
        has (the robot alone after the last detach, the robot with the stick after the cube held
        through it is put down) takes that body back instead of a file written and loaded again.
        """
        from vkc_up.atomic_io import write_text_atomic
        from vkc_up.kinematics.urdf_io import to_urdf_string

        text = to_urdf_string(self.vkc.tree, mesh_dir=str(self.workdir.resolve()))
        if VKC_BODY in self.world.bodies:
            self._park_vkc_body()
        jm = self.vkc.joint_map()
        body = self._parked.pop(text, None)
        if body is not None:
            self.world.unpark(body, VKC_BODY)
        else:
            self._gen += 1
            path = self.workdir / f"vkc_{self._gen}.urdf"
            write_text_atomic(path, text)
            jm.save(path.with_suffix(".json"))
            owners = {link: LinkRef(e.owner, e.source or link) for link, e in jm.links.items()}
            body = self.world.add_urdf(VKC_BODY, path, link_owners=owners, self_collision=True)
            missing = [n for n in jm.joint_names if n not in body.joints]
            if missing:
                raise MotionError(f"exported VKC lacks joints {missing} in PyBullet")
        self.joint_map = jm
        self._vkc_text = text
        self.world.set_q(body, self.vkc.q)
        self.world.rebuild_kinematic_pairs()

    def _park_vkc_body(self) -> None:
        """Park the current VKC body under its URDF text (the oldest parked one is removed when
        :data:`PARKED_CHAINS` are kept)."""
        if self._vkc_text in self._parked:  # pragma: no cover - a chain is never loaded twice
            self.world.remove(VKC_BODY)
            return
        self._parked[self._vkc_text] = self.world.park(VKC_BODY)
        while len(self._parked) > PARKED_CHAINS:
            self.world.discard_parked(self._parked.pop(next(iter(self._parked))))

    def _load_object_body(self, name: str) -> None:
        if name in self.world.bodies:
            self.world.remove(name)
        if name in self.vkc.attached:
            return
        path = self._object_files.get(name)
        if path is None:  # an object's model never changes: one file, loaded again after a detach
            path = self._object_files[name] = self._write(self.vkc.object_tree(name), f"object_{name}")
        xyz, quat = _matrix_pose(self.vkc.object_pose(name))
        body = self.world.add_urdf(name, path, position=xyz, orientation=quat, owner=name)
        q = self.vkc.object_joint_values(name)
        if q:
            self.world.set_q(body, q)
        self.world.add_kinematic_pairs(body)

    # ------------------------------------------------------------------ access
    @property
    def body(self) -> Body:
        """The VKC body in the world."""
        return self.world.body(VKC_BODY)

    @property
    def joint_names(self) -> list[str]:
        """Movable VKC joints in chain order."""
        return self.vkc.joint_names

    @property
    def robot_joints(self) -> list[str]:
        """Base x, y, yaw and the arm joints (VKC names)."""
        return self.base_joints + self.arm_joints

    def object_spec(self, name: str, action: str = ""):
        """The task's object ``name``; MotionError naming the action if there is none."""
        for o in self.task.objects:
            if o.name == name:
                return o
        where = f"{action}: " if action else ""
        raise MotionError(f"{where}object {name!r} is not in the scene "
                          f"(objects: {', '.join(o.name for o in self.task.objects) or 'none'})")

    def robot_groups(self) -> list[LinkRef]:
        """The links that may touch a grasped object: the hand's contact links (fingers, palm) when
        the robot file describes a hand, else the links rigidly attached to the end-effector link."""
        b = self.body
        hand = self.robot.hand
        if hand is not None:
            return [b.link_refs[b.link_index[n]] for n in hand.contact_links if n in b.link_index]
        grp = b.rigid_group(b.link_index[self.ee_link])
        return [b.link_refs[i] for i in grp if b.link_refs[i].owner == "robot"]

    def attach_group(self, name: str) -> list[LinkRef]:
        """The object's links rigidly connected to its attach link (the handle and what it is on)."""
        spec = self.object_spec(name)
        if spec.grasp is None:
            raise MotionError(f"object {name!r} has no grasp")
        body = self.world.body(name) if name in self.world.bodies else self.body
        idx = body.link_index.get(spec.grasp.link)
        if idx is None:
            raise MotionError(f"object {name!r}: attach link {spec.grasp.link!r} is not in its model")
        return [body.link_refs[i] for i in body.rigid_group(idx) if body.link_refs[i].owner == name]

    def allow_grasp(self, name: str):
        """Allow contact between the gripper and the attach link's rigid group of ``name``.

        Returns:
            The allowed-collision list as it was before, for :meth:`restore_acm` if the grasp is
            abandoned.
        """
        saved = self.world.acm.copy()
        self.world.acm.remove_reason("grasp")
        grip = self.robot_groups()
        held = self.attach_group(name)
        for a in grip:
            for b in held:
                self.world.acm.disable(a, b, "grasp")
        self.world.refresh()
        return saved

    def restore_acm(self, saved) -> None:
        """Put back an allowed-collision list saved by :meth:`allow_grasp` (an abandoned grasp)."""
        self.world.acm = saved
        self.world.refresh()

    def undo_pick(self, name: str, q_before, acm_before) -> None:
        """Roll a pick of ``name`` back: detach it if attached, restore the configuration (joints
        still in the chain) and the allowed collisions saved before the pick."""
        if name in self.vkc.attached:
            self.detach(name)
        self.set_q({n: v for n, v in q_before.items() if n in self.vkc.joint_names})
        self.restore_acm(acm_before)

    def state(self) -> RobotState:
        """The current scene state."""
        q = self.vkc.q
        st = RobotState(base=tuple(q[n] for n in self.base_joints),
                        arm={n: q[n] for n in self.arm_joints}, held=self.vkc.attached)
        for o in self.task.objects:
            jv = self.vkc.object_joint_values(o.name)
            if jv:
                st.object_joints[o.name] = jv
            st.object_poses[o.name] = _matrix_pose(self.vkc.object_pose(o.name))
        return st

    def sync_world(self) -> None:
        """Push the VKC's joint values into the world body."""
        self.world.set_q(self.body, self.vkc.q)

    # ------------------------------------------------------------------ chain changes
    def set_q(self, q: Mapping[str, float]) -> None:
        """Set VKC joint values (chain and world)."""
        self.vkc.set_joint_values(q)
        self.sync_world()

    def attach(self, name: str) -> None:
        """Attach ``name`` at its grasp (the achieved relative pose is frozen) and rebuild the chain."""
        spec = self.object_spec(name)
        self.vkc.attach(name, spec.grasp.link, grasp=None)
        self.world.remove(name)
        self._load_vkc_body()

    def detach(self, name: str) -> None:
        """Detach ``name`` (it stays where it is) and rebuild the chain and its world body."""
        done = self.vkc.detach(name)
        self._load_vkc_body()
        for n in done:
            self._load_object_body(n)
        self.world.refresh()

    def vkc_value(self, obj: str, joint: str, value: float) -> tuple[str, float]:
        """VKC joint name and value for an object joint value in the object's own convention."""
        return self.joint_map.to_vkc(obj, joint, value)

    def close(self) -> None:
        """Release the PyBullet client and the temporary files."""
        try:
            self.world.close()
        except Exception:
            pass
        if self._own_dir:
            shutil.rmtree(self.workdir, ignore_errors=True)

    def __enter__(self) -> "MotionSession":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

