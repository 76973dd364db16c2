//! wasm-bindgen bindings (shared/DESIGN.md §2): convert JS values, call the engine, convert back.

mod canvas;
mod options;

use js_sys::{Float64Array, Object, Reflect, Uint32Array};
use plotters::prelude::IntoDrawingArea;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

use crate::ingest;
use crate::plot::{self, AdevCurve, AdevPlot, CoefficientTraces, FitLine, Heatmap};
use crate::stats::{self, AllanResult, DavarWindows};

#[wasm_bindgen(typescript_custom_section)]
const API_TYPES: &str = include_str!("api.d.ts");

fn error(message: impl std::fmt::Display) -> JsError {
    JsError::new(&message.to_string())
}

/// A plain object from (key, value) pairs.
fn object(entries: Vec<(&str, JsValue)>) -> JsValue {
    let obj = Object::new();
    for (key, value) in entries {
        Reflect::set(&obj, &JsValue::from_str(key), &value)
            .expect("setting a key on a fresh object");
    }
    obj.into()
}

fn f64s(v: &[f64]) -> JsValue {
    Float64Array::from(v).into()
}

fn u32s(v: &[u32]) -> JsValue {
    Uint32Array::from(v).into()
}

fn allan_result(r: &AllanResult) -> JsValue {
    object(vec![
        ("m", u32s(&r.m)),
        ("tau", f64s(&r.tau)),
        ("avar", f64s(&r.avar)),
        ("adev", f64s(&r.adev)),
        ("terms", u32s(&r.terms)),
        ("edf", f64s(&r.edf)),
        ("adevLo", f64s(&r.adev_lo)),
        ("adevHi", f64s(&r.adev_hi)),
        ("alpha", js_sys::Int32Array::from(&r.alpha[..]).into()),
    ])
}

fn davar_windows(w: &DavarWindows) -> JsValue {
    object(vec![
        ("count", JsValue::from(w.count() as u32)),
        ("k", u32s(&w.k)),
        ("tCentre", f64s(&w.t_centre)),
        ("avar", f64s(&w.avar)),
        ("termsValid", u32s(&w.terms_valid)),
    ])
}

thread_local! {
    /// The message of the last Rust panic: wasm32 aborts on panic (a JS `RuntimeError: unreachable`), so the
    /// hook keeps the message for `lastPanic()`.
    static LAST_PANIC: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

#[wasm_bindgen(start)]
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let message = format!("internal error in the davar engine: {info}");
        web_sys::console::error_1(&JsValue::from_str(&message));
        LAST_PANIC.with(|last| *last.borrow_mut() = message);
    }));
}

/// The last panic's message ("" if none). After a panic this module instance must be discarded.
#[wasm_bindgen(js_name = lastPanic)]
pub fn last_panic() -> String {
    LAST_PANIC.with(|last| last.borrow().clone())
}

/// Panics on purpose, so that embedders and the page's tests can exercise the panic path.
#[wasm_bindgen(js_name = debugPanic)]
pub fn debug_panic() {
    panic!("debugPanic() was called");
}

/// A simulated gyro's rate record with IEEE-952 terms Q, N, B, K, R (in the fit's units for the rate's unit).
#[wasm_bindgen(js_name = simulateGyro)]
pub fn simulate_gyro(
    #[wasm_bindgen(unchecked_param_type = "GyroOptions")] opts: JsValue,
) -> Result<Vec<f64>, JsError> {
    let (samples, tau0, terms, seed) = options::gyro_options(opts).map_err(error)?;
    Ok(crate::simulate::gyro(samples, tau0, terms, seed))
}

/// One of the three signals of Wang et al. (2016), in °/h at τ0 = 0.01 s: "x1" (white noise σ = 1, 6000
/// samples), "x2" (σ growing linearly from 1 to 10, 600,000 samples) or "x3" (σ = 1, 60,000 samples, lost at
/// 200–220 s and 400–500 s as NaN).
#[wasm_bindgen(js_name = paperSignal)]
pub fn paper_signal(
    #[wasm_bindgen(unchecked_param_type = "\"x1\" | \"x2\" | \"x3\"")] name: &str,
    seed: u32,
) -> Result<Vec<f64>, JsError> {
    crate::simulate::paper_signal(name, seed as u64)
        .map(|(_, rate)| rate)
        .ok_or_else(|| {
            error(format!(
                "paperSignal: unknown signal \"{name}\"; expected x1, x2 or x3"
            ))
        })
}

/// The bundled FOG example recording (CSV bytes, about 18 MB): see `simulate::fog_example_csv`.
#[wasm_bindgen(js_name = fogExample)]
pub fn fog_example(seed: u32) -> Vec<u8> {
    crate::simulate::fog_example_csv(seed as u64)
}

/// Bytes of linear memory this module holds now (for the page's memory readout).
#[wasm_bindgen(js_name = wasmMemoryBytes)]
pub fn wasm_memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size(0) * 65536) as f64
}

/// Overlapping Allan variance of a whole record.
#[wasm_bindgen(unchecked_return_type = "AllanResult")]
pub fn allan(
    rate: &[f64],
    #[wasm_bindgen(unchecked_param_type = "AllanOptions")] opts: JsValue,
) -> Result<JsValue, JsError> {
    let opts = options::allan_options(opts).map_err(error)?;
    stats::allan(rate, &opts)
        .map(|r| allan_result(&r))
        .map_err(error)
}

/// One estimator of the Stable32 / NIST SP 1065 family of a whole record (shared/DESIGN.md §2b).
#[wasm_bindgen(unchecked_return_type = "StabilityResult")]
pub fn stability(
    data: &[f64],
    #[wasm_bindgen(unchecked_param_type = "StabilityOptions")] opts: JsValue,
) -> Result<JsValue, JsError> {
    let opts = options::stability_options(opts).map_err(error)?;
    let r = stats::stability(data, &opts).map_err(error)?;
    let terms: Vec<u32> = r
        .terms
        .iter()
        .map(|&t| t.min(u32::MAX as u64) as u32)
        .collect();
    Ok(object(vec![
        ("m", u32s(&r.m)),
        ("tau", f64s(&r.tau)),
        ("dev", f64s(&r.dev)),
        ("terms", u32s(&terms)),
        ("edf", f64s(&r.edf)),
        ("devLo", f64s(&r.dev_lo)),
        ("devHi", f64s(&r.dev_hi)),
        ("alpha", js_sys::Int32Array::from(&r.alpha[..]).into()),
    ]))
}

/// IEEE-952 noise terms fitted to an AVAR curve (shared/DESIGN.md §2).
#[wasm_bindgen(js_name = fitNoise, unchecked_return_type = "NoiseFit")]
pub fn fit_noise(
    tau: &[f64],
    avar: &[f64],
    #[wasm_bindgen(unchecked_optional_param_type = "FitOptions")] opts: JsValue,
) -> Result<JsValue, JsError> {
    let o = options::fit_options(opts).map_err(error)?;
    let settings = stats::noise_fit::FitSettings {
        enabled: o.terms,
        tau_range: o.tau_range,
        find_span: true,
    };
    let fit = stats::noise_fit::fit_noise(tau, avar, o.edf.as_deref(), settings).map_err(error)?;
    let per_term = |values: [f64; 5]| {
        object(
            stats::noise_fit::TERMS
                .iter()
                .zip(values)
                .map(|(&name, v)| (name, JsValue::from(v)))
                .collect(),
        )
    };
    let mut entries: Vec<(&str, JsValue)> = stats::noise_fit::TERMS
        .iter()
        .zip(fit.coefficients)
        .map(|(&name, v)| (name, JsValue::from(v)))
        .collect();
    entries.push(("err", per_term(fit.errors)));
    entries.push(("fitted", f64s(&fit.fitted)));
    entries.push(("tauLo", fit.tau_lo.into()));
    entries.push(("tauHi", fit.tau_hi.into()));
    entries.push(("reducedChi2", fit.reduced_chi2.into()));
    entries.push(("worstDeviation", fit.worst_deviation.into()));
    Ok(object(entries))
}

/// The noise fit of every DAVAR window (`avar`, `termsValid` row-major `[window][tau]` as `Davar.take()` gives
/// them): `{ coefficients, errors }`, rows of Q, N, B, K, R per window (NaN where a window determines none).
#[wasm_bindgen(js_name = fitWindows, unchecked_return_type = "WindowFits")]
pub fn fit_windows(
    tau: &[f64],
    m: &[u32],
    avar: &[f64],
    #[wasm_bindgen(js_name = termsValid)] terms_valid: &[u32],
    #[wasm_bindgen(unchecked_optional_param_type = "FitOptions")] opts: JsValue,
) -> Result<JsValue, JsError> {
    if m.len() != tau.len()
        || avar.len() != terms_valid.len()
        || (!tau.is_empty() && avar.len() % tau.len() != 0)
    {
        return Err(error(
            "fitWindows: m must match tau, and avar and termsValid hold whole rows of tau.length",
        ));
    }
    let o = options::fit_options(opts).map_err(error)?;
    let c = stats::coefficients::fit_windows(tau, m, avar, terms_valid, o.terms);
    Ok(object(vec![
        ("coefficients", f64s(&c.coefficients)),
        ("errors", f64s(&c.errors)),
    ]))
}

/// The noise fit of a DAVAR's windows as they stream, batch by batch: made once for the grid (`tau`, `m`) and
/// the window length, so that the correlation between τ is computed once and the fits never depend on how the
/// windows were batched.
#[wasm_bindgen]
pub struct WindowFitter {
    inner: stats::coefficients::WindowFitter,
}

#[wasm_bindgen]
impl WindowFitter {
    #[wasm_bindgen(constructor)]
    pub fn new(tau: &[f64], m: &[u32], window: u32) -> Result<WindowFitter, JsError> {
        if m.len() != tau.len() || m.iter().any(|&m| 2 * m as u64 > window as u64) {
            return Err(error(
                "WindowFitter: m must match tau, and every m be at most half the window",
            ));
        }
        let terms: Vec<u64> = m
            .iter()
            .map(|&m| window as u64 - 2 * m as u64 + 1)
            .collect();
        Ok(WindowFitter {
            inner: stats::coefficients::WindowFitter::new(tau, m, &terms, [true; 5]),
        })
    }

    /// `{ coefficients, errors }` of these windows (`avar`, `termsValid` row-major `[window][tau]`).
    #[wasm_bindgen(unchecked_return_type = "WindowFits")]
    pub fn fit(
        &self,
        avar: &[f64],
        #[wasm_bindgen(js_name = termsValid)] terms_valid: &[u32],
    ) -> Result<JsValue, JsError> {
        if avar.len() != terms_valid.len() {
            return Err(error(
                "WindowFitter.fit: avar and termsValid must have the same length",
            ));
        }
        let c = self.inner.fit_rows(avar, terms_valid);
        Ok(object(vec![
            ("coefficients", f64s(&c.coefficients)),
            ("errors", f64s(&c.errors)),
        ]))
    }
}

fn events_object(events: &[stats::events::Event]) -> JsValue {
    let kinds: js_sys::Array = events
        .iter()
        .map(|e| JsValue::from_str(e.kind.name()))
        .collect();
    object(vec![
        (
            "start",
            f64s(&events.iter().map(|e| e.start).collect::<Vec<_>>()),
        ),
        (
            "end",
            f64s(&events.iter().map(|e| e.end).collect::<Vec<_>>()),
        ),
        ("kind", kinds.into()),
        (
            "strength",
            f64s(&events.iter().map(|e| e.strength).collect::<Vec<_>>()),
        ),
    ])
}

/// Variance and drift episodes in DAVAR windows of length `window` (`avar`, `termsValid` row-major
/// `[window][tau]`): `{ start, end, kind, strength }`, sorted by start (see `stats::events`).
#[wasm_bindgen(js_name = findEvents, unchecked_return_type = "Events")]
pub fn find_events(
    #[wasm_bindgen(js_name = tCentre)] t_centre: &[f64],
    m: &[u32],
    avar: &[f64],
    #[wasm_bindgen(js_name = termsValid)] terms_valid: &[u32],
    window: usize,
) -> Result<JsValue, JsError> {
    let taus = m.len();
    if taus == 0 || avar.len() != t_centre.len() * taus || terms_valid.len() != avar.len() {
        return Err(error(
            "findEvents: avar and termsValid must hold tCentre.length × m.length values",
        ));
    }
    let events = stats::events::find_events(t_centre, m, avar, terms_valid, window);
    Ok(events_object(&events))
}

/// Exact runs of missing samples in a stream.
#[wasm_bindgen(js_name = GapFinder)]
#[derive(Default)]
pub struct GapFinderJs {
    inner: stats::events::GapFinder,
}

#[wasm_bindgen(js_class = GapFinder)]
impl GapFinderJs {
    #[wasm_bindgen(constructor)]
    pub fn new() -> GapFinderJs {
        Self::default()
    }

    pub fn push(&mut self, rate: &[f64]) {
        self.inner.push(rate);
    }

    /// Lost-data events so far, in seconds at `tau0`: `{ start, end, kind, strength }` (strength = samples).
    #[wasm_bindgen(unchecked_return_type = "Events")]
    pub fn events(&self, tau0: f64) -> JsValue {
        events_object(&self.inner.events(tau0))
    }
}

/// Confidence surfaces of DAVAR windows (`avar`, `termsValid` row-major `[window][tau]`):
/// `{ edf, adevLo, adevHi }` of the same shape, at `confidence` (default 68.3 %).
#[wasm_bindgen(js_name = davarIntervals, unchecked_return_type = "DavarIntervals")]
pub fn davar_intervals(
    m: &[u32],
    avar: &[f64],
    #[wasm_bindgen(js_name = termsValid)] terms_valid: &[u32],
    confidence: Option<f64>,
) -> Result<JsValue, JsError> {
    if m.is_empty() || avar.len() != terms_valid.len() || avar.len() % m.len() != 0 {
        return Err(error(
            "davarIntervals: avar and termsValid must hold whole rows of m.length values",
        ));
    }
    let confidence = confidence.unwrap_or(stats::edf::CONFIDENCE);
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(error(format!(
            "option `confidence`: must be a probability between 0 and 1 (got {confidence})"
        )));
    }
    let (edf, lo, hi) = stats::edf::davar_intervals(m, avar, terms_valid, confidence);
    Ok(object(vec![
        ("edf", f64s(&edf)),
        ("adevLo", f64s(&lo)),
        ("adevHi", f64s(&hi)),
    ]))
}

/// The datasheet readings off an ADEV curve: `{ arw, biasInstability, biasTau }` (see `readings::line_readings`)
/// and each term's IEEE-952 Annex C graphical reading, `Q`…`R`: `{ value, tau, slope, reason }` (reason null
/// where read; `edf`, when given, leaves out the points too uncertain to read).
#[wasm_bindgen(js_name = lineReadings, unchecked_return_type = "LineReadings")]
pub fn line_readings(tau: &[f64], adev: &[f64], edf: Option<Vec<f64>>) -> Result<JsValue, JsError> {
    if tau.len() != adev.len() || edf.as_ref().is_some_and(|e| e.len() != tau.len()) {
        return Err(error(
            "lineReadings: tau and adev (and edf) must have the same length",
        ));
    }
    let r = stats::readings::line_readings(tau, adev);
    let graphical = stats::readings::annex_c_readings(tau, adev, edf.as_deref());
    let mut entries = vec![
        ("arw", r.arw.into()),
        ("biasInstability", r.bias_instability.into()),
        ("biasTau", r.bias_tau.into()),
    ];
    for (name, reading) in stats::noise_fit::TERMS.iter().zip(graphical) {
        entries.push((
            name,
            object(vec![
                ("value", reading.value.into()),
                ("tau", reading.tau.into()),
                ("slope", reading.slope.into()),
                ("reason", reading.reason.map_or(JsValue::NULL, |r| r.into())),
            ]),
        ));
    }
    Ok(object(entries))
}

/// Q…R fitted to a rate in `unit` (default "deg/h"; τ in s) in datasheet units: Q in arcsec and µrad, N in
/// °/√h, B in °/h, K in °/h/√h, R in °/h².
#[wasm_bindgen(js_name = gyroUnits, unchecked_return_type = "GyroUnits")]
pub fn gyro_units(
    q: f64,
    n: f64,
    b: f64,
    k: f64,
    r: f64,
    unit: Option<String>,
) -> Result<JsValue, JsError> {
    let unit = unit
        .map_or(Ok(stats::units::RateUnit::DegPerHour), |u| {
            stats::units::RateUnit::from_name(&u)
        })
        .map_err(error)?;
    let u = stats::units::gyro_units([q, n, b, k, r], unit);
    Ok(object(vec![
        ("Q_arcsec", u.q_arcsec.into()),
        ("Q_urad", u.q_microrad.into()),
        ("N_deg_per_sqrt_h", u.n_deg_per_sqrt_h.into()),
        ("B_deg_per_h", u.b_deg_per_h.into()),
        ("K_deg_per_h_per_sqrt_h", u.k_deg_per_h_per_sqrt_h.into()),
        ("R_deg_per_h2", u.r_deg_per_h2.into()),
    ]))
}

/// The first plain bytes (at most `limit`) of a file's first bytes, unwrapped from gzip or zip (the `entry`, or
/// the first file), for a preview of what the reader will read.
#[wasm_bindgen(js_name = plainHead)]
pub fn plain_head(head: &[u8], entry: Option<String>, limit: usize) -> Vec<u8> {
    ingest::plain_head(head, entry, limit)
}

/// The file entries of a zip, read from its central directory: `tail` is the file's last bytes (enough to hold
/// the directory; the last 4 MiB suit any recording archive) and `tailStart` the byte they start at.
#[wasm_bindgen(js_name = zipEntries)]
pub fn zip_entries(
    tail: &[u8],
    #[wasm_bindgen(js_name = tailStart)] tail_start: f64,
) -> Result<Vec<String>, JsError> {
    ingest::zip_entries(tail, tail_start as u64).map_err(error)
}

/// A rate unit by name ("none": dimensionless); absent means °/h.
fn display_unit(
    what: &str,
    unit: Option<String>,
) -> Result<Option<stats::units::RateUnit>, JsError> {
    unit.map_or(Ok(Some(stats::units::RateUnit::DegPerHour)), |u| {
        stats::units::display_unit(&u).map_err(|e| error(format!("{what}: {e}")))
    })
}

/// Q…R fitted to a rate in `unit` as a datasheet prints them, with their units: gyroUnits' for a rate unit, the
/// fit's own (s, √s, 1, 1/√s, 1/s) for "none" (fractional frequency).
#[wasm_bindgen(js_name = datasheetTerms, unchecked_return_type = "DatasheetTerms")]
pub fn datasheet_terms(
    q: f64,
    n: f64,
    b: f64,
    k: f64,
    r: f64,
    unit: Option<String>,
) -> Result<JsValue, JsError> {
    let unit = display_unit("datasheetTerms", unit)?;
    let values = stats::units::datasheet_values([q, n, b, k, r], unit);
    let units = js_sys::Array::new();
    for label in stats::units::datasheet_labels(unit) {
        units.push(&label.into());
    }
    Ok(object(vec![
        ("values", f64s(&values)),
        ("units", units.into()),
        (
            "rateUnit",
            unit.map_or("dimensionless", |u| u.label()).into(),
        ),
    ]))
}

/// Samples of one input kind ("rate", "angle", "increment", "frequency", "phase") to rate samples, chunk by
/// chunk: the same rates for any chunking.
#[wasm_bindgen]
pub struct RateConverter {
    inner: stats::input::ToRate,
}

#[wasm_bindgen]
impl RateConverter {
    #[wasm_bindgen(constructor)]
    pub fn new(input: &str, tau0: f64) -> Result<RateConverter, JsError> {
        let kind = stats::InputKind::from_name(input).map_err(|e| error(e.to_string()))?;
        if !(tau0.is_finite() && tau0 > 0.0) {
            return Err(error(format!(
                "option `tau0`: must be a positive number of seconds (got {tau0})"
            )));
        }
        Ok(RateConverter {
            inner: stats::input::ToRate::new(kind, tau0),
        })
    }

    /// The rates these samples complete (an angle record gives one fewer than it has samples, overall).
    pub fn push(&mut self, samples: &[f64]) -> Vec<f64> {
        self.inner.convert(samples).into_owned()
    }
}

/// Streaming dynamic Allan variance.
#[wasm_bindgen(js_name = Davar)]
pub struct DavarJs {
    inner: stats::Davar,
}

#[wasm_bindgen(js_class = Davar)]
impl DavarJs {
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "DavarOptions")] opts: JsValue,
    ) -> Result<DavarJs, JsError> {
        let cfg = options::davar_config(opts).map_err(error)?;
        Ok(Self {
            inner: stats::Davar::new(&cfg).map_err(error)?,
        })
    }

    #[wasm_bindgen(getter)]
    pub fn m(&self) -> Vec<u32> {
        self.inner.m().to_vec()
    }

    #[wasm_bindgen(getter)]
    pub fn tau(&self) -> Vec<f64> {
        self.inner.tau()
    }

    /// Feeds samples; returns the number of windows completed so far.
    pub fn push(&mut self, rate: &[f64]) -> Result<f64, JsError> {
        self.inner.push(rate).map(|n| n as f64).map_err(error)
    }

    /// Windows completed since the last `take` (progressive drawing).
    #[wasm_bindgen(unchecked_return_type = "DavarWindows")]
    pub fn take(&mut self) -> JsValue {
        davar_windows(&self.inner.take())
    }

    /// The remaining windows; the object may then be freed.
    #[wasm_bindgen(unchecked_return_type = "DavarWindows")]
    pub fn finish(&mut self) -> JsValue {
        davar_windows(&self.inner.finish())
    }
}

/// The whole record's Allan variance, accumulated while it streams (state bounded by `maxM`).
#[wasm_bindgen(js_name = AllanStream)]
pub struct AllanStreamJs {
    inner: stats::AllanStream,
}

#[wasm_bindgen(js_class = AllanStream)]
impl AllanStreamJs {
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "AllanStreamOptions")] opts: JsValue,
    ) -> Result<AllanStreamJs, JsError> {
        let o = options::allan_stream_options(opts).map_err(error)?;
        let inner = stats::AllanStream::of(
            o.estimator,
            o.tau0,
            &o.taus,
            o.gaps,
            o.min_coverage,
            o.max_m,
        )
        .map_err(error)?;
        Ok(Self { inner })
    }

    pub fn push(&mut self, rate: &[f64]) -> Result<f64, JsError> {
        self.inner.push(rate).map_err(error)?;
        Ok(self.inner.samples() as f64)
    }

    /// Same shape as `allan()`'s result.
    #[wasm_bindgen(unchecked_return_type = "AllanResult")]
    pub fn result(&self) -> JsValue {
        allan_result(&self.inner.result(true))
    }
}

/// Streaming decoder of local recordings, chunk boundaries anywhere.
#[wasm_bindgen(js_name = Reader)]
pub struct ReaderJs {
    inner: ingest::Reader,
}

#[wasm_bindgen(js_class = Reader)]
impl ReaderJs {
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_optional_param_type = "ReaderOptions")] opts: JsValue,
    ) -> Result<ReaderJs, JsError> {
        let o = options::reader_options(opts).map_err(error)?;
        Ok(Self {
            inner: ingest::Reader::new(o).map_err(error)?,
        })
    }

    pub fn push(&mut self, bytes: &[u8]) -> Result<Vec<f64>, JsError> {
        self.inner.push(bytes).map_err(error)
    }

    pub fn finish(&mut self) -> Result<Vec<f64>, JsError> {
        self.inner.finish().map_err(error)
    }

    /// What was read so far: counts, τ0 from timestamps, header names, and findings with their places.
    #[wasm_bindgen(unchecked_return_type = "ReadReport")]
    pub fn report(&self) -> JsValue {
        let r = self.inner.report();
        let warnings: js_sys::Array = r.warnings.iter().map(|w| JsValue::from_str(w)).collect();
        let mut entries = vec![
            ("format", JsValue::from_str(&r.format)),
            ("samples", JsValue::from(r.samples as f64)),
            ("unreadable", JsValue::from(r.unreadable as f64)),
            ("dropouts", JsValue::from(r.dropouts as f64)),
            ("inserted", JsValue::from(r.inserted as f64)),
            ("timeErrors", JsValue::from(r.time_errors as f64)),
            ("warnings", warnings.into()),
            ("moreWarnings", JsValue::from(r.more_warnings as f64)),
        ];
        for (key, value) in [("tau0", r.tau0), ("jitter", r.jitter)] {
            if let Some(v) = value {
                entries.push((key, JsValue::from(v)));
            }
        }
        let strings = |v: &[String]| -> JsValue {
            v.iter()
                .map(|c| JsValue::from_str(c))
                .collect::<js_sys::Array>()
                .into()
        };
        for (key, value) in [
            ("columns", &r.columns),
            ("units", &r.units),
            ("entries", &r.entries),
        ] {
            if let Some(v) = value {
                entries.push((key, strings(v)));
            }
        }
        if let Some(container) = &r.container {
            entries.push(("container", JsValue::from_str(container)));
        }
        object(entries)
    }
}

type CanvasArea = plotters::drawing::DrawingArea<canvas::ScaledCanvas, plotters::coord::Shift>;

/// Runs one of the plot module's drawings on a canvas, in CSS pixels (`draw` also gets the 2-D context and the
/// device pixels per CSS pixel).
fn on_canvas(
    canvas: HtmlCanvasElement,
    what: &str,
    draw: impl FnOnce(&CanvasArea, &web_sys::CanvasRenderingContext2d, f64) -> plot::PlotResult,
) -> Result<(), JsError> {
    let backend = canvas::ScaledCanvas::new(canvas)
        .ok_or_else(|| error(format!("{what}: no 2-D context on the canvas")))?;
    let (context, scale) = (backend.context.clone(), backend.scale);
    draw(&backend.into_drawing_area(), &context, scale).map_err(|e| error(format!("{what}: {e}")))
}

/// Episode bands `(start, end)` from the two arrays the drawing functions take.
fn spans(what: &str, start: &[f64], end: &[f64]) -> Result<Vec<(f64, f64)>, JsError> {
    if start.len() != end.len() {
        return Err(error(format!(
            "{what}: eventStart and eventEnd must have the same length"
        )));
    }
    Ok(start.iter().copied().zip(end.iter().copied()).collect())
}

fn check_grid(what: &str, t_centre: &[f64], tau: &[f64], adev: &[f64]) -> Result<(), JsError> {
    if adev.len() == t_centre.len() * tau.len() {
        Ok(())
    } else {
        Err(error(format!(
            "{what}: adev must hold tCentre.length × tau.length values"
        )))
    }
}

/// Draws the Allan deviation of one or more channels (`curves`: `{ name?, tau, adev, adevLo, adevHi, fit? }`,
/// `fit` as `fitNoise` returns it), `tauRange` ([lo, hi] s, or empty) shaded; returns where the plotting area is
/// on the canvas and the τ and σ it spans, or null while there is nothing to draw.
#[wasm_bindgen(js_name = drawAdev, unchecked_return_type = "AdevFrame | null")]
pub fn draw_adev(
    canvas: HtmlCanvasElement,
    #[wasm_bindgen(unchecked_param_type = "AdevCurveInput[]")] curves: JsValue,
    #[wasm_bindgen(js_name = yLabel)] y_label: &str,
    #[wasm_bindgen(js_name = tauRange)] tau_range: &[f64],
) -> Result<JsValue, JsError> {
    let curves = options::adev_curves(curves).map_err(|e| error(format!("drawAdev: {e}")))?;
    let tau_range = match tau_range {
        [] => None,
        &[lo, hi] => Some((lo, hi)),
        _ => return Err(error("drawAdev: tauRange must be empty or [lo, hi]")),
    };
    let curves: Vec<AdevCurve> = curves
        .iter()
        .map(|c| AdevCurve {
            name: &c.name,
            tau: &c.tau,
            adev: &c.adev,
            adev_lo: &c.adev_lo,
            adev_hi: &c.adev_hi,
            fit: c.fit.as_ref().map(|f| FitLine {
                coefficients: [f.q, f.n, f.b, f.k, f.r],
                tau_lo: f.tau_lo,
                tau_hi: f.tau_hi,
            }),
        })
        .collect();
    let mut frame = None;
    let mut shown_scale = 1.0;
    on_canvas(canvas, "drawAdev", |area, _, scale| {
        shown_scale = scale;
        frame = plot::draw_adev(
            area,
            &AdevPlot {
                curves: &curves,
                y_label,
                tau_range,
            },
        )?;
        Ok(())
    })?;
    Ok(frame.map_or(JsValue::NULL, |f| {
        object(vec![
            ("x", f.x.into()),
            ("y", f.y.into()),
            ("width", f.width.into()),
            ("height", f.height.into()),
            ("tauLo", f.x_range.0.into()),
            ("tauHi", f.x_range.1.into()),
            ("scale", shown_scale.into()),
        ])
    }))
}

/// Draws a DAVAR surface (`adev` row-major `[window][tau]`, described by `quantity`) with event bands
/// `[eventStart, eventEnd]` (s); returns where its plotting area is on the canvas (pixels) and the time and τ it
/// spans, or null while there is nothing to draw.
#[wasm_bindgen(js_name = drawHeatmap, unchecked_return_type = "PlotFrame | null")]
pub fn draw_heatmap(
    canvas: HtmlCanvasElement,
    #[wasm_bindgen(js_name = tCentre)] t_centre: &[f64],
    tau: &[f64],
    adev: &[f64],
    #[wasm_bindgen(js_name = eventStart)] event_start: &[f64],
    #[wasm_bindgen(js_name = eventEnd)] event_end: &[f64],
    quantity: &str,
) -> Result<JsValue, JsError> {
    let events = spans("drawHeatmap", event_start, event_end)?;
    check_grid("drawHeatmap", t_centre, tau, adev)?;
    let mut frame = None;
    let mut shown_scale = 1.0;
    on_canvas(canvas, "drawHeatmap", |area, context, scale| {
        shown_scale = scale;
        // putImageData ignores the context's scale: the cells go in at device pixels.
        let mut put_image =
            |(x, y): (i32, i32), (w, h): (u32, u32), raster: &dyn Fn((u32, u32)) -> Vec<u8>| {
                let device = |v: f64| (v * scale).round();
                let (dw, dh) = (device(w as f64) as u32, device(h as f64) as u32);
                let rgba = raster((dw, dh));
                let image = web_sys::ImageData::new_with_u8_clamped_array_and_sh(
                    wasm_bindgen::Clamped(&rgba),
                    dw,
                    dh,
                )
                .map_err(|e| format!("{e:?}"))?;
                context
                    .put_image_data(&image, device(x as f64), device(y as f64))
                    .map_err(|e| format!("{e:?}"))
            };
        frame = plot::draw_heatmap(
            area,
            &Heatmap {
                t_centre,
                tau,
                adev,
                events: &events,
                quantity,
            },
            &mut put_image,
        )?;
        Ok(())
    })?;
    Ok(frame.map_or(JsValue::NULL, |f| {
        object(vec![
            ("x", f.x.into()),
            ("y", f.y.into()),
            ("width", f.width.into()),
            ("height", f.height.into()),
            ("t0", f.x_range.0.into()),
            ("t1", f.x_range.1.into()),
            ("tauLo", f.y_range.0.into()),
            ("tauHi", f.y_range.1.into()),
            ("scale", shown_scale.into()),
        ])
    }))
}

/// Draws a DAVAR surface in 3-D (`adev` row-major `[window][tau]`), seen from `yaw` and `pitch` (radians).
#[wasm_bindgen(js_name = drawSurface3d)]
pub fn draw_surface_3d(
    canvas: HtmlCanvasElement,
    #[wasm_bindgen(js_name = tCentre)] t_centre: &[f64],
    tau: &[f64],
    adev: &[f64],
    quantity: &str,
    yaw: f64,
    pitch: f64,
) -> Result<(), JsError> {
    check_grid("drawSurface3d", t_centre, tau, adev)?;
    on_canvas(canvas, "drawSurface3d", |area, _, _| {
        plot::draw_surface_3d(
            area,
            &plot::Surface3d {
                t_centre,
                tau,
                adev,
                quantity,
                yaw,
                pitch,
            },
        )
    })
}

/// Draws the IEEE-952 coefficients over time (rows of Q, N, B, K, R per window, as `fitWindows` gives them),
/// with event bands `[eventStart, eventEnd]` (s), in datasheet units for a rate in `unit` (default "deg/h";
/// "none": a dimensionless rate, drawn in the fit's own units).
#[wasm_bindgen(js_name = drawCoefficients)]
pub fn draw_coefficients(
    canvas: HtmlCanvasElement,
    #[wasm_bindgen(js_name = tCentre)] t_centre: &[f64],
    coefficients: &[f64],
    errors: &[f64],
    #[wasm_bindgen(js_name = eventStart)] event_start: &[f64],
    #[wasm_bindgen(js_name = eventEnd)] event_end: &[f64],
    unit: Option<String>,
) -> Result<(), JsError> {
    let events = spans("drawCoefficients", event_start, event_end)?;
    let unit = display_unit("drawCoefficients", unit)?;
    if coefficients.len() != 5 * t_centre.len() || errors.len() != coefficients.len() {
        return Err(error(
            "drawCoefficients: coefficients and errors must hold 5 values per window",
        ));
    }
    on_canvas(canvas, "drawCoefficients", |area, _, _| {
        plot::draw_coefficients(
            area,
            &CoefficientTraces {
                t_centre,
                coefficients,
                errors,
                events: &events,
                unit,
            },
        )
    })
}
