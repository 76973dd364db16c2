//! A ring of the recent integrated signal, the state of every streaming estimator.
//!
//! It keeps `S[c] = Σ_{j<c} (w[j] − offset)` for the last `span + 1` values of `c`, plus the running count of
//! missing samples, so that any term `D_m[i]/τ0 = S[i+2m] − 2 S[i+m] + S[i]` with `i ≥ len − span` can be
//! evaluated. Two things keep it exact over hundreds of millions of samples:
//! - the offset (first valid sample) removes a gyro's bias, which a second difference cancels anyway;
//! - the owner re-centres the sums on the newest value now and then ([`SampleRing::recentre`]), so they never
//!   grow with the record; it does so only when it recomputes every pending sum, so that a term removed from
//!   a running sum is bit-identical to the one added.

pub(crate) struct SampleRing {
    sums: Vec<f64>,
    /// Running count of missing samples; wrapping arithmetic is exact for differences below 2³².
    missing: Vec<u32>,
    mask: usize,
    /// Samples pushed so far, i.e. the `c` of the newest entry.
    len: u64,
    offset: Option<f64>,
}

impl SampleRing {
    /// A ring from which terms reaching `span` samples back can be evaluated.
    pub fn new(span: usize) -> Self {
        let capacity = (span + 1).next_power_of_two();
        Self { sums: vec![0.0; capacity], missing: vec![0; capacity], mask: capacity - 1, len: 0, offset: None }
    }

    pub fn len(&self) -> u64 {
        self.len
    }

    #[inline]
    pub fn push(&mut self, w: f64) {
        let prev = self.len as usize & self.mask;
        let (mut sum, mut missing) = (self.sums[prev], self.missing[prev]);
        if w.is_nan() {
            missing = missing.wrapping_add(1);
        } else {
            sum += w - *self.offset.get_or_insert(w);
        }
        self.len += 1;
        let slot = self.len as usize & self.mask;
        self.sums[slot] = sum;
        self.missing[slot] = missing;
    }

    /// True once per turn of the ring: a good moment for an owner without removals to re-centre.
    pub fn turn_completed(&self) -> bool {
        self.len as usize & self.mask == 0
    }

    /// `D_m[i]/τ0`, or `None` when one of the samples `w[i..i+2m-1]` is missing.
    #[inline]
    pub fn term(&self, i: u64, m: u64) -> Option<f64> {
        let (a, b, c) = ((i as usize) & self.mask, ((i + m) as usize) & self.mask, ((i + 2 * m) as usize) & self.mask);
        if self.missing[c] != self.missing[a] {
            return None;
        }
        Some(self.sums[c] - 2.0 * self.sums[b] + self.sums[a])
    }

    /// Subtracts the newest value from every entry; terms are unchanged up to rounding.
    pub fn recentre(&mut self) {
        let newest = self.sums[self.len as usize & self.mask];
        for s in &mut self.sums {
            *s -= newest;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_match_the_definition_across_many_turns_with_a_large_bias() {
        let w: Vec<f64> = (0..10_000).map(|j| 1e4 + ((j * 7919) % 113) as f64 / 10.0).collect();
        let mut ring = SampleRing::new(16);
        for (j, &x) in w.iter().enumerate() {
            ring.push(x);
            if ring.turn_completed() {
                ring.recentre();
            }
            let c = j as u64 + 1;
            if c >= 8 {
                let i = c - 8;
                let direct: f64 = w[(i + 4) as usize..c as usize].iter().sum::<f64>()
                    - w[i as usize..(i + 4) as usize].iter().sum::<f64>();
                let got = ring.term(i, 4).unwrap();
                assert!((got - direct).abs() < 1e-9, "at {c}: {got} vs {direct}");
            }
        }
    }

    #[test]
    fn a_missing_sample_invalidates_exactly_the_terms_that_use_it() {
        let mut ring = SampleRing::new(8);
        for j in 0..9 {
            ring.push(if j == 4 { f64::NAN } else { j as f64 });
        }
        // m = 2: term i uses w[i..i+3]; w[4] is used by i = 1..=4.
        let valid: Vec<bool> = (1..=5).map(|i| ring.term(i, 2).is_some()).collect();
        assert_eq!(valid, vec![false, false, false, false, true]);
    }
}
