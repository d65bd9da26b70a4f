"""Grasp candidates: the grasps a pick tries, in order, from the object's geometry and the hand's.

For a cube (model ``cube``) standing on a support, with a hand described by the robot file:

* **top grasps**, the approach straight down, one for each turn of the closing axis about the
  cube's vertical symmetry axis (four quarter turns), and **side grasps**, the approach along each
  horizontal face normal with the closing axis horizontal or vertical;
* each at the cube's centre, raised just enough that the open hand's box (its contact links' box in
  the tool frame, :func:`~vkc_up.robots.hand_geometry.hand_extent`) stays :data:`CLEARANCE` above
  the support: a top grasp may rise until the fingertips reach the cube's mid-height (a hand with
  long fingers grasps with their tips), a side grasp only while the TCP stays on the cube;
* kept only when the cube fits the hand's opening with :data:`CLEARANCE` / 2 to spare each side.

The task's own grasp comes first when it puts the TCP on the cube (raised the same way when it
would put the hand into the support; a grasp written for a tool's tip does not), then the top grasps, the turn nearest the task's first, then the side grasps. Objects of
other models, robots without a described hand, and a grasp the task pins (``pin: true``) keep the
task's grasp alone. A grasp made
through a tool (a cube fetched with the stick) is the tool's: it is not a candidate of the hand.

A **handle** (an articulated object's grasp, written as parallel grippers take a bar: the approach
into what the bar is mounted on, the closing axis across the bar) is held the way the hand holds a
bar. A hand that :func:`wraps` (its open fingers reach past the TCP further than half its opening:
TIAGo's Hey5, 9.5 cm, 8 cm open) takes the task's grasp turned a quarter about the bar, a *hook*
(:func:`hook_frame`): the fingers along the mount, the palm on the bar's outer side, the closing axis
into the mount, so the fingers curl round the bar where the task's grasp would stub them on the drawer
front 7 cm behind it. The session holds its task with these grasps (:func:`handle_grasps`), so the
look-ahead, the base sampling, the stages and the closed chain all take the same one. Pinch grippers
(the Panda's, the PR2's: pads within 1.5 cm of the TCP) keep the task's grasp.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.robots.hand_geometry import hand_extent
from vkc_up.scene import Pose
from vkc_up.scene.spec import Grasp

#: How far (m) the open hand stays above the support, and the spare opening around the object.
CLEARANCE = 0.01
#: The most candidates a pick tries (each spends part of the action's budget on IK).
MAX_CANDIDATES = 4

_AXES = [np.array(v, dtype=float) for v in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))]


def _frame(a: np.ndarray, c: np.ndarray, origin: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = a, c, np.cross(a, c), origin
    return T


def _raised(T: np.ndarray, corners: np.ndarray, up: np.ndarray, half: float, forward: float) -> np.ndarray | None:
    """``T`` (a tool frame in the cube's link) raised so the hand clears the support plane, or None
    when the raise takes the grasp off the cube."""
    lowest = float(np.min((corners @ T[:3, :3].T + T[:3, 3]) @ up))
    shift = max(0.0, CLEARANCE - half - lowest)
    top = float(T[:3, 0] @ -up) > 0.5
    if shift > (forward if top else half - CLEARANCE) + 1e-9:
        return None
    out = T.copy()
    out[:3, 3] = T[:3, 3] + up * shift
    return out


def cube_tool_frames(R_world_link: np.ndarray, size: float, extent, width: float,
                     first: np.ndarray | None = None) -> list[np.ndarray]:
    """Canonical tool frames (x approach, y closing) in the cube's link for a cube of edge ``size``
    whose link has the world rotation ``R_world_link``: ``first`` (the task's, raised), then the
    top grasps (nearest ``first``'s closing first), then the side grasps."""
    if size > width - CLEARANCE:
        return []
    up = np.asarray(R_world_link, dtype=float).T @ np.array([0.0, 0.0, 1.0])
    corners = extent.corners
    half = size / 2.0
    out: list[np.ndarray] = []
    if first is not None and np.max(np.abs(first[:3, 3])) <= half + 1e-9:  # a TCP on the cube
        T = _raised(first, corners, up, half, extent.forward)
        if T is not None:
            out.append(T)
    tops, sides = [], []
    for a in _AXES:
        if a @ up > 0.5:  # from below, through the support
            continue
        for c in _AXES:
            if abs(a @ c) > 0.5:
                continue
            T = _raised(_frame(a, c, np.zeros(3)), corners, up, half, extent.forward)
            if T is not None:
                (tops if a @ -up > 0.5 else sides).append(T)
    if first is not None:
        tops.sort(key=lambda T: -float(T[:3, 1] @ first[:3, 1]))
    return out + tops + sides


def grasp_candidates(session, obj) -> list[Grasp]:
    """The grasps of ``obj`` a pick tries, in order (see the module docstring); at least the task's."""
    robot = session.robot
    if obj.grasp is None or obj.grasp.pin or obj.model != "cube" or robot.hand is None or session.vkc.attached:
        return [obj.grasp] if obj.grasp is not None else []
    extent = hand_extent(robot)
    if extent is None:
        return [obj.grasp]
    frames = cube_tool_frames(_link_rotation(session, obj), float(obj.params.get("size", 0.08)), extent,
                              robot.hand.width, first=_tool_frame(robot, obj.grasp))
    return [_grasp_at(robot, obj.grasp.link, T) for T in frames[:MAX_CANDIDATES]] or [obj.grasp]


def _link_rotation(session, obj) -> np.ndarray:
    """The world rotation (3 x 3) of ``obj``'s attach link now."""
    body = session.world.body(obj.name) if obj.name in session.world.bodies else session.body
    _, quat = session.world.link_pose(body, obj.grasp.link)
    return se3.pose_to_matrix((0.0, 0.0, 0.0), quat)[:3, :3]


def _tool_frame(robot, grasp: Grasp) -> np.ndarray:
    """The canonical tool frame (x approach, y closing) in the attach link of ``grasp``."""
    return robot.tool.tool_pose(se3.pose_to_matrix(grasp.pose.xyz, grasp.pose.quat))


def _grasp_at(robot, link: str, T: np.ndarray) -> Grasp:
    """The grasp of ``link`` that puts ``robot``'s tool frame at ``T`` (in the link)."""
    xyz, q = se3.matrix_to_pose(robot.tool.ee_grasp(T))
    return Grasp(link, Pose(tuple(map(float, xyz)), tuple(map(float, q))))


def wraps(extent, width: float) -> bool:
    """Whether a hand with the open extent ``extent`` and opening ``width`` holds a bar by wrapping its
    fingers round it rather than pinching it between pads at the TCP."""
    return extent.forward > width / 2.0


def hook_frame(T: np.ndarray, up: np.ndarray) -> np.ndarray:
    """A handle's tool frame ``T`` (in its link) turned a quarter about the bar (``T``'s z, the cross
    of approach and closing), the TCP kept on the bar: the approach along ``T``'s closing axis, in
    the sense nearer ``up`` (world up in the link: the wrist below a handle, as one reaches a handle
    at waist height; a vertical bar keeps the task's sense), the closing axis ``T``'s approach."""
    a0, c0 = T[:3, 0], T[:3, 1]
    a = c0 if float(c0 @ up) >= -1e-6 else -c0
    return _frame(a, a0, T[:3, 3])


def handle_grasps(session) -> list:
    """The session task's objects with each handle's grasp as the session's hand holds it (the module
    docstring): hooked for a hand that wraps, else as written; pinned grasps as written."""
    robot = session.robot
    extent = hand_extent(robot) if robot.hand is not None else None
    if extent is None or not wraps(extent, robot.hand.width):
        return list(session.task.objects)
    out = []
    for obj in session.task.objects:
        if obj.kind != "articulated" or obj.grasp is None or obj.grasp.pin:
            out.append(obj)
            continue
        up = _link_rotation(session, obj).T @ np.array([0.0, 0.0, 1.0])
        out.append(replace(obj, grasp=_grasp_at(robot, obj.grasp.link, hook_frame(_tool_frame(robot, obj.grasp), up))))
    return out


def with_grasp(obj, grasp: Grasp):
    """``obj`` with ``grasp`` as its grasp (a candidate tried by a pick)."""
    return obj if grasp == obj.grasp else replace(obj, grasp=grasp)
