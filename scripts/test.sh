#!/usr/bin/env bash
# The one gate (make test, .ci/run): formatting, clippy (native and wasm32, warnings
# denied), native tests, the wasm build, the browser tests (wasm-bindgen-test-runner in
# headless Chromium) and the end-to-end page test. Every step runs even when an earlier
# one failed; the summary names the failures and the exit code is non-zero if any.
# Run scripts/setup.sh first (make test does).
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

export CHROMEDRIVER="${CHROMEDRIVER:-$(command -v chromedriver || echo /usr/bin/chromedriver)}"
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"
# A browser test that runs long blocks the page, and the runner's poll of its output then
# times out (20 s by default) on a loaded machine.
export WASM_BINDGEN_TEST_TIMEOUT="${WASM_BINDGEN_TEST_TIMEOUT:-300}"

names=()
results=()
secs=()
step() {
  local name=$1
  shift
  printf '\n=== %s: %s\n' "$name" "$*"
  local t0=$SECONDS
  if "$@"; then results+=(ok); else results+=(FAIL); fi
  names+=("$name")
  secs+=($((SECONDS - t0)))
}

step fmt cargo fmt --check
step js-lint tools/node_modules/.bin/biome ci --colors=off .
step clippy cargo clippy --all-targets -- -D warnings
step clippy-wasm cargo clippy --target "$WASM_TARGET" --all-targets -- -D warnings
step test cargo test
step web bash scripts/build-web.sh
step wasm-test cargo test --target "$WASM_TARGET"
step e2e bash scripts/e2e.sh
step python bash scripts/python.sh

printf '\n=== summary\n'
passed=0
failed=0
for i in "${!names[@]}"; do
  printf '%-5s %-12s %4ss\n' "${results[$i]}" "${names[$i]}" "${secs[$i]}"
  if [ "${results[$i]}" = ok ]; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
done
echo "gate: $passed passed, $failed failed"
[ "$failed" = 0 ]
