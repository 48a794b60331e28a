#!/usr/bin/env bash
# The Python package: builds the abi3 wheel (maturin build --release, crate python/),
# creates the virtualenv target/venv if missing (maturin, numpy, pytest, dask,
# distributed, mujoco and scipy from PyPI, each skipped when already importable), installs the
# wheel and runs pytest on python/tests/ (the CLI's output is the reference: it is built
# too; MuJoCo is the independent reference of test_independent_kinematics.py, Qhull through
# scipy that of test_independent_wrench_space.py).
# Exit code: pytest's (0 all passed; 5, no test collected, is a failure here).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/env.sh

VENV=target/venv
PY="$VENV/bin/python"
if [ ! -x "$PY" ]; then
  echo "python: creating $VENV"
  if ! python3 -m venv "$VENV"; then
    # Debian's python3 has venv in a package of its own.
    echo "python: python3 -m venv failed; apt-get install python3-venv"
    rm -rf "$VENV"
    as_root=(); [ "$(id -u)" = 0 ] || as_root=(sudo)
    "${as_root[@]}" apt-get update -q -o DPkg::Lock::Timeout=600
    "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q -o DPkg::Lock::Timeout=600 python3-venv
    python3 -m venv "$VENV"
  fi
fi
need=()
for mod in maturin numpy pytest dask distributed mujoco scipy; do
  "$PY" -c "import $mod" 2>/dev/null || need+=("$mod")
done
if [ ${#need[@]} -gt 0 ]; then
  echo "python: pip install ${need[*]}"
  "$PY" -m pip install --quiet --disable-pip-version-check "${need[@]}"
fi

cargo build --release --bin syngrasp
rm -rf target/wheels
"$VENV/bin/maturin" build --release --quiet -m python/Cargo.toml --target-dir "$TARGET_DIR/python" -o target/wheels
wheel=$(ls target/wheels/syngrasp-*.whl)
echo "python: installing $(basename "$wheel")"
"$PY" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheel"

set +e
SYNGRASP_CLI="$TARGET_DIR/release/syngrasp" "$PY" -m pytest -q python/tests "$@"
rc=$?
set -e
if [ "$rc" = 5 ]; then echo "python: pytest collected no test"; exit 1; fi
exit "$rc"
