//! The view march: each pixel's ray through the density volume, gathering the sunlight and
//! skylight its voxels scatter toward the eye (single scattering with the shadow volumes, plus
//! a few octaves of multiple scattering), attenuated on the way, over the sky behind.
//!
//! Per step of length Δ through extinction σ, the exact segment form (Hillaire 2016) adds
//! `T · S · (1 − e^(−σΔ))` to the radiance, `S` being the in-scattered radiance per unit of
//! extinction, and multiplies the view transmittance `T` by `e^(−σΔ)`, so the result does not
//! depend on the step length where σ is constant. Empty bricks of the volume are skipped.

use glam::{DVec3, Vec3, Vec4, Vec4Swizzles};
use rayon::prelude::*;

use super::phase::Phase;
use super::volume::{Field, Volume};
use crate::render::target::exp2_neg;

/// How each pixel's ray leaves the eye: pixel (x, y)'s centre is at (x + 0.5, y + 0.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rays {
    /// Parallel rays along `dir` (an orthographic camera): pixel (px, py) lies on the line
    /// through `corner + px * dx + py * dy`.
    Parallel {
        /// Where the image's top-left corner is, world units.
        corner: DVec3,
        /// One pixel to the right.
        dx: DVec3,
        /// One pixel down.
        dy: DVec3,
        /// The direction every ray travels (unit).
        dir: DVec3,
    },
    /// Rays from `eye` (a perspective camera) along `corner + px * dx + py * dy`, normalised.
    Perspective {
        /// The eye.
        eye: DVec3,
        /// The direction of the image's top-left corner (not unit).
        corner: DVec3,
        /// One pixel to the right.
        dx: DVec3,
        /// One pixel down.
        dy: DVec3,
    },
}

impl Rays {
    /// The ray through pixel position (px, py): its origin and unit direction, and whether it
    /// extends behind the origin (parallel rays see the whole line, as the unlit projection
    /// does).
    fn ray(&self, px: f64, py: f64) -> (DVec3, DVec3, bool) {
        match *self {
            Rays::Parallel {
                corner,
                dx,
                dy,
                dir,
            } => (corner + px * dx + py * dy, dir, true),
            Rays::Perspective {
                eye,
                corner,
                dx,
                dy,
            } => (eye, (corner + px * dx + py * dy).normalize(), false),
        }
    }
}

/// The light at one frame, in linear radiance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lighting {
    /// Unit direction toward the sun, world.
    pub to_sun: DVec3,
    /// The sun's irradiance per channel (intensity times colour).
    pub sun: [f64; 3],
    /// The ambient (sky) radiance each point receives before the cloud above dims it.
    pub ambient: [f64; 3],
    /// The sky behind the cloud at the top and at the bottom of the image.
    pub zenith: [f64; 3],
    /// The sky at the bottom of the image.
    pub horizon: [f64; 3],
    /// Scattering over extinction, in [0, 1].
    pub albedo: f64,
    /// The phase function.
    pub phase: Phase,
    /// Scattering octaves (1: single scattering only).
    pub octaves: u32,
}

/// A marched image: per pixel the radiance the cloud sends toward the eye (sky excluded) and
/// the transmittance along the ray.
#[derive(Debug, Clone, PartialEq)]
pub struct Marched {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Radiance scattered toward the eye, linear.
    pub radiance: Vec<[f32; 3]>,
    /// Transmittance along the ray, in [0, 1].
    pub transmittance: Vec<f32>,
}

impl Marched {
    /// The sky behind pixel row `y` of an image `height` rows tall: the zenith colour at the
    /// top, the horizon's at the bottom.
    pub fn sky(light: &Lighting, y: u32, height: u32) -> [f32; 3] {
        let s = 1.0 - (f64::from(y) + 0.5) / f64::from(height.max(1));
        std::array::from_fn(|c| {
            (light.horizon[c] + (light.zenith[c] - light.horizon[c]) * s) as f32
        })
    }
}

/// Steps per voxel of the view march.
const STEPS_PER_VOXEL: f32 = 1.0;
/// Voxels per side of a brick of the empty-space skip.
const BRICK: usize = 8;
/// The view transmittance below which a ray stops: what lies behind adds under 1e-4.
const OPAQUE: f32 = 1e-4;

/// The shadow volumes and the skip grid the march reads.
pub(super) struct Lit<'a> {
    /// The extinction and tint.
    pub(super) volume: &'a Volume,
    /// Optical depth toward the sun.
    pub(super) to_sun: &'a Field,
    /// Optical depth toward the zenith (the cloud above).
    pub(super) above: &'a Field,
}

/// Per voxel, what a step of the march reads: the extinction, and the radiance the voxel
/// scatters toward the eye per unit of extinction (sunlight through its shadow, in a few
/// octaves, and skylight through the cloud above, tinted by its colour): one trilinear read.
///
/// The direction toward the eye is fixed per voxel (the parallel rays' direction, or the
/// direction from the voxel to a perspective camera's eye), so the in-scattered light is
/// computed once per voxel instead of once per step of every ray that crosses it.
///
/// The cells are stored in tiles of 4³ (a tile is 1 KiB), tiles in x, y, z order, so the
/// eight corners of a read, and the reads of neighbouring rays, mostly share a few cache lines
/// whatever the direction of the rays.
struct Source {
    dims: [usize; 3],
    /// Tiles along x and y.
    tiles: [usize; 2],
    cells: Vec<Vec4>,
}

/// Voxels per side of a tile of [`Source`].
const TILE: usize = 4;

impl Source {
    /// The position in `cells` of voxel (i, j, k): a sum of one term per axis, so a neighbour's
    /// position is this one's plus a per-axis offset.
    #[inline(always)]
    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        let [tx, ty] = self.tiles;
        let t3 = TILE * TILE * TILE;
        (i / TILE) * t3
            + i % TILE
            + (j / TILE) * tx * t3
            + (j % TILE) * TILE
            + (k / TILE) * tx * ty * t3
            + (k % TILE) * TILE * TILE
    }

    /// The offsets from voxel (x0, y0, z0) to its +x, +y and +z neighbours (0 at the last
    /// voxel of an axis: reads clamp to the box).
    #[inline(always)]
    fn steps(&self, x0: usize, y0: usize, z0: usize) -> (usize, usize, usize) {
        let [nx, ny, nz] = self.dims;
        let [tx, ty] = self.tiles;
        let t3 = TILE * TILE * TILE;
        let step = |v: usize, n: usize, within: usize, across: usize| {
            if v + 1 >= n {
                0
            } else if v % TILE != TILE - 1 {
                within
            } else {
                across - (TILE - 1) * within
            }
        };
        (
            step(x0, nx, 1, t3),
            step(y0, ny, TILE, tx * t3),
            step(z0, nz, TILE * TILE, tx * ty * t3),
        )
    }
}

/// Entries of the phase table of a perspective camera, over cos theta in [-1, 1].
const PHASE_TABLE: usize = 4096;

/// Phase times octave energy, per octave: one row for parallel rays, a table over cos theta for
/// a perspective camera.
struct Phases {
    octaves: usize,
    rows: Vec<[f32; 8]>,
}

impl Phases {
    fn new(light: &Lighting, cos: Option<f64>) -> Phases {
        let octaves = light.octaves.clamp(1, 8) as usize;
        let row = |c: f64| {
            let mut r = [0f32; 8];
            let (mut scale, mut energy) = (1.0, 1.0);
            for v in r.iter_mut().take(octaves) {
                *v = (energy * light.phase.eval(c, scale)) as f32;
                scale *= 0.5;
                energy *= 0.5;
            }
            r
        };
        let rows = match cos {
            Some(c) => vec![row(c)],
            None => (0..PHASE_TABLE)
                .map(|i| row(-1.0 + 2.0 * i as f64 / (PHASE_TABLE - 1) as f64))
                .collect(),
        };
        Phases { octaves, rows }
    }

    /// The row for cos theta `c` (linear between table entries).
    #[inline(always)]
    fn at(&self, c: f32) -> [f32; 8] {
        if self.rows.len() == 1 {
            return self.rows[0];
        }
        let x = ((c.clamp(-1.0, 1.0) + 1.0) * 0.5 * (PHASE_TABLE - 1) as f32)
            .min((PHASE_TABLE - 1) as f32);
        let i = (x as usize).min(PHASE_TABLE - 2);
        let w = x - i as f32;
        let (a, b) = (&self.rows[i], &self.rows[i + 1]);
        std::array::from_fn(|k| a[k] + (b[k] - a[k]) * w)
    }
}

impl Source {
    fn new(lit: &Lit<'_>, light: &Lighting, rays: &Rays, bricks: &Bricks) -> Source {
        let sigma = &lit.volume.sigma;
        let g = sigma.grid;
        let [nx, ny, _] = g.dims;
        let to_sun = light.to_sun.as_vec3();
        let (parallel, eye) = match *rays {
            Rays::Parallel { dir, .. } => (Some(dir.as_vec3()), Vec3::ZERO),
            Rays::Perspective { eye, .. } => (None, ((eye - g.origin) / g.voxel).as_vec3()),
        };
        let phases = Phases::new(light, parallel.map(|d| f64::from(to_sun.dot(d))));
        let sun = Vec3::from(light.sun.map(|v| v as f32));
        let ambient = Vec3::from(light.ambient.map(|v| v as f32));
        let albedo = light.albedo as f32;
        let nz = g.dims[2];
        let tiles = [nx.div_ceil(TILE), ny.div_ceil(TILE)];
        let tz = nz.div_ceil(TILE);
        let t3 = TILE * TILE * TILE;
        let mut cells = vec![Vec4::ZERO; tiles[0] * tiles[1] * tz * t3];
        cells
            .par_chunks_mut(t3)
            .enumerate()
            // Tiles of empty bricks cost nothing: small tasks keep the threads even.
            .with_max_len(64)
            .for_each(|(tile, out)| {
                let (bx, by, bz) = (
                    tile % tiles[0],
                    (tile / tiles[0]) % tiles[1],
                    tile / (tiles[0] * tiles[1]),
                );
                for (l, cell) in out.iter_mut().enumerate() {
                    let (i, j, k) = (
                        bx * TILE + l % TILE,
                        by * TILE + (l / TILE) % TILE,
                        bz * TILE + l / (TILE * TILE),
                    );
                    if i >= nx || j >= ny || k >= nz {
                        continue;
                    }
                    let centre = Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5);
                    if !bricks.occupied(centre) {
                        continue;
                    }
                    let at = (k * ny + j) * nx + i;
                    let d = parallel.unwrap_or_else(|| (centre - eye).normalize_or_zero());
                    let p = phases.at(to_sun.dot(d));
                    // Octave i: shadow extinction halved i times (e^(-tau / 2) is the square root
                    // of e^(-tau), exact in IEEE arithmetic); energy and lobes are in the row.
                    let mut shadow = exp_neg(lit.to_sun.values[at]);
                    let mut sunlit = 0f32;
                    for &pk in p.iter().take(phases.octaves) {
                        sunlit += shadow * pk;
                        shadow = shadow.sqrt();
                    }
                    let sky = exp_neg(lit.above.values[at]);
                    let tint = lit
                        .volume
                        .tint
                        .as_ref()
                        .map_or(Vec3::ONE, |t| Vec3::from(t.at(i, j, k)));
                    let j = albedo * tint * (sun * sunlit + ambient * sky);
                    *cell = Vec4::new(sigma.values[at], j.x, j.y, j.z);
                }
            });
        Source {
            dims: g.dims,
            tiles,
            cells,
        }
    }
}

/// Marches every pixel of a `width` x `height` image, on the current rayon pool.
pub(super) fn march(
    lit: &Lit<'_>,
    light: &Lighting,
    rays: &Rays,
    width: u32,
    height: u32,
) -> Marched {
    let bricks = Bricks::new(&lit.volume.sigma);
    let source = Source::new(lit, light, rays, &bricks);
    let g = lit.volume.sigma.grid;
    let n = width as usize * height as usize;
    let mut radiance = vec![[0f32; 3]; n];
    let mut transmittance = vec![1f32; n];
    radiance
        .par_chunks_mut(width as usize)
        .zip(transmittance.par_chunks_mut(width as usize))
        .enumerate()
        // One row per task: rows through the cloud cost far more than rows of sky, and rayon's
        // default split (a few long runs of rows) leaves a thread idle while another finishes.
        .with_max_len(1)
        .for_each(|(y, (rad, tr))| {
            for x in 0..width as usize {
                let (o, d, both) = rays.ray(x as f64 + 0.5, y as f64 + 0.5);
                let og = ((o - g.origin) / g.voxel).as_vec3();
                let (l, t) = march_ray(&source, &bricks, g.voxel as f32, og, d.as_vec3(), both);
                rad[x] = l;
                tr[x] = t;
            }
        });
    Marched {
        width,
        height,
        radiance,
        transmittance,
    }
}

/// The optical depth across one voxel below which the skip treats it as empty space: a brick
/// of such voxels dims a ray by under 0.1 %, and the smoothing's far tails are skipped.
pub(super) const NEGLIGIBLE: f64 = 1e-4;

/// Per brick of voxels, whether any extinction worth marching reaches into it (trilinear reads
/// reach one voxel beyond a brick).
struct Bricks {
    dims: [usize; 3],
    occupied: Vec<bool>,
}

impl Bricks {
    fn new(sigma: &Field) -> Bricks {
        let [nx, ny, nz] = sigma.grid.dims;
        let dims = [nx, ny, nz].map(|n| n.div_ceil(BRICK));
        let floor = (NEGLIGIBLE / sigma.grid.voxel) as f32;
        // A brick is occupied when a voxel it holds, or one a voxel beyond its faces (what its
        // trilinear reads reach), has extinction above the floor.
        let span = |b: usize, n: usize| (b * BRICK).saturating_sub(1)..((b + 1) * BRICK + 1).min(n);
        let occupied = (0..dims.iter().product::<usize>())
            .into_par_iter()
            .map(|b| {
                let (bx, by, bz) = (
                    b % dims[0],
                    (b / dims[0]) % dims[1],
                    b / (dims[0] * dims[1]),
                );
                span(bz, nz).any(|k| {
                    span(by, ny).any(|j| {
                        let row = &sigma.values[(k * ny + j) * nx..][..nx];
                        row[span(bx, nx)].iter().any(|&v| v > floor)
                    })
                })
            })
            .collect();
        Bricks { dims, occupied }
    }

    /// Whether the brick holding grid point `p` (voxel units) may have extinction.
    fn occupied(&self, p: Vec3) -> bool {
        let b = [p.x, p.y, p.z].map(|v| (v.max(0.0) as usize) / BRICK);
        let [bx, by, bz] = [0, 1, 2].map(|a| b[a].min(self.dims[a] - 1));
        self.occupied[(bz * self.dims[1] + by) * self.dims[0] + bx]
    }
}

/// e^(-x) for x >= 0 from basic IEEE arithmetic (the same on every machine).
#[inline(always)]
fn exp_neg(x: f32) -> f32 {
    exp2_neg(x * std::f32::consts::LOG2_E)
}

/// Trilinear read at grid point `p` (voxel units; voxel centres at i + 0.5), with indices
/// clamped to the box so a uniform box stays uniform up to its faces.
#[inline(always)]
fn sample(f: &Source, p: Vec3) -> Vec4 {
    let [nx, ny, nz] = f.dims;
    let q = p - Vec3::splat(0.5);
    let hi = Vec3::new((nx - 1) as f32, (ny - 1) as f32, (nz - 1) as f32);
    let v = q.clamp(Vec3::ZERO, hi);
    // v >= 0: truncation is the floor (and, unlike `floor` on baseline x86-64, no libm call).
    let (x0, y0, z0) = (v.x as usize, v.y as usize, v.z as usize);
    let w = v - Vec3::new(x0 as f32, y0 as f32, z0 as f32);
    let (dx, dy, dz) = f.steps(x0, y0, z0);
    let base = f.index(x0, y0, z0);
    let c = &f.cells;
    let lerp = |a: Vec4, b: Vec4, t: f32| a + (b - a) * t;
    let x00 = lerp(c[base], c[base + dx], w.x);
    let x10 = lerp(c[base + dy], c[base + dy + dx], w.x);
    let x01 = lerp(c[base + dz], c[base + dz + dx], w.x);
    let x11 = lerp(c[base + dz + dy], c[base + dz + dy + dx], w.x);
    lerp(lerp(x00, x10, w.y), lerp(x01, x11, w.y), w.z)
}

/// Where a line `o + t d` (grid units) is inside the box [0, n) on every axis: `(t0, t1)`, or
/// `None` when it misses.
fn clip(o: Vec3, d: Vec3, dims: [usize; 3], both: bool) -> Option<(f32, f32)> {
    let (mut t0, mut t1) = (if both { f32::NEG_INFINITY } else { 0.0 }, f32::INFINITY);
    for a in 0..3 {
        let n = dims[a] as f32;
        if d[a].abs() < 1e-12 {
            if o[a] < 0.0 || o[a] >= n {
                return None;
            }
            continue;
        }
        let (mut lo, mut hi) = ((0.0 - o[a]) / d[a], (n - o[a]) / d[a]);
        if lo > hi {
            std::mem::swap(&mut lo, &mut hi);
        }
        t0 = t0.max(lo);
        t1 = t1.min(hi);
    }
    (t0 < t1).then_some((t0, t1))
}

/// Where a ray at `p` going `d` leaves the brick that holds `p` (grid units along the ray).
fn brick_exit(p: Vec3, d: Vec3) -> f32 {
    let mut t = f32::INFINITY;
    for a in 0..3 {
        if d[a].abs() < 1e-12 {
            continue;
        }
        let b = (p[a] / BRICK as f32).floor() * BRICK as f32;
        let face = if d[a] > 0.0 { b + BRICK as f32 } else { b };
        t = t.min((face - p[a]) / d[a]);
    }
    t.max(0.0)
}

/// One ray from `og` along `dg` (grid units, unit direction) through voxels of side `world`:
/// the radiance it gathers and its transmittance.
fn march_ray(
    source: &Source,
    bricks: &Bricks,
    world: f32,
    og: Vec3,
    dg: Vec3,
    both: bool,
) -> ([f32; 3], f32) {
    let Some((t0, t1)) = clip(og, dg, source.dims, both) else {
        return ([0.0; 3], 1.0);
    };
    let h = 1.0 / STEPS_PER_VOXEL;
    let (mut l, mut tr) = (Vec3::ZERO, 1f32);
    let mut t = t0;
    while t < t1 {
        let p = og + dg * t;
        if !bricks.occupied(p) {
            t += brick_exit(p, dg).max(h * 0.25) + 1e-3;
            continue;
        }
        let len = h.min(t1 - t);
        let read = sample(source, og + dg * (t + 0.5 * len));
        t += h;
        if read.x <= 0.0 {
            continue;
        }
        let absorbed = 1.0 - exp_neg(read.x * len * world);
        l += (tr * absorbed) * read.yzw();
        tr *= 1.0 - absorbed;
        if tr < OPAQUE {
            break;
        }
    }
    (l.to_array(), tr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_through_the_box_is_clipped_to_its_faces() {
        let (t0, t1) = clip(Vec3::new(-2.0, 1.0, 1.0), Vec3::X, [4, 2, 2], false).unwrap();
        assert_eq!((t0, t1), (2.0, 6.0));
        assert!(clip(Vec3::new(-2.0, 5.0, 1.0), Vec3::X, [4, 2, 2], true).is_none());
        let (t0, _) = clip(Vec3::new(1.0, 1.0, 1.0), Vec3::X, [4, 2, 2], true).unwrap();
        assert_eq!(t0, -1.0);
    }

    #[test]
    fn a_trilinear_read_of_a_uniform_box_is_uniform_to_its_faces() {
        let source = Source {
            dims: [3, 3, 3],
            tiles: [1, 1],
            cells: vec![Vec4::new(2.0, 1.0, 0.5, 0.25); 64],
        };
        for p in [
            [0.0, 0.0, 0.0],
            [2.99, 1.5, 0.2],
            [1.2, 2.7, 2.99],
            [-1.0, 9.0, 1.0],
        ] {
            assert_eq!(
                sample(&source, Vec3::from(p)),
                Vec4::new(2.0, 1.0, 0.5, 0.25)
            );
        }
    }

    #[test]
    fn tiled_positions_are_one_to_one_and_neighbours_are_one_step_away() {
        let source = Source {
            dims: [9, 6, 5],
            tiles: [3, 2],
            cells: Vec::new(),
        };
        let mut seen = std::collections::HashSet::new();
        for k in 0..5 {
            for j in 0..6 {
                for i in 0..9 {
                    let at = source.index(i, j, k);
                    assert!(at < 3 * 2 * 2 * 64 && seen.insert(at));
                    let (dx, dy, dz) = source.steps(i, j, k);
                    let n =
                        |a: usize, b: usize, c: usize| source.index(a.min(8), b.min(5), c.min(4));
                    assert_eq!(at + dx, n(i + 1, j, k));
                    assert_eq!(at + dy, n(i, j + 1, k));
                    assert_eq!(at + dz, n(i, j, k + 1));
                }
            }
        }
    }
}
