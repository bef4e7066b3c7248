//! Running cases: every law of a case on the simulator, the cases of a folder, and the files
//! of a whole run (`report.md`, `summary.json`) with the sections the other files write.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use lwr_sim::Log;

use super::case::case_section;
use super::map::{map_laws, map_section, run_map};
use super::output::{OutputDir, file_stem, law_csv_name};
use super::sweep::{check_speeds, speed_sweep, sweep_section};
use super::{FigureLink, ReproduceError, Section};
use crate::metrics::{self, Metrics};
use crate::scenario::{Built, Scenario, ScenarioError};

/// One law's run.
#[derive(Debug)]
pub struct LawRun {
    /// Label.
    pub law: String,
    /// The log (None when the run failed; see `error` and `partial_log`).
    pub log: Option<Log>,
    /// Its metrics.
    pub metrics: Metrics,
    /// Why the run stopped early, if it did (e.g. the law hit a singular J̄).
    pub error: Option<String>,
    /// A failed run's log up to the failure (written as `…_failed.csv`).
    pub partial_log: Option<Log>,
    /// The simulation time at which a failed run stopped \[s\].
    pub failed_at: Option<f64>,
}

/// All laws of one case.
#[derive(Debug)]
pub struct CaseRun {
    /// The scenario.
    pub scenario: Scenario,
    /// The built models.
    pub built: Built,
    /// Runs, in the scenario's law order.
    pub runs: Vec<LawRun>,
    /// The path speed factor of the runs.
    pub speed: f64,
}

/// Run every law of `s` with the path speed scaled by `speed`.
pub fn run_case(s: &Scenario, speed: f64, progress: impl FnMut(&str)) -> Result<CaseRun, ReproduceError> {
    run_case_until(s, speed, progress, &|| false)
}

/// [`run_case`] that asks `should_stop` every few control ticks
/// ([`lwr_sim::error::STOP_CHECK_TICKS`]) and, when it answers true, stops with
/// [`ReproduceError::Interrupted`] (Ctrl-C in Python).
pub fn run_case_until(
    s: &Scenario,
    speed: f64,
    mut progress: impl FnMut(&str),
    should_stop: &dyn Fn() -> bool,
) -> Result<CaseRun, ReproduceError> {
    let built = s.build()?;
    let tool = built
        .plant_model
        .frame_id(&built.tool)
        .map_err(|source| ScenarioError::Model { path: s.name.clone(), source })?;
    let mut runs = Vec::new();
    for l in &s.laws {
        progress(&l.name);
        let mut ctrl = s.make_controller(&built, l, speed)?;
        // at rest on the surface, the pad already carrying F_des(0) (a consistent start); the
        // same simulator a hand-stepped loop gets (`case_sim`, Python's `Scenario.simulator`)
        let (mut sim, start) = crate::case_sim::case_simulator(s, &built, &l.name)?;
        match sim.run_from_partial_until(ctrl.as_mut(), &start, s.duration, should_stop) {
            Ok(log) => {
                let m = metrics::compute(&l.name, &log, &built.plant_model, tool, s.metrics.from);
                runs.push(LawRun {
                    law: l.name.clone(),
                    log: Some(log),
                    metrics: m,
                    error: None,
                    partial_log: None,
                    failed_at: None,
                });
            }
            Err(p) => {
                if let lwr_sim::SimError::Interrupted { t } = p.error {
                    return Err(ReproduceError::Interrupted { case: s.name.clone(), law: l.name.clone(), t });
                }
                let failed_at = p.log.t.last().copied().unwrap_or(0.0);
                runs.push(LawRun {
                    law: l.name.clone(),
                    log: None,
                    metrics: Metrics {
                        law: l.name.clone(),
                        force_rms: f64::NAN,
                        force_max: f64::NAN,
                        validity: metrics::Validity::stopped(&p.error.to_string(), failed_at),
                        ..Default::default()
                    },
                    error: Some(p.error.to_string()),
                    partial_log: Some(p.log),
                    failed_at: Some(failed_at),
                })
            }
        }
    }
    Ok(CaseRun { scenario: s.clone(), built, runs, speed })
}

/// The scenario files of `dir` (sorted).
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>, ReproduceError> {
    let rd = std::fs::read_dir(dir).map_err(|e| ReproduceError::output(dir, e))?;
    let mut v: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    Ok(v)
}

/// The scenarios of `dir` to run: every `.toml` file (sorted), or with `only` (comma separated
/// names) the named cases only. A file `<name>.toml` is read first; other files are read only
/// for names not found that way, and those that do not parse are then skipped with a message
/// through `warn`. A name no file has is a [`ReproduceError::NoSuchCase`] listing the available
/// cases; an `only` that names nothing (`""`, `","`) is [`ReproduceError::NothingSelected`].
pub fn select_cases(
    dir: &Path,
    only: Option<&str>,
    mut warn: impl FnMut(String),
) -> Result<Vec<Scenario>, ReproduceError> {
    let files = scenario_files(dir)?;
    let Some(only) = only else {
        return files.iter().map(|f| Scenario::load(f).map_err(ReproduceError::from)).collect();
    };
    let wanted: Vec<&str> = only.split(',').map(str::trim).filter(|n| !n.is_empty()).collect();
    if wanted.is_empty() {
        let mut available: Vec<String> =
            files.iter().filter_map(|f| Scenario::load(f).ok().map(|s| s.name)).collect();
        available.sort();
        return Err(ReproduceError::NothingSelected {
            dir: dir.display().to_string(),
            available: available.join(", "),
        });
    }
    let stem = |f: &Path| f.file_stem().map(|s| s.to_string_lossy().into_owned());
    let mut found: Vec<Scenario> = Vec::new();
    // the case names (not the file stems) of every file read
    let mut available: Vec<String> = Vec::new();
    for f in files.iter().filter(|f| stem(f).is_some_and(|s| wanted.contains(&s.as_str()))) {
        let s = Scenario::load(f)?;
        available.push(s.name.clone());
        if wanted.contains(&s.name.as_str()) {
            found.push(s);
        }
    }
    if wanted.iter().any(|w| !found.iter().any(|s| s.name == *w)) {
        for f in files.iter().filter(|f| !stem(f).is_some_and(|s| wanted.contains(&s.as_str()))) {
            match Scenario::load(f) {
                Ok(s) => {
                    available.push(s.name.clone());
                    if wanted.contains(&s.name.as_str()) && !found.iter().any(|x| x.name == s.name) {
                        found.push(s);
                    }
                }
                Err(e) => warn(format!("skipped {}: {e}", f.display())),
            }
        }
    }
    let missing: Vec<&str> = wanted.iter().copied().filter(|w| !found.iter().any(|s| s.name == *w)).collect();
    if !missing.is_empty() {
        available.sort();
        available.dedup();
        return Err(ReproduceError::NoSuchCase {
            wanted: missing.join(", "),
            dir: dir.display().to_string(),
            available: available.join(", "),
        });
    }
    found.sort_by(|x, y| x.source.cmp(&y.source));
    Ok(found)
}

/// How many law runs [`run_cases`] makes (one progress step each).
pub fn count_runs(cases: &[Scenario], sweeps: bool) -> u64 {
    cases
        .iter()
        .map(|s| {
            let maps: usize =
                s.maps.iter().map(|m| map_laws(s, m).laws.len() * m.values.len() * m.speeds.len()).sum();
            s.laws.len() as u64 * (1 + if sweeps { s.sweep.speeds.len() as u64 } else { 0 })
                + if sweeps { maps as u64 } else { 0 }
        })
        .sum()
}

/// What [`run_cases`] wrote and found.
#[derive(Debug)]
pub struct Outcome {
    /// `report.md`: every case's table, notes and figure links; deterministic (the same inputs
    /// give the same bytes: no times, no paths outside the output folder).
    pub report: String,
    /// The figures `report` links, each saying whether the README shows it
    /// ([`update_readme`](super::update_readme)).
    pub figures: Vec<FigureLink>,
    /// `summary.json`: per case and law the metrics, whether the run completed, its CSV log,
    /// and the sweeps' points.
    pub summary: serde_json::Value,
    /// Whether a case or a law failed.
    pub failed: bool,
    /// The runs of the cases (not of the sweeps) that completed but were not physical
    /// ([`metrics::Validity`]), as `case / law: reasons`.
    pub not_physical: Vec<String>,
    /// Wall time of each case \[s\] (not in the files: printed by the tool).
    pub timings: Vec<(String, f64)>,
}

/// Run every law of each case at `speed` × the path speed (and with `sweeps`, each case's
/// `[sweep] speeds`), writing into `dir` the CSV logs, the figures, `report.md` and
/// `summary.json`. `progress(label)` is called before each law run. A case or law that fails
/// is recorded in the report and the summary (and sets [`Outcome::failed`]); only an output
/// error stops the run.
pub fn run_cases(
    cases: &[Scenario],
    dir: &Path,
    speed: f64,
    sweeps: bool,
    generated_by: &str,
    mut progress: impl FnMut(&str),
) -> Result<Outcome, ReproduceError> {
    use serde_json::json;
    check_speeds(&[speed])?;
    let mut stems: Vec<String> = cases.iter().map(|s| file_stem(&s.name)).collect();
    stems.sort();
    if let Some(w) = stems.windows(2).find(|w| w[0] == w[1]) {
        return Err(ReproduceError::Output {
            path: dir.display().to_string(),
            message: format!("two cases write the same files `{}_*` (rename one)", w[0]),
        });
    }
    let mut report = Section::default();
    let _ = write!(report, "# Reproduction report\n\nGenerated by `{generated_by}`; do not edit.\n\n");
    let (mut failed, mut summaries, mut timings) = (false, Vec::new(), Vec::new());
    let mut not_physical = Vec::new();
    for s in cases {
        let started = std::time::Instant::now();
        let mut case_json = json!({ "name": s.name, "description": s.description, "speed": speed });
        let case = match run_case(s, speed, |law| progress(&format!("{} / {law}", s.name))) {
            Ok(c) => c,
            Err(e @ ReproduceError::Output { .. }) => return Err(e),
            Err(e) => {
                failed = true;
                let _ = writeln!(report, "### {}\n\ncase failed: {e}\n", s.name);
                case_json["error"] = json!(e.to_string());
                summaries.push(case_json);
                continue;
            }
        };
        failed |= case.runs.iter().any(|r| r.error.is_some());
        not_physical.extend(
            case.runs
                .iter()
                .filter(|r| r.error.is_none() && !r.metrics.validity.physical)
                .map(|r| format!("{} / {}: {}", s.name, r.law, r.metrics.validity.reasons.join("; "))),
        );
        report.append(case_section(&case, dir)?);
        let stem = file_stem(&s.name);
        case_json["error"] = serde_json::Value::Null;
        case_json["laws"] = case
            .runs
            .iter()
            .zip(&s.laws)
            .enumerate()
            .map(|(k, (r, l))| {
                let csv = (r.log.is_some() || r.partial_log.is_some())
                    .then(|| law_csv_name(&stem, k, &r.law, r.log.is_none()));
                json!({
                    "law": r.law, "kind": l.kind, "completed": r.error.is_none(), "error": r.error,
                    "failed_at": r.failed_at, "csv": csv, "metrics": r.metrics,
                })
            })
            .collect();
        if sweeps && !s.sweep.speeds.is_empty() {
            let speeds: Vec<f64> = s.sweep.speeds.iter().map(|v| v * speed).collect();
            match speed_sweep(s, &speeds, |v, law| progress(&format!("{} speed × {v} / {law}", s.name))) {
                Ok(pts) => {
                    report.append(sweep_section(s, &pts, dir, &format!("{} speed sweep", s.name))?);
                    case_json["sweep"] =
                        pts.iter().map(|p| json!({ "speed": p.speed, "metrics": p.metrics })).collect();
                }
                Err(e @ ReproduceError::Output { .. }) => return Err(e),
                Err(e) => {
                    failed = true;
                    let _ = writeln!(report, "\n{} speed sweep failed: {e}\n", s.name);
                    case_json["sweep_error"] = json!(e.to_string());
                }
            }
        }
        if sweeps {
            let mut maps_json = Vec::new();
            for m in &s.maps {
                let label = m.parameter.label();
                match run_map(s, m, |x, v, law| {
                    progress(&format!("{} {label} = {x}, speed × {v} / {law}", s.name))
                }) {
                    Ok((base, rows)) => {
                        report.append(map_section(&base, m, &rows, dir)?);
                        maps_json.push(json!({
                            "parameter": m.parameter,
                            "rows": rows.iter().map(|r| json!({
                                "value": r.value,
                                "sweep": r.points.iter().map(|p| json!({ "speed": p.speed, "metrics": p.metrics })).collect::<Vec<_>>(),
                            })).collect::<Vec<_>>(),
                        }));
                    }
                    Err(e @ ReproduceError::Output { .. }) => return Err(e),
                    Err(e) => {
                        failed = true;
                        let _ = writeln!(report, "\n{} map over {label} failed: {e}\n", s.name);
                        maps_json.push(json!({ "parameter": m.parameter, "error": e.to_string() }));
                    }
                }
            }
            if !maps_json.is_empty() {
                case_json["maps"] = serde_json::Value::Array(maps_json);
            }
        }
        summaries.push(case_json);
        timings.push((s.name.clone(), started.elapsed().as_secs_f64()));
    }
    let summary = json!({
        "generated_by": generated_by,
        "version": env!("CARGO_PKG_VERSION"),
        "failed": failed,
        "not_physical": not_physical,
        "cases": summaries,
    });
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| ReproduceError::output(&p, e))
    };
    write("report.md", &report.markdown)?;
    let json_text = serde_json::to_string_pretty(&summary)
        .map_err(|e| ReproduceError::output(Path::new("summary.json"), e))?;
    write("summary.json", &(json_text + "\n"))?;
    let Section { markdown: report, figures } = report;
    Ok(Outcome { report, figures, summary, failed, not_physical, timings })
}

/// Load the scenario file `path` and run it into the folder `out` (replaced as a whole, see
/// [`OutputDir`]): CSV logs, figures, `report.md`, `summary.json`. The URDF and any other path
/// in the scenario are relative to the scenario file; `out` to the working directory.
pub fn run_file(
    path: &Path,
    out: &Path,
    speed: f64,
    sweeps: bool,
    generated_by: &str,
    progress: impl FnMut(&str),
) -> Result<Outcome, ReproduceError> {
    let s = Scenario::load(path)?;
    let dir = OutputDir::new(out)?;
    let outcome = run_cases(std::slice::from_ref(&s), dir.path(), speed, sweeps, generated_by, progress)?;
    dir.commit()?;
    Ok(outcome)
}
