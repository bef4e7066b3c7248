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
    /// Dashed (for desired/reference values).
    pub dashed: bool,
}

impl Series {
    /// A solid line.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: usize) -> Self {
        Self { label: label.into(), x, y, color, dashed: false }
    }
    /// A dashed line (references).
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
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
    let pad = ((hi - lo) * 0.06).max(1e-9 * (1.0 + hi.abs()));
    Some((lo - pad, hi + pad))
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draw the lines (dashed ones thinner) with their legend entries.
fn draw_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    series: &[Series],
) -> Result<(), String> {
    for s in series {
        let style = ShapeStyle {
            color: color(s.color).to_rgba(),
            filled: false,
            stroke_width: if s.dashed { 1 } else { 2 },
        };
        let pts = s.x.iter().copied().zip(s.y.iter().copied()).filter(|(_, y)| y.is_finite());
        let anno = if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts, 6, 4, style)).map_err(|e| e.to_string())?
        } else {
            chart.draw_series(LineSeries::new(pts, style)).map_err(|e| e.to_string())?
        };
        let c = color(s.color);
        anno.label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    if series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_stack<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    fig: &Figure,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(&fig.title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((fig.panels.len().max(1), 1));
    let xr = range(fig.panels.iter().flat_map(|p| p.series.iter().flat_map(|s| s.x.iter().copied())))
        .ok_or("no data")?;
    for (k, (panel, area)) in fig.panels.iter().zip(areas).enumerate() {
        let yr = range(panel.series.iter().flat_map(|s| s.y.iter().copied())).unwrap_or((-1.0, 1.0));
        let last = k + 1 == fig.panels.len();
        let mut chart = ChartBuilder::on(&area)
            .margin(6)
            .x_label_area_size(if last { 36 } else { 18 })
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(|e| e.to_string())?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(panel.ylabel.as_str())
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15));
        if last {
            mesh.x_desc(fig.xlabel.as_str());
        }
        mesh.light_line_style(RGBColor(235, 235, 235)).draw().map_err(|e| e.to_string())?;
        for &(a, b, c) in &panel.shaded {
            let col = color(c).mix(0.15);
            chart
                .draw_series(std::iter::once(Rectangle::new([(a, yr.0), (b, yr.1)], col.filled())))
                .map_err(|e| e.to_string())?;
        }
        draw_lines(&mut chart, &panel.series)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Write `fig` as `<stem>.png` and `<stem>.svg` (width × 220 px per panel).
pub fn save_figure(fig: &Figure, stem: &Path, width: u32) -> Result<(), PlotError> {
    ensure_font();
    if fig.panels.iter().all(|p| p.series.iter().all(|s| s.x.is_empty())) {
        return Err(PlotError::Empty(stem.display().to_string()));
    }
    let h = 60 + 220 * fig.panels.len() as u32;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_stack(BitMapBackend::new(&png, (width, h)).into_drawing_area(), fig)
        .map_err(|m| backend_error(&png, m))?;
    draw_stack(SVGBackend::new(&svg, (width, h)).into_drawing_area(), fig)
        .map_err(|m| backend_error(&svg, m))?;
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
    let xr = range(fig.series.iter().flat_map(|s| s.x.iter().copied())).ok_or("no data")?;
    let yr = range(fig.series.iter().flat_map(|s| s.y.iter().copied())).ok_or("no data")?;
    // equal scales: grow the smaller range
    let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
    let half = 0.5 * (xr.1 - xr.0).max(yr.1 - yr.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(&fig.title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(fig.xlabel.as_str())
        .y_desc(fig.ylabel.as_str())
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
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_xy(BitMapBackend::new(&png, (size, size)).into_drawing_area(), fig)
        .map_err(|m| backend_error(&png, m))?;
    draw_xy(SVGBackend::new(&svg, (size, size)).into_drawing_area(), fig)
        .map_err(|m| backend_error(&svg, m))?;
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
