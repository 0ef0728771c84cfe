//! A frame's geometry from the scene: the curves at its time, their pooled and
//! convergence-checked IFS, and the world window fixed over the whole animation.

use glam::DVec2;

use crate::geom::{CurveSpec, GeomError, Ifs, QuadBezier};
use crate::render::{ViewWindow, cloud_panel};
use crate::scene::{Scene, ViewSpec};
use crate::style::Layout;

/// The curves at time `t`, with warnings for clamped u values.
pub fn curves_at(scene: &Scene, t: f64) -> (Vec<CurveSpec>, Vec<String>) {
    let mut warnings = Vec::new();
    let curves = scene
        .curves
        .iter()
        .map(|c| {
            let s = c.track.sample(t);
            if s.u_clamped {
                warnings.push(format!(
                    "curve '{}' at t = {t:.3} s: the smooth spline carries u out of (0, 1); \
                     clamped to {:.3}",
                    c.name, s.state.u
                ));
            }
            let [p0, p1, p2, _] = s.state.points.map(|p| p.truncate());
            CurveSpec {
                name: c.name.clone(),
                curve: QuadBezier::new(p0, p1, p2),
                u: s.state.u,
                weight: c.weight,
                colours: s.state.colours,
                blend: c.blend,
            }
        })
        .collect();
    (curves, warnings)
}

/// The curves and their pooled, convergence-checked IFS at frame `i`, with warnings.
///
/// # Errors
/// [`GeomError::AtFrame`] naming the frame and its time when the IFS cannot be built or
/// diverges.
pub fn frame_ifs(scene: &Scene, i: usize) -> Result<(Vec<CurveSpec>, Ifs, Vec<String>), GeomError> {
    let time = scene.frame_time(i);
    let at = |e: GeomError| GeomError::AtFrame {
        frame: i,
        time,
        source: Box::new(e),
    };
    let (curves, mut warnings) = curves_at(scene, time);
    let ifs = Ifs::pool(&curves).map_err(at)?;
    ifs.check_convergence().map_err(at)?;
    warnings.extend(
        ifs.warnings()
            .into_iter()
            .map(|w| format!("t = {time:.3} s: {w}")),
    );
    Ok((curves, ifs, warnings))
}

/// The world window for a `width` x `height` image in `layout`, fixed over the
/// whole animation. `Auto` samples the attractor of up to 64 frames spread over the
/// animation (and, side by side, the control polygons too, which the curves panel draws).
///
/// # Errors
/// As [`frame_ifs`] for the sampled frames.
pub fn resolve_view(
    scene: &Scene,
    width: u32,
    height: u32,
    layout: Layout,
) -> Result<ViewWindow, GeomError> {
    let (pw, ph, _) = cloud_panel(layout, width, height);
    let (pw, ph) = (pw.max(1), ph.max(1));
    match scene.view {
        ViewSpec::Window { centre, width } => {
            Ok(ViewWindow::from_centre_width(centre, width, pw, ph))
        }
        ViewSpec::Bounds { min, max } => Ok(ViewWindow::fit(min, max, 0.0, pw, ph)),
        ViewSpec::Auto { margin } => {
            let n = scene.frame_count();
            let picks = n.min(64);
            let mut lo = DVec2::splat(f64::INFINITY);
            let mut hi = DVec2::splat(f64::NEG_INFINITY);
            for j in 0..picks {
                let i = if picks == 1 {
                    0
                } else {
                    j * (n - 1) / (picks - 1)
                };
                let (curves, ifs, _) = frame_ifs(scene, i)?;
                for p in ifs.sample_points(4000, scene.render.seed) {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                if layout == Layout::SideBySide {
                    for c in &curves {
                        for p in c.curve.points() {
                            lo = lo.min(p);
                            hi = hi.max(p);
                        }
                    }
                }
            }
            if !(lo.is_finite() && hi.is_finite()) {
                lo = DVec2::splat(-1.0);
                hi = DVec2::splat(1.0);
            }
            Ok(ViewWindow::fit(lo, hi, margin, pw, ph))
        }
    }
}
