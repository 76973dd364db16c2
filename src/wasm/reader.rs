//! Reading recordings: the streaming reader, input kinds to rates, and what the preview unwraps.

use super::*;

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
        report_object(self.inner.report())
    }
}

/// A report as `Reader.report()` returns it.
pub(super) fn report_object(r: &ingest::ReadReport) -> JsValue {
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
    if let Some(topics) = &r.topics {
        entries.push(("topics", topics_array(topics)));
    }
    let units: js_sys::Array = (r.channel_units.iter())
        .map(|u| u.map_or(JsValue::NULL, |u| u.name().into()))
        .collect();
    let kinds: js_sys::Array = (r.channel_units.iter())
        .map(|u| u.map_or(JsValue::NULL, |u| u.kind().name().into()))
        .collect();
    entries.push(("channelUnits", units.into()));
    entries.push(("kinds", kinds.into()));
    object(entries)
}

/// Topics as `{ topic, type, messages }` objects.
fn topics_array(topics: &[ingest::Topic]) -> JsValue {
    topics
        .iter()
        .map(|t| {
            object(vec![
                ("topic", t.topic.as_str().into()),
                ("type", t.message_type.as_str().into()),
                ("messages", JsValue::from(t.messages as f64)),
            ])
        })
        .collect::<js_sys::Array>()
        .into()
}

/// The topics of a ROS 1 bag (from its index) or an MCAP file (from its summary), read from the file's two ends:
/// `head` its first bytes (4 KiB suffice), `tail` its last bytes (the last 4 MiB suit any recording) from byte
/// `tailStart`. `{ topic, type, messages }[]`; the page offers the sensor_msgs/Imu ones.
#[wasm_bindgen(js_name = recordingTopics, unchecked_return_type = "RecordingTopic[]")]
pub fn recording_topics(
    head: &[u8],
    tail: &[u8],
    #[wasm_bindgen(js_name = tailStart)] tail_start: f64,
) -> Result<JsValue, JsError> {
    ingest::recording_topics(head, tail, tail_start as u64)
        .map(|t| topics_array(&t))
        .map_err(error)
}

/// The unit each header name suggests (`_dps` °/s, `_g` g, `angular_velocity` rad/s, `linear_acceleration` m/s²,
/// `temp` degC, …), null where a name says nothing: the page's guess, which the user may change.
#[wasm_bindgen(js_name = guessUnits, unchecked_return_type = "(ChannelUnitName | null)[]")]
pub fn guess_units(names: Vec<String>) -> JsValue {
    names
        .iter()
        .map(|n| stats::units::guess_from_name(n).map_or(JsValue::NULL, |u| u.name().into()))
        .collect::<js_sys::Array>()
        .into()
}
