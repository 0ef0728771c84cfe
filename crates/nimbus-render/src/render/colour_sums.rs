//! The colour sums of a colour histogram, kept in the colour kernel's packed form.
//!
//! Each raster cell is one u64 of four 16-bit fields (count, r, g, b: the count of hits and the
//! sums of their colour levels 0..=255), the cell a hit adds its packed increment
//! `1 | r << 16 | g << 32 | b << 48` to. A field cannot carry into the next while the count is
//! at most [`SPILL_AT`] (257 x 255 = 65535), so a cell that reaches it is spilled into a wide
//! cell of four u32 and cleared: a rare branch, kept out of line. A wide cell that reaches
//! [`WIDE_LIMIT`] hits moves, as u64 sums, to an ordered overflow map (one entry per 2^24 hits of
//! one cell at most), so nothing can overflow and a worker merges its sums once, at the end of
//! the frame.
//!
//! The same structure is the merged histogram's colour: the first worker to finish hands its
//! sums over instead of expanding them into 24 bytes of u64 sums per cell (at 4096² that
//! expansion was 384 MB of fresh pages, about a tenth of a one-thread frame's time). A cell's
//! sums are the sum of its packed fields, its wide cell and its overflow entry; two histograms
//! are equal when every cell's sums are, however they are split.

use std::collections::BTreeMap;

use super::cells::Cells;

/// Hits after which a packed cell must be spilled: one more could carry a colour field.
const SPILL_AT: u64 = 257;

/// Hits at which a wide cell moves to the overflow map: one more spill (at most 257 hits of
/// colour at most 255) keeps its sums below 2^32, as (2^24 + 257) x 255 < 2^32.
const WIDE_LIMIT: u32 = 1 << 24;

/// Wide cells per dirty flag (a 16 KiB stretch).
const WIDE_BLOCK: usize = 1024;

/// Per raster cell, the sums over its hits of the hits' colours, each channel quantised to
/// 0..=255 of linear light (so the mean colour is `sum / (255 * count)`).
#[derive(Clone)]
pub struct ColourSums {
    /// Packed cells, with a dump slot past the raster for points outside it.
    packed: Cells<u64>,
    /// Wide cells (count, r, g, b) that packed cells spill into.
    wide: Vec<[u32; 4]>,
    /// Which blocks of [`WIDE_BLOCK`] wide cells hold anything: readers skip the others (on a
    /// large raster few cells ever spill, and reading the rest would fault in zero pages).
    dirty: Vec<bool>,
    /// Cells whose wide cell reached [`WIDE_LIMIT`] hits: count and sums.
    overflow: BTreeMap<u32, [u64; 4]>,
}

impl ColourSums {
    /// Zero sums for `len` raster cells (and the dump slot).
    pub(super) fn zeroed(len: usize) -> Self {
        let n = len + 1;
        Self {
            packed: Cells::zeroed(n),
            wide: vec![[0; 4]; n],
            dirty: vec![false; n.div_ceil(WIDE_BLOCK)],
            overflow: BTreeMap::new(),
        }
    }

    /// Sums from each cell's count and r, g, b sums (what [`ColourSums::for_each_total`] gives).
    pub fn from_totals(totals: &[[u64; 4]]) -> Self {
        let mut sums = Self::zeroed(totals.len());
        for (i, t) in totals.iter().enumerate() {
            if t[0] > 0 {
                sums.add(i, *t);
            }
        }
        sums
    }

    /// Raster cells.
    pub fn len(&self) -> usize {
        self.packed.len() - 1
    }

    /// True for a raster of no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Cell `i`'s count and r, g, b sums.
    pub fn total(&self, i: usize) -> [u64; 4] {
        let mut t = unpack(self.packed[i]);
        if self.dirty[i / WIDE_BLOCK] {
            for (t, &w) in t.iter_mut().zip(&self.wide[i]) {
                *t += u64::from(w);
            }
        }
        if !self.overflow.is_empty()
            && let Some(o) = self.overflow.get(&(i as u32))
        {
            for (t, &o) in t.iter_mut().zip(o) {
                *t += o;
            }
        }
        t
    }

    /// Cell `i`'s r, g, b sums.
    pub fn get(&self, i: usize) -> [u64; 3] {
        let [_, r, g, b] = self.total(i);
        [r, g, b]
    }

    /// Every cell's r, g, b sums, in raster order.
    pub fn iter(&self) -> impl Iterator<Item = [u64; 3]> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }

    /// Adds packed increments into the cells of `index` (the hit loop of the colour kernels).
    #[inline(always)]
    pub(super) fn hits(&mut self, index: &[u32], increments: &[u64]) {
        let packed: &mut [u64] = &mut self.packed;
        for (&i, &q) in index.iter().zip(increments) {
            let i = i as usize;
            let cell = &mut packed[i];
            *cell += q;
            if *cell & 0xffff == SPILL_AT {
                let dirty = &mut self.dirty[i / WIDE_BLOCK];
                spill(cell, &mut self.wide[i], dirty, &mut self.overflow, i);
            }
        }
    }

    /// The sums split into tiles of `cells` cells (a multiple of [`WIDE_BLOCK`]; the last tile
    /// is shorter) for the binned kernel, which adds into them under a lock per tile. Their
    /// overflow entries come back with [`ColourSums::absorb`].
    pub(super) fn tiles(&mut self, cells: usize) -> Vec<ColourTile<'_>> {
        assert!(cells % WIDE_BLOCK == 0 && cells <= 1 << 16);
        let packed: &mut [u64] = &mut self.packed;
        packed
            .chunks_mut(cells)
            .zip(self.wide.chunks_mut(cells))
            .zip(self.dirty.chunks_mut(cells / WIDE_BLOCK))
            .enumerate()
            .map(|(k, ((packed, wide), dirty))| ColourTile {
                base: k * cells,
                packed,
                wide,
                dirty,
                overflow: BTreeMap::new(),
            })
            .collect()
    }

    /// Takes back the overflow entries of tiles (each cell's in at most one tile).
    pub(super) fn absorb(&mut self, overflow: impl IntoIterator<Item = BTreeMap<u32, [u64; 4]>>) {
        for map in overflow {
            self.overflow.extend(map);
        }
    }

    /// Adds a count and sums to cell `i` (merging histograms; the dump slot is never given).
    pub(super) fn add(&mut self, i: usize, t: [u64; 4]) {
        let wide = &mut self.wide[i];
        if t[0] < u64::from(WIDE_LIMIT - wide[0]) {
            for (w, &v) in wide.iter_mut().zip(&t) {
                // The count is below WIDE_LIMIT, so each sum is below 255 x 2^24 < 2^32.
                *w += v as u32;
            }
            self.dirty[i / WIDE_BLOCK] = true;
        } else {
            let o = self.overflow.entry(i as u32).or_default();
            for (o, &v) in o.iter_mut().zip(&t) {
                *o += v;
            }
        }
    }

    /// Adds every cell of `other` (a histogram of the same raster) into this one, and each
    /// cell's count into `counts` (saturating). Packed cells whose counts sum to at most
    /// [`SPILL_AT`] stay packed (no field can carry), so merging a second thread's histogram of
    /// a large, sparse raster does not fault in this one's wide cells.
    pub(super) fn merge(&mut self, other: &ColourSums, counts: &mut [u32]) {
        let n = self.len().min(counts.len());
        let theirs: &[u64] = &other.packed;
        for i in 0..n {
            let b = theirs[i];
            if b == 0 {
                continue;
            }
            let a = self.packed[i];
            if (a & 0xffff) + (b & 0xffff) <= SPILL_AT {
                self.packed[i] = a + b;
            } else {
                self.add(i, unpack(b));
            }
            counts[i] = counts[i].saturating_add((b & 0xffff) as u32);
        }
        for (block, _) in other.dirty.iter().enumerate().filter(|(_, d)| **d) {
            let start = block * WIDE_BLOCK;
            let end = (start + WIDE_BLOCK).min(n);
            for (i, w) in (start..end).zip(&other.wide[start..end]) {
                let t = w.map(u64::from);
                if t[0] > 0 {
                    counts[i] = counts[i].saturating_add(t[0] as u32);
                    self.add(i, t);
                }
            }
        }
        for (&i, t) in other.overflow.range(..n as u32) {
            let i = i as usize;
            counts[i] = counts[i].saturating_add(u32::try_from(t[0]).unwrap_or(u32::MAX));
            let o = self.overflow.entry(i as u32).or_default();
            for (o, &v) in o.iter_mut().zip(t) {
                *o += v;
            }
        }
    }

    /// Every cell's count (saturating at `u32::MAX`), in raster order.
    pub(super) fn counts(&self) -> Vec<u32> {
        let mut counts = Vec::with_capacity(self.len());
        self.for_each_total(|t| counts.push(u32::try_from(t[0]).unwrap_or(u32::MAX)));
        counts
    }

    /// Calls `f` with every cell's count and sums, in raster order: block by block, reading a
    /// block's wide cells only if it spilled and walking the overflow map alongside, which is
    /// several times quicker than [`ColourSums::total`] cell by cell.
    pub fn for_each_total(&self, mut f: impl FnMut([u64; 4])) {
        let n = self.len();
        let packed: &[u64] = &self.packed;
        let mut overflow = self.overflow.range(..n as u32).peekable();
        for (b, cells) in packed[..n].chunks(WIDE_BLOCK).enumerate() {
            let start = b * WIDE_BLOCK;
            let wide = self.dirty[b].then(|| &self.wide[start..start + cells.len()]);
            for (k, &cell) in cells.iter().enumerate() {
                let mut t = unpack(cell);
                if let Some(wide) = wide {
                    for (t, &w) in t.iter_mut().zip(&wide[k]) {
                        *t += u64::from(w);
                    }
                }
                if let Some((_, o)) = overflow.next_if(|(i, _)| **i as usize == start + k) {
                    for (t, &o) in t.iter_mut().zip(o) {
                        *t += o;
                    }
                }
                f(t);
            }
        }
    }
}

/// A tile of a [`ColourSums`]: its cells from `base` on, with the overflow entries of its
/// cells kept aside until [`ColourSums::absorb`] takes them back.
pub(super) struct ColourTile<'h> {
    base: usize,
    packed: &'h mut [u64],
    wide: &'h mut [[u32; 4]],
    dirty: &'h mut [bool],
    overflow: BTreeMap<u32, [u64; 4]>,
}

impl ColourTile<'_> {
    /// Adds binned entries: a cell offset in the low 16 bits, colour levels where a packed
    /// increment has them (the count, always one, is put back here). The same spill as
    /// [`ColourSums::hits`], so the sums are the same whichever path added them.
    #[inline(never)]
    pub(super) fn add(&mut self, entries: &[u64]) {
        for &e in entries {
            let o = (e & 0xffff) as usize;
            let cell = &mut self.packed[o];
            *cell += (e & !0xffff) | 1;
            if *cell & 0xffff == SPILL_AT {
                let dirty = &mut self.dirty[o / WIDE_BLOCK];
                spill(
                    cell,
                    &mut self.wide[o],
                    dirty,
                    &mut self.overflow,
                    self.base + o,
                );
            }
        }
    }

    /// The tile's overflow entries.
    pub(super) fn into_overflow(self) -> BTreeMap<u32, [u64; 4]> {
        self.overflow
    }
}

/// A packed cell's four fields: count, r, g, b.
fn unpack(cell: u64) -> [u64; 4] {
    [0, 16, 32, 48].map(|s| (cell >> s) & 0xffff)
}

/// Spills the full packed `cell` of pixel `i` into its wide cell, moving a wide cell that reached
/// [`WIDE_LIMIT`] to the overflow map. Out of line: it is rare, and keeping it out of the hit
/// loop keeps that loop small.
#[cold]
#[inline(never)]
fn spill(
    cell: &mut u64,
    wide: &mut [u32; 4],
    dirty: &mut bool,
    overflow: &mut BTreeMap<u32, [u64; 4]>,
    i: usize,
) {
    let c = std::mem::take(cell);
    for (k, w) in wide.iter_mut().enumerate() {
        *w += ((c >> (16 * k)) & 0xffff) as u32;
    }
    *dirty = true;
    if wide[0] >= WIDE_LIMIT {
        let o = overflow.entry(i as u32).or_default();
        for (o, w) in o.iter_mut().zip(std::mem::take(wide)) {
            *o += u64::from(w);
        }
    }
}

impl PartialEq for ColourSums {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && (0..self.len()).all(|i| self.get(i) == other.get(i))
    }
}

impl Eq for ColourSums {}

impl std::fmt::Debug for ColourSums {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ColourSums")
            .field("cells", &self.len())
            .field("spilled_blocks", &self.dirty.iter().filter(|&&d| d).count())
            .field("overflowed_cells", &self.overflow.len())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The packed increment of one hit of colour levels (r, g, b).
    fn hit(r: u64, g: u64, b: u64) -> u64 {
        1 | r << 16 | g << 32 | b << 48
    }

    #[test]
    fn hits_spill_and_overflow_without_losing_anything() {
        let mut sums = ColourSums::zeroed(3);
        // Pixel 1 has already spilled to just under the limit; 300 more hits spill it again
        // past the limit, into the overflow map.
        let before = WIDE_LIMIT - 100;
        sums.wide[1] = [before, before * 255, 0, before * 3];
        sums.dirty[0] = true;
        let index = [1u32; 300];
        let incr = [hit(255, 1, 0); 300];
        sums.hits(&index, &incr);
        sums.hits(&[0, 0], &[hit(0, 0, 255); 2]);
        assert_eq!(sums.overflow.len(), 1);
        let n = u64::from(before) + 300;
        assert_eq!(sums.total(1), [n, n * 255, 300, u64::from(before) * 3]);
        assert_eq!(sums.get(0), [0, 0, 510]);
        assert_eq!(sums.get(2), [0; 3]);
        assert_eq!(sums.counts(), [2, n as u32, 0]);
        let mut all = Vec::new();
        sums.for_each_total(|t| all.push(t));
        assert_eq!(all, (0..3).map(|i| sums.total(i)).collect::<Vec<_>>());
    }

    #[test]
    fn equal_sums_split_differently_are_equal_and_merge_adds() {
        let mut a = ColourSums::zeroed(2);
        a.hits(&[0; 260], &[hit(10, 20, 30); 260]);
        let mut b = ColourSums::zeroed(2);
        for _ in 0..260 {
            b.add(0, [1, 10, 20, 30]);
        }
        assert_eq!(a, b);
        b.add(1, [1, 1, 1, 1]);
        assert_ne!(a, b);
        let mut counts = a.counts();
        a.merge(&b, &mut counts);
        assert_eq!(counts, [520, 1]);
        assert_eq!(a.get(0), [5200, 10400, 15600]);
        assert_eq!(a.get(1), [1, 1, 1]);
        // Merging a histogram whose cells spilled and overflowed adds every part of them.
        let mut c = ColourSums::zeroed(2);
        c.hits(&[1; 300], &[hit(1, 2, 3); 300]);
        c.add(1, [u64::from(WIDE_LIMIT), 0, 0, 5]);
        let mut d = ColourSums::zeroed(2);
        d.hits(&[1; 100], &[hit(1, 1, 1); 100]);
        let mut dc = d.counts();
        d.merge(&c, &mut dc);
        let n = 400 + u64::from(WIDE_LIMIT);
        assert_eq!(dc, [0, n as u32]);
        assert_eq!(d.total(1), [n, 400, 700, 1005]);
        // A merge whose count would pass the wide limit goes to the overflow map.
        a.add(1, [u64::from(WIDE_LIMIT), 7, 8, 9]);
        assert_eq!(a.get(1), [8, 9, 10]);
        assert_eq!(a.overflow.len(), 1);
    }
}
