//! A 3-D scene's frames: its space curves at a frame's time, their pooled and
//! convergence-checked IFS, and the camera rig fitted once for the whole animation.

use std::path::Path;

use glam::DVec3;

use super::frames::{animation_sample, frame_ifs};
use crate::Result;
use crate::geom::camera::Camera;
use crate::geom::space::SpaceCurve;
use crate::geom::{GeomError, Ifs, QuadBezier};
use crate::output::write_ply_points;
use crate::render::{
    CameraRig, CameraState, ChaosJob, PointList, Progress, Walk, cloud_panel, run_points,
    walk_warmup,
};
use crate::scene::{CameraFields, CameraSpec, Scene};
use crate::style::Layout;
use crate::style::Rgb;

/// Default azimuth of a 3-D scene's camera, degrees.
pub const DEFAULT_AZIMUTH: f64 = 30.0;
/// Default elevation, degrees.
pub const DEFAULT_ELEVATION: f64 = 20.0;
/// Default horizontal field of view, degrees.
pub const DEFAULT_FOV: f64 = 35.0;
/// Margin of the fitted camera, as a fraction of the attractor's radius.
const FIT_MARGIN: f64 = 0.08;

/// The centre and radius of the attractor over the animation: 4000 points of each of up to 64
/// frames spread over it (and the control points in side-by-side layout); the centre is the
/// per-axis median, the radius the 99th percentile of the distances from it.
///
/// # Errors
/// As [`frame_ifs`] for the sampled frames.
pub fn attractor_sphere(scene: &Scene, layout: Layout) -> Result<(DVec3, f64), GeomError> {
    let mut points = animation_sample::<SpaceCurve>(scene, layout, 4000)?;
    points.retain(|p| p.is_finite());
    if points.is_empty() {
        return Ok((DVec3::ZERO, 1.0));
    }
    // A pooled attractor with strongly shearing maps throws a few sparse points far out; the
    // 99th percentile of the distances from the median point frames the cloud itself.
    // (Selection, not sorting: the value at a rank is the same, in a tenth of the time, which
    // was a tenth of a whole 3-D frame's CPU at 3e7 points.)
    let median = |axis: usize| {
        let mut v: Vec<f64> = points.iter().map(|p| p[axis]).collect();
        let mid = v.len() / 2;
        *v.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    let centre = DVec3::new(median(0), median(1), median(2));
    let mut d: Vec<f64> = points.iter().map(|p| p.distance(centre)).collect();
    let rank = (d.len() * 99 / 100).min(d.len() - 1);
    let radius = *d.select_nth_unstable_by(rank, f64::total_cmp).1;
    Ok((centre, radius.max(1e-9)))
}

/// The camera rig of a 3-D scene for a `width` x `height` image in `layout`: fields the scene
/// leaves out are fitted to the attractor's bounding sphere once, so the camera does not jump:
/// the target is its centre; a perspective camera stands where the sphere fills the panel's
/// narrower field of view, an orthographic one is as wide as the sphere needs.
///
/// # Errors
/// As [`frame_ifs`] for the frames sampled to fit it.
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
    let fit_distance = |fov: f64| {
        let half = (0.5 * fov.to_radians()).tan();
        let narrow = half.min(half / aspect).atan();
        if fov > 0.0 {
            reach / narrow.sin()
        } else {
            3.0 * reach
        }
    };
    let fitted_distance = fit_distance(fov);
    let defaults = CameraState {
        camera: Camera {
            target: centre,
            azimuth: DEFAULT_AZIMUTH,
            elevation: DEFAULT_ELEVATION,
            distance: fitted_distance,
            fov: DEFAULT_FOV,
            width: 2.0 * reach * aspect.max(1.0),
        },
        fog: None,
    };
    // A keyframe sets the fields it gives; the others hold from the state before it, except a
    // fitted distance (no keyframe so far gave one), which is fitted again to a new fov: held,
    // a narrower fov cut the cloud off at the panel's edge.
    let fill = |(s, fitted): &(CameraState, bool), f: &CameraFields| {
        let c = &s.camera;
        let fov = f.fov.unwrap_or(c.fov);
        let fitted = *fitted && f.distance.is_none();
        let held = if fitted {
            fit_distance(fov)
        } else {
            c.distance
        };
        let state = CameraState {
            camera: Camera {
                target: f.target.unwrap_or(c.target),
                azimuth: f.azimuth.unwrap_or(c.azimuth),
                elevation: f.elevation.unwrap_or(c.elevation),
                distance: f.distance.unwrap_or(held),
                fov,
                width: f.width.unwrap_or(c.width),
            },
            fog: f.fog.or(s.fog),
        };
        (state, fitted)
    };
    let state = fill(&(defaults, true), own);
    let keyframes = spec.keyframes.iter().map(|k| (k.time, k.fields, k.ease));
    let keys = super::frames::keyframe_states(state, keyframes, fill)
        .into_iter()
        .map(|(t, (state, _), ease)| (t, state, ease))
        .collect();
    Ok(CameraRig::new(keys, spec.revolution, radius))
}

/// Writes `count` attractor points of frame `i` in world coordinates with their colours (sRGB)
/// to `path` as a PLY point cloud; a 2-D scene's points get z = 0. The points are the chaos
/// game's own walk (the render's chunk streams of (seed, frame, chunk), warm-up and lanes, in
/// world coordinates), streamed into the file batch by batch.
///
/// # Errors
/// As [`frame_ifs`] for the frame (located in the scene), [`crate::Failure::Write`] when the file cannot
/// be written, [`crate::Failure::Interrupted`] on cancellation.
pub fn write_attractor_points(
    scene: &Scene,
    i: usize,
    count: u64,
    seed: u64,
    path: &Path,
    progress: &dyn Progress,
) -> Result<()> {
    let located = |e| super::locate_divergence(scene, e);
    if scene.camera().is_some() {
        let ifs = frame_ifs::<SpaceCurve>(scene, i).map_err(located)?.ifs;
        write_points(scene, &ifs, i, count, seed, path, progress)
    } else {
        let ifs = frame_ifs::<QuadBezier>(scene, i).map_err(located)?.ifs;
        write_points(scene, &ifs, i, count, seed, path, progress)
    }
}

/// [`write_attractor_points`] for the pooled IFS of the frame, in its space.
fn write_points<S: Walk>(
    scene: &Scene,
    ifs: &Ifs<S>,
    i: usize,
    count: u64,
    seed: u64,
    path: &Path,
    progress: &dyn Progress,
) -> Result<()> {
    let colour = !ifs.is_monochrome();
    let warmup = walk_warmup(ifs, scene.render().warmup);
    let job = ChaosJob {
        maps: ifs.maps(),
        probabilities: ifs.probabilities(),
        target: PointList::<S>::new(),
        points: count,
        warmup,
        seed,
        frame: i as u64,
        threads: 1,
        colours: colour.then(|| ifs.colour_maps()),
    };
    // Without colour tracking every point has the maps' one colour.
    let one = Rgb::from_linear(ifs.colour_maps()[0].colour());
    write_ply_points(path, count, |ply| {
        run_points(&job, progress, &mut |points, colours| {
            for (p, c) in points.iter().zip(colours) {
                let rgb = if colour {
                    Rgb::from_linear(c.map(f64::from))
                } else {
                    one
                };
                ply.push(S::lane_3d(*p), rgb)?;
            }
            Ok(())
        })
    })?;
    Ok(())
}
