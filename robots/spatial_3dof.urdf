<?xml version='1.0' encoding='ASCII'?>
<robot name="spatial_3dof">
  <link name="base">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="400.0"/>
      <inertia ixx="66.67" ixy="0.0" ixz="0.0" iyy="66.67" iyz="0.0" izz="66.67"/>
    </inertial>
    <visual>
      <geometry>
        <box size="1.0 1.0 1.0"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="gold">
        <color rgba="0.85 0.65 0.2 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link1"/>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="40.0"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="2.5" iyz="0.0" izz="2.5"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.05" length="1.0"/>
      </geometry>
      <origin xyz="0.5 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="blue">
        <color rgba="0.2 0.4 0.8 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="30.0"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="1.7" iyz="0.0" izz="7.5"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.05" length="1.0"/>
      </geometry>
      <origin xyz="0.5 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="blue">
        <color rgba="0.2 0.4 0.8 1.0"/>
      </material>
    </visual>
  </link>
  <link name="ee">
    <visual>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="red">
        <color rgba="0.8 0.2 0.2 1.0"/>
      </material>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.5" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-100.0" upper="100.0"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-100.0" upper="100.0"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-100.0" upper="100.0"/>
  </joint>
  <joint name="ee_joint" type="fixed">
    <parent link="link3"/>
    <child link="ee"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
  <material name="gold">
    <color rgba="0.85 0.65 0.2 1.0"/>
  </material>
  <material name="blue">
    <color rgba="0.2 0.4 0.8 1.0"/>
  </material>
  <material name="red">
    <color rgba="0.8 0.2 0.2 1.0"/>
  </material>
</robot>
