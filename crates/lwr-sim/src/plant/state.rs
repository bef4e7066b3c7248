//! The plant's state: the layout of the state vector, the state itself and its energy.

use nalgebra::{DVector, DVectorView, DVectorViewMut};

/// Named views of the state vector x = [q; q̇] (rigid joints) or [q; q̇; θ; θ̇] (flexible), so
/// that no code indexes x by raw offsets. θ and θ̇ exist only for flexible joints (the views
/// panic otherwise).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateLayout {
    /// Joints n.
    pub n: usize,
    /// Motor states present.
    pub flexible: bool,
}

/// Names of the state blocks, in order.
const BLOCK_NAMES: [&str; 4] = ["q", "qd", "theta", "theta_dot"];

impl StateLayout {
    /// Length of x: 2n or 4n.
    pub fn dim(&self) -> usize {
        if self.flexible { 4 * self.n } else { 2 * self.n }
    }
    fn block<'a>(&self, x: &'a DVector<f64>, b: usize) -> DVectorView<'a, f64> {
        assert!(b < 2 || self.flexible, "rigid joints have no {} state", BLOCK_NAMES[b]);
        x.rows(b * self.n, self.n)
    }
    fn block_mut<'a>(&self, x: &'a mut DVector<f64>, b: usize) -> DVectorViewMut<'a, f64> {
        assert!(b < 2 || self.flexible, "rigid joints have no {} state", BLOCK_NAMES[b]);
        x.rows_mut(b * self.n, self.n)
    }
    /// Link positions q.
    pub fn q<'a>(&self, x: &'a DVector<f64>) -> DVectorView<'a, f64> {
        self.block(x, 0)
    }
    /// Link velocities q̇.
    pub fn qd<'a>(&self, x: &'a DVector<f64>) -> DVectorView<'a, f64> {
        self.block(x, 1)
    }
    /// Motor positions θ (flexible joints).
    pub fn theta<'a>(&self, x: &'a DVector<f64>) -> DVectorView<'a, f64> {
        self.block(x, 2)
    }
    /// Motor velocities θ̇ (flexible joints).
    pub fn theta_dot<'a>(&self, x: &'a DVector<f64>) -> DVectorView<'a, f64> {
        self.block(x, 3)
    }
    /// Link positions q (mutable).
    pub fn q_mut<'a>(&self, x: &'a mut DVector<f64>) -> DVectorViewMut<'a, f64> {
        self.block_mut(x, 0)
    }
    /// Link velocities q̇ (mutable).
    pub fn qd_mut<'a>(&self, x: &'a mut DVector<f64>) -> DVectorViewMut<'a, f64> {
        self.block_mut(x, 1)
    }
    /// Motor positions θ (mutable, flexible joints).
    pub fn theta_mut<'a>(&self, x: &'a mut DVector<f64>) -> DVectorViewMut<'a, f64> {
        self.block_mut(x, 2)
    }
    /// Motor velocities θ̇ (mutable, flexible joints).
    pub fn theta_dot_mut<'a>(&self, x: &'a mut DVector<f64>) -> DVectorViewMut<'a, f64> {
        self.block_mut(x, 3)
    }
    /// Mutable slices (q, q̇, θ, θ̇) of x; θ and θ̇ are empty for rigid joints.
    #[allow(clippy::type_complexity)]
    pub fn blocks_mut<'a>(
        &self,
        x: &'a mut DVector<f64>,
    ) -> (&'a mut [f64], &'a mut [f64], &'a mut [f64], &'a mut [f64]) {
        let (q, rest) = x.as_mut_slice().split_at_mut(self.n);
        let (qd, rest) = rest.split_at_mut(self.n);
        let (th, thd) = if self.flexible { rest.split_at_mut(self.n) } else { rest.split_at_mut(0) };
        (q, qd, th, thd)
    }
    /// The block name and joint of entry `i` of x (for error messages).
    pub fn name_of(&self, i: usize) -> (&'static str, usize) {
        (BLOCK_NAMES[i / self.n], i % self.n)
    }
}

// ---- state ----

/// The continuous state of the plant. For rigid joints θ = q and θ̇ = q̇.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    /// Link positions q \[rad\].
    pub q: DVector<f64>,
    /// Link velocities q̇ \[rad/s\].
    pub qd: DVector<f64>,
    /// Motor positions θ, link side \[rad\].
    pub theta: DVector<f64>,
    /// Motor velocities θ̇, link side \[rad/s\].
    pub theta_dot: DVector<f64>,
}

impl PlantState {
    /// At rest at `q` with the motors at q (no joint torque).
    pub fn at_rest(q: &DVector<f64>) -> Self {
        let z = DVector::zeros(q.len());
        Self { q: q.clone(), qd: z.clone(), theta: q.clone(), theta_dot: z }
    }

    /// Pack into x = [q; q̇] or [q; q̇; θ; θ̇].
    pub(crate) fn pack(&self, flexible: bool, x: &mut DVector<f64>) {
        let l = StateLayout { n: self.q.len(), flexible };
        l.q_mut(x).copy_from(&self.q);
        l.qd_mut(x).copy_from(&self.qd);
        if flexible {
            l.theta_mut(x).copy_from(&self.theta);
            l.theta_dot_mut(x).copy_from(&self.theta_dot);
        }
    }

    /// Unpack from x (θ = q, θ̇ = q̇ for rigid joints).
    pub(crate) fn unpack(&mut self, flexible: bool, x: &DVector<f64>) {
        let l = StateLayout { n: self.q.len(), flexible };
        self.q.copy_from(&l.q(x));
        self.qd.copy_from(&l.qd(x));
        if flexible {
            self.theta.copy_from(&l.theta(x));
            self.theta_dot.copy_from(&l.theta_dot(x));
        } else {
            self.theta.copy_from(&self.q);
            self.theta_dot.copy_from(&self.qd);
        }
    }
}

/// Energy of the plant \[J\] (gravity potential zero at the world origin).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Link kinetic energy ½ q̇ᵀ M q̇.
    pub kinetic: f64,
    /// Gravity potential.
    pub potential: f64,
    /// Motor kinetic energy ½ θ̇ᵀ B θ̇.
    pub motor_kinetic: f64,
    /// Joint spring energy ½ (θ − q)ᵀ K (θ − q).
    pub elastic: f64,
    /// Pad spring energy (compliant contact).
    pub contact: f64,
}

impl Energy {
    /// Sum of all parts.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.motor_kinetic + self.elastic + self.contact
    }
}
