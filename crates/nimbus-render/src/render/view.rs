//! The world-space view window and its mapping to pixels (y up in the world, down in the image).

use glam::{DAffine2, DMat2, DVec2};

/// An axis-aligned window of the world plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewWindow {
    /// Lower-left corner.
    pub min: DVec2,
    /// Upper-right corner.
    pub max: DVec2,
}

impl ViewWindow {
    /// A window centred on `centre`, `width` wide, whose height follows the pixel aspect ratio.
    pub fn from_centre_width(centre: DVec2, width: f64, pixels_w: u32, pixels_h: u32) -> Self {
        let height = width * f64::from(pixels_h) / f64::from(pixels_w);
        let half = DVec2::new(width, height) * 0.5;
        Self {
            min: centre - half,
            max: centre + half,
        }
    }

    /// The smallest window with the pixel aspect ratio that contains `[lo, hi]` grown by `margin`
    /// (a fraction of the larger side on each side), centred on the box.
    pub fn fit(lo: DVec2, hi: DVec2, margin: f64, pixels_w: u32, pixels_h: u32) -> Self {
        let centre = 0.5 * (lo + hi);
        // A flat axis (a stratus) gets a size relative to the other one, not an absolute floor
        // that would dwarf a cloud smaller than the floor.
        let extent = (hi - lo).max_element();
        let floor = if extent > 0.0 {
            extent * 1e-3
        } else {
            1e-9 * centre.abs().max_element().max(1.0)
        };
        let mut size = (hi - lo).max(DVec2::splat(floor));
        let aspect = f64::from(pixels_w) / f64::from(pixels_h);
        if size.x / size.y < aspect {
            size.x = size.y * aspect;
        } else {
            size.y = size.x / aspect;
        }
        let grow = 1.0 + 2.0 * margin;
        Self::from_centre_width(centre, size.x * grow, pixels_w, pixels_h)
    }

    /// Width and height in world units.
    pub fn size(&self) -> DVec2 {
        self.max - self.min
    }

    /// Whether the window is finite and has positive area.
    pub fn is_valid(&self) -> bool {
        self.min.is_finite()
            && self.max.is_finite()
            && self.max.x > self.min.x
            && self.max.y > self.min.y
    }

    /// The affine map from world coordinates to pixel coordinates of a `w` x `h` raster: the
    /// window's top-left corner goes to (0, 0), its bottom-right to (w, h).
    pub fn world_to_pixel(&self, w: u32, h: u32) -> DAffine2 {
        let size = self.size();
        let sx = f64::from(w) / size.x;
        let sy = f64::from(h) / size.y;
        let m = DMat2::from_diagonal(DVec2::new(sx, -sy));
        DAffine2::from_mat2_translation(m, DVec2::new(-self.min.x * sx, self.max.y * sy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_map_to_raster_corners() {
        let v = ViewWindow::from_centre_width(DVec2::new(1.0, 2.0), 8.0, 200, 100);
        assert_eq!(v.size(), DVec2::new(8.0, 4.0));
        let t = v.world_to_pixel(200, 100);
        assert!(
            t.transform_point2(DVec2::new(-3.0, 4.0))
                .distance(DVec2::ZERO)
                < 1e-12
        );
        assert!(
            t.transform_point2(DVec2::new(5.0, 0.0))
                .distance(DVec2::new(200.0, 100.0))
                < 1e-12
        );
    }

    #[test]
    fn fit_keeps_aspect_and_contains_box() {
        let v = ViewWindow::fit(
            DVec2::new(-10.0, -4.0),
            DVec2::new(10.0, 1.0),
            0.05,
            100,
            100,
        );
        assert!((v.size().x - v.size().y).abs() < 1e-9);
        assert!(v.min.x < -10.0 && v.max.x > 10.0 && v.min.y < -4.0 && v.max.y > 1.0);
    }
}
