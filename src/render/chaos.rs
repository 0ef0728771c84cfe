//! The random iteration algorithm ("chaos game") into a hit-count histogram.
//!
//! Determinism: the points of a frame are split into chunks of [`CHUNK_POINTS`], a number that
//! depends on nothing but the point count. Chunk `k` of frame `f` draws from its own stream
//! `WyRand::for_chunk(seed, f, k)`, runs a fixed number of interleaved walkers ([`LANES`], not a
//! CPU-dependent SIMD width) and adds into integer counts. Integer (saturating) addition is
//! commutative and associative, so any assignment of chunks to threads gives the same histogram.
//!
//! Colour (the colour IFS of [`crate::geom::ColourMap`]): when [`ChaosJob::colours`] is given,
//! each walker also carries a linear-light colour, every hit adds the colour quantised to 8
//! bits per channel into integer sums beside the count (see `chaos_colour.rs`), so colour
//! frames are as reproducible as grey ones.
//!
//! Speed: maps are conjugated into pixel space and packed as f32 so a step is six multiply-adds;
//! pixel indices are collected in a small buffer and the increments done in a second tight loop,
//! which keeps the histogram's cache misses out of the walkers' dependency chains.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use glam::DAffine2;

use super::cells::Cells;
use super::chaos_colour::ColourKernel;
use super::colour_sums::ColourSums;
use crate::geom::{ColourMap, fixed_point, is_uniform};
use crate::rng::WyRand;
use crate::{Error, Result};

/// Points per chunk (each chunk has its own random stream and warm-up).
pub const CHUNK_POINTS: u64 = 1 << 18;
/// Interleaved walkers per chunk.
pub const LANES: usize = 4;
/// Steps per lane between two histogram flushes (the index buffer holds `LANES` times this).
pub(super) const BATCH_STEPS: usize = 256;

/// One affine map in pixel space, packed for the inner loop: (x, y) -> (a x + b y + e, c x + d y + f).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C, align(32))]
pub struct PackedMap {
    a: f32,
    b: f32,
    c: f32,
    d: f32,
    e: f32,
    f: f32,
}

impl PackedMap {
    /// Packs a map (already in pixel space) as f32.
    pub fn from_affine(m: &DAffine2) -> Self {
        Self {
            a: m.matrix2.x_axis.x as f32,
            b: m.matrix2.y_axis.x as f32,
            c: m.matrix2.x_axis.y as f32,
            d: m.matrix2.y_axis.y as f32,
            e: m.translation.x as f32,
            f: m.translation.y as f32,
        }
    }

    #[inline(always)]
    pub(super) fn apply(&self, x: f32, y: f32) -> (f32, f32) {
        (
            self.a * x + self.b * y + self.e,
            self.c * x + self.d * y + self.f,
        )
    }
}

/// How a step picks its map from 64 random bits.
pub(super) trait Select: Sync {
    fn pick(&self, r: u64) -> usize;
}

/// Equal probabilities: multiply-shift on 32 bits.
pub(super) struct Uniform {
    pub(super) n: u64,
}

impl Select for Uniform {
    #[inline(always)]
    fn pick(&self, r: u64) -> usize {
        (((r >> 32) * self.n) >> 32) as usize
    }
}

/// Vose's alias table, one packed word per map: the low 32 bits are the threshold on a 32-bit
/// coin, the high 32 bits the alias.
pub(super) struct Alias {
    n: u64,
    table: Vec<u64>,
}

impl Alias {
    pub(super) fn new(probabilities: &[f64]) -> Self {
        let n = probabilities.len();
        let total: f64 = probabilities.iter().sum();
        let mut scaled: Vec<f64> = probabilities.iter().map(|p| p * n as f64 / total).collect();
        let mut alias: Vec<usize> = (0..n).collect();
        let mut small: Vec<usize> = (0..n).filter(|&i| scaled[i] < 1.0).collect();
        let mut large: Vec<usize> = (0..n).filter(|&i| scaled[i] >= 1.0).collect();
        while let (Some(s), Some(&l)) = (small.pop(), large.last()) {
            alias[s] = l;
            scaled[l] -= 1.0 - scaled[s];
            if scaled[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        // Whatever is left (rounding) keeps itself with certainty.
        for i in small.into_iter().chain(large) {
            scaled[i] = 1.0;
        }
        let table = (0..n)
            .map(|i| {
                let threshold =
                    (scaled[i].clamp(0.0, 1.0) * 4_294_967_296.0).min(4_294_967_295.0) as u64;
                let threshold = if scaled[i] >= 1.0 {
                    u64::from(u32::MAX)
                } else {
                    threshold
                };
                threshold | ((alias[i] as u64) << 32)
            })
            .collect();
        Self { n: n as u64, table }
    }
}

impl Select for Alias {
    #[inline(always)]
    fn pick(&self, r: u64) -> usize {
        let i = (((r >> 32) * self.n) >> 32) as usize;
        let entry = self.table[i];
        // A threshold of u32::MAX means "always keep": the coin is compared with <=.
        if (r & 0xffff_ffff) <= (entry & 0xffff_ffff) {
            i
        } else {
            (entry >> 32) as usize
        }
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

/// Everything the chaos game needs for one frame.
#[derive(Debug, Clone)]
pub struct ChaosJob<'a> {
    /// The maps in world coordinates.
    pub maps: &'a [DAffine2],
    /// Their selection probabilities.
    pub probabilities: &'a [f64],
    /// World to pixel transform of the raster.
    pub world_to_pixel: DAffine2,
    /// Raster width in pixels (supersampling included).
    pub width: u32,
    /// Raster height in pixels.
    pub height: u32,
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
    pub width: u32,
    /// Raster height.
    pub height: u32,
    /// Hit counts, saturating at `u32::MAX`.
    pub counts: Vec<u32>,
    /// With colour: per pixel, the sums over its hits of the hits' colours, each channel
    /// quantised to 0..=255 of linear light (so the mean colour is `sum / (255 * count)`).
    pub colour: Option<ColourSums>,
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

    /// Number of pixels hit at least once.
    pub fn hit_pixels(&self) -> usize {
        self.counts.iter().filter(|&&c| c > 0).count()
    }

    /// Total hits (points that landed inside the raster).
    pub fn total(&self) -> u64 {
        self.counts.iter().map(|&c| u64::from(c)).sum()
    }
}

/// Bytes of histogram memory a job of this raster size uses with `threads` workers, at most: one
/// private histogram per worker plus the merged counts (the first finished worker's histogram
/// becomes the merged one; grey counts are copied out of it, colour counts read out beside its
/// sums). With colour, a worker keeps a packed u64 per pixel and, where cells spill, four u32
/// (see `colour_sums.rs`; counted in full, though only spilled stretches are ever touched).
pub fn histogram_bytes(width: u32, height: u32, threads: usize, colour: bool) -> u64 {
    let cells = u64::from(width) * u64::from(height) + 1;
    let (worker, merged) = if colour { (24, 4) } else { (4, 4) };
    cells * (worker * threads.max(1) as u64 + merged)
}

/// Runs the chaos game and returns the merged histogram.
///
/// # Errors
/// [`Error::Interrupted`] when `progress` reports cancellation; [`Error::Internal`] when the raster
/// is empty or there are no maps.
pub fn run_chaos(job: &ChaosJob<'_>, progress: &dyn Progress) -> Result<Histogram> {
    if job.width == 0 || job.height == 0 || job.maps.is_empty() {
        return Err(Error::Internal("empty raster or no maps".into()));
    }
    let to_px = job.world_to_pixel;
    let from_px = to_px.inverse();
    let packed: Vec<PackedMap> = job
        .maps
        .iter()
        .map(|m| PackedMap::from_affine(&(to_px * *m * from_px)))
        .collect();
    // Walkers start on the attractor: the fixed point of a map lies on it.
    let starts: Vec<(f32, f32)> = job
        .maps
        .iter()
        .filter_map(|m| fixed_point(m).map(|p| to_px.transform_point2(p)))
        .filter(|p| p.is_finite())
        .map(|p| (p.x as f32, p.y as f32))
        .collect();
    let starts = if starts.is_empty() {
        vec![(0.0, 0.0)]
    } else {
        starts
    };
    if is_uniform(job.probabilities) {
        let sel = Uniform {
            n: packed.len() as u64,
        };
        dispatch(job, &packed, &starts, &sel, progress)
    } else {
        let sel = Alias::new(job.probabilities);
        dispatch(job, &packed, &starts, &sel, progress)
    }
}

/// Runs the counting kernel, or the colour kernel when the job has colours.
fn dispatch<S: Select>(
    job: &ChaosJob<'_>,
    maps: &[PackedMap],
    starts: &[(f32, f32)],
    sel: &S,
    progress: &dyn Progress,
) -> Result<Histogram> {
    match job.colours {
        None => run_with(
            &Raster::of(job),
            &CountKernel {
                job,
                maps,
                starts,
                sel,
            },
            progress,
        ),
        Some(colours) => {
            let kernel = ColourKernel::new(job, maps, colours, sel);
            run_with(&Raster::of(job), &kernel, progress)
        }
    }
}

/// What the chunked driver needs to know about a frame: shared by the 2-D and 3-D kernels.
#[derive(Debug, Clone, Copy)]
pub(super) struct Raster {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) points: u64,
    pub(super) seed: u64,
    pub(super) frame: u64,
    pub(super) threads: usize,
    pub(super) colour: bool,
}

impl Raster {
    fn of(job: &ChaosJob<'_>) -> Raster {
        Raster {
            width: job.width,
            height: job.height,
            points: job.points,
            seed: job.seed,
            frame: job.frame,
            threads: job.threads,
            colour: job.colours.is_some(),
        }
    }
}

/// One way of drawing a chunk's points into a worker's private histogram.
pub(super) trait Kernel: Sync {
    /// A worker's private histogram.
    type Local: Send;
    /// Points a private histogram can take before it must be flushed (its sums could overflow).
    const FLUSH_POINTS: u64;
    /// An empty private histogram (with a dump slot past the raster).
    fn local(&self) -> Self::Local;
    /// Draws `n` points of one chunk.
    fn run_chunk(&self, rng: &mut WyRand, n: u64, local: &mut Self::Local);
    /// Adds a finished private histogram into the merged one.
    fn flush(&self, merged: &mut Histogram, local: Self::Local);
    /// The merged histogram made of the first finished private one. The default flushes it into
    /// an empty histogram; a kernel overrides this to reuse its private histogram or rebuild it
    /// in one sequential pass, which on a one-thread 4096² frame saves a walk over a zeroed
    /// merged histogram whose fresh pages would be faulted in twice (read, then written).
    fn first(&self, raster: &Raster, local: Self::Local) -> Histogram {
        let mut merged = Histogram::zeroed(raster.width, raster.height, raster.colour);
        self.flush(&mut merged, local);
        merged
    }
}

/// The counting kernel: hit counts only.
struct CountKernel<'a, S> {
    job: &'a ChaosJob<'a>,
    maps: &'a [PackedMap],
    starts: &'a [(f32, f32)],
    sel: &'a S,
}

impl<S: Select> Kernel for CountKernel<'_, S> {
    type Local = Cells<u32>;
    // A private u32 histogram cannot overflow before it has seen u32::MAX points.
    const FLUSH_POINTS: u64 = u32::MAX as u64;

    fn local(&self) -> Cells<u32> {
        // One slot past the raster takes the points that fall outside it.
        Cells::zeroed(self.job.width as usize * self.job.height as usize + 1)
    }

    fn run_chunk(&self, rng: &mut WyRand, n: u64, local: &mut Cells<u32>) {
        run_chunk(self.job, self.maps, self.starts, self.sel, rng, n, local);
    }

    fn flush(&self, merged: &mut Histogram, local: Cells<u32>) {
        flush_counts(merged, &local);
    }

    fn first(&self, raster: &Raster, local: Cells<u32>) -> Histogram {
        counts_histogram(raster, local)
    }
}

/// Adds a worker's private counts into the merged histogram (the last slot is the dump slot).
/// Shared with the 3-D kernel.
pub(super) fn flush_counts(merged: &mut Histogram, local: &[u32]) {
    let body = local.len() - 1;
    merged.add_saturating(&local[..body]);
}

/// A worker's private counts as the merged histogram (without the dump slot). Shared with the
/// 3-D kernel.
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
/// stream `WyRand::for_chunk(seed, frame, k)` and draws into the worker's private histogram,
/// merged with integer addition, so the result does not depend on the thread count.
pub(super) fn run_with<K: Kernel>(
    job: &Raster,
    kernel: &K,
    progress: &dyn Progress,
) -> Result<Histogram> {
    let chunks = job.points.div_ceil(CHUNK_POINTS) as usize;
    let next = AtomicUsize::new(0);
    // The first worker to finish hands its private histogram over as the merged one.
    let merged: Mutex<Option<Histogram>> = Mutex::new(None);
    let interrupted = AtomicBool::new(false);
    let flush = |local: K::Local| {
        let mut m = merged.lock().unwrap_or_else(|p| p.into_inner());
        match m.as_mut() {
            Some(h) => kernel.flush(h, local),
            None => *m = Some(kernel.first(job, local)),
        }
    };
    let worker = || {
        let mut local = kernel.local();
        let mut local_points: u64 = 0;
        loop {
            if progress.cancelled() || crate::interrupt::requested() {
                interrupted.store(true, Ordering::Relaxed);
                break;
            }
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= chunks {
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
    let merged = merged.into_inner().unwrap_or_else(|p| p.into_inner());
    Ok(merged.unwrap_or_else(|| Histogram::zeroed(job.width, job.height, job.colour)))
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

/// Draws `n` points of one chunk into `hist` (which has a dump slot at the end).
#[inline(never)]
fn run_chunk<S: Select>(
    job: &ChaosJob<'_>,
    maps: &[PackedMap],
    starts: &[(f32, f32)],
    sel: &S,
    rng: &mut WyRand,
    n: u64,
    hist: &mut [u32],
) {
    let w = job.width;
    let (wf, hf) = (job.width as f32, job.height as f32);
    let dump = (hist.len() - 1) as u32;
    let mut xs = [0f32; LANES];
    let mut ys = [0f32; LANES];
    let restart = |rng: &mut WyRand, x: &mut f32, y: &mut f32| {
        let s = starts[(rng.next_u64() % starts.len() as u64) as usize];
        *x = s.0;
        *y = s.1;
    };
    for l in 0..LANES {
        restart(rng, &mut xs[l], &mut ys[l]);
    }
    for _ in 0..job.warmup {
        for l in 0..LANES {
            let m = &maps[sel.pick(rng.next_u64())];
            (xs[l], ys[l]) = m.apply(xs[l], ys[l]);
        }
    }
    let mut buf = [0u32; LANES * BATCH_STEPS];
    let mut remaining = n;
    while remaining > 0 {
        let steps = (remaining as usize).div_ceil(LANES).min(BATCH_STEPS);
        for s in 0..steps {
            for l in 0..LANES {
                let m = &maps[sel.pick(rng.next_u64())];
                let (x, y) = m.apply(xs[l], ys[l]);
                xs[l] = x;
                ys[l] = y;
                // NaN fails every comparison, so a non-finite point goes to the dump slot.
                let inside = x >= 0.0 && x < wf && y >= 0.0 && y < hf;
                buf[s * LANES + l] = if inside {
                    (y as u32) * w + (x as u32)
                } else {
                    dump
                };
            }
        }
        let take = (steps * LANES).min(remaining as usize);
        for &i in &buf[..take] {
            let c = &mut hist[i as usize];
            *c = c.wrapping_add(1);
        }
        remaining -= take as u64;
        for l in 0..LANES {
            if !(xs[l].is_finite() && ys[l].is_finite()) {
                restart(rng, &mut xs[l], &mut ys[l]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{CurveSpec, Ifs, QuadBezier};
    use crate::render::ViewWindow;
    use glam::DVec2;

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
            world_to_pixel: view.world_to_pixel(96, 48),
            width: 96,
            height: 48,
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
        j.world_to_pixel = view.world_to_pixel(96, 48);
        let h = run_chaos(&j, &NoProgress).unwrap();
        assert!(h.total() < 50_000 && h.total() > 10_000);
        // Left columns of this window (x in [0, 2]) are still covered, nothing lands in pixel 0
        // by accident: pixel 0 is the top-left corner, far above the cloud.
        assert_eq!(h.counts[0], 0);
    }

    #[test]
    fn alias_table_matches_probabilities() {
        let p = [0.5, 0.25, 0.125, 0.125];
        let alias = Alias::new(&p);
        let mut counts = [0u64; 4];
        let mut rng = WyRand::new(5);
        let n = 400_000;
        for _ in 0..n {
            counts[alias.pick(rng.next_u64())] += 1;
        }
        for (c, p) in counts.iter().zip(p) {
            let f = *c as f64 / n as f64;
            assert!((f - p).abs() < 0.005, "frequency {f} for probability {p}");
        }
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
            world_to_pixel: DAffine2::IDENTITY,
            width: 8,
            height: 8,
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
