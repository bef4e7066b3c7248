#!/usr/bin/env python3
"""Regenerate tests/fixtures/armature/lwr4plus_armature.json: Pinocchio with a joint armature.

    .venv-pin/bin/python scripts/gen_armature_fixture.py                 # rewrites the fixture
    .venv-pin/bin/python scripts/gen_armature_fixture.py --out /tmp/a.json

Loads models/lwr4plus.urdf with scripts/pinocchio_oracle.py's Robot (same gravity, joint order
and sampling box), sets Pinocchio's `model.armature` to ARMATURE (one entry per joint, kg m^2,
of the size of the LWR's reflected motor inertias B/(1 + K_T)), draws --samples states with
numpy's default_rng(--seed) and writes per state: q, qd, qdd, aba_tau (inputs) and
M = crba (upper triangle mirrored), tau_rnea = rnea(q, qd, qdd), aba_qdd = aba(q, qd, aba_tau),
Minv = computeMinverse (upper triangle mirrored), g and C (unchanged by a constant armature).
It checks them against each other (tau = M qdd + C qd + g, aba inverts rnea, Minv M = I, and M
minus the armature-free crba is diag(armature)) and exits 1 when a check is off by 1e-9.
The Rust test `tests/armature_fixture.rs` compares rbd's `Model::with_armature` to it at 1e-12.
The fixture is not in tests/fixtures/manifest.json (whose models have no armature).
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import pinocchio_oracle as oracle  # noqa: E402

URDF = "models/lwr4plus.urdf"
ARMATURE = [0.31, 0.27, 0.12, 0.09, 0.05, 0.03, 0.011]
CHECK_TOL = 1e-9


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=11, help="sampling seed (default 11)")
    ap.add_argument("--samples", type=int, default=6, help="number of states (default 6)")
    ap.add_argument("--out", default=os.path.join(ROOT, "tests", "fixtures", "armature", "lwr4plus_armature.json"))
    a = ap.parse_args()
    robot = oracle.Robot(os.path.join(ROOT, URDF))
    pin, np = robot.pin, robot.np
    model, n = robot.model, robot.nv
    if len(ARMATURE) != n:
        raise oracle.OracleError(f"ARMATURE has {len(ARMATURE)} entries, the model {n} joints")
    plain = model.copy()
    plain_data = plain.createData()
    model.armature = np.array(ARMATURE)
    data = model.createData()
    states, sampling = oracle.random_states(robot, a.samples, a.seed)

    def sym(x):
        upper = np.triu(np.array(x, dtype=float).reshape(n, n))
        return upper + np.triu(upper, 1).T

    def vec(x):
        return np.array(x, dtype=float).reshape(n)

    samples, worst = [], 0.0
    for theta, qd, qdd, tau in states:
        q = robot.pin_q(theta)
        M = sym(pin.crba(model, data, q))
        g = vec(pin.computeGeneralizedGravity(model, data, q))
        C = np.array(pin.computeCoriolisMatrix(model, data, q, qd), dtype=float).reshape(n, n)
        rnea = vec(pin.rnea(model, data, q, qd, qdd))
        aba = vec(pin.aba(model, data, q, qd, tau))
        minv = sym(pin.computeMinverse(model, data, q))
        m_plain = sym(pin.crba(plain, plain_data, q))
        checks = [
            oracle.rel_err(rnea - M @ qdd - C @ qd - g, rnea),
            oracle.rel_err(vec(pin.rnea(model, data, q, qd, aba)) - tau, tau),
            oracle.rel_err(minv @ M - np.eye(n), np.eye(n)),
            oracle.rel_err(M - m_plain - np.diag(ARMATURE), M),
        ]
        worst = max(worst, *checks)
        values = dict(q=theta, qd=qd, qdd=qdd, aba_tau=tau, M=M, tau_rnea=rnea, aba_qdd=aba, Minv=minv, g=g, C=C)
        samples.append({k: np.asarray(v, dtype=float).tolist() for k, v in values.items()})
    meta = dict(urdf=URDF, joint_names=robot.names, gravity=list(oracle.GRAVITY), armature=ARMATURE,
                sampling=sampling, pinocchio_version=pin.__version__,
                fields="M = crba + diag(armature), tau_rnea = rnea, aba_qdd = aba(q, qd, aba_tau), "
                       "Minv = computeMinverse, g, C = computeCoriolisMatrix; matrices as lists of rows",
                checks=dict(worst=worst, tolerance=CHECK_TOL))
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(dict(meta=meta, samples=samples), f, separators=(",", ":"), allow_nan=False)
    print(f"gen_armature_fixture: {len(samples)} samples -> {a.out} (worst self-check {worst:.1e}, "
          f"Pinocchio {pin.__version__})")
    if not worst < CHECK_TOL:
        print("gen_armature_fixture: error: self-check over 1e-9", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except oracle.OracleError as e:
        print(f"gen_armature_fixture: error: {e}", file=sys.stderr)
        sys.exit(1)
