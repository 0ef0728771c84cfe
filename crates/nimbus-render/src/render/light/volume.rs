//! The density volume of a lit frame: the chaos game's hits counted per voxel (through the
//! engine's kernel, into the [`VoxelView`] target), smoothed by a Gaussian and scaled to an
//! extinction coefficient.

use glam::{DAffine3, DVec3};
use rayon::prelude::*;

use super::super::chaos::Histogram;
use super::super::target::{Locate, Sink, Target, Visit};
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
/// the mean colour (linear light) of the points near each voxel, which tints what it scatters.
#[derive(Debug, Clone, PartialEq)]
pub struct Volume {
    /// Extinction coefficient per world unit.
    pub sigma: Field,
    /// The colours, on the same box or a coarser one.
    pub tint: Option<Tint>,
}

/// Mean colours on a grid `2^shift` times coarser than the volume's (colour varies slowly, and
/// colour sums cost six times the memory of counts); voxel (i, j, k) reads cell
/// (i >> shift, j >> shift, k >> shift), clamped to the grid (a slab's one layer serves all).
#[derive(Debug, Clone, PartialEq)]
pub struct Tint {
    /// Cells along x, y and z.
    pub dims: [usize; 3],
    /// Voxels per cell along each side, as a power of two.
    pub shift: u32,
    /// The mean colour per cell, linear.
    pub values: Vec<[f32; 3]>,
}

impl Tint {
    /// The colour of voxel (i, j, k) of the volume.
    #[inline(always)]
    pub fn at(&self, i: usize, j: usize, k: usize) -> [f32; 3] {
        let [tx, ty, tz] = self.dims;
        let (a, b, c) = (
            (i >> self.shift).min(tx - 1),
            (j >> self.shift).min(ty - 1),
            (k >> self.shift).min(tz - 1),
        );
        self.values[(c * ty + b) * tx + a]
    }
}

/// The box of `grid` with cells twice as large (the same corner).
pub fn halved(grid: VoxelBox) -> VoxelBox {
    VoxelBox {
        dims: grid.dims.map(|d| d.div_ceil(2)),
        origin: grid.origin,
        voxel: 2.0 * grid.voxel,
    }
}

/// The cell order of a histogram on `dims` as a field's: a picture's rows (top row first) are y
/// from the top, a field's from the bottom.
fn field_cell(dims: [usize; 3], flip_rows: bool) -> impl Fn(usize) -> usize {
    let [nx, ny, _] = dims;
    move |i| {
        if flip_rows {
            let (row, x) = (i / nx, i % nx);
            let (k, j) = (row / ny, row % ny);
            (k * ny + (ny - 1 - j)) * nx + x
        } else {
            i
        }
    }
}

/// A histogram's counts as a density field on `grid`, smoothed by a Gaussian of `smoothing`
/// voxels and scaled so that the mean over the voxels hit at least once is `extinction`: the
/// look does not depend on the point count. `colour`: a histogram with colour sums (on `grid`
/// or a coarser box, `2^shift` voxels per cell) whose smoothed sums over smoothed counts are
/// the tint. `flip_rows`: the histograms are pictures (see [`field_cell`]).
pub fn density_volume(
    hist: &Histogram,
    grid: VoxelBox,
    colour: Option<(&Histogram, VoxelBox, u32)>,
    smoothing: f64,
    extinction: f64,
    flip_rows: bool,
) -> Volume {
    let [nx, ny, _] = grid.dims;
    let mut counts = vec![0f32; grid.cells()];
    // Row by row (a picture's rows reversed within each layer), in parallel.
    counts.par_chunks_mut(nx).enumerate().for_each(|(r, row)| {
        let (k, j) = (r / ny, r % ny);
        let src = if flip_rows { k * ny + (ny - 1 - j) } else { r };
        for (v, &c) in row.iter_mut().zip(&hist.counts[src * nx..][..nx]) {
            *v = c as f32;
        }
    });
    let total: u64 = hist.counts.par_iter().map(|&c| u64::from(c)).sum();
    let hit = hist.counts.par_iter().filter(|&&c| c > 0).count() as u64;
    let mean = if hit == 0 {
        1.0
    } else {
        total as f64 / hit as f64
    };
    let tint = colour.and_then(|(h, box_, shift)| tint(h, box_, shift, smoothing, flip_rows));
    super::smooth::gaussian(&mut counts, grid.dims, smoothing);
    let scale = (extinction / mean) as f32;
    counts.par_iter_mut().for_each(|v| *v *= scale);
    Volume {
        sigma: Field {
            grid,
            values: counts,
        },
        tint,
    }
}

/// The mean colours of a colour histogram on `grid`: its sums and counts smoothed alike (by
/// `smoothing` voxels of the volume, so `smoothing / 2^shift` cells), the one over the other.
fn tint(hist: &Histogram, grid: VoxelBox, shift: u32, smoothing: f64, flip: bool) -> Option<Tint> {
    let sums = hist.colour.as_ref()?;
    let cell = field_cell(grid.dims, flip);
    let n = grid.cells();
    let mut channels = vec![vec![0f32; n]; 4];
    for (i, (s, &c)) in sums.iter().zip(&hist.counts).enumerate() {
        let at = cell(i);
        for ch in 0..3 {
            channels[ch][at] = s[ch] as f32 / 255.0;
        }
        channels[3][at] = c as f32;
    }
    let sigma = smoothing / f64::from(1u32 << shift);
    channels
        .par_iter_mut()
        .for_each(|v| super::smooth::gaussian(v, grid.dims, sigma));
    let values = (0..n)
        .into_par_iter()
        .map(|i| {
            let count = channels[3][i];
            if count > 0.0 {
                [0, 1, 2].map(|ch| (channels[ch][i] / count).clamp(0.0, 1.0))
            } else {
                [1.0; 3]
            }
        })
        .collect();
    Some(Tint {
        dims: grid.dims,
        shift,
        values,
    })
}

/// A 2-D density (a field with one layer) as the slab `z0 <= z < z0 + layers * voxel` whose
/// density is the same at every depth: a 2-D scene lit as a volume. The tint keeps its one
/// layer, which every depth reads.
pub fn extrude(volume: Volume, layers: usize, z0: f64) -> Volume {
    let layers = layers.max(1);
    let g = volume.sigma.grid;
    Volume {
        sigma: Field {
            grid: VoxelBox {
                dims: [g.dims[0], g.dims[1], layers],
                origin: DVec3::new(g.origin.x, g.origin.y, z0),
                voxel: g.voxel,
            },
            values: volume.sigma.values.repeat(layers),
        },
        tint: volume.tint,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{ChaosJob, NoProgress, run_chaos};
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
        let one = run_chaos(&job(1), &NoProgress).unwrap();
        assert_eq!(one, run_chaos(&job(2), &NoProgress).unwrap());
        assert_eq!(one, run_chaos(&job(3), &NoProgress).unwrap());
        assert_eq!(one.total(), 300_000);
        let v = density_volume(&one, grid, None, 0.0, 2.5, false);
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
        let smooth = density_volume(&one, grid, None, 1.5, 2.5, false);
        let sum = |v: &Volume| v.sigma.values.iter().map(|&s| f64::from(s)).sum::<f64>();
        assert!((sum(&smooth) / sum(&v) - 1.0).abs() < 1e-2);
    }
}
