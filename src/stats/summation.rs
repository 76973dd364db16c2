//! Compensated summation (Neumaier's variant of Kahan's algorithm), used for every long running sum.
//!
//! A plain running sum that has terms added and removed hundreds of millions of times loses the small
//! window's value in the rounding of the large ones it once held; the compensation term carries that loss.

#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CompensatedSum {
    sum: f64,
    compensation: f64,
}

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
        assert_eq!(s.value(), 1.0);
        let plain = 1e16 + 1.0 - 1e16;
        assert_ne!(plain, 1.0, "the case must defeat plain summation");
    }
}
