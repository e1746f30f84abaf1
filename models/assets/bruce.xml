<mujoco model="bruce">
  <compiler angle="radian" autolimits="true" />
  <option timestep="0.001" integrator="implicitfast" cone="pyramidal" />
  <default>
    <geom solref="0.005 1" solimp="0.9 0.95 0.001" />
  </default>
  <visual>
    <global offwidth="800" offheight="600" />
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.6 0.65" rgb2="0.45 0.5 0.55" width="256" height="256" />
    <material name="grid" texture="grid" texrepeat="8 8" />
  </asset>
  <worldbody>
    <light pos="0 -1 3" dir="0 0.3 -1" directional="true" />
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="1" friction="1 0.005 0.0001" condim="3" />
    <body name="base_link" pos="0 0 0.45">
      <freejoint name="root" />
      <inertial pos="0.02259605 -0.00011305 0.06140054" mass="1.31688922" fullinertia="0.0133543 0.01023631 0.005471 -3.36e-06 0.00182725 -1.163e-05" />
      <geom name="pelvis" type="box" pos="0.02 0 0.06" size="0.055 0.085 0.075" rgba="0.75 0.75 0.8 1" contype="8" conaffinity="1" group="3" density="0" />
      <site name="imu" pos="0 0 0" size="0.01" />
      <body name="hip_yaw_link_l" pos="0.029216 0.075855745 -0.039765" quat="0.707106781187 0 0 -0.707106781187">
        <inertial pos="0 -0.00020849 0.00528032" mass="0.63738621" fullinertia="0.0004852 0.0016181 0.00152105 0 -1.6e-07 -7.5e-06" />
        <joint name="hip_yaw_l" type="hinge" axis="0 0 1" range="-1.57079632679 1.57079632679" armature="0.00182" damping="0.0011" frictionloss="0.066" />
        <geom type="cylinder" pos="0 0 0.02" size="0.025 0.02" rgba="0.3 0.3 0.35 1" contype="0" conaffinity="0" group="1" density="0" />
        <body name="hip_pitch_link_l" pos="0 0 0" quat="0.707106781187 0 0.707106781187 0">
          <inertial pos="0 6.88e-06 0" mass="0.0129553" fullinertia="9.1e-07 9.1e-07 4.7e-07 0 0 0" />
          <joint name="hip_pitch_l" type="hinge" axis="0 0 1" range="-0.4 2.5" armature="0.00364" damping="0.0011" frictionloss="0.066" />
          <body name="hip_roll_link_l" pos="0 0 0" quat="-0.707106781187 0.707106781187 0 0">
            <inertial pos="0.139 -0.00037269 -0.00649" mass="0.66351862" fullinertia="0.000442 0.016 0.0157 -7.29e-05 -0.000291 -1.11e-06" />
            <joint name="hip_roll_l" type="hinge" axis="0 0 1" range="-0.785398163397 0.785398163397" armature="0.00364" damping="0.0011" frictionloss="0.066" />
            <geom name="thigh_l" type="capsule" fromto="0.03 0 0 0.179949408 0 0" size="0.022" rgba="0.85 0.45 0.1 1" contype="2" conaffinity="5" group="3" density="0" />
            <body name="knee_pitch_link_l" pos="0.204949408 0 0" quat="0.707106781187 0.707106781187 0 0">
              <inertial pos="0.07309957 0.01781024 -0.00219767" mass="0.09526543" fullinertia="0.00010799 0.00101705 0.0010792 5.259e-05 -1.742e-05 6.07e-06" />
              <joint name="knee_pitch_l" type="hinge" axis="0 0 1" range="-2.5 0" armature="0.00364" damping="0.0011" frictionloss="0.066" />
              <geom name="shank_l" type="capsule" fromto="0.025 0 0 0.169880614 0 0" size="0.016" rgba="0.3 0.3 0.35 1" contype="2" conaffinity="5" group="3" density="0" />
              <body name="ankle_pitch_link_l" pos="0.199880614 0 0" quat="1 0 0 0">
                <inertial pos="0.01233982 0.00253004 -0.00030441" mass="0.02748291" fullinertia="2.042e-05 6.27e-06 2.602e-05 2.91e-06 3e-08 2.4e-07" />
                <joint name="ankle_pitch_l" type="hinge" axis="0 0 1" range="-1.5 1.5" armature="0.00182" damping="0.0011" frictionloss="0.066" />
                <geom type="box" pos="0.015 0.0075 -4.5924254968e-19" quat="0.5 -0.5 -0.5 0.5" size="0.0475 0.012 0.008" rgba="0.2 0.2 0.25 1" contype="0" conaffinity="0" group="1" density="0" />
                <geom name="toe_l" type="sphere" pos="0.025 0.05 1.53080849893e-18" size="0.005" rgba="0.9 0.1 0.1 1" condim="3" friction="1 0.005 0.0001" contype="2" conaffinity="5" group="3" density="0" />
                <site name="toe_l" pos="0.025 0.05 1.53080849893e-18" size="0.004" />
                <geom name="heel_l" type="sphere" pos="0.025 -0.035 -3.67394039744e-18" size="0.005" rgba="0.9 0.1 0.1 1" condim="3" friction="1 0.005 0.0001" contype="2" conaffinity="5" group="3" density="0" />
                <site name="heel_l" pos="0.025 -0.035 -3.67394039744e-18" size="0.004" />
                <site name="ankle_l" pos="0 0 0" size="0.004" />
                <site name="sole_l" pos="0.03 0 -1.83697019872e-18" quat="0.5 -0.5 -0.5 0.5" size="0.004" />
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="hip_yaw_link_r" pos="0.029216 -0.075855745 -0.039765" quat="0.707106781187 0 0 -0.707106781187">
        <inertial pos="2.71e-06 -0.00024824 0.00522427" mass="0.63756264" fullinertia="0.00048541 0.00161689 0.00152129 1.12e-06 1.74e-06 -7.02e-06" />
        <joint name="hip_yaw_r" type="hinge" axis="0 0 1" range="-1.57079632679 1.57079632679" armature="0.00182" damping="0.0011" frictionloss="0.066" />
        <geom type="cylinder" pos="0 0 0.02" size="0.025 0.02" rgba="0.3 0.3 0.35 1" contype="0" conaffinity="0" group="1" density="0" />
        <body name="hip_pitch_link_r" pos="0 0 0" quat="0.707106781187 0 0.707106781187 0">
          <inertial pos="0 6.88e-06 0" mass="0.0129553" fullinertia="9.1e-07 9.1e-07 4.7e-07 0 0 0" />
          <joint name="hip_pitch_r" type="hinge" axis="0 0 1" range="-0.4 2.5" armature="0.00364" damping="0.0011" frictionloss="0.066" />
          <body name="hip_roll_link_r" pos="0 0 0" quat="-0.707106781187 0.707106781187 0 0">
            <inertial pos="0.139 0.00037269 -0.00649" mass="0.66351862" fullinertia="0.000442 0.016 0.0157 7.29e-05 -0.000291 1.11e-06" />
            <joint name="hip_roll_r" type="hinge" axis="0 0 1" range="-0.785398163397 0.785398163397" armature="0.00364" damping="0.0011" frictionloss="0.066" />
            <geom name="thigh_r" type="capsule" fromto="0.03 0 0 0.179949408 0 0" size="0.022" rgba="0.85 0.45 0.1 1" contype="4" conaffinity="3" group="3" density="0" />
            <body name="knee_pitch_link_r" pos="0.204949408 0 0" quat="0.707106781187 0.707106781187 0 0">
              <inertial pos="0.07293079 0.01746447 0.00216432" mass="0.09566544" fullinertia="0.00010962 0.00101941 0.00108317 5.276e-05 1.568e-05 -6.68e-06" />
              <joint name="knee_pitch_r" type="hinge" axis="0 0 1" range="-2.5 0" armature="0.00364" damping="0.0011" frictionloss="0.066" />
              <geom name="shank_r" type="capsule" fromto="0.025 0 0 0.169880614 0 0" size="0.016" rgba="0.3 0.3 0.35 1" contype="4" conaffinity="3" group="3" density="0" />
              <body name="ankle_pitch_link_r" pos="0.199880614 0 0" quat="1 0 0 0">
                <inertial pos="0.0120775 0.0019746 0.00029511" mass="0.02762647" fullinertia="2.043e-05 6.2e-06 2.588e-05 2.87e-06 -3e-08 -2.4e-07" />
                <joint name="ankle_pitch_r" type="hinge" axis="0 0 1" range="-1.5 1.5" armature="0.00182" damping="0.0011" frictionloss="0.066" />
                <geom type="box" pos="0.015 0.0075 -4.5924254968e-19" quat="0.5 -0.5 -0.5 0.5" size="0.0475 0.012 0.008" rgba="0.2 0.2 0.25 1" contype="0" conaffinity="0" group="1" density="0" />
                <geom name="toe_r" type="sphere" pos="0.025 0.05 1.53080849893e-18" size="0.005" rgba="0.9 0.1 0.1 1" condim="3" friction="1 0.005 0.0001" contype="4" conaffinity="3" group="3" density="0" />
                <site name="toe_r" pos="0.025 0.05 1.53080849893e-18" size="0.004" />
                <geom name="heel_r" type="sphere" pos="0.025 -0.035 -3.67394039744e-18" size="0.005" rgba="0.9 0.1 0.1 1" condim="3" friction="1 0.005 0.0001" contype="4" conaffinity="3" group="3" density="0" />
                <site name="heel_r" pos="0.025 -0.035 -3.67394039744e-18" size="0.004" />
                <site name="ankle_r" pos="0 0 0" size="0.004" />
                <site name="sole_r" pos="0.03 0 -1.83697019872e-18" quat="0.5 -0.5 -0.5 0.5" size="0.004" />
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="shoulder_pitch_link_r" pos="0.029216 -0.12375 0.152985" quat="0.5 0.5 -0.5 0.5">
        <inertial pos="0 -0.00038323 -0.01413682" mass="0.04931686" fullinertia="2.507e-05 2.403e-05 8.32e-06 0 0 1.8e-07" />
        <joint name="shoulder_pitch_r" type="hinge" axis="0 0 1" range="-3.14159265359 3.14159265359" armature="0.00182" damping="0.05" frictionloss="0" />
        <body name="shoulder_roll_link_r" pos="0 0 0" quat="0.5 0.5 -0.5 0.5">
          <inertial pos="0.05709386 -0.00419463 0.00093738" mass="0.024" fullinertia="7.75e-06 0.00012556 0.00012619 -6.9e-06 2.62e-06 -1.1e-07" />
          <joint name="shoulder_roll_r" type="hinge" axis="0 0 1" range="-1.57079632679 1.9" armature="0.00182" damping="0.05" frictionloss="0" />
          <geom type="capsule" fromto="0.01 0 0 0.1 0 0" size="0.015" rgba="0.75 0.75 0.8 1" contype="8" conaffinity="1" group="3" density="0" />
          <body name="elbow_pitch_link_r" pos="0.1146 -0.005 0.005" quat="0.707106781187 0.707106781187 0 0">
            <inertial pos="0.02178843 0 0.0003604" mass="0.05244037" fullinertia="7.53e-06 7.261e-05 7.1e-05 0 1.8e-07 0" />
            <joint name="elbow_pitch_r" type="hinge" axis="0 0 1" range="-2.3 2.3" armature="0.00182" damping="0.05" frictionloss="0" />
            <geom type="capsule" fromto="0.01 0 0 0.1 0 0" size="0.014" rgba="0.85 0.45 0.1 1" contype="8" conaffinity="1" group="3" density="0" />
          </body>
        </body>
      </body>
      <body name="shoulder_pitch_link_l" pos="0.029216 0.12375 0.152985" quat="0.5 -0.5 0.5 0.5">
        <inertial pos="0 0.00038323 -0.01413682" mass="0.04931686" fullinertia="2.507e-05 2.403e-05 8.32e-06 0 0 -1.8e-07" />
        <joint name="shoulder_pitch_l" type="hinge" axis="0 0 1" range="-3.14159265359 3.14159265359" armature="0.00182" damping="0.05" frictionloss="0" />
        <body name="shoulder_roll_link_l" pos="0 0 0" quat="0.5 0.5 -0.5 0.5">
          <inertial pos="0.05709387 0.00419463 0.00094155" mass="0.03136525" fullinertia="1.01e-05 0.00016409 0.00016491 9.02e-06 3.42e-06 1.5e-07" />
          <joint name="shoulder_roll_l" type="hinge" axis="0 0 1" range="-1.9 1.57079632679" armature="0.00182" damping="0.05" frictionloss="0" />
          <geom type="capsule" fromto="0.01 0 0 0.1 0 0" size="0.015" rgba="0.75 0.75 0.8 1" contype="8" conaffinity="1" group="3" density="0" />
          <body name="elbow_pitch_link_l" pos="0.1146 0.005 0.005" quat="-0.707106781187 0.707106781187 0 0">
            <inertial pos="0.02178843 0 0.0003604" mass="0.05244037" fullinertia="7.53e-06 7.261e-05 7.1e-05 0 1.8e-07 0" />
            <joint name="elbow_pitch_l" type="hinge" axis="0 0 1" range="-2.3 2.3" armature="0.00182" damping="0.05" frictionloss="0" />
            <geom type="capsule" fromto="0.01 0 0 0.1 0 0" size="0.014" rgba="0.85 0.45 0.1 1" contype="8" conaffinity="1" group="3" density="0" />
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="hip_yaw_l" joint="hip_yaw_l" ctrlrange="-50 50" />
    <motor name="hip_pitch_l" joint="hip_pitch_l" ctrlrange="-50 50" />
    <motor name="hip_roll_l" joint="hip_roll_l" ctrlrange="-50 50" />
    <motor name="knee_pitch_l" joint="knee_pitch_l" ctrlrange="-50 50" />
    <motor name="ankle_pitch_l" joint="ankle_pitch_l" ctrlrange="-50 50" />
    <motor name="hip_yaw_r" joint="hip_yaw_r" ctrlrange="-50 50" />
    <motor name="hip_pitch_r" joint="hip_pitch_r" ctrlrange="-50 50" />
    <motor name="hip_roll_r" joint="hip_roll_r" ctrlrange="-50 50" />
    <motor name="knee_pitch_r" joint="knee_pitch_r" ctrlrange="-50 50" />
    <motor name="ankle_pitch_r" joint="ankle_pitch_r" ctrlrange="-50 50" />
    <motor name="shoulder_pitch_r" joint="shoulder_pitch_r" ctrlrange="-50 50" />
    <motor name="shoulder_roll_r" joint="shoulder_roll_r" ctrlrange="-50 50" />
    <motor name="elbow_pitch_r" joint="elbow_pitch_r" ctrlrange="-50 50" />
    <motor name="shoulder_pitch_l" joint="shoulder_pitch_l" ctrlrange="-50 50" />
    <motor name="shoulder_roll_l" joint="shoulder_roll_l" ctrlrange="-50 50" />
    <motor name="elbow_pitch_l" joint="elbow_pitch_l" ctrlrange="-50 50" />
  </actuator>
  <sensor>
    <gyro name="imu_gyro" site="imu" />
    <accelerometer name="imu_acc" site="imu" />
    <framequat name="imu_quat" objtype="site" objname="imu" />
  </sensor>
  <keyframe>
    <key name="stand" qpos="0 0 0.429996706999 1 0 0 0 0.008243 0.469268 -0.018225 -0.947148 0.477813 -0.008243 0.469268 0.018225 -0.947148 0.477813 -0.7 1.3 2 0.7 -1.3 -2" />
  </keyframe>
</mujoco>
