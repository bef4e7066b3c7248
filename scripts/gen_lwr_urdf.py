"""Generator of models/lwr4plus.urdf (corrected inertials) and tests/data/lwr4plus_raw.urdf (raw).

Sources and corrections: models/README.md. Run from anywhere: python3 scripts/gen_lwr_urdf.py
(numpy only); it rewrites both files, which are committed.
"""
import numpy as np, math, sys
from decimal import Decimal

# §2.1 (P3 load_Kuka_dynamic_pars.m) in classical DH frames, inertia about the CoM
DH = [
(4.1948152162, -0.0216387515, 0.01, -0.0376881829, 0.01, 0.0018932828, 0.01, 0.01, 0.01, 0.01),
(4.2996847737, 0.0003284751, -0.0041132249, 0.0823647642, 0.0474108647, 0.05, 0.001601901, -0.00000621, 0.0001166457, -0.0009141575),
(3.658530333, 0.0002593328, 0.1137431845, -0.000100257, 0.0469510749, 0.0008344566, 0.05, -0.000271431, 4.09e-8, -0.000577228),
(2.3846673548, -0.0014648843, -0.0000461, 0.148580959, 0.0124233226, 0.0072708907, 0.0099884782, 0.000000225, -0.0005187982, -0.0005484476),
(1.7035567183, -0.0003791484, -0.0553526131, -0.0101255137, 0.006322648, 0.0012020203, 0.0070806218, -0.0002163196, 0.00000652, -0.005),
(0.4000713156, 0.0020739022, 0.0586184696, -0.044799983, 0.0005278646, 0, 0.0034899625, 0.0000483, -0.0000375, -0.0010605344),
(0.6501439811, -0.0004601303, 0.0014789221, 0.0715608282, 0, 0.0000323, 0.0001187527, -0.000000577, 0, 0),
]
RX = {+1: np.array([[1., 0, 0], [0, 0, -1], [0, 1, 0]]), 0: np.eye(3)}
RX[-1] = RX[+1].T
ROT = [+1, 0, -1, 0, +1, 0, 0]                       # Rx(+90), I, Rx(-90), I, Rx(+90), I, I (§2.2)
DZ = ["0.2005", "0", "0.2", "0", "0.19", "0", "-0.078"]  # DH origin - URDF link origin, along z (exact)

def urdf_frame(i):
    t = DH[i]; m = t[0]; c = np.array(t[1:4]); xx, yy, zz, xy, xz, yz = t[4:]
    I = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    R = RX[ROT[i]]
    cu = R @ c
    # exact decimal add of the z offset (inputs have 10 decimals)
    cu[2] = float(Decimal(repr(float(cu[2]))) + Decimal(DZ[i]))
    Iu = R @ I @ R.T
    Iu = np.where(Iu == 0, 0.0, Iu)  # no -0
    return m, cu, Iu

EPS = 1e-5    # eigenvalue floor [kg m^2] (as in the verified variant of §2.1)
MU = 1e-3     # triangle margin: I1 + I2 >= (1 + MU) I3

def correct(i, I, mode="raise2"):
    if i == 0:
        # link 1: only Izz (URDF z = J1 axis) enters M(q); drop the off-diagonals (§2.1 variant)
        return np.diag([I[0, 0], I[1, 1], I[2, 2]]), "diag"
    w, V = np.linalg.eigh(I)
    if w[0] >= EPS and w[0] + w[1] >= (1 + MU) * w[2]:
        return I, "none"
    lam = np.maximum(w, EPS)
    d = (1 + MU) * lam[2] - lam[0] - lam[1]
    if d > 0:
        if mode == "raise2":
            lam[0] += d / 2; lam[1] += d / 2
        elif mode == "raise1":
            lam[0] += d
        elif mode == "proj":   # Frobenius-nearest (approx: ignores floor interaction)
            n = np.array([1., 1., -(1 + MU)]); lam = lam + d * n / (n @ n)
    Ic = V @ np.diag(lam) @ V.T
    return 0.5 * (Ic + Ic.T), "eig"

if __name__ == "__main__":
    for i in range(7):
        m, c, I = urdf_frame(i)
        print(i + 1, m, [repr(float(x)) for x in c])

# ---------------------------------------------------------------- URDF writer
D2R = math.pi / 180
JOINTS = [  # name, KUKA, offset [m] (string, exact), axis, pos deg, vel deg/s, effort Nm   (§1, P1)
    ("lwr_a1_joint", "A1", "0.11", "0 0 1", 170, 110, 176),
    ("lwr_a2_joint", "A2", "0.2005", "0 -1 0", 120, 110, 176),
    ("lwr_e1_joint", "E1", "0.2", "0 0 1", 170, 128, 100),
    ("lwr_a3_joint", "A3", "0.2", "0 1 0", 120, 128, 100),
    ("lwr_a4_joint", "A4", "0.2", "0 0 1", 170, 204, 100),
    ("lwr_a5_joint", "A5", "0.19", "0 -1 0", 120, 184, 38),
    ("lwr_a6_joint", "A6", "0.078", "0 0 1", 170, 184, 38),
]
VIS_LEN = ["0.2005", "0.2", "0.2", "0.2", "0.19", "0.078", "0.01"]
VIS_Z = ["0.10025", "0.1", "0.1", "0.1", "0.095", "0.039", "-0.005"]  # to the next joint origin
TOOL_M, TOOL_R, TOOL_H, TIP = 0.3, 0.04, 0.12, 0.12

def f(x):
    x = float(x)
    return "0" if x == 0 else repr(x)

def tool_inertia():
    ixx = TOOL_M * (3 * TOOL_R**2 + TOOL_H**2) / 12
    izz = TOOL_M * TOOL_R**2 / 2
    return ixx, izz

def principal(I):
    return np.linalg.eigvalsh(I)

def write(path, inert, raw, notes):
    L = []
    a = L.append
    a('<?xml version="1.0"?>')
    if raw:
        a("<!-- TEST FIXTURE, NOT FOR SIMULATION. KUKA/DLR LWR IV+ (LWR 4+) with the RAW, uncorrected link")
        a("     inertials of reference/lwr4plus.md §2.2 (P3 values transformed from DH frames to P1 URDF link")
        a("     frames). The link 1, 2, 3, 5, 6, 7 tensors are NOT physically consistent (links 1, 5, 6, 7 are")
        a("     not positive definite; links 1, 2, 3, 5, 6, 7 violate I1 + I2 >= I3). A URDF loader that checks")
        a("     inertia consistency must flag them. Kinematics, limits and tool are identical to")
        a("     models/lwr4plus.urdf; only the seven <inertial> blocks of lwr_link_1..7 differ.")
        a("     Written by this project; the numbers are facts from the cited sources (see models/README.md). -->")
    else:
        a("<!-- KUKA/DLR LWR IV+ (LWR 4+), fixed base, 7 revolute joints, plus an assumed polishing tool.")
        a("     Written by this project (see models/README.md for sources, frames and every correction).")
        a("     Source keys as in reference/lwr4plus.md §0:")
        a("       P1  CentroEPiaggio/kuka-lwr lwr_description/model/kuka_lwr.urdf.xacro: joint origins, axes, limits.")
        a("       P3  matteosodano/Faster_Inverse_Dynamics_and_Coefficients_Identification load_Kuka_dynamic_pars.m:")
        a("           masses, CoMs, inertia tensors about the CoM in classical DH frames (Gaz-type feasible set,")
        a("           probably P14); transformed here to the P1 link frames (sheet §2.2) at full precision.")
        a("     Units: m, kg, kg m^2, rad, rad/s, Nm. Every tensor is about the CoM, in link axes (rpy 0).")
        a("     Inertia corrections (sheet §2.1 notes): link 1 off-diagonals dropped (only izz, about the J1")
        a("     axis, enters M(q)); links 2, 3, 5, 6, 7 eigen-decomposed, eigenvalues clipped to >= 1e-5,")
        a("     then the two smallest principal moments raised equally until I1 + I2 = 1.001 I3, recomposed in")
        a("     the same principal axes; link 4 unchanged. Masses and CoMs are unchanged (g(q) unchanged).")
        a("     NOT in this file: reflected rotor inertias B (sheet §3, P15 via P5) and friction (sheet §4):")
        a("     those belong to the flexible-joint drive model of the simulator. -->")
    a('<robot name="lwr4plus">')
    a("  <!-- root: fixed to the world; base plate (0.11 m high to the A1 origin, P1). No inertial:")
    a("       it never moves, so its mass does not enter M(q) or g(q). -->")
    a('  <link name="lwr_base_link">')
    a('    <visual><origin xyz="0 0 0.055" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.11"/></geometry></visual>')
    a("  </link>")
    parent = "lwr_base_link"
    for i, (jn, ku, off, ax, pd, vd, eff) in enumerate(JOINTS):
        child = f"lwr_link_{i+1}"
        a("")
        a(f"  <!-- joint {i+1} = KUKA {ku} (P1): origin z {off} m in {parent} (P1), axis {ax.replace(' ', ',')} (P1);")
        a(f"       limits (P1, sheet §1): +-{pd} deg, {vd} deg/s, {eff} Nm -->")
        a(f'  <joint name="{jn}" type="revolute">')
        a(f'    <parent link="{parent}"/>')
        a(f'    <child link="{child}"/>')
        a(f'    <origin xyz="0 0 {off}" rpy="0 0 0"/>')
        a(f'    <axis xyz="{ax}"/>')
        a(f'    <limit lower="{f(-pd*D2R)}" upper="{f(pd*D2R)}" velocity="{f(vd*D2R)}" effort="{eff}"/>')
        a("  </joint>")
        m, c, I = inert[i]
        a(f'  <link name="{child}">')
        for line in notes[i]:
            a(f"    <!-- {line} -->")
        a("    <inertial>")
        a(f'      <origin xyz="{f(c[0])} {f(c[1])} {f(c[2])}" rpy="0 0 0"/>')
        a(f'      <mass value="{f(m)}"/>')
        a(f'      <inertia ixx="{f(I[0,0])}" iyy="{f(I[1,1])}" izz="{f(I[2,2])}" ixy="{f(I[0,1])}" ixz="{f(I[0,2])}" iyz="{f(I[1,2])}"/>')
        a("    </inertial>")
        a(f'    <visual><origin xyz="0 0 {VIS_Z[i]}" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="{VIS_LEN[i]}"/></geometry></visual>')
        a("  </link>")
        parent = child
    ixx, izz = tool_inertia()
    a("")
    a("  <!-- flange = origin of lwr_link_7 (0.078 m above the wrist centre, P1). Polishing tool (wool pad on")
    a("       a cylindrical holder, as used by Iskandar et al., RA-L 2023, who give no dimensions or mass):")
    a(f"       ASSUMED solid cylinder, mass {TOOL_M} kg, radius {TOOL_R} m, length {TOOL_H} m, coaxial with")
    a(f"       link 7 z from the flange; CoM at z = {TOOL_H/2} m; ixx = iyy = m(3r^2+h^2)/12, izz = m r^2/2. -->")
    a('  <joint name="lwr_tool_joint" type="fixed">')
    a('    <parent link="lwr_link_7"/>')
    a('    <child link="lwr_tool_link"/>')
    a('    <origin xyz="0 0 0" rpy="0 0 0"/>')
    a("  </joint>")
    a('  <link name="lwr_tool_link">')
    a("    <inertial>")
    a(f'      <origin xyz="0 0 {f(TOOL_H/2)}" rpy="0 0 0"/>')
    a(f'      <mass value="{f(TOOL_M)}"/>')
    a(f'      <inertia ixx="{f(ixx)}" iyy="{f(ixx)}" izz="{f(izz)}" ixy="0" ixz="0" iyz="0"/>')
    a("    </inertial>")
    a(f'    <visual><origin xyz="0 0 {f(TOOL_H/2)}" rpy="0 0 0"/><geometry><cylinder radius="{f(TOOL_R)}" length="{f(TOOL_H)}"/></geometry></visual>')
    a("  </link>")
    a("")
    a(f"  <!-- tool tip: ASSUMED contact point of the pad on the tool axis, {TIP} m from the flange along")
    a("       +z of link 7, same orientation as the flange (z pointing out of the pad). Massless frame. -->")
    a('  <joint name="lwr_tool_tip_joint" type="fixed">')
    a('    <parent link="lwr_tool_link"/>')
    a('    <child link="lwr_tool_tip"/>')
    a(f'    <origin xyz="0 0 {f(TIP)}" rpy="0 0 0"/>')
    a("  </joint>")
    a('  <link name="lwr_tool_tip"/>')
    a("</robot>")
    open(path, "w").write("\n".join(L) + "\n")

def fmt(w):
    return "(" + ", ".join("0" if abs(x) < 1e-15 else f"{x:.6g}" for x in w) + ")"

def build(mode="raise2"):
    raw, cor, nraw, ncor, table = [], [], [], [], []
    for i in range(7):
        m, c, I = urdf_frame(i)
        Ic, kind = correct(i, I, mode)
        raw.append((m, c, I)); cor.append((m, c, Ic))
        w0, w1 = principal(I), principal(Ic)
        src = (f"P3 (sheet §2.1 link {i+1}), DH frame {i+1} -> link frame: CoM = R c + (0,0,{DZ[i]}),"
               f" I = R I_DH R^T, R = {['Rx(+90deg)','I','Rx(-90deg)'][[1,0,-1].index(ROT[i])]} (sheet §2.2)")
        st = []
        if w0[0] <= 0: st.append("NOT positive definite")
        if w0[0] + w0[1] < w0[2]: st.append("violates I1 + I2 >= I3")
        nraw.append([src, f"RAW tensor: principal moments {fmt(w0)}: " + (", ".join(st) if st else "consistent")])
        if kind == "none":
            cc = "already consistent: unchanged"
        elif kind == "diag":
            cc = (f"CORRECTED: raw principal moments {fmt(w0)} (not PD); off-diagonals set to 0, diagonal kept"
                  " (= diag(0.01, 0.0018932828, 0.01) in DH frame 1, sheet §2.1); izz (about the J1 axis) is the only link-1 tensor entry that enters M(q)")
        else:
            cc = (f"CORRECTED: raw principal moments {fmt(w0)} -> {fmt(w1)}: eigenvalues clipped to >= 1e-5, two"
                  " smallest raised equally to I1 + I2 = 1.001 I3, same principal axes")
        ncor.append([src, cc])
        table.append((i + 1, w0, w1, kind, I, Ic))
    return raw, cor, nraw, ncor, table


if __name__ == "__main__":
    import os
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    raw, cor, nraw, ncor, _ = build()
    write(os.path.join(root, "models", "lwr4plus.urdf"), cor, False, ncor)
    write(os.path.join(root, "tests", "data", "lwr4plus_raw.urdf"), raw, True, nraw)
    print("wrote models/lwr4plus.urdf and tests/data/lwr4plus_raw.urdf")
