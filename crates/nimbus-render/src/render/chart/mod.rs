//! Horizontal bar charts (a benchmark's metric per category, a baseline beside each bar),
//! drawn into an RGB pixmap with the 3x5 font: plain numbers in, pixels out.

mod font;
mod loglog;

use nimbus_base::pixmap::Image;

pub use loglog::{LogLog, loglog_chart};

/// One row of the chart: a label, the value, and the baseline's value when there is one.
#[derive(Debug, Clone, PartialEq)]
pub struct BarRow {
    /// Printed at the left (upper case).
    pub label: String,
    /// The value (drawn in the accent colour).
    pub value: f64,
    /// The baseline (drawn in grey, under the value's bar).
    pub baseline: Option<f64>,
}

/// The colour of the value's bars.
pub const VALUE_COLOUR: [u8; 3] = [52, 101, 164];
/// The colour of the baseline's bars.
pub const BASELINE_COLOUR: [u8; 3] = [160, 160, 160];
const INK: [u8; 3] = [30, 30, 30];
const PAPER: [u8; 3] = [255, 255, 255];
const GRID: [u8; 3] = [225, 225, 225];

const SCALE: u32 = 2;
const BAR: u32 = 12;
const ROW: u32 = 2 * BAR + 10;
const MARGIN: u32 = 16;
const PLOT_WIDTH: u32 = 560;

/// A bar chart of `rows` under `title`, with `legend` naming the value and the baseline.
/// Values are clamped at 0; the axis runs from 0 to the largest value plus a tenth.
pub fn bar_chart(title: &str, legend: (&str, &str), rows: &[BarRow]) -> Image {
    let label_w = rows
        .iter()
        .map(|r| font::text_width(&r.label, SCALE))
        .max()
        .unwrap_or(0);
    let value_w = font::text_width("0.0000", SCALE);
    let line = font::LINE * SCALE;
    let top = MARGIN + 3 * (line + 6);
    let left = MARGIN + label_w + 10;
    let width = left + PLOT_WIDTH + 8 + value_w + MARGIN;
    let height = top + rows.len() as u32 * ROW + line + 8 + MARGIN;
    let mut c = Canvas::new(width, height);
    let max = rows
        .iter()
        .flat_map(|r| [r.value, r.baseline.unwrap_or(0.0)])
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let step = tick_step(if max > 0.0 { max * 1.1 } else { 1.0 });
    let ticks = ((max * 1.1) / step).ceil().max(1.0) as u32;
    let axis_max = step * f64::from(ticks);
    let px = |v: f64| ((v.clamp(0.0, axis_max) / axis_max) * f64::from(PLOT_WIDTH)).round() as u32;
    c.text(MARGIN, MARGIN, title, INK);
    c.rect(MARGIN, MARGIN + line + 6, BAR, line, VALUE_COLOUR);
    c.text(MARGIN + BAR + 6, MARGIN + line + 6, legend.0, INK);
    c.rect(MARGIN, MARGIN + 2 * (line + 6), BAR, line, BASELINE_COLOUR);
    c.text(MARGIN + BAR + 6, MARGIN + 2 * (line + 6), legend.1, INK);
    let bottom = top + rows.len() as u32 * ROW;
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    for tick in 0..=ticks {
        let v = step * f64::from(tick);
        let x = left + px(v);
        c.rect(x, top, 1, bottom - top, GRID);
        let label = format!("{v:.decimals$}");
        let lx = x.saturating_sub(font::text_width(&label, SCALE) / 2);
        c.text(lx, bottom + 6, &label, INK);
    }
    for (i, r) in rows.iter().enumerate() {
        let y = top + i as u32 * ROW + 4;
        c.text(MARGIN, y + BAR - line / 2, &r.label, INK);
        c.rect(left, y, px(r.value).max(1), BAR, VALUE_COLOUR);
        c.text(
            left + px(r.value) + 6,
            y + (BAR - line) / 2,
            &format!("{:.4}", r.value),
            INK,
        );
        if let Some(b) = r.baseline {
            c.rect(left, y + BAR, px(b).max(1), BAR, BASELINE_COLOUR);
            let at = (left + px(b) + 6, y + BAR + (BAR - line) / 2);
            c.text(at.0, at.1, &format!("{b:.4}"), INK);
        }
    }
    c.rect(left, top, 1, bottom - top, INK);
    c.image()
}

/// A round tick step (1, 2 or 5 times a power of ten) giving 3 to 7 ticks up to `max`.
fn tick_step(max: f64) -> f64 {
    let rough = max / 4.0;
    let power = 10f64.powf(rough.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|s| max / s <= 7.0)
        .unwrap_or(10.0 * power)
}

/// An RGB buffer with clipped drawing.
struct Canvas {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Canvas {
    fn new(width: u32, height: u32) -> Canvas {
        let data = PAPER.repeat((width * height) as usize);
        Canvas {
            width,
            height,
            data,
        }
    }

    fn put(&mut self, x: u32, y: u32, rgb: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = 3 * (y * self.width + x) as usize;
            self.data[i..i + 3].copy_from_slice(&rgb);
        }
    }

    fn rect(&mut self, x: u32, y: u32, w: u32, h: u32, rgb: [u8; 3]) {
        for yy in y..y.saturating_add(h) {
            for xx in x..x.saturating_add(w) {
                self.put(xx, yy, rgb);
            }
        }
    }

    fn text(&mut self, x: u32, y: u32, text: &str, rgb: [u8; 3]) {
        for (dx, dy) in font::text_pixels(text, SCALE) {
            self.put(x + dx, y + dy, rgb);
        }
    }

    fn image(self) -> Image {
        Image::rgb(self.width, self.height, self.data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The number of pixels of `rgb` in row `y`.
    fn run_in_row(img: &Image, y: u32, rgb: [u8; 3]) -> usize {
        let w = img.width() as usize;
        let row = &img.data()[3 * w * y as usize..3 * w * (y as usize + 1)];
        row.chunks(3).filter(|p| *p == rgb).count()
    }

    #[test]
    fn bars_are_proportional_to_their_values() {
        let rows = [
            BarRow {
                label: "cup".into(),
                value: 0.2,
                baseline: Some(0.1),
            },
            BarRow {
                label: "hand".into(),
                value: 0.4,
                baseline: None,
            },
        ];
        let img = bar_chart("1-RI", ("PREDICTED", "HUMAN"), &rows);
        let line = font::LINE * SCALE;
        let top = MARGIN + 3 * (line + 6);
        let mid = |i: u32, second: bool| top + i * ROW + 4 + BAR / 2 + if second { BAR } else { 0 };
        let a = run_in_row(&img, mid(0, false), VALUE_COLOUR);
        let b = run_in_row(&img, mid(1, false), VALUE_COLOUR);
        let h = run_in_row(&img, mid(0, true), BASELINE_COLOUR);
        // Ticks every 0.1 up to 0.5: 0.4 fills 4/5 of the plot, 0.2 half of that.
        assert_eq!(tick_step(0.44), 0.1);
        // (The axis line covers each bar's first pixel.)
        assert_eq!(b + 1, (0.4 / 0.5 * f64::from(PLOT_WIDTH)).round() as usize);
        assert!((a as f64 * 2.0 - b as f64).abs() <= 2.0, "{a} {b}");
        assert!((h as f64 * 2.0 - a as f64).abs() <= 2.0, "{h} {a}");
        assert_eq!(run_in_row(&img, mid(1, true), BASELINE_COLOUR), 0);
    }
}
