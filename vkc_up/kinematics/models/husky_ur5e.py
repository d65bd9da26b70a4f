"""The paper's robot: a Husky-class mobile base carrying a UR5e arm and a simple parallel gripper.

Written to ``urdf/husky_ur5e.urdf`` by ``python -m vkc_up.kinematics.models``.

Frames and names (what the motion side codes against):

* root link ``base_footprint`` on the ground (z = 0); the virtual planar base of a
  :class:`~vkc_up.kinematics.vkc.VirtualKinematicChain` moves this link, so the base pose
  ``(x, y, yaw)`` is the pose of ``base_footprint``.
* ``base_link`` 0.13 m above the ground (the authors' world-joint z); Husky body 0.9874 x 0.5709 x
  0.2475 m (visual); wheels (r 0.1651, 0.1143 wide, centres at x +-0.256, y +-0.2854) are visual only,
  on fixed joints. The base's collision geometry is chosen by ``collision``:

  - ``"cylinder"`` (default): one cylinder r 0.5, length 0.3, 0.05 m above ``base_link`` (the
    authors' model, so results compare with theirs);
  - ``"box"``: the envelope of the body and the wheels, a box :data:`BOX_FOOTPRINT` = 0.9874 x 0.6851
    x 0.3 m at the same height (length of the body; width to the wheels' outer faces, 2 x (0.2854 +
    0.1143 / 2); height of the cylinder). The cylinder's 1.0 m diameter is wider than a 1.1 m doorway
    allows with a door pane swinging in it (the door task, :func:`vkc_up.scene.generators.door`,
    measures this); the box is the real robot's outline, 0.31 m narrower. Written as
    ``urdf/husky_ur5e_box.urdf``.
* ``top_plate_link`` at (0.0812, 0, 0.225) from ``base_link``; ``arm_mount_joint`` to
  ``ur_arm_base_link`` at (-0.08122, 0, 0), rpy (0, 0, pi) (the authors' Husky arm mount);
  ``ur_arm_base`` is the UR controller's base frame (rpy (0, 0, -pi) from ``ur_arm_base_link``,
  the ROS-Industrial convention), so the arm's joint angles mean what they mean on the robot.
* Arm joints (:data:`ARM_JOINTS`): ``ur_arm_shoulder_pan_joint``, ``ur_arm_shoulder_lift_joint``,
  ``ur_arm_elbow_joint``, ``ur_arm_wrist_1_joint``, ``ur_arm_wrist_2_joint``,
  ``ur_arm_wrist_3_joint``: standard DH with the published UR5e parameters d1 0.1625, a2 -0.425,
  a3 -0.3922, d4 0.1333, d5 0.0997, d6 0.0996, alpha (pi/2, 0, 0, pi/2, -pi/2, 0); each link frame is
  DH frame i-1 rotated by theta_i, so joint i+1's origin is Tz(d_i) Tx(a_i) Rx(alpha_i).
  Limits [-pi, pi]; velocity 3.14 rad/s (effort 150) for the first three, 6.28 rad/s (effort 28)
  for the wrists (the UR5e description's defaults with ``joint_limited``, as the authors use it).
* ``ur_arm_flange`` (= UR ``tool0``: z out of the flange) and the end-effector
  :data:`EE_LINK` = ``ur_arm_ee_link``: the authors' ``ee_link`` convention, **x axis out of the
  flange** (approach direction), y and z spanning the flange. Grasp transforms (attach link ->
  EE) are expressed for this frame.
* Gripper (all fixed): ``gripper_base_link`` (palm 0.06 deep), ``gripper_left_finger_link`` /
  ``gripper_right_finger_link`` (fingers reach 0.21 m ahead of the EE, clear gap 0.218 m along EE y, open and fixed),
  and :data:`TCP_LINK` = ``gripper_tcp_link`` 0.2 m ahead of the EE on its x axis: the point the
  authors' IROS-2021 attach offsets (a 0.2 m stand-off) put on the grasped feature.

Robot DoF: 6 (only the arm joints are movable).
"""

from __future__ import annotations

import numpy as np

from vkc_up.kinematics.models.parts import LinkBuilder, box_inertia, cylinder_inertia, fixed, revolute
from vkc_up.kinematics.tree import KinematicTree

#: Root link of the robot (moved by the virtual base).
ROOT_LINK = "base_footprint"
#: End-effector link (x axis = approach direction).
EE_LINK = "ur_arm_ee_link"
#: Tool centre point between the fingers, 0.2 m ahead of :data:`EE_LINK`.
TCP_LINK = "gripper_tcp_link"
#: Distance from :data:`EE_LINK` to :data:`TCP_LINK` along the EE x axis (m).
TCP_OFFSET = 0.2
#: The six arm joints, base to wrist.
ARM_JOINTS = (
    "ur_arm_shoulder_pan_joint",
    "ur_arm_shoulder_lift_joint",
    "ur_arm_elbow_joint",
    "ur_arm_wrist_1_joint",
    "ur_arm_wrist_2_joint",
    "ur_arm_wrist_3_joint",
)
#: Published UR5e DH parameters: (d, a, alpha) per joint.
UR5E_DH = (
    (0.1625, 0.0, np.pi / 2),
    (0.0, -0.425, 0.0),
    (0.0, -0.3922, 0.0),
    (0.1333, 0.0, np.pi / 2),
    (0.0997, 0.0, -np.pi / 2),
    (0.0996, 0.0, 0.0),
)
#: Joint velocity limits (rad/s) and efforts (N m).
ARM_VELOCITY = (3.14, 3.14, 3.14, 6.28, 6.28, 6.28)
ARM_EFFORT = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
#: The authors' "home" arm configuration (``env.srdf``), by joint name.
HOME = dict(zip(ARM_JOINTS, (1.7062, -0.8678, -2.2043, -0.0347, 1.6315, 0.6596)))
#: Finger centres at +-FINGER_OFFSET along the EE y axis (fingers 0.012 thick: 0.218 m clear gap,
#: enough for the arena's 0.2 m cube and for the 0.1 x 0.1 stick grasped across its diagonal).
FINGER_OFFSET = 0.115
#: Height of ``base_link`` above the ground (m).
BASE_HEIGHT = 0.13
#: Base collision variants of :func:`husky_ur5e` (see the module docstring).
BASE_COLLISIONS = ("cylinder", "box")
#: Size (x, y, z) of the ``"box"`` base collision: body length, width over the wheels, cylinder height.
BOX_FOOTPRINT = (0.9874, 2 * (0.2854 + 0.1143 / 2), 0.3)

_GREY = (0.6, 0.6, 0.6, 1.0)
_DARK = (0.15, 0.15, 0.15, 1.0)
_YELLOW = (0.95, 0.75, 0.1, 1.0)
_BLUE = (0.3, 0.5, 0.8, 1.0)


def husky_ur5e(name: str = "husky_ur5e", base_height: float = BASE_HEIGHT,
               collision: str = "cylinder") -> KinematicTree:
    """Build the Husky + UR5e + gripper tree.

    Args:
        name: the model name.
        base_height: height of ``base_link`` above ``base_footprint`` (m).
        collision: base collision geometry, ``"cylinder"`` (the authors' r 0.5 m, default) or
            ``"box"`` (body + wheel envelope :data:`BOX_FOOTPRINT`); see the module docstring.

    Returns:
        The tree (root :data:`ROOT_LINK`, 6 movable joints :data:`ARM_JOINTS`).

    Raises:
        ValueError: an unknown ``collision`` variant.
    """
    if collision not in BASE_COLLISIONS:
        raise ValueError(f"unknown base collision {collision!r} (choose from {', '.join(BASE_COLLISIONS)})")
    links: list = []
    joints: list = []
    for part in (_base(base_height, collision), _arm(), _gripper()):
        links += part[0]
        joints += part[1]
    return KinematicTree(links, joints, name=name, source=f"vkc_up.kinematics.models.husky_ur5e({name!r}"
                         + (f", collision={collision!r})" if collision != "cylinder" else ")"))


def _base(base_height: float, collision: str) -> tuple[list, list]:
    """Links and joints from :data:`ROOT_LINK` to ``top_plate_link``: body, wheels, plate."""
    links = [LinkBuilder(ROOT_LINK).build()]
    joints = []
    body = (0.9874, 0.5709, 0.2475)
    base = LinkBuilder("base_link", _YELLOW)
    base.box(body, (0.0, 0.0, 0.04375), collision=False)
    if collision == "box":
        base.box(BOX_FOOTPRINT, (0.0, 0.0, 0.05), visual=False)
    else:
        base.cylinder(0.5, 0.3, (0.0, 0.0, 0.05), visual=False)
    base.mass(46.0, (0.0, 0.0, 0.04), box_inertia(46.0, body))
    links.append(base.build())
    joints.append(fixed("base_footprint_joint", ROOT_LINK, "base_link", (0.0, 0.0, base_height)))

    for wname, (x, y) in {
        "front_left": (0.256, 0.2854),
        "front_right": (0.256, -0.2854),
        "rear_left": (-0.256, 0.2854),
        "rear_right": (-0.256, -0.2854),
    }.items():
        w = LinkBuilder(f"{wname}_wheel_link", _DARK)
        w.cylinder(0.1651, 0.1143, rpy=(np.pi / 2, 0, 0), collision=False)
        w.mass(2.637, inertia=cylinder_inertia(2.637, 0.1651, 0.1143))
        links.append(w.build())
        joints.append(fixed(f"{wname}_wheel_joint", "base_link", f"{wname}_wheel_link", (x, y, 0.03282)))

    plate = LinkBuilder("top_plate_link", _DARK)
    plate.box((0.8, 0.5, 0.0063), (0.0, 0.0, -0.003), collision=False)
    plate.mass(1.0)
    links.append(plate.build())
    joints.append(fixed("top_plate_joint", "base_link", "top_plate_link", (0.0812, 0.0, 0.225)))
    return links, joints


#: The six arm links, base to wrist (DH link frames: L_i = F_{i-1} Rz(theta_i)).
_ARM_LINKS = (
    "ur_arm_shoulder_link",
    "ur_arm_upper_arm_link",
    "ur_arm_forearm_link",
    "ur_arm_wrist_1_link",
    "ur_arm_wrist_2_link",
    "ur_arm_wrist_3_link",
)
_ARM_MASSES = (3.761, 8.058, 2.846, 1.37, 1.3, 0.365)
#: Per arm link, its cylinders ("cyl", radius, length, xyz, rpy) expressed in L_i.
_ARM_GEOMETRY = {
    # shoulder: housing around the pan axis, up to the lift axis
    0: [("cyl", 0.06, 0.09, (0.0, 0.0, 0.14), (0.0, 0.0, 0.0))],
    # upper arm: tube along -x, offset 0.138 along the lift axis (shoulder offset)
    1: [
        ("cyl", 0.06, 0.14, (0.0, 0.0, 0.07), (0.0, 0.0, 0.0)),
        ("cyl", 0.05, 0.33, (-0.2125, 0.0, 0.138), (0.0, np.pi / 2, 0.0)),
    ],
    # forearm: elbow housing then tube along -x, net offset 0.007
    2: [
        ("cyl", 0.05, 0.12, (0.0, 0.0, 0.07), (0.0, 0.0, 0.0)),
        ("cyl", 0.04, 0.30, (-0.196, 0.0, 0.007), (0.0, np.pi / 2, 0.0)),
    ],
    3: [("cyl", 0.04, 0.09, (0.0, 0.0, 0.1133), (0.0, 0.0, 0.0))],
    4: [("cyl", 0.04, 0.08, (0.0, 0.0, 0.0797), (0.0, 0.0, 0.0))],
    5: [("cyl", 0.04, 0.03, (0.0, 0.0, 0.0816), (0.0, 0.0, 0.0))],
}


def _arm() -> tuple[list, list]:
    """Links and joints from the arm mount on ``top_plate_link`` to :data:`EE_LINK`."""
    links, joints = [], []
    arm_base = LinkBuilder("ur_arm_base_link", _BLUE)
    arm_base.cylinder(0.075, 0.09, (0.0, 0.0, 0.045))
    arm_base.mass(4.0, (0.0, 0.0, 0.03), cylinder_inertia(4.0, 0.075, 0.09))
    links.append(arm_base.build())
    joints.append(fixed("arm_mount_joint", "top_plate_link", "ur_arm_base_link", (-0.08122, 0.0, 0.0), (0.0, 0.0, np.pi)))
    links.append(LinkBuilder("ur_arm_base").build())
    joints.append(fixed("ur_arm_base_link_base_fixed_joint", "ur_arm_base_link", "ur_arm_base", rpy=(0.0, 0.0, -np.pi)))

    parent = "ur_arm_base"
    prev_origin = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for i, lname in enumerate(_ARM_LINKS):
        geo = _ARM_GEOMETRY[i]
        lb = LinkBuilder(lname, _BLUE if i % 2 == 0 else _GREY)
        for _, r, length, xyz, rpy in geo:
            lb.cylinder(r, length, xyz, rpy)
        lb.mass(_ARM_MASSES[i], geo[-1][3], cylinder_inertia(_ARM_MASSES[i], geo[-1][1], geo[-1][2]))
        links.append(lb.build())
        joints.append(
            revolute(
                ARM_JOINTS[i], parent, lname, prev_origin[0], prev_origin[1], (0, 0, 1),
                -np.pi, np.pi, ARM_VELOCITY[i], ARM_EFFORT[i],
            )
        )
        d, a, alpha = UR5E_DH[i]
        prev_origin = ((a, 0.0, d), (alpha, 0.0, 0.0))
        parent = lname
    links.append(LinkBuilder("ur_arm_flange").build())
    joints.append(fixed("ur_arm_flange_fixed_joint", parent, "ur_arm_flange", prev_origin[0], prev_origin[1]))
    links.append(LinkBuilder(EE_LINK).build())
    joints.append(fixed("ur_arm_ee_fixed_joint", "ur_arm_flange", EE_LINK, rpy=(0.0, -np.pi / 2, 0.0)))
    return links, joints


def _gripper() -> tuple[list, list]:
    """Links and joints of the fixed parallel gripper on :data:`EE_LINK`, and :data:`TCP_LINK`."""
    links, joints = [], []
    palm = LinkBuilder("gripper_base_link", _DARK)
    palm.box((0.06, 2 * FINGER_OFFSET + 0.03, 0.06), (0.03, 0.0, 0.0))
    palm.mass(0.5, (0.03, 0.0, 0.0), box_inertia(0.5, (0.06, 2 * FINGER_OFFSET + 0.03, 0.06)))
    links.append(palm.build())
    joints.append(fixed("gripper_base_joint", EE_LINK, "gripper_base_link"))
    for side, y in (("left", FINGER_OFFSET), ("right", -FINGER_OFFSET)):
        f = LinkBuilder(f"gripper_{side}_finger_link", _GREY)
        f.box((0.15, 0.012, 0.025), (0.075, 0.0, 0.0))
        f.mass(0.05, (0.075, 0.0, 0.0), box_inertia(0.05, (0.15, 0.012, 0.025)))
        links.append(f.build())
        joints.append(fixed(f"gripper_{side}_finger_joint", "gripper_base_link", f"gripper_{side}_finger_link", (0.06, y, 0.0)))
    links.append(LinkBuilder(TCP_LINK).build())
    joints.append(fixed("gripper_tcp_joint", EE_LINK, TCP_LINK, (TCP_OFFSET, 0.0, 0.0)))
    return links, joints
