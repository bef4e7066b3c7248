//! Figures like the paper's: stacked time-series panels with a shared time axis, shaded
//! intervals (contact-loss phases), x–y path plots and 3-D views of paths (`xyz.rs`); written
//! as PNG and SVG with plotters (pure Rust, the DejaVu Sans font embedded through the `dejavu`
//! crate: no system fonts).

use std::path::Path;

use plotters::coord::combinators::BindKeyPoints;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::palette::{self, Dash, Role};

mod xyz;
use xyz::draw_xyz;
pub use xyz::{Series3, XyzFigure, save_xyz, segments3};

/// Errors of figure output.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The drawing backend failed (file not writable, …).
    #[error("plot {path}: {message}")]
    Backend {
        /// The output file.
        path: String,
        /// The backend's message.
        message: String,
    },
    /// Nothing to plot.
    #[error("plot {0}: no data")]
    Empty(String),
    /// The figure file could not be written (a full disk, no permission).
    #[error(transparent)]
    Write(#[from] hfic_io::WriteError),
}

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// x values (time \[s\] in time panels).
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
    /// Index into the palette ([`crate::palette::Role::index`]): a law's colour is its role's,
    /// the same in every figure.
    pub color: usize,
    /// How the line is drawn; dashed lines (desired/reference values) are drawn first and
    /// thin, the traces on top.
    pub dash: Dash,
    /// A marker at every point (sweeps: each point is a run).
    pub markers: bool,
    /// Points drawn as a cross instead of a dot (sweeps: runs that were not physical), the
    /// line broken there; empty: none.
    pub crossed: Vec<bool>,
    /// Points drawn as an open marker with "≥" (a censored value: a lower bound, e.g. a map
    /// cell that never lost contact up to the top speed); empty: none.
    pub censored: Vec<bool>,
}

impl Series {
    /// A solid line.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: usize) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            color,
            dash: Dash::Solid,
            markers: false,
            crossed: Vec::new(),
            censored: Vec::new(),
        }
    }
    /// A law's line, in its palette role's colour and the dash [`crate::palette::case_styles`]
    /// gave it.
    pub fn law(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, style: (Role, Dash)) -> Self {
        Self { dash: style.1, ..Self::new(label, x, y, style.0.index()) }
    }
    /// The desired/reference line: black, dashed, drawn under the traces.
    pub fn desired(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::new(label, x, y, Role::Desired.index()).dashed()
    }
    /// A dashed line (references).
    pub fn dashed(mut self) -> Self {
        self.dash = Dash::Dashed;
        self
    }
    /// With a marker at every point.
    pub fn with_markers(mut self) -> Self {
        self.markers = true;
        self
    }
    /// With markers, a cross at each point whose `crossed` flag is set (the line broken there).
    pub fn with_crossed(mut self, crossed: Vec<bool>) -> Self {
        self.markers = true;
        self.crossed = crossed;
        self
    }
    /// With markers, an open one with "≥" at each point whose `censored` flag is set.
    pub fn with_censored(mut self, censored: Vec<bool>) -> Self {
        self.markers = true;
        self.censored = censored;
        self
    }
    fn is_crossed(&self, i: usize) -> bool {
        self.crossed.get(i).copied().unwrap_or(false)
    }
    fn is_censored(&self, i: usize) -> bool {
        self.censored.get(i).copied().unwrap_or(false)
    }
}

/// The pieces of polyline a series is drawn as: runs of consecutive finite points, broken at
/// a missing value (NaN: a gap, e.g. a map cell that never held contact) and at a crossed
/// point (a run that was not physical is never joined to its neighbours).
pub fn segments(s: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur = Vec::new();
    for (i, (&x, &y)) in s.x.iter().zip(&s.y).enumerate() {
        if x.is_finite() && y.is_finite() && !s.is_crossed(i) {
            cur.push((x, y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// What a shaded interval marks (from [`crate::metrics::ContactState`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadeKind {
    /// Φ > 0: the tool left the surface (the paper's lift-off); shaded solid.
    LiftOff,
    /// The pad carried no force while still pressed in; shaded lighter, its rug outlined.
    Unloaded,
}

impl ShadeKind {
    /// The legend entry.
    pub fn label(self) -> &'static str {
        match self {
            ShadeKind::LiftOff => "lift-off (Φ > 0)",
            ShadeKind::Unloaded => "pad unloaded",
        }
    }
}

/// A shaded x interval of a panel, in a law's colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shade {
    /// Start (x units).
    pub from: f64,
    /// End.
    pub to: f64,
    /// Palette index (the law's).
    pub color: usize,
    /// What it marks.
    pub kind: ShadeKind,
}

/// The narrowest a shade is drawn \[px\]: a 11 ms loss in a 10 s figure stays visible.
pub const MIN_SHADE_PX: f64 = 3.0;

/// The x interval a shade `[from, to]` is drawn over on an axis spanning `x_range` in `px`
/// pixels: as it is, or widened about its centre to [`MIN_SHADE_PX`].
pub fn drawn_interval(from: f64, to: f64, x_range: (f64, f64), px: u32) -> (f64, f64) {
    let min = MIN_SHADE_PX * (x_range.1 - x_range.0) / f64::from(px.max(1));
    if to - from >= min {
        return (from, to);
    }
    let c = 0.5 * (from + to);
    (c - 0.5 * min, c + 0.5 * min)
}

/// One panel of a stacked figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// y-axis label with unit, e.g. "F \[N\]".
    pub ylabel: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Shaded x intervals (contact lost), each in its law's colour, never narrower than
    /// [`MIN_SHADE_PX`], with a rug mark under the data.
    pub shaded: Vec<Shade>,
    /// A logarithmic y axis (for quantities spanning decades; values ≤ 0 are not drawn).
    pub log_y: bool,
}

/// A figure of stacked panels sharing the x axis.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub xlabel: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
}

fn color(i: usize) -> RGBColor {
    let (r, g, b) = palette::rgb(i);
    RGBColor(r, g, b)
}

fn backend_error(p: &Path, message: String) -> PlotError {
    PlotError::Backend { path: p.display().to_string(), message }
}

fn ensure_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

fn range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return None;
    }
    if hi - lo <= 1e-12 * (1.0 + hi.abs()) {
        // a constant (e.g. no contact lost at all): centred, with readable ticks
        let half = 0.5 * hi.abs().max(1.0);
        return Some((lo - half, hi + half));
    }
    let pad = (hi - lo) * 0.06;
    Some((lo - pad, hi + pad))
}

type Chart<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

/// Figure text as the embedded font renders it: a letter with a dot above (q̇ with the
/// combining dot, Φ̇, or the precomposed ṗ, ẋ, ẏ, ż), whose dot the glyph renderer drops, is
/// written as a derivative, `dq/dt`.
pub fn figure_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 8);
    let mut chars = s.chars().peekable();
    let deriv = |out: &mut String, c: char| {
        out.push('d');
        out.push(c);
        out.push_str("/dt");
    };
    while let Some(c) = chars.next() {
        let base = match c {
            'ṗ' => Some('p'),
            'ẋ' => Some('x'),
            'ẏ' => Some('y'),
            'ż' => Some('z'),
            _ => None,
        };
        if let Some(b) = base {
            deriv(&mut out, b);
        } else if chars.peek() == Some(&'\u{307}') {
            chars.next();
            deriv(&mut out, c);
        } else {
            out.push(c);
        }
    }
    out
}

/// A tick label: at most four decimals, trailing zeros dropped, never `-0` (`0.05`, `500`).
fn tick_label(v: f64) -> String {
    let text = format!("{v:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" || text.is_empty() { "0".into() } else { text.to_owned() }
}

/// The order lines are drawn in: the dashed references first, the traces on top (a trace
/// that follows its reference exactly is not hidden under it).
fn drawing_order<T>(items: &[T], series: impl Fn(&T) -> &Series + Copy) -> impl Iterator<Item = &T> {
    let reference = move |t: &&T| series(t).dash == Dash::Dashed;
    items.iter().filter(reference).chain(items.iter().filter(move |t| !reference(t)))
}

/// A line's stroke: its palette colour, 1 px for a dashed reference, 2 px for a trace.
fn line_style(s: &Series) -> ShapeStyle {
    let width = if s.dash == Dash::Dashed { 1 } else { 2 };
    ShapeStyle { color: color(s.color).to_rgba(), filled: false, stroke_width: width }
}

/// Draw the lines: the dashed references first and thin, the traces on top (a trace that
/// follows its reference exactly is not hidden under it), each line broken where
/// [`segments`] breaks it; markers where asked (dot, cross for a crossed point, open with "≥"
/// for a censored one).
fn draw_lines<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64>, Y: Ranged<ValueType = f64>>(
    chart: &mut Chart<'a, DB, X, Y>,
    series: &[Series],
) -> Result<(), String> {
    for s in drawing_order(series, |s| s) {
        let style = line_style(s);
        for seg in segments(s) {
            match s.dash {
                Dash::Dashed => chart.draw_series(DashedLineSeries::new(seg, 8, 5, style)),
                Dash::Dotted => chart.draw_series(DashedLineSeries::new(seg, 3, 3, style)),
                Dash::Solid => chart.draw_series(LineSeries::new(seg, style)),
            }
            .map_err(|e| e.to_string())?;
        }
        if s.markers {
            let c = color(s.color);
            let all = || {
                s.x.iter().copied().zip(s.y.iter().copied()).enumerate().filter(|(_, (_, y))| y.is_finite())
            };
            let plain = |i: usize| !s.is_crossed(i) && !s.is_censored(i);
            chart
                .draw_series(all().filter(|&(i, _)| plain(i)).map(|(_, p)| Circle::new(p, 4, c.filled())))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(
                    all().filter(|&(i, _)| s.is_crossed(i)).map(|(_, p)| Cross::new(p, 6, c.stroke_width(2))),
                )
                .map_err(|e| e.to_string())?;
            let font: TextStyle<'_> = ("sans-serif", 14).into_font().color(&c).into();
            chart
                .draw_series(all().filter(|&(i, _)| s.is_censored(i) && !s.is_crossed(i)).map(|(_, p)| {
                    EmptyElement::at(p)
                        + Circle::new((0, 0), 6, WHITE.filled())
                        + Circle::new((0, 0), 6, c.stroke_width(2))
                        + Text::new("≥", (-20, -9), font.clone())
                }))
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// One entry of the legend: a line, a marker or a shade swatch.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Swatch {
    Line(usize, Dash),
    Shade(ShadeKind),
    Censored,
}

/// One legend for the whole figure, in a strip of its own above the panels (never over data):
/// each distinct (label, colour, dash) once, in order of appearance, then the kinds of shade
/// and marker the figure has ("lift-off (Φ > 0)", "pad unloaded", "≥ …": only when drawn).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    series: &[&Series],
    shades: &[ShadeKind],
) -> Result<(), String> {
    let mut seen: Vec<(&str, Swatch)> = Vec::new();
    for s in series {
        let e = (s.label.as_str(), Swatch::Line(s.color, s.dash));
        if !s.label.is_empty() && !seen.contains(&e) {
            seen.push(e);
        }
    }
    if series.iter().any(|s| s.censored.iter().any(|c| *c)) {
        seen.push(("≥: never lost contact (a lower bound)", Swatch::Censored));
    }
    for kind in [ShadeKind::LiftOff, ShadeKind::Unloaded] {
        if shades.contains(&kind) {
            seen.push((kind.label(), Swatch::Shade(kind)));
        }
    }
    let font: TextStyle<'_> = ("sans-serif", 14).into_font().into();
    let (w, _) = area.dim_in_pixel();
    let (mut x, mut y) = (80i32, 6i32);
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    for (label, swatch) in seen {
        let text = figure_text(label);
        let tw = area.estimate_text_size(&text, &font).map(|d| d.0 as i32).unwrap_or(8 * text.len() as i32);
        if x + 34 + tw > w as i32 - 10 {
            x = 80;
            y += 20;
        }
        match swatch {
            Swatch::Line(c, dash) => {
                let style = color(c).stroke_width(2);
                let pieces: &[(i32, i32)] = match dash {
                    Dash::Solid => &[(0, 24)],
                    Dash::Dashed => &[(0, 9), (15, 24)],
                    Dash::Dotted => &[(0, 3), (7, 10), (14, 17), (21, 24)],
                };
                for &(a, b) in pieces {
                    area.draw(&PathElement::new(vec![(x + a, y + 8), (x + b, y + 8)], style)).map_err(e)?;
                }
            }
            Swatch::Censored => {
                area.draw(&Circle::new((x + 12, y + 8), 6, BLACK.stroke_width(2))).map_err(e)?;
            }
            Swatch::Shade(kind) => {
                let grey = RGBColor(90, 90, 90);
                let (fill, rug) = match kind {
                    ShadeKind::LiftOff => (grey.mix(0.3).filled(), grey.filled()),
                    ShadeKind::Unloaded => (grey.mix(0.1).filled(), grey.stroke_width(1)),
                };
                area.draw(&Rectangle::new([(x, y), (x + 24, y + 16)], fill)).map_err(e)?;
                area.draw(&Rectangle::new([(x, y + 12), (x + 24, y + 16)], rug)).map_err(e)?;
            }
        }
        area.draw(&Text::new(text, (x + 30, y), font.clone())).map_err(e)?;
        x += 30 + tw + 24;
    }
    Ok(())
}

/// Tick values of a log axis over `[lo, hi]` (lo > 0): the sparsest of the decades, 1–3,
/// 1–2–5 and 1…9 per decade that gives at least three ticks inside (every other decade when the
/// decades alone are more than eight); over less than that, three evenly spaced round values.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Vec::new();
    }
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |mantissas: &[f64], step: i32| -> Vec<f64> {
        (k0..=k1)
            .filter(|k| (k - k0) % step == 0)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|v| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9))
            .collect()
    };
    let decades = inside(&[1.0], 1);
    if decades.len() > 8 {
        return inside(&[1.0], 2);
    }
    for m in [&[1.0][..], &[1.0, 3.0], &[1.0, 2.0, 5.0], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]] {
        let t = inside(m, 1);
        if t.len() >= 3 {
            return t;
        }
    }
    // within a factor of about 1.3: round values on a linear step
    let step = nice_step((hi - lo) / 3.0);
    let first = (lo / step).ceil() * step;
    (0..6).map(|i| first + f64::from(i) * step).filter(|v| *v <= hi).collect()
}

/// A round step (1, 2 or 5 × 10^k) close to `raw`.
fn nice_step(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn draw_stack<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    fig: &Figure,
    log_x: bool,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(&figure_text(&fig.title), ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let (legend, body) = root.split_vertically(LEGEND_HEIGHT);
    let all: Vec<&Series> = fig.panels.iter().flat_map(|p| p.series.iter()).collect();
    let shades: Vec<ShadeKind> = fig.panels.iter().flat_map(|p| p.shaded.iter().map(|s| s.kind)).collect();
    draw_legend(&legend, &all, &shades)?;
    let areas = body.split_evenly((fig.panels.len().max(1), 1));
    let xr = if log_x {
        let xs = all.iter().flat_map(|s| s.x.iter().copied()).filter(|&x| x > 0.0 && x.is_finite());
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        if !lo.is_finite() {
            return Err("no positive x for a log axis".into());
        }
        (lo / 1.3, hi * 1.3)
    } else {
        range(all.iter().flat_map(|s| s.x.iter().copied())).ok_or("no data")?
    };
    for (k, (panel, area)) in fig.panels.iter().zip(areas).enumerate() {
        let last = k + 1 == fig.panels.len();
        let mut builder = ChartBuilder::on(&area);
        builder.margin(6).x_label_area_size(if last { 36 } else { 18 }).y_label_area_size(70);
        let xlabel = if last { figure_text(&fig.xlabel) } else { String::new() };
        // values ≤ 0 have no place on a log axis: not drawn
        let mut panel = panel.clone();
        let log_y = panel.log_y;
        for s in &mut panel.series {
            let n = s.x.len().min(s.y.len());
            for i in 0..n {
                if (log_x && s.x[i] <= 0.0) || (log_y && s.y[i] <= 0.0) {
                    s.y[i] = f64::NAN;
                }
            }
        }
        let yr = if log_y {
            let ys = panel.series.iter().flat_map(|s| s.y.iter().copied()).filter(|&y| y > 0.0);
            let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
            if lo.is_finite() { (lo / 1.5, hi * 1.5) } else { (0.1, 10.0) }
        } else {
            range(panel.series.iter().flat_map(|s| s.y.iter().copied())).unwrap_or((-1.0, 1.0))
        };
        let (x, y) = (xr.0..xr.1, yr.0..yr.1);
        let e = |e: plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        // log axes: several round ticks, never a single label ([`log_ticks`])
        let (tx, ty) = (log_ticks(xr.0, xr.1), log_ticks(yr.0, yr.1));
        let d = PanelDraw { panel: &panel, xlabel: &xlabel, xr, yr };
        match (log_x, log_y) {
            (false, false) => d.draw(builder.build_cartesian_2d(x, y).map_err(e)?)?,
            (false, true) => {
                d.draw(builder.build_cartesian_2d(x, y.log_scale().with_key_points(ty)).map_err(e)?)?
            }
            (true, false) => {
                d.draw(builder.build_cartesian_2d(x.log_scale().with_key_points(tx), y).map_err(e)?)?
            }
            (true, true) => d.draw(
                builder
                    .build_cartesian_2d(x.log_scale().with_key_points(tx), y.log_scale().with_key_points(ty))
                    .map_err(e)?,
            )?,
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// What a panel draws with: the panel, its x label (empty but on the last panel), the x and
/// y ranges.
struct PanelDraw<'p> {
    panel: &'p Panel,
    xlabel: &'p str,
    xr: (f64, f64),
    yr: (f64, f64),
}

impl PanelDraw<'_> {
    /// One panel: grid and labels, the shaded intervals over the y range (at least
    /// [`MIN_SHADE_PX`] wide) with a rug mark at the bottom, the lines.
    fn draw<'a, DB, X, Y>(&self, mut chart: Chart<'a, DB, X, Y>) -> Result<(), String>
    where
        DB: DrawingBackend + 'a,
        X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
        Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    {
        let (panel, yr) = (self.panel, self.yr);
        let ylabel = figure_text(&panel.ylabel);
        let (fx, fy) = (|v: &f64| tick_label(*v), |v: &f64| tick_label(*v));
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(ylabel.as_str())
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15));
        if !self.xlabel.is_empty() {
            mesh.x_desc(self.xlabel);
        }
        mesh.light_line_style(RGBColor(235, 235, 235)).draw().map_err(|e| e.to_string())?;
        let px = chart.plotting_area().dim_in_pixel().0;
        // the rug: the bottom 6 % of the panel (in the axis' own scale)
        let rug_top = if panel.log_y { yr.0 * (yr.1 / yr.0).powf(0.06) } else { yr.0 + 0.06 * (yr.1 - yr.0) };
        for sh in &panel.shaded {
            let (a, b) = drawn_interval(sh.from, sh.to, self.xr, px);
            let c = color(sh.color);
            let (fill, rug) = match sh.kind {
                ShadeKind::LiftOff => (c.mix(0.2).filled(), c.filled()),
                ShadeKind::Unloaded => (c.mix(0.07).filled(), c.stroke_width(1)),
            };
            chart
                .draw_series([
                    Rectangle::new([(a, yr.0), (b, yr.1)], fill),
                    Rectangle::new([(a, yr.0), (b, rug_top)], rug),
                ])
                .map_err(|e| e.to_string())?;
        }
        draw_lines(&mut chart, &panel.series)
    }
}

/// The height of one of `n` stacked panels \[px\]: 220, 160 in a figure of more than six (the
/// paper's Fig. 8 has twelve).
fn panel_height(n: usize) -> u32 {
    if n > 6 { 160 } else { 220 }
}

/// Height of the legend strip between the title and the panels \[px\].
const LEGEND_HEIGHT: u32 = 46;

/// Write `fig` as `<stem>.png` and `<stem>.svg` (width × 220 px per panel, 160 px in a figure
/// of more than six).
pub fn save_figure(fig: &Figure, stem: &Path, width: u32) -> Result<(), PlotError> {
    save_figure_x(fig, stem, width, false)
}

/// [`save_figure`] with a logarithmic x axis when `log_x` (points at x ≤ 0 not drawn).
pub fn save_figure_x(fig: &Figure, stem: &Path, width: u32, log_x: bool) -> Result<(), PlotError> {
    ensure_font();
    if fig.panels.iter().all(|p| p.series.iter().all(|s| s.x.is_empty())) {
        return Err(PlotError::Empty(stem.display().to_string()));
    }
    let h = 60 + LEGEND_HEIGHT + panel_height(fig.panels.len()) * fig.panels.len() as u32;
    write_png_svg(stem, (width, h), |area| draw_stack(area, fig, log_x), |area| draw_stack(area, fig, log_x))
}

/// Draw a figure into memory (a bitmap with `draw_png`, an SVG text with `draw_svg`) and write
/// `<stem>.png` and `<stem>.svg` atomically ([`hfic_io::write_atomic`]): a failed write is one
/// line naming the file (never the backend's debug output) and leaves no partial figure.
fn write_png_svg(
    stem: &Path,
    (w, h): (u32, u32),
    draw_png: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
    draw_svg: impl FnOnce(DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    draw_png(BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area())
        .map_err(|m| backend_error(&png, m))?;
    let image = image::RgbImage::from_raw(w, h, rgb)
        .ok_or_else(|| backend_error(&png, "bitmap of the wrong size".into()))?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, image::ImageOutputFormat::Png)
        .map_err(|e| backend_error(&png, e.to_string()))?;
    hfic_io::write_atomic(&png, bytes.get_ref())?;
    let mut text = String::new();
    draw_svg(SVGBackend::with_string(&mut text, (w, h)).into_drawing_area())
        .map_err(|m| backend_error(&svg, m))?;
    hfic_io::write_atomic(&svg, text.as_bytes())?;
    Ok(())
}

/// An x–y plot (a path seen from above) with equal scales.
#[derive(Clone, Debug)]
pub struct XyFigure {
    /// Title.
    pub title: String,
    /// Axis labels with units.
    pub xlabel: String,
    /// See `xlabel`.
    pub ylabel: String,
    /// Curves (x = series.x, y = series.y).
    pub series: Vec<Series>,
}

/// A view's frame: white, the title, the legend strip of `series` under it; returns the area
/// left for the plot.
fn titled_with_legend<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    series: &[&Series],
) -> Result<DrawingArea<DB, plotters::coord::Shift>, String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(&figure_text(title), ("sans-serif", 20)).map_err(|e| e.to_string())?;
    let (legend, body) = root.split_vertically(LEGEND_HEIGHT);
    draw_legend(&legend, series, &[])?;
    Ok(body)
}

fn draw_xy<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    fig: &XyFigure,
) -> Result<(), String> {
    let body = titled_with_legend(root, &fig.title, &fig.series.iter().collect::<Vec<_>>())?;
    let xr = range(fig.series.iter().flat_map(|s| s.x.iter().copied())).ok_or("no data")?;
    let yr = range(fig.series.iter().flat_map(|s| s.y.iter().copied())).ok_or("no data")?;
    // equal scales: grow the smaller range
    let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
    let half = 0.5 * (xr.1 - xr.0).max(yr.1 - yr.0);
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)
        .map_err(|e| e.to_string())?;
    let (xl, yl) = (figure_text(&fig.xlabel), figure_text(&fig.ylabel));
    let f = |v: &f64| tick_label(*v);
    chart
        .configure_mesh()
        .x_desc(xl.as_str())
        .y_desc(yl.as_str())
        .x_label_formatter(&f)
        .y_label_formatter(&f)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    draw_lines(&mut chart, &fig.series)?;
    body.present().map_err(|e| e.to_string())
}

/// Write an x–y figure as `<stem>.png` and `<stem>.svg` (square, `size` px).
pub fn save_xy(fig: &XyFigure, stem: &Path, size: u32) -> Result<(), PlotError> {
    ensure_font();
    let size = (size, size + LEGEND_HEIGHT);
    write_png_svg(stem, size, |area| draw_xy(area, fig), |area| draw_xy(area, fig))
}

/// A view under the panels of [`save_figure_with_views`]: a 2-D path plot or a 3-D view.
#[derive(Clone, Debug)]
pub enum View {
    /// An x–y plot with equal scales ([`save_xy`]'s).
    Xy(XyFigure),
    /// A 3-D view with equal scales ([`save_xyz`]'s).
    Xyz(XyzFigure),
}

impl From<XyFigure> for View {
    fn from(f: XyFigure) -> Self {
        View::Xy(f)
    }
}

impl From<XyzFigure> for View {
    fn from(f: XyzFigure) -> Self {
        View::Xyz(f)
    }
}

impl View {
    fn is_empty(&self) -> bool {
        match self {
            View::Xy(f) => range(f.series.iter().flat_map(|s| s.x.iter().copied())).is_none(),
            View::Xyz(f) => f.is_empty(),
        }
    }
}

/// A paper figure of stacked time panels with views under them (the paper's Fig. 4 and 5: the
/// time diagrams, then the top view; Fig. 9: a front and a 3-D view), as one `<stem>.png` and
/// `<stem>.svg`: `width` wide, 220 px per panel, the views side by side in a strip `view` px
/// high. A figure without data, or with a view without data, is [`PlotError::Empty`].
pub fn save_figure_with_views(
    fig: &Figure,
    views: &[View],
    stem: &Path,
    width: u32,
    view: u32,
) -> Result<(), PlotError> {
    ensure_font();
    if fig.panels.iter().all(|p| p.series.iter().all(|s| s.x.is_empty())) || views.iter().any(View::is_empty)
    {
        return Err(PlotError::Empty(stem.display().to_string()));
    }
    let stack_h = 60 + LEGEND_HEIGHT + panel_height(fig.panels.len()) * fig.panels.len() as u32;
    let view_h = if views.is_empty() { 0 } else { view + LEGEND_HEIGHT };
    write_png_svg(
        stem,
        (width, stack_h + view_h),
        |area| draw_with_views(area, fig, views, stack_h),
        |area| draw_with_views(area, fig, views, stack_h),
    )
}

/// [`save_figure_with_views`]'s drawing: the stack in the top `stack_h` px, the views side by
/// side under it, each square and centred in its column.
fn draw_with_views<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    fig: &Figure,
    views: &[View],
    stack_h: u32,
) -> Result<(), String> {
    let (top, bottom) = area.split_vertically(stack_h);
    draw_stack(top, fig, false)?;
    if views.is_empty() {
        return Ok(());
    }
    bottom.fill(&WHITE).map_err(|e| e.to_string())?;
    for (v, a) in views.iter().zip(bottom.split_evenly((1, views.len()))) {
        let (w, h) = a.dim_in_pixel();
        let side = w.min(h);
        let (_, right) = a.split_horizontally((w - side) / 2);
        let (square, _) = right.split_horizontally(side);
        match v {
            View::Xy(f) => draw_xy(square, f)?,
            View::Xyz(f) => draw_xyz(square, f)?,
        }
    }
    Ok(())
}

/// Intervals of `t` where `flag` is false (e.g. contact lost), as (start, end) pairs.
pub fn intervals(t: &[f64], flag: &[bool]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, (&ti, &f)) in t.iter().zip(flag).enumerate() {
        match (f, start) {
            (false, None) => start = Some(ti),
            (true, Some(s)) => {
                out.push((s, t[i.saturating_sub(1)].max(s)));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(&e)) = (start, t.last()) {
        out.push((s, e));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure() -> Figure {
        let x: Vec<f64> = (0..200).map(|i| f64::from(i) * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|t| (3.0 * t).sin()).collect();
        let series = Series::new("F [N]", x, y, 1);
        Figure {
            title: "atomic".into(),
            xlabel: "t [s]".into(),
            panels: vec![Panel {
                ylabel: "F [N]".into(),
                series: vec![series],
                shaded: vec![Shade { from: 0.5, to: 0.7, color: 0, kind: ShadeKind::LiftOff }],
                log_y: false,
            }],
        }
    }

    /// The figures written through memory and hfic-io are byte for byte what plotters writes to
    /// a file itself (the committed results do not change with the atomic write).
    #[test]
    fn atomic_figures_are_plotters_own_bytes() {
        ensure_font();
        let dir = std::env::temp_dir().join(format!("hfic-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fig = figure();
        let h = 60 + LEGEND_HEIGHT + 220;
        save_figure(&fig, &dir.join("atomic"), 640).unwrap();
        let (png, svg) = (dir.join("direct.png"), dir.join("direct.svg"));
        draw_stack(BitMapBackend::new(&png, (640, h)).into_drawing_area(), &fig, false).unwrap();
        draw_stack(SVGBackend::new(&svg, (640, h)).into_drawing_area(), &fig, false).unwrap();
        for ext in ["png", "svg"] {
            let a = std::fs::read(dir.join(format!("atomic.{ext}"))).unwrap();
            let b = std::fs::read(dir.join(format!("direct.{ext}"))).unwrap();
            assert!(a == b, "{ext}: {} vs {} bytes", a.len(), b.len());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
