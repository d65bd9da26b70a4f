# The TIAGo of example-robot-data, its URDF unmodified, with the SRDF vkc_up ships beside this file
# (example-robot-data has none for it). The arm plans with the torso held half up; the Hey5 hand is
# the SRDF's end effector hand_ee with its open / close states. PAL's `home` state puts the hand into
# the torso (robot check says so), so home is the SRDF's ready state, the elbow
# (arm_4) 0.14 rad less bent.
name: erd_tiago
urdf: package://example-robot-data/robots/tiago_description/robots/tiago.urdf
srdf: tiago.srdf
group: arm
ee_link: hand_grasping_frame
# The TCP 3.5 cm in front of the palm, where what the hand holds lies (hand_grasping_frame is on the
# fingers' plane: a 6 cm cube there would be 2.6 cm into the open fingers).
tool: {xyz: [0, 0.035, 0], approach: [1, 0, 0], closing: [0, 1, 0]}
base: {link: base_footprint, z: 0.0, replaces: [wheel_left_joint, wheel_right_joint]}
hand: {end_effector: hand_ee, width: 0.08}   # the fingers follow its three joints (mimic, below)
home: ready                   # the SRDF state (of arm_torso; its arm joints)
start: {torso_lift_joint: 0.15}
collision:   # PAL's hand_safety_box (a box around the whole hand for their planner) is dropped: the
             # hand's links collide as their own meshes, and the box hits the wall on the door task
  hand_safety_box: []
limits: {default: {acceleration: 2.0, jerk: 20.0}}
# The Hey5's fingers curl as its three motors turn (PAL's hand couples each finger's segments to its
# motor; example-robot-data's URDF leaves them free): every segment 0.3 of the motor's angle, so the
# SRDF's close state curls each finger segment 0.45 rad (the thumb's 0.3), the most at which the
# curled fingers meet neither each other nor the palm (robot check); closing stops where they touch
# what the hand holds.
mimic:
  hand_thumb_virtual_1_joint: {joint: hand_thumb_joint, multiplier: 0.3}
  hand_thumb_flex_1_joint: {joint: hand_thumb_joint, multiplier: 0.3}
  hand_thumb_virtual_2_joint: {joint: hand_thumb_joint, multiplier: 0.3}
  hand_thumb_flex_2_joint: {joint: hand_thumb_joint, multiplier: 0.3}
  hand_index_virtual_1_joint: {joint: hand_index_joint, multiplier: 0.3}
  hand_index_flex_1_joint: {joint: hand_index_joint, multiplier: 0.3}
  hand_index_virtual_2_joint: {joint: hand_index_joint, multiplier: 0.3}
  hand_index_flex_2_joint: {joint: hand_index_joint, multiplier: 0.3}
  hand_index_virtual_3_joint: {joint: hand_index_joint, multiplier: 0.3}
  hand_index_flex_3_joint: {joint: hand_index_joint, multiplier: 0.3}
  hand_middle_virtual_1_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_middle_flex_1_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_middle_virtual_2_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_middle_flex_2_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_middle_virtual_3_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_middle_flex_3_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_ring_virtual_1_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_ring_flex_1_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_ring_virtual_2_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_ring_flex_2_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_ring_virtual_3_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_ring_flex_3_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_little_virtual_1_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_little_flex_1_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_little_virtual_2_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_little_flex_2_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_little_virtual_3_joint: {joint: hand_mrl_joint, multiplier: 0.3}
  hand_little_flex_3_joint: {joint: hand_mrl_joint, multiplier: 0.3}
