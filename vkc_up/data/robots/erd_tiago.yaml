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
tool: {xyz: [0, 0, 0], approach: [1, 0, 0], closing: [0, 1, 0]}
base: {link: base_footprint, z: 0.0, replaces: [wheel_left_joint, wheel_right_joint]}
hand: {end_effector: hand_ee, width: 0.08}   # its fingers are not chains of the three joints
home: ready                   # the SRDF state (of arm_torso; its arm joints)
start: {torso_lift_joint: 0.15}
collision:   # PAL's hand_safety_box (a box around the whole hand for their planner) is dropped: the
             # hand's links collide as their own meshes, and the box hits the wall on the door task
  hand_safety_box: []
limits: {default: {acceleration: 2.0, jerk: 20.0}}
