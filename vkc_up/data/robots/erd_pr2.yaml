# The PR2 of example-robot-data with its published MoveIt SRDF, both unmodified. The SRDF's planar
# virtual joint `world_joint` on base_footprint is the virtual planar base (its `base` group names it);
# the right arm plans, everything else is held: the torso half up, the left arm out to its side (tucked
# as the SRDF's tuck_left_arm, it meets the right arm's tuck_right_arm), the head level, the casters and wheels still. The right gripper is the SRDF's
# end effector right_eef: its driving finger joint opens and closes it, five mimic joints follow.
name: erd_pr2
urdf: package://example-robot-data/robots/pr2_description/urdf/pr2.urdf
srdf: package://example-robot-data/robots/pr2_description/srdf/pr2.srdf
group: right_arm
ee_link: r_gripper_tool_frame
tool: {xyz: [0, 0, 0], approach: [1, 0, 0], closing: [0, 1, 0]}
base: {link: base_footprint, z: 0.0}
hand:
  end_effector: right_eef
  open: {r_gripper_l_finger_joint: 0.3}   # wider, tuck_right_arm puts a fingertip into the torso
  closed: {r_gripper_l_finger_joint: 0.0}
home: {r_shoulder_pan_joint: -0.6, r_shoulder_lift_joint: 0.3, r_upper_arm_roll_joint: -1.2,
       r_elbow_flex_joint: -1.6, r_forearm_roll_joint: 0.0, r_wrist_flex_joint: -0.8, r_wrist_roll_joint: 0.0}
start: {torso_lift_joint: 0.15, l_shoulder_pan_joint: 1.5, l_shoulder_lift_joint: 0.0, l_upper_arm_roll_joint: 1.5,
        l_elbow_flex_joint: -1.7, l_forearm_roll_joint: 0.0, l_wrist_flex_joint: -0.1, l_wrist_roll_joint: 0.0}
limits: {default: {acceleration: 2.0, jerk: 20.0}}
