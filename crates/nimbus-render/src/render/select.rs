//! How a chaos-game step picks its map from 64 random bits: one multiply for equal
//! probabilities, Vose's alias table otherwise.

/// How a step picks its map from 64 random bits.
/// Clone: a walk copies its selector into a local, so its fields stay in registers across the
/// histogram's stores instead of being reloaded through a pointer every step.
pub(super) trait Select: Sync + Clone {
    fn pick(&self, r: u64) -> usize;
}

/// Equal probabilities: multiply-shift on 32 bits.
#[derive(Clone, Copy)]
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
#[derive(Clone)]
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

/// Runs `go` with the selector for `probabilities`: [`Uniform`] when they are all equal, else an
/// [`Alias`] table (one monomorphised kernel per selector).
pub(super) fn with_selector<R>(probabilities: &[f64], go: impl SelectorUser<R>) -> R {
    if nimbus_geom::geom::is_uniform(probabilities) {
        go.run(&Uniform {
            n: probabilities.len() as u64,
        })
    } else {
        go.run(&Alias::new(probabilities))
    }
}

/// A computation generic over the map selector (Rust closures cannot be generic).
pub(super) trait SelectorUser<R> {
    fn run<S: Select>(self, sel: &S) -> R;
}

#[cfg(test)]
mod tests {
    use super::*;
    use nimbus_base::rng::WyRand;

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
}
