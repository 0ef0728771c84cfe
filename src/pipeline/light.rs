//! Lit frames: the scene's light resolved once for the animation (its defaults, its keyframes,
//! a 3-D scene's volume box), and each frame's density volume, shading and tone.

use std::path::Path;
use std::time::Instant;

use glam::DVec3;

use super::frames::animation_sample;
use crate::Result;
use crate::geom::space::SpaceCurve;
use crate::geom::{GeomError, QuadBezier};
use crate::render::light::{
    DEFAULT_OCTAVES, DEFAULT_VOLUME, LightRig, LightState, LitCounts, LitJob, camera_rays,
    face_on_rays, lighting, plane_counts, shade, space_counts, tone_lit,
};
use crate::render::{FrameSettings, FrameStats, Sketch, cloud_panel, walk_warmup};
use crate::scene::{LightFields, LightSpec, Scene};
use crate::style::Layout;

use super::Reporter;

/// Fraction of the attractor's sampled points a 3-D volume box may leave out on each side of
/// each axis (the few far points of strongly shearing maps would otherwise stretch it).
const BOX_TAIL: f64 = 0.0002;

/// The light of `scene` over the animation: `view_width` is a 2-D scene's view window width
/// (what its defaults scale with); a 3-D scene's volume box is fitted to the attractor of up to
/// 64 frames, with room for the smoothing.
///
/// # Errors
/// As [`super::frame_ifs`] for the frames sampled to fit the box.
pub fn resolve_light(
    scene: &Scene,
    spec: &LightSpec,
    view_width: f64,
) -> Result<LightRig, GeomError> {
    let volume = spec.volume.map_or(DEFAULT_VOLUME, |v| v as usize);
    let (bounds, size) = if scene.camera().is_some() {
        let (lo, hi) = space_box(scene)?;
        // Room for three smoothing radii (at the largest smoothing any keyframe asks) and a
        // voxel, so the blur is not cut by the box's faces.
        let smoothing = std::iter::once(spec.fields.smoothing)
            .chain(spec.keyframes.iter().map(|k| k.fields.smoothing))
            .flatten()
            .fold(LightState::defaults(1.0).smoothing, f64::max);
        let side = (hi - lo).max_element().max(1e-9);
        let pad = (3.0 * smoothing + 1.0) * side / volume as f64;
        let (lo, hi) = (lo - DVec3::splat(pad), hi + DVec3::splat(pad));
        (Some((lo, hi)), (hi - lo).max_element())
    } else {
        (None, view_width)
    };
    let fill = |s: &LightState, f: &LightFields| {
        let colour = |c: Option<crate::style::Rgb>, d: [f64; 3]| c.map_or(d, |c| c.to_linear());
        let mut n = *s;
        n.azimuth = f.azimuth.unwrap_or(s.azimuth);
        n.elevation = f.elevation.unwrap_or(s.elevation);
        n.sun_colour = colour(f.sun_colour, s.sun_colour);
        n.sun_intensity = f.sun_intensity.unwrap_or(s.sun_intensity);
        n.zenith = colour(f.zenith, s.zenith);
        n.horizon = colour(f.horizon, s.horizon);
        n.ambient = f.ambient.unwrap_or(s.ambient);
        n.extinction = f.extinction.unwrap_or(s.extinction);
        n.albedo = f.albedo.unwrap_or(s.albedo);
        n.phase.forward = f.forward.unwrap_or(s.phase.forward);
        n.phase.backward = f.backward.unwrap_or(s.phase.backward);
        n.phase.mix = f.mix.unwrap_or(s.phase.mix);
        n.smoothing = f.smoothing.unwrap_or(s.smoothing);
        n.thickness = f.thickness.unwrap_or(s.thickness);
        n.exposure = f.exposure.unwrap_or(s.exposure);
        n.turbulence = f.turbulence.unwrap_or(s.turbulence);
        n.turbulence_scale = f.turbulence_scale.unwrap_or(s.turbulence_scale);
        n.roughness = f.roughness.unwrap_or(s.roughness);
        n
    };
    let state = fill(&LightState::defaults(size), &spec.fields);
    let keyframes = spec.keyframes.iter().map(|k| (k.time, k.fields, k.ease));
    let keys = super::frames::keyframe_states(state, keyframes, fill);
    let octaves = spec.octaves.unwrap_or(DEFAULT_OCTAVES);
    let mut rig = LightRig::new(keys, volume, octaves, bounds);
    rig.turbulence_seed = spec.turbulence_seed;
    Ok(rig)
}

/// The box of a 3-D scene's attractor over the animation: per axis, the range of the sampled
/// points without their farthest [`BOX_TAIL`] on each side.
fn space_box(scene: &Scene) -> Result<(DVec3, DVec3), GeomError> {
    // Sampled as in cloud layout: the curves panel's control points do not belong in the volume.
    let mut points = animation_sample::<SpaceCurve>(scene, Layout::Cloud, 4000)?;
    points.retain(|p| p.is_finite());
    if points.is_empty() {
        return Ok((DVec3::splat(-1.0), DVec3::splat(1.0)));
    }
    let cut = ((points.len() as f64 * BOX_TAIL) as usize).min(points.len() / 2);
    let range = |axis: usize| {
        let mut v: Vec<f64> = points.iter().map(|p| p[axis]).collect();
        v.sort_by(f64::total_cmp);
        (v[cut], v[v.len() - 1 - cut])
    };
    let [x, y, z] = [0, 1, 2].map(range);
    Ok((DVec3::new(x.0, y.0, z.0), DVec3::new(x.1, y.1, z.1)))
}

/// A lit frame's cloud panel: opacity and display-linear colour per output pixel.
pub(super) struct LitPanel {
    pub(super) alpha: Vec<f32>,
    pub(super) colour: Vec<[f32; 3]>,
}

/// A lit frame after its chaos game: its histograms (of the settings' share of its chunks),
/// what its curves panel draws, its light, and the walkers' warm-up.
pub(super) struct LitDraw {
    pub(super) counts: LitCounts,
    pub(super) sketch: Sketch,
    state: LightState,
    pub(super) warmup: u32,
}

/// Frame `i`'s lit histograms (in its space) and what the frame is drawn with.
pub(super) fn lit_counts(
    scene: &Scene,
    s: &FrameSettings,
    rig: &LightRig,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<LitDraw> {
    let state = rig.at(scene.frame_time(i));
    let (cw, ch, _) = cloud_panel(s.layout, s.width, s.height);
    let ss = s.supersample.max(1);
    let pixels = u64::from(cw * ss) * u64::from(ch * ss);
    let job = |warmup| LitJob {
        points: s.points,
        warmup,
        seed: s.seed,
        frame: i as u64,
        threads: s.threads,
        max_memory: s.max_memory,
        light: &state,
        volume: rig.volume,
        share: s.share,
        turbulence_seed: rig.turbulence_seed,
    };
    if let (Some(cameras), Some(bounds)) = (&s.rig, rig.bounds) {
        let g = super::reported_frame_ifs::<SpaceCurve>(scene, i, reporter)?;
        let warmup = walk_warmup(&g.ifs, s.warmup);
        let (camera, _) = cameras.camera_at(scene.frame_time(i));
        let counts = space_counts(&g.ifs, bounds, &job(warmup), pixels, reporter)?;
        let sketch = Sketch::Space(g.curves, camera);
        return Ok(LitDraw {
            counts,
            sketch,
            state,
            warmup,
        });
    }
    let g = super::reported_frame_ifs::<QuadBezier>(scene, i, reporter)?;
    let warmup = walk_warmup(&g.ifs, s.warmup);
    let counts = plane_counts(&g.ifs, &s.view, &job(warmup), pixels, reporter)?;
    Ok(LitDraw {
        counts,
        sketch: Sketch::Plane(g.curves),
        state,
        warmup,
    })
}

/// Frame `i` lit by `rig`: its volume, shadow volumes and view march, tone-mapped.
///
/// # Errors
/// As [`super::frame_ifs`]; [`crate::Failure::Budget`] when the volume exceeds the memory
/// budget; [`crate::Failure::Interrupted`] on cancellation.
pub(super) fn lit_frame(
    scene: &Scene,
    s: &FrameSettings,
    rig: &LightRig,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<(LitPanel, Sketch, FrameStats)> {
    let start = Instant::now();
    let draw = lit_counts(scene, s, rig, i, reporter)?;
    let warmup = draw.warmup;
    let (panel, sketch) = lit_finish(draw, s, rig)?;
    let stats = FrameStats {
        chaos: start.elapsed(),
        warmup,
        ..FrameStats::default()
    };
    Ok((panel, sketch, stats))
}

/// A lit frame's cloud panel from its histograms: the density volume, the shadow volumes and
/// the view march, tone-mapped.
///
/// # Errors
/// [`crate::Failure::Interrupted`] on cancellation; [`crate::Failure::Internal`] when threads
/// cannot be started.
pub(super) fn lit_finish(
    draw: LitDraw,
    s: &FrameSettings,
    rig: &LightRig,
) -> Result<(LitPanel, Sketch)> {
    let LitDraw {
        counts,
        sketch,
        state,
        ..
    } = draw;
    let volume = counts.volume(&state, s.threads)?;
    drop(counts);
    let space = matches!(sketch, Sketch::Space(..));
    let (cw, ch, _) = cloud_panel(s.layout, s.width, s.height);
    let ss = s.supersample.max(1);
    // A quick preview marches a ray every `coarseness` pixels (without supersampling).
    let (rw, rh) = if rig.coarseness > 1 {
        let c = rig.coarseness;
        (cw.div_ceil(c), ch.div_ceil(c))
    } else {
        (cw * ss, ch * ss)
    };
    let (rays, up) = match &sketch {
        Sketch::Space(_, camera) => (camera_rays(camera, rw, rh), DVec3::Z),
        Sketch::Plane(_) => (face_on_rays(&s.view, rw, rh), DVec3::Y),
    };
    let light = lighting(&state, space, rig.octaves);
    crate::interrupt::check()?;
    let marched = shade(&volume, &light, up, &rays, (rw, rh), s.threads)?;
    let (alpha, colour) = tone_lit(&marched, &light, state.exposure, (cw, ch), s.transparent);
    Ok((LitPanel { alpha, colour }, sketch))
}

/// Writes frame `i`'s extinction volume (per world unit) to `path` as an OpenVDB float grid
/// named `density`.
///
/// # Errors
/// [`crate::Failure::Usage`] when the scene has no light; as [`lit_frame`]; the writer's.
pub fn write_frame_volume(
    scene: &Scene,
    s: &FrameSettings,
    i: usize,
    path: &Path,
    reporter: &dyn Reporter,
) -> Result<()> {
    let Some(rig) = &s.light else {
        return Err(crate::Error::Base(crate::Failure::Usage(format!(
            "--volume writes a lit frame's density: {} has no `light` block",
            scene.path().display()
        ))));
    };
    let draw = lit_counts(scene, s, rig, i, reporter)?;
    let volume = draw.counts.volume(&draw.state, s.threads)?;
    let g = volume.sigma.grid;
    let dims = g.dims.map(|d| d as u32);
    let origin = (g.origin + DVec3::splat(0.5 * g.voxel)).to_array();
    crate::output::write_vdb(
        path,
        "density",
        &crate::output::DenseGrid {
            dims,
            voxel_size: g.voxel,
            origin,
            values: &volume.sigma.values,
        },
    )?;
    Ok(())
}
