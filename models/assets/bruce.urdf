<?xml version="1.0"?>
<robot name="bruce">
  <link name="base_link">
    <inertial>
      <origin xyz="0.02259605 -0.00011305 0.06140054" rpy="0 0 0" />
      <mass value="1.31688922" />
      <inertia ixx="0.0133543" ixy="-3.36e-06" ixz="0.00182725" iyy="0.01023631" iyz="-1.163e-05" izz="0.005471" />
    </inertial>
  </link>
  <link name="hip_yaw_link_l">
    <inertial>
      <origin xyz="0 -0.00020849 0.00528032" rpy="0 0 0" />
      <mass value="0.63738621" />
      <inertia ixx="0.0004852" ixy="0" ixz="-1.6e-07" iyy="0.0016181" iyz="-7.5e-06" izz="0.00152105" />
    </inertial>
  </link>
  <joint name="hip_yaw_l" type="revolute">
    <origin xyz="0.029216 0.075855745 -0.039765" rpy="0 0 -1.57079632679" />
    <parent link="base_link" />
    <child link="hip_yaw_link_l" />
    <axis xyz="0 0 1" />
    <limit lower="-1.57079633" upper="1.57079633" effort="10.5" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="hip_pitch_link_l">
    <inertial>
      <origin xyz="0 6.88e-06 0" rpy="0 0 0" />
      <mass value="0.0129553" />
      <inertia ixx="9.1e-07" ixy="0" ixz="0" iyy="9.1e-07" iyz="0" izz="4.7e-07" />
    </inertial>
  </link>
  <joint name="hip_pitch_l" type="revolute">
    <origin xyz="0 0 0" rpy="0 1.57079632679 0" />
    <parent link="hip_yaw_link_l" />
    <child link="hip_pitch_link_l" />
    <axis xyz="0 0 1" />
    <limit lower="-0.4" upper="2.5" effort="21" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="hip_roll_link_l">
    <inertial>
      <origin xyz="0.139 -0.00037269 -0.00649" rpy="0 0 0" />
      <mass value="0.66351862" />
      <inertia ixx="0.000442" ixy="-7.29e-05" ixz="-0.000291" iyy="0.016" iyz="-1.11e-06" izz="0.0157" />
    </inertial>
  </link>
  <joint name="hip_roll_l" type="revolute">
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0" />
    <parent link="hip_pitch_link_l" />
    <child link="hip_roll_link_l" />
    <axis xyz="0 0 1" />
    <limit lower="-0.785398163" upper="0.785398163" effort="21" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="knee_pitch_link_l">
    <inertial>
      <origin xyz="0.07309957 0.01781024 -0.00219767" rpy="0 0 0" />
      <mass value="0.09526543" />
      <inertia ixx="0.00010799" ixy="5.259e-05" ixz="-1.742e-05" iyy="0.00101705" iyz="6.07e-06" izz="0.0010792" />
    </inertial>
  </link>
  <joint name="knee_pitch_l" type="revolute">
    <origin xyz="0.204949408 0 0" rpy="1.57079632679 0 0" />
    <parent link="hip_roll_link_l" />
    <child link="knee_pitch_link_l" />
    <axis xyz="0 0 1" />
    <limit lower="-2.5" upper="0" effort="10.5" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="ankle_pitch_link_l">
    <inertial>
      <origin xyz="0.01233982 0.00253004 -0.00030441" rpy="0 0 0" />
      <mass value="0.02748291" />
      <inertia ixx="2.042e-05" ixy="2.91e-06" ixz="3e-08" iyy="6.27e-06" iyz="2.4e-07" izz="2.602e-05" />
    </inertial>
  </link>
  <joint name="ankle_pitch_l" type="revolute">
    <origin xyz="0.199880614 0 0" rpy="0 0 0" />
    <parent link="knee_pitch_link_l" />
    <child link="ankle_pitch_link_l" />
    <axis xyz="0 0 1" />
    <limit lower="-1.5" upper="1.5" effort="10.5" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="hip_yaw_link_r">
    <inertial>
      <origin xyz="2.71e-06 -0.00024824 0.00522427" rpy="0 0 0" />
      <mass value="0.63756264" />
      <inertia ixx="0.00048541" ixy="1.12e-06" ixz="1.74e-06" iyy="0.00161689" iyz="-7.02e-06" izz="0.00152129" />
    </inertial>
  </link>
  <joint name="hip_yaw_r" type="revolute">
    <origin xyz="0.029216 -0.075855745 -0.039765" rpy="0 0 -1.57079632679" />
    <parent link="base_link" />
    <child link="hip_yaw_link_r" />
    <axis xyz="0 0 1" />
    <limit lower="-1.57079633" upper="1.57079633" effort="10.5" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="hip_pitch_link_r">
    <inertial>
      <origin xyz="0 6.88e-06 0" rpy="0 0 0" />
      <mass value="0.0129553" />
      <inertia ixx="9.1e-07" ixy="0" ixz="0" iyy="9.1e-07" iyz="0" izz="4.7e-07" />
    </inertial>
  </link>
  <joint name="hip_pitch_r" type="revolute">
    <origin xyz="0 0 0" rpy="0 1.57079632679 0" />
    <parent link="hip_yaw_link_r" />
    <child link="hip_pitch_link_r" />
    <axis xyz="0 0 1" />
    <limit lower="-0.4" upper="2.5" effort="21" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="hip_roll_link_r">
    <inertial>
      <origin xyz="0.139 0.00037269 -0.00649" rpy="0 0 0" />
      <mass value="0.66351862" />
      <inertia ixx="0.000442" ixy="7.29e-05" ixz="-0.000291" iyy="0.016" iyz="1.11e-06" izz="0.0157" />
    </inertial>
  </link>
  <joint name="hip_roll_r" type="revolute">
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0" />
    <parent link="hip_pitch_link_r" />
    <child link="hip_roll_link_r" />
    <axis xyz="0 0 1" />
    <limit lower="-0.785398163" upper="0.785398163" effort="21" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="knee_pitch_link_r">
    <inertial>
      <origin xyz="0.07293079 0.01746447 0.00216432" rpy="0 0 0" />
      <mass value="0.09566544" />
      <inertia ixx="0.00010962" ixy="5.276e-05" ixz="1.568e-05" iyy="0.00101941" iyz="-6.68e-06" izz="0.00108317" />
    </inertial>
  </link>
  <joint name="knee_pitch_r" type="revolute">
    <origin xyz="0.204949408 0 0" rpy="1.57079632679 0 0" />
    <parent link="hip_roll_link_r" />
    <child link="knee_pitch_link_r" />
    <axis xyz="0 0 1" />
    <limit lower="-2.5" upper="0" effort="10.5" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="ankle_pitch_link_r">
    <inertial>
      <origin xyz="0.0120775 0.0019746 0.00029511" rpy="0 0 0" />
      <mass value="0.02762647" />
      <inertia ixx="2.043e-05" ixy="2.87e-06" ixz="-3e-08" iyy="6.2e-06" iyz="-2.4e-07" izz="2.588e-05" />
    </inertial>
  </link>
  <joint name="ankle_pitch_r" type="revolute">
    <origin xyz="0.199880614 0 0" rpy="0 0 0" />
    <parent link="knee_pitch_link_r" />
    <child link="ankle_pitch_link_r" />
    <axis xyz="0 0 1" />
    <limit lower="-1.5" upper="1.5" effort="10.5" velocity="30" />
    <dynamics damping="0.0011" friction="0.066" />
  </joint>
  <link name="shoulder_pitch_link_r">
    <inertial>
      <origin xyz="0 -0.00038323 -0.01413682" rpy="0 0 0" />
      <mass value="0.04931686" />
      <inertia ixx="2.507e-05" ixy="0" ixz="0" iyy="2.403e-05" iyz="1.8e-07" izz="8.32e-06" />
    </inertial>
  </link>
  <joint name="shoulder_pitch_r" type="revolute">
    <origin xyz="0.029216 -0.12375 0.152985" rpy="1.57079632679 -1.57079632679 0" />
    <parent link="base_link" />
    <child link="shoulder_pitch_link_r" />
    <axis xyz="0 0 1" />
    <limit lower="-3.14159265" upper="3.14159265" effort="10.5" velocity="30" />
    <dynamics damping="0.05" friction="0" />
  </joint>
  <link name="shoulder_roll_link_r">
    <inertial>
      <origin xyz="0.05709386 -0.00419463 0.00093738" rpy="0 0 0" />
      <mass value="0.024" />
      <inertia ixx="7.75e-06" ixy="-6.9e-06" ixz="2.62e-06" iyy="0.00012556" iyz="-1.1e-07" izz="0.00012619" />
    </inertial>
  </link>
  <joint name="shoulder_roll_r" type="revolute">
    <origin xyz="0 0 0" rpy="1.57079632679 -1.57079632679 0" />
    <parent link="shoulder_pitch_link_r" />
    <child link="shoulder_roll_link_r" />
    <axis xyz="0 0 1" />
    <limit lower="-1.57079633" upper="1.9" effort="10.5" velocity="30" />
    <dynamics damping="0.05" friction="0" />
  </joint>
  <link name="elbow_pitch_link_r">
    <inertial>
      <origin xyz="0.02178843 0 0.0003604" rpy="0 0 0" />
      <mass value="0.05244037" />
      <inertia ixx="7.53e-06" ixy="0" ixz="1.8e-07" iyy="7.261e-05" iyz="0" izz="7.1e-05" />
    </inertial>
  </link>
  <joint name="elbow_pitch_r" type="revolute">
    <origin xyz="0.1146 -0.005 0.005" rpy="1.57079632679 0 0" />
    <parent link="shoulder_roll_link_r" />
    <child link="elbow_pitch_link_r" />
    <axis xyz="0 0 1" />
    <limit lower="-2.3" upper="2.3" effort="10.5" velocity="30" />
    <dynamics damping="0.05" friction="0" />
  </joint>
  <link name="shoulder_pitch_link_l">
    <inertial>
      <origin xyz="0 0.00038323 -0.01413682" rpy="0 0 0" />
      <mass value="0.04931686" />
      <inertia ixx="2.507e-05" ixy="0" ixz="0" iyy="2.403e-05" iyz="-1.8e-07" izz="8.32e-06" />
    </inertial>
  </link>
  <joint name="shoulder_pitch_l" type="revolute">
    <origin xyz="0.029216 0.12375 0.152985" rpy="-1.57079632679 1.57079632679 0" />
    <parent link="base_link" />
    <child link="shoulder_pitch_link_l" />
    <axis xyz="0 0 1" />
    <limit lower="-3.14159265" upper="3.14159265" effort="10.5" velocity="30" />
    <dynamics damping="0.05" friction="0" />
  </joint>
  <link name="shoulder_roll_link_l">
    <inertial>
      <origin xyz="0.05709387 0.00419463 0.00094155" rpy="0 0 0" />
      <mass value="0.03136525" />
      <inertia ixx="1.01e-05" ixy="9.02e-06" ixz="3.42e-06" iyy="0.00016409" iyz="1.5e-07" izz="0.00016491" />
    </inertial>
  </link>
  <joint name="shoulder_roll_l" type="revolute">
    <origin xyz="0 0 0" rpy="1.57079632679 -1.57079632679 0" />
    <parent link="shoulder_pitch_link_l" />
    <child link="shoulder_roll_link_l" />
    <axis xyz="0 0 1" />
    <limit lower="-1.9" upper="1.57079633" effort="10.5" velocity="30" />
    <dynamics damping="0.05" friction="0" />
  </joint>
  <link name="elbow_pitch_link_l">
    <inertial>
      <origin xyz="0.02178843 0 0.0003604" rpy="0 0 0" />
      <mass value="0.05244037" />
      <inertia ixx="7.53e-06" ixy="0" ixz="1.8e-07" iyy="7.261e-05" iyz="0" izz="7.1e-05" />
    </inertial>
  </link>
  <joint name="elbow_pitch_l" type="revolute">
    <origin xyz="0.1146 0.005 0.005" rpy="-1.57079632679 0 0" />
    <parent link="shoulder_roll_link_l" />
    <child link="elbow_pitch_link_l" />
    <axis xyz="0 0 1" />
    <limit lower="-2.3" upper="2.3" effort="10.5" velocity="30" />
    <dynamics damping="0.05" friction="0" />
  </joint>
  <link name="imu" />
  <joint name="imu_fixed" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <parent link="base_link" />
    <child link="imu" />
  </joint>
  <link name="ankle_l" />
  <joint name="ankle_l_fixed" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <parent link="ankle_pitch_link_l" />
    <child link="ankle_l" />
  </joint>
  <link name="toe_l" />
  <joint name="toe_l_fixed" type="fixed">
    <origin xyz="0.025 0.05 1.53080849893e-18" rpy="-1.57079632679 0 1.57079632679" />
    <parent link="ankle_pitch_link_l" />
    <child link="toe_l" />
  </joint>
  <link name="heel_l" />
  <joint name="heel_l_fixed" type="fixed">
    <origin xyz="0.025 -0.035 -3.67394039744e-18" rpy="-1.57079632679 0 1.57079632679" />
    <parent link="ankle_pitch_link_l" />
    <child link="heel_l" />
  </joint>
  <link name="sole_l" />
  <joint name="sole_l_fixed" type="fixed">
    <origin xyz="0.03 0 -1.83697019872e-18" rpy="-1.57079632679 0 1.57079632679" />
    <parent link="ankle_pitch_link_l" />
    <child link="sole_l" />
  </joint>
  <link name="ankle_r" />
  <joint name="ankle_r_fixed" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <parent link="ankle_pitch_link_r" />
    <child link="ankle_r" />
  </joint>
  <link name="toe_r" />
  <joint name="toe_r_fixed" type="fixed">
    <origin xyz="0.025 0.05 1.53080849893e-18" rpy="-1.57079632679 0 1.57079632679" />
    <parent link="ankle_pitch_link_r" />
    <child link="toe_r" />
  </joint>
  <link name="heel_r" />
  <joint name="heel_r_fixed" type="fixed">
    <origin xyz="0.025 -0.035 -3.67394039744e-18" rpy="-1.57079632679 0 1.57079632679" />
    <parent link="ankle_pitch_link_r" />
    <child link="heel_r" />
  </joint>
  <link name="sole_r" />
  <joint name="sole_r_fixed" type="fixed">
    <origin xyz="0.03 0 -1.83697019872e-18" rpy="-1.57079632679 0 1.57079632679" />
    <parent link="ankle_pitch_link_r" />
    <child link="sole_r" />
  </joint>
</robot>
