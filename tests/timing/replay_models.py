"""The models the replay tests share: a planar robot (a 10 cm cube on two prismatic joints, x then y)
with its joint names and limits, a loose 10 cm parcel to attach to it, and a twin slider (two
prismatic joints along x, a 5 cm cube at the tip) for the closed-chain check."""

from vkc_up.timing import JointLimits

URDF = """<?xml version="1.0"?>
<robot name="planar">
  <link name="root"/>
  <link name="x_link"/>
  <link name="tool">
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="jx" type="prismatic">
    <parent link="root"/><child link="x_link"/><axis xyz="1 0 0"/>
    <limit lower="-5" upper="5" velocity="1" effort="1"/>
  </joint>
  <joint name="jy" type="prismatic">
    <parent link="x_link"/><child link="tool"/><axis xyz="0 1 0"/>
    <limit lower="-5" upper="5" velocity="1" effort="1"/>
  </joint>
</robot>
"""

NAMES = ["jx", "jy"]
LIM = {n: JointLimits(n, -5, 5, 1.0, 2.0, 20.0) for n in NAMES}


PARCEL = """<?xml version="1.0"?>
<robot name="parcel">
  <link name="box">
    <inertial><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
</robot>
"""


TWIN = """<?xml version="1.0"?>
<robot name="twin">
  <link name="root"/>
  <link name="mid"/>
  <link name="tip"><collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision></link>
  <joint name="a" type="prismatic">
    <parent link="root"/><child link="mid"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" velocity="1" effort="1"/>
  </joint>
  <joint name="b" type="prismatic">
    <parent link="mid"/><child link="tip"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" velocity="1" effort="1"/>
  </joint>
</robot>
"""
