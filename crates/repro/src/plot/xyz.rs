//! 3-D views of paths (the paper's Fig. 9): [`Series3`] lines in an equal-scale box, drawn
//! with plotters' 3-D coordinates, the axis names and outward ticks drawn here (plotters 0.3.7
//! has neither).

use plotters::coord::CoordTranslate;
use plotters::coord::cartesian::Cartesian3d;
use plotters::coord::types::RangedCoordf64;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::*;

/// One line of a 3-D view: a [`Series`] (its label, x, y, colour and dash, built as for the
/// 2-D views: [`Series::desired`], [`Series::law`]) with a z coordinate. Drawn as in 2-D: the
/// dashed references first and thin (dashed in the picture, after the projection), the traces
/// on top; a missing coordinate (NaN) or a crossed point breaks the line ([`segments3`]).
/// Markers are not drawn in 3-D.
#[derive(Clone, Debug)]
pub struct Series3 {
    /// Label, x and y values and style.
    pub series: Series,
    /// z values.
    pub z: Vec<f64>,
}

impl Series3 {
    /// `series` (x, y and style) with z values `z`.
    pub fn new(series: Series, z: Vec<f64>) -> Self {
        Self { series, z }
    }
}

/// [`segments`] of a 3-D line: runs of consecutive points with three finite coordinates,
/// broken at a missing value and at a crossed point.
pub fn segments3(s: &Series3) -> Vec<Vec<(f64, f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64, f64)>> = Vec::new();
    let mut cur = Vec::new();
    for (i, ((&x, &y), &z)) in s.series.x.iter().zip(&s.series.y).zip(&s.z).enumerate() {
        if x.is_finite() && y.is_finite() && z.is_finite() && !s.series.is_crossed(i) {
            cur.push((x, y, z));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// A 3-D view of paths (x, y, z): a parallel projection from the direction `pitch`, `yaw`,
/// z up and the axes a right-handed frame, with equal scales on the three axes (a box fitted
/// to the data, its sides in proportion, the shortest at least a quarter of the longest),
/// ticks, tick labels and axis names on three of the box's edges, the legend above as in the
/// 2-D views. Written by [`save_xyz`] or under a figure's panels ([`View::Xyz`]).
#[derive(Clone, Debug)]
pub struct XyzFigure {
    /// Title.
    pub title: String,
    /// Axis labels with units: x, y, z.
    pub labels: [String; 3],
    /// Curves.
    pub series: Vec<Series3>,
    /// Elevation of the eye above the x–y plane \[rad\] (0: seen from the side, π/2: from
    /// above).
    pub pitch: f64,
    /// Turn of the eye about z \[rad\] (0: looking along +y, the x axis pointing right;
    /// positive: the eye moved round towards +x, x pointing right and out of the picture, y
    /// right and into it).
    pub yaw: f64,
}

impl XyzFigure {
    /// The default elevation of the eye \[rad\] (about 28°).
    pub const PITCH: f64 = 0.5;
    /// The default turn of the eye about z \[rad\] (about 34°).
    pub const YAW: f64 = 0.6;

    /// A figure seen from the default direction ([`Self::PITCH`], [`Self::YAW`]).
    pub fn new(title: impl Into<String>, labels: [&str; 3], series: Vec<Series3>) -> Self {
        Self {
            title: title.into(),
            labels: labels.map(str::to_owned),
            series,
            pitch: Self::PITCH,
            yaw: Self::YAW,
        }
    }

    /// Seen from elevation `pitch` and turn `yaw` \[rad\] (see the fields).
    pub fn viewed_from(mut self, pitch: f64, yaw: f64) -> Self {
        (self.pitch, self.yaw) = (pitch, yaw);
        self
    }

    pub(super) fn is_empty(&self) -> bool {
        self.series.iter().all(|s| segments3(s).is_empty())
    }
}

/// The plotters 3-D chart of [`draw_xyz`]: plotters' x right, y up, z towards the eye.
type Chart3<'a, DB> = ChartContext<'a, DB, Cartesian3d<RangedCoordf64, RangedCoordf64, RangedCoordf64>>;

/// A point of the base frame (x, y, z) in plotters' 3-D coordinates: (x, z, −y), which keeps
/// the frame right-handed with z up (the z tick labels of plotters are −y).
fn to_plotters((x, y, z): (f64, f64, f64)) -> (f64, f64, f64) {
    (x, z, -y)
}

/// The box of a 3-D view with equal scales on its three axes: `r` with every range shorter
/// than [`MIN_BOX_SIDE`] of the longest grown about its centre to that (a nearly flat path
/// keeps a box of some height), each side drawn in proportion to its range.
fn equal_scale_box(r: [(f64, f64); 3]) -> [(f64, f64); 3] {
    let longest = r.iter().map(|(lo, hi)| hi - lo).fold(0.0, f64::max);
    r.map(|(lo, hi)| {
        let (c, half) = (0.5 * (lo + hi), 0.5 * (hi - lo).max(MIN_BOX_SIDE * longest));
        (c - half, c + half)
    })
}

/// The shortest side of a 3-D view's box, a fraction of the longest.
const MIN_BOX_SIDE: f64 = 0.25;

/// Room kept free around a 3-D view's box for the tick labels and axis names \[px\]:
/// left and right, above and below.
const BOX_MARGIN: (f64, f64) = (70.0, 35.0);

/// The longest side of a 3-D view's box before the projection scales it to the area \[px\]:
/// plotters rounds a point to a whole pixel of the box before it projects it, and a box much
/// larger than the picture keeps that rounding far below a pixel of the picture.
const BOX_PX: f64 = 4000.0;

/// Draw a 3-D view: title, legend strip, the box (plotters' back panels and grid), the lines,
/// then the ticks, labels and axis names ([`Axis3`]) over everything.
pub(super) fn draw_xyz<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    fig: &XyzFigure,
) -> Result<(), String> {
    let body =
        titled_with_legend(root, &fig.title, &fig.series.iter().map(|s| &s.series).collect::<Vec<_>>())?;
    // each line's pieces in plotters' coordinates
    let plotters_segments = |s: &Series3| -> Vec<Vec<(f64, f64, f64)>> {
        segments3(s).into_iter().map(|g| g.into_iter().map(to_plotters).collect()).collect()
    };
    let segs: Vec<_> = fig.series.iter().map(|s| (&s.series, plotters_segments(s))).collect();
    let pts = || segs.iter().flat_map(|(_, g)| g.iter().flatten());
    let r = [
        range(pts().map(|p| p.0)).ok_or("no data")?,
        range(pts().map(|p| p.1)).ok_or("no data")?,
        range(pts().map(|p| p.2)).ok_or("no data")?,
    ];
    let r = equal_scale_box(r);
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .build_cartesian_3d(r[0].0..r[0].1, r[1].0..r[1].1, r[2].0..r[2].1)
        .map_err(e)?;
    // equal scales: each side of the box in proportion to its range, the longest
    // [`BOX_PX`] (the projection's scale below fits the box to the area)
    let longest = r.iter().map(|(lo, hi)| hi - lo).fold(0.0, f64::max);
    let side = |k: usize| ((r[k].1 - r[k].0) / longest * BOX_PX).round().max(1.0) as i32;
    chart.set_3d_pixel_range((side(0), side(1), side(2)));
    let project = |chart: &mut Chart3<'_, DB>, scale: f64| {
        chart.with_projection(|mut p| {
            p.pitch = fig.pitch;
            p.yaw = fig.yaw;
            p.scale = scale;
            p.into_matrix()
        });
    };
    project(&mut chart, 1.0);
    // the box's projection is symmetric about the area's centre: scaled to fit in it with
    // room for the labels
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let centre = (f64::from(xs.start + xs.end) / 2.0, f64::from(ys.start + ys.end) / 2.0);
    let (mut hw, mut hh) = (1.0f64, 1.0f64);
    for i in 0..8 {
        let c = |k: usize| if i >> k & 1 == 0 { r[k].0 } else { r[k].1 };
        let (px, py) = chart.as_coord_spec().translate(&(c(0), c(1), c(2)));
        hw = hw.max((f64::from(px) - centre.0).abs());
        hh = hh.max((f64::from(py) - centre.1).abs());
    }
    let room = (
        0.5 * f64::from(xs.end - xs.start) - BOX_MARGIN.0,
        0.5 * f64::from(ys.end - ys.start) - BOX_MARGIN.1,
    );
    project(&mut chart, (room.0 / hw).min(room.1 / hh).max(0.05));
    // plotters' axes: x, y up (base z), z (base −y); their ticks and labels drawn here
    // ([`Axis3`]), plotters drawing the panels, grid and axis lines only
    let axes: [Axis3; 3] = std::array::from_fn(|k| Axis3::of(&chart, r, k));
    let none = |_: &f64| String::new();
    chart
        .configure_axes()
        .tick_size(0)
        .x_labels(axes[0].labels)
        .y_labels(axes[1].labels)
        .z_labels(axes[2].labels)
        .max_light_lines(4)
        .x_formatter(&none)
        .y_formatter(&none)
        .z_formatter(&none)
        .light_grid_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    for (s, g) in drawing_order(&segs, |(s, _)| s) {
        let style = line_style(s);
        for seg in g {
            let seg = seg.iter().copied();
            match s.dash {
                Dash::Dashed => chart.draw_series(DashedLineSeries::new(seg, 8, 5, style)),
                Dash::Dotted => chart.draw_series(DashedLineSeries::new(seg, 3, 3, style)),
                Dash::Solid => chart.draw_series(LineSeries::new(seg, style)),
            }
            .map_err(e)?;
        }
    }
    let names = [&fig.labels[0], &fig.labels[2], &fig.labels[1]];
    let mut taken = Vec::new();
    for (k, (axis, name)) in axes.iter().zip(names).enumerate() {
        let value = |v: f64| tick_label(if k == 2 { -v } else { v });
        axis.draw(&chart, r[k], &value, &figure_text(name), &mut taken).map_err(e)?;
    }
    body.present().map_err(|e| e.to_string())
}

/// Tick length of the 3-D axes \[px\].
const TICK_3D: i32 = 6;

/// One axis of a 3-D view as drawn: on the box edge plotters 0.3.7 draws its line on (of the
/// four edges along the axis on the back panels, the nearest the eye, then the highest:
/// `draw_axis` of plotters' `chart/context/cartesian3d/draw_impl.rs`, replicated here as
/// plotters does not expose it), its ticks and labels pointing out of the box horizontally or
/// vertically, whichever is more across the edge. Plotters' own ticks point away from the
/// centre as seen from the edge's first end, into the box for some views, and its 3-D axes
/// have no names: both are drawn here.
struct Axis3 {
    /// Which of plotters' axes (0 x, 1 y, 2 z).
    k: usize,
    /// The edge's ends (plotters' coordinates; the axis' own coordinate at its lower and
    /// upper end).
    ends: [[f64; 3]; 2],
    /// Their pixels.
    px: [(i32, i32); 2],
    /// The labels' side: (±1, 0) or (0, ±1).
    dir: (i32, i32),
    /// At most this many labels (as many as fit along the edge, 2 to 8).
    labels: usize,
}

impl Axis3 {
    /// Plotters' axis `k` (0 x, 1 y, 2 z) of a box spanning `r`, as projected in `chart`.
    fn of<DB: DrawingBackend>(chart: &Chart3<'_, DB>, r: [(f64, f64); 3], k: usize) -> Self {
        let coord = chart.as_coord_spec();
        let depth = |p: [f64; 3]| coord.projected_depth(&p[0], &p[1], &p[2]);
        let px = |p: [f64; 3]| coord.translate(&(p[0], p[1], p[2]));
        let lo = [r[0].0, r[1].0, r[2].0];
        // the back panel across axis i: at its lower or upper end
        let back = |i: usize| {
            let mut c = lo;
            c[i] = r[i].1;
            if depth(lo) >= depth(c) { r[i].0 } else { r[i].1 }
        };
        let mut edges = Vec::new();
        for i in (0..3).filter(|&i| i != k) {
            let j = 3 - i - k;
            for v in [r[j].0, r[j].1] {
                let (mut a, mut b) = (lo, lo);
                (a[k], b[k]) = (r[k].0, r[k].1);
                (a[i], b[i], a[j], b[j]) = (back(i), back(i), v, v);
                edges.push([a, b]);
            }
        }
        let key = |e: &[[f64; 3]; 2]| (depth(e[0]) + depth(e[1]), px(e[0]).1 + px(e[1]).1);
        let ends = edges.into_iter().min_by_key(key).unwrap_or([lo, lo]);
        let [pa, pb] = ends.map(px);
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        let axis = (pb.0 - pa.0, pb.1 - pa.1);
        let dir = if axis.0.abs() < axis.1.abs() {
            (if pa.0 + pb.0 < xs.start + xs.end { -1 } else { 1 }, 0)
        } else {
            (0, if pa.1 + pb.1 < ys.start + ys.end { -1 } else { 1 })
        };
        // labels 40 px apart across, or 18 px along the edge
        let fit = (f64::from(axis.0.abs()) / 40.0).max(f64::from(axis.1.abs()) / 18.0);
        Self { k, ends, px: [pa, pb], dir, labels: (fit as usize).clamp(2, 8) }
    }

    /// The ticks at plotters' key points of `range`, labelled `value`, and the axis' `name`:
    /// above the top end of a steep edge (the vertical axis; beside the labels it would need
    /// more room across than a view has), else at the middle of the edge beyond the row of
    /// labels (moved square to a slanted edge, clear of the labels' extent across it and its
    /// own).
    fn draw<DB: DrawingBackend>(
        &self,
        chart: &Chart3<'_, DB>,
        range: (f64, f64),
        value: &dyn Fn(f64) -> String,
        name: &str,
        taken: &mut Vec<[f64; 4]>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let area = chart.plotting_area();
        let coord = chart.as_coord_spec();
        let k = self.k;
        let label_font: TextStyle<'_> = ("sans-serif", 13).into_font().into();
        let font: TextStyle<'_> = ("sans-serif", 15).into_font().into();
        let (dx, dy) = self.dir;
        // the labels' anchor, pointing away from the edge
        let anchor = match (dx, dy) {
            (x, _) if x < 0 => Pos::new(HPos::Right, VPos::Center),
            (x, _) if x > 0 => Pos::new(HPos::Left, VPos::Center),
            (_, y) if y < 0 => Pos::new(HPos::Center, VPos::Bottom),
            _ => Pos::new(HPos::Center, VPos::Top),
        };
        let size = |t: &str, f: &TextStyle<'_>| {
            area.estimate_text_size(t, f).map_or((40.0, 15.0), |d| (f64::from(d.0), f64::from(d.1)))
        };
        // the box a text of `size` anchored (`pos`) at `p` plus `offset` px covers, 2 px around
        let cover = |p: [f64; 3], offset: (i32, i32), (w, h): (f64, f64), pos: Pos| {
            let fx = match pos.h_pos {
                HPos::Left => 0.0,
                HPos::Center => 0.5,
                HPos::Right => 1.0,
            };
            let fy = match pos.v_pos {
                VPos::Top => 0.0,
                VPos::Center => 0.5,
                VPos::Bottom => 1.0,
            };
            let (x, y) = coord.translate(&(p[0], p[1], p[2]));
            let (x, y) = (f64::from(x + offset.0) - fx * w, f64::from(y + offset.1) - fy * h);
            [x - 2.0, y - 2.0, x + w + 2.0, y + h + 2.0]
        };
        let overlaps = |a: &[f64; 4], b: &[f64; 4]| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
        let tick = BLACK.mix(0.8);
        let at = (2 * dx * TICK_3D, 2 * dy * TICK_3D);
        let mut widest = (0.0f64, 0.0f64);
        for v in RangedCoordf64::from(range.0..range.1).key_points(self.labels) {
            let mut p = self.ends[0];
            p[k] = v;
            let p3 = (p[0], p[1], p[2]);
            area.draw(
                &(EmptyElement::at(p3) + PathElement::new(vec![(0, 0), (dx * TICK_3D, dy * TICK_3D)], tick)),
            )?;
            let text = value(v);
            let wh = size(&text, &label_font);
            widest = (widest.0.max(wh.0), widest.1.max(wh.1));
            // a label where another axis' label already is (at a shared corner) is left out
            let b = cover(p, at, wh, anchor);
            if taken.iter().all(|t| !overlaps(t, &b)) {
                taken.push(b);
                area.draw(&(EmptyElement::at(p3) + Text::new(text, at, label_font.pos(anchor))))?;
            }
        }
        let [pa, pb] = self.px;
        let (p, offset, anchor) = if dy == 0 {
            let top = if pa.1 < pb.1 { self.ends[0] } else { self.ends[1] };
            let offset = ((f64::from(dx) * (f64::from(2 * TICK_3D) + 0.5 * widest.0)) as i32, -14);
            (top, offset, Pos::new(HPos::Center, VPos::Bottom))
        } else {
            let axis = (f64::from(pb.0 - pa.0), f64::from(pb.1 - pa.1));
            let len = axis.0.hypot(axis.1).max(1.0);
            let (cos, sin) = ((axis.0 / len).abs(), (axis.1 / len).abs());
            let mut n = (-axis.1 / len, axis.0 / len);
            if n.1 * f64::from(dy) < 0.0 {
                n = (-n.0, -n.1);
            }
            let extent = |(w, h): (f64, f64)| 0.5 * h * cos + 0.5 * w * sin;
            let row = f64::from(2 * TICK_3D) + 0.5 * widest.1;
            let d = row * cos + extent(widest) + extent(size(name, &font)) + 4.0;
            let mid = std::array::from_fn(|i| 0.5 * (self.ends[0][i] + self.ends[1][i]));
            (mid, ((n.0 * d).round() as i32, (n.1 * d).round() as i32), Pos::new(HPos::Center, VPos::Center))
        };
        taken.push(cover(p, offset, size(name, &font), anchor));
        area.draw(
            &(EmptyElement::at((p[0], p[1], p[2])) + Text::new(name.to_owned(), offset, font.pos(anchor))),
        )
    }
}

/// Write a 3-D view as `<stem>.png` and `<stem>.svg` (square, `size` px, a legend strip
/// above); a figure without a point of three finite coordinates is [`PlotError::Empty`].
pub fn save_xyz(fig: &XyzFigure, stem: &Path, size: u32) -> Result<(), PlotError> {
    ensure_font();
    if fig.is_empty() {
        return Err(PlotError::Empty(stem.display().to_string()));
    }
    let size = (size, size + LEGEND_HEIGHT);
    write_png_svg(stem, size, |area| draw_xyz(area, fig), |area| draw_xyz(area, fig))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3-D view's box keeps equal scales: the longest range as it is, a shorter one grown
    /// about its centre to a quarter of it at least, one longer than that as it is.
    #[test]
    fn a_3d_box_grows_only_its_short_sides_about_their_centres() {
        let r = equal_scale_box([(0.0, 0.2), (1.0, 1.1), (0.3, 0.31)]);
        let len = r.map(|(lo, hi)| hi - lo);
        let centre = r.map(|(lo, hi)| 0.5 * (lo + hi));
        assert!((len[0] - 0.2).abs() < 1e-12 && (len[1] - 0.1).abs() < 1e-12, "{r:?}");
        assert!((len[2] - MIN_BOX_SIDE * 0.2).abs() < 1e-12, "{r:?}");
        for (c, want) in centre.iter().zip([0.1, 1.05, 0.305]) {
            assert!((c - want).abs() < 1e-12, "{r:?}");
        }
        // base (x, y, z) is plotters' (x, z, −y): z up, the frame right-handed
        assert_eq!(to_plotters((1.0, 2.0, 3.0)), (1.0, 3.0, -2.0));
    }
}
