<?xml version="1.0"?>
<!-- Barrett WAM 7-DOF arm (no hand). Written by scripts/make_arm_urdfs.py; do not edit by hand.
     Kinematics: Barrett Technology's standard DH table of the 7-DOF WAM (libbarrett's wam7).
     Masses, centres of mass, inertias: Barrett, 'WAM Inertial Specifications' (AC-02), in DH frames.
     Joint ranges: APPROXIMATE (WAM user manual). Not modelled: motor rotor inertias reflected
     through the cable drives, and friction (none published; both matter on the real arm).
     Sources and approximations: docs/robot.md, "Robots of real arms". -->
<robot name="wam7">
  <link name="wam_base"/>
  <joint name="wam_j1" type="revolute">
    <!-- joint 1: about z of DH frame 0; limits: Barrett WAM user manual, APPROXIMATE; effort and velocity 0 = not given -->
    <parent link="wam_base"/>
    <child link="wam_link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="0" velocity="0"/>
  </joint>
  <link name="wam_link1"/>
  <joint name="wam_link1_dh" type="fixed">
    <!-- DH row 1: a = 0 m, alpha = -1.5707963267948966 rad, d = 0 m (Barrett WAM 7-DOF DH table) -->
    <parent link="wam_link1"/>
    <child link="wam_link1_dh_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="wam_link1_dh_frame">
    <!-- link 1: Barrett, WAM Inertial Specifications (AC-02) -->
    <inertial>
      <origin xyz="-0.00443422 0.12189039 -0.00066489" rpy="0 0 0"/>
      <mass value="10.76768767"/>
      <inertia ixx="0.13488033" ixy="-0.00213041" ixz="-0.00012485" iyy="0.11328369" iyz="0.00068555" izz="0.0904633"/>
    </inertial>
  </link>
  <joint name="wam_j2" type="revolute">
    <!-- joint 2: about z of DH frame 1; limits: Barrett WAM user manual, APPROXIMATE; effort and velocity 0 = not given -->
    <parent link="wam_link1_dh_frame"/>
    <child link="wam_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="0" velocity="0"/>
  </joint>
  <link name="wam_link2"/>
  <joint name="wam_link2_dh" type="fixed">
    <!-- DH row 2: a = 0 m, alpha = 1.5707963267948966 rad, d = 0 m (Barrett WAM 7-DOF DH table) -->
    <parent link="wam_link2"/>
    <child link="wam_link2_dh_frame"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="wam_link2_dh_frame">
    <!-- link 2: Barrett, WAM Inertial Specifications (AC-02) -->
    <inertial>
      <origin xyz="-0.00236983 0.03105614 0.01542114" rpy="0 0 0"/>
      <mass value="3.87493756"/>
      <inertia ixx="0.02140958" ixy="0.00027172" ixz="2.461e-05" iyy="0.01377875" iyz="-0.0018192" izz="0.01558906"/>
    </inertial>
  </link>
  <joint name="wam_j3" type="revolute">
    <!-- joint 3: about z of DH frame 2; limits: Barrett WAM user manual, APPROXIMATE; effort and velocity 0 = not given -->
    <parent link="wam_link2_dh_frame"/>
    <child link="wam_link3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="0" velocity="0"/>
  </joint>
  <link name="wam_link3"/>
  <joint name="wam_link3_dh" type="fixed">
    <!-- DH row 3: a = 0.045 m, alpha = -1.5707963267948966 rad, d = 0.55 m (Barrett WAM 7-DOF DH table) -->
    <parent link="wam_link3"/>
    <child link="wam_link3_dh_frame"/>
    <origin xyz="0.045 0 0.55" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="wam_link3_dh_frame">
    <!-- link 3: Barrett, WAM Inertial Specifications (AC-02) -->
    <inertial>
      <origin xyz="-0.03825858 0.2075077 3.309e-05" rpy="0 0 0"/>
      <mass value="1.80228141"/>
      <inertia ixx="0.05911077" ixy="-0.00249612" ixz="7.38e-06" iyy="0.0032455" iyz="-1.767e-05" izz="0.05927043"/>
    </inertial>
  </link>
  <joint name="wam_j4" type="revolute">
    <!-- joint 4: about z of DH frame 3; limits: Barrett WAM user manual, APPROXIMATE; effort and velocity 0 = not given -->
    <parent link="wam_link3_dh_frame"/>
    <child link="wam_link4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.9" upper="3.1" effort="0" velocity="0"/>
  </joint>
  <link name="wam_link4"/>
  <joint name="wam_link4_dh" type="fixed">
    <!-- DH row 4: a = -0.045 m, alpha = 1.5707963267948966 rad, d = 0 m (Barrett WAM 7-DOF DH table) -->
    <parent link="wam_link4"/>
    <child link="wam_link4_dh_frame"/>
    <origin xyz="-0.045 0 0" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="wam_link4_dh_frame">
    <!-- link 4: Barrett, WAM Inertial Specifications (AC-02) -->
    <inertial>
      <origin xyz="0.00498512 -0.00022942 0.13271662" rpy="0 0 0"/>
      <mass value="2.40016804"/>
      <inertia ixx="0.01491672" ixy="1.741e-05" ixz="-0.00150604" iyy="0.01482922" iyz="-2.109e-05" izz="0.00294463"/>
    </inertial>
  </link>
  <joint name="wam_j5" type="revolute">
    <!-- joint 5: about z of DH frame 4; limits: Barrett WAM user manual, APPROXIMATE; effort and velocity 0 = not given -->
    <parent link="wam_link4_dh_frame"/>
    <child link="wam_link5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.76" upper="1.24" effort="0" velocity="0"/>
  </joint>
  <link name="wam_link5"/>
  <joint name="wam_link5_dh" type="fixed">
    <!-- DH row 5: a = 0 m, alpha = -1.5707963267948966 rad, d = 0.3 m (Barrett WAM 7-DOF DH table) -->
    <parent link="wam_link5"/>
    <child link="wam_link5_dh_frame"/>
    <origin xyz="0 0 0.3" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="wam_link5_dh_frame">
    <!-- link 5: Barrett, WAM Inertial Specifications (AC-02) -->
    <inertial>
      <origin xyz="8.921e-05 0.00511217 0.00435824" rpy="0 0 0"/>
      <mass value="0.12376019"/>
      <inertia ixx="5.029e-05" ixy="2e-07" ixz="-5e-08" iyy="7.582e-05" iyz="-3.59e-06" izz="6.27e-05"/>
    </inertial>
  </link>
  <joint name="wam_j6" type="revolute">
    <!-- joint 6: about z of DH frame 5; limits: Barrett WAM user manual, APPROXIMATE; effort and velocity 0 = not given -->
    <parent link="wam_link5_dh_frame"/>
    <child link="wam_link6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="0" velocity="0"/>
  </joint>
  <link name="wam_link6"/>
  <joint name="wam_link6_dh" type="fixed">
    <!-- DH row 6: a = 0 m, alpha = 1.5707963267948966 rad, d = 0 m (Barrett WAM 7-DOF DH table) -->
    <parent link="wam_link6"/>
    <child link="wam_link6_dh_frame"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="wam_link6_dh_frame">
    <!-- link 6: Barrett, WAM Inertial Specifications (AC-02) -->
    <inertial>
      <origin xyz="-0.00012262 -0.01703194 0.02468336" rpy="0 0 0"/>
      <mass value="0.41797364"/>
      <inertia ixx="0.00055516" ixy="6.1e-07" ixz="-7.4e-07" iyy="0.00024367" iyz="-4.59e-05" izz="0.00045358"/>
    </inertial>
  </link>
  <joint name="wam_j7" type="revolute">
    <!-- joint 7: about z of DH frame 6; limits: Barrett WAM user manual, APPROXIMATE; effort and velocity 0 = not given -->
    <parent link="wam_link6_dh_frame"/>
    <child link="wam_link7"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="0" velocity="0"/>
  </joint>
  <link name="wam_link7"/>
  <joint name="wam_link7_dh" type="fixed">
    <!-- DH row 7: a = 0 m, alpha = 0 rad, d = 0.06 m (Barrett WAM 7-DOF DH table) -->
    <parent link="wam_link7"/>
    <child link="wam_link7_dh_frame"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="wam_link7_dh_frame">
    <!-- link 7: Barrett, WAM Inertial Specifications (AC-02) -->
    <inertial>
      <origin xyz="-7.974e-05 0.00016313 -0.00323552" rpy="0 0 0"/>
      <mass value="0.06864753"/>
      <inertia ixx="3.773e-05" ixy="-1.9e-07" ixz="0" iyy="3.806e-05" iyz="0" izz="7.408e-05"/>
    </inertial>
  </link>
</robot>
