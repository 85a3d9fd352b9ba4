//! Clipping, dashing and stroking of polylines in pixel coordinates: the curves and legend
//! samples, drawn here rather than by plotters (see the parent module for why). On the
//! bitmap a stroke is a 2 px anti-aliased line taking the maximum coverage per pixel.

use super::{Look, PixelRect, HALF_WIDTH};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Clips segment `a`-`b` to `[x0, x1] x [y0, y1]` (Liang-Barsky).
fn clip_segment(a: (f64, f64), b: (f64, f64), r: (f64, f64, f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - r.0), (dx, r.2 - a.0), (-dy, a.1 - r.1), (dy, r.3 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
}

/// The parts of polyline `run` inside `r`.
fn clip_polyline(run: &[(f64, f64)], r: (f64, f64, f64, f64), out: &mut Vec<Vec<(f64, f64)>>) {
    let inside = |p: (f64, f64)| p.0 >= r.0 && p.0 <= r.2 && p.1 >= r.1 && p.1 <= r.3;
    if let [p] = run {
        if inside(*p) {
            out.push(vec![*p]);
        }
        return;
    }
    let mut piece: Vec<(f64, f64)> = Vec::new();
    for w in run.windows(2) {
        match clip_segment(w[0], w[1], r) {
            Some((a, b)) => {
                if piece.last() != Some(&a) {
                    if !piece.is_empty() {
                        out.push(std::mem::take(&mut piece));
                    }
                    piece.push(a);
                }
                piece.push(b);
            }
            None => {
                if !piece.is_empty() {
                    out.push(std::mem::take(&mut piece));
                }
            }
        }
    }
    if !piece.is_empty() {
        out.push(piece);
    }
}

/// Cuts a polyline into the "on" stretches of dash pattern `dash`.
fn dashed(line: &[(f64, f64)], dash: &[f64], out: &mut Vec<Vec<(f64, f64)>>) {
    if dash.is_empty() || line.len() < 2 {
        out.push(line.to_vec());
        return;
    }
    let (mut k, mut left, mut on) = (0, dash[0], true);
    let mut piece = vec![line[0]];
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut done = 0.0;
        while len - done > left {
            done += left;
            let t = done / len;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if on {
                piece.push(p);
                out.push(std::mem::take(&mut piece));
            } else {
                piece = vec![p];
            }
            on = !on;
            k = (k + 1) % dash.len();
            left = dash[k];
        }
        left -= len - done;
        if on {
            piece.push(b);
        }
    }
    if on && piece.len() > 1 {
        out.push(piece);
    }
}

/// Per-pixel coverage of 2 px strokes over a pixel rectangle: the maximum over all
/// segments, so a curve that folds back over itself neither cancels nor darkens.
struct Coverage {
    rect: PixelRect,
    cov: Vec<f32>,
}

impl Coverage {
    fn new(rect: PixelRect) -> Self {
        let n = ((rect.x1 - rect.x0).max(0) * (rect.y1 - rect.y0).max(0)) as usize;
        Self { rect, cov: vec![0.0; n] }
    }

    /// Adds segment `a`-`b` (pixel centres at half-integers).
    fn segment(&mut self, a: (f64, f64), b: (f64, f64)) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let reach = HALF_WIDTH + 0.5;
        let w = self.rect.x1 - self.rect.x0;
        let steps = (len2.sqrt() / 0.5).ceil().max(1.0) as usize;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let c = (a.0 + t * dx, a.1 + t * dy);
            let (ix0, ix1) = ((c.0 - reach).floor() as i32, (c.0 + reach).ceil() as i32);
            let (iy0, iy1) = ((c.1 - reach).floor() as i32, (c.1 + reach).ceil() as i32);
            for iy in iy0.max(self.rect.y0)..iy1.min(self.rect.y1) {
                for ix in ix0.max(self.rect.x0)..ix1.min(self.rect.x1) {
                    let p = (f64::from(ix) + 0.5, f64::from(iy) + 0.5);
                    let u =
                        if len2 > 0.0 { (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
                    let d = ((p.0 - a.0 - u * dx).powi(2) + (p.1 - a.1 - u * dy).powi(2)).sqrt();
                    let v = (reach - d).clamp(0.0, 1.0) as f32;
                    let i = ((iy - self.rect.y0) * w + (ix - self.rect.x0)) as usize;
                    if v > self.cov[i] {
                        self.cov[i] = v;
                    }
                }
            }
        }
    }

    fn paint<DB: DrawingBackend>(
        &self,
        canvas: &DrawingArea<DB, Shift>,
        color: RGBColor,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let w = self.rect.x1 - self.rect.x0;
        for (i, &v) in self.cov.iter().enumerate() {
            if v > 0.02 {
                let (x, y) = (self.rect.x0 + i as i32 % w, self.rect.y0 + i as i32 / w);
                canvas.draw_pixel((x, y), &color.mix(f64::from(v.min(1.0))))?;
            }
        }
        Ok(())
    }
}

/// Strokes polylines given in continuous pixel coordinates (pixel `(i, j)` has its centre
/// at `(i + 0.5, j + 0.5)`), clipped to `clip`, with `look`'s colour and dashes.
pub(super) fn stroke<DB: DrawingBackend>(
    canvas: &DrawingArea<DB, Shift>,
    runs: &[Vec<(f64, f64)>],
    look: Look,
    clip: PixelRect,
    raster: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let r = (f64::from(clip.x0) + 0.5, f64::from(clip.y0) + 0.5, f64::from(clip.x1) - 0.5, f64::from(clip.y1) - 0.5);
    let mut clipped = Vec::new();
    for run in runs {
        clip_polyline(run, r, &mut clipped);
    }
    let mut pieces = Vec::new();
    for line in &clipped {
        dashed(line, look.dash, &mut pieces);
    }
    if raster {
        let mut cov = Coverage::new(clip);
        for piece in &pieces {
            match piece.as_slice() {
                [p] => cov.segment(*p, *p),
                _ => piece.windows(2).for_each(|w| cov.segment(w[0], w[1])),
            }
        }
        cov.paint(canvas, look.color)
    } else {
        let px = |p: &(f64, f64)| ((p.0 - 0.5).round() as i32, (p.1 - 0.5).round() as i32);
        for piece in pieces.iter().filter(|p| p.len() > 1) {
            canvas.draw(&PathElement::new(piece.iter().map(px).collect::<Vec<_>>(), look.color.stroke_width(2)))?;
        }
        Ok(())
    }
}
