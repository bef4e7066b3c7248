//! The conventional force law (Iskandar et al., RA-L 2023, eq. 5–6): Cartesian impedance in the
//! free directions only (selection: no stiffness along the normal) plus a force command along
//! the constraint direction,
//! τ = g + J_ẋᵀ F_imp + J_Φᵀ (F_des − K_fp F̃ − K_fd F̃̇ − K_fi ∫F̃) + Nᵀ J₂ᵀ F_v,
//! with F_imp = −K_ẋ x̃ − D_ẋ x̃̇ (eq. 3–4 restricted to the free coordinates), D_ẋ from the
//! modal design with Λ_ẋ = (J_ẋ M⁻¹ J_ẋᵀ)⁻¹, and N the dynamically consistent projector of
//! \[J_Φ; J_ẋ\]. It neglects the velocity-dependent couplings that eq. 19 compensates.

use nalgebra::{DVector, SMatrix};

use crate::controller::{ControlInput, Diagnostics, ForceTerms};
use crate::damping::ModalDamping;
use crate::error::Result;
use crate::force_law;
use crate::gains::{ForceGains, ForceLoop, ImpedanceGains, free_stiffness};
use crate::law::{ContactLaw, TaskController};
use crate::reference::{ForceProfile, SurfaceTrajectory};
use crate::task::{ContactTask, add_jt_f};
use crate::tuning::Tuning;

/// The conventional law (eq. 5–6) on a [`ContactTask`].
#[derive(Debug)]
pub struct ConventionalLaw {
    gains: ImpedanceGains,
    traj: SurfaceTrajectory,
    force: ForceProfile,
    /// F_des = profile × this ([`Tuning::force_scale`]).
    force_scale: f64,
    fgains: ForceGains,
    pid: ForceLoop,
    k_x: SMatrix<f64, 5, 5>,
    damping: ModalDamping<5>,
    diag: Diagnostics,
    t_null: DVector<f64>,
    f_v: DVector<f64>,
}

/// The conventional law as a [`crate::Controller`] with its own task.
pub type ConventionalController = TaskController<ConventionalLaw>;

impl TaskController<ConventionalLaw> {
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
        let law = ConventionalLaw {
            k_x: free_stiffness(&gains),
            gains,
            traj,
            force,
            force_scale: 1.0,
            fgains: force_gains,
            pid: ForceLoop::default(),
            damping: ModalDamping::default(),
            diag: Diagnostics::default(),
            t_null: DVector::zeros(n),
            f_v: DVector::zeros(p),
        };
        Ok(Self { task, law })
    }
}

impl ContactLaw for ConventionalLaw {
    fn name(&self) -> &str {
        if self.fgains.active() { "conventional + PI" } else { "conventional" }
    }

    fn reset(&mut self) {
        self.pid.reset();
    }

    fn tuning(&self) -> Tuning {
        Tuning { impedance: self.gains, force_feedback: self.fgains, force_scale: self.force_scale }
    }

    fn set_tuning(&mut self, t: &Tuning) {
        self.pid.retune(&self.fgains, &t.force_feedback);
        self.fgains = t.force_feedback;
        self.gains = t.impedance;
        self.k_x = free_stiffness(&t.impedance);
        self.force_scale = t.force_scale;
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn compute(
        &mut self,
        task: &mut ContactTask,
        inp: &ControlInput<'_>,
        tau: &mut DVector<f64>,
    ) -> Result<()> {
        let force_law::Start { des, fe, f_des } =
            force_law::start(task, inp, tau, &self.traj, &self.force, self.force_scale)?;
        task.ensure_projectors()?;
        let task = &*task;
        let cws = &task.cws;

        // F_imp = −K x̃ − D x̃̇ with D from Λ_ẋ = (J_ẋ M⁻¹ J_ẋᵀ)⁻¹ (eq. 4 on the free coordinates)
        let d_x = self.damping.compute(&task.lambda_x, &self.k_x, self.gains.zeta)?;
        let f_imp = -(self.k_x * fe.x) - d_x * fe.xd;

        // force command along the constraint: F_des + PID on F̃ = F^ext − F_des (eq. 5–6)
        let pi = force_law::feedback(&mut self.pid, &self.fgains, inp, f_des);
        let terms = ForceTerms { f_des, pi, ..ForceTerms::default() };

        // τ = g − J_Φᵀ f + J_ẋᵀ F_imp
        force_law::pressing_torque(task, terms.sum(), tau);
        add_jt_f(tau, cws.j_x(), f_imp.as_slice());
        // null space: + Nᵀ J₂ᵀ F_v, F_v = −k (q_v − q_v,d) − d q̇_v
        task.null_force(inp, &task.j2, &self.gains, &mut self.f_v);
        task.add_projected_null_torque(task.proj6.null_space_torque(), &self.f_v, &mut self.t_null, tau);
        self.diag = force_law::finish(task, tau, terms, &des, 0.0)?;
        Ok(())
    }
}
