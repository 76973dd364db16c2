//! Compensated summation (Neumaier's variant of Kahan's algorithm), used for every long running sum.
//!
//! A plain running sum that has terms added and removed hundreds of millions of times loses the small
//! window's value in the rounding of the large ones it once held; the compensation term carries that loss.
//! It still has a limit (dynamic ranges beyond about 10³⁰), so the sum also tracks its own error bound.

#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CompensatedSum {
    sum: f64,
    compensation: f64,
    /// Σ|x| and the number of terms, for the error bound.
    magnitude: f64,
    terms: u64,
}

/// Unit roundoff of f64.
const U: f64 = f64::EPSILON / 2.0;

impl CompensatedSum {
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        // Neumaier (1974): recover the low-order bits of whichever operand was smaller.
        if self.sum.abs() >= x.abs() {
            self.compensation += (self.sum - t) + x;
        } else {
            self.compensation += (x - t) + self.sum;
        }
        self.sum = t;
    }

    /// Records that `terms` values of total magnitude Σ|x| = `magnitude` were added, for the error bound
    /// (kept out of `add`, which is the hot loop).
    #[inline]
    pub fn note(&mut self, magnitude: f64, terms: u64) {
        self.magnitude += magnitude;
        self.terms += terms;
    }

    /// Whether `value()` is within `relative` of the exact sum, by the bound `2u|S| + 4n u² Σ|x|` of compensated
    /// summation (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., §4.3).
    pub fn is_accurate_to(&self, relative: f64) -> bool {
        let value = self.value().abs();
        2.0 * U * value + 4.0 * self.terms as f64 * U * U * self.magnitude <= relative * value
            || self.magnitude == 0.0
    }

    #[inline]
    pub fn value(&self) -> f64 {
        self.sum + self.compensation
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_small_values_after_large_ones_leave() {
        let mut s = CompensatedSum::default();
        s.add(1e16);
        s.add(1.0);
        s.add(-1e16);
        s.note(2e16 + 1.0, 3);
        assert_eq!(s.value(), 1.0);
        let plain = 1e16 + 1.0 - 1e16;
        assert_ne!(plain, 1.0, "the case must defeat plain summation");
        assert!(s.is_accurate_to(1e-12));
    }

    #[test]
    fn knows_when_the_dynamic_range_is_too_large() {
        let mut s = CompensatedSum::default();
        for x in [1e180, 1.0, -1e180] {
            s.add(x);
            s.note(x.abs(), 1);
        }
        assert!(
            !s.is_accurate_to(1e-12),
            "1e180 against 1 is beyond what compensation can promise"
        );
        assert!(CompensatedSum::default().is_accurate_to(1e-12));
    }
}
