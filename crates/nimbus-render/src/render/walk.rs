//! The chaos-game kernel, written once for every space and target: [`LANES`] interleaved
//! walkers per chunk step through maps packed as f32 in the target's grid coordinates, with or
//! without a colour (the colour IFS: each step also applies the map's colour part
//! c -> (1 - s) c + s C with the same random draw), and each batch of cell indices (and packed
//! colour increments) is added into the worker's private cells in a second tight loop, which
//! keeps the histogram's cache misses out of the walkers' dependency chains.
//!
//! A hit adds 1 to its cell's count and, with colour, the colour rounded to 0..=255 per channel
//! to the cell's three sums ([`ColourSums`]). Integer sums do not depend on the order of
//! addition, so a frame is the same for any thread count.

use glam::{DAffine2, DAffine3};

use std::sync::Mutex;

use super::binned::{ColourBins, GreyBins, GreyTiles};
use super::cells::Cells;
use super::chaos::{
    BATCH_STEPS, Histogram, Kernel, LANES, Raster, colour_histogram, counts_histogram,
    flush_colour, flush_counts, merge_local,
};
use super::colour_sums::{ColourSums, ColourTile};
use super::select::Select;
use super::target::Locate;
use nimbus_base::rng::WyRand;
use nimbus_geom::geom::{ColourMap, Plane, Space, Space3};

/// A space the kernel walks in: its maps packed as f32 and a walker's point as f32 lanes.
pub trait Walk: Space {
    /// A walker's point in grid coordinates.
    type Lane: Copy + Default + Send + Sync;
    /// A map in grid coordinates, packed for the inner loop.
    type Packed: Copy + Send + Sync;
    /// Packs a map (already in grid coordinates) as f32.
    fn pack(m: &Self::Map) -> Self::Packed;
    /// The packed map applied to a point.
    fn step(m: &Self::Packed, p: Self::Lane) -> Self::Lane;
    /// A point (already in grid coordinates) as f32.
    fn lane(p: Self::Point) -> Self::Lane;
    /// Whether every coordinate of a walker is finite.
    fn lane_finite(p: Self::Lane) -> bool;
    /// A walker's point in 3-D (z = 0 in the plane).
    fn lane_3d(p: Self::Lane) -> [f32; 3];
    /// The points of a chunk's [`LANES`] walkers, as the kernel keeps them.
    type Lanes: Copy + Default;
    /// Walker `l`'s point.
    fn get(lanes: &Self::Lanes, l: usize) -> Self::Lane;
    /// Sets walker `l`'s point.
    fn set(lanes: &mut Self::Lanes, l: usize, p: Self::Lane);
    /// Coordinate `axis` of every walker.
    fn column(lanes: &Self::Lanes, axis: usize) -> [f32; LANES];
    /// Steps every walker, walker `l` by map `ks[l]`: the arithmetic of [`Walk::step`], walker by
    /// walker, so a space may do it for all walkers at once (the plane does, in SIMD).
    #[inline(always)]
    fn step_lanes(maps: &[Self::Packed], ks: &[usize; LANES], lanes: &mut Self::Lanes) {
        for (l, &k) in ks.iter().enumerate() {
            let q = Self::step(&maps[k], Self::get(lanes, l));
            Self::set(lanes, l, q);
        }
    }
}

/// A map of the plane packed for the inner loop: (x, y) -> (a x + b y + e, c x + d y + f).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C, align(32))]
pub struct PackedMap {
    pub(super) a: f32,
    pub(super) b: f32,
    pub(super) c: f32,
    pub(super) d: f32,
    pub(super) e: f32,
    pub(super) f: f32,
}

impl Walk for Plane {
    type Lane = [f32; 2];
    type Packed = PackedMap;

    fn pack(m: &DAffine2) -> PackedMap {
        PackedMap {
            a: m.matrix2.x_axis.x as f32,
            b: m.matrix2.y_axis.x as f32,
            c: m.matrix2.x_axis.y as f32,
            d: m.matrix2.y_axis.y as f32,
            e: m.translation.x as f32,
            f: m.translation.y as f32,
        }
    }

    #[inline(always)]
    fn step(m: &PackedMap, [x, y]: [f32; 2]) -> [f32; 2] {
        [m.a * x + m.b * y + m.e, m.c * x + m.d * y + m.f]
    }

    fn lane(p: glam::DVec2) -> [f32; 2] {
        [p.x as f32, p.y as f32]
    }

    #[inline(always)]
    fn lane_finite([x, y]: [f32; 2]) -> bool {
        x.is_finite() && y.is_finite()
    }

    fn lane_3d([x, y]: [f32; 2]) -> [f32; 3] {
        [x, y, 0.0]
    }

    // One array per coordinate: an `[f32; 2]` per walker is moved around as one 64-bit integer
    // and unpacked into float registers at every step (measured: 6 more instructions a step).
    type Lanes = [[f32; LANES]; 2];

    #[inline(always)]
    fn get(lanes: &Self::Lanes, l: usize) -> [f32; 2] {
        [lanes[0][l], lanes[1][l]]
    }

    #[inline(always)]
    fn set(lanes: &mut Self::Lanes, l: usize, [x, y]: [f32; 2]) {
        lanes[0][l] = x;
        lanes[1][l] = y;
    }

    #[inline(always)]
    fn column(lanes: &Self::Lanes, axis: usize) -> [f32; LANES] {
        lanes[axis]
    }

    #[inline(always)]
    fn step_lanes(maps: &[PackedMap], ks: &[usize; LANES], lanes: &mut Self::Lanes) {
        super::lanes::step_plane(maps, ks, lanes);
    }
}

/// A map of space packed as f32: (x, y, z) -> M (x, y, z) + t.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C, align(64))]
pub struct PackedMap3 {
    pub(super) m: [f32; 9],
    pub(super) t: [f32; 3],
}

impl Walk for Space3 {
    type Lane = [f32; 3];
    type Packed = PackedMap3;

    fn pack(a: &DAffine3) -> PackedMap3 {
        PackedMap3 {
            m: a.matrix3.to_cols_array().map(|v| v as f32),
            t: a.translation.to_array().map(|v| v as f32),
        }
    }

    #[inline(always)]
    fn step(p: &PackedMap3, [x, y, z]: [f32; 3]) -> [f32; 3] {
        let m = &p.m;
        [
            m[0] * x + m[3] * y + m[6] * z + p.t[0],
            m[1] * x + m[4] * y + m[7] * z + p.t[1],
            m[2] * x + m[5] * y + m[8] * z + p.t[2],
        ]
    }

    fn lane(p: glam::DVec3) -> [f32; 3] {
        p.to_array().map(|v| v as f32)
    }

    #[inline(always)]
    fn lane_finite(p: [f32; 3]) -> bool {
        p.iter().all(|v| v.is_finite())
    }

    fn lane_3d(p: [f32; 3]) -> [f32; 3] {
        p
    }

    // One array per coordinate, as in the plane: the walkers move in SIMD.
    type Lanes = [[f32; LANES]; 3];

    #[inline(always)]
    fn get(lanes: &Self::Lanes, l: usize) -> [f32; 3] {
        [lanes[0][l], lanes[1][l], lanes[2][l]]
    }

    #[inline(always)]
    fn set(lanes: &mut Self::Lanes, l: usize, p: [f32; 3]) {
        for (axis, v) in lanes.iter_mut().zip(p) {
            axis[l] = v;
        }
    }

    #[inline(always)]
    fn column(lanes: &Self::Lanes, axis: usize) -> [f32; LANES] {
        lanes[axis]
    }

    #[inline(always)]
    fn step_lanes(maps: &[PackedMap3], ks: &[usize; LANES], lanes: &mut Self::Lanes) {
        super::lanes::step_space(maps, ks, lanes);
    }
}

/// A colour map packed for the inner loop: c -> keep * c + add.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(16))]
pub(super) struct PackedColour {
    pub(super) keep: f32,
    pub(super) add: [f32; 3],
}

impl PackedColour {
    fn new(m: &ColourMap) -> Self {
        Self {
            keep: (1.0 - m.blend()) as f32,
            add: m.colour().map(|c| (m.blend() * c) as f32),
        }
    }
}

/// A walker's starting state: the fixed point of one map (in grid coordinates) and that map's
/// colour, a point of the joint attractor.
#[derive(Debug, Clone, Copy)]
struct Start<P> {
    p: P,
    colour: [f32; 3],
}

/// A channel in [0, 1] rounded to 0..=255 (to nearest, ties to even): adding 2^23 leaves the
/// rounded integer in the low mantissa bits, which is cheaper than a saturating float-to-int
/// cast and exact on every IEEE 754 machine.
#[inline(always)]
fn level(v: f32) -> u64 {
    // v <= 1 (a convex combination of colours in [0, 1]), so v * 255 < 255.5.
    u64::from((v * 255.0 + 8_388_608.0).to_bits() & 0xff)
}

/// The colours of a chunk's [`LANES`] walkers, one array per channel (so a step blends the
/// walkers' reds in one register, their greens in another, ...).
pub(super) type Tints = [[f32; LANES]; 3];

/// Walker `l`'s colour.
#[inline(always)]
fn tint(t: &Tints, l: usize) -> [f32; 3] {
    [t[0][l], t[1][l], t[2][l]]
}

/// Sets walker `l`'s colour.
#[inline(always)]
fn set_tint(t: &mut Tints, l: usize, c: [f32; 3]) {
    for (channel, v) in t.iter_mut().zip(c) {
        channel[l] = v;
    }
}

/// A hit's increment of its cell's packed count and colour sums (see [`ColourSums`]).
#[inline(always)]
pub(super) fn packed_colour(c: &[f32; 3]) -> u64 {
    1 | level(c[0]) << 16 | level(c[1]) << 32 | level(c[2]) << 48
}

/// The walkers of one frame: its maps in grid coordinates, their colours, where walkers start,
/// the map selector and the warm-up.
pub(super) struct Walkers<'a, S: Walk, Sel> {
    maps: Vec<S::Packed>,
    /// The maps' colour parts (same order), empty without colour.
    colour_maps: Vec<PackedColour>,
    starts: Vec<Start<S::Lane>>,
    sel: &'a Sel,
    warmup: u32,
    cells: usize,
}

impl<'a, S: Walk, Sel: Select> Walkers<'a, S, Sel> {
    /// The walkers of `maps` (world coordinates) conjugated by `to_grid`, with `colours` when
    /// the frame tracks colour, drawing into `cells` cells.
    pub(super) fn new(
        maps: &[S::Map],
        colours: Option<&[ColourMap]>,
        to_grid: &S::Map,
        sel: &'a Sel,
        warmup: u32,
        cells: usize,
    ) -> Self {
        let from_grid = S::inverse(to_grid);
        let packed: Vec<S::Packed> = maps
            .iter()
            .map(|m| S::pack(&S::compose(&S::compose(to_grid, m), &from_grid)))
            .collect();
        let colour_of = |i: usize| {
            colours
                .and_then(|c| c.get(i))
                .map_or([1.0; 3], |c| c.colour().map(|v| v as f32))
        };
        // Walkers start on the attractor: the fixed point of a map lies on it.
        let mut starts: Vec<Start<S::Lane>> = maps
            .iter()
            .enumerate()
            .filter_map(|(i, m)| {
                let p = S::apply(to_grid, S::fixed_point(m)?);
                S::is_finite(p).then(|| Start {
                    p: S::lane(p),
                    colour: colour_of(i),
                })
            })
            .collect();
        if starts.is_empty() {
            starts.push(Start {
                p: S::Lane::default(),
                colour: colour_of(0),
            });
        }
        let colour_maps = colours.map_or_else(Vec::new, |c| {
            let mut packed_colours: Vec<PackedColour> = c.iter().map(PackedColour::new).collect();
            // A colour step reads the colour of every map it may pick.
            packed_colours.resize(packed.len(), PackedColour::default());
            packed_colours
        });
        Self {
            maps: packed,
            colour_maps,
            starts,
            sel,
            warmup,
            cells,
        }
    }

    /// Walker `l` back at one of the starts, drawn from the stream.
    fn restart_lane(&self, rng: &mut WyRand, p: &mut S::Lanes, c: &mut Tints, l: usize) {
        let s = self.starts[(rng.next_u64() % self.starts.len() as u64) as usize];
        S::set(p, l, s.p);
        set_tint(c, l, s.colour);
    }

    /// Walks `n` points of one chunk: every step's point and colour go to `record`, which is
    /// told when a batch of [`LANES`] x [`BATCH_STEPS`] (or the chunk's last, shorter one) is
    /// complete.
    #[inline(always)]
    fn run<R: Record<S::Lane>, const COLOUR: bool>(
        &self,
        record: &mut R,
        rng: &mut WyRand,
        n: u64,
    ) {
        let hot = Hot::<S, Sel> {
            maps: &self.maps,
            colour_maps: &self.colour_maps,
            sel: self.sel.clone(),
        };
        let mut p = S::Lanes::default();
        let mut c = Tints::default();
        for l in 0..LANES {
            self.restart_lane(rng, &mut p, &mut c, l);
        }
        for _ in 0..self.warmup {
            hot.step_all::<COLOUR>(rng, &mut p, &mut c);
        }
        let mut cells = [R::Cell::default(); LANES * BATCH_STEPS];
        let mut colours = [R::Colour::default(); LANES * BATCH_STEPS];
        let mut remaining = n;
        while remaining > 0 {
            let steps = (remaining as usize).div_ceil(LANES).min(BATCH_STEPS);
            for s in 0..steps {
                let at = s * LANES;
                if R::DRAWS {
                    // A record that draws (a fog coin) takes its draw right after its walker's
                    // step, walker by walker, so where a walker's map is drawn depends on
                    // whether the walkers before it drew. Mostly every walker does: assume so
                    // (maps from draws 1, 3, 5, 7, coins from 2, 4, 6, 8), move all at once,
                    // and walk one by one only the walkers after the first that did not draw.
                    let before = (p, c);
                    let ks = std::array::from_fn(|l| hot.sel.pick(rng.ahead(2 * l as u64 + 1)));
                    hot.move_all::<COLOUR>(&ks, &mut p, &mut c);
                    let coins = std::array::from_fn(|l| rng.ahead(2 * l as u64 + 2));
                    let cells = &mut cells[at..at + LANES];
                    let colours = &mut colours[at..at + LANES];
                    let (done, draws) = record.put_lanes_drawn::<S>(&p, &c, &coins, cells, colours);
                    rng.skip(draws);
                    for l in done..LANES {
                        S::set(&mut p, l, S::get(&before.0, l));
                        set_tint(&mut c, l, tint(&before.1, l));
                        hot.step_one::<COLOUR>(rng, &mut p, l, &mut c);
                        (cells[l], colours[l]) = record.put(S::get(&p, l), &tint(&c, l), rng);
                    }
                } else {
                    // Without one, the walkers' draws come first, then the walkers move and are
                    // located together: the same draws in the same order, fewer instructions.
                    hot.step_all::<COLOUR>(rng, &mut p, &mut c);
                    record.put_lanes::<S>(
                        &p,
                        &c,
                        rng,
                        &mut cells[at..at + LANES],
                        &mut colours[at..at + LANES],
                    );
                }
            }
            let take = (steps * LANES).min(remaining as usize);
            record.batch(&cells[..take], &colours[..take]);
            remaining -= take as u64;
            for l in 0..LANES {
                if !S::lane_finite(S::get(&p, l)) {
                    self.restart_lane(rng, &mut p, &mut c, l);
                }
            }
        }
    }
}

/// What a step reads, copied out of the walkers into a local for the walk: slices and a
/// selector held by value stay in registers, where fields read through the walkers' pointer
/// would be reloaded after every store into the histogram (the compiler cannot tell that the
/// histogram does not overlap them).
struct Hot<'a, S: Walk, Sel> {
    maps: &'a [S::Packed],
    colour_maps: &'a [PackedColour],
    sel: Sel,
}

impl<S: Walk, Sel: Select> Hot<'_, S, Sel> {
    /// The colour part of map `k` applied to walker `l`'s colour.
    #[inline(always)]
    fn colour_step(&self, k: usize, c: &mut Tints, l: usize) {
        let m = &self.colour_maps[k];
        for (channel, add) in c.iter_mut().zip(m.add) {
            channel[l] = m.keep * channel[l] + add;
        }
    }

    /// One step of walker `l`: one draw picks its map.
    #[inline(always)]
    fn step_one<const COLOUR: bool>(
        &self,
        rng: &mut WyRand,
        p: &mut S::Lanes,
        l: usize,
        c: &mut Tints,
    ) {
        let k = self.sel.pick(rng.next_u64());
        S::set(p, l, S::step(&self.maps[k], S::get(p, l)));
        if COLOUR {
            self.colour_step(k, c, l);
        }
    }

    /// One step of every walker: their draws in walker order, then the moves.
    #[inline(always)]
    fn step_all<const COLOUR: bool>(&self, rng: &mut WyRand, p: &mut S::Lanes, c: &mut Tints) {
        let ks: [usize; LANES] = std::array::from_fn(|_| self.sel.pick(rng.next_u64()));
        self.move_all::<COLOUR>(&ks, p, c);
    }

    /// Every walker moved by its map `ks[l]`.
    #[inline(always)]
    fn move_all<const COLOUR: bool>(&self, ks: &[usize; LANES], p: &mut S::Lanes, c: &mut Tints) {
        S::step_lanes(self.maps, ks, p);
        if COLOUR {
            super::lanes::colour_step(self.colour_maps, ks, c);
        }
    }
}

/// What a walk does with its points: each step becomes a cell and a colour in the walk's
/// batch buffers (locals of the walk, apart from the record, so that storing into them cannot
/// be taken for a change of the record's fields), and each full batch is handed over.
trait Record<P> {
    /// What a step leaves in the first buffer.
    type Cell: Copy + Default;
    /// What a step leaves in the second buffer (`()` when nothing).
    type Colour: Copy + Default;
    /// Whether `put` draws from the chunk's stream (a fog coin): such a record is given its
    /// walkers one at a time, each right after its step.
    const DRAWS: bool;
    /// A step's point and colour (the rng is the chunk's, for a fog coin).
    fn put(&self, p: P, c: &[f32; 3], rng: &mut WyRand) -> (Self::Cell, Self::Colour);
    /// Every walker's step at once (for a record that does not draw): what `put` leaves for
    /// each, in walker order.
    #[inline(always)]
    fn put_lanes<S: Walk<Lane = P>>(
        &self,
        p: &S::Lanes,
        c: &Tints,
        rng: &mut WyRand,
        cells: &mut [Self::Cell],
        colours: &mut [Self::Colour],
    ) {
        for l in 0..LANES {
            (cells[l], colours[l]) = self.put(S::get(p, l), &tint(c, l), rng);
        }
    }
    /// For a record that draws: the walkers' steps at once, made as though each drew one coin
    /// (walker `l` the coin `coins[l]`), kept for the walkers up to and including the first that
    /// does not draw (all of them when every walker draws): how many that is and how many draws
    /// of the stream they took, (0, 0) for a record that cannot tell.
    #[inline(always)]
    fn put_lanes_drawn<S: Walk<Lane = P>>(
        &self,
        _p: &S::Lanes,
        _c: &Tints,
        _coins: &[u64; LANES],
        _cells: &mut [Self::Cell],
        _colours: &mut [Self::Colour],
    ) -> (usize, u64) {
        (0, 0)
    }
    /// A complete batch.
    fn batch(&mut self, cells: &[Self::Cell], colours: &[Self::Colour]);
}

/// A grey raster's record: each step's cell index (`dump` for points not drawn), handed to
/// `hits` batch by batch.
struct Counted<L, F> {
    locator: L,
    dump: u32,
    hits: F,
}

impl<P, L: Locate<P>, F: FnMut(&[u32])> Record<P> for Counted<L, F> {
    type Cell = u32;
    type Colour = ();
    const DRAWS: bool = L::DRAWS;

    #[inline(always)]
    fn put(&self, p: P, _c: &[f32; 3], rng: &mut WyRand) -> (u32, ()) {
        (self.locator.cell(p, rng, self.dump), ())
    }

    #[inline(always)]
    fn put_lanes<S: Walk<Lane = P>>(
        &self,
        p: &S::Lanes,
        _c: &Tints,
        rng: &mut WyRand,
        cells: &mut [u32],
        _colours: &mut [()],
    ) {
        cells.copy_from_slice(&self.locator.cells::<S>(p, rng, self.dump));
    }

    #[inline(always)]
    fn put_lanes_drawn<S: Walk<Lane = P>>(
        &self,
        p: &S::Lanes,
        _c: &Tints,
        coins: &[u64; LANES],
        cells: &mut [u32],
        _colours: &mut [()],
    ) -> (usize, u64) {
        drawn_cells::<P, S, L>(&self.locator, p, coins, self.dump, cells)
    }

    #[inline(always)]
    fn batch(&mut self, cells: &[u32], _: &[()]) {
        (self.hits)(cells);
    }
}

/// The cells of walkers that each drew one coin (walker `l` the coin `coins[l]`) into `cells`:
/// how many walkers are done and how many draws they took (see [`Record::put_lanes_drawn`]).
#[inline(always)]
fn drawn_cells<P, S: Walk<Lane = P>, L: Locate<P>>(
    locator: &L,
    p: &S::Lanes,
    coins: &[u64; LANES],
    dump: u32,
    cells: &mut [u32],
) -> (usize, u64) {
    let Some(before) = locator.cells_before_coin::<S>(p, dump) else {
        return (0, 0);
    };
    let keeps = locator.keeps_lanes::<S>(p, coins);
    // The first walker that does not draw is done too (it is where it should be, off the
    // raster); those after it drew their maps from the wrong draws.
    let (done, draws) = match before.iter().position(|&c| c == dump) {
        // Walker j drew its map only.
        Some(j) => (j + 1, 2 * j as u64 + 1),
        None => (LANES, 2 * LANES as u64),
    };
    for ((out, cell), keep) in cells.iter_mut().zip(before).zip(keeps).take(done) {
        *out = if keep { cell } else { dump };
    }
    (done, draws)
}

/// A colour raster's record: each step's cell index and its packed colour increment (see
/// [`ColourSums`]), handed to `hits` batch by batch.
struct Coloured<L, F> {
    locator: L,
    dump: u32,
    hits: F,
}

impl<P, L: Locate<P>, F: FnMut(&[u32], &[u64])> Record<P> for Coloured<L, F> {
    type Cell = u32;
    type Colour = u64;
    const DRAWS: bool = L::DRAWS;

    #[inline(always)]
    fn put(&self, p: P, c: &[f32; 3], rng: &mut WyRand) -> (u32, u64) {
        (self.locator.cell(p, rng, self.dump), packed_colour(c))
    }

    #[inline(always)]
    fn put_lanes<S: Walk<Lane = P>>(
        &self,
        p: &S::Lanes,
        c: &Tints,
        rng: &mut WyRand,
        cells: &mut [u32],
        colours: &mut [u64],
    ) {
        cells.copy_from_slice(&self.locator.cells::<S>(p, rng, self.dump));
        colours.copy_from_slice(&super::lanes::packed_colours(c));
    }

    #[inline(always)]
    fn put_lanes_drawn<S: Walk<Lane = P>>(
        &self,
        p: &S::Lanes,
        c: &Tints,
        coins: &[u64; LANES],
        cells: &mut [u32],
        colours: &mut [u64],
    ) -> (usize, u64) {
        colours.copy_from_slice(&super::lanes::packed_colours(c));
        drawn_cells::<P, S, L>(&self.locator, p, coins, self.dump, cells)
    }

    #[inline(always)]
    fn batch(&mut self, cells: &[u32], colours: &[u64]) {
        (self.hits)(cells, colours);
    }
}

/// A point list's record: each step's point (in world coordinates: the walkers of a point list
/// are not conjugated) and colour, handed to `out` batch by batch.
struct Listed<F>(F);

impl<P: Copy + Default, F: FnMut(&[P], &[[f32; 3]])> Record<P> for Listed<F> {
    type Cell = P;
    type Colour = [f32; 3];
    const DRAWS: bool = false;

    #[inline(always)]
    fn put(&self, p: P, c: &[f32; 3], _rng: &mut WyRand) -> (P, [f32; 3]) {
        (p, *c)
    }

    fn batch(&mut self, points: &[P], colours: &[[f32; 3]]) {
        (self.0)(points, colours);
    }
}

impl<S: Walk, Sel: Select> Walkers<'_, S, Sel> {
    /// Walks `n` points of one chunk, handing each batch of points (world coordinates) and
    /// their colours to `out`: the same walk as a raster's, for a point list.
    pub(super) fn list(
        &self,
        rng: &mut WyRand,
        n: u64,
        colour: bool,
        out: impl FnMut(&[S::Lane], &[[f32; 3]]),
    ) {
        let mut listed = Listed(out);
        if colour {
            self.run::<_, true>(&mut listed, rng, n);
        } else {
            self.run::<_, false>(&mut listed, rng, n);
        }
    }
}

/// The counting kernel: hit counts only.
pub(super) struct Counts<'a, S: Walk, Sel, L>(pub(super) &'a Walkers<'a, S, Sel>, pub(super) &'a L);

impl<S: Walk, Sel: Select, L: Locate<S::Lane>> Kernel for Counts<'_, S, Sel, L> {
    type Local = Cells<u32>;
    // A private u32 histogram cannot overflow before it has seen u32::MAX points.
    const FLUSH_POINTS: u64 = u32::MAX as u64;

    fn local(&self) -> Cells<u32> {
        // One slot past the raster takes the points that are not drawn.
        Cells::zeroed(self.0.cells + 1)
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, hist: &mut Cells<u32>) {
        let hist: &mut [u32] = hist;
        let dump = (hist.len() - 1) as u32;
        let mut record = Counted {
            locator: *self.1,
            dump,
            hits: |index: &[u32]| {
                for &i in index {
                    let c = &mut hist[i as usize];
                    *c = c.wrapping_add(1);
                }
            },
        };
        self.0.run::<_, false>(&mut record, rng, n);
    }

    fn hand_over(&self, raster: &Raster, merged: &Mutex<Option<Histogram>>, local: Cells<u32>) {
        merge_local(
            merged,
            local,
            |m, l| flush_counts(m, &l),
            |l| counts_histogram(raster, l),
        );
    }
}

/// The counting kernel of a big raster: hits go through a worker's tile buffers into one
/// histogram the workers share (see `binned.rs`).
pub(super) struct BinnedCounts<'a, 't, 'h, S: Walk, Sel, L>(
    pub(super) &'a Walkers<'a, S, Sel>,
    pub(super) &'a L,
    pub(super) &'t GreyTiles<'h>,
);

impl<'t, 'h, S: Walk, Sel: Select, L: Locate<S::Lane>> Kernel
    for BinnedCounts<'_, 't, 'h, S, Sel, L>
{
    type Local = GreyBins<'t, 'h>;
    // The shared counts saturate: nothing to flush early.
    const FLUSH_POINTS: u64 = u64::MAX;

    fn local(&self) -> GreyBins<'t, 'h> {
        GreyBins::new(self.2)
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, bins: &mut GreyBins<'t, 'h>) {
        let mut record = Counted {
            locator: *self.1,
            // The dump slot is the shared histogram's cell past the raster.
            dump: self.0.cells as u32,
            hits: |index: &[u32]| bins.hits(index),
        };
        self.0.run::<_, false>(&mut record, rng, n);
    }

    fn hand_over(&self, _: &Raster, _: &Mutex<Option<Histogram>>, bins: GreyBins<'t, 'h>) {
        bins.finish();
    }
}

/// The colour kernel: counts and colour sums in one packed u64 per cell.
pub(super) struct Colours<'a, S: Walk, Sel, L>(
    pub(super) &'a Walkers<'a, S, Sel>,
    pub(super) &'a L,
);

impl<S: Walk, Sel: Select, L: Locate<S::Lane>> Kernel for Colours<'_, S, Sel, L> {
    type Local = ColourSums;
    // Colour sums spill before they could overflow (see `colour_sums.rs`): no flush until the end.
    const FLUSH_POINTS: u64 = u64::MAX;

    fn local(&self) -> ColourSums {
        ColourSums::zeroed(self.0.cells)
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, sums: &mut ColourSums) {
        let dump = sums.len() as u32;
        let mut record = Coloured {
            locator: *self.1,
            dump,
            hits: |index: &[u32], colour: &[u64]| sums.hits(index, colour),
        };
        self.0.run::<_, true>(&mut record, rng, n);
    }

    fn hand_over(&self, raster: &Raster, merged: &Mutex<Option<Histogram>>, local: ColourSums) {
        merge_local(
            merged,
            local,
            |m, l| flush_colour(m, &l),
            |l| colour_histogram(raster, l),
        );
    }
}

/// The colour kernel of a big raster: hits and their packed colours go through a worker's tile
/// buffers into colour sums the workers share (see `binned.rs`).
pub(super) struct BinnedColours<'a, 't, 'h, S: Walk, Sel, L>(
    pub(super) &'a Walkers<'a, S, Sel>,
    pub(super) &'a L,
    pub(super) &'t [Mutex<ColourTile<'h>>],
);

impl<'t, 'h, S: Walk, Sel: Select, L: Locate<S::Lane>> Kernel
    for BinnedColours<'_, 't, 'h, S, Sel, L>
{
    type Local = ColourBins<'t, 'h>;
    // The shared sums spill and overflow as a private histogram's do: nothing to flush early.
    const FLUSH_POINTS: u64 = u64::MAX;

    fn local(&self) -> ColourBins<'t, 'h> {
        ColourBins::new(self.2)
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, bins: &mut ColourBins<'t, 'h>) {
        let mut record = Coloured {
            locator: *self.1,
            dump: self.0.cells as u32,
            hits: |index: &[u32], colour: &[u64]| bins.hits(index, colour),
        };
        self.0.run::<_, true>(&mut record, rng, n);
    }

    fn hand_over(&self, _: &Raster, _: &Mutex<Option<Histogram>>, bins: ColourBins<'t, 'h>) {
        bins.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::select::Uniform;
    use crate::render::target::{Pixels, Seen};
    use glam::{DAffine2, DAffine3, DMat3, DVec2, DVec3};

    /// A record that hides its all-walkers-at-once paths, so the walk takes one walker at a
    /// time, each step followed by its cell, as the kernel did before its walkers moved
    /// together: the reference the lane paths must match hit for hit.
    struct OneByOne<R>(R);

    impl<P, R: Record<P>> Record<P> for OneByOne<R> {
        type Cell = R::Cell;
        type Colour = R::Colour;
        const DRAWS: bool = true;
        fn put(&self, p: P, c: &[f32; 3], rng: &mut WyRand) -> (Self::Cell, Self::Colour) {
            self.0.put(p, c, rng)
        }
        fn batch(&mut self, cells: &[Self::Cell], colours: &[Self::Colour]) {
            self.0.batch(cells, colours);
        }
    }

    /// Every cell and colour a walk of `n` points of chunk `k` leaves, in order, walked with
    /// all walkers at once or one by one.
    fn walk<S: Walk, L: Locate<S::Lane>>(
        walkers: &Walkers<'_, S, Uniform>,
        locator: L,
        one_by_one: bool,
        k: u64,
    ) -> (Vec<u32>, Vec<u64>) {
        let mut seen = (Vec::new(), Vec::new());
        let record = Coloured {
            locator,
            dump: u32::MAX,
            hits: |cells: &[u32], colours: &[u64]| {
                seen.0.extend_from_slice(cells);
                seen.1.extend_from_slice(colours);
            },
        };
        let mut rng = WyRand::for_chunk(5, 0, k);
        if one_by_one {
            walkers.run::<_, true>(&mut OneByOne(record), &mut rng, 20_003);
        } else {
            let mut record = record;
            walkers.run::<_, true>(&mut record, &mut rng, 20_003);
        }
        seen
    }

    fn colours(n: usize) -> Vec<ColourMap> {
        (0..n)
            .map(|i| ColourMap::new([(i % 2) as f64, 0.3, ((i / 2) % 2) as f64], 0.4))
            .collect()
    }

    #[test]
    fn plane_walkers_at_once_leave_what_one_by_one_leaves() {
        let maps: Vec<DAffine2> = (0..5)
            .map(|i| {
                let a = f64::from(i) * 1.3;
                DAffine2::from_angle_translation(a, DVec2::new(a.cos(), a.sin()))
                    * DAffine2::from_scale(DVec2::splat(0.55))
            })
            .collect();
        let colours = colours(maps.len());
        let sel = Uniform { n: 5 };
        // A raster over part of the attractor, so walkers leave it and come back.
        let to_grid = DAffine2::from_scale(DVec2::splat(40.0))
            * DAffine2::from_translation(DVec2::new(0.5, 0.2));
        let walkers = Walkers::<Plane, _>::new(&maps, Some(&colours), &to_grid, &sel, 16, 0);
        let pixels = Pixels::new(64, 48);
        for k in 0..4 {
            assert_eq!(
                walk(&walkers, pixels, false, k),
                walk(&walkers, pixels, true, k)
            );
        }
    }

    #[test]
    fn fogged_walkers_at_once_leave_what_one_by_one_leaves() {
        let maps: Vec<DAffine3> = (0..6)
            .map(|i| {
                let a = f64::from(i);
                DAffine3::from_mat3_translation(
                    DMat3::from_euler(glam::EulerRot::ZXY, a, 0.7 * a, 0.3) * 0.5,
                    DVec3::new(a.sin(), a.cos(), 0.2 * a),
                )
            })
            .collect();
        let colours = colours(maps.len());
        let sel = Uniform { n: 6 };
        // Homogeneous pixel coordinates: x and y scaled by the raster, depth about 3 to 5, so
        // (x / z, y / z) falls on and off a 32 x 24 raster, and the fog thins by depth.
        let to_grid = DAffine3::from_translation(DVec3::new(40.0, 30.0, 4.0))
            * DAffine3::from_scale(DVec3::new(30.0, 30.0, 1.0));
        let walkers = Walkers::<Space3, _>::new(&maps, Some(&colours), &to_grid, &sel, 16, 0);
        let seen = |fog_rate| Seen::<true, true> {
            pixels: Pixels::new(32, 24),
            near: 0.5,
            fog_ref: 3.5,
            fog_rate,
        };
        for rate in [0.0, 0.8, 3.0] {
            for k in 0..4 {
                let at_once = walk(&walkers, seen(rate), false, k);
                // Both kinds of walker: drawn and thinned, and off the raster.
                assert!(at_once.0.contains(&u32::MAX) && at_once.0.iter().any(|&c| c != u32::MAX));
                let reference = walk(&walkers, seen(rate), true, k);
                if let Some(i) = (0..at_once.0.len())
                    .find(|&i| at_once.0[i] != reference.0[i] || at_once.1[i] != reference.1[i])
                {
                    panic!(
                        "rate {rate} chunk {k} hit {i}: {:?} {:?} / {:?} {:?}",
                        &at_once.0[i.saturating_sub(5)..i + 4],
                        &reference.0[i.saturating_sub(5)..i + 4],
                        &at_once.1[i.saturating_sub(2)..i + 2],
                        &reference.1[i.saturating_sub(2)..i + 2]
                    );
                }
                assert_eq!(at_once, reference, "rate {rate}");
            }
        }
        let orthographic = Seen::<false, false> {
            pixels: Pixels::new(32, 24),
            near: 0.0,
            fog_ref: 0.0,
            fog_rate: 0.0,
        };
        assert_eq!(
            walk(&walkers, orthographic, false, 0),
            walk(&walkers, orthographic, true, 0)
        );
    }

    #[test]
    fn levels_round_to_nearest() {
        assert_eq!(level(0.0), 0);
        assert_eq!(level(1.0), 255);
        assert_eq!(level(0.5), 128);
        assert_eq!(level(0.2 / 255.0), 0);
        assert_eq!(level(0.6 / 255.0), 1);
        assert_eq!(level(254.6 / 255.0), 255);
    }
}
