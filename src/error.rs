//! Errors for impossible options: they always name the option and say why.

use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub struct OptionError {
    /// The option's name as the JS API spells it (`tau0`, `window`, `minCoverage`, …).
    pub option: &'static str,
    pub reason: String,
}

impl OptionError {
    pub fn new(option: &'static str, reason: impl Into<String>) -> Self {
        Self {
            option,
            reason: reason.into(),
        }
    }
}

impl fmt::Display for OptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "option `{}`: {}", self.option, self.reason)
    }
}

impl std::error::Error for OptionError {}
