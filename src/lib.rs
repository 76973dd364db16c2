//! davar — dynamic Allan variance (Wang et al., Sensors 2016, 16(12):2078, "improved fast DAVAR").
//!
//! Module map (data flows one way: file → reader → engine → results → plots/exports):
//! - [`ingest`]   byte chunks in, rate samples out (`NaN` marks a missing or unreadable sample)
//! - [`stats`]    τ grids, overlapping Allan variance, confidence intervals, DAVAR (classical and fast)
//! - [`simulate`] seeded noise generator for tests, benchmarks and the bundled example
//! - [`analysis`] one recording from bytes to every result the page shows (reader and engines per channel)
//! - [`plot`]     drawing generic over plotters' `DrawingBackend`
//! - `wasm`       wasm-bindgen bindings only (compiled for wasm32): convert, call, convert back

pub mod analysis;
pub mod error;
pub mod ingest;
pub mod plot;
pub mod simulate;
pub mod stats;

#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::OptionError;
