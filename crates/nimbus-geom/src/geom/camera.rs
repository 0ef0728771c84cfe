//! The camera of 3-D clouds: where it looks from (target, azimuth, elevation, distance), how it
//! projects (perspective with a field of view, or orthographic with a width in world units), and
//! the projective map from world coordinates to pixels that the chaos game conjugates its maps
//! with.
//!
//! Conventions (those of `nimbus view`'s `AZIMUTH:ELEVATION`, docs/mesh.md, with up = +z): the
//! camera sits at target + distance * (sin az cos el, -cos az cos el, sin el), so azimuth 0 looks
//! from -y (the front) and 90 from +x; elevation 90 looks straight down. Screen right is
//! (cos az, sin az, 0) and screen up is right x forward, which is continuous in both angles: at
//! elevation 90 with azimuth 0 the view is face-on to the x-y plane with x to the right and y up
//! (exactly `nimbus view`'s `top`), and a turning azimuth seen from straight above spins the
//! image instead of jumping. Pixels: (0, 0) is the top-left corner of the image, y grows
//! downwards, the target projects to the image centre.

use glam::{DAffine3, DMat3, DVec2, DVec3};

/// A camera looking at `target`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The point at the image centre.
    pub target: DVec3,
    /// Degrees around +z; 0 looks from -y.
    pub azimuth: f64,
    /// Degrees above the x-y plane, in [-90, 90].
    pub elevation: f64,
    /// Distance from the target to the eye (> 0).
    pub distance: f64,
    /// Horizontal field of view in degrees, in [0, 179); 0 is orthographic.
    pub fov: f64,
    /// Orthographic only: world units across the image width (> 0).
    pub width: f64,
}

/// The world-to-pixel projection of a camera for one raster size, as a single affine map to
/// homogeneous pixel coordinates (X, Y, Z): the pixel is (X / Z, Y / Z) for a perspective
/// camera, (X, Y) for an orthographic one; Z is the depth along the view direction either way
/// (from the eye, or from the target's plane for an orthographic camera).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// World to homogeneous pixel coordinates.
    to_clip: DAffine3,
    /// Whether pixels divide by Z.
    perspective: bool,
    /// Nearest depth drawn (perspective: points behind it are dropped).
    near: f64,
}

impl Projection {
    /// World to homogeneous pixel coordinates.
    #[must_use]
    pub fn to_clip(&self) -> DAffine3 {
        self.to_clip
    }

    /// Whether pixels divide by Z.
    #[must_use]
    pub fn perspective(&self) -> bool {
        self.perspective
    }

    /// Nearest depth drawn (perspective: points behind it are dropped).
    #[must_use]
    pub fn near(&self) -> f64 {
        self.near
    }
}

impl Camera {
    /// The unit vector from the target towards the eye.
    pub fn eye_direction(&self) -> DVec3 {
        let (az, el) = (self.azimuth.to_radians(), self.elevation.to_radians());
        DVec3::new(az.sin() * el.cos(), -az.cos() * el.cos(), el.sin())
    }

    /// The eye position.
    pub fn eye(&self) -> DVec3 {
        self.target + self.distance * self.eye_direction()
    }

    /// The camera basis: screen right, screen up, forward (into the scene).
    pub fn basis(&self) -> [DVec3; 3] {
        let az = self.azimuth.to_radians();
        let forward = -self.eye_direction();
        let right = DVec3::new(az.cos(), az.sin(), 0.0);
        [right, right.cross(forward), forward]
    }

    /// Whether the camera is orthographic (fov 0).
    pub fn is_orthographic(&self) -> bool {
        self.fov == 0.0
    }

    /// The projection onto a `w` x `h` pixel raster.
    pub fn projection(&self, w: u32, h: u32) -> Projection {
        let [right, up, forward] = self.basis();
        let (cx, cy) = (0.5 * f64::from(w), 0.5 * f64::from(h));
        // Rows of the linear part in camera coordinates, applied to (p - origin).
        let (origin, sx, perspective) = if self.is_orthographic() {
            (self.target, f64::from(w) / self.width, false)
        } else {
            let focal = cx / (0.5 * self.fov.to_radians()).tan();
            (self.eye(), focal, true)
        };
        let rows = if perspective {
            // X = f (q . right) + cx (q . forward), Y = -f (q . up) + cy (q . forward), Z = q . forward.
            [sx * right + cx * forward, -sx * up + cy * forward, forward]
        } else {
            [sx * right, -sx * up, forward]
        };
        let lin = DMat3::from_cols(rows[0], rows[1], rows[2]).transpose();
        let offset = if perspective {
            DVec3::ZERO
        } else {
            DVec3::new(cx, cy, 0.0)
        };
        Projection {
            to_clip: DAffine3::from_mat3_translation(lin, offset - lin * origin),
            perspective,
            near: if perspective {
                1e-6 * self.distance
            } else {
                f64::NEG_INFINITY
            },
        }
    }
}

impl Projection {
    /// The pixel of a world point, or `None` behind the near plane.
    pub fn project(&self, p: DVec3) -> Option<DVec2> {
        let c = self.to_clip.transform_point3(p);
        if !self.perspective {
            return Some(DVec2::new(c.x, c.y));
        }
        (c.z > self.near).then(|| DVec2::new(c.x / c.z, c.y / c.z))
    }

    /// The depth of a world point along the view direction.
    pub fn depth(&self, p: DVec3) -> f64 {
        self.to_clip.transform_point3(p).z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec2, b: DVec2) -> bool {
        a.distance(b) < 1e-9
    }

    #[test]
    fn face_on_orthographic_camera_is_the_2d_view() {
        // Looking straight down at (1, 2, 0), 20 world units across 200 pixels.
        let cam = Camera {
            target: DVec3::new(1.0, 2.0, 0.0),
            azimuth: 0.0,
            elevation: 90.0,
            distance: 10.0,
            fov: 0.0,
            width: 20.0,
        };
        let p = cam.projection(200, 100);
        assert!(close(
            p.project(DVec3::new(1.0, 2.0, 0.0)).unwrap(),
            DVec2::new(100.0, 50.0)
        ));
        // x to the right, y up (pixel y down), z ignored.
        assert!(close(
            p.project(DVec3::new(3.0, 2.0, 5.0)).unwrap(),
            DVec2::new(120.0, 50.0)
        ));
        assert!(close(
            p.project(DVec3::new(1.0, 4.0, -3.0)).unwrap(),
            DVec2::new(100.0, 30.0)
        ));
        // The top-left corner of the window is (-9, 7).
        assert!(close(
            p.project(DVec3::new(-9.0, 7.0, 0.0)).unwrap(),
            DVec2::ZERO
        ));
        assert!((p.depth(DVec3::new(0.0, 0.0, -4.0)) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn front_perspective_camera_projects_known_points() {
        // From -y at distance 10, fov 90: the focal length is half the width (100 px).
        let cam = Camera {
            target: DVec3::ZERO,
            azimuth: 0.0,
            elevation: 0.0,
            distance: 10.0,
            fov: 90.0,
            width: 1.0,
        };
        let p = cam.projection(200, 100);
        assert!((cam.eye() - DVec3::new(0.0, -10.0, 0.0)).length() < 1e-12);
        assert!(close(
            p.project(DVec3::ZERO).unwrap(),
            DVec2::new(100.0, 50.0)
        ));
        // x = 5 at depth 10 lands f * 5 / 10 = 50 px right of the centre; z = 2 is 20 px up.
        assert!(close(
            p.project(DVec3::new(5.0, 0.0, 2.0)).unwrap(),
            DVec2::new(150.0, 30.0)
        ));
        // Twice as far away, half the offset.
        assert!(close(
            p.project(DVec3::new(5.0, 10.0, 0.0)).unwrap(),
            DVec2::new(125.0, 50.0)
        ));
        // Behind the eye: dropped.
        assert!(p.project(DVec3::new(0.0, -20.0, 0.0)).is_none());
    }

    #[test]
    fn azimuth_90_looks_from_plus_x() {
        let cam = Camera {
            target: DVec3::ZERO,
            azimuth: 90.0,
            elevation: 0.0,
            distance: 4.0,
            fov: 0.0,
            width: 8.0,
        };
        let [right, up, forward] = cam.basis();
        assert!((forward - DVec3::NEG_X).length() < 1e-12);
        assert!((right - DVec3::Y).length() < 1e-12);
        assert!((up - DVec3::Z).length() < 1e-12);
        let p = cam.projection(80, 80);
        assert!(close(
            p.project(DVec3::new(0.0, 2.0, 1.0)).unwrap(),
            DVec2::new(60.0, 30.0)
        ));
    }

    #[test]
    fn basis_is_right_handed_and_continuous_through_the_pole() {
        for el in [-90.0, -30.0, 0.0, 45.0, 89.999, 90.0] {
            for az in [0.0, 37.0, 180.0, 300.0] {
                let cam = Camera {
                    target: DVec3::ZERO,
                    azimuth: az,
                    elevation: el,
                    distance: 1.0,
                    fov: 30.0,
                    width: 1.0,
                };
                let [r, u, f] = cam.basis();
                assert!((r.cross(u) - (-f)).length() < 1e-9, "az {az} el {el}");
                assert!((r.length() - 1.0).abs() < 1e-12 && (u.length() - 1.0).abs() < 1e-9);
            }
        }
    }
}
