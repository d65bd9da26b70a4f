"""The geometric side of one task: the VKC, the PyBullet world built from a task spec, and its state.

A :class:`MotionSession` owns

* a :class:`~vkc_up.kinematics.vkc.VirtualKinematicChain` (robot on its virtual base; every task
  object registered with its pose and joint values) - the source of truth for joint values;
* a :class:`~vkc_up.motion.world.World` with one body ``"vkc"`` (the chain exported as one URDF:
  robot plus attached objects), one body per object not attached, and the static obstacles, kept
  equal to the chain by :class:`~vkc_up.motion.scene_bodies.SceneBodies` (each distinct chain
  loaded once per world: a place takes back the parked body of the chain it returns to);
* the allowed-collision list derived once from the scene at its start state (static touching
  pairs, always-colliding robot pairs) plus the kinematic pairs recomputed whenever the chain
  changes (attach / detach), plus the *grasp* pairs (gripper vs the attach link's rigid group of the
  object being picked, kept after release so the robot may leave the handle).

It knows nothing of PDDL: :mod:`vkc_up.motion.actions` maps plan actions onto it.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Mapping

import numpy as np

from vkc_up.errors import KinematicsError, MotionError, UrdfError
from vkc_up.motion.acm import LinkRef
from vkc_up.motion.acm_derivation import tolerate_joint_sweep
from vkc_up.motion.grasp_candidates import handle_grasps
from vkc_up.motion.results import RobotState
from vkc_up.motion.scene_bodies import VKC_BODY, SceneBodies, matrix_pose
from vkc_up.motion.self_collision import disable_robot_pairs
from vkc_up.motion.world import Body, World, WorldOptions
from vkc_up.termination import signals_deferred

__all__ = ["VKC_BODY", "MotionSession"]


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


class MotionSession:
    """World + VKC of one task spec (see the module docstring).

    Args:
        task: the :class:`~vkc_up.scene.TaskSpec`.
        world_options: options of the PyBullet world.
        base: override of the robot's start base pose ``(x, y, yaw)``.
        arm: override of the start arm joint values (default: the spec's, else the robot's home).
        workdir: folder for the exported URDFs (default: a temporary folder removed by :meth:`close`).
        rng: generator for the derivation of always-colliding pairs.
        robot: the task's :class:`~vkc_up.robots.RobotDescription`, when the caller resolved it
            already (default: resolved from ``task.robot``).

    Raises:
        MotionError: an object model or obstacle cannot be built or loaded.
    """

    def __init__(self, task, *, world_options: WorldOptions | None = None,
                 base: tuple[float, float, float] | None = None,
                 arm: Mapping[str, float] | None = None, workdir: str | Path | None = None,
                 rng: np.random.Generator | None = None, robot=None) -> None:
        from vkc_up.kinematics.vkc import VIRTUAL_BASE_JOINTS

        self.task = task
        self._own_dir = False  # the temporary folder is made after the checks, so none can leak it
        self.robot = robot if robot is not None else _task_robot(task)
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
        self.grasp_group: dict[str, list[LinkRef]] = {}
        try:
            # made and recorded as one step, inside the try: a signal in between would leave the folder
            with signals_deferred():
                self.workdir = Path(tempfile.mkdtemp(prefix="vkc_motion_")) if workdir is None else Path(workdir)
            self.workdir.mkdir(parents=True, exist_ok=True)
            self.world = World(world_options)
            self.bodies = SceneBodies(self.world, self.workdir)
            for obj in task.objects:
                self._register_object(obj)
            for ob in task.obstacles:
                self._add_obstacle(ob)
            self._load_vkc_body()
            for obj in task.objects:
                self.bodies.load_object(self.vkc, obj.name)
            # handles held as this robot's hand holds a bar (a hook for a hand that wraps); every
            # planner of the session reads the grasp from here
            self.task = replace(task, objects=tuple(handle_grasps(self)))
            disable_robot_pairs(self.world, VKC_BODY, self.robot)
            self.world.derive_acm(robot=VKC_BODY, rng=rng or np.random.default_rng(0))
            for obj in task.objects:
                if obj.kind == "articulated" and obj.joint:
                    tolerate_joint_sweep(self.world, obj.name, obj.joint, skip=(VKC_BODY,))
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

        self.bodies.add_obstacle(ob.name, scene_tree(ob.model, ob.name, ob.params), xyz, quat)

    def _load_vkc_body(self) -> None:
        """Make the world's VKC body the chain as it is now (see :class:`SceneBodies`)."""
        self.bodies.load_chain(self.vkc)
        self.joint_map = self.bodies.joint_map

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

    def undo_pick(self, name: str, q_before, acm_before, pose_before=None) -> None:
        """Roll a pick of ``name`` back: detach it if attached, put it back at ``pose_before`` (its
        root's pose before the pick, a 4x4 matrix: a pick ends lifting it), restore the
        configuration (joints still in the chain) and the allowed collisions saved before the pick."""
        if name in self.vkc.attached:
            self.detach(name)
        if pose_before is not None and name in self.vkc.objects:
            self.vkc.set_object_state(name, pose=pose_before)
            self.bodies.load_object(self.vkc, name)
            self.world.refresh()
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
            st.object_poses[o.name] = matrix_pose(self.vkc.object_pose(o.name))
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
            self.bodies.load_object(self.vkc, n)
        self.world.refresh()

    def vkc_value(self, obj: str, joint: str, value: float) -> tuple[str, float]:
        """VKC joint name and value for an object joint value in the object's own convention."""
        return self.joint_map.to_vkc(obj, joint, value)

    def close(self) -> None:
        """Release the PyBullet client and the temporary files."""
        # a signal arriving while a run closes its session (a short demo ends just as it comes) is
        # acted on after the folder is gone, not in the middle, which would leave the folder behind
        with signals_deferred():
            try:
                self.world.close()
            except Exception:
                pass
            workdir = getattr(self, "workdir", None)
            if self._own_dir and workdir is not None:
                shutil.rmtree(workdir, ignore_errors=True)

    def __enter__(self) -> "MotionSession":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

