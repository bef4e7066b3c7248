"""hfic.Model against Pinocchio's Python API (pip install pin), and its error behaviour.

The Pinocchio side is the project's oracle (scripts/pinocchio_oracle.py: model reduction, random
states from the URDF limits, conventions); every algorithm is compared at seeded random states
within 1e-9 relative (max |diff| / (1 + max |ref|), the oracle's measure).
"""
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import hfic
from conftest import LWR, PANDA

TOL = 1e-9
FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]

# (id, urdf, tool frame, locked joints, mimic_as_independent)
ROBOTS = [
    ("lwr", LWR, "lwr_tool_tip", [], False),
    ("panda_fingers_locked", PANDA, "panda_hand_tcp", FINGERS, True),
    ("panda_mimic_independent", PANDA, "panda_hand_tcp", [], True),
]


def rel_err(x, ref):
    x, ref = np.asarray(x, dtype=float), np.asarray(ref, dtype=float)
    assert x.shape == ref.shape, (x.shape, ref.shape)
    return float(np.max(np.abs(x - ref)) / (1.0 + np.max(np.abs(ref))))


@pytest.fixture(scope="module", params=ROBOTS, ids=[r[0] for r in ROBOTS])
def pair(request, oracle):
    _, urdf, tool, locked, mimic = request.param
    model = hfic.Model.from_urdf(str(urdf), tool_frame=tool, locked=locked or None,
                                 mimic_as_independent=mimic)
    robot = oracle.Robot(str(urdf), lock=locked)
    states, _ = oracle.random_states(robot, 20, seed=15)
    return model, robot, tool, states


def test_structure(pair):
    model, robot, tool, _ = pair
    assert model.nq == model.nv == robot.nv
    assert model.joint_names == robot.names
    assert model.tool_frame == tool
    assert tool in model.frame_names
    lo, hi = robot.limits()
    np.testing.assert_array_equal(model.lower_limits, lo)
    np.testing.assert_array_equal(model.upper_limits, hi)


def test_dynamics_match_pinocchio(pair):
    model, robot, _, states = pair
    pin, pm, pd = robot.pin, robot.model, robot.data
    worst = {}
    for q, v, a, tau in states:
        pq = robot.pin_q(q)
        m_pin = np.array(pin.crba(pm, pd, pq))
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T  # Pinocchio fills the upper triangle only
        ref = {
            "rnea": (model.rnea(q, v, a), pin.rnea(pm, pd, pq, v, a)),
            "crba": (model.crba(q), m_pin),
            "coriolis": (model.coriolis_matrix(q, v), pin.computeCoriolisMatrix(pm, pd, pq, v)),
            "gravity": (model.gravity(q), pin.computeGeneralizedGravity(pm, pd, pq)),
            "aba": (model.aba(q, v, tau), pin.aba(pm, pd, pq, v, tau)),
        }
        for key, (ours, theirs) in ref.items():
            worst[key] = max(worst.get(key, 0.0), rel_err(ours, np.array(theirs).reshape(np.shape(ours))))
    assert all(e <= TOL for e in worst.values()), worst


def link_frames(model, robot):
    """The tool frame and every link frame (Pinocchio BODY frames) of the model."""
    pin = robot.pin
    names = [f.name for f in robot.model.frames if f.type == pin.FrameType.BODY]
    return [n for n in model.frame_names if n in names or n == model.tool_frame]


def test_frames_match_pinocchio(pair):
    model, robot, _, states = pair
    pin, pm, pd = robot.pin, robot.model, robot.data
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    frames = link_frames(model, robot)
    assert len(frames) >= 8
    worst = {}
    for q, v, _, _ in states:
        pq = robot.pin_q(q)
        pin.forwardKinematics(pm, pd, pq, v, np.zeros(robot.nv))
        pin.updateFramePlacements(pm, pd)
        for name in frames:
            fid = robot.frame(name)
            acc = pin.getFrameClassicalAcceleration(pm, pd, fid, lwa)
            ref = {
                "placement": (model.frame_placement(q, name), pd.oMf[fid].homogeneous),
                "jdot_qd": (model.frame_jdot_qd(q, v, name), np.hstack([acc.linear, acc.angular])),
            }
            ref["jacobian"] = (model.frame_jacobian(q, name),
                               pin.computeFrameJacobian(pm, pd, pq, fid, lwa))
            for key, (ours, theirs) in ref.items():
                worst[key] = max(worst.get(key, 0.0), rel_err(ours, theirs))
        # the tool frame is the default
        np.testing.assert_array_equal(model.frame_jacobian(q), model.frame_jacobian(q, model.tool_frame))
    assert all(e <= TOL for e in worst.values()), worst


# ---------------------------------------------------------------------------------- inputs

@pytest.fixture(scope="module")
def lwr():
    return hfic.Model.from_urdf(LWR, tool_frame="lwr_tool_tip")


def test_array_likes_are_accepted(lwr):
    q = np.linspace(-1, 1, 7)
    g = lwr.gravity(q)
    assert g.dtype == np.float64 and g.shape == (7,)
    np.testing.assert_array_equal(lwr.gravity(list(q)), g)
    np.testing.assert_array_equal(lwr.gravity(np.arange(7)), lwr.gravity(np.arange(7.0)))  # int64
    np.testing.assert_array_equal(lwr.gravity(np.repeat(q, 2)[::2]), g)                      # strided
    np.testing.assert_array_equal(lwr.gravity(q.astype(np.float32)), lwr.gravity(q.astype(np.float32).astype(float)))
    assert lwr.crba(q).flags.c_contiguous and lwr.frame_placement(q).shape == (4, 4)


def test_outputs_are_fresh_arrays(lwr):
    q0, q1 = np.zeros(7), np.full(7, 0.5)
    m0 = lwr.crba(q0)
    copy = m0.copy()
    lwr.crba(q1)
    np.testing.assert_array_equal(m0, copy)


@pytest.mark.parametrize("bad, shape", [
    (np.zeros(6), "(6,)"), (np.zeros((7, 1)), "(7, 1)"), (np.zeros((1, 7)), "(1, 7)"), (3.0, "()"), ([], "(0,)"),
])
def test_wrong_shape_is_input_error(lwr, bad, shape):
    with pytest.raises(hfic.InputError, match=rf"q: expected shape \(7,\), got {re_escape(shape)}"):
        lwr.gravity(bad)
    with pytest.raises(ValueError):  # InputError is a ValueError too
        lwr.rnea(np.zeros(7), bad, np.zeros(7))


def re_escape(s):
    import re
    return re.escape(s)


@pytest.mark.parametrize("value, text", [(np.nan, "NaN"), (np.inf, "inf"), (-np.inf, "-inf")])
def test_non_finite_is_input_error(lwr, value, text):
    v = np.zeros(7)
    v[3] = value
    # the message is rbd's, which names the velocity qd
    with pytest.raises(hfic.InputError, match=rf"^qd\[3\] is not finite \({re_escape(text)}\)$"):
        lwr.coriolis_matrix(np.zeros(7), v)
    with pytest.raises(hfic.InputError, match=r"^tau\[3\] is not finite"):
        lwr.aba(np.zeros(7), np.zeros(7), v)


def test_not_a_number_array_is_input_error(lwr):
    with pytest.raises(hfic.InputError, match="q: not convertible to a float64 array"):
        lwr.gravity(["a"] * 7)
    with pytest.raises(hfic.InputError):
        lwr.gravity(None)


def test_unknown_frame_lists_the_frames(lwr):
    with pytest.raises(hfic.InputError, match="unknown frame 'tool0'") as e:
        lwr.frame_jacobian(np.zeros(7), "tool0")
    assert all(name in str(e.value) for name in lwr.frame_names)
    with pytest.raises(hfic.InputError, match="unknown frame 'nope'"):
        hfic.Model.from_urdf(LWR, tool_frame="nope")


def test_no_default_frame():
    m = hfic.Model.from_urdf(LWR)
    assert m.tool_frame is None
    with pytest.raises(hfic.InputError, match="no frame given"):
        m.frame_placement(np.zeros(7))
    assert m.frame_placement(np.zeros(7), "lwr_tool_tip").shape == (4, 4)


def test_missing_file_is_model_file_error(tmp_path):
    path = tmp_path / "missing.urdf"
    with pytest.raises(hfic.ModelFileError, match=r"cannot read URDF file '.*missing\.urdf': No such file") as e:
        hfic.Model.from_urdf(path)
    assert isinstance(e.value, OSError) and isinstance(e.value, hfic.ModelError)


def test_bad_urdf_and_options_are_model_errors(tmp_path):
    with pytest.raises(hfic.ModelError, match="panda_finger_joint2.*mimic.*not supported"):
        hfic.Model.from_urdf(PANDA)  # mimic joints need mimic_as_independent=True
    with pytest.raises(hfic.ModelError, match="malformed URDF"):
        hfic.Model.from_urdf_string("<robot name='x'><link name=")
    with pytest.raises(hfic.ModelError, match="unknown joint 'nope'"):
        hfic.Model.from_urdf(LWR, locked=["nope"])
    with pytest.raises(hfic.InputError, match="locked: a list of joint names"):
        hfic.Model.from_urdf(LWR, locked="lwr_a1_joint")
    bad = tmp_path / "neg.urdf"
    bad.write_text(LWR.read_text().replace('<mass value="', '<mass value="-', 1))
    with pytest.raises(hfic.ModelError, match="negative mass"):
        hfic.Model.from_urdf(bad)


def test_locked_dict_positions():
    m = hfic.Model.from_urdf(LWR, tool_frame="lwr_tool_tip", locked={"lwr_a6_joint": 0.3})
    full = hfic.Model.from_urdf(LWR, tool_frame="lwr_tool_tip")
    assert m.nv == 6 and "lwr_a6_joint" not in m.joint_names
    q = np.linspace(-0.5, 0.5, 6)
    np.testing.assert_allclose(m.frame_placement(q), full.frame_placement(np.append(q, 0.3)), atol=1e-14)


def test_interpreter_survives_bad_input():
    """Every error case in a fresh interpreter: it must end normally (no abort, no segfault)."""
    code = textwrap.dedent(f"""
        import numpy as np, hfic
        m = hfic.Model.from_urdf({str(LWR)!r}, tool_frame="lwr_tool_tip")
        bad = [np.zeros(3), np.zeros((7, 7)), np.full(7, np.nan), np.full(7, 1e300), "x", None, object()]
        n = 0
        for b in bad:
            for f in (lambda: m.rnea(b, b, b), lambda: m.crba(b), lambda: m.aba(np.zeros(7), b, b),
                      lambda: m.frame_jdot_qd(np.zeros(7), b), lambda: m.frame_jacobian(b, "nope")):
                try:
                    f()
                except hfic.HficError:
                    n += 1
        print("survived", n, m.gravity(np.zeros(7)).shape)
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("survived "), r.stdout
