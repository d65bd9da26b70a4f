# A UR5 of example-robot-data (PyPI: pip install 'vkc_up[robots]') on a box pedestal, its published
# URDF and SRDF unmodified: the URDF's root is a geometry-less `world` link fixed to base_link, which
# the virtual planar base replaces; the SRDF holds only disabled pairs. No gripper in this URDF: the
# TCP is 15 cm beyond tool0 (a parallel gripper's fingertips), approach along tool0's z.
name: erd_ur5
urdf: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
srdf: package://example-robot-data/robots/ur_description/srdf/ur5.srdf
group: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
ee_link: tool0
tool: {xyz: [0, 0, 0.15], approach: [0, 0, 1], closing: [0, 1, 0]}
base: {link: base_link, z: 0.45}
home: {shoulder_pan_joint: 0.0, shoulder_lift_joint: -1.9, elbow_joint: 1.9, wrist_1_joint: -1.57,
       wrist_2_joint: -1.57, wrist_3_joint: 0.0}
collision:
  base_link: {add: [{box: [0.3, 0.3, 0.45], xyz: [0, 0, -0.225], visual: true}]}   # a narrow pedestal
limits: {default: {acceleration: 2.0, jerk: 20.0}}
