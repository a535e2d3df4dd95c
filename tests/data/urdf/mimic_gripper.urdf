<?xml version="1.0"?>
<!-- A small arm with a coupled two-phalanx finger (written for symdyn's tests, public
     domain): the fingertip joint mimics the finger joint (q_tip = -0.5 q_finger + 0.1), so
     the chain to the fingertip has four joints and three coordinates. -->
<robot name="mimic_gripper">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0.02 0.01 0.15" rpy="0.1 0 0.2"/><mass value="1.3"/>
      <inertia ixx="0.011" iyy="0.012" izz="0.004" ixy="0.0003" ixz="-0.0002" iyz="0.0001"/></inertial>
  </link>
  <link name="palm">
    <inertial><origin xyz="0.0 0.03 0.05"/><mass value="0.6"/>
      <inertia ixx="0.002" iyy="0.0018" izz="0.001" ixy="0" ixz="0.0001" iyz="0"/></inertial>
  </link>
  <link name="finger">
    <inertial><origin xyz="0.01 0 0.03"/><mass value="0.12"/>
      <inertia ixx="0.0002" iyy="0.00025" izz="0.00008" ixy="0.00001" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="fingertip">
    <inertial><origin xyz="0 0.005 0.02" rpy="0 0.3 0"/><mass value="0.05"/>
      <inertia ixx="0.00004" iyy="0.00005" izz="0.00002" ixy="0" ixz="0.000002" iyz="0"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="20" velocity="2"/><dynamics damping="0.1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="palm"/><origin xyz="0.05 0 0.3" rpy="0 0.2 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="finger_joint" type="prismatic">
    <parent link="palm"/><child link="finger"/><origin xyz="0 0.02 0.08" rpy="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="5" velocity="0.1"/>
  </joint>
  <joint name="fingertip_joint" type="revolute">
    <parent link="finger"/><child link="fingertip"/><origin xyz="0 0 0.05"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="2" velocity="2"/>
    <mimic joint="finger_joint" multiplier="-12.5" offset="0.1"/>
  </joint>
</robot>
