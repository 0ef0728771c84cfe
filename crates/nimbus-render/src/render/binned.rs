//! Binned accumulation for big canvases: one histogram shared by every worker, split into
//! tiles that fit in L2, and per worker one small buffer of increments per tile.
//!
//! At 4096² a histogram is 64 MB of counts (128 MB of packed colour sums), so a hit added
//! straight into it misses every cache and the walk waits on DRAM. Here a hit only appends its
//! offset inside its tile to that tile's buffer (the buffers' tails are a few KiB, hot in L1);
//! a full buffer is added into its tile in one burst, which then holds [`GREY_HITS_PER_LINE`] hits per
//! cache line of the tile on average, so the tile's lines come from DRAM once per burst instead
//! of once per hit and the burst itself runs at L2 speed.
//!
//! Sharing: a tile is taken under its own lock for a burst. Every hit adds one, and saturating
//! addition of ones gives `min(true count, u32::MAX)` in any order, so the histogram does not
//! depend on which worker flushed what when. Colour cells follow `colour_sums.rs`: a packed
//! cell spills when its count reaches the spill point, whoever's hit brings it there, and a
//! cell's sums (packed, wide and overflow together) are the same in any order.
//!
//! Memory: the shared histogram once, plus per worker buffers of an eighth of the grey
//! histogram (2-byte offsets, 4 hits per 16-cell line) or of a sixth of the colour one; see
//! [`binned_bytes`].

use std::sync::{Mutex, MutexGuard, PoisonError};

use super::cells::Cells;
use super::colour_sums::{ColourSums, ColourTile};

/// Cells from which a raster is binned: below it the private histograms of the direct path fit
/// in L2/L3 well enough that binning's extra pass costs more than it saves (measured: see the
/// bench's `--side` cases).
pub(super) const BIN_FROM_CELLS: usize = 3 << 20;

/// Hits a full buffer holds per 64-byte line of its tile: a burst pays for bringing the tile's
/// lines in only when each line takes several hits (grey: 8 measured faster than 4; colour stays
/// at 4, whose buffers already take as much memory per cell as the merged counts).
const GREY_HITS_PER_LINE: usize = 8;
const COLOUR_HITS_PER_LINE: usize = 4;

/// Grey tile: 2^16 u32 counts, 256 KiB (half of a Zen 1 core's L2), offsets fit in a u16.
const GREY_SHIFT: u32 = 16;
const GREY_TILE: usize = 1 << GREY_SHIFT;
/// Offsets a grey buffer holds before it is flushed.
const GREY_CAP: usize = GREY_HITS_PER_LINE * GREY_TILE / 16;

/// Colour tile: 2^15 packed u64 cells, 256 KiB.
const COLOUR_SHIFT: u32 = 15;
pub(super) const COLOUR_TILE: usize = 1 << COLOUR_SHIFT;
/// Entries a colour buffer holds before it is flushed.
const COLOUR_CAP: usize = COLOUR_HITS_PER_LINE * COLOUR_TILE / 8;

/// Bytes ahead of a buffer's tail that an append reads: the line the tail reaches next is
/// fetched while the tail is still in the current one. A store to a line that is not cached
/// waits for it (the buffer was last read a whole round of bursts ago, so that is DRAM), and a
/// few such stores fill the store queue and stall the append loop; a load does not stall (it
/// overlaps with the rest of the loop) and leaves the line owned, so the store later hits.
const LINE_AHEAD: usize = 64;

/// Whether a raster of `cells` cells is binned.
pub(super) fn binned(cells: usize) -> bool {
    cells >= BIN_FROM_CELLS
}

/// Bytes a binned job of `cells` raster cells allocates at most with `threads` workers: the
/// shared histogram (with its dump slot, padded to whole tiles), every worker's buffers and,
/// for colour, the merged counts (read out after the workers' buffers are freed, so only the
/// larger of the two counts).
pub(super) fn binned_bytes(cells: u64, threads: u64, colour: bool) -> u64 {
    let n = cells + 1;
    if colour {
        let tiles = n.div_ceil(COLOUR_TILE as u64);
        let buffers = tiles * (COLOUR_CAP as u64 * 8 + 4) * threads;
        // Packed u64 and wide [u32; 4] cells, a dirty flag per block (see `colour_sums.rs`).
        n * 24 + n.div_ceil(1024) + buffers.max(cells * 4)
    } else {
        let tiles = n.div_ceil(GREY_TILE as u64);
        let buffers = tiles * (GREY_CAP as u64 * 2 + 4) * threads;
        tiles * GREY_TILE as u64 * 4 + buffers
    }
}

/// Takes a tile's lock; a worker that panicked under it left whole increments behind (a panic
/// aborts the process in release builds anyway).
fn take<T>(tile: &Mutex<T>) -> MutexGuard<'_, T> {
    tile.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The grey histogram's tiles, each under its lock.
pub(super) type GreyTiles<'h> = [Mutex<GreyTile<'h>>];

/// A grey tile's counts and how many hits were ever added into it: while that total is at most
/// `u32::MAX` no count of the tile can reach the limit, and a burst adds without the
/// saturating compare (one instruction less in the chain of a cell hit twice in a row).
pub(super) struct GreyTile<'h> {
    counts: &'h mut [u32; GREY_TILE],
    total: u64,
}

/// The grey histogram shared by tile: counts of `cells` cells and the dump slot.
pub(super) struct GreyShared {
    counts: Vec<u32>,
    cells: usize,
}

impl GreyShared {
    /// Zero counts for `cells` raster cells, the dump slot and padding to whole tiles.
    pub(super) fn zeroed(cells: usize) -> Self {
        let tiles = (cells + 1).div_ceil(GREY_TILE);
        Self {
            counts: vec![0; tiles * GREY_TILE],
            cells,
        }
    }

    /// The counts split into lockable tiles.
    pub(super) fn tiles(&mut self) -> Vec<Mutex<GreyTile<'_>>> {
        // (Zeroed counts: every tile's total is 0.)
        self.counts
            .chunks_exact_mut(GREY_TILE)
            .map(|t| {
                Mutex::new(GreyTile {
                    counts: t.try_into().expect("whole tiles"),
                    total: 0,
                })
            })
            .collect()
    }

    /// The raster's counts (the dump slot and padding dropped).
    pub(super) fn into_counts(mut self) -> Vec<u32> {
        self.counts.truncate(self.cells);
        self.counts
    }
}

/// A worker's grey buffers: per tile, the offsets of hits not yet added, `GREY_CAP` cells from
/// `t * GREY_CAP` on. One buffer (on huge pages where the kernel offers them, see `cells.rs`):
/// appends go to hundreds of tiles' buffers at random, and with 4 KiB pages nearly every one
/// would miss the first-level TLB.
pub(super) struct GreyBins<'t, 'h> {
    tiles: &'t GreyTiles<'h>,
    buf: Cells<u16>,
    fill: Vec<u32>,
}

impl<'t, 'h> GreyBins<'t, 'h> {
    /// Empty buffers for `tiles`.
    pub(super) fn new(tiles: &'t GreyTiles<'h>) -> Self {
        Self {
            tiles,
            buf: Cells::zeroed(tiles.len() * GREY_CAP),
            fill: vec![0; tiles.len()],
        }
    }

    /// Appends a batch of cell indices (the dump slot included: it is a cell of the last tile).
    #[inline(always)]
    pub(super) fn hits(&mut self, index: &[u32]) {
        // Locals, so the stores into the buffer cannot be taken for changes of the fields.
        let (tiles, buf, fill) = (self.tiles, &mut self.buf[..], &mut self.fill[..]);
        let mut ahead = 0u16;
        for &i in index {
            let t = (i >> GREY_SHIFT) as usize;
            // (The mask keeps the offset provably inside the buffer: a fill is always below it.)
            let f = fill[t] as usize & (GREY_CAP - 1);
            let start = t * GREY_CAP;
            ahead ^= buf[start + ((f + LINE_AHEAD / 2) & (GREY_CAP - 1))];
            buf[start + f] = i as u16;
            if f + 1 == GREY_CAP {
                grey_burst(&tiles[t], &buf[start..start + GREY_CAP]);
                fill[t] = 0;
            } else {
                fill[t] = (f + 1) as u32;
            }
        }
        std::hint::black_box(ahead);
    }

    /// Adds every buffer's remaining offsets into the tiles.
    pub(super) fn finish(self) {
        for (t, &n) in self.fill.iter().enumerate() {
            if n > 0 {
                let start = t * GREY_CAP;
                grey_burst(&self.tiles[t], &self.buf[start..start + n as usize]);
            }
        }
    }
}

/// Adds a buffer's offsets into its tile.
#[inline(never)]
fn grey_burst(tile: &Mutex<GreyTile<'_>>, offsets: &[u16]) {
    let mut tile = take(tile);
    tile.total += offsets.len() as u64;
    let unsaturated = tile.total <= u64::from(u32::MAX);
    let counts = &mut *tile.counts;
    if unsaturated {
        for &o in offsets {
            counts[o as usize] += 1;
        }
    } else {
        for &o in offsets {
            let c = &mut counts[o as usize];
            *c = c.saturating_add(1);
        }
    }
}

/// A worker's colour buffers: per tile, entries of a hit's offset in its low 16 bits and its
/// colour levels where the packed increment has them (the increment's count is always one),
/// laid out as the grey buffers are.
pub(super) struct ColourBins<'t, 'h> {
    tiles: &'t [Mutex<ColourTile<'h>>],
    buf: Cells<u64>,
    fill: Vec<u32>,
}

impl<'t, 'h> ColourBins<'t, 'h> {
    /// Empty buffers for `tiles`.
    pub(super) fn new(tiles: &'t [Mutex<ColourTile<'h>>]) -> Self {
        Self {
            tiles,
            buf: Cells::zeroed(tiles.len() * COLOUR_CAP),
            fill: vec![0; tiles.len()],
        }
    }

    /// Appends a batch of cell indices and their packed increments.
    #[inline(always)]
    pub(super) fn hits(&mut self, index: &[u32], increments: &[u64]) {
        let (tiles, buf, fill) = (self.tiles, &mut self.buf[..], &mut self.fill[..]);
        let mut ahead = 0u64;
        for (&i, &q) in index.iter().zip(increments) {
            let t = (i >> COLOUR_SHIFT) as usize;
            let f = fill[t] as usize & (COLOUR_CAP - 1);
            let start = t * COLOUR_CAP;
            ahead ^= buf[start + ((f + LINE_AHEAD / 8) & (COLOUR_CAP - 1))];
            buf[start + f] = (q & !0xffff) | u64::from(i & (COLOUR_TILE as u32 - 1));
            if f + 1 == COLOUR_CAP {
                take(&tiles[t]).add(&buf[start..start + COLOUR_CAP]);
                fill[t] = 0;
            } else {
                fill[t] = (f + 1) as u32;
            }
        }
        std::hint::black_box(ahead);
    }

    /// Adds every buffer's remaining entries into the tiles.
    pub(super) fn finish(self) {
        for (t, &n) in self.fill.iter().enumerate() {
            if n > 0 {
                let start = t * COLOUR_CAP;
                take(&self.tiles[t]).add(&self.buf[start..start + n as usize]);
            }
        }
    }
}

/// The colour sums shared by tile.
pub(super) fn colour_tiles(sums: &mut ColourSums) -> Vec<Mutex<ColourTile<'_>>> {
    sums.tiles(COLOUR_TILE)
        .into_iter()
        .map(Mutex::new)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nimbus_base::rng::WyRand;

    /// The packed increment of one hit of colour levels (r, g, b).
    fn hit(r: u64, g: u64, b: u64) -> u64 {
        1 | r << 16 | g << 32 | b << 48
    }

    #[test]
    fn binned_counts_saturate_at_the_largest_count() {
        let cells = GREY_TILE + 10;
        let mut shared = GreyShared::zeroed(cells);
        {
            let tiles = shared.tiles();
            // Counts as if hits had been added before (both the count and the tile's total).
            for (t, o, c) in [(0, 7, u32::MAX - 2), (1, 3, 5)] {
                let mut tile = take(&tiles[t]);
                tile.counts[o] = c;
                tile.total = u64::from(c);
            }
            let mut bins = GreyBins::new(&tiles);
            // Enough hits of cell 7 to fill its buffer twice over, a few of the second tile.
            bins.hits(&vec![7; 2 * GREY_CAP + 5]);
            bins.hits(&[(GREY_TILE + 3) as u32; 4]);
            bins.hits(&[cells as u32; 3]);
            bins.finish();
        }
        let counts = shared.into_counts();
        assert_eq!(counts.len(), cells);
        assert_eq!((counts[7], counts[GREY_TILE + 3]), (u32::MAX, 9));
        assert_eq!(
            counts.iter().map(|&c| u64::from(c)).sum::<u64>(),
            u64::from(u32::MAX) + 9
        );
    }

    /// Hits through the buffers of two workers (interleaved) give the sums the direct path's
    /// hit loop gives, spills and overflow included.
    #[test]
    fn binned_colour_sums_are_the_direct_sums() {
        let cells = 3 * COLOUR_TILE + 100;
        let mut rng = WyRand::new(5);
        let mut index = Vec::new();
        let mut incr = Vec::new();
        for k in 0..3 * COLOUR_CAP {
            // Half the hits on a few cells (they spill many times), the rest spread out.
            let i = if k % 2 == 0 {
                (rng.next_u64() % 4) as u32 * COLOUR_TILE as u32 + 1
            } else {
                (rng.next_u64() % (cells as u64 + 1)) as u32
            };
            index.push(i);
            incr.push(hit(rng.next_u64() % 256, 255, k as u64 % 7));
        }
        let mut direct = ColourSums::zeroed(cells);
        direct.hits(&index, &incr);
        let mut binned = ColourSums::zeroed(cells);
        // One cell close to the wide limit in both, so a spill moves it to the overflow map.
        for sums in [&mut direct, &mut binned] {
            sums.add(COLOUR_TILE + 1, [(1 << 24) - 300, 0, 5, 0]);
        }
        {
            let tiles = colour_tiles(&mut binned);
            let (mut a, mut b) = (ColourBins::new(&tiles), ColourBins::new(&tiles));
            for (k, (i, q)) in index.chunks(1000).zip(incr.chunks(1000)).enumerate() {
                if k % 2 == 0 {
                    a.hits(i, q)
                } else {
                    b.hits(i, q)
                }
            }
            a.finish();
            b.finish();
            let overflow: Vec<_> = tiles
                .into_iter()
                .map(|t| t.into_inner().unwrap().into_overflow())
                .collect();
            assert!(overflow.iter().any(|o| !o.is_empty()));
            binned.absorb(overflow);
        }
        assert_eq!(binned, direct);
        assert_eq!(binned.counts(), direct.counts());
    }
}
