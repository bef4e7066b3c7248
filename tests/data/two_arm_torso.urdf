<?xml version="1.0"?>
<!-- Test model written for this project: a branching tree (two arms on one torso) that
     exercises what arm URDFs rarely do: a prismatic torso lift, a fixed joint with an
     offset and rpy in the middle of the tree, unaligned joint axes, inertial frames with rpy,
     a massless intermediate link, and a prismatic joint inside an arm.
     Dynamics values are arbitrary but physically consistent. -->
<robot name="two_arm_torso">
  <link name="base"/>
  <link name="torso">
    <inertial><origin xyz="0 0 0.3" rpy="0.1 0 0.2"/><mass value="12"/>
      <inertia ixx="0.5" iyy="0.45" izz="0.2" ixy="0.01" ixz="0" iyz="0.02"/></inertial>
  </link>
  <joint name="torso_lift" type="prismatic">
    <parent link="base"/><child link="torso"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/><limit lower="-0.2" upper="0.3" effort="800" velocity="0.3"/>
  </joint>
  <link name="torso_yaw_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="3"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="torso_yaw" type="revolute">
    <parent link="torso"/><child link="torso_yaw_link"/><origin xyz="0 0 0.6"/>
    <axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="150" velocity="1.5"/>
  </joint>
  <link name="chest">
    <inertial><origin xyz="0 0 0.1" rpy="0 0.3 0"/><mass value="4"/>
      <inertia ixx="0.05" iyy="0.04" izz="0.03" ixy="0" ixz="0.001" iyz="0"/></inertial>
  </link>
  <joint name="chest_fixed" type="fixed">
    <parent link="torso_yaw_link"/><child link="chest"/><origin xyz="0.02 0 0.1" rpy="0 0 0.1"/>
  </joint>

  <!-- left arm -->
  <link name="l_shoulder"/>
  <joint name="l_shoulder_mount" type="fixed">
    <parent link="chest"/><child link="l_shoulder"/><origin xyz="0 0.25 0.2" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="l_upper">
    <inertial><origin xyz="0 0 0.15"/><mass value="2.5"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="l_j1" type="revolute">
    <parent link="l_shoulder"/><child link="l_upper"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="80" velocity="2"/>
  </joint>
  <link name="l_elbow">
    <inertial><origin xyz="0.01 0 0.12" rpy="0.2 -0.1 0.3"/><mass value="1.8"/>
      <inertia ixx="0.012" iyy="0.011" izz="0.003" ixy="0.0002" ixz="0" iyz="0.0001"/></inertial>
  </link>
  <joint name="l_j2" type="revolute">
    <parent link="l_upper"/><child link="l_elbow"/><origin xyz="0 0 0.3" rpy="0.3 0 0"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-2" upper="2" effort="60" velocity="2"/>
  </joint>
  <link name="l_slider">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.6"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.0005" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="l_extend" type="prismatic">
    <parent link="l_elbow"/><child link="l_slider"/><origin xyz="0 0 0.25"/>
    <axis xyz="0.1 0 1"/><limit lower="0" upper="0.15" effort="100" velocity="0.5"/>
  </joint>
  <link name="l_tool"/>
  <joint name="l_tool_joint" type="fixed">
    <parent link="l_slider"/><child link="l_tool"/><origin xyz="0 0.01 0.08" rpy="0 1.5707963267948966 0"/>
  </joint>

  <!-- right arm -->
  <link name="r_shoulder"/>
  <joint name="r_shoulder_mount" type="fixed">
    <parent link="chest"/><child link="r_shoulder"/><origin xyz="0 -0.25 0.2" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="r_upper">
    <inertial><origin xyz="0 0 0.15"/><mass value="2.5"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="r_j1" type="revolute">
    <parent link="r_shoulder"/><child link="r_upper"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="80" velocity="2"/>
  </joint>
  <link name="r_mid"/>
  <joint name="r_mid_fixed" type="fixed">
    <parent link="r_upper"/><child link="r_mid"/><origin xyz="0 0 0.15" rpy="0 0 0.7"/>
  </joint>
  <link name="r_forearm">
    <inertial><origin xyz="0 0.01 0.1"/><mass value="1.5"/>
      <inertia ixx="0.009" iyy="0.009" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="r_j2" type="revolute">
    <parent link="r_mid"/><child link="r_forearm"/><origin xyz="0 0 0.15"/>
    <axis xyz="1 1 0"/><limit lower="-2" upper="2" effort="60" velocity="2"/>
  </joint>
  <link name="r_wrist">
    <inertial><origin xyz="0 0 0.03"/><mass value="0.5"/>
      <inertia ixx="0.0006" iyy="0.0006" izz="0.0004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="r_j3" type="revolute">
    <parent link="r_forearm"/><child link="r_wrist"/><origin xyz="0 0 0.25" rpy="0 -0.4 0"/>
    <axis xyz="0 0 -1"/><limit lower="-3" upper="3" effort="20" velocity="3"/>
  </joint>
  <link name="r_tool"/>
  <joint name="r_tool_joint" type="fixed">
    <parent link="r_wrist"/><child link="r_tool"/><origin xyz="0.02 0 0.1"/>
  </joint>
</robot>
