//! Views and the orthographic camera: named views and azimuth/elevation relative to an "up"
//! axis, the camera basis, and framing the mesh in the image.

use std::fmt;
use std::str::FromStr;

use glam::Vec3;

/// A world axis with a sign, used as "up" for the views.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpAxis {
    /// +x
    PosX,
    /// −x
    NegX,
    /// +y
    PosY,
    /// −y
    NegY,
    /// +z
    PosZ,
    /// −z
    NegZ,
}

impl UpAxis {
    /// The axis as a unit vector.
    pub fn vector(self) -> Vec3 {
        match self {
            UpAxis::PosX => Vec3::X,
            UpAxis::NegX => Vec3::NEG_X,
            UpAxis::PosY => Vec3::Y,
            UpAxis::NegY => Vec3::NEG_Y,
            UpAxis::PosZ => Vec3::Z,
            UpAxis::NegZ => Vec3::NEG_Z,
        }
    }

    /// A right-handed frame (e1, e2, up): e1 is the next axis after up's in x→y→z→x order, so
    /// `-z` up is the 180° turn about x that puts an upside-down scan the right way up.
    pub fn frame(self) -> [Vec3; 3] {
        let up = self.vector();
        let e1 = match self {
            UpAxis::PosZ | UpAxis::NegZ => Vec3::X,
            UpAxis::PosX | UpAxis::NegX => Vec3::Y,
            UpAxis::PosY | UpAxis::NegY => Vec3::Z,
        };
        [e1, up.cross(e1), up]
    }
}

/// Why a view or an up axis written as text was not understood (the command line's `--views`
/// and `--up`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ViewParseError {
    /// Not one of the six axes.
    #[error("unknown axis {0:?}: expected x, y, z, -x, -y or -z")]
    UnknownAxis(String),
    /// Not a named view nor `AZIMUTH:ELEVATION`.
    #[error(
        "unknown view {0:?}: expected top, bottom, front, back, left, right, iso or \
         AZIMUTH:ELEVATION in degrees"
    )]
    UnknownView(String),
    /// An elevation outside -90..=90.
    #[error("view {0:?}: elevation must be within -90..=90")]
    Elevation(String),
    /// An azimuth that is not a finite number.
    #[error("view {0:?}: azimuth must be a finite number of degrees")]
    Azimuth(String),
}

impl FromStr for UpAxis {
    type Err = ViewParseError;

    fn from_str(s: &str) -> Result<Self, ViewParseError> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "x" | "+x" => UpAxis::PosX,
            "-x" => UpAxis::NegX,
            "y" | "+y" => UpAxis::PosY,
            "-y" => UpAxis::NegY,
            "z" | "+z" => UpAxis::PosZ,
            "-z" => UpAxis::NegZ,
            _ => return Err(ViewParseError::UnknownAxis(s.to_string())),
        })
    }
}

impl fmt::Display for UpAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            UpAxis::PosX => "+x",
            UpAxis::NegX => "-x",
            UpAxis::PosY => "+y",
            UpAxis::NegY => "-y",
            UpAxis::PosZ => "+z",
            UpAxis::NegZ => "-z",
        })
    }
}

/// Where the camera looks from, relative to the up frame (e1, e2, up).
///
/// Azimuth 0° looks from −e2 (the front), 90° from +e1 (the right); elevation 90° looks
/// straight down from above (the top).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Degrees around the up axis.
    pub azimuth: f32,
    /// Degrees above the horizontal plane, −90..=90.
    pub elevation: f32,
}

impl View {
    /// Looking down along −up.
    pub const TOP: View = View {
        azimuth: 0.0,
        elevation: 90.0,
    };
    /// Looking up along +up.
    pub const BOTTOM: View = View {
        azimuth: 0.0,
        elevation: -90.0,
    };
    /// From −e2.
    pub const FRONT: View = View {
        azimuth: 0.0,
        elevation: 0.0,
    };
    /// From +e2.
    pub const BACK: View = View {
        azimuth: 180.0,
        elevation: 0.0,
    };
    /// From −e1.
    pub const LEFT: View = View {
        azimuth: 270.0,
        elevation: 0.0,
    };
    /// From +e1.
    pub const RIGHT: View = View {
        azimuth: 90.0,
        elevation: 0.0,
    };
    /// The isometric corner view (front right, above).
    pub const ISO: View = View {
        azimuth: 45.0,
        elevation: 35.264_39,
    };

    /// The unit vector from the target towards the camera, in world coordinates.
    pub fn eye_direction(&self, up: UpAxis) -> Vec3 {
        let [e1, e2, e3] = up.frame();
        let (az, el) = (self.azimuth.to_radians(), self.elevation.to_radians());
        (e1 * az.sin() * el.cos() - e2 * az.cos() * el.cos() + e3 * el.sin()).normalize()
    }

    /// The camera basis (right, screen up, forward into the scene).
    pub fn basis(&self, up: UpAxis) -> [Vec3; 3] {
        let [_, e2, e3] = up.frame();
        let eye = self.eye_direction(up);
        let forward = -eye;
        // Looking along the up axis, screen-up is e2 (from above) or −e2 (from below), so the
        // top view shows e1 to the right and e2 upwards.
        let reference = if eye.dot(e3).abs() > 0.999 {
            e2 * eye.dot(e3).signum()
        } else {
            e3
        };
        let right = forward.cross(reference).normalize();
        let screen_up = right.cross(forward);
        [right, screen_up, forward]
    }
}

impl FromStr for View {
    type Err = ViewParseError;

    /// `top`, `bottom`, `front`, `back`, `left`, `right`, `iso`, or `AZ:EL` in degrees.
    fn from_str(s: &str) -> Result<Self, ViewParseError> {
        let s = s.trim();
        Ok(match s.to_ascii_lowercase().as_str() {
            "top" => View::TOP,
            "bottom" => View::BOTTOM,
            "front" => View::FRONT,
            "back" => View::BACK,
            "left" => View::LEFT,
            "right" => View::RIGHT,
            "iso" => View::ISO,
            _ => {
                let bad = || ViewParseError::UnknownView(s.to_string());
                let (a, e) = s.split_once(':').ok_or_else(bad)?;
                let azimuth: f64 = a.trim().parse().map_err(|_| bad())?;
                let elevation: f64 = e.trim().parse().map_err(|_| bad())?;
                if !azimuth.is_finite() {
                    return Err(ViewParseError::Azimuth(s.to_string()));
                }
                if !(-90.0..=90.0).contains(&elevation) {
                    return Err(ViewParseError::Elevation(s.to_string()));
                }
                // Any azimuth is a turn; past a full one it is taken modulo 360 in f64, so
                // 1e39 (beyond f32) and 1e20 (beyond its precision) keep an angle.
                let azimuth = if azimuth.abs() > 360.0 {
                    azimuth.rem_euclid(360.0)
                } else {
                    azimuth
                };
                View {
                    azimuth: azimuth as f32,
                    elevation: elevation as f32,
                }
            }
        })
    }
}

/// How the mesh is fitted into the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Framing {
    /// Fit the mesh's projection for this view (static images).
    #[default]
    Tight,
    /// Fit the bounding sphere, so the scale stays the same for every view (turntables).
    Sphere,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_views_and_axes_say_what_is_accepted() {
        let err = |s: &str| s.parse::<View>().unwrap_err().to_string();
        assert_eq!(
            err("sideways"),
            "unknown view \"sideways\": expected top, bottom, front, back, left, right, iso or \
             AZIMUTH:ELEVATION in degrees"
        );
        assert_eq!(
            err("30:95"),
            "view \"30:95\": elevation must be within -90..=90"
        );
        assert_eq!(
            "inf:89".parse::<View>().unwrap_err().to_string(),
            "view \"inf:89\": azimuth must be a finite number of degrees"
        );
        // A huge azimuth is a turn like any other (it was refused as a bad elevation).
        let huge = "1e308:89".parse::<View>().unwrap();
        assert!((0.0..360.0).contains(&huge.azimuth) && huge.elevation == 89.0);
        assert_eq!(
            "1e400:0".parse::<View>().unwrap_err().to_string(),
            "view \"1e400:0\": azimuth must be a finite number of degrees"
        );
        assert_eq!("-90:10".parse::<View>().unwrap().azimuth, -90.0);
        assert_eq!("720.5:10".parse::<View>().unwrap().azimuth, 0.5);
        assert!("1e39:10".parse::<View>().unwrap().azimuth.is_finite());
        assert_eq!(
            "w".parse::<UpAxis>().unwrap_err().to_string(),
            "unknown axis \"w\": expected x, y, z, -x, -y or -z"
        );
        assert_eq!(
            "45:-30".parse::<View>().unwrap(),
            View {
                azimuth: 45.0,
                elevation: -30.0
            }
        );
    }

    #[test]
    fn named_views_look_along_the_axes() {
        let up = UpAxis::PosZ;
        let close = |a: Vec3, b: Vec3| (a - b).length() < 1e-5;
        assert!(close(View::TOP.eye_direction(up), Vec3::Z));
        assert!(close(View::FRONT.eye_direction(up), Vec3::NEG_Y));
        assert!(close(View::RIGHT.eye_direction(up), Vec3::X));
        // Top view: x to the right, y up on screen.
        let [r, u, f] = View::TOP.basis(up);
        assert!(close(r, Vec3::X) && close(u, Vec3::Y) && close(f, Vec3::NEG_Z));
        // Upside down: top looks from −z.
        assert!(close(View::TOP.eye_direction(UpAxis::NegZ), Vec3::NEG_Z));
        for up in ["x", "-x", "y", "-y", "z", "-z"] {
            let [e1, e2, e3] = up.parse::<UpAxis>().unwrap().frame();
            assert!(close(e1.cross(e2), e3), "{up}: frame must be right-handed");
        }
    }

    #[test]
    fn views_parse() {
        assert_eq!("iso".parse::<View>().unwrap(), View::ISO);
        assert_eq!(
            "30:-10".parse::<View>().unwrap(),
            View {
                azimuth: 30.0,
                elevation: -10.0
            }
        );
        assert!("sideways".parse::<View>().is_err());
        assert!("0:95".parse::<View>().is_err());
    }
}
