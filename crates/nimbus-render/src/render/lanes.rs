//! The chaos game's [`LANES`] walkers moved and located together: on x86-64 with SSE2 (part of
//! the architecture's baseline, so no CPU check), elsewhere walker by walker.
//!
//! Why: a scalar step of one walker is about fifty instructions, half of them the saturating
//! float-to-integer casts and the branches of the pixel test; four walkers in one register take
//! a quarter of the shuffles and no branch. The arithmetic is the scalar one, operation for
//! operation (IEEE single multiplies and adds, no fused multiply-add, truncation of values already
//! known to be in range), so every frame keeps its bytes on any machine: the tests compare both
//! paths bit for bit.

use super::chaos::LANES;
use super::target::Pixels;
use super::walk::{PackedColour, PackedMap, PackedMap3, Tints};

// The functions the walk calls, from the SIMD module on x86-64, else the definitions.
#[cfg(not(target_arch = "x86_64"))]
pub(super) use scalar::{
    colour_step, fog_keeps, packed_colours, perspective_cells, pixel_cells, step_plane, step_space,
};
#[cfg(target_arch = "x86_64")]
pub(super) use sse::{
    colour_step, fog_keeps, packed_colours, perspective_cells, pixel_cells, step_plane, step_space,
};

/// The walker-by-walker definitions (the reference the SIMD path is tested against).
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
mod scalar {
    use super::{LANES, PackedColour, PackedMap, PackedMap3, Pixels, Tints};
    use crate::render::target::exp2_neg;
    use crate::render::walk::{Walk, packed_colour};
    use nimbus_geom::geom::{Plane, Space3};

    /// Walker `l` of `lanes` (one array per coordinate) moved by the space map `ks[l]`.
    pub(in crate::render) fn step_space(
        maps: &[PackedMap3],
        ks: &[usize; LANES],
        lanes: &mut [[f32; LANES]; 3],
    ) {
        for (l, &k) in ks.iter().enumerate() {
            let p = Space3::step(&maps[k], Space3::get(lanes, l));
            Space3::set(lanes, l, p);
        }
    }

    /// Walker `l`'s colour blended by the colour part of map `ks[l]`: keep * c + add per channel.
    pub(in crate::render) fn colour_step(
        maps: &[PackedColour],
        ks: &[usize; LANES],
        c: &mut Tints,
    ) {
        for (l, &k) in ks.iter().enumerate() {
            let m = &maps[k];
            for (channel, add) in c.iter_mut().zip(m.add) {
                channel[l] = m.keep * channel[l] + add;
            }
        }
    }

    /// Each walker's hit increment: count 1 and its colour's three levels (see `packed_colour`).
    pub(in crate::render) fn packed_colours(c: &Tints) -> [u64; LANES] {
        std::array::from_fn(|l| packed_colour(&[c[0][l], c[1][l], c[2][l]]))
    }

    /// Which walkers at depths `zs` keep their point given their fog coins: the coin's float in
    /// [0, 1) (`unit_f32`) below the fog weight `exp2_neg((z - reference) * rate)`.
    pub(in crate::render) fn fog_keeps(
        zs: [f32; LANES],
        coins: &[u64; LANES],
        reference: f32,
        rate: f32,
    ) -> [bool; LANES] {
        std::array::from_fn(|l| {
            nimbus_base::rng::unit_f32(coins[l]) < exp2_neg((zs[l] - reference) * rate)
        })
    }

    /// Walker `l` of `lanes` (x in `lanes[0]`, y in `lanes[1]`) moved by map `ks[l]`.
    pub(in crate::render) fn step_plane(
        maps: &[PackedMap],
        ks: &[usize; LANES],
        lanes: &mut [[f32; LANES]; 2],
    ) {
        for (l, &k) in ks.iter().enumerate() {
            let [x, y] = Plane::step(&maps[k], [lanes[0][l], lanes[1][l]]);
            (lanes[0][l], lanes[1][l]) = (x, y);
        }
    }

    /// The cells of the points (xs, ys) on `pixels`, `dump` for those off the raster (or not `ok`).
    pub(in crate::render) fn pixel_cells(
        pixels: &Pixels,
        xs: [f32; LANES],
        ys: [f32; LANES],
        ok: Option<[bool; LANES]>,
        dump: u32,
    ) -> [u32; LANES] {
        std::array::from_fn(|l| {
            let (x, y) = (xs[l], ys[l]);
            if ok.is_none_or(|ok| ok[l]) && pixels.inside(x, y) {
                pixels.index(x, y)
            } else {
                dump
            }
        })
    }

    /// The cells of homogeneous points (x, y, z) seen in perspective: (x / z, y / z) on `pixels`
    /// (as one reciprocal and two products), drawn only in front of `near`.
    pub(in crate::render) fn perspective_cells(
        pixels: &Pixels,
        xs: [f32; LANES],
        ys: [f32; LANES],
        zs: [f32; LANES],
        near: f32,
        dump: u32,
    ) -> [u32; LANES] {
        let inv: [f32; LANES] = std::array::from_fn(|l| 1.0 / zs[l]);
        pixel_cells(
            pixels,
            std::array::from_fn(|l| xs[l] * inv[l]),
            std::array::from_fn(|l| ys[l] * inv[l]),
            Some(std::array::from_fn(|l| zs[l] > near)),
            dump,
        )
    }
}

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod sse {
    // Inside functions enabling SSE2 these intrinsics are safe to call, and arrays become
    // registers through `bytemuck` casts (plain bits, no pointer): the only `unsafe` is the call
    // into such a function, sound because SSE2 is part of every x86-64 target (checked below).
    use std::arch::x86_64::{
        __m128, __m128i, _mm_add_epi32, _mm_add_ps, _mm_and_ps, _mm_and_si128, _mm_andnot_si128,
        _mm_castps_si128, _mm_cmpge_ps, _mm_cmpgt_ps, _mm_cmplt_ps, _mm_cvttps_epi32, _mm_div_ps,
        _mm_movehl_ps, _mm_movelh_ps, _mm_mul_epu32, _mm_mul_ps, _mm_or_si128, _mm_set1_epi32,
        _mm_set1_ps, _mm_setr_ps, _mm_setzero_ps, _mm_shuffle_epi32, _mm_slli_epi32,
        _mm_srli_epi64, _mm_unpackhi_epi32, _mm_unpackhi_ps, _mm_unpacklo_epi32, _mm_unpacklo_ps,
    };

    use super::{LANES, PackedColour, PackedMap, PackedMap3, Pixels, Tints};

    // The code below is written for four walkers in one register.
    const _: () = assert!(LANES == 4);
    // Every x86-64 target has SSE2; a target without it would not build this module.
    #[cfg(not(target_feature = "sse2"))]
    compile_error!("an x86-64 target without SSE2");

    /// [`step`] (the definition: [`super::scalar::step_plane`]).
    #[inline(always)]
    pub(in crate::render) fn step_plane(
        maps: &[PackedMap],
        ks: &[usize; LANES],
        lanes: &mut [[f32; LANES]; 2],
    ) {
        // SAFETY: SSE2 is enabled on every x86-64 target (see the `compile_error!` above).
        unsafe { step(maps, ks, lanes) }
    }

    /// [`step3`] (the definition: [`super::scalar::step_space`]).
    #[inline(always)]
    pub(in crate::render) fn step_space(
        maps: &[PackedMap3],
        ks: &[usize; LANES],
        lanes: &mut [[f32; LANES]; 3],
    ) {
        // SAFETY: as in `step_plane`.
        unsafe { step3(maps, ks, lanes) }
    }

    /// Four rows transposed into four columns.
    #[target_feature(enable = "sse2")]
    #[inline]
    fn transpose(r: [__m128; 4]) -> [__m128; 4] {
        let lo01 = _mm_unpacklo_ps(r[0], r[1]);
        let lo23 = _mm_unpacklo_ps(r[2], r[3]);
        let hi01 = _mm_unpackhi_ps(r[0], r[1]);
        let hi23 = _mm_unpackhi_ps(r[2], r[3]);
        [
            _mm_movelh_ps(lo01, lo23),
            _mm_movehl_ps(lo23, lo01),
            _mm_movelh_ps(hi01, hi23),
            _mm_movehl_ps(hi23, hi01),
        ]
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn step3(maps: &[PackedMap3], ks: &[usize; LANES], lanes: &mut [[f32; LANES]; 3]) {
        let m = ks.map(|k| &maps[k]);
        // The twelve coefficients (matrix by columns, then translation) of each map as three
        // rows of four, transposed into a column per coefficient.
        let row = |i: usize| {
            m.map(|m| {
                let all = [
                    m.m[0], m.m[1], m.m[2], m.m[3], m.m[4], m.m[5], m.m[6], m.m[7],
                ];
                let v: [f32; 4] = match i {
                    0 => [all[0], all[1], all[2], all[3]],
                    1 => [all[4], all[5], all[6], all[7]],
                    _ => [m.m[8], m.t[0], m.t[1], m.t[2]],
                };
                bytemuck::cast::<[f32; 4], __m128>(v)
            })
        };
        let [m0, m1, m2, m3] = transpose(row(0));
        let [m4, m5, m6, m7] = transpose(row(1));
        let [m8, t0, t1, t2] = transpose(row(2));
        let x: __m128 = bytemuck::cast(lanes[0]);
        let y: __m128 = bytemuck::cast(lanes[1]);
        let z: __m128 = bytemuck::cast(lanes[2]);
        // ((m0 x + m3 y) + m6 z) + t0, as the scalar step rounds it.
        let axis = |a: __m128, b: __m128, c: __m128, t: __m128| {
            _mm_add_ps(
                _mm_add_ps(
                    _mm_add_ps(_mm_mul_ps(a, x), _mm_mul_ps(b, y)),
                    _mm_mul_ps(c, z),
                ),
                t,
            )
        };
        *lanes = [
            bytemuck::cast(axis(m0, m3, m6, t0)),
            bytemuck::cast(axis(m1, m4, m7, t1)),
            bytemuck::cast(axis(m2, m5, m8, t2)),
        ];
    }

    /// [`blend`] (the definition: [`super::scalar::colour_step`]).
    #[inline(always)]
    pub(in crate::render) fn colour_step(
        maps: &[PackedColour],
        ks: &[usize; LANES],
        c: &mut Tints,
    ) {
        // SAFETY: as in `step_plane`.
        unsafe { blend(maps, ks, c) }
    }

    /// [`fogged`] (the definition: [`super::scalar::fog_keeps`]).
    #[inline(always)]
    pub(in crate::render) fn fog_keeps(
        zs: [f32; LANES],
        coins: &[u64; LANES],
        reference: f32,
        rate: f32,
    ) -> [bool; LANES] {
        // SAFETY: as in `step_plane`.
        unsafe { fogged(zs, coins, reference, rate) }
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn fogged(zs: [f32; LANES], coins: &[u64; LANES], reference: f32, rate: f32) -> [bool; LANES] {
        use std::arch::x86_64::{
            _mm_castsi128_ps, _mm_cmple_ps, _mm_cmpnlt_ps, _mm_cvtepi32_ps, _mm_setr_epi32,
            _mm_sub_epi32, _mm_sub_ps,
        };
        // `exp2_neg`, operation for operation.
        let d = _mm_mul_ps(
            _mm_sub_ps(bytemuck::cast(zs), _mm_set1_ps(reference)),
            _mm_set1_ps(rate),
        );
        let k = _mm_cvttps_epi32(d);
        let x = _mm_mul_ps(
            _mm_sub_ps(d, _mm_cvtepi32_ps(k)),
            _mm_set1_ps(std::f32::consts::LN_2),
        );
        let x2 = _mm_mul_ps(x, x);
        let x4 = _mm_mul_ps(x2, x2);
        let c = _mm_set1_ps;
        let p = _mm_add_ps(
            _mm_add_ps(
                _mm_sub_ps(c(1.0), x),
                _mm_mul_ps(x2, _mm_sub_ps(c(0.5), _mm_mul_ps(x, c(1.0 / 6.0)))),
            ),
            _mm_mul_ps(
                x4,
                _mm_add_ps(
                    _mm_sub_ps(c(1.0 / 24.0), _mm_mul_ps(x, c(1.0 / 120.0))),
                    _mm_mul_ps(x2, c(1.0 / 720.0)),
                ),
            ),
        );
        let scale = _mm_castsi128_ps(_mm_slli_epi32::<23>(_mm_sub_epi32(_mm_set1_epi32(127), k)));
        let weight = _mm_mul_ps(p, scale);
        // NaN or d >= 126: 0; else d <= 0: 1.
        let none = _mm_cmpnlt_ps(d, c(126.0));
        let full = _mm_cmple_ps(d, _mm_setzero_ps());
        let select = |mask: __m128, yes: __m128, no: __m128| {
            _mm_castsi128_ps(_mm_or_si128(
                _mm_and_si128(_mm_castps_si128(mask), _mm_castps_si128(yes)),
                _mm_andnot_si128(_mm_castps_si128(mask), _mm_castps_si128(no)),
            ))
        };
        let weight = select(full, c(1.0), select(none, _mm_setzero_ps(), weight));
        // `unit_f32`: the top 24 bits, exact in f32, times 2^-24.
        let top = coins.map(|r| (r >> 40) as i32);
        let unit = _mm_mul_ps(
            _mm_cvtepi32_ps(_mm_setr_epi32(top[0], top[1], top[2], top[3])),
            c(1.0 / (1u32 << 24) as f32),
        );
        let kept: [u32; 4] = bytemuck::cast(_mm_cmplt_ps(unit, weight));
        kept.map(|m| m != 0)
    }

    /// [`levels`] (the definition: [`super::scalar::packed_colours`]).
    #[inline(always)]
    pub(in crate::render) fn packed_colours(c: &Tints) -> [u64; LANES] {
        // SAFETY: as in `step_plane`.
        unsafe { levels(c) }
    }

    /// [`located`] (the definition: [`super::scalar::pixel_cells`]).
    #[inline(always)]
    pub(in crate::render) fn pixel_cells(
        pixels: &Pixels,
        xs: [f32; LANES],
        ys: [f32; LANES],
        ok: Option<[bool; LANES]>,
        dump: u32,
    ) -> [u32; LANES] {
        // SAFETY: as in `step_plane`.
        unsafe { located(pixels, xs, ys, ok, dump) }
    }

    /// [`seen`] (the definition: [`super::scalar::perspective_cells`]).
    #[inline(always)]
    pub(in crate::render) fn perspective_cells(
        pixels: &Pixels,
        xs: [f32; LANES],
        ys: [f32; LANES],
        zs: [f32; LANES],
        near: f32,
        dump: u32,
    ) -> [u32; LANES] {
        // SAFETY: as in `step_plane`.
        unsafe { seen(pixels, xs, ys, zs, near, dump) }
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn step(maps: &[PackedMap], ks: &[usize; LANES], lanes: &mut [[f32; LANES]; 2]) {
        let m = ks.map(|k| &maps[k]);
        // Rows (a, b, c, d) of the four maps, transposed into a column per coefficient.
        let [a, b, c, d] = transpose(m.map(|m| bytemuck::cast([m.a, m.b, m.c, m.d])));
        let e = _mm_setr_ps(m[0].e, m[1].e, m[2].e, m[3].e);
        let f = _mm_setr_ps(m[0].f, m[1].f, m[2].f, m[3].f);
        let x: __m128 = bytemuck::cast(lanes[0]);
        let y: __m128 = bytemuck::cast(lanes[1]);
        // (a x + b y) + e, as the scalar step rounds it.
        let nx = _mm_add_ps(_mm_add_ps(_mm_mul_ps(a, x), _mm_mul_ps(b, y)), e);
        let ny = _mm_add_ps(_mm_add_ps(_mm_mul_ps(c, x), _mm_mul_ps(d, y)), f);
        *lanes = [bytemuck::cast(nx), bytemuck::cast(ny)];
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn blend(maps: &[PackedColour], ks: &[usize; LANES], c: &mut Tints) {
        // Rows (keep, add r, add g, add b) of the four colour maps, transposed.
        let [keep, r, g, b] = transpose(ks.map(|k| {
            let m = &maps[k];
            bytemuck::cast([m.keep, m.add[0], m.add[1], m.add[2]])
        }));
        let add = [r, g, b];
        for (channel, add) in c.iter_mut().zip(add) {
            let v: __m128 = bytemuck::cast(*channel);
            *channel = bytemuck::cast(_mm_add_ps(_mm_mul_ps(keep, v), add));
        }
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn levels(c: &Tints) -> [u64; LANES] {
        // `level` of each channel: v * 255 + 2^23 leaves the rounded level in the low bits.
        let level = |v: [f32; LANES]| {
            let v: __m128 = bytemuck::cast(v);
            let bits = _mm_castps_si128(_mm_add_ps(
                _mm_mul_ps(v, _mm_set1_ps(255.0)),
                _mm_set1_ps(8_388_608.0),
            ));
            _mm_and_si128(bits, _mm_set1_epi32(0xff))
        };
        let (r, g, b) = (level(c[0]), level(c[1]), level(c[2]));
        // Low word 1 | r << 16, high word g | b << 16: 1 | r << 16 | g << 32 | b << 48.
        let low = _mm_or_si128(_mm_set1_epi32(1), _mm_slli_epi32::<16>(r));
        let high = _mm_or_si128(g, _mm_slli_epi32::<16>(b));
        let first: [u64; 2] = bytemuck::cast(_mm_unpacklo_epi32(low, high));
        let second: [u64; 2] = bytemuck::cast(_mm_unpackhi_epi32(low, high));
        [first[0], first[1], second[0], second[1]]
    }

    /// The cells of (x, y) where `ok` is all ones and the point is on the raster, `dump`
    /// elsewhere.
    #[target_feature(enable = "sse2")]
    #[inline]
    fn cells_of(pixels: &Pixels, x: __m128, y: __m128, ok: __m128, dump: u32) -> [u32; 4] {
        let zero = _mm_setzero_ps();
        // NaN fails every comparison, so a non-finite walker is not inside.
        let inside = _mm_and_ps(
            _mm_and_ps(
                _mm_cmpge_ps(x, zero),
                _mm_cmplt_ps(x, _mm_set1_ps(pixels.wf)),
            ),
            _mm_and_ps(
                _mm_cmpge_ps(y, zero),
                _mm_cmplt_ps(y, _mm_set1_ps(pixels.hf)),
            ),
        );
        let inside = _mm_castps_si128(_mm_and_ps(inside, ok));
        // Truncation, exact for the points inside (0 <= v < 2^31); the rest is masked off.
        let xi = _mm_cvttps_epi32(x);
        let yi = _mm_cvttps_epi32(y);
        let w = _mm_set1_epi32(pixels.w as i32);
        // y * w, modulo 2^32 as the scalar u32 product: SSE2 multiplies the even elements, so
        // the odd ones are shifted down for a second multiply.
        let even = _mm_mul_epu32(yi, w);
        let odd = _mm_mul_epu32(_mm_srli_epi64::<32>(yi), w);
        let rows = _mm_unpacklo_epi32(
            _mm_shuffle_epi32::<0b00_00_10_00>(even),
            _mm_shuffle_epi32::<0b00_00_10_00>(odd),
        );
        let index = _mm_add_epi32(rows, xi);
        let cells: __m128i = _mm_or_si128(
            _mm_and_si128(inside, index),
            _mm_andnot_si128(inside, _mm_set1_epi32(dump as i32)),
        );
        bytemuck::cast(cells)
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn located(
        pixels: &Pixels,
        xs: [f32; LANES],
        ys: [f32; LANES],
        ok: Option<[bool; LANES]>,
        dump: u32,
    ) -> [u32; LANES] {
        let ok: __m128 =
            bytemuck::cast(ok.map_or([u32::MAX; 4], |ok| ok.map(|b| if b { u32::MAX } else { 0 })));
        cells_of(pixels, bytemuck::cast(xs), bytemuck::cast(ys), ok, dump)
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn seen(
        pixels: &Pixels,
        xs: [f32; LANES],
        ys: [f32; LANES],
        zs: [f32; LANES],
        near: f32,
        dump: u32,
    ) -> [u32; LANES] {
        let z: __m128 = bytemuck::cast(zs);
        // One correctly rounded reciprocal, then two products: the scalar operations.
        let inv = _mm_div_ps(_mm_set1_ps(1.0), z);
        let x = _mm_mul_ps(bytemuck::cast(xs), inv);
        let y = _mm_mul_ps(bytemuck::cast(ys), inv);
        cells_of(pixels, x, y, _mm_cmpgt_ps(z, _mm_set1_ps(near)), dump)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nimbus_base::rng::WyRand;

    /// Awkward values: edges of the raster, just inside and outside them, negative zero,
    /// fractions below zero (which truncate to 0 but are off the raster), huge values and NaN.
    fn awkward(r: &mut WyRand, edge: f32) -> f32 {
        let picks = [
            0.0,
            -0.0,
            -0.5,
            -1.0,
            edge,
            edge - 0.5,
            f32::from_bits(edge.to_bits() - 1),
            f32::from_bits(edge.to_bits() + 1),
            3e9,
            -3e9,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        let k = (r.next_u64() % (picks.len() as u64 + 4)) as usize;
        picks
            .get(k)
            .copied()
            .unwrap_or_else(|| r.next_f32() * (edge + 4.0) - 2.0)
    }

    #[test]
    fn cells_match_the_walker_by_walker_definition() {
        let mut r = WyRand::new(3);
        for (w, h) in [(1u32, 1u32), (7, 5), (96, 48), (4096, 4096), (65_536, 3)] {
            let pixels = Pixels::new(w, h);
            for _ in 0..20_000 {
                let xs = std::array::from_fn(|_| awkward(&mut r, w as f32));
                let ys = std::array::from_fn(|_| awkward(&mut r, h as f32));
                let zs = std::array::from_fn(|_| awkward(&mut r, 2.0));
                let ok = std::array::from_fn(|_| r.next_u64() & 1 == 0);
                let dump = w * h;
                assert_eq!(
                    pixel_cells(&pixels, xs, ys, None, dump),
                    scalar::pixel_cells(&pixels, xs, ys, None, dump),
                    "{xs:?} {ys:?} on {w}x{h}"
                );
                assert_eq!(
                    pixel_cells(&pixels, xs, ys, Some(ok), dump),
                    scalar::pixel_cells(&pixels, xs, ys, Some(ok), dump)
                );
                assert_eq!(
                    perspective_cells(&pixels, xs, ys, zs, 0.25, dump),
                    scalar::perspective_cells(&pixels, xs, ys, zs, 0.25, dump),
                    "{xs:?} {ys:?} {zs:?}"
                );
            }
        }
    }

    #[test]
    fn colours_match_the_walker_by_walker_definition_bit_for_bit() {
        let mut r = WyRand::new(5);
        let maps: Vec<PackedColour> = (0..7)
            .map(|_| {
                let blend = r.next_f32();
                PackedColour {
                    keep: 1.0 - blend,
                    add: [r.next_f32(), r.next_f32(), r.next_f32()].map(|c| c * blend),
                }
            })
            .collect();
        let mut a: Tints = [
            [0.0, 1.0, 0.5, 0.25],
            [1.0, 0.0, 0.2, 0.9],
            [0.3, 0.3, 1.0, 0.0],
        ];
        let mut b = a;
        for _ in 0..10_000 {
            let ks = std::array::from_fn(|_| (r.next_u64() % maps.len() as u64) as usize);
            colour_step(&maps, &ks, &mut a);
            scalar::colour_step(&maps, &ks, &mut b);
            assert_eq!(
                a.map(|c| c.map(f32::to_bits)),
                b.map(|c| c.map(f32::to_bits))
            );
            assert_eq!(packed_colours(&a), scalar::packed_colours(&b));
        }
        // Every level, and the halves between them (ties to even), pack as the scalar does.
        for i in 0..=510u32 {
            let v = i as f32 / 510.0;
            let t: Tints = [[v, 1.0 - v, 0.0, 1.0], [0.5, v, v, 0.0], [1.0, 0.0, v, v]];
            assert_eq!(packed_colours(&t), scalar::packed_colours(&t), "{v}");
        }
    }

    #[test]
    fn fog_coins_match_the_walker_by_walker_definition() {
        let mut r = WyRand::new(31);
        for _ in 0..50_000 {
            let zs = std::array::from_fn(|_| match r.next_u64() % 8 {
                0 => f32::NAN,
                1 => 1.0 + (r.next_u64() % 130) as f32,
                2 => -r.next_f32(),
                3 => 0.0,
                _ => r.next_f32() * 140.0,
            });
            let coins = std::array::from_fn(|_| r.next_u64());
            let (reference, rate) = (1.0 + r.next_f32(), 0.5 + 2.0 * r.next_f32());
            assert_eq!(
                fog_keeps(zs, &coins, reference, rate),
                scalar::fog_keeps(zs, &coins, reference, rate),
                "{zs:?}"
            );
        }
        // Coins at the weight itself: one bit either way decides.
        for i in 0..2000u32 {
            let z = i as f32 / 100.0;
            let w = crate::render::target::exp2_neg(z);
            let top = (w * 16_777_216.0) as u64;
            for t in [top.saturating_sub(1), top, top + 1] {
                let coins = [t << 40; 4];
                let zs = [z; 4];
                assert_eq!(
                    fog_keeps(zs, &coins, 0.0, 1.0),
                    scalar::fog_keeps(zs, &coins, 0.0, 1.0)
                );
            }
        }
    }

    /// Walkers far out or not finite put back near the origin (the same in both walks), so the
    /// comparison stays on finite values.
    fn rein_in<const N: usize>(lanes: &mut [[f32; LANES]; N]) {
        for v in lanes.iter_mut().flatten() {
            if !v.is_finite() || v.abs() > 1e6 {
                *v = 1.5;
            }
        }
    }

    #[test]
    fn space_steps_match_the_walker_by_walker_definition_bit_for_bit() {
        use crate::render::walk::Walk;
        use glam::{DAffine3, DMat3, DVec3};
        use nimbus_geom::geom::Space3;
        let mut r = WyRand::new(21);
        let mut f = || f64::from(r.next_f32()) * 4.0 - 2.0;
        let maps: Vec<PackedMap3> = (0..6)
            .map(|_| {
                let m: [f64; 9] = std::array::from_fn(|_| f());
                Space3::pack(&DAffine3::from_mat3_translation(
                    DMat3::from_cols_array(&m),
                    DVec3::new(f() * 50.0, f() * 50.0, f() * 50.0),
                ))
            })
            .collect();
        let mut r = WyRand::new(22);
        let mut a = [
            [0.3f32, -7.0, 1e-30, 5e3],
            [2.0, 0.0, -1e3, 17.0],
            [1.0, 2.0, 3.0, -4.0],
        ];
        let mut b = a;
        for _ in 0..10_000 {
            let ks = std::array::from_fn(|_| (r.next_u64() % maps.len() as u64) as usize);
            step_space(&maps, &ks, &mut a);
            scalar::step_space(&maps, &ks, &mut b);
            assert_eq!(
                a.map(|c| c.map(f32::to_bits)),
                b.map(|c| c.map(f32::to_bits))
            );
            rein_in(&mut a);
            rein_in(&mut b);
        }
    }

    #[test]
    fn steps_match_the_walker_by_walker_definition_bit_for_bit() {
        use crate::render::walk::Walk;
        use glam::{DAffine2, DMat2, DVec2};
        use nimbus_geom::geom::Plane;
        let mut r = WyRand::new(11);
        let mut f = || f64::from(r.next_f32()) * 4.0 - 2.0;
        let maps: Vec<PackedMap> = (0..9)
            .map(|_| {
                Plane::pack(&DAffine2::from_mat2_translation(
                    DMat2::from_cols_array(&[f(), f(), f(), f()]),
                    DVec2::new(f() * 100.0, f() * 100.0),
                ))
            })
            .collect();
        let mut r = WyRand::new(12);
        let mut a = [[0.3f32, -7.0, 1e-30, 5e3], [2.0, 0.0, -1e3, 17.0]];
        let mut b = a;
        for _ in 0..10_000 {
            let ks = std::array::from_fn(|_| (r.next_u64() % maps.len() as u64) as usize);
            step_plane(&maps, &ks, &mut a);
            scalar::step_plane(&maps, &ks, &mut b);
            assert_eq!(
                a.map(|c| c.map(f32::to_bits)),
                b.map(|c| c.map(f32::to_bits))
            );
            rein_in(&mut a);
            rein_in(&mut b);
        }
    }
}
