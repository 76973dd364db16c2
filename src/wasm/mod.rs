//! wasm-bindgen bindings (shared/DESIGN.md §2): convert JS values, call the engine, convert back.

mod allan;
mod analysis;
mod canvas;
mod davar;
mod fit;
mod instance;
mod options;
mod plots;
mod reader;
mod simulate;

// The bindings are one flat module to JS (and to the wasm tests), whatever file they are in.
pub use allan::*;
pub use analysis::*;
pub use davar::*;
pub use fit::*;
pub use instance::*;
pub use plots::*;
pub use reader::*;
pub use simulate::*;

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

/// `obj[key]`, undefined where it has none.
fn field(obj: &JsValue, key: &str) -> JsValue {
    Reflect::get(obj, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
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
