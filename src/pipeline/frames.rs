//! A frame's geometry from the scene: the curves at its time, their pooled and
//! convergence-checked IFS, and the world window fixed over the whole animation.

use glam::DVec2;

use crate::geom::{Culprit, CurveSpec, GeomError, Ifs, QuadBezier};
use crate::render::{ViewWindow, cloud_panel};
use crate::scene::{Scene, ViewSpec};
use crate::style::Layout;

use super::warnings::{Warning, WarningKind};

/// A frame's geometry: the curves at its time, their pooled and convergence-checked IFS, and
/// the warnings about them.
#[derive(Debug, Clone)]
pub struct FrameGeometry {
    /// The curves, in pool order.
    pub curves: Vec<CurveSpec>,
    /// Their pooled IFS.
    pub ifs: Ifs,
    /// Clamped u values and least-squares maps.
    pub warnings: Vec<Warning>,
}

/// The curves at time `t`, with warnings for clamped u values.
pub fn curves_at(scene: &Scene, t: f64) -> (Vec<CurveSpec>, Vec<Warning>) {
    let mut warnings = Vec::new();
    let curves = scene
        .curves()
        .iter()
        .map(|c| {
            let s = c.track.sample(t);
            if s.u_clamped {
                warnings.push(Warning {
                    curve: c.name.clone(),
                    time: t,
                    kind: WarningKind::UClamped { u: s.state.u },
                });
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
pub fn frame_ifs(scene: &Scene, i: usize) -> Result<FrameGeometry, GeomError> {
    let time = scene.frame_time(i);
    let at = |e: GeomError| GeomError::AtFrame {
        frame: i,
        time,
        source: Box::new(e),
    };
    let (curves, mut warnings) = curves_at(scene, time);
    let ifs = Ifs::pool(&curves).map_err(at)?;
    ifs.check_convergence().map_err(at)?;
    warnings.extend(ifs.warnings().into_iter().map(|(curve, fit)| Warning {
        curve,
        time,
        kind: WarningKind::LeastSquares(fit),
    }));
    Ok(FrameGeometry {
        curves,
        ifs,
        warnings,
    })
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
    match scene.view() {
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
                let FrameGeometry { curves, ifs, .. } = frame_ifs(scene, i)?;
                for p in ifs.sample_points(4000, scene.render().seed) {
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

/// A frame whose pooled IFS diverges, as a scene diagnostic like every other: the file, a span
/// at the name of the first curve it blames (by curve index, from the scene's span index), and
/// the blamed curves as help. Other errors, or a scene with no source document (assembled in
/// code), pass through unchanged.
pub fn locate_divergence(scene: &Scene, err: GeomError) -> crate::Error {
    let GeomError::AtFrame { source, .. } = &err else {
        return err.into();
    };
    let GeomError::Divergent { culprits, .. } = source.as_ref() else {
        return err.into();
    };
    let Some(document) = scene.source() else {
        return err.into();
    };
    // Each blamed curve once (both its maps may be blamed), in the order blamed.
    let mut blamed: Vec<&Culprit> = Vec::new();
    for c in culprits {
        if !blamed.iter().any(|b| b.curve == c.curve) {
            blamed.push(c);
        }
    }
    let Some(span) = blamed
        .iter()
        .find_map(|c| document.spans().curve_name(c.curve))
    else {
        return err.into();
    };
    let names: Vec<String> = blamed.iter().map(|c| format!("'{}'", c.name)).collect();
    let help = format!("the curves blamed: {}", names.join(", "));
    crate::scene::SceneError::new(
        scene.path(),
        document.text().clone(),
        Some(span),
        err.to_string(),
    )
    .with_help(Some(help))
    .into()
}
