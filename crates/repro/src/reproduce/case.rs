//! A case's section of the report and its figures: the metrics table and notes, the CSV logs,
//! force, motion, Fig. 8 overview, path on the surface, and the eq. 19 terms of the lift-offs.

use std::fmt::Write as _;
use std::path::Path;

use lwr_sim::Log;
use rbd::FrameId;

use super::output::{file_stem, law_csv_name};
use super::panels;
use super::run::CaseRun;
use super::{FigureLink, ReproduceError, Section};
use crate::metrics::{self, ContactState, Metrics};
use crate::palette::{Dash, Role, case_styles};
use crate::plot::{Figure, Panel, Series, Shade, ShadeKind, XyFigure, save_figure, save_xy};
use crate::scenario::ScenarioError;

/// Figures start after the first ticks (the rigid contact's start-up transient at t = 0 would
/// set the scale otherwise).
const PLOT_FROM: f64 = 0.01;

pub(super) fn first(log: &Log) -> usize {
    log.t.iter().position(|&t| t >= PLOT_FROM).unwrap_or(0)
}

pub(super) fn col(log: &Log, f: impl Fn(usize) -> f64) -> Vec<f64> {
    (first(log)..log.len()).map(f).collect()
}

pub(super) fn tcol(log: &Log) -> Vec<f64> {
    log.t[first(log)..].to_vec()
}

/// The contact-lost intervals inside the plotted time range, what the figures shade in the
/// law's colour `color`: each maximal run of ticks in one [`ContactState`] other than
/// pressed, a lift-off (Φ > 0) or the pad unloaded.
pub(super) fn loss_shades(log: &Log, color: usize) -> Vec<Shade> {
    let mut out: Vec<Shade> = Vec::new();
    let mut open: Option<(usize, ContactState)> = None;
    let end = |out: &mut Vec<Shade>, a: usize, b: usize, st: ContactState| {
        let kind = if st == ContactState::Separated { ShadeKind::LiftOff } else { ShadeKind::Unloaded };
        out.push(Shade { from: log.t[a], to: log.t[b].max(log.t[a]), color, kind });
    };
    for i in first(log)..log.len() {
        let st = ContactState::of(log, i);
        match open {
            Some((a, o)) if o != st => {
                end(&mut out, a, i - 1, o);
                open = (st != ContactState::Pressed).then_some((i, st));
            }
            None if st != ContactState::Pressed => open = Some((i, st)),
            _ => {}
        }
    }
    if let Some((a, o)) = open {
        end(&mut out, a, log.len() - 1, o);
    }
    out
}

/// A case's logged laws: (the law's line style, its name, its log), in the scenario's order.
pub(super) type Logs<'a> = Vec<((Role, Dash), &'a str, &'a Log)>;

/// The logs of a case's runs that have one, each with its law's palette style.
pub(super) fn case_logs(case: &CaseRun) -> Logs<'_> {
    let styles = case_styles(&case.scenario.laws);
    case.runs
        .iter()
        .zip(styles)
        .filter_map(|(r, st)| r.log.as_ref().map(|l| (st, r.law.as_str(), l)))
        .collect()
}

/// Surface coordinates of world points, through a fresh surface of the case: scaled to metres
/// (`scaled`) or as the surface defines them (a cylinder's angle β \[rad\] and axial x \[m\]).
/// A point the surface cannot project is NaN (a gap in a figure).
pub(super) fn surface_coordinates(case: &CaseRun, pts: &[[f64; 3]], scaled: bool) -> (Vec<f64>, Vec<f64>) {
    let Ok(surface) = case.scenario.make_surface(&case.built) else { return (Vec::new(), Vec::new()) };
    let sc = if scaled { surface.coordinate_scale() } else { [1.0, 1.0] };
    let mut sp = constraints::SurfacePoint::default();
    let (mut u, mut v) = (Vec::new(), Vec::new());
    for p in pts {
        if surface.query(&nalgebra::Vector3::from(*p), &mut sp).is_ok() {
            u.push(sp.uv.x * sc[0]);
            v.push(sp.uv.y * sc[1]);
        } else {
            u.push(f64::NAN);
            v.push(f64::NAN);
        }
    }
    (u, v)
}

/// Write the CSV logs and figures of a case into `dir`; returns the markdown section of the
/// report (table and figure links relative to `dir`).
pub fn write_case(case: &CaseRun, dir: &Path) -> Result<String, ReproduceError> {
    Ok(case_section(case, dir)?.markdown)
}

/// [`write_case`], with the figures the section links.
pub(super) fn case_section(case: &CaseRun, dir: &Path) -> Result<Section, ReproduceError> {
    let s = &case.scenario;
    std::fs::create_dir_all(dir).map_err(|e| ReproduceError::output(dir, e))?;
    let tool: FrameId = case
        .built
        .plant_model
        .frame_id(&case.built.tool)
        .map_err(|source| ScenarioError::Model { path: s.name.clone(), source })?;
    let f_des_ref = s.reference.force.eval(s.metrics.from.max(0.0)).x;
    let mut md = Section::default();
    let _ = writeln!(md, "### {}\n\n{}\n", s.name, s.description);
    let rows: Vec<Metrics> = case.runs.iter().map(|r| r.metrics.clone()).collect();
    md.push_str(&metrics::table(&rows, f_des_ref));
    let name = file_stem(&s.name);
    for r in case.runs.iter().filter(|r| r.error.is_none()) {
        let m = &r.metrics;
        if let (Some(t), Some([q, v, w]), Some([mean, lo, hi])) =
            (m.first_liftoff, m.liftoff_speeds, m.qd_norm_at_liftoffs)
        {
            let _ = writeln!(
                md,
                "\n*{}*: {} lift-offs (Φ > 0; {:.3} s off the surface, gap up to {:.3} mm), at ‖q̇‖ {mean:.2} rad/s (mean; {lo:.2}–{hi:.2}); the first at t = {t:.3} s, after ‖q̇‖ had reached {q:.2} rad/s (tool {v:.3} m/s, rotation {w:.2} rad/s).",
                r.law,
                m.liftoffs,
                m.liftoff_time,
                1e3 * m.max_gap
            );
        }
        if m.unloadings > 0 {
            let _ = writeln!(
                md,
                "\n*{}*: {} pad unloadings ({:.3} s without force while still pressed in, Φ ≤ 0): not lift-offs.",
                r.law, m.unloadings, m.unloaded_time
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
        log.write_csv_file(&p).map_err(|e| ReproduceError::output(&p, e))?;
    }
    let logs = case_logs(case);
    if logs.is_empty() {
        return Ok(md);
    }
    // force tracking and error, contact-loss phases shaded (Fig. 3, 4, 5 top, 8, 10)
    let mut force = Panel { ylabel: "contact force [N]".into(), ..Default::default() };
    let l0 = logs[0].2;
    force.series.push(Series::desired("desired", tcol(l0), col(l0, |i| l0.f_des[i])));
    let mut err = Panel { ylabel: "force error [N]".into(), ..Default::default() };
    for &(c, name, log) in &logs {
        force.series.push(Series::law(name, tcol(log), col(log, |i| log.f_true[i]), c));
        err.series.push(Series::law(name, tcol(log), col(log, |i| log.f_true[i] - log.f_des[i]), c));
        let shades = loss_shades(log, c.0.index());
        force.shaded.extend(&shades);
        err.shaded.extend(&shades);
    }
    let lost = !force.shaded.is_empty();
    let shaded_note = if lost { " (shaded: contact lost)" } else { "" };
    let stem = dir.join(format!("{name}_force"));
    let force_err = err.clone();
    save_figure(
        &Figure {
            title: format!("{}: contact force{shaded_note}", s.name),
            xlabel: "t [s]".into(),
            panels: vec![force.clone(), err],
        },
        &stem,
        1000,
    )
    .map_err(|e| ReproduceError::output(&stem, e))?;
    // force tracking: a key figure of every case
    let force_link = FigureLink { readme: true, ..FigureLink::png(format!("{} force", s.name), &stem) };
    // motion: position error, speeds, joint-velocity norm, tool–surface deviation (Fig. 4, 7, 8)
    let mut pe = Panel { ylabel: "|p − p_des| [mm]".into(), ..Default::default() };
    for &(c, name, log) in &logs {
        pe.series.push(Series::law(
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
    .map_err(|e| ReproduceError::output(&stem, e))?;
    let motion_link = FigureLink::png(format!("{} motion", s.name), &stem);
    // the paper's Fig. 8 panel for panel: force (and its error) with the lift-off phases
    // shaded, position and velocity in the base frame, tool speed ‖ṗ‖, rotation ‖ω‖, ‖q̇‖, the
    // tool–surface deviation Φ (the force and speed panels above, not recomputed)
    let mut panels = vec![force, force_err];
    panels.extend(panels::base_frame_panels(&logs, false));
    panels.extend(panels::base_frame_panels(&logs, true));
    panels.extend(speeds);
    let fig8 = Figure { title: format!("{}{shaded_note}", s.name), xlabel: "t [s]".into(), panels };
    let stem = dir.join(format!("{name}_overview"));
    save_figure(&fig8, &stem, 1000).map_err(|e| ReproduceError::output(&stem, e))?;
    md.push_str("\n");
    // a key figure for the cases of Experiment 3, whose lift-offs are the paper's Fig. 8
    if name.starts_with("exp3") {
        panels::link_with_caption(&mut md, &s.name, 8, &stem);
    } else {
        md.link(FigureLink::png(format!("{} overview", s.name), &stem));
    }
    md.append(panels::paper_figures(case, &logs, dir, &name, tool)?);
    md.append(mechanism(case, dir, &name)?);
    // path in surface coordinates, desired vs actual (Fig. 4, 5, 9 bottom)
    let (du, dv) = surface_coordinates(case, &logs[0].2.p_des, true);
    let mut series = vec![Series::desired("desired", du, dv)];
    for &(c, name, log) in &logs {
        let (u, v) = surface_coordinates(case, &log.tool_p, true);
        series.push(Series::law(name, u, v, c));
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
    .map_err(|e| ReproduceError::output(&stem, e))?;
    md.push_str("\n");
    md.link(force_link);
    md.link(motion_link);
    md.link(FigureLink::png(format!("{} path", s.name), &stem));
    md.push_str("\n");
    Ok(md)
}

/// The panels of the paper's Fig. 8 after the force: tool speed ‖ṗ‖, rotational speed ‖ω‖,
/// ‖q̇‖ and the tool–surface deviation Φ, every law, its contact-lost phases shaded.
pub(super) fn speed_panels(case: &CaseRun, logs: &Logs<'_>, tool: FrameId) -> [Panel; 4] {
    let mut sp = Panel { ylabel: "‖ṗ‖ [m/s]".into(), ..Default::default() };
    let mut rs = Panel { ylabel: "‖ω‖ [rad/s]".into(), ..Default::default() };
    let mut qn = Panel { ylabel: "‖q̇‖ [rad/s]".into(), ..Default::default() };
    let mut dev = Panel { ylabel: "Φ (tool–surface) [mm]".into(), ..Default::default() };
    for &(c, name, log) in logs {
        let t = tcol(log);
        sp.series.push(Series::law(name, t.clone(), col(log, |i| norm(log.tool_v[i])), c));
        let (rot, qdn) = (metrics::rot_speeds(log, &case.built.plant_model, tool), metrics::qd_norms(log));
        rs.series.push(Series::law(name, t.clone(), rot[first(log)..].to_vec(), c));
        qn.series.push(Series::law(name, t.clone(), qdn[first(log)..].to_vec(), c));
        dev.series.push(Series::law(name, t, col(log, |i| 1e3 * log.phi[i]), c));
        let shades = loss_shades(log, c.0.index());
        for p in [&mut sp, &mut rs, &mut qn, &mut dev] {
            p.shaded.extend(&shades);
        }
    }
    [sp, rs, qn, dev]
}

/// Seconds before each lift-off over which [`mechanism`] averages the missing terms.
const PRE_LIFTOFF: f64 = 0.02;

/// Which term of eq. 19 a law that lost contact was missing: the proposed law of the case
/// (its first `hybrid` law that drops no term, without force feedback) is replayed along the
/// logged states of each conventional law (eq. 5–6, which commands neither term) that lost
/// contact, and its model terms (the control coupling −Λ_Φ J_Φ M⁻¹(J_ẋᵀF_ẋ +
/// J_vᵀF_v) and the velocity term Λ_Φ(J_Φ M⁻¹C − J̇_Φ)q̇) are averaged over the
/// [`PRE_LIFTOFF`] s before each lift-off: a positive mean is pressing force the proposed law
/// would have added and the other law did not command. The external-force term needs the
/// measured free forces, which the log does not keep: not replayed. Writes
/// `<case>_eq19_terms.png` and returns the report's paragraph (empty when no law lost contact
/// or the case has no hybrid law).
fn mechanism(case: &CaseRun, dir: &Path, name: &str) -> Result<Section, ReproduceError> {
    use crate::scenario::LawKind;
    let s = &case.scenario;
    let full = |l: &crate::scenario::LawSpec| l.kind == LawKind::Hybrid && l.drop_terms.is_empty();
    let Some(hybrid) = s.laws.iter().find(|l| full(l)) else {
        return Ok(Section::default());
    };
    let spec =
        crate::scenario::LawSpec { force_feedback: Default::default(), activation: None, ..hybrid.clone() };
    let mut md = Section::default();
    let mut panels = Vec::new();
    let styles = case_styles(&s.laws);
    for (k, r) in case.runs.iter().enumerate() {
        // the operational-space law has its own coupling terms (μ, p): the replay would say
        // nothing about what it left out
        let lacks_both = s.laws[k].kind == LawKind::Conventional;
        let Some(log) = r.log.as_ref().filter(|_| r.metrics.contact_lost > 0.0 && lacks_both) else {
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
            "\n**Why *{}* lost contact** (eq. 19 replayed along its run, {} losses of the contact force, {} of them lift-offs): in the {:.0} ms before each loss the proposed law would have added on average **{:+.2} N** of pressing force through the control coupling −Λ_Φ J_Φ M⁻¹(J_ẋᵀF_ẋ + J_vᵀF_v) and **{:+.2} N** through the velocity term Λ_Φ(J_Φ M⁻¹C − J̇_Φ)q̇ (RMS over the run {:.2} N and {:.2} N; F_des = {:.1} N). The larger missing term is {damage} ({value:+.2} N).",
            r.law,
            r.metrics.force_losses,
            r.metrics.liftoffs,
            1e3 * PRE_LIFTOFF,
            mc,
            mv,
            rms(&coupling),
            rms(&velocity),
            s.reference.force.eval(s.metrics.from).x,
        );
        let c = styles[k];
        let mut f = Panel { ylabel: format!("{}: force [N]", r.law), ..Default::default() };
        f.series.push(Series::desired("desired", tcol(log), col(log, |i| log.f_des[i])));
        f.series.push(Series::law(r.law.clone(), tcol(log), col(log, |i| log.f_true[i]), c));
        let mut t = Panel { ylabel: "missing terms [N]".into(), ..Default::default() };
        t.series.push(Series::new(
            "control coupling (replayed)",
            tcol(log),
            coupling[first(log)..].to_vec(),
            Role::AuxA.index(),
        ));
        t.series.push(Series::new(
            "velocity term (replayed)",
            tcol(log),
            velocity[first(log)..].to_vec(),
            Role::AuxB.index(),
        ));
        let shades = loss_shades(log, c.0.index());
        f.shaded.extend(&shades);
        t.shaded.extend(&shades);
        panels.push(f);
        panels.push(t);
    }
    if panels.is_empty() {
        return Ok(md);
    }
    let stem = dir.join(format!("{name}_eq19_terms"));
    let shaded = panels.iter().any(|p: &Panel| !p.shaded.is_empty());
    let fig = Figure {
        title: format!(
            "{}: the terms of eq. 19 the lift-offs miss{}",
            s.name,
            if shaded { " (shaded: contact lost)" } else { "" }
        ),
        xlabel: "t [s]".into(),
        panels,
    };
    save_figure(&fig, &stem, 1000).map_err(|e| ReproduceError::output(&stem, e))?;
    md.push_str("\n");
    // why a law lost contact: a key figure
    md.link(FigureLink { readme: true, ..FigureLink::png(format!("{} eq. 19 terms", s.name), &stem) });
    Ok(md)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}
