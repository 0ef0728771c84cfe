//! A frame's geometry from the scene, in either space: the curves at its time, their pooled and
//! convergence-checked IFS, and the world window fixed over the whole animation.

use glam::{DVec2, DVec3};

use crate::geom::space::{SpaceCurve, SpaceFit};
use crate::geom::{
    Culprit, CurveSpec, GeomError, Ifs, LeastSquaresFit, QuadBezier, Space, SplitCurve,
};
use crate::render::{ViewWindow, cloud_panel};
use crate::scene::{Scene, ViewSpec};
use crate::style::Layout;

use super::warnings::{Warning, WarningKind};

/// A frame's geometry: the curves at its time, their pooled and convergence-checked IFS, and
/// the warnings about them; quadratic Bézier curves of the plane by default, or space curves
/// (`FrameGeometry<SpaceCurve>`) for a 3-D scene.
#[derive(Debug, Clone)]
pub struct FrameGeometry<C: SceneCurve = QuadBezier> {
    /// The curves, in pool order.
    pub(crate) curves: Vec<CurveSpec<C>>,
    /// Their pooled IFS.
    pub(crate) ifs: Ifs<C::Space>,
    /// Clamped u values and maps that may not draw their curves.
    pub(crate) warnings: Vec<Warning>,
}

/// A curve of a scene's frame in one space: made from a curve track's control points at a time
/// (a 2-D scene's tracks keep z = 0 and no fourth point).
pub trait SceneCurve: SplitCurve {
    /// The curve with these control points (`cubic`: all four are used).
    fn from_points(points: [DVec3; 4], cubic: bool) -> Self;
    /// The control points, which the curves panel draws.
    fn control_points(&self) -> Vec<<Self::Space as Space>::Point>;
    /// The warning of a curve whose maps may not draw it.
    fn warning(fit: <Self::Space as Space>::Fit) -> WarningKind;
    /// The curve moved by the affine map `h` (a Bézier curve's image is the curve of its
    /// control points' images).
    fn moved(&self, h: &<Self::Space as Space>::Map) -> Self;
}

impl SceneCurve for QuadBezier {
    fn from_points(points: [DVec3; 4], _cubic: bool) -> Self {
        let [p0, p1, p2, _] = points.map(|p| p.truncate());
        QuadBezier::new(p0, p1, p2)
    }
    fn control_points(&self) -> Vec<DVec2> {
        self.points().to_vec()
    }
    fn warning(fit: LeastSquaresFit) -> WarningKind {
        WarningKind::LeastSquares(fit)
    }
    fn moved(&self, h: &glam::DAffine2) -> Self {
        let [a, b, c] = self.points().map(|p| h.transform_point2(p));
        QuadBezier::new(a, b, c)
    }
}

impl SceneCurve for SpaceCurve {
    fn from_points(p: [DVec3; 4], cubic: bool) -> Self {
        if cubic {
            SpaceCurve::Cubic(p)
        } else {
            SpaceCurve::Quadratic([p[0], p[1], p[2]])
        }
    }
    fn control_points(&self) -> Vec<DVec3> {
        self.points().to_vec()
    }
    fn warning(fit: SpaceFit) -> WarningKind {
        match fit {
            SpaceFit::Planar(fit) => WarningKind::LeastSquares(fit),
            SpaceFit::CoplanarCubic => WarningKind::CoplanarCubic,
            SpaceFit::NearlyFlat { condition } => WarningKind::NearlyFlat { condition },
        }
    }
    fn moved(&self, h: &glam::DAffine3) -> Self {
        match self {
            SpaceCurve::Cubic(p) => SpaceCurve::Cubic(p.map(|q| h.transform_point3(q))),
            SpaceCurve::Quadratic(p) => SpaceCurve::Quadratic(p.map(|q| h.transform_point3(q))),
        }
    }
}

/// The states of something keyframed (a camera, a light): `state` at t = 0 unless a keyframe
/// is there, then at each keyframe `fill` of the state before it and the fields the keyframe
/// sets (the others hold).
pub(super) fn keyframe_states<S: Copy, F>(
    mut state: S,
    keyframes: impl IntoIterator<Item = (f64, F, crate::timeline::Ease)>,
    fill: impl Fn(&S, &F) -> S,
) -> Vec<(f64, S, crate::timeline::Ease)> {
    let mut keys = Vec::new();
    for (time, fields, ease) in keyframes {
        if keys.is_empty() && time > 0.0 {
            keys.push((0.0, state, crate::timeline::Ease::Linear));
        }
        state = fill(&state, &fields);
        keys.push((time, state, ease));
    }
    if keys.is_empty() {
        keys.push((0.0, state, crate::timeline::Ease::Linear));
    }
    keys
}

/// The curves at time `t`, with warnings for clamped u values.
///
/// A curve with `scatter` is followed by its copies (named `name~1`, `name~2`, ...), and the
/// curve and its copies share its weight equally; [`curve_origins`] maps each back to its
/// scene curve.
pub fn curves_at<C: SceneCurve>(scene: &Scene, t: f64) -> (Vec<CurveSpec<C>>, Vec<Warning>) {
    let mut warnings = Vec::new();
    let mut curves = Vec::with_capacity(scene.curves().len());
    for c in scene.curves() {
        let s = c.track.sample(t);
        if s.u_clamped {
            warnings.push(Warning {
                curve: c.name.clone(),
                time: t,
                kind: WarningKind::UClamped { u: s.state.u },
            });
        }
        let copies = c.scatter.as_ref().map_or(0, |sc| sc.copies());
        let spec = |name: String, points| CurveSpec {
            name,
            curve: C::from_points(points, c.cubic),
            u: s.state.u,
            weight: c.weight / (copies + 1) as f64,
            colours: s.state.colours,
            blend: c.blend,
        };
        curves.push(spec(c.name.clone(), s.state.points));
        if let Some(sc) = &c.scatter {
            for k in 0..copies {
                let points = sc.copy_points(k, s.state.points, t);
                curves.push(spec(format!("{}~{}", c.name, k + 1), points));
            }
        }
    }
    (curves, warnings)
}

/// For each curve of [`curves_at`], the index of the scene curve it is (or is a scattered copy
/// of).
pub(super) fn curve_origins(scene: &Scene) -> Vec<usize> {
    scene
        .curves()
        .iter()
        .enumerate()
        .flat_map(|(i, c)| std::iter::repeat_n(i, 1 + c.scatter.as_ref().map_or(0, |s| s.copies())))
        .collect()
}

/// The curves and their pooled, convergence-checked IFS at frame `i`, with warnings, in the
/// space of `C` (`frame_ifs::<QuadBezier>` for a 2-D scene, `frame_ifs::<SpaceCurve>` for a
/// 3-D one).
///
/// # Errors
/// [`GeomError::AtFrame`] naming the frame and its time when the IFS cannot be built or
/// diverges.
pub fn frame_ifs<C: SceneCurve>(scene: &Scene, i: usize) -> Result<FrameGeometry<C>, GeomError> {
    let time = scene.frame_time(i);
    let at = |e: GeomError| GeomError::AtFrame {
        frame: i,
        time,
        source: Box::new(e),
    };
    let (mut curves, mut warnings) = curves_at::<C>(scene, time);
    let mut ifs = Ifs::pool(&curves).map_err(at)?;
    ifs.check_convergence()
        .map_err(|e| at(to_scene_curves(scene, e)))?;
    warnings.extend(ifs.warnings().into_iter().map(|(curve, fit)| Warning {
        curve,
        time,
        kind: C::warning(fit),
    }));
    // The wind leans the cloud: the IFS conjugated by its shear (whose attractor is the
    // sheared attractor), and the curves the panel draws sheared alike.
    let shear = scene.shear_at(time);
    if shear != 0.0 {
        let h = C::Space::shear(shear);
        ifs = ifs.conjugated(&h);
        for c in &mut curves {
            c.curve = c.curve.moved(&h);
        }
    }
    Ok(FrameGeometry {
        curves,
        ifs,
        warnings,
    })
}

/// A divergence blamed on pooled curves, blamed on the scene curves they come from (a
/// scattered copy is its curve's): its diagnostic points at a name the scene writes.
fn to_scene_curves(scene: &Scene, err: GeomError) -> GeomError {
    match err {
        GeomError::Divergent { exponent, culprits } => {
            let origins = curve_origins(scene);
            let culprits = culprits
                .into_iter()
                .map(|mut c| {
                    c.curve = origins.get(c.curve).copied().unwrap_or(c.curve);
                    c
                })
                .collect();
            GeomError::Divergent { exponent, culprits }
        }
        other => other,
    }
}

/// Attractor points of up to 64 frames spread over the animation (`per_frame` of each, from
/// the scene's seed), and in side-by-side layout the control points too, which the curves
/// panel draws: what a view window or a camera is fitted to, once for the whole animation.
///
/// # Errors
/// As [`frame_ifs`] for the sampled frames.
pub fn animation_sample<C: SceneCurve>(
    scene: &Scene,
    layout: Layout,
    per_frame: usize,
) -> Result<Vec<<C::Space as Space>::Point>, GeomError> {
    use rayon::prelude::*;
    let n = scene.frame_count();
    let picks = n.min(64);
    // The frames are sampled in parallel and joined in frame order (the first failing frame's
    // error is the one returned), so the sample is the same on any machine.
    let frames: Vec<Result<Vec<_>, GeomError>> = (0..picks)
        .into_par_iter()
        .map(|j| {
            let i = if picks == 1 {
                0
            } else {
                j * (n - 1) / (picks - 1)
            };
            let FrameGeometry { curves, ifs, .. } = frame_ifs::<C>(scene, i)?;
            let mut points = ifs.sample_points(per_frame, scene.render().seed);
            if layout == Layout::SideBySide {
                for c in &curves {
                    points.extend(c.curve.control_points());
                }
            }
            Ok(points)
        })
        .collect();
    let mut points = Vec::new();
    for f in frames {
        points.extend(f?);
    }
    Ok(points)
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
            let mut lo = DVec2::splat(f64::INFINITY);
            let mut hi = DVec2::splat(f64::NEG_INFINITY);
            for p in animation_sample::<QuadBezier>(scene, layout, 4000)? {
                lo = lo.min(p);
                hi = hi.max(p);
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
