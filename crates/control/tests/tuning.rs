//! Online tuning (`Controller::set_tuning`): the force integrator stays continuous through a
//! change of k_I, invalid values change nothing, F_des follows the force scale, and a
//! controller without tuning says so.

use std::f64::consts::PI;

use constraints::Plane;
use control::reference::{ForceProfile, Path, SurfaceTrajectory, TimeScaling};
use control::{
    ContactTask, ControlError, ControlInput, Controller, ConventionalController, ForceGains,
    HybridController, HybridOptions, ImpedanceGains, Tuning,
};
use nalgebra::{DVector, Vector3};
use rbd::{Model, Workspace};

fn model() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/lwr4plus.urdf")).unwrap()
}

fn q0() -> DVector<f64> {
    DVector::from_vec(vec![0.0, -0.6, 0.0, 1.4, 0.0, 2.0 - PI, 0.0])
}

fn task(m: &Model) -> ContactTask {
    let mut ws = Workspace::new(m);
    let tip =
        rbd::frame_placement(m, &mut ws, &q0(), m.frame_id("lwr_tool_tip").unwrap()).unwrap().translation;
    let table = Plane::from_point_normal(tip, Vector3::z()).unwrap();
    ContactTask::new(m, "lwr_tool_tip", Box::new(table), &[2]).unwrap().with_yaw(PI)
}

fn circle() -> SurfaceTrajectory {
    SurfaceTrajectory {
        path: Path::Circle { center: [-0.05, 0.0], radius: 0.05, phase: 0.0 },
        timing: TimeScaling::Cruise { t0: 0.0, ramp: 0.5, rate: 2.0 * PI },
    }
}

fn laws(m: &Model, fb: ForceGains) -> Vec<Box<dyn Controller>> {
    let g = ImpedanceGains::paper_experiments();
    let f = ForceProfile::constant(10.0);
    let opts = HybridOptions { force_feedback: fb, ..HybridOptions::default() };
    vec![
        Box::new(HybridController::new(task(m), g, circle(), f.clone(), opts).unwrap()),
        Box::new(ConventionalController::new(task(m), g, circle(), f, fb).unwrap()),
    ]
}

/// Ticks at 1 kHz with a measured force 2 N under F_des, so the integral grows.
fn run(c: &mut dyn Controller, ticks: usize, tau: &mut DVector<f64>) {
    let (q, qd) = (q0(), DVector::zeros(7));
    for k in 0..ticks {
        c.step(&ControlInput::new(k as f64 * 1e-3, &q, &qd).with_f_phi_ext(8.0), tau).unwrap();
    }
}

#[test]
fn a_change_of_ki_keeps_the_integral_term_continuous() {
    let m = model();
    let fb = ForceGains::pi(0.5, 10.0);
    for (mut a, mut b) in laws(&m, fb).into_iter().zip(laws(&m, fb)) {
        let (mut ta, mut tb) = (DVector::zeros(7), DVector::zeros(7));
        run(a.as_mut(), 200, &mut ta);
        run(b.as_mut(), 200, &mut tb);
        let mut t = b.tuning().unwrap();
        t.force_feedback.ki = 40.0;
        b.set_tuning(&t).unwrap();
        // one tick at zero force error: the integral does not move, so k_I ∫F̃ must not either
        let (q, qd) = (q0(), DVector::zeros(7));
        let inp = ControlInput::new(0.2, &q, &qd).with_f_phi_ext(10.0);
        a.step(&inp, &mut ta).unwrap();
        b.step(&inp, &mut tb).unwrap();
        let (pa, pb) = (a.diagnostics().terms.pi, b.diagnostics().terms.pi);
        assert!(pa.abs() > 1.0, "{}: the integral term should have built up, got {pa} N", a.name());
        assert!((pa - pb).abs() < 1e-9, "{}: k_I ∫F̃ jumped from {pa} to {pb} N", a.name());
        assert!((&ta - &tb).amax() < 1e-9, "{}: τ jumped by {} Nm", a.name(), (&ta - &tb).amax());
        assert_eq!(b.tuning().unwrap().force_feedback.ki, 40.0);
    }
}

#[test]
fn invalid_tuning_is_refused_and_changes_nothing() {
    let m = model();
    for mut c in laws(&m, ForceGains::none()) {
        let before = c.tuning().unwrap();
        let mut bad = before;
        bad.impedance.k_trans = -1.0;
        assert!(matches!(c.set_tuning(&bad), Err(ControlError::InvalidParameter { what: "k_trans", .. })));
        let mut bad = before;
        bad.force_scale = f64::NAN;
        assert!(matches!(
            c.set_tuning(&bad),
            Err(ControlError::InvalidParameter { what: "force_scale", .. })
        ));
        assert_eq!(c.tuning().unwrap(), before);
    }
}

#[test]
fn the_force_scale_scales_f_des_and_the_stiffness_reaches_the_torque() {
    let m = model();
    for mut c in laws(&m, ForceGains::none()) {
        let mut tau = DVector::zeros(7);
        run(c.as_mut(), 1, &mut tau);
        assert_eq!(c.diagnostics().f_des, 10.0);
        let t = Tuning { force_scale: 0.5, ..c.tuning().unwrap() };
        c.set_tuning(&t).unwrap();
        run(c.as_mut(), 1, &mut tau);
        assert_eq!(c.diagnostics().f_des, 5.0, "{}", c.name());
        // off the path, the stiffness acts: doubling k_trans changes τ
        let q = q0().add_scalar(0.01);
        let qd = DVector::zeros(7);
        let mut t1 = DVector::zeros(7);
        c.step(&ControlInput::new(0.3, &q, &qd), &mut t1).unwrap();
        let mut t = c.tuning().unwrap();
        t.impedance.k_trans *= 2.0;
        c.set_tuning(&t).unwrap();
        let mut t2 = DVector::zeros(7);
        c.step(&ControlInput::new(0.3, &q, &qd), &mut t2).unwrap();
        assert!((&t1 - &t2).amax() > 1e-3, "{}: k_trans had no effect", c.name());
    }
}

#[test]
fn a_controller_without_tuning_says_so() {
    #[derive(Debug)]
    struct Custom;
    impl Controller for Custom {
        fn nv(&self) -> usize {
            7
        }
        fn step(&mut self, _: &ControlInput<'_>, _: &mut DVector<f64>) -> control::Result<()> {
            Ok(())
        }
        fn name(&self) -> &str {
            "custom"
        }
    }
    let mut c = Custom;
    assert!(c.tuning().is_none());
    let t =
        Tuning { impedance: ImpedanceGains::default(), force_feedback: ForceGains::none(), force_scale: 1.0 };
    let e = c.set_tuning(&t).unwrap_err();
    assert!(matches!(e, ControlError::Unsupported { .. }));
    assert_eq!(e.to_string(), "custom: online tuning is not supported");
}
