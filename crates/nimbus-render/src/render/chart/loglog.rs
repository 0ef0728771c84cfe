//! Log-log charts side by side: measured points, the line fitted to them over its range, and
//! a reference slope through the fit's middle (a power law is a straight line here).

use super::{Canvas, GRID, INK, MARGIN, SCALE, font};
use nimbus_base::pixmap::Image;

/// The points' colour.
const POINT: [u8; 3] = [40, 90, 200];
/// The fitted line's colour.
const FIT: [u8; 3] = [210, 60, 40];
/// The reference line's colour.
const REFERENCE: [u8; 3] = [40, 150, 80];
/// A panel's size in pixels.
const PANEL: (u32, u32) = (420, 320);

/// One panel of a log-log chart.
#[derive(Debug, Clone)]
pub struct LogLog<'a> {
    /// Printed above the panel.
    pub title: &'a str,
    /// (x, y) points; those with x or y <= 0 are left out.
    pub points: &'a [(f64, f64)],
    /// The fitted slope and the range of x it was fitted on.
    pub fit: (f64, [f64; 2]),
    /// A reference slope drawn through the fit's middle, with its label.
    pub reference: (f64, &'a str),
}

/// The panels side by side, each with decade grid lines, its points, the fitted line over its
/// range (red) and the reference slope (green).
pub fn loglog_chart(panels: &[LogLog<'_>]) -> Image {
    let n = panels.len().max(1) as u32;
    let mut c = Canvas::new(PANEL.0 * n, PANEL.1);
    for (i, p) in panels.iter().enumerate() {
        panel(&mut c, i as u32 * PANEL.0, p);
    }
    c.image()
}

fn panel(c: &mut Canvas, x0: u32, p: &LogLog<'_>) {
    let title_h = font::LINE * SCALE + 8;
    let (px, py) = (x0 + MARGIN, MARGIN + title_h);
    let (pw, ph) = (PANEL.0 - 2 * MARGIN, PANEL.1 - 2 * MARGIN - title_h);
    c.text(x0 + MARGIN, MARGIN, p.title, INK);
    let pts: Vec<(f64, f64)> = p
        .points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.log10(), y.log10()))
        .collect();
    if pts.len() < 2 {
        return;
    }
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for &(x, y) in &pts {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    let (sx, sy) = ((hi.0 - lo.0).max(1e-9), (hi.1 - lo.1).max(1e-9));
    let to_px = |x: f64, y: f64| -> (f64, f64) {
        (
            f64::from(px) + (x - lo.0) / sx * f64::from(pw - 1),
            f64::from(py) + (hi.1 - y) / sy * f64::from(ph - 1),
        )
    };
    // Decade grid lines and the frame.
    for d in (lo.0.ceil() as i64)..=(hi.0.floor() as i64) {
        let (x, _) = to_px(d as f64, lo.1);
        c.rect(x as u32, py, 1, ph, GRID);
    }
    for d in (lo.1.ceil() as i64)..=(hi.1.floor() as i64) {
        let (_, y) = to_px(lo.0, d as f64);
        c.rect(px, y as u32, pw, 1, GRID);
    }
    for (x, y, w, h) in [
        (px, py, pw, 1),
        (px, py + ph - 1, pw, 1),
        (px, py, 1, ph),
        (px + pw - 1, py, 1, ph),
    ] {
        c.rect(x, y, w, h, INK);
    }
    // The fitted line: through the mean of the points in its range, with the fitted slope.
    let (slope, range) = p.fit;
    let (r0, r1) = (range[0].max(1e-300).log10(), range[1].max(1e-300).log10());
    let (a, b) = (r0.min(r1), r0.max(r1));
    let inside: Vec<&(f64, f64)> = pts
        .iter()
        .filter(|(x, _)| *x >= a - 1e-9 && *x <= b + 1e-9)
        .collect();
    if !inside.is_empty() && slope.is_finite() {
        let k = inside.len() as f64;
        let (mx, my) = (
            inside.iter().map(|p| p.0).sum::<f64>() / k,
            inside.iter().map(|p| p.1).sum::<f64>() / k,
        );
        line(
            c,
            &to_px,
            (a, my + slope * (a - mx)),
            (b, my + slope * (b - mx)),
            FIT,
            1,
        );
        let (rs, _) = p.reference;
        line(
            c,
            &to_px,
            (a, my + rs * (a - mx)),
            (b, my + rs * (b - mx)),
            REFERENCE,
            4,
        );
    }
    for &(x, y) in &pts {
        let (u, v) = to_px(x, y);
        c.rect(
            (u as u32).saturating_sub(1),
            (v as u32).saturating_sub(1),
            3,
            3,
            POINT,
        );
    }
    let legend = format!("FIT {slope:.2}  {}", p.reference.1);
    c.text(px + 6, py + ph - font::LINE * SCALE - 6, &legend, INK);
}

/// A line between two points in log units, drawn where it lies in the panel (`dash` > 1 leaves
/// gaps).
fn line(
    c: &mut Canvas,
    to_px: &dyn Fn(f64, f64) -> (f64, f64),
    from: (f64, f64),
    to: (f64, f64),
    rgb: [u8; 3],
    dash: u32,
) {
    let (p, q) = (to_px(from.0, from.1), to_px(to.0, to.1));
    let steps = ((q.0 - p.0).abs().max((q.1 - p.1).abs()).ceil() as u32).max(1);
    for s in 0..=steps {
        if dash > 1 && (s / dash) % 2 == 1 {
            continue;
        }
        let t = f64::from(s) / f64::from(steps);
        let (x, y) = (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t);
        if x >= 0.0 && y >= 0.0 {
            c.put(x as u32, y as u32, rgb);
            c.put(x as u32, y as u32 + 1, rgb);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_power_law_is_drawn_with_its_fit_and_reference_lines() {
        let points: Vec<(f64, f64)> = (1..64)
            .map(|k| (f64::from(k), f64::from(k).powf(-1.5)))
            .collect();
        let img = loglog_chart(&[
            LogLog {
                title: "SPECTRUM",
                points: &points,
                fit: (-1.5, [4.0, 40.0]),
                reference: (-5.0 / 3.0, "-5/3"),
            },
            LogLog {
                title: "BOXES",
                points: &points,
                fit: (-1.5, [1.0, 63.0]),
                reference: (-1.35, "-1.35"),
            },
        ]);
        assert_eq!((img.width(), img.height()), (2 * PANEL.0, PANEL.1));
        let count = |rgb: [u8; 3]| img.data().chunks(3).filter(|p| *p == rgb).count();
        assert!(count(POINT) > 100, "points drawn");
        assert!(count(FIT) > 100 && count(REFERENCE) > 50, "lines drawn");
    }
}
