//! Dynamic Allan variance (DESIGN §1): the overlapping AVAR in a window sliding by `step` samples.
//!
//! Two engines share the configuration, the gap policy and the output: [`classical`] recomputes every window
//! and is the readable reference; [`fast`] updates each τ's sum of squared second differences recursively
//! (Wang et al. 2016). Both stream: `push` accepts any chunk size and memory does not grow with the record.

mod classical;
mod fast;

use crate::stats::allan::{
    check_samples, max_m, sample_message, validate_tau0, Coverage, GapPolicy, TauCoverage,
};
use super::input::{InputKind, ToRate};
use super::taus::TauGrid;
use crate::OptionError;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    #[default]
    Fast,
    Classical,
}

impl Algorithm {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        match name {
            "fast" => Ok(Self::Fast),
            "classical" => Ok(Self::Classical),
            other => Err(OptionError::new(
                "algorithm",
                format!("unknown algorithm \"{other}\"; expected \"fast\" or \"classical\""),
            )),
        }
    }
}

/// The variance each window gets: every term inside the window's own W rate samples (W + 1 angle points), the
/// same as that estimator of the window alone (NIST SP 1065 eqs. 11, 18, 14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DavarEstimator {
    /// Overlapping Allan variance: second differences of θ.
    #[default]
    Avar,
    /// Overlapping Hadamard variance: third differences of θ, blind to a rate ramp.
    Hvar,
    /// Modified Allan variance: sums of m second differences, i.e. third differences of ∫θ.
    Mvar,
}

impl DavarEstimator {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        match name {
            "avar" => Ok(Self::Avar),
            "hvar" => Ok(Self::Hvar),
            "mvar" => Ok(Self::Mvar),
            other => Err(OptionError::new(
                "estimator",
                format!("unknown estimator \"{other}\"; expected \"avar\", \"hvar\" or \"mvar\""),
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Avar => "avar",
            Self::Hvar => "hvar",
            Self::Mvar => "mvar",
        }
    }

    /// Rate samples after a term's first one that complete it (term i is complete once sample i + span is in).
    pub(crate) fn span(self, m: usize) -> usize {
        match self {
            Self::Avar => 2 * m,
            Self::Hvar => 3 * m,
            Self::Mvar => 3 * m - 1,
        }
    }

    /// Adds `sign·(term/τ0)²` for the valid terms `from..to` at m to `acc`; returns how many were valid.
    pub(crate) fn accumulate(
        self,
        prefix: &crate::stats::theta::streaming::PrefixBuffer,
        m: u32,
        from: u64,
        to: u64,
        sign: f64,
        acc: &mut crate::stats::summation::LaneSum,
    ) -> u64 {
        let m64 = m as u64;
        match self {
            Self::Avar => prefix.accumulate(m64, from, to, sign, acc),
            Self::Hvar => prefix.accumulate_third(m64, from, to, false, sign, acc),
            Self::Mvar => prefix.accumulate_third(m64, from, to, true, sign, acc),
        }
    }

    /// Adds `(term/τ0)²` for the valid terms `from..to` at m to `sum` (terms only ever added, each once);
    /// returns how many were valid.
    pub(crate) fn accumulate_blocked(
        self,
        prefix: &crate::stats::theta::streaming::PrefixBuffer,
        m: u32,
        from: u64,
        to: u64,
        sum: &mut crate::stats::summation::BlockedSum,
    ) -> u64 {
        let m64 = m as u64;
        sum.add_terms(from, to, |a, b, partial| match self {
            Self::Avar => prefix.accumulate_plain(m64, a, b, partial),
            Self::Hvar => prefix.accumulate_third_plain(m64, a, b, false, partial),
            Self::Mvar => prefix.accumulate_third_plain(m64, a, b, true, partial),
        })
    }

    /// The variance from the sum of squared terms, relative to the Allan variance's Σ/(2τ²C) (NIST SP 1065
    /// eq. 11): Σ/(6τ²C) for the Hadamard (eq. 18), Σ/(2m²τ²C) for the modified Allan (eq. 14).
    pub(crate) fn scale(self, m: u32) -> f64 {
        match self {
            Self::Avar => 1.0,
            Self::Hvar => 1.0 / 3.0,
            Self::Mvar => 1.0 / (m as f64 * m as f64),
        }
    }

    /// A buffer with what this estimator's terms are made of.
    pub(crate) fn buffer(self) -> crate::stats::theta::streaming::PrefixBuffer {
        match self {
            Self::Mvar => crate::stats::theta::streaming::PrefixBuffer::with_double_integral(),
            _ => crate::stats::theta::streaming::PrefixBuffer::new(),
        }
    }

    /// The variance family of its EDF (Greenhall & Riley).
    pub(crate) fn variance(self) -> crate::stats::uncertainty::edf::Variance {
        use crate::stats::uncertainty::edf::{MODIFIED_ALLAN, OVERLAPPING_ALLAN, OVERLAPPING_HADAMARD};
        match self {
            Self::Avar => OVERLAPPING_ALLAN,
            Self::Hvar => OVERLAPPING_HADAMARD,
            Self::Mvar => MODIFIED_ALLAN,
        }
    }

    /// The largest m a window of W samples holds a term of.
    pub(crate) fn max_m(self, window: usize) -> usize {
        match self {
            Self::Avar => max_m(window) as usize,
            Self::Hvar => window / 3,
            Self::Mvar => (window + 1) / 3,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct DavarConfig {
    pub tau0: f64,
    pub window: usize,
    pub step: usize,
    pub taus: TauGrid,
    pub algorithm: Algorithm,
    pub gaps: GapPolicy,
    pub min_coverage: f64,
    /// What the samples are; window, step and m count rate samples.
    pub input: InputKind,
    pub estimator: DavarEstimator,
}

impl DavarConfig {
    pub fn new(tau0: f64, window: usize, step: usize) -> Self {
        Self {
            tau0,
            window,
            step,
            taus: TauGrid::Octave,
            algorithm: Algorithm::Fast,
            gaps: GapPolicy::Omit,
            min_coverage: Coverage::DEFAULT_MIN_COVERAGE,
            input: InputKind::Rate,
            estimator: DavarEstimator::Avar,
        }
    }
}

/// The largest window accepted: its state is about 12 bytes a sample, and wasm32 has 4 GiB in all.
pub const MAX_WINDOW: usize = 1 << 26;

/// The longest step accepted (about 87 years at 400 Hz): a batch's span in samples, windows × step, stays far
/// inside 64 bits.
pub const MAX_STEP: u64 = 1 << 40;

/// A validated configuration with its resolved τ grid.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    pub tau0: f64,
    pub window: usize,
    pub step: usize,
    pub m: Vec<u32>,
    pub estimator: DavarEstimator,
    /// Per m: the estimator's scale of Σ D_m² and the coverage rule of a full window, for `emit`.
    cells: Vec<(f64, TauCoverage)>,
    /// Per m: a full window's valid terms, the row every batch's counts start from.
    full_valid: Vec<u32>,
}

impl Plan {
    fn new(cfg: &DavarConfig) -> Result<Self, OptionError> {
        let tau0 = validate_tau0(cfg.tau0)?;
        if cfg.window < 4 || cfg.window > MAX_WINDOW {
            return Err(OptionError::new(
                "window",
                format!(
                    "must be between 4 and {MAX_WINDOW} samples (got {})",
                    cfg.window
                ),
            ));
        }
        if cfg.step == 0 {
            return Err(OptionError::new(
                "step",
                "must be at least 1 sample (got 0)",
            ));
        }
        if cfg.step as u64 > MAX_STEP {
            return Err(OptionError::new(
                "step",
                format!("must be at most {MAX_STEP} samples (got {})", cfg.step),
            ));
        }
        let coverage = Coverage::new(cfg.gaps, cfg.min_coverage)?;
        let m = cfg
            .taus
            .resolve(cfg.estimator.max_m(cfg.window).max(1) as u32)?;
        let mut plan = Self {
            tau0,
            window: cfg.window,
            step: cfg.step,
            m,
            estimator: cfg.estimator,
            cells: Vec::new(),
            full_valid: Vec::new(),
        };
        plan.cells = (plan.m.iter())
            .map(|&m| {
                let tau = m as f64 * tau0;
                let rule = coverage.of_tau(tau, plan.total_terms(m));
                (plan.estimator.scale(m), rule)
            })
            .collect();
        plan.full_valid = (plan.cells.iter()).map(|(_, rule)| rule.total() as u32).collect();
        Ok(plan)
    }

    /// First sample of window `k`: `s = k·step`.
    pub fn start(&self, k: u64) -> u64 {
        k * self.step as u64
    }

    /// Windows that `samples` rate samples complete (from a window's first sample on).
    pub fn windows_in(&self, samples: u64) -> u64 {
        let window = self.window as u64;
        if samples < window {
            0
        } else {
            (samples - window) / self.step as u64 + 1
        }
    }

    /// Terms of one m in a full window: `W + 1 − span` (W − 2m + 1 for the Allan variance).
    pub fn total_terms(&self, m: u32) -> u64 {
        (self.window + 1 - self.estimator.span(m as usize)) as u64
    }

    /// Rate samples after a term's first that complete it.
    pub fn span(&self, m: u32) -> u64 {
        self.estimator.span(m as usize) as u64
    }

    /// Appends the rows of windows `k0..k0 + windows`, whose cells are then written a τ at a time: their AVAR into
    /// `columns`, appended to the rows by [`Rows::append`].
    pub(crate) fn rows<'a>(
        &'a self,
        k0: u64,
        windows: usize,
        columns: &'a mut Vec<f64>,
        out: &'a mut DavarWindows,
    ) -> Rows<'a> {
        let half = self.window as f64 / 2.0;
        let ks = k0..k0 + windows as u64;
        (out.k).extend(ks.clone().map(|k| k as u32));
        (out.t_centre).extend(ks.map(|k| (self.start(k) as f64 + half) * self.tau0));
        let (base, cells) = (out.terms_valid.len(), self.cells.len() * windows);
        // Every cell is written before it is read: the columns keep what they held, unchanged in length.
        if columns.len() < cells {
            columns.resize(cells, 0.0);
        }
        // Each cell's valid terms start as a full window's, so that a full window's cell needs only its AVAR.
        repeat_rows(&mut out.terms_valid, &self.full_valid, windows);
        Rows {
            plan: self,
            windows,
            columns: &mut columns[..cells],
            valid: &mut out.terms_valid[base..],
            avar: &mut out.avar,
        }
    }
}

/// Appends `rows` copies of `row`, in as few copies as doubling takes.
fn repeat_rows(v: &mut Vec<u32>, row: &[u32], rows: usize) {
    let (start, total) = (v.len(), row.len() * rows);
    if total == 0 {
        return;
    }
    v.extend_from_slice(row);
    while v.len() - start < total {
        let have = v.len() - start;
        v.extend_from_within(start..start + have.min(total - have));
    }
}

/// The cells of windows being appended, each written from its window's Σ D_m² (τ0 put back) and valid terms. A τ's
/// AVAR cells go to a column, contiguous (`[tau][window]`), and the rows (`[window][tau]`) are appended from the
/// columns in tiles that stay in cache, rather than a strided store a cell into the rows (the dense case 7 % faster
/// natively, 4.5 % in wasm).
pub(crate) struct Rows<'a> {
    plan: &'a Plan,
    windows: usize,
    columns: &'a mut [f64],
    /// The rows' valid terms, row-major.
    valid: &'a mut [u32],
    avar: &'a mut Vec<f64>,
}

impl Rows<'_> {
    /// Window `w`'s cell at τ index `mi`.
    #[inline(always)]
    pub fn put(&mut self, w: usize, mi: usize, sum: f64, valid: u32) {
        self.put_column(w, mi, std::iter::once((sum, valid)));
    }

    /// The cells at τ index `mi` of windows `from`, `from + 1`, … in order.
    #[inline(always)]
    pub fn put_column(&mut self, from: usize, mi: usize, cells: impl Iterator<Item = (f64, u32)>) {
        let (scale, coverage) = self.plan.cells[mi];
        let taus = self.plan.cells.len();
        let column = &mut self.columns[mi * self.windows + from..(mi + 1) * self.windows];
        let rows_valid = self.valid[from * taus..].chunks_exact_mut(taus).map(|row| &mut row[mi]);
        for ((avar, valid), (sum, v)) in column.iter_mut().zip(rows_valid).zip(cells) {
            (*avar, *valid) = (coverage.avar(sum * scale, v as u64), v);
        }
    }

    /// [`put_column`](Self::put_column) for windows that hold all their terms: a multiplication a cell, their
    /// valid terms already the full count.
    #[inline(always)]
    pub fn put_full_column(&mut self, from: usize, mi: usize, sums: impl Iterator<Item = f64>) {
        let (scale, coverage) = self.plan.cells[mi];
        let per_full = coverage.per_full();
        let column = &mut self.columns[mi * self.windows + from..(mi + 1) * self.windows];
        for (avar, sum) in column.iter_mut().zip(sums) {
            // The same operations as `coverage.avar`, so that either way a cell has the same bits.
            *avar = sum * scale * per_full;
        }
    }

    /// Appends the windows' AVAR rows, once every cell is written.
    pub fn append(self) {
        let (windows, taus, cells) = (self.windows, self.plan.cells.len(), self.columns.len());
        if cells == 0 {
            return;
        }
        self.avar.reserve(cells);
        // Window w's row is the w-th cell of every column; TILE rows at a time, read from each column in turn.
        // Written into the spare room, not cleared first: clearing made the dense case 6 % slower in wasm.
        const TILE: usize = 8;
        let rows = self.avar.spare_capacity_mut()[..cells].chunks_mut(TILE * taus);
        for (tile, w) in rows.zip((0..windows).step_by(TILE)) {
            for (mi, column) in self.columns.chunks_exact(windows).enumerate() {
                for (row, &cell) in tile.chunks_exact_mut(taus).zip(&column[w..]) {
                    row[mi].write(cell);
                }
            }
        }
        // SAFETY: the tiles cover the `cells` cells, `windows` rows of `taus`, and every cell of each of their rows
        // was written above (from its column).
        unsafe { self.avar.set_len(self.avar.len() + cells) };
    }
}

/// Completed windows, row-major `[window][tau]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DavarWindows {
    pub k: Vec<u32>,
    pub t_centre: Vec<f64>,
    pub avar: Vec<f64>,
    pub terms_valid: Vec<u32>,
}

impl DavarWindows {
    pub fn count(&self) -> usize {
        self.k.len()
    }

    /// Room for `windows` more windows of `taus` τ, so that appending them does not reallocate as it goes.
    pub(crate) fn reserve(&mut self, windows: usize, taus: usize) {
        self.k.reserve(windows);
        self.t_centre.reserve(windows);
        self.avar.reserve(windows * taus);
        self.terms_valid.reserve(windows * taus);
    }
}

/// A streaming window engine: consumes samples and appends every window they complete.
trait WindowEngine {
    fn push(&mut self, plan: &Plan, rate: &[f64], out: &mut DavarWindows);

    /// The whole record's Σ (term/τ0)² and valid terms at τ index `mi` so far, where the engine keeps them.
    fn whole_record(&self, _plan: &Plan, _mi: usize) -> Option<(f64, u64)> {
        None
    }
}

/// One m's sums over a whole record of `samples` samples, kept by a DAVAR for a whole-record curve: Σ (term/τ0)²
/// (neither τ0² nor the estimator's scale applied) and the valid terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordSums {
    pub m: u32,
    pub sum: f64,
    pub valid: u64,
    pub samples: u64,
}

/// A push the engine refuses, leaving its state as it was.
#[derive(Debug, Clone, PartialEq)]
pub enum PushError {
    /// Push after finish.
    Finished,
    /// A sample beyond the engine's range (see [`check_samples`](crate::stats::allan::check_samples)).
    Sample { index: u64, value: f64 },
}

impl std::fmt::Display for PushError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Finished => {
                f.write_str("this Davar has finished; create a new one for more data")
            }
            Self::Sample { index, value } => write!(f, "{}", sample_message(*index, *value)),
        }
    }
}

impl std::error::Error for PushError {}

/// The improved fast DAVAR, fed in chunks of any size: each window's Allan variance at every τ of the grid.
///
/// A gyro whose noise doubles halfway shows it in the windows after the change:
/// ```
/// use davar::simulate::white;
/// use davar::stats::{Davar, DavarConfig};
///
/// let mut rate = white(20_000, 1.0, 3);
/// rate[10_000..].iter_mut().for_each(|r| *r *= 2.0);
/// let mut davar = Davar::new(&DavarConfig::new(0.01, 2000, 1000)).unwrap();
/// for chunk in rate.chunks(4096) {
///     davar.push(chunk).unwrap();
/// }
/// let windows = davar.finish();
/// let taus = davar.m().len();
/// assert_eq!(windows.count(), 19); // (20,000 − 2000)/1000 + 1
/// let first = windows.avar[0]; // the first window at m = 1
/// let last = windows.avar[(windows.count() - 1) * taus];
/// assert!((last / first - 4.0).abs() < 0.5); // twice the deviation: four times the variance
/// ```
pub struct Davar {
    plan: Plan,
    engine: Box<dyn WindowEngine + Send>,
    /// Indices of the m whose whole-record sums the engine keeps.
    record_taus: Vec<usize>,
    to_rate: ToRate,
    algorithm: Algorithm,
    pending: DavarWindows,
    completed: u64,
    /// Samples accepted so far (for the place named in errors).
    samples: u64,
    finished: bool,
}

impl Davar {
    pub fn new(cfg: &DavarConfig) -> Result<Self, OptionError> {
        let plan = Plan::new(cfg)?;
        let engine: Box<dyn WindowEngine + Send> = match cfg.algorithm {
            Algorithm::Classical => Box::new(classical::ClassicalDavar::new(&plan)),
            Algorithm::Fast => Box::new(fast::FastDavar::new(&plan)),
        };
        let record_taus = match cfg.algorithm {
            Algorithm::Classical => Vec::new(),
            Algorithm::Fast => fast::record_taus(&plan),
        };
        Ok(Self {
            record_taus,
            to_rate: ToRate::new(cfg.input, cfg.tau0),
            plan,
            engine,
            algorithm: cfg.algorithm,
            pending: DavarWindows::default(),
            completed: 0,
            samples: 0,
            finished: false,
        })
    }

    /// The grid's m values.
    pub fn m(&self) -> &[u32] {
        &self.plan.m
    }

    pub fn tau(&self) -> Vec<f64> {
        self.plan
            .m
            .iter()
            .map(|&m| m as f64 * self.plan.tau0)
            .collect()
    }

    /// The terms (second differences, or the estimator's own) this DAVAR's algorithm evaluates over a record of
    /// `samples` rate samples: the classical one every term of every window; the fast one see
    /// [`fast::term_evaluations`]. The benchmark's measure of work.
    pub fn term_evaluations(&self, samples: u64) -> u64 {
        match self.algorithm {
            Algorithm::Classical => {
                let windows = self.plan.windows_in(samples);
                (self.plan.m.iter()).map(|&m| windows * self.plan.total_terms(m)).sum()
            }
            Algorithm::Fast => fast::term_evaluations(&self.plan, samples),
        }
    }

    /// The m whose whole-record sums this DAVAR keeps as it goes (see [`whole_record`](Self::whole_record)).
    pub fn record_m(&self) -> Vec<u32> {
        self.record_taus.iter().map(|&mi| self.plan.m[mi]).collect()
    }

    /// Per m of [`record_m`](Self::record_m): the sums over every term of the samples pushed so far, from the
    /// terms the windows evaluate anyway (bit for bit the same whatever the chunking).
    pub fn whole_record(&self) -> Vec<RecordSums> {
        self.record_taus
            .iter()
            .filter_map(|&mi| {
                let (sum, valid) = self.engine.whole_record(&self.plan, mi)?;
                Some(RecordSums {
                    m: self.plan.m[mi],
                    sum,
                    valid,
                    samples: self.samples,
                })
            })
            .collect()
    }

    /// Feeds samples of the configured input kind (any chunk size); returns the number of windows completed.
    pub fn push(&mut self, samples: &[f64]) -> Result<u64, PushError> {
        if self.finished {
            return Err(PushError::Finished);
        }
        check_samples(samples).map_err(|(i, value)| PushError::Sample {
            index: self.samples + i as u64,
            value,
        })?;
        let rate = self.to_rate.convert(samples);
        // A conversion (from angle or increments) may take a sample beyond the range.
        if let std::borrow::Cow::Owned(converted) = &rate {
            check_samples(converted).map_err(|(i, value)| PushError::Sample {
                index: self.samples + i as u64,
                value,
            })?;
        }
        let rate = &rate[..];
        self.samples += rate.len() as u64;
        let before = self.pending.count();
        self.engine.push(&self.plan, rate, &mut self.pending);
        self.completed += (self.pending.count() - before) as u64;
        Ok(self.completed)
    }

    /// Windows completed since the last `take`.
    pub fn take(&mut self) -> DavarWindows {
        std::mem::take(&mut self.pending)
    }

    /// The windows not yet taken. Only complete windows exist (`k ≤ ⌊(M−W)/step⌋`), so nothing else is left.
    pub fn finish(&mut self) -> DavarWindows {
        self.finished = true;
        self.take()
    }

    /// Runs a whole record through a new engine.
    pub fn run(cfg: &DavarConfig, rate: &[f64]) -> Result<DavarWindows, OptionError> {
        let mut davar = Self::new(cfg)?;
        davar
            .push(rate)
            .map_err(|e| OptionError::new("rate", e.to_string()))?;
        Ok(davar.finish())
    }
}
