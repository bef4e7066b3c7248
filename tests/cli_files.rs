//! The files the `hfic` tool reads and writes, as an adversarial user meets them: every input
//! read bounded (devices refused before a byte is read), every output written whole or not at
//! all, never into a folder the tool did not write, and every error one line naming the file.

use std::path::Path;
use std::process::Output;

mod common;

use common::{hfic, repo, user_folder as folder};

/// The error line of a failed command (exit 1, one line on stderr, no panic).
fn error_line(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "stdout {} stderr {err}", String::from_utf8_lossy(&o.stdout));
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line: {err}");
    lines[0].to_owned()
}

#[test]
fn devices_and_folders_as_inputs_are_refused_by_name() {
    let dir = folder("devices");
    let inputs = r#"{"ticks": []}"#;
    std::fs::write(dir.join("inputs.json"), inputs).unwrap();
    for args in [
        vec!["run", "/dev/zero"],
        vec!["tick", "scenario.toml", "--law", "proposed", "--inputs", "/dev/urandom"],
        vec![
            "dump",
            "--urdf",
            "lwr4plus.urdf",
            "--states",
            "/dev/zero",
            "--tip",
            "lwr_tool_tip",
            "--out",
            "x.json",
        ],
        vec!["run", "."],
    ] {
        let line = error_line(&hfic(&dir, &args));
        assert!(line.contains("not a regular"), "{args:?}: {line}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_toml_error_is_one_short_line_with_its_position() {
    let dir = folder("toml");
    // one deeply nested line: the parser's own message would quote all of it
    let deep = format!("name = \"x\"\nduration = {}1{}\n", "[".repeat(100_000), "]".repeat(100_000));
    std::fs::write(dir.join("deep.toml"), deep).unwrap();
    let line = error_line(&hfic(&dir, &["run", "deep.toml"]));
    assert!(line.starts_with("hfic run: error: deep.toml: line 2, column "), "{line}");
    assert!(line.len() < 400, "{} characters", line.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tick_checks_the_speed_factor_like_a_scenario() {
    let dir = folder("speed");
    for (speed, why) in
        [("-1", "must be positive"), ("0", "must be positive"), ("1e300", "exceeds the limit 100")]
    {
        std::fs::write(dir.join("in.json"), format!(r#"{{"speed": {speed}, "ticks": []}}"#)).unwrap();
        let line =
            error_line(&hfic(&dir, &["tick", "scenario.toml", "--law", "proposed", "--inputs", "in.json"]));
        assert!(line.contains("in.json: key `speed`") && line.contains(why), "{speed}: {line}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn only_that_selects_nothing_is_an_error_and_keeps_the_results() {
    let dir = folder("only");
    let o = hfic(&dir, &["run", "scenario.toml", "--quiet", "--out", "res"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let before = std::fs::read(dir.join("res/sim1_circle/report.md")).unwrap();
    for only in ["", " , "] {
        let line =
            error_line(&hfic(&dir, &["reproduce", "--only", only, "--out", "res/sim1_circle", "--quiet"]));
        assert!(line.contains("--only names no case") && line.contains("sim1_circle"), "{line}");
    }
    assert_eq!(std::fs::read(dir.join("res/sim1_circle/report.md")).unwrap(), before);
    // a name no built-in case has names the built-in scenarios, not a temporary folder
    let line = error_line(&hfic(&dir, &["reproduce", "--only", "nope", "--quiet"]));
    assert!(line.contains("among the built-in scenarios") && !line.contains(".tmp-"), "{line}");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.contains(".tmp-")), "temporaries left: {names:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn temporaries_of_killed_runs_are_removed_by_the_next_run() {
    let dir = folder("stale");
    // what a killed `hfic run --out res` leaves: `.sim1_circle.tmp-<pid>/` beside the target
    // (a pid above the kernel's pid_max never runs)
    let stale = dir.join("res/.sim1_circle.tmp-4194305");
    std::fs::create_dir_all(stale.join("inputs")).unwrap();
    std::fs::write(stale.join("report.md"), "half").unwrap();
    let o = hfic(&dir, &["run", "scenario.toml", "--quiet", "--out", "res"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    if Path::new("/proc/self").exists() {
        assert!(!stale.exists(), "the dead run's temporary is gone");
    }
    let names: Vec<String> = std::fs::read_dir(dir.join("res"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["sim1_circle".to_string()]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn conformance_never_writes_into_a_folder_it_did_not_write() {
    let dir = folder("conformance");
    std::fs::create_dir_all(dir.join("mine")).unwrap();
    std::fs::write(dir.join("mine/report.md"), "my notes").unwrap();
    let root = repo().display().to_string();
    let line = error_line(&hfic(&dir, &["conformance", "--root", &root, "--out", "mine"]));
    assert!(line.contains("mine") && line.contains("did not write"), "{line}");
    assert_eq!(std::fs::read_to_string(dir.join("mine/report.md")).unwrap(), "my notes");
    // into a fresh folder, and again over its own
    for _ in 0..2 {
        let o = hfic(&dir, &["conformance", "--root", &root, "--out", "conf"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(std::fs::read_to_string(dir.join("conf/report.md")).unwrap().contains("Pinocchio"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn single_file_outputs_are_whole_or_absent() {
    let dir = folder("atomic");
    std::fs::write(dir.join("in.json"), r#"{"ticks": []}"#).unwrap();
    // a folder that does not exist: the error names the output, no temporary is left
    let out = "nosuchfolder/out.json";
    let line = error_line(&hfic(
        &dir,
        &["tick", "scenario.toml", "--law", "proposed", "--inputs", "in.json", "--out", out],
    ));
    assert!(line.contains("cannot write nosuchfolder/out.json") && !line.contains(".tmp-"), "{line}");
    let o = hfic(
        &dir,
        &["tick", "scenario.toml", "--law", "proposed", "--inputs", "in.json", "--out", "out.json"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out.json")).unwrap()).unwrap();
    assert_eq!(doc["law"], "proposed");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.contains(".tmp-")), "temporaries left: {names:?}");
    // init: complete or refused, never half
    let o = hfic(&dir, &["init", "w"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(dir.join("w"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, vec!["models".to_string(), "scenarios".to_string()]);
    let line = error_line(&hfic(&dir, &["init", "w"]));
    assert!(line.contains("exists"), "{line}");
    std::fs::remove_dir_all(&dir).unwrap();
}
