//! The conventional force law (Iskandar et al., RA-L 2023, eq. 5–6): Cartesian impedance in the
//! free directions only (selection: no stiffness along the normal) plus a force command along
//! the constraint direction,
//! τ = g + J_ẋᵀ F_imp + J_Φᵀ (F_des − K_fp F̃ − K_fd F̃̇ − K_fi ∫F̃) + Nᵀ J₂ᵀ F_v,
//! with F_imp = −K_ẋ x̃ − D_ẋ x̃̇ (eq. 3–4 restricted to the free coordinates), D_ẋ from the
//! modal design with Λ_ẋ = (J_ẋ M⁻¹ J_ẋᵀ)⁻¹, and N the dynamically consistent projector of
//! \[J_Φ; J_ẋ\]. It neglects the velocity-dependent couplings that eq. 19 compensates.

use nalgebra::{DVector, SMatrix, Vector5};

use crate::controller::{ControlInput, Controller, Diagnostics};
use crate::damping::modal_damping5;
use crate::error::{ControlError, Result};
use crate::gains::{ForceGains, ForceLoop, ImpedanceGains};
use crate::reference::{ForceProfile, SurfaceTrajectory};
use crate::task::{ContactTask, add_jt_f};

/// The conventional law as a [`Controller`].
#[derive(Debug)]
pub struct ConventionalController {
    task: ContactTask,
    gains: ImpedanceGains,
    traj: SurfaceTrajectory,
    force: ForceProfile,
    fgains: ForceGains,
    pid: ForceLoop,
    k_x: SMatrix<f64, 5, 5>,
    diag: Diagnostics,
    t_null: DVector<f64>,
    f_v: DVector<f64>,
}

impl ConventionalController {
    /// The conventional law with impedance `gains` in the free directions and force-feedback
    /// gains `force_gains` (all zero: the pure feed-forward of eq. 5).
    pub fn new(
        task: ContactTask,
        gains: ImpedanceGains,
        traj: SurfaceTrajectory,
        force: ForceProfile,
        force_gains: ForceGains,
    ) -> Result<Self> {
        gains.validate()?;
        force_gains.validate()?;
        force.validate()?;
        let n = task.model.nv();
        let p = task.j2.nrows();
        let (kt, kr) = (gains.k_trans, gains.k_rot);
        Ok(Self {
            k_x: SMatrix::from_diagonal(&Vector5::new(kt, kt, kr, kr, kr)),
            task,
            gains,
            traj,
            force,
            fgains: force_gains,
            pid: ForceLoop::default(),
            diag: Diagnostics::default(),
            t_null: DVector::zeros(n),
            f_v: DVector::zeros(p),
        })
    }

    /// The task of the last tick.
    pub fn task(&self) -> &ContactTask {
        &self.task
    }
}

impl Controller for ConventionalController {
    fn nv(&self) -> usize {
        self.task.model.nv()
    }

    fn name(&self) -> &str {
        if self.fgains.active() { "conventional + PI" } else { "conventional" }
    }

    fn reset(&mut self) {
        self.pid.reset();
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn step(&mut self, inp: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()> {
        let n = self.task.model.nv();
        let des = self.task.begin(inp, tau, &self.traj, false, true)?;
        let fe = self.task.free_errors(&des, inp.qd);
        let fdes = self.force.eval(inp.t).x;
        let task = &self.task;
        let cws = &task.cws;

        // F_imp = −K x̃ − D x̃̇ with D from Λ_ẋ = (J_ẋ M⁻¹ J_ẋᵀ)⁻¹ (eq. 4 on the free coordinates)
        let lam_x: SMatrix<f64, 5, 5> = task.proj5.lambda().fixed_view::<5, 5>(0, 0).into_owned();
        let d_x = modal_damping5(&lam_x, &self.k_x, self.gains.zeta)?;
        let f_imp = -(self.k_x * fe.x) - d_x * fe.xd;

        // force command along the constraint: F_des + PID on F̃ = F^ext − F_des (eq. 5–6)
        let mut f_f = fdes;
        if self.fgains.active()
            && let Some(f_meas) = inp.f_phi_ext
        {
            f_f += self.pid.update(&self.fgains, inp.t, f_meas - fdes);
        }

        // τ = g − J_Φᵀ f_f (J_Φ points outward: pressing is −f_f along it) + J_ẋᵀ F_imp
        let jphi = cws.j_phi();
        for k in 0..n {
            tau[k] = task.g[k] - jphi[(0, k)] * f_f;
        }
        add_jt_f(tau, cws.j_x(), f_imp.as_slice());
        // null space: + Nᵀ J₂ᵀ F_v, F_v = −k (q_v − q_v,d) − d q̇_v
        task.null_force(inp, &task.j2, &self.gains, &mut self.f_v);
        task.add_projected_null_torque(task.proj6.null_space_torque(), &self.f_v, &mut self.t_null, tau);
        if let Some(index) = tau.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NonFiniteTorque { index });
        }
        self.diag = Diagnostics {
            f_des: fdes,
            f_phi_ctrl: f_f,
            p_des: des.p,
            phi: cws.phi()[0],
            activation: 1.0,
            sigma_min: 0.0,
        };
        Ok(())
    }
}
