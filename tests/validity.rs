//! Only valid runs count (issue #14 item 4): a run beyond the joint-velocity limits or that
//! blew up is flagged in its metrics, the report and the sweep table; Exp. 3's lift-offs are
//! explained by the replayed terms of eq. 19.

use std::path::Path;

use hfic::metrics::Validity;
use hfic::reproduce;
use hfic::scenario::Scenario;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn sim1(duration: &str) -> Scenario {
    let text = std::fs::read_to_string(root().join("scenarios/sim1_circle.toml")).unwrap();
    Scenario::parse(&text.replace("duration = 4.0", duration), &root().join("scenarios/x.toml")).unwrap()
}

#[test]
fn a_run_beyond_the_velocity_limits_is_not_physical_and_says_which_joint() {
    // Simulation #1 at 1.3 × its speed: the conventional law drives the elbow over its limit
    let s = sim1("duration = 2.0");
    let run = reproduce::run_case(&s, 1.3, |_| {}).unwrap();
    let (prop, conv) = (&run.runs[0].metrics.validity, &run.runs[2].metrics.validity);
    assert!(prop.velocity_ratio < conv.velocity_ratio, "{prop:?} {conv:?}");
    assert!(!conv.physical && conv.velocity_ratio > 1.0 && conv.velocity_limit_time > 0.0, "{conv:?}");
    assert_eq!(conv.velocity_joint, "lwr_a3_joint");
    assert!(conv.reasons.iter().any(|r| r.contains("lwr_a3_joint")), "{:?}", conv.reasons);
    // the report strikes the law through and says why
    let dir = std::env::temp_dir().join(format!("hfic-validity-{}", std::process::id()));
    let md = reproduce::write_case(&run, &dir).unwrap();
    assert!(md.contains("| ~~conventional~~ |"), "{md}");
    assert!(md.contains("**not physical**"), "{md}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn at_its_nominal_speed_every_simulation_1_law_stays_physical() {
    let run = reproduce::run_case(&sim1("duration = 2.0"), 1.0, |_| {}).unwrap();
    for r in &run.runs {
        let v = &r.metrics.validity;
        assert!(v.physical && v.velocity_ratio < 1.0, "{}: {v:?}", r.law);
    }
}

#[test]
fn a_stopped_run_is_not_physical() {
    let v = Validity::stopped("J̄ singular", 1.25);
    assert!(!v.physical);
    assert!(v.cell().starts_with("**NO**") && v.cell().contains("1.250 s"), "{}", v.cell());
}

#[test]
fn sweep_conclusions_use_only_physical_runs() {
    let s = sim1("duration = 2.0");
    let pts = reproduce::speed_sweep(&s, &[1.0, 1.3], &hfic::batch::Runner::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("hfic-validity-sweep-{}", std::process::id()));
    let md = reproduce::write_sweep(&s, &pts, &dir, "sim1 sweep").unwrap();
    // the conventional law at 1.3 × is struck through and named as not physical
    assert!(md.contains("| ~~conventional~~ | 1.30 |"), "{md}");
    assert!(md.contains("Not physical at speed × 1.30"), "{md}");
    // its claim stops at the last physical run's peak ‖q̇‖
    let peak_1 = pts[0].metrics[2].peak_qd_norm;
    assert!(md.contains(&format!("(up to peak ‖q̇‖ {peak_1:.2} rad/s)")), "{md}");
    assert!(dir.join("sim1_sweep.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn experiment_3_lift_offs_are_explained_by_the_missing_coupling_term() {
    let text = std::fs::read_to_string(root().join("scenarios/exp3_rigid_joints.toml")).unwrap();
    let s =
        Scenario::parse(&text.replace("duration = 6.0", "duration = 3.0"), &root().join("scenarios/x.toml"))
            .unwrap();
    let run = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    let (prop, conv) = (&run.runs[0].metrics, &run.runs[1].metrics);
    assert_eq!(prop.liftoffs, 0, "{prop:?}");
    assert!(conv.liftoffs >= 2, "{conv:?}");
    // the paper's operating point: lift-offs near ‖q̇‖ ≈ 0.8 rad/s (± 30 %)
    let [mean, _, _] = conv.qd_norm_at_liftoffs.unwrap();
    assert!((0.56..=1.04).contains(&mean), "{mean}");
    let dir = std::env::temp_dir().join(format!("hfic-validity-exp3-{}", std::process::id()));
    let md = reproduce::write_case(&run, &dir).unwrap();
    assert!(md.contains("The larger missing term is the control coupling"), "{md}");
    assert!(dir.join("exp3_rigid_joints_eq19_terms.png").exists());
    assert!(dir.join("exp3_rigid_joints_overview.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_rigid_contact_lifts_off_without_unloading_and_its_impacts_give_the_return_speed() {
    // Exp. 3 with rigid joints on a rigid cylinder at 1.5 × its speed: the conventional law
    // leaves the surface (Φ > 0) and comes back with an impact; a rigid contact never carries
    // zero force while pressed in, so every tick without force is a lift-off
    let text = std::fs::read_to_string(root().join("scenarios/exp3_rigid_joints.toml")).unwrap();
    let text = text.replace("duration = 6.0", "duration = 3.0").replace(
        "joints = { kind = \"rigid\" }",
        "joints = { kind = \"rigid\" }\ncontact = { kind = \"rigid\" }",
    );
    let s = Scenario::parse(&text, &root().join("scenarios/x.toml")).unwrap();
    let run = reproduce::run_case(&s, 1.5, |_| {}).unwrap();
    for r in &run.runs {
        let m = &r.metrics;
        assert_eq!((m.unloadings, m.unloaded_time), (0, 0.0), "{}: {m:?}", r.law);
        assert_eq!(m.contact_lost, m.liftoff_time, "{}", r.law);
        assert_eq!(m.force_losses, m.liftoffs, "{}", r.law);
    }
    let conv = &run.runs[1];
    let m = &conv.metrics;
    assert!(m.liftoffs >= 2 && m.max_gap > 0.0, "{m:?}");
    // the largest approach speed is an impact's, within the window
    let log = conv.log.as_ref().unwrap();
    let fastest =
        log.impacts.iter().filter(|e| e.t >= s.metrics.from).map(|e| -e.phi_dot_before).fold(0.0, f64::max);
    assert_eq!(m.return_speed_max, Some(fastest), "{:?}", log.impacts.len());
    assert!(m.return_force_peak.is_some_and(|f| f > 0.0), "{m:?}");
}

#[test]
fn a_map_varies_its_parameter_and_refuses_one_the_case_does_not_have() {
    use hfic::scenario::{MapParameter, MapSpec, ScenarioError};
    let text = std::fs::read_to_string(root().join("scenarios/exp3_cylinder.toml")).unwrap();
    let s =
        Scenario::parse(&text.replace("duration = 6.0", "duration = 2.5"), &root().join("scenarios/x.toml"))
            .unwrap();
    // a weak torque loop costs the proposed law its contact, a strong one does not (K_T map)
    let m = MapSpec {
        parameter: MapParameter::TorqueLoopGain,
        values: vec![2.0, 50.0],
        speeds: vec![1.0],
        laws: vec!["proposed".into()],
        plant: None,
        model: None,
        label: String::new(),
        link: String::new(),
        com_direction: None,
    };
    let (base, rows) = reproduce::run_map(&s, &m, &hfic::batch::Runner::default()).unwrap();
    assert_eq!(base.laws.len(), 1);
    let (weak, strong) = (&rows[0].points[0].metrics[0], &rows[1].points[0].metrics[0]);
    assert!(weak.contact_lost > 0.0 && strong.contact_lost == 0.0, "{weak:?} {strong:?}");
    let dir = std::env::temp_dir().join(format!("hfic-validity-map-{}", std::process::id()));
    let md = reproduce::write_map(&base, &m, &rows, &dir).unwrap();
    assert!(md.contains("| 2 | —, lost at × 1 |"), "{md}");
    std::fs::remove_dir_all(&dir).ok();
    // Simulation #1 has rigid joints and a rigid contact: no K_T, no pad
    let sim1 = sim1("duration = 1.0");
    for p in [MapParameter::TorqueLoopGain, MapParameter::PadStiffness] {
        match sim1.with_parameter(p, 10.0) {
            Err(ScenarioError::Invalid { key, .. }) => assert!(key.starts_with("plant."), "{key}"),
            other => panic!("{other:?}"),
        }
    }
    // and a map over it fails when the scenario is read, naming the map
    let text = std::fs::read_to_string(root().join("scenarios/sim1_circle.toml")).unwrap()
        + "\n[[maps]]\nparameter = \"pad_stiffness\"\nvalues = [1000.0]\nspeeds = [1.0]\n";
    match Scenario::parse(&text, &root().join("scenarios/x.toml")) {
        Err(e) => assert!(e.to_string().contains("maps[0]") && e.to_string().contains("compliant"), "{e}"),
        Ok(_) => panic!("accepted a pad map on a rigid contact"),
    }
}

#[test]
fn experiment_4_starts_pressed_at_its_first_desired_force() {
    // F_des(0) = 5 N on the compliant pad: the run starts with the pad carrying it (was an 8.5 N
    // spike at 0.05 s from the uncompressed pad)
    let text = std::fs::read_to_string(root().join("scenarios/exp4_force_profile.toml")).unwrap();
    let text = text.replace("duration = 8.0", "duration = 0.3").replace("from = 1.0", "from = 0.0");
    let s = Scenario::parse(&text, &root().join("scenarios/x.toml")).unwrap();
    let run = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    for r in &run.runs {
        let log = r.log.as_ref().unwrap();
        assert!((log.f_true[0] - 5.0).abs() < 1e-6, "{}: {}", r.law, log.f_true[0]);
        let worst = log.f_true.iter().map(|f| (f - 5.0).abs()).fold(0.0, f64::max);
        assert!(worst < 0.75, "{}: start transient {worst} N", r.law);
    }
}

#[test]
fn a_friction_or_observer_map_point_changes_that_plant_parameter_only() {
    use hfic::scenario::{MapParameter, ScenarioError};
    use lwr_sim::config::{ContactConfig, SensorConfig};
    let s = Scenario::load(&root().join("scenarios/exp3_cylinder.toml")).unwrap();
    // the plant's pad μ, nothing else (the controller knows no friction)
    let f = s.with_parameter(MapParameter::ContactFriction, 0.6).unwrap();
    let mut want = s.clone();
    let ContactConfig::Compliant(c) = &mut want.plant.contact else { panic!("exp3 has the pad") };
    c.mu = 0.6;
    assert_eq!(f, want);
    // the observer's gain K_O, nothing else
    let o = s.with_parameter(MapParameter::ObserverGain, 400.0).unwrap();
    let mut want = s.clone();
    let SensorConfig::Observer(x) = &mut want.plant.sensor else { panic!("exp3 has the observer") };
    x.gain = 400.0;
    assert_eq!(o, want);
    assert_eq!(
        (MapParameter::ContactFriction.key(), MapParameter::ObserverGain.key()),
        ("plant.contact.mu", "plant.sensor.gain")
    );
    // a bad value or a case without the part: a typed error naming the key
    let key = |r: Result<Scenario, ScenarioError>| match r {
        Err(ScenarioError::Invalid { key, .. }) => key,
        other => panic!("{other:?}"),
    };
    assert_eq!(key(s.with_parameter(MapParameter::ContactFriction, -0.1)), "plant.contact.mu");
    assert_eq!(key(s.with_parameter(MapParameter::ContactFriction, f64::NAN)), "plant.contact.mu");
    assert_eq!(key(s.with_parameter(MapParameter::ObserverGain, 0.0)), "plant.sensor.gain");
    let sim1 = sim1("duration = 1.0");
    assert_eq!(key(sim1.with_parameter(MapParameter::ContactFriction, 0.3)), "plant.contact");
    assert_eq!(key(sim1.with_parameter(MapParameter::ObserverGain, 100.0)), "plant.sensor");
    // in a file, the map is named
    let text = std::fs::read_to_string(root().join("scenarios/exp3_cylinder.toml")).unwrap()
        + "\n[[maps]]\nparameter = \"observer_gain\"\nvalues = [-1.0]\nspeeds = [1.0]\n";
    let e = Scenario::parse(&text, &root().join("scenarios/x.toml")).unwrap_err();
    let maps = Scenario::load(&root().join("scenarios/exp3_cylinder.toml")).unwrap().maps.len();
    assert!(
        matches!(&e, ScenarioError::Invalid { key, .. } if *key == format!("maps[{maps}].values")),
        "{e}"
    );
}

#[test]
fn a_surface_error_moves_the_controllers_surface_only() {
    use hfic::constraints::{AnySurface, Surface, SurfacePoint};
    use hfic::scenario::{MapParameter, ScenarioError};
    let s = Scenario::load(&root().join("scenarios/exp3_cylinder.toml")).unwrap();
    let b0 = s.build().unwrap();
    assert_eq!(b0.controller_surface_pose, b0.surface_pose);
    let tool = b0.plant_model.frame_id(&b0.tool).unwrap();
    let mut ws = hfic::rbd::Workspace::new(&b0.plant_model);
    let p = hfic::rbd::frame_placement(&b0.plant_model, &mut ws, &b0.q0, tool).unwrap().translation;
    let phi = |surface: &dyn Surface| {
        let mut sp = SurfacePoint::default();
        surface.query(&p, &mut sp).unwrap();
        sp.phi
    };
    let phi0 = phi(&*s.make_surface(&b0).unwrap());
    // a registration error: the controller's cylinder 2 mm further out, the plant's unchanged
    let x = s.with_parameter(MapParameter::SurfaceOffset, 0.002).unwrap();
    assert_eq!(x.model.controller_surface_offset, 0.002);
    let b = x.build().unwrap();
    assert_eq!(b.surface_pose, b0.surface_pose);
    assert_eq!(phi(&*x.make_surface(&b).unwrap()), phi0);
    let off = phi(&*x.make_controller_surface(&b).unwrap());
    assert!((off - (phi0 - 0.002)).abs() < 1e-12, "{off} {phi0}");
    // a radius error: the controller's cylinder r × 1.25 touching the plant's at the tool
    let y = s.with_parameter(MapParameter::SurfaceRadiusScale, 1.25).unwrap();
    let b = y.build().unwrap();
    assert_eq!(b.surface_pose, b0.surface_pose);
    match y.surface_shape(&b).unwrap() {
        AnySurface::Cylinder(c) => assert_eq!(c.radius(), 0.15),
        other => panic!("{other:?}"),
    }
    assert!((phi(&*y.make_controller_surface(&b).unwrap()) - phi0).abs() < 1e-12);
    // bad values: typed errors naming the key
    let key = |r: Result<Scenario, ScenarioError>| match r {
        Err(ScenarioError::Invalid { key, .. }) => key,
        other => panic!("{other:?}"),
    };
    assert_eq!(
        key(s.with_parameter(MapParameter::SurfaceOffset, f64::NAN)),
        "model.controller_surface_offset"
    );
    assert_eq!(
        key(s.with_parameter(MapParameter::SurfaceRadiusScale, 0.0)),
        "model.controller_surface_radius_scale"
    );
    let text = std::fs::read_to_string(root().join("scenarios/sim1_circle.toml")).unwrap();
    let text = text.replace("[model]\n", "[model]\ncontroller_surface_radius_scale = 1.1\n");
    let e = Scenario::parse(&text, &root().join("scenarios/x.toml")).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { key, .. } if key == "model.controller_surface_radius_scale"),
        "{e}"
    );
}

#[test]
fn a_link_error_changes_that_link_of_the_controllers_model_only() {
    use hfic::scenario::{MapParameter, MapSpec, ScenarioError};
    let s = Scenario::load(&root().join("scenarios/exp3_cylinder.toml")).unwrap();
    let tool_map = s.maps.iter().find(|m| m.parameter == MapParameter::LinkMass && m.link == "lwr_tool_link");
    let tool_map = tool_map.expect("exp3_cylinder maps the tool's mass").clone();
    let b0 = s.build().unwrap();
    // a controller that ignores the 0.3 kg tool: its model 0.3 kg lighter, the plant's unchanged
    let x = s.with_map_value(&tool_map, 0.0).unwrap();
    let b = x.build().unwrap();
    assert!((b0.controller_model.total_mass() - b.controller_model.total_mass() - 0.3).abs() < 1e-12);
    assert_eq!(b.plant_model.total_mass(), b0.plant_model.total_mass());
    let mut ws = hfic::rbd::Workspace::new(&b.controller_model);
    let g = hfic::rbd::generalized_gravity(&b.controller_model, &mut ws, &b.q0).unwrap().clone();
    let mut ws0 = hfic::rbd::Workspace::new(&b0.controller_model);
    let g0 = hfic::rbd::generalized_gravity(&b0.controller_model, &mut ws0, &b.q0).unwrap();
    assert!((&g - g0).norm() > 0.05, "the tool's weight is missing from g(q)");
    // a CoM map moves the CoM along its direction (normalised), replacing the case's entry
    let com = MapSpec {
        parameter: MapParameter::LinkComOffset,
        link: "lwr_link_4".into(),
        com_direction: Some([0.0, 2.0, 0.0]),
        ..tool_map.clone()
    };
    let y = s.with_map_value(&com, 0.01).unwrap();
    let e = &y.model.controller_link_errors;
    assert_eq!((e.len(), e[0].link.as_str(), e[0].com_offset), (1, "lwr_link_4", [0.0, 0.01, 0.0]));
    let b = y.build().unwrap();
    let c = |m: &hfic::rbd::Model| m.link_inertia("lwr_link_4").unwrap().com();
    assert!(
        (c(&b.controller_model) - c(&b0.controller_model) - nalgebra::Vector3::new(0.0, 0.01, 0.0)).norm()
            < 1e-15
    );
    assert!(com.axis_label().contains("lwr_link_4"), "{}", com.axis_label());
    // errors name the key, the link and the cause
    let key = |r: Result<Scenario, ScenarioError>| match r {
        Err(ScenarioError::Invalid { key, why, .. }) => format!("{key}: {why}"),
        other => panic!("{other:?}"),
    };
    assert!(key(s.with_map_value(&tool_map, -1.0)).starts_with("model.controller_link_errors.mass_scale"));
    assert!(key(s.with_parameter(MapParameter::LinkMass, 1.0)).contains("needs the map's `link`"));
    let unknown = MapSpec { link: "lwr_link_9".into(), ..tool_map.clone() };
    let why = key(s.with_map_value(&unknown, 2.0).unwrap().build().map(|_| s.clone()));
    assert!(why.starts_with("model.controller_link_errors[0]") && why.contains("lwr_link_9"), "{why}");
    assert!(why.contains("lwr_tool_link"), "the error lists the links: {why}");
    let text = std::fs::read_to_string(root().join("scenarios/exp3_cylinder.toml")).unwrap();
    let n = s.maps.len();
    for (extra, want) in [
        ("parameter = \"link_mass\"\nvalues = [1.0]\nspeeds = [1.0]\n", format!("maps[{n}].link")),
        (
            "parameter = \"observer_gain\"\nlink = \"lwr_link_2\"\nvalues = [100.0]\nspeeds = [1.0]\n",
            format!("maps[{n}].link"),
        ),
        (
            "parameter = \"link_com_offset\"\nlink = \"lwr_link_2\"\ncom_direction = [0.0, 0.0, 0.0]\nvalues = [0.01]\nspeeds = [1.0]\n",
            format!("maps[{n}].com_direction"),
        ),
    ] {
        let e = Scenario::parse(&format!("{text}\n[[maps]]\n{extra}"), &root().join("scenarios/x.toml"))
            .unwrap_err();
        assert!(matches!(&e, ScenarioError::Invalid { key, .. } if *key == want), "{extra}: {e}");
    }
    let bad = text.replace(
        "[model]\n",
        "[model]\ncontroller_link_errors = [{ link = \"lwr_link_2\", mass_scale = 1.1 }, { link = \"lwr_link_2\" }]\n",
    );
    assert_ne!(bad, text);
    let e = Scenario::parse(&bad, &root().join("scenarios/x.toml")).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { key, .. } if key == "model.controller_link_errors[1].link"),
        "{e}"
    );
}
