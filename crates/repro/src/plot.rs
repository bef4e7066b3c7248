//! Figures like the paper's: stacked time-series panels with a shared time axis, shaded
//! intervals (contact-loss phases), and x–y path plots; written as PNG and SVG with plotters
//! (pure Rust, the DejaVu Sans font embedded through the `dejavu` crate: no system fonts).

use std::path::Path;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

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
    /// Index into the palette (same index, same colour across panels).
    pub color: usize,
    /// Dashed (for desired/reference values; drawn on top of the solid lines).
    pub dashed: bool,
    /// A marker at every point (sweeps: each point is a run).
    pub markers: bool,
    /// Points drawn as a cross instead of a dot (sweeps: runs that were not physical); empty:
    /// none.
    pub crossed: Vec<bool>,
}

impl Series {
    /// A solid line.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: usize) -> Self {
        Self { label: label.into(), x, y, color, dashed: false, markers: false, crossed: Vec::new() }
    }
    /// A dashed line (references).
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
    /// With a marker at every point.
    pub fn with_markers(mut self) -> Self {
        self.markers = true;
        self
    }
    /// With markers, a cross at each point whose `crossed` flag is set.
    pub fn with_crossed(mut self, crossed: Vec<bool>) -> Self {
        self.markers = true;
        self.crossed = crossed;
        self
    }
}

/// One panel of a stacked figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// y-axis label with unit, e.g. "F \[N\]".
    pub ylabel: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Shaded x intervals (contact lost), in the colour of the series with the same index.
    pub shaded: Vec<(f64, f64, usize)>,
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

const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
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

/// Draw the lines: solid ones first, the dashed references on top, markers where asked.
fn draw_lines<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64>, Y: Ranged<ValueType = f64>>(
    chart: &mut Chart<'a, DB, X, Y>,
    series: &[Series],
) -> Result<(), String> {
    let order = series.iter().filter(|s| !s.dashed).chain(series.iter().filter(|s| s.dashed));
    for s in order {
        let style = ShapeStyle { color: color(s.color).to_rgba(), filled: false, stroke_width: 2 };
        let pts = || s.x.iter().copied().zip(s.y.iter().copied()).filter(|(_, y)| y.is_finite());
        if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts(), 8, 5, style)).map_err(|e| e.to_string())?;
        } else {
            chart.draw_series(LineSeries::new(pts(), style)).map_err(|e| e.to_string())?;
        }
        if s.markers {
            let c = color(s.color);
            let crossed = |i: usize| s.crossed.get(i).copied().unwrap_or(false);
            let all = || {
                s.x.iter().copied().zip(s.y.iter().copied()).enumerate().filter(|(_, (_, y))| y.is_finite())
            };
            chart
                .draw_series(all().filter(|&(i, _)| !crossed(i)).map(|(_, p)| Circle::new(p, 4, c.filled())))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(
                    all().filter(|&(i, _)| crossed(i)).map(|(_, p)| Cross::new(p, 6, c.stroke_width(2))),
                )
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// One legend for the whole figure, in a strip of its own above the panels (never over data):
/// each distinct (label, colour, dash) once, in order of appearance.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    series: &[&Series],
) -> Result<(), String> {
    let mut seen: Vec<(&str, usize, bool)> = Vec::new();
    for s in series {
        if !s.label.is_empty() && !seen.iter().any(|e| e.0 == s.label && e.1 == s.color && e.2 == s.dashed) {
            seen.push((s.label.as_str(), s.color, s.dashed));
        }
    }
    let font: TextStyle<'_> = ("sans-serif", 14).into_font().into();
    let (w, _) = area.dim_in_pixel();
    let (mut x, mut y) = (80i32, 6i32);
    for (label, c, dashed) in seen {
        let text = figure_text(label);
        let tw = area.estimate_text_size(&text, &font).map(|d| d.0 as i32).unwrap_or(8 * text.len() as i32);
        if x + 34 + tw > w as i32 - 10 {
            x = 80;
            y += 20;
        }
        let style = color(c).stroke_width(2);
        let line = if dashed {
            vec![
                PathElement::new(vec![(x, y + 8), (x + 9, y + 8)], style),
                PathElement::new(vec![(x + 15, y + 8), (x + 24, y + 8)], style),
            ]
        } else {
            vec![PathElement::new(vec![(x, y + 8), (x + 24, y + 8)], style)]
        };
        for l in line {
            area.draw(&l).map_err(|e| e.to_string())?;
        }
        area.draw(&Text::new(text, (x + 30, y), font.clone())).map_err(|e| e.to_string())?;
        x += 30 + tw + 24;
    }
    Ok(())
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
    draw_legend(&legend, &all)?;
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
        match (log_x, log_y) {
            (false, false) => {
                draw_panel(builder.build_cartesian_2d(x, y).map_err(e)?, &panel, &xlabel, yr, (log_x, log_y))?
            }
            (false, true) => draw_panel(
                builder.build_cartesian_2d(x, y.log_scale()).map_err(e)?,
                &panel,
                &xlabel,
                yr,
                (log_x, log_y),
            )?,
            (true, false) => draw_panel(
                builder.build_cartesian_2d(x.log_scale(), y).map_err(e)?,
                &panel,
                &xlabel,
                yr,
                (log_x, log_y),
            )?,
            (true, true) => draw_panel(
                builder.build_cartesian_2d(x.log_scale(), y.log_scale()).map_err(e)?,
                &panel,
                &xlabel,
                yr,
                (log_x, log_y),
            )?,
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// One panel: grid and labels, the shaded intervals over `yr`, the lines.
fn draw_panel<'a, DB, X, Y>(
    mut chart: Chart<'a, DB, X, Y>,
    panel: &Panel,
    xlabel: &str,
    yr: (f64, f64),
    log: (bool, bool),
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let ylabel = figure_text(&panel.ylabel);
    let (fx, fy) = (|v: &f64| tick_label(*v), |v: &f64| tick_label(*v));
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(ylabel.as_str())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15));
    if !xlabel.is_empty() {
        mesh.x_desc(xlabel);
    }
    // a log axis over decades labels every decade's 1…9 by default: fewer, so they do not overlap
    if log.0 {
        mesh.x_labels(4);
    }
    if log.1 {
        // over decades: the decades only; within about one: a few values, not every 1…9
        mesh.y_labels(if yr.1 / yr.0 > 100.0 { 4 } else { 6 });
    }
    mesh.light_line_style(RGBColor(235, 235, 235)).draw().map_err(|e| e.to_string())?;
    for &(a, b, c) in &panel.shaded {
        let col = color(c).mix(0.15);
        chart
            .draw_series(std::iter::once(Rectangle::new([(a, yr.0), (b, yr.1)], col.filled())))
            .map_err(|e| e.to_string())?;
    }
    draw_lines(&mut chart, &panel.series)
}

/// Height of the legend strip between the title and the panels \[px\].
const LEGEND_HEIGHT: u32 = 46;

/// Write `fig` as `<stem>.png` and `<stem>.svg` (width × 220 px per panel).
pub fn save_figure(fig: &Figure, stem: &Path, width: u32) -> Result<(), PlotError> {
    save_figure_x(fig, stem, width, false)
}

/// [`save_figure`] with a logarithmic x axis when `log_x` (points at x ≤ 0 not drawn).
pub fn save_figure_x(fig: &Figure, stem: &Path, width: u32, log_x: bool) -> Result<(), PlotError> {
    ensure_font();
    if fig.panels.iter().all(|p| p.series.iter().all(|s| s.x.is_empty())) {
        return Err(PlotError::Empty(stem.display().to_string()));
    }
    let h = 60 + LEGEND_HEIGHT + 220 * fig.panels.len() as u32;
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

fn draw_xy<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    fig: &XyFigure,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(&figure_text(&fig.title), ("sans-serif", 20)).map_err(|e| e.to_string())?;
    let (legend, body) = root.split_vertically(LEGEND_HEIGHT);
    draw_legend(&legend, &fig.series.iter().collect::<Vec<_>>())?;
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
    root.present().map_err(|e| e.to_string())
}

/// Write an x–y figure as `<stem>.png` and `<stem>.svg` (square, `size` px).
pub fn save_xy(fig: &XyFigure, stem: &Path, size: u32) -> Result<(), PlotError> {
    ensure_font();
    let size = (size, size + LEGEND_HEIGHT);
    write_png_svg(stem, size, |area| draw_xy(area, fig), |area| draw_xy(area, fig))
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
                shaded: vec![(0.5, 0.7, 0)],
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
