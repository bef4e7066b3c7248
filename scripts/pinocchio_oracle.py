#!/usr/bin/env python3
"""Pinocchio reference values for a fixed-base URDF, in the format of tests/fixtures/*.json.

    .venv-pin/bin/python scripts/pinocchio_oracle.py my_robot.urdf --tip tool0 --out oracle.json
    .venv-pin/bin/python scripts/pinocchio_oracle.py my_robot.urdf --tip tool0 --samples 50 --seed 3 --out o.json
    .venv-pin/bin/python scripts/pinocchio_oracle.py tests/data/panda.urdf \\
        --states tests/fixtures/panda.json --out /tmp/panda.json   # the states of an existing file

Needs pinocchio (`python3 -m venv .venv-pin && .venv-pin/bin/pip install pin example-robot-data`).
The base is fixed; every joint must have one degree of freedom (revolute, prismatic or continuous;
a continuous joint's position is written as its angle). `--lock J1,J2` removes joints from the
model, frozen at position 0, before anything is sampled or computed.

Without --states it draws --samples random states with numpy's default_rng(--seed):
q ~ U(lower, upper) (U(-pi, pi) for a joint without a usable range), qd ~ U(-vmax, vmax),
qdd ~ U(-5, 5) and aba_tau ~ U(-effort, effort), with vmax and effort from the URDF limits
(capped at 10 and 500; 1 and 10 where the URDF gives none). With --states FILE it takes q, qd, qdd
and aba_tau of every sample of FILE instead (joints matched by FILE's meta.joint_names when it has
them; --tip and --lock default to FILE's meta.tip_frame and meta.locked_joints).

For every state it writes g, M, C, tau_rnea, the tip Jacobian J, Jdot_qd, the tip pose and
aba_qdd (conventions in meta.conventions and docs/pinocchio-crosscheck.md), checks them against
each other (meta.checks) and exits 1, after writing the file, when a check is off by 1e-6 or
more. Every other failure is a one-line message and exit status 1. Compare two such files with
scripts/compare_oracle.py.
"""
import argparse
import contextlib
import json
import os
import sys
import tempfile

CHECK_TOL = 1e-6   # self-check threshold (relative); the finite-difference ones land near 1e-9
FD_STEP = 1e-6     # central-difference step along qd, for the derivative checks
GRAVITY = (0.0, 0.0, -9.81)
QDD_RANGE = 5.0
VMAX_CAP, VMAX_DEFAULT = 10.0, 1.0
EFFORT_CAP, EFFORT_DEFAULT = 500.0, 10.0

# The per-sample fields, in the order they are written.
SAMPLE_FIELDS = ("q", "qd", "qdd", "g", "M", "C", "tau_rnea", "J", "Jdot_qd", "tip_pos", "tip_rot",
                 "aba_tau", "aba_qdd")

CONVENTIONS = {
    "vectors": "one entry per joint, in the order of meta.joint_names (Pinocchio's joint order; "
               "q, qd and every other vector share the index)",
    "matrices": "a list of rows: X[i][j] is the entry in row i, column j",
    "gravity": "meta.gravity, expressed in the world frame, in m/s^2",
    "M": "joint-space inertia from pinocchio.crba; the computed upper triangle is copied into the lower",
    "C": "pinocchio.computeCoriolisMatrix(q, qd); C qd holds the Coriolis and centrifugal torques and "
         "dM/dt = C + C^T",
    "tau_rnea": "pinocchio.rnea(q, qd, qdd), equal to M qdd + C qd + g",
    "J": "6 x nv Jacobian of the tip frame, LOCAL_WORLD_ALIGNED: rows 0-2 map qd to the linear "
         "velocity of the frame origin, rows 3-5 to the angular velocity, both in world axes",
    "Jdot_qd": "(dJ/dt) qd in the rows of J: the classical acceleration of the tip origin and the "
               "angular acceleration when qdd = 0 (pinocchio.getFrameClassicalAcceleration, "
               "LOCAL_WORLD_ALIGNED), not the spatial acceleration, which differs by w x v",
    "tip_pos/tip_rot": "placement of the tip frame in the world: origin position and the rotation "
                       "matrix that maps tip-frame coordinates to world coordinates",
    "aba": "aba_qdd = pinocchio.aba(q, qd, aba_tau), the forward dynamics of a random torque",
}


class OracleError(Exception):
    """A failure the command line reports as one line."""


def import_pinocchio():
    try:
        import numpy  # noqa: F401
        import pinocchio
    except ImportError as e:
        raise OracleError(f"cannot import pinocchio ({e}); make the venv with `python3 -m venv .venv-pin "
                          "&& .venv-pin/bin/pip install pin example-robot-data` and run this script "
                          "with .venv-pin/bin/python")
    return pinocchio


@contextlib.contextmanager
def captured_stderr():
    """Collect what C++ code writes to file descriptor 2 (urdfdom prints its parse errors there)."""
    sys.stderr.flush()
    lines = []
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield lines
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            lines.extend(tmp.readlines())


# ----------------------------------------------------------------------------------- the model

class Robot:
    """A Pinocchio model of a fixed-base URDF, with its joints in one coordinate each."""

    def __init__(self, urdf, lock=()):
        pin = import_pinocchio()
        import numpy as np
        self.pin, self.np = pin, np
        if not os.path.isfile(urdf):
            raise OracleError(f"{urdf}: no such file")
        with captured_stderr() as parser_output:
            try:
                full = pin.buildModelFromUrdf(urdf)
                failure = None
            except (RuntimeError, ValueError) as e:
                failure = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        if failure is not None:
            detail = next((ln.strip() for ln in parser_output if ln.strip()), "")
            raise OracleError(f"{urdf}: Pinocchio cannot load it: {failure}" + (f" ({detail})" if detail else ""))
        for line in parser_output:  # the parser's warnings, if any, once the load went through
            sys.stderr.write(line)
        self.lock = list(lock)
        if self.lock:
            unknown = [j for j in self.lock if not full.existJointName(j)]
            if unknown:
                raise OracleError(f"--lock: no joint {', '.join(unknown)} in {urdf} "
                                  f"(joints: {', '.join(list(full.names)[1:])})")
            ids = [full.getJointId(j) for j in self.lock]
            model = pin.buildReducedModel(full, ids, pin.neutral(full))
        else:
            model = full
        model.gravity = pin.Motion(np.array(GRAVITY), np.zeros(3))
        self.model, self.data = model, model.createData()
        # One entry per degree of freedom: (joint name, index in q, "plain" or "angle").
        self.coords = []
        for jid in range(1, model.njoints):
            joint, name = model.joints[jid], model.names[jid]
            if joint.nv == 1 and joint.nq == 1:
                kind = "plain"
            elif joint.nv == 1 and joint.nq == 2:  # continuous: Pinocchio stores (cos, sin)
                kind = "angle"
            else:
                raise OracleError(f"joint {name} ({joint.shortname()}, nq={joint.nq}, nv={joint.nv}): only "
                                  "revolute, continuous and prismatic joints on a fixed base are supported")
            if joint.idx_v != len(self.coords):
                raise OracleError(f"joint {name}: unexpected velocity index {joint.idx_v}")
            self.coords.append((name, joint.idx_q, kind))
        self.nv = model.nv
        self.names = [c[0] for c in self.coords]

    def frame(self, name):
        if not self.model.existFrame(name):
            names = [f.name for f in self.model.frames]
            shown = ", ".join(names[-12:])
            raise OracleError(f"no frame {name!r} in the model (its last frames: {shown}; "
                              f"{len(names)} in all)")
        return self.model.getFrameId(name)

    def pin_q(self, theta):
        """Pinocchio's configuration vector for one coordinate per joint."""
        np = self.np
        q = np.zeros(self.model.nq)
        for (_, iq, kind), x in zip(self.coords, theta):
            if kind == "plain":
                q[iq] = x
            else:
                q[iq], q[iq + 1] = np.cos(x), np.sin(x)
        return q

    def limits(self):
        """Position limits per coordinate (None for a continuous joint), as Pinocchio read them."""
        lo, hi = [], []
        for _, iq, kind in self.coords:
            if kind == "plain":
                lo.append(float(self.model.lowerPositionLimit[iq]))
                hi.append(float(self.model.upperPositionLimit[iq]))
            else:
                lo.append(None)
                hi.append(None)
        return lo, hi

    def sampling_box(self):
        """(q low, q high, velocity bound, torque bound) per coordinate."""
        np = self.np
        lo, hi = self.limits()
        qlo = np.array([a if a is not None and np.isfinite(a) and np.isfinite(b) and b > a else -np.pi
                        for a, b in zip(lo, hi)])
        qhi = np.array([b if a is not None and np.isfinite(a) and np.isfinite(b) and b > a else np.pi
                        for a, b in zip(lo, hi)])

        def bound(raw, cap, default):
            raw = np.abs(np.asarray(raw, dtype=float))
            usable = np.isfinite(raw) & (raw > 0)
            return np.where(usable, np.minimum(raw, cap), default)

        vmax = bound(self.model.upperVelocityLimit, VMAX_CAP, VMAX_DEFAULT)
        effort = bound(self.model.upperEffortLimit, EFFORT_CAP, EFFORT_DEFAULT)
        return qlo, qhi, vmax, effort


# ---------------------------------------------------------------------------- one evaluation

def rel_err(diff, ref):
    """max|diff| / (1 + max|ref|), the measure of every self-check."""
    import numpy as np
    return float(np.max(np.abs(diff)) / (1.0 + np.max(np.abs(ref)))) if np.size(ref) else 0.0


def evaluate(robot, fid, theta, qd, qdd, aba_tau):
    """Every output field at one state, and the self-check errors of that state."""
    pin, np, model, data = robot.pin, robot.np, robot.model, robot.data
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    q = robot.pin_q(theta)
    zero = np.zeros(robot.nv)

    n = robot.nv

    def mat(x, rows):  # eigenpy hands a one-column matrix back as a 1-D array
        return np.array(x, dtype=float).reshape(rows, n)

    def vec(x):
        return np.array(x, dtype=float).reshape(n)

    def mass(qq):
        upper = np.triu(mat(pin.crba(model, data, qq), n))
        return upper + np.triu(upper, 1).T

    g = vec(pin.computeGeneralizedGravity(model, data, q))
    M = mass(q)
    C = mat(pin.computeCoriolisMatrix(model, data, q, qd), n)
    tau = vec(pin.rnea(model, data, q, qd, qdd))
    J = mat(pin.computeFrameJacobian(model, data, q, fid, lwa), 6)
    pin.forwardKinematics(model, data, q, qd, zero)
    pin.updateFramePlacements(model, data)
    a = pin.getFrameClassicalAcceleration(model, data, fid, lwa)
    jdot_qd = np.hstack([a.linear, a.angular])
    placement = data.oMf[fid]
    tip_pos, tip_rot = np.array(placement.translation), np.array(placement.rotation)
    aba_qdd = vec(pin.aba(model, data, q, qd, aba_tau))

    checks = {}
    checks["tau"] = rel_err(tau - M @ qdd - C @ qd - g, tau)
    cols = [vec(pin.rnea(model, data, q, zero, e)) - g for e in np.eye(n)]
    checks["M_vs_rnea_cols"] = rel_err(M - np.array(cols).T, M)
    checks["M_min_eig"] = float(np.min(np.linalg.eigvalsh(M)))
    q_fwd = pin.integrate(model, q, FD_STEP * qd)
    q_back = pin.integrate(model, q, -FD_STEP * qd)
    mdot = (mass(q_fwd) - mass(q_back)) / (2.0 * FD_STEP)
    skew = mdot - 2.0 * C                      # must be antisymmetric
    checks["Mdot_minus_2C_skew"] = rel_err(skew + skew.T, mdot)
    jdot = (mat(pin.computeFrameJacobian(model, data, q_fwd, fid, lwa), 6)
            - mat(pin.computeFrameJacobian(model, data, q_back, fid, lwa), 6)) / (2.0 * FD_STEP)
    checks["Jdot_qd_vs_fd"] = rel_err(jdot_qd - jdot @ qd, jdot_qd)
    pin.computeJointJacobiansTimeVariation(model, data, q, qd)
    dj = mat(pin.getFrameJacobianTimeVariation(model, data, fid, lwa), 6)
    checks["Jdot_qd_vs_dJ"] = rel_err(jdot_qd - dj @ qd, jdot_qd)
    checks["aba_rnea"] = rel_err(vec(pin.rnea(model, data, q, qd, aba_qdd)) - aba_tau, aba_tau)
    checks["aba_vs_Minv"] = rel_err(aba_qdd - np.linalg.solve(M, aba_tau - C @ qd - g), aba_qdd)

    values = dict(q=theta, qd=qd, qdd=qdd, g=g, M=M, C=C, tau_rnea=tau, J=J, Jdot_qd=jdot_qd,
                  tip_pos=tip_pos, tip_rot=tip_rot, aba_tau=aba_tau, aba_qdd=aba_qdd)
    sample = {k: np.asarray(values[k], dtype=float).tolist() for k in SAMPLE_FIELDS}
    return sample, checks


# ------------------------------------------------------------------------------------ states

def random_states(robot, n, seed):
    np = robot.np
    rng = np.random.default_rng(seed)
    qlo, qhi, vmax, effort = robot.sampling_box()
    states = []
    for _ in range(n):  # the draw order is part of the format: fixtures are regenerated from the seed
        q = rng.uniform(qlo, qhi)
        qd = rng.uniform(-vmax, vmax)
        qdd = rng.uniform(-QDD_RANGE, QDD_RANGE, robot.nv)
        tau = rng.uniform(-effort, effort)
        states.append((q, qd, qdd, tau))
    sampling = dict(seed=seed, n=n, q="U(lower, upper)", qd="U(-vmax, vmax)", qdd="U(-5, 5)",
                    aba_tau="U(-effort, effort)", vmax=vmax.tolist(), effort=effort.tolist())
    return states, sampling


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise OracleError(f"cannot read {path}: {e.strerror}")
    except ValueError as e:
        raise OracleError(f"{path}: not JSON ({e})")


def file_states(robot, doc, path):
    """The states of an oracle-format document, reordered into the model's joint order."""
    np = robot.np
    samples = doc.get("samples") if isinstance(doc, dict) else None
    if not isinstance(samples, list) or not samples:
        raise OracleError(f"{path}: no 'samples' list")
    meta = doc.get("meta") or {}
    names = meta.get("joint_names")
    if names is None:
        order = list(range(robot.nv))
    else:
        if sorted(names) != sorted(robot.names):
            missing = [j for j in robot.names if j not in names]
            extra = [j for j in names if j not in robot.names]
            raise OracleError(f"{path}: its joints do not match the model (missing {missing}, "
                              f"not in the model {extra}); check --lock")
        order = [names.index(j) for j in robot.names]  # file index of each model joint
    states = []
    for i, s in enumerate(samples):
        vecs = []
        for key in ("q", "qd", "qdd", "aba_tau"):
            v = s.get(key) if isinstance(s, dict) else None
            if not isinstance(v, list) or len(v) != robot.nv or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
                raise OracleError(f"{path}: samples[{i}].{key} is not a list of {robot.nv} numbers")
            vecs.append(np.array([float(v[k]) for k in order]))
        states.append(tuple(vecs))
    sampling = dict(meta.get("sampling") or {})
    sampling.update(n=len(states), states_from=path)
    return states, sampling


# ------------------------------------------------------------------------------------ document

def oracle_document(urdf, tip, lock=(), n=20, seed=0, states_doc=None, states_path=None, urdf_label=None):
    """Build the whole JSON document; returns (document, all checks passed)."""
    robot = Robot(urdf, lock)
    fid = robot.frame(tip)
    if states_doc is None:
        states, sampling = random_states(robot, n, seed)
    else:
        states, sampling = file_states(robot, states_doc, states_path)
    samples, worst = [], {}
    for state in states:
        sample, checks = evaluate(robot, fid, *state)
        samples.append(sample)
        for key, v in checks.items():
            if key == "M_min_eig":
                worst[key] = min(worst.get(key, v), v)
            else:
                worst[key] = max(worst.get(key, 0.0), v)
    passed = worst["M_min_eig"] > 0 and all(v < CHECK_TOL for k, v in worst.items() if k != "M_min_eig")
    model = robot.model
    lower, upper = robot.limits()
    meta = dict(
        urdf=urdf_label or urdf,
        model_name=model.name,
        locked_joints=list(robot.lock),
        joint_names=robot.names,
        nq=robot.nv,  # one coordinate per joint (a continuous joint's angle)
        nv=robot.nv,
        gravity=list(GRAVITY),
        tip_frame=tip,
        tip_parent_joint=model.names[model.frames[fid].parentJoint],
        lower_limits=lower,
        upper_limits=upper,
        sampling=sampling,
        pinocchio_version=robot.pin.__version__,
        conventions=CONVENTIONS,
        checks=dict(worst, tolerance=CHECK_TOL, passed=passed),
    )
    return dict(meta=meta, samples=samples), passed


def write_document(doc, path):
    try:
        text = json.dumps(doc, separators=(",", ":"), allow_nan=False)
    except ValueError:
        raise OracleError("a computed value is not finite (NaN or infinity): check the URDF's inertias")
    try:
        with open(path, "w") as f:
            f.write(text)
    except OSError as e:
        raise OracleError(f"cannot write {path}: {e.strerror}")


def summary(doc, out):
    m, c = doc["meta"], doc["meta"]["checks"]
    worst = max(v for k, v in c.items() if k not in ("M_min_eig", "tolerance", "passed"))
    return (f"pinocchio_oracle: {'OK' if c['passed'] else 'SELF-CHECK FAILED'}: {m['urdf']} nv={m['nv']} "
            f"tip={m['tip_frame']} samples={len(doc['samples'])} -> {out} "
            f"(worst self-check {worst:.1e}, min eig M {c['M_min_eig']:.2e}, Pinocchio {m['pinocchio_version']})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("urdf", help="URDF file (fixed base)")
    ap.add_argument("--tip", help="frame whose Jacobian, Jdot_qd and pose are written (a link or joint "
                                  "name; default with --states: the file's meta.tip_frame)")
    ap.add_argument("--lock", help="comma-separated joints to remove, frozen at 0 (default with --states: "
                                   "the file's meta.locked_joints)")
    ap.add_argument("--samples", "-n", type=int, default=20, help="number of random states (default 20)")
    ap.add_argument("--seed", type=int, default=0, help="seed of numpy's default_rng (default 0)")
    ap.add_argument("--states", metavar="FILE", help="evaluate the states of this oracle-format JSON "
                                                     "instead of sampling")
    ap.add_argument("--out", "-o", default="oracle.json", help="output JSON (default oracle.json)")
    a = ap.parse_args(argv)

    states_doc = read_json(a.states) if a.states else None
    meta = states_doc.get("meta") if isinstance(states_doc, dict) else None
    meta = meta if isinstance(meta, dict) else {}
    tip = a.tip or meta.get("tip_frame")
    if not tip:
        raise OracleError("--tip FRAME is required" + (f" ({a.states} has no meta.tip_frame)" if a.states else ""))
    if a.lock is not None:
        lock = [j for j in a.lock.split(",") if j]
    else:
        lock = list(meta.get("locked_joints") or [])
    if states_doc is None and a.samples < 1:
        raise OracleError("--samples must be at least 1")
    doc, passed = oracle_document(a.urdf, tip, lock, a.samples, a.seed, states_doc, a.states)
    write_document(doc, a.out)
    print(summary(doc, a.out))
    if not passed:
        bad = {k: v for k, v in doc["meta"]["checks"].items()
               if k not in ("M_min_eig", "tolerance", "passed") and not v < CHECK_TOL}
        print("pinocchio_oracle: error: self-checks over 1e-6: " +
              ", ".join(f"{k}={v:.1e}" for k, v in bad.items()) +
              (" (M is not positive definite)" if doc["meta"]["checks"]["M_min_eig"] <= 0 else ""),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except OracleError as e:
        print(f"pinocchio_oracle: error: {e}", file=sys.stderr)
        sys.exit(1)
    except KeyboardInterrupt:
        print("pinocchio_oracle: interrupted", file=sys.stderr)
        sys.exit(130)
