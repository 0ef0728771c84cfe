//! A lit frame's chaos game: the hits of its share of the chunks counted on the volume's voxels
//! (a 3-D box, or a 2-D scene's picture grid under its slab), kept as histograms so that one
//! machine's share of a frame can be written as a part and the parts added up
//! (`render --points-shard`, `nimbus merge`), then smoothed and scaled into the density volume.

use glam::{DAffine2, DVec2, DVec3};

use super::super::chaos::{ChaosJob, Histogram, Progress, run_chaos_share, thread_pool};
use super::super::target::PixelView;
use super::super::view::ViewWindow;
use super::volume::{Volume, VoxelBox, VoxelView, density_volume, extrude, halved};
use super::{LightState, LitJob, Turbulence, check_budget};
use nimbus_base::Result;
use nimbus_geom::geom::{Ifs, Space3};

/// A lit frame's chaos-game histograms before they become its density volume: what one
/// machine's share of the frame carries (`render --points-shard`), and what the shares add up
/// to. [`LitCounts::volume`] smooths and scales them.
#[derive(Debug, Clone, PartialEq)]
pub struct LitCounts {
    /// Hits per voxel of a 3-D box, or per cell of a 2-D scene's grid (with the colour sums of
    /// a coloured cloud).
    pub counts: Histogram,
    /// A coloured 3-D cloud's colour sums, on a box twice as coarse as the volume's.
    pub sums: Option<Histogram>,
    /// The voxels the counts are on.
    grid: VoxelBox,
    /// A 2-D scene's slab: its layers of voxels (its grid is a picture, rows from the top).
    slab: Option<usize>,
    /// The erosion of the density (a 2-D scene's on the slab's one layer).
    turbulence: Turbulence,
}

impl LitCounts {
    /// The histograms, counts first.
    pub fn histograms(&self) -> Vec<&Histogram> {
        std::iter::once(&self.counts).chain(&self.sums).collect()
    }

    /// The histograms, counts first, to replace (by ones of the same sizes).
    pub fn histograms_mut(&mut self) -> Vec<&mut Histogram> {
        std::iter::once(&mut self.counts)
            .chain(self.sums.as_mut())
            .collect()
    }

    /// The density volume: the counts smoothed by the light's smoothing and scaled to its
    /// extinction, tinted by the colour sums; a 2-D scene's extruded into its slab.
    ///
    /// # Errors
    /// [`Error::Internal`] when the threads cannot be started.
    pub fn volume(&self, light: &LightState, threads: usize) -> Result<Volume> {
        let pool = thread_pool(threads)?;
        let (smoothing, extinction) = (light.smoothing, light.extinction);
        let Some(layers) = self.slab else {
            let colour = self.sums.as_ref().map(|h| (h, halved(self.grid), 1));
            return Ok(pool.install(|| {
                let (hist, grid) = (&self.counts, self.grid);
                let mut volume = density_volume(hist, grid, colour, smoothing, extinction, false);
                self.turbulence.erode(&mut volume.sigma, extinction);
                volume
            }));
        };
        let hist = &self.counts;
        let colour = hist.colour.is_some().then_some((hist, self.grid, 0));
        let flat = pool.install(|| {
            let mut flat = density_volume(hist, self.grid, colour, smoothing, extinction, true);
            // On the slab's one layer: the noise of the plane z = half a voxel, the same at
            // every depth, as the density is.
            self.turbulence.erode(&mut flat.sigma, extinction);
            flat
        });
        let depth = layers as f64 * self.grid.voxel;
        Ok(extrude(flat, layers, -0.5 * depth))
    }
}

/// The density volume of a 3-D frame over `bounds`.
///
/// # Errors
/// [`Error::Budget`] past the memory budget, [`Error::Interrupted`] on cancellation; as
/// [`LitCounts::volume`].
pub fn space_volume(
    ifs: &Ifs<Space3>,
    bounds: (DVec3, DVec3),
    job: &LitJob<'_>,
    pixels: u64,
    progress: &dyn Progress,
) -> Result<Volume> {
    space_counts(ifs, bounds, job, pixels, progress)?.volume(job.light, job.threads)
}

/// The histograms of a 3-D frame's volume over `bounds` (of the job's share of its chunks).
///
/// # Errors
/// As [`space_volume`].
pub fn space_counts(
    ifs: &Ifs<Space3>,
    bounds: (DVec3, DVec3),
    job: &LitJob<'_>,
    pixels: u64,
    progress: &dyn Progress,
) -> Result<LitCounts> {
    let grid = VoxelBox::over(bounds.0, bounds.1, job.volume);
    let colour = !ifs.is_monochrome();
    check_budget(job, grid.cells(), pixels, colour)?;
    // Counts on the volume's box; a coloured cloud's colour sums on a box twice as coarse, from
    // the same walk (the same chunk streams), in a second pass.
    let walk = |grid: VoxelBox, colours: bool| ChaosJob {
        maps: ifs.maps(),
        probabilities: ifs.probabilities(),
        target: VoxelView { grid },
        points: job.points,
        warmup: job.warmup,
        seed: job.seed,
        frame: job.frame,
        threads: job.threads,
        colours: colours.then(|| ifs.colour_maps()),
    };
    let counts = run_chaos_share(&walk(grid, false), job.share, progress)?;
    let sums = if colour {
        Some(run_chaos_share(
            &walk(halved(grid), true),
            job.share,
            progress,
        )?)
    } else {
        None
    };
    Ok(LitCounts {
        counts,
        sums,
        grid,
        slab: None,
        turbulence: job.turbulence(),
    })
}

/// The density slab of a 2-D frame seen through `view`: the picture's density on a grid whose
/// longer side has `job.volume` cells, the same at every depth of the slab.
///
/// # Errors
/// As [`space_volume`].
pub fn plane_volume(
    ifs: &Ifs,
    view: &ViewWindow,
    job: &LitJob<'_>,
    pixels: u64,
    progress: &dyn Progress,
) -> Result<Volume> {
    plane_counts(ifs, view, job, pixels, progress)?.volume(job.light, job.threads)
}

/// The histogram of a 2-D frame's slab seen through `view` (of the job's share of its chunks).
///
/// # Errors
/// As [`space_volume`].
pub fn plane_counts(
    ifs: &Ifs,
    view: &ViewWindow,
    job: &LitJob<'_>,
    pixels: u64,
    progress: &dyn Progress,
) -> Result<LitCounts> {
    let size = view.size();
    let voxel = size.x.max(size.y) / job.volume.max(1) as f64;
    let (gw, gh) = (
        ((size.x / voxel).ceil() as usize).max(1),
        ((size.y / voxel).ceil() as usize).max(1),
    );
    let layers = ((job.light.thickness / voxel).ceil() as usize).clamp(1, job.volume.max(1));
    // (LightRig::cells counts the same slab for the memory estimate.)
    let colour = !ifs.is_monochrome();
    check_budget(job, gw * gh * layers, pixels, colour)?;
    let top = view.min.y + gh as f64 * voxel;
    // World to cells: x from the left edge, rows down from the top.
    let world_to_pixel = DAffine2::from_scale(DVec2::new(1.0 / voxel, -1.0 / voxel))
        * DAffine2::from_translation(-DVec2::new(view.min.x, top));
    let chaos = ChaosJob {
        maps: ifs.maps(),
        probabilities: ifs.probabilities(),
        target: PixelView {
            world_to_pixel,
            width: gw as u32,
            height: gh as u32,
        },
        points: job.points,
        warmup: job.warmup,
        seed: job.seed,
        frame: job.frame,
        threads: job.threads,
        colours: colour.then(|| ifs.colour_maps()),
    };
    let counts = run_chaos_share(&chaos, job.share, progress)?;
    let grid = VoxelBox {
        dims: [gw, gh, 1],
        origin: DVec3::new(view.min.x, view.min.y, 0.0),
        voxel,
    };
    Ok(LitCounts {
        counts,
        sums: None,
        grid,
        slab: Some(layers),
        turbulence: job.turbulence(),
    })
}
