<?xml version="1.0"?>
<!-- Fixed-base planar 3R arm: joints turn about z, links lie along their x axes,
     so with gravity along -z no joint carries a gravity torque. Link frames sit at the
     joints; each capsule has its hemisphere centres on the two joints it spans. Standard
     URDF has no capsule: each is a cylinder (axis = local z of its origin, turned onto x
     by pitch pi/2) and a sphere of its radius on each joint (read back as one capsule).
     Inertias: solid capsules about their centroids. Units: m, kg, rad, N m, rad/s. -->
<robot name="planar_arm">
  <link name="base">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0" />
      <mass value="2" />
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.0048" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0" />
      <geometry>
        <box size="0.12 0.12 0.06" />
      </geometry>
      <material name="base_grey">
        <color rgba="0.4 0.4 0.45 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0" />
      <geometry>
        <box size="0.12 0.12 0.06" />
      </geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <parent link="base" />
    <child link="link1" />
    <axis xyz="0 0 1" />
    <limit lower="-2.96706" upper="2.96706" effort="20" velocity="3" />
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0" />
      <mass value="1" />
      <inertia ixx="0.000441818" ixy="0" ixz="0" iyy="0.0164039" iyz="0" izz="0.0164039" />
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267949 0" />
      <geometry>
        <cylinder radius="0.03" length="0.4" />
      </geometry>
      <material name="orange">
        <color rgba="0.9 0.5 0.1 1" />
      </material>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.03" />
      </geometry>
      <material name="orange">
        <color rgba="0.9 0.5 0.1 1" />
      </material>
    </visual>
    <visual>
      <origin xyz="0.4 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.03" />
      </geometry>
      <material name="orange">
        <color rgba="0.9 0.5 0.1 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267949 0" />
      <geometry>
        <cylinder radius="0.03" length="0.4" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.03" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.4 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.03" />
      </geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <origin xyz="0.4 0 0" rpy="0 0 0" />
    <parent link="link1" />
    <child link="link2" />
    <axis xyz="0 0 1" />
    <limit lower="-2.96706" upper="2.96706" effort="20" velocity="3" />
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0" />
      <mass value="0.6" />
      <inertia ixx="0.00018375" ixy="0" ixz="0" iyy="0.00566813" iyz="0" izz="0.00566813" />
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267949 0" />
      <geometry>
        <cylinder radius="0.025" length="0.3" />
      </geometry>
      <material name="green">
        <color rgba="0.2 0.6 0.3 1" />
      </material>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.025" />
      </geometry>
      <material name="green">
        <color rgba="0.2 0.6 0.3 1" />
      </material>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.025" />
      </geometry>
      <material name="green">
        <color rgba="0.2 0.6 0.3 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267949 0" />
      <geometry>
        <cylinder radius="0.025" length="0.3" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.025" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.025" />
      </geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <origin xyz="0.3 0 0" rpy="0 0 0" />
    <parent link="link2" />
    <child link="link3" />
    <axis xyz="0 0 1" />
    <limit lower="-2.96706" upper="2.96706" effort="20" velocity="3" />
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0" />
      <mass value="0.3" />
      <inertia ixx="5.85882e-05" ixy="0" ixz="0" iyy="0.00132035" iyz="0" izz="0.00132035" />
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267949 0" />
      <geometry>
        <cylinder radius="0.02" length="0.2" />
      </geometry>
      <material name="blue">
        <color rgba="0.2 0.4 0.85 1" />
      </material>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
      <material name="blue">
        <color rgba="0.2 0.4 0.85 1" />
      </material>
    </visual>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
      <material name="blue">
        <color rgba="0.2 0.4 0.85 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267949 0" />
      <geometry>
        <cylinder radius="0.02" length="0.2" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.2 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
    </collision>
  </link>
  <joint name="tip_joint" type="fixed">
    <origin xyz="0.2 0 0" rpy="0 0 0" />
    <parent link="link3" />
    <child link="tip" />
  </joint>
  <link name="tip">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0" />
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0" />
    </inertial>
  </link>
</robot>
