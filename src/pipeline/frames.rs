//! A frame's geometry from the scene: the curves at its time, their pooled and
//! convergence-checked IFS, and the world window fixed over the whole animation.

use glam::DVec2;

use crate::geom::{CurveSpec, GeomError, Ifs, QuadBezier};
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
/// at the name of the first curve it blames, and the blamed curves as help. Other errors, or a
/// scene file that can no longer be read, pass through unchanged.
pub fn locate_divergence(scene: &Scene, err: GeomError) -> crate::Error {
    let GeomError::AtFrame { source, .. } = &err else {
        return err.into();
    };
    let GeomError::Divergent { culprits, .. } = source.as_ref() else {
        return err.into();
    };
    let Ok(text) =
        crate::files::read_input_text(scene.path(), crate::files::MAX_SCENE_BYTES, "scene")
    else {
        return err.into();
    };
    let mut names: Vec<&str> = Vec::new();
    for name in culprits.iter().filter_map(|c| c.split('\'').nth(1)) {
        if !names.contains(&name) {
            names.push(name);
        }
    }
    let Some(span) = names.iter().find_map(|n| curve_name_span(&text, n)) else {
        return err.into();
    };
    let blamed: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    let help = format!("the curves blamed: {}", blamed.join(", "));
    crate::scene::SceneError::new(scene.path(), text.into(), Some(span), err.to_string())
        .with_help(Some(help))
        .into()
}

/// The span of `"NAME"` where it is given as a curve's `name` (RON `name: "c"`, TOML
/// `name = "c"`).
fn curve_name_span(text: &str, name: &str) -> Option<std::ops::Range<usize>> {
    let quoted = format!("\"{name}\"");
    text.match_indices(&quoted).find_map(|(i, _)| {
        let before = text[..i].trim_end();
        let key = before
            .strip_suffix(':')
            .or_else(|| before.strip_suffix('='))?;
        key.trim_end()
            .ends_with("name")
            .then_some(i..i + quoted.len())
    })
}
