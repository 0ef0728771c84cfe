//! The renderer's random streams.
//!
//! wyrand is written out here rather than taken from a crate because the chaos game draws one
//! 64-bit number per step and its cost is on the hot path: one add and one 64x64->128 multiply.
//! Its output depends on nothing but the state, so streams are identical on every CPU.

/// wyrand: a 64-bit generator with one word of state.
#[derive(Debug, Clone)]
pub struct WyRand {
    state: u64,
}

impl WyRand {
    /// A generator from a seed word.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The stream for chunk `chunk` of frame `frame` under `seed`: the three words are mixed so
    /// that neighbouring chunks and frames get unrelated streams.
    pub fn for_chunk(seed: u64, frame: u64, chunk: u64) -> Self {
        let s = mix(seed ^ mix(frame.wrapping_add(0x632b_e59b_d9b4_e019) ^ mix(chunk)));
        Self::new(s)
    }

    /// The next 64 random bits.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(INCREMENT);
        output(self.state)
    }

    /// The `k`-th next 64 random bits (`ahead(1)` is what `next_u64` returns next), without
    /// moving: the state of a wyrand is a counter, so draws far apart in the stream cost the same
    /// as the next one and do not wait for each other.
    #[inline(always)]
    pub fn ahead(&self, k: u64) -> u64 {
        output(self.state.wrapping_add(k.wrapping_mul(INCREMENT)))
    }

    /// Moves past the next `n` draws.
    #[inline(always)]
    pub fn skip(&mut self, n: u64) {
        self.state = self.state.wrapping_add(n.wrapping_mul(INCREMENT));
    }

    /// A float in [0, 1) with 24 random bits.
    #[inline(always)]
    pub fn next_f32(&mut self) -> f32 {
        unit_f32(self.next_u64())
    }
}

/// The float in [0, 1) that [`WyRand::next_f32`] makes of 64 random bits (their top 24).
#[inline(always)]
pub fn unit_f32(r: u64) -> f32 {
    (r >> 40) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// wyrand's increment of its state per draw.
const INCREMENT: u64 = 0xa076_1d64_78bd_642f;

/// wyrand's output for a state.
#[inline(always)]
fn output(state: u64) -> u64 {
    let t = u128::from(state) * u128::from(state ^ 0xe703_7ed1_a0b4_28db);
    ((t >> 64) as u64) ^ (t as u64)
}

/// splitmix64's finaliser: a bijective mix of one word.
pub fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ahead_and_skip_follow_the_stream() {
        let mut a = WyRand::new(77);
        let b = a.clone();
        let draws: Vec<u64> = (0..9).map(|_| a.next_u64()).collect();
        for (k, d) in draws.iter().enumerate() {
            assert_eq!(b.ahead(k as u64 + 1), *d);
        }
        let mut c = b.clone();
        c.skip(5);
        assert_eq!(c.next_u64(), draws[5]);
    }

    // wyrand from state 0, computed independently with Python big integers.
    const GOLDEN_FIRST: u64 = 1_233_057_930_238_600_590;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(WyRand::for_chunk(1, 2, 3), |r, _| Some(r.next_u64()))
            .collect();
        let b: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(WyRand::for_chunk(1, 2, 3), |r, _| Some(r.next_u64()))
            .collect();
        let c: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(WyRand::for_chunk(1, 2, 4), |r, _| Some(r.next_u64()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        // A known value guards against accidental changes of the stream (which would change
        // every golden frame).
        assert_eq!(WyRand::new(0).next_u64(), GOLDEN_FIRST);
    }

    #[test]
    fn floats_are_in_unit_interval_and_roughly_uniform() {
        let mut r = WyRand::new(42);
        let mut sum = 0.0;
        for _ in 0..10_000 {
            let x = r.next_f32();
            assert!((0.0..1.0).contains(&x));
            sum += f64::from(x);
        }
        assert!((sum / 10_000.0 - 0.5).abs() < 0.02);
    }
}
