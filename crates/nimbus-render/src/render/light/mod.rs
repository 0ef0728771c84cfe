//! Clouds lit as volumes: the frame's attractor counted into a voxel grid by the chaos game
//! (the engine's kernel into [`VoxelView`]), smoothed and scaled to an extinction coefficient,
//! shadowed toward the sun and the zenith once per frame, and ray-marched from the camera with
//! single scattering, a two-lobe Henyey–Greenstein phase and a few octaves of multiple
//! scattering, over a sky gradient; then a filmic tone curve. A 2-D scene is lit as the slab
//! `|z| <= thickness / 2` over its picture, seen face-on. docs/light.md has the model.

mod counts;
mod march;
mod phase;
mod shadow;
mod smooth;
mod turbulence;
mod volume;

pub use counts::{LitCounts, plane_counts, plane_volume, space_counts, space_volume};
pub use march::{Lighting, Marched, Rays};
pub use phase::{Phase, henyey_greenstein};
pub use shadow::optical_depth;
pub use turbulence::Turbulence;
pub use volume::{Field, Tint, Volume, VoxelBox, VoxelView, density_volume, extrude, halved};

use glam::DVec3;

use super::chaos::{ChunkShare, histogram_bytes, thread_pool};
use super::view::ViewWindow;
use nimbus_base::{Error, Result};
use nimbus_geom::geom::camera::Camera;
use nimbus_geom::timeline::{Ease, ValueTrack};

/// Default volume resolution: voxels along the box's longest side.
pub const DEFAULT_VOLUME: usize = 192;
/// Default scattering octaves.
pub const DEFAULT_OCTAVES: u32 = 4;
/// The default extinction gives the cloud's mean density this optical depth across the box's
/// longest side (so a default scene of any size is neither a wisp nor a black mass).
pub const DEFAULT_OPTICAL_DEPTH: f64 = 24.0;
/// A 2-D scene's default slab thickness, as a fraction of its view window's width.
pub const DEFAULT_THICKNESS: f64 = 0.12;
/// The turbulence's largest feature, as a fraction of the box's (or view window's) widest side.
pub const DEFAULT_TURBULENCE_SCALE: f64 = 0.25;
/// The turbulence's default roughness (each octave's amplitude over the one before), which
/// gives the bundled clouds outlines near real clouds' dimension, 1.35 (Lovejoy 1982).
pub const DEFAULT_ROUGHNESS: f64 = 0.78;

/// Every number of a scene's light at one time, linear colours. The defaults are
/// [`LightState::defaults`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightState {
    /// Degrees: where the sun stands (see docs/light.md for 2-D and 3-D scenes).
    pub azimuth: f64,
    /// Degrees above the horizon (3-D) or out of the picture's plane (2-D).
    pub elevation: f64,
    /// The sun's colour, linear.
    pub sun_colour: [f64; 3],
    /// The sun's irradiance.
    pub sun_intensity: f64,
    /// The sky at the top of the picture, linear radiance.
    pub zenith: [f64; 3],
    /// The sky at the bottom, linear radiance.
    pub horizon: [f64; 3],
    /// Scale of the skylight every point receives (the sky's mean radiance times this).
    pub ambient: f64,
    /// Extinction per world unit at the mean density of the voxels hit.
    pub extinction: f64,
    /// Scattering over extinction.
    pub albedo: f64,
    /// The phase function's forward lobe, backward lobe and mix.
    pub phase: Phase,
    /// The Gaussian smoothing of the density, in voxels.
    pub smoothing: f64,
    /// A 2-D scene's slab thickness, world units.
    pub thickness: f64,
    /// Radiance scale before the tone curve.
    pub exposure: f64,
    /// How strongly fractal noise erodes the density (0: not at all).
    pub turbulence: f64,
    /// The noise's largest feature, world units.
    pub turbulence_scale: f64,
    /// Each octave of the noise's amplitude over the one before: the outline's roughness.
    pub roughness: f64,
}

impl LightState {
    /// The defaults for a cloud whose box (3-D) or view window (2-D) is `size` world units
    /// across at its widest.
    pub fn defaults(size: f64) -> LightState {
        let size = size.max(1e-9);
        LightState {
            azimuth: 30.0,
            elevation: 35.0,
            sun_colour: [1.0, 0.95, 0.86],
            sun_intensity: 4.0,
            zenith: [0.13, 0.27, 0.58],
            horizon: [0.52, 0.64, 0.80],
            ambient: 1.0,
            extinction: DEFAULT_OPTICAL_DEPTH / size,
            albedo: 0.99,
            phase: Phase {
                forward: 0.8,
                backward: -0.3,
                mix: 0.7,
            },
            smoothing: 1.5,
            thickness: DEFAULT_THICKNESS * size,
            exposure: 1.0,
            turbulence: 0.0,
            turbulence_scale: DEFAULT_TURBULENCE_SCALE * size,
            roughness: DEFAULT_ROUGHNESS,
        }
    }

    /// The numbers in the order [`LightRig::at`] reads them back.
    fn numbers(&self) -> Vec<f64> {
        let mut v = vec![self.azimuth, self.elevation];
        v.extend(self.sun_colour);
        v.push(self.sun_intensity);
        v.extend(self.zenith);
        v.extend(self.horizon);
        v.extend([
            self.ambient,
            self.extinction,
            self.albedo,
            self.phase.forward,
            self.phase.backward,
            self.phase.mix,
            self.smoothing,
            self.thickness,
            self.exposure,
            self.turbulence,
            self.turbulence_scale,
            self.roughness,
        ]);
        v
    }

    /// Back from [`LightState::numbers`], clamped where a smooth spline may overshoot.
    fn from_numbers(v: &[f64]) -> LightState {
        let colour = |i: usize| [v[i], v[i + 1], v[i + 2]].map(|c| c.max(0.0));
        LightState {
            azimuth: v[0],
            elevation: v[1].clamp(-90.0, 90.0),
            sun_colour: colour(2),
            sun_intensity: v[5].max(0.0),
            zenith: colour(6),
            horizon: colour(9),
            ambient: v[12].max(0.0),
            extinction: v[13].max(0.0),
            albedo: v[14].clamp(0.0, 1.0),
            phase: Phase {
                forward: v[15].clamp(-0.99, 0.99),
                backward: v[16].clamp(-0.99, 0.99),
                mix: v[17].clamp(0.0, 1.0),
            },
            smoothing: v[18].max(0.0),
            thickness: v[19].max(1e-9),
            exposure: v[20].max(0.0),
            turbulence: v[21].max(0.0),
            turbulence_scale: v[22].max(1e-9),
            roughness: v[23].clamp(0.01, 0.99),
        }
    }
}

/// A scene's light over time: its keyframed numbers, and what does not move (the volume's
/// resolution, the octaves, the box it fills).
#[derive(Debug, Clone, PartialEq)]
pub struct LightRig {
    keys: ValueTrack,
    /// Voxels along the box's longest side.
    pub volume: usize,
    /// Scattering octaves (1: single scattering).
    pub octaves: u32,
    /// A 3-D scene's volume box (world units), fitted once for the whole animation; `None` for
    /// a 2-D scene, whose slab lies under its view window.
    pub bounds: Option<(DVec3, DVec3)>,
    /// Output pixels per marched ray along each side: 1, or 2 for a quick preview whose rays
    /// are spread twice as far apart.
    pub coarseness: u32,
    /// The turbulence's seed (`None`: from the render's seed).
    pub turbulence_seed: Option<u64>,
}

impl LightRig {
    /// A rig from keyframes `(time, state, ease into it)`, times strictly increasing.
    ///
    /// # Panics
    /// When `keys` is empty or its times do not increase (the scene's validation guarantees
    /// neither happens).
    pub fn new(
        keys: Vec<(f64, LightState, Ease)>,
        volume: usize,
        octaves: u32,
        bounds: Option<(DVec3, DVec3)>,
    ) -> LightRig {
        LightRig {
            keys: ValueTrack::new(
                keys.into_iter()
                    .map(|(t, s, e)| (t, s.numbers(), e))
                    .collect(),
            ),
            volume,
            octaves,
            bounds,
            coarseness: 1,
            turbulence_seed: None,
        }
    }

    /// The light at time `t`.
    pub fn at(&self, t: f64) -> LightState {
        LightState::from_numbers(&self.keys.sample(t))
    }

    /// The voxels of its volume: a 3-D scene's box, or a 2-D scene's slab under `view` (at
    /// its thickest).
    pub fn cells(&self, view: &ViewWindow) -> usize {
        match self.bounds {
            Some((lo, hi)) => VoxelBox::over(lo, hi, self.volume).cells(),
            None => {
                let size = view.size();
                let voxel = size.x.max(size.y) / self.volume.max(1) as f64;
                let thickest = self
                    .keys
                    .values()
                    .iter()
                    .map(|v| LightState::from_numbers(v).thickness)
                    .fold(0.0, f64::max);
                let layers = ((thickest / voxel).ceil() as usize).clamp(1, self.volume.max(1));
                let side = |s: f64| ((s / voxel).ceil() as usize).max(1);
                side(size.x) * side(size.y) * layers
            }
        }
    }

    /// The same rig on a coarser volume, marching a ray every two pixels (a quick preview).
    pub fn coarser(&self, volume: usize) -> LightRig {
        LightRig {
            volume: volume.min(self.volume).max(8),
            coarseness: 2,
            ..self.clone()
        }
    }
}

/// What a lit frame is drawn with: where the eye is and how the chaos game fills the volume.
#[derive(Debug, Clone, Copy)]
pub struct LitJob<'a> {
    /// Chaos-game points.
    pub points: u64,
    /// Walker warm-up.
    pub warmup: u32,
    /// The seed.
    pub seed: u64,
    /// The frame (part of the chunk streams).
    pub frame: u64,
    /// Worker threads.
    pub threads: usize,
    /// The memory budget, bytes.
    pub max_memory: u64,
    /// The frame's light.
    pub light: &'a LightState,
    /// Voxels along the longest side.
    pub volume: usize,
    /// Which of the frame's chunks to draw.
    pub share: ChunkShare,
    /// The turbulence's own seed, if the scene gives one.
    pub turbulence_seed: Option<u64>,
}

impl LitJob<'_> {
    /// The frame's turbulence: its light's, seeded by the scene's turbulence seed or else by
    /// the render's seed (so `--seed` moves the noise as it moves the points).
    pub(crate) fn turbulence(&self) -> Turbulence {
        Turbulence {
            amount: self.light.turbulence,
            scale: self.light.turbulence_scale,
            roughness: self.light.roughness,
            seed: self
                .turbulence_seed
                .unwrap_or(self.seed ^ 0x7475_7262_756c_656e),
        }
    }
}

/// The bytes a lit frame of `cells` voxels and a `pixels`-pixel march allocates at most: the
/// engine's per-worker histograms, the density, two shadow volumes and the blur's buffer (and
/// the colour channels), and the march's radiance and transmittance.
pub fn lit_memory(cells: usize, pixels: u64, threads: usize, colour: bool) -> u64 {
    let cells = cells as u64;
    let at = |cells: u64, colour| {
        histogram_bytes(u32::try_from(cells).unwrap_or(u32::MAX), 1, threads, colour)
    };
    // Counts, and a coloured cloud's colour sums on a box with an eighth of the cells (the
    // first pass's histograms are freed before the second's).
    let chaos = if colour {
        at(cells, false).max(at(cells.div_ceil(8), true))
    } else {
        at(cells, false)
    };
    // The density, the two shadow volumes and the blur's buffer; the march's packed source.
    let fields = cells * (4 * 4 + 16) + if colour { cells.div_ceil(8) * 28 } else { 0 };
    chaos.saturating_add(fields).saturating_add(pixels * 16)
}

fn check_budget(job: &LitJob<'_>, cells: usize, pixels: u64, colour: bool) -> Result<()> {
    let bytes = lit_memory(cells, pixels, job.threads, colour);
    if bytes > job.max_memory {
        return Err(Error::Budget {
            what: format!(
                "a lit frame's volume of {cells} voxels (light.volume {}) and its {pixels}-pixel \
                 view march with {} threads",
                job.volume, job.threads
            ),
            estimate: super::frame::human_bytes(bytes),
            limit: super::frame::human_bytes(job.max_memory),
            budget: nimbus_base::Budget::Memory,
        });
    }
    Ok(())
}

/// Where the sun is, as a unit vector toward it: in a 3-D scene where a camera with the
/// light's angles would stand; in a 2-D scene the picture's own angles (azimuth 0 from +x, 90
/// from +y; elevation 90 from the viewer's side of the picture, +z).
pub fn toward_sun(light: &LightState, space: bool) -> DVec3 {
    let (az, el) = (light.azimuth.to_radians(), light.elevation.to_radians());
    if space {
        DVec3::new(az.sin() * el.cos(), -az.cos() * el.cos(), el.sin())
    } else {
        DVec3::new(az.cos() * el.cos(), az.sin() * el.cos(), el.sin())
    }
}

/// The rays of a 3-D camera over a `w` x `h` raster.
pub fn camera_rays(camera: &Camera, w: u32, h: u32) -> Rays {
    let [right, up, forward] = camera.basis();
    let (cx, cy) = (0.5 * f64::from(w), 0.5 * f64::from(h));
    if camera.is_orthographic() {
        let per_pixel = camera.width / f64::from(w.max(1));
        Rays::Parallel {
            corner: camera.target - right * cx * per_pixel + up * cy * per_pixel,
            dx: right * per_pixel,
            dy: -up * per_pixel,
            dir: forward,
        }
    } else {
        let focal = cx / (0.5 * camera.fov.to_radians()).tan();
        Rays::Perspective {
            eye: camera.eye(),
            corner: forward - right * (cx / focal) + up * (cy / focal),
            dx: right / focal,
            dy: -up / focal,
        }
    }
}

/// The rays of a 2-D scene's face-on view of its slab over a `w` x `h` raster: parallel, along
/// -z, the view window filling the raster.
pub fn face_on_rays(view: &ViewWindow, w: u32, h: u32) -> Rays {
    let size = view.size();
    Rays::Parallel {
        corner: DVec3::new(view.min.x, view.max.y, 0.0),
        dx: DVec3::new(size.x / f64::from(w.max(1)), 0.0, 0.0),
        dy: DVec3::new(0.0, -size.y / f64::from(h.max(1)), 0.0),
        dir: DVec3::NEG_Z,
    }
}

/// The lighting of a frame: the sun, the sky and the phase, linear.
pub fn lighting(light: &LightState, space: bool, octaves: u32) -> Lighting {
    let sun = light.sun_colour.map(|c| c * light.sun_intensity);
    let ambient =
        std::array::from_fn(|c| 0.5 * (light.zenith[c] + light.horizon[c]) * light.ambient);
    Lighting {
        to_sun: toward_sun(light, space),
        sun,
        ambient,
        zenith: light.zenith,
        horizon: light.horizon,
        albedo: light.albedo,
        phase: light.phase,
        octaves,
    }
}

/// The shadow volumes of `volume` and the march of a `w` x `h` raster through it, on `threads`
/// workers. `up`: the direction of the zenith (+z in 3-D, +y for a 2-D slab).
///
/// # Errors
/// [`Error::Internal`] when the threads cannot be started.
pub fn shade(
    volume: &Volume,
    lighting: &Lighting,
    up: DVec3,
    rays: &Rays,
    (w, h): (u32, u32),
    threads: usize,
) -> Result<Marched> {
    let pool = thread_pool(threads)?;
    Ok(pool.install(|| {
        // The two sweeps are independent; each is parallel only within a slice.
        let (to_sun, above) = rayon::join(
            || optical_depth(&volume.sigma, lighting.to_sun),
            || optical_depth(&volume.sigma, up),
        );
        let lit = march::Lit {
            volume,
            to_sun: &to_sun,
            above: &above,
        };
        march::march(&lit, lighting, rays, w, h)
    }))
}

/// The filmic tone curve (Narkowicz's 2015 fit of ACES's), from scene-linear radiance to
/// display-linear in [0, 1].
pub fn filmic(x: f64) -> f64 {
    let x = x.max(0.0);
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// A marched raster as a tone-mapped `w` x `h` layer: per output pixel the opacity and the
/// display-linear colour (straight when `transparent`, else composited over the sky and
/// opaque). A finer raster (supersampled) is box-filtered; a coarser one (a quick preview) is
/// read at the nearest ray.
pub fn tone_lit(
    m: &Marched,
    light: &Lighting,
    exposure: f64,
    (w, h): (u32, u32),
    transparent: bool,
) -> (Vec<f32>, Vec<[f32; 3]>) {
    use rayon::prelude::*;
    let ss = (m.width / w.max(1)).max(1);
    let n = w as usize * h as usize;
    let mut alpha = vec![0f32; n];
    let mut colour = vec![[0f32; 3]; n];
    let inv = 1.0 / f64::from(ss * ss);
    let row = |y: u32, alpha: &mut [f32], colour: &mut [[f32; 3]]| {
        for x in 0..w {
            let (mut l, mut t, mut c) = ([0f64; 3], 0f64, [0f64; 3]);
            for sy in 0..ss {
                let my = (y * m.height / h.max(1) + sy).min(m.height - 1);
                let sky = Marched::sky(light, my, m.height);
                for sx in 0..ss {
                    let mx = (x * m.width / w.max(1) + sx).min(m.width - 1);
                    let i = (my * m.width + mx) as usize;
                    let tr = f64::from(m.transmittance[i]);
                    t += tr;
                    for ch in 0..3 {
                        let r = f64::from(m.radiance[i][ch]);
                        l[ch] += r;
                        c[ch] += r + tr * f64::from(sky[ch]);
                    }
                }
            }
            let o = x as usize;
            let opacity = 1.0 - t * inv;
            if transparent {
                alpha[o] = opacity as f32;
                colour[o] = if opacity > 1e-9 {
                    l.map(|v| filmic(exposure * v * inv / opacity) as f32)
                } else {
                    [0.0; 3]
                };
            } else {
                alpha[o] = 1.0;
                colour[o] = c.map(|v| filmic(exposure * v * inv) as f32);
            }
        }
    };
    alpha
        .par_chunks_mut(w as usize)
        .zip(colour.par_chunks_mut(w as usize))
        .enumerate()
        .for_each(|(y, (a, c))| row(y as u32, a, c));
    (alpha, colour)
}

#[cfg(test)]
mod tests;
