<?xml version="1.0"?>
<!-- ABB IRB 2400/10 from its published OPW parameters (opw_kinematics makeIrb2400_10), written by scripts/robot_urdfs.py: ROS-Industrial-style frames, simple collision shapes, joint ranges and speeds of ABB's product specification, no inertials. -->
<robot name="abb_irb2400">
  <link name="base_link">
    <collision>
      <origin xyz="-0.05 0.0 0.2" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.6 0.5 0.4"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <collision>
      <origin xyz="0.0 0.0 0.48" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.22" length="0.16"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.1 0.0 0.615" rpy="1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.16" length="0.42"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <collision>
      <origin xyz="0.0 0.0 0.315" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.18 0.22 0.81"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <collision>
      <origin xyz="0.0 0.0 0.06" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.24 0.26 0.32"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <collision>
      <origin xyz="0.37 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.07" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.065" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <collision>
      <origin xyz="-0.01 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.04" length="0.02"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="2.6179938779914944" effort="0.0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.1 0.0 0.615" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.7453292519943295" upper="1.9198621771937625" velocity="2.6179938779914944" effort="0.0"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.0 0.0 0.705" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.0471975511965976" upper="1.1344640137963142" velocity="2.6179938779914944" effort="0.0"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.0 0.0 0.135" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-3.490658503988659" upper="3.490658503988659" velocity="6.283185307179586" effort="0.0"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.755 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="6.283185307179586" effort="0.0"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.085 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-6.981317007977318" upper="6.981317007977318" velocity="7.853981633974483" effort="0.0"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
  </joint>
</robot>
