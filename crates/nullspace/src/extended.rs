//! The extended Jacobian of hybrid force-impedance control (Iskandar et al., RA-L 2023,
//! eq. 9–12): J̄ = [J_Φ; J_x; J_v] with J_v = J₂ N (footnote 5), its inverse A, the free columns
//! A S (eq. 10), the constrained-system inertia and Coriolis matrices M̄ = AᵀMA and
//! C̄ = AᵀMȦ + AᵀCA (eq. 11), and Λ_Φ (eq. 14).
//!
//! Ȧ is analytic, `Ȧ = −A J̄̇ A`, with every piece of J̄̇ from derivatives, not from a finite
//! difference over the control period (which would lag one period):
//! - J̇_Φ, J̇_x from the task (rbd's J̇ through `constraints`);
//! - `J̇_v = J̇₂ N + J₂ Ṅ`, `Ṅ = −(d/dt J^{M+}) J − J^{M+} J̇` with J = [J_Φ; J_x];
//! - `d/dt J^{M+} = d/dt(M⁻¹) Jᵀ Λ + M⁻¹ J̇ᵀ Λ + M⁻¹ Jᵀ Λ̇`, `Λ̇ = −Λ (d/dt(J M⁻¹ Jᵀ)) Λ`,
//!   `d/dt(M⁻¹) = −M⁻¹ Ṁ M⁻¹` with `Ṁ = C + Cᵀ`.
//!
//! Two stages, like Pinocchio's compute/get pairs:
//! - [`ExtendedJacobian::update`], once per tick: what the laws read. It uses the structure of
//!   J̄: J_v = J₂N is dynamically consistent with J = [J_Φ; J_x] (J M⁻¹ J_vᵀ = 0), so
//!   A = J̄⁻¹ = [J^{M+}, M⁻¹J_vᵀ Λ_v] with Λ_v = (J_v M⁻¹ J_vᵀ)⁻¹ (no LU), M̄ is block-diagonal
//!   with the task block Λ = (J M⁻¹ Jᵀ)⁻¹ and the null-space block Λ_v, and C̄'s task block is
//!   Λ (J M⁻¹ C − J̇) J^{M+} (from C̄ = −M̄ J̄̇ A + AᵀCA, whose task rows need only J̇): M_x,
//!   C_x (eq. 16) and M_v without Ȧ, J̇_v, M̄ or C̄ formed. M⁻¹ must be the inverse of M (rbd's
//!   is). When Λ_v⁻¹ is numerically not positive definite (several null-space coordinates, one
//!   nearly lost), A is J̄⁻¹ by LU instead.
//! - [`ExtendedJacobian::compute_constrained_dynamics`], on demand: J̇_v, J̄̇, Ȧ, and all of M̄
//!   and C̄ (the null-space rows and the couplings C_xv, C_vx, C_v), for analysis and tests.
//!
//! Conditioning: every update computes σ_min(J̄) = 1/σ_max(A) by repeated squaring of AᵀA
//! ([`crate::conditioning`]: from above, to rounding unless the two smallest singular values
//! nearly coincide (then within their gap), about a tenth of a full SVD's cost) and
//! fails with [`NullspaceError::Singular`] when it is below the threshold, so a controller can
//! react. The condition number and all singular values are on demand
//! ([`ExtendedJacobian::compute_condition_number`], [`ExtendedJacobian::compute_singular_values`]).
//! Which subordinate tasks are well conditioned on the LWR IV+ (measured by
//! `tests/extended.rs`, 6-D tool task, J₂ = e_kᵀ a joint selection):
//! - e₃ᵀ (E1, the redundant "elbow" joint; the default of ARCHITECTURE.md) and e₁ᵀ, e₅ᵀ, e₇ᵀ:
//!   σ_min(J̄) ≈ 0.1 at ordinary poses;
//! - e₄ᵀ (A3, the elbow pitch) is **always** singular: with the tool pose fixed, the
//!   shoulder–wrist distance fixes q₄, so the self-motion never moves it (σ_min ≈ 1e-16);
//! - e₂ᵀ and e₆ᵀ become singular when the arm is planar (q₁ = q₃ = q₅ = 0);
//! - every choice is singular at the stretched-arm singularity q₄ = 0.

use nalgebra::{DMatrix, DMatrixView, DVector};

use crate::conditioning::SigmaMax;
use crate::dense::Dense;
use crate::error::{NullspaceError, Result, check};
use crate::kernels::{mul, mul_add, mul_sub, neg_mul, tr};
use crate::projector::TaskProjector;

/// Most joints (and task coordinates) of an [`ExtendedJacobian`]: 512 (≈ 25 dense n × n
/// buffers, 50 MB at the limit).
pub const MAX_JOINTS: usize = 512;

/// The task Jacobians and their derivatives for one update.
#[derive(Clone, Copy, Debug)]
pub struct TaskJacobians<'a> {
    /// J_Φ (c × n), eq. 8.
    pub j_phi: &'a DMatrix<f64>,
    /// J̇_Φ (c × n).
    pub j_phi_dot: &'a DMatrix<f64>,
    /// J_x ((m − c) × n).
    pub j_x: &'a DMatrix<f64>,
    /// J̇_x ((m − c) × n).
    pub j_x_dot: &'a DMatrix<f64>,
    /// J₂ (p × n), the subordinate task of footnote 5.
    pub j2: &'a DMatrix<f64>,
    /// J̇₂ (p × n); zero for a joint selection.
    pub j2_dot: &'a DMatrix<f64>,
}

/// The selection Jacobian of the given joints (p × n): the default subordinate task of
/// footnote 5 (a joint-space impedance on those joints).
pub fn joint_selection(n: usize, joints: &[usize]) -> DMatrix<f64> {
    let mut s = DMatrix::zeros(joints.len(), n);
    for (r, &j) in joints.iter().enumerate() {
        if j < n {
            s[(r, j)] = 1.0;
        }
    }
    s
}

/// Preallocated extended-Jacobian computation for c constrained, m − c free and p null-space
/// coordinates (n = m + p). See the module docs for the two stages and the conditioning of J̄
/// on the LWR IV+.
#[derive(Debug)]
pub struct ExtendedJacobian {
    n: usize,
    c: usize,
    mf: usize,
    p: usize,
    threshold: f64,
    j_task: DMatrix<f64>,
    j_task_dot: DMatrix<f64>,
    proj: TaskProjector,
    j_v: DMatrix<f64>,
    j_bar: DMatrix<f64>,
    /// A = J̄⁻¹ (n × n).
    a: DMatrix<f64>,
    /// M⁻¹ J_vᵀ (n × p; M A_v in the LU case) and M⁻¹ J_vᵀ Λ_v, A's null-space columns.
    minv_jvt: DMatrix<f64>,
    a_v: DMatrix<f64>,
    /// J_v M⁻¹ J_vᵀ = Λ_v⁻¹ and Λ_v (p × p), M̄'s null-space block.
    inv_lambda_v: DMatrix<f64>,
    lambda_v: DMatrix<f64>,
    /// J M⁻¹ C − J̇ (m × n), (J M⁻¹ C − J̇) J^{M+} (m × m) and C̄'s task block
    /// Λ (J M⁻¹ C − J̇) J^{M+} (m × m).
    jminv_c_minus_jdot: DMatrix<f64>,
    c_task_right: DMatrix<f64>,
    c_task: DMatrix<f64>,
    /// J_Φ M⁻¹ J_Φᵀ = Λ_Φ⁻¹ and Λ_Φ (c × c).
    inv_lambda_phi: DMatrix<f64>,
    lambda_phi: DMatrix<f64>,
    /// σ_min(J̄) of the last update, and the repeated squaring that gives σ_max(A), σ_max(J̄).
    sigma_min: f64,
    conditioning: SigmaMax,
    /// The last update succeeded / the constrained dynamics are of that update.
    updated: bool,
    derivatives: bool,
    d: Derivatives,
    sigma: DVector<f64>,
    u: DMatrix<f64>,
    v: DMatrix<f64>,
    dense: Dense,
}

/// The on-demand stage: J̇_v, J̄̇, Ȧ, M̄, C̄ and their intermediate products.
#[derive(Debug)]
struct Derivatives {
    j_v_dot: DMatrix<f64>,
    j_bar_dot: DMatrix<f64>,
    a_dot: DMatrix<f64>,
    mdot: DMatrix<f64>,
    /// (J M⁻¹) Ṁ (m × n).
    jminv_mdot: DMatrix<f64>,
    /// d/dt (J M⁻¹ Jᵀ) (m × m).
    inv_lambda_dot: DMatrix<f64>,
    /// Λ · d/dt (J M⁻¹ Jᵀ) (m × m).
    lambda_inv_lambda_dot: DMatrix<f64>,
    /// J₂ M⁻¹, J₂ M⁻¹ Ṁ (p × n).
    j2_minv: DMatrix<f64>,
    j2_minv_mdot: DMatrix<f64>,
    /// J₂ (d/dt M⁻¹ Jᵀ + M⁻¹ J̇ᵀ), J₂ M⁻¹ Jᵀ, J₂ d/dt J^{M+} (p × m).
    j2_dminv_jt: DMatrix<f64>,
    j2_minv_jt: DMatrix<f64>,
    j2_d_jmplus: DMatrix<f64>,
    /// J₂ J^{M+} = J₂ M⁻¹ Jᵀ Λ (p × m).
    j2_jmplus: DMatrix<f64>,
    /// J̄̇ A, M A, C A (n × n).
    j_bar_dot_a: DMatrix<f64>,
    m_a: DMatrix<f64>,
    c_a: DMatrix<f64>,
    lambda_dot: DMatrix<f64>,
    m_bar: DMatrix<f64>,
    c_bar: DMatrix<f64>,
}

impl Derivatives {
    fn new(n: usize, m: usize, p: usize) -> Self {
        let z = DMatrix::zeros;
        Self {
            j_v_dot: z(p, n),
            j_bar_dot: z(n, n),
            a_dot: z(n, n),
            mdot: z(n, n),
            jminv_mdot: z(m, n),
            inv_lambda_dot: z(m, m),
            lambda_inv_lambda_dot: z(m, m),
            j2_minv: z(p, n),
            j2_minv_mdot: z(p, n),
            j2_dminv_jt: z(p, m),
            j2_minv_jt: z(p, m),
            j2_d_jmplus: z(p, m),
            j2_jmplus: z(p, m),
            j_bar_dot_a: z(n, n),
            m_a: z(n, n),
            c_a: z(n, n),
            lambda_dot: z(m, m),
            m_bar: z(n, n),
            c_bar: z(n, n),
        }
    }
}

impl ExtendedJacobian {
    /// Buffers for n joints, c constrained and `m_free` = m − c free task coordinates; the null
    /// space has p = n − c − m_free coordinates. σ_min threshold 1e-6 by default.
    ///
    /// Errors: [`NullspaceError::TooLarge`] when n exceeds [`MAX_JOINTS`] (the buffers hold
    /// about 25 dense n × n matrices), [`NullspaceError::DimensionMismatch`] when c + m_free > n
    /// or c = 0.
    pub fn new(n: usize, c: usize, m_free: usize) -> Result<Self> {
        for (what, value) in
            [("joints n", n), ("constrained coordinates c", c), ("free coordinates m_free", m_free)]
        {
            if value > MAX_JOINTS {
                return Err(NullspaceError::TooLarge { what, value, limit: MAX_JOINTS });
            }
        }
        if c + m_free > n || c == 0 {
            return Err(NullspaceError::DimensionMismatch {
                what: "task (c + m_free must be ≤ n, c ≥ 1)",
                expected_rows: n,
                expected_cols: 1,
                rows: c + m_free,
                cols: c,
            });
        }
        let m = c + m_free;
        let p = n - m;
        let z = DMatrix::zeros;
        Ok(Self {
            n,
            c,
            mf: m_free,
            p,
            threshold: 1e-6,
            j_task: z(m, n),
            j_task_dot: z(m, n),
            proj: TaskProjector::new(n, m),
            j_v: z(p, n),
            j_bar: z(n, n),
            a: z(n, n),
            minv_jvt: z(n, p),
            a_v: z(n, p),
            inv_lambda_v: z(p, p),
            lambda_v: z(p, p),
            jminv_c_minus_jdot: z(m, n),
            c_task_right: z(m, m),
            c_task: z(m, m),
            inv_lambda_phi: z(c, c),
            lambda_phi: z(c, c),
            sigma_min: 0.0,
            conditioning: SigmaMax::new(n),
            updated: false,
            derivatives: false,
            d: Derivatives::new(n, m, p),
            sigma: DVector::zeros(n),
            u: z(n, n),
            v: z(n, n),
            dense: Dense::new(n),
        })
    }

    /// Fail with [`NullspaceError::Singular`] when σ_min(J̄) < `threshold`.
    pub fn with_sigma_threshold(mut self, threshold: f64) -> Self {
        self.threshold = threshold;
        self
    }

    /// The per-tick stage: J̄ (eq. 9), A = J̄⁻¹ (eq. 10), σ_min(J̄), the task and null-space
    /// blocks of M̄ and C̄'s task block (eq. 11, so M_x, C_x of eq. 16 and M_v) and Λ_Φ (eq. 14),
    /// from M, M⁻¹ (its inverse), C (n × n, e.g. from rbd) and the task Jacobians. Allocation-
    /// free. Ȧ and the rest of M̄, C̄: [`ExtendedJacobian::compute_constrained_dynamics`].
    pub fn update(
        &mut self,
        m: &DMatrix<f64>,
        minv: &DMatrix<f64>,
        cmat: &DMatrix<f64>,
        t: &TaskJacobians<'_>,
    ) -> Result<()> {
        self.updated = false;
        self.derivatives = false;
        let (n, c, mf, p) = (self.n, self.c, self.mf, self.p);
        check("M", m, n, n)?;
        check("M^-1", minv, n, n)?;
        check("C", cmat, n, n)?;
        check("J_phi", t.j_phi, c, n)?;
        check("J_phi_dot", t.j_phi_dot, c, n)?;
        check("J_x", t.j_x, mf, n)?;
        check("J_x_dot", t.j_x_dot, mf, n)?;
        check("J2", t.j2, p, n)?;
        check("J2_dot", t.j2_dot, p, n)?;

        // task J = [J_Φ; J_x], its projector, and J_v = J₂ N (footnote 5)
        self.j_task.rows_mut(0, c).copy_from(t.j_phi);
        self.j_task.rows_mut(c, mf).copy_from(t.j_x);
        self.j_task_dot.rows_mut(0, c).copy_from(t.j_phi_dot);
        self.j_task_dot.rows_mut(c, mf).copy_from(t.j_x_dot);
        // a task that lost rank fails here as NotPositiveDefinite (J M⁻¹ Jᵀ)
        self.proj.update(&self.j_task, minv)?;
        mul(&mut self.j_v, t.j2, self.proj.null_space_velocity());

        // J̄ (eq. 9), A = J̄⁻¹ (eq. 10), conditioning σ_min(J̄) = 1/σ_max(A)
        let mm = c + mf;
        self.j_bar.rows_mut(0, mm).copy_from(&self.j_task);
        self.j_bar.rows_mut(mm, p).copy_from(&self.j_v);
        self.update_inverse(m, minv)?;
        self.update_conditioning()?;

        self.update_c_task(cmat);
        self.update_lambda_phi(minv, t.j_phi)?;
        self.updated = true;
        Ok(())
    }

    /// A = J̄⁻¹ (eq. 10) = [J^{M+}, M⁻¹J_vᵀ Λ_v], Λ_v = (J_v M⁻¹ J_vᵀ)⁻¹ (dynamic consistency), or J̄⁻¹
    /// by LU when Λ_v⁻¹ is numerically not positive definite; [`NullspaceError::Singular`] when
    /// the LU finds a zero pivot.
    fn update_inverse(&mut self, m: &DMatrix<f64>, minv: &DMatrix<f64>) -> Result<()> {
        let mm = self.c + self.mf;
        mul(&mut self.minv_jvt, minv, tr(&self.j_v));
        mul(&mut self.inv_lambda_v, &self.j_v, &self.minv_jvt);
        let lambda_v_ok =
            self.dense.spd_inverse("J_v M^-1 J_v^T", &self.inv_lambda_v, &mut self.lambda_v).is_ok();
        if lambda_v_ok {
            mul(&mut self.a_v, &self.minv_jvt, &self.lambda_v);
            self.a.columns_mut(0, mm).copy_from(self.proj.dyn_consistent_inverse());
            self.a.columns_mut(mm, self.p).copy_from(&self.a_v);
            return Ok(());
        }
        if self.dense.lu_inverse(&self.j_bar, &mut self.a).is_none() {
            self.sigma_min = 0.0;
            return Err(NullspaceError::Singular {
                which: "J_bar",
                sigma_min: 0.0,
                threshold: self.threshold,
            });
        }
        // M̄'s null-space block Λ_v = A_vᵀ M A_v from the LU's null-space columns
        self.a_v.copy_from(&self.a.columns(mm, self.p));
        mul(&mut self.minv_jvt, m, &self.a_v);
        mul(&mut self.lambda_v, tr(&self.a_v), &self.minv_jvt);
        Ok(())
    }

    /// σ_min(J̄) = 1/σ_max(A), or [`NullspaceError::Singular`] below the threshold.
    fn update_conditioning(&mut self) -> Result<()> {
        self.sigma_min = 1.0 / self.conditioning.compute(&self.a);
        if !(self.sigma_min >= self.threshold) {
            return Err(NullspaceError::Singular {
                which: "J_bar",
                sigma_min: self.sigma_min,
                threshold: self.threshold,
            });
        }
        Ok(())
    }

    /// C̄'s task block Λ (J M⁻¹ C − J̇) J^{M+} (m × m; eq. 11): the task rows of C̄ = −M̄ J̄̇ A + AᵀCA with
    /// M̄ block-diagonal and (J^{M+})ᵀ = Λ J M⁻¹.
    fn update_c_task(&mut self, cmat: &DMatrix<f64>) {
        mul(&mut self.jminv_c_minus_jdot, self.proj.j_minv(), cmat);
        self.jminv_c_minus_jdot -= &self.j_task_dot;
        mul(&mut self.c_task_right, &self.jminv_c_minus_jdot, self.proj.dyn_consistent_inverse());
        mul(&mut self.c_task, self.proj.lambda(), &self.c_task_right);
    }

    /// Λ_Φ = (J_Φ M⁻¹ J_Φᵀ)⁻¹ (eq. 14) from the constrained block of J M⁻¹ Jᵀ.
    fn update_lambda_phi(&mut self, minv: &DMatrix<f64>, j_phi: &DMatrix<f64>) -> Result<()> {
        let (n, c) = (self.n, self.c);
        self.inv_lambda_phi.copy_from(&self.proj.lambda_inverse().view((0, 0), (c, c)));
        if c == 1 {
            // point contact: the scalar 1/(J_Φ M⁻¹ J_Φᵀ), relative to the inertia scale of M⁻¹
            let inv_lambda = self.inv_lambda_phi[(0, 0)];
            let minv_max = (0..n).fold(0.0_f64, |m, i| m.max(minv[(i, i)]));
            let scale = minv_max * j_phi.norm_squared();
            if !(inv_lambda > crate::dense::SPD_RTOL.sqrt() * scale) {
                return Err(NullspaceError::NotPositiveDefinite { which: "J_phi M^-1 J_phi^T", index: 0 });
            }
            self.lambda_phi[(0, 0)] = 1.0 / inv_lambda;
            Ok(())
        } else {
            self.dense.spd_inverse("J_phi M^-1 J_phi^T", &self.inv_lambda_phi, &mut self.lambda_phi)
        }
    }

    /// The on-demand stage at the state of the last [`ExtendedJacobian::update`] (same M, M⁻¹,
    /// C and task Jacobians): J̇_v, J̄̇, Ȧ = −A J̄̇ A, and all of M̄ = AᵀMA and C̄ = AᵀMȦ + AᵀCA
    /// (eq. 11). Allocation-free. [`NullspaceError::StageMissing`] without a successful update.
    pub fn compute_constrained_dynamics(
        &mut self,
        m: &DMatrix<f64>,
        minv: &DMatrix<f64>,
        cmat: &DMatrix<f64>,
        t: &TaskJacobians<'_>,
    ) -> Result<()> {
        if !self.updated {
            return Err(NullspaceError::StageMissing {
                what: "ExtendedJacobian::compute_constrained_dynamics",
                needs: "ExtendedJacobian::update",
            });
        }
        let (n, p) = (self.n, self.p);
        check("M", m, n, n)?;
        check("M^-1", minv, n, n)?;
        check("C", cmat, n, n)?;
        check("J2", t.j2, p, n)?;
        check("J2_dot", t.j2_dot, p, n)?;
        self.update_j_v_dot(minv, cmat, t);
        let mm = self.c + self.mf;
        self.d.j_bar_dot.rows_mut(0, mm).copy_from(&self.j_task_dot);
        self.d.j_bar_dot.rows_mut(mm, p).copy_from(&self.d.j_v_dot);
        self.update_m_bar_c_bar(m, cmat);
        self.derivatives = true;
        Ok(())
    }

    /// J̇_v = J̇₂ N + J₂ Ṅ (footnote 5) with J = [J_Φ; J_x], Ṁ = C + Cᵀ and, since M⁻¹ is
    /// symmetric and only the p rows J₂ Ṅ are needed (p·n² work instead of n³):
    /// - Λ̇ = −Λ (J̇ (J M⁻¹)ᵀ + (J M⁻¹) J̇ᵀ − (J M⁻¹) Ṁ (J M⁻¹)ᵀ) Λ (d/dt M⁻¹ = −M⁻¹ Ṁ M⁻¹);
    /// - J₂ d/dt J^{M+} = (J₂ M⁻¹ J̇ᵀ − (J₂ M⁻¹) Ṁ (J M⁻¹)ᵀ) Λ + (J₂ M⁻¹ Jᵀ) Λ̇;
    /// - J₂ Ṅ = −(J₂ d/dt J^{M+}) J − (J₂ J^{M+}) J̇, J₂ J^{M+} = (J₂ M⁻¹ Jᵀ) Λ.
    fn update_j_v_dot(&mut self, minv: &DMatrix<f64>, cmat: &DMatrix<f64>, t: &TaskJacobians<'_>) {
        let (lambda, jminv) = (self.proj.lambda(), self.proj.j_minv());
        let d = &mut self.d;
        // Ṁ = C + Cᵀ
        d.mdot.tr_copy_from(cmat);
        d.mdot += cmat;
        // Λ̇
        mul(&mut d.inv_lambda_dot, &self.j_task_dot, tr(jminv));
        let mm = self.c + self.mf;
        for i in 0..mm {
            for j in 0..i {
                let s = d.inv_lambda_dot[(i, j)] + d.inv_lambda_dot[(j, i)];
                d.inv_lambda_dot[(i, j)] = s;
                d.inv_lambda_dot[(j, i)] = s;
            }
            d.inv_lambda_dot[(i, i)] *= 2.0;
        }
        mul(&mut d.jminv_mdot, jminv, &d.mdot);
        mul_sub(&mut d.inv_lambda_dot, &d.jminv_mdot, tr(jminv));
        mul(&mut d.lambda_inv_lambda_dot, lambda, &d.inv_lambda_dot);
        neg_mul(&mut d.lambda_dot, &d.lambda_inv_lambda_dot, lambda);
        // J₂ d/dt J^{M+}
        mul(&mut d.j2_minv, t.j2, minv);
        mul(&mut d.j2_minv_mdot, &d.j2_minv, &d.mdot);
        neg_mul(&mut d.j2_dminv_jt, &d.j2_minv_mdot, tr(jminv));
        mul_add(&mut d.j2_dminv_jt, &d.j2_minv, tr(&self.j_task_dot));
        mul(&mut d.j2_d_jmplus, &d.j2_dminv_jt, lambda);
        mul(&mut d.j2_minv_jt, &d.j2_minv, tr(&self.j_task));
        mul_add(&mut d.j2_d_jmplus, &d.j2_minv_jt, &d.lambda_dot);
        // J̇_v = J̇₂ N − (J₂ d/dt J^{M+}) J − (J₂ J^{M+}) J̇
        mul(&mut d.j_v_dot, t.j2_dot, self.proj.null_space_velocity());
        mul_sub(&mut d.j_v_dot, &d.j2_d_jmplus, &self.j_task);
        mul(&mut d.j2_jmplus, &d.j2_minv_jt, lambda);
        mul_sub(&mut d.j_v_dot, &d.j2_jmplus, &self.j_task_dot);
    }

    /// Ȧ = −A J̄̇ A, M̄ = AᵀMA and C̄ = AᵀMȦ + AᵀCA = −M̄ (J̄̇ A) + Aᵀ(C A) (eq. 11).
    fn update_m_bar_c_bar(&mut self, m: &DMatrix<f64>, cmat: &DMatrix<f64>) {
        let (a, d) = (&self.a, &mut self.d);
        mul(&mut d.j_bar_dot_a, &d.j_bar_dot, a);
        neg_mul(&mut d.a_dot, a, &d.j_bar_dot_a);
        mul(&mut d.m_a, m, a);
        mul(&mut d.m_bar, tr(a), &d.m_a);
        neg_mul(&mut d.c_bar, &d.m_bar, &d.j_bar_dot_a);
        mul(&mut d.c_a, cmat, a);
        mul_add(&mut d.c_bar, tr(a), &d.c_a);
    }

    /// All singular values of the last J̄, descending, by a full SVD (faer): for analysis, not
    /// needed per tick ([`ExtendedJacobian::sigma_min`] is kept current by every update).
    pub fn compute_singular_values(&mut self) -> Result<&DVector<f64>> {
        self.dense.svd(&self.j_bar, &mut self.sigma, &mut self.u, &mut self.v)?;
        Ok(&self.sigma)
    }

    /// Condition number σ_max/σ_min of the last J̄ (σ_max by repeated squaring, σ_min of the
    /// update; see [`crate::conditioning`] for their accuracy).
    pub fn compute_condition_number(&mut self) -> f64 {
        self.conditioning.compute(&self.j_bar) / self.sigma_min
    }

    /// (n, c, m − c, p).
    pub fn dims(&self) -> (usize, usize, usize, usize) {
        (self.n, self.c, self.mf, self.p)
    }
    /// J̄ = [J_Φ; J_x; J_v] (n × n), eq. 9.
    pub fn j_bar(&self) -> &DMatrix<f64> {
        &self.j_bar
    }
    /// J_v = J₂ N (p × n), footnote 5.
    pub fn j_v(&self) -> &DMatrix<f64> {
        &self.j_v
    }
    /// A = J̄⁻¹ (n × n), eq. 10.
    pub fn a_mat(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// The free columns A S (n × (n − c)) of eq. 10: q̇ = A S (ẋ, v) on the constraint.
    pub fn a_free(&self) -> DMatrixView<'_, f64> {
        self.a.columns(self.c, self.n - self.c)
    }
    /// M_x, the task-space inertia of the free directions (eq. 16): the free block of Λ.
    pub fn m_x(&self) -> DMatrixView<'_, f64> {
        self.proj.lambda().view((self.c, self.c), (self.mf, self.mf))
    }
    /// C_x (eq. 16): the free block of Λ (J M⁻¹ C − J̇) J^{M+}.
    pub fn c_x(&self) -> DMatrixView<'_, f64> {
        self.c_task.view((self.c, self.c), (self.mf, self.mf))
    }
    /// M_v = Λ_v = (J_v M⁻¹ J_vᵀ)⁻¹, the null-space inertia.
    pub fn m_v(&self) -> DMatrixView<'_, f64> {
        self.lambda_v.view((0, 0), (self.p, self.p))
    }
    /// Λ_Φ = (J_Φ M⁻¹ J_Φᵀ)⁻¹ (c × c), eq. 14.
    pub fn lambda_phi(&self) -> &DMatrix<f64> {
        &self.lambda_phi
    }
    /// The projector of the task J = [J_Φ; J_x]: Λ, J^{M+}, N.
    pub fn task_projector(&self) -> &TaskProjector {
        &self.proj
    }
    /// σ_min(J̄) of the last update (see the module docs).
    pub fn sigma_min(&self) -> f64 {
        self.sigma_min
    }
    /// A guaranteed lower bound of σ_min(J̄): 1/‖A‖_F ≤ σ_min (‖A‖₂ ≤ ‖A‖_F).
    pub fn sigma_min_lower_bound(&self) -> f64 {
        1.0 / self.a.norm()
    }

    /// The on-demand quantities, when [`ExtendedJacobian::compute_constrained_dynamics`] ran
    /// after the last update.
    fn derived(&self) -> Option<&Derivatives> {
        self.derivatives.then_some(&self.d)
    }
    /// J̄̇ (n × n), from [`ExtendedJacobian::compute_constrained_dynamics`].
    pub fn j_bar_dot(&self) -> Option<&DMatrix<f64>> {
        self.derived().map(|d| &d.j_bar_dot)
    }
    /// J̇_v (p × n), from [`ExtendedJacobian::compute_constrained_dynamics`].
    pub fn j_v_dot(&self) -> Option<&DMatrix<f64>> {
        self.derived().map(|d| &d.j_v_dot)
    }
    /// Ȧ (n × n), from [`ExtendedJacobian::compute_constrained_dynamics`].
    pub fn a_dot(&self) -> Option<&DMatrix<f64>> {
        self.derived().map(|d| &d.a_dot)
    }
    /// M̄ = AᵀMA over all n coordinates (Φ, x, v); eq. 11's M̄ is
    /// [`ExtendedJacobian::m_bar_free`]. From [`ExtendedJacobian::compute_constrained_dynamics`].
    pub fn m_bar(&self) -> Option<&DMatrix<f64>> {
        self.derived().map(|d| &d.m_bar)
    }
    /// C̄ = AᵀMȦ + AᵀCA over all n coordinates, from
    /// [`ExtendedJacobian::compute_constrained_dynamics`].
    pub fn c_bar(&self) -> Option<&DMatrix<f64>> {
        self.derived().map(|d| &d.c_bar)
    }
    /// M̄ of eq. 11: the (n − c) × (n − c) block of the free coordinates (x, v).
    pub fn m_bar_free(&self) -> Option<DMatrixView<'_, f64>> {
        let k = self.n - self.c;
        self.derived().map(|d| d.m_bar.view((self.c, self.c), (k, k)))
    }
    /// C̄ of eq. 11 (free block).
    pub fn c_bar_free(&self) -> Option<DMatrixView<'_, f64>> {
        let k = self.n - self.c;
        self.derived().map(|d| d.c_bar.view((self.c, self.c), (k, k)))
    }
    /// C_v, the null-space block of C̄.
    pub fn c_v(&self) -> Option<DMatrixView<'_, f64>> {
        let m = self.c + self.mf;
        self.derived().map(|d| d.c_bar.view((m, m), (self.p, self.p)))
    }
    /// C_xv, the Coriolis coupling from null-space velocities into the free directions.
    pub fn c_xv(&self) -> Option<DMatrixView<'_, f64>> {
        let m = self.c + self.mf;
        self.derived().map(|d| d.c_bar.view((self.c, m), (self.mf, self.p)))
    }
    /// C_vx.
    pub fn c_vx(&self) -> Option<DMatrixView<'_, f64>> {
        let m = self.c + self.mf;
        self.derived().map(|d| d.c_bar.view((m, self.c), (self.p, self.mf)))
    }
}
