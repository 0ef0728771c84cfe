//! One frame of a 3-D scene: the camera at the frame's time (keyframes, revolution, fog), the
//! 3-D chaos game into the frame's histogram, and the curves projected for the curves panel.

use std::time::Instant;

use super::frame::{FrameSettings, FrameStats, check_memory, frame_warmup};
use super::layout::PanelCurve;
use super::{ChaosJob3, Fog, Histogram, Progress, cloud_panel, run_chaos3};
use crate::Result;
use crate::geom::camera::Camera;
use crate::geom::space::{Ifs3, SpaceCurveSpec};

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
