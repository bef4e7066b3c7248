//! Robustness maps: a case's speed sweep at every value of one parameter, and the figure and
//! table of where each law holds contact.

use std::fmt::Write as _;
use std::path::Path;

use std::sync::Arc;

use super::output::slug;
use super::plan::Planner;
use super::run::LawRun;
use super::sweep::{SweepParts, SweepPoint, assemble_sweep, check_speeds, rows_of};
use super::{FigureLink, ReproduceError, Section};
use crate::batch::{Group, RunRow, Runner};
use crate::palette::case_styles;
use crate::plot::{Figure, Panel, Series, save_figure_x};
use crate::scenario::{MapSpec, Scenario};

/// The case with only the laws a map runs, on the map's plant and model when it has them.
pub(super) fn map_laws(s: &Scenario, m: &MapSpec) -> Scenario {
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
/// laws `m.laws`, the runs on `runner`'s threads.
pub fn run_map(
    s: &Scenario,
    m: &MapSpec,
    runner: &Runner,
) -> Result<(Scenario, Vec<MapRow>), ReproduceError> {
    let mut plan = Planner::default();
    let (base, parts) = plan_map(&mut plan, s, m, &format!("{} ", s.name))?;
    let results = runner.run(&plan.specs);
    Ok((base, assemble_map(&parts, &results, &rows_of(&plan, &results))?))
}

/// The planned runs of a map: per value, the sweep's parts.
pub(super) type MapParts = Vec<(f64, SweepParts)>;

/// The runs of map `m` of `s` (labels start with `prefix`): the case the map runs (its laws,
/// plant and model) and per value where its sweep's runs are. A value the case cannot take is
/// the map's error, before anything runs.
pub(super) fn plan_map(
    plan: &mut Planner,
    s: &Scenario,
    m: &MapSpec,
    prefix: &str,
) -> Result<(Scenario, MapParts), ReproduceError> {
    let base = map_laws(s, m);
    let label = m.axis_label();
    let mut points = Vec::with_capacity(m.values.len());
    for &value in &m.values {
        let point = base.with_map_value(m, value)?;
        if m.parameter.of_a_link() {
            // the URDF knows its links: an unknown one is the map's error before anything runs
            point.build()?;
        }
        points.push((value, Arc::new(point)));
    }
    check_speeds(&m.speeds)?;
    let params = |value: f64| vec![(m.parameter.key().to_owned(), serde_json::json!(value))];
    let parts = points
        .into_iter()
        .map(|(value, x)| {
            let sweep = m
                .speeds
                .iter()
                .map(|&v| {
                    let range = plan.laws(&x, v, Group::Map, &params(value), false, |law| {
                        format!("{prefix}{label} = {value}, speed × {v} / {law}")
                    });
                    (v, range)
                })
                .collect();
            (value, sweep)
        })
        .collect();
    Ok((base, parts))
}

/// The rows of a planned map from the rows of the table of runs ([`assemble_sweep`]).
pub(super) fn assemble_map(
    parts: &MapParts,
    results: &[Result<LawRun, ReproduceError>],
    rows: &[RunRow],
) -> Result<Vec<MapRow>, ReproduceError> {
    parts
        .iter()
        .map(|(value, sweep)| Ok(MapRow { value: *value, points: assemble_sweep(sweep, results, rows)? }))
        .collect()
}

/// The highest peak ‖q̇‖ of a physical run that kept contact, among `pts` for law `k`
/// (None: no such run).
fn held_up_to(pts: &[SweepPoint], k: usize) -> Option<f64> {
    pts.iter()
        .map(|p| &p.metrics[k])
        .filter(|m| m.validity.physical && m.liftoffs == 0)
        .map(|m| m.peak_qd_norm)
        .fold(None, |a, b| Some(a.map_or(b, |a: f64| a.max(b))))
}

/// A map cell as the figure draws it: the held ‖q̇‖ ([`held_up_to`]; NaN, a gap, when no
/// physical run held contact) and whether it is censored, a lower bound: no physical run of the
/// row lost contact, so the top speed of the map or the velocity limit ended it.
pub(super) fn map_cell(pts: &[SweepPoint], k: usize) -> (f64, bool) {
    let lost = pts.iter().any(|p| p.metrics[k].validity.physical && p.metrics[k].contact_lost > 0.0);
    match held_up_to(pts, k) {
        Some(h) => (h, !lost),
        None => (f64::NAN, false),
    }
}

/// Figure and table of a robustness map: per law and value, the highest peak ‖q̇‖ with contact
/// held (physical runs only), the first speed that lost contact and the speeds that were not
/// physical; the figure draws the held ‖q̇‖ against the parameter, one line per law.
pub fn write_map(s: &Scenario, m: &MapSpec, rows: &[MapRow], dir: &Path) -> Result<String, ReproduceError> {
    Ok(map_section(s, m, rows, dir)?.markdown)
}

/// [`write_map`], with the figure the section links.
pub(super) fn map_section(
    s: &Scenario,
    m: &MapSpec,
    rows: &[MapRow],
    dir: &Path,
) -> Result<Section, ReproduceError> {
    std::fs::create_dir_all(dir).map_err(|e| ReproduceError::output(dir, e))?;
    let title = format!(
        "{} map over {}{}",
        s.name,
        m.axis_label().split(" [").next().unwrap_or("").trim_end_matches(" ×"),
        if m.label.is_empty() { String::new() } else { format!(" ({})", m.label) }
    );
    let mut md = format!(
        "### {title}\n\nCase `{}`, {} × path speed {}; a cell is the highest peak ‖q̇‖ \\[rad/s\\] of a physical run that kept contact (— none), then the first speed factor that lost contact.\n\n| {} |",
        s.name,
        m.axis_label(),
        m.speeds.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", "),
        m.axis_label()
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
                .find(|p| p.metrics[k].validity.physical && p.metrics[k].liftoffs > 0)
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
        let lost_any = rows
            .iter()
            .any(|r| r.points.iter().any(|p| p.metrics[k].validity.physical && p.metrics[k].liftoffs > 0));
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
                m.axis_label().split(" [").next().unwrap_or(""),
            ),
            (Some(lo), Some(hi)) => writeln!(
                md,
                "- **{}** holds contact up to ‖q̇‖ {:.2} rad/s at {} = {} and only {:.2} rad/s at {}.",
                l.name,
                hi.1,
                m.axis_label().split(" [").next().unwrap_or(""),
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
                m.axis_label().split(" [").next().unwrap_or(""),
                none.join(", ")
            );
        }
    }
    let xs: Vec<f64> = rows.iter().map(|r| r.value).collect();
    let styles = case_styles(&s.laws);
    for (k, l) in s.laws.iter().enumerate() {
        // a cell is censored (≥, open marker) when no physical run lost contact: the top speed
        // or the velocity limit ended it; "none" (never held contact) is a gap, not 0
        let (held_y, censored): (Vec<f64>, Vec<bool>) = rows.iter().map(|r| map_cell(&r.points, k)).unzip();
        held.series.push(Series::law(l.name.clone(), xs.clone(), held_y, styles[k]).with_censored(censored));
        // the run at the nominal speed (or the closest factor)
        let nominal = |r: &MapRow| {
            r.points
                .iter()
                .min_by(|a, b| (a.speed - 1.0).abs().total_cmp(&(b.speed - 1.0).abs()))
                .map(|p| (p.metrics[k].force_max, !p.metrics[k].validity.physical))
        };
        let (e, crossed): (Vec<f64>, Vec<bool>) =
            rows.iter().map(|r| nominal(r).unwrap_or((f64::NAN, true))).unzip();
        err.series.push(Series::law(l.name.clone(), xs.clone(), e, styles[k]).with_crossed(crossed));
    }
    let stem = dir.join(slug(&title));
    let fig = Figure { title: title.clone(), xlabel: m.axis_label(), panels: vec![held, err] };
    save_figure_x(&fig, &stem, 900, m.parameter.logarithmic())
        .map_err(|e| ReproduceError::output(&stem, e))?;
    // a key figure of every map
    Ok(Section::ending_with(md, FigureLink { readme: true, ..FigureLink::png(title, &stem) }))
}
