# syngrasp: make serve (build the page and serve it), make test (the whole gate).
# Each target installs what it is missing first (scripts/setup.sh; about 1 s when warm).

PORT ?= 8000
export PORT

.PHONY: help setup web serve test e2e bench

help:
	@echo "make serve   set up, build the wasm page and serve www/ on http://127.0.0.1:$(PORT)/ (PORT=...)"
	@echo "make web     set up and build the wasm page into www/pkg"
	@echo "make test    set up, then fmt, clippy, native tests, wasm build, browser tests, e2e page test"
	@echo "make e2e     set up, build the page and run only the end-to-end page test"
	@echo "make bench   engine benchmarks natively and in wasm under Node (JSON in target/bench/)"
	@echo "make setup   install what is missing (wasm target, wasm-bindgen-cli, chromium, npm packages)"

setup:
	@bash scripts/setup.sh

web: setup
	@bash scripts/build-web.sh

serve: web
	@bash scripts/serve.sh

test: setup
	@bash scripts/test.sh

e2e: web
	@bash scripts/e2e.sh

bench: setup
	@bash scripts/bench.sh
