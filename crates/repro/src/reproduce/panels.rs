//! The paper's figures panel for panel, from a case's logs: Fig. 3 (Sim. #1), Fig. 4
//! (Exp. 1), Fig. 5 (Exp. 2), Fig. 7 (Exp. 3's path), Fig. 9 (Exp. 4a: the force, the front
//! view and a 3-D view of the paths) and 10 (Exp. 4b); Fig. 8 is the case's overview
//! (`case.rs`), extended with the base-frame position and velocity.
//!
//! A case draws the figures of the experiment its name starts with (`sim1`, `exp1`, …, the
//! shipped cases' names); each is `<case>_fig<N>.png`/`.svg`, a key figure with a summary of
//! the paper's caption under its link. Every law in its palette colour ([`crate::palette`]), the desired
//! values black and dashed under the traces, the contact-loss phases shaded by kind.

use std::path::Path;

use lwr_sim::Log;
use rbd::FrameId;

use super::case::{Logs, col, loss_shades, speed_panels, surface_coordinates, tcol};
use super::run::CaseRun;
use super::{FigureLink, ReproduceError, Section};
use crate::plot::{
    Figure, Panel, Series, Series3, View, XyFigure, XyzFigure, save_figure, save_figure_with_views,
};

/// A figure of the paper: its number and what it shows (Section IV).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PaperFigure {
    /// The figure's number in the paper.
    pub number: u8,
    /// What the paper's figure shows: our summary of its caption (the paper's own words are
    /// not copied).
    pub caption: &'static str,
}

/// What the paper's figures that the reproduction draws show (summaries of their captions).
pub const PAPER_FIGURES: [PaperFigure; 7] = [
    PaperFigure {
        number: 3,
        caption: "Simulation #1 — a constant desired force along z while the tool circles in x/y on a plane; diagrams: the motion and the force error.",
    },
    PaperFigure {
        number: 4,
        caption: "Experiment #1 — the tool normal to a flat surface on a fast eight; diagrams from the top: the force along the constraint, desired and actual position and velocity, the translational and rotational speed norms, and a top view of the tool path.",
    },
    PaperFigure {
        number: 5,
        caption: "Experiment #2 — an arc on a flat surface, with and without force feedback (the gains of eq. 6 and eq. 20 set to zero); diagrams: force, desired and actual position and velocity, the speed norm, and a 2-D view of the path.",
    },
    PaperFigure {
        number: 7,
        caption: "Experiment #3b — a highly dynamic path on the cylinder; the conventional law loses contact and its error grows.",
    },
    PaperFigure {
        number: 8,
        caption: "Experiment #3c — the path pushed to the highest speed before the actuators saturate; shaded: the conventional law's contact losses in the most dynamic phases.",
    },
    PaperFigure {
        number: 9,
        caption: "Experiment #4a — a complex polishing path on the part while the desired normal force varies; front and 3-D views of the desired and actual paths.",
    },
    PaperFigure {
        number: 10,
        caption: "Experiment #4b — the desired force varied between 5 and 10 N; diagrams: the force error, desired and measured force, the path in cylindrical coordinates, the speed norms.",
    },
];

/// The paper figure numbered `n`.
pub fn paper_figure(n: u8) -> PaperFigure {
    *PAPER_FIGURES.iter().find(|f| f.number == n).expect("a figure of PAPER_FIGURES")
}

/// The paper's figures a case draws, from the experiment its name starts with (Fig. 8 is the
/// overview of the `exp3` cases, drawn by `case.rs`).
pub fn figures_of(case: &str) -> &'static [u8] {
    match case.split('_').next().unwrap_or("") {
        "sim1" => &[3],
        "exp1" => &[4],
        "exp2" => &[5],
        "exp3" => &[7],
        "exp4" => &[9, 10],
        _ => &[],
    }
}

/// The link of paper figure `n` at `stem` (a key figure), then its caption.
pub(super) fn link_with_caption(md: &mut Section, case: &str, n: u8, stem: &Path) {
    let f = paper_figure(n);
    md.link(FigureLink { readme: true, ..FigureLink::png(format!("{case}: the paper's Fig. {n}"), stem) });
    md.push_str(&format!("\n*Paper, Fig. {n}:* {}\n\n", f.caption));
}

// ---- panels ----------------------------------------------------------------------------

/// The force panel: F_des (dashed, under the traces) and each law's true pressing force.
pub(super) fn force_panel(logs: &Logs<'_>) -> Panel {
    let mut p = Panel { ylabel: "contact force [N]".into(), ..Default::default() };
    if let Some(&(_, _, l0)) = logs.first() {
        p.series.push(Series::desired("desired", tcol(l0), col(l0, |i| l0.f_des[i])));
    }
    for &(c, name, log) in logs {
        p.series.push(Series::law(name, tcol(log), col(log, |i| log.f_true[i]), c));
        p.shaded.extend(loss_shades(log, c.0.index()));
    }
    p
}

/// The force error F − F_des of each law.
pub(super) fn force_error_panel(logs: &Logs<'_>) -> Panel {
    let mut p = Panel { ylabel: "force error [N]".into(), ..Default::default() };
    for &(c, name, log) in logs {
        p.series.push(Series::law(name, tcol(log), col(log, |i| log.f_true[i] - log.f_des[i]), c));
        p.shaded.extend(loss_shades(log, c.0.index()));
    }
    p
}

/// The desired tool velocity: the central difference of the logged p_des (the log keeps the
/// desired position only).
fn desired_velocity(log: &Log) -> Vec<[f64; 3]> {
    let n = log.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = log.t[b] - log.t[a];
            if dt <= 0.0 {
                return [0.0; 3];
            }
            std::array::from_fn(|k| (log.p_des[b][k] - log.p_des[a][k]) / dt)
        })
        .collect()
}

/// Position (`velocity` false) or velocity of the tool in the base frame, x, y and z each in a
/// panel of its own: the desired value dashed, each law in its colour. Positions relative to
/// the desired start, in mm.
pub(super) fn base_frame_panels(logs: &Logs<'_>, velocity: bool) -> [Panel; 3] {
    let axes = ["x", "y", "z"];
    let mut panels: [Panel; 3] = std::array::from_fn(|k| Panel {
        ylabel: if velocity {
            format!("ṗ_{} (base) [m/s]", axes[k])
        } else {
            format!("p_{} − p_des,{}(0) [mm]", axes[k], axes[k])
        },
        ..Default::default()
    });
    let Some(&(_, _, l0)) = logs.first() else { return panels };
    let start = l0.p_des[super::case::first(l0)];
    let vd = desired_velocity(l0);
    for (k, p) in panels.iter_mut().enumerate() {
        let desired =
            if velocity { col(l0, |i| vd[i][k]) } else { col(l0, |i| 1e3 * (l0.p_des[i][k] - start[k])) };
        p.series.push(Series::desired("desired", tcol(l0), desired));
        for &(c, name, log) in logs {
            let y = if velocity {
                col(log, |i| log.tool_v[i][k])
            } else {
                col(log, |i| 1e3 * (log.tool_p[i][k] - start[k]))
            };
            p.series.push(Series::law(name, tcol(log), y, c));
            p.shaded.extend(loss_shades(log, c.0.index()));
        }
    }
    panels
}

/// Surface coordinates against time (Exp. 4's diagram 3: the cylinder's angle β and axial x),
/// desired dashed, each law in its colour.
fn surface_coordinate_panels(case: &CaseRun, logs: &Logs<'_>, names: [&str; 2]) -> [Panel; 2] {
    let mut panels: [Panel; 2] =
        std::array::from_fn(|k| Panel { ylabel: names[k].to_owned(), ..Default::default() });
    let Some(&(_, _, l0)) = logs.first() else { return panels };
    let k0 = super::case::first(l0);
    let (du, dv) = surface_coordinates(case, &l0.p_des[k0..], false);
    panels[0].series.push(Series::desired("desired", tcol(l0), du));
    panels[1].series.push(Series::desired("desired", tcol(l0), dv));
    for &(c, name, log) in logs {
        let k = super::case::first(log);
        let (u, v) = surface_coordinates(case, &log.tool_p[k..], false);
        panels[0].series.push(Series::law(name, tcol(log), u, c));
        panels[1].series.push(Series::law(name, tcol(log), v, c));
        for p in panels.iter_mut() {
            p.shaded.extend(loss_shades(log, c.0.index()));
        }
    }
    panels
}

/// The x, y and z components of base-frame positions.
fn components(p: &[[f64; 3]]) -> [Vec<f64>; 3] {
    std::array::from_fn(|a| p.iter().map(|v| v[a]).collect())
}

/// An x–y view of the desired and actual tool paths: components `axes` of the base-frame
/// position (0 x, 1 y, 2 z).
fn path_view(logs: &Logs<'_>, title: &str, axes: (usize, usize), labels: (&str, &str)) -> XyFigure {
    let mut series = Vec::new();
    if let Some(&(_, _, l0)) = logs.first() {
        let mut p = components(&l0.p_des[super::case::first(l0)..]);
        let (u, v) = (std::mem::take(&mut p[axes.0]), std::mem::take(&mut p[axes.1]));
        series.push(Series::desired("desired", u, v));
    }
    for &(c, name, log) in logs {
        let mut p = components(&log.tool_p[super::case::first(log)..]);
        let (u, v) = (std::mem::take(&mut p[axes.0]), std::mem::take(&mut p[axes.1]));
        series.push(Series::law(name, u, v, c));
    }
    XyFigure { title: title.into(), xlabel: labels.0.into(), ylabel: labels.1.into(), series }
}

/// A 3-D view of the desired and actual tool paths in the base frame (equal scales, z up),
/// seen from elevation `pitch` and turn `yaw` \[rad\] ([`XyzFigure`]).
fn path_view_3d(logs: &Logs<'_>, title: &str, (pitch, yaw): (f64, f64)) -> XyzFigure {
    let mut series = Vec::new();
    if let Some(&(_, _, l0)) = logs.first() {
        let [x, y, z] = components(&l0.p_des[super::case::first(l0)..]);
        series.push(Series3::new(Series::desired("desired", x, y), z));
    }
    for &(c, name, log) in logs {
        let [x, y, z] = components(&log.tool_p[super::case::first(log)..]);
        series.push(Series3::new(Series::law(name, x, y, c), z));
    }
    XyzFigure::new(title, ["x [m]", "y [m]", "z [m]"], series).viewed_from(pitch, yaw)
}

/// The view of the paths in surface coordinates (Exp. 4's (β, x) view; u, v elsewhere).
fn surface_view(case: &CaseRun, logs: &Logs<'_>, title: &str, labels: (&str, &str)) -> XyFigure {
    let mut series = Vec::new();
    if let Some(&(_, _, l0)) = logs.first() {
        let (u, v) = surface_coordinates(case, &l0.p_des[super::case::first(l0)..], false);
        series.push(Series::desired("desired", u, v));
    }
    for &(c, name, log) in logs {
        let (u, v) = surface_coordinates(case, &log.tool_p[super::case::first(log)..], false);
        series.push(Series::law(name, u, v, c));
    }
    XyFigure { title: title.into(), xlabel: labels.0.into(), ylabel: labels.1.into(), series }
}

// ---- figures ---------------------------------------------------------------------------

/// The direction Fig. 9's 3-D view is seen from (pitch, yaw \[rad\], [`XyzFigure`]): about
/// 26° above the part and 17° round from its axis (base y, the eight's long side), so that
/// both lobes of the eight lie open, one behind the other, and the height of the path on the
/// curved part reads on the vertical axis; seen lower, the eight closes to a band, seen along
/// the axis (yaw 0), the picture has no depth left.
const FIG9_VIEW: (f64, f64) = (0.45, 0.3);

/// Write the paper figures of `case` ([`figures_of`]) into `dir` as `<name>_fig<N>`; returns
/// their links with the paper's captions.
pub(super) fn paper_figures(
    case: &CaseRun,
    logs: &Logs<'_>,
    dir: &Path,
    name: &str,
    tool: FrameId,
) -> Result<Section, ReproduceError> {
    let mut md = Section::default();
    let case_name = &case.scenario.name;
    let shaded_note = |panels: &[Panel]| {
        if panels.iter().any(|p| !p.shaded.is_empty()) { " (shaded: contact lost)" } else { "" }
    };
    for &n in figures_of(case_name) {
        let stem = dir.join(format!("{name}_fig{n}"));
        let out = |e| ReproduceError::output(&stem, e);
        match n {
            // Sim. #1: the desired and actual x/y trajectories, then the force errors
            3 => {
                let [px, py, _] = base_frame_panels(logs, false);
                let panels = vec![px, py, force_error_panel(logs)];
                let title = format!("{case_name} (Fig. 3){}", shaded_note(&panels));
                save_figure(&Figure { title, xlabel: "t [s]".into(), panels }, &stem, 1000).map_err(out)?;
            }
            // Exp. 1: force, position, velocity (base frame), ‖ṗ‖ and ‖ω‖, the top view
            // Exp. 2: force, position, velocity, ‖ṗ‖, the 2-D view
            4 | 5 => {
                let [sp, rs, _, _] = speed_panels(case, logs, tool);
                let mut panels = vec![force_panel(logs), force_error_panel(logs)];
                panels.extend(base_frame_panels(logs, false).into_iter().take(2));
                panels.extend(base_frame_panels(logs, true).into_iter().take(2));
                panels.push(sp);
                if n == 4 {
                    panels.push(rs);
                }
                let title = format!("{case_name} (Fig. {n}){}", shaded_note(&panels));
                let view = path_view(logs, "top view (base frame)", (0, 1), ("x [m]", "y [m]"));
                let fig = Figure { title, xlabel: "t [s]".into(), panels };
                save_figure_with_views(&fig, &[view.into()], &stem, 1000, 600).map_err(out)?;
            }
            // Exp. 3b: the paths on the cylinder, seen from above (base x–y) and along the
            // axis (y–z), and in surface coordinates (β, x)
            7 => {
                let [sp, _, _, dev] = speed_panels(case, logs, tool);
                let panels = vec![sp, dev];
                let title = format!("{case_name} (Fig. 7){}", shaded_note(&panels));
                let views = [
                    path_view(logs, "top view (base x–y)", (0, 1), ("x [m]", "y [m]")).into(),
                    path_view(logs, "side view (base y–z)", (1, 2), ("y [m]", "z [m]")).into(),
                    surface_view(case, logs, "on the cylinder (β, x)", ("β [rad]", "x [m]")).into(),
                ];
                let fig = Figure { title, xlabel: "t [s]".into(), panels };
                save_figure_with_views(&fig, &views, &stem, 1200, 400).map_err(out)?;
            }
            // Exp. 4a: the (β, x) front view and a 3-D view of the paths in the base frame
            9 => {
                let views = [
                    View::Xy(surface_view(case, logs, "front view (β, x)", ("β [rad]", "x [m]"))),
                    View::Xyz(path_view_3d(logs, "3-D view (base frame)", FIG9_VIEW)),
                ];
                let panels = vec![force_panel(logs)];
                let title = format!("{case_name} (Fig. 9){}", shaded_note(&panels));
                let fig = Figure { title, xlabel: "t [s]".into(), panels };
                save_figure_with_views(&fig, &views, &stem, 1200, 600).map_err(out)?;
            }
            // Exp. 4b: force error, desired and actual force, (β, x) over time, ‖ṗ‖ and ‖ω‖
            10 => {
                let [sp, rs, _, _] = speed_panels(case, logs, tool);
                let [beta, x] = surface_coordinate_panels(case, logs, ["β [rad]", "x (axial) [m]"]);
                let panels = vec![force_error_panel(logs), force_panel(logs), beta, x, sp, rs];
                let title = format!("{case_name} (Fig. 10){}", shaded_note(&panels));
                save_figure(&Figure { title, xlabel: "t [s]".into(), panels }, &stem, 1000).map_err(out)?;
            }
            _ => continue,
        }
        link_with_caption(&mut md, case_name, n, &stem);
    }
    Ok(md)
}
