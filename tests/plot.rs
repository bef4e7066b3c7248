//! The figure writer produces PNG and SVG files with the content asked for.

use hfic::plot::{Figure, Panel, Series, XyFigure, intervals, save_figure, save_xy};

#[test]
fn figures_are_written() {
    let dir = std::env::temp_dir().join(format!("hfic-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let t: Vec<f64> = (0..500).map(|k| k as f64 * 0.01).collect();
    let f: Vec<f64> = t.iter().map(|t| 10.0 + (3.0 * t).sin()).collect();
    let flag: Vec<bool> = t.iter().map(|t| !(1.0..1.5).contains(t)).collect();
    let shaded: Vec<(f64, f64, usize)> = intervals(&t, &flag).into_iter().map(|(a, b)| (a, b, 2)).collect();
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
