//! The legend drawn beside a false-colour picture: a vertical colour bar,
//! ticks with their values, and the unit on top (as Radiance's
//! `falsecolor` draws its legend left of the image, here on the right).
//! The strip is added beside the picture, so no pixel of the data is
//! covered.

use super::canvas::Canvas;
use super::font;
use super::ramp::ramp;
use super::scale::{label, Scale};

const BACKGROUND: [u8; 3] = [24, 24, 24];
const INK: [u8; 3] = [255, 255, 255];

/// Where the legend's parts lie in the combined picture (pixels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Font pixel size in image pixels: 1, and 1 more a 240 rows.
    pub s: u32,
    /// The strip's first column (the picture's width).
    pub strip_x: u32,
    /// The bar's columns, `bar_x0..bar_x1`.
    pub bar_x0: u32,
    pub bar_x1: u32,
    /// The bar's top and bottom rows (inclusive): the top is the scale's
    /// top (ramp 1), the bottom its bottom (ramp 0).
    pub bar_top: u32,
    pub bar_bottom: u32,
    /// The strip's width.
    pub width: u32,
}

impl Layout {
    /// The layout beside a picture `w` x `h` whose longest label is
    /// `label_w` font pixels wide (the unit included).
    pub fn new(w: u32, h: u32, label_w: u32) -> Layout {
        let s = 1 + h / 240;
        let bar_x0 = w + 4 * s;
        let bar_x1 = bar_x0 + 10 * s;
        let width = (4 + 10 + 5 + 2) * s + label_w * s;
        let bar_top = (4 + font::H + 6) * s;
        let bar_bottom = h.saturating_sub(6 * s + 1).max(bar_top + 1);
        Layout {
            s,
            strip_x: w,
            bar_x0,
            bar_x1,
            bar_top,
            bar_bottom,
            width,
        }
    }

    /// The bar's row of ramp position `f` in [0, 1].
    pub fn row(&self, f: f64) -> u32 {
        let span = (self.bar_bottom - self.bar_top) as f64;
        self.bar_bottom - (f.clamp(0.0, 1.0) * span).round() as u32
    }

    /// The ramp position the bar shows at `row` (`bar_top..=bar_bottom`).
    pub fn fraction(&self, row: u32) -> f64 {
        (self.bar_bottom - row) as f64 / (self.bar_bottom - self.bar_top) as f64
    }
}

/// `body` with the legend strip on its right: the bar, the ticks of
/// `scale` labelled, `unit` on top. The picture's height is kept, except
/// that a picture under 40 rows gets 40 (the bar needs room).
pub fn with_legend(body: &Canvas, scale: &Scale, unit: &str) -> (Canvas, Layout) {
    let ticks = scale.ticks();
    let labels: Vec<String> = ticks.iter().map(|&t| label(t)).collect();
    let label_w = labels
        .iter()
        .map(|l| font::width(l))
        .chain([font::width(unit)])
        .max()
        .unwrap_or(0);
    let h = body.height().max(40);
    let lay = Layout::new(body.width(), h, label_w);
    let mut out = Canvas::new(body.width() + lay.width, h, BACKGROUND);
    for y in 0..body.height() {
        for x in 0..body.width() {
            out.set(x as i64, y as i64, body.get(x, y));
        }
    }
    for row in lay.bar_top..=lay.bar_bottom {
        let c = ramp(lay.fraction(row));
        for x in lay.bar_x0..lay.bar_x1 {
            out.set(x as i64, row as i64, c);
        }
    }
    let text_x = lay.bar_x1 + 5 * lay.s;
    let mut last_y: Option<i64> = None;
    for (&t, l) in ticks.iter().zip(&labels) {
        let y = lay.row(scale.fraction(t)) as i64;
        for x in lay.bar_x1..lay.bar_x1 + 2 * lay.s {
            out.set(x as i64, y, INK);
        }
        // The label centred on its tick, skipped where it would overlap
        // the one below it (many decades on a short picture).
        let top = y - (font::H * lay.s / 2) as i64;
        if last_y.is_some_and(|ly| ly - top < ((font::H + 2) * lay.s) as i64) {
            continue;
        }
        last_y = Some(top);
        text(&mut out, l, text_x as i64, top, lay.s);
    }
    text(&mut out, unit, lay.bar_x0 as i64, (4 * lay.s) as i64, lay.s);
    (out, lay)
}

/// Draws `s` in ink with its top-left corner at (x, y).
pub fn text(out: &mut Canvas, s: &str, x: i64, y: i64, scale: u32) {
    font::draw(s, scale, |dx, dy| {
        out.set(x + dx as i64, y + dy as i64, INK)
    });
}
