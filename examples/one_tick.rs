//! One control tick of the proposed law (eq. 14–19) on the LWR IV+, from the API alone: load the
//! model, put a table under the tool, build the law, step it once, and read τ and the terms of
//! eq. 19 that make up the force command.
//!
//! ```text
//! cargo run --release --example one_tick
//! ```

use std::f64::consts::PI;

use hfic::constraints::Plane;
use hfic::control::reference::{ForceProfile, Path, SurfaceTrajectory, TimeScaling};
use hfic::control::{ContactTask, ControlInput, Controller, HybridController, HybridOptions, ImpedanceGains};
use hfic::nalgebra::{DVector, Vector3};
use hfic::rbd::{self, Model, Workspace};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/models/lwr4plus.urdf"))?;
    let q = DVector::from_vec(vec![0.0, -0.6, 0.0, 1.4, 0.0, 2.0 - PI, 0.0]); // tool pointing down
    let qd = DVector::from_element(7, 0.2); // moving: the velocity terms of eq. 19 are not zero
    let mut ws = Workspace::new(&model);
    let tip = rbd::frame_placement(&model, &mut ws, &q, model.frame_id("lwr_tool_tip")?)?.translation;
    let table = Plane::from_point_normal(tip, Vector3::z())?;
    let circle = SurfaceTrajectory {
        path: Path::Circle { center: [-0.05, 0.0], radius: 0.05, phase: 0.0 },
        timing: TimeScaling::Cruise { t0: 0.0, ramp: 0.5, rate: 2.0 * PI },
    };
    let task = ContactTask::new(&model, "lwr_tool_tip", Box::new(table), &[2])?.with_yaw(PI);
    let mut law = HybridController::new(
        task,
        ImpedanceGains::paper_experiments(),
        circle,
        ForceProfile::constant(10.0),
        HybridOptions::default(),
    )?;
    let mut tau = DVector::zeros(7);
    // a measured contact force of 9 N (F/T sensor), nothing else measured
    law.step(&ControlInput::new(0.0, &q, &qd).with_f_phi_ext(9.0), &mut tau)?;
    let d = law.diagnostics();
    println!("τ [N·m] = {:.3?}", tau.as_slice());
    println!("effort limits [N·m] = {:?}", model.effort_limits().as_slice());
    let t = d.terms;
    println!(
        "F_Φ^ctrl = {:.3} N (pressing) = F_des {:.3} + coupling {:.3} + external {:.3} + velocity {:.3} + PI {:.3}",
        d.f_phi_ctrl, t.f_des, t.coupling, t.external, t.velocity, t.pi
    );
    println!("Φ = {:.2e} m, σ_min(J̄) = {:.3}", d.phi, d.sigma_min);
    Ok(())
}
