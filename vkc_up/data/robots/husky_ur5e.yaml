# The paper's robot: Husky base, UR5e arm, fixed parallel gripper (vkc_up.kinematics.models.husky_ur5e,
# written to urdf/husky_ur5e.urdf). Base collision: one cylinder r 0.5 m (husky_ur5e_box: the body's box).
name: husky_ur5e
urdf: vkc_up:husky_ur5e
group: [ur_arm_shoulder_pan_joint, ur_arm_shoulder_lift_joint, ur_arm_elbow_joint,
        ur_arm_wrist_1_joint, ur_arm_wrist_2_joint, ur_arm_wrist_3_joint]
ee_link: ur_arm_ee_link
tool: {xyz: [0.2, 0, 0], approach: [1, 0, 0], closing: [0, 1, 0]}   # gripper_tcp_link
base: {link: base_footprint, z: 0.0}
home: {ur_arm_shoulder_pan_joint: 1.7062, ur_arm_shoulder_lift_joint: -0.8678, ur_arm_elbow_joint: -2.2043,
       ur_arm_wrist_1_joint: -0.0347, ur_arm_wrist_2_joint: 1.6315, ur_arm_wrist_3_joint: 0.6596}
limits: {default: {acceleration: 2.0, jerk: 20.0}}
# generated tables: 0.55 m high, the base 0.8 m from their centre (its cylinder clears them by 5 cm);
# whole-body IK seeds the base within 1.3 m of a target (the reach model gives 1.33 m)
layout: {table_height: 0.55, standoff: 0.8, seed_radius: 1.3}
