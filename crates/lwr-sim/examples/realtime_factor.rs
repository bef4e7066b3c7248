//! Real-time factor of a 10 s flexible-joint, compliant-contact run (the default plant: elastic
//! joints, 3 kHz torque loop, motor friction, wool-pad contact, the semi-implicit integrator at
//! 3 kHz; pass `rk4` to integrate with the RK4 reference at 6 kHz instead).
//!
//! The controller is a small Cartesian impedance in the surface tangents with a constant
//! pressing force (defined here, so the benchmark depends only on the `Controller` trait): the
//! tool draws a 5 cm circle at 0.5 Hz on a plane while pressing with 10 N. Build and run in
//! release:
//!
//! ```text
//! cargo run -p lwr-sim --release --example realtime_factor [-- rk4]
//! ```

use std::time::Instant;

use lwr_sim::{ControlInput, Controller, Diagnostics, PlantConfig, Simulator};
use nalgebra::{DVector, Matrix3, Vector3};
use rbd::{FrameId, Model, Workspace};

/// τ = g + J_pᵀ f + J_ωᵀ m − d diag(M) q̇: tangential spring-damper to a circle, pressing force
/// F along −n (n = +z), normal damping, orientation held at the start rotation.
struct CircleImpedance {
    model: Model,
    ws: Workspace,
    tool: FrameId,
    center: Vector3<f64>,
    r0: Option<Matrix3<f64>>,
    p_des: Vector3<f64>,
}

impl CircleImpedance {
    const K_T: f64 = 1500.0; // N/m, Table I experiments
    const D_T: f64 = 80.0; // N s/m
    const D_N: f64 = 40.0; // N s/m
    const K_R: f64 = 30.0; // Nm/rad
    const D_R: f64 = 1.0; // Nm s/rad
    const D_JOINT: f64 = 5.0; // 1/s, scaled by diag(M)
    const FORCE: f64 = 10.0; // N
    const RADIUS: f64 = 0.05; // m
    const FREQ: f64 = 0.5; // Hz
}

impl Controller for CircleImpedance {
    fn nv(&self) -> usize {
        self.model.nv()
    }

    fn step(&mut self, input: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        let n = tau.len();
        // joint damping scaled by the mass-matrix diagonal, plus gravity
        let mm = rbd::crba(&self.model, &mut self.ws, input.q)?;
        for k in 0..n {
            tau[k] = -Self::D_JOINT * mm[(k, k)] * input.qd[k];
        }
        let g = rbd::generalized_gravity(&self.model, &mut self.ws, input.q)?;
        for k in 0..n {
            tau[k] += g[k];
        }
        // tool pose, twist and Jacobian
        let pose = rbd::frame_placement(&self.model, &mut self.ws, input.q, self.tool)?;
        let twist = rbd::frame_velocity(&self.model, &mut self.ws, input.q, input.qd, self.tool)?;
        let r0 = *self.r0.get_or_insert(pose.rotation);
        // circle in x-y entered smoothly, pressing force along −z
        let w = 2.0 * std::f64::consts::PI * Self::FREQ;
        let ramp = (input.t / 1.0).min(1.0);
        let (s, c) = (w * input.t).sin_cos();
        self.p_des =
            self.center + Vector3::new(Self::RADIUS * ramp * (c - 1.0), Self::RADIUS * ramp * s, 0.0);
        let e = self.p_des - pose.translation;
        let v = twist.lin;
        let f = Vector3::new(
            Self::K_T * e.x - Self::D_T * v.x,
            Self::K_T * e.y - Self::D_T * v.y,
            -Self::FORCE - Self::D_N * v.z,
        );
        // orientation error ½ Σ rᵢ × r0ᵢ (small-angle axis-angle, world axes)
        let mut eo = Vector3::zeros();
        for i in 0..3 {
            eo += pose.rotation.column(i).cross(&r0.column(i)) * 0.5;
        }
        let m = eo * Self::K_R - twist.ang * Self::D_R;
        let j = rbd::frame_jacobian(&self.model, &mut self.ws, input.q, self.tool)?;
        for k in 0..n {
            tau[k] += j[(0, k)] * f.x + j[(1, k)] * f.y + j[(2, k)] * f.z;
            tau[k] += j[(3, k)] * m.x + j[(4, k)] * m.y + j[(5, k)] * m.z;
        }
        Ok(())
    }

    fn diagnostics(&self) -> Diagnostics {
        Diagnostics { f_des: Self::FORCE, p_des: self.p_des, ..Diagnostics::default() }
    }

    fn reset(&mut self) {
        self.r0 = None;
    }

    fn name(&self) -> &str {
        "circle impedance"
    }
}

fn main() -> lwr_sim::Result<()> {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/lwr4plus.urdf"))?;
    let q0 = DVector::from_vec(vec![0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]);
    let tool = model.frame_id("lwr_tool_tip")?;
    let mut ws = Workspace::new(&model);
    let p0 = rbd::frame_placement(&model, &mut ws, &q0, tool)?.translation;
    // the plane 1 mm below the pad
    let plane = constraints::Plane::from_point_normal(p0 - Vector3::new(0.0, 0.0, 0.001), Vector3::z())?;
    let mut ctrl = CircleImpedance {
        model: model.clone(),
        ws: Workspace::new(&model),
        tool,
        center: p0,
        r0: None,
        p_des: p0,
    };
    let mut cfg = PlantConfig::default();
    if std::env::args().any(|a| a == "rk4") {
        cfg.rates.integrator = lwr_sim::Integrator::Rk4;
    }
    let mut sim = Simulator::new(model, "lwr_tool_tip", plane, cfg)?;
    let duration = 10.0;
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..3 {
        let t0 = Instant::now();
        let log = sim.run(&mut ctrl, &q0, duration)?;
        best = best.min(t0.elapsed().as_secs_f64());
        last = Some(log);
    }
    let Some(log) = last else { return Ok(()) };
    let from = log.len() / 5;
    let f = &log.f_true[from..];
    let mean = f.iter().sum::<f64>() / f.len() as f64;
    let worst = f.iter().map(|x| (x - 10.0).abs()).fold(0.0, f64::max);
    let contact = log.in_contact[from..].iter().filter(|&&c| c).count() as f64 / f.len() as f64;
    println!(
        "{duration} s simulated in {best:.3} s (best of 3, {:?}): {:.1}× faster than real time",
        sim.integrator().0,
        duration / best
    );
    println!(
        "{} integrator steps; after 2 s: mean f_n {mean:.3} N, max |f_n − 10| {worst:.3} N, in contact {:.1} %",
        log.summary.steps,
        100.0 * contact
    );
    Ok(())
}
