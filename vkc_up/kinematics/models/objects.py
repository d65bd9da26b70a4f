"""Object models: cabinet, drawer, door in a wall, stick (tool), cube, table (the authors' object classes).

Every generator takes a ``name`` that prefixes all its link and joint names (so several objects live in
one scene without clashes) and returns an :class:`ObjectModel`: the tree plus what a task spec needs:
its kind, attach link, grasp transform (attach link -> EE frame, xyz + quaternion x, y, z, w, for our
EE ``ur_arm_ee_link`` whose x axis is the approach direction and whose TCP is 0.2 m ahead), movable
joint and named joint values (in the object's own convention: the VKC value is the negative, see
:mod:`vkc_up.kinematics.inversion`).

========  ===========================  ==========================  =====================================
model     attach link                  movable joint               named states (object convention)
========  ===========================  ==========================  =====================================
cabinet   ``<n>_handle_link``          ``<n>_cabinet_door_joint``  closed 0, opened -1.5 (rev. z, [-pi/2, 0])
drawer    ``<n>_handle_link``          ``<n>_base_drawer_joint``   closed 0, opened 0.6 (pri. x, [-0.01, 0.8])
door      ``<n>_handle_link``          ``<n>_door_joint``          closed 0, opened 1.5 (rev. z, [-pi/2, pi/2])
stick     ``<n>_stick_link``           none (tool)                 -
cube      ``<n>_cube_link``            none                        -
table     none                         none                        -
========  ===========================  ==========================  =====================================

Grasp transforms: cabinet, stick and cube use the authors' IROS-2021 attach offsets (made for the
authors' ``ur_arm_ee_link``, a 0.2 m stand-off that puts our TCP on the feature): cabinet (-0.2, 0, 0)
identity; stick (0, -L-0.1, 0), q_wxyz (0.6533, -0.2706, -0.2706, 0.6533); marker/cube (0, 0, 0.2),
q_wxyz (0.7071, 0, 0.7071, 0). The drawer and door offsets exist only in the TRO-era code, for the
Robotiq base frame (z = approach); they are turned to our x-approach EE (``R @ Ry(-pi/2)``) with the
stand-off along the approach set to 0.2 m.

The objects' root link is ``<n>_base_link``; place it with the object's world pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.kinematics.models.parts import LinkBuilder, box_inertia, cylinder_inertia, fixed, prismatic, revolute
from vkc_up.kinematics.tree import KinematicTree

_WOOD = (0.6, 0.45, 0.3, 1.0)
_DOOR = (0.75, 0.6, 0.45, 1.0)
_METAL = (0.8, 0.8, 0.85, 1.0)
_RED = (0.85, 0.2, 0.2, 1.0)
_WALL = (0.85, 0.85, 0.8, 1.0)
_TOP = (0.5, 0.35, 0.25, 1.0)


@dataclass
class ObjectModel:
    """An object's tree and the facts a task spec needs about it.

    Attributes:
        name: the object name (prefix of its link and joint names).
        kind: ``"rigid"``, ``"articulated"``, ``"tool"`` or ``"static"`` (tables).
        tree: the kinematic tree (root ``<name>_base_link``).
        attach_link: the link to grasp (``None`` for static objects).
        grasp_xyz, grasp_quat: attach link -> EE transform (quaternion x, y, z, w).
        joint: the movable joint (articulated objects), else ``None``.
        states: named joint values of ``joint`` in the object's own convention.
    """

    name: str
    kind: str
    tree: KinematicTree
    attach_link: str | None = None
    grasp_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    grasp_quat: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    joint: str | None = None
    states: dict[str, float] = field(default_factory=dict)

    @property
    def grasp(self) -> np.ndarray:
        """The grasp transform as a 4x4 (attach link -> EE)."""
        return se3.pose_to_matrix(self.grasp_xyz, self.grasp_quat)

    @property
    def base_link(self) -> str:
        """The root link."""
        return self.tree.root


def _ry_minus_half_pi(q_xyzw) -> tuple[float, float, float, float]:
    """Turn a grasp for a z-approach EE into one for our x-approach EE: ``R @ Ry(-pi/2)``."""
    R = se3.quat_to_matrix(q_xyzw) @ se3.rpy_to_matrix((0.0, -np.pi / 2, 0.0))
    return tuple(float(v) for v in se3.matrix_to_quat(R))


def _tree(name, links, joints, kind) -> KinematicTree:
    return KinematicTree([lb.build() for lb in links], joints, name=name, source=f"vkc_up.kinematics.models.objects.{kind}({name!r})")


def cabinet(name: str = "cabinet", height: float = 1.9, width: float = 0.8, depth: float = 1.6) -> ObjectModel:
    """A cabinet (BaseCabinet h=1.9, w=0.8, d=1.6) with a revolute door and a handle.

    Frame: origin on the floor at the carcass centre; x = ``width`` (the front face at x = -width/2),
    y = ``depth`` (the door's span), z up. Links: ``<n>_base_link`` (root, no geometry) -> fixed
    ``<n>_body_link`` (bottom 0.08, top 0.02, back, left / right walls) -> fixed ``<n>_shelf_link`` (3
    shelves, an off-path branch); ``<n>_cabinet_door_joint`` (revolute z at (-w/2, d/2, h/2) on the body,
    limits [-pi/2, 0], velocity 5: negative opens outwards) -> ``<n>_door_link`` (pane 0.02 x d x (h-0.08))
    -> fixed ``<n>_knob_link`` (two knobs 0.03 x 0.015 x 0.01) -> fixed ``<n>_handle_link`` (box
    0.01 x 0.015 x 0.14 at (-0.02, 0, -0.065) from the knob link).
    """
    h, w, d = float(height), float(width), float(depth)
    t = 0.02
    body = LinkBuilder(f"{name}_body_link", _WOOD)
    body.box((w, d, 0.08), (0.0, 0.0, 0.04))
    body.box((w, d, t), (0.0, 0.0, h - t / 2))
    body.box((t, d, h - 0.08 - t), (w / 2 - t / 2, 0.0, (h + 0.08 - t) / 2))
    body.box((w - t, t, h - 0.08 - t), (-t / 2, d / 2 - t / 2, (h + 0.08 - t) / 2))
    body.box((w - t, t, h - 0.08 - t), (-t / 2, -d / 2 + t / 2, (h + 0.08 - t) / 2))
    body.mass(30.0, (0.0, 0.0, h / 2), box_inertia(30.0, (w, d, h)))
    shelf = LinkBuilder(f"{name}_shelf_link", _WOOD)
    inner = h - 0.08 - t
    for i in range(1, 4):
        shelf.box((w - 2 * t, d - 2 * t, t), (-t / 2, 0.0, 0.08 + inner * i / 4.0))
    shelf.mass(6.0, (0.0, 0.0, h / 2), box_inertia(6.0, (w, d, 0.5)))
    door = LinkBuilder(f"{name}_door_link", _DOOR)
    door.box((t, d, h - 0.08), (-t / 2, -d / 2, 0.04))
    door.mass(8.0, (-t / 2, -d / 2, 0.04), box_inertia(8.0, (t, d, h - 0.08)))
    knob = LinkBuilder(f"{name}_knob_link", _METAL)
    knob.box((0.03, 0.015, 0.01), (0.0, 0.0, 0.0))
    knob.box((0.03, 0.015, 0.01), (0.0, 0.0, -0.13))
    knob.mass(0.05)
    handle = LinkBuilder(f"{name}_handle_link", _METAL)
    handle.box((0.01, 0.015, 0.14), (0.0, 0.0, 0.0))
    handle.mass(0.1, inertia=box_inertia(0.1, (0.01, 0.015, 0.14)))
    links = [LinkBuilder(f"{name}_base_link"), body, shelf, door, knob, handle]
    joints = [
        fixed(f"{name}_body_joint", f"{name}_base_link", f"{name}_body_link"),
        fixed(f"{name}_shelf_joint", f"{name}_body_link", f"{name}_shelf_link"),
        revolute(f"{name}_cabinet_door_joint", f"{name}_body_link", f"{name}_door_link", (-w / 2, d / 2, h / 2),
                 axis=(0, 0, 1), lower=-np.pi / 2, upper=0.0, velocity=5.0, effort=50.0),
        fixed(f"{name}_knob_joint", f"{name}_door_link", f"{name}_knob_link", (-t - 0.015, -d + 0.1, 0.065)),
        fixed(f"{name}_handle_joint", f"{name}_knob_link", f"{name}_handle_link", (-0.02, 0.0, -0.065)),
    ]
    return ObjectModel(
        name=name, kind="articulated", tree=_tree(name, links, joints, "cabinet"),
        attach_link=f"{name}_handle_link", grasp_xyz=(-0.2, 0.0, 0.0), grasp_quat=(0.0, 0.0, 0.0, 1.0),
        joint=f"{name}_cabinet_door_joint", states={"closed": 0.0, "opened": -1.5},
    )


def drawer(name: str = "drawer") -> ObjectModel:
    """A drawer (BaseDrawer): a 1.0 x 0.6 x 0.3 tray sliding along +x out of a case.

    Frame: origin at the centre of the case (place it on a table with z = table height + 0.18); the
    case is open towards +x (gap 0.01, walls 0.02). ``<n>_base_drawer_joint`` prismatic along x, limits
    [-0.01, 0.8] (positive pulls the drawer out); the handle bar (0.02 x 0.2 x 0.02, with real collision
    geometry, unlike the authors' model) is ``<n>_handle_link`` at +0.57 x on the drawer.
    """
    g, t = 0.01, 0.02
    L, W, H = 1.0, 0.6, 0.3
    case = LinkBuilder(f"{name}_base_link", _WOOD)
    ow, oh = W + 2 * g + 2 * t, H + 2 * g + 2 * t
    case.box((L + g + t, ow, t), (-(g + t) / 2, 0.0, -(H / 2 + g + t / 2)))
    case.box((L + g + t, ow, t), (-(g + t) / 2, 0.0, H / 2 + g + t / 2))
    case.box((L + g + t, t, oh - 2 * t), (-(g + t) / 2, W / 2 + g + t / 2, 0.0))
    case.box((L + g + t, t, oh - 2 * t), (-(g + t) / 2, -(W / 2 + g + t / 2), 0.0))
    case.box((t, W + 2 * g, H + 2 * g), (-(L / 2 + g + t / 2), 0.0, 0.0))
    case.mass(15.0, inertia=box_inertia(15.0, (L, ow, oh)))
    tray = LinkBuilder(f"{name}_drawer_link", _DOOR)
    tray.box((L, W, t), (0.0, 0.0, -H / 2 + t / 2))
    tray.box((t, W, H), (L / 2 - t / 2, 0.0, 0.0))
    tray.box((t, W, H - t), (-L / 2 + t / 2, 0.0, t / 2))
    tray.box((L - 2 * t, t, H - t), (0.0, W / 2 - t / 2, t / 2))
    tray.box((L - 2 * t, t, H - t), (0.0, -W / 2 + t / 2, t / 2))
    tray.mass(5.0, inertia=box_inertia(5.0, (L, W, H)))
    handle = LinkBuilder(f"{name}_handle_link", _METAL)
    handle.box((0.02, 0.2, 0.02), (0.0, 0.0, 0.0))
    handle.box((0.06, 0.02, 0.02), (-0.04, 0.09, 0.0))
    handle.box((0.06, 0.02, 0.02), (-0.04, -0.09, 0.0))
    handle.mass(0.2, inertia=box_inertia(0.2, (0.02, 0.2, 0.02)))
    links = [case, tray, handle]
    joints = [
        prismatic(f"{name}_base_drawer_joint", f"{name}_base_link", f"{name}_drawer_link", axis=(1, 0, 0),
                  lower=-0.01, upper=0.8, velocity=1.0, effort=50.0),
        fixed(f"{name}_handle_joint", f"{name}_drawer_link", f"{name}_handle_link", (0.57, 0.0, 0.0)),
    ]
    return ObjectModel(
        name=name, kind="articulated", tree=_tree(name, links, joints, "drawer"),
        attach_link=f"{name}_handle_link", grasp_xyz=(0.2, 0.0, 0.0),
        grasp_quat=_ry_minus_half_pi(se3.wxyz_to_xyzw((0.5, 0.5, -0.5, -0.5))),
        joint=f"{name}_base_drawer_joint", states={"closed": 0.0, "opened": 0.6},
    )


def door(name: str = "door", width: float = 1.3, side: str = "right", wall_length: float = 1.0) -> ObjectModel:
    """A hinged door (BaseDoor width 1.3) in a wall.

    Frame: origin on the floor at the centre of the opening (as the authors place ``door_north`` at
    the middle of its 1.1 m gap), the opening spans y in [-W/2, W/2], the wall plane is x = 0.
    ``<n>_door_joint`` revolute z at the hinge (0, m W/2, 0) (m = +1 right door, -1 left), limits
    [-pi/2, pi/2], damping 100 (positive pushes the door towards +x); pane 0.05 x W x 2.06 centred in
    the opening; a post 0.1 x 0.15 x 2.06 beside the hinge; wall segments of thickness 0.1 and length
    ``wall_length`` on both sides plus a lintel to 2.36 m (``wall_length=0``: only the post, for
    scenes that model their own walls). ``<n>_handle_link`` at (-0.125, m(-W+0.08), 0.95) from the
    hinge: a lever (cylinder r 0.013, length 0.10, along y) on a stem to the pane.
    """
    if side not in ("right", "left"):
        raise ValueError(f"door side must be 'right' or 'left', got {side!r}")
    m = 1.0 if side == "right" else -1.0
    W, Hd = float(width), 2.06
    wl = float(wall_length)
    base = LinkBuilder(f"{name}_base_link", _WALL)
    base.box((0.1, 0.15, Hd), (0.0, m * (W / 2 + 0.075), Hd / 2))
    if wl > 0:
        base.box((0.1, wl, Hd + 0.3), (0.0, m * (W / 2 + 0.15 + wl / 2), (Hd + 0.3) / 2))
        base.box((0.1, wl, Hd + 0.3), (0.0, -m * (W / 2 + wl / 2), (Hd + 0.3) / 2))
        base.box((0.1, W + 0.15, 0.3), (0.0, m * 0.075, Hd + 0.15))
    base.mass(100.0, (0.0, 0.0, Hd / 2), box_inertia(100.0, (0.1, W + 2 * wl + 0.15, Hd)))
    pane = LinkBuilder(f"{name}_door_link", _DOOR)
    pane.box((0.05, W - 0.01, Hd - 0.01), (0.0, -m * W / 2, Hd / 2))
    pane.mass(20.0, (0.0, -m * W / 2, Hd / 2), box_inertia(20.0, (0.05, W, Hd)))
    handle = LinkBuilder(f"{name}_handle_link", _METAL)
    handle.cylinder(0.013, 0.10, (0.0, m * 0.05, 0.0), (np.pi / 2, 0.0, 0.0))
    handle.cylinder(0.01, 0.1, (0.05, 0.0, 0.0), (0.0, np.pi / 2, 0.0))
    handle.mass(0.3, inertia=cylinder_inertia(0.3, 0.013, 0.1))
    links = [base, pane, handle]
    joints = [
        revolute(f"{name}_door_joint", f"{name}_base_link", f"{name}_door_link", (0.0, m * W / 2, 0.0), axis=(0, 0, 1),
                 lower=-np.pi / 2, upper=np.pi / 2, velocity=1.0, effort=50.0, damping=100.0),
        fixed(f"{name}_handle_joint", f"{name}_door_link", f"{name}_handle_link", (-0.125, m * (-W + 0.08), 0.95)),
    ]
    return ObjectModel(
        name=name, kind="articulated", tree=_tree(name, links, joints, "door"),
        attach_link=f"{name}_handle_link", grasp_xyz=(-0.2, m * 0.05, 0.0),
        grasp_quat=_ry_minus_half_pi(se3.wxyz_to_xyzw((0.5, 0.5, 0.5, 0.5))),
        joint=f"{name}_door_joint", states={"closed": 0.0, "opened": 1.5},
    )


def stick(name: str = "stick", length: float = 0.5, thickness: float = 0.1) -> ObjectModel:
    """A stick (BaseStick; the arena uses L = 0.5, t = 0.1): box t x L x t along -y of ``<n>_stick_link``.

    ``<n>_base_link`` (root) -> fixed (0, 0, t/2) -> ``<n>_stick_link`` carrying the box centred at
    (0, -L/2, 0). Grasp near the far end: (0, -L-0.1, 0), q_wxyz (0.6533, -0.2706, -0.2706, 0.6533).
    A thinner stick fits a narrower hand (:func:`vkc_up.robots.layout.arena_layout`).
    """
    L, t = float(length), float(thickness)
    base = LinkBuilder(f"{name}_base_link")
    s = LinkBuilder(f"{name}_stick_link", _TOP)
    s.box((t, L, t), (0.0, -L / 2, 0.0))
    s.mass(0.5, (0.0, -L / 2, 0.0), box_inertia(0.5, (t, L, t)))
    joints = [fixed(f"{name}_stick_joint", f"{name}_base_link", f"{name}_stick_link", (0.0, 0.0, t / 2))]
    return ObjectModel(
        name=name, kind="tool", tree=_tree(name, [base, s], joints, "stick"),
        attach_link=f"{name}_stick_link", grasp_xyz=(0.0, -L - 0.1, 0.0),
        grasp_quat=se3.wxyz_to_xyzw((0.6533, -0.2706, -0.2706, 0.6533)),
    )


def cube(name: str = "cube", size: float = 0.08, mass: float = 0.2) -> ObjectModel:
    """A cube (the authors' BaseMarker, but with collision geometry): box ``size``^3 on ``<n>_cube_link``.

    ``<n>_base_link`` (root) -> fixed -> ``<n>_cube_link`` at the same origin, the box centred on it
    (place the base at z = size/2 to stand it on the floor). Grasp from above: (0, 0, 0.2),
    q_wxyz (0.7071, 0, 0.7071, 0) (EE x pointing down, TCP at the cube's centre).
    """
    s = float(size)
    base = LinkBuilder(f"{name}_base_link")
    c = LinkBuilder(f"{name}_cube_link", _RED)
    c.box((s, s, s))
    c.mass(float(mass), inertia=box_inertia(float(mass), (s, s, s)))
    joints = [fixed(f"{name}_cube_joint", f"{name}_base_link", f"{name}_cube_link")]
    return ObjectModel(
        name=name, kind="rigid", tree=_tree(name, [base, c], joints, "cube"),
        attach_link=f"{name}_cube_link", grasp_xyz=(0.0, 0.0, 0.2),
        grasp_quat=se3.wxyz_to_xyzw((0.7071, 0.0, 0.7071, 0.0)),
    )


def table(name: str = "table", height: float = 0.8, width: float = 3.0, depth: float = 1.6) -> ObjectModel:
    """A table (BaseTable h, w, d): top 0.04 thick with its upper face at ``height``, four 0.1 x 0.1 legs.

    Frame: origin on the floor under the top's centre; ``width`` along x, ``depth`` along y. One link
    ``<n>_base_link``; static (no attach link).
    """
    h, w, d = float(height), float(width), float(depth)
    top = LinkBuilder(f"{name}_base_link", _TOP)
    top.box((w, d, 0.04), (0.0, 0.0, h - 0.02))
    for sx in (-1, 1):
        for sy in (-1, 1):
            top.box((0.1, 0.1, h - 0.04), (sx * (w / 2 - 0.05), sy * (d / 2 - 0.05), (h - 0.04) / 2))
    top.mass(20.0, (0.0, 0.0, h - 0.02), box_inertia(20.0, (w, d, 0.04)))
    return ObjectModel(name=name, kind="static", tree=_tree(name, [top], [], "table"))
