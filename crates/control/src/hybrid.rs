//! The proposed hybrid force-impedance law (Iskandar et al., RA-L 2023, eq. 14–20).
//!
//! τ = g + J̄ᵀ (F_Φ^ctrl, F_ẋ^ctrl, F_v^ctrl) (eq. 15) with
//! - F_ẋ^ctrl = M_ẋ ẍ_des + C_ẋ ẋ_des − K_ẋ x̃ − D_ẋ x̃̇ (eq. 16), M_ẋ, C_ẋ the free blocks of the
//!   constrained-system M̄, C̄ (eq. 11), D_ẋ from the modal design (footnote 6);
//! - F_v^ctrl = −k (q_v − q_v,d) − d v, v = J_v q̇ (footnote 5);
//! - F_Φ^ctrl = F_des − Λ_Φ J_Φ M⁻¹ (J_ẋᵀ F_ẋ^ctrl + J_vᵀ F_v^ctrl) plus
//!   Λ_Φ J_Φ M⁻¹ (J_ẋᵀ F_ẋ^ext + J_vᵀ F_v^ext) plus Λ_Φ (J_Φ M⁻¹ C − J̇_Φ) q̇ (eq. 19),
//!   and the optional F_PI = −k_P F̃ − k_I ∫F̃ (eq. 20), F̃ = F_Φ^ext − F_des.
//!
//! Sign convention: J_Φ = nᵀJ_p points along the outward normal (Φ > 0 outside), so the
//! paper's constraint-direction forces are expressed along +∇Φ here, and pressing into the
//! surface with the force P (the API's pressing-positive F_des and measured force) is
//! F_Φ = −P. With an ideal rigid constraint and the exact model, the pressing force predicted by
//! eq. 14 under this τ equals F_des (eq. 18): `tests/laws.rs` checks it to 1e-9 N. The ablation switch
//! [`HybridOptions::ablate_velocity_term`] drops the last term of eq. 19 (q̇ = 0 there), the
//! comparison of Simulation #1.

use nalgebra::{DVector, SMatrix, Vector5};

use crate::controller::{ControlInput, Controller, Diagnostics};
use crate::damping::modal_damping5;
use crate::error::{ControlError, Result};
use crate::gains::{ForceGains, ForceLoop, ImpedanceGains};
use crate::reference::{ForceProfile, SurfaceTrajectory};
use crate::task::{ContactTask, add_jt_f};

/// Options of the proposed law.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HybridOptions {
    /// PI(D) on the measured contact force (eq. 20); none by default ("gain-free").
    #[serde(default)]
    pub force_feedback: ForceGains,
    /// Set q̇ = 0 in the last term of eq. 19 (Simulation #1's ablation).
    #[serde(default)]
    pub ablate_velocity_term: bool,
    /// Ignore measured F_ẋ^ext, F_v^ext even when given (drops the third term of eq. 19).
    #[serde(default)]
    pub ignore_free_forces: bool,
}

/// The proposed law as a [`Controller`].
#[derive(Debug)]
pub struct HybridController {
    task: ContactTask,
    gains: ImpedanceGains,
    traj: SurfaceTrajectory,
    force: ForceProfile,
    opts: HybridOptions,
    pi: ForceLoop,
    k_x: SMatrix<f64, 5, 5>,
    diag: Diagnostics,
    t_xv: DVector<f64>,
    t_ext: DVector<f64>,
    w: DVector<f64>,
    cqd: DVector<f64>,
    tau_ext: DVector<f64>,
    f_x: Vector5<f64>,
    f_v: DVector<f64>,
}

impl HybridController {
    /// The proposed law for `task` with Table-I-style `gains`, a tangential reference and a
    /// desired-force profile.
    pub fn new(
        task: ContactTask,
        gains: ImpedanceGains,
        traj: SurfaceTrajectory,
        force: ForceProfile,
        opts: HybridOptions,
    ) -> Result<Self> {
        gains.validate()?;
        opts.force_feedback.validate()?;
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
            opts,
            pi: ForceLoop::default(),
            diag: Diagnostics::default(),
            t_xv: DVector::zeros(n),
            t_ext: DVector::zeros(n),
            w: DVector::zeros(n),
            cqd: DVector::zeros(n),
            tau_ext: DVector::zeros(n),
            f_x: Vector5::zeros(),
            f_v: DVector::zeros(p),
        })
    }

    /// The task (constraint, dynamics and extended Jacobian of the last tick).
    pub fn task(&self) -> &ContactTask {
        &self.task
    }

    /// F_ẋ^ctrl of the last tick (eq. 16).
    pub fn f_x_ctrl(&self) -> &Vector5<f64> {
        &self.f_x
    }
}

impl Controller for HybridController {
    fn nv(&self) -> usize {
        self.task.model.nv()
    }

    fn name(&self) -> &str {
        if self.opts.ablate_velocity_term { "hybrid (q̇ = 0 in eq. 19)" } else { "hybrid" }
    }

    fn reset(&mut self) {
        self.pi.reset();
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn step(&mut self, inp: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()> {
        let n = self.task.model.nv();
        let des = self.task.begin(inp, tau, &self.traj, true, false)?;
        let fe = self.task.free_errors(&des, inp.qd);
        let fdes = self.force.eval(inp.t).x;
        let task = &self.task;
        let (ext, cws) = (&task.ext, &task.cws);

        // F_ẋ^ctrl = M_ẋ ẍ_des + C_ẋ ẋ_des − K_ẋ x̃ − D_ẋ x̃̇ (eq. 16)
        let m_x: SMatrix<f64, 5, 5> = ext.m_x().fixed_view::<5, 5>(0, 0).into_owned();
        let c_x: SMatrix<f64, 5, 5> = ext.c_x().fixed_view::<5, 5>(0, 0).into_owned();
        let d_x = modal_damping5(&m_x, &self.k_x, self.gains.zeta)?;
        self.f_x = m_x * fe.xdd_des + c_x * fe.xd_des - self.k_x * fe.x - d_x * fe.xd;

        // F_v^ctrl = −k (q_v − q_v,d) − d v, v = J_v q̇ (footnote 5)
        let jv = ext.j_v();
        task.null_force(inp, jv, &self.gains, &mut self.f_v);

        // J_ẋᵀ F_ẋ + J_vᵀ F_v, and w = M⁻¹ J_Φᵀ (c = 1)
        self.t_xv.fill(0.0);
        add_jt_f(&mut self.t_xv, cws.j_x(), self.f_x.as_slice());
        add_jt_f(&mut self.t_xv, jv, self.f_v.as_slice());
        let jphi = cws.j_phi();
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += task.minv[(i, k)] * jphi[(0, k)];
            }
            self.w[i] = s;
        }
        let lam = ext.lambda_phi()[(0, 0)];

        // F_Φ^ctrl (eq. 19), along +∇Φ (outward): pressing with F_des is F_Φ = −F_des
        let mut f_phi = -fdes - lam * self.w.dot(&self.t_xv);
        if !self.opts.ignore_free_forces && (inp.f_x_ext.is_some() || inp.f_v_ext.is_some()) {
            self.t_ext.fill(0.0);
            if let Some(fx) = inp.f_x_ext {
                add_jt_f(&mut self.t_ext, cws.j_x(), fx.as_slice());
            }
            if let Some(fv) = inp.f_v_ext {
                add_jt_f(&mut self.t_ext, jv, fv.as_slice());
            }
            f_phi += lam * self.w.dot(&self.t_ext);
        } else if !self.opts.ignore_free_forces && (inp.f_tool_ext.is_some() || inp.tau_ext.is_some()) {
            // the generalized external torque: τ^ext = −J_pᵀ f for a tool force (eq. 2), or given
            if let Some(f) = inp.f_tool_ext {
                let j = task.rws.jacobian();
                for k in 0..n {
                    self.tau_ext[k] = -(j[(0, k)] * f.x + j[(1, k)] * f.y + j[(2, k)] * f.z);
                }
            } else if let Some(te) = inp.tau_ext {
                self.tau_ext.copy_from(te);
            }
            // F̄^ext = −Aᵀ τ^ext (eq. 12); its x and v parts enter as J_ẋᵀF_ẋ^ext + J_vᵀF_v^ext
            let a = ext.a_mat();
            self.t_ext.fill(0.0);
            for r in constraints::C_POINT..n {
                let mut fr = 0.0;
                for k in 0..n {
                    fr -= a[(k, r)] * self.tau_ext[k];
                }
                // J̄ row r is the matching row of J_ẋ or J_v
                for k in 0..n {
                    self.t_ext[k] += ext.j_bar()[(r, k)] * fr;
                }
            }
            f_phi += lam * self.w.dot(&self.t_ext);
        }
        if !self.opts.ablate_velocity_term {
            task.c.mul_to(inp.qd, &mut self.cqd);
            f_phi += lam * (self.w.dot(&self.cqd) - cws.j_phi_dot_qd()[0]);
        }
        // optional PI on the measured force (eq. 20)
        if self.opts.force_feedback.active()
            && let Some(f_meas) = inp.f_phi_ext
        {
            f_phi -= self.pi.update(&self.opts.force_feedback, inp.t, f_meas - fdes);
        }

        // τ = g + J_Φᵀ F_Φ + J_ẋᵀ F_ẋ + J_vᵀ F_v (eq. 15)
        for k in 0..n {
            tau[k] = task.g[k] + jphi[(0, k)] * f_phi + self.t_xv[k];
        }
        if let Some(index) = tau.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NonFiniteTorque { index });
        }
        self.diag = Diagnostics {
            f_des: fdes,
            f_phi_ctrl: f_phi,
            p_des: des.p,
            phi: cws.phi()[0],
            activation: 1.0,
            sigma_min: ext.sigma_min(),
        };
        Ok(())
    }
}
