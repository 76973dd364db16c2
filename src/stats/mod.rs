//! Statistics: τ grids, the overlapping Allan variance, confidence intervals and the dynamic Allan variance.

pub mod avar;
pub mod coefficients;
pub mod correlation;
pub mod davar;
pub mod edf;
pub mod events;
pub mod input;
mod integrated;
pub mod masks;
pub mod noise_fit;
pub mod noise_parameters;
mod prefix;
pub mod preprocess;
pub mod readings;
pub mod spectrum;
pub mod stability;
pub mod stream;
mod summation;
pub mod taus;
pub mod temperature;
pub mod units;

pub use avar::{allan, AllanOptions, AllanResult, CiModel, GapPolicy};
pub use davar::{Algorithm, Davar, DavarConfig, DavarEstimator, DavarWindows};
pub use input::InputKind;
pub use stability::{stability, Estimator, StabilityOptions, StabilityResult};
pub use stream::AllanStream;
pub use taus::TauGrid;
