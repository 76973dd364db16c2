//! τ grids (DESIGN §1): averaging factors m, clipped to the allowed range `1..=max_m`.

use crate::OptionError;

#[derive(Debug, Clone, PartialEq)]
pub enum TauGrid {
    /// m = 1, 2, 4, 8, …
    Octave,
    /// m = 1, 2, 4 × 10^k, as Stable32 and AllanTools' "decade".
    Decade,
    /// every m.
    All,
    /// an explicit list of m, sorted and de-duplicated.
    Explicit(Vec<u32>),
}

impl TauGrid {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        match name {
            "octave" => Ok(Self::Octave),
            "decade" => Ok(Self::Decade),
            "all" => Ok(Self::All),
            other => Err(OptionError::new(
                "taus",
                format!("unknown grid \"{other}\"; expected \"octave\", \"decade\", \"all\" or a list of m"),
            )),
        }
    }

    /// The grid's m values in `1..=max_m`, ascending. Errors when none is left.
    pub fn resolve(&self, max_m: u32) -> Result<Vec<u32>, OptionError> {
        let m: Vec<u32> = match self {
            Self::Octave => successive(1u64, |m| m * 2, max_m),
            // 1, 2, 4, 10, 20, 40, …: after a leading 1 or 2 comes ×2, after a 4 comes ×2.5.
            Self::Decade => successive(
                1u64,
                |m| {
                    if leading_digit(m) == 4 {
                        m * 5 / 2
                    } else {
                        m * 2
                    }
                },
                max_m,
            ),
            Self::All => (1..=max_m).collect(),
            Self::Explicit(list) => {
                if let Some(&bad) = list.iter().find(|&&m| m == 0) {
                    return Err(OptionError::new(
                        "taus",
                        format!("m must be a positive integer (got {bad})"),
                    ));
                }
                let mut m: Vec<u32> = list.iter().copied().filter(|&m| m <= max_m).collect();
                m.sort_unstable();
                m.dedup();
                m
            }
        };
        if m.is_empty() {
            return Err(OptionError::new(
                "taus",
                if max_m == 0 {
                    "the data are too short for any τ (need at least 4 samples)".to_string()
                } else {
                    format!("no m of the grid lies in the allowed range 1..={max_m}")
                },
            ));
        }
        Ok(m)
    }
}

fn leading_digit(mut m: u64) -> u64 {
    while m >= 10 {
        m /= 10;
    }
    m
}

fn successive(first: u64, next: impl Fn(u64) -> u64, max_m: u32) -> Vec<u32> {
    let mut out = Vec::new();
    let mut m = first;
    while m <= max_m as u64 {
        out.push(m as u32);
        m = next(m);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octave_and_decade_grids() {
        assert_eq!(
            TauGrid::Octave.resolve(100).unwrap(),
            vec![1, 2, 4, 8, 16, 32, 64]
        );
        assert_eq!(
            TauGrid::Decade.resolve(450).unwrap(),
            vec![1, 2, 4, 10, 20, 40, 100, 200, 400]
        );
        assert_eq!(TauGrid::All.resolve(3).unwrap(), vec![1, 2, 3]);
    }

    #[test]
    fn explicit_lists_are_clipped_sorted_and_deduplicated() {
        assert_eq!(
            TauGrid::Explicit(vec![50, 3, 3, 1, 9999])
                .resolve(100)
                .unwrap(),
            vec![1, 3, 50]
        );
        assert!(TauGrid::Explicit(vec![0, 1])
            .resolve(10)
            .unwrap_err()
            .reason
            .contains("positive"));
        assert!(TauGrid::Explicit(vec![500]).resolve(10).is_err());
    }

    #[test]
    fn unknown_names_and_empty_ranges_are_errors() {
        let e = TauGrid::from_name("weekly").unwrap_err();
        assert_eq!(e.option, "taus");
        assert!(TauGrid::Octave
            .resolve(0)
            .unwrap_err()
            .reason
            .contains("too short"));
    }
}
