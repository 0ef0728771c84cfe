//! Turbulence: the density eroded by a seeded fractal noise, as cloud modellers break up a
//! base shape with detail noise (Schneider 2015's erosion of the base density by fractal
//! noise, Houdini's cloud noise). The attractor gives the cloud its shape and its large
//! scales; the noise gives the small scales a turbulent medium has and a smoothed count field
//! lacks.
//!
//! The noise is fractional Brownian motion (fBm): octaves of gradient noise, each at twice the
//! frequency and `roughness` times the amplitude of the one before, from `scale` world units
//! down to the voxel. The level sets of such a field have the fractal dimension
//! `2 + log2(roughness)` (Hurst exponent `-log2(roughness)`), so the rougher the noise, the
//! rougher the cloud's outline where the eroded density falls to nothing. The outline measured
//! on a picture comes out lower than the noise's own (its smallest scales are smoothed by the
//! voxels and the density's own edge takes part): the default 0.78 (noise dimension 1.64)
//! gives the bundled clouds outlines near the 1.35 Lovejoy 1982 measured for real ones. The erosion subtracts, as
//! Schneider's remap of the base shape by the detail noise does: `max(0, sigma - a * mean *
//! max(0, (g + 1) / 2))` for the unit-variance noise `g`, the amount `a` and the mean density,
//! so a thick core keeps its density while thin parts, near the edges and between the
//! strands, are eaten away where the noise is high. (A multiplicative erosion was tried: it
//! moved a sharp edge by a voxel or two, too little to roughen it; scaling by `1 + a g` holed
//! the core as much as the edges.)
//!
//! The noise lives in world coordinates: the same point of space has the same noise in every
//! frame, so an animation does not flicker, and it depends on the seed only, never on the
//! thread count or the machine (integer hashing and basic IEEE arithmetic).

use glam::DVec3;
use rayon::prelude::*;

use super::volume::Field;

/// The erosion of one frame's density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turbulence {
    /// The noise's strength, the standard deviation of the log of the erosion factor (0: none).
    pub amount: f64,
    /// The largest noise feature, world units.
    pub scale: f64,
    /// Each octave's amplitude over the one before, in (0, 1): the rougher, the higher.
    pub roughness: f64,
    /// The noise's seed.
    pub seed: u64,
}

/// The most octaves of noise, whatever the ratio of the scale to the voxel.
const MAX_OCTAVES: usize = 12;

/// The standard deviation of one octave of gradient noise, measured (a test checks it), so
/// that the fBm has unit variance.
const OCTAVE_STD: f64 = 0.268;

impl Turbulence {
    /// Octaves from the scale down to two voxels `voxel` (world units): a finer octave would
    /// not be resolved by the trilinear reads of the march.
    fn octaves(&self, voxel: f64) -> usize {
        let ratio = self.scale / (2.0 * voxel).max(1e-300);
        if ratio.is_finite() && ratio > 1.0 {
            (ratio.log2().ceil() as usize + 1).clamp(1, MAX_OCTAVES)
        } else {
            1
        }
    }

    /// The noise with `octaves` octaves, ready to evaluate.
    pub fn fbm(&self, octaves: usize) -> Fbm {
        let gain = self.roughness.clamp(0.01, 0.99);
        let mut rng = mix(self.seed);
        let mut next = || {
            rng = mix(rng.wrapping_add(0x9e37_79b9_7f4a_7c15));
            rng
        };
        // A permutation of 0..256 by a seeded Fisher-Yates shuffle, stored twice so that the
        // nested lookups need no wrapping.
        let mut perm: Vec<u8> = (0..=255).collect();
        for i in (1..256).rev() {
            perm.swap(i, (next() % (i as u64 + 1)) as usize);
        }
        perm.extend_from_within(..);
        let (mut amplitude, mut power) = (1.0, 0.0);
        let mut layers = Vec::with_capacity(octaves);
        for o in 0..octaves {
            // Each octave is shifted by its own offset, so the lattices of the octaves do not
            // line up.
            let shift = DVec3::new(unit(next()), unit(next()), unit(next())) * 256.0;
            layers.push((
                f64::from(1u32 << o) / self.scale.max(1e-300),
                shift,
                amplitude,
            ));
            power += amplitude * amplitude;
            amplitude *= gain;
        }
        Fbm {
            perm,
            layers,
            norm: 1.0 / (power.sqrt() * OCTAVE_STD),
        }
    }

    /// Erodes `field` in place (voxel centres in world coordinates), whose mean density is
    /// `mean` (extinction per world unit). Voxels too thin to dim a ray are left alone.
    pub fn erode(&self, field: &mut Field, mean: f64) {
        if self.amount <= 0.0 || self.scale.is_nan() || self.scale <= 0.0 {
            return;
        }
        let g = field.grid;
        let [nx, ny, _] = g.dims;
        let fbm = self.fbm(self.octaves(g.voxel));
        let a = self.amount;
        let floor = (super::march::NEGLIGIBLE / g.voxel) as f32;
        field
            .values
            .par_chunks_mut(nx)
            .enumerate()
            .with_max_len(8)
            .for_each(|(r, row)| {
                let (j, k) = (r % ny, r / ny);
                for (i, v) in row.iter_mut().enumerate() {
                    if *v <= floor {
                        continue;
                    }
                    let centre = g.origin
                        + g.voxel * DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5);
                    let bite = (a * mean * 0.5 * (fbm.at(centre) + 1.0)).max(0.0);
                    *v = (f64::from(*v) - bite).max(0.0) as f32;
                }
            });
    }
}

/// Fractal noise of one seed: its permutation table and, per octave, its frequency (per world
/// unit), its lattice offset and its amplitude.
pub struct Fbm {
    perm: Vec<u8>,
    layers: Vec<(f64, DVec3, f64)>,
    norm: f64,
}

impl Fbm {
    /// The unit-variance noise at world point `p`.
    pub fn at(&self, p: DVec3) -> f64 {
        let mut sum = 0.0;
        for &(frequency, shift, amplitude) in &self.layers {
            sum += amplitude * self.gradient(p * frequency + shift);
        }
        sum * self.norm
    }

    /// Gradient noise at `p` (lattice units): zero at every lattice point, each lattice point's
    /// gradient picked by the permutation table, blended by the quintic fade. The lattice
    /// repeats every 256 cells.
    fn gradient(&self, p: DVec3) -> f64 {
        let cell = p.floor();
        let f = p - cell;
        let fade = |t: f64| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
        let (u, v, w) = (fade(f.x), fade(f.y), fade(f.z));
        let wrap = |c: f64| (c as i64 & 255) as usize;
        let (x0, y0, z0) = (wrap(cell.x), wrap(cell.y), wrap(cell.z));
        let perm = &self.perm;
        let corner = |dx: usize, dy: usize, dz: usize| {
            let h = perm[perm[perm[x0 + dx] as usize + y0 + dy] as usize + z0 + dz];
            let g = GRADIENTS[usize::from(h) % 12];
            let d = f - DVec3::new(dx as f64, dy as f64, dz as f64);
            g[0] * d.x + g[1] * d.y + g[2] * d.z
        };
        let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
        let x00 = lerp(corner(0, 0, 0), corner(1, 0, 0), u);
        let x10 = lerp(corner(0, 1, 0), corner(1, 1, 0), u);
        let x01 = lerp(corner(0, 0, 1), corner(1, 0, 1), u);
        let x11 = lerp(corner(0, 1, 1), corner(1, 1, 1), u);
        lerp(lerp(x00, x10, v), lerp(x01, x11, v), w)
    }
}

/// A 64-bit mix (the SplitMix64 finaliser).
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A hash in [0, 1).
fn unit(h: u64) -> f64 {
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// The 12 edge directions of a cube: the gradients of Perlin's improved noise.
const GRADIENTS: [[f64; 3]; 12] = [
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [-1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [-1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, -1.0, 1.0],
    [0.0, 1.0, -1.0],
    [0.0, -1.0, -1.0],
];

#[cfg(test)]
mod tests {
    use super::super::volume::VoxelBox;
    use super::*;

    fn turbulence(amount: f64) -> Turbulence {
        Turbulence {
            amount,
            scale: 4.0,
            roughness: 0.78,
            seed: 7,
        }
    }

    #[test]
    fn the_noise_has_zero_mean_and_unit_variance() {
        let fbm = turbulence(1.0).fbm(6);
        let (mut sum, mut sq, n) = (0.0, 0.0, 40_000);
        for i in 0..n {
            let h = mix(i as u64);
            let p = DVec3::new(unit(h), unit(mix(h)), unit(mix(h ^ 5))) * 200.0;
            let g = fbm.at(p);
            sum += g;
            sq += g * g;
        }
        let mean = sum / f64::from(n);
        let std = (sq / f64::from(n) - mean * mean).sqrt();
        assert!(mean.abs() < 0.05, "mean {mean}");
        assert!((std - 1.0).abs() < 0.1, "std {std}");
    }

    #[test]
    fn gradient_noise_vanishes_on_the_lattice_and_varies_between() {
        let (one, other) = (turbulence(1.0).fbm(1), {
            let mut t = turbulence(1.0);
            t.seed = 8;
            t.fbm(1)
        });
        for (x, y, z) in [
            (0.0, 0.0, 0.0),
            (3.0, -2.0, 5.0),
            (-7.0, 1.0, -1.0),
            (300.0, 2.0, 9.0),
        ] {
            assert_eq!(one.gradient(DVec3::new(x, y, z)), 0.0);
        }
        let p = DVec3::new(0.3, 0.6, 0.2);
        assert!(one.gradient(p) != 0.0 && one.gradient(p) != other.gradient(p));
    }

    #[test]
    fn erosion_eats_thin_density_keeps_thick_density_and_leaves_empty_space_empty() {
        let grid = VoxelBox {
            dims: [48, 48, 48],
            origin: DVec3::splat(-6.0),
            voxel: 0.25,
        };
        // Thin (the mean density) in the lower half, thick (20 times it) in the upper half.
        let n = grid.cells();
        let mut values: Vec<f32> = (0..n).map(|i| if i < n / 2 { 1.0 } else { 20.0 }).collect();
        values[0] = 0.0;
        let mut field = Field { grid, values };
        turbulence(1.0).erode(&mut field, 1.0);
        assert_eq!(field.values[0], 0.0);
        let (thin, thick) = field.values.split_at(n / 2);
        let gone = thin.iter().filter(|&&v| v == 0.0).count() as f64 / thin.len() as f64;
        // The thin half goes where g > 1 (about 16 % of a unit normal), and thins elsewhere.
        assert!((0.08..0.3).contains(&gone), "thin voxels eaten: {gone}");
        assert!(thin.iter().all(|&v| v <= 1.0));
        assert!(
            thick.iter().all(|&v| v > 17.0),
            "a thick core keeps its density"
        );
        // No erosion at amount 0.
        let mut same = Field {
            grid,
            values: vec![1.0f32; n],
        };
        turbulence(0.0).erode(&mut same, 1.0);
        assert!(same.values.iter().all(|&v| v == 1.0));
    }
}
