//! The figure's title: centred, and wrapped between its facts when it does not fit.

use super::{fitting_size, text, TITLE_SIZES, WIDTH};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The title as lines that fit `width` at `size`: whole if it fits, else broken after the
/// commas of its list of facts (a word that does not fit stays whole on its own line).
pub(super) fn wrap_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    size: u32,
    width: u32,
) -> Result<Vec<String>, DrawingAreaErrorKind<DB::ErrorType>> {
    let fits = |s: &str| area.estimate_text_size(s.trim_end(), &text(size)).map(|(w, _)| w <= width);
    // Whole facts first; a fact too long for a line on its own is broken at its spaces.
    let mut pieces: Vec<&str> = vec![];
    for fact in facts(title) {
        if fits(fact)? {
            pieces.push(fact);
        } else {
            pieces.extend(fact.split_inclusive(' '));
        }
    }
    let mut lines: Vec<String> = vec![];
    let mut line = String::new();
    for piece in pieces {
        let trial = format!("{line}{piece}");
        if !line.is_empty() && !fits(&trial)? {
            lines.push(line.trim_end().to_string());
            line = piece.to_string();
        } else {
            line = trial;
        }
    }
    if !line.trim().is_empty() {
        lines.push(line.trim_end().to_string());
    }
    Ok(lines)
}

/// The title's facts: the pieces between its top-level ", " (a bracketed "[set a = 1, b = 2]"
/// stays one piece), each with its separator.
pub(super) fn facts(title: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (vec![], 0i32, 0);
    let bytes = title.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'[' | b'(' => depth += 1,
            b']' | b')' => depth -= 1,
            b' ' if depth <= 0 && i > 0 && bytes[i - 1] == b',' => {
                out.push(&title[start..=i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    if start < title.len() {
        out.push(&title[start..]);
    }
    out
}

/// Space above the title, so it clears the image's top edge.
const TITLE_TOP: u32 = 10;

/// Draws the title, centred, wrapped onto lines that keep clear of the edges; returns the
/// height it takes.
pub(super) fn draw_title<DB: DrawingBackend>(
    canvas: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    let width = WIDTH - 60;
    let size = fitting_size(canvas, title, &TITLE_SIZES[..2], width)?;
    let lines = if canvas.estimate_text_size(title, &text(size))?.0 <= width {
        vec![title.to_string()]
    } else {
        wrap_title(canvas, title, TITLE_SIZES[1], width)?
    };
    let size = if lines.len() == 1 { size } else { TITLE_SIZES[1] };
    let style = text(size).pos(Pos::new(HPos::Center, VPos::Top));
    let line_h = size + 6;
    for (i, l) in lines.iter().enumerate() {
        canvas.draw_text(l, &style, ((WIDTH / 2) as i32, (TITLE_TOP + i as u32 * line_h) as i32))?;
    }
    Ok(TITLE_TOP + lines.len() as u32 * line_h + 4)
}
