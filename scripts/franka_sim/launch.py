"""Start franka-sim (PyPI `franka-sim` 1.1.7, a MuJoCo FR3 speaking the FCI) on loopback only,
with a committed scene, and log the true contact force from inside the simulation.

    python scripts/franka_sim/launch.py --scene models/fr3_mjcf/scene_plane.xml \\
        --probe out/contact.csv [--port 1337] [--time-limit 120]

- The model is the scene's MJCF through `$FR3_MJCF` (franka-sim otherwise downloads its FR3
  model at first use); the scenes include models/fr3_mjcf/fr3.xml.
- The server binds 127.0.0.1 (`FrankaSimServer(host="127.0.0.1")`; its command line binds
  0.0.0.0), without the gripper server, and enforces the FCI's motion limits (a torque-rate
  jump aborts with `controller_torque_discontinuity`, as on the FR3).
- The probe runs in the physics thread after every MuJoCo step: the normal force of every
  contact between the geoms `tool_tip` and `surface` (`mj_contactForce`), summed, with the
  simulation time and the `message_id` of the robot state being published (robot time =
  message_id ms, which is what the client's log carries as `robot_time`). Written as CSV:
  `sim_time [s],message_id [1],f_normal [N],contacts [1]`.
- `--urdf` serves another URDF through `GetRobotModel` (the test of the model check).
- `--no-joint-friction` zeroes the joints' Coulomb friction (the ablation of docs/robot.md).
- SIGTERM or SIGINT stops the server (bounded joins) and flushes the probe; so does
  `--time-limit` seconds of wall time, so the process never outlives its test.
"""

import argparse
import logging
import os
import signal
import sys
import threading


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", required=True, help="MJCF scene (set as $FR3_MJCF)")
    ap.add_argument("--probe", required=True, help="contact-force CSV to write")
    ap.add_argument("--port", type=int, default=1337)
    ap.add_argument("--time-limit", type=float, default=300.0, help="stop after this many s of wall time")
    ap.add_argument("--urdf", help="URDF to serve through GetRobotModel (default: franka-sim's FR3)")
    ap.add_argument("--no-joint-friction", action="store_true",
                    help="zero the MJCF's joint Coulomb friction (frictionloss) after the build: "
                         "franka-sim reports the command as tau_J, so that friction reaches the "
                         "client's observer as an external torque, which a link-side sensor would not")
    ap.add_argument("--no-comm-constraints", action="store_true",
                    help="do not abort on lost command cycles (they are counted either way)")
    args = ap.parse_args()

    os.environ["FR3_MJCF"] = os.path.abspath(args.scene)
    logging.basicConfig(level=logging.WARNING, format="franka-sim %(levelname)s %(name)s: %(message)s")

    import mujoco
    import numpy as np
    from franka_sim.franka_sim_server import FrankaSimServer

    server = FrankaSimServer(
        host="127.0.0.1",
        port=args.port,
        enable_gripper=False,
        enforce_motion_limits=True,
        enforce_comm_constraints=not args.no_comm_constraints,
        urdf_path=args.urdf,
    )
    sim = server.physics_sim
    out = open(args.probe, "w", buffering=1 << 20)
    out.write("sim_time [s],message_id [1],f_normal [N],contacts [1]\n")
    ids = {}
    force = np.zeros(6)
    original = sim._read_and_publish_state

    def probed():
        original()
        m, d = sim.model, sim.data
        if not ids:
            ids["tool"] = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tool_tip")
            ids["surface"] = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "surface")
            if ids["tool"] < 0 or ids["surface"] < 0:
                raise RuntimeError("the scene needs geoms named tool_tip and surface")
        pair = {ids["tool"], ids["surface"]}
        total, count = 0.0, 0
        for i in range(d.ncon):
            c = d.contact[i]
            if {int(c.geom1), int(c.geom2)} == pair:
                mujoco.mj_contactForce(m, d, i, force)
                total += float(force[0])
                count += 1
        out.write(f"{d.time!r},{server.robot_state.state['message_id']},{total!r},{count}\n")

    sim._read_and_publish_state = probed
    if args.no_joint_friction:
        configure = sim._configure_model

        def no_friction():
            configure()
            sim.model.dof_frictionloss[:] = 0.0

        sim._configure_model = no_friction

    def stop(*_):
        threading.Thread(target=server.stop, daemon=True).start()

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    timer = threading.Timer(args.time_limit, stop)
    timer.daemon = True
    timer.start()
    try:
        server.start()
    finally:
        server.stop()
        timer.cancel()
        out.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
