#!/usr/bin/env python3
"""Regenerate the Pinocchio fixtures of the rbd tests (tests/fixtures/*.json).

Needs a Python with pinocchio and example-robot-data (see ../shared/anchors/README.md):
    python3 -m venv ~/.venv-anchors && ~/.venv-anchors/bin/pip install pin example-robot-data
    ~/.venv-anchors/bin/python scripts/gen_fixtures.py [--anchors ../shared/anchors]

It copies the public URDFs it uses from example-robot-data into tests/data/ (license noted in
tests/data/README.md), runs the anchors' oracle.py on every case and writes compact JSON plus
tests/fixtures/manifest.json, which the Rust test `tests/pinocchio_fixtures.rs` reads. CI needs
no Python: the JSON is committed.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (name, urdf in the repo, example-robot-data source or None, tip frame, locked joints, samples)
CASES = [
    ("panda", "tests/data/panda.urdf", "panda_description/urdf/panda.urdf", "panda_hand_tcp", [], 20),
    ("panda_fingers_locked", "tests/data/panda.urdf", None, "panda_hand_tcp",
     ["panda_finger_joint1", "panda_finger_joint2"], 10),
    ("lwr4plus", "models/lwr4plus.urdf", None, "lwr_tool_tip", [], 20),
    ("ur5", "tests/data/ur5_robot.urdf", "ur_description/urdf/ur5_robot.urdf", "tool0", [], 10),
    ("xarm7", "tests/data/xarm7.urdf", "xarm_description/urdf/xarm7.urdf", "link_eef", [], 10),
    ("baxter", "tests/data/baxter.urdf", "baxter_description/urdf/baxter.urdf", "left_gripper", [], 8),
    ("allegro_left_hand", "tests/data/allegro_left_hand.urdf",
     "allegro_hand_description/urdf/allegro_left_hand.urdf", "link_11.0_tip", [], 8),
    ("double_pendulum", "tests/data/double_pendulum.urdf",
     "double_pendulum_description/urdf/double_pendulum.urdf", "link2", [], 10),
    ("two_arm_torso", "tests/data/two_arm_torso.urdf", None, "r_tool", [], 20),
    ("two_arm_torso_left", "tests/data/two_arm_torso.urdf", None, "l_tool", ["r_j2"], 10),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--anchors", default=os.path.join(ROOT, "..", "shared", "anchors"))
    ap.add_argument("--seed", type=int, default=7)
    a = ap.parse_args()
    oracle = os.path.join(os.path.abspath(a.anchors), "oracle.py")
    sys.path.insert(0, os.path.dirname(oracle))
    from robots import robots_dir  # noqa: E402  (needs pinocchio)

    os.makedirs(os.path.join(ROOT, "tests", "fixtures"), exist_ok=True)
    manifest = []
    for name, urdf, src, tip, lock, n in CASES:
        dst = os.path.join(ROOT, urdf)
        if src:
            shutil.copyfile(os.path.join(robots_dir(), src), dst)
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "o.json")
            cmd = [sys.executable, oracle, dst, "--n", str(n), "--seed", str(a.seed), "--tip", tip, "--out", out]
            if lock:
                cmd += ["--lock", ",".join(lock)]
            print(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip())
            with open(out) as f:
                doc = json.load(f)
        doc["meta"]["urdf"] = urdf
        fixture = f"tests/fixtures/{name}.json"
        with open(os.path.join(ROOT, fixture), "w") as f:
            json.dump(doc, f, separators=(",", ":"))
        manifest.append(dict(name=name, urdf=urdf, tip=tip, lock=lock, fixture=fixture,
                             pinocchio=doc["meta"]["pinocchio_version"], samples=n))
    with open(os.path.join(ROOT, "tests", "fixtures", "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    print(f"wrote {len(manifest)} fixtures")


if __name__ == "__main__":
    main()
