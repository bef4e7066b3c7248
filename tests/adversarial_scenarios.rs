//! Adversarial scenarios: every extreme input of issue 12 that concerns scenarios, the
//! simulator and the outputs gives a typed error naming the key (and the limit), or a correct
//! result. Short durations: the whole file runs in seconds.

use std::path::{Path, PathBuf};

use hfic::lwr_sim::{self, SimError, Simulator};
use hfic::reproduce::{self, OutputDir};
use hfic::scenario::{Scenario, ScenarioError, limits};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Simulation #1 (rigid joints, rigid contact), 0.05 s.
/// Simulation #1, short and without its sweep (the tests add their own).
fn sim1() -> String {
    let text = std::fs::read_to_string(root().join("scenarios/sim1_circle.toml")).unwrap();
    let text = match text.find("\n[sweep]") {
        Some(i) => text[..i].to_owned(),
        None => text,
    };
    for key in ["duration = 4.0", "from = 0.2", "rate = 3.351032"] {
        assert!(text.contains(key), "sim1_circle.toml no longer has `{key}`: update the edits below");
    }
    text.replace("duration = 4.0", "duration = 0.05").replace("from = 0.2", "from = 0.0")
}

/// Experiment 1 (flexible joints, compliant pad), 0.05 s.
fn exp1() -> String {
    std::fs::read_to_string(root().join("scenarios/exp1_eight.toml"))
        .unwrap()
        .replace("duration = 6.0", "duration = 0.05")
        .replace("from = 1.0", "from = 0.0")
}

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(text, &root().join("scenarios/adversarial.toml"))
}

#[track_caller]
fn too_large(text: &str, key: &str, limit: f64) {
    match load(text) {
        Err(ScenarioError::TooLarge { key: k, limit: l, .. }) if k == key && l == limit => {}
        other => panic!("expected TooLarge {{ key: {key}, limit: {limit} }}, got {other:?}"),
    }
}

#[track_caller]
fn invalid(text: &str, key: &str) {
    match load(text) {
        Err(ScenarioError::Invalid { key: k, .. }) if k == key => {}
        other => panic!("expected Invalid {{ key: {key} }}, got {other:?}"),
    }
}

#[test]
fn both_bases_load() {
    load(&sim1()).unwrap();
    load(&exp1()).unwrap();
}

#[test]
fn durations_that_size_memory_or_time_are_bounded() {
    for d in ["1e300", "1e12", "1e4"] {
        too_large(
            &sim1().replace("duration = 0.05", &format!("duration = {d}")),
            "duration",
            limits::MAX_DURATION,
        );
    }
    invalid(&sim1().replace("duration = 0.05", "duration = nan"), "duration");
    invalid(&sim1().replace("duration = 0.05", "duration = 0.0"), "duration");
    // the message names the limit and is short (no 300 digits)
    let e = load(&sim1().replace("duration = 0.05", "duration = 1e300")).unwrap_err().to_string();
    assert!(e.contains("1e300") && e.contains("3600") && e.len() < 200, "{e}");
    // 3600 s at 1 kHz is within the duration bound but logs 25.2 M joint values: over the log bound
    let e = load(&sim1().replace("duration = 0.05", "duration = 3600.0")).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::TooLarge { key, limit, .. } if key == "duration" && *limit == lwr_sim::error::MAX_LOG_VALUES),
        "{e:?}"
    );
}

#[test]
fn a_duration_that_is_not_whole_control_periods_is_an_error() {
    // control_hz = 1 with duration = 0.3 used to simulate 1 s silently
    let t = sim1().replace("duration = 0.05", "duration = 0.3").replace(
        "joints = { kind = \"rigid\" }",
        "joints = { kind = \"rigid\" }\nrates = { control_hz = 1, torque_loop_hz = 1000, integrator_hz = 6000 }",
    );
    invalid(&t, "duration");
    let e = load(&t).unwrap_err().to_string();
    assert!(e.contains("whole number of control periods"), "{e}");
}

#[test]
fn rates_are_bounded_and_consistent() {
    let rates = |r: &str| exp1().replace("[plant]\n", &format!("[plant]\nrates = {{ {r} }}\n"));
    // 3 GHz used to be accepted and hang
    invalid(&rates("integrator_hz = 3000000000"), "plant.rates.integrator_hz");
    invalid(&rates("control_hz = 2000000, torque_loop_hz = 2000000"), "plant.rates.control_hz");
    // 10 Hz with flexible joints used to "succeed" at |q̇| = 2.9e5 rad/s
    invalid(&rates("control_hz = 10, torque_loop_hz = 10, integrator_hz = 10"), "plant.rates.integrator_hz");
    invalid(&rates("integrator_hz = 10"), "plant.rates.integrator_hz");
    // the torque loop of the flexible joints needs 1 kHz
    invalid(
        &rates("control_hz = 100, torque_loop_hz = 100, integrator_hz = 3000"),
        "plant.rates.torque_loop_hz",
    );
    // RK4 on the flexible joints needs 3 kHz
    invalid(
        &rates("control_hz = 1000, torque_loop_hz = 1000, integrator_hz = 2000, integrator = \"rk4\""),
        "plant.rates.integrator_hz",
    );
    // the integrator steps of a run are bounded: 1 MHz for 100 s is 1e8 steps
    let t = rates("control_hz = 1000, torque_loop_hz = 1000, integrator_hz = 1000000")
        .replace("duration = 0.05", "duration = 100.0");
    too_large(&t, "duration", lwr_sim::error::MAX_RUN_STEPS);
    // the plain default rates stay valid
    load(&rates("control_hz = 1000")).unwrap();
}

#[test]
fn sweeps_are_bounded() {
    let sweep = |v: &str| sim1() + &format!("\n[sweep]\nspeeds = [{v}]\n");
    let many = vec!["1.0"; limits::MAX_SWEEP_POINTS + 1].join(", ");
    too_large(&sweep(&many), "sweep.speeds", limits::MAX_SWEEP_POINTS as f64);
    invalid(&sweep("1.0, 0.0"), "sweep.speeds[1]");
    invalid(&sweep("-1.0"), "sweep.speeds[0]");
    invalid(&sweep("nan"), "sweep.speeds[0]");
    too_large(&sweep("1e300"), "sweep.speeds[0]", limits::MAX_SPEED_FACTOR);
    // each run within its bounds, the whole sweep not: 4 laws × 65 speeds × 400 s at 6 kHz = 6.2e8 steps
    let sixty_four = vec!["1.0"; limits::MAX_SWEEP_POINTS].join(", ");
    let long = sweep(&sixty_four).replace("duration = 0.05", "duration = 400.0").replace(
        "joints = { kind = \"rigid\" }",
        "joints = { kind = \"rigid\" }\nrates = { control_hz = 100 }",
    );
    too_large(&long, "duration", limits::MAX_TOTAL_STEPS);
    // the same checks for speeds given on a command line
    assert!(reproduce::check_speeds(&[1.0, 2.0]).is_ok());
    for bad in [vec![0.0], vec![f64::NAN], vec![1e300], vec![1.0; 1000]] {
        assert!(reproduce::check_speeds(&bad).is_err(), "{bad:?}");
    }
}

#[test]
fn forces_are_finite_and_bounded() {
    let base = sim1();
    let force =
        |f: &str| base.replace("force = { kind = \"constant\", value = 10.0 }", &format!("force = {f}"));
    too_large(&force("{ kind = \"constant\", value = 1e300 }"), "reference.force.value", limits::MAX_FORCE);
    too_large(&force("{ kind = \"constant\", value = -2e4 }"), "reference.force.value", limits::MAX_FORCE);
    invalid(&force("{ kind = \"constant\", value = nan }"), "reference.force.value");
    invalid(
        &force("{ kind = \"ramp\", t0 = 0.0, duration = nan, from = 0.0, to = 10.0 }"),
        "reference.force.duration",
    );
    invalid(
        &force("{ kind = \"ramp\", t0 = 0.0, duration = -1.0, from = 0.0, to = 10.0 }"),
        "reference.force.duration",
    );
    invalid(
        &force("{ kind = \"ramp\", t0 = inf, duration = 1.0, from = 0.0, to = 10.0 }"),
        "reference.force.t0",
    );
    invalid(
        &force("{ kind = \"sine\", mean = 5.0, amplitude = inf, period = 1.0 }"),
        "reference.force.amplitude",
    );
    invalid(
        &force("{ kind = \"sine\", mean = 5.0, amplitude = 1.0, period = nan }"),
        "reference.force.period",
    );
    invalid(
        &force("{ kind = \"steps\", times = [0.0, 1.0], levels = [5.0, nan], transition = 0.1 }"),
        "reference.force.levels[1]",
    );
}

#[test]
fn paths_timings_yaw_surface_and_metrics_are_checked() {
    let b = sim1();
    invalid(&b.replace("radius = 0.1 }", "radius = nan }"), "reference.trajectory.path.radius");
    invalid(&b.replace("radius = 0.1 }", "radius = -0.1 }"), "reference.trajectory.path.radius");
    too_large(
        &b.replace("radius = 0.1 }", "radius = 1e300 }"),
        "reference.trajectory.path.radius",
        limits::MAX_LENGTH,
    );
    invalid(&b.replace("center = [-0.1, 0.0]", "center = [inf, 0.0]"), "reference.trajectory.path.center[0]");
    invalid(&b.replace("rate = 3.351032", "rate = nan"), "reference.trajectory.timing.rate");
    too_large(
        &b.replace("rate = 3.351032", "rate = 1e300"),
        "reference.trajectory.timing.rate",
        limits::MAX_RATE,
    );
    invalid(&b.replace("ramp = 0.8", "ramp = -0.8"), "reference.trajectory.timing.ramp");
    invalid(&b.replace("ramp = 0.8", "ramp = nan"), "reference.trajectory.timing.ramp");
    invalid(&b.replace("[reference]\n", "[reference]\nyaw = nan\n"), "reference.yaw");
    invalid(
        &b.replace("placement = \"tool_start\"", "placement = \"tool_start\"\norigin = [nan, 0.0, 0.0]"),
        "surface.origin[0]",
    );
    invalid(
        &b.replace("placement = \"tool_start\"", "placement = \"tool_start\"\nrpy = [0.0, inf, 0.0]"),
        "surface.rpy[1]",
    );
    too_large(
        &b.replace("placement = \"tool_start\"", "placement = \"world\"\norigin = [0.0, 0.0, -1e300]"),
        "surface.origin[2]",
        limits::MAX_LENGTH,
    );
    invalid(&b.replace("from = 0.0", "from = nan"), "metrics.from");
    invalid(&b.replace("from = 0.0", "from = -1.0"), "metrics.from");
    invalid(&b.replace("from = 0.0", "from = 5.0"), "metrics.from");
    invalid(&b.replace("[model]\n", "[model]\ntool_offset = [0.0, nan, 0.0]\n"), "model.tool_offset[1]");
    invalid(
        &b.replace("[model]\n", "[model]\ncontroller_inertia_scale = 0.0\n"),
        "model.controller_inertia_scale",
    );
    too_large(
        &b.replace("gains = \"paper_simulation\"\n\n[[laws]]\nname = \"proposed, q̇", "gains = { k_trans = 1e300, k_rot = 1.0, zeta = 0.7, k_null = 1.0, d_null = 1.0 }\n\n[[laws]]\nname = \"proposed, q̇"),
        "laws[0].gains.k_trans",
        limits::MAX_GAIN,
    );
}

#[test]
fn rigid_contact_at_the_stretched_arm_is_a_singular_contact() {
    // q0 = 0: the arm points up, the tool-start plane's normal is along the arm, J_Φ = 0
    let s = load(&sim1().replace(
        "q0 = [0.1, -0.51, 0.1, 1.49, 0.0, -1.14, 0.0]",
        "q0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
    ))
    .unwrap();
    let b = s.build().unwrap();
    let mut ctrl = s.make_controller(&b, &s.laws[0], 1.0).unwrap();
    let surface = s.make_surface(&b).unwrap();
    let mut sim = Simulator::new(b.plant_model.clone(), &b.tool, surface, s.plant.clone()).unwrap();
    let e = sim.run(ctrl.as_mut(), &b.q0, s.duration).unwrap_err();
    let SimError::SingularContact { t, mobility, ref q } = e else {
        panic!("expected SingularContact, got {e:?}")
    };
    assert_eq!(t, 0.0);
    assert!(mobility.abs() < lwr_sim::error::SINGULAR_MOBILITY && q.len() == 7, "{e}");
    let msg = e.to_string();
    assert!(msg.contains("singular rigid contact at t = 0 s") && !msg.contains("f_phi_ext"), "{msg}");
    // through the reproduction: every law stops, each with its (here empty) log and failed_at
    let run = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    let dir = tmp("singular");
    let md = reproduce::write_case(&run, &dir).unwrap();
    for (k, r) in run.runs.iter().enumerate() {
        assert!(r.error.as_deref().is_some_and(|e| e.contains("singular rigid contact")), "{:?}", r.error);
        assert_eq!(r.failed_at, Some(0.0));
        let csv = dir.join(format!("sim1_circle_{k}_{}_failed.csv", reproduce::slug(&r.law)));
        assert!(csv.exists(), "{}", csv.display());
    }
    assert!(md.contains("failed_at = 0 s"), "{md}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_law_at_the_stretched_arm_names_the_singular_configuration() {
    // the law itself (not the simulator) at q = 0: its projector's pivot becomes the physical
    // cause with the time and the configuration
    use hfic::control::{ControlError, ControlInput};
    let s = load(&sim1().replace(
        "q0 = [0.1, -0.51, 0.1, 1.49, 0.0, -1.14, 0.0]",
        "q0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
    ))
    .unwrap();
    let b = s.build().unwrap();
    for law in &s.laws {
        let mut ctrl = s.make_controller(&b, law, 1.0).unwrap();
        let (q, qd) = (nalgebra::DVector::zeros(7), nalgebra::DVector::zeros(7));
        let mut tau = nalgebra::DVector::zeros(7);
        let e = ctrl.step(&ControlInput::new(0.25, &q, &qd).with_f_phi_ext(10.0), &mut tau).unwrap_err();
        let ControlError::SingularConfiguration { t, .. } = e else {
            panic!("{}: expected SingularConfiguration, got {e:?}", law.name)
        };
        assert_eq!(t, 0.25);
        let msg = e.to_string();
        assert!(msg.contains("at t = 0.25 s, q = [0.000, 0.000") && !msg.contains("pivot"), "{msg}");
    }
}

#[test]
fn the_library_checks_the_speed_factor_like_a_scenario() {
    let s = load(&sim1()).unwrap();
    let b = s.build().unwrap();
    for speed in [f64::NAN, 0.0, -1.0, f64::INFINITY] {
        match s.make_controller(&b, &s.laws[0], speed) {
            Err(ScenarioError::Invalid { key, .. }) if key == "speed" => {}
            other => panic!("speed {speed}: {:?}", other.map(|c| c.name().to_owned())),
        }
        assert!(reproduce::run_case(&s, speed, |_| {}).is_err(), "run_case at speed {speed}");
    }
    match s.make_controller(&b, &s.laws[0], 1e300) {
        Err(ScenarioError::TooLarge { key, limit, .. })
            if key == "speed" && limit == limits::MAX_SPEED_FACTOR => {}
        other => panic!("speed 1e300: {:?}", other.map(|c| c.name().to_owned())),
    }
    match reproduce::check_speeds(&[1.0, f64::NAN]) {
        Err(reproduce::ReproduceError::Scenario(ScenarioError::Invalid { key, .. })) => {
            assert_eq!(key, "speeds[1]")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_start_deeper_than_the_compliant_pad_is_an_error() {
    // the tool-start plane moved along its normal: 5 cm inside the pad (range 2 cm), then 1 cm
    let at = |depth: f64| {
        load(&exp1().replace(
            "placement = \"tool_start\"",
            &format!("placement = \"tool_start\"\norigin = [0.0, 0.0, {depth}]"),
        ))
        .unwrap()
    };
    let s = at(0.05);
    let b = s.build().unwrap();
    let mut ctrl = s.make_controller(&b, &s.laws[0], 1.0).unwrap();
    let surface = s.make_surface(&b).unwrap();
    let mut sim = Simulator::new(b.plant_model.clone(), &b.tool, surface, s.plant.clone()).unwrap();
    let e = sim.run(ctrl.as_mut(), &b.q0, s.duration).unwrap_err();
    let SimError::PadPenetration { phi, depth } = e else { panic!("expected PadPenetration, got {e:?}") };
    assert!((phi + 0.05).abs() < 1e-9 && depth == 0.02, "{e}");
    assert!(e.to_string().contains("beyond the pad's range contact.depth = 0.02 m"), "{e}");
    // within the range it runs
    let s = at(0.01);
    let run = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    assert!(
        run.runs.iter().all(|r| r.error.is_none()),
        "{:?}",
        run.runs.iter().map(|r| &r.error).collect::<Vec<_>>()
    );
}

#[test]
fn a_law_failing_mid_run_keeps_its_log_up_to_the_failure() {
    // a controller that fails at t = 0.02 s: the 20 rows before the failing tick are kept
    use hfic::control::{ControlError, ControlInput, Controller, Diagnostics};
    #[derive(Debug)]
    struct FailsLater(usize);
    impl Controller for FailsLater {
        fn nv(&self) -> usize {
            self.0
        }
        fn name(&self) -> &str {
            "fails later"
        }
        fn reset(&mut self) {}
        fn step(
            &mut self,
            input: &ControlInput<'_>,
            tau: &mut nalgebra::DVector<f64>,
        ) -> Result<(), ControlError> {
            if input.t >= 0.02 - 1e-12 {
                return Err(ControlError::InvalidParameter { what: "test", why: "fails at 20 ms".into() });
            }
            tau.fill(0.0);
            Ok(())
        }
        fn diagnostics(&self) -> Diagnostics {
            Diagnostics::default()
        }
    }
    let s = load(&exp1()).unwrap();
    let b = s.build().unwrap();
    let surface = s.make_surface(&b).unwrap();
    let mut sim = Simulator::new(b.plant_model.clone(), &b.tool, surface, s.plant.clone()).unwrap();
    let p = sim.run_partial(&mut FailsLater(7), &b.q0, s.duration).unwrap_err();
    assert!(matches!(p.error, SimError::Control { t, .. } if (t - 0.02).abs() < 1e-12), "{}", p.error);
    assert_eq!(p.log.len(), 20, "the rows before the failing tick");
}

#[test]
fn names_cannot_leave_the_output_folder() {
    for (name, stem) in
        [("../x", "___x"), ("/etc/passwd", "_etc_passwd"), ("", "case"), ("a b", "a_b"), ("ok-1_b", "ok-1_b")]
    {
        assert_eq!(reproduce::file_stem(name), stem);
    }
    let s = load(&sim1().replace("name = \"sim1_circle\"", "name = \"../x\"")).unwrap();
    let run = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    let parent = tmp("names");
    let dir = parent.join("out");
    reproduce::write_case(&run, &dir).unwrap();
    let outside: Vec<PathBuf> = std::fs::read_dir(&parent).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(outside, vec![dir.clone()], "only the output folder in its parent");
    assert!(dir.join("___x_force.png").exists() && dir.join("___x_0_proposed.csv").exists());
    std::fs::remove_dir_all(&parent).ok();
}

#[test]
fn output_folders_are_replaced_whole_or_not_at_all() {
    let parent = tmp("atomic");
    let target = parent.join("out");
    // a first run with a stale file
    let o = OutputDir::new(&target).unwrap();
    std::fs::write(o.path().join("old_case.csv"), "stale").unwrap();
    o.commit().unwrap();
    assert!(target.join("old_case.csv").exists());
    // a run that fails half-way (dropped without commit) leaves the previous outputs untouched
    let o = OutputDir::new(&target).unwrap();
    std::fs::write(o.path().join("half.csv"), "partial").unwrap();
    drop(o);
    assert!(target.join("old_case.csv").exists() && !target.join("half.csv").exists());
    // a complete run replaces everything: no stale files beside the new report
    let o = OutputDir::new(&target).unwrap();
    std::fs::write(o.path().join("report.md"), "new").unwrap();
    o.commit().unwrap();
    assert!(target.join("report.md").exists() && !target.join("old_case.csv").exists());
    let left: Vec<_> = std::fs::read_dir(&parent).unwrap().collect();
    assert_eq!(left.len(), 1, "no temporary folders left");
    // a folder this tool did not write is never replaced
    let foreign = parent.join("mine");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("thesis.tex"), "precious").unwrap();
    assert!(matches!(OutputDir::new(&foreign), Err(reproduce::ReproduceError::Output { .. })));
    assert!(foreign.join("thesis.tex").exists());
    std::fs::remove_dir_all(&parent).ok();
}

#[test]
fn huge_numbers_are_printed_short() {
    assert_eq!(lwr_sim::error::num(-1e300), "-1e300");
    assert_eq!(lwr_sim::error::num(0.25), "0.25");
    let e = SimError::InitialPenetration { phi: -1e300, tolerance: 1e-6 };
    let m = e.to_string();
    assert!(m.len() < 120 && m.contains("-1e300"), "{m}");
    let e = SimError::TooLarge { what: "run steps", value: 1e300, limit: 5e7, why: "shorten the run".into() };
    let m = e.to_string();
    assert!(m.len() < 120 && m.contains("1e300") && m.contains("5e7"), "{m}");
    // a blow-up found as an overflow from a finite state does not call an ordinary value the
    // culprit; a non-finite state entry is named as such
    let blew = |value: f64| {
        SimError::BlewUp { t: 0.5, joint: 2, joint_name: "j3".into(), what: "qd", value }.to_string()
    };
    let m = blew(12.5);
    assert!(m.contains("a dynamics term overflowed") && m.contains("12.5") && !m.contains("became"), "{m}");
    let m = blew(f64::NAN);
    assert!(m.contains("of joint 'j3' became NaN"), "{m}");
}

#[test]
fn extended_jacobian_refuses_absurd_sizes() {
    use hfic::nullspace::{ExtendedJacobian, NullspaceError};
    for (n, c, m) in [(usize::MAX, 1, 5), (7, 1, usize::MAX), (1 << 40, 1 << 39, 1 << 39), (100_000, 1, 5)] {
        let e = ExtendedJacobian::new(n, c, m).unwrap_err();
        assert!(matches!(e, NullspaceError::TooLarge { .. }), "({n}, {c}, {m}): {e:?}");
    }
    assert!(ExtendedJacobian::new(7, 1, 5).is_ok());
}

#[test]
fn the_simulator_checks_run_lengths_itself() {
    use lwr_sim::{PlantConfig, run_ticks};
    let cfg = PlantConfig::default();
    assert_eq!(run_ticks(&cfg, 7, 0.3).unwrap(), 300);
    for d in [1e300, 1e12, 1e5] {
        assert!(matches!(run_ticks(&cfg, 7, d), Err(SimError::TooLarge { .. })), "{d}");
    }
    for d in [f64::NAN, f64::INFINITY, 0.0, -1.0] {
        assert!(matches!(run_ticks(&cfg, 7, d), Err(SimError::BadDuration { .. })), "{d}");
    }
    let mut slow = cfg.clone();
    slow.rates.control_hz = 1;
    assert!(matches!(run_ticks(&slow, 7, 0.3), Err(SimError::Config { ref key, .. }) if key == "duration"));
    // an ordinary log reserves what it is asked for (the reservation is capped for huge counts)
    let log = lwr_sim::Log::with_capacity(7, 3);
    assert!(log.t.capacity() >= 3);
}

fn tmp(what: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hfic-adv-{what}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn supervisor_values_are_checked_by_key() {
    let with = |table: &str| format!("{}\n{table}\n", sim1());
    load(&with("[supervisor]")).unwrap();
    invalid(&with("[supervisor.guards]\ntorque_rate = -1.0"), "supervisor.guards.torque_rate");
    invalid(&with("[supervisor.guards]\ntorque_fraction = 1.5"), "supervisor.guards.torque_fraction");
    invalid(&with("[supervisor.ft]\ntare_samples = 0"), "supervisor.ft.tare_samples");
    invalid(&with("[supervisor.phases]\nf_contact = 0.1"), "supervisor.phases.f_contact");
    invalid(&with("[supervisor.phases]\ntrack_duration = nan"), "supervisor.phases.track_duration");
    // an unknown key is a parse error that names it
    let e = load(&with("[supervisor.guards]\ntorque_rat = 1.0")).unwrap_err().to_string();
    assert!(e.contains("torque_rat"), "{e}");
}
