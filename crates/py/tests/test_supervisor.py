"""A scenario with [supervisor] runs its laws supervised from Python too (the task phases in
the log and the diagnostics), and Controller.tuning / set_tuning change a law online."""
import numpy as np
import pytest

import hfic
from conftest import SCENARIOS

SUPERVISED = SCENARIOS / "examples" / "supervised_plane.toml"

# control::robot::Phase codes in the log's `phase` column
APPROACH, BLEND, TRACK, LIFT_OFF, RETREAT, DONE = 1, 2, 3, 4, 5, 6


def test_a_supervised_run_goes_through_every_phase_and_tracks_the_force():
    sc = hfic.Scenario.load(SUPERVISED)
    log = sc.run(laws=["proposed"])["proposed"]
    assert log["error"] is None
    phases = log["phase"]
    seen = [int(p) for i, p in enumerate(phases) if i == 0 or p != phases[i - 1]]
    assert seen == [APPROACH, BLEND, TRACK, LIFT_OFF, RETREAT, DONE]
    track = phases == TRACK
    err = np.abs(log["f_true"][track] - 10.0)
    assert track.sum() > 2900 and err.mean() < 1.0, (track.sum(), err.mean())


def test_the_diagnostics_carry_the_phase():
    sc = hfic.Scenario.load(SUPERVISED)
    c = sc.controller("proposed")
    sim = sc.simulator()
    sim.start(c)
    m = sim.sense()
    c.step(m["t"], m["q"], m["qd"], f_meas=m["f_meas"], tau_ext=m["tau_ext"], f_tool=m["f_tool"])
    d = c.diagnostics()
    assert d["phase"] == "approach" and isinstance(d["guard_flags"], int)
    bare = hfic.Scenario.load(SCENARIOS / "sim1_circle.toml").controller("proposed")
    q = np.array([0.1, -0.51, 0.1, 1.49, 0.0, -1.14, 0.0])
    bare.step(0.0, q, np.zeros(7), f_meas=10.0)
    assert bare.diagnostics()["phase"] == "unsupervised"


def test_set_tuning_changes_the_law_and_rejects_bad_input():
    c = hfic.Scenario.load(SCENARIOS / "sim1_circle.toml").controller("proposed")
    q = np.array([0.1, -0.51, 0.1, 1.49, 0.0, -1.14, 0.0])
    t = c.tuning()
    assert set(t) == {"impedance", "force_feedback", "force_scale"} and t["force_scale"] == 1.0
    c.step(0.0, q, np.zeros(7), f_meas=10.0)
    assert c.diagnostics()["f_des"] == 10.0
    t["force_scale"] = 0.5
    c.set_tuning(t)
    c.step(0.001, q, np.zeros(7), f_meas=10.0)
    assert c.diagnostics()["f_des"] == 5.0
    bad = dict(t, force_scale=-1.0)
    with pytest.raises(hfic.InputError, match="force_scale"):
        c.set_tuning(bad)
    with pytest.raises(hfic.InputError, match="unknown field"):
        c.set_tuning(dict(t, stiffness=1.0))
    assert c.tuning()["force_scale"] == 0.5
