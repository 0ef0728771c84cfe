//! A legend strip under a rendered image: a title, colour swatches and colour ramps, labelled
//! in a small built-in bitmap font (digits, lower-case letters and a few signs).

use nimbus_base::pixmap::Image;

/// One entry of a legend.
#[derive(Debug, Clone, PartialEq)]
pub enum LegendItem {
    /// A colour box and its label.
    Swatch([f32; 3], String),
    /// A gradient through the colours (left to right), with the labels of its two ends.
    Ramp(Vec<[f32; 3]>, String, String),
}

/// Pixel size of one font cell.
const SCALE: u32 = 3;
const GLYPH_W: u32 = 3 * SCALE;
const GLYPH_H: u32 = 5 * SCALE;
const ROW_H: u32 = GLYPH_H + 14;
const RAMP_W: u32 = 160;
const INK: [u8; 3] = [40, 40, 40];

/// `img` with a legend strip appended below it.
pub fn with_legend(img: &Image, title: &str, items: &[LegendItem]) -> Image {
    // Lay out first to know the height: items flow left to right and wrap.
    let pad = 12;
    let mut rows = vec![Vec::new()];
    let mut x = pad + text_width(title) + 24;
    for item in items {
        let w = item_width(item);
        if x + w + pad > img.width() && !rows.last().is_none_or(Vec::is_empty) {
            rows.push(Vec::new());
            x = pad;
        }
        rows.last_mut().expect("one row").push((x, item));
        x += w + 24;
    }
    let strip = ROW_H * rows.len() as u32 + 8;
    let mut pixels = img.data().to_vec();
    pixels.resize((img.width() * (img.height() + strip) * 3) as usize, 255);
    let mut out = Image::rgb(img.width(), img.height() + strip, pixels);
    let top = img.height() + 6;
    draw_text(&mut out, pad, top + (ROW_H - GLYPH_H) / 2, title);
    for (r, row) in rows.iter().enumerate() {
        let y = top + ROW_H * r as u32;
        for &(x, item) in row {
            draw_item(&mut out, x, y, item);
        }
    }
    out
}

fn item_width(item: &LegendItem) -> u32 {
    match item {
        LegendItem::Swatch(_, label) => GLYPH_H + 6 + text_width(label),
        LegendItem::Ramp(_, lo, hi) => text_width(lo) + 6 + RAMP_W + 6 + text_width(hi),
    }
}

fn draw_item(img: &mut Image, x: u32, y: u32, item: &LegendItem) {
    let ty = y + (ROW_H - GLYPH_H) / 2;
    match item {
        LegendItem::Swatch(c, label) => {
            fill(img, x, ty, GLYPH_H, GLYPH_H, to_u8(*c));
            draw_text(img, x + GLYPH_H + 6, ty, label);
        }
        LegendItem::Ramp(colors, lo, hi) => {
            draw_text(img, x, ty, lo);
            let bx = x + text_width(lo) + 6;
            for i in 0..RAMP_W {
                let t = i as f32 / (RAMP_W - 1) as f32;
                fill(img, bx + i, ty, 1, GLYPH_H, to_u8(sample(colors, t)));
            }
            draw_text(img, bx + RAMP_W + 6, ty, hi);
        }
    }
}

/// Linear interpolation through evenly spaced colour stops.
pub fn sample(colors: &[[f32; 3]], t: f32) -> [f32; 3] {
    match colors {
        [] => [0.5; 3],
        [c] => *c,
        _ => {
            let x = t.clamp(0.0, 1.0) * (colors.len() - 1) as f32;
            let i = (x.floor() as usize).min(colors.len() - 2);
            let f = x - i as f32;
            let (a, b) = (colors[i], colors[i + 1]);
            [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * f)
        }
    }
}

fn to_u8(c: [f32; 3]) -> [u8; 3] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

fn fill(img: &mut Image, x: u32, y: u32, w: u32, h: u32, c: [u8; 3]) {
    for yy in y..(y + h).min(img.height()) {
        for xx in x..(x + w).min(img.width()) {
            let i = ((yy * img.width() + xx) * 3) as usize;
            img.data_mut()[i..i + 3].copy_from_slice(&c);
        }
    }
}

fn text_width(s: &str) -> u32 {
    s.chars().count() as u32 * (GLYPH_W + SCALE)
}

fn draw_text(img: &mut Image, x: u32, y: u32, s: &str) {
    for (k, ch) in s.chars().enumerate() {
        let rows = glyph(ch);
        let gx = x + k as u32 * (GLYPH_W + SCALE);
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) != 0 {
                    fill(
                        img,
                        gx + col * SCALE,
                        y + r as u32 * SCALE,
                        SCALE,
                        SCALE,
                        INK,
                    );
                }
            }
        }
    }
}

/// The 3 × 5 bitmap of a character (rows top to bottom, bit 2 the left column); upper case
/// draws as lower case, anything unknown as a blank.
fn glyph(c: char) -> [u8; 5] {
    match c.to_ascii_lowercase() {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        ',' => [0, 0, 0, 2, 4],
        '-' => [0, 0, 7, 0, 0],
        '+' => [0, 2, 7, 2, 0],
        ':' => [0, 2, 0, 2, 0],
        '/' => [1, 1, 2, 4, 4],
        '(' => [2, 4, 4, 4, 2],
        ')' => [2, 1, 1, 1, 2],
        '=' => [0, 7, 0, 7, 0],
        '<' => [1, 2, 4, 2, 1],
        '>' => [4, 2, 1, 2, 4],
        'a' => [2, 5, 7, 5, 5],
        'b' => [6, 5, 6, 5, 6],
        'c' => [3, 4, 4, 4, 3],
        'd' => [6, 5, 5, 5, 6],
        'e' => [7, 4, 6, 4, 7],
        'f' => [7, 4, 6, 4, 4],
        'g' => [3, 4, 5, 5, 3],
        'h' => [5, 5, 7, 5, 5],
        'i' => [7, 2, 2, 2, 7],
        'j' => [1, 1, 1, 5, 2],
        'k' => [5, 5, 6, 5, 5],
        'l' => [4, 4, 4, 4, 7],
        'm' => [5, 7, 7, 5, 5],
        'n' => [6, 5, 5, 5, 5],
        'o' => [2, 5, 5, 5, 2],
        'p' => [6, 5, 6, 4, 4],
        'q' => [2, 5, 5, 6, 3],
        'r' => [6, 5, 6, 5, 5],
        's' => [3, 4, 2, 1, 6],
        't' => [7, 2, 2, 2, 2],
        'u' => [5, 5, 5, 5, 7],
        'v' => [5, 5, 5, 5, 2],
        'w' => [5, 5, 7, 7, 5],
        'x' => [5, 5, 2, 5, 5],
        'y' => [5, 5, 2, 2, 2],
        'z' => [7, 1, 2, 4, 7],
        _ => [0; 5],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legend_adds_a_strip_with_ink_and_keeps_the_image() {
        let img = Image::rgb(400, 50, vec![128; 400 * 50 * 3]);
        let items = [
            LegendItem::Swatch([1.0, 0.0, 0.0], "bin 1".into()),
            LegendItem::Ramp(vec![[0.0; 3], [1.0; 3]], "0".into(), "90 deg".into()),
        ];
        let out = with_legend(&img, "slope", &items);
        assert!(out.height() > img.height());
        assert_eq!(&out.data()[..img.data().len()], img.data());
        let strip = &out.data()[img.data().len()..];
        assert!(strip.chunks(3).any(|p| p == INK), "text drawn");
        assert!(strip.chunks(3).any(|p| p == [255, 0, 0]), "swatch drawn");
    }

    #[test]
    fn ramp_samples_its_stops() {
        let stops = [[0.0, 0.0, 0.0], [1.0, 0.5, 0.0]];
        assert_eq!(sample(&stops, 0.0), [0.0, 0.0, 0.0]);
        assert_eq!(sample(&stops, 1.0), [1.0, 0.5, 0.0]);
        assert_eq!(sample(&stops, 0.5), [0.5, 0.25, 0.0]);
    }
}
