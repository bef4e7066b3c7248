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
