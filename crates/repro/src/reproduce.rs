//! The reproduction of Simulation #1 and Experiments 1–4: run a scenario's laws on the
//! simulated LWR IV+, write CSV logs, figures shaped like the paper's and a metrics table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use lwr_sim::{Log, Simulator};
use rbd::FrameId;

use crate::metrics::{self, Metrics};
use crate::plot::{Figure, Panel, Series, XyFigure, intervals, save_figure, save_figure_x, save_xy};
use crate::scenario::{Built, MapSpec, Scenario, ScenarioError};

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
    /// `--only` named a case that no scenario file of the folder has.
    #[error("no case named {wanted} in {dir} (available: {available})")]
    NoSuchCase {
        /// The names not found, comma separated.
        wanted: String,
        /// The folder searched.
        dir: String,
        /// The cases the folder has, comma separated.
        available: String,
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
    /// The path speed factor of the runs.
    pub speed: f64,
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
        // at rest on the surface, the pad already carrying F_des(0) (a consistent start)
        let f0 = s.reference.force.eval(0.0).x;
        let start = sim.pressed_state(&built.q0, f0).map_err(sim_err)?;
        match sim.run_from_partial(ctrl.as_mut(), &start, s.duration) {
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

/// The contact-lost intervals inside the plotted time range (what the figures shade).
fn lost_intervals(log: &Log) -> Vec<(f64, f64)> {
    let k = first(log);
    intervals(&log.t[k..], &log.in_contact[k..])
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
    for r in case.runs.iter().filter(|r| r.error.is_none()) {
        let m = &r.metrics;
        if let (Some(t), Some([q, v, w]), Some([mean, lo, hi])) =
            (m.first_loss, m.liftoff_speeds, m.qd_norm_at_liftoffs)
        {
            let _ = writeln!(
                md,
                "\n*{}*: {} lift-offs ({:.3} s without contact), at ‖q̇‖ {mean:.2} rad/s (mean; {lo:.2}–{hi:.2}); the first at t = {t:.3} s, after ‖q̇‖ had reached {q:.2} rad/s (tool {v:.3} m/s, rotation {w:.2} rad/s).",
                r.law, m.liftoffs, m.contact_lost
            );
        }
    }
    for r in case.runs.iter().filter(|r| r.error.is_none() && !r.metrics.validity.physical) {
        let _ = writeln!(
            md,
            "\n*{}*: **not physical** ({}): its numbers are not a result.",
            r.law,
            r.metrics.validity.reasons.join("; ")
        );
    }
    for (k, r) in case.runs.iter().enumerate() {
        if let Some(e) = &r.error {
            let at = r.failed_at.unwrap_or(0.0);
            let _ = writeln!(
                md,
                "\n*{}*: run stopped: {e}\nfailed_at = {at} s (log up to the failure: `{}`)",
                r.law,
                law_csv_name(&name, k, &r.law, true)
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
        let p = dir.join(law_csv_name(&name, k, &r.law, !suffix.is_empty()));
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
        for (a, b) in lost_intervals(log) {
            force.shaded.push((a, b, c));
            err.shaded.push((a, b, c));
        }
    }
    let lost = logs.iter().any(|l| !lost_intervals(l.2).is_empty());
    let shaded_note = if lost { " (shaded: contact lost)" } else { "" };
    let stem = dir.join(format!("{name}_force"));
    save_figure(
        &Figure {
            title: format!("{}: contact force{shaded_note}", s.name),
            xlabel: "t [s]".into(),
            panels: vec![force.clone(), err],
        },
        &stem,
        1000,
    )
    .map_err(|e| out_err(&stem, e.to_string()))?;
    // motion: position error, speeds, joint-velocity norm, tool–surface deviation (Fig. 4, 7, 8)
    let mut pe = Panel { ylabel: "|p − p_des| [mm]".into(), ..Default::default() };
    for &(c, name, log) in &logs {
        pe.series.push(Series::new(
            name,
            tcol(log),
            col(log, |i| 1e3 * dist(log.tool_p[i], log.p_des[i])),
            c,
        ));
    }
    let speeds = speed_panels(case, &logs, tool);
    let stem = dir.join(format!("{name}_motion"));
    save_figure(
        &Figure {
            title: format!("{}: motion", s.name),
            xlabel: "t [s]".into(),
            panels: std::iter::once(pe).chain(speeds.iter().cloned()).collect(),
        },
        &stem,
        1000,
    )
    .map_err(|e| out_err(&stem, e.to_string()))?;
    // Fig. 8 of the paper in one figure: force with the lift-off phases shaded, tool speed,
    // rotation, ‖q̇‖, normal deviation (the panels above, not recomputed)
    let fig8 = Figure {
        title: format!("{}{shaded_note}", s.name),
        xlabel: "t [s]".into(),
        panels: std::iter::once(force).chain(speeds).collect(),
    };
    let stem = dir.join(format!("{name}_overview"));
    save_figure(&fig8, &stem, 1000).map_err(|e| out_err(&stem, e.to_string()))?;
    let _ = writeln!(md, "\n![{} overview]({name}_overview.png)", s.name);
    md.push_str(&mechanism(case, dir, &name)?);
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

/// The panels of the paper's Fig. 8 after the force: tool speed ‖ṗ‖, rotational speed ‖ω‖,
/// ‖q̇‖ and the tool–surface deviation Φ, every law, its contact-lost phases shaded.
fn speed_panels(case: &CaseRun, logs: &[(usize, &str, &Log)], tool: FrameId) -> [Panel; 4] {
    let mut sp = Panel { ylabel: "‖ṗ‖ [m/s]".into(), ..Default::default() };
    let mut rs = Panel { ylabel: "‖ω‖ [rad/s]".into(), ..Default::default() };
    let mut qn = Panel { ylabel: "‖q̇‖ [rad/s]".into(), ..Default::default() };
    let mut dev = Panel { ylabel: "Φ (tool–surface) [mm]".into(), ..Default::default() };
    for &(c, name, log) in logs {
        let t = tcol(log);
        sp.series.push(Series::new(name, t.clone(), col(log, |i| norm(log.tool_v[i])), c));
        let (rot, qdn) = (metrics::rot_speeds(log, &case.built.plant_model, tool), metrics::qd_norms(log));
        rs.series.push(Series::new(name, t.clone(), rot[first(log)..].to_vec(), c));
        qn.series.push(Series::new(name, t.clone(), qdn[first(log)..].to_vec(), c));
        dev.series.push(Series::new(name, t, col(log, |i| 1e3 * log.phi[i]), c));
        for (a, b) in lost_intervals(log) {
            for p in [&mut sp, &mut rs, &mut qn, &mut dev] {
                p.shaded.push((a, b, c));
            }
        }
    }
    [sp, rs, qn, dev]
}

/// Seconds before each lift-off over which [`mechanism`] averages the missing terms.
const PRE_LIFTOFF: f64 = 0.02;

/// Which term of eq. 19 a law that lost contact was missing: the proposed law of the case
/// (its first `hybrid` law, without force feedback) is replayed along the logged states of each
/// law that lost contact, and its model terms (the control coupling −Λ_Φ J_Φ M⁻¹(J_ẋᵀF_ẋ +
/// J_vᵀF_v) and the velocity term Λ_Φ(J_Φ M⁻¹C − J̇_Φ)q̇) are averaged over the
/// [`PRE_LIFTOFF`] s before each lift-off: a positive mean is pressing force the proposed law
/// would have added and the other law did not command. The external-force term needs the
/// measured free forces, which the log does not keep: not replayed. Writes
/// `<case>_eq19_terms.png` and returns the report's paragraph (empty when no law lost contact
/// or the case has no hybrid law).
fn mechanism(case: &CaseRun, dir: &Path, name: &str) -> Result<String, ReproduceError> {
    use crate::scenario::LawKind;
    let s = &case.scenario;
    let Some(hybrid) = s.laws.iter().find(|l| l.kind == LawKind::Hybrid) else { return Ok(String::new()) };
    let spec =
        crate::scenario::LawSpec { force_feedback: Default::default(), activation: None, ..hybrid.clone() };
    let mut md = String::new();
    let mut panels = Vec::new();
    for (k, r) in case.runs.iter().enumerate() {
        let Some(log) =
            r.log.as_ref().filter(|_| r.metrics.contact_lost > 0.0 && s.laws[k].kind != LawKind::Hybrid)
        else {
            continue;
        };
        let mut ctrl = s.make_controller(&case.built, &spec, case.speed)?;
        let n = log.n;
        let mut tau = nalgebra::DVector::zeros(n);
        let (mut coupling, mut velocity) = (Vec::with_capacity(log.len()), Vec::with_capacity(log.len()));
        for i in 0..log.len() {
            let q = nalgebra::DVector::from_column_slice(log.joint_row(&log.q, i));
            let qd = nalgebra::DVector::from_column_slice(log.joint_row(&log.qd, i));
            let input = control::ControlInput::new(log.t[i], &q, &qd);
            match ctrl.step(&input, &mut tau) {
                Ok(()) => {
                    let d = ctrl.diagnostics();
                    coupling.push(d.terms.coupling);
                    velocity.push(d.terms.velocity);
                }
                Err(_) => {
                    coupling.push(f64::NAN);
                    velocity.push(f64::NAN);
                }
            }
        }
        // mean of each term over the window before every lift-off inside the metrics window
        let window = (PRE_LIFTOFF / (log.t[1] - log.t[0])).round().max(1.0) as usize;
        let (mut sum_c, mut sum_v, mut count) = (0.0, 0.0, 0usize);
        for i in 1..log.len() {
            if log.t[i] >= s.metrics.from && log.in_contact[i - 1] && !log.in_contact[i] {
                for j in i.saturating_sub(window)..i {
                    if coupling[j].is_finite() && velocity[j].is_finite() {
                        sum_c += coupling[j];
                        sum_v += velocity[j];
                        count += 1;
                    }
                }
            }
        }
        if count == 0 {
            continue;
        }
        let (mc, mv) = (sum_c / count as f64, sum_v / count as f64);
        let rms = |v: &[f64]| {
            let w: Vec<f64> = v
                .iter()
                .zip(&log.t)
                .filter(|(x, t)| **t >= s.metrics.from && x.is_finite())
                .map(|(x, _)| *x)
                .collect();
            (w.iter().map(|x| x * x).sum::<f64>() / w.len().max(1) as f64).sqrt()
        };
        let (damage, value) =
            if mc.abs() >= mv.abs() { ("the control coupling", mc) } else { ("the velocity term", mv) };
        let _ = writeln!(
            md,
            "\n**Why *{}* lost contact** (eq. 19 replayed along its run, {} lift-offs): in the {:.0} ms before each lift-off the proposed law would have added on average **{:+.2} N** of pressing force through the control coupling −Λ_Φ J_Φ M⁻¹(J_ẋᵀF_ẋ + J_vᵀF_v) and **{:+.2} N** through the velocity term Λ_Φ(J_Φ M⁻¹C − J̇_Φ)q̇ (RMS over the run {:.2} N and {:.2} N; F_des = {:.1} N). The larger missing term is {damage} ({value:+.2} N).",
            r.law,
            r.metrics.liftoffs,
            1e3 * PRE_LIFTOFF,
            mc,
            mv,
            rms(&coupling),
            rms(&velocity),
            s.reference.force.eval(s.metrics.from).x,
        );
        let c = k + 1;
        let mut f = Panel { ylabel: format!("{}: force [N]", r.law), ..Default::default() };
        f.series.push(Series::new("desired", tcol(log), col(log, |i| log.f_des[i]), 0).dashed());
        f.series.push(Series::new(r.law.clone(), tcol(log), col(log, |i| log.f_true[i]), c));
        let mut t = Panel { ylabel: "missing terms [N]".into(), ..Default::default() };
        t.series.push(Series::new(
            "control coupling (replayed)",
            tcol(log),
            coupling[first(log)..].to_vec(),
            4,
        ));
        t.series.push(Series::new("velocity term (replayed)", tcol(log), velocity[first(log)..].to_vec(), 5));
        for (a, b) in lost_intervals(log) {
            f.shaded.push((a, b, c));
            t.shaded.push((a, b, c));
        }
        panels.push(f);
        panels.push(t);
    }
    if panels.is_empty() {
        return Ok(md);
    }
    let stem = dir.join(format!("{name}_eq19_terms"));
    let fig = Figure {
        title: format!("{}: the terms of eq. 19 the lift-offs miss (shaded: contact lost)", s.name),
        xlabel: "t [s]".into(),
        panels,
    };
    save_figure(&fig, &stem, 1000)
        .map_err(|e| ReproduceError::Output { path: stem.display().to_string(), message: e.to_string() })?;
    let _ = writeln!(md, "\n![{} eq. 19 terms]({name}_eq19_terms.png)", s.name);
    Ok(md)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

/// A readable, file-name-safe version of a label: ASCII letters and digits in lower case, every
/// run of other characters one `_`, none at either end (`"proposed + PI (eq. 20)"` →
/// `proposed_pi_eq_20`); `law` when nothing is left.
pub fn slug(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.is_empty() && !out.ends_with('_') {
            out.push('_');
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    if out.is_empty() { "law".into() } else { out }
}

/// The CSV log of law `k` of a case: `<case stem>_<k>_<law slug>.csv`, `…_failed.csv` for the
/// log of a run that stopped early.
pub fn law_csv_name(case_stem: &str, k: usize, law: &str, failed: bool) -> String {
    format!("{case_stem}_{k}_{}{}.csv", slug(law), if failed { "_failed" } else { "" })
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

/// Figures and table of a speed sweep: force error (max, RMS; log axes) and contact-lost time
/// against the peak joint-velocity norm, per law, runs that were not physical crossed out; and
/// per law the speed at which it first loses contact, from the physical runs only.
pub fn write_sweep(
    s: &Scenario,
    pts: &[SweepPoint],
    dir: &Path,
    title: &str,
) -> Result<String, ReproduceError> {
    let out_err = |p: &Path, m: String| ReproduceError::Output { path: p.display().to_string(), message: m };
    std::fs::create_dir_all(dir).map_err(|e| out_err(dir, e.to_string()))?;
    let nl = s.laws.len();
    let mut pmax = Panel { ylabel: "max |force error| [N]".into(), log_y: true, ..Default::default() };
    let mut prms = Panel { ylabel: "force error RMS [N]".into(), log_y: true, ..Default::default() };
    let mut plost = Panel { ylabel: "contact lost [s]".into(), ..Default::default() };
    let mut md = format!(
        "### {title}\n\nCase `{}`, path speed scaled; one row per law and speed; a run that was not physical is struck through (crossed in the figure) and is not a result.\n\n| law | speed × | peak ‖q̇‖ [rad/s] | peak tool speed [m/s] | force error max [N] | RMS [N] | contact lost [s] | torque sat. | physical |\n|---|---|---|---|---|---|---|---|---|\n",
        s.name
    );
    for k in 0..nl {
        let name = &s.laws[k].name;
        let xs: Vec<f64> = pts.iter().map(|p| p.metrics[k].peak_qd_norm).collect();
        let crossed: Vec<bool> = pts.iter().map(|p| !p.metrics[k].validity.physical).collect();
        let series = |f: fn(&Metrics) -> f64| {
            Series::new(name.clone(), xs.clone(), pts.iter().map(|p| f(&p.metrics[k])).collect(), k + 1)
                .with_crossed(crossed.clone())
        };
        pmax.series.push(series(|m| m.force_max));
        prms.series.push(series(|m| m.force_rms));
        plost.series.push(series(|m| m.contact_lost));
        for p in pts {
            let m = &p.metrics[k];
            let law = if m.validity.physical { name.clone() } else { format!("~~{name}~~") };
            let _ = writeln!(
                md,
                "| {law} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |",
                p.speed,
                m.peak_qd_norm,
                m.peak_speed,
                m.force_max,
                m.force_rms,
                m.contact_lost,
                m.torque_saturations,
                m.validity.cell()
            );
        }
    }
    md.push('\n');
    for k in 0..nl {
        let law = &s.laws[k].name;
        let physical: Vec<&SweepPoint> = pts.iter().filter(|p| p.metrics[k].validity.physical).collect();
        let first = physical.iter().find(|p| p.metrics[k].contact_lost > 0.0);
        let _ = match (first, physical.last()) {
            (_, None) => writeln!(md, "- **{law}**: no run of the sweep was physical."),
            (Some(p), _) => {
                let m = &p.metrics[k];
                let [q, v, w] = m.liftoff_speeds.unwrap_or([f64::NAN; 3]);
                let [mean, lo, hi] = m.qd_norm_at_liftoffs.unwrap_or([f64::NAN; 3]);
                writeln!(
                    md,
                    "- **{law}** first loses contact at speed × {:.2}: {} lift-offs at ‖q̇‖ {mean:.2} rad/s (mean; {lo:.2}–{hi:.2}), after ‖q̇‖ had reached {q:.2} rad/s (tool {v:.3} m/s, rotation {w:.2} rad/s; peak ‖q̇‖ of the run {:.2} rad/s).",
                    p.speed, m.liftoffs, m.peak_qd_norm,
                )
            }
            (None, Some(_)) => writeln!(
                md,
                "- **{law}** keeps contact in every physical run of the sweep (up to peak ‖q̇‖ {:.2} rad/s).",
                physical.iter().map(|p| p.metrics[k].peak_qd_norm).fold(0.0, f64::max)
            ),
        };
        let invalid: Vec<String> = pts
            .iter()
            .filter(|p| !p.metrics[k].validity.physical)
            .map(|p| format!("× {:.2}", p.speed))
            .collect();
        if !invalid.is_empty() {
            let _ = writeln!(md, "  Not physical at speed {}.", invalid.join(", "));
        }
    }
    let stem = dir.join(slug(title));
    let any_crossed = pts.iter().any(|p| p.metrics.iter().any(|m| !m.validity.physical));
    let fig = Figure {
        title: format!("{title}{}", if any_crossed { " (×: not physical)" } else { "" }),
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

/// Copy the key figures from the output folder `out` to `<root>/docs/results/` and replace the
/// block between `<!-- results:begin -->` and `<!-- results:end -->` of `<root>/README.md` with
/// the report (figure links rewritten). `root` is a checkout of this repository.
pub fn update_readme(root: &Path, out: &Path, report: &str) -> Result<(), ReproduceError> {
    let docs = root.join("docs").join("results");
    let io = |p: &Path, e: std::io::Error| ReproduceError::Output {
        path: p.display().to_string(),
        message: e.to_string(),
    };
    let readme = root.join("README.md");
    let text = std::fs::read_to_string(&readme).map_err(|e| ReproduceError::Output {
        path: readme.display().to_string(),
        message: format!("{e} (--update-readme runs from the root of a checkout of this repository)"),
    })?;
    let (b, e) = ("<!-- results:begin -->", "<!-- results:end -->");
    let (Some(i), Some(j)) = (text.find(b), text.find(e)) else {
        return Err(ReproduceError::Output {
            path: readme.display().to_string(),
            message: format!("no {b} … {e} block (is this the repository's README?)"),
        });
    };
    std::fs::create_dir_all(&docs).map_err(|e| io(&docs, e))?;
    let mut body = String::new();
    for line in report.lines() {
        if let Some(rest) = line.strip_prefix("![") {
            // ![alt](file.png): copy the figure, link it from docs/results
            if let (Some(a), Some(b)) = (rest.find("]("), rest.rfind(')')) {
                let file = &rest[a + 2..b];
                // the key figures only (force tracking, Fig. 8 overviews of the lift-offs and
                // their eq. 19 terms, sweeps, maps); the rest stay in the report
                let key =
                    ["_force.png", "_speed_sweep.png", "_eq19_terms.png"].iter().any(|k| file.ends_with(k))
                        || file.contains("_map_over_")
                        || (file.ends_with("_overview.png") && file.starts_with("exp3"));
                if !key {
                    continue;
                }
                let src = out.join(file);
                let dst = docs.join(file);
                std::fs::copy(&src, &dst).map_err(|e| io(&src, e))?;
                body.push_str(&format!("![{}](docs/results/{file})\n", &rest[..a]));
                continue;
            }
        }
        if line.starts_with("# ") || line.starts_with("Generated by") {
            continue;
        }
        body.push_str(line);
        body.push('\n');
    }
    let new = format!(
        "{}{b}\n<!-- generated by `cargo run --release -- reproduce --update-readme`; do not edit -->\n{body}{}",
        &text[..i],
        &text[j..]
    );
    std::fs::write(&readme, new).map_err(|e| io(&readme, e))
}

/// The scenarios of `dir` to run: every `.toml` file (sorted), or with `only` (comma separated
/// names) the named cases only. A file `<name>.toml` is read first; other files are read only
/// for names not found that way, and those that do not parse are then skipped with a message
/// through `warn`. A name no file has is a [`ReproduceError::NoSuchCase`] listing the available
/// cases.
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

/// The case with only the laws a map runs, on the map's plant and model when it has them.
fn map_laws(s: &Scenario, m: &MapSpec) -> Scenario {
    let mut x = s.clone();
    if !m.laws.is_empty() {
        x.laws.retain(|l| m.laws.contains(&l.name));
    }
    if let Some(p) = &m.plant {
        x.plant = p.clone();
    }
    // the map's robot; a "reflected_motor" armature is resolved when each point is built
    if let Some(model) = &m.model {
        x.model = model.clone();
    }
    x
}

/// One value of a robustness map: the speed sweep at that value.
#[derive(Clone, Debug)]
pub struct MapRow {
    /// The parameter's value.
    pub value: f64,
    /// The sweep (metrics per law, in the map's law order).
    pub points: Vec<SweepPoint>,
}

/// Run a robustness map: for every value of `m.parameter`, the speed sweep `m.speeds` of the
/// laws `m.laws`. `progress(value, speed, law)` before each run.
pub fn run_map(
    s: &Scenario,
    m: &MapSpec,
    mut progress: impl FnMut(f64, f64, &str),
) -> Result<(Scenario, Vec<MapRow>), ReproduceError> {
    let base = map_laws(s, m);
    let mut rows = Vec::new();
    for &value in &m.values {
        let x = base.with_parameter(m.parameter, value)?;
        let points = speed_sweep(&x, &m.speeds, |v, law| progress(value, v, law))?;
        rows.push(MapRow { value, points });
    }
    Ok((base, rows))
}

/// The highest peak ‖q̇‖ of a physical run that kept contact, among `pts` for law `k`
/// (None: no such run).
fn held_up_to(pts: &[SweepPoint], k: usize) -> Option<f64> {
    pts.iter()
        .map(|p| &p.metrics[k])
        .filter(|m| m.validity.physical && m.contact_lost == 0.0)
        .map(|m| m.peak_qd_norm)
        .fold(None, |a, b| Some(a.map_or(b, |a: f64| a.max(b))))
}

/// Figure and table of a robustness map: per law and value, the highest peak ‖q̇‖ with contact
/// held (physical runs only), the first speed that lost contact and the speeds that were not
/// physical; the figure draws the held ‖q̇‖ against the parameter, one line per law.
pub fn write_map(s: &Scenario, m: &MapSpec, rows: &[MapRow], dir: &Path) -> Result<String, ReproduceError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| ReproduceError::Output { path: dir.display().to_string(), message: e.to_string() })?;
    let title = format!(
        "{} map over {}{}",
        s.name,
        m.parameter.label().split(" [").next().unwrap_or("").trim_end_matches(" ×"),
        if m.label.is_empty() { String::new() } else { format!(" ({})", m.label) }
    );
    let mut md = format!(
        "### {title}\n\nCase `{}`, {} × path speed {}; a cell is the highest peak ‖q̇‖ \\[rad/s\\] of a physical run that kept contact (— none), then the first speed factor that lost contact.\n\n| {} |",
        s.name,
        m.parameter.label(),
        m.speeds.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", "),
        m.parameter.label()
    );
    for l in &s.laws {
        let _ = write!(md, " {} |", l.name);
    }
    md.push_str("\n|---|");
    md.push_str(&"---|".repeat(s.laws.len()));
    md.push('\n');
    let mut held = Panel { ylabel: "held up to ‖q̇‖ [rad/s]".into(), ..Default::default() };
    let mut err = Panel { ylabel: "max |error| at × 1 [N]".into(), log_y: true, ..Default::default() };
    for row in rows {
        let _ = write!(md, "| {} |", row.value);
        for k in 0..s.laws.len() {
            let h = held_up_to(&row.points, k).map_or("—".to_owned(), |v| format!("{v:.2}"));
            let lost = row
                .points
                .iter()
                .find(|p| p.metrics[k].validity.physical && p.metrics[k].contact_lost > 0.0)
                .map_or(String::new(), |p| format!(", lost at × {}", p.speed));
            let bad: Vec<String> = row
                .points
                .iter()
                .filter(|p| !p.metrics[k].validity.physical)
                .map(|p| format!("{}", p.speed))
                .collect();
            let bad = if bad.is_empty() {
                String::new()
            } else {
                format!(", not physical at × {}", bad.join(", "))
            };
            let _ = write!(md, " {h}{lost}{bad} |");
        }
        md.push('\n');
    }
    md.push('\n');
    // what the map says, per law: the range of the held ‖q̇‖ over the parameter
    for (k, l) in s.laws.iter().enumerate() {
        let held: Vec<(f64, Option<f64>)> =
            rows.iter().map(|r| (r.value, held_up_to(&r.points, k))).collect();
        let lost_any = rows.iter().any(|r| {
            r.points.iter().any(|p| p.metrics[k].validity.physical && p.metrics[k].contact_lost > 0.0)
        });
        let known: Vec<(f64, f64)> = held.iter().filter_map(|&(x, h)| h.map(|h| (x, h))).collect();
        let (lo, hi) = (
            known.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)),
            known.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)),
        );
        let _ = match (lo, hi) {
            (Some(lo), Some(hi)) if !lost_any => writeln!(
                md,
                "- **{}** never loses contact in a physical run of the map, whatever the value: its fastest physical runs reach ‖q̇‖ {:.2}–{:.2} rad/s (the map's top speed or the joint-velocity limits end it, not a lift-off).",
                l.name, lo.1, hi.1
            ),
            (Some(lo), Some(hi)) if hi.1 - lo.1 <= 0.05 * hi.1 => writeln!(
                md,
                "- **{}** holds contact up to ‖q̇‖ {:.2}–{:.2} rad/s: the {} does not move the limit (within 5 %) where contact holds at all.",
                l.name,
                lo.1,
                hi.1,
                m.parameter.label().split(" [").next().unwrap_or(""),
            ),
            (Some(lo), Some(hi)) => writeln!(
                md,
                "- **{}** holds contact up to ‖q̇‖ {:.2} rad/s at {} = {} and only {:.2} rad/s at {}.",
                l.name,
                hi.1,
                m.parameter.label().split(" [").next().unwrap_or(""),
                hi.0,
                lo.1,
                lo.0
            ),
            _ => writeln!(md, "- **{}** holds contact in no physical run of the map.", l.name),
        };
        let none: Vec<String> =
            held.iter().filter(|(_, h)| h.is_none()).map(|(x, _)| format!("{x}")).collect();
        if !none.is_empty() && !known.is_empty() {
            let _ = writeln!(
                md,
                "  At {} = {} no physical run kept contact, at any speed of the map.",
                m.parameter.label().split(" [").next().unwrap_or(""),
                none.join(", ")
            );
        }
    }
    let xs: Vec<f64> = rows.iter().map(|r| r.value).collect();
    for (k, l) in s.laws.iter().enumerate() {
        held.series.push(
            Series::new(
                l.name.clone(),
                xs.clone(),
                rows.iter().map(|r| held_up_to(&r.points, k).unwrap_or(0.0)).collect(),
                k + 1,
            )
            .with_markers(),
        );
        // the run at the nominal speed (or the closest factor)
        let nominal = |r: &MapRow| {
            r.points
                .iter()
                .min_by(|a, b| (a.speed - 1.0).abs().total_cmp(&(b.speed - 1.0).abs()))
                .map(|p| (p.metrics[k].force_max, !p.metrics[k].validity.physical))
        };
        let (e, crossed): (Vec<f64>, Vec<bool>) =
            rows.iter().map(|r| nominal(r).unwrap_or((f64::NAN, true))).unzip();
        err.series.push(Series::new(l.name.clone(), xs.clone(), e, k + 1).with_crossed(crossed));
    }
    let stem = dir.join(slug(&title));
    let fig = Figure { title: title.clone(), xlabel: m.parameter.label().into(), panels: vec![held, err] };
    save_figure_x(&fig, &stem, 900, m.parameter.logarithmic())
        .map_err(|e| ReproduceError::Output { path: stem.display().to_string(), message: e.to_string() })?;
    let _ = writeln!(
        md,
        "\n![{title}]({}.png)\n",
        stem.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default()
    );
    Ok(md)
}

/// What [`run_cases`] wrote and found.
#[derive(Debug)]
pub struct Outcome {
    /// `report.md`: every case's table, notes and figure links; deterministic (the same inputs
    /// give the same bytes: no times, no paths outside the output folder).
    pub report: String,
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
    let mut report = format!("# Reproduction report\n\nGenerated by `{generated_by}`; do not edit.\n\n");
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
        report.push_str(&write_case(&case, dir)?);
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
                    report.push_str(&write_sweep(s, &pts, dir, &format!("{} speed sweep", s.name))?);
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
                        report.push_str(&write_map(&base, m, &rows, dir)?);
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
        std::fs::write(&p, text)
            .map_err(|e| ReproduceError::Output { path: p.display().to_string(), message: e.to_string() })
    };
    write("report.md", &report)?;
    let json_text = serde_json::to_string_pretty(&summary)
        .map_err(|e| ReproduceError::Output { path: "summary.json".into(), message: e.to_string() })?;
    write("summary.json", &(json_text + "\n"))?;
    Ok(Outcome { report, summary, failed, not_physical, timings })
}

/// The variants of the robustness sweep (beyond the paper): the case as written, the
/// controller's model with every inertia × 0.9 and × 1.1, the pad stiffness at 1000 and
/// 10 000 N/m (compliant contact only) and the F/T sensor noise at σ = 0.5 and 2 N (F/T sensor
/// only).
pub fn robustness_variants(s: &Scenario) -> Vec<(String, Scenario)> {
    use lwr_sim::config::{ContactConfig, SensorConfig};
    let mut v = vec![("nominal".to_owned(), s.clone())];
    for scale in [0.9, 1.1] {
        let mut x = s.clone();
        x.model.controller_inertia_scale = scale;
        v.push((format!("controller mass × {scale}"), x));
    }
    for k in [1000.0, 10000.0] {
        let mut x = s.clone();
        if let ContactConfig::Compliant(c) = &mut x.plant.contact {
            c.stiffness = k;
            v.push((format!("pad stiffness {k} N/m"), x));
        }
    }
    for noise in [0.5, 2.0] {
        let mut x = s.clone();
        if let SensorConfig::ForceTorque(f) = &mut x.plant.sensor {
            f.noise = noise;
            v.push((format!("F/T noise σ = {noise} N"), x));
        }
    }
    v
}

/// Run every [`robustness_variants`] of `s`; returns the markdown report (one metrics table per
/// variant) and whether any law failed. `progress(label)` is called before each law run.
pub fn robustness_sweep(
    s: &Scenario,
    mut progress: impl FnMut(&str),
) -> Result<(String, bool), ReproduceError> {
    let f_des = s.reference.force.eval(s.metrics.from).x;
    let mut md = format!("# Robustness sweep of `{}`\n\n", s.name);
    let mut failed = false;
    for (label, v) in robustness_variants(s) {
        let run = run_case(&v, 1.0, |law| progress(&format!("{label} / {law}")))?;
        failed |= run.runs.iter().any(|r| r.error.is_some());
        let rows: Vec<_> = run.runs.iter().map(|r| r.metrics.clone()).collect();
        let _ = writeln!(md, "## {label}\n\n{}", metrics::table(&rows, f_des));
        for r in run.runs.iter().filter(|r| r.error.is_some()) {
            let _ = writeln!(md, "*{}*: run stopped: {}\n", r.law, r.error.as_deref().unwrap_or(""));
        }
    }
    Ok((md, failed))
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
