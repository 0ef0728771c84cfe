//! A 3-D scene's frames: its space curves at a frame's time, their pooled and
//! convergence-checked IFS, and the camera rig fitted once for the whole animation.

use glam::DVec3;

use super::warnings::{Warning, WarningKind};
use crate::geom::space::{Ifs3, SpaceCurve, SpaceCurveSpec, SpaceFit, fixed_point3};
use crate::geom::{GeomError, colour_settle_steps};
use crate::render::{CameraRig, CameraState, cloud_panel, warmup_steps};
use crate::rng::WyRand;
use crate::scene::{CameraFields, CameraSpec, Scene};
use crate::style::Layout;
use crate::style::Rgb;
use crate::timeline::Ease;

/// Default azimuth of a 3-D scene's camera, degrees.
pub const DEFAULT_AZIMUTH: f64 = 30.0;
/// Default elevation, degrees.
pub const DEFAULT_ELEVATION: f64 = 20.0;
/// Default horizontal field of view, degrees.
pub const DEFAULT_FOV: f64 = 35.0;
/// Margin of the fitted camera, as a fraction of the attractor's radius.
const FIT_MARGIN: f64 = 0.08;

/// The space curves at time `t`, with warnings for clamped u values.
pub fn space_curves_at(scene: &Scene, t: f64) -> (Vec<SpaceCurveSpec>, Vec<Warning>) {
    let (plane, warnings) = super::curves_at(scene, t);
    let curves = scene
        .curves()
        .iter()
        .zip(plane)
        .map(|(c, flat)| {
            let p = c.track.sample(t).state.points;
            SpaceCurveSpec {
                name: flat.name,
                curve: if c.cubic {
                    SpaceCurve::Cubic(p)
                } else {
                    SpaceCurve::Quadratic([p[0], p[1], p[2]])
                },
                u: flat.u,
                weight: flat.weight,
                colours: flat.colours,
                blend: flat.blend,
            }
        })
        .collect();
    (curves, warnings)
}

/// The space curves and their pooled, convergence-checked IFS at frame `i`, with warnings.
///
/// # Errors
/// [`GeomError::AtFrame`] naming the frame and its time when the IFS cannot be built or
/// diverges.
pub fn frame_ifs3(
    scene: &Scene,
    i: usize,
) -> Result<(Vec<SpaceCurveSpec>, Ifs3, Vec<Warning>), GeomError> {
    let time = scene.frame_time(i);
    let at = |e: GeomError| GeomError::AtFrame {
        frame: i,
        time,
        source: Box::new(e),
    };
    let (curves, mut warnings) = space_curves_at(scene, time);
    let ifs = Ifs3::pool(&curves).map_err(at)?;
    ifs.check_convergence().map_err(at)?;
    warnings.extend(ifs.warnings().into_iter().map(|(curve, fit)| Warning {
        curve,
        time,
        kind: match fit {
            SpaceFit::Planar(fit) => WarningKind::LeastSquares(fit),
            SpaceFit::CoplanarCubic => WarningKind::CoplanarCubic,
            SpaceFit::NearlyFlat { condition } => WarningKind::NearlyFlat { condition },
        },
    }));
    Ok((curves, ifs, warnings))
}

/// The centre and radius of the attractor over the animation: 4000 points of each of up to 64
/// frames spread over it (and the control points in side-by-side layout); the centre is the
/// per-axis median, the radius the 99th percentile of the distances from it.
///
/// # Errors
/// As [`frame_ifs3`] for the sampled frames.
pub fn attractor_sphere(scene: &Scene, layout: Layout) -> Result<(DVec3, f64), GeomError> {
    let n = scene.frame_count();
    let picks = n.min(64);
    let mut points = Vec::new();
    for j in 0..picks {
        let i = if picks == 1 {
            0
        } else {
            j * (n - 1) / (picks - 1)
        };
        let (curves, ifs, _) = frame_ifs3(scene, i)?;
        points.extend(ifs.sample_points(4000, scene.render().seed));
        if layout == Layout::SideBySide {
            points.extend(curves.iter().flat_map(|c| c.curve.points().to_vec()));
        }
    }
    points.retain(|p| p.is_finite());
    if points.is_empty() {
        return Ok((DVec3::ZERO, 1.0));
    }
    // A pooled attractor with strongly shearing maps throws a few sparse points far out; the
    // 99th percentile of the distances from the median point frames the cloud itself.
    let median = |axis: usize| {
        let mut v: Vec<f64> = points.iter().map(|p| p[axis]).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let centre = DVec3::new(median(0), median(1), median(2));
    let mut d: Vec<f64> = points.iter().map(|p| p.distance(centre)).collect();
    d.sort_by(f64::total_cmp);
    let radius = d[(d.len() * 99 / 100).min(d.len() - 1)];
    Ok((centre, radius.max(1e-9)))
}

/// The camera rig of a 3-D scene for a `width` x `height` image in `layout`: fields the scene
/// leaves out are fitted to the attractor's bounding sphere once, so the camera does not jump:
/// the target is its centre; a perspective camera stands where the sphere fills the panel's
/// narrower field of view, an orthographic one is as wide as the sphere needs.
///
/// # Errors
/// As [`frame_ifs3`] for the frames sampled to fit it.
pub fn resolve_rig(
    scene: &Scene,
    spec: &CameraSpec,
    width: u32,
    height: u32,
    layout: Layout,
) -> Result<CameraRig, GeomError> {
    let (pw, ph, _) = cloud_panel(layout, width, height);
    let aspect = f64::from(pw.max(1)) / f64::from(ph.max(1));
    let own = &spec.fields;
    let needs_fit = own.target.is_none() || own.distance.is_none() || own.width.is_none();
    let (centre, radius) = if needs_fit {
        attractor_sphere(scene, layout)?
    } else {
        (DVec3::ZERO, 1.0)
    };
    let reach = radius * (1.0 + FIT_MARGIN);
    let fov = own.fov.unwrap_or(DEFAULT_FOV);
    // The narrower of the two half-angles must hold the sphere.
    let half = (0.5 * fov.to_radians()).tan();
    let narrow = half.min(half / aspect).atan();
    let fitted_distance = if fov > 0.0 {
        reach / narrow.sin()
    } else {
        3.0 * reach
    };
    let defaults = CameraState {
        target: centre,
        azimuth: DEFAULT_AZIMUTH,
        elevation: DEFAULT_ELEVATION,
        distance: fitted_distance,
        fov: DEFAULT_FOV,
        width: 2.0 * reach * aspect.max(1.0),
        fog: None,
    };
    // A keyframe sets the fields it gives; the others hold from the state before it.
    let fill = |s: &CameraState, f: &CameraFields| CameraState {
        target: f.target.unwrap_or(s.target),
        azimuth: f.azimuth.unwrap_or(s.azimuth),
        elevation: f.elevation.unwrap_or(s.elevation),
        distance: f.distance.unwrap_or(s.distance),
        fov: f.fov.unwrap_or(s.fov),
        width: f.width.unwrap_or(s.width),
        fog: f.fog.or(s.fog),
    };
    let mut state = fill(&defaults, own);
    let mut keys = Vec::with_capacity(spec.keyframes.len() + 1);
    if spec.keyframes.first().is_none_or(|k| k.time > 0.0) {
        keys.push((0.0, state, Ease::Linear));
    }
    for k in &spec.keyframes {
        state = fill(&state, &k.fields);
        keys.push((k.time, state, k.ease));
    }
    Ok(CameraRig::new(keys, spec.revolution, radius))
}

/// `count` attractor points of frame `i` in world coordinates with their colours (sRGB), for a
/// PLY point cloud: a 2-D scene's points get z = 0. One walker from the fixed point of the first
/// map, warmed up as the renderer's walkers are (contraction and colour), drawing from the
/// stream of (seed, frame, chunk 0): deterministic.
///
/// # Errors
/// As [`frame_ifs3`] / [`super::frame_ifs`] for the frame.
pub fn attractor_points(
    scene: &Scene,
    i: usize,
    count: usize,
    seed: u64,
) -> Result<Vec<(DVec3, Rgb)>, GeomError> {
    let (maps, colours, probabilities, lyapunov, min_blend) = if scene.camera().is_some() {
        let (_, ifs, _) = frame_ifs3(scene, i)?;
        let e = ifs.lyapunov_exponent();
        (
            ifs.maps().to_vec(),
            ifs.colour_maps().to_vec(),
            ifs.probabilities().to_vec(),
            e,
            ifs.min_blend(),
        )
    } else {
        let ifs = super::frame_ifs(scene, i)?.ifs;
        let lift = |m: &glam::DAffine2| {
            let a = m.matrix2;
            glam::DAffine3::from_mat3_translation(
                glam::DMat3::from_cols(a.x_axis.extend(0.0), a.y_axis.extend(0.0), DVec3::ZERO),
                m.translation.extend(0.0),
            )
        };
        let e = ifs.lyapunov_exponent();
        (
            ifs.maps().iter().map(lift).collect(),
            ifs.colour_maps().to_vec(),
            ifs.probabilities().to_vec(),
            e,
            ifs.min_blend(),
        )
    };
    let warmup = warmup_steps(lyapunov).max(colour_settle_steps(min_blend).min(1_000_000));
    let mut cumulative = probabilities.clone();
    for k in 1..cumulative.len() {
        cumulative[k] += cumulative[k - 1];
    }
    let total = cumulative.last().copied().unwrap_or(1.0);
    let mut rng = WyRand::for_chunk(seed, i as u64, 0);
    let mut x = fixed_point3(&maps[0]).unwrap_or(DVec3::ZERO);
    let mut c = colours[0].colour;
    let mut out = Vec::with_capacity(count);
    for step in 0..u64::from(warmup) + count as u64 {
        let r = f64::from(rng.next_f32()) * total;
        let k = cumulative.partition_point(|&v| v <= r).min(maps.len() - 1);
        x = maps[k].transform_point3(x);
        c = colours[k].apply(c);
        if !x.is_finite() {
            x = fixed_point3(&maps[0]).unwrap_or(DVec3::ZERO);
        }
        if step >= u64::from(warmup) {
            out.push((x, Rgb::from_linear(c)));
        }
    }
    Ok(out)
}
