//! One frame of a 3-D scene: the camera at the frame's time (keyframes, revolution, fog), the
//! 3-D chaos game into the frame's histogram, and the curves projected for the curves panel.

use std::time::Instant;

use super::frame::{FrameSettings, FrameStats, check_memory, frame_warmup};
use super::layout::PanelCurve;
use super::{ChaosJob3, Fog, Histogram, Progress, cloud_panel, run_chaos3};
use crate::Result;
use crate::geom::camera::Camera;
use crate::geom::space::{Ifs3, SpaceCurveSpec};
use crate::timeline::ValueTrack;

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

/// The 3-D chaos game of one frame into its (supersampled) cloud-panel histogram, seen by
/// `camera`.
///
/// # Errors
/// [`crate::Error::Budget`] when the histograms exceed the budget, [`crate::Error::Interrupted`]
/// on cancellation.
pub fn chaos_pass3(
    ifs: &Ifs3,
    camera: &Camera,
    fog: Option<Fog>,
    s: &FrameSettings,
    frame: u64,
    progress: &dyn Progress,
) -> Result<(Histogram, FrameStats)> {
    check_memory(s)?;
    let ss = s.supersample.max(1);
    let (cw, ch, _) = cloud_panel(s.layout, s.width, s.height);
    let colour = !ifs.is_monochrome();
    let warmup = frame_warmup(s, ifs.lyapunov_exponent(), colour.then(|| ifs.min_blend()));
    let start = Instant::now();
    let job = ChaosJob3 {
        maps: ifs.maps(),
        probabilities: ifs.probabilities(),
        projection: camera.projection(cw * ss, ch * ss),
        fog,
        width: cw * ss,
        height: ch * ss,
        points: s.points,
        warmup,
        seed: s.seed,
        frame,
        threads: s.threads,
        colours: colour.then(|| ifs.colour_maps()),
    };
    let hist = run_chaos3(&job, progress)?;
    let stats = FrameStats {
        chaos: start.elapsed(),
        inside: hist.total(),
        warmup,
        ..FrameStats::default()
    };
    Ok((hist, stats))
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
    let to_px = |p: glam::DVec3| {
        projection
            .project(p)
            .unwrap_or(glam::DVec2::splat(f64::NAN))
    };
    curves
        .iter()
        .map(|c| PanelCurve::new(c.curve.points(), |t| c.curve.eval(t), to_px, c.u, c.colours))
        .collect()
}
