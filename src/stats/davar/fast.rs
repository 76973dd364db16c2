//! Fast DAVAR (Wang et al., Sensors 2016, 16(12):2078): each τ's sum of squared second differences is
//! updated recursively instead of recomputed, so a new window costs O(step·|τ|) whatever W.
//!
//! For window k (start s_k = k·step), `Σ_k(m) = Σ_{i=s_k}^{s_k+W−2m} D_m[i]²`, and the paper's recursion is
//! `Σ_{k+1}(m) = Σ_k(m) − Σ_{i=s_k}^{s_{k+1}−1} D_m[i]² + Σ_{i=s_k+W−2m+1}^{s_{k+1}+W−2m} D_m[i]²`.
//! Here the entering terms are added, a contiguous run of `i` per τ, as the samples that complete them arrive;
//! the windows a batch of samples completes are computed a τ at a time, so that each τ's sums stay in cache.
//! Each term is evaluated once: its square goes to the sum of its segment (the `step` terms from a multiple of
//! `step`, which is where windows start), a complete segment's sum joins the window's, and a window leaving takes
//! its first segment's sum back out, bit for bit the value it put in. With a step of a few samples, each term's
//! square is kept instead, in a ring per τ, from when it enters until it leaves (a batch's terms evaluated in one
//! loop), and each window's sum is read from prefix and suffix sums of those terms ([`BlockSums`]). With more steps
//! to a window than MAX_SEGMENTS, or rings that would take more than RING_BYTES, the leaving terms are evaluated
//! again (running sums).
//! Missing data (the paper's improved fast DAVAR): an invalid term adds nothing, and a valid-term counter per τ
//! is kept beside the sum so that both gap policies come from the same pass.
//!
//! Drift: sums of squares use compensated summation (a segment's terms, only ever added, plainly in runs of
//! FOLD_TERMS folded into a compensated sum: within 1.2e-13 of exact, at half the cost); every
//! `REANCHOR_SAMPLES_PER_WINDOW·W` samples the buffer of the integrated signal is re-centred, so that it never
//! grows with the record. Every segment sum subtracted is the very value added, so segmented sums need nothing
//! more: their compensated sums cancel exactly enough to keep even a window whose variance is 10⁻¹⁰ of its
//! predecessors' to 1e-12, and a sum whose error bound exceeds ACCURACY is recomputed. Running sums evaluate a
//! leaving term again, from a buffer re-centred since it entered, so theirs are recomputed exactly at every
//! re-centring, at an amortised cost of 1/8 of the recursion. A ring's windows never subtract at all: each is a sum of
//! non-negative terms to 7.8e-15, with no bound to test and nothing to recompute.
//!
//! Whole record: where windows overlap (a step shorter than a window's terms), every term of the record enters
//! some window, so segmented sums also give the whole record's Σ D_m² as a by-product, each complete segment's sum
//! added once, in order, to a compensated sum; a ring sums every term as it evaluates it, in runs as a stream does.
//! The whole-record curve takes those τ from here instead of evaluating their terms a second time.

use std::collections::VecDeque;

use super::{DavarEstimator, DavarWindows, Plan, Rows, WindowEngine};
use crate::stats::summation::{BlockedSum, CompensatedSum, LaneSum};
use crate::stats::theta::streaming::PrefixBuffer;

/// Relative accuracy every emitted sum is guaranteed to (else it is recomputed exactly).
const ACCURACY: f64 = 1e-12;
/// Windows of samples between exact recomputations, in units of W.
const REANCHOR_SAMPLES_PER_WINDOW: usize = 8;
/// The same for the modified Allan variance, whose terms are third differences of the double integral T: T grows
/// with the square of the samples since it was last re-centred, and the terms lose the digits T gains.
const REANCHOR_SAMPLES_PER_WINDOW_MVAR: usize = 1;
/// Input is taken in slices of this many samples, which bounds the buffer to W + SLICE whatever `push` gets.
const SLICE: usize = 1 << 16;

/// A window keeps a sum per step of terms when its step is at least MIN_SEGMENT_STEP samples and it spans at most
/// MAX_SEGMENTS steps (their memory: that many values per τ), else it evaluates its leaving terms again. Below
/// MIN_SEGMENT_STEP it keeps each term in a ring instead, where all the rings take at most RING_BYTES: a ring's
/// window costs the same whatever its step, a segment's bookkeeping less only over enough terms a step (200 k
/// samples, W 2000, 10 τ, ring against segments: natively 7.7 against 8.2 ms at step 16, 7.5 against 6.3 at step 20;
/// in wasm 10.4 against 10.7 and 10.2 against 9.1).
const MIN_SEGMENT_STEP: usize = 18;
const MAX_SEGMENTS: usize = 1024;
const RING_BYTES: u64 = 16 << 20;
/// Runs of at most this many terms (a small step's entering and leaving terms) are added a term at a time,
/// without the slicing and lane alignment that pay off only over longer runs.
const FEW_TERMS: u64 = 4;
/// A batch holds at most this many windows × τ (16 bytes each), so that it stays in cache.
const BATCH_CELLS: usize = 1 << 15;

/// How the windows' sums leave terms behind (see the module's comment).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// A sum per segment (the `step` terms from a multiple of `step`), taken back out as it leaves.
    Segmented,
    /// Each term's square, taken back out as it leaves.
    Ring,
    /// Leaving terms evaluated again.
    Running,
}

impl Mode {
    fn of(plan: &Plan) -> Mode {
        let ring_bytes = || (plan.m.iter()).map(|&m| ring_bytes(plan, m)).sum::<u64>();
        if plan.step >= MIN_SEGMENT_STEP {
            if plan.window.div_ceil(plan.step) <= MAX_SEGMENTS {
                Mode::Segmented
            } else {
                Mode::Running
            }
        } else if ring_bytes() <= RING_BYTES {
            Mode::Ring
        } else {
            Mode::Running
        }
    }
}

/// Windows between re-anchorings: REANCHOR_SAMPLES_PER_WINDOW·W samples, in steps.
fn reanchor_period(plan: &Plan) -> usize {
    let per_window = match plan.estimator {
        super::DavarEstimator::Mvar => REANCHOR_SAMPLES_PER_WINDOW_MVAR,
        _ => REANCHOR_SAMPLES_PER_WINDOW,
    };
    (per_window * plan.window).div_ceil(plan.step).max(1)
}

/// The terms the fast engine evaluates over `samples` rate samples: each of the record's terms once as it enters;
/// with running sums (see [`Mode`]) each leaving term once more, and a window's terms again at every re-anchoring.
pub(super) fn term_evaluations(plan: &Plan, samples: u64) -> u64 {
    let windows = plan.windows_in(samples);
    let mode = Mode::of(plan);
    let reanchors = windows / reanchor_period(plan) as u64;
    (plan.m.iter())
        .map(|&m| {
            let entering = (samples + 1).saturating_sub(plan.span(m));
            let terms = plan.total_terms(m);
            match mode {
                Mode::Running => entering + windows * terms.min(plan.step as u64) + reanchors * terms,
                Mode::Segmented | Mode::Ring => entering,
            }
        })
        .sum()
}

/// Windows of one batch: it holds at most BATCH_CELLS windows × τ.
fn batch_windows(plan: &Plan) -> u64 {
    (BATCH_CELLS / plan.m.len().max(1)).max(1) as u64
}

/// A ring's length at m: a power of two above the terms a batch spans, from the first term of the block (see
/// [`BlockSums`]) its first window starts in, at most a window's terms before that window's first.
fn ring_len(plan: &Plan, m: u32) -> u64 {
    ((batch_windows(plan) - 1) * plan.step as u64 + 2 * plan.total_terms(m)).next_power_of_two()
}

/// Bytes ring mode keeps at m: the ring, and a block's suffix and prefix sums.
fn ring_bytes(plan: &Plan, m: u32) -> u64 {
    8 * ring_len(plan, m) + 24 * plan.total_terms(m)
}

/// Ring mode's window sums, added up without ever subtracting (the van Herk / Gil–Werman decomposition of a sliding
/// window, for sums). The terms at m are cut into blocks of T (a full window's terms) from term 0, so that a window
/// starting in block b holds a suffix of block b and a prefix of block b + 1. Block b's suffix sums are scanned from
/// the ring when the first window starts in it, and block b + 1's prefix sums as far as the windows need them. Each
/// term is thus added twice, and a window's sum is one addition, whatever its step. Every value is a [`ScanSum`] of
/// non-negative terms, within 7.8e-15 of exact whatever the terms before it: unlike a sum that adds and removes, it
/// cannot lose a quiet window to the rounding of the loud ones gone.
/// Valid terms are counted only where a block has an invalid one: a scan first takes every term as valid, and is
/// scanned again with counts when its sums come out NaN (an invalid term is NaN in the ring). A gapless block's
/// windows thus hold all T terms, with no count written or read.
#[derive(Default)]
struct BlockSums {
    /// The block whose suffix sums are held.
    block: Option<u64>,
    /// `suffix[j]`: Σ of the valid terms from that block's j-th to its end; where `suffix_counted`,
    /// `suffix_valid[j]` is how many (else all T − j).
    suffix: Vec<f64>,
    suffix_valid: Vec<u32>,
    suffix_counted: bool,
    /// `prefix[j]`: Σ of the valid terms among the next block's first j, for `j < prefix_len`; where
    /// `prefix_counted` (from its first invalid term on), `prefix_valid[j]` is how many (else all j).
    prefix: Vec<f64>,
    prefix_valid: Vec<u32>,
    prefix_counted: bool,
    prefix_len: usize,
    /// The next block's first `prefix_len − 1` terms.
    prefix_sum: ScanSum,
}

/// Where a ring of `len` (a power of two) holds terms `from..to` (at `term & (len − 1)`): two contiguous ranges,
/// the second where the ring wraps.
fn ring_ranges(len: usize, from: u64, to: u64) -> [std::ops::Range<usize>; 2] {
    let (at, n) = ((from & (len as u64 - 1)) as usize, (to - from) as usize);
    let first = n.min(len - at);
    [at..at + first, 0..n - first]
}

/// The ring's terms `from..to` as two contiguous runs (see [`ring_ranges`]).
fn ring_runs(ring: &[f64], from: u64, to: u64) -> [&[f64]; 2] {
    ring_ranges(ring.len(), from, to).map(|range| &ring[range])
}

/// Terms a [`ScanSum`] adds plainly before folding them into its compensated total.
const SCAN_RUN: usize = 256;
/// Terms a run adds as one group to its running sum: within a group every sum comes from the run's sum before it
/// plus a sum of the group's terms so far, so that a scan waits for one addition a group, not one a term (the
/// sums of [`ScanSum::piece`] are written out for four).
const GROUP: usize = 4;

/// A sum of non-negative terms read after every term (prefix and suffix sums), at about the cost of a plain sum:
/// each run of SCAN_RUN terms, counted from the scan's start (so the same whatever the chunking), is summed
/// plainly and folded into a compensated total at its end. Within a run, the terms go in groups of GROUP from the
/// run's start: with `r` the run's sum before a group x0 … x3, the sums in it are r + x0, r + (x0 + x1),
/// r + ((x0 + x1) + x2) and r + ((x0 + x1) + (x2 + x3)), the last becoming `r`. A value is the total plus the run
/// so far: a sum of at most SCAN_RUN terms along at most SCAN_RUN/GROUP + 3 additions, within 67u + 3u ≈ 7.8e-15
/// of exact (Higham 2nd ed. §4.2 for a summation of that depth), whatever the terms before it.
#[derive(Default, Clone, Copy)]
struct ScanSum {
    total: CompensatedSum,
    /// `total.value()`, kept for the run's reads.
    base: f64,
    /// The run's sum up to its current group.
    run: f64,
    /// The current group's terms so far (its first `in_run % GROUP`).
    group: [f64; GROUP - 1],
    in_run: usize,
    /// Valid terms so far, where counted.
    valid: u32,
}

impl ScanSum {
    /// Adds the ring's terms in order (backwards with `REVERSE`), writing the sum after each one to the same
    /// position of `sums`. With `COUNTED`, an invalid term (NaN) adds nothing and the valid terms so far go to
    /// `valid`; without, every term is taken as valid, so that an invalid one makes this sum NaN from there on.
    #[inline(always)]
    fn scan<const REVERSE: bool, const COUNTED: bool>(
        &mut self,
        terms: &[f64],
        sums: &mut [f64],
        valid: &mut [u32],
    ) {
        let mut left = terms.len();
        while left > 0 {
            let done = terms.len() - left;
            let n = left.min(SCAN_RUN - self.in_run);
            let range = if REVERSE {
                left - n..left
            } else {
                done..done + n
            };
            let valid = if COUNTED { &mut valid[range.clone()] } else { &mut [][..] };
            self.piece::<REVERSE, COUNTED>(&terms[range.clone()], &mut sums[range], valid);
            if self.in_run == SCAN_RUN {
                self.total.add(self.run);
                (self.base, self.run, self.in_run) = (self.total.value(), 0.0, 0);
            }
            left -= n;
        }
    }

    /// Terms within one run (in scan order: from the end with `REVERSE`): one at a time until a group starts,
    /// whole groups, then the rest one at a time; the same operations, and bits, either way.
    #[inline(always)]
    fn piece<const REVERSE: bool, const COUNTED: bool>(
        &mut self,
        terms: &[f64],
        sums: &mut [f64],
        valid: &mut [u32],
    ) {
        let n = terms.len();
        // The k-th term in scan order.
        let at = |k: usize| if REVERSE { n - 1 - k } else { k };
        let (base, mut run, mut group, mut count) = (self.base, self.run, self.group, self.valid);
        let mut term = |k: usize, count: &mut u32| -> f64 {
            let x = terms[at(k)];
            if COUNTED {
                *count += !x.is_nan() as u32;
                valid[at(k)] = *count;
                if x.is_nan() { 0.0 } else { x }
            } else {
                x
            }
        };
        let mut k = 0;
        // The sum after term x at place o of its group, which it joins.
        let one = |o: usize, x: f64, run: &mut f64, group: &mut [f64; GROUP - 1]| -> f64 {
            let t = match o {
                0 => x,
                1 => group[0] + x,
                2 => (group[0] + group[1]) + x,
                _ => (group[0] + group[1]) + (group[2] + x),
            };
            let sum = *run + t;
            if o == GROUP - 1 {
                *run = sum;
            } else {
                group[o] = x;
            }
            base + sum
        };
        let mut o = self.in_run % GROUP;
        while o != 0 && k < n {
            let x = term(k, &mut count);
            sums[at(k)] = one(o, x, &mut run, &mut group);
            (k, o) = (k + 1, (o + 1) % GROUP);
        }
        // Whole groups: `one`'s operations, the four sums of a group independent of each other. (Kept apart from
        // the single terms before and after: one loop with both measured 7 % slower in wasm.)
        while k + GROUP <= n {
            let x = [0, 1, 2, 3].map(|i| term(k + i, &mut count));
            let pair = x[0] + x[1];
            let t = [x[0], pair, pair + x[2], pair + (x[2] + x[3])];
            for (i, t) in t.into_iter().enumerate() {
                sums[at(k + i)] = base + (run + t);
            }
            run += t[GROUP - 1];
            k += GROUP;
        }
        while k < n {
            let x = term(k, &mut count);
            sums[at(k)] = one(o, x, &mut run, &mut group);
            (k, o) = (k + 1, (o + 1) % GROUP);
        }
        (self.run, self.group, self.valid) = (run, group, count);
        self.in_run += n;
    }

    /// Whether a term taken as valid was not.
    fn is_nan(&self) -> bool {
        let open = &self.group[..self.in_run % GROUP];
        (self.base + self.run).is_nan() || open.iter().any(|x| x.is_nan())
    }
}

/// Scans the suffix sums of a block whose terms are `head` then `tail` (see [`ScanSum::scan`]).
fn scan_suffix<const COUNTED: bool>(
    [head, tail]: [&[f64]; 2],
    sums: &mut [f64],
    valid: &mut [u32],
) -> ScanSum {
    let mut sum = ScanSum::default();
    let (sums_head, sums_tail) = sums.split_at_mut(head.len());
    let (valid_head, valid_tail) = if COUNTED {
        valid.split_at_mut(head.len())
    } else {
        (&mut [][..], &mut [][..])
    };
    sum.scan::<true, COUNTED>(tail, sums_tail, valid_tail);
    sum.scan::<true, COUNTED>(head, sums_head, valid_head);
    sum
}

/// The cells at τ index `mi` of the windows from row `w`, from every `step`-th of `cells` (Σ, valid terms), or
/// with `full`, every `step`-th Σ of windows that hold all their terms.
#[inline(always)]
fn put_every(
    rows: &mut Rows,
    (w, mi, step): (usize, usize, usize),
    cells: impl Iterator<Item = (f64, u32)>,
    full: Option<impl Iterator<Item = f64>>,
) {
    // A step of one reads in lockstep, a loop without strides.
    match (full, step) {
        (Some(sums), 1) => rows.put_full_column(w, mi, sums),
        (Some(sums), _) => rows.put_full_column(w, mi, sums.step_by(step)),
        (None, 1) => rows.put_column(w, mi, cells),
        (None, _) => rows.put_column(w, mi, cells.step_by(step)),
    }
}

impl BlockSums {
    /// Writes the cells at τ index `mi` of `count` windows from row 0, whose first terms are `first + w·step`, from
    /// `scale·Σ` and the valid terms. Each window's T terms, and those of the block it starts in, are in `ring` (at
    /// `term & (len − 1)`).
    fn windows(
        &mut self,
        ring: &[f64],
        (first, step, terms): (u64, u64, u64),
        scale: f64,
        (rows, mi, count): (&mut Rows, usize, usize),
    ) {
        let mut w = 0;
        while w < count {
            let start = first + w as u64 * step;
            // The windows come in order: most start in the block of the one before (no division to find it).
            let block = match self.block {
                Some(b) if start - b * terms < terms => b,
                _ => {
                    let block = start / terms;
                    self.scan(ring, block, terms);
                    block
                }
            };
            let j0 = (start - block * terms) as usize;
            let n = ((terms as usize - j0).div_ceil(step as usize)).min(count - w);
            let j_end = j0 + (n - 1) * step as usize + 1;
            self.extend_prefix(ring, (block + 1) * terms, j_end);
            let sums = (self.suffix[j0..j_end].iter())
                .zip(&self.prefix[j0..j_end])
                .map(|(x, y)| (x + y) * scale);
            let full = !self.suffix_counted && !self.prefix_counted;
            let suffix_valid = |j: usize| match self.suffix_counted {
                true => self.suffix_valid[j],
                false => (terms as usize - j) as u32,
            };
            let prefix_valid = |j: usize| match self.prefix_counted {
                true => self.prefix_valid[j],
                false => j as u32,
            };
            let valid = (j0..j_end).map(|j| suffix_valid(j) + prefix_valid(j));
            let at = (w, mi, step as usize);
            put_every(rows, at, sums.clone().zip(valid), full.then_some(sums));
            w += n;
        }
    }

    /// Scans `block`'s suffix sums from the ring, and starts the next block's prefix.
    fn scan(&mut self, ring: &[f64], block: u64, terms: u64) {
        let (first, len) = (block * terms, terms as usize);
        let runs = ring_runs(ring, first, first + terms);
        self.suffix.resize(len, 0.0);
        self.suffix_counted = scan_suffix::<false>(runs, &mut self.suffix, &mut []).is_nan();
        if self.suffix_counted {
            self.suffix_valid.resize(len, 0);
            scan_suffix::<true>(runs, &mut self.suffix, &mut self.suffix_valid);
        }
        self.block = Some(block);
        self.prefix.resize(len, 0.0);
        (self.prefix[0], self.prefix_len, self.prefix_counted) = (0.0, 1, false);
        self.prefix_sum = ScanSum::default();
    }

    /// Extends the next block's prefix sums (its first term `first`) to `prefix[..len]`: entry j from its first j
    /// terms.
    fn extend_prefix(&mut self, ring: &[f64], first: u64, len: usize) {
        let from = self.prefix_len;
        if len <= from {
            return;
        }
        if !self.prefix_counted {
            let before = self.prefix_sum;
            self.scan_prefix::<false>(ring, first, len);
            if !self.prefix_sum.is_nan() {
                self.prefix_len = len;
                return;
            }
            // An invalid term among these: counted from here on, the terms before all valid.
            (self.prefix_sum, self.prefix_sum.valid) = (before, from as u32 - 1);
            self.prefix_valid.clear();
            self.prefix_valid.extend(0..from as u32);
            self.prefix_valid.resize(self.prefix.len(), 0);
            self.prefix_counted = true;
        }
        self.scan_prefix::<true>(ring, first, len);
        self.prefix_len = len;
    }

    /// Scans the prefix sums `prefix_len..len` (see [`ScanSum::scan`]).
    fn scan_prefix<const COUNTED: bool>(&mut self, ring: &[f64], first: u64, len: usize) {
        let mut at = self.prefix_len;
        for run in ring_runs(ring, first + at as u64 - 1, first + len as u64 - 1) {
            let end = at + run.len();
            let valid = if COUNTED { &mut self.prefix_valid[at..end] } else { &mut [][..] };
            self.prefix_sum.scan::<false, COUNTED>(run, &mut self.prefix[at..end], valid);
            at = end;
        }
    }
}

/// One τ's sums over the current window.
struct TauSums {
    mode: Mode,
    /// The complete segments' sums and valid terms, from the window's first.
    segments: VecDeque<(f64, u64)>,
    /// The segment still filling (it follows the complete ones) and its valid terms.
    filling: BlockedSum,
    filling_valid: u64,
    /// Index (first term / step) of the window's first segment.
    front: u64,
    /// The term after the filling segment's last (kept, rather than divided out of a term number each time).
    filling_end: u64,
    /// Σ of the complete segments' sums (segment j in lane j mod 4), or of every term when not segmented, and the
    /// valid terms in it.
    complete: LaneSum,
    complete_valid: u64,
    /// The whole record's complete segments (segmented sums): Σ of each one's sum as first computed (a window
    /// recomputed does not count its segments again), with their valid terms, and how many segments are in it.
    record: CompensatedSum,
    record_valid: u64,
    recorded: u64,
    /// Ring mode: the square of every term before `filled_end` at `term & (len − 1)` (NaN for an invalid one),
    /// as far back as the block the window starts in; the windows' sums from them; and the whole record's terms,
    /// summed as they are evaluated.
    ring: Vec<f64>,
    filled_end: u64,
    blocks: BlockSums,
    whole: BlockedSum,
    whole_valid: u64,
}

impl TauSums {
    fn new(mode: Mode, plan: &Plan, m: u32) -> Self {
        Self {
            mode,
            segments: VecDeque::new(),
            filling: BlockedSum::default(),
            filling_valid: 0,
            front: 0,
            filling_end: plan.step as u64,
            complete: LaneSum::default(),
            complete_valid: 0,
            record: CompensatedSum::default(),
            record_valid: 0,
            recorded: 0,
            ring: if mode == Mode::Ring {
                vec![f64::NAN; ring_len(plan, m) as usize]
            } else {
                Vec::new()
            },
            filled_end: 0,
            blocks: BlockSums::default(),
            whole: BlockedSum::default(),
            whole_valid: 0,
        }
    }

    /// Starts afresh at segment `front` (segments of `step` terms).
    fn reset(&mut self, front: u64, step: u64) {
        self.segments.clear();
        self.filling = BlockedSum::default();
        self.filling_valid = 0;
        self.front = front;
        self.filling_end = (front + 1) * step;
        self.complete = LaneSum::default();
        self.complete_valid = 0;
    }

    /// Adds `sign·term` for the valid terms `from..to` to the running sum (not segmented); returns how many were
    /// valid. A small step's few entering or leaving terms go one at a time, each term's magnitude noted.
    #[inline(always)]
    fn running(
        &mut self,
        plan: &Plan,
        prefix: &PrefixBuffer,
        m: u32,
        from: u64,
        to: u64,
        sign: f64,
    ) -> u64 {
        if to.saturating_sub(from) > FEW_TERMS {
            return plan
                .estimator
                .accumulate(prefix, m, from, to, sign, &mut self.complete);
        }
        let (complete, m) = (&mut self.complete, m as u64);
        let mut add_each = |term: &dyn Fn(u64) -> Option<f64>| {
            let mut valid = 0;
            for i in from..to {
                if let Some(x) = term(i) {
                    complete.add(i, sign * x);
                    complete.note(x, 1);
                    valid += 1;
                }
            }
            valid
        };
        match plan.estimator {
            DavarEstimator::Avar => add_each(&|i| prefix.second_term(m, i)),
            DavarEstimator::Hvar => add_each(&|i| prefix.third_term(m, i, false)),
            DavarEstimator::Mvar => add_each(&|i| prefix.third_term(m, i, true)),
        }
    }

    /// Adds terms `from..to` (of one window, in order).
    #[inline(always)]
    fn add_terms(&mut self, plan: &Plan, prefix: &PrefixBuffer, m: u32, from: u64, to: u64) {
        if self.mode == Mode::Running {
            self.complete_valid += self.running(plan, prefix, m, from, to, 1.0);
            return;
        }
        let step = plan.step as u64;
        let mut at = from;
        while at < to {
            debug_assert_eq!(at / step + 1, self.filling_end / step);
            let segment_end = self.filling_end;
            let piece_end = to.min(segment_end);
            self.filling_valid +=
                plan.estimator
                    .accumulate_blocked(prefix, m, at, piece_end, &mut self.filling);
            if piece_end == segment_end {
                let index = self.front + self.segments.len() as u64;
                self.filling_end += step;
                let value = self.filling.value();
                self.complete.add(index, value);
                self.complete.note(value.abs(), 1);
                self.complete_valid += self.filling_valid;
                if index == self.recorded {
                    self.record.add(value);
                    self.record_valid += self.filling_valid;
                    self.recorded += 1;
                }
                self.segments.push_back((value, self.filling_valid));
                self.filling = BlockedSum::default();
                self.filling_valid = 0;
            }
            at = piece_end;
        }
    }

    /// Recomputes the sums over all the terms of the window starting at `start` directly from the buffer.
    fn recompute(&mut self, plan: &Plan, prefix: &PrefixBuffer, m: u32, start: u64) {
        let step = plan.step as u64;
        self.reset(start / step, step);
        self.add_terms(plan, prefix, m, start, start + plan.total_terms(m));
    }

    /// Σ (D_m/τ0)² over every term of the record entered so far, and how many were valid: the complete segments'
    /// and the one filling (always the segment after them, also after a recomputation, which rebuilds segments
    /// up to the same term).
    fn whole_record(&self) -> (f64, u64) {
        if self.mode == Mode::Ring {
            return (self.whole.value(), self.whole_valid);
        }
        let mut sum = self.record;
        sum.add(self.filling.value());
        (sum.value(), self.record_valid + self.filling_valid)
    }

    /// Ring mode: evaluates terms `filled_end..to` into the ring and the whole record's sum.
    fn fill_ring(&mut self, plan: &Plan, prefix: &PrefixBuffer, m: u32, to: u64) {
        let from = self.filled_end;
        if to <= from {
            return;
        }
        let (ring, m) = (&mut self.ring, m as u64);
        let mut first = from;
        for range in ring_ranges(ring.len(), from, to) {
            let run = &mut ring[range];
            match plan.estimator {
                DavarEstimator::Avar => prefix.second_terms(m, first, run),
                DavarEstimator::Hvar => prefix.third_terms(m, first, false, run),
                DavarEstimator::Mvar => prefix.third_terms(m, first, true, run),
            }
            first += run.len() as u64;
        }
        self.whole_valid += self.whole.add_terms(from, to, |a, b, partial| {
            let [head, tail] = ring_runs(ring, a, b);
            partial.add_plain_valid(a, head) + partial.add_plain_valid(a + head.len() as u64, tail)
        });
        self.filled_end = to;
    }

    /// Σ (D_m/τ0)² over the window's terms so far, and how many were valid.
    fn window(&self) -> (f64, u64) {
        self.window_from(self.complete.value())
    }

    /// [`window`](Self::window) if the complete segments' sum is within `relative` of exact, else None.
    #[inline(always)]
    fn window_if_accurate(&self, relative: f64) -> Option<(f64, u64)> {
        let complete = self.complete.accurate_value(relative)?;
        Some(self.window_from(complete))
    }

    /// The window's sum and valid terms, given the value of the complete segments' sum (a running sum has no
    /// segment filling).
    #[inline(always)]
    fn window_from(&self, complete: f64) -> (f64, u64) {
        if self.mode == Mode::Segmented {
            (
                complete + self.filling.value(),
                self.complete_valid + self.filling_valid,
            )
        } else {
            (complete, self.complete_valid)
        }
    }

    /// The window moves on from `start` by one step: its first `step` terms leave.
    #[inline(always)]
    fn advance(&mut self, plan: &Plan, prefix: &PrefixBuffer, m: u32, start: u64) {
        let next = self.front + 1;
        // The next window shares no term with this one when a step is at least its terms.
        if plan.step as u64 >= plan.total_terms(m) {
            return self.reset(next, plan.step as u64);
        }
        if self.mode == Mode::Segmented {
            let (value, valid) = self
                .segments
                .pop_front()
                .expect("a shared window's first segment is complete");
            self.complete.add(self.front, -value);
            self.complete.note(value.abs(), 1);
            self.complete_valid -= valid;
        } else {
            let leaving = start + plan.step as u64;
            self.complete_valid -= self.running(plan, prefix, m, start, leaving, -1.0);
        }
        self.front = next;
        if self.complete_valid == 0 {
            // No valid term left among them: their sum is exactly zero, not the rounding left by the ones removed.
            self.complete = LaneSum::default();
        }
    }
}

impl Mode {
    /// Whether the engine keeps the whole record's sums at m: a ring always, segments where windows overlap at m
    /// (so that every term enters one).
    fn keeps_record(self, plan: &Plan, m: u32) -> bool {
        match self {
            Mode::Segmented => (plan.step as u64) < plan.total_terms(m),
            Mode::Ring => true,
            Mode::Running => false,
        }
    }
}

/// The indices of the m whose whole-record sums the engine keeps.
pub(super) fn record_taus(plan: &Plan) -> Vec<usize> {
    let mode = Mode::of(plan);
    (0..plan.m.len())
        .filter(|&mi| mode.keeps_record(plan, plan.m[mi]))
        .collect()
}

pub(super) struct FastDavar {
    prefix: PrefixBuffer,
    mode: Mode,
    /// Per τ: the sums of (D_m/τ0)² over the current window's terms added so far.
    sums: Vec<TauSums>,
    /// Next window to complete and its first sample.
    k: u64,
    start: u64,
    /// Samples whose entering terms have been added.
    processed: u64,
    windows_until_reanchor: usize,
    reanchor_period: usize,
    /// Room for a batch's cells ([`Plan::rows`]).
    columns: Vec<f64>,
}

impl FastDavar {
    pub fn new(plan: &Plan) -> Self {
        Self::in_mode(plan, Mode::of(plan))
    }

    fn in_mode(plan: &Plan, mode: Mode) -> Self {
        let reanchor_period = reanchor_period(plan);
        Self {
            prefix: plan.estimator.buffer(),
            mode,
            sums: (plan.m.iter())
                .map(|&m| TauSums::new(mode, plan, m))
                .collect(),
            k: 0,
            start: 0,
            processed: 0,
            windows_until_reanchor: reanchor_period,
            reanchor_period,
            columns: Vec::new(),
        }
    }

    /// Takes one τ through the batch: the windows `0..count` (the first starting at `self.start`) completed
    /// without re-centring, then the terms the samples up to `upto` complete for the window after (unless that
    /// window's sums are to be recomputed). One τ at a time, so that its sums stay in cache.
    fn run_tau(
        &mut self,
        plan: &Plan,
        (rows, mi, count): (&mut Rows, usize, usize),
        upto: u64,
        recomputes: bool,
    ) {
        let (m, window, step) = (plan.m[mi], plan.window as u64, plan.step as u64);
        let span = plan.span(m);
        let (sums, prefix) = (&mut self.sums[mi], &self.prefix);
        let tau0_sq = plan.tau0 * plan.tau0;
        // Adds the terms completed by samples `c` in `(from, to]`: `i = c − span`, kept if inside the window.
        let enter = |sums: &mut TauSums, start: u64, from: u64, to: u64| {
            let first = (from + 1).saturating_sub(span).max(start);
            sums.add_terms(plan, prefix, m, first, (to + 1).saturating_sub(span));
        };
        let (mut start, mut processed) = (self.start, self.processed);
        for w in 0..count {
            let end = start + window;
            enter(sums, start, processed, end);
            processed = end;
            // A sum that once held terms 10³⁰ times its value cannot promise its digits: recompute it exactly.
            let (sum, valid) = sums.window_if_accurate(ACCURACY).unwrap_or_else(|| {
                sums.recompute(plan, prefix, m, start);
                sums.window()
            });
            rows.put(w, mi, sum * tau0_sq, valid as u32);
            let next = start + step;
            sums.advance(plan, prefix, m, start);
            start = next;
        }
        if !recomputes {
            enter(sums, start, processed, upto);
        }
    }

    /// [`run_tau`](Self::run_tau) in ring mode: the batch's terms are evaluated into the ring first, in one loop,
    /// and the windows' sums then read from their blocks' suffix and prefix sums.
    fn run_tau_ring(
        &mut self,
        plan: &Plan,
        (rows, mi, count): (&mut Rows, usize, usize),
        upto: u64,
    ) {
        let m = plan.m[mi];
        let sums = &mut self.sums[mi];
        sums.fill_ring(
            plan,
            &self.prefix,
            m,
            (upto + 1).saturating_sub(plan.span(m)),
        );
        sums.blocks.windows(
            &sums.ring,
            (self.start, plan.step as u64, plan.total_terms(m)),
            plan.tau0 * plan.tau0,
            (rows, mi, count),
        );
    }

    /// Completes the re-anchoring window of running sums (the batch's last, starting at `self.start`): the buffer
    /// is re-centred and every τ's sums recomputed exactly from it.
    fn reanchor(&mut self, plan: &Plan, rows: &mut Rows, row: usize) {
        self.prefix.recentre();
        let tau0_sq = plan.tau0 * plan.tau0;
        for (mi, sums) in self.sums.iter_mut().enumerate() {
            let m = plan.m[mi];
            sums.recompute(plan, &self.prefix, m, self.start);
            let (sum, valid) = sums.window();
            rows.put(row, mi, sum * tau0_sq, valid as u32);
            sums.advance(plan, &self.prefix, m, self.start);
        }
    }
}

impl WindowEngine for FastDavar {
    fn whole_record(&self, plan: &Plan, mi: usize) -> Option<(f64, u64)> {
        (self.mode.keeps_record(plan, plan.m[mi])).then(|| self.sums[mi].whole_record())
    }

    fn push(&mut self, plan: &Plan, rate: &[f64], out: &mut DavarWindows) {
        let (window, step) = (plan.window as u64, plan.step as u64);
        let taus = plan.m.len();
        // The windows these samples complete, room for all of them at once.
        let end = self.processed + rate.len() as u64;
        out.reserve(plan.windows_in(end.saturating_sub(self.start)) as usize, taus);
        let mut rest = rate;
        while !rest.is_empty() {
            // Removal and re-anchoring reach back to the window's start; entering terms never before it, but a
            // ring's evaluates every term, also those between windows that do not overlap.
            let mut keep_from = self.start.min(self.processed);
            if self.mode == Mode::Ring {
                let widest = plan.span(plan.m.iter().copied().max().unwrap_or(1));
                keep_from = keep_from.min((self.processed + 1).saturating_sub(widest));
            }
            self.prefix.discard_before(keep_from);
            // A batch of samples ends at the latest with the next re-anchoring window, so that re-centring (at that
            // window's end) sees the same buffer whatever the chunking: results are bit-identical for any chunk
            // sizes. Its windows are then computed a τ at a time.
            let reanchor_end =
                self.start + (self.windows_until_reanchor as u64 - 1) * step + window;
            let batch_end = self.start + (batch_windows(plan) - 1) * step + window;
            let take = rest
                .len()
                .min((reanchor_end.min(batch_end) - self.processed) as usize)
                .min(SLICE);
            let (now, later) = rest.split_at(take);
            rest = later;
            self.prefix.push(now);
            let upto = self.processed + take as u64;
            let windows = plan.windows_in(upto.saturating_sub(self.start)) as usize;
            let reanchors = windows == self.windows_until_reanchor;
            // Segments and rings go through the re-anchoring window like any other; the buffer is re-centred after.
            let recomputes = reanchors && self.mode == Mode::Running;
            let plain = windows - recomputes as usize;
            // Every cell of the batch's windows is written, a τ at a time.
            let mut columns = std::mem::take(&mut self.columns);
            let mut rows = plan.rows(self.k, windows, &mut columns, out);
            for mi in 0..taus {
                if self.mode == Mode::Ring {
                    self.run_tau_ring(plan, (&mut rows, mi, plain), upto);
                } else {
                    self.run_tau(plan, (&mut rows, mi, plain), upto, recomputes);
                }
            }
            self.start += plain as u64 * step;
            if reanchors {
                if recomputes {
                    self.reanchor(plan, &mut rows, plain);
                    self.start += step;
                } else {
                    self.prefix.recentre();
                }
                self.windows_until_reanchor = self.reanchor_period;
            } else {
                self.windows_until_reanchor -= plain;
            }
            rows.append();
            self.columns = columns;
            self.processed = upto;
            self.k += windows as u64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::classical::ClassicalDavar;
    use super::*;
    use crate::simulate::Gaussian;
    use crate::stats::allan::GapPolicy;
    use crate::stats::davar::DavarConfig;
    use crate::stats::TauGrid;

    fn windows(
        engine: &mut dyn WindowEngine,
        plan: &Plan,
        rate: &[f64],
        chunk: usize,
    ) -> DavarWindows {
        let mut out = DavarWindows::default();
        for part in rate.chunks(chunk) {
            engine.push(plan, part, &mut out);
        }
        out
    }

    /// Ring mode where a window's sum is 10⁻²⁴ of its blocks': 0, then ±10⁶ alternating (terms of 4·10¹² at odd m,
    /// and an integral that comes back to exactly 0), then white noise of σ 10⁻⁶. A sum that took the loud terms out
    /// again would keep nothing of the quiet windows' digits; the block sums never subtract.
    #[test]
    fn ring_windows_far_below_their_blocks_keep_their_digits() {
        let mut g = Gaussian::new(5);
        let rate: Vec<f64> = (0..1500)
            .map(|i| match i {
                0 => 0.0,
                1..601 if i % 2 == 0 => 1e6,
                1..601 => -1e6,
                _ => 1e-6 * g.next(),
            })
            .collect();
        let cfg = DavarConfig {
            taus: TauGrid::All,
            ..DavarConfig::new(0.01, 200, 1)
        };
        let plan = Plan::new(&cfg).unwrap();
        assert_eq!(Mode::of(&plan), Mode::Ring);
        let classical = windows(&mut ClassicalDavar::new(&plan), &plan, &rate, 1500);
        let fast = windows(&mut FastDavar::new(&plan), &plan, &rate, 97);
        for (a, b) in fast.avar.iter().zip(&classical.avar) {
            assert!((a - b).abs() <= 1e-11 * b.abs(), "{a} vs {b}");
        }
    }

    /// Ring mode with blocks of many scan runs (W 3000: T up to 2999 terms, folded every 256, summed in groups of
    /// four), with gaps, against the classical DAVAR, and bit for bit the same for any chunking.
    #[test]
    fn ring_blocks_longer_than_a_run_equal_the_classical_davar() {
        let mut g = Gaussian::new(11);
        let mut rate: Vec<f64> = (0..9000)
            .map(|i| 5.0 + g.next() * (1.0 + (i / 2000) as f64))
            .collect();
        rate[4100..4170].iter_mut().for_each(|w| *w = f64::NAN);
        for step in [1, 4] {
            let cfg = DavarConfig {
                min_coverage: 0.0,
                ..DavarConfig::new(0.01, 3000, step)
            };
            let plan = Plan::new(&cfg).unwrap();
            assert_eq!(Mode::of(&plan), Mode::Ring);
            let classical = windows(&mut ClassicalDavar::new(&plan), &plan, &rate, 9000);
            let fast = windows(&mut FastDavar::new(&plan), &plan, &rate, 9000);
            assert_eq!(fast.terms_valid, classical.terms_valid, "step {step}");
            // Chunks that end before, inside and after the gap's terms, so that a block's sums turn to counting
            // valid terms at different windows: the same bits.
            for chunk in [701, 37] {
                let chunked = windows(&mut FastDavar::new(&plan), &plan, &rate, chunk);
                assert_eq!(chunked.terms_valid, fast.terms_valid, "step {step}, chunk {chunk}");
                assert!(fast
                    .avar
                    .iter()
                    .zip(&chunked.avar)
                    .all(|(a, b)| a.to_bits() == b.to_bits()));
            }
            for (a, b) in fast.avar.iter().zip(&classical.avar) {
                let equal = a.is_nan() && b.is_nan() || (a - b).abs() <= 1e-11 * b.abs();
                assert!(equal, "step {step}: {a} vs {b}");
            }
        }
    }

    /// A scan's sums are the same bits however its terms come in pieces (forwards, backwards, counted with invalid
    /// terms), and within the bound of exact: sums read after every term, across runs and groups.
    #[test]
    fn scan_sums_are_the_same_for_any_pieces_and_near_exact() {
        let mut g = Gaussian::new(21);
        let mut terms: Vec<f64> = (0..3001).map(|_| g.next().powi(2) * 1e3).collect();
        let whole = |terms: &[f64], pieces: &[usize], counted: bool, reverse: bool| {
            let (mut sum, mut sums, mut valid) = (ScanSum::default(), vec![0.0; terms.len()], vec![0; terms.len()]);
            let (mut at, mut p) = (0, 0);
            while at < terms.len() {
                let n = pieces[p % pieces.len()].min(terms.len() - at);
                // Backwards, a scan's k-th term is terms[len − 1 − k]: pieces from the end.
                let r = if reverse { terms.len() - at - n..terms.len() - at } else { at..at + n };
                match (counted, reverse) {
                    (false, false) => sum.scan::<false, false>(&terms[r.clone()], &mut sums[r], &mut []),
                    (false, true) => sum.scan::<true, false>(&terms[r.clone()], &mut sums[r], &mut []),
                    (true, false) => sum.scan::<false, true>(&terms[r.clone()], &mut sums[r.clone()], &mut valid[r]),
                    (true, true) => sum.scan::<true, true>(&terms[r.clone()], &mut sums[r.clone()], &mut valid[r]),
                }
                (at, p) = (at + n, p + 1);
            }
            (sums, valid)
        };
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for reverse in [false, true] {
            let (one, _) = whole(&terms, &[terms.len()], false, reverse);
            for pieces in [&[1][..], &[3, 5], &[255, 2, 7], &[1024], &[4, 4, 1]] {
                assert_eq!(bits(&whole(&terms, pieces, false, reverse).0), bits(&one), "{pieces:?}");
            }
            // Every sum against a compensated one of the same terms, in the scan's order.
            let mut exact = CompensatedSum::default();
            for k in 0..terms.len() {
                let i = if reverse { terms.len() - 1 - k } else { k };
                exact.add(terms[i]);
                assert!((one[i] / exact.value() - 1.0).abs() <= 7.8e-15, "term {k}");
            }
        }
        // Counted, with invalid terms: they add nothing, and the valid ones give the uncounted bits.
        let (clean, _) = whole(&terms, &[terms.len()], false, false);
        terms[1500] = f64::NAN;
        terms[2001] = f64::NAN;
        let (one, valid) = whole(&terms, &[terms.len()], true, false);
        assert_eq!(bits(&one[..1500]), bits(&clean[..1500]));
        assert_eq!((valid[1499], valid[1500], valid[3000]), (1500, 1500, 2999));
        for pieces in [&[1][..], &[3, 5], &[255, 2, 7]] {
            assert_eq!(whole(&terms, pieces, true, false), (one.clone(), valid.clone()), "{pieces:?}");
        }
        assert!(whole(&terms, &[17], false, false).0[1500].is_nan());
    }

    /// The benchmark's measure of work, by mode, at m = 1 (2 samples a term): a ring or segments evaluate each of
    /// the record's terms once; running sums also each leaving term, and a window's terms at each re-anchoring.
    #[test]
    fn term_evaluations_follow_the_mode() {
        let count = |window, step, samples| {
            let cfg = DavarConfig {
                taus: TauGrid::Explicit(vec![1]),
                ..DavarConfig::new(0.01, window, step)
            };
            let plan = Plan::new(&cfg).unwrap();
            let classical = super::super::Davar::new(&DavarConfig {
                algorithm: super::super::Algorithm::Classical,
                ..cfg
            })
            .unwrap();
            (Mode::of(&plan), term_evaluations(&plan, samples), classical.term_evaluations(samples))
        };
        // 99,999 terms; W 2000 leaves 98,001 windows of 1999 terms.
        assert_eq!(count(2000, 1, 100_000), (Mode::Ring, 99_999, 98_001 * 1999));
        assert_eq!(count(1000, 30, 100_000), (Mode::Segmented, 99_999, 3301 * 999));
        // W 40,000 in 2000 steps of 20: 3001 windows, each leaving 20 terms; the first re-anchoring after 16,000.
        assert_eq!(count(40_000, 20, 100_000), (Mode::Running, 99_999 + 3001 * 20, 3001 * 39_999));
        // 17,000 windows: one re-anchoring, a window's 39,999 terms again.
        let samples = 40_000 + 16_999 * 20;
        assert_eq!(count(40_000, 20, samples).1, samples - 1 + 17_000 * 20 + 39_999);
        assert_eq!(count(2000, 1, 1999), (Mode::Ring, 1998, 0));
    }

    /// Each mode on configurations it is not chosen for, against the classical DAVAR: running sums at a few samples
    /// a step (chosen there only when the rings would be too large), rings at steps of segments.
    #[test]
    fn every_mode_equals_the_classical_davar_at_every_step() {
        let mut g = Gaussian::new(8);
        let mut rate: Vec<f64> = (0..3000).map(|_| 1e3 + g.next()).collect();
        rate[1200..1290].iter_mut().for_each(|w| *w = f64::NAN);
        rate[2000] = f64::NAN;
        for estimator in [
            DavarEstimator::Avar,
            DavarEstimator::Hvar,
            DavarEstimator::Mvar,
        ] {
            for (window, step) in [(200, 1), (200, 3), (150, 5), (120, 7), (100, 150)] {
                let cfg = DavarConfig {
                    taus: TauGrid::All,
                    estimator,
                    gaps: GapPolicy::Omit,
                    min_coverage: 0.0,
                    ..DavarConfig::new(0.01, window, step)
                };
                let plan = Plan::new(&cfg).unwrap();
                let classical = windows(&mut ClassicalDavar::new(&plan), &plan, &rate, 3000);
                for mode in [Mode::Ring, Mode::Running, Mode::Segmented] {
                    let fast = windows(&mut FastDavar::in_mode(&plan, mode), &plan, &rate, 333);
                    let whole = windows(&mut FastDavar::in_mode(&plan, mode), &plan, &rate, 3000);
                    let what = format!("{estimator:?} W {window} step {step} {mode:?}");
                    assert!(
                        fast.terms_valid == classical.terms_valid,
                        "{what}: valid terms"
                    );
                    assert!(
                        fast.avar
                            .iter()
                            .zip(&whole.avar)
                            .all(|(a, b)| a.to_bits() == b.to_bits()),
                        "{what}"
                    );
                    for (a, b) in fast.avar.iter().zip(&classical.avar) {
                        assert!(
                            a.is_nan() && b.is_nan() || (a - b).abs() <= 1e-9 * b.abs(),
                            "{what}: {a} vs {b}"
                        );
                    }
                }
            }
        }
    }
}
