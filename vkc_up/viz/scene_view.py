"""Framing and filming a task's scene: bounds, an automatic camera, a floor, frames along a trajectory.

:class:`TaskFilm` renders the world of a :class:`~vkc_up.motion.session.MotionSession` into an
:class:`~vkc_up.viz.animation.AnimationRecorder`: frames along each timed trajectory, captioned with
the current action, from a camera that frames the whole scene and may drift toward the gripper.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from vkc_up.viz.animation import AnimationRecorder, CameraOptions

if TYPE_CHECKING:
    import os
    from pathlib import Path

    from vkc_up.motion.session import MotionSession
    from vkc_up.scene import TaskSpec
    from vkc_up.timing import Trajectory


def scene_bounds(task: TaskSpec) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned (xy) bounds of the obstacles, objects, places and robot start of a task."""
    pts = [(task.robot.base.x, task.robot.base.y)]
    for ob in task.obstacles:
        x, y = ob.pose.xyz[0], ob.pose.xyz[1]
        if ob.box is not None:
            hx, hy = ob.box[0] / 2, ob.box[1] / 2
        else:
            hx = float(ob.params.get("width", 1.0)) / 2
            hy = float(ob.params.get("depth", 1.0)) / 2
        r = math.hypot(hx, hy)
        pts += [(x - r, y - r), (x + r, y + r)]
    for o in task.objects:
        if o.pose is not None:
            pts.append(tuple(o.pose.xyz[:2]))
    for p in task.places:
        pts.append(tuple(p.pose.xyz[:2]))
    a = np.asarray(pts, float)
    return a.min(axis=0), a.max(axis=0)


def auto_camera(task: TaskSpec, width: int = 480, height: int = 360, yaw: float = 150.0,
                pitch: float = -45.0) -> CameraOptions:
    """A camera that frames the whole scene: looking at the centre of its bounds, 45 degrees down,
    from the (+x, +y) side by default (PyBullet yaw 150: in the arena this looks past the cabinet's
    open front and sees under the far table from behind), far enough for the larger side to fit
    the field of view (walls of a room may be cut)."""
    lo, hi = scene_bounds(task)
    c = (lo + hi) / 2
    extent = float(max(hi - lo))
    extent = min(extent, 12.0)
    dist = max(4.5, 0.55 * extent / math.tan(math.radians(30.0)) * 0.9)
    return CameraOptions(width=width, height=height, target=(float(c[0]), float(c[1]), 0.3),
                         distance=dist, yaw=yaw, pitch=pitch)


def add_floor(client_id: int, task: TaskSpec) -> int:
    """Add a visual-only floor under the task's scene to a PyBullet client; returns its body id.

    It has no collision shape, so the world's collision checks never see it: it only gives the
    rendered frames a ground to read heights and shadows against.
    """
    import pybullet as pb

    lo, hi = scene_bounds(task)
    c = (lo + hi) / 2
    half = [float((hi - lo)[0]) / 2 + 3, float((hi - lo)[1]) / 2 + 3, 0.005]
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.82, 0.82, 0.78, 1],
                               physicsClientId=client_id)
    return pb.createMultiBody(baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=vis,
                              basePosition=[float(c[0]), float(c[1]), -0.006], physicsClientId=client_id)


#: Yaw offsets (degrees) the following camera tries, nearest first, when walls hide the robot.
YAW_STEPS = (0, 30, -30, 60, -60, 90, -90, 120, -120, 150, -150, 180)

#: Most the following camera turns between two frames, degrees (it swings, never jumps).
MAX_TURN = 25.0


def camera_eye(client_id: int, camera: CameraOptions) -> np.ndarray:
    """World position of the camera's eye (from PyBullet's own view matrix, so the conventions agree)."""
    import pybullet as pb

    view = pb.computeViewMatrixFromYawPitchRoll(list(camera.target), camera.distance, camera.yaw,
                                                camera.pitch, 0.0, 2, physicsClientId=client_id)
    m = np.asarray(view, float).reshape(4, 4).T  # column-major -> rows
    return -m[:3, :3].T @ m[:3, 3]


def hidden(client_id: int, eye: np.ndarray, points: np.ndarray, robot_uid: int) -> np.ndarray:
    """For each point, whether the straight line from ``eye`` to it first meets a body other than
    the robot (``robot_uid``); visual-only bodies (the floor) have no collision shape and never hide."""
    import pybullet as pb

    hits = pb.rayTestBatch([list(map(float, eye))] * len(points), [list(map(float, p)) for p in points],
                           physicsClientId=client_id)
    return np.array([h[0] not in (-1, robot_uid) and h[2] < 0.97 for h in hits], bool)


def path_frames(q: np.ndarray, n: int) -> np.ndarray:
    """``n`` configurations (n, dof) evenly spaced in arc length along the sampled path ``q``
    (M, dof), its first and last sample included (evenly in samples if the path does not move)."""
    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(step)])
    if s[-1] <= 0:
        return q[np.linspace(0, len(q) - 1, n).round().astype(int)]
    want = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(want, s, q[:, j]) for j in range(q.shape[1])], axis=1)


class TaskFilm:
    """Captioned frames of a task's world for one animation.

    Building it adds the floor (:func:`add_floor`) to the world. With ``camera=None`` the camera
    frames the whole scene (:func:`auto_camera`), its look-at point moves ``follow`` of the way
    from the scene's centre toward the robot (midway between its base and its end effector), and
    when a wall or a cabinet stands between the camera and the robot it swings about the look-at
    point to the nearest yaw that sees it (:data:`YAW_STEPS`; at most :data:`MAX_TURN` per frame
    where that turn already sees it, else at once), so the robot is never hidden; the look-at point
    is smoothed between frames.

    Args:
        session: whose world is rendered; its robot body is read at every frame, because the
            session rebuilds it when the chain changes at a pick or place.
        task: the task whose scene is filmed (for the automatic camera and the floor).
        camera: a fixed camera, or None for the automatic one.
        width, height: image size of the automatic camera, pixels.
        follow: see above (0 = fixed overview, 1 = follows the robot); ignored with a fixed camera.
        frame_dt: trajectory time between two frames of :meth:`trajectory`, s.
        max_frames: most frames :meth:`trajectory` renders of one trajectory.
        hold_frames: frames repeated at the end of each trajectory.
    """

    def __init__(self, session: MotionSession, task: TaskSpec, *,
                 camera: CameraOptions | None = None, width: int = 480, height: int = 360,
                 follow: float = 0.8, frame_dt: float = 0.75, max_frames: int = 14,
                 hold_frames: int = 2) -> None:
        self.session = session
        self.follow = follow if camera is None else 0.0
        self.frame_dt, self.max_frames, self.hold_frames = frame_dt, max_frames, hold_frames
        cam = camera or auto_camera(task, width, height)
        add_floor(session.world.cid, task)
        self.recorder = AnimationRecorder(session.world.cid, cam)
        self._centre = np.asarray(cam.target, float)
        self._target: np.ndarray | None = None
        self._pictured: np.ndarray | None = None  # the robot's points (_robot_points) at the last render

    @property
    def frames(self) -> list[np.ndarray]:
        """The frames captured so far."""
        return self.recorder.frames

    def _robot_points(self) -> np.ndarray:
        """The end effector and the base (0.3 m up) of the robot, world frame."""
        s = self.session
        ee, _ = s.world.link_pose(s.body, s.ee_link)
        q = s.world.get_q(s.body, s.base_joints[:2])  # the world's: a trajectory drives it alone
        return np.array([ee, (q[s.base_joints[0]], q[s.base_joints[1]], 0.3)], float)

    def _aim(self) -> None:
        """Move the look-at point toward the robot and swing the yaw until the robot is in sight."""
        s, cam = self.session, self.recorder.camera
        pts = self._robot_points()
        want = (1 - self.follow) * self._centre + self.follow * pts.mean(axis=0)
        prev = self._target if self._target is not None else want
        tgt = prev + 0.5 * (want - prev)  # smoothed: no jumps between actions
        self._target = tgt
        cam.target = (float(tgt[0]), float(tgt[1]), 0.4)
        uid, cid = s.body.uid, s.world.cid
        def clear(yaw: float) -> bool:
            return not hidden(cid, camera_eye(cid, dataclasses.replace(cam, yaw=yaw)), pts, uid).any()

        for step in YAW_STEPS:
            if clear(cam.yaw + step):
                turn = float(np.clip(step, -MAX_TURN, MAX_TURN))  # a swing, unless it would still hide
                cam.yaw += turn if clear(cam.yaw + turn) else step
                return

    def capture(self, caption: str, n: int = 1) -> None:
        """Render the world as it is now, ``n`` times (the copies hold the picture still)."""
        if self.follow > 0:
            self._aim()
        self.recorder.capture(caption)
        self._pictured = self._robot_points()
        for _ in range(n - 1):
            self.recorder.frames.append(self.recorder.frames[-1])

    def trajectory(self, traj: Trajectory, caption: str) -> None:
        """Frames along a timed trajectory of the robot body (one per ``frame_dt`` s of its
        duration, at most ``max_frames``), then ``hold_frames`` of its end. Leaves the body at the
        last sample. Where it starts as the last frame rendered showed the robot (the previous
        action's end), that picture is reused under the new caption instead of rendered again.

        The frames are spaced evenly along the path (joint-space arc length), not in time: a
        time-optimal trajectory spends much of its time accelerating and braking near its ends,
        where frames even in time would show the same picture."""
        n = int(min(self.max_frames, max(2, math.ceil(traj.duration / self.frame_dt))))
        q = path_frames(np.asarray(traj.q, float), n)
        s = self.session
        names = list(traj.joint_names)
        for k, row in enumerate(q):
            s.world.set_q_array(s.body, names, row)
            if k == 0 and self._unmoved() and self.recorder.recaption(caption):
                continue  # its start is the picture on screen (the previous action's end)
            self.capture(caption)
        # the end is the last frame rendered (path_frames ends on the last sample): held, not re-rendered
        self.recorder.frames.extend([self.recorder.frames[-1]] * self.hold_frames)

    def _unmoved(self) -> bool:
        """Whether the robot's end effector and base are where they were at the last frame rendered."""
        return self._pictured is not None and bool(
            np.allclose(self._robot_points(), self._pictured, rtol=0.0, atol=1e-9))

    def write(self, path: str | os.PathLike, fps: float = 10.0) -> Path:
        """Write the animation (``.gif`` or ``.mp4``); returns the path."""
        return self.recorder.write(path, fps=fps)
