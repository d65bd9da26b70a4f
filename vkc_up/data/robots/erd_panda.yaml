# The Franka Panda of example-robot-data (PyPI: pip install 'vkc_up[robots]') with its MoveIt SRDF:
# the group "arm", the disabled collision pairs, the group states. Both files are found through the
# installed distribution (package:// URIs). On the virtual planar base, link0 0.45 m up on a box
# pedestal; the fingers held open; the TCP is the SRDF's end-effector frame panda_hand_tcp.
name: erd_panda
urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf
srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf
group: arm
ee_link: panda_hand
tool: {xyz: [0, 0, 0.1034], approach: [0, 0, 1], closing: [0, 1, 0]}
base: {link: panda_link0, z: 0.45}
home: default                 # the SRDF's group state (of arm_and_hand; its arm joints)
start: {panda_finger_joint1: 0.04, panda_finger_joint2: 0.04}
hand: {joints: [panda_finger_joint1]}   # finger 2 mimics it; open 0.04 m, closed 0: 0.08 m wide
configurations:
  stow: {panda_joint1: 0.0, panda_joint2: -1.2, panda_joint3: 0.0, panda_joint4: -2.8,
         panda_joint5: 0.0, panda_joint6: 1.6, panda_joint7: 0.785}
collision:
  panda_link0: {add: [{box: [0.6, 0.5, 0.45], xyz: [0, 0, -0.225], visual: true}]}
limits: {default: {acceleration: 2.0, jerk: 20.0}}
