//! Classical DAVAR: every window's variance (overlapping Allan, Hadamard or modified Allan) recomputed from its own
//! samples.
//!
//! The reference implementation: O(W·|τ|) work per window, written for clarity. Every fast path is tested
//! against it.

use std::collections::VecDeque;

use super::{DavarEstimator, DavarWindows, Plan, WindowEngine};
use crate::stats::theta::reference::Integrated;

pub(super) struct ClassicalDavar {
    /// Samples from the start of the next window onwards (at most W).
    buffer: VecDeque<f64>,
    /// Index of the next incoming sample.
    next_sample: u64,
    /// Next window to complete.
    k: u64,
    /// Room for a window's cells ([`Plan::rows`]).
    columns: Vec<f64>,
}

impl ClassicalDavar {
    pub fn new(plan: &Plan) -> Self {
        Self {
            buffer: VecDeque::with_capacity(plan.window),
            next_sample: 0,
            k: 0,
            columns: Vec::new(),
        }
    }
}

impl WindowEngine for ClassicalDavar {
    fn push(&mut self, plan: &Plan, rate: &[f64], out: &mut DavarWindows) {
        for &w in rate {
            let j = self.next_sample;
            self.next_sample += 1;
            // With step > W, samples between two windows belong to neither.
            if j < plan.start(self.k) {
                continue;
            }
            self.buffer.push_back(w);
            if self.buffer.len() == plan.window {
                // Window k covers w[s..s+W-1], s = k·step (DESIGN §1): its AVAR is that of its own samples.
                let window = Integrated::new(self.buffer.make_contiguous(), plan.tau0);
                let mut row = plan.rows(self.k, 1, &mut self.columns, out);
                for (mi, &m) in plan.m.iter().enumerate() {
                    let s = match plan.estimator {
                        DavarEstimator::Avar => window.term_sums(m as usize),
                        DavarEstimator::Hvar => window.hadamard_sums(m as usize),
                        DavarEstimator::Mvar => window.modified_sums(m as usize),
                    };
                    row.put(0, mi, s.sum_sq, s.valid as u32);
                }
                row.append();
                self.k += 1;
                self.buffer.drain(..plan.step.min(plan.window));
            }
        }
    }
}
