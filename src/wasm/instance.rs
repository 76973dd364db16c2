//! The module instance: its panic hook and last panic, and the memory it holds.

use super::*;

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

/// Bytes of linear memory this module holds now (for the page's memory readout).
#[wasm_bindgen(js_name = wasmMemoryBytes)]
pub fn wasm_memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size(0) * 65536) as f64
}

/// The product's version, for reports.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").into()
}

/// An incremental SHA-256 (FIPS 180-4), for a recording's identity in a report: fed its bytes a piece at a time.
#[wasm_bindgen]
pub struct Sha256 {
    inner: sha2::Sha256,
}

#[wasm_bindgen]
impl Sha256 {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Sha256 {
        use sha2::Digest;
        Sha256 {
            inner: sha2::Sha256::new(),
        }
    }

    pub fn update(&mut self, bytes: &[u8]) {
        use sha2::Digest;
        self.inner.update(bytes);
    }

    /// The digest of everything fed so far, as 64 hex digits.
    pub fn hex(&self) -> String {
        use sha2::Digest;
        self.inner
            .clone()
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }
}

impl Default for Sha256 {
    fn default() -> Self {
        Self::new()
    }
}
