<?xml version="1.0"?>
<!-- UR5-like 6-DOF arm. Written by scripts/make_arm_urdfs.py; do not edit by hand.
     Kinematics, masses, centres of mass: Universal Robots, 'DH parameters for calculations of
     kinematics and dynamics' (UR support article), UR5 (CB3).
     Inertia tensors: APPROXIMATE uniform cylinders (UR publishes none), as in ROS-Industrial's
     ur_description. Joint friction: none published (0).
     Joint limits: UR5 technical specifications; efforts from ur_description.
     Sources and approximations: docs/robot.md, "Robots of real arms". -->
<robot name="ur5">
  <link name="base_link"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <!-- joint 1: about z of DH frame 0; limits: UR5 data sheet (+-360 deg, 180 deg/s); effort from ROS-Industrial ur_description -->
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="shoulder_link"/>
  <joint name="shoulder_link_dh" type="fixed">
    <!-- DH row 1: a = 0 m, alpha = 1.5707963267948966 rad, d = 0.089159 m (UR's DH article, UR5) -->
    <parent link="shoulder_link"/>
    <child link="shoulder_link_dh_frame"/>
    <origin xyz="0 0 0.089159" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="shoulder_link_dh_frame">
    <!-- link 1: mass, com from UR's DH/dynamics article; inertia APPROXIMATE: uniform cylinder r = 0.06 m, L = 0.15 m along y of DH frame 1 -->
    <inertial>
      <origin xyz="0 -0.02561 0.00193" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267499999999999" ixy="0" ixz="0" iyy="0.00666" iyz="0" izz="0.010267499999999999"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <!-- joint 2: about z of DH frame 1; limits: UR5 data sheet (+-360 deg, 180 deg/s); effort from ROS-Industrial ur_description -->
    <parent link="shoulder_link_dh_frame"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="upper_arm_link"/>
  <joint name="upper_arm_link_dh" type="fixed">
    <!-- DH row 2: a = -0.425 m, alpha = 0 rad, d = 0 m (UR's DH article, UR5) -->
    <parent link="upper_arm_link"/>
    <child link="upper_arm_link_dh_frame"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
  </joint>
  <link name="upper_arm_link_dh_frame">
    <!-- link 2: mass, com from UR's DH/dynamics article; inertia APPROXIMATE: uniform cylinder r = 0.06 m, L = 0.425 m along x of DH frame 2 -->
    <inertial>
      <origin xyz="0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.13388583541666668" iyz="0" izz="0.13388583541666668"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <!-- joint 3: about z of DH frame 2; limits: UR5 data sheet (+-360 deg, 180 deg/s); effort from ROS-Industrial ur_description -->
    <parent link="upper_arm_link_dh_frame"/>
    <child link="forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="forearm_link"/>
  <joint name="forearm_link_dh" type="fixed">
    <!-- DH row 3: a = -0.39225 m, alpha = 0 rad, d = 0 m (UR's DH article, UR5) -->
    <parent link="forearm_link"/>
    <child link="forearm_link_dh_frame"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
  </joint>
  <link name="forearm_link_dh_frame">
    <!-- link 3: mass, com from UR's DH/dynamics article; inertia APPROXIMATE: uniform cylinder r = 0.06 m, L = 0.39225 m along x of DH frame 3 -->
    <inertial>
      <origin xyz="0.15 0 0.0265" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.004095" ixy="0" ixz="0" iyy="0.031216803515624992" iyz="0" izz="0.031216803515624992"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <!-- joint 4: about z of DH frame 3; limits: UR5 data sheet (+-360 deg, 180 deg/s); effort from ROS-Industrial ur_description -->
    <parent link="forearm_link_dh_frame"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_1_link"/>
  <joint name="wrist_1_link_dh" type="fixed">
    <!-- DH row 4: a = 0 m, alpha = 1.5707963267948966 rad, d = 0.10915 m (UR's DH article, UR5) -->
    <parent link="wrist_1_link"/>
    <child link="wrist_1_link_dh_frame"/>
    <origin xyz="0 0 0.10915" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="wrist_1_link_dh_frame">
    <!-- link 4: mass, com from UR's DH/dynamics article; inertia APPROXIMATE: uniform cylinder r = 0.045 m, L = 0.12 m along y of DH frame 4 -->
    <inertial>
      <origin xyz="0 -0.0018 0.01634" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207991875" ixy="0" ixz="0" iyy="0.0012342375" iyz="0" izz="0.00207991875"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <!-- joint 5: about z of DH frame 4; limits: UR5 data sheet (+-360 deg, 180 deg/s); effort from ROS-Industrial ur_description -->
    <parent link="wrist_1_link_dh_frame"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_2_link"/>
  <joint name="wrist_2_link_dh" type="fixed">
    <!-- DH row 5: a = 0 m, alpha = -1.5707963267948966 rad, d = 0.09465 m (UR's DH article, UR5) -->
    <parent link="wrist_2_link"/>
    <child link="wrist_2_link_dh_frame"/>
    <origin xyz="0 0 0.09465" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="wrist_2_link_dh_frame">
    <!-- link 5: mass, com from UR's DH/dynamics article; inertia APPROXIMATE: uniform cylinder r = 0.045 m, L = 0.12 m along y of DH frame 5 -->
    <inertial>
      <origin xyz="0 0.0018 0.01634" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207991875" ixy="0" ixz="0" iyy="0.0012342375" iyz="0" izz="0.00207991875"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <!-- joint 6: about z of DH frame 5; limits: UR5 data sheet (+-360 deg, 180 deg/s); effort from ROS-Industrial ur_description -->
    <parent link="wrist_2_link_dh_frame"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_3_link"/>
  <joint name="wrist_3_link_dh" type="fixed">
    <!-- DH row 6: a = 0 m, alpha = 0 rad, d = 0.0823 m (UR's DH article, UR5) -->
    <parent link="wrist_3_link"/>
    <child link="wrist_3_link_dh_frame"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
  <link name="wrist_3_link_dh_frame">
    <!-- link 6: mass, com from UR's DH/dynamics article; inertia APPROXIMATE: uniform cylinder r = 0.0375 m, L = 0.0345 m along z of DH frame 6 -->
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.469592500000002e-05" ixy="0" ixz="0" iyy="8.469592500000002e-05" iyz="0" izz="0.0001321171875"/>
    </inertial>
  </link>
</robot>
