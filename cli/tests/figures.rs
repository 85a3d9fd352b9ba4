//! Renders a figure from known panels with the CLI's renderer and checks the PNG: the
//! curves stay inside their plotting areas, steep noisy curves are drawn in one piece
//! (split only at a NaN), many series get distinct colours, and no tick reads "-0".

use diveplane::output::panels::{Panel, Series};
use diveplane_cli::render::{self, PanelBoxes, PixelRect};

const BLUE: [u8; 3] = [31, 119, 180];
const ORANGE: [u8; 3] = [255, 127, 14];
const RED: [u8; 3] = [214, 39, 40];

fn line(label: &str, points: Vec<(f64, f64)>) -> Series {
    Series { label: label.to_string(), points, markers: false }
}

fn panel(title: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.to_string(),
        x_label: "t [s]".to_string(),
        y_label: "value [-]".to_string(),
        series,
        ..Panel::default()
    }
}

/// Noise that reverses at every sample (the pattern that broke plotters' wide lines into
/// fragments), with narrow spikes (whose uncapped miters shot out of the panel) and a
/// stretch of NaN in the middle.
fn noisy() -> Vec<(f64, f64)> {
    (0..3000)
        .map(|i| {
            let t = i as f64 * 0.01;
            let zigzag = if i % 2 == 0 { 1.0 } else { -1.0 } * (0.3 + 0.7 * (t * 0.9).sin().abs());
            let spike = if i % 397 == 0 { 2.5 } else { 0.0 };
            (t, if (1500..1560).contains(&i) { f64::NAN } else { zigzag + spike })
        })
        .collect()
}

fn panels() -> Vec<Panel> {
    let t = |n: usize| (0..n).map(|i| i as f64 * 0.02);
    vec![
        panel("(a) noise with spikes and a stretch of NaN", vec![line("noise", noisy())]),
        panel(
            "(b) twelve series",
            (0..12)
                .map(|k| {
                    line(&format!("s{k}"), t(500).map(|x| (x, (x + k as f64 * 0.5).sin() + k as f64 * 0.1)).collect())
                })
                .collect(),
        ),
        panel(
            "(c) scatter",
            vec![Series {
                label: "run".to_string(),
                points: (0..200).map(|i| ((i % 2) as f64, (i as f64 * 0.37).sin())).collect(),
                markers: true,
            }],
        ),
        // Symmetric about 0 with a tick at 0, which printed as "-0.0".
        panel("(d) symmetric", vec![line("sym", t(300).map(|x| (x, -(x * 2.0).sin() * 0.5)).collect())]),
    ]
}

struct Image {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Image {
    fn read(path: &std::path::Path) -> Self {
        let mut reader = png::Decoder::new(std::fs::File::open(path).unwrap()).read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        let channels = info.color_type.samples();
        let rgb =
            buf.chunks(channels).take((info.width * info.height) as usize).flat_map(|p| [p[0], p[1], p[2]]).collect();
        Self { w: info.width as usize, h: info.height as usize, rgb }
    }

    fn px(&self, x: usize, y: usize) -> [u8; 3] {
        let i = (y * self.w + x) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

fn near(p: [u8; 3], c: [u8; 3], tol: i32) -> bool {
    p.iter().zip(c).all(|(&a, b)| (i32::from(a) - i32::from(b)).abs() <= tol)
}

/// How much of `BLUE` over a light background the pixel holds (0 white or grey, 1 blue).
fn blueness(p: [u8; 3]) -> f64 {
    (f64::from(p[2]) - f64::from(p[0])) / f64::from(BLUE[2] - BLUE[0])
}

/// 8-connected components of the pixels of `r` for which `on` holds, as pixel counts.
fn components(img: &Image, r: PixelRect, on: impl Fn([u8; 3]) -> bool) -> Vec<usize> {
    let (w, h) = ((r.x1 - r.x0) as usize, (r.y1 - r.y0) as usize);
    let mut seen = vec![false; w * h];
    let mask: Vec<bool> = (0..w * h).map(|i| on(img.px(r.x0 as usize + i % w, r.y0 as usize + i / w))).collect();
    let mut sizes = vec![];
    for start in 0..w * h {
        if !mask[start] || seen[start] {
            continue;
        }
        let (mut stack, mut n) = (vec![start], 0);
        seen[start] = true;
        while let Some(i) = stack.pop() {
            n += 1;
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                let (nx, ny) = (x + dx, y + dy);
                if nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h {
                    let j = ny as usize * w + nx as usize;
                    if mask[j] && !seen[j] {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        sizes.push(n);
    }
    sizes
}

#[test]
fn figure_png_keeps_curves_inside_and_whole() {
    let dir = tempfile::tempdir().unwrap();
    let boxes: Vec<PanelBoxes> = render::write_figure_boxes(dir.path(), "fig", "Known data", &panels()).unwrap();
    assert_eq!(boxes.len(), 4);
    let img = Image::read(&dir.path().join("fig.png"));
    assert_eq!((img.w, img.h), (1200, 900));

    // No curve colour outside the plotting areas and the legend strips.
    let allowed = |x: i32, y: i32| boxes.iter().any(|b| b.plot.contains(x, y) || b.legend.contains(x, y));
    let mut stray = vec![];
    for y in 0..img.h {
        for x in 0..img.w {
            let p = img.px(x, y);
            if [BLUE, ORANGE, RED].iter().any(|&c| near(p, c, 40)) && !allowed(x as i32, y as i32) {
                stray.push((x, y));
            }
        }
    }
    assert!(
        stray.is_empty(),
        "{} curve-coloured pixels outside the plots, e.g. {:?}",
        stray.len(),
        &stray[..5.min(stray.len())]
    );
    for b in &boxes {
        assert!(b.legend.y1 <= b.plot.y0, "legend {:?} overlaps plot {:?}", b.legend, b.plot);
    }

    // (a): the noise is drawn, as exactly two pieces (either side of the NaN), each
    // reaching from its end of the plot to the gap.
    let a = boxes[0].plot;
    let pieces = components(&img, a, |p| blueness(p) >= 0.45);
    assert_eq!(pieces.len(), 2, "noise drawn in {} pieces: {pieces:?}", pieces.len());
    let columns: Vec<i32> =
        (a.x0..a.x1).filter(|&x| (a.y0..a.y1).any(|y| near(img.px(x as usize, y as usize), BLUE, 6))).collect();
    let width = a.x1 - a.x0;
    assert!(columns.len() as i32 > width * 9 / 10, "solid blue in only {} of {width} columns", columns.len());
    // The spikes reach up to the top of the plot area (they set the y range).
    let top_rows = (a.y0..a.y0 + 25).filter(|&y| (a.x0..a.x1).any(|x| near(img.px(x as usize, y as usize), BLUE, 6)));
    assert!(top_rows.count() > 0, "the spikes are missing");

    // (b): twelve series, ten distinguishable colours at least.
    let b = boxes[1].plot;
    let mut colours = std::collections::BTreeSet::new();
    for y in b.y0..b.y1 {
        for x in b.x0..b.x1 {
            let p = img.px(x as usize, y as usize);
            let grey = p[0] == p[1] && p[1] == p[2];
            if !grey {
                colours.insert(p);
            }
        }
    }
    let palette = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [188, 189, 34],
        [23, 190, 207],
    ];
    for c in palette {
        assert!(colours.contains(&c), "colour {c:?} missing from panel (b)");
    }

    // (c): markers on the x extremes stay inside.
    let c = boxes[2].plot;
    let dots = components(&img, c, |p| blueness(p) >= 0.3);
    assert!(!dots.is_empty(), "no markers drawn");

    // Tick labels: the SVG has them as text; none reads "-0", and periods are ASCII.
    let svg = std::fs::read_to_string(dir.path().join("fig.svg")).unwrap();
    let texts: Vec<&str> = svg.split("</text>").filter_map(|s| s.rsplit('>').next()).map(str::trim).collect();
    assert!(texts.iter().any(|t| t.parse::<f64>() == Ok(0.0)), "no zero tick: {texts:?}");
    assert!(texts.iter().any(|t| t.starts_with("-0.")), "no negative decimal tick: {texts:?}");
    for t in &texts {
        let negative_zero =
            t.strip_prefix('-').is_some_and(|r| !r.is_empty() && r.chars().all(|c| c == '0' || c == '.'));
        assert!(!negative_zero, "tick label {t:?}");
    }

    // The plain entry point writes the same files.
    render::write_figure(dir.path(), "again", "Known data", &panels()[..1]).unwrap();
    assert!(dir.path().join("again.png").exists() && dir.path().join("again.svg").exists());
}

/// A constant series (a St held at St*, 0.25) gets an axis of 20 % of its level, not its
/// rounding noise (ticks such as 0.08995); a varying one keeps its own range.
#[test]
fn a_constant_panel_is_not_autoscaled_to_noise() {
    assert!(render::least_span(0.09, 0.09) >= 0.018 - 1e-15);
    assert!(render::least_span(0.25 - 1e-9, 0.25 + 1e-9) >= 0.05 - 1e-15);
    assert_eq!(render::least_span(0.0, 0.0), 2.0);
    assert_eq!(render::least_span(0.995, 1.01), 0.0, "a 15 mm oscillation at 1 m depth is drawn as it is");
    // In the figure: the constant's ticks are at most 3 decimals.
    let dir = tempfile::tempdir().unwrap();
    let flat = panel("(a) held", vec![line("St", (0..50).map(|i| (i as f64, 0.09)).collect())]);
    render::write_figure(dir.path(), "flat", "Constant", &[flat]).unwrap();
    let svg = std::fs::read_to_string(dir.path().join("flat.svg")).unwrap();
    for t in svg_texts(&svg) {
        if let Some(d) = t.parse::<f64>().ok().and(t.split_once('.')) {
            assert!(d.1.len() <= 3, "tick {t:?} of a constant");
        }
    }
}

fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("</text>").filter_map(|s| s.rsplit('>').next()).map(|t| t.trim().to_string()).collect()
}

/// Limit lines: the run panels carry them where a limit applies (and the commanded camber
/// beside the applied one), and the renderer draws them in the level colour at their value.
#[test]
fn limit_lines_are_in_the_panels_and_in_the_png() {
    use diveplane::output::panels::{panels_with_limits, FigureLimits};
    use diveplane::scenario::FigureLayout;
    use diveplane::sim::Sample;
    let s: Vec<Sample> =
        (0..400).map(|i| Sample { t: i as f64 * 0.1, delta: 0.03, delta_cmd: 0.07, ..Sample::default() }).collect();
    let limits = FigureLimits { camber_m: 0.05, ..FigureLimits::default() };
    let p = panels_with_limits(FigureLayout::Fig6, &s, &[], &limits);
    let camber = p.iter().find(|p| p.title.starts_with("(c) camber")).unwrap();
    let labels: Vec<&str> = camber.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["applied δ", "commanded δ_c"]);
    let levels: Vec<(&str, f64)> = camber.levels.iter().map(|l| (l.label.as_str(), l.y)).collect();
    assert_eq!(levels, [("limit ±50 mm", 50.0), ("limit ±50 mm", -50.0)]);
    // Without a limit: one curve, labelled as such, no lines.
    let free = panels_with_limits(FigureLayout::Fig6, &s, &[], &FigureLimits::default());
    assert!(free.iter().all(|p| p.levels.is_empty()));
    assert!(free[2].series[0].label.contains("no camber limit"));

    let dir = tempfile::tempdir().unwrap();
    let boxes = render::write_figure_boxes(dir.path(), "limits", "Limits", std::slice::from_ref(camber)).unwrap();
    let img = Image::read(&dir.path().join("limits.png"));
    let b = boxes[0].plot;
    let grey_rows: Vec<i32> = (b.y0..b.y1)
        .filter(|&y| (b.x0..b.x1).filter(|&x| near(img.px(x as usize, y as usize), [90, 90, 90], 20)).count() > 100)
        .collect();
    // Two dashed lines, each a band of a few rows, one near the top and one near the bottom.
    assert!(grey_rows.first().is_some_and(|&y| y < b.y0 + (b.y1 - b.y0) / 3), "{grey_rows:?}");
    assert!(grey_rows.last().is_some_and(|&y| y > b.y1 - (b.y1 - b.y0) / 3), "{grey_rows:?}");
}

/// A categorical axis is labelled with its categories' names, and no numeric x tick.
#[test]
fn categorical_axes_are_labelled_by_name() {
    use diveplane::output::panels::RangeBar;
    let mut p = panel(
        "(a) grouped",
        vec![Series { label: "pid".into(), points: vec![(1.0, 60.0), (2.0, 54.0), (3.0, 0.0)], markers: true }],
    );
    p.x_categories = vec!["calm".into(), "wave".into(), "sea_small".into()];
    p.log_y = true;
    p.ranges = vec![RangeBar { series: 0, x: 2.0, lo: 50.0, hi: 67.0 }];
    let dir = tempfile::tempdir().unwrap();
    render::write_figure(dir.path(), "cat", "Categories", &[p]).unwrap();
    let texts = svg_texts(&std::fs::read_to_string(dir.path().join("cat.svg")).unwrap());
    for name in ["calm", "wave", "sea_small"] {
        assert!(texts.iter().any(|t| t == name), "{name} missing: {texts:?}");
    }
    for tick in ["1.0", "1.5", "2.5", "3.5"] {
        assert!(!texts.iter().any(|t| t == tick), "numeric x tick {tick}: {texts:?}");
    }
    // Log ticks read as values.
    assert_eq!(render::log_tick(1.0), "10");
    assert_eq!(render::log_tick(0.5), "3.2");
    assert_eq!(render::log_tick(-1.0), "0.10");
}

/// Titles: numbers to 4 significant digits; a long title is wrapped at its facts, with no
/// line running past the image's edges.
#[test]
fn titles_are_short_and_wrapped() {
    use diveplane::output::panels::short_number;
    assert_eq!(short_number(1.0 / 62.0), "0.01613");
    assert_eq!(
        (short_number(2.0), short_number(0.45), short_number(5.817)),
        ("2".into(), "0.45".into(), "5.817".into())
    );
    let title =
        (0..12).map(|i| format!("fact number {i} = {}", short_number(i as f64 * 1.1))).collect::<Vec<_>>().join(", ");
    let dir = tempfile::tempdir().unwrap();
    render::write_figure(dir.path(), "long", &title, &panels()[..1]).unwrap();
    let texts = svg_texts(&std::fs::read_to_string(dir.path().join("long.svg")).unwrap());
    let lines: Vec<&String> = texts.iter().filter(|t| t.starts_with("fact number")).collect();
    assert!(lines.len() >= 2, "{lines:?}");
    // Broken between facts only: each line is whole facts, the last one's comma kept.
    for l in &lines {
        assert!(
            l.trim_end_matches(',').split(", ").all(|f| f.starts_with("fact number ") && f.contains(" = ")),
            "{l:?}"
        );
    }
    assert_eq!(lines.iter().map(|l| l.matches("fact number").count()).sum::<usize>(), 12);
}
