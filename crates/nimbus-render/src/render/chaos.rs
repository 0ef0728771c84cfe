//! The random iteration algorithm ("chaos game") into a hit-count histogram, for every space
//! and target: the job, the chunked multi-threaded driver and the merge. The kernel itself is in
//! `walk.rs`, the targets (a 2-D view, a 3-D camera) in `target.rs`.
//!
//! Determinism: the points of a frame are split into chunks of [`CHUNK_POINTS`], a number that
//! depends on nothing but the point count. Chunk `k` of frame `f` draws from its own stream
//! `WyRand::for_chunk(seed, f, k)`, runs a fixed number of interleaved walkers ([`LANES`], not a
//! CPU-dependent SIMD width) and adds into integer counts. Integer (saturating) addition is
//! commutative and associative, so any assignment of chunks to threads gives the same histogram.
//!
//! Colour (the colour IFS of [`nimbus_geom::geom::ColourMap`]): when [`ChaosJob::colours`] is given,
//! each walker also carries a linear-light colour, every hit adds the colour quantised to 8
//! bits per channel into integer sums beside the count (see `colour_sums.rs`), so colour
//! frames are as reproducible as grey ones.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::binned::{GreyShared, binned, binned_bytes, colour_tiles};
use super::cells::Cells;
use super::colour_sums::ColourSums;
use super::select::{Select, SelectorUser, with_selector};
use super::target::{Locate, PixelView, PointList, Sink, Target, Visit};
use super::walk::{BinnedColours, BinnedCounts, Colours, Counts, Walk, Walkers};
use nimbus_base::rng::WyRand;
use nimbus_base::{Error, Result};
use nimbus_geom::geom::{ColourMap, Space};

/// Points per chunk (each chunk has its own random stream and warm-up).
pub const CHUNK_POINTS: u64 = 1 << 18;
/// Interleaved walkers per chunk.
pub const LANES: usize = 4;
/// Steps per lane between two histogram flushes (the index buffer holds `LANES` times this).
pub(super) const BATCH_STEPS: usize = 256;

/// Which of a frame's chunks a run draws: share `index` of `count` (1-based), a contiguous block
/// of the frame's chunks (sizes differing by at most one chunk). The chunks of every share
/// together are the frame's, each once, so the histograms of all shares add up to the whole
/// frame's exactly (integer addition); [`ChunkShare::WHOLE`] is the whole frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChunkShare {
    /// Which share, 1-based.
    pub index: u32,
    /// Of how many.
    pub count: u32,
}

impl ChunkShare {
    /// Every chunk.
    pub const WHOLE: ChunkShare = ChunkShare { index: 1, count: 1 };
    /// No chunk: the frame's empty histograms, which `nimbus merge` fills with its parts' sums.
    pub const NONE: ChunkShare = ChunkShare { index: 0, count: 1 };

    /// The chunks (indices into the frame's chunks) of this share of a frame of `points`.
    pub fn chunks(self, points: u64) -> std::ops::Range<u64> {
        if self.index == 0 {
            return 0..0;
        }
        let all = u128::from(points.div_ceil(CHUNK_POINTS));
        let n = u128::from(self.count.max(1));
        // (A share past the last is the last: a range past the frame's chunks has no points.)
        let i = u128::from(self.index).min(n);
        // u128: chunk counts near u64::MAX times a share count would overflow u64.
        ((all * (i - 1) / n) as u64)..((all * i / n) as u64)
    }

    /// The points this share of a frame of `points` draws.
    pub fn points(self, points: u64) -> u64 {
        let r = self.chunks(points);
        let end = (r.end * CHUNK_POINTS).min(points);
        end.saturating_sub(r.start * CHUNK_POINTS)
    }
}

/// Cooperative cancellation and progress reporting for long renders.
pub trait Progress: Sync {
    /// Called after each chunk with the number of points it drew.
    fn advance(&self, _points: u64) {}
    /// Polled between chunks; returning true stops the render with [`Error::Interrupted`].
    fn cancelled(&self) -> bool {
        false
    }
}

/// No progress reporting, never cancelled.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoProgress;
impl Progress for NoProgress {}

/// A cancellation flag (Ctrl-C, a newer watch event) as a [`Progress`].
impl Progress for AtomicBool {
    fn cancelled(&self) -> bool {
        self.load(Ordering::Relaxed)
    }
}

/// Everything the chaos game needs for one frame: the IFS of the target's space, where it
/// draws, and how many points from which streams.
#[derive(Debug, Clone)]
pub struct ChaosJob<'a, T: Sink = PixelView> {
    /// The maps in world coordinates.
    pub maps: &'a [<T::Space as Space>::Map],
    /// Their selection probabilities.
    pub probabilities: &'a [f64],
    /// Where the points go.
    pub target: T,
    /// Points to plot (after warm-up).
    pub points: u64,
    /// Steps each walker discards before plotting.
    pub warmup: u32,
    /// The scene's seed.
    pub seed: u64,
    /// Frame index (part of every chunk's stream).
    pub frame: u64,
    /// Worker threads (1 runs on the calling thread).
    pub threads: usize,
    /// The colour part of each map (same order as `maps`), or `None` for counts only.
    pub colours: Option<&'a [ColourMap]>,
}

/// A hit-count histogram of a `width` x `height` raster, row-major, top row first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Histogram {
    /// Raster width.
    pub(crate) width: u32,
    /// Raster height.
    pub(crate) height: u32,
    /// Hit counts, saturating at `u32::MAX`.
    pub(crate) counts: Vec<u32>,
    /// With colour: per pixel, the sums over its hits of the hits' colours, each channel
    /// quantised to 0..=255 of linear light (so the mean colour is `sum / (255 * count)`).
    pub(crate) colour: Option<ColourSums>,
}

impl Histogram {
    fn zeroed(width: u32, height: u32, colour: bool) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            counts: vec![0; n],
            colour: colour.then(|| ColourSums::zeroed(n)),
        }
    }

    /// A histogram of counts only.
    pub fn from_counts(width: u32, height: u32, counts: Vec<u32>) -> Self {
        Self {
            width,
            height,
            counts,
            colour: None,
        }
    }

    fn add_saturating(&mut self, other: &[u32]) {
        for (a, b) in self.counts.iter_mut().zip(other) {
            *a = a.saturating_add(*b);
        }
    }

    /// A histogram of colour totals: each cell's count and r, g, b sums (as
    /// [`ColourSums::for_each_total`] gives them), its counts saturating at `u32::MAX`.
    pub fn from_colour_totals(width: u32, height: u32, totals: &[[u64; 4]]) -> Self {
        let counts = totals
            .iter()
            .map(|t| u32::try_from(t[0]).unwrap_or(u32::MAX))
            .collect();
        Self {
            width,
            height,
            counts,
            colour: Some(ColourSums::from_totals(totals)),
        }
    }

    /// Raster width and height.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The hit counts, row-major, top row first.
    pub fn counts(&self) -> &[u32] {
        &self.counts
    }

    /// The colour sums, when the histogram has colour.
    pub fn colour(&self) -> Option<&ColourSums> {
        self.colour.as_ref()
    }

    /// Number of pixels hit at least once.
    pub fn hit_pixels(&self) -> usize {
        self.counts.iter().filter(|&&c| c > 0).count()
    }

    /// Total hits (points that landed inside the raster).
    pub fn total(&self) -> u64 {
        self.counts.iter().map(|&c| u64::from(c)).sum()
    }
}

/// Bytes of histogram memory a job of this raster size uses with `threads` workers, at most.
/// Below the binning threshold: one private histogram per worker plus the merged counts (the
/// first finished worker's histogram becomes the merged one; grey counts are copied out of it,
/// colour counts read out beside its sums). With colour, a worker keeps a packed u64 per pixel
/// and, where cells spill, four u32 (see `colour_sums.rs`; counted in full, though only spilled
/// stretches are ever touched). From the threshold on, one shared histogram and every worker's
/// tile buffers (see `binned.rs`).
pub fn histogram_bytes(width: u32, height: u32, threads: usize, colour: bool) -> u64 {
    let raster = u64::from(width) * u64::from(height);
    let threads = threads.max(1) as u64;
    if usize::try_from(raster).is_ok_and(binned) {
        return binned_bytes(raster, threads, colour);
    }
    let cells = raster + 1;
    let (worker, merged) = if colour { (24, 4) } else { (4, 4) };
    cells * (worker * threads + merged)
}

/// Runs the chaos game and returns the merged histogram (with colour sums when the job has
/// colours).
///
/// # Errors
/// [`Error::Interrupted`] when `progress` reports cancellation; [`Error::Internal`] when the raster
/// is empty or there are no maps (callers check the canvas first, so either is a bug).
pub fn run_chaos<T: Target>(job: &ChaosJob<'_, T>, progress: &dyn Progress) -> Result<Histogram> {
    run_chaos_share(job, ChunkShare::WHOLE, progress)
}

/// [`run_chaos`] of only the chunks of `share`: one machine's part of a frame split across
/// machines (`render --points-shard`), whose histograms add up to [`run_chaos`]'s.
///
/// # Errors
/// As [`run_chaos`].
pub fn run_chaos_share<T: Target>(
    job: &ChaosJob<'_, T>,
    share: ChunkShare,
    progress: &dyn Progress,
) -> Result<Histogram> {
    let (width, height) = job.target.size();
    draw(
        job,
        share,
        progress,
        binned(width as usize * height as usize),
    )
}

/// [`run_chaos_share`] binned or not (the tests ask for both on small rasters).
fn draw<T: Target>(
    job: &ChaosJob<'_, T>,
    share: ChunkShare,
    progress: &dyn Progress,
    bin: bool,
) -> Result<Histogram> {
    let (width, height) = job.target.size();
    if width == 0 || height == 0 || job.maps.is_empty() {
        return Err(Error::Internal("empty raster or no maps".into()));
    }
    let raster = Raster {
        width,
        height,
        points: job.points,
        seed: job.seed,
        frame: job.frame,
        threads: job.threads,
        colour: job.colours.is_some(),
        bin,
        chunks: {
            let r = share.chunks(job.points);
            (r.start, r.end)
        },
    };
    with_selector(
        job.probabilities,
        Draw {
            job,
            raster,
            progress,
        },
    )
}

/// Where a point list's batches go: the points (world coordinates) and their linear-light
/// colours; an error stops the walk.
pub type PointBatches<'o, P> = dyn FnMut(&[P], &[[f32; 3]]) -> Result<()> + 'o;

/// Walks a point list's job: `job.points` attractor points in world coordinates with their
/// colours (linear light; the start map's colour throughout when the job has no colours),
/// chunk by chunk in order on the calling thread with each chunk's own stream, as a raster's
/// walkers do, handed to `out` a batch at a time, so no list of all the points is ever held.
///
/// # Errors
/// [`Error::Interrupted`] on cancellation, [`Error::Internal`] without maps, and the first error
/// of `out` (the walk stops there).
pub fn run_points<S: Walk>(
    job: &ChaosJob<'_, PointList<S>>,
    progress: &dyn Progress,
    out: &mut PointBatches<'_, S::Lane>,
) -> Result<()> {
    if job.maps.is_empty() {
        return Err(Error::Internal("no maps".into()));
    }
    with_selector(job.probabilities, List { job, progress, out })
}

/// A point list's walkers for one map selector.
struct List<'a, 'o, S: Walk> {
    job: &'a ChaosJob<'a, PointList<S>>,
    progress: &'a dyn Progress,
    out: &'o mut PointBatches<'o, S::Lane>,
}

impl<S: Walk> SelectorUser<Result<()>> for List<'_, '_, S> {
    fn run<Sel: Select>(self, sel: &Sel) -> Result<()> {
        let job = self.job;
        // Points in world coordinates: the maps are not conjugated.
        let walkers =
            Walkers::<S, Sel>::new(job.maps, job.colours, &S::IDENTITY, sel, job.warmup, 0);
        let mut failed = None;
        for k in 0..job.points.div_ceil(CHUNK_POINTS) {
            if self.progress.cancelled() || nimbus_base::interrupt::requested() {
                return Err(Error::Interrupted);
            }
            let n = CHUNK_POINTS.min(job.points - k * CHUNK_POINTS);
            let mut rng = WyRand::for_chunk(job.seed, job.frame, k);
            walkers.list(&mut rng, n, job.colours.is_some(), |points, colours| {
                if failed.is_none() {
                    failed = (self.out)(points, colours).err();
                }
            });
            if let Some(e) = failed {
                return Err(e);
            }
            self.progress.advance(n);
        }
        Ok(())
    }
}

/// A job's walkers for one map selector.
struct Draw<'a, T: Target> {
    job: &'a ChaosJob<'a, T>,
    raster: Raster,
    progress: &'a dyn Progress,
}

impl<T: Target> SelectorUser<Result<Histogram>> for Draw<'_, T> {
    fn run<Sel: Select>(self, sel: &Sel) -> Result<Histogram> {
        let job = self.job;
        let cells = self.raster.width as usize * self.raster.height as usize;
        let walkers = Walkers::<T::Space, Sel>::new(
            job.maps,
            job.colours,
            &job.target.to_grid(),
            sel,
            job.warmup,
            cells,
        );
        job.target.locate(Drive {
            walkers: &walkers,
            raster: self.raster,
            progress: self.progress,
        })
    }
}

/// The walkers of a job run with the target's locator: the counting or the colour kernel.
struct Drive<'a, S: Walk, Sel> {
    walkers: &'a Walkers<'a, S, Sel>,
    raster: Raster,
    progress: &'a dyn Progress,
}

impl<S: Walk, Sel: Select> Visit<S> for Drive<'_, S, Sel> {
    type Output = Result<Histogram>;
    fn visit<L: Locate<S::Lane>>(self, locator: &L) -> Result<Histogram> {
        let r = &self.raster;
        let zeroed = || Histogram::zeroed(r.width, r.height, r.colour);
        if r.chunks.0 >= r.chunks.1 {
            // Nothing to draw (a share of no chunk): no histograms to allocate and merge.
            return Ok(zeroed());
        }
        let cells = r.width as usize * r.height as usize;
        match (r.colour, r.bin) {
            (false, false) => {
                let kernel = Counts(self.walkers, locator);
                Ok(run_with(r, &kernel, self.progress)?.unwrap_or_else(zeroed))
            }
            (true, false) => {
                let kernel = Colours(self.walkers, locator);
                Ok(run_with(r, &kernel, self.progress)?.unwrap_or_else(zeroed))
            }
            (false, true) => {
                let mut shared = GreyShared::zeroed(cells);
                let tiles = shared.tiles();
                run_with(
                    r,
                    &BinnedCounts(self.walkers, locator, &tiles),
                    self.progress,
                )?;
                drop(tiles);
                Ok(Histogram::from_counts(
                    r.width,
                    r.height,
                    shared.into_counts(),
                ))
            }
            (true, true) => {
                let mut sums = ColourSums::zeroed(cells);
                let tiles = colour_tiles(&mut sums);
                run_with(
                    r,
                    &BinnedColours(self.walkers, locator, &tiles),
                    self.progress,
                )?;
                let overflow: Vec<_> = tiles
                    .into_iter()
                    .map(|t| t.into_inner().unwrap_or_else(|p| p.into_inner()))
                    .map(|t| t.into_overflow())
                    .collect();
                sums.absorb(overflow);
                Ok(colour_histogram(r, sums))
            }
        }
    }
}

/// What the chunked driver needs to know about a frame.
#[derive(Debug, Clone, Copy)]
pub(super) struct Raster {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) points: u64,
    pub(super) seed: u64,
    pub(super) frame: u64,
    pub(super) threads: usize,
    pub(super) colour: bool,
    /// Whether the workers share one histogram through tile buffers (`binned.rs`).
    pub(super) bin: bool,
    /// The chunks to draw, `start..end` (all of the frame's, or one share's).
    pub(super) chunks: (u64, u64),
}

/// One way of drawing a chunk's points into a worker's histogram (private, or buffers into a
/// shared one).
pub(super) trait Kernel: Sync {
    /// A worker's private histogram or buffers.
    type Local: Send;
    /// Points a private histogram can take before it must be flushed (its sums could overflow).
    const FLUSH_POINTS: u64;
    /// An empty private histogram (with a dump slot past the raster).
    fn local(&self) -> Self::Local;
    /// Draws `n` points of one chunk.
    fn run_chunk(&self, rng: &mut WyRand, n: u64, local: &mut Self::Local);
    /// Hands a worker's finished local over: a private histogram is added into the merged one
    /// (the first becomes it, see [`merge_local`]); buffers are flushed into the shared tiles.
    fn hand_over(&self, raster: &Raster, merged: &Mutex<Option<Histogram>>, local: Self::Local);
}

/// Adds a finished private histogram into the merged one with `flush`; the first finished
/// becomes the merged one through `first`, which reuses the private histogram or rebuilds it in
/// one sequential pass: on a one-thread 4096² frame that saves a walk over a zeroed merged
/// histogram whose fresh pages would be faulted in twice (read, then written).
pub(super) fn merge_local<L>(
    merged: &Mutex<Option<Histogram>>,
    local: L,
    flush: impl FnOnce(&mut Histogram, L),
    first: impl FnOnce(L) -> Histogram,
) {
    let mut m = merged.lock().unwrap_or_else(|p| p.into_inner());
    match m.as_mut() {
        Some(h) => flush(h, local),
        None => *m = Some(first(local)),
    }
}

/// Adds a worker's private counts into the merged histogram (the last slot is the dump slot).
pub(super) fn flush_counts(merged: &mut Histogram, local: &[u32]) {
    let body = local.len() - 1;
    merged.add_saturating(&local[..body]);
}

/// A worker's private counts as the merged histogram (without the dump slot).
pub(super) fn counts_histogram(raster: &Raster, local: Cells<u32>) -> Histogram {
    let body = local.len() - 1;
    let counts = match local.into_vec() {
        Ok(mut v) => {
            v.truncate(body);
            v
        }
        Err(cells) => cells[..body].to_vec(),
    };
    Histogram::from_counts(raster.width, raster.height, counts)
}

/// Runs `kernel` on every chunk of the frame on `threads` workers: each chunk has its own
/// stream `WyRand::for_chunk(seed, frame, k)` and draws into the worker's histogram, merged or
/// shared with integer addition, so the result does not depend on the thread count. Returns
/// the merged private histograms (`None` when the kernel shares one, or drew nothing).
pub(super) fn run_with<K: Kernel>(
    job: &Raster,
    kernel: &K,
    progress: &dyn Progress,
) -> Result<Option<Histogram>> {
    let chunks = job.chunks.0..job.chunks.1;
    let next = AtomicUsize::new(chunks.start as usize);
    let merged: Mutex<Option<Histogram>> = Mutex::new(None);
    let interrupted = AtomicBool::new(false);
    let flush = |local: K::Local| kernel.hand_over(job, &merged, local);
    let worker = || {
        let mut local = kernel.local();
        let mut local_points: u64 = 0;
        loop {
            if progress.cancelled() || nimbus_base::interrupt::requested() {
                interrupted.store(true, Ordering::Relaxed);
                break;
            }
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k as u64 >= chunks.end {
                break;
            }
            let n = CHUNK_POINTS.min(job.points - k as u64 * CHUNK_POINTS);
            if local_points.saturating_add(n) > K::FLUSH_POINTS {
                flush(std::mem::replace(&mut local, kernel.local()));
                local_points = 0;
            }
            let mut rng = WyRand::for_chunk(job.seed, job.frame, k as u64);
            kernel.run_chunk(&mut rng, n, &mut local);
            local_points += n;
            progress.advance(n);
        }
        // An interrupted frame is thrown away: no need to merge it.
        if !interrupted.load(Ordering::Relaxed) {
            flush(local);
        }
    };
    if job.threads <= 1 {
        worker();
    } else {
        thread_pool(job.threads)?.broadcast(|_| worker());
    }
    if interrupted.load(Ordering::Relaxed) {
        return Err(Error::Interrupted);
    }
    Ok(merged.into_inner().unwrap_or_else(|p| p.into_inner()))
}

/// A rayon pool of `threads` threads, built once per thread count and kept for the process:
/// renders of many frames (and watch previews) would otherwise start threads every frame.
///
/// # Errors
/// [`Error::Internal`] when the threads cannot be started.
pub fn thread_pool(threads: usize) -> Result<std::sync::Arc<rayon::ThreadPool>> {
    use std::collections::HashMap;
    use std::sync::{Arc, OnceLock};
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let mut pools = POOLS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|p| p.into_inner());
    if let Some(p) = pools.get(&threads) {
        return Ok(p.clone());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Internal(format!("cannot start {threads} threads: {e}")))?;
    let pool = Arc::new(pool);
    pools.insert(threads, pool.clone());
    Ok(pool)
}

/// Adds a worker's colour sums (and their counts) into the merged histogram.
pub(super) fn flush_colour(merged: &mut Histogram, local: &ColourSums) {
    let sums = merged.colour.as_mut().expect("a colour histogram");
    sums.merge(local, &mut merged.counts);
}

/// A worker's colour sums as the merged histogram: its counts are read out, its sums kept as they
/// are.
pub(super) fn colour_histogram(raster: &Raster, local: ColourSums) -> Histogram {
    Histogram {
        width: raster.width,
        height: raster.height,
        counts: local.counts(),
        colour: Some(local),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::ViewWindow;
    use glam::{DAffine2, DVec2};
    use nimbus_geom::geom::{CurveSpec, Ifs, QuadBezier};

    fn stratus_ifs() -> Ifs {
        let c = |pts: [(f64, f64); 3], name: &str| {
            let [a, b, c] = pts.map(DVec2::from);
            CurveSpec::new(name, QuadBezier::new(a, b, c), 0.5, [1.0; 3])
        };
        Ifs::pool(&[
            c([(-10.0, 0.0), (0.0, 1.0), (10.0, 0.0)], "a"),
            c([(-10.0, -3.0), (0.0, -4.0), (10.0, -3.0)], "b"),
            c([(-10.0, 0.0), (0.0, -1.5), (10.0, -3.0)], "c"),
            c([(-10.0, -3.0), (0.0, -1.5), (10.0, 0.0)], "d"),
        ])
        .unwrap()
    }

    fn job<'a>(ifs: &'a Ifs, points: u64, threads: usize) -> ChaosJob<'a> {
        let view = ViewWindow::from_centre_width(DVec2::new(0.0, -1.5), 24.0, 96, 48);
        ChaosJob {
            maps: ifs.maps(),
            probabilities: ifs.probabilities(),
            target: PixelView {
                world_to_pixel: view.world_to_pixel(96, 48),
                width: 96,
                height: 48,
            },
            points,
            warmup: 32,
            seed: 9,
            frame: 0,
            threads,
            colours: None,
        }
    }

    #[test]
    fn same_histogram_for_any_thread_count() {
        let ifs = stratus_ifs();
        let one = run_chaos(&job(&ifs, 600_000, 1), &NoProgress).unwrap();
        let two = run_chaos(&job(&ifs, 600_000, 2), &NoProgress).unwrap();
        let three = run_chaos(&job(&ifs, 600_000, 3), &NoProgress).unwrap();
        assert_eq!(one, two);
        assert_eq!(one, three);
        // The stratus lies inside the window: every point lands.
        assert_eq!(one.total(), 600_000);
    }

    #[test]
    fn colour_sums_are_the_same_for_any_thread_count_and_sit_on_the_counts() {
        let ifs = stratus_ifs();
        let colours: Vec<ColourMap> = (0..ifs.maps().len())
            .map(|i| ColourMap::new([(i % 2) as f64, 0.5, 1.0 - (i % 2) as f64], 0.5))
            .collect();
        let with = |threads| {
            let mut j = job(&ifs, 600_000, threads);
            j.warmup = 64;
            j.colours = Some(&colours);
            run_chaos(&j, &NoProgress).unwrap()
        };
        let one = with(1);
        assert_eq!(one, with(2));
        assert_eq!(one, with(3));
        // The colour run has the same counts as a grey run of the same walk.
        let mut grey = job(&ifs, 600_000, 1);
        grey.warmup = 64;
        assert_eq!(one.counts, run_chaos(&grey, &NoProgress).unwrap().counts);
        // Green is 0.5 for every map, so every hit adds level 128 (0.5 * 255 rounded).
        let sums = one.colour.as_ref().unwrap();
        for (c, s) in one.counts.iter().zip(sums.iter()) {
            assert_eq!(s[1], u64::from(*c) * 128);
            assert!(s[0] <= u64::from(*c) * 255 && s[2] <= u64::from(*c) * 255);
        }
    }

    /// The shares of a frame cover its chunks once each, and their histograms (grey counts,
    /// colour totals) add up to the whole frame's exactly.
    #[test]
    fn shares_of_a_frame_add_up_to_the_whole_frame() {
        let ifs = stratus_ifs();
        let colours: Vec<ColourMap> = (0..ifs.maps().len())
            .map(|i| ColourMap::new([(i % 3) as f64 / 2.0, 0.25, 1.0], 0.5))
            .collect();
        // 9 chunks and a short last one: 7 shares leave some of one chunk, 11 some empty.
        let points = 8 * CHUNK_POINTS + 1000;
        for colour in [false, true] {
            let mut j = job(&ifs, points, 2);
            j.colours = colour.then_some(&colours[..]);
            let whole = run_chaos(&j, &NoProgress).unwrap();
            for n in [1, 2, 3, 7, 11] {
                let mut totals = vec![[0u64; 4]; whole.counts.len()];
                let mut drawn = 0;
                let mut next = 0;
                for i in 1..=n {
                    let share = ChunkShare { index: i, count: n };
                    assert_eq!(share.chunks(points).start, next);
                    next = share.chunks(points).end;
                    drawn += share.points(points);
                    let part = run_chaos_share(&j, share, &NoProgress).unwrap();
                    let mut k = 0;
                    let mut add = |t: [u64; 4]| {
                        for (a, b) in totals[k].iter_mut().zip(t) {
                            *a += b;
                        }
                        k += 1;
                    };
                    match part.colour() {
                        Some(sums) => sums.for_each_total(add),
                        None => part
                            .counts
                            .iter()
                            .for_each(|&c| add([u64::from(c), 0, 0, 0])),
                    }
                }
                assert_eq!((next, drawn), (9, points), "{n} shares");
                let merged = if colour {
                    Histogram::from_colour_totals(96, 48, &totals)
                } else {
                    Histogram::from_counts(96, 48, totals.iter().map(|t| t[0] as u32).collect())
                };
                assert_eq!(merged, whole, "{n} shares, colour {colour}");
            }
        }
    }

    /// The binned path (forced on a small raster: several grey and colour tiles) gives exactly
    /// the direct path's histogram, for 1, 2 and 3 threads, grey and colour, with points landing
    /// outside the window (the dump slot) and shares of a frame.
    #[test]
    fn binned_histograms_are_the_direct_ones() {
        let ifs = stratus_ifs();
        let colours: Vec<ColourMap> = (0..ifs.maps().len())
            .map(|i| ColourMap::new([(i % 2) as f64, 0.25 * i as f64, 1.0], 0.5))
            .collect();
        // 400 x 300: two grey tiles and four colour tiles; the window holds part of the cloud.
        let view = ViewWindow::from_centre_width(DVec2::new(3.0, -1.5), 16.0, 400, 300);
        let points = 5 * CHUNK_POINTS + 777;
        for colour in [false, true] {
            let mut j = job(&ifs, points, 1);
            j.target = PixelView {
                world_to_pixel: view.world_to_pixel(400, 300),
                width: 400,
                height: 300,
            };
            j.colours = colour.then_some(&colours[..]);
            let direct = draw(&j, ChunkShare::WHOLE, &NoProgress, false).unwrap();
            assert!(direct.total() > points / 2 && direct.total() < points);
            for threads in [1, 2, 3] {
                j.threads = threads;
                let binned = draw(&j, ChunkShare::WHOLE, &NoProgress, true).unwrap();
                assert_eq!(binned, direct, "{threads} threads, colour {colour}");
                assert_eq!(binned.counts, direct.counts);
            }
            let share = ChunkShare { index: 2, count: 3 };
            assert_eq!(
                draw(&j, share, &NoProgress, true).unwrap(),
                draw(&j, share, &NoProgress, false).unwrap()
            );
        }
    }

    /// Walkers that turn NaN go to the dump slot on the binned path too, never into a cell.
    #[test]
    fn binned_divergent_walkers_land_nowhere() {
        let maps = [
            DAffine2::from_scale(DVec2::splat(1e300)),
            DAffine2::from_scale(DVec2::splat(0.5)),
        ];
        let colours = [
            ColourMap::new([1.0, 0.0, 0.0], 0.5),
            ColourMap::new([0.0, 0.0, 1.0], 0.5),
        ];
        for colour in [false, true] {
            let j = ChaosJob {
                maps: &maps,
                probabilities: &[0.5, 0.5],
                target: PixelView {
                    world_to_pixel: DAffine2::IDENTITY,
                    width: 300,
                    height: 300,
                },
                points: 100_000,
                warmup: 0,
                seed: 1,
                frame: 0,
                threads: 2,
                colours: colour.then_some(&colours[..]),
            };
            let binned = draw(&j, ChunkShare::WHOLE, &NoProgress, true).unwrap();
            assert_eq!(
                binned,
                draw(&j, ChunkShare::WHOLE, &NoProgress, false).unwrap()
            );
            // Only the contraction towards (0, 0) ever lands (in pixel 0), far fewer than drawn.
            assert_eq!(binned.total(), u64::from(binned.counts[0]));
            assert!(binned.total() < 100_000);
        }
    }

    #[test]
    fn different_seed_or_frame_changes_histogram() {
        let ifs = stratus_ifs();
        let a = run_chaos(&job(&ifs, 50_000, 1), &NoProgress).unwrap();
        let mut j = job(&ifs, 50_000, 1);
        j.seed = 10;
        let b = run_chaos(&j, &NoProgress).unwrap();
        j.seed = 9;
        j.frame = 1;
        let c = run_chaos(&j, &NoProgress).unwrap();
        assert_ne!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn points_outside_the_window_are_not_counted() {
        let ifs = stratus_ifs();
        let mut j = job(&ifs, 50_000, 1);
        // A window covering only the right half of the cloud.
        let view = ViewWindow::from_centre_width(DVec2::new(6.0, -1.5), 12.0, 96, 48);
        j.target.world_to_pixel = view.world_to_pixel(96, 48);
        let h = run_chaos(&j, &NoProgress).unwrap();
        assert!(h.total() < 50_000 && h.total() > 10_000);
        // Left columns of this window (x in [0, 2]) are still covered, nothing lands in pixel 0
        // by accident: pixel 0 is the top-left corner, far above the cloud.
        assert_eq!(h.counts[0], 0);
    }

    #[test]
    fn cancellation_stops_the_render() {
        let ifs = stratus_ifs();
        let flag = AtomicBool::new(true);
        assert!(matches!(
            run_chaos(&job(&ifs, 1_000_000, 1), &flag),
            Err(Error::Interrupted)
        ));
    }

    #[test]
    fn divergent_walkers_never_land_in_pixel_zero() {
        // Scaling by 1e300 is infinite in f32: from its fixed point (0, 0), in pixel 0, every step
        // gives inf * 0 = NaN, which must be dropped rather than cast into pixel 0.
        let maps = [DAffine2::from_scale(DVec2::splat(1e300))];
        let j = ChaosJob {
            maps: &maps,
            probabilities: &[1.0],
            target: PixelView {
                world_to_pixel: DAffine2::IDENTITY,
                width: 8,
                height: 8,
            },
            points: 10_000,
            warmup: 0,
            seed: 1,
            frame: 0,
            threads: 1,
            colours: None,
        };
        let h = run_chaos(&j, &NoProgress).unwrap();
        assert_eq!(h.counts[0], 0);
    }
}
