#!/usr/bin/env bash
# make bench: the engine's benchmarks natively (syngrasp bench, release) and in wasm under
# Node (the same bench functions as the page's, without a browser), as JSON in
# target/bench/{native,wasm-node}.json. The page's own slider-to-frame figures need a
# browser: node e2e/bench.mjs (after make web).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
REPS="${BENCH_REPS:-200}"
OUT="$TARGET_DIR/bench"
mkdir -p "$OUT"

cargo build --release --bin syngrasp
"$TARGET_DIR/release/syngrasp" bench --reps "$REPS" > "$OUT/native.json"
printf 'bench: native -> %s\n' "$OUT/native.json"

cargo build --release --target "$WASM_TARGET" --lib
wasm-bindgen --target nodejs --out-dir "$OUT/wasm-node" "$TARGET_DIR/$WASM_TARGET/release/$CRATE.wasm"
# --no-liftoff: V8 compiles the module with its optimising tier at once, so the first
# figures are not timed on the baseline compiler before tier-up.
node --no-liftoff -e '
const m = require(process.argv[1]);
const reps = Number(process.argv[2]);
const out = JSON.parse(m.bench(reps));
out.runtime = `Node ${process.version} (V8 ${process.versions.v8}, --no-liftoff)`;
console.log(JSON.stringify(out, null, 1));
' "$OUT/wasm-node/$CRATE.js" "$REPS" > "$OUT/wasm-node.json"
printf 'bench: wasm in Node -> %s\n' "$OUT/wasm-node.json"
node -e '
const [a, b] = process.argv.slice(1).map((f) => JSON.parse(require("fs").readFileSync(f, "utf8")));
const ref = a.toolbox_reference || {};
for (const [name, r] of [["native", a], ["wasm (Node)", b]]) {
  const msq = r.maps_stiffness_quality_us, p50 = r.planner_n50_s;
  console.log(`${name}: maps+stiffness+quality ${msq.toFixed(1)} us (${(ref.maps_stiffness_quality_us / msq).toFixed(0)}x the toolbox), ` +
    `whole report ${(r.analysis_us / 1000).toFixed(2)} ms, planner N=50 ${(p50 * 1000).toFixed(1)} ms (${(ref.planner_n50_s / p50).toFixed(0)}x)`);
}
' "$OUT/native.json" "$OUT/wasm-node.json"
