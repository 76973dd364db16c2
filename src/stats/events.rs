//! Non-stationary episodes found in the DAVAR itself: variance changes (a vibration period, a noisier or quieter
//! gyro) and lost data.
//!
//! Variance: under stationarity a window's AVAR at the shortest τ, times its EDF over the true variance, is
//! χ²-distributed; the true variance is estimated by the median over all windows (robust to episodes covering
//! less than half the record). A window is flagged when its ratio to that median lies outside the two-sided
//! χ² band at a family-wise false-alarm probability (Bonferroni over the windows), so the threshold follows
//! from the EDF, not from a tuned factor. Consecutive flagged windows form one episode, from the first to the
//! last flagged window's centre. Lost data: the exact runs of missing samples.

use statrs::distribution::{ChiSquared, ContinuousCDF};

use super::edf::edf_white_rate;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// The short-τ variance departs from the record's typical value.
    Variance,
    /// Samples are missing.
    LostData,
}

impl EventKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Variance => "variance",
            Self::LostData => "lost data",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Seconds from the record's first sample.
    pub start: f64,
    pub end: f64,
    pub kind: EventKind,
    /// Variance: the extreme ratio of AVAR to the record's median (above 1 louder, below 1 quieter);
    /// lost data: the number of samples missing.
    pub strength: f64,
}

/// Probability that a stationary record reports any variance episode.
pub const FALSE_ALARM: f64 = 0.01;

/// Variance episodes from the DAVAR column of the shortest τ (`avar[k]`, `valid[k]` per window `k` at `m`).
pub fn variance_events(t_centre: &[f64], avar: &[f64], valid: &[u32], m: u32) -> Vec<Event> {
    let usable = |k: usize| avar[k].is_finite() && avar[k] > 0.0 && valid[k] > 0;
    let mut sorted: Vec<f64> = (0..t_centre.len())
        .filter(|&k| usable(k))
        .map(|k| avar[k])
        .collect();
    if sorted.len() < 3 {
        return Vec::new();
    }
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let p = FALSE_ALARM / (2.0 * sorted.len() as f64);
    let flagged: Vec<Option<f64>> = (0..t_centre.len())
        .map(|k| {
            if !usable(k) {
                return None;
            }
            let edf = edf_white_rate(m, valid[k] as u64);
            let chi2 = ChiSquared::new(edf).ok()?;
            let (lo, hi) = (chi2.inverse_cdf(p) / edf, chi2.inverse_cdf(1.0 - p) / edf);
            let ratio = avar[k] / median;
            (ratio < lo || ratio > hi).then_some(ratio)
        })
        .collect();
    let mut events: Vec<Event> = Vec::new();
    let mut open: Option<Event> = None;
    for (k, f) in flagged.iter().enumerate() {
        match (f, &mut open) {
            (Some(ratio), Some(e)) if (*ratio > 1.0) == (e.strength > 1.0) => {
                e.end = t_centre[k];
                if (ratio.ln()).abs() > e.strength.ln().abs() {
                    e.strength = *ratio;
                }
            }
            (Some(ratio), _) => {
                events.extend(open.take());
                open = Some(Event {
                    start: t_centre[k],
                    end: t_centre[k],
                    kind: EventKind::Variance,
                    strength: *ratio,
                });
            }
            (None, _) => events.extend(open.take()),
        }
    }
    events.extend(open);
    events
}

/// Exact runs of missing samples, found while the record streams.
#[derive(Debug, Default)]
pub struct GapFinder {
    next: u64,
    run_start: Option<u64>,
    runs: Vec<(u64, u64)>,
}

impl GapFinder {
    pub fn push(&mut self, rate: &[f64]) {
        for &w in rate {
            match (w.is_nan(), self.run_start) {
                (true, None) => self.run_start = Some(self.next),
                (false, Some(start)) => {
                    self.runs.push((start, self.next));
                    self.run_start = None;
                }
                _ => {}
            }
            self.next += 1;
        }
    }

    /// Lost-data events `[first missing, first sample after)` in seconds at `tau0`.
    pub fn events(&self, tau0: f64) -> Vec<Event> {
        let open = self.run_start.map(|s| (s, self.next));
        self.runs
            .iter()
            .chain(open.iter())
            .map(|&(s, e)| Event {
                start: s as f64 * tau0,
                end: e as f64 * tau0,
                kind: EventKind::LostData,
                strength: (e - s) as f64,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ingest::{ColumnSelector, Reader, ReaderOptions};
    use crate::simulate;
    use crate::stats::{Davar, DavarConfig, DavarWindows, TauGrid};

    fn davar(rate: &[f64], tau0: f64, window: usize, step: usize) -> (DavarWindows, usize) {
        let cfg = DavarConfig {
            taus: TauGrid::Octave,
            ..DavarConfig::new(tau0, window, step)
        };
        let taus = Davar::new(&cfg).unwrap().m().len();
        (Davar::run(&cfg, rate).unwrap(), taus)
    }

    fn first_column(w: &DavarWindows, taus: usize) -> (Vec<f64>, Vec<u32>) {
        (
            w.avar.iter().step_by(taus).copied().collect(),
            w.terms_valid.iter().step_by(taus).copied().collect(),
        )
    }

    #[test]
    fn the_fog_example_shows_its_vibration_and_its_lost_telemetry() {
        let mut reader = Reader::new(ReaderOptions {
            columns: vec![ColumnSelector::Name("gx".into())],
            ..Default::default()
        })
        .unwrap();
        let mut rate = reader.push(&simulate::fog_example_csv(1)).unwrap();
        rate.extend(reader.finish().unwrap());
        let tau0 = 0.0025;
        let (window, step) = (40_000, 4_000); // 100 s windows
        let (w, taus) = davar(&rate, tau0, window, step);
        let (avar, valid) = first_column(&w, taus);
        let events = variance_events(&w.t_centre, &avar, &valid, 1);
        let loud: Vec<&Event> = events.iter().filter(|e| e.strength > 1.0).collect();
        assert_eq!(loud.len(), 1, "{events:?}");
        let length = window as f64 * tau0;
        assert!(
            (loud[0].start - 330.0).abs() <= length && (loud[0].end - 630.0).abs() <= length,
            "{loud:?}"
        );
        assert!(loud[0].strength > 10.0);
        let mut gaps = GapFinder::default();
        gaps.push(&rate);
        let lost = gaps.events(tau0);
        assert_eq!(lost.len(), 1);
        assert_eq!(
            (lost[0].start, lost[0].end, lost[0].strength),
            (432.0, 450.0, 7200.0)
        );
    }

    #[test]
    fn stationary_records_rarely_report_an_episode() {
        let with_events = (0..100u64)
            .filter(|&seed| {
                let rate = simulate::white(20_000, 1.0, 500 + seed);
                let (w, taus) = davar(&rate, 0.01, 1000, 100);
                let (avar, valid) = first_column(&w, taus);
                !variance_events(&w.t_centre, &avar, &valid, 1).is_empty()
            })
            .count();
        assert!(
            with_events <= 5,
            "{with_events} of 100 stationary records reported an episode"
        );
    }

    #[test]
    fn a_quieter_stretch_is_an_episode_too() {
        let mut rate = simulate::white(30_000, 1.0, 3);
        rate[10_000..14_000].iter_mut().for_each(|w| *w *= 0.3);
        let (w, taus) = davar(&rate, 0.01, 1000, 200);
        let (avar, valid) = first_column(&w, taus);
        let events = variance_events(&w.t_centre, &avar, &valid, 1);
        assert_eq!(events.len(), 1, "{events:?}");
        assert!(
            events[0].strength < 0.5
                && (events[0].start - 100.0).abs() <= 10.0
                && (events[0].end - 140.0).abs() <= 10.0
        );
    }
}
