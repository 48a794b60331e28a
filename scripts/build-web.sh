#!/usr/bin/env bash
# Builds the page's wasm and its JavaScript glue into www/pkg (make web).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

# --lib: the CLI binary would otherwise also be built for wasm32, into the same file name.
cargo build --release --target "$WASM_TARGET" --lib
wasm-bindgen --target web --out-dir www/pkg "$TARGET_DIR/$WASM_TARGET/release/$CRATE.wasm"
printf 'web: www/pkg/%s_bg.wasm (%s bytes)\n' "$CRATE" "$(wc -c < "www/pkg/${CRATE}_bg.wasm")"
# The bundled robot hands' mesh files, which the page fetches to draw the hands.
rm -rf www/models
mkdir -p www/models
cp -r models/hands www/models/
printf 'web: www/models/hands (%s)\n' "$(du -sh www/models/hands | cut -f1)"
