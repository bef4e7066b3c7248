//! Dynamically consistent projectors of one task J (m × n) with the inertia M (Khatib 1987;
//! Dietrich, Ott, Albu-Schäffer, "An overview of null space projections for redundant,
//! torque-controlled robots", IJRR 34(11), 2015, reference \[31\] of Iskandar et al. RA-L 2023).
//!
//! - operational-space inertia `Λ = (J M⁻¹ Jᵀ)⁻¹` (m × m);
//! - dynamically consistent generalized inverse `J^{M+} = M⁻¹ Jᵀ Λ` (n × m), with J J^{M+} = I;
//! - **velocity form** `N = I − J^{M+} J`: projects joint velocities into the null space of the
//!   task (J N = 0, N² = N); `J_v = J₂ N` of footnote 5 uses this one;
//! - **torque form** `Nᵀ = I − Jᵀ (J^{M+})ᵀ`: projects joint torques so that they cause no task
//!   acceleration (J M⁻¹ Nᵀ = 0): `τ = Jᵀ F + Nᵀ τ₀`;
//! - the static (Moore–Penrose) projector `I − J⁺ J`, J⁺ = Jᵀ(J Jᵀ)⁻¹, for comparison: it
//!   removes task velocity but not the inertial coupling (J M⁻¹ (I − J⁺J)ᵀ ≠ 0 in general).

use nalgebra::DMatrix;

use crate::dense::Dense;
use crate::error::{Result, check};
use crate::kernels::{mul, neg_mul, tr};

/// Λ, J^{M+} and both forms of the null-space projector of one task.
#[derive(Debug)]
pub struct TaskProjector {
    n: usize,
    m: usize,
    jminv: DMatrix<f64>,
    jminvjt: DMatrix<f64>,
    lambda: DMatrix<f64>,
    j_mplus: DMatrix<f64>,
    n_vel: DMatrix<f64>,
    n_torque: DMatrix<f64>,
    dense: Dense,
}

impl TaskProjector {
    /// Buffers for an m-row task of an n-joint robot.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            n,
            m,
            jminv: DMatrix::zeros(m, n),
            jminvjt: DMatrix::zeros(m, m),
            lambda: DMatrix::zeros(m, m),
            j_mplus: DMatrix::zeros(n, m),
            n_vel: DMatrix::zeros(n, n),
            n_torque: DMatrix::zeros(n, n),
            dense: Dense::new(n.max(m)),
        }
    }

    /// Compute Λ, J^{M+}, N and Nᵀ from the task Jacobian `j` (m × n) and `minv` = M⁻¹ (n × n).
    /// Fails with [`crate::NullspaceError::NotPositiveDefinite`] when J M⁻¹ Jᵀ is singular (J
    /// loses rank).
    pub fn update(&mut self, j: &DMatrix<f64>, minv: &DMatrix<f64>) -> Result<()> {
        check("J", j, self.m, self.n)?;
        check("M^-1", minv, self.n, self.n)?;
        // Λ = (J M⁻¹ Jᵀ)⁻¹
        mul(&mut self.jminv, j, minv);
        mul(&mut self.jminvjt, &self.jminv, tr(j));
        self.dense.spd_inverse("J M^-1 J^T", &self.jminvjt, &mut self.lambda)?;
        // J^{M+} = M⁻¹ Jᵀ Λ = (J M⁻¹)ᵀ Λ
        mul(&mut self.j_mplus, tr(&self.jminv), &self.lambda);
        // N = I − J^{M+} J ; Nᵀ
        neg_mul(&mut self.n_vel, &self.j_mplus, j);
        for i in 0..self.n {
            self.n_vel[(i, i)] += 1.0;
        }
        self.n_torque.tr_copy_from(&self.n_vel);
        Ok(())
    }

    /// Λ⁻¹ = J M⁻¹ Jᵀ (m × m), a by-product; its blocks are the inverse inertias of sub-tasks.
    pub fn lambda_inverse(&self) -> &DMatrix<f64> {
        &self.jminvjt
    }

    /// Operational-space inertia Λ = (J M⁻¹ Jᵀ)⁻¹ (m × m).
    pub fn lambda(&self) -> &DMatrix<f64> {
        &self.lambda
    }
    /// J M⁻¹ (m × n), a by-product.
    pub fn j_minv(&self) -> &DMatrix<f64> {
        &self.jminv
    }
    /// Dynamically consistent generalized inverse J^{M+} = M⁻¹ Jᵀ Λ (n × m).
    pub fn dyn_consistent_inverse(&self) -> &DMatrix<f64> {
        &self.j_mplus
    }
    /// Velocity-form projector N = I − J^{M+} J (J N = 0).
    pub fn null_space_velocity(&self) -> &DMatrix<f64> {
        &self.n_vel
    }
    /// Torque-form projector Nᵀ = I − Jᵀ (J^{M+})ᵀ (J M⁻¹ Nᵀ = 0).
    pub fn null_space_torque(&self) -> &DMatrix<f64> {
        &self.n_torque
    }
}

/// The static (Moore–Penrose) null-space projector `I − J⁺ J` with `J⁺ = Jᵀ (J Jᵀ)⁻¹` for a
/// full-row-rank J (m × n), into `out` (n × n). Symmetric; not dynamically consistent.
/// Allocates its scratch: for comparisons and set-up, not for the 1 kHz loop.
pub fn static_projector(j: &DMatrix<f64>, out: &mut DMatrix<f64>) -> Result<()> {
    let (m, n) = j.shape();
    check("J", j, m, n)?;
    check("out", out, n, n)?;
    let jjt = j * j.transpose();
    let mut inv = DMatrix::zeros(m, m);
    Dense::new(m).spd_inverse("J J^T", &jjt, &mut inv)?;
    let pinv = j.transpose() * inv;
    out.copy_from(&(DMatrix::identity(n, n) - pinv * j));
    Ok(())
}

/// Null-space projectors of a task hierarchy J₁ ≻ J₂ ≻ … (Dietrich et al. 2015, §3: the
/// augmented projectors): level k > 1 is projected into the null space of the augmented
/// Jacobian of all higher levels, `N_k = I − J_{aug,k}^{M+} J_{aug,k}`, `J_{aug,k} = [J₁; …; J_{k−1}]`.
/// With the dynamically consistent inverse these equal the successive projectors. Torques
/// `τ = Σ_k N_kᵀ J_kᵀ F_k` (N₁ = I) leave every higher-priority task unaccelerated.
#[derive(Debug)]
pub struct PriorityProjectors {
    dims: Vec<usize>,
    stacked: Vec<DMatrix<f64>>,
    projectors: Vec<TaskProjector>,
}

impl PriorityProjectors {
    /// Buffers for tasks of `dims[0], dims[1], …` rows on an n-joint robot.
    pub fn new(n: usize, dims: &[usize]) -> Self {
        let mut acc = 0;
        let mut stacked = Vec::new();
        let mut projectors = Vec::new();
        for &d in &dims[..dims.len().saturating_sub(1)] {
            acc += d;
            stacked.push(DMatrix::zeros(acc, n));
            projectors.push(TaskProjector::new(n, acc));
        }
        Self { dims: dims.to_vec(), stacked, projectors }
    }

    /// Compute the projectors of every level below the first from the task Jacobians (in
    /// priority order) and M⁻¹. Allocation-free.
    pub fn update(&mut self, tasks: &[&DMatrix<f64>], minv: &DMatrix<f64>) -> Result<()> {
        if tasks.len() != self.dims.len() {
            return Err(crate::NullspaceError::DimensionMismatch {
                what: "number of tasks",
                expected_rows: self.dims.len(),
                expected_cols: 1,
                rows: tasks.len(),
                cols: 1,
            });
        }
        let mut row = 0;
        for (k, t) in tasks.iter().enumerate().take(self.dims.len() - 1) {
            check("task Jacobian", t, self.dims[k], minv.ncols())?;
            // augmented Jacobian of levels 1..=k (the previous rows, then task k)
            if k > 0 {
                let (head, tail) = self.stacked.split_at_mut(k);
                tail[0].rows_mut(0, row).copy_from(&head[k - 1]);
            }
            self.stacked[k].rows_mut(row, self.dims[k]).copy_from(*t);
            row += self.dims[k];
            self.projectors[k].update(&self.stacked[k], minv)?;
        }
        Ok(())
    }

    /// Torque-form projector of level `k` (0-based; level 0 has none: identity). `None` for
    /// k = 0 or k beyond the hierarchy.
    pub fn torque_projector(&self, k: usize) -> Option<&DMatrix<f64>> {
        k.checked_sub(1).and_then(|i| self.projectors.get(i)).map(TaskProjector::null_space_torque)
    }

    /// Velocity-form projector of level `k` (see [`PriorityProjectors::torque_projector`]).
    pub fn velocity_projector(&self, k: usize) -> Option<&DMatrix<f64>> {
        k.checked_sub(1).and_then(|i| self.projectors.get(i)).map(TaskProjector::null_space_velocity)
    }
}
