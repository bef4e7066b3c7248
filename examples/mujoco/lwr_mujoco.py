"""MuJoCo model of the LWR IV+ with the polishing tool, built from ``models/lwr4plus.urdf``.

Reusable builder for the MuJoCo comparison (``compare.py``): the URDF is loaded by MuJoCo itself
(``MjSpec.from_file``), and this module adds only what the URDF does not have:

* a collision **pad** on the tool-tip body (a small sphere whose lowest point is the tool tip),
* the **surface** (plane or horizontal cylinder) as a world geom at the pose lwr-sim uses,
* seven **torque motors** (gear 1, control range = URDF effort: MuJoCo clamps like lwr-sim's
  ``limits.clamp_torque``),
* the solver options (elliptic cone, integrator, step) and the contact parameters.

Nothing else of the URDF is changed: masses, inertias, joint axes, limits come from the file
(MuJoCo's M(q) and bias forces equal Pinocchio's / the project's ``rbd`` to ~1e-14 on this model).
Things MuJoCo does differently from lwr-sim and which are *not* changed here (ASSUMPTIONS are
marked as such):

* joint position limits are enforced by MuJoCo (lwr-sim does not enforce them; the scenarios stay
  far from them, so this does not matter here);
* URDF velocity limits are ignored by MuJoCo (``compare.py`` checks them itself, as lwr-sim does);
* armature, joint damping and friction are 0 (rigid joints = ideal torque sources, the URDF has
  none, lwr-sim's ``joints = { kind = "rigid" }`` has none either).

Contact model (the part where the two engines genuinely differ)
----------------------------------------------------------------
MuJoCo's contact is a *soft* constraint: for an active contact the solver finds the force f from

    R f = a_ref - a1,     a_ref = -b v - k d r,     R = (1 - d)/d * A_diag,

(r: signed distance, v: its rate, a1: the resulting normal acceleration, d: the impedance from
``solimp``, A_diag: MuJoCo's diagonal approximation of the contact's inverse effective mass,
``efc_diagA``; a model constant, not the configuration's J M^-1 J^T: measured 2.877 1/kg,
identical at 20 configurations of an Exp. 3 run). Rearranged with the penetration delta = -r:

    f = (k d delta + b delta_dot + delta_ddot) / R.

So at rest it is a linear spring of stiffness K = k d / R [N/m] (independent of the
configuration, because A_diag is a constant), with a linear damper D = b / R [N s/m] and an
*inerter* 1/R [kg] on the penetration acceleration. ``solref`` with negative entries sets k, b
as k = -solref[0] / d^2, b = -solref[1] / d (MuJoCo's scaling, read back from ``efc_KBIP``), so
K = -solref[0] / (d R), D = -solref[1] / (d R); ``solimp = (d, d, ...)`` with dmin = dmax keeps d constant (no
distance-dependent impedance). Choosing a small d makes 1/R small against the arm's effective
mass at the tool (so the inerter is negligible) while k, b are scaled up to keep K and D.

``compliant_contact`` (Exp. 3, the pad): K = 3000 N/m = lwr-sim's Hunt-Crossley k; MuJoCo has
no Hunt-Crossley law, so the damping is the Kelvin-Voigt equivalent of Hunt-Crossley at the
operating force, D = k * d_HC * delta(F) = d_HC * F = 10 s/m * 10 N = 100 N s/m (ASSUMPTION:
equal at 10 N; HC's damping grows with the penetration, MuJoCo's does not, and at touch-down HC
starts at zero force whereas a Kelvin-Voigt contact can jump; MuJoCo clips the normal force at 0
like lwr-sim's max(0, ...)). Coulomb friction mu = 0.3 on an elliptic cone (condim 3, MuJoCo's
friction is also a soft constraint: its rows have no position term, so below the cone it is a
damper, saturated by the cone, instead of lwr-sim's mu f_n tanh(|v|/v_s)). The friction rows keep
MuJoCo's default parameters (``solreffriction`` unset = the normal's ``solref``: slope D = 100
N s/m); ``ContactParams.tangential_damping`` sets another slope (lwr-sim's is mu F / v_s = 600
N s/m, with which a sliding MuJoCo contact bounces; see the README). Measured on a sliding point
mass: with the default rows the forces are Coulomb's but the pad separates from the surface at
about 3 mm/s while sliding. The tangential viscous 2 N s/m of lwr-sim's pad has no MuJoCo
counterpart and is applied by ``compare.py`` as a joint torque J_p^T f_v each physics step.

``rigid_contact`` (Sim #1): lwr-sim solves the rigid constraint exactly (Baumgarte 100 rad/s).
MuJoCo cannot; the contact is made as stiff as is stable at the physics step (see
``RIGID_STIFFNESS``) and frictionless (condim 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import mujoco
import numpy as np

#: Radius of the collision sphere of the pad [m]. ASSUMPTION: lwr-sim's contact is a point (the
#: tool-tip frame origin). A small sphere touching the surface at the tool tip makes the contact
#: point and normal of MuJoCo match the point contact; when the tool tilts by an angle a the
#: sphere's contact point moves by rho * a along the surface and the gap changes by rho (1 - cos a)
#: (0.3 um for a = 1 deg with 2 mm).
PAD_RADIUS = 0.002

#: Tolerance of MuJoCo's convex collision (sphere-cylinder) [m].
CCD_TOLERANCE = 1e-10

#: Impedance d of the soft contact (solimp dmin = dmax). Small d -> small inerter 1/R (see module
#: docstring); 0.05 gives 1/R = 0.053 / A_diag, a few percent of the effective mass at the tool.
IMPEDANCE = 0.05


@dataclass
class ContactParams:
    """MuJoCo parameters of the pad-surface contact, in force units (converted by ``apply``)."""

    stiffness: float  #: K [N/m]: static normal stiffness of the contact
    damping: float  #: D [N s/m]: linear normal damping
    mu: float = 0.0  #: Coulomb coefficient (0: frictionless, condim 1)
    viscous: float = 0.0  #: tangential viscous coefficient [N s/m] (applied by the caller)
    #: damping [N s/m] of MuJoCo's friction rows: the slope of the regularised Coulomb law at zero
    #: slip velocity, below the cone (MuJoCo's friction is a damper saturated by the cone).
    #: None (default): MuJoCo's default, solreffriction = 0, i.e. the friction rows take the
    #: normal row's solref, so the slope is the normal damping D (100 N s/m for the pad).
    tangential_damping: Optional[float] = None
    impedance: float = IMPEDANCE  #: constant solimp d
    label: str = ""

    def solref_solimp(self, a_diag: float) -> tuple[list[float], list[float]]:
        """solref (-k, -b) and solimp (d, d, width, mid, power) realising K and D for a contact
        whose MuJoCo inverse-mass approximation is ``a_diag`` [1/kg]."""
        d = self.impedance
        r = (1.0 - d) / d * a_diag  # R [1/kg]
        # MuJoCo turns a negative solref into k = -solref[0] / d^2, b = -solref[1] / d (measured
        # with efc_KBIP) and uses a_ref = -b v - k d r: force stiffness k d / R = -solref[0] / (d R)
        # friction rows: no position term, only the damper (same scaling; calibrated in the README)
        fr = [0.0, 0.0] if self.tangential_damping is None else [0.0, -self.tangential_damping * r * d]
        return [-self.stiffness * r * d, -self.damping * r * d] + fr, [d, d, 0.001, 0.5, 2.0]


def compliant_contact(stiffness: float = 3000.0, hc_damping: float = 10.0, force: float = 10.0,
                      mu: float = 0.3, viscous: float = 2.0, v_s: float = 0.005) -> ContactParams:
    """The pad of lwr-sim's ``CompliantContact`` defaults: K = k, D = d_HC * F (Kelvin-Voigt
    equivalent of Hunt-Crossley at the force ``force``), Coulomb mu, viscous (caller-applied)."""
    # friction rows: MuJoCo's default (the normal's solref -> slope D). lwr-sim's regularised
    # Coulomb force mu f_n tanh(|v|/v_s) has the slope mu f_n / v_s = 600 N s/m at v = 0; that
    # value is a sensitivity variant (`lwr_sim_slope`), not the default, because MuJoCo's convex
    # friction model then lifts a sliding tool off the surface (README, "friction")
    c = ContactParams(stiffness, hc_damping * force, mu, viscous, label="compliant pad")
    c.lwr_sim_slope = mu * force / v_s
    return c


#: Stiffness [N/m] of the "rigid" contact of Sim #1: the stiffest decade that is stable at the
#: physics step of ``compare.py`` (6 kHz): 1e7 N/m -> 1 um at 10 N; 1e8 N/m chatters (contact
#: mode omega = sqrt(K / Lambda_Phi) ~ 5.5e3 rad/s, omega h ~ 0.9 at 6 kHz). Measured, see README.
RIGID_STIFFNESS = 1.0e7

#: The arm's effective mass along the surface normal at the tool at q0, Lambda_Phi =
#: 1 / (J_Phi M^-1 J_Phi^T) = 3.35 kg (computed from the URDF at the scenarios' q0; it changes by
#: some tens of percent over the paths). Used only to set a critically damped rigid stand-in.
LAMBDA_PHI_Q0 = 3.35


def rigid_contact(stiffness: float = RIGID_STIFFNESS, zeta: float = 1.0, m_eff: float = LAMBDA_PHI_Q0) -> ContactParams:
    """A stiff, frictionless contact standing in for lwr-sim's rigid one, damped with ratio
    ``zeta`` for the effective mass ``m_eff`` [kg] (ASSUMPTION: critical damping, as lwr-sim's
    critically damped Baumgarte drift correction; the impact is then nearly inelastic, as
    lwr-sim's)."""
    return ContactParams(stiffness, 2.0 * zeta * float(np.sqrt(stiffness * m_eff)), 0.0, 0.0, label="stiff (rigid stand-in)")


@dataclass
class LwrMujoco:
    """The compiled model and the ids ``compare.py`` needs."""

    model: mujoco.MjModel
    data: mujoco.MjData
    tip_site: int
    pad_geom: int
    surface_geom: int
    contact: ContactParams
    joint_names: list[str]
    effort: np.ndarray
    velocity_limit: np.ndarray
    a_diag: float = 0.0
    info: dict = field(default_factory=dict)

    # ---- contact readout ----
    def contact_force(self) -> tuple[float, np.ndarray, np.ndarray]:
        """(f_n, f_on_tool (3,), normal (3,)) summed over the pad-surface contacts of the current
        ``data`` (after mj_forward / mj_step): f_n >= 0 the normal force, f_on_tool the force of the
        surface on the tool in world axes, normal the outward surface normal (zeros if no contact)."""
        m, d = self.model, self.data
        fn, ftool, nrm = 0.0, np.zeros(3), np.zeros(3)
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            g = (c.geom[0], c.geom[1])
            if self.pad_geom not in g or self.surface_geom not in g:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            frame = c.frame.reshape(3, 3)  # rows: normal, tangent1, tangent2 (world)
            f_world = frame.T @ f6[:3]  # force of geom[0] on geom[1]... sign fixed below
            # MuJoCo's normal points from geom[0] to geom[1]; the force on geom[1] is +f_world
            on_tool = f_world if c.geom[1] == self.pad_geom else -f_world
            n_out = frame[0] if c.geom[1] == self.pad_geom else -frame[0]
            fn += f6[0]
            ftool += on_tool
            nrm = n_out
        return fn, ftool, nrm

    def tip(self) -> tuple[np.ndarray, np.ndarray]:
        """Tool-tip position (3,) and rotation (3, 3) of the current data (after kinematics)."""
        d = self.data
        return d.site_xpos[self.tip_site].copy(), d.site_xmat[self.tip_site].reshape(3, 3).copy()

    def tip_jacobian(self) -> np.ndarray:
        """6 x nv Jacobian of the tool tip [linear; angular], world axes (after kinematics)."""
        jp, jr = np.zeros((3, self.model.nv)), np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, jp, jr, self.tip_site)
        return np.vstack([jp, jr])


def _rot_to_quat(r: np.ndarray) -> list[float]:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r, dtype=float).reshape(9))
    return list(q)


def tool_start_surface(tip_pose: np.ndarray, kind: str, radius: float = 0.0, half_height: float = 0.0) -> dict:
    """The surface pose lwr-sim's ``placement = "tool_start"`` gives (crates/repro scenario.rs):
    plane frame (tool x, n x tool x, n) at the tool, n = -tool z; cylinder frame (n, y_s, n x y_s)
    centred ``radius`` below the tool, axis = local Y = n x tool x. Used only when the ``hfic``
    scenario does not provide ``surface`` itself."""
    p, rot = tip_pose[:3, 3], tip_pose[:3, :3]
    xt, n = rot[:, 0], -rot[:, 2]
    f0 = np.column_stack([xt, np.cross(n, xt), n])
    pose = np.eye(4)
    if kind == "plane":
        pose[:3, :3], pose[:3, 3] = f0, p
    elif kind == "cylinder":
        y = f0[:, 1]
        pose[:3, :3], pose[:3, 3] = np.column_stack([n, y, np.cross(n, y)]), p - n * radius
    else:
        raise ValueError(f"surface kind {kind!r} is not supported by the MuJoCo example")
    return {"kind": kind, "pose": pose, "radius": radius, "half_height": half_height}


def build(urdf: str, surface: dict, contact: ContactParams, tool_frame: str = "lwr_tool_tip",
          timestep: float = 1.0 / 6000.0, integrator: str = "implicitfast",
          q_ref: Optional[np.ndarray] = None, cone: str = "elliptic", impratio: float = 1.0,
          noslip_iterations: int = 0) -> LwrMujoco:
    """Compile the LWR + pad + surface.

    ``surface``: ``{"kind": "plane"|"cylinder", "pose": 4x4 world pose of the surface frame,
    "radius", "half_height"}`` with lwr-sim's conventions (plane: local z = outward normal;
    cylinder: axis = local Y). ``timestep``: MuJoCo's physics step [s]. ``integrator``: "euler",
    "implicitfast", "implicit" or "rk4". ``q_ref``: configuration at which MuJoCo's contact mass
    approximation A_diag is read (the scenario's q0, where the tool touches the surface). A_diag is a
    model constant, so the contact's K, D and inerter 1/R hold at every configuration.
    """
    integrators = {"euler": mujoco.mjtIntegrator.mjINT_EULER, "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
                   "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT, "rk4": mujoco.mjtIntegrator.mjINT_RK4}
    if integrator not in integrators:
        raise ValueError(f"integrator {integrator!r}: one of {sorted(integrators)}")

    def make_spec(with_surface: bool, solref=None, solimp=None, margin=0.0):
        spec = mujoco.MjSpec.from_file(str(urdf))
        spec.compiler.fusestatic = False  # keep lwr_tool_tip (otherwise fused into lwr_link_7)
        spec.option.timestep = timestep
        spec.option.integrator = integrators[integrator]
        # elliptic: with the pyramidal cone the normal compliance would depend on mu (measured)
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC if cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL
        spec.option.gravity = [0.0, 0.0, -9.81]  # as the URDF/rbd convention
        # sphere-cylinder goes through MuJoCo's general convex collider (default tolerance 1e-6 m:
        # a 0.5 um error in the distance was seen); tighten it so the cylinder is smooth at the
        # scale of the contact's compliance. Sphere-plane is analytic.
        spec.option.ccd_tolerance = CCD_TOLERANCE
        spec.option.ccd_iterations = 200
        spec.option.impratio = impratio  # 1: friction rows as soft as the normal one
        spec.option.noslip_iterations = noslip_iterations  # 0: MuJoCo's default (soft friction)
        tip = spec.body(tool_frame)
        if tip is None:
            raise ValueError(f"tool frame {tool_frame!r} is not a link of {urdf}")
        tip.add_site(name="tool_tip", pos=[0, 0, 0], size=[0.003, 0, 0])
        # the pad: sphere whose lowest point (along the tip's +z, out of the pad) is the tool tip;
        # mass 0 so that the URDF inertia stays exactly as it is. contype = conaffinity = 0: the
        # only contact is the explicit pad-surface <pair> below (its parameters are used as
        # given, no per-geom mixing, and it has solreffriction)
        tip.add_geom(name="pad", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[PAD_RADIUS, 0, 0],
                     pos=[0, 0, -PAD_RADIUS], mass=0.0, contype=0, conaffinity=0)
        for j in spec.joints:  # torque motors, clamped at the URDF effort
            lim = float(j.actfrcrange[1])
            spec.add_actuator(name=j.name + "_motor", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                              gear=[1, 0, 0, 0, 0, 0], ctrllimited=1, ctrlrange=[-lim, lim])
        if with_surface:
            pose = np.asarray(surface["pose"], dtype=float)
            kind = surface["kind"]
            wb = spec.worldbody
            if kind == "plane":  # MuJoCo plane: local z is the normal, as the project's plane
                g = wb.add_geom(name="surface", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.0, 1.0, 0.01],
                                pos=list(pose[:3, 3]), quat=_rot_to_quat(pose[:3, :3]))
            elif kind == "cylinder":  # MuJoCo cylinder axis = local z; the project's = local Y
                rs = pose[:3, :3]
                r_mj = np.column_stack([rs[:, 2], rs[:, 0], rs[:, 1]])  # (Z, X, Y): right-handed, z' = Y
                g = wb.add_geom(name="surface", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                size=[float(surface["radius"]), float(surface.get("half_height", 0.4)), 0],
                                pos=list(pose[:3, 3]), quat=_rot_to_quat(r_mj))
            else:
                raise ValueError(f"surface kind {kind!r} is not supported by the MuJoCo example")
            g.contype, g.conaffinity = 0, 0
            pair = spec.add_pair()
            pair.name, pair.geomname1, pair.geomname2 = "pad_surface", "surface", "pad"
            pair.margin = margin
            if contact.mu > 0:  # elliptic cone, sliding friction only (no torsional/rolling)
                pair.condim, pair.friction = 3, [contact.mu, contact.mu, 0.0, 0.0, 0.0]
            else:  # frictionless (condim 3 with mu = 0 would be a degenerate cone)
                pair.condim, pair.friction = 1, [0.0, 0.0, 0.0, 0.0, 0.0]
            if solref is not None:
                pair.solref, pair.solimp = solref[:2], solimp
                pair.solreffriction = solref[2:]
        return spec

    # 1) the contact's MuJoCo inverse-mass approximation A_diag (efc_diagA) at q_ref: compile
    # once with a provisional contact, put the tool on the surface, read it
    spec = make_spec(True, *contact.solref_solimp(1.0), margin=1e-3)  # margin: the contact exists at touch
    m = spec.compile()
    d = mujoco.MjData(m)
    if q_ref is not None:
        d.qpos[:] = q_ref
    mujoco.mj_forward(m, d)
    a_diag = _contact_diag_approx(m, d)
    if a_diag is None:
        raise RuntimeError("the pad is not in contact with the surface at q_ref; cannot calibrate the contact")
    solref, solimp = contact.solref_solimp(a_diag)
    spec = make_spec(True, solref, solimp)
    m = spec.compile()
    d = mujoco.MjData(m)
    names = [m.joint(i).name for i in range(m.njnt)]
    effort = np.array([m.actuator_ctrlrange[i, 1] for i in range(m.nu)])
    vel = _urdf_velocity_limits(urdf, names)
    out = LwrMujoco(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool_tip"),
                    mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "pad"),
                    mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "surface"), contact, names, effort, vel, a_diag)
    out.info = {"solref": solref, "solimp": solimp, "a_diag": a_diag, "inerter_kg": 1.0 / ((1 - contact.impedance) / contact.impedance * a_diag),
                "timestep": timestep, "integrator": integrator, "cone": cone, "impratio": impratio,
                "noslip_iterations": noslip_iterations,
                "condim": 3 if contact.mu > 0 else 1, "pad_radius": PAD_RADIUS}
    return out


def _contact_diag_approx(m: mujoco.MjModel, d: mujoco.MjData) -> Optional[float]:
    """efc_diagA of the normal row of the first pad contact (None if none)."""
    # the calibration model has a 1 mm margin, so the contact exists with the tool on the surface
    for i in range(d.ncon):
        c = d.contact[i]
        if c.efc_address >= 0:
            return float(d.efc_diagA[c.efc_address])
    return None


def _urdf_velocity_limits(urdf: str, names: list[str]) -> np.ndarray:
    """URDF joint velocity limits (MuJoCo ignores them) [rad/s], in MuJoCo's joint order."""
    import xml.etree.ElementTree as ET

    root = ET.parse(urdf).getroot()
    lim = {}
    for j in root.iter("joint"):
        el = j.find("limit")
        if el is not None and "velocity" in el.attrib:
            lim[j.attrib["name"]] = float(el.attrib["velocity"])
    return np.array([lim.get(n, np.inf) for n in names])
