//! The proposed and the conventional law on the simulated LWR IV+ without a scenario file:
//! the plant (flexible joints, torque loop, wool pad) set up in code, a 5 cm circle at one
//! revolution per second on a table, F_des = 10 N. Prints each law's force error and writes
//! its CSV log to `results/simulate_in_code/`.
//!
//! ```text
//! cargo run --release --example simulate_in_code
//! ```

use std::f64::consts::PI;

use hfic::constraints::Plane;
use hfic::control::reference::{ForceProfile, Path, SurfaceTrajectory, TimeScaling};
use hfic::control::{
    ContactTask, Controller, ConventionalController, ForceGains, HybridController, HybridOptions,
    ImpedanceGains,
};
use hfic::lwr_sim::{PlantConfig, Simulator};
use hfic::nalgebra::{DVector, Vector3};
use hfic::rbd::{self, Model, Workspace};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/models/lwr4plus.urdf"))?;
    let q0 = DVector::from_vec(vec![0.0, -0.6, 0.0, 1.4, 0.0, 2.0 - PI, 0.0]); // tool pointing down
    let mut ws = Workspace::new(&model);
    let tip = rbd::frame_placement(&model, &mut ws, &q0, model.frame_id("lwr_tool_tip")?)?.translation;
    let table = Plane::from_point_normal(tip, Vector3::z())?; // the pad touches it at q0
    let circle = SurfaceTrajectory {
        path: Path::Circle { center: [-0.05, 0.0], radius: 0.05, phase: 0.0 },
        timing: TimeScaling::Cruise { t0: 0.0, ramp: 0.5, rate: 2.0 * PI },
    };
    let gains = ImpedanceGains::paper_experiments();
    let force = ForceProfile::constant(10.0);
    let task =
        || ContactTask::new(&model, "lwr_tool_tip", Box::new(table.clone()), &[2]).map(|t| t.with_yaw(PI));
    let laws: Vec<(&str, Box<dyn Controller>)> = vec![
        (
            "proposed",
            Box::new(HybridController::new(task()?, gains, circle, force.clone(), HybridOptions::default())?),
        ),
        (
            "conventional",
            Box::new(ConventionalController::new(
                task()?,
                gains,
                circle,
                force.clone(),
                ForceGains::default(),
            )?),
        ),
    ];
    let out = std::path::Path::new("results/simulate_in_code");
    std::fs::create_dir_all(out)?;
    for (name, mut law) in laws {
        let mut sim = Simulator::new(model.clone(), "lwr_tool_tip", table.clone(), PlantConfig::default())?;
        let log = sim.run(law.as_mut(), &q0, 3.0)?; // 3000 control ticks at 1 kHz
        // the cruise phase (1–3 s): force error against F_des
        let err: Vec<f64> = (1000..log.len()).map(|k| log.f_true[k] - log.f_des[k]).collect();
        let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
        let max = err.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
        let lost = log.in_contact[1000..].iter().filter(|c| !**c).count();
        println!("{name:>12}: force error RMS {rms:.3} N, max {max:.3} N, ticks without contact {lost}");
        log.write_csv_file(out.join(format!("{name}.csv")))?;
    }
    println!("logs written to {}", out.display());
    Ok(())
}
