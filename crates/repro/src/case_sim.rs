//! A case's simulator, built and started exactly as `reproduce` runs a law of it: the plant
//! model, the tool and the surface of the scenario, the plant configuration, and the start at
//! rest on the surface with the pad already carrying F_des(0). `reproduce::run_case` and the
//! Python `Scenario.simulator()` both use it, so a loop stepped by hand reproduces a run.

use constraints::Surface;
use lwr_sim::{PlantState, Simulator};

use crate::reproduce::ReproduceError;
use crate::scenario::{Built, Scenario};

/// The simulator of scenario `s` (built as `built`) for the law named `law` (for errors), and
/// its start state: at rest at q0 on the surface, the pad already carrying F_des(0) (a
/// consistent start; [`Simulator::pressed_state`]); with a `[supervisor]`, at rest at q0
/// ([`Simulator::equilibrium_state`]), wherever the surface is, for the approach.
pub fn case_simulator(
    s: &Scenario,
    built: &Built,
    law: &str,
) -> Result<(Simulator<Box<dyn Surface>>, PlantState), ReproduceError> {
    let sim_err =
        |source| ReproduceError::Sim { case: s.name.clone(), law: law.to_string(), source: Box::new(source) };
    let surface = s.make_surface(built)?;
    let mut sim =
        Simulator::new(built.plant_model.clone(), &built.tool, surface, s.plant.clone()).map_err(sim_err)?;
    // a supervised law approaches from free space: it starts at rest where q0 puts the tool
    let start = if s.supervisor.is_some() {
        sim.equilibrium_state(&built.q0).map_err(sim_err)?
    } else {
        sim.pressed_state(&built.q0, s.reference.force.eval(0.0).x).map_err(sim_err)?
    };
    Ok((sim, start))
}
