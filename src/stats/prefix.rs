//! The recent integrated signal of a stream, the state of every streaming estimator.
//!
//! It keeps `S[c] = Σ_{j<c} (w[j] − offset)` and the running count of missing samples for `c` from a movable
//! base to the newest sample, in plain vectors so that a τ's terms over a range of `i` are one tight loop:
//! `D_m[i]/τ0 = S[i+2m] − 2 S[i+m] + S[i]`. Two things keep it exact over hundreds of millions of samples:
//! - the offset (first valid sample) removes a gyro's bias, which a second difference cancels anyway;
//! - the owner re-centres the sums on the newest value now and then ([`PrefixBuffer::recentre`]), so they
//!   never grow with the record.

use super::summation::CompensatedSum;

pub(crate) struct PrefixBuffer {
    sums: Vec<f64>,
    /// Running count of missing samples; wrapping arithmetic is exact for differences below 2³².
    missing: Vec<u32>,
    /// The `c` of `sums[0]`.
    base: u64,
    offset: Option<f64>,
}

impl PrefixBuffer {
    pub fn new() -> Self {
        Self {
            sums: vec![0.0],
            missing: vec![0],
            base: 0,
            offset: None,
        }
    }

    /// Samples pushed so far, i.e. the `c` of the newest entry.
    pub fn len(&self) -> u64 {
        self.base + self.sums.len() as u64 - 1
    }

    pub fn push(&mut self, rate: &[f64]) {
        let (mut sum, mut missing) = (*self.sums.last().unwrap(), *self.missing.last().unwrap());
        self.sums.reserve(rate.len());
        self.missing.reserve(rate.len());
        for &w in rate {
            if w.is_nan() {
                missing = missing.wrapping_add(1);
            } else {
                sum += w - *self.offset.get_or_insert(w);
            }
            self.sums.push(sum);
            self.missing.push(missing);
        }
    }

    /// Forgets entries before `c` (never the newest), once they are a large enough share to be worth moving.
    pub fn discard_before(&mut self, c: u64) {
        let drop = c.saturating_sub(self.base).min(self.sums.len() as u64 - 1) as usize;
        if drop > 0 && drop >= self.sums.len() / 2 {
            self.sums.drain(..drop);
            self.missing.drain(..drop);
            self.base += drop as u64;
        }
    }

    /// Subtracts the newest value from every entry; terms are unchanged up to rounding.
    pub fn recentre(&mut self) {
        let newest = *self.sums.last().unwrap();
        for s in &mut self.sums {
            *s -= newest;
        }
    }

    /// Adds `sign·(D_m[i]/τ0)²` for the valid terms `i` in `from..to` to `acc`; returns how many were valid.
    #[inline]
    pub fn accumulate(
        &self,
        m: u64,
        from: u64,
        to: u64,
        sign: f64,
        acc: &mut CompensatedSum,
    ) -> u64 {
        if from >= to {
            return 0;
        }
        debug_assert!(from >= self.base && to - 1 + 2 * m <= self.len());
        let (lo, n, m) = (
            (from - self.base) as usize,
            (to - from) as usize,
            m as usize,
        );
        let s0 = &self.sums[lo..lo + n];
        let s1 = &self.sums[lo + m..lo + m + n];
        let s2 = &self.sums[lo + 2 * m..lo + 2 * m + n];
        let g0 = &self.missing[lo..lo + n];
        let g2 = &self.missing[lo + 2 * m..lo + 2 * m + n];
        let (mut valid, mut magnitude) = (0, 0.0);
        for i in 0..n {
            // A term is invalid when any of the 2m samples it spans is missing.
            if g0[i] == g2[i] {
                let d = s2[i] - 2.0 * s1[i] + s0[i];
                acc.add(sign * (d * d));
                magnitude += d * d;
                valid += 1;
            }
        }
        acc.note(magnitude, valid);
        valid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn direct(w: &[f64], i: usize, m: usize) -> f64 {
        let d: f64 = w[i + m..i + 2 * m].iter().sum::<f64>() - w[i..i + m].iter().sum::<f64>();
        d * d
    }

    #[test]
    fn terms_match_the_definition_with_a_large_bias_and_discarding() {
        let w: Vec<f64> = (0..10_000)
            .map(|j| 1e4 + ((j * 7919) % 113) as f64 / 10.0)
            .collect();
        let mut p = PrefixBuffer::new();
        for (k, chunk) in w.chunks(37).enumerate() {
            p.push(chunk);
            if k % 5 == 0 {
                p.recentre();
            }
            let c = p.len();
            p.discard_before(c.saturating_sub(40));
            if c >= 40 {
                let (from, to) = (c - 40, c - 8 + 1);
                let mut acc = CompensatedSum::default();
                assert_eq!(p.accumulate(4, from, to, 1.0, &mut acc), to - from);
                let want: f64 = (from..to).map(|i| direct(&w, i as usize, 4)).sum();
                assert!((acc.value() / want - 1.0).abs() < 1e-12, "at {c}");
            }
        }
    }

    #[test]
    fn a_missing_sample_invalidates_exactly_the_terms_that_use_it() {
        let mut p = PrefixBuffer::new();
        p.push(
            &(0..12)
                .map(|j| if j == 4 { f64::NAN } else { j as f64 })
                .collect::<Vec<_>>(),
        );
        // m = 2: term i uses w[i..i+3]; w[4] is used by i = 1..=4, so 4 of i = 0..=8 are invalid.
        let mut acc = CompensatedSum::default();
        assert_eq!(p.accumulate(2, 0, 9, 1.0, &mut acc), 5);
    }
}
