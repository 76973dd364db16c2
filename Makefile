# README command 1: `make demo`   README command 2: `make test`
SHELL := /bin/bash
# Tools installed by scripts/setup.sh: cargo's bin for wasm-pack and wasm-bindgen, npm's for wasm-opt (binaryen).
export PATH := $(CURDIR)/node_modules/.bin:$(HOME)/.cargo/bin:$(PATH)

WASM_PACK_FLAGS := --release --target no-modules --out-dir pkg/no-modules

.PHONY: setup setup-demo dist npm examples demo test test-native test-wasm test-e2e bench

# Every tool of the tests (the three browser engines); the demo needs only Chromium of them.
setup:
	bash scripts/setup.sh

setup-demo:
	bash scripts/setup.sh demo

dist: setup-demo
	wasm-pack build $(WASM_PACK_FLAGS)
	node scripts/build-dist.mjs
	$(MAKE) --no-print-directory examples

# The npm package (web, bundler and Node builds, streaming helper, custom element) in pkg/npm.
npm: setup-demo
	node scripts/build-npm.mjs

examples:
	cargo build --quiet --bin davar-simulate
	mkdir -p dist/examples
	target/debug/davar-simulate x1 1 dist/examples/paper-x1.txt
	target/debug/davar-simulate x3 3 dist/examples/paper-x3-gaps.txt
	target/debug/davar-simulate fog 1 dist/examples/fog-400hz.csv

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
