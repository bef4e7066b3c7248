//! The controller a scenario runs on a robot (`hfic robot run`, the `hfic-franka` crate).
//!
//! [`robot_controller`] is the one place that decides what runs in the robot's torque
//! callback: the scenario's law inside `control::robot::Supervisor` (guards, F/T pipeline,
//! task phases) with the scenario's `[supervisor]` settings, or their documented defaults when
//! the scenario has none — a law never reaches a robot unsupervised. Every robot adapter gets
//! it from this call.

use control::Controller;

use crate::scenario::{Built, LawSpec, Scenario, ScenarioError};

/// The supervised controller of law `law` of `scenario` for a robot, on the models of `built`
/// (whose controller model a robot adapter replaces by the robot's own).
///
/// # Errors
/// [`ScenarioError::Build`] when the law cannot be built on `built`.
pub fn robot_controller(
    scenario: &Scenario,
    built: &Built,
    law: &LawSpec,
) -> Result<Box<dyn Controller>, ScenarioError> {
    if scenario.supervisor.is_some() {
        return scenario.make_controller(built, law, 1.0);
    }
    let mut supervised = scenario.clone();
    supervised.supervisor = Some(control::robot::SupervisorConfig::default());
    supervised.make_controller(built, law, 1.0)
}
