#!/usr/bin/env python3
"""Regenerate the Pinocchio fixtures of the rbd tests (tests/fixtures/*.json).

Needs a venv with Pinocchio and example-robot-data, made once from the repository root:
    python3 -m venv .venv-pin && .venv-pin/bin/pip install pin example-robot-data
    .venv-pin/bin/python scripts/gen_fixtures.py                   # rewrites tests/fixtures/
    .venv-pin/bin/python scripts/gen_fixtures.py --out-dir /tmp/fx --data-dir /tmp/fx/data   # a dry run

For every case in CASES it copies the public URDF from the installed example-robot-data package into
tests/data/ (unchanged; license noted in tests/data/README.md), evaluates it with
scripts/pinocchio_oracle.py (random states from --seed) and writes compact JSON plus
manifest.json, which the Rust test `tests/pinocchio_fixtures.rs` reads (its paths and each
meta.urdf are the repository paths, whatever --out-dir and --data-dir are). CI needs no Python:
the JSON is committed. See docs/pinocchio-crosscheck.md.
"""
import argparse
import filecmp
import importlib.metadata
import json
import os
import shutil
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import pinocchio_oracle as oracle  # noqa: E402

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
ERD = "example-robot-data"


class GenError(Exception):
    """A failure reported as one line."""


def robots_dir():
    """The robots/ folder that the installed example-robot-data distribution put on disk.

    The PyPI package (6.x) has no Python module, only data files under
    site-packages/cmeel.prefix/share/example-robot-data/robots: find them through the
    distribution's file list, so no install path is assumed."""
    try:
        dist = importlib.metadata.distribution(ERD)
    except importlib.metadata.PackageNotFoundError:
        raise GenError(f"{ERD} is not installed in {sys.executable} "
                       f"(pip install pin {ERD}; see the docstring)")
    for f in dist.files or ():
        parts = f.parts
        if "robots" in parts and ERD in parts and parts.index("robots") == parts.index(ERD) + 1:
            path = str(dist.locate_file(os.path.join(*parts[:parts.index("robots") + 1])))
            if os.path.isdir(path):
                return path
    raise GenError(f"{ERD} {dist.version} is installed but lists no {ERD}/robots folder")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=7, help="sampling seed of every case (default 7)")
    ap.add_argument("--out-dir", default=os.path.join(ROOT, "tests", "fixtures"),
                    help="where the fixtures and manifest.json go (default tests/fixtures)")
    ap.add_argument("--data-dir", default=os.path.join(ROOT, "tests", "data"),
                    help="where the example-robot-data URDFs are copied to and read from "
                         "(default tests/data)")
    a = ap.parse_args()
    out_dir, data_dir = os.path.abspath(a.out_dir), os.path.abspath(a.data_dir)
    src_root = robots_dir()
    os.makedirs(out_dir, exist_ok=True)
    os.makedirs(data_dir, exist_ok=True)
    erd_version = importlib.metadata.version(ERD)
    manifest, failed, copied = [], [], {}
    for name, urdf, src, tip, lock, n in CASES:
        if src:
            copied[urdf] = os.path.join(data_dir, os.path.basename(urdf))
            shutil.copyfile(os.path.join(src_root, src), copied[urdf])
            committed = os.path.join(ROOT, urdf)
            if os.path.isfile(committed) and not filecmp.cmp(copied[urdf], committed, shallow=False):
                print(f"note: {ERD} {erd_version} {src} differs from the committed {urdf}")
        path = copied.get(urdf, os.path.join(ROOT, urdf))
        doc, passed = oracle.oracle_document(path, tip, lock, n, a.seed, urdf_label=urdf)
        fixture = f"tests/fixtures/{name}.json"
        out = os.path.join(out_dir, f"{name}.json")
        oracle.write_document(doc, out)
        print(oracle.summary(doc, os.path.relpath(out, ROOT) if out.startswith(ROOT + os.sep) else out))
        if not passed:
            failed.append(name)
        manifest.append(dict(name=name, urdf=urdf, tip=tip, lock=lock, fixture=fixture,
                             pinocchio=doc["meta"]["pinocchio_version"], samples=n))
    with open(os.path.join(out_dir, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    if failed:
        raise GenError(f"self-checks failed for {', '.join(failed)} (see meta.checks in their JSON)")
    print(f"wrote {len(manifest)} fixtures and manifest.json to {out_dir}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (GenError, oracle.OracleError) as e:
        print(f"gen_fixtures: error: {e}", file=sys.stderr)
        sys.exit(1)
