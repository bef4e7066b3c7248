//! A loop over the C API (scenario → controller → simulator: sense → step → apply → record →
//! integrate → write_log) writes the CSV `hfic run` writes for the same scenario and law, byte
//! for byte: the rigid contact with the true force (sim1_circle), the momentum observer
//! (τ_ext, exp1_eight) and the F/T sensor (f_tool, exp2_arc, with the PI of eq. 20).

use super::*;

/// The CSV of `law` run through the C API on `text` (read as if from `path`).
/// Returns whether τ_ext and the tool force were measured at some tick.
fn c_run(text: &str, path: &std::path::Path, law: &str, out: &std::path::Path) -> (bool, bool) {
    let s = scenario_from(text, path);
    let ctrl = controller(s, law);
    let mut sim = std::ptr::null_mut();
    unsafe {
        ok(hfic_simulator_create(s, ctrl, &mut sim));
        let n = hfic_simulator_nv(sim);
        let mut buf = Buffers::new(n);
        let mut measured = (false, false);
        for _ in 0..hfic_simulator_ticks(sim) {
            buf.sense_and_step(sim, ctrl);
            measured.0 |= buf.sensed.has_tau_ext;
            measured.1 |= buf.sensed.has_f_tool;
            ok(hfic_simulator_apply(sim, buf.tau.as_ptr(), n));
            ok(hfic_simulator_record(sim, ctrl));
            ok(hfic_simulator_integrate(sim));
        }
        let p = c(out.to_str().expect("UTF-8"));
        ok(hfic_simulator_write_log(sim, p.as_ptr()));
        hfic_simulator_destroy(sim);
        hfic_controller_destroy(ctrl);
        hfic_scenario_destroy(s);
        measured
    }
}

/// The CSV `hfic run` writes for `law` (its `run_case`, then `Log::write_csv`).
fn rust_run(text: &str, path: &std::path::Path, law: &str) -> Vec<u8> {
    let mut s = repro::scenario::Scenario::parse(text, path).expect("scenario");
    s.laws.retain(|l| l.name == law);
    let case = repro::reproduce::run_case(&s, 1.0, |_| {}).expect("run");
    let log = case.runs[0].log.as_ref().expect("a complete run");
    let mut out = Vec::new();
    log.write_csv(&mut out).expect("csv");
    out
}

#[test]
fn a_c_loop_writes_the_csv_of_hfic_run_byte_for_byte() {
    let dir = std::env::temp_dir().join(format!("hfic-capi-bitwise-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    for (case, law, sensor, expected) in [
        ("sim1_circle", "proposed", "true force and tool force, rigid contact", (false, true)),
        ("exp1_eight", "proposed", "momentum observer: tau_ext", (true, false)),
        ("exp2_arc", "proposed + PI (eq. 20)", "F/T sensor: f_tool", (false, true)),
    ] {
        let (text, path) = scenario_text(case, 1.2);
        let out = dir.join(format!("{case}.csv"));
        assert_eq!(c_run(&text, &path, law, &out), expected, "{case}: (tau_ext, f_tool) measured");
        let c_csv = std::fs::read(&out).expect("C log");
        let rust_csv = rust_run(&text, &path, law);
        assert_eq!(c_csv.iter().filter(|&&b| b == b'\n').count(), 1201, "{case}: header + 1200 rows");
        assert!(c_csv == rust_csv, "{case} ({sensor}): the C loop's CSV differs from hfic run's");
    }
    std::fs::remove_dir_all(&dir).ok();
}
