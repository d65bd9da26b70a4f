# PyBullet's KUKA LBR iiwa 7 on the virtual planar base, its link0 0.45 m up on a box pedestal.
# No hand in the model: the TCP is 0.05 m beyond the flange (lbr_iiwa_link_7 ends 0.045 m above its frame),
# a short parallel gripper. The iiwa's wrist is inline: joint 6's centre lies on the approach axis,
# 0.126 m plus the hand's length behind the TCP, in every arm posture, so a grasp alone fixes where link 6
# (half-width 0.066-0.078 m about that axis) is. On the door task's handle, 0.13 m from the pane's free
# edge, which is flush with the wall's end, that centre passes the wall's end at 0.068 m with a 0.1 m
# hand (no room for link 6 at about 0.35 rad of the swing) and at 0.084 m with this one.
name: kuka_iiwa
urdf: pybullet_data:kuka_iiwa/model.urdf
group: [lbr_iiwa_joint_1, lbr_iiwa_joint_2, lbr_iiwa_joint_3, lbr_iiwa_joint_4, lbr_iiwa_joint_5,
        lbr_iiwa_joint_6, lbr_iiwa_joint_7]
ee_link: lbr_iiwa_link_7
tool: {xyz: [0, 0, 0.095], approach: [0, 0, 1], closing: [1, 0, 0]}
base: {link: lbr_iiwa_link_0, z: 0.45}
home: {lbr_iiwa_joint_1: 0.0, lbr_iiwa_joint_2: 0.6, lbr_iiwa_joint_3: 0.0, lbr_iiwa_joint_4: -1.6,
       lbr_iiwa_joint_5: 0.0, lbr_iiwa_joint_6: 0.9, lbr_iiwa_joint_7: 0.0}
collision:
  lbr_iiwa_link_0: {add: [{box: [0.6, 0.5, 0.45], xyz: [0, 0, -0.225], visual: true}]}
limits:   # velocities: the LBR iiwa 7 datasheet (the URDF says 10 rad/s for every joint)
  default: {acceleration: 2.0, jerk: 20.0}
  lbr_iiwa_joint_1: {velocity: 1.71}
  lbr_iiwa_joint_2: {velocity: 1.71}
  lbr_iiwa_joint_3: {velocity: 1.75}
  lbr_iiwa_joint_4: {velocity: 2.27}
  lbr_iiwa_joint_5: {velocity: 2.44}
  lbr_iiwa_joint_6: {velocity: 3.14}
  lbr_iiwa_joint_7: {velocity: 3.14}
