<?xml version="1.0"?>
<!-- The built-in ur10 preset as a URDF, written by examples/preset_urdf.rs: DH joint origins, the convex collision pieces (derived from ROS-Industrial's ur_description meshes, BSD-3-Clause), UR's published dynamics. -->
<robot name="ur10">
  <link name="base_link">
    <collision name="base column 0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/base_column_0.stl"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <collision name="shoulder 0">
      <origin xyz="0.0 0 0.1273" rpy="1.5707963267948966 0 0"/>
      <geometry><mesh filename="meshes/shoulder_0.stl"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.021 -0.027 0.1273" rpy="1.5707963267948966 0 0"/>
      <mass value="7.1"/>
      <inertia ixx="0.0341" ixy="0.0" ixz="-0.0043" iyy="0.0353" iyz="0.0001" izz="0.0216"/>
    </inertial>
  </link>
  <link name="upper_arm_link">
    <collision name="upper arm 0">
      <origin xyz="-0.612 0 0.0" rpy="0.0 0 0"/>
      <geometry><mesh filename="meshes/upper_arm_0.stl"/></geometry>
    </collision>
    <collision name="upper arm 1">
      <origin xyz="-0.612 0 0.0" rpy="0.0 0 0"/>
      <geometry><mesh filename="meshes/upper_arm_1.stl"/></geometry>
    </collision>
    <inertial>
      <origin xyz="-0.23199999999999998 0.0 0.158" rpy="0.0 0 0"/>
      <mass value="12.7"/>
      <inertia ixx="0.0281" ixy="0.0001" ixz="-0.0156" iyy="0.7707" iyz="0.0" izz="0.7694"/>
    </inertial>
  </link>
  <link name="forearm_link">
    <collision name="forearm 0">
      <origin xyz="-0.5723 0 0.0" rpy="0.0 0 0"/>
      <geometry><mesh filename="meshes/forearm_0.stl"/></geometry>
    </collision>
    <collision name="forearm 1">
      <origin xyz="-0.5723 0 0.0" rpy="0.0 0 0"/>
      <geometry><mesh filename="meshes/forearm_1.stl"/></geometry>
    </collision>
    <collision name="forearm 2">
      <origin xyz="-0.5723 0 0.0" rpy="0.0 0 0"/>
      <geometry><mesh filename="meshes/forearm_2.stl"/></geometry>
    </collision>
    <inertial>
      <origin xyz="-0.33230000000000004 0.0 0.068" rpy="0.0 0 0"/>
      <mass value="4.27"/>
      <inertia ixx="0.0101" ixy="0.0001" ixz="0.0092" iyy="0.3093" iyz="0.0" izz="0.3065"/>
    </inertial>
  </link>
  <link name="wrist_1_link">
    <collision name="wrist 1 0">
      <origin xyz="0.0 0 0.163941" rpy="1.5707963267948966 0 0"/>
      <geometry><mesh filename="meshes/wrist_1_0.stl"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 -0.018 0.170941" rpy="1.5707963267948966 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.003" ixy="0.0" ixz="0.0" iyy="0.0022" iyz="-0.0002" izz="0.0026"/>
    </inertial>
  </link>
  <link name="wrist_2_link">
    <collision name="wrist 2 0">
      <origin xyz="0.0 0 0.1157" rpy="-1.5707963267948966 0 0"/>
      <geometry><mesh filename="meshes/wrist_2_0.stl"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.018 0.10869999999999999" rpy="-1.5707963267948966 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.003" ixy="0.0" ixz="0.0" iyy="0.0022" iyz="-0.0002" izz="0.0026"/>
    </inertial>
  </link>
  <link name="wrist_3_link">
    <collision name="wrist 3 0">
      <origin xyz="0.0 0 0.0922" rpy="0.0 0 0"/>
      <geometry><mesh filename="meshes/wrist_3_0.stl"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.0 0.06620000000000001" rpy="0.0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0004" iyz="0.0" izz="0.0003"/>
    </inertial>
  </link>
  <link name="elbow_link">
    <collision name="elbow 0">
      <origin xyz="-0.612 0 0.0" rpy="0.0 0 0"/>
      <geometry><mesh filename="meshes/elbow_0.stl"/></geometry>
    </collision>
  </link>
  <joint name="upper_arm-elbow" type="fixed">
    <parent link="upper_arm_link"/>
    <child link="elbow_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="2.0943951023931953" effort="330.0"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0.0 0 0.1273" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="2.0943951023931953" effort="330.0"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.612 0 0.0" rpy="0.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150.0"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.5723 0 0.0" rpy="0.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="56.0"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0.0 0 0.163941" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="56.0"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0.0 0 0.1157" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="56.0"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0.0 0 0.0922" rpy="0.0 0 0"/>
  </joint>
</robot>
