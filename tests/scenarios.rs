//! Scenario files: every shipped one loads and builds; errors name the key; a short case runs
//! end to end (simulator, metrics, CSV, figures).

use std::path::Path;

use hfic::reproduce;
use hfic::scenario::{Scenario, ScenarioError};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_scenarios_load_and_build() {
    let mut files = reproduce::scenario_files(&root().join("scenarios")).unwrap();
    assert!(files.len() >= 5, "{files:?}");
    files.extend(reproduce::scenario_files(&root().join("scenarios/examples")).unwrap());
    for f in files {
        let s = Scenario::load(&f).unwrap_or_else(|e| panic!("{e}"));
        let b = s.build().unwrap_or_else(|e| panic!("{e}"));
        for l in &s.laws {
            s.make_controller(&b, l, 1.0).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        }
    }
}

fn base() -> String {
    std::fs::read_to_string(root().join("scenarios/sim1_circle.toml")).unwrap()
}

#[test]
fn errors_name_the_key() {
    let cases = [
        (base().replace("duration = 4.0", "duration = 4.0\nspeeed = 2"), "speeed"),
        (base().replace("duration = 4.0\n", ""), "duration"),
        (base().replace("duration = 4.0", "duration = -1.0"), "duration"),
        (base().replace("kind = \"plane\"", "kind = \"torus\""), "torus"),
        (
            base().replace(
                "gains = \"paper_simulation\"\n\n[[laws]]\nname = \"proposed, q̇",
                "gains = \"paper_simulashun\"\n\n[[laws]]\nname = \"proposed, q̇",
            ),
            "laws[0].gains",
        ),
        (
            base().replace("joints = { kind = \"rigid\" }", "joints = { kind = \"rigid\", stiff = 1 }"),
            "stiff",
        ),
    ];
    for (text, key) in cases {
        let e = Scenario::parse(&text, &root().join("scenarios/test.toml")).unwrap_err();
        assert!(e.to_string().contains(key), "expected the message to name `{key}`: {e}");
    }
    // q0 of the wrong length is found when the model is known
    let s = Scenario::parse(
        &base().replace("q0 = [0.1, -0.51, 0.1, 1.49, 0.0, -1.14, 0.0]", "q0 = [0.1, 0.2]"),
        &root().join("scenarios/t.toml"),
    )
    .unwrap();
    assert!(matches!(s.build().unwrap_err(), ScenarioError::Invalid { ref key, .. } if key == "q0"));
}

#[test]
fn a_short_case_runs_end_to_end() {
    let s = Scenario::parse(
        &base().replace("duration = 4.0", "duration = 0.6"),
        &root().join("scenarios/short.toml"),
    )
    .unwrap();
    let run = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    assert_eq!(run.runs.len(), 4);
    for r in &run.runs {
        assert!(r.error.is_none(), "{}: {:?}", r.law, r.error);
        assert!(r.metrics.force_max.is_finite());
    }
    // the proposed law tracks F_des far better than the conventional one (Simulation #1)
    let (prop, conv) = (&run.runs[0].metrics, &run.runs[2].metrics);
    assert!(prop.force_max < 0.01 * 10.0 && conv.force_max > 10.0 * prop.force_max, "{prop:?} {conv:?}");
    let dir = std::env::temp_dir().join(format!("hfic-repro-{}", std::process::id()));
    let md = reproduce::write_case(&run, &dir).unwrap();
    assert!(md.contains("| proposed |"));
    for f in [
        "sim1_circle_force.png",
        "sim1_circle_motion.svg",
        "sim1_circle_path.png",
        "sim1_circle_0_proposed.csv",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_same_scenario_gives_a_bit_identical_log() {
    let text = std::fs::read_to_string(root().join("scenarios/exp1_eight.toml"))
        .unwrap()
        .replace("duration = 6.0", "duration = 0.3")
        // metrics.from must lie inside the run
        .replace("from = 1.0", "from = 0.0");
    let s = Scenario::parse(&text, &root().join("scenarios/exp1_short.toml")).unwrap();
    let a = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    let b = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    for (x, y) in a.runs.iter().zip(&b.runs) {
        let (lx, ly) = (x.log.as_ref().unwrap(), y.log.as_ref().unwrap());
        assert!(lx.len() == 300 && lx.bits() == ly.bits(), "{}: logs differ", x.law);
    }
}

#[test]
fn a_case_runs_on_another_arm() {
    // the Panda (fingers locked) on a plane, proposed and conventional laws, rigid joints
    let text = r#"
name = "panda_plane"
duration = 0.5
q0 = [0.1, 0.3, 0.1, -2.0, 0.1, 2.2, 0.5]
[model]
urdf = "../tests/data/panda.urdf"
tool_frame = "panda_hand_tcp"
mimic_as_independent = true
locked = [{ name = "panda_finger_joint1", value = 0.0 }, { name = "panda_finger_joint2", value = 0.0 }]
null_joints = ["panda_joint3"]
[surface]
kind = "plane"
[reference]
force = { kind = "constant", value = 5.0 }
[reference.trajectory]
path = { kind = "circle", center = [-0.05, 0.0], radius = 0.05 }
timing = { kind = "cruise", t0 = 0.1, ramp = 0.3, rate = 3.0 }
[[laws]]
name = "proposed"
kind = "hybrid"
[[laws]]
name = "conventional"
kind = "conventional"
[plant]
joints = { kind = "rigid" }
contact = { kind = "rigid" }
[metrics]
from = 0.1
"#;
    let s = Scenario::parse(text, &root().join("scenarios/panda.toml")).unwrap();
    let run = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    let (p, c) = (&run.runs[0].metrics, &run.runs[1].metrics);
    assert!(
        run.runs.iter().all(|r| r.error.is_none()),
        "{:?}",
        run.runs.iter().map(|r| &r.error).collect::<Vec<_>>()
    );
    assert!(p.force_max < 0.05 && c.force_max > p.force_max, "{p:?} {c:?}");
}

/// The logged eq. 19 terms add up to the logged F_Φ^ctrl, the velocity term is what the
/// ablation drops, and the conventional law has only F_des and its force feedback.
#[test]
fn logged_force_terms_add_up_and_name_the_ablation() {
    let s = Scenario::parse(
        &base().replace("duration = 4.0", "duration = 2.0"),
        &root().join("scenarios/terms.toml"),
    )
    .unwrap();
    let case = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    let log_of = |name: &str| {
        let run = case.runs.iter().find(|r| r.law == name).unwrap_or_else(|| panic!("no law {name}"));
        run.log.as_ref().unwrap_or_else(|| panic!("{name}: {:?}", run.error))
    };
    for name in ["proposed", "proposed, q̇ = 0 in eq. 19", "conventional", "conventional + PI"] {
        let log = log_of(name);
        for k in 0..log.len() {
            let sum = log.f_des[k] + log.f_phi_terms[k].iter().sum::<f64>();
            assert!((sum - log.f_phi_ctrl[k]).abs() < 1e-9 * (1.0 + sum.abs()), "{name} at tick {k}");
        }
    }
    let max_abs =
        |log: &hfic::lwr_sim::Log, i: usize| log.f_phi_terms.iter().map(|t| t[i].abs()).fold(0.0, f64::max);
    // 2 s of the circle: a velocity term of ≈ 0.7 N (measured); the ablation drops exactly it
    assert!(max_abs(log_of("proposed"), 2) > 0.1);
    assert_eq!(max_abs(log_of("proposed, q̇ = 0 in eq. 19"), 2), 0.0);
    assert!(max_abs(log_of("proposed, q̇ = 0 in eq. 19"), 0) > 0.1, "the coupling term stays");
    for i in 0..3 {
        assert_eq!(max_abs(log_of("conventional"), i), 0.0, "conventional: term {i}");
    }
    assert!(max_abs(log_of("conventional + PI"), 3) > 0.0);
}

#[test]
fn paths_in_a_scenario_are_relative_to_its_file() {
    // a scenario and its URDF copied into a folder outside the repository
    let dir = std::env::temp_dir().join(format!("hfic-relative-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    std::fs::copy(root().join("models/lwr4plus.urdf"), dir.join("robots/arm.urdf")).unwrap();
    let text = base().replace("urdf = \"../models/lwr4plus.urdf\"", "urdf = \"robots/arm.urdf\"");
    std::fs::write(dir.join("case.toml"), &text).unwrap();
    let s = Scenario::load(&dir.join("case.toml")).unwrap();
    assert_eq!(s.resolve(&s.model.urdf), dir.join("robots/arm.urdf"));
    s.build().unwrap();
    // the same text without a file resolves against the working directory (the repo root
    // here), where there is no robots/arm.urdf: the error names the resolved file
    let e = Scenario::from_toml(&text, "text").unwrap().build().unwrap_err().to_string();
    assert!(e.contains("robots/arm.urdf"), "{e}");
    // absolute paths are kept
    let abs = dir.join("robots/arm.urdf");
    let s = Scenario::from_toml(
        &base().replace(
            "urdf = \"../models/lwr4plus.urdf\"",
            &format!("urdf = {:?}", abs.display().to_string()),
        ),
        "abs",
    )
    .unwrap();
    assert_eq!(s.resolve(&s.model.urdf), abs);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tool_start_puts_every_surface_under_the_tool_with_zero_error() {
    use hfic::constraints::{SurfacePoint, desired_tool_rotation, orientation_error};
    use hfic::rbd::Workspace;
    let surfaces = [
        "kind = \"plane\"",
        "kind = \"cylinder\"\nradius = 0.2\nhalf_height = 0.5",
        "kind = \"sphere\"\nradius = 0.3",
    ];
    for surface in surfaces {
        let text = base().replace("kind = \"plane\"\nplacement = \"tool_start\"", surface);
        assert_ne!(text, base(), "the base scenario changed: update this test");
        let s = Scenario::parse(&text, &root().join("scenarios/tool_start.toml")).unwrap();
        let b = s.build().unwrap();
        let m = &b.plant_model;
        let x = hfic::rbd::frame_placement(m, &mut Workspace::new(m), &b.q0, m.frame_id(&b.tool).unwrap())
            .unwrap();
        let mut sp = SurfacePoint::default();
        s.make_surface(&b).unwrap().query(&x.translation, &mut sp).unwrap();
        let r_des = desired_tool_rotation(&sp.normal, &sp.tangent_u, &sp.tangent_v, s.reference.yaw);
        let e = orientation_error(&x.rotation, &r_des).norm();
        assert!(sp.phi.abs() < 1e-12, "{surface}: Φ = {}", sp.phi);
        assert!(sp.uv.norm() < 1e-12, "{surface}: (u, v) = {:?}", sp.uv);
        assert!(e < 1e-9, "{surface}: orientation error {e} rad at the start");
    }
}

#[test]
fn a_rigid_contact_run_starts_with_the_force_of_the_first_command() {
    // Simulation #1 (rigid joints, rigid contact), every law, the first 50 ms: the first
    // measurement is taken under the first command (not under τ = 0, which put the arm's
    // weight, ≈ 40 N, on the plane), so every law starts at F_des and stays in contact
    let text = base().replace("duration = 4.0", "duration = 0.05").replace("from = 0.2", "from = 0.0");
    let s = Scenario::parse(&text, &root().join("scenarios/start.toml")).unwrap();
    let run = reproduce::run_case(&s, 1.0, |_| {}).unwrap();
    for r in &run.runs {
        let log = r.log.as_ref().unwrap();
        assert!((log.f_true[0] - 10.0).abs() < 1e-6, "{}: first force {} N", r.law, log.f_true[0]);
        assert!(log.in_contact.iter().all(|c| *c), "{}: lost contact at the start", r.law);
        let worst = log.f_true.iter().map(|f| (f - 10.0).abs()).fold(0.0, f64::max);
        assert!(worst < 0.5, "{}: start-up transient of {worst} N", r.law);
    }
}
