//! The renderer's own checks: axis ranges, tick labels, titles and failed writes.

use super::*;
use diveplane::output::panels::Series;

/// A PNG write that failed (a full disk) named no file and left `.figure.tmpPID.png`
/// behind: here the final rename fails, as a folder holds the PNG's name.
#[test]
fn a_failed_figure_write_names_the_file_and_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("figure.png/taken")).unwrap();
    let series = Series { label: "z".into(), points: vec![(0.0, 0.0), (1.0, 1.0)], markers: false };
    let panel = Panel { series: vec![series], ..Panel::default() };
    let e = write_figure(dir.path(), "figure", "t", &[panel]).unwrap_err();
    assert!(e.contains("figure.png"), "{e}");
    let mut names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["figure.png", "figure.svg"], "no temporary left");
}

#[test]
fn figure_ticks_have_no_negative_zero_and_step_precision() {
    let f = TickFormat::new(-1.0, 1.0, 8);
    assert_eq!(f.format(-0.0), "0.0");
    assert_eq!(f.format(-1e-17), "0.0");
    assert_eq!(f.format(-0.5), "-0.5");
    let f = TickFormat::new(0.0, 40.0, 10);
    assert_eq!((f.format(5.0), f.format(-0.0)), ("5".to_string(), "0".to_string()));
    let f = TickFormat::new(-0.0081, 0.0035, 8);
    assert_eq!(f.format(-0.002), "-0.002");
    assert_eq!(f.format(-0.0), "0.000");
    let f = TickFormat::new(0.0899, 0.0901, 8);
    assert_eq!(f.format(0.09), "0.09000");
    let f = TickFormat::new(-2e7, 2e7, 8);
    assert!(f.scientific && !f.format(-0.0).starts_with('-'));
}

#[test]
fn figure_levels_stay_in_view_and_a_constant_gets_the_least_span() {
    use diveplane::output::panels::LevelLine;
    let flat = Series { label: "zero".into(), points: vec![(0.0, 0.0), (1.0, 0.0)], markers: false };
    let mut p = Panel { series: vec![flat], ..Panel::default() };
    // Without a least span a constant zero gets +-1, not its rounding noise.
    assert_eq!(bounds(&p).1, (-1.0, 1.0));
    p.min_y_span = 0.5;
    assert_eq!(bounds(&p).1, (-1.0, 1.0));
    p.min_y_span = 1.0;
    p.series[0].points = vec![(0.0, 1e-12), (1.0, -1e-12)];
    assert_eq!(bounds(&p).1, (-0.5, 0.5));
    // Level lines widen the axis to include them (the least span is then met).
    p.levels = vec![LevelLine { label: "limit".into(), y: 40.0 }, LevelLine { label: "limit".into(), y: -40.0 }];
    let (_, (y0, y1)) = bounds(&p);
    assert!(y0 < -40.0 && y1 > 40.0, "{y0}..{y1}");
    // One legend entry per distinct level label, after the series.
    let labels: Vec<&str> = legend_entries(&p).iter().map(|e| e.label).collect();
    assert_eq!(labels, ["zero", "limit"]);
}

/// The lowest row holding a dark pixel, for the first and the last glyph of the text.
fn glyph_bottoms(size: u32) -> (usize, usize) {
    let (w, h) = (120usize, 60usize);
    let mut buf = vec![255u8; w * h * 3];
    {
        let area = BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)).into_drawing_area();
        area.draw_text("5    .", &text(size), (4, 4)).unwrap();
        area.present().unwrap();
    }
    let dark = |x: usize, y: usize| buf[(y * w + x) * 3] < 128;
    let cols: Vec<usize> = (0..w).filter(|&x| (0..h).any(|y| dark(x, y))).collect();
    let (first, last) = (cols[0], cols[cols.len() - 1]);
    let bottom = |x0: usize, x1: usize| (0..h).filter(|&y| (x0..=x1).any(|x| dark(x, y))).max().unwrap();
    (bottom(first, first + size as usize / 3), bottom(last - 1, last))
}

#[test]
fn figure_period_sits_on_the_baseline() {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
    for size in TITLE_SIZES.into_iter().chain(CAPTION_SIZES).chain([LABEL_SIZE, LEGEND_SIZE]) {
        let (digit, period) = glyph_bottoms(size);
        assert_eq!(digit, period, "size {size}: '5' ends on row {digit}, '.' on row {period}");
    }
}

#[test]
fn decades_on_a_log_x_axis_read_as_plain_numbers() {
    assert_eq!(decade_tick(-3.0), "0.001");
    assert_eq!(decade_tick(0.0), "1");
    assert_eq!(decade_tick(3.0), "1000");
    assert_eq!(decade_tick(0.5), log_tick(0.5));
}
