//! Running cases: every law of a case on the simulator, the cases of a folder, and the files
//! of a whole run (`report.md`, `summary.json`) with the sections the other files write.

use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use lwr_sim::Log;

use super::case::case_section;
use super::map::{MapParts, assemble_map, map_laws, map_section, plan_map};
use super::output::{OutputDir, file_stem, law_csv_name};
use super::plan::Planner;
use super::studies::StudyPlans;
use super::sweep::{SweepParts, assemble_sweep, check_speeds, plan_sweep, rows_of, sweep_section};
use super::{FigureLink, ReproduceError, Section};
use crate::batch::{Group, RUN_CSV, RunRow, RunTable, Runner, run_law};
use crate::metrics::Metrics;
use crate::scenario::{Built, Scenario};

/// One law's run.
#[derive(Clone, Debug)]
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
/// [`ReproduceError::Interrupted`] (Ctrl-C in Python). The laws run one after the other; a
/// batch of cases runs on every core with [`run_cases`].
pub fn run_case_until(
    s: &Scenario,
    speed: f64,
    mut progress: impl FnMut(&str),
    should_stop: &dyn Fn() -> bool,
) -> Result<CaseRun, ReproduceError> {
    let built = s.build()?;
    let mut runs = Vec::with_capacity(s.laws.len());
    for l in &s.laws {
        progress(&l.name);
        runs.push(run_law(s, &built, l, speed, should_stop)?);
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
            let seeds = if crate::batch::sensor_seed(s).is_some() { s.metrics.seeds.max(1) } else { 1 };
            s.laws.len() as u64 * (seeds + if sweeps { s.sweep.speeds.len() as u64 } else { 0 })
                + if sweeps { (maps + s.study_runs()) as u64 } else { 0 }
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
    /// Every run (the cases', the sweeps', the maps'), one row each: `runs.csv` (and
    /// `runs.parquet` with the feature `parquet`).
    pub table: RunTable,
    /// Whether a case or a law failed.
    pub failed: bool,
    /// The runs of the cases (not of the sweeps) that completed but were not physical
    /// ([`Validity`](crate::metrics::Validity)), as `case / law: reasons`.
    pub not_physical: Vec<String>,
    /// Per case, the seconds its runs took, summed over its runs whatever the number of jobs
    /// (not in the files: printed by the tool).
    pub timings: Vec<(String, f64)>,
}

/// The planned runs of one case of [`run_cases`].
struct CasePlan {
    main: Range<usize>,
    /// The laws at the case's further noise seeds (`[metrics] seeds`), seed by seed.
    seeds: Result<Range<usize>, ReproduceError>,
    sweep: Option<Result<SweepParts, ReproduceError>>,
    maps: Vec<Result<(Scenario, MapParts), ReproduceError>>,
    studies: StudyPlans,
    /// Every run of the case.
    all: Range<usize>,
}

/// Run every law of each case at `speed` × the path speed (and with `sweeps`, each case's
/// `[sweep] speeds` and `[[map]]`s), writing into `dir` the CSV logs, the figures,
/// `report.md`, `summary.json` and the table of every run (`runs.csv`, and `runs.parquet`
/// with the feature `parquet`). All runs are one batch on `runner`'s threads (its progress
/// callback is called as each ends); the files are the same whatever the number of jobs. A
/// case or law that fails is recorded in the report and the summary (and sets
/// [`Outcome::failed`]); only an output error stops the run.
pub fn run_cases(
    cases: &[Scenario],
    dir: &Path,
    speed: f64,
    sweeps: bool,
    generated_by: &str,
    runner: &Runner,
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
    // every run of every case, one batch
    let mut plan = Planner::default();
    let plans: Vec<CasePlan> = cases
        .iter()
        .map(|s| {
            let start = plan.specs.len();
            let shared = Arc::new(s.clone());
            let main = plan.laws(&shared, speed, Group::Case, &[], true, |law| format!("{} / {law}", s.name));
            let seeds = plan_seeds(&mut plan, s, speed);
            let sweep = (sweeps && !s.sweep.speeds.is_empty()).then(|| {
                let speeds: Vec<f64> = s.sweep.speeds.iter().map(|v| v * speed).collect();
                plan_sweep(&mut plan, &shared, &speeds, &format!("{} ", s.name))
            });
            let maps = if sweeps {
                s.maps.iter().map(|m| plan_map(&mut plan, s, m, &format!("{} ", s.name))).collect()
            } else {
                Vec::new()
            };
            let studies = if sweeps { StudyPlans::plan(&mut plan, s) } else { StudyPlans::default() };
            CasePlan { main, seeds, sweep, maps, studies, all: start..plan.specs.len() }
        })
        .collect();
    let (results, seconds) = runner.run_timed(&plan.specs);
    let rows = rows_of(&plan, &results);
    let table = RunTable::from_rows(&rows);

    // the report, case by case (each case's figures drawn on its own thread)
    let parts = runner.map(&cases.iter().zip(&plans).collect::<Vec<_>>(), |(s, p)| {
        case_part(s, p, &results, &rows, dir, speed)
    });
    let mut report = Section::default();
    let _ = write!(report, "# Reproduction report\n\nGenerated by `{generated_by}`; do not edit.\n\n");
    let (mut failed, mut summaries, mut timings) = (false, Vec::new(), Vec::new());
    let mut not_physical = Vec::new();
    for ((s, p), part) in cases.iter().zip(&plans).zip(parts) {
        let part = part?;
        failed |= part.failed;
        not_physical.extend(part.not_physical);
        report.append(part.section);
        summaries.push(part.json);
        if part.completed {
            timings.push((s.name.clone(), seconds[p.all.clone()].iter().sum()));
        }
    }
    let summary = json!({
        "generated_by": generated_by,
        "version": env!("CARGO_PKG_VERSION"),
        "failed": failed,
        "not_physical": not_physical,
        "cases": summaries,
    });
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).map_err(|e| ReproduceError::output(&p, e))
    };
    write("report.md", report.markdown.as_bytes())?;
    let json_text = serde_json::to_string_pretty(&summary)
        .map_err(|e| ReproduceError::output(Path::new("summary.json"), e))?;
    write("summary.json", (json_text + "\n").as_bytes())?;
    write_table(&table, dir)?;
    let Section { markdown: report, figures } = report;
    Ok(Outcome { report, figures, summary, table, failed, not_physical, timings })
}

/// Plan the runs of `s`'s further F/T noise seeds (`[metrics] seeds`): every law at `speed`
/// with `plant.sensor.seed` + 1, …, + seeds − 1, seed by seed (the case's own run is the first
/// seed); empty without seeds.
fn plan_seeds(plan: &mut Planner, s: &Scenario, speed: f64) -> Result<Range<usize>, ReproduceError> {
    let start = plan.specs.len();
    let Some(base) = crate::batch::sensor_seed(s) else { return Ok(start..start) };
    for k in 1..s.metrics.seeds.max(1) {
        let seed = base.wrapping_add(k);
        let x = Arc::new(s.with_values(&[("plant.sensor.seed", serde_json::json!(seed))])?);
        plan.laws(&x, speed, Group::Seed, &[], true, |law| format!("{} seed {seed} / {law}", s.name));
    }
    Ok(start..plan.specs.len())
}

/// The statistics of `case`'s laws over its noise seeds: the case's own runs and `extra`, the
/// runs of the further seeds (seed by seed, every law). Writes each law's per-tick band of
/// F_true (`<case>_<k>_<law>_seeds.csv`) and the figure of the bands (`<case>_seeds_band`:
/// each law's mean and band width) into `dir`; returns the report's paragraph, table and
/// figure, and the summary's entry. A seed whose run could not be set up or stopped is left out of its
/// law's numbers and band.
fn seed_part(
    case: &CaseRun,
    extra: &[Result<LawRun, ReproduceError>],
    dir: &Path,
) -> Result<(Section, serde_json::Value), ReproduceError> {
    use crate::metrics::{ForceBand, SeedStats, seed_table};
    use crate::plot::{Figure, Panel, Series, save_figure};
    let s = &case.scenario;
    let (nl, base) = (s.laws.len(), crate::batch::sensor_seed(s).unwrap_or(0));
    let stem = file_stem(&s.name);
    let (mut stats, mut files) = (Vec::with_capacity(nl), Vec::with_capacity(nl));
    let styles = crate::palette::case_styles(&s.laws);
    let mut mean = Panel { ylabel: "F_true, mean over the seeds [N]".into(), ..Default::default() };
    let mut width = Panel { ylabel: "band: max − min over the seeds [N]".into(), ..Default::default() };
    for (k, own) in case.runs.iter().enumerate() {
        let mut runs = vec![(base, own)];
        for (j, r) in extra.iter().enumerate().filter(|(j, _)| j % nl == k) {
            if let Ok(r) = r {
                runs.push((base.wrapping_add(1 + (j / nl) as u64), r));
            }
        }
        let completed: Vec<&(u64, &LawRun)> = runs.iter().filter(|(_, r)| r.error.is_none()).collect();
        let seeds: Vec<u64> = completed.iter().map(|(seed, _)| *seed).collect();
        let metrics: Vec<&Metrics> = completed.iter().map(|(_, r)| &r.metrics).collect();
        stats.push(SeedStats::of(&own.law, &seeds, &metrics));
        let logs: Vec<&Log> = completed.iter().filter_map(|(_, r)| r.log.as_ref()).collect();
        if let Some(band) = ForceBand::of(&logs) {
            let name = law_csv_name(&stem, k, &own.law, false).replace(".csv", "_seeds.csv");
            let p = dir.join(&name);
            std::fs::write(&p, band.to_csv()).map_err(|e| ReproduceError::output(&p, e))?;
            files.push(format!("`{name}`"));
            let spread: Vec<f64> = band.max.iter().zip(&band.min).map(|(hi, lo)| hi - lo).collect();
            mean.series.push(Series::law(own.law.clone(), band.t.clone(), band.mean.clone(), styles[k]));
            width.series.push(Series::law(own.law.clone(), band.t.clone(), spread, styles[k]));
        }
    }
    // the band per law: its mean and its width (the spread is far below the force's scale)
    let mut figure = None;
    if !mean.series.is_empty() {
        let title = format!("{}: F_true over {} F/T noise seeds", s.name, s.metrics.seeds);
        let fig = Figure { title: title.clone(), xlabel: "t [s]".into(), panels: vec![mean, width] };
        let stem_path = dir.join(format!("{stem}_seeds_band"));
        save_figure(&fig, &stem_path, 900).map_err(|e| ReproduceError::output(&stem_path, e))?;
        figure = Some(FigureLink { readme: true, ..FigureLink::png(title, &stem_path) });
    }
    let last = base.wrapping_add(s.metrics.seeds.max(1) - 1);
    let md = format!(
        "\n**Over {} F/T noise seeds** (`plant.sensor.seed` {base} … {last}; the first is the run above): mean ± sd (min–max) over each law's runs that completed. The per-tick band of F_true over the seeds (min, mean, max): {}.\n\n{}",
        s.metrics.seeds,
        files.join(", "),
        seed_table(&stats)
    );
    let section = match figure {
        Some(f) => Section::ending_with(md, f),
        None => Section { markdown: md, figures: Vec::new() },
    };
    Ok((section, serde_json::json!({ "seeds": s.metrics.seeds, "first": base, "laws": stats })))
}

/// Write `table` into `dir`: `runs.csv`, and `runs.parquet` with the feature `parquet`.
pub fn write_table(table: &RunTable, dir: &Path) -> Result<(), ReproduceError> {
    let csv = dir.join(RUN_CSV);
    std::fs::write(&csv, table.to_csv()).map_err(|e| ReproduceError::output(&csv, e))?;
    #[cfg(feature = "parquet")]
    {
        let pq = dir.join(crate::batch::RUN_PARQUET);
        let bytes = crate::batch::write_parquet(table, &pq.display().to_string())
            .map_err(|e| ReproduceError::output(&pq, e))?;
        std::fs::write(&pq, bytes).map_err(|e| ReproduceError::output(&pq, e))?;
    }
    Ok(())
}

/// One case's share of [`run_cases`]: its report section, summary and verdicts.
struct CasePart {
    section: Section,
    json: serde_json::Value,
    failed: bool,
    not_physical: Vec<String>,
    /// Whether the case's own runs could be set up (a case that failed has no timing).
    completed: bool,
}

/// The section, the summary and the verdicts of case `s` from the batch's `results` (its runs
/// at `plan`): the case's table and figures, its sweep's and maps' (sweep and map figures and
/// tables read the rows of the table of runs).
fn case_part(
    s: &Scenario,
    plan: &CasePlan,
    results: &[Result<LawRun, ReproduceError>],
    rows: &[RunRow],
    dir: &Path,
    speed: f64,
) -> Result<CasePart, ReproduceError> {
    use serde_json::json;
    let mut case_json = json!({ "name": s.name, "description": s.description, "speed": speed });
    let mut section = Section::default();
    let mut failed = false;
    // the case's own runs: the first that could not be set up fails the case
    let mut runs = Vec::with_capacity(plan.main.len());
    let mut case_error = None;
    for r in &results[plan.main.clone()] {
        match r {
            Ok(r) => runs.push(r.clone()),
            Err(e) => {
                case_error = Some(e.duplicate());
                break;
            }
        }
    }
    let built = match case_error {
        None => s.build().map_err(ReproduceError::from),
        Some(e) => Err(e),
    };
    let built = match built {
        Ok(b) => b,
        Err(e @ ReproduceError::Output { .. }) => return Err(e),
        Err(e) => {
            let _ = writeln!(section, "### {}\n\ncase failed: {e}\n", s.name);
            case_json["error"] = json!(e.to_string());
            return Ok(CasePart {
                section,
                json: case_json,
                failed: true,
                not_physical: Vec::new(),
                completed: false,
            });
        }
    };
    let case = CaseRun { scenario: s.clone(), built, runs, speed };
    failed |= case.runs.iter().any(|r| r.error.is_some());
    let not_physical = case
        .runs
        .iter()
        .filter(|r| r.error.is_none() && !r.metrics.validity.physical)
        .map(|r| format!("{} / {}: {}", s.name, r.law, r.metrics.validity.reasons.join("; ")))
        .collect();
    section.append(case_section(&case, dir)?);
    match &plan.seeds {
        Ok(range) if !range.is_empty() => {
            let (seeds, json) = seed_part(&case, &results[range.clone()], dir)?;
            section.append(seeds);
            case_json["seeds"] = json;
        }
        Ok(_) => {}
        Err(e) => {
            failed = true;
            let _ = writeln!(section, "\n{} noise seeds failed: {e}\n", s.name);
            case_json["seeds_error"] = serde_json::json!(e.to_string());
        }
    }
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
    if let Some(sweep) = &plan.sweep {
        match sweep.as_ref().map_err(ReproduceError::duplicate).and_then(|p| assemble_sweep(p, results, rows))
        {
            Ok(pts) => {
                section.append(sweep_section(s, &pts, dir, &format!("{} speed sweep", s.name))?);
                case_json["sweep"] =
                    pts.iter().map(|p| json!({ "speed": p.speed, "metrics": p.metrics })).collect();
            }
            Err(e @ ReproduceError::Output { .. }) => return Err(e),
            Err(e) => {
                failed = true;
                let _ = writeln!(section, "\n{} speed sweep failed: {e}\n", s.name);
                case_json["sweep_error"] = json!(e.to_string());
            }
        }
    }
    let mut maps_json = Vec::new();
    for (m, planned) in s.maps.iter().zip(&plan.maps) {
        let label = m.axis_label();
        let assembled = planned
            .as_ref()
            .map_err(ReproduceError::duplicate)
            .and_then(|(base, parts)| Ok((base, assemble_map(parts, results, rows)?)));
        match assembled {
            Ok((base, rows)) => {
                section.append(map_section(base, m, &rows, dir)?);
                let mut map_json = json!({
                    "parameter": m.parameter,
                    "rows": rows.iter().map(|r| json!({
                        "value": r.value,
                        "sweep": r.points.iter().map(|p| json!({ "speed": p.speed, "metrics": p.metrics })).collect::<Vec<_>>(),
                    })).collect::<Vec<_>>(),
                });
                if m.parameter.of_a_link() {
                    map_json["link"] = json!(m.link);
                    map_json["label"] = json!(m.axis_label());
                }
                maps_json.push(map_json);
            }
            Err(e @ ReproduceError::Output { .. }) => return Err(e),
            Err(e) => {
                failed = true;
                let _ = writeln!(section, "\n{} map over {label} failed: {e}\n", s.name);
                maps_json.push(json!({ "parameter": m.parameter, "error": e.to_string() }));
            }
        }
    }
    if !maps_json.is_empty() {
        case_json["maps"] = serde_json::Value::Array(maps_json);
    }
    let studies = plan.studies.sections(s, results, rows, dir)?;
    failed |= studies.failed;
    section.append(studies.section);
    if !studies.json.is_empty() {
        case_json["studies"] = serde_json::Value::Array(studies.json);
    }
    Ok(CasePart { section, json: case_json, failed, not_physical, completed: true })
}

/// Load the scenario file `path` and run it into the folder `out` (replaced as a whole, see
/// [`OutputDir`]): CSV logs, figures, `report.md`, `summary.json`, the table of runs. The URDF
/// and any other path in the scenario are relative to the scenario file; `out` to the working
/// directory.
pub fn run_file(
    path: &Path,
    out: &Path,
    speed: f64,
    sweeps: bool,
    generated_by: &str,
    runner: &Runner,
) -> Result<Outcome, ReproduceError> {
    let s = Scenario::load(path)?;
    let dir = OutputDir::new(out)?;
    let outcome = run_cases(std::slice::from_ref(&s), dir.path(), speed, sweeps, generated_by, runner)?;
    dir.commit()?;
    Ok(outcome)
}
