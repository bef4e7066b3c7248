//! The checks that refuse a run, each with its typed error; the `[robot]` table's validation; the
//! observer's force estimate from τ_J with and without gravity; the log's column names. No robot
//! is needed (the closed loop against franka-sim is scripts/franka_sim/closed_loop.sh).

use std::path::{Path, PathBuf};

use hfic_franka::checks::{self, check_models, check_start_limits, check_start_reach, load_robot_model};
use hfic_franka::estimator::ForceEstimator;
use hfic_franka::{RobotError, run};
use hfic_repro::scenario::{Scenario, ScenarioError, TauJContent};
use nalgebra::DVector;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scenario(name: &str) -> Scenario {
    Scenario::load(&root().join("scenarios/robot").join(name)).unwrap()
}

fn fr3_urdf() -> String {
    std::fs::read_to_string(root().join("models/fr3.urdf")).unwrap()
}

#[test]
fn the_robots_own_urdf_matches_the_scenarios_model() {
    let s = scenario("fr3_plane.toml");
    let built = s.build().unwrap();
    let robot = load_robot_model(&s, &fr3_urdf()).unwrap();
    check_models(&s.model.urdf, &built.plant_model, &robot).unwrap();
    // the law runs on the robot's model with the scenario's tool frame and armature
    let rb = checks::robot_built(&s, &built, robot).unwrap();
    assert!(rb.controller_model.frame_id(&rb.tool).is_ok());
    assert_eq!(rb.controller_model.armature().as_slice(), s.model.armature.as_ref().unwrap().as_slice());
}

#[test]
fn a_different_robot_is_refused_naming_joint_and_quantity() {
    let s = scenario("fr3_plane.toml");
    let built = s.build().unwrap();
    let cases = [
        // joint 4's upper limit
        (r#"upper="-0.1458""#, r#"upper="-0.2""#, "joint 3 (`joint4`): upper position limit"),
        // link 3's mass
        (r#"<mass value="2.2449013699"/>"#, r#"<mass value="2.5"/>"#, "joint 2 (`joint3`): body mass"),
        // joint 2's placement
        (
            r#"<origin rpy="1.570796326794897 0 0" xyz="0 -0.316 0"/>"#,
            r#"<origin rpy="1.570796326794897 0 0" xyz="0 -0.3 0"/>"#,
            "placement",
        ),
    ];
    for (from, to, what) in cases {
        let urdf = fr3_urdf();
        assert!(urdf.contains(from), "{from}");
        let robot = load_robot_model(&s, &urdf.replacen(from, to, 1)).unwrap();
        let e = check_models(&s.model.urdf, &built.plant_model, &robot).unwrap_err();
        let RobotError::ModelMismatch { what: w, .. } = &e else { panic!("{e}") };
        assert!(w.contains(what), "{w} should name {what}");
        assert!(e.to_string().contains("is not the robot's"), "{e}");
    }
    // not a URDF at all
    let e = load_robot_model(&s, "<robot").unwrap_err();
    assert!(matches!(e, RobotError::RobotModel(_)), "{e}");
}

#[test]
fn a_start_pose_outside_the_limits_is_refused() {
    let s = scenario("fr3_plane.toml");
    let built = s.build().unwrap();
    check_start_limits(&built.plant_model, &built.q0, 0.05).unwrap();
    let mut q = built.q0.clone();
    q[3] = -0.12; // joint4's upper limit is -0.1458 rad
    let e = check_start_limits(&built.plant_model, &q, 0.05).unwrap_err();
    let RobotError::StartOutOfLimits { index, joint, .. } = &e else { panic!("{e}") };
    assert_eq!((*index, joint.as_str()), (3, "joint4"));
    assert!(e.to_string().contains("robot.limit_margin"), "{e}");
    // inside the limits but within the margin
    let mut q = built.q0.clone();
    q[3] = -0.16;
    assert!(check_start_limits(&built.plant_model, &q, 0.05).is_err());
}

#[test]
fn a_start_pose_out_of_reach_of_the_surface_is_refused() {
    for name in ["fr3_plane.toml", "fr3_cylinder.toml"] {
        let s = scenario(name);
        let built = s.build().unwrap();
        let surface = s.make_surface(&built).unwrap();
        let phi = check_start_reach(&built.plant_model, &built.tool, &*surface, &built.q0, 0.05).unwrap();
        // the scenarios start 1 cm above the surface
        assert!((phi - 0.0102).abs() < 2e-4, "{name}: Φ(q0) = {phi}");
        let e = check_start_reach(&built.plant_model, &built.tool, &*surface, &built.q0, 0.005).unwrap_err();
        assert!(matches!(e, RobotError::StartOutOfReach { .. }), "{e}");
        // the tool pushed into the surface: joint 2 forward lowers it
        let mut q = built.q0.clone();
        q[1] += 0.1;
        let e = check_start_reach(&built.plant_model, &built.tool, &*surface, &q, 0.05).unwrap_err();
        let RobotError::StartOutOfReach { distance, .. } = e else { panic!("{e}") };
        assert!(distance < 0.0);
    }
}

fn with_robot(robot: &str) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(root().join("scenarios/robot/fr3_plane.toml")).unwrap();
    let cut = text.find("[robot]").unwrap();
    Scenario::parse(&format!("{}{robot}", &text[..cut]), &root().join("scenarios/robot/x.toml"))
}

#[test]
fn the_robot_table_is_validated_naming_the_key() {
    with_robot("[robot]\nkind = \"franka\"\naddress = \"172.16.0.2\"\n").unwrap();
    let invalid = [
        ("address = \"\"", "robot.address"),
        ("address = \"a b\"", "robot.address"),
        ("address = \"h\"\nobserver_gain = 0.0", "robot.observer_gain"),
        ("address = \"h\"\ntorque_rate_limit = 2000.0", "robot.torque_rate_limit"),
        ("address = \"h\"\nmove_speed = -1.0", "robot.move_speed"),
        ("address = \"h\"\nlimit_margin = -0.1", "robot.limit_margin"),
        ("address = \"h\"\nmax_approach = 1.0", "robot.max_approach"),
        ("address = \"h\"\nmax_gap = 0.0", "robot.max_gap"),
    ];
    for (body, key) in invalid {
        let e = with_robot(&format!("[robot]\nkind = \"franka\"\n{body}\n")).unwrap_err();
        let k = match &e {
            ScenarioError::Invalid { key, .. } | ScenarioError::TooLarge { key, .. } => key.clone(),
            e => panic!("{body}: {e}"),
        };
        assert_eq!(k, key, "{e}");
    }
    // an unknown kind, an unknown key, a bad τ_J content: parse errors naming them
    for (body, word) in [
        ("kind = \"ur5\"\naddress = \"h\"", "ur5"),
        ("kind = \"franka\"\naddress = \"h\"\nspeed = 1.0", "speed"),
        ("kind = \"franka\"\naddress = \"h\"\ntau_j = \"maybe\"", "maybe"),
    ] {
        let e = with_robot(&format!("[robot]\n{body}\n")).unwrap_err();
        assert!(matches!(e, ScenarioError::Parse { .. }) && e.to_string().contains(word), "{e}");
    }
}

#[test]
fn a_scenario_without_robot_or_law_is_refused() {
    let s = with_robot("").unwrap();
    assert!(matches!(run::robot_spec(&s), Err(RobotError::NoRobot { .. })));
    let s = scenario("fr3_plane.toml");
    assert_eq!(run::select_law(&s, None).unwrap().name, "proposed");
    let e = run::select_law(&s, Some("pid")).unwrap_err();
    assert!(e.to_string().contains("proposed, conventional"), "{e}");
}

/// At rest in contact, pressing F: τ_J = g − J_Φᵀ F (τ^ext = J_Φᵀ F, eq. 2 with the outward J_Φ),
/// or −J_Φᵀ F when τ_J excludes gravity; the observer's F̂_Φ converges to F either way.
#[test]
fn the_observer_estimates_the_pressing_force_from_tau_j() {
    let s = scenario("fr3_plane.toml");
    let built = s.build().unwrap();
    let m = built.plant_model.clone();
    let q = built.q0.clone();
    let qd = DVector::zeros(7);
    let mut ws = rbd::Workspace::new(&m);
    let g = rbd::generalized_gravity(&m, &mut ws, &q).unwrap().clone();
    let j = rbd::frame_jacobian(&m, &mut ws, &q, m.frame_id(&built.tool).unwrap()).unwrap().clone();
    let f = 10.0;
    // the plane's normal is world z: J_Φ = row 2 of J_p
    let jt_f: Vec<f64> = (0..7).map(|i| j[(2, i)] * f).collect();
    for content in [TauJContent::WithGravity, TauJContent::WithoutGravity] {
        let mut est = ForceEstimator::new(
            m.clone(),
            &built.tool,
            s.make_surface(&built).unwrap(),
            100.0,
            1e-3,
            content,
        )
        .unwrap();
        let tau_j: Vec<f64> = (0..7)
            .map(|i| match content {
                TauJContent::WithGravity => g[i] - jt_f[i],
                TauJContent::WithoutGravity => -jt_f[i],
            })
            .collect();
        let mut last = 0.0;
        for _ in 0..300 {
            last = est.update(&q, &qd, &tau_j, 1e-3).unwrap().f_phi;
        }
        assert!((last - f).abs() < 1e-6, "{content:?}: F̂ = {last}");
    }
}

#[test]
fn the_log_uses_the_simulators_column_names_and_units() {
    let ours = hfic_franka::log::headers();
    let robot_only = ["f_true", "f_tangential", "in_contact", "torque_saturated", "velocity_exceeded"];
    for c in lwr_sim::COLUMNS.iter().filter(|c| !robot_only.contains(&c.name)) {
        for h in c.headers(7) {
            assert!(ours.contains(&h), "{h} missing from the robot log");
        }
    }
}

#[test]
fn the_robot_armature_is_validated_naming_the_key() {
    let text = std::fs::read_to_string(root().join("scenarios/robot/fr3_plane.toml")).unwrap();
    let path = root().join("scenarios/robot/x.toml");
    let good = "armature = [0.195, 0.195, 0.195, 0.195, 0.074, 0.074, 0.074]";
    assert!(text.contains(good));
    for (bad, key) in [
        ("armature = [0.1, 0.1]", "model.armature"),
        ("armature = [0.195, 0.195, 0.195, 0.195, 0.074, 0.074, -1.0]", "model.armature[6]"),
        (
            "armature = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\ncontroller_armature = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]",
            "model.armature",
        ),
    ] {
        let e = Scenario::parse(&text.replacen(good, bad, 1), &path).unwrap_err();
        let ScenarioError::Invalid { key: k, .. } = &e else { panic!("{e}") };
        assert_eq!(k, key, "{e}");
    }
    // the robot run refuses a controller-only armature
    let s = Scenario::parse(
        &text.replacen(good, "controller_armature = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]", 1),
        &path,
    )
    .unwrap();
    let built = s.build().unwrap();
    let robot = load_robot_model(&s, &fr3_urdf()).unwrap();
    let e = checks::robot_built(&s, &built, robot).unwrap_err();
    assert!(matches!(e, RobotError::Unsupported { .. }), "{e}");
}
