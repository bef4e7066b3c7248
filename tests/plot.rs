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
            },
            Panel {
                ylabel: "e [N]".into(),
                series: vec![Series::new("error", t.clone(), f.iter().map(|x| x - 10.0).collect(), 2)],
                shaded: vec![],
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
        }],
    };
    save_figure(&fig, &dir.join("text"), 600).unwrap();
    let svg = std::fs::read_to_string(dir.join("text.svg")).unwrap();
    assert!(svg.contains("‖dq/dt‖ [rad/s]") && svg.contains("dq/dt = 0"), "labels and legend");
    assert!(!svg.contains('\u{307}'), "no combining dot left");
    assert!(!svg.contains(">-0<") && !svg.contains(">-0.0<"), "no negative zero tick");
    std::fs::remove_dir_all(&dir).ok();
}
