//! What the two force laws (the conventional eq. 5–6 and the proposed eq. 14–20) share in a
//! tick, written once: the start (τ's size, the desired motion on the surface, the free
//! coordinates' errors, F_des), the force feedback on the measured pressing force, the
//! constraint row of the torque and the end (the torque check and the diagnostics).

use nalgebra::DVector;

use crate::controller::{ControlInput, Diagnostics, ForceTerms};
use crate::error::Result;
use crate::gains::{ForceGains, ForceLoop};
use crate::reference::{ForceProfile, SurfaceTrajectory};
use crate::task::{ContactTask, Desired, FreeErrors};

/// The start of a force law's tick.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Start {
    /// The desired motion at t, placed on the surface.
    pub(crate) des: Desired,
    /// x̃, x̃̇, ẋ_des, ẍ_des of the free coordinates.
    pub(crate) fe: FreeErrors,
    /// F_des(t) \[N\], pressing positive.
    pub(crate) f_des: f64,
}

/// The start of a force law's tick on an updated task: τ has length n, the desired motion of
/// `traj` at t on the surface, the free errors at q̇ and F_des(t) of `force` times
/// `force_scale` (the online level, [`crate::Tuning::force_scale`]).
pub(crate) fn start(
    task: &mut ContactTask,
    inp: &ControlInput<'_>,
    tau: &DVector<f64>,
    traj: &SurfaceTrajectory,
    force: &ForceProfile,
    force_scale: f64,
) -> Result<Start> {
    let des = task.begin(inp.t, tau, traj)?;
    let fe = task.free_errors(&des, inp.qd);
    Ok(Start { des, fe, f_des: force.eval(inp.t).x * force_scale })
}

/// The force feedback on the measured pressing force F_Φ^ext − F_des (eq. 6's PID, eq. 20's
/// PI): zero without a measurement or with all gains zero.
pub(crate) fn feedback(pid: &mut ForceLoop, gains: &ForceGains, inp: &ControlInput<'_>, f_des: f64) -> f64 {
    match inp.f_phi_ext {
        Some(f_meas) if gains.active() => pid.update(gains, inp.t, f_meas - f_des),
        _ => 0.0,
    }
}

/// The constraint row of the torque, τ = g − J_Φᵀ f with f the pressing force (J_Φ points
/// outward, so pressing is −f along it; eq. 5 and eq. 15's J_Φᵀ F_Φ): written into τ, to
/// which the law then adds its free-motion and null-space torques.
pub(crate) fn pressing_torque(task: &ContactTask, pressing: f64, tau: &mut DVector<f64>) {
    let (g, j_phi) = (task.g(), task.cws.j_phi());
    for k in 0..tau.len() {
        tau[k] = g[k] - j_phi[(0, k)] * pressing;
    }
}

/// The end of a force law's tick: τ checked (a non-finite entry names the pressing force as
/// its likely cause) and the tick's diagnostics with the eq. 19 `terms` (their sum is F_Φ^ctrl)
/// and σ_min of J̄ (0 when the law does not form it).
pub(crate) fn finish(
    task: &ContactTask,
    tau: &DVector<f64>,
    terms: ForceTerms,
    des: &Desired,
    sigma_min: f64,
) -> Result<Diagnostics> {
    let pressing = terms.sum();
    task.check_torque(tau, &[("the pressing force F_Φ", pressing)])?;
    Ok(Diagnostics {
        f_des: terms.f_des,
        f_phi_ctrl: pressing,
        terms,
        p_des: des.p,
        phi: task.cws.phi()[0],
        activation: 1.0,
        sigma_min,
        robot: Default::default(),
    })
}
