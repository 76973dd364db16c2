# README command 1: `make demo`   README command 2: `make test`
SHELL := /bin/bash
# Tools installed by scripts/setup.sh: cargo's bin for wasm-bindgen and wasm-pack, npm's for wasm-opt (binaryen).
export PATH := $(CURDIR)/node_modules/.bin:$(HOME)/.cargo/bin:$(PATH)

# The page's engine: the crate for wasm32, its no-modules glue, and wasm-opt (scripts/wasm-opt.mjs, which the
# package's builds share).
WASM := target/wasm32-unknown-unknown/release/davar.wasm

.PHONY: setup setup-demo setup-package dist npm demo test test-native test-wasm test-e2e bench

# Every tool of the tests (the three browser engines); the demo needs only Chromium of them.
setup:
	bash scripts/setup.sh

setup-demo:
	bash scripts/setup.sh demo

setup-package:
	bash scripts/setup.sh package

dist: setup-demo
	cargo build --release --target wasm32-unknown-unknown --lib
	wasm-bindgen --target no-modules --out-dir pkg/no-modules $(WASM)
	node scripts/wasm-opt.mjs pkg/no-modules/davar_bg.wasm
	node scripts/build-dist.mjs
	node scripts/build-examples.mjs

# The npm package (web, bundler and Node builds, streaming helper, custom element) in pkg/npm, by wasm-pack.
npm: setup-package
	node scripts/build-npm.mjs

demo: dist
	node scripts/demo.mjs

test: setup dist npm
	$(MAKE) --no-print-directory test-native test-wasm test-e2e

test-native:
	cargo test

# The wasm API's own tests (tests/wasm_api.rs); the other test targets are native, and doc tests run natively.
test-wasm:
	wasm-pack test --node -- --test wasm_api

test-e2e:
	node --test --test-reporter=spec tests/e2e/

bench: setup dist npm
	node benches/run.mjs
