//! A law is the part of a controller that turns one tick's [`ContactTask`] into τ; the task is
//! the part that computes the robot's dynamics and the contact constraint at (q, q̇). Keeping
//! them apart lets several laws read one task per tick ([`crate::Activated`] blends the
//! impedance and a force law on one task and only evaluates a law whose weight is not zero).

use nalgebra::DVector;

use crate::controller::{ControlInput, Controller, Diagnostics};
use crate::error::Result;
use crate::task::ContactTask;
use crate::tuning::Tuning;

/// A control law on a [`ContactTask`] that [`ContactTask::update`] has evaluated at the input.
pub trait ContactLaw: Send + std::fmt::Debug {
    /// A short name for logs.
    fn name(&self) -> &str;
    /// Write τ (n) for the task's state; read the task's stages, ask for the optional ones it
    /// needs (they are computed once per tick), never allocate.
    fn compute(
        &mut self,
        task: &mut ContactTask,
        input: &ControlInput<'_>,
        tau: &mut DVector<f64>,
    ) -> Result<()>;
    /// What the last [`ContactLaw::compute`] computed.
    fn diagnostics(&self) -> Diagnostics;
    /// Clear internal state (integrators) before a new run.
    fn reset(&mut self) {}
    /// The law's current online-changeable settings.
    fn tuning(&self) -> Tuning;
    /// Apply `tuning` (validated by the caller) from the next tick on.
    fn set_tuning(&mut self, tuning: &Tuning);
}

/// A law with its own task: the [`Controller`] that the simulator and users' loops call.
/// [`crate::HybridController`], [`crate::ConventionalController`] and
/// [`crate::ImpedanceController`] are this type with their laws.
#[derive(Debug)]
pub struct TaskController<L: ContactLaw> {
    pub(crate) task: ContactTask,
    pub(crate) law: L,
}

impl<L: ContactLaw> TaskController<L> {
    /// The task (constraint and dynamics of the last tick).
    pub fn task(&self) -> &ContactTask {
        &self.task
    }

    /// The law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// Split into the task and the law.
    pub fn into_parts(self) -> (ContactTask, L) {
        (self.task, self.law)
    }
}

impl<L: ContactLaw> Controller for TaskController<L> {
    fn nv(&self) -> usize {
        self.task.model.nv()
    }

    fn name(&self) -> &str {
        self.law.name()
    }

    fn reset(&mut self) {
        self.law.reset();
    }

    fn diagnostics(&self) -> Diagnostics {
        self.law.diagnostics()
    }

    fn tuning(&self) -> Option<Tuning> {
        Some(self.law.tuning())
    }

    fn set_tuning(&mut self, tuning: &Tuning) -> Result<()> {
        tuning.validate()?;
        self.law.set_tuning(tuning);
        Ok(())
    }

    fn step(&mut self, input: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()> {
        self.task
            .update(input)
            .and_then(|()| self.law.compute(&mut self.task, input, tau))
            .map_err(|e| e.at_state(input.t, input.q.as_slice()))
    }
}
