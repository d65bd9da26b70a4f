# PyBullet's Franka Panda on the virtual planar base, its link0 0.45 m up on a box pedestal.
# The fingers are held open; the TCP is between the fingertips (panda_grasptarget).
name: panda
urdf: pybullet_data:franka_panda/panda.urdf
group: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
ee_link: panda_hand
tool: {xyz: [0, 0, 0.105], approach: [0, 0, 1], closing: [0, 1, 0]}
base: {link: panda_link0, z: 0.45}
home: {panda_joint1: 0.0, panda_joint2: -0.785, panda_joint3: 0.0, panda_joint4: -2.356,
       panda_joint5: 0.0, panda_joint6: 1.571, panda_joint7: 0.785}
start: {panda_finger_joint1: 0.04, panda_finger_joint2: 0.04}
# finger 2 mimics finger 1; open 0.04 m: 0.08 m wide. PyBullet's finger meshes overlap 2.2 mm at 0, so
# closed is where they just meet (MoveIt's panda SRDF disables that pair instead, reason Default).
hand: {joints: [panda_finger_joint1], closed: {panda_finger_joint1: 0.0012}}
configurations:
  stow: {panda_joint1: 0.0, panda_joint2: -1.2, panda_joint3: 0.0, panda_joint4: -2.8,
         panda_joint5: 0.0, panda_joint6: 1.6, panda_joint7: 0.785}
collision:
  panda_link0: {add: [{box: [0.6, 0.5, 0.45], xyz: [0, 0, -0.225], visual: true}]}
limits: {default: {acceleration: 2.0, jerk: 20.0}}
