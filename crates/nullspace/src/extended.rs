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
//! Because J M⁻¹ J_vᵀ = 0, M̄ is block-diagonal between the task coordinates (Φ, x) and the
//! null-space velocities v, and its task block equals the operational-space inertia Λ of
//! J = [J_Φ; J_x].
//!
//! Conditioning: every update inverts J̄ by LU with partial pivoting and estimates σ_min(J̄) =
//! 1/σ_max(A) and σ_max(J̄) by power iterations warm-started from the last tick's directions
//! (converged to 1e-10 relative; from above for σ_min: 1/‖A‖_F ≤ σ_min ≤ the estimate), about a
//! tenth of a full SVD's cost per tick; it fails with [`NullspaceError::Singular`] when the
//! estimate is below the threshold, so a controller can react. The full singular values are
//! [`ExtendedJacobian::compute_singular_values`], on demand.
//! Which subordinate tasks are well conditioned on the LWR IV+ (measured by
//! `tests/extended.rs`, 6-D tool task, J₂ = e_kᵀ a joint selection):
//! - e₃ᵀ (E1, the redundant "elbow" joint; the default of ARCHITECTURE.md) and e₁ᵀ, e₅ᵀ, e₇ᵀ:
//!   σ_min(J̄) ≈ 0.1 at ordinary poses;
//! - e₄ᵀ (A3, the elbow pitch) is **always** singular: with the tool pose fixed, the
//!   shoulder–wrist distance fixes q₄, so the self-motion never moves it (σ_min ≈ 1e-16);
//! - e₂ᵀ and e₆ᵀ become singular when the arm is planar (q₁ = q₃ = q₅ = 0);
//! - every choice is singular at the stretched-arm singularity q₄ = 0.

use nalgebra::{DMatrix, DMatrixView, DVector};

use crate::dense::{Dense, power_sigma_max};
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
/// coordinates (n = m + p). See the module docs for the conditioning of J̄ on the LWR IV+.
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
    j_v_dot: DMatrix<f64>,
    j_bar: DMatrix<f64>,
    j_bar_dot: DMatrix<f64>,
    sigma: DVector<f64>,
    u: DMatrix<f64>,
    v: DMatrix<f64>,
    /// σ_min(J̄) and σ_max(J̄) estimates of the last update, and the power-iteration directions.
    sigma_min: f64,
    sigma_max: f64,
    dir_min: DVector<f64>,
    dir_max: DVector<f64>,
    t_n: DVector<f64>,
    a: DMatrix<f64>,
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
    /// J_Φ M⁻¹ (c × n) and J_Φ M⁻¹ J_Φᵀ = Λ_Φ⁻¹ (c × c).
    j_phi_minv: DMatrix<f64>,
    inv_lambda_phi: DMatrix<f64>,
    lambda_phi: DMatrix<f64>,
    dense: Dense,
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
            j_v_dot: z(p, n),
            j_bar: z(n, n),
            j_bar_dot: z(n, n),
            sigma: DVector::zeros(n),
            u: z(n, n),
            v: z(n, n),
            sigma_min: 0.0,
            sigma_max: 0.0,
            dir_min: DVector::zeros(n),
            dir_max: DVector::zeros(n),
            t_n: DVector::zeros(n),
            a: z(n, n),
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
            j_phi_minv: z(c, n),
            inv_lambda_phi: z(c, c),
            lambda_phi: z(c, c),
            dense: Dense::new(n),
        })
    }

    /// Fail with [`NullspaceError::Singular`] when σ_min(J̄) < `threshold`.
    pub fn with_sigma_threshold(mut self, threshold: f64) -> Self {
        self.threshold = threshold;
        self
    }

    /// Compute J̄, A, Ȧ, M̄, C̄ and Λ_Φ from M, M⁻¹, C (n × n, e.g. from rbd) and the task
    /// Jacobians. Allocation-free.
    pub fn update(
        &mut self,
        m: &DMatrix<f64>,
        minv: &DMatrix<f64>,
        cmat: &DMatrix<f64>,
        t: &TaskJacobians<'_>,
    ) -> Result<()> {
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
        // a task that lost rank fails here as NotPositiveDefinite (J M⁻¹ Jᵀ), before the SVD
        self.proj.update(&self.j_task, minv)?;
        mul(&mut self.j_v, t.j2, self.proj.null_space_velocity());

        // J̄ (eq. 9), A = J̄⁻¹ (eq. 10) by LU, conditioning σ_min(J̄) = 1/σ_max(A)
        let mm = c + mf;
        self.j_bar.rows_mut(0, mm).copy_from(&self.j_task);
        self.j_bar.rows_mut(mm, p).copy_from(&self.j_v);
        self.update_inverse_and_conditioning()?;

        self.update_j_v_dot(minv, cmat, t);
        // J̄̇ and the constrained-system matrices
        self.j_bar_dot.rows_mut(0, mm).copy_from(&self.j_task_dot);
        self.j_bar_dot.rows_mut(mm, p).copy_from(&self.j_v_dot);
        self.update_m_bar_c_bar(m, cmat);

        // Λ_Φ = (J_Φ M⁻¹ J_Φᵀ)⁻¹ (eq. 14)
        mul(&mut self.j_phi_minv, t.j_phi, minv);
        mul(&mut self.inv_lambda_phi, &self.j_phi_minv, tr(t.j_phi));
        if c == 1 {
            // point contact: the scalar 1/(J_Φ M⁻¹ J_Φᵀ), relative to the inertia scale of M⁻¹
            let inv_lambda = self.inv_lambda_phi[(0, 0)];
            let minv_max = (0..n).fold(0.0_f64, |m, i| m.max(minv[(i, i)]));
            let scale = minv_max * t.j_phi.norm_squared();
            if !(inv_lambda > crate::dense::SPD_RTOL.sqrt() * scale) {
                return Err(NullspaceError::NotPositiveDefinite { which: "J_phi M^-1 J_phi^T", index: 0 });
            }
            self.lambda_phi[(0, 0)] = 1.0 / inv_lambda;
        } else {
            self.dense.spd_inverse("J_phi M^-1 J_phi^T", &self.inv_lambda_phi, &mut self.lambda_phi)?;
        }
        Ok(())
    }

    /// J̇_v = J̇₂ N + J₂ Ṅ (footnote 5) with J = [J_Φ; J_x], Ṁ = C + Cᵀ and, since M⁻¹ is
    /// symmetric and only the p rows J₂ Ṅ are needed (p·n² work instead of n³):
    /// - Λ̇ = −Λ (J̇ (J M⁻¹)ᵀ + (J M⁻¹) J̇ᵀ − (J M⁻¹) Ṁ (J M⁻¹)ᵀ) Λ (d/dt M⁻¹ = −M⁻¹ Ṁ M⁻¹);
    /// - J₂ d/dt J^{M+} = (J₂ M⁻¹ J̇ᵀ − (J₂ M⁻¹) Ṁ (J M⁻¹)ᵀ) Λ + (J₂ M⁻¹ Jᵀ) Λ̇;
    /// - J₂ Ṅ = −(J₂ d/dt J^{M+}) J − (J₂ J^{M+}) J̇, J₂ J^{M+} = (J₂ M⁻¹ Jᵀ) Λ.
    fn update_j_v_dot(&mut self, minv: &DMatrix<f64>, cmat: &DMatrix<f64>, t: &TaskJacobians<'_>) {
        let (lambda, jminv) = (self.proj.lambda(), self.proj.j_minv());
        // Ṁ = C + Cᵀ
        self.mdot.tr_copy_from(cmat);
        self.mdot += cmat;
        // Λ̇
        mul(&mut self.inv_lambda_dot, &self.j_task_dot, tr(jminv));
        let mm = self.c + self.mf;
        for i in 0..mm {
            for j in 0..i {
                let s = self.inv_lambda_dot[(i, j)] + self.inv_lambda_dot[(j, i)];
                self.inv_lambda_dot[(i, j)] = s;
                self.inv_lambda_dot[(j, i)] = s;
            }
            self.inv_lambda_dot[(i, i)] *= 2.0;
        }
        mul(&mut self.jminv_mdot, jminv, &self.mdot);
        mul_sub(&mut self.inv_lambda_dot, &self.jminv_mdot, tr(jminv));
        mul(&mut self.lambda_inv_lambda_dot, lambda, &self.inv_lambda_dot);
        neg_mul(&mut self.lambda_dot, &self.lambda_inv_lambda_dot, lambda);
        // J₂ d/dt J^{M+}
        mul(&mut self.j2_minv, t.j2, minv);
        mul(&mut self.j2_minv_mdot, &self.j2_minv, &self.mdot);
        neg_mul(&mut self.j2_dminv_jt, &self.j2_minv_mdot, tr(jminv));
        mul_add(&mut self.j2_dminv_jt, &self.j2_minv, tr(&self.j_task_dot));
        mul(&mut self.j2_d_jmplus, &self.j2_dminv_jt, lambda);
        mul(&mut self.j2_minv_jt, &self.j2_minv, tr(&self.j_task));
        mul_add(&mut self.j2_d_jmplus, &self.j2_minv_jt, &self.lambda_dot);
        // J̇_v = J̇₂ N − (J₂ d/dt J^{M+}) J − (J₂ J^{M+}) J̇
        mul(&mut self.j_v_dot, t.j2_dot, self.proj.null_space_velocity());
        mul_sub(&mut self.j_v_dot, &self.j2_d_jmplus, &self.j_task);
        mul(&mut self.j2_jmplus, &self.j2_minv_jt, lambda);
        mul_sub(&mut self.j_v_dot, &self.j2_jmplus, &self.j_task_dot);
    }

    /// Ȧ = −A J̄̇ A, M̄ = AᵀMA and C̄ = AᵀMȦ + AᵀCA = −M̄ (J̄̇ A) + Aᵀ(C A) (eq. 11).
    fn update_m_bar_c_bar(&mut self, m: &DMatrix<f64>, cmat: &DMatrix<f64>) {
        mul(&mut self.j_bar_dot_a, &self.j_bar_dot, &self.a);
        neg_mul(&mut self.a_dot, &self.a, &self.j_bar_dot_a);
        mul(&mut self.m_a, m, &self.a);
        mul(&mut self.m_bar, tr(&self.a), &self.m_a);
        neg_mul(&mut self.c_bar, &self.m_bar, &self.j_bar_dot_a);
        mul(&mut self.c_a, cmat, &self.a);
        mul_add(&mut self.c_bar, tr(&self.a), &self.c_a);
    }

    /// A = J̄⁻¹ and the σ_min, σ_max estimates, or [`NullspaceError::Singular`].
    fn update_inverse_and_conditioning(&mut self) -> Result<()> {
        const RTOL: f64 = 1e-10;
        const MAX_ITER: usize = 200;
        let singular = |sigma_min: f64, threshold: f64| NullspaceError::Singular {
            which: "J_bar",
            sigma_min,
            threshold,
        };
        if self.dense.lu_inverse(&self.j_bar, &mut self.a).is_none() {
            self.sigma_min = 0.0;
            return Err(singular(0.0, self.threshold));
        }
        let (a_norm, _) = power_sigma_max(&self.a, &mut self.dir_min, &mut self.t_n, RTOL, MAX_ITER);
        let (j_norm, _) = power_sigma_max(&self.j_bar, &mut self.dir_max, &mut self.t_n, RTOL, MAX_ITER);
        self.sigma_min = 1.0 / a_norm;
        self.sigma_max = j_norm;
        if !(self.sigma_min >= self.threshold) {
            return Err(singular(self.sigma_min, self.threshold));
        }
        Ok(())
    }

    /// All singular values of the last J̄, descending, by a full SVD (faer): for analysis, not
    /// needed per tick ([`ExtendedJacobian::sigma_min`] is kept current by every update).
    pub fn compute_singular_values(&mut self) -> Result<&DVector<f64>> {
        self.dense.svd(&self.j_bar, &mut self.sigma, &mut self.u, &mut self.v)?;
        Ok(&self.sigma)
    }

    /// (n, c, m − c, p).
    pub fn dims(&self) -> (usize, usize, usize, usize) {
        (self.n, self.c, self.mf, self.p)
    }
    /// J̄ = [J_Φ; J_x; J_v] (n × n), eq. 9.
    pub fn j_bar(&self) -> &DMatrix<f64> {
        &self.j_bar
    }
    /// J̄̇ (n × n).
    pub fn j_bar_dot(&self) -> &DMatrix<f64> {
        &self.j_bar_dot
    }
    /// J_v = J₂ N (p × n), footnote 5.
    pub fn j_v(&self) -> &DMatrix<f64> {
        &self.j_v
    }
    /// J̇_v (p × n).
    pub fn j_v_dot(&self) -> &DMatrix<f64> {
        &self.j_v_dot
    }
    /// A = J̄⁻¹ (n × n), eq. 10.
    pub fn a_mat(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// The free columns A S (n × (n − c)) of eq. 10: q̇ = A S (ẋ, v) on the constraint.
    pub fn a_free(&self) -> DMatrixView<'_, f64> {
        self.a.columns(self.c, self.n - self.c)
    }
    /// Ȧ (n × n).
    pub fn a_dot(&self) -> &DMatrix<f64> {
        &self.a_dot
    }
    /// M̄ = AᵀMA over all n coordinates (Φ, x, v); eq. 11's M̄ is [`ExtendedJacobian::m_bar_free`].
    pub fn m_bar(&self) -> &DMatrix<f64> {
        &self.m_bar
    }
    /// C̄ = AᵀMȦ + AᵀCA over all n coordinates.
    pub fn c_bar(&self) -> &DMatrix<f64> {
        &self.c_bar
    }
    /// M̄ of eq. 11: the (n − c) × (n − c) block of the free coordinates (x, v).
    pub fn m_bar_free(&self) -> DMatrixView<'_, f64> {
        self.m_bar.view((self.c, self.c), (self.n - self.c, self.n - self.c))
    }
    /// C̄ of eq. 11 (free block).
    pub fn c_bar_free(&self) -> DMatrixView<'_, f64> {
        self.c_bar.view((self.c, self.c), (self.n - self.c, self.n - self.c))
    }
    /// M_x, the task-space inertia of the free directions (eq. 16).
    pub fn m_x(&self) -> DMatrixView<'_, f64> {
        self.m_bar.view((self.c, self.c), (self.mf, self.mf))
    }
    /// C_x (eq. 16).
    pub fn c_x(&self) -> DMatrixView<'_, f64> {
        self.c_bar.view((self.c, self.c), (self.mf, self.mf))
    }
    /// M_v, the null-space inertia.
    pub fn m_v(&self) -> DMatrixView<'_, f64> {
        let m = self.c + self.mf;
        self.m_bar.view((m, m), (self.p, self.p))
    }
    /// C_v.
    pub fn c_v(&self) -> DMatrixView<'_, f64> {
        let m = self.c + self.mf;
        self.c_bar.view((m, m), (self.p, self.p))
    }
    /// C_xv, the Coriolis coupling from null-space velocities into the free directions.
    pub fn c_xv(&self) -> DMatrixView<'_, f64> {
        let m = self.c + self.mf;
        self.c_bar.view((self.c, m), (self.mf, self.p))
    }
    /// C_vx.
    pub fn c_vx(&self) -> DMatrixView<'_, f64> {
        let m = self.c + self.mf;
        self.c_bar.view((m, self.c), (self.p, self.mf))
    }
    /// Λ_Φ = (J_Φ M⁻¹ J_Φᵀ)⁻¹ (c × c), eq. 14.
    pub fn lambda_phi(&self) -> &DMatrix<f64> {
        &self.lambda_phi
    }
    /// The projector of the task J = [J_Φ; J_x]: Λ, J^{M+}, N.
    pub fn task_projector(&self) -> &TaskProjector {
        &self.proj
    }
    /// σ_min(J̄) of the last update (power-iteration estimate, see the module docs).
    pub fn sigma_min(&self) -> f64 {
        self.sigma_min
    }
    /// A guaranteed lower bound of σ_min(J̄): 1/‖A‖_F ≤ σ_min (‖A‖₂ ≤ ‖A‖_F).
    pub fn sigma_min_lower_bound(&self) -> f64 {
        1.0 / self.a.norm()
    }
    /// Condition number σ_max/σ_min of J̄ (estimates of the last update).
    pub fn condition_number(&self) -> f64 {
        self.sigma_max / self.sigma_min
    }
}
