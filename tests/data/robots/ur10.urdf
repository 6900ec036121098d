<?xml version="1.0"?>
<!-- UR10 (CB3) on its standard-DH frames, written by scripts/robot_urdfs.py: FK equals celldesign's built-in ur10 (tool0 = the DH flange). Not ur_description's frames (that base is turned by pi about z). -->
<robot name="ur10_dh">
  <link name="base_link">
    <collision>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.095" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="base_link_inertia">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
      <mass value="4.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.075" length="0.2"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.021 0.0 0.027" rpy="0.0 0.0 0.0"/>
      <mass value="7.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="upper_arm_link">
    <collision>
      <origin xyz="-0.306 0.0 0.176" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.06" length="0.612"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.38 0.0 0.158" rpy="0.0 0.0 0.0"/>
      <mass value="12.7"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="upper_arm_mid"/>
  <link name="forearm_link">
    <collision>
      <origin xyz="-0.286 0.0 0.049" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.045" length="0.5723"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.24 0.0 0.068" rpy="0.0 0.0 0.0"/>
      <mass value="4.27"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="wrist_1_link">
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.046" length="0.12"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.007 0.018" rpy="0.0 0.0 0.0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="wrist_2_link">
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.046" length="0.12"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.007 0.018" rpy="0.0 0.0 0.0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="wrist_3_link">
    <collision>
      <origin xyz="0.0 0.0 -0.02" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.0 -0.026" rpy="0.0 0.0 0.0"/>
      <mass value="0.365"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="flange"/>
  <link name="tool0"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="2.0943951023931953" effort="0.0"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0.0 0.0 0.1273" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="2.0943951023931953" effort="0.0"/>
  </joint>
  <joint name="upper_arm-mid" type="fixed">
    <parent link="upper_arm_link"/>
    <child link="upper_arm_mid"/>
    <origin xyz="-0.3 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_mid"/>
    <child link="forearm_link"/>
    <origin xyz="-0.312 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="0.0"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.5723 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="0.0"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0.0 0.0 0.163941" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="0.0"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0.0 0.0 0.1157" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="0.0"/>
  </joint>
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0.0 0.0 0.0922" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
