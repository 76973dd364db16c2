//! A time column turned into an exact sample clock: τ0 from the median interval, dropouts filled with NaN,
//! repeated or backward timestamps reported and dropped without shifting later data.

use super::{warn, ReadReport};

/// Intervals used to infer τ0 before any sample is released (the output waits for them, bounded).
const CALIBRATION_INTERVALS: usize = 256;
/// An interval longer than this many τ0 is an implausible dropout (a corrupted timestamp), not lost data.
const MAX_DROPOUT_SAMPLES: f64 = 5e7;

pub(super) struct Timeline {
    /// Values per record (the selected columns).
    width: usize,
    /// What a record is called in the findings ("line", "message"), before its number.
    place: &'static str,
    /// Records held until τ0 is known: (time, first value's index in `held`, line).
    pending: Vec<(Option<f64>, usize, u64)>,
    held: Vec<f64>,
    tau0: Option<f64>,
    last: Option<f64>,
    /// Interval statistics of regular steps (≤ 1.5 τ0), for the jitter.
    intervals: u64,
    interval_sum: f64,
    interval_sq: f64,
}

impl Timeline {
    pub fn new(width: usize, place: &'static str) -> Self {
        Self {
            width,
            place,
            pending: Vec::new(),
            held: Vec::new(),
            tau0: None,
            last: None,
            intervals: 0,
            interval_sum: 0.0,
            interval_sq: 0.0,
        }
    }

    /// A record stamped `time` (None when the time field is unreadable: then it is taken as the next tick).
    pub fn push(
        &mut self,
        time: Option<f64>,
        record: &[f64],
        line: u64,
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) {
        let Some(tau0) = self.tau0 else {
            self.pending.push((time, self.held.len(), line));
            self.held.extend_from_slice(record);
            if self.pending.len() > CALIBRATION_INTERVALS {
                self.calibrate(out, report);
            }
            return;
        };
        let Some(time) = time else {
            warn(
                report,
                format!(
                    "{} {line}: unreadable timestamp; the sample is taken as the next tick",
                    self.place
                ),
            );
            self.last = self.last.map(|t| t + tau0);
            out.extend_from_slice(record);
            return;
        };
        let Some(last) = self.last else {
            self.last = Some(time);
            out.extend_from_slice(record);
            return;
        };
        let dt = time - last;
        if dt <= 0.0 {
            report.time_errors += 1;
            let what = if dt == 0.0 {
                "repeats the previous timestamp"
            } else {
                "goes back in time"
            };
            warn(
                report,
                format!(
                    "{} {line}: timestamp {time} {what} ({last}); the sample is dropped",
                    self.place
                ),
            );
            return;
        }
        let ticks = (dt / tau0).round();
        if dt > 1.5 * tau0 && ticks <= MAX_DROPOUT_SAMPLES {
            let missing = ticks as u64 - 1;
            report.dropouts += 1;
            report.inserted += missing;
            warn(report, format!("{} {line}: dropout of {missing} sample(s) between t = {last} and t = {time}; filled with NaN", self.place));
            out.extend(std::iter::repeat_n(f64::NAN, missing as usize * self.width));
        } else if dt > 1.5 * tau0 {
            report.time_errors += 1;
            warn(report, format!("{} {line}: a jump of {dt} s is not a plausible dropout; time re-synchronised there", self.place));
        } else {
            self.intervals += 1;
            self.interval_sum += dt;
            self.interval_sq += dt * dt;
        }
        self.last = Some(time);
        out.extend_from_slice(record);
    }

    pub fn finish(&mut self, out: &mut Vec<f64>, report: &mut ReadReport) {
        if self.tau0.is_none() {
            self.calibrate(out, report);
        }
        report.tau0 = self.tau0;
        if self.intervals > 1 {
            let n = self.intervals as f64;
            let mean = self.interval_sum / n;
            report.jitter = Some(((self.interval_sq / n - mean * mean).max(0.0)).sqrt());
        }
    }

    /// τ0 = median of the increasing intervals seen so far; then the held samples go through the clock.
    fn calibrate(&mut self, out: &mut Vec<f64>, report: &mut ReadReport) {
        let times: Vec<f64> = self.pending.iter().filter_map(|p| p.0).collect();
        let mut intervals: Vec<f64> = times
            .windows(2)
            .map(|p| p[1] - p[0])
            .filter(|dt| *dt > 0.0)
            .collect();
        if intervals.is_empty() {
            if self.pending.len() > 1 {
                warn(
                    report,
                    "the time column never increases: no sampling interval could be inferred"
                        .to_string(),
                );
            }
            self.pending.clear();
            out.append(&mut self.held);
            self.tau0 = None;
            return;
        }
        intervals.sort_by(f64::total_cmp);
        // The lower median: dropouts only ever lengthen intervals.
        // Differences of decimal timestamps carry binary rounding (0.0025000000000000022): keep 12 digits.
        let median = intervals[(intervals.len() - 1) / 2];
        self.tau0 = Some(format!("{median:.11e}").parse().unwrap_or(median));
        report.tau0 = self.tau0;
        let held = std::mem::take(&mut self.held);
        for (time, at, line) in std::mem::take(&mut self.pending) {
            self.push(time, &held[at..at + self.width], line, out, report);
        }
    }
}
