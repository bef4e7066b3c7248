//! The reproduction of Simulation #1 and Experiments 1–4: run a scenario's laws on the
//! simulated LWR IV+, write CSV logs, figures shaped like the paper's and a metrics table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use lwr_sim::{Log, Simulator};
use rbd::FrameId;

use crate::metrics::{self, Metrics};
use crate::plot::{Figure, Panel, Series, XyFigure, intervals, save_figure, save_xy};
use crate::scenario::{Built, Scenario, ScenarioError};

/// Errors of a reproduction run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReproduceError {
    /// The scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The simulator.
    #[error("{case} / {law}: simulation: {source}")]
    Sim {
        /// Case.
        case: String,
        /// Law.
        law: String,
        /// Cause.
        #[source]
        source: Box<lwr_sim::SimError>,
    },
    /// Output files.
    #[error("{path}: {message}")]
    Output {
        /// File.
        path: String,
        /// What failed.
        message: String,
    },
}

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
}

/// Run every law of `s` with the path speed scaled by `speed`.
pub fn run_case(s: &Scenario, speed: f64, mut progress: impl FnMut(&str)) -> Result<CaseRun, ReproduceError> {
    let built = s.build()?;
    let tool = built
        .plant_model
        .frame_id(&built.tool)
        .map_err(|source| ScenarioError::Model { path: s.name.clone(), source })?;
    let mut runs = Vec::new();
    for l in &s.laws {
        progress(&l.name);
        let mut ctrl = s.make_controller(&built, l, speed)?;
        let surface = s.make_surface(&built)?;
        let sim_err = |source| ReproduceError::Sim {
            case: s.name.clone(),
            law: l.name.clone(),
            source: Box::new(source),
        };
        let mut sim = Simulator::new(built.plant_model.clone(), &built.tool, surface, s.plant.clone())
            .map_err(sim_err)?;
        match sim.run_partial(ctrl.as_mut(), &built.q0, s.duration) {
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
                let failed_at = p.log.t.last().copied().unwrap_or(0.0);
                runs.push(LawRun {
                    law: l.name.clone(),
                    log: None,
                    metrics: Metrics {
                        law: l.name.clone(),
                        force_rms: f64::NAN,
                        force_max: f64::NAN,
                        ..Default::default()
                    },
                    error: Some(p.error.to_string()),
                    partial_log: Some(p.log),
                    failed_at: Some(failed_at),
                })
            }
        }
    }
    Ok(CaseRun { scenario: s.clone(), built, runs })
}

/// Figures start after the first ticks (the rigid contact's start-up transient at t = 0 would
/// set the scale otherwise).
const PLOT_FROM: f64 = 0.01;

fn first(log: &Log) -> usize {
    log.t.iter().position(|&t| t >= PLOT_FROM).unwrap_or(0)
}

fn col(log: &Log, f: impl Fn(usize) -> f64) -> Vec<f64> {
    (first(log)..log.len()).map(f).collect()
}

fn tcol(log: &Log) -> Vec<f64> {
    log.t[first(log)..].to_vec()
}

/// Surface coordinates (scaled, m) of world points, through a fresh surface of the case.
fn surface_uv(case: &CaseRun, pts: &[[f64; 3]]) -> (Vec<f64>, Vec<f64>) {
    let Ok(surface) = case.scenario.make_surface(&case.built) else { return (Vec::new(), Vec::new()) };
    let sc = surface.coordinate_scale();
    let mut sp = constraints::SurfacePoint::default();
    let (mut u, mut v) = (Vec::new(), Vec::new());
    for p in pts {
        if surface.query(&nalgebra::Vector3::from(*p), &mut sp).is_ok() {
            u.push(sp.uv.x * sc[0]);
            v.push(sp.uv.y * sc[1]);
        }
    }
    (u, v)
}

/// Write the CSV logs and figures of a case into `dir`; returns the markdown section of the
/// report (table and figure links relative to `dir`).
pub fn write_case(case: &CaseRun, dir: &Path) -> Result<String, ReproduceError> {
    let s = &case.scenario;
    let out_err = |p: &Path, m: String| ReproduceError::Output { path: p.display().to_string(), message: m };
    std::fs::create_dir_all(dir).map_err(|e| out_err(dir, e.to_string()))?;
    let tool: FrameId = case
        .built
        .plant_model
        .frame_id(&case.built.tool)
        .map_err(|source| ScenarioError::Model { path: s.name.clone(), source })?;
    let f_des_ref = s.reference.force.eval(s.metrics.from.max(0.0)).x;
    let mut md = String::new();
    let _ = writeln!(md, "### {}\n\n{}\n", s.name, s.description);
    let rows: Vec<Metrics> = case.runs.iter().map(|r| r.metrics.clone()).collect();
    md.push_str(&metrics::table(&rows, f_des_ref));
    let name = file_stem(&s.name);
    for (k, r) in case.runs.iter().enumerate() {
        if let Some(e) = &r.error {
            let at = r.failed_at.unwrap_or(0.0);
            let _ = writeln!(
                md,
                "\n*{}*: run stopped: {e}\nfailed_at = {at} s (log up to the failure: `{name}_{k}_{}_failed.csv`)",
                r.law,
                slug(&r.law)
            );
        }
    }
    // per-law CSV (a failed law's log up to the failure, named accordingly)
    for (k, r) in case.runs.iter().enumerate() {
        let (log, suffix) = match (&r.log, &r.partial_log) {
            (Some(log), _) => (log, ""),
            (None, Some(log)) => (log, "_failed"),
            (None, None) => continue,
        };
        let p = dir.join(format!("{name}_{k}_{}{suffix}.csv", slug(&r.law)));
        log.write_csv_file(&p).map_err(|e| out_err(&p, e.to_string()))?;
    }
    let logs: Vec<(usize, &str, &Log)> = case
        .runs
        .iter()
        .enumerate()
        .filter_map(|(k, r)| r.log.as_ref().map(|l| (k + 1, r.law.as_str(), l)))
        .collect();
    if logs.is_empty() {
        return Ok(md);
    }
    // force tracking and error, contact-loss phases shaded (Fig. 3, 4, 5 top, 8, 10)
    let mut force = Panel { ylabel: "contact force [N]".into(), ..Default::default() };
    let l0 = logs[0].2;
    force.series.push(Series::new("desired", tcol(l0), col(l0, |i| l0.f_des[i]), 0).dashed());
    let mut err = Panel { ylabel: "force error [N]".into(), ..Default::default() };
    for &(c, name, log) in &logs {
        force.series.push(Series::new(name, tcol(log), col(log, |i| log.f_true[i]), c));
        err.series.push(Series::new(name, tcol(log), col(log, |i| log.f_true[i] - log.f_des[i]), c));
        for (a, b) in intervals(&log.t, &log.in_contact) {
            force.shaded.push((a, b, c));
            err.shaded.push((a, b, c));
        }
    }
    let stem = dir.join(format!("{name}_force"));
    save_figure(
        &Figure {
            title: format!("{}: contact force (shaded: contact lost)", s.name),
            xlabel: "t [s]".into(),
            panels: vec![force, err],
        },
        &stem,
        1000,
    )
    .map_err(|e| out_err(&stem, e.to_string()))?;
    // motion: position error, speeds, joint-velocity norm, tool–surface deviation (Fig. 4, 7, 8)
    let mut pe = Panel { ylabel: "|p − p_des| [mm]".into(), ..Default::default() };
    let mut sp = Panel { ylabel: "‖ṗ‖ [m/s]".into(), ..Default::default() };
    let mut rs = Panel { ylabel: "‖ω‖ [rad/s]".into(), ..Default::default() };
    let mut qn = Panel { ylabel: "‖q̇‖ [rad/s]".into(), ..Default::default() };
    let mut dev = Panel { ylabel: "Φ (tool–surface) [mm]".into(), ..Default::default() };
    for &(c, name, log) in &logs {
        let t = tcol(log);
        pe.series.push(Series::new(
            name,
            t.clone(),
            col(log, |i| 1e3 * dist(log.tool_p[i], log.p_des[i])),
            c,
        ));
        sp.series.push(Series::new(name, t.clone(), col(log, |i| norm(log.tool_v[i])), c));
        let (rot, qdn) = (metrics::rot_speeds(log, &case.built.plant_model, tool), metrics::qd_norms(log));
        rs.series.push(Series::new(name, t.clone(), rot[first(log)..].to_vec(), c));
        qn.series.push(Series::new(name, t.clone(), qdn[first(log)..].to_vec(), c));
        dev.series.push(Series::new(name, t, col(log, |i| 1e3 * log.phi[i]), c));
        for (a, b) in intervals(&log.t, &log.in_contact) {
            qn.shaded.push((a, b, c));
            dev.shaded.push((a, b, c));
        }
    }
    let stem = dir.join(format!("{name}_motion"));
    save_figure(
        &Figure {
            title: format!("{}: motion", s.name),
            xlabel: "t [s]".into(),
            panels: vec![pe, sp, rs, qn, dev],
        },
        &stem,
        1000,
    )
    .map_err(|e| out_err(&stem, e.to_string()))?;
    // path in surface coordinates, desired vs actual (Fig. 4, 5, 9 bottom)
    let (du, dv) = surface_uv(case, &logs[0].2.p_des);
    let mut series = vec![Series::new("desired", du, dv, 0).dashed()];
    for &(c, name, log) in &logs {
        let (u, v) = surface_uv(case, &log.tool_p);
        series.push(Series::new(name, u, v, c));
    }
    let stem = dir.join(format!("{name}_path"));
    save_xy(
        &XyFigure {
            title: format!("{}: path on the surface", s.name),
            xlabel: "u [m]".into(),
            ylabel: "v [m]".into(),
            series,
        },
        &stem,
        600,
    )
    .map_err(|e| out_err(&stem, e.to_string()))?;
    let _ = writeln!(
        md,
        "\n![{n} force]({f}_force.png)\n![{n} motion]({f}_motion.png)\n![{n} path]({f}_path.png)\n",
        n = s.name,
        f = name
    );
    Ok(md)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

/// A file-name-safe version of a label.
pub fn slug(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect()
}

/// The file-name stem of a case: its name with every character other than ASCII letters,
/// digits, `_` and `-` replaced by `_` (so `../x` cannot leave the output folder), at most 64
/// characters, `case` when empty.
pub fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .take(64)
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' || c == '-' { c } else { '_' })
        .collect();
    if s.is_empty() { "case".into() } else { s }
}

/// The marker file that identifies a folder written by [`OutputDir`].
pub const OUTPUT_MARKER: &str = ".reproduce-output";

/// An output folder written as a whole: files go into a fresh temporary folder next to the
/// target, and [`OutputDir::commit`] replaces the target by it (rename), so that the target
/// holds either the previous run's complete outputs or this run's, never a mix or a partial
/// set. An existing target is replaced only when it is empty or carries [`OUTPUT_MARKER`]
/// (a folder this tool wrote); dropping an uncommitted `OutputDir` removes the temporary folder.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Prepare a temporary folder for `target`.
    pub fn new(target: &Path) -> Result<Self, ReproduceError> {
        let io = |p: &Path, e: std::io::Error| ReproduceError::Output {
            path: p.display().to_string(),
            message: e.to_string(),
        };
        if target.exists() {
            let empty = std::fs::read_dir(target).map_err(|e| io(target, e))?.next().is_none();
            if !empty && !target.join(OUTPUT_MARKER).exists() {
                return Err(ReproduceError::Output {
                    path: target.display().to_string(),
                    message: format!(
                        "refusing to replace a folder this tool did not write (no {OUTPUT_MARKER}); \
                         choose another --out or empty it"
                    ),
                });
            }
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| io(&parent, e))?;
        let base =
            target.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let tmp = parent.join(format!(".{base}.tmp-{}", std::process::id()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(|e| io(&tmp, e))?;
        }
        std::fs::create_dir_all(&tmp).map_err(|e| io(&tmp, e))?;
        std::fs::write(tmp.join(OUTPUT_MARKER), "written by hfic reproduce\n").map_err(|e| io(&tmp, e))?;
        Ok(Self { target: target.to_path_buf(), tmp, committed: false })
    }

    /// The folder to write into.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Replace the target by the written folder (the previous outputs, stale files included,
    /// are removed).
    pub fn commit(mut self) -> Result<(), ReproduceError> {
        let io = |p: &Path, e: std::io::Error| ReproduceError::Output {
            path: p.display().to_string(),
            message: e.to_string(),
        };
        let old = self.tmp.with_extension("old");
        if self.target.exists() {
            if old.exists() {
                std::fs::remove_dir_all(&old).map_err(|e| io(&old, e))?;
            }
            std::fs::rename(&self.target, &old).map_err(|e| io(&self.target, e))?;
        }
        if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
            // put the previous outputs back
            let _ = std::fs::rename(&old, &self.target);
            return Err(io(&self.target, e));
        }
        self.committed = true;
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(|e| io(&old, e))?;
        }
        Ok(())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Speed factors given on a command line, checked as the scenario's `sweep.speeds` are
/// (finite, positive, within the documented bounds).
pub fn check_speeds(speeds: &[f64]) -> Result<(), ReproduceError> {
    use crate::scenario::limits::{MAX_SPEED_FACTOR, MAX_SWEEP_POINTS};
    let bad = |key: String, why: String| {
        Err(ReproduceError::Scenario(ScenarioError::Invalid { path: "--speeds".into(), key, why }))
    };
    if speeds.len() > MAX_SWEEP_POINTS {
        return bad("speeds".into(), format!("{} factors exceed the limit {MAX_SWEEP_POINTS}", speeds.len()));
    }
    for (i, &v) in speeds.iter().enumerate() {
        if !(v.is_finite() && v > 0.0 && v <= MAX_SPEED_FACTOR) {
            return bad(
                format!("speeds[{i}]"),
                format!(
                    "{} must be positive, finite and at most {MAX_SPEED_FACTOR}",
                    crate::scenario::num(v)
                ),
            );
        }
    }
    Ok(())
}

/// The scenario files of `dir` (sorted).
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>, ReproduceError> {
    let rd = std::fs::read_dir(dir)
        .map_err(|e| ReproduceError::Output { path: dir.display().to_string(), message: e.to_string() })?;
    let mut v: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    Ok(v)
}

/// One point of a speed sweep.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// Path speed factor.
    pub speed: f64,
    /// The run's metrics (one per law).
    pub metrics: Vec<Metrics>,
}

/// Run the case at each speed factor.
pub fn speed_sweep(
    s: &Scenario,
    speeds: &[f64],
    mut progress: impl FnMut(f64, &str),
) -> Result<Vec<SweepPoint>, ReproduceError> {
    check_speeds(speeds)?;
    let mut out = Vec::new();
    for &v in speeds {
        let run = run_case(s, v, |law| progress(v, law))?;
        out.push(SweepPoint { speed: v, metrics: run.runs.into_iter().map(|r| r.metrics).collect() });
    }
    Ok(out)
}

/// Figures and table of a speed sweep: force error (max, RMS) and contact-lost time against
/// the peak joint-velocity norm, per law; and the speed at which each law first loses contact.
pub fn write_sweep(
    s: &Scenario,
    pts: &[SweepPoint],
    dir: &Path,
    title: &str,
) -> Result<String, ReproduceError> {
    let out_err = |p: &Path, m: String| ReproduceError::Output { path: p.display().to_string(), message: m };
    std::fs::create_dir_all(dir).map_err(|e| out_err(dir, e.to_string()))?;
    let nl = s.laws.len();
    let mut pmax = Panel { ylabel: "max |force error| [N]".into(), ..Default::default() };
    let mut prms = Panel { ylabel: "force error RMS [N]".into(), ..Default::default() };
    let mut plost = Panel { ylabel: "contact lost [s]".into(), ..Default::default() };
    let mut md = format!(
        "### {title}\n\nCase `{}`, path speed scaled; one row per law and speed.\n\n| law | speed × | peak ‖q̇‖ [rad/s] | peak tool speed [m/s] | force error max [N] | RMS [N] | contact lost [s] | torque sat. |\n|---|---|---|---|---|---|---|---|\n",
        s.name
    );
    for k in 0..nl {
        let name = &s.laws[k].name;
        let xs: Vec<f64> = pts.iter().map(|p| p.metrics[k].peak_qd_norm).collect();
        pmax.series.push(Series::new(
            name.clone(),
            xs.clone(),
            pts.iter().map(|p| p.metrics[k].force_max).collect(),
            k + 1,
        ));
        prms.series.push(Series::new(
            name.clone(),
            xs.clone(),
            pts.iter().map(|p| p.metrics[k].force_rms).collect(),
            k + 1,
        ));
        plost.series.push(Series::new(
            name.clone(),
            xs.clone(),
            pts.iter().map(|p| p.metrics[k].contact_lost).collect(),
            k + 1,
        ));
        for p in pts {
            let m = &p.metrics[k];
            let _ = writeln!(
                md,
                "| {name} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {} |",
                p.speed,
                m.peak_qd_norm,
                m.peak_speed,
                m.force_max,
                m.force_rms,
                m.contact_lost,
                m.torque_saturations
            );
        }
    }
    md.push('\n');
    for k in 0..nl {
        let first = pts.iter().find(|p| p.metrics[k].contact_lost > 0.0);
        let _ = match first {
            Some(p) => writeln!(
                md,
                "- **{}** first loses contact at speed × {:.2} (peak ‖q̇‖ {:.2} rad/s; ‖q̇‖ {:.2} rad/s at the first loss).",
                s.laws[k].name,
                p.speed,
                p.metrics[k].peak_qd_norm,
                p.metrics[k].qd_norm_at_first_loss.unwrap_or(f64::NAN)
            ),
            None => writeln!(
                md,
                "- **{}** keeps contact at every speed of the sweep (up to peak ‖q̇‖ {:.2} rad/s).",
                s.laws[k].name,
                pts.iter().map(|p| p.metrics[k].peak_qd_norm).fold(0.0, f64::max)
            ),
        };
    }
    let stem = dir.join(format!("{}_sweep", slug(title)));
    let fig = Figure {
        title: format!("{title}: {} vs peak joint-velocity norm", s.name),
        xlabel: "peak ‖q̇‖ [rad/s]".into(),
        panels: vec![pmax, prms, plost],
    };
    save_figure(&fig, &stem, 900).map_err(|e| out_err(&stem, e.to_string()))?;
    let _ = writeln!(
        md,
        "\n![{title}]({}.png)\n",
        stem.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default()
    );
    Ok(md)
}

/// Copy the key figures to `docs/results/` and replace the README's block between
/// `<!-- results:begin -->` and `<!-- results:end -->` with the report (figure links rewritten).
pub fn update_readme(out: &Path, report: &str) -> Result<(), ReproduceError> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let docs = root.join("docs").join("results");
    let io = |p: &Path, e: std::io::Error| ReproduceError::Output {
        path: p.display().to_string(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(&docs).map_err(|e| io(&docs, e))?;
    let mut body = String::new();
    for line in report.lines() {
        if let Some(rest) = line.strip_prefix("![") {
            // ![alt](file.png): copy the figure, link it from docs/results
            if let (Some(a), Some(b)) = (rest.find("]("), rest.rfind(')')) {
                let file = &rest[a + 2..b];
                // the key figures only (force tracking, sweeps); the rest stay in the report
                if !(file.ends_with("_force.png") || file.ends_with("_speed_sweep.png")) {
                    continue;
                }
                let src = out.join(file);
                let dst = docs.join(file);
                std::fs::copy(&src, &dst).map_err(|e| io(&src, e))?;
                body.push_str(&format!("![{}](docs/results/{file})\n", &rest[..a]));
                continue;
            }
        }
        if line.starts_with("# ") || line.starts_with("Generated by") || line.starts_with("Wall time") {
            continue;
        }
        body.push_str(line);
        body.push('\n');
    }
    let readme = root.join("README.md");
    let text = std::fs::read_to_string(&readme).map_err(|e| io(&readme, e))?;
    let (b, e) = ("<!-- results:begin -->", "<!-- results:end -->");
    let (Some(i), Some(j)) = (text.find(b), text.find(e)) else {
        return Err(ReproduceError::Output {
            path: readme.display().to_string(),
            message: format!("no {b} … {e} block"),
        });
    };
    let new = format!(
        "{}{b}\n<!-- generated by `cargo run --release --example reproduce -- --update-readme`; do not edit -->\n{body}{}",
        &text[..i],
        &text[j..]
    );
    std::fs::write(&readme, new).map_err(|e| io(&readme, e))
}
