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
    let files = reproduce::scenario_files(&root().join("scenarios")).unwrap();
    assert!(files.len() >= 5, "{files:?}");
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
            base().replace("joints = { model = \"rigid\" }", "joints = { model = \"rigid\", stiff = 1 }"),
            "stiff",
        ),
    ];
    for (text, key) in cases {
        let e = Scenario::from_toml(&text, "test.toml").unwrap_err();
        assert!(e.to_string().contains(key), "expected the message to name `{key}`: {e}");
    }
    // q0 of the wrong length is found when the model is known
    let s = Scenario::from_toml(
        &base().replace("q0 = [0.1, -0.51, 0.1, 1.49, 0.0, -1.14, 0.0]", "q0 = [0.1, 0.2]"),
        "t",
    )
    .unwrap();
    assert!(matches!(s.build().unwrap_err(), ScenarioError::Invalid { ref key, .. } if key == "q0"));
}

#[test]
fn a_short_case_runs_end_to_end() {
    let s = Scenario::from_toml(&base().replace("duration = 4.0", "duration = 0.6"), "short.toml").unwrap();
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
