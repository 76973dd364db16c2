// What the page's scripts find on the page besides each other: the no-modules wasm glue and the build's bundle.
declare const wasm_bindgen: any;
declare const DAVAR_WASM_BASE64: string;
declare const DAVAR_WORKER_SOURCE: string;
