<?xml version="1.0"?>
<!--
  PHANToM Omni (SensAble / 3D Systems Touch) as a serial chain from the base to the stylus.
  Six revolute joints: waist, shoulder, elbow (actuated) and the gimbal's yaw, pitch, roll.

  Frames: base at the intersection of the waist and shoulder axes, z up, x forward. At q = 0
  the upper arm points forward (+x), the forearm down (-z) and the stylus forward (+x).
  The elbow angle is relative to the upper arm (a driver reporting the Omni's absolute
  forearm angle theta3 gives q3 = theta3 - theta2). The stylus frame is at the gimbal centre,
  the point OpenHaptics reports as the device position.

  Sources:
  - Link lengths l1 = l2 = 133.35 mm (5.25 in): A. Jarillo-Silva, O. A. Dominguez-Ramirez,
    V. Parra-Vega, J. P. Ordaz-Oliver, "PHANToM OMNI haptic device: kinematic and
    manipulability", CERMA 2009.
  - Every mass, centre of mass, inertia, damping, friction and joint limit below is an
    ESTIMATE (no identified set is published with the paper; its ref. [30] does not list
    them): aluminium links and a plastic stylus of plausible size, rods with I = m L^2 / 12.
    Replace this file with your device's identified parameters for quantitative work.
-->
<robot name="phantom_omni">
  <link name="base"/>

  <!-- estimate: turret rotating with the waist -->
  <link name="turret">
    <inertial>
      <origin xyz="0 0 -0.02"/>
      <mass value="0.08"/>
      <inertia ixx="5e-5" ixy="0" ixz="0" iyy="5e-5" iyz="0" izz="4e-5"/>
    </inertial>
  </link>
  <joint name="waist" type="revolute">
    <parent link="base"/>
    <child link="turret"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="0.35" velocity="10"/>  <!-- estimate -->
    <dynamics damping="0.01" friction="0.001"/>                     <!-- estimate -->
  </joint>

  <!-- estimate: upper arm, l1 = 0.13335 m (source above), rod of 35 g -->
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.066675 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="2e-6" ixy="0" ixz="0" iyy="5.19e-5" iyz="0" izz="5.19e-5"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="1.8" effort="0.35" velocity="10"/>   <!-- estimate -->
    <dynamics damping="0.01" friction="0.001"/>                     <!-- estimate -->
  </joint>

  <!-- estimate: forearm, l2 = 0.13335 m (source above), rod of 30 g -->
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.066675"/>
      <mass value="0.03"/>
      <inertia ixx="4.45e-5" ixy="0" ixz="0" iyy="4.45e-5" iyz="0" izz="1.5e-6"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.13335 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.2" effort="0.35" velocity="10"/>   <!-- estimate -->
    <dynamics damping="0.01" friction="0.001"/>                     <!-- estimate -->
  </joint>

  <!-- estimate: gimbal yaw bracket -->
  <link name="gimbal_yaw">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4e-6" ixy="0" ixz="0" iyy="4e-6" iyz="0" izz="2e-6"/>
    </inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="forearm"/>
    <child link="gimbal_yaw"/>
    <origin xyz="0 0 -0.13335"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="0" velocity="20"/>      <!-- estimate -->
    <dynamics damping="0.0003" friction="0.00005"/>                  <!-- estimate -->
  </joint>

  <!-- estimate: gimbal pitch bracket -->
  <link name="gimbal_pitch">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.008"/>
      <inertia ixx="3e-6" ixy="0" ixz="0" iyy="3e-6" iyz="0" izz="2e-6"/>
    </inertial>
  </link>
  <joint name="pitch" type="revolute">
    <parent link="gimbal_yaw"/>
    <child link="gimbal_pitch"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.7" upper="1.7" effort="0" velocity="20"/>      <!-- estimate -->
    <dynamics damping="0.0003" friction="0.00005"/>                  <!-- estimate -->
  </joint>

  <!-- estimate: stylus, 15 g, 0.1 m long, centre of mass 30 mm ahead of the gimbal centre -->
  <link name="stylus">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1.25e-5" iyz="0" izz="1.25e-5"/>
    </inertial>
  </link>
  <joint name="roll" type="revolute">
    <parent link="gimbal_pitch"/>
    <child link="stylus"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.6" upper="2.6" effort="0" velocity="20"/>      <!-- estimate -->
    <dynamics damping="0.0003" friction="0.00005"/>                  <!-- estimate -->
  </joint>
</robot>
