#!/usr/bin/env python3
"""Check the LWR IV+ URDF: inertial consistency, transcription from the source table, gravity torques.

Usage: check_lwr_model.py [URDF] [--raw RAW_URDF] [--g 9.81]
Defaults: models/lwr4plus.urdf and tests/data/lwr4plus_raw.urdf next to this script's parent.

1. Every link tensor (about the CoM) must be positive definite and satisfy the triangle
   inequality of principal moments, I1 + I2 >= I3 for every permutation, in the main URDF;
   the raw fixture must be flagged (it is the uncorrected set).
2. The raw URDF's inertials must equal the P3 DH-frame table (reference/lwr4plus.md §2.1)
   transformed to the P1 link frames (§2.2); the main URDF must keep every mass and CoM.
3. g(q) at q = (0, 90°, 0, 0, 0, 0, 0), from an independent numpy implementation and, if
   pinocchio imports, from pin.computeGeneralizedGravity; for both files, with and without
   the tool's mass. g is the holding torque: tau = M(q) qdd + C(q, qd) qd + g(q).
4. With pinocchio: relative change of M(q) between the raw and the corrected set.
Needs numpy; pinocchio is optional. Exit status 1 if a check fails.
"""
import argparse
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TOOL_LINK = "lwr_tool_link"
MARGIN = 1e-4  # required (I1 + I2 - I3) / I3 for the main URDF (the model was built with 1e-3)

# P3 via reference/lwr4plus.md §2.1: m, c (DH frame i), Ixx Iyy Izz Ixy Ixz Iyz about the CoM
P3_DH = [
    (4.1948152162, -0.0216387515, 0.01, -0.0376881829,
     0.01, 0.0018932828, 0.01, 0.01, 0.01, 0.01),
    (4.2996847737, 0.0003284751, -0.0041132249, 0.0823647642,
     0.0474108647, 0.05, 0.001601901, -0.00000621, 0.0001166457, -0.0009141575),
    (3.658530333, 0.0002593328, 0.1137431845, -0.000100257,
     0.0469510749, 0.0008344566, 0.05, -0.000271431, 4.09e-8, -0.000577228),
    (2.3846673548, -0.0014648843, -0.0000461, 0.148580959,
     0.0124233226, 0.0072708907, 0.0099884782, 0.000000225, -0.0005187982, -0.0005484476),
    (1.7035567183, -0.0003791484, -0.0553526131, -0.0101255137,
     0.006322648, 0.0012020203, 0.0070806218, -0.0002163196, 0.00000652, -0.005),
    (0.4000713156, 0.0020739022, 0.0586184696, -0.044799983,
     0.0005278646, 0, 0.0034899625, 0.0000483, -0.0000375, -0.0010605344),
    (0.6501439811, -0.0004601303, 0.0014789221, 0.0715608282,
     0, 0.0000323, 0.0001187527, -0.000000577, 0, 0),
]
# §2.2: DH frame i relative to URDF link frame i: rotation Rx(a_i), origin shift along z
DH_RX_DEG = [90, 0, -90, 0, 90, 0, 0]
DH_DZ = [0.2005, 0.0, 0.2, 0.0, 0.19, 0.0, -0.078]


# ---- URDF parsing -------------------------------------------------------------------------

def vec(s, n=3):
    return np.array([float(x) for x in s.split()]) if s else np.zeros(n)


def rpy_to_r(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def parse(root):
    """links: name -> (m, c, I) or None; joints in file order (parent before child here)."""
    links = {}
    for ln in root.iter("link"):
        el = ln.find("inertial")
        if el is None:
            links[ln.get("name")] = None
            continue
        o = el.find("origin")
        if o is not None and np.any(vec(o.get("rpy"))):
            sys.exit("check: inertial rpy != 0 not supported")
        i = el.find("inertia").attrib
        g = lambda k: float(i.get(k, 0))  # noqa: E731
        tensor = np.array([[g("ixx"), g("ixy"), g("ixz")],
                           [g("ixy"), g("iyy"), g("iyz")],
                           [g("ixz"), g("iyz"), g("izz")]])
        links[ln.get("name")] = (float(el.find("mass").get("value")),
                                 vec(o.get("xyz")) if o is not None else np.zeros(3), tensor)
    joints = []
    for j in root.iter("joint"):
        o = j.find("origin")
        ax = j.find("axis")
        joints.append(dict(name=j.get("name"), type=j.get("type"),
                           parent=j.find("parent").get("link"), child=j.find("child").get("link"),
                           xyz=vec(o.get("xyz")) if o is not None else np.zeros(3),
                           rpy=vec(o.get("rpy")) if o is not None else np.zeros(3),
                           axis=vec(ax.get("xyz")) if ax is not None else np.array([1.0, 0, 0])))
    return links, joints


def without_tool_mass(root):
    """Copy of the URDF tree with the tool link's inertial removed."""
    r = ET.fromstring(ET.tostring(root))
    for ln in r.iter("link"):
        if ln.get("name") == TOOL_LINK:
            for el in ln.findall("inertial"):
                ln.remove(el)
    return r


# ---- checks -------------------------------------------------------------------------------

def consistency(links):
    """Per link: principal moments, PD flag, triangle slack min(Ii + Ij - Ik) / max(I)."""
    rows = []
    for name, v in links.items():
        if v is None:
            continue
        w = np.linalg.eigvalsh(v[2])
        slack = (w[0] + w[1] - w[2]) / max(w[2], 1e-300)
        rows.append((name, w, bool(w[0] > 0), float(slack)))
    return rows


def rx(deg):
    a = math.radians(deg)
    return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])


def p3_in_link_frames():
    out = []
    for t, a, dz in zip(P3_DH, DH_RX_DEG, DH_DZ):
        m, c = t[0], np.array(t[1:4])
        xx, yy, zz, xy, xz, yz = t[4:]
        tensor = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        r = rx(a)
        out.append((m, r @ c + np.array([0, 0, dz]), r @ tensor @ r.T))
    return out


# ---- independent gravity torque (numpy) ---------------------------------------------------

def gravity_numpy(links, joints, q, g0):
    """Holding torque g(q) = -(sum over the subtree of joint i of a_i . (c_j - o_i) x m_j g_vec)."""
    gvec = np.array([0.0, 0.0, -g0])
    pose = {joints[0]["parent"]: (np.eye(3), np.zeros(3))}
    moving, k = [], 0
    for j in joints:  # parent links precede children in this file
        r_p, p_p = pose[j["parent"]]
        r = r_p @ rpy_to_r(*j["rpy"])
        p = p_p + r_p @ j["xyz"]
        if j["type"] in ("revolute", "continuous"):
            a = j["axis"] / np.linalg.norm(j["axis"])
            moving.append((j["child"], r @ a, p))
            c, s = math.cos(q[k]), math.sin(q[k])
            kx = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
            r = r @ (np.eye(3) + s * kx + (1 - c) * kx @ kx)
            k += 1
        pose[j["child"]] = (r, p)
    children = {}
    for j in joints:
        children.setdefault(j["parent"], []).append(j["child"])

    def subtree(ln):
        out = [ln]
        for ch in children.get(ln, []):
            out += subtree(ch)
        return out

    tau = np.zeros(len(moving))
    for i, (child, a_w, o_w) in enumerate(moving):
        for ln in subtree(child):
            if links.get(ln) is None:
                continue
            m, c, _ = links[ln]
            r, p = pose[ln]
            tau[i] -= a_w @ np.cross(p + r @ c - o_w, m * gvec)
    return tau


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("urdf", nargs="?", default=os.path.join(ROOT, "models", "lwr4plus.urdf"))
    ap.add_argument("--raw", default=os.path.join(ROOT, "tests", "data", "lwr4plus_raw.urdf"))
    ap.add_argument("--g", type=float, default=9.81, help="gravity magnitude [m/s^2]")
    a = ap.parse_args()
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    ok = True

    trees = {"corrected": ET.parse(a.urdf).getroot(), "raw": ET.parse(a.raw).getroot()}
    parsed = {k: parse(v) for k, v in trees.items()}

    # 1. consistency
    for key, (links, _) in parsed.items():
        print(f"[{key}] principal moments [kg m^2], PD, triangle slack (I1+I2-I3)/I3:")
        bad = []
        for name, w, pd, slack in consistency(links):
            flag = "" if pd and slack >= MARGIN else "  <-- inconsistent"
            if flag:
                bad.append(name)
            print(f"  {name:15s} {w[0]:12.6e} {w[1]:12.6e} {w[2]:12.6e}  PD={pd!s:5s} slack={slack:+.4f}{flag}")
        if key == "corrected" and bad:
            print("  FAIL: main URDF has inconsistent tensors")
            ok = False
        if key == "raw":
            want = {f"lwr_link_{i}" for i in (1, 2, 3, 5, 6, 7)}
            if set(bad) != want:
                print(f"  FAIL: raw fixture should flag {sorted(want)}, flags {sorted(bad)}")
                ok = False
            else:
                print(f"  raw fixture flagged as expected: {', '.join(sorted(bad))}")

    # 2. transcription
    ref = p3_in_link_frames()
    err_raw = err_mc = 0.0
    for i, (m, c, tensor) in enumerate(ref):
        n = f"lwr_link_{i + 1}"
        mr, cr, ir = parsed["raw"][0][n]
        mc, cc, _ = parsed["corrected"][0][n]
        err_raw = max(err_raw, abs(mr - m), np.abs(cr - c).max(), np.abs(ir - tensor).max())
        err_mc = max(err_mc, abs(mc - m), np.abs(cc - c).max())
    print(f"raw inertials vs P3 §2.1 -> §2.2 transform: max abs diff {err_raw:.1e}; "
          f"corrected masses/CoMs vs P3: {err_mc:.1e}")
    if err_raw > 1e-12 or err_mc > 1e-12:
        print("  FAIL: transcription")
        ok = False

    # 3. gravity
    q = np.zeros(7)
    q[1] = math.pi / 2
    try:
        import pinocchio as pin
    except ImportError:
        pin = None
        print("pinocchio not importable: numpy gravity only")
    print(f"g(q) [Nm] at q = (0, 90deg, 0, 0, 0, 0, 0), |g| = {a.g}; holding torque "
          "(sheet §2.1, raw set, no tool: tau2 = -47.26, tau4 = 13.36):")
    models = {}
    for key, root in trees.items():
        for tool, r in (("with tool", root), ("no tool", without_tool_mass(root))):
            links, joints = parse(r)
            g_np = gravity_numpy(links, joints, q, a.g)
            line = f"  {key:9s} {tool:9s} numpy {g_np}"
            if pin is not None:
                model = pin.buildModelFromXML(ET.tostring(r, encoding="unicode"))
                model.gravity = pin.Motion(np.array([0, 0, -a.g]), np.zeros(3))
                g_pin = pin.computeGeneralizedGravity(model, model.createData(), q)
                d = np.abs(g_pin - g_np).max()
                line += f"  |pin - numpy| = {d:.1e}"
                if d > 1e-9:
                    ok = False
                    line += "  FAIL"
                models[(key, tool)] = model
            print(line)

    # 4. effect of the correction on M(q)
    if pin is not None:
        rng = np.random.default_rng(0)
        for tool in ("with tool", "no tool"):
            mr, mc = models[("raw", tool)], models[("corrected", tool)]
            dr, dc = mr.createData(), mc.createData()
            rel, diag, dabs = [], np.zeros(7), np.zeros(7)
            for _ in range(500):
                qq = rng.uniform(mr.lowerPositionLimit, mr.upperPositionLimit)
                A, B = pin.crba(mr, dr, qq), pin.crba(mc, dc, qq)
                A, B = np.triu(A) + np.triu(A, 1).T, np.triu(B) + np.triu(B, 1).T
                rel.append(np.linalg.norm(B - A) / np.linalg.norm(A))
                diag = np.maximum(diag, np.abs(np.diag(B - A)) / np.diag(A))
                dabs = np.maximum(dabs, np.abs(np.diag(B - A)))
            m0 = pin.crba(mr, dr, np.zeros(7))
            print(f"M(q) corrected vs raw ({tool}, 500 random q): rel. Frobenius mean {np.mean(rel):.4f} "
                  f"max {np.max(rel):.4f}; raw M22(0) = {m0[1, 1]:.4f}\n    max change of M_ii, relative: {diag}"
                  f"\n    absolute [kg m^2]: {dabs}")

    print("check_lwr_model:", "OK" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
