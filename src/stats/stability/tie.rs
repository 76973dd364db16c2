//! Time interval error statistics on the phase, in its unit (NIST SP 1065 §5.2.14–15): MTIE(τ), the largest
//! peak-to-peak phase excursion within any window of m + 1 points, and TIE rms(τ) = √(mean (x[i+m] − x[i])²).

use std::collections::VecDeque;

use super::{Estimate, Phase};

pub(super) fn mtie(p: &Phase, m: usize) -> Estimate {
    let n = p.len();
    if m == 0 || n < m + 1 {
        return None;
    }
    // Sliding maximum and minimum over windows of m + 1 points by monotonic deques: O(N) per τ, memory O(m).
    let (mut highs, mut lows): (VecDeque<usize>, VecDeque<usize>) =
        (VecDeque::new(), VecDeque::new());
    let mut worst: f64 = 0.0;
    let mut windows = 0u64;
    for k in 0..n {
        while highs.back().is_some_and(|&b| p.x[b] <= p.x[k]) {
            highs.pop_back();
        }
        highs.push_back(k);
        while lows.back().is_some_and(|&b| p.x[b] >= p.x[k]) {
            lows.pop_back();
        }
        lows.push_back(k);
        if k < m {
            continue;
        }
        let start = k - m;
        while highs.front().is_some_and(|&f| f < start) {
            highs.pop_front();
        }
        while lows.front().is_some_and(|&f| f < start) {
            lows.pop_front();
        }
        if p.joined(start, k) {
            worst = worst.max(p.x[highs[0]] - p.x[lows[0]]);
            windows += 1;
        }
    }
    // Stable32 counts the record's points as MTIE's terms.
    (windows > 0).then_some((worst, n as u64))
}

pub(super) fn tierms(p: &Phase, m: usize) -> Estimate {
    let n = p.len();
    let (mut sum, mut terms) = (0.0, 0u64);
    for i in 0..n.saturating_sub(m) {
        if p.joined(i, i + m) {
            let d = p.x[i + m] - p.x[i];
            sum += d * d;
            terms += 1;
        }
    }
    (terms > 0).then(|| ((sum / terms as f64).sqrt(), terms))
}
