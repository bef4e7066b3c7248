#!/usr/bin/env python3
"""Run our criterion benchmarks and Pinocchio's C++ benchmark (../shared/anchors) on the same
robots in one run, and print per algorithm both medians and the ratio ours/Pinocchio.

    python3 scripts/bench_compare.py [--pinocchio-bin PATH] [--anchors ../shared/anchors]

Needs the anchors' venv for Pinocchio (see ../shared/anchors/README.md); builds the native
Pinocchio benchmark into target/pinocchio-bench/ when --pinocchio-bin is not given (3-5 min of
g++). A developer tool, not part of CI. Writes target/bench/compare.md too.
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

ROBOTS = [
    # (our criterion group, URDF, tip, Pinocchio --lock)
    ("lwr4plus", "models/lwr4plus.urdf", "lwr_tool_tip", ""),
    ("panda", "tests/data/panda.urdf", "panda_hand_tcp", "panda_finger_joint1,panda_finger_joint2"),
]
# our id -> Pinocchio item (same work, see benches/dynamics.rs and the anchors' README)
PAIRS = [
    ("fk", "fk_q"),
    ("frame_jacobian", "computeFrameJacobian"),
    ("rnea", "rnea"),
    ("crba", "crba"),
    ("coriolis_matrix", "coriolis_matrix"),
    ("gravity", "gravity"),
    ("aba", "aba"),
    ("mass_matrix_inverse", "minverse"),
    ("cholesky", "pin_cholesky_decompose"),
    ("cholesky_nalgebra_fixed", "llt_eigen_fixedNxN"),
    ("control_step_hybrid", "hybrid_step"),
]


def criterion_median(group, bench_id):
    p = os.path.join(ROOT, "target", "criterion", group, bench_id, "new", "estimates.json")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        return json.load(f)["median"]["point_estimate"]


def pinocchio(binary, urdf, tip, lock):
    cmd = [binary, urdf, "--tip", tip]
    if lock:
        cmd += ["--lock", lock]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and not line.startswith("#"):
            try:
                res[parts[0]] = float(parts[1])
            except ValueError:
                pass
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pinocchio-bin")
    ap.add_argument("--anchors", default=os.path.join(ROOT, "..", "shared", "anchors"))
    a = ap.parse_args()
    binary = a.pinocchio_bin
    if not binary:
        build = os.path.join(ROOT, "target", "pinocchio-bench")
        os.makedirs(build, exist_ok=True)
        env = dict(os.environ, BUILD_DIR=build)
        subprocess.run([os.path.join(a.anchors, "build_bench.sh"), "native"], check=True, env=env)
        binary = os.path.join(build, "bench_pinocchio_native")
    # ours first, then Pinocchio, back to back on the same machine
    subprocess.run(["cargo", "bench", "--bench", "dynamics"], check=True, cwd=ROOT)
    lines = ["| robot | algorithm | rbd median [ns] | Pinocchio median [ns] | ratio |", "|---|---|---|---|---|"]
    for group, urdf, tip, lock in ROBOTS:
        pin = pinocchio(binary, os.path.join(ROOT, urdf), tip, lock)
        for ours, theirs in PAIRS:
            m = criterion_median(group, ours)
            p = next((v for k, v in pin.items() if k.startswith(theirs)), None)
            if m is None or p is None:
                continue
            lines.append(f"| {group} | {ours} / {theirs} | {m:.0f} | {p:.0f} | {m / p:.2f} |")
    table = "\n".join(lines)
    print(table)
    os.makedirs(os.path.join(ROOT, "target", "bench"), exist_ok=True)
    with open(os.path.join(ROOT, "target", "bench", "compare.md"), "w") as f:
        f.write(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
