//! The figure writer produces PNG and SVG files with the content asked for.

use hfic::plot::{Figure, Panel, Series, Shade, ShadeKind, XyFigure, intervals, save_figure, save_xy};

#[test]
fn figures_are_written() {
    let dir = std::env::temp_dir().join(format!("hfic-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let t: Vec<f64> = (0..500).map(|k| k as f64 * 0.01).collect();
    let f: Vec<f64> = t.iter().map(|t| 10.0 + (3.0 * t).sin()).collect();
    let flag: Vec<bool> = t.iter().map(|t| !(1.0..1.5).contains(t)).collect();
    let shaded: Vec<Shade> = intervals(&t, &flag)
        .into_iter()
        .map(|(from, to)| Shade { from, to, color: 2, kind: ShadeKind::LiftOff })
        .collect();
    assert_eq!(shaded.len(), 1);
    let fig = Figure {
        title: "test".into(),
        xlabel: "t [s]".into(),
        panels: vec![
            Panel {
                ylabel: "F [N]".into(),
                series: vec![
                    Series::new("actual", t.clone(), f.clone(), 1),
                    Series::new("desired", t.clone(), vec![10.0; 500], 0).dashed(),
                ],
                shaded,
                log_y: false,
            },
            Panel {
                ylabel: "e [N]".into(),
                series: vec![Series::new("error", t.clone(), f.iter().map(|x| x - 10.0).collect(), 2)],
                shaded: vec![],
                log_y: false,
            },
        ],
    };
    save_figure(&fig, &dir.join("stack"), 900).unwrap();
    let xy = XyFigure {
        title: "path".into(),
        xlabel: "x [m]".into(),
        ylabel: "y [m]".into(),
        series: vec![Series::new("p", f.clone(), t.clone(), 1)],
    };
    save_xy(&xy, &dir.join("xy"), 500).unwrap();
    for name in ["stack.png", "stack.svg", "xy.png", "xy.svg"] {
        let len = std::fs::metadata(dir.join(name)).unwrap().len();
        assert!(len > 5_000, "{name}: {len} bytes");
    }
    let svg = std::fs::read_to_string(dir.join("stack.svg")).unwrap();
    assert!(svg.contains("F [N]") && svg.contains("t [s]"), "axis labels in the SVG");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn figure_text_keeps_derivatives_readable_and_ticks_clean() {
    use hfic::plot::figure_text;
    assert_eq!(figure_text("peak ‖q̇‖ [rad/s]"), "peak ‖dq/dt‖ [rad/s]");
    assert_eq!(figure_text("‖ṗ‖ [m/s]"), "‖dp/dt‖ [m/s]");
    assert_eq!(figure_text("proposed, q̇ = 0 in eq. 19"), "proposed, dq/dt = 0 in eq. 19");
    assert_eq!(figure_text("Φ (tool–surface) [mm]"), "Φ (tool–surface) [mm]");
    // a figure written with such labels has no dot-less letters and no "-0" tick
    let dir = std::env::temp_dir().join(format!("hfic-plot-text-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.01).collect();
    let y: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
    let fig = Figure {
        title: "q̇ test".into(),
        xlabel: "t [s]".into(),
        panels: vec![Panel {
            ylabel: "‖q̇‖ [rad/s]".into(),
            series: vec![Series::new("q̇ = 0", t.clone(), y, 1)],
            shaded: vec![],
            log_y: false,
        }],
    };
    save_figure(&fig, &dir.join("text"), 600).unwrap();
    let svg = std::fs::read_to_string(dir.join("text.svg")).unwrap();
    assert!(svg.contains("‖dq/dt‖ [rad/s]") && svg.contains("dq/dt = 0"), "labels and legend");
    assert!(!svg.contains('\u{307}'), "no combining dot left");
    assert!(!svg.contains(">-0<") && !svg.contains(">-0.0<"), "no negative zero tick");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_log_axis_spans_decades_skips_non_positive_values_and_crosses_marked_points() {
    use hfic::plot::save_figure_x;
    let dir = std::env::temp_dir().join(format!("hfic-plot-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let x = vec![1.0, 10.0, 100.0, 1000.0];
    // one value 0 (no place on a log axis) and one outlier four decades up
    let y = vec![0.0, 0.5, 5.0, 5000.0];
    let fig = Figure {
        title: "log".into(),
        xlabel: "K [-]".into(),
        panels: vec![Panel {
            ylabel: "e [N]".into(),
            series: vec![Series::new("law", x, y, 1).with_crossed(vec![false, false, false, true])],
            log_y: true,
            ..Default::default()
        }],
    };
    save_figure_x(&fig, &dir.join("log"), 600, true).unwrap();
    let svg = std::fs::read_to_string(dir.join("log.svg")).unwrap();
    // the texts of the SVG (tick labels among them)
    let texts: Vec<&str> = svg
        .split("</text>")
        .filter_map(|t| t.rsplit('>').next())
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .collect();
    // decade labels on both axes, no label at or below zero
    for label in ["1", "10", "100", "1000"] {
        assert_eq!(texts.iter().filter(|t| **t == label).count(), 2, "{label} on both axes: {texts:?}");
    }
    assert!(!texts.iter().any(|t| *t == "0" || t.starts_with('-')), "a non-positive tick: {texts:?}");
    // a figure with only non-positive x values cannot have a log x axis: an error, not a panic
    let bad = Figure {
        panels: vec![Panel {
            series: vec![Series::new("law", vec![0.0, -1.0], vec![1.0, 2.0], 1)],
            ..Default::default()
        }],
        ..fig
    };
    assert!(save_figure_x(&bad, &dir.join("bad"), 600, true).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

/// A contact loss far narrower than a pixel is drawn [`MIN_SHADE_PX`] wide (about its centre),
/// a wide one as it is; the figure with both is written.
#[test]
fn a_shade_narrower_than_the_minimum_is_drawn_at_the_minimum_width() {
    use hfic::plot::{MIN_SHADE_PX, drawn_interval};
    // an 11 ms loss (Exp. 3, conventional) on a 10 s axis of 900 px: 1 px
    let (a, b) = drawn_interval(5.0, 5.011, (0.0, 10.0), 900);
    let px = (b - a) / 10.0 * 900.0;
    assert!((px - MIN_SHADE_PX).abs() < 1e-9, "drawn {px} px wide");
    assert!((0.5 * (a + b) - 5.0055).abs() < 1e-12, "about its centre");
    assert_eq!(drawn_interval(2.0, 3.0, (0.0, 10.0), 900), (2.0, 3.0));
    let dir = std::env::temp_dir().join(format!("hfic-plot-shade-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.01).collect();
    let fig = Figure {
        title: "shades".into(),
        xlabel: "t [s]".into(),
        panels: vec![Panel {
            ylabel: "F [N]".into(),
            series: vec![Series::new("law", t.clone(), t.iter().map(|t| t.sin()).collect(), 4)],
            shaded: vec![
                Shade { from: 5.0, to: 5.011, color: 4, kind: ShadeKind::LiftOff },
                Shade { from: 7.0, to: 7.011, color: 4, kind: ShadeKind::Unloaded },
            ],
            log_y: false,
        }],
    };
    save_figure(&fig, &dir.join("shade"), 900).unwrap();
    let svg = std::fs::read_to_string(dir.join("shade.svg")).unwrap();
    // both kinds have their legend entry
    assert!(svg.contains("lift-off (Φ &gt; 0)") || svg.contains("lift-off (Φ > 0)"), "lift-off legend");
    assert!(svg.contains("pad unloaded"), "unloaded legend");
    std::fs::remove_dir_all(&dir).ok();
}

/// A sweep's line is broken at a crossed (not physical) run and at a missing value (a map's
/// "none"): never one segment through them.
#[test]
fn a_line_breaks_at_a_crossed_run_and_at_a_gap() {
    use hfic::plot::segments;
    let s = Series::new("law", vec![1.0, 2.0, 3.0, 4.0, 5.0], vec![1.0, 2.0, 3.0, 4.0, 5.0], 1)
        .with_crossed(vec![false, false, true, false, false]);
    assert_eq!(segments(&s), vec![vec![(1.0, 1.0), (2.0, 2.0)], vec![(4.0, 4.0), (5.0, 5.0)]]);
    let gap = Series::new("law", vec![1.0, 2.0, 3.0], vec![1.0, f64::NAN, 3.0], 1);
    assert_eq!(segments(&gap), vec![vec![(1.0, 1.0)], vec![(3.0, 3.0)]]);
}

/// A censored point (a map cell that never lost contact) is an open marker with "≥", and the
/// legend says what it means; the other points are filled.
#[test]
fn a_censored_point_is_an_open_marker_with_a_lower_bound_sign() {
    let dir = std::env::temp_dir().join(format!("hfic-plot-cens-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = Series::new("law", vec![1.0, 2.0, 3.0], vec![1.0, 2.0, 3.0], 1)
        .with_censored(vec![false, false, true]);
    let fig = Figure {
        title: "map".into(),
        xlabel: "k [-]".into(),
        panels: vec![Panel { ylabel: "held [rad/s]".into(), series: vec![s], ..Default::default() }],
    };
    save_figure(&fig, &dir.join("cens"), 600).unwrap();
    let svg = std::fs::read_to_string(dir.join("cens.svg")).unwrap();
    let circles: Vec<&str> = svg.split("<circle").skip(1).map(|c| &c[..c.find("/>").unwrap()]).collect();
    let open = circles.iter().filter(|c| c.contains("fill=\"none\"")).count();
    let filled = circles.iter().filter(|c| c.contains("fill=\"#1F77B4\"")).count();
    // two filled data markers; the open one on the data and the open one of the legend
    assert_eq!(filled, 2, "{circles:?}");
    assert_eq!(open, 2, "{circles:?}");
    let texts: Vec<&str> = svg.split("</text>").filter_map(|t| t.rsplit('>').next()).map(str::trim).collect();
    assert!(texts.contains(&"≥"), "the ≥ beside the marker: {texts:?}");
    assert!(svg.contains("never lost contact"), "legend entry");
    std::fs::remove_dir_all(&dir).ok();
}

/// A log axis within one decade still has several ticks (not a single label).
#[test]
fn log_ticks_are_several_within_a_decade() {
    use hfic::plot::log_ticks;
    assert_eq!(log_ticks(0.3, 7000.0), vec![1.0, 10.0, 100.0, 1000.0]);
    let t = log_ticks(0.02, 0.09);
    assert!(t.len() >= 3, "{t:?}");
    let t = log_ticks(1.1, 1.3);
    assert!(t.len() >= 2 && t.iter().all(|v| (1.1..=1.3).contains(v)), "{t:?}");
}

/// Every figure draws a law in its role's colour: the role → colour table is injective and the
/// conventional law is the same red whatever its position in the case.
#[test]
fn every_law_role_has_its_own_colour() {
    use hfic::palette::{ROLES, Role};
    let mut seen = std::collections::HashSet::new();
    for r in ROLES {
        assert!(seen.insert(r.style().rgb), "{r:?} shares a colour");
    }
    assert_eq!(Role::Conventional.style().rgb, (214, 39, 40));
}

/// The sweep and map figures take a law's colour from the palette, not from its position:
/// the conventional law is red with the laws in either order.
#[test]
fn sweep_and_map_figures_draw_a_law_in_its_palette_colour() {
    use hfic::metrics::Metrics;
    use hfic::reproduce::{MapRow, SweepPoint, write_map, write_sweep};
    use hfic::scenario::Scenario;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(&root.join("scenarios/exp3_cylinder.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("hfic-plot-colour-{}", std::process::id()));
    let point = |speed: f64, nl: usize| {
        let mut m = Metrics::default();
        m.validity.physical = true;
        (m.peak_qd_norm, m.force_max, m.force_rms) = (speed, 0.1 * speed, 0.05 * speed);
        SweepPoint { speed, metrics: vec![m; nl] }
    };
    for reversed in [false, true] {
        let mut s = s.clone();
        if reversed {
            s.laws.reverse();
        }
        let nl = s.laws.len();
        let pts: Vec<SweepPoint> = [0.5, 1.0, 1.5].iter().map(|&v| point(v, nl)).collect();
        write_sweep(&s, &pts, &dir, "sweep").unwrap();
        let m = s.maps[0].clone();
        let rows: Vec<MapRow> = m.values.iter().map(|&value| MapRow { value, points: pts.clone() }).collect();
        write_map(&s, &m, &rows, &dir).unwrap();
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "svg") {
                let svg = std::fs::read_to_string(&p).unwrap();
                for rgb in ["#1F77B4", "#D62728"] {
                    assert!(svg.contains(&format!("stroke=\"{rgb}\"")), "{}: no {rgb}", p.display());
                }
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// The points of the SVG polylines stroked `rgb` at `width` px with more than two points (not
/// the legend's swatches).
fn polyline_points(svg: &str, rgb: &str, width: u32) -> Vec<(f64, f64)> {
    let stroke = format!("stroke=\"{rgb}\" stroke-width=\"{width}\"");
    svg.split("<polyline")
        .skip(1)
        .map(|p| &p[..p.find("/>").unwrap()])
        .filter(|p| p.contains(&stroke))
        .map(|p| {
            let pts = &p[p.find("points=\"").unwrap() + 8..];
            let pts = &pts[..pts.find('"').unwrap()];
            pts.split_whitespace()
                .map(|xy| {
                    let (x, y) = xy.split_once(',').unwrap();
                    (x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap())
                })
                .collect::<Vec<_>>()
        })
        .filter(|p| p.len() > 2)
        .flatten()
        .collect()
}

/// A 3-D view draws the z coordinate: a line straight up (x and y constant) is a long vertical
/// line in the picture, not a point as in any projection that drops z; a helix is drawn, the
/// three axes have their names and ticks; the view under a figure's panels is drawn too.
#[test]
fn a_3d_view_draws_the_height_of_a_path() {
    use hfic::plot::{Series3, View, XyzFigure, save_figure_with_views, save_xyz};
    let dir = std::env::temp_dir().join(format!("hfic-plot-3d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let t: Vec<f64> = (0..400).map(|k| f64::from(k) * 0.05).collect();
    let circle = |r: f64| -> (Vec<f64>, Vec<f64>) { t.iter().map(|t| (r * t.cos(), r * t.sin())).unzip() };
    let z: Vec<f64> = t.iter().map(|t| 0.01 * t).collect();
    let (x, y) = circle(0.1);
    let helix = Series3::new(Series::new("helix", x, y, 1), z.clone());
    let (x, y) = circle(0.09);
    let desired = Series3::new(Series::desired("desired", x, y), z.clone());
    // palette index 4: the conventional law's red, solid and 2 px wide
    let vertical = Series3::new(Series::new("vertical", vec![0.0; 400], vec![0.0; 400], 4), z);
    let fig = XyzFigure::new("helix", ["x [m]", "y [m]", "z [m]"], vec![desired, helix, vertical]);
    save_xyz(&fig, &dir.join("xyz"), 500).unwrap();
    for name in ["xyz.png", "xyz.svg"] {
        let len = std::fs::metadata(dir.join(name)).unwrap().len();
        assert!(len > 5_000, "{name}: {len} bytes");
    }
    let svg = std::fs::read_to_string(dir.join("xyz.svg")).unwrap();
    // the vertical line: z spans 0.2 m, as much as x and y, seen 29° above the level
    let up = polyline_points(&svg, "#D62728", 2);
    assert!(up.len() >= 2, "the vertical line is drawn");
    let (ys, xs): (Vec<f64>, Vec<f64>) = up.iter().map(|&(x, y)| (y, x)).unzip();
    let span = |v: &[f64]| {
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    assert!(span(&ys) > 120.0, "a line straight up spans {} px", span(&ys));
    assert!(span(&xs) <= 2.0, "and stays vertical: {} px across", span(&xs));
    // the helix in blue, its dashed reference in black pieces 1 px wide
    let helix = polyline_points(&svg, "#1F77B4", 2);
    assert!(helix.len() > 100 && span(&helix.iter().map(|p| p.1).collect::<Vec<_>>()) > 120.0, "the helix");
    assert!(
        svg.matches("opacity=\"1\" stroke=\"#000000\" stroke-width=\"1\" points=").count() > 50,
        "dashed"
    );
    let texts: Vec<&str> = svg.split("</text>").filter_map(|t| t.rsplit('>').next()).map(str::trim).collect();
    for name in ["x [m]", "y [m]", "z [m]", "desired", "helix", "vertical"] {
        assert!(texts.contains(&name), "{name}: {texts:?}");
    }
    // ticks on the three axes: x and y from −0.1 to 0.1, z from 0 to 0.2
    let ticks: Vec<f64> = texts.iter().filter_map(|t| t.parse().ok()).collect();
    assert!(ticks.len() >= 9, "{ticks:?}");
    assert!(ticks.iter().any(|&v| v < -0.04) && ticks.iter().any(|&v| v > 0.15), "{ticks:?}");
    // under a figure's panels, beside a 2-D view
    let panel_t: Vec<f64> = (0..10).map(f64::from).collect();
    let stack = Figure {
        title: "views".into(),
        xlabel: "t [s]".into(),
        panels: vec![Panel {
            ylabel: "F [N]".into(),
            series: vec![Series::new("F", panel_t.clone(), panel_t, 1)],
            ..Default::default()
        }],
    };
    let top = XyFigure {
        title: "top view".into(),
        xlabel: "x [m]".into(),
        ylabel: "y [m]".into(),
        series: fig.series.iter().map(|s| s.series.clone()).collect(),
    };
    let views = [View::Xy(top), View::Xyz(XyzFigure { title: "3-D view".into(), ..fig })];
    save_figure_with_views(&stack, &views, &dir.join("views"), 1000, 500).unwrap();
    let svg = std::fs::read_to_string(dir.join("views.svg")).unwrap();
    assert!(svg.contains("top view") && svg.contains("3-D view") && svg.contains("z [m]"));
    std::fs::remove_dir_all(&dir).ok();
}

/// A 3-D view without a point of three finite coordinates is an empty figure, written alone or
/// under a figure's panels: an error, no file.
#[test]
fn an_empty_3d_view_is_an_empty_figure() {
    use hfic::plot::{PlotError, Series3, View, XyzFigure, save_figure_with_views, save_xyz};
    let dir = std::env::temp_dir().join(format!("hfic-plot-3d-empty-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let none = XyzFigure::new("none", ["x", "y", "z"], vec![]);
    assert!(matches!(save_xyz(&none, &dir.join("none"), 400), Err(PlotError::Empty(_))));
    // x and y without a finite z
    let nan = XyzFigure::new(
        "nan",
        ["x", "y", "z"],
        vec![Series3::new(Series::new("p", vec![1.0, 2.0], vec![1.0, 2.0], 1), vec![f64::NAN; 2])],
    );
    assert!(matches!(save_xyz(&nan, &dir.join("nan"), 400), Err(PlotError::Empty(_))));
    let t = vec![0.0, 1.0];
    let stack = Figure {
        title: "f".into(),
        xlabel: "t [s]".into(),
        panels: vec![Panel {
            ylabel: "F [N]".into(),
            series: vec![Series::new("F", t.clone(), t, 1)],
            ..Default::default()
        }],
    };
    let r = save_figure_with_views(&stack, &[View::Xyz(nan)], &dir.join("stack"), 600, 300);
    assert!(matches!(r, Err(PlotError::Empty(_))), "{r:?}");
    for name in ["none.png", "nan.svg", "stack.png"] {
        assert!(!dir.join(name).exists(), "{name} written");
    }
    std::fs::remove_dir_all(&dir).ok();
}
