<?xml version="1.0"?>
<!--
  Universal Robots UR5e (6 DoF), kinematics only. Written for steer2grasp from UR's published
  standard DH parameters:
    joint | d_i     | a_i     | alpha_i
      1   | 0.1625  |  0      |  pi/2
      2   | 0       | -0.425  |  0
      3   | 0       | -0.3922 |  0
      4   | 0.1333  |  0      |  pi/2
      5   | 0.0997  |  0      | -pi/2
      6   | 0.0996  |  0      |  0
  Standard DH: T_i = RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i). Joint i rotates about
  the local +Z of frame i-1, so the URDF origin of joint i+1 is TransZ(d_i) TransX(a_i) RotX(alpha_i):
  xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0).
  Convention: "base" IS the DH base frame (the frame UR's controller reports poses in), not ROS's
  base_link (which is rotated by pi about Z). At q = 0 tool0 is at (-0.8172, -0.2329, 0.0628).
  Limits: +-2 pi on all joints except the elbow (+-pi); 180 deg/s; 150 N m (joints 1-3), 28 N m (4-6).
  Collision geometry lives in ur5e_spheres.toml.
-->
<robot name="ur5e">
  <link name="base"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="tool0"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <!-- Tool flange: d6 along wrist 3's axis. -->
  <joint name="wrist_3_flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
</robot>
