#!/usr/bin/env bash
# Runs the original toolbox on COUNT random scenes and the golden test on the cases it gives.
#   tools/toolbox-diff/run.sh OUT_DIR COUNT [SEED]
# Needs GNU Octave and SynGrasp 2.2 at $SG_ROOT/Syngrasp2.2 (tools/toolbox-diff/README.md).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="$1"; count="$2"; seed="${3:-1}"
: "${SG_ROOT:?SG_ROOT must hold Syngrasp2.2 (see tools/toolbox-diff/README.md)}"
rm -rf "$out/scenes" "$out/cases"
python3 "$here/gen_scenes.py" "$out/scenes" "$count" "$seed"
OPENBLAS_NUM_THREADS=1 octave --no-gui -q --no-window-system --eval "
  addpath('$here'); addpath('$here/shims'); sg_setup_diff('$SG_ROOT/Syngrasp2.2');
  run_cases('$out/scenes', '$out/cases')" 2>/dev/null | grep -v '^$' || true
echo "$(ls "$out/cases" | wc -l) cases in $out/cases"
cd "$here/../.."
SYNGRASP_REFERENCE="$out" cargo test --release --test golden -- --nocapture 2>&1 | grep -E "^golden|/ |analyze failed|test result" || true
