//! Rendering figure panels to PNG and SVG with plotters. Text uses an embedded DejaVu
//! Sans, so no system fonts are needed.
//!
//! Plotters draws the frame: titles, axes, grid and tick labels. The curves and the
//! legend samples are stroked here instead, because plotters 0.3.7 gets both wrong on the
//! bitmap backend: a path wider than 1 px becomes one polygon around the whole polyline
//! (`plotters_backend::rasterizer::polygonize`) filled with the even-odd rule, so wherever
//! a noisy trace folds back over itself the overlaps cancel and the line falls apart into
//! fragments, and at sharp spikes the inner miter vertex is not capped and shoots far out
//! of the panel. Neither backend clips to the plotting area either. Here every polyline
//! is clipped to its plotting area, split only at non-finite points, and on the bitmap
//! rasterized as a 2 px anti-aliased stroke taking the maximum coverage per pixel.

use axes::{bounds, y_tick_label, TickFormat};
pub use axes::{decade_tick, least_span, log_tick};
use diveplane::output::panels::Panel;
use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::Once;
use stroke::stroke;
use title::draw_title;

mod axes;
mod stroke;
mod title;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

const WIDTH: u32 = 1200;
const ROW_HEIGHT: u32 = 450;

// Every font size is an even number of pixels. Plotters 0.3.7 (ab_glyph text) puts each
// glyph's top at `(size / 2.0 + top) as i32`, with `top` the glyph's whole-pixel bounding
// box top relative to the baseline: with an odd size the sum ends in .5 and the cast
// truncates towards zero, i.e. down for tall glyphs (negative sum) and up for short ones
// such as '.', ',' or '-' (positive sum), so a period ends up 1 px above the baseline
// of the digits ("5·0"). With even sizes the sum is a whole number and all glyphs share
// one baseline. (The SVG has text elements, laid out by the viewer.)
const TITLE_SIZES: [u32; 3] = [24, 20, 16];
const CAPTION_SIZES: [u32; 3] = [16, 14, 12];
const LABEL_SIZE: u32 = 14;
const LEGEND_SIZE: u32 = 14;

/// Matplotlib's tab10: ten colours that stay distinguishable.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
/// On/off lengths in pixels; the pattern changes each time the palette wraps around.
const DASHES: [&[f64]; 3] = [&[], &[9.0, 5.0], &[2.5, 3.5]];
/// Half the stroke width of the curves, in pixels.
const HALF_WIDTH: f64 = 1.0;
const MARKER_RADIUS: i32 = 2;
/// How a panel's level lines ([`Panel::levels`]) are drawn: dashed dark grey, apart from the
/// curves' palette.
const LEVEL_LOOK: Look = Look { color: RGBColor(90, 90, 90), dash: &[6.0, 4.0], marker: 0 };
const X_LABELS: usize = 10;
const Y_LABELS: usize = 8;

/// A pixel rectangle of the image, `[x0, x1) x [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    /// Left edge (inclusive).
    pub x0: i32,
    /// Top edge (inclusive).
    pub y0: i32,
    /// Right edge (exclusive).
    pub x1: i32,
    /// Bottom edge (exclusive).
    pub y1: i32,
}

impl PixelRect {
    /// Whether pixel `(x, y)` lies in the rectangle.
    pub fn contains(&self, x: i32, y: i32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }
}

/// Where one panel was drawn.
#[derive(Clone, Debug)]
pub struct PanelBoxes {
    /// The plotting area: curves are confined to it.
    pub plot: PixelRect,
    /// The legend strip above the plotting area (holds the legend's line samples).
    pub legend: PixelRect,
}

/// How series `i` of a panel is drawn.
#[derive(Clone, Copy)]
struct Look {
    color: RGBColor,
    dash: &'static [f64],
    /// 0 circle, 1 square, 2 triangle.
    marker: usize,
}

fn look(i: usize) -> Look {
    let round = i / PALETTE.len();
    Look { color: PALETTE[i % PALETTE.len()], dash: DASHES[round % DASHES.len()], marker: round % 3 }
}

/// How series `i` of panel `p` is drawn: in a panel of two or three curves, which often
/// lie on top of each other (z_a, z and y_r), each curve has its own dash pattern as well
/// as its own colour.
fn panel_look(p: &Panel, i: usize) -> Look {
    let mut l = look(i);
    if (2..=DASHES.len()).contains(&p.series.len()) {
        l.dash = DASHES[i % DASHES.len()];
    }
    l
}

fn text(size: u32) -> TextStyle<'static> {
    ("sans-serif", f64::from(size)).into_font().color(&BLACK)
}

/// The largest of `sizes` at which `s` fits in `width` pixels (else the smallest).
fn fitting_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    sizes: &[u32],
    width: u32,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    for &size in sizes {
        if area.estimate_text_size(s, &text(size))?.0 <= width {
            return Ok(size);
        }
    }
    Ok(sizes[sizes.len() - 1])
}

fn marker<DB: DrawingBackend>(
    canvas: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    look: Look,
    r: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // Small markers of a dense scatter are translucent so their density shows; large ones
    // (few points) nearly opaque, so each is seen.
    let style = look.color.mix(if r > MARKER_RADIUS { 0.85 } else { 0.5 }).filled();
    match look.marker {
        0 => canvas.draw(&Circle::new((x, y), r, style)),
        1 => canvas.draw(&Rectangle::new([(x - r, y - r), (x + r, y + r)], style)),
        _ => canvas.draw(&Polygon::new(vec![(x, y - r - 1), (x - r - 1, y + r), (x + r + 1, y + r)], style)),
    }
}

/// One legend entry: its text, its look, and whether it shows a marker or a line sample.
struct LegendEntry<'a> {
    label: &'a str,
    look: Look,
    markers: bool,
}

/// The legend of a panel: its series, then its level lines, one entry per distinct label.
fn legend_entries(p: &Panel) -> Vec<LegendEntry<'_>> {
    let mut out: Vec<LegendEntry<'_>> = p
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| LegendEntry { label: &s.label, look: panel_look(p, i), markers: s.markers })
        .collect();
    let mut seen: Vec<&str> = vec![];
    for l in &p.levels {
        if !seen.contains(&l.label.as_str()) {
            seen.push(&l.label);
            out.push(LegendEntry { label: &l.label, look: LEVEL_LOOK, markers: false });
        }
    }
    out
}

/// The legend entries of a panel flowed into rows that fit `width`: (series index, x
/// offset, width) per entry.
type LegendRows = Vec<Vec<(usize, i32, u32)>>;

const SAMPLE_LEN: u32 = 26;
const SAMPLE_GAP: u32 = 6;
const ENTRY_GAP: u32 = 20;
const LEGEND_ROW: u32 = LEGEND_SIZE + 8;
const CAPTION_TOP: u32 = 10;
const MARGIN_LEFT: u32 = 6;
const MARGIN_RIGHT: u32 = 22;

fn legend_rows<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    width: u32,
) -> Result<LegendRows, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut rows: LegendRows = vec![];
    let mut row: Vec<(usize, i32, u32)> = vec![];
    let mut x = 0u32;
    for (i, e) in entries.iter().enumerate() {
        let w = SAMPLE_LEN + SAMPLE_GAP + area.estimate_text_size(e.label, &text(LEGEND_SIZE))?.0;
        if !row.is_empty() && x + w > width {
            rows.push(std::mem::take(&mut row));
            x = 0;
        }
        row.push((i, x as i32, w));
        x += w + ENTRY_GAP;
    }
    if !row.is_empty() {
        rows.push(row);
    }
    Ok(rows)
}

/// The panel as drawn: on a log axis its values (points, levels, ranges, notes) are log10
/// of the data's, values <= 0 dropped.
fn plotted(p: &Panel) -> std::borrow::Cow<'_, Panel> {
    if !p.log_y && !p.log_x {
        return std::borrow::Cow::Borrowed(p);
    }
    let log = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    let mut q = p.clone();
    if p.log_y {
        for s in &mut q.series {
            s.points.iter_mut().for_each(|pt| pt.1 = log(pt.1));
        }
        q.levels.iter_mut().for_each(|l| l.y = log(l.y));
        q.ranges.iter_mut().for_each(|r| (r.lo, r.hi) = (log(r.lo), log(r.hi)));
        q.notes.iter_mut().for_each(|n| n.at.1 = log(n.at.1));
        q.min_y_span = 0.0;
    }
    if p.log_x {
        for s in &mut q.series {
            s.points.iter_mut().for_each(|pt| pt.0 = log(pt.0));
        }
        q.ranges.iter_mut().for_each(|r| r.x = log(r.x));
        q.notes.iter_mut().for_each(|n| n.at.0 = log(n.at.0));
    }
    std::borrow::Cow::Owned(q)
}

/// Draws the caption and the legend strip of a panel; returns the legend's box and the
/// height both take from the top of the cell.
fn draw_caption_legend<DB: DrawingBackend>(
    canvas: &DrawingArea<DB, Shift>,
    cell: &DrawingArea<DB, Shift>,
    p: &Panel,
    (left, right): (u32, u32),
    raster: bool,
) -> Result<(PixelRect, u32), DrawingAreaErrorKind<DB::ErrorType>> {
    let (cw, _) = cell.dim_in_pixel();
    let (cx, cy) = cell.get_base_pixel();
    let centre = ((left + right) / 2) as i32;
    let caption = fitting_size(cell, &p.title, &CAPTION_SIZES, cw.saturating_sub(16))?;
    let caption_w = cell.estimate_text_size(&p.title, &text(caption))?.0 as i32;
    // Centred over the plot if it fits there, else over the cell.
    let caption_x = centre.clamp(caption_w / 2 + 8, (cw as i32 - caption_w / 2 - 8).max(caption_w / 2 + 8));
    let caption_style = text(caption).pos(Pos::new(HPos::Center, VPos::Top));
    cell.draw_text(&p.title, &caption_style, (caption_x, CAPTION_TOP as i32))?;
    let top = CAPTION_TOP + caption + 8;

    // The legend gets a strip of its own between the caption and the plot, so it never
    // covers data.
    let entries = legend_entries(p);
    let rows = legend_rows(cell, &entries, right - left)?;
    let legend_h = rows.len() as u32 * LEGEND_ROW;
    let legend = PixelRect { x0: cx, y0: cy + top as i32, x1: cx + cw as i32, y1: cy + (top + legend_h) as i32 };
    let label_style = text(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center));
    let radius = marker_radius(p);
    for (r, row) in rows.iter().enumerate() {
        let total = row.last().map_or(0, |&(_, x, w)| x + w as i32);
        let x0 = cx + centre - total / 2;
        let yc = legend.y0 + (r as u32 * LEGEND_ROW + LEGEND_ROW / 2) as i32;
        for &(i, x, _) in row {
            let (s, look) = (&entries[i], entries[i].look);
            let sx = x0 + x;
            if s.markers {
                marker(canvas, (sx + SAMPLE_LEN as i32 / 2, yc), look, radius.min(5))?;
            } else {
                let (a, b) = (f64::from(sx) + 0.5, f64::from(sx + SAMPLE_LEN as i32) + 0.5);
                let line = vec![(a, f64::from(yc) + 0.5), (b, f64::from(yc) + 0.5)];
                stroke(canvas, &[line], look, legend, raster)?;
            }
            canvas.draw_text(s.label, &label_style, (sx + (SAMPLE_LEN + SAMPLE_GAP) as i32, yc))?;
        }
    }
    Ok((legend, top + legend_h))
}

/// A panel's markers: large where they are few (medians, one point per gain), so they are
/// seen and do not hide under each other's translucency; small in a dense scatter.
fn marker_radius(p: &Panel) -> i32 {
    let n: usize = p.series.iter().filter(|s| s.markers).map(|s| s.points.len()).sum();
    if n <= 80 {
        5
    } else {
        MARKER_RADIUS
    }
}

/// The category names under a categorical x axis, centred on their positions.
fn draw_categories<DB: DrawingBackend>(
    canvas: &DrawingArea<DB, Shift>,
    p: &Panel,
    plot: PixelRect,
    to_px: &dyn Fn((f64, f64)) -> (f64, f64),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = text(LABEL_SIZE).pos(Pos::new(HPos::Center, VPos::Top));
    for (i, name) in p.x_categories.iter().enumerate() {
        let (x, _) = to_px(((i + 1) as f64, 0.0));
        canvas.draw_text(name, &style, (x as i32, plot.y1 + 6))?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    canvas: &DrawingArea<DB, Shift>,
    cell: &DrawingArea<DB, Shift>,
    p: &Panel,
    raster: bool,
) -> Result<PanelBoxes, DrawingAreaErrorKind<DB::ErrorType>> {
    let p = &*plotted(p);
    let (cw, _) = cell.dim_in_pixel();
    let ((x0, x1), (y0, y1)) = bounds(p);
    let (xfmt, yfmt) = (TickFormat::new(x0, x1, X_LABELS), TickFormat::new(y0, y1, Y_LABELS));
    let mut y_label_w = 0;
    for t in RangedCoordf64::from(y0..y1).key_points(BoldPoints(Y_LABELS)) {
        y_label_w = y_label_w.max(cell.estimate_text_size(&y_tick_label(p, &yfmt, t), &text(LABEL_SIZE))?.0);
    }
    let y_area = y_label_w + LABEL_SIZE + 26;
    let (left, right) = (MARGIN_LEFT + y_area, cw.saturating_sub(MARGIN_RIGHT).max(MARGIN_LEFT + y_area + 1));
    let (legend, head) = draw_caption_legend(canvas, cell, p, (left, right), raster)?;

    let (_, rest) = cell.split_vertically(head + 4);
    let mut chart = ChartBuilder::on(&rest)
        .margin_left(MARGIN_LEFT)
        .margin_right(MARGIN_RIGHT)
        .margin_top(2)
        .margin_bottom(6)
        .x_label_area_size(2 * LABEL_SIZE + 18)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let categorical = !p.x_categories.is_empty();
    // A categorical axis gets its names drawn below, not plotters' numeric ticks.
    let x_format = |v: &f64| match (categorical, p.log_x) {
        (true, _) => String::new(),
        (false, true) => decade_tick(*v),
        (false, false) => xfmt.format(*v),
    };
    let y_format = |v: &f64| y_tick_label(p, &yfmt, *v);
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(if categorical { 0 } else { X_LABELS })
        .y_labels(Y_LABELS)
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .max_light_lines(4)
        .bold_line_style(RGBColor(200, 200, 200))
        .light_line_style(RGBColor(236, 236, 236))
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(text(LABEL_SIZE))
        .axis_desc_style(text(LABEL_SIZE));
    if categorical {
        mesh.disable_x_mesh();
    }
    mesh.draw()?;

    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let plot = PixelRect { x0: xr.start, y0: yr.start, x1: xr.end, y1: yr.end };
    // Continuous pixel positions on the same scale as plotters' grid (which floors them).
    let (bx0, by0) = chart.backend_coord(&(x0, y0));
    let (bx1, by1) = chart.backend_coord(&(x1, y1));
    let to_px = move |(x, y): (f64, f64)| {
        (
            f64::from(bx0) + (x - x0) / (x1 - x0) * f64::from(bx1 - bx0) + 0.5,
            f64::from(by0) + (y - y0) / (y1 - y0) * f64::from(by1 - by0) + 0.5,
        )
    };
    if categorical {
        draw_categories(canvas, p, plot, &to_px)?;
    }
    draw_data(canvas, p, plot, (x0, x1), &to_px, raster)?;
    Ok(PanelBoxes { plot, legend })
}

/// Level lines, range bars, curves and markers, then notes, clipped to `plot`.
fn draw_data<DB: DrawingBackend>(
    canvas: &DrawingArea<DB, Shift>,
    p: &Panel,
    plot: PixelRect,
    (x0, x1): (f64, f64),
    to_px: &dyn Fn((f64, f64)) -> (f64, f64),
    raster: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // Level lines first, under the curves, across the whole plot.
    let levels: Vec<Vec<(f64, f64)>> =
        p.levels.iter().filter(|l| l.y.is_finite()).map(|l| vec![to_px((x0, l.y)), to_px((x1, l.y))]).collect();
    stroke(canvas, &levels, LEVEL_LOOK, plot, raster)?;
    // A range of one run (lo = hi) is no range: its marker alone shows it.
    for r in p.ranges.iter().filter(|r| r.x.is_finite() && r.lo.is_finite() && r.hi.is_finite() && r.hi > r.lo) {
        let look = Look { dash: &[], ..panel_look(p, r.series) };
        let ((x, lo), (_, hi)) = (to_px((r.x, r.lo)), to_px((r.x, r.hi)));
        let cap = 5.0;
        let bar = vec![vec![(x, lo), (x, hi)], vec![(x - cap, lo), (x + cap, lo)], vec![(x - cap, hi), (x + cap, hi)]];
        stroke(canvas, &bar, look, plot, raster)?;
    }
    let radius = marker_radius(p);
    for (i, s) in p.series.iter().enumerate() {
        let look = panel_look(p, i);
        if s.markers {
            for &pt in s.points.iter().filter(|(x, y)| x.is_finite() && y.is_finite()) {
                let (x, y) = to_px(pt);
                let c = ((x - 0.5).round() as i32, (y - 0.5).round() as i32);
                if plot.contains(c.0, c.1) {
                    marker(canvas, c, look, radius)?;
                }
            }
        } else {
            // Split only at non-finite points.
            let runs: Vec<Vec<(f64, f64)>> = s
                .points
                .split(|(x, y)| !(x.is_finite() && y.is_finite()))
                .filter(|run| !run.is_empty())
                .map(|run| run.iter().copied().map(to_px).collect())
                .collect();
            stroke(canvas, &runs, look, plot, raster)?;
        }
    }
    let style = text(LABEL_SIZE).pos(Pos::new(HPos::Left, VPos::Bottom));
    for n in p.notes.iter().filter(|n| n.at.0.is_finite() && n.at.1.is_finite()) {
        let (x, y) = to_px(n.at);
        let at = (x as i32 + 6, y as i32 - 4);
        if plot.contains(at.0, at.1) {
            canvas.draw_text(&n.text, &style, at)?;
        }
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    canvas: DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
    raster: bool,
) -> Result<Vec<PanelBoxes>, String> {
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    canvas.fill(&WHITE).map_err(e)?;
    let title_h = draw_title(&canvas, title).map_err(e)?;
    let (_, root) = canvas.split_vertically(title_h);
    let rows = panels.len().div_ceil(2);
    let cols = if panels.len() == 1 { 1 } else { 2 };
    let mut boxes = Vec::with_capacity(panels.len());
    for (cell, p) in root.split_evenly((rows, cols)).iter().zip(panels) {
        boxes.push(draw_panel(&canvas, cell, p, raster).map_err(e)?);
    }
    canvas.present().map_err(e)?;
    Ok(boxes)
}

/// Writes `<stem>.png` and `<stem>.svg` in `dir` for the panels.
pub fn write_figure(dir: &Path, stem: &str, title: &str, panels: &[Panel]) -> Result<(), String> {
    write_figure_boxes(dir, stem, title, panels).map(drop)
}

/// [`write_figure`], returning where each panel's plotting area and legend are in the PNG.
pub fn write_figure_boxes(dir: &Path, stem: &str, title: &str, panels: &[Panel]) -> Result<Vec<PanelBoxes>, String> {
    REGISTER.call_once(|| {
        // The embedded font is valid, so registration cannot fail in practice.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut svg = String::new();
    let height = ROW_HEIGHT * panels.len().div_ceil(2).max(1) as u32;
    draw(SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area(), title, panels, false)?;
    let svg_path = dir.join(format!("{stem}.svg"));
    crate::outdir::write_atomic(&svg_path, svg.as_bytes()).map_err(|e| e.to_string())?;
    let png_path = dir.join(format!("{stem}.png"));
    let tmp = dir.join(format!(".{stem}.tmp{}.png", std::process::id()));
    // A failed write (a full disk) once named no file and left the temporary PNG behind.
    let drawn = draw(BitMapBackend::new(&tmp, (WIDTH, height)).into_drawing_area(), title, panels, true)
        .map_err(|e| format!("{}: cannot write the figure: {e}", png_path.display()))
        .and_then(|boxes| {
            std::fs::rename(&tmp, &png_path).map_err(|e| format!("{}: {e}", png_path.display())).map(|()| boxes)
        });
    if drawn.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    drawn
}

#[cfg(test)]
mod tests;
