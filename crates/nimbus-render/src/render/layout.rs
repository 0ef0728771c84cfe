//! Figure layout: the cloud alone, or the paper's figure layout with the curves and their
//! control polygons in a left panel beside the cloud, both in the same view window.

use glam::{DAffine2, DVec2, DVec3};

use nimbus_base::style::Layout;
use nimbus_geom::geom::camera::Camera;
use nimbus_geom::geom::space::SpaceCurveSpec;
use nimbus_geom::geom::{CurveSpec, Linear};

/// Brightness of the control polygons' lines in the curves panel.
const POLYGON_LEVEL: f32 = 0.4;
/// Brightness of the curves.
const CURVE_LEVEL: f32 = 1.0;
/// Brightness of the control-point markers.
const POINT_LEVEL: f32 = 0.8;
/// Brightness of the line between the two panels.
const DIVIDER_LEVEL: f32 = 0.25;
/// Segments per curve when it is drawn as a polyline.
const CURVE_SEGMENTS: usize = 96;

/// The size of the cloud panel and the x offset where it starts, for an image of `w` x `h`.
pub fn cloud_panel(layout: Layout, w: u32, h: u32) -> (u32, u32, u32) {
    match layout {
        Layout::Cloud => (w, h, 0),
        Layout::SideBySide => (w - w / 2, h, w / 2),
    }
}

/// A brightness raster that shapes are drawn into with anti-aliased edges (coverage from the
/// distance of each pixel centre to the shape), keeping the brightest value at each pixel, and
/// the colour (linear light) of the shape that gave it.
#[derive(Debug, Clone)]
pub struct Canvas {
    /// Width in pixels.
    width: u32,
    /// Height in pixels.
    height: u32,
    /// Brightness per pixel, row-major.
    pub(crate) values: Vec<f32>,
    /// Colour per pixel, row-major.
    pub(crate) colours: Vec<[f32; 3]>,
    /// The colour shapes are drawn in.
    pub(crate) pen: [f32; 3],
}

impl Canvas {
    /// A black canvas with a white pen.
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            values: vec![0.0; n],
            colours: vec![[1.0; 3]; n],
            pen: [1.0; 3],
        }
    }

    /// Draws the segment a-b (pixel coordinates) with half-width `r` at brightness `level`.
    pub fn line(&mut self, a: DVec2, b: DVec2, r: f64, level: f32) {
        self.shape(a.min(b) - r - 1.0, a.max(b) + r + 1.0, level, |p| {
            r + 0.5 - segment_distance(p, a, b)
        });
    }

    /// Draws a filled disc of radius `r` around `c` at brightness `level`.
    pub fn disc(&mut self, c: DVec2, r: f64, level: f32) {
        self.shape(c - r - 1.0, c + r + 1.0, level, |p| r + 0.5 - p.distance(c));
    }

    fn shape(&mut self, lo: DVec2, hi: DVec2, level: f32, coverage: impl Fn(DVec2) -> f64) {
        if !(lo.is_finite() && hi.is_finite()) {
            return;
        }
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let x0 = lo.x.clamp(0.0, w) as usize;
        let x1 = hi.x.clamp(0.0, w).ceil() as usize;
        let y0 = lo.y.clamp(0.0, h) as usize;
        let y1 = hi.y.clamp(0.0, h).ceil() as usize;
        for y in y0..y1 {
            for x in x0..x1 {
                let cov =
                    coverage(DVec2::new(x as f64 + 0.5, y as f64 + 0.5)).clamp(0.0, 1.0) as f32;
                let i = y * self.width as usize + x;
                if cov * level > self.values[i] {
                    self.values[i] = cov * level;
                    self.colours[i] = self.pen;
                }
            }
        }
    }

    /// Copies `other` (and its colours, when given) into this canvas with its left edge at
    /// column `x0`.
    pub fn blit(&mut self, other: &[f32], colours: Option<&[[f32; 3]]>, other_w: u32, x0: u32) {
        // A panel 0 px wide (the curves panel of a 1 px wide side-by-side image) draws nothing.
        if other_w == 0 || x0 >= self.width {
            return;
        }
        let w = other_w as usize;
        for (y, row) in other.chunks_exact(w).enumerate().take(self.height as usize) {
            let start = y * self.width as usize + x0 as usize;
            let n = row.len().min(self.width as usize - x0 as usize);
            self.values[start..start + n].copy_from_slice(&row[..n]);
            match colours {
                Some(c) => self.colours[start..start + n].copy_from_slice(&c[y * w..][..n]),
                None => self.colours[start..start + n].fill(self.pen),
            }
        }
    }

    /// A vertical line at column `x` (the divider between panels), in the pen's colour.
    pub fn divider(&mut self, x: u32) {
        if x < self.width {
            for y in 0..self.height as usize {
                let i = y * self.width as usize + x as usize;
                if DIVIDER_LEVEL > self.values[i] {
                    self.values[i] = DIVIDER_LEVEL;
                    self.colours[i] = self.pen;
                }
            }
        }
    }
}

fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + t * ab)
}

/// A curve of the curves panel, already in the panel's pixels: its control polygon and points
/// along it, with the split parameter and the colours of its two halves.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelCurve {
    /// The control polygon (3 or 4 points).
    polygon: Vec<DVec2>,
    /// B(t) at t = i / CURVE_SEGMENTS, i = 0..=CURVE_SEGMENTS.
    samples: Vec<DVec2>,
    /// The split parameter.
    u: f64,
    /// The colours of the parts for t in [0, u] and [u, 1].
    pub(crate) colours: [Linear; 2],
}

impl PanelCurve {
    /// The panel curve of a control polygon and a curve evaluator, both mapped by `to_px`.
    pub fn new<P: Copy>(
        polygon: &[P],
        eval: impl Fn(f64) -> P,
        to_px: impl Fn(P) -> DVec2,
        u: f64,
        colours: [Linear; 2],
    ) -> Self {
        Self {
            polygon: polygon.iter().map(|p| to_px(*p)).collect(),
            samples: (0..=CURVE_SEGMENTS)
                .map(|i| to_px(eval(i as f64 / CURVE_SEGMENTS as f64)))
                .collect(),
            u,
            colours,
        }
    }
}

/// The 2-D curves as panel curves through `world_to_pixel`.
pub fn plane_panel_curves(curves: &[CurveSpec], world_to_pixel: DAffine2) -> Vec<PanelCurve> {
    curves
        .iter()
        .map(|c| {
            let to_px = |p: DVec2| world_to_pixel.transform_point2(p);
            PanelCurve::new(
                &c.curve.points(),
                |t| c.curve.eval(t),
                to_px,
                c.u,
                c.colours,
            )
        })
        .collect()
}

/// The space curves projected by `camera` onto a `w` x `h` panel (points behind the camera are
/// not drawn).
pub fn space_panel_curves(
    curves: &[SpaceCurveSpec],
    camera: &Camera,
    w: u32,
    h: u32,
) -> Vec<PanelCurve> {
    let projection = camera.projection(w, h);
    let to_px = |p: DVec3| projection.project(p).unwrap_or(DVec2::splat(f64::NAN));
    curves
        .iter()
        .map(|c| PanelCurve::new(c.curve.points(), |t| c.curve.eval(t), to_px, c.u, c.colours))
        .collect()
}

/// Draws the curves and their control polygons into a `w` x `h` panel through `world_to_pixel`.
/// Polygons and control points are drawn in `neutral`; each curve in its maps' colours: the
/// part for t in [0, u] (the image of w1) in the first, the rest in the second.
pub fn curves_panel(
    curves: &[CurveSpec],
    neutral: Linear,
    world_to_pixel: DAffine2,
    w: u32,
    h: u32,
) -> Canvas {
    draw_panel(&plane_panel_curves(curves, world_to_pixel), neutral, w, h)
}

/// Draws panel curves (already in pixels) into a `w` x `h` panel, as [`curves_panel`] does.
pub fn draw_panel(curves: &[PanelCurve], neutral: Linear, w: u32, h: u32) -> Canvas {
    let mut canvas = Canvas::new(w, h);
    let pen = |c: Linear| c.map(|v| v as f32);
    canvas.pen = pen(neutral);
    for c in curves {
        for pair in c.polygon.windows(2) {
            canvas.line(pair[0], pair[1], 0.5, POLYGON_LEVEL);
        }
    }
    for c in curves {
        for (i, pair) in c.samples.windows(2).enumerate() {
            let n = (c.samples.len() - 1) as f64;
            // The segment's middle parameter says which map's image it belongs to.
            let half = usize::from((i as f64 + 0.5) / n >= c.u);
            canvas.pen = pen(c.colours[half]);
            canvas.line(pair[0], pair[1], 0.9, CURVE_LEVEL);
        }
    }
    canvas.pen = pen(neutral);
    for c in curves {
        for p in &c.polygon {
            canvas.disc(*p, 2.0, POINT_LEVEL);
        }
    }
    canvas
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_covers_its_pixels_and_not_others() {
        let mut c = Canvas::new(20, 10);
        c.line(DVec2::new(2.0, 5.0), DVec2::new(18.0, 5.0), 0.5, 1.0);
        // Pixel centres at y = 4.5 and 5.5 are half a pixel away: coverage 0.5.
        assert!((c.values[4 * 20 + 10] - 0.5).abs() < 1e-6);
        assert_eq!(c.values[20 + 10], 0.0);
        assert_eq!(c.values[4 * 20 + 19], 0.0);
    }

    #[test]
    fn panels_split_the_width() {
        assert_eq!(cloud_panel(Layout::SideBySide, 101, 50), (51, 50, 50));
        assert_eq!(cloud_panel(Layout::Cloud, 101, 50), (101, 50, 0));
    }

    #[test]
    fn curves_panel_draws_the_curve_brightest() {
        let curve = nimbus_geom::geom::QuadBezier::new(
            DVec2::new(-1.0, 0.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(1.0, 0.0),
        );
        let mut spec = CurveSpec::new("c", curve, 0.5, [1.0; 3]);
        spec.colours = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let view = crate::render::ViewWindow::from_centre_width(DVec2::new(0.0, 0.3), 2.4, 120, 60);
        let canvas = curves_panel(&[spec], [0.5; 3], view.world_to_pixel(120, 60), 120, 60);
        let at = |p: DVec2| {
            let q = view.world_to_pixel(120, 60).transform_point2(p);
            canvas.values[q.y as usize * 120 + q.x as usize]
        };
        assert!(at(curve.eval(0.3)) > 0.9);
        // The middle of the polygon's first side is off the curve: dimmer.
        let mid = 0.5 * (curve.p0 + curve.p1);
        assert!(at(mid) > 0.1 && at(mid) < 0.5);
        // Each half of the curve in its map's colour, the polygon in the neutral colour.
        let colour_at = |p: DVec2| {
            let q = view.world_to_pixel(120, 60).transform_point2(p);
            canvas.colours[q.y as usize * 120 + q.x as usize]
        };
        assert_eq!(colour_at(curve.eval(0.2)), [1.0, 0.0, 0.0]);
        assert_eq!(colour_at(curve.eval(0.8)), [0.0, 0.0, 1.0]);
        assert_eq!(colour_at(mid), [0.5; 3]);
    }
}
