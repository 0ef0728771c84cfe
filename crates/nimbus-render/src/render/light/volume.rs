//! The density volume of a lit frame: the chaos game's hits counted per voxel (through the
//! engine's kernel, into the [`VoxelView`] target), smoothed by a Gaussian and scaled to an
//! extinction coefficient.

use glam::{DAffine3, DVec3};

use super::super::chaos::{ChaosJob, Histogram, Progress, run_chaos};
use super::super::target::{Locate, Sink, Target, Visit};
use nimbus_base::Result;
use nimbus_base::rng::WyRand;
use nimbus_geom::geom::Space3;

/// A box of voxels over world space: `dims` voxels of side `voxel`, the box's lowest corner at
/// `origin`. Voxel (i, j, k) is cell `(k * ny + j) * nx + i` and its centre is at
/// `origin + voxel * (i + 0.5, j + 0.5, k + 0.5)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoxelBox {
    /// Voxels along x, y and z.
    pub dims: [usize; 3],
    /// The box's lowest corner, world units.
    pub origin: DVec3,
    /// A voxel's side, world units.
    pub voxel: f64,
}

impl VoxelBox {
    /// The box over `lo..hi` (world units) whose longest side has `longest` voxels.
    pub fn over(lo: DVec3, hi: DVec3, longest: usize) -> VoxelBox {
        let size = (hi - lo).max(DVec3::splat(1e-12));
        let voxel = size.max_element() / longest.max(1) as f64;
        let dims = size
            .to_array()
            .map(|s| ((s / voxel).ceil() as usize).clamp(1, longest));
        VoxelBox {
            dims,
            origin: lo,
            voxel,
        }
    }

    /// Voxels in the box.
    pub fn cells(&self) -> usize {
        self.dims.iter().product()
    }

    /// World coordinates to voxel coordinates (voxel (i, j, k) spans [i, i + 1) and so on).
    pub fn world_to_grid(&self) -> DAffine3 {
        DAffine3::from_scale(DVec3::splat(1.0 / self.voxel))
            * DAffine3::from_translation(-self.origin)
    }

    /// The box's highest corner, world units.
    pub fn max(&self) -> DVec3 {
        self.origin + self.voxel * DVec3::from(self.dims.map(|d| d as f64))
    }
}

/// Counting the chaos game's points per voxel: the 3-D grid as a raster of `nx` by `ny * nz`
/// cells (z-slices stacked), so the engine's driver, merge and memory accounting serve it as
/// they serve a picture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoxelView {
    /// The voxels.
    pub grid: VoxelBox,
}

impl Sink for VoxelView {
    type Space = Space3;
}

impl Target for VoxelView {
    fn to_grid(&self) -> DAffine3 {
        self.grid.world_to_grid()
    }
    fn size(&self) -> (u32, u32) {
        let [nx, ny, nz] = self.grid.dims;
        (nx as u32, (ny * nz) as u32)
    }
    fn locate<V: Visit<Space3>>(&self, visit: V) -> V::Output {
        let [nx, ny, nz] = self.grid.dims;
        visit.visit(&Voxels {
            nx: nx as u32,
            ny: ny as u32,
            size: [nx as f32, ny as f32, nz as f32],
        })
    }
}

/// The voxel of a point in voxel coordinates.
#[derive(Debug, Clone, Copy)]
struct Voxels {
    nx: u32,
    ny: u32,
    size: [f32; 3],
}

impl Locate<[f32; 3]> for Voxels {
    #[inline(always)]
    fn cell(&self, [x, y, z]: [f32; 3], _rng: &mut WyRand, dump: u32) -> u32 {
        // NaN fails every comparison, so a non-finite point is dropped.
        let s = self.size;
        if x >= 0.0 && x < s[0] && y >= 0.0 && y < s[1] && z >= 0.0 && z < s[2] {
            ((z as u32) * self.ny + y as u32) * self.nx + x as u32
        } else {
            dump
        }
    }
}

/// A scalar field on a voxel box (or, with `dims[2] == 1`, on a grid of pixels).
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The voxels.
    pub grid: VoxelBox,
    /// One value per voxel, in cell order.
    pub values: Vec<f32>,
}

/// The density volume of a lit frame: extinction per world unit, and, for a coloured cloud,
/// each voxel's mean colour (linear light), which tints what it scatters.
#[derive(Debug, Clone, PartialEq)]
pub struct Volume {
    /// Extinction coefficient per world unit.
    pub sigma: Field,
    /// Per voxel, the mean colour of its points (white without colour).
    pub tint: Option<Vec<[f32; 3]>>,
}

/// Counts the chaos game's points of `job` per voxel (colour sums beside them when the job has
/// colours): the engine's kernel into [`VoxelView`], so a volume is as reproducible as a frame.
///
/// # Errors
/// As [`run_chaos`].
pub fn count_voxels(job: &ChaosJob<'_, VoxelView>, progress: &dyn Progress) -> Result<Histogram> {
    run_chaos(job, progress)
}

/// A histogram's counts (and mean colours) as a density field on `grid`, smoothed by a
/// Gaussian of `smoothing` voxels and scaled so that the mean over the voxels hit at least once
/// is `extinction`: the look does not depend on the point count. `flip_rows`: the histogram is
/// a picture (top row first), whose rows are y from the top, while fields count y upwards.
pub fn density_volume(
    hist: &Histogram,
    grid: VoxelBox,
    smoothing: f64,
    extinction: f64,
    flip_rows: bool,
) -> Volume {
    let [nx, ny, nz] = grid.dims;
    let cell = |i: usize| {
        if flip_rows {
            let (row, x) = (i / nx, i % nx);
            let (k, j) = (row / ny, row % ny);
            (k * ny + (ny - 1 - j)) * nx + x
        } else {
            i
        }
    };
    let mut counts = vec![0f32; nx * ny * nz];
    let (mut total, mut hit) = (0u64, 0u64);
    for (i, &c) in hist.counts.iter().enumerate() {
        counts[cell(i)] = c as f32;
        total += u64::from(c);
        hit += u64::from(c > 0);
    }
    let mean = if hit == 0 {
        1.0
    } else {
        total as f64 / hit as f64
    };
    let tint = hist.colour.as_ref().map(|sums| {
        let mut tint = vec![[0f32; 3]; nx * ny * nz];
        for (i, s) in sums.iter().enumerate() {
            tint[cell(i)] = s.map(|v| v as f32 / 255.0);
        }
        // Smoothed sums over smoothed counts: the mean colour of the points near a voxel.
        let channels: Vec<Vec<f32>> = (0..3)
            .map(|c| {
                let mut v: Vec<f32> = tint.iter().map(|t| t[c]).collect();
                super::smooth::gaussian(&mut v, grid.dims, smoothing);
                v
            })
            .collect();
        channels
    });
    super::smooth::gaussian(&mut counts, grid.dims, smoothing);
    let tint = tint.map(|ch| {
        counts
            .iter()
            .enumerate()
            .map(|(i, &n)| {
                if n > 0.0 {
                    [ch[0][i] / n, ch[1][i] / n, ch[2][i] / n].map(|v| v.clamp(0.0, 1.0))
                } else {
                    [1.0; 3]
                }
            })
            .collect()
    });
    let scale = (extinction / mean) as f32;
    for v in &mut counts {
        *v *= scale;
    }
    Volume {
        sigma: Field {
            grid,
            values: counts,
        },
        tint,
    }
}

/// A 2-D density (a field with one layer) as the slab `z0 <= z < z0 + layers * voxel` whose
/// density is the same at every depth: a 2-D scene lit as a volume.
pub fn extrude(volume: Volume, layers: usize, z0: f64) -> Volume {
    let layers = layers.max(1);
    let g = volume.sigma.grid;
    let repeat = |v: &[f32]| v.repeat(layers);
    Volume {
        sigma: Field {
            grid: VoxelBox {
                dims: [g.dims[0], g.dims[1], layers],
                origin: DVec3::new(g.origin.x, g.origin.y, z0),
                voxel: g.voxel,
            },
            values: repeat(&volume.sigma.values),
        },
        tint: volume.tint.map(|t| t.repeat(layers)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::NoProgress;
    use nimbus_geom::geom::Ifs;
    use nimbus_geom::geom::space::{SpaceCurve, SpaceCurveSpec};

    #[test]
    fn a_box_takes_the_longest_side_in_voxels() {
        let b = VoxelBox::over(DVec3::ZERO, DVec3::new(4.0, 2.0, 1.0), 64);
        assert_eq!(b.dims, [64, 32, 16]);
        assert_eq!(b.voxel, 4.0 / 64.0);
        let g = b.world_to_grid();
        assert!(
            (g.transform_point3(DVec3::new(4.0, 2.0, 1.0)) - DVec3::new(64.0, 32.0, 16.0)).length()
                < 1e-9
        );
    }

    #[test]
    fn voxels_take_points_inside_only() {
        let v = Voxels {
            nx: 4,
            ny: 3,
            size: [4.0, 3.0, 2.0],
        };
        let mut rng = WyRand::new(1);
        assert_eq!(v.cell([0.5, 0.5, 0.5], &mut rng, 99), 0);
        assert_eq!(v.cell([3.5, 2.5, 1.5], &mut rng, 99), 23);
        for p in [
            [4.0, 0.0, 0.0],
            [0.0, -0.1, 0.0],
            [0.0, 0.0, 2.0],
            [f32::NAN, 0.0, 0.0],
        ] {
            assert_eq!(v.cell(p, &mut rng, 99), 99);
        }
    }

    /// A cubic's points all land in a box around it, the same for any thread count, and the
    /// density's mean over hit voxels is the extinction asked for.
    #[test]
    fn a_curve_s_points_fill_its_voxels_for_any_thread_count() {
        let spec = SpaceCurveSpec {
            name: "c".into(),
            curve: SpaceCurve::Cubic(
                [
                    [-4.0, 1.0, 0.0],
                    [-1.0, 5.0, 3.0],
                    [2.0, -3.0, 4.0],
                    [4.0, 0.0, 1.0],
                ]
                .map(DVec3::from),
            ),
            u: 0.45,
            weight: 1.0,
            colours: [[1.0; 3]; 2],
            blend: 0.5,
        };
        let ifs = Ifs::pool(std::slice::from_ref(&spec)).unwrap();
        let pts = ifs.sample_points(2000, 1);
        let lo = pts.iter().fold(DVec3::INFINITY, |a, p| a.min(*p)) - DVec3::splat(1.5);
        let hi = pts.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p)) + DVec3::splat(1.5);
        let grid = VoxelBox::over(lo, hi, 40);
        let job = |threads| ChaosJob {
            maps: ifs.maps(),
            probabilities: ifs.probabilities(),
            target: VoxelView { grid },
            points: 300_000,
            warmup: 40,
            seed: 4,
            frame: 0,
            threads,
            colours: None,
        };
        let one = count_voxels(&job(1), &NoProgress).unwrap();
        assert_eq!(one, count_voxels(&job(2), &NoProgress).unwrap());
        assert_eq!(one, count_voxels(&job(3), &NoProgress).unwrap());
        assert_eq!(one.total(), 300_000);
        let v = density_volume(&one, grid, 0.0, 2.5, false);
        let hit: Vec<f32> = v
            .sigma
            .values
            .iter()
            .copied()
            .filter(|&s| s > 0.0)
            .collect();
        let mean = hit.iter().map(|&s| f64::from(s)).sum::<f64>() / hit.len() as f64;
        assert!((mean - 2.5).abs() < 1e-4, "mean {mean}");
        // Smoothing keeps the total (the kernel is normalised, the box has room around it).
        let smooth = density_volume(&one, grid, 1.5, 2.5, false);
        let sum = |v: &Volume| v.sigma.values.iter().map(|&s| f64::from(s)).sum::<f64>();
        assert!((sum(&smooth) / sum(&v) - 1.0).abs() < 1e-2);
    }
}
