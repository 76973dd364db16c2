//! The overlapping Allan variance of a whole record, accumulated while it streams.
//!
//! Same estimator as [`allan`](super::allan), but fed in chunks with state bounded by the largest m: a ring
//! of `2·max_m + 1` integrated values and one compensated sum per τ. The page uses it for the overall ADEV
//! curve of a file that is never held in memory.

use super::avar::{allan_from_sums, max_m, validate_tau0, AllanResult, Coverage, GapPolicy, TermSums};
use super::ring::SampleRing;
use super::summation::CompensatedSum;
use super::taus::TauGrid;
use crate::OptionError;

/// The largest m a stream accepts: its ring holds 2·m values.
pub const MAX_STREAM_M: u32 = 1 << 24;

pub struct AllanStream {
    tau0: f64,
    coverage: Coverage,
    m: Vec<u32>,
    ring: SampleRing,
    sums: Vec<CompensatedSum>,
    valid: Vec<u64>,
}

impl AllanStream {
    /// `largest_m` caps the grid, since the record's length is not known in advance.
    pub fn new(tau0: f64, taus: &TauGrid, gaps: GapPolicy, min_coverage: f64, largest_m: u32) -> Result<Self, OptionError> {
        let tau0 = validate_tau0(tau0)?;
        let coverage = Coverage::new(gaps, min_coverage)?;
        if largest_m == 0 || largest_m > MAX_STREAM_M {
            return Err(OptionError::new("maxM", format!("must be between 1 and {MAX_STREAM_M} (got {largest_m})")));
        }
        let m = taus.resolve(largest_m)?;
        let span = 2 * *m.last().expect("resolve never returns an empty grid") as usize;
        Ok(Self {
            tau0,
            coverage,
            ring: SampleRing::new(span),
            sums: vec![CompensatedSum::default(); m.len()],
            valid: vec![0; m.len()],
            m,
        })
    }

    pub fn samples(&self) -> u64 {
        self.ring.len()
    }

    pub fn push(&mut self, rate: &[f64]) {
        for &w in rate {
            self.ring.push(w);
            if self.ring.turn_completed() {
                self.ring.recentre();
            }
            let c = self.ring.len();
            for (mi, &m) in self.m.iter().enumerate() {
                let span = 2 * m as u64;
                if c < span {
                    break;
                }
                if let Some(d) = self.ring.term(c - span, m as u64) {
                    self.sums[mi].add(d * d);
                    self.valid[mi] += 1;
                }
            }
        }
    }

    /// The AVAR of everything pushed so far, over the grid's m that the record is long enough for.
    pub fn result(&self, ci: bool) -> AllanResult {
        let allowed = max_m(self.ring.len().min(usize::MAX as u64) as usize);
        let tau0_sq = self.tau0 * self.tau0;
        let (m, sums): (Vec<u32>, Vec<TermSums>) = self
            .m
            .iter()
            .enumerate()
            .take_while(|&(_, &m)| m <= allowed)
            .map(|(mi, &m)| {
                let total = self.ring.len() - 2 * m as u64 + 1;
                (m, TermSums { sum_sq: self.sums[mi].value() * tau0_sq, valid: self.valid[mi], total })
            })
            .unzip();
        allan_from_sums(&m, self.tau0, &sums, self.coverage, ci)
    }
}
