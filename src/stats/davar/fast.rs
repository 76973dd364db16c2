//! Fast DAVAR (Wang et al., Sensors 2016, 16(12):2078): each τ's sum of squared second differences is
//! updated recursively instead of recomputed, so a new window costs O(step·|τ|) whatever W.
//!
//! For window k (start s_k = k·step), `Σ_k(m) = Σ_{i=s_k}^{s_k+W−2m} D_m[i]²`, and the paper's recursion is
//! `Σ_{k+1}(m) = Σ_k(m) − Σ_{i=s_k}^{s_{k+1}−1} D_m[i]² + Σ_{i=s_k+W−2m+1}^{s_{k+1}+W−2m} D_m[i]²`.
//! Here the entering terms are added as their last sample arrives, and the leaving ones are subtracted when
//! window k is emitted. Missing data (the paper's improved fast DAVAR): an invalid term adds nothing, and
//! a valid-term counter per τ is kept beside the sum so that both gap policies come from the same pass.
//!
//! Drift: sums of squares use compensated summation; every `REANCHOR_SAMPLES_PER_WINDOW·W` samples the ring
//! of the integrated signal is re-centred (so it never grows with the record) and each sum is recomputed
//! exactly from it, at an amortised cost of 1/8 of the recursion. Because the ring changes only at those
//! moments, every term subtracted is bit-identical to the one added, and the compensated sums cancel exactly
//! enough to keep even a window whose variance is 10⁻¹⁰ of its predecessors' to 1e-12.

use super::{DavarWindows, Plan, WindowEngine};
use crate::stats::ring::SampleRing;
use crate::stats::summation::CompensatedSum;

/// Windows of samples between exact recomputations, in units of W.
const REANCHOR_SAMPLES_PER_WINDOW: usize = 8;

pub(super) struct FastDavar {
    ring: SampleRing,
    /// Per τ: Σ (D_m/τ0)² over the terms of the current window seen so far, and how many were valid.
    sums: Vec<CompensatedSum>,
    valid: Vec<u64>,
    /// Next window to complete and its first sample.
    k: u64,
    start: u64,
    windows_until_reanchor: usize,
    reanchor_period: usize,
}

impl FastDavar {
    pub fn new(plan: &Plan) -> Self {
        let reanchor_period = (REANCHOR_SAMPLES_PER_WINDOW * plan.window).div_ceil(plan.step).max(1);
        Self {
            ring: SampleRing::new(plan.window),
            sums: vec![CompensatedSum::default(); plan.m.len()],
            valid: vec![0; plan.m.len()],
            k: 0,
            start: 0,
            windows_until_reanchor: reanchor_period,
            reanchor_period,
        }
    }

    /// Adds the terms that the newest sample completes: `i = c − 2m` for each m, if inside the current window.
    #[inline]
    fn add_entering_terms(&mut self, plan: &Plan) {
        let c = self.ring.len();
        for (mi, &m) in plan.m.iter().enumerate() {
            let span = 2 * m as u64;
            if c < span || c - span < self.start {
                continue;
            }
            if let Some(d) = self.ring.term(c - span, m as u64) {
                self.sums[mi].add(d * d);
                self.valid[mi] += 1;
            }
        }
    }

    /// Recomputes every τ's sum over the current window's terms directly from the ring.
    fn reanchor(&mut self, plan: &Plan) {
        for (mi, &m) in plan.m.iter().enumerate() {
            let (mut sum, mut valid) = (CompensatedSum::default(), 0);
            for i in self.start..self.start + plan.total_terms(m) {
                if let Some(d) = self.ring.term(i, m as u64) {
                    sum.add(d * d);
                    valid += 1;
                }
            }
            self.sums[mi] = sum;
            self.valid[mi] = valid;
        }
    }

    /// Emits the window whose last sample just arrived, then removes the terms that leave with the next step.
    fn complete_window(&mut self, plan: &Plan, out: &mut DavarWindows) {
        self.windows_until_reanchor -= 1;
        if self.windows_until_reanchor == 0 {
            self.ring.recentre();
            self.reanchor(plan);
            self.windows_until_reanchor = self.reanchor_period;
        }
        let tau0_sq = plan.tau0 * plan.tau0;
        plan.emit(self.k, self.sums.iter().zip(&self.valid).map(|(s, &v)| (s.value() * tau0_sq, v)), out);

        let next_start = self.start + plan.step as u64;
        for (mi, &m) in plan.m.iter().enumerate() {
            let end = self.start + plan.total_terms(m);
            if next_start >= end {
                // No term is shared with the next window: restart from an exact zero.
                self.sums[mi] = CompensatedSum::default();
                self.valid[mi] = 0;
                continue;
            }
            for i in self.start..next_start {
                if let Some(d) = self.ring.term(i, m as u64) {
                    self.sums[mi].add(-(d * d));
                    self.valid[mi] -= 1;
                }
            }
            if self.valid[mi] == 0 {
                // No valid term left: the sum is exactly zero, not the rounding left by the ones removed.
                self.sums[mi] = CompensatedSum::default();
            }
        }
        self.start = next_start;
        self.k += 1;
    }
}

impl WindowEngine for FastDavar {
    fn push(&mut self, plan: &Plan, rate: &[f64], out: &mut DavarWindows) {
        let window = plan.window as u64;
        for &w in rate {
            self.ring.push(w);
            self.add_entering_terms(plan);
            if self.ring.len() == self.start + window {
                self.complete_window(plan, out);
            }
        }
    }
}
