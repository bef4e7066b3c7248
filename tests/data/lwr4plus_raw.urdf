<?xml version="1.0"?>
<!-- TEST FIXTURE, NOT FOR SIMULATION. KUKA/DLR LWR IV+ (LWR 4+) with the RAW, uncorrected link
     inertials of reference/lwr4plus.md §2.2 (P3 values transformed from DH frames to P1 URDF link
     frames). The link 1, 2, 3, 5, 6, 7 tensors are NOT physically consistent (links 1, 5, 6, 7 are
     not positive definite; links 1, 2, 3, 5, 6, 7 violate I1 + I2 >= I3). A URDF loader that checks
     inertia consistency must flag them. Kinematics, limits and tool are identical to
     models/lwr4plus.urdf; only the seven <inertial> blocks of lwr_link_1..7 differ.
     Written by this project; the numbers are facts from the cited sources (see models/README.md). -->
<robot name="lwr4plus">
  <!-- root: fixed to the world; base plate (0.11 m high to the A1 origin, P1). No inertial:
       it never moves, so its mass does not enter M(q) or g(q). -->
  <link name="lwr_base_link">
    <visual><origin xyz="0 0 0.055" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.11"/></geometry></visual>
  </link>

  <!-- joint 1 = KUKA A1 (P1): origin z 0.11 m in lwr_base_link (P1), axis 0,0,1 (P1);
       limits (P1, sheet §1): +-170 deg, 110 deg/s, 176 Nm -->
  <joint name="lwr_a1_joint" type="revolute">
    <parent link="lwr_base_link"/>
    <child link="lwr_link_1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.9198621771937625" effort="176"/>
  </joint>
  <link name="lwr_link_1">
    <!-- P3 (sheet §2.1 link 1), DH frame 1 -> link frame: CoM = R c + (0,0,0.2005), I = R I_DH R^T, R = Rx(+90deg) (sheet §2.2) -->
    <!-- RAW tensor: principal moments (-0.00584512, 0, 0.0277384): NOT positive definite, violates I1 + I2 >= I3 -->
    <inertial>
      <origin xyz="-0.0216387515 0.0376881829 0.2105" rpy="0 0 0"/>
      <mass value="4.1948152162"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.0018932828" ixy="-0.01" ixz="0.01" iyz="-0.01"/>
    </inertial>
    <visual><origin xyz="0 0 0.10025" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2005"/></geometry></visual>
  </link>

  <!-- joint 2 = KUKA A2 (P1): origin z 0.2005 m in lwr_link_1 (P1), axis 0,-1,0 (P1);
       limits (P1, sheet §1): +-120 deg, 110 deg/s, 176 Nm -->
  <joint name="lwr_a2_joint" type="revolute">
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <origin xyz="0 0 0.2005" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.9198621771937625" effort="176"/>
  </joint>
  <link name="lwr_link_2">
    <!-- P3 (sheet §2.1 link 2), DH frame 2 -> link frame: CoM = R c + (0,0,0), I = R I_DH R^T, R = I (sheet §2.2) -->
    <!-- RAW tensor: principal moments (0.00158434, 0.0474111, 0.0500173): violates I1 + I2 >= I3 -->
    <inertial>
      <origin xyz="0.0003284751 -0.0041132249 0.0823647642" rpy="0 0 0"/>
      <mass value="4.2996847737"/>
      <inertia ixx="0.0474108647" iyy="0.05" izz="0.001601901" ixy="-6.21e-06" ixz="0.0001166457" iyz="-0.0009141575"/>
    </inertial>
    <visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2"/></geometry></visual>
  </link>

  <!-- joint 3 = KUKA E1 (P1): origin z 0.2 m in lwr_link_2 (P1), axis 0,0,1 (P1);
       limits (P1, sheet §1): +-170 deg, 128 deg/s, 100 Nm -->
  <joint name="lwr_e1_joint" type="revolute">
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.234021442552742" effort="100"/>
  </joint>
  <link name="lwr_link_3">
    <!-- P3 (sheet §2.1 link 3), DH frame 3 -> link frame: CoM = R c + (0,0,0.2), I = R I_DH R^T, R = Rx(-90deg) (sheet §2.2) -->
    <!-- RAW tensor: principal moments (0.000826084, 0.0469527, 0.0500068): violates I1 + I2 >= I3 -->
    <inertial>
      <origin xyz="0.0002593328 -0.000100257 0.0862568155" rpy="0 0 0"/>
      <mass value="3.658530333"/>
      <inertia ixx="0.0469510749" iyy="0.05" izz="0.0008344566" ixy="4.09e-08" ixz="0.000271431" iyz="0.000577228"/>
    </inertial>
    <visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2"/></geometry></visual>
  </link>

  <!-- joint 4 = KUKA A3 (P1): origin z 0.2 m in lwr_link_3 (P1), axis 0,1,0 (P1);
       limits (P1, sheet §1): +-120 deg, 128 deg/s, 100 Nm -->
  <joint name="lwr_a3_joint" type="revolute">
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.234021442552742" effort="100"/>
  </joint>
  <link name="lwr_link_4">
    <!-- P3 (sheet §2.1 link 4), DH frame 4 -> link frame: CoM = R c + (0,0,0), I = R I_DH R^T, R = I (sheet §2.2) -->
    <!-- RAW tensor: principal moments (0.0071625, 0.00998859, 0.0125316): consistent -->
    <inertial>
      <origin xyz="-0.0014648843 -4.61e-05 0.148580959" rpy="0 0 0"/>
      <mass value="2.3846673548"/>
      <inertia ixx="0.0124233226" iyy="0.0072708907" izz="0.0099884782" ixy="2.25e-07" ixz="-0.0005187982" iyz="-0.0005484476"/>
    </inertial>
    <visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2"/></geometry></visual>
  </link>

  <!-- joint 5 = KUKA A4 (P1): origin z 0.2 m in lwr_link_4 (P1), axis 0,0,1 (P1);
       limits (P1, sheet §1): +-170 deg, 204 deg/s, 100 Nm -->
  <joint name="lwr_a4_joint" type="revolute">
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="3.5604716740684323" effort="100"/>
  </joint>
  <link name="lwr_link_5">
    <!-- P3 (sheet §2.1 link 5), DH frame 5 -> link frame: CoM = R c + (0,0,0.19), I = R I_DH R^T, R = Rx(+90deg) (sheet §2.2) -->
    <!-- RAW tensor: principal moments (-0.0016629, 0.00632338, 0.00994481): NOT positive definite, violates I1 + I2 >= I3 -->
    <inertial>
      <origin xyz="-0.0003791484 0.0101255137 0.1346473869" rpy="0 0 0"/>
      <mass value="1.7035567183"/>
      <inertia ixx="0.006322648" iyy="0.0070806218" izz="0.0012020203" ixy="-6.52e-06" ixz="-0.0002163196" iyz="0.005"/>
    </inertial>
    <visual><origin xyz="0 0 0.095" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.19"/></geometry></visual>
  </link>

  <!-- joint 6 = KUKA A5 (P1): origin z 0.19 m in lwr_link_5 (P1), axis 0,-1,0 (P1);
       limits (P1, sheet §1): +-120 deg, 184 deg/s, 38 Nm -->
  <joint name="lwr_a5_joint" type="revolute">
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="3.2114058236695664" effort="38"/>
  </joint>
  <link name="lwr_link_6">
    <!-- P3 (sheet §2.1 link 6), DH frame 6 -> link frame: CoM = R c + (0,0,0), I = R I_DH R^T, R = I (sheet §2.2) -->
    <!-- RAW tensor: principal moments (-0.000298605, 0.000528728, 0.0037877): NOT positive definite, violates I1 + I2 >= I3 -->
    <inertial>
      <origin xyz="0.0020739022 0.0586184696 -0.044799983" rpy="0 0 0"/>
      <mass value="0.4000713156"/>
      <inertia ixx="0.0005278646" iyy="0" izz="0.0034899625" ixy="4.83e-05" ixz="-3.75e-05" iyz="-0.0010605344"/>
    </inertial>
    <visual><origin xyz="0 0 0.039" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.078"/></geometry></visual>
  </link>

  <!-- joint 7 = KUKA A6 (P1): origin z 0.078 m in lwr_link_6 (P1), axis 0,0,1 (P1);
       limits (P1, sheet §1): +-170 deg, 184 deg/s, 38 Nm -->
  <joint name="lwr_a6_joint" type="revolute">
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="3.2114058236695664" effort="38"/>
  </joint>
  <link name="lwr_link_7">
    <!-- P3 (sheet §2.1 link 7), DH frame 7 -> link frame: CoM = R c + (0,0,-0.078), I = R I_DH R^T, R = I (sheet §2.2) -->
    <!-- RAW tensor: principal moments (-1.03041e-08, 3.23103e-05, 0.000118753): NOT positive definite, violates I1 + I2 >= I3 -->
    <inertial>
      <origin xyz="-0.0004601303 0.0014789221 -0.0064391718" rpy="0 0 0"/>
      <mass value="0.6501439811"/>
      <inertia ixx="0" iyy="3.23e-05" izz="0.0001187527" ixy="-5.77e-07" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0 0 -0.005" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.01"/></geometry></visual>
  </link>

  <!-- flange = origin of lwr_link_7 (0.078 m above the wrist centre, P1). Polishing tool (wool pad on
       a cylindrical holder, as used by Iskandar et al., RA-L 2023, who give no dimensions or mass):
       ASSUMED solid cylinder, mass 0.3 kg, radius 0.04 m, length 0.12 m, coaxial with
       link 7 z from the flange; CoM at z = 0.06 m; ixx = iyy = m(3r^2+h^2)/12, izz = m r^2/2. -->
  <joint name="lwr_tool_joint" type="fixed">
    <parent link="lwr_link_7"/>
    <child link="lwr_tool_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="lwr_tool_link">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00048" iyy="0.00048" izz="0.00024" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0 0 0.06" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.12"/></geometry></visual>
  </link>

  <!-- tool tip: ASSUMED contact point of the pad on the tool axis, 0.12 m from the flange along
       +z of link 7, same orientation as the flange (z pointing out of the pad). Massless frame. -->
  <joint name="lwr_tool_tip_joint" type="fixed">
    <parent link="lwr_tool_link"/>
    <child link="lwr_tool_tip"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="lwr_tool_tip"/>
</robot>
