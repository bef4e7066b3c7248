<?xml version="1.0"?>
<!-- KUKA/DLR LWR IV+ (LWR 4+), fixed base, 7 revolute joints, plus an assumed polishing tool.
     Written by this project (see models/README.md for sources, frames and every correction).
     Source keys as in reference/lwr4plus.md §0:
       P1  CentroEPiaggio/kuka-lwr lwr_description/model/kuka_lwr.urdf.xacro: joint origins, axes, limits.
       P3  matteosodano/Faster_Inverse_Dynamics_and_Coefficients_Identification load_Kuka_dynamic_pars.m:
           masses, CoMs, inertia tensors about the CoM in classical DH frames (Gaz-type feasible set,
           probably P14); transformed here to the P1 link frames (sheet §2.2) at full precision.
     Units: m, kg, kg m^2, rad, rad/s, Nm. Every tensor is about the CoM, in link axes (rpy 0).
     Inertia corrections (sheet §2.1 notes): link 1 off-diagonals dropped (only izz, about the J1
     axis, enters M(q)); links 2, 3, 5, 6, 7 eigen-decomposed, eigenvalues clipped to >= 1e-5,
     then the two smallest principal moments raised equally until I1 + I2 = 1.001 I3, recomposed in
     the same principal axes; link 4 unchanged. Masses and CoMs are unchanged (g(q) unchanged).
     NOT in this file: reflected rotor inertias B (sheet §3, P15 via P5) and friction (sheet §4):
     those belong to the flexible-joint drive model of the simulator. -->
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
    <!-- CORRECTED: raw principal moments (-0.00584512, 0, 0.0277384) (not PD); off-diagonals set to 0, diagonal kept (= diag(0.01, 0.0018932828, 0.01) in DH frame 1, sheet §2.1); izz (about the J1 axis) is the only link-1 tensor entry that enters M(q) -->
    <inertial>
      <origin xyz="-0.0216387515 0.0376881829 0.2105" rpy="0 0 0"/>
      <mass value="4.1948152162"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.0018932828" ixy="0" ixz="0" iyz="0"/>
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
    <!-- CORRECTED: raw principal moments (0.00158434, 0.0474111, 0.0500173) -> (0.00212026, 0.047947, 0.0500173): eigenvalues clipped to >= 1e-5, two smallest raised equally to I1 + I2 = 1.001 I3, same principal axes -->
    <inertial>
      <origin xyz="0.0003284751 -0.0041132249 0.0823647642" rpy="0 0 0"/>
      <mass value="4.2996847737"/>
      <inertia ixx="0.047946772776471254" iyy="0.0500001967292843" izz="0.0021376235110453046" ixy="-4.480741788528917e-06" ixz="0.00011661303547795627" iyz="-0.0009040381682979862"/>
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
    <!-- CORRECTED: raw principal moments (0.000826084, 0.0469527, 0.0500068) -> (0.0019651, 0.0480917, 0.0500068): eigenvalues clipped to >= 1e-5, two smallest raised equally to I1 + I2 = 1.001 I3, same principal axes -->
    <inertial>
      <origin xyz="0.0002593328 -0.000100257 0.0862568155" rpy="0 0 0"/>
      <mass value="3.658530333"/>
      <inertia ixx="0.04809009068843308" iyy="0.05000015836372772" izz="0.0019733165677489643" ixy="-1.162463463194547e-06" ixz="0.0002714168668418389" iyz="0.0005638524317955463"/>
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
    <!-- already consistent: unchanged -->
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
    <!-- CORRECTED: raw principal moments (-0.0016629, 0.00632338, 0.00994481) -> (0.00182069, 0.00813407, 0.00994481): eigenvalues clipped to >= 1e-5, two smallest raised equally to I1 + I2 = 1.001 I3, same principal axes -->
    <inertial>
      <origin xyz="-0.0003791484 0.0101255137 0.1346473869" rpy="0 0 0"/>
      <mass value="1.7035567183"/>
      <inertia ixx="0.008132463024758476" iyy="0.007941270271796287" izz="0.0038258320910436127" ixy="2.3342948227128938e-05" ixz="-0.00015468383800595843" iyz="0.0034993242572942352"/>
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
    <!-- CORRECTED: raw principal moments (-0.000298605, 0.000528728, 0.0037877) -> (0.00163638, 0.00215511, 0.0037877): eigenvalues clipped to >= 1e-5, two smallest raised equally to I1 + I2 = 1.001 I3, same principal axes -->
    <inertial>
      <origin xyz="0.0020739022 0.0586184696 -0.044799983" rpy="0 0 0"/>
      <mass value="0.4000713156"/>
      <inertia ixx="0.002154475449849304" iyy="0.001793711339945222" izz="0.0036310099447803947" ixy="2.8613325366501918e-05" ixz="-1.7551209465728164e-05" iyz="-0.0005582561695765089"/>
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
    <!-- CORRECTED: raw principal moments (-1.03041e-08, 3.23103e-05, 0.000118753) -> (4.82806e-05, 7.05909e-05, 0.000118753): eigenvalues clipped to >= 1e-5, two smallest raised equally to I1 + I2 = 1.001 I3, same principal axes -->
    <inertial>
      <origin xyz="-0.0004601303 0.0014789221 -0.0064391718" rpy="0 0 0"/>
      <mass value="0.6501439811"/>
      <inertia ixx="4.8287687027528726e-05" iyy="7.058376567247128e-05" izz="0.0001187527" ixy="-3.98292178889531e-07" ixz="0" iyz="0"/>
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
