"""hfic.Simulator: lwr-sim stepped from Python (sense → your τ → apply → record → integrate)
reproduces Scenario.run bit for bit when the loop runs the same law, and calls out of order or
bad commands are typed errors."""
import numpy as np
import pytest

import hfic
from conftest import SCENARIOS


def step_by_hand(sc, law, speed=1.0):
    """One run of `law` with the law and the simulator stepped from Python."""
    c = sc.controller(law, speed)
    sim = sc.simulator()
    sim.start(c)
    for _ in range(sim.ticks):
        m = sim.sense()
        tau = c.step(m["t"], m["q"], m["qd"], f_meas=m["f_meas"], tau_ext=m["tau_ext"], f_tool=m["f_tool"])
        sim.apply(tau)
        sim.record(c)
        sim.integrate()
    return sim.log()


CASES = [
    # rigid plane and joints, the true force (Sim. #1): the consistent start with the law
    ("sim1_circle", {}, ["proposed", "conventional"]),
    # flexible joints, the pad on the cylinder, the momentum observer (Exp. 3), shortened
    ("exp3_cylinder", {"duration": 1.5}, ["proposed", "conventional"]),
]


@pytest.mark.parametrize("name,edits,laws", CASES)
def test_a_python_loop_reproduces_run_bit_for_bit(name, edits, laws):
    sc = hfic.Scenario.load(SCENARIOS / f"{name}.toml").with_values(edits)
    ref = sc.run(laws=laws)
    for law in laws:
        expected, got = ref[law], step_by_hand(sc, law)
        assert expected["error"] is None, (name, law)
        assert got["joint_names"] == expected["joint_names"]
        keys = [k for k, v in expected.items() if isinstance(v, np.ndarray)]
        assert "f_true" in keys and "f_phi_coupling" in keys and "q" in keys
        for k in keys:
            # bit for bit (NaN where the sensor gives no force compares equal to NaN)
            assert got[k].dtype == expected[k].dtype, (name, law, k)
            np.testing.assert_array_equal(got[k], expected[k], err_msg=f"{name} / {law}: {k}")


def test_stepping_out_of_order_and_bad_commands_are_typed_errors():
    sc = hfic.Scenario.load(SCENARIOS / "sim1_circle.toml")
    c, sim = sc.controller("proposed"), sc.simulator()
    with pytest.raises(hfic.SimulationError, match="not started"):
        sim.sense()
    sim.start(c)
    with pytest.raises(hfic.SimulationError, match=r"apply\(\) called out of order.*sense\(\) next"):
        sim.apply(np.zeros(7))
    m = sim.sense()
    assert m["t"] == 0.0 and m["q"].shape == (7,) and m["f_meas"] is not None
    with pytest.raises(hfic.SimulationError, match=r"integrate\(\) called out of order"):
        sim.integrate()
    bad = np.zeros(7)
    bad[2] = np.inf
    with pytest.raises(hfic.SimulationError, match=r"tau\[2\]"):
        sim.apply(bad)
    with pytest.raises(hfic.InputError):
        sim.apply(np.zeros(3))
    sim.apply(np.zeros(7))
    sim.integrate()
    assert sim.time == pytest.approx(1e-3)
    assert sim.ticks == 4000 and sim.nv == 7
