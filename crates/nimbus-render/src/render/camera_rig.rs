//! A 3-D scene's camera over time: keyframed fields, a revolution of the azimuth, and fog.

use super::Fog;
use nimbus_geom::geom::camera::Camera;
use nimbus_geom::timeline::ValueTrack;

/// A camera over time: its keyframed fields (target x, y, z, azimuth, elevation, distance, fov,
/// width, fog), a revolution of the azimuth, and the depth at which fog starts.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraRig {
    /// The nine fields over time.
    pub keys: ValueTrack,
    /// Seconds per turn of the azimuth, if it turns.
    pub revolution: Option<f64>,
    /// How far in front of the target (world units) fog starts: the attractor's radius, so
    /// its nearest points have full weight.
    pub fog_start: f64,
}

/// A fog halving distance at or above this is off (a keyframe without fog interpolates from it).
pub const FOG_OFF: f64 = 1e12;

impl CameraRig {
    /// The camera and its fog at time `t`. Fields a smooth spline carries out of range are
    /// clamped (elevation to [-90, 90], fov to [0, 178.9], distance and width above zero).
    pub fn camera_at(&self, t: f64) -> (Camera, Option<Fog>) {
        let v = self.keys.sample(t);
        let turn = self.revolution.map_or(0.0, |r| 360.0 * t / r);
        let camera = Camera {
            target: glam::DVec3::new(v[0], v[1], v[2]),
            azimuth: v[3] + turn,
            elevation: v[4].clamp(-90.0, 90.0),
            distance: v[5].max(1e-9),
            fov: v[6].clamp(0.0, 178.9),
            width: v[7].max(1e-9),
        };
        let fog = (v[8] < FOG_OFF).then(|| Fog {
            // Depth is measured from the eye (perspective) or the target's plane (orthographic).
            reference: if camera.is_orthographic() {
                -self.fog_start
            } else {
                camera.distance - self.fog_start
            },
            halving: v[8].max(1e-9),
        });
        (camera, fog)
    }
}
