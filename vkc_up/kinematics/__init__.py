"""URDF kinematic trees, SE(3) helpers, chain inversion (Eq. 1), VKC build / attach / detach, URDF export.

numpy only: nothing in this package imports PyBullet (yourdfpy / lxml parse and write URDF).

Public API::

    from vkc_up.kinematics import load_urdf, VirtualKinematicChain, models
    robot = load_urdf("urdf/husky_ur5e.urdf")                  # KinematicTree
    poses = robot.fk({"ur_arm_elbow_joint": -1.0})             # {link: 4x4}
    J = robot.jacobian("ur_arm_ee_link", q)                    # 6 x N (v; w), world frame
    vkc = VirtualKinematicChain(robot, ee_link="ur_arm_ee_link")   # a robot file's ee_link
    vkc.add_object("cabinet", "urdf/cabinet.urdf", pose=(xyz, quat_xyzw), q={"cabinet_cabinet_door_joint": 0.0})
    vkc.attach("cabinet", "cabinet_handle_link", grasp=(xyz, quat_xyzw))   # attach link -> EE
    vkc.joint_names   # [virtual_base_x, virtual_base_y, virtual_base_yaw, 6 arm joints, cabinet_cabinet_door_joint]
    jmap = vkc.to_urdf("/tmp/vkc.urdf")                         # + /tmp/vkc.json (JointMap)
    vkc.detach("cabinet")

Names the motion side needs (a robot's own links and joints -- end-effector, tool frame, group, home
-- come from its robot file, :mod:`vkc_up.robots`):

* virtual base joints :data:`VIRTUAL_BASE_JOINTS` = ``("virtual_base_x", "virtual_base_y",
  "virtual_base_yaw")`` (prismatic x, prismatic y, revolute z; values = planar pose of the robot's
  root link), VKC root link :data:`WORLD_LINK` = ``"world"``;
* object models, their attach links, grasp transforms and joints: :mod:`vkc_up.kinematics.models`.

Sign convention: an object joint on the inverted path keeps its name in the VKC but its VKC value is
``-q`` (limits ``[-upper, -lower]``); :class:`JointMap` converts (``to_vkc``, ``to_source``).
"""

from vkc_up.kinematics import se3
from vkc_up.kinematics.inversion import InvertedChain, invert_chain
from vkc_up.kinematics.joint_map import JointMap, JointMapEntry, LinkMapEntry
from vkc_up.kinematics.tree import Joint, KinematicTree
from vkc_up.kinematics.urdf_io import load_urdf, to_urdf_string, write_urdf
from vkc_up.kinematics.vkc import (
    VIRTUAL_BASE_JOINTS,
    VIRTUAL_BASE_LINKS,
    WORLD_LINK,
    Attachment,
    VirtualBaseOptions,
    VirtualKinematicChain,
    attach_joint_name,
)
from vkc_up.kinematics import models  # noqa: E402  (models build on the classes above)

__all__ = [
    "VIRTUAL_BASE_JOINTS",
    "VIRTUAL_BASE_LINKS",
    "WORLD_LINK",
    "Attachment",
    "InvertedChain",
    "Joint",
    "JointMap",
    "JointMapEntry",
    "KinematicTree",
    "LinkMapEntry",
    "VirtualBaseOptions",
    "VirtualKinematicChain",
    "attach_joint_name",
    "invert_chain",
    "load_urdf",
    "models",
    "se3",
    "to_urdf_string",
    "write_urdf",
]
