//! An analysis split across workers by τ band: each worker's DAVAR computes a contiguous band of the τ grid (every
//! τ's sums are independent of the others', so a band's columns are bit for bit the single engine's), band 0
//! joins the other bands' windows to its own and fits the whole rows, and the last band also streams the
//! whole-record curves, given every other band's whole-record sums for the curve τ it leaves to their DAVARs. The
//! bands are sized so that every worker has about the same work.

use std::ops::Range;

use crate::stats::DavarWindows;
use crate::OptionError;

/// This worker's band: number `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Band {
    pub index: usize,
    pub count: usize,
}

// Work per sample relative to one DAVAR τ, measured on the 288 M-sample record (benches/worker-profile.mjs: 0.48 s a
// DAVAR τ, 4.4 s of fits for 32 τ, 11.5 s for the whole-record curve's 21 octaves with the lost-data finder).
/// The IEEE-952 fits of every window, per τ of the grid.
const FIT_COST_PER_TAU: f64 = 0.29;
/// A whole-record curve, per octave τ.
const CURVE_COST_PER_TAU: f64 = 1.1;

/// The most bands an analysis is split into.
pub const MAX_BANDS: usize = 64;

impl Band {
    /// The whole analysis in one worker.
    pub const ALONE: Band = Band { index: 0, count: 1 };

    /// Refuses a band that is not one of `count`, or a split beyond MAX_BANDS; band 0 joins the windows, so it
    /// needs them.
    pub fn check(self, windows: bool) -> Result<(), OptionError> {
        if self.count == 0 || self.count > MAX_BANDS || self.index >= self.count {
            return Err(OptionError::new(
                "band",
                format!(
                    "must be [index, count] with 0 ≤ index < count ≤ {MAX_BANDS} (got [{}, {}])",
                    self.index, self.count
                ),
            ));
        }
        if self.count > 1 && self.is_lead() && !windows {
            return Err(OptionError::new(
                "band",
                "band 0 joins the other bands' windows: it needs the windows part",
            ));
        }
        Ok(())
    }

    pub fn is_lead(self) -> bool {
        self.index == 0
    }

    /// The τ indices of every band, for a grid of `taus` τ and whole-record curves of `curve_taus` τ in all: band
    /// 0 also fits and the last also streams the curves, so each worker gets the same share of the total; band 0
    /// keeps at least one τ (its windows are the ones the others' join).
    pub fn ranges(count: usize, taus: usize, curve_taus: usize) -> Vec<Range<usize>> {
        let count = count.max(1);
        let mut extra = vec![0.0; count];
        extra[0] += FIT_COST_PER_TAU * taus as f64;
        extra[count - 1] += CURVE_COST_PER_TAU * curve_taus as f64;
        // Water-filling: a worker whose own extra work exceeds the common level gets no τ.
        let mut open: Vec<usize> = (0..count).collect();
        let level = loop {
            let total = taus as f64 + open.iter().map(|&j| extra[j]).sum::<f64>();
            let level = total / open.len() as f64;
            let before = open.len();
            open.retain(|&j| extra[j] < level);
            if open.len() == before || open.is_empty() {
                break level;
            }
        };
        let shares: Vec<f64> = extra.iter().map(|&e| (level - e).max(0.0)).collect();
        let sum: f64 = shares.iter().sum();
        let mut ranges = Vec::with_capacity(count);
        let mut from = 0;
        let mut cumulative = 0.0;
        for (j, share) in shares.iter().enumerate() {
            cumulative += share;
            let mut to = if j + 1 == count || sum == 0.0 {
                taus
            } else {
                ((cumulative / sum) * taus as f64).round() as usize
            };
            if j == 0 {
                to = to.max(1.min(taus));
            }
            let to = to.clamp(from, taus);
            ranges.push(from..to);
            from = to;
        }
        ranges
    }
}

/// The windows of every band not yet joined into whole rows (band 0's own included), for band 0.
pub(crate) struct Join {
    ranges: Vec<Range<usize>>,
    waiting: Vec<DavarWindows>,
    /// The next window each band is to send.
    next_k: Vec<u64>,
}

impl Join {
    pub fn new(ranges: Vec<Range<usize>>) -> Self {
        let count = ranges.len();
        Self {
            ranges,
            waiting: vec![DavarWindows::default(); count],
            next_k: vec![0; count],
        }
    }

    /// Queues `batch`, band `band`'s next windows; refuses rows of another width or out of order.
    pub fn add(&mut self, band: usize, batch: DavarWindows) -> Result<(), String> {
        let Some(range) = self.ranges.get(band) else {
            return Err(format!(
                "band {band} does not exist: there are {}",
                self.ranges.len()
            ));
        };
        let width = range.len();
        let rows = batch.k.len();
        if width == 0
            || batch.avar.len() != rows * width
            || batch.terms_valid.len() != rows * width
            || batch.t_centre.len() != rows
        {
            return Err(format!(
                "band {band}'s windows must have {width} τ each ({rows} windows, {} values)",
                batch.avar.len()
            ));
        }
        if let Some(&first) = batch.k.first() {
            if first as u64 != self.next_k[band] {
                return Err(format!(
                    "band {band} sent window {first}, expected window {}",
                    self.next_k[band]
                ));
            }
        }
        self.next_k[band] += rows as u64;
        let queue = &mut self.waiting[band];
        queue.k.extend(batch.k);
        queue.t_centre.extend(batch.t_centre);
        queue.avar.extend(batch.avar);
        queue.terms_valid.extend(batch.terms_valid);
        Ok(())
    }

    /// The windows every band has sent, as whole rows (the grid's τ in order).
    pub fn whole_rows(&mut self) -> DavarWindows {
        let bands: Vec<usize> = (0..self.ranges.len())
            .filter(|&b| !self.ranges[b].is_empty())
            .collect();
        let rows = bands
            .iter()
            .map(|&b| self.waiting[b].k.len())
            .min()
            .unwrap_or(0);
        let mut out = DavarWindows::default();
        if rows == 0 {
            return out;
        }
        let first = &mut self.waiting[bands[0]];
        out.k.extend(first.k.drain(..rows));
        out.t_centre.extend(first.t_centre.drain(..rows));
        let taus: usize = bands.iter().map(|&b| self.ranges[b].len()).sum();
        out.avar.reserve(rows * taus);
        out.terms_valid.reserve(rows * taus);
        for r in 0..rows {
            for &b in &bands {
                let w = self.ranges[b].len();
                out.avar
                    .extend_from_slice(&self.waiting[b].avar[r * w..(r + 1) * w]);
                out.terms_valid
                    .extend_from_slice(&self.waiting[b].terms_valid[r * w..(r + 1) * w]);
            }
        }
        for &b in &bands {
            let w = self.ranges[b].len();
            let queue = &mut self.waiting[b];
            queue.avar.drain(..rows * w);
            queue.terms_valid.drain(..rows * w);
            if b != bands[0] {
                queue.k.drain(..rows);
                queue.t_centre.drain(..rows);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_the_grid_in_order_and_share_the_work() {
        for count in 1..6 {
            for taus in [1, 2, 9, 32, 999] {
                let ranges = Band::ranges(count, taus, 21);
                assert_eq!(ranges.len(), count);
                assert_eq!(ranges[0].start, 0);
                assert!(
                    !ranges[0].is_empty(),
                    "band 0 keeps a τ ({count} bands, {taus} τ)"
                );
                assert_eq!(ranges[count - 1].end, taus);
                assert!(ranges.windows(2).all(|w| w[0].end == w[1].start));
            }
        }
        // 32 τ and 21 curve τ on two workers: 23 τ + the fits against 9 τ + the curves.
        assert_eq!(Band::ranges(2, 32, 21), vec![0..23, 23..32]);
        // A grid too short to balance: the curves' worker gets no τ.
        assert_eq!(Band::ranges(2, 10, 21), vec![0..10, 10..10]);
    }
}
