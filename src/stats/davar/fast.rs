//! Fast DAVAR (Wang et al., Sensors 2016, 16(12):2078): each τ's sum of squared second differences is
//! updated recursively instead of recomputed, so a new window costs O(step·|τ|) whatever W.
//!
//! For window k (start s_k = k·step), `Σ_k(m) = Σ_{i=s_k}^{s_k+W−2m} D_m[i]²`, and the paper's recursion is
//! `Σ_{k+1}(m) = Σ_k(m) − Σ_{i=s_k}^{s_{k+1}−1} D_m[i]² + Σ_{i=s_k+W−2m+1}^{s_{k+1}+W−2m} D_m[i]²`.
//! Here the entering terms are added, a contiguous run of `i` per τ, as the samples that complete them arrive,
//! and the leaving ones are subtracted when window k is emitted. Missing data (the paper's improved fast
//! DAVAR): an invalid term adds nothing, and a valid-term counter per τ is kept beside the sum so that both
//! gap policies come from the same pass.
//!
//! Drift: sums of squares use compensated summation; every `REANCHOR_SAMPLES_PER_WINDOW·W` samples the buffer
//! of the integrated signal is re-centred (so it never grows with the record) and each sum is recomputed
//! exactly from it, at an amortised cost of 1/8 of the recursion. Because the buffer changes only at those
//! moments, every term subtracted is bit-identical to the one added, and the compensated sums cancel exactly
//! enough to keep even a window whose variance is 10⁻¹⁰ of its predecessors' to 1e-12.

use super::{DavarWindows, Plan, WindowEngine};
use crate::stats::prefix::PrefixBuffer;
use crate::stats::summation::LaneSum;

/// Relative accuracy every emitted sum is guaranteed to (else it is recomputed exactly).
const ACCURACY: f64 = 1e-12;
/// Windows of samples between exact recomputations, in units of W.
const REANCHOR_SAMPLES_PER_WINDOW: usize = 8;
/// The same for the modified Allan variance, whose terms are third differences of the double integral T: T grows
/// with the square of the samples since it was last re-centred, and the terms lose the digits T gains.
const REANCHOR_SAMPLES_PER_WINDOW_MVAR: usize = 1;
/// Input is taken in slices of this many samples, which bounds the buffer to W + SLICE whatever `push` gets.
const SLICE: usize = 1 << 16;

pub(super) struct FastDavar {
    prefix: PrefixBuffer,
    /// Per τ: Σ (D_m/τ0)² over the terms of the current window added so far, and how many were valid.
    sums: Vec<LaneSum>,
    valid: Vec<u64>,
    /// Next window to complete and its first sample.
    k: u64,
    start: u64,
    /// Samples whose entering terms have been added.
    processed: u64,
    windows_until_reanchor: usize,
    reanchor_period: usize,
}

impl FastDavar {
    pub fn new(plan: &Plan) -> Self {
        let per_window = match plan.estimator {
            super::DavarEstimator::Mvar => REANCHOR_SAMPLES_PER_WINDOW_MVAR,
            _ => REANCHOR_SAMPLES_PER_WINDOW,
        };
        let reanchor_period = (per_window * plan.window).div_ceil(plan.step).max(1);
        Self {
            prefix: plan.estimator.buffer(),
            sums: vec![LaneSum::default(); plan.m.len()],
            valid: vec![0; plan.m.len()],
            k: 0,
            start: 0,
            processed: 0,
            windows_until_reanchor: reanchor_period,
            reanchor_period,
        }
    }

    /// Adds the terms completed by samples `c` in `(from, to]`: `i = c − span`, kept if inside the current window.
    fn add_entering_terms(&mut self, plan: &Plan, from: u64, to: u64) {
        for (mi, &m) in plan.m.iter().enumerate() {
            let span = plan.span(m);
            let first = (from + 1).saturating_sub(span).max(self.start);
            let end = (to + 1).saturating_sub(span);
            self.valid[mi] +=
                plan.estimator
                    .accumulate(&self.prefix, m, first, end, 1.0, &mut self.sums[mi]);
        }
    }

    /// Recomputes τ number `mi`'s sum over the current window's terms directly from the buffer.
    fn recompute(&mut self, plan: &Plan, mi: usize) {
        let m = plan.m[mi];
        self.sums[mi] = LaneSum::default();
        let end = self.start + plan.total_terms(m);
        self.valid[mi] =
            plan.estimator
                .accumulate(&self.prefix, m, self.start, end, 1.0, &mut self.sums[mi]);
    }

    /// Emits the window whose last sample just arrived, then removes the terms that leave with the next step.
    fn complete_window(&mut self, plan: &Plan, out: &mut DavarWindows) {
        self.windows_until_reanchor -= 1;
        if self.windows_until_reanchor == 0 {
            self.prefix.recentre();
            (0..plan.m.len()).for_each(|mi| self.recompute(plan, mi));
            self.windows_until_reanchor = self.reanchor_period;
        }
        // A sum that once held terms 10³⁰ times its value cannot promise its digits: recompute that τ exactly.
        for mi in 0..plan.m.len() {
            if !self.sums[mi].is_accurate_to(ACCURACY) {
                self.recompute(plan, mi);
            }
        }
        let tau0_sq = plan.tau0 * plan.tau0;
        plan.emit(
            self.k,
            self.sums
                .iter()
                .zip(&self.valid)
                .map(|(s, &v)| (s.value() * tau0_sq, v)),
            out,
        );

        let next_start = self.start + plan.step as u64;
        for (mi, &m) in plan.m.iter().enumerate() {
            let end = self.start + plan.total_terms(m);
            if next_start < end {
                self.valid[mi] -= plan.estimator.accumulate(
                    &self.prefix,
                    m,
                    self.start,
                    next_start,
                    -1.0,
                    &mut self.sums[mi],
                );
            } else {
                self.valid[mi] = 0;
            }
            if self.valid[mi] == 0 {
                // No term left (or none shared with the next window): the sum is exactly zero, not the
                // rounding left by the ones removed.
                self.sums[mi] = LaneSum::default();
            }
        }
        self.start = next_start;
        self.k += 1;
    }
}

impl WindowEngine for FastDavar {
    fn push(&mut self, plan: &Plan, rate: &[f64], out: &mut DavarWindows) {
        let window = plan.window as u64;
        let mut rest = rate;
        while !rest.is_empty() {
            // Removal and re-anchoring reach back to the window's start; entering terms never before it.
            self.prefix.discard_before(self.start.min(self.processed));
            // Samples enter the buffer only up to the next window's end, so that re-centring (at window ends)
            // sees the same buffer whatever the chunking: results are bit-identical for any chunk sizes.
            let window_end = self.start + window;
            let take = rest
                .len()
                .min((window_end - self.processed) as usize)
                .min(SLICE);
            let (now, later) = rest.split_at(take);
            rest = later;
            self.prefix.push(now);
            let upto = self.processed + take as u64;
            self.add_entering_terms(plan, self.processed, upto);
            self.processed = upto;
            if upto == window_end {
                self.complete_window(plan, out);
            }
        }
    }
}
